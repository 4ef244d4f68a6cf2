"""The spec's field types: numbers, signs, points, poses, efforts and their per-leg forms, the
mass properties of a body, and the base model every section of a spec derives from."""

from __future__ import annotations

import difflib
from collections.abc import Callable
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    GetJsonSchemaHandler,
    PlainValidator,
    SerializationInfo,
    SerializerFunctionWrapHandler,
    StrictFloat,
    TypeAdapter,
    ValidationError,
    ValidatorFunctionWrapHandler,
    WithJsonSchema,
    WrapSerializer,
    WrapValidator,
    model_validator,
)
from pydantic_core import ErrorDetails, InitErrorDetails, PydanticCustomError, PydanticKnownError

from .docstrings import describe_fields
from .text import describe
from .units import (
    Angle,
    Force,
    Length,
    Moment,
    TorsionalStiffness,
    parse_quantity,
    quantity_json_schema,
    quantity_validator,
)


def exact_int(value: object) -> object:
    """Refuse booleans and floats where an integer literal is expected (``-1``, ``1``)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"must be an integer, got {value!r}")
    return value


@dataclass(frozen=True)
class Shape:
    """What sizes a spec's per-leg, per-spring, pose and wrench fields: its robot.

    Attributes
    ----------
    legs : int
        Legs (and actuators): the robot's degrees of freedom.
    springs : int
        Springs at the spec's ``springs.location``.
    oriented : bool
        Whether the end effector has an orientation (a pose ``[x, y, theta]``, a wrench
        ``[fx, fy, mz]``); without one a pose is ``[x, y]`` and a wrench a force ``[fx, fy]``.
    name : str
        The architecture, for messages.
    dynamics : bool
        Whether the architecture's dynamics are modelled (masses, gravity, timing, motion).
    """

    legs: int = 3
    springs: int = 3
    oriented: bool = True
    name: str = ""
    dynamics: bool = True

    @property
    def pose(self) -> int:
        """Entries of a pose (and of a wrench)."""
        return 3 if self.oriented else 2


#: The shape of the spec being validated: :class:`~preloadcli.spec.models.Spec` sets it from its
#: robot before its sections are validated (None: a section validated on its own, 3-DOF).
SHAPE: ContextVar[Shape | None] = ContextVar("spec_shape", default=None)


def modelled_dynamics(value: Any, field: str) -> Any:
    """A dynamics key's value as given, refused (naming ``field``) for a robot whose dynamics
    are not modelled (the spec's :data:`SHAPE`)."""
    shape = current_shape()
    if value is not None and not shape.dynamics:
        raise ValueError(
            f"{field}: a {shape.name}'s dynamics (masses, gravity, timing, motion bounds) are "
            "not modelled yet; leave it out"
        )
    return value


def current_shape() -> Shape:
    """The :class:`Shape` of the spec being validated (a 3-DOF robot's outside a spec)."""
    return SHAPE.get() or Shape()


@dataclass(frozen=True)
class _Fewer:
    """JSON Schema of a field :func:`sized` validates: as its 3-entry type's, with ``least``
    entries allowed (the first ``least`` of its items: a pose's ``[x, y]``, a force)."""

    least: int

    def __get_pydantic_json_schema__(self, schema: Any, handler: GetJsonSchemaHandler) -> Any:
        json_schema = handler(schema)
        target = handler.resolve_ref_schema(json_schema)
        if target.get("type") == "array" and "minItems" in target:
            target["minItems"] = self.least
        return json_schema


def tuple_of(item: Any, count: int) -> Any:
    """The type ``tuple[item, item, ...]`` of ``count`` items."""
    return tuple.__class_getitem__((item,) * count)


def sized(count: Callable[[Shape], int], form: Callable[[int], Any]) -> WrapValidator:
    """Validator of a field whose number of entries is the robot's (``count`` of the spec's
    :data:`SHAPE`): 3 validates as the field's own type, any other count as ``form(count)``,
    its first error one message naming the entry."""
    adapters: dict[int, TypeAdapter[Any]] = {}

    def validate(value: object, handler: ValidatorFunctionWrapHandler) -> object:
        n = count(current_shape())
        if n == 3:
            return handler(value)
        if n not in adapters:
            adapters[n] = TypeAdapter(form(n))
        try:
            return adapters[n].validate_python(value)
        except ValidationError as error:
            first = error.errors(include_url=False)[0]
            where = "".join(f"[{key}]" for key in first["loc"])
            message = first["msg"].removeprefix("Value error, ")
            raise PydanticCustomError(
                "list_of", f"{where}: {message}" if where else message
            ) from None

    return WrapValidator(validate)


def _entries(value: Any, handler: SerializerFunctionWrapHandler, info: SerializationInfo) -> Any:
    """A sized field's value as its 3-entry type serialises it, or (another count) its
    entries as they are."""
    if len(value) == 3:
        return handler(value)
    entries = [float(entry) for entry in value]
    return entries if info.mode == "json" else tuple(entries)


#: The serialiser of a field :func:`sized` validates (pydantic's, of the 3-entry type, would warn
#: on another count).
ANY_COUNT = WrapSerializer(_entries)


def list_of(count: int, single: bool = False) -> BeforeValidator:
    """Validator requiring a list of exactly ``count`` items, with a message saying so.

    A custom error type ("list_of"): pydantic's own errors for a fixed-length tuple do not say
    its length (a string is "not a valid tuple", a short list has "missing" items). With
    ``single`` a value that is not a list passes on (to a validator taking one value for all).
    """

    def check(value: object) -> object:
        if isinstance(value, list | tuple):
            if len(value) != count:
                raise PydanticCustomError(
                    "list_of", f"must have exactly {count} items, got {len(value)}"
                )
        elif not single:
            raise PydanticCustomError(
                "list_of", f"must be a list of {count} items, got {describe(value)}"
            )
        return value

    return BeforeValidator(check)


MAX_COUNT = 10**12
"""Largest count a spec may give (samples, steps, the pose budget): beyond it surely a mistake,
and counts past the range of a float would overflow wherever they meet one."""


Number = Annotated[StrictFloat, Field(allow_inf_nan=False)]
"""A plain finite number: an int or a float, not a boolean and not a string."""


Sign = Annotated[Literal[-1, 1], BeforeValidator(exact_int)]
"""-1 or 1."""


Point = Annotated[tuple[Length, Length], list_of(2)]
"""A point ``(x, y)`` in the base frame [m]."""


Pose = Annotated[
    tuple[Length, Length, Angle],
    list_of(3),
    sized(lambda shape: shape.pose, lambda n: Annotated[tuple[Length, Length], list_of(n)]),
    ANY_COUNT,
    _Fewer(2),
]
"""A platform pose ``(x, y, theta)`` [m, m, rad]; ``(x, y)`` [m] for a robot without
orientation."""


WrenchVector = Annotated[
    tuple[Force, Force, Moment],
    list_of(3),
    sized(lambda shape: shape.pose, lambda n: Annotated[tuple[Force, Force], list_of(n)]),
    ANY_COUNT,
    _Fewer(2),
]
"""A wrench ``(fx, fy, mz)`` [N, N, N m]; a force ``(fx, fy)`` [N] for a robot without
orientation."""


Modes = Annotated[
    tuple[Sign, Sign, Sign],
    list_of(3),
    sized(lambda shape: shape.legs, lambda n: Annotated[tuple_of(Sign, n), list_of(n)]),
    ANY_COUNT,
    _Fewer(2),
]
"""One inverse-kinematics branch (-1 or 1) per leg."""


LengthRange = Annotated[tuple[Length, Length], list_of(2)]
"""An interval ``[min, max]`` of lengths [m]."""


Moments = Annotated[
    tuple[Moment, Moment, Moment],
    list_of(3),
    sized(lambda shape: shape.springs, lambda n: Annotated[tuple_of(Moment, n), list_of(n)]),
    ANY_COUNT,
    _Fewer(1),
]
"""A torque per spring [N m]."""


Angles = Annotated[
    tuple[Angle, Angle, Angle],
    list_of(3),
    sized(lambda shape: shape.springs, lambda n: Annotated[tuple_of(Angle, n), list_of(n)]),
    ANY_COUNT,
    _Fewer(1),
]
"""An angle per spring [rad]."""


Direction = Literal["ccw", "cw"]


class _Quantity(float):
    """A float that remembers the dimension its unit gave (an actuator quantity, which is a
    force or a moment depending on the architecture)."""

    dimension: str

    def __new__(cls, value: float, dimension: str) -> _Quantity:
        quantity = super().__new__(cls, value)
        quantity.dimension = dimension
        return quantity


def _either(
    first: str, second: str, *, minimum: float | None = None, exclusive: bool = True
) -> Any:
    """Validator of a quantity of either dimension (a bare number: SI in the robot's unit).

    The Spec checks the dimension against the architecture (prismatic: ``first``; revolute:
    ``second``).
    """
    from .units import parse_quantity

    checks = {
        dimension: quantity_validator(dimension, minimum=minimum, exclusive=exclusive)
        for dimension in (first, second)
    }

    def validate(value: object) -> object:
        if isinstance(value, _Quantity):
            return value  # already parsed (a value broadcast to the three legs)
        if not isinstance(value, str):
            return checks[first](value)
        for dimension in (first, second):
            try:
                parse_quantity(value, dimension)
            except ValueError:
                continue
            return _Quantity(checks[dimension](value), dimension)
        return checks[first](value)  # neither: the message of the prismatic case

    return validate


def _either_schema(
    first: str, second: str, *, minimum: float | None = None, exclusive: bool = True
) -> dict[str, Any]:
    """JSON Schema of a quantity of either dimension."""
    one = quantity_json_schema(first, minimum=minimum, exclusive=exclusive)
    other = quantity_json_schema(second, minimum=minimum, exclusive=exclusive)
    return {
        "anyOf": one["anyOf"] + [form for form in other["anyOf"] if form.get("type") == "string"]
    }


Effort = Annotated[
    float,
    PlainValidator(_either("force", "moment", minimum=0.0, exclusive=False)),
    WithJsonSchema(_either_schema("force", "moment", minimum=0.0, exclusive=False)),
]
"""An actuator effort >= 0: a force [N] (prismatic actuators) or a moment [N m] (revolute)."""


ActuatorStiffness = Annotated[
    float,
    PlainValidator(_either("linear_stiffness", "torsional_stiffness", minimum=0.0)),
    WithJsonSchema(_either_schema("linear_stiffness", "torsional_stiffness", minimum=0.0)),
]
"""An actuator stiffness > 0: [N/m] (prismatic actuators) or [N m/rad] (revolute)."""


def _broadcast(dimension: str | Any, positive: bool = True, count: int = 3) -> BeforeValidator:
    """Validator taking a quantity (> 0 if ``positive``) once for all ``count`` legs (or
    springs), or ``count``.

    ``dimension`` names a dimension, or is a validator function of one value.
    """
    scalar = (
        quantity_validator(dimension, minimum=0.0 if positive else None)
        if isinstance(dimension, str)
        else dimension
    )

    def broadcast(value: object) -> object:
        if isinstance(value, list | tuple):
            if len(value) != count:
                raise PydanticCustomError(
                    "list_of",
                    f"must have exactly {count} items, got {len(value)} (or give one value)",
                )
            return value  # validated per element by the tuple's item types
        number = scalar(value)  # errors on a single value point at the field, not at [0]
        return (number,) * count

    return BeforeValidator(broadcast)


def _per_leg_schema(
    dimension: str | dict[str, Any], positive: bool = True, least: int = 2
) -> WithJsonSchema:
    """JSON Schema of a quantity (> 0 if ``positive``) given once or as a list of one per leg
    (or spring): ``least`` to three, the robot's count (``dimension``: a dimension's name, or
    the scalar's schema)."""
    scalar_schema = (
        quantity_json_schema(dimension, minimum=0.0 if positive else None)
        if isinstance(dimension, str)
        else dimension
    )
    return WithJsonSchema(
        {
            "anyOf": [
                *scalar_schema["anyOf"],
                {"type": "array", "items": scalar_schema, "minItems": least, "maxItems": 3},
            ],
            "description": "one value for all legs (or springs), or one per leg (spring): three, "
            "or as many as the robot has",
        }
    )


def _per_count(
    count: Callable[[Shape], int], item: Any, dimension: str | Any, positive: bool = True
) -> WrapValidator:
    """A quantity once for all or one per leg (or spring), sized by the robot (:func:`sized`)."""
    return sized(
        count,
        lambda n: Annotated[tuple_of(item, n), _broadcast(dimension, positive, n)],
    )


TorsionalStiffness3 = Annotated[
    tuple[TorsionalStiffness, TorsionalStiffness, TorsionalStiffness],
    _broadcast("torsional_stiffness"),
    _per_leg_schema("torsional_stiffness", least=1),
    _per_count(lambda shape: shape.springs, TorsionalStiffness, "torsional_stiffness"),
    ANY_COUNT,
]
"""A torsional stiffness > 0 per leg [N m/rad], given once for all legs or as three values."""


ActuatorStiffness3 = Annotated[
    tuple[ActuatorStiffness, ActuatorStiffness, ActuatorStiffness],
    _broadcast(_either("linear_stiffness", "torsional_stiffness", minimum=0.0)),
    _per_leg_schema(_either_schema("linear_stiffness", "torsional_stiffness", minimum=0.0)),
    _per_count(
        lambda shape: shape.legs,
        ActuatorStiffness,
        _either("linear_stiffness", "torsional_stiffness", minimum=0.0),
    ),
    ANY_COUNT,
]
"""An actuator stiffness per leg [N/m or N m/rad], given once for all legs or as three values."""


MovingMass = Annotated[
    float,
    PlainValidator(_either("mass", "inertia", minimum=0.0, exclusive=False)),
    WithJsonSchema(_either_schema("mass", "inertia", minimum=0.0, exclusive=False)),
]
"""An actuator's moving mass >= 0: [kg] (prismatic actuators) or [kg m^2] (revolute)."""


MovingMass3 = Annotated[
    tuple[MovingMass, MovingMass, MovingMass],
    _broadcast(_either("mass", "inertia", minimum=0.0, exclusive=False)),
    _per_leg_schema(_either_schema("mass", "inertia", minimum=0.0, exclusive=False)),
    _per_count(
        lambda shape: shape.legs,
        MovingMass,
        _either("mass", "inertia", minimum=0.0, exclusive=False),
    ),
    ANY_COUNT,
]
"""An actuator's moving mass per leg, given once for all legs or as three values."""


Moment3 = Annotated[
    tuple[Moment, Moment, Moment],
    _broadcast("moment", positive=False),
    _per_leg_schema("moment", positive=False, least=1),
    _per_count(lambda shape: shape.springs, Moment, "moment", positive=False),
    ANY_COUNT,
]
"""A torque per spring [N m], given once for all springs or as three values."""


Angle3 = Annotated[
    tuple[Angle, Angle, Angle],
    _broadcast("angle"),
    _per_leg_schema("angle", least=1),
    _per_count(lambda shape: shape.springs, Angle, "angle"),
    ANY_COUNT,
]
"""A magnitude of an angle per spring [rad] (>= 0), given once for all springs or as three."""


def exactly_one(model: BaseModel, names: tuple[str, ...], where: str) -> str:
    """Name of the one field of ``names`` that is not None; ValueError unless exactly one."""
    given = [name for name in names if getattr(model, name) is not None]
    if len(given) != 1:
        full = [where + name for name in names]
        choices = ", ".join(full[:-1]) + f" or {full[-1]}"
        got = "none" if not given else " and ".join(where + name for name in given)
        raise ValueError(f"give exactly one of {choices}, got {got}")
    return given[0]


def _passed_on(error: ErrorDetails) -> InitErrorDetails:
    """A validation error as it can be raised again: pydantic's types by name, custom ones whole."""
    try:
        PydanticKnownError(error["type"], error.get("ctx"))  # type: ignore[arg-type]
        kind: str | PydanticCustomError = error["type"]
    except KeyError:  # a custom error type: its message is final
        kind = PydanticCustomError(error["type"], error["msg"])
    details = InitErrorDetails(type=kind, loc=error["loc"], input=error["input"])
    if "ctx" in error and isinstance(kind, str):
        details["ctx"] = error["ctx"]
    return details


def is_none(value: object) -> bool:
    """Whether a field's value is None (then it is left out of the serialised spec)."""
    return value is None


#: An optional field of the dynamics (docs/dynamics.md): left out of a serialised spec when not
#: given, so that a spec without it serialises (and reports) as it did before it existed.
OMITTED_WHEN_NONE = Field(default=None, exclude_if=is_none)


class SpecModel(BaseModel):
    """Every section of a spec: unknown keys refused, frozen, no NaN or infinity."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, defer_build=True)

    @classmethod
    def __pydantic_init_subclass__(cls, **kwargs: Any) -> None:
        """Attribute docstrings become the fields' descriptions (:mod:`.docstrings`)."""
        super().__pydantic_init_subclass__(**kwargs)
        describe_fields(cls)

    @model_validator(mode="wrap")
    @classmethod
    def _name_unknown_keys(cls, value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        """Unknown keys become the custom error "unknown_key", listing the allowed keys and the
        closest one. A required key that an unknown key beside it misspells is not reported as
        missing as well (the unknown key's message suggests it)."""
        try:
            return handler(value)
        except ValidationError as error:
            errors = error.errors(include_url=False)
            own = [i for i, e in enumerate(errors) if len(e["loc"]) == 1]
            unknown = [i for i in own if errors[i]["type"] == "extra_forbidden"]
            if not unknown:
                raise
            allowed = list(cls.model_fields)
            missing = {str(errors[i]["loc"][0]): i for i in own if errors[i]["type"] == "missing"}
            rebuilt = {i: _passed_on(e) for i, e in enumerate(errors)}
            for i in unknown:
                key = str(errors[i]["loc"][0])
                message = f"unknown key (allowed: {', '.join(allowed)})"
                close = difflib.get_close_matches(key, allowed, n=1)
                if close:
                    message += f"; did you mean {close[0]}?"
                for spelt in difflib.get_close_matches(key, list(missing), n=1):
                    rebuilt.pop(missing[spelt], None)  # said by this message
                rebuilt[i] = InitErrorDetails(
                    type=PydanticCustomError("unknown_key", message),
                    loc=errors[i]["loc"],
                    input=errors[i]["input"],
                )
            raise ValidationError.from_exception_data(error.title, list(rebuilt.values())) from None


Mass = Annotated[
    float,
    BeforeValidator(quantity_validator("mass", minimum=0.0, exclusive=False)),
    WithJsonSchema(quantity_json_schema("mass", minimum=0.0, exclusive=False)),
]
"""A mass >= 0 [kg]."""


Acceleration = Annotated[
    float,
    BeforeValidator(quantity_validator("acceleration")),
    WithJsonSchema(quantity_json_schema("acceleration")),
]
"""An acceleration [m/s^2]."""


def _inertia(value: object) -> object:
    """A moment of inertia about the plane's normal: a number >= 0 [kg m^2], or a 3x3 inertia
    matrix (symmetric, positive definite) of which the zz entry is taken."""
    check = quantity_validator("inertia", minimum=0.0, exclusive=False)
    if not isinstance(value, list | tuple):
        return check(value)
    if len(value) != 3 or not all(isinstance(row, list | tuple) and len(row) == 3 for row in value):
        raise ValueError("must be a moment of inertia or a 3x3 inertia matrix")
    matrix = [[parse_quantity(entry, "inertia") for entry in row] for row in value]
    symmetric = all(
        abs(matrix[i][k] - matrix[k][i]) <= 1e-12 * max(abs(matrix[i][k]), abs(matrix[k][i]))
        for i in range(3)
        for k in range(3)
    )
    if not symmetric:
        raise ValueError("the inertia matrix must be symmetric")
    # Sylvester's criterion: every leading principal minor > 0
    (a, b, c), (_, e, f), (_, _, i) = matrix
    minors = (a, a * e - b * b, a * (e * i - f * f) - b * (b * i - f * c) + c * (b * f - e * c))
    if not all(minor > 0.0 for minor in minors):
        raise ValueError(
            "the inertia matrix must be positive definite (leading minors "
            + ", ".join(f"{m:.3g}" for m in minors)
            + ")"
        )
    return matrix[2][2]


Inertia = Annotated[
    float,
    BeforeValidator(_inertia),
    WithJsonSchema(
        {
            "anyOf": [
                *quantity_json_schema("inertia", minimum=0.0, exclusive=False)["anyOf"],
                {
                    "type": "array",
                    "minItems": 3,
                    "maxItems": 3,
                    "items": {"type": "array", "minItems": 3, "maxItems": 3},
                },
            ]
        }
    ),
]
"""A moment of inertia about the plane's normal >= 0 [kg m^2] (or a 3x3 inertia matrix)."""


class Body(SpecModel):
    """A moving body's mass properties (the platform or a leg's link)."""

    mass: Mass = 0.0
    """Its mass [kg], >= 0."""
    inertia: Inertia = 0.0
    """Its moment of inertia about its centre of mass, about the plane's normal [kg m^2], >= 0;
    or its 3x3 inertia matrix about the centre (symmetric, positive definite; zz is used)."""
    center: Annotated[tuple[Length, Length], list_of(2)] = (0.0, 0.0)
    """Its centre of mass in its own frame [m] (the platform's: the pose's frame; a link's:
    docs/dynamics.md)."""

    def to_core(self) -> Any:
        """The core model's body (SI)."""
        from preloadcli.core.dynamics import Body as CoreBody

        return CoreBody(self.mass, self.inertia, self.center[0], self.center[1])
