"""Pydantic models of a spec (``schema_version: 1``), the contract of design/interface.md.

Every model forbids unknown keys and is frozen. Quantities are accepted as SI numbers or strings
with a unit (see :mod:`preloadcli.spec.units`) and are SI floats after validation: lengths [m],
angles [rad], forces [N], moments [N m], stiffnesses [N m/rad] and [N/m]. Fixed-length vectors are
tuples. Integer fields refuse floats and booleans; no field takes NaN or infinity.

Groups of which exactly one must be given (``wrench.norm_bound`` / ``wrench.reference``,
``task.path`` / ``task.workspace``, the kinds of path and of workspace region, ``design.preloads``
/ ``design.assembly_angles``) are optional fields checked by a model validator, so that new kinds
can be added as new optional fields without breaking existing specs.
"""

from __future__ import annotations

import difflib
import math
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    PlainValidator,
    StrictFloat,
    StrictInt,
    Tag,
    ValidationError,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    WithJsonSchema,
    create_model,
    field_validator,
    model_validator,
)
from pydantic_core import ErrorDetails, InitErrorDetails, PydanticCustomError, PydanticKnownError

from preloadcli.core import springs as spring_parts
from preloadcli.core.architecture import Architecture
from preloadcli.core.architectures import ARCHITECTURES, PRR
from preloadcli.core.polygon import even_odd_area
from preloadcli.vocabulary import DesignObjective, Method, Objective, PsiMode, SpringKind

from .text import describe, either
from .units import (
    MAX_MAGNITUDE,
    Angle,
    Force,
    Length,
    Moment,
    PositiveLength,
    Stress,
    TorsionalStiffness,
    parse_bytes,
    parse_quantity,
    quantity_json_schema,
    quantity_validator,
)

__all__ = [
    "DEFAULT_ARCHITECTURE",
    "LEG_MODELS",
    "ROBOT_MODELS",
    "PrrRobot",
    "MAX_COUNT",
    "Actuators",
    "Analysis",
    "Certify",
    "RobotTolerances",
    "SpringTolerances",
    "Tolerances",
    "Circle",
    "Design",
    "Disk",
    "Limits",
    "OrientationRange",
    "Path",
    "Polygon",
    "Polyline",
    "Rectangle",
    "Robot",
    "Segment",
    "Spec",
    "Spiral",
    "HelicalPart",
    "LeafPart",
    "NotchPart",
    "SpringMaterial",
    "SpringSize",
    "Springs",
    "Sweep",
    "Task",
    "TAGGED_UNIONS",
    "Workspace",
    "Wrench",
]


# --- field types -----------------------------------------------------------------------------


def _exact_int(value: object) -> object:
    """Refuse booleans and floats where an integer literal is expected (``-1``, ``1``)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"must be an integer, got {value!r}")
    return value


def _list_of(count: int, single: bool = False) -> BeforeValidator:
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

Sign = Annotated[Literal[-1, 1], BeforeValidator(_exact_int)]
"""-1 or 1."""

Point = Annotated[tuple[Length, Length], _list_of(2)]
"""A point ``(x, y)`` in the base frame [m]."""

Pose = Annotated[tuple[Length, Length, Angle], _list_of(3)]
"""A platform pose ``(x, y, theta)`` [m, m, rad]."""

WrenchVector = Annotated[tuple[Force, Force, Moment], _list_of(3)]
"""A wrench ``(fx, fy, mz)`` [N, N, N m]."""

Modes = Annotated[tuple[Sign, Sign, Sign], _list_of(3)]
"""One inverse-kinematics branch (-1 or 1) per leg."""

LengthRange = Annotated[tuple[Length, Length], _list_of(2)]
"""An interval ``[min, max]`` of lengths [m]."""

Moments = Annotated[tuple[Moment, Moment, Moment], _list_of(3)]
"""A torque per spring [N m]."""

Angles = Annotated[tuple[Angle, Angle, Angle], _list_of(3)]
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


def _broadcast(dimension: str | Any, positive: bool = True) -> BeforeValidator:
    """Validator taking a quantity (> 0 if ``positive``) once for all three legs, or three.

    ``dimension`` names a dimension, or is a validator function of one value.
    """
    scalar = (
        quantity_validator(dimension, minimum=0.0 if positive else None)
        if isinstance(dimension, str)
        else dimension
    )

    def broadcast(value: object) -> object:
        if isinstance(value, list | tuple):
            if len(value) != 3:
                raise PydanticCustomError(
                    "list_of", f"must have exactly 3 items, got {len(value)} (or give one value)"
                )
            return value  # validated per element by the tuple's item types
        number = scalar(value)  # errors on a single value point at the field, not at [0]
        return (number, number, number)

    return BeforeValidator(broadcast)


def _per_leg_schema(dimension: str | dict[str, Any], positive: bool = True) -> WithJsonSchema:
    """JSON Schema of a quantity (> 0 if ``positive``) given once or as a list of three
    (``dimension``: a dimension's name, or the scalar's schema)."""
    scalar_schema = (
        quantity_json_schema(dimension, minimum=0.0 if positive else None)
        if isinstance(dimension, str)
        else dimension
    )
    return WithJsonSchema(
        {
            "anyOf": [
                *scalar_schema["anyOf"],
                {"type": "array", "items": scalar_schema, "minItems": 3, "maxItems": 3},
            ],
            "description": "one value for all three legs, or one per leg",
        }
    )


TorsionalStiffness3 = Annotated[
    tuple[TorsionalStiffness, TorsionalStiffness, TorsionalStiffness],
    _broadcast("torsional_stiffness"),
    _per_leg_schema("torsional_stiffness"),
]
"""A torsional stiffness > 0 per leg [N m/rad], given once for all legs or as three values."""

ActuatorStiffness3 = Annotated[
    tuple[ActuatorStiffness, ActuatorStiffness, ActuatorStiffness],
    _broadcast(_either("linear_stiffness", "torsional_stiffness", minimum=0.0)),
    _per_leg_schema(_either_schema("linear_stiffness", "torsional_stiffness", minimum=0.0)),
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
]
"""An actuator's moving mass per leg, given once for all legs or as three values."""

Moment3 = Annotated[
    tuple[Moment, Moment, Moment],
    _broadcast("moment", positive=False),
    _per_leg_schema("moment", positive=False),
]
"""A torque per spring [N m], given once for all springs or as three values."""

Angle3 = Annotated[
    tuple[Angle, Angle, Angle],
    _broadcast("angle"),
    _per_leg_schema("angle"),
]
"""A magnitude of an angle per spring [rad] (>= 0), given once for all springs or as three."""


def _exactly_one(model: BaseModel, names: tuple[str, ...], where: str) -> str:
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


def _is_none(value: object) -> bool:
    return value is None


#: An optional field of the dynamics (docs/dynamics.md): left out of a serialised spec when not
#: given, so that a spec without it serialises (and reports) as it did before it existed.
OMITTED_WHEN_NONE = Field(default=None, exclude_if=_is_none)


class _SpecModel(BaseModel):
    model_config = ConfigDict(
        extra="forbid", frozen=True, allow_inf_nan=False, use_attribute_docstrings=True
    )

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


# --- mass properties (the dynamics: docs/dynamics.md) ------------------------------------------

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


class Body(_SpecModel):
    """A moving body's mass properties (the platform or a leg's link)."""

    mass: Mass = 0.0
    """Its mass [kg], >= 0."""
    inertia: Inertia = 0.0
    """Its moment of inertia about its centre of mass, about the plane's normal [kg m^2], >= 0;
    or its 3x3 inertia matrix about the centre (symmetric, positive definite; zz is used)."""
    center: Annotated[tuple[Length, Length], _list_of(2)] = (0.0, 0.0)
    """Its centre of mass in its own frame [m] (the platform's: the pose's frame; a link's:
    docs/dynamics.md)."""

    def to_core(self) -> Any:
        """The core model's body (SI)."""
        from preloadcli.core.dynamics import Body as CoreBody

        return CoreBody(self.mass, self.inertia, self.center[0], self.center[1])


def _links_of(
    architecture: Architecture, links: tuple[Body, ...] | None
) -> tuple[Body, ...] | None:
    names = architecture.link_names
    if links is not None and len(links) != len(names):
        raise ValueError(
            f"a {architecture.name} leg has {len(names)} moving link{'s' * (len(names) > 1)} "
            f"({', '.join(names)}), got {len(links)}"
        )
    return links


def _ordered_pair(value: tuple[float, float] | None) -> tuple[float, float] | None:
    if value is not None and not value[0] < value[1]:
        raise ValueError(f"must be [min, max] with min < max, got [{value[0]:g}, {value[1]:g}]")
    return value


# --- robot, springs, actuators, wrench ---------------------------------------------------------

#: The spec's type of each :data:`~preloadcli.core.architecture.LegDimension`.
_LEG_TYPES: dict[str, Any] = {
    "point": Point,
    "length": PositiveLength,
    "angle": Angle,
    "sign": Sign,
    "position_range": Annotated[LengthRange, AfterValidator(_ordered_pair)] | None,
    "length_range": Annotated[
        tuple[PositiveLength, PositiveLength], _list_of(2), AfterValidator(_ordered_pair)
    ]
    | None,
}


class _LegModel(_SpecModel):
    """A leg as a spec gives it: its fields are its architecture's ``leg_fields``."""

    def to_core(self) -> Any:
        """The core model's leg (SI)."""
        architecture = _ARCHITECTURE_OF[type(self)]
        values: dict[str, Any] = {}
        for field in architecture.leg_fields:
            value = getattr(self, field.name)
            parts = value if field.dimension == "point" else (value,)
            values.update(zip(field.core_fields, parts, strict=False))  # a range sets none
        return architecture.leg_type(**values)


class _LegsRobot(_SpecModel):
    """A robot by its three legs (each architecture's model sets the first two fields' types)."""

    architecture: str
    """The architecture."""
    legs: tuple[Any, Any, Any]
    """The three legs."""
    platform: Body | None = OMITTED_WHEN_NONE
    """Optional mass properties of the platform (its frame the pose's); massless when absent."""

    def expanded(self) -> Any:
        """The robot as three legs (it is already)."""
        return self


def _leg_model(architecture: Architecture) -> type[_LegModel]:
    """The spec's model of a leg of ``architecture``, from its ``leg_fields``: the moving links'
    mass properties (``links``) follow its points."""
    fields: dict[str, Any] = {}
    for field in architecture.leg_fields:
        default = (
            ...
            if field.default is None and field.dimension in ("point", "length", "angle")
            else field.default
        )
        fields[field.name] = (_LEG_TYPES[field.dimension], Field(default, description=field.doc))
        if field.name == "anchor":
            fields["links"] = (
                Annotated[
                    tuple[Body, ...] | None,
                    AfterValidator(lambda links, a=architecture: _links_of(a, links)),
                ],
                Field(
                    default=None,
                    exclude_if=_is_none,
                    description="Optional mass properties of the leg's moving links, base to "
                    f"platform ({', '.join(architecture.link_names)}); massless when absent.",
                ),
            )
    model = create_model(
        f"{architecture.model_name}Leg",
        __base__=_LegModel,
        __doc__=architecture.leg_doc,
        __module__=__name__,
        **fields,
    )
    _ARCHITECTURE_OF[model] = architecture
    return model


def _legs_robot_model(architecture: Architecture, name: str, default: bool) -> type[_LegsRobot]:
    """The spec's model of a robot of ``architecture`` by its legs (``default``: the
    architecture a spec gets when it names none)."""
    leg: Any = LEG_MODELS[architecture.name]
    kind: Any = Literal[architecture.name]
    legs: Any = Annotated[tuple[leg, leg, leg], _list_of(3)]
    return create_model(
        name,
        __base__=_LegsRobot,
        __doc__=architecture.robot_doc,
        __module__=__name__,
        architecture=(
            kind,
            Field(architecture.name if default else ..., description="The architecture."),
        ),
        legs=(legs, Field(description="The three legs.")),
    )


#: Each spec leg model's architecture.
_ARCHITECTURE_OF: dict[type, Architecture] = {}

#: The spec's leg model of every architecture, by its name.
LEG_MODELS: dict[str, type[_LegModel]] = {
    name: _leg_model(architecture) for name, architecture in ARCHITECTURES.items()
}


class PrrRobot(_SpecModel):
    """The paper's symmetric 3-PRR, by its shorthand (equilateral base and platform, equal legs);
    it expands to three legs (design/conventions.md)."""

    architecture: Literal["3-PRR"] = "3-PRR"
    """The architecture: 3-PRR (default), 3-RRR or 3-RPR."""
    base_radius: PositiveLength
    """Circumradius of the equilateral base triangle [m]."""
    platform_radius: PositiveLength
    """Circumradius of the equilateral platform triangle [m]; less than half base_radius."""
    leg_length: PositiveLength
    """Length of each leg, from the slider joint to the platform joint [m]."""
    working_mode: Modes = (-1, -1, -1)
    """Inverse-kinematics branch per leg (design/conventions.md)."""
    stroke: LengthRange | None = None
    """Optional slider travel limits [min, max] of every leg [m]."""
    platform: Body | None = OMITTED_WHEN_NONE
    """Optional mass properties of the platform (its frame the pose's); massless when absent."""
    links: tuple[Body, ...] | None = OMITTED_WHEN_NONE
    """Optional mass properties of each leg's moving link (one: the leg), the same for all."""

    @field_validator("links")
    @classmethod
    def _link_count(cls, links: tuple[Body, ...] | None) -> tuple[Body, ...] | None:
        return _links_of(PRR, links)

    #: The shorthand has no ``legs``; :meth:`expanded` writes them out.
    legs: ClassVar[None] = None

    @field_validator("platform_radius")
    @classmethod
    def _platform_fits_base(cls, value: float, info: ValidationInfo) -> float:
        base_radius = info.data.get("base_radius")
        if base_radius is not None and not value < base_radius / 2.0:
            raise ValueError(
                f"must be < robot.base_radius / 2 = {base_radius / 2.0:g} m "
                f"(the base triangle's inradius) for the platform to fit the base, got {value:g} m"
            )
        return value

    @field_validator("stroke")
    @classmethod
    def _stroke_ordered(cls, value: tuple[float, float] | None) -> tuple[float, float] | None:
        return _ordered_pair(value)

    def expanded(self) -> _LegsRobot:
        """The robot with its shorthand written out as three legs (conventions.md)."""
        from preloadcli.core.architectures.prr import symmetric_legs

        legs = symmetric_legs(
            self.base_radius, self.platform_radius, self.leg_length, self.working_mode
        )
        leg_model: Any = LEG_MODELS[PRR.name]
        robot_model: Any = ROBOT_MODELS[PRR.name]
        return robot_model(
            legs=tuple(
                leg_model(
                    base=(leg.base_x, leg.base_y),
                    direction=leg.direction,
                    anchor=(leg.anchor_x, leg.anchor_y),
                    length=leg.length,
                    working_mode=leg.working_mode,
                    stroke=self.stroke,
                    links=self.links,
                )
                for leg in legs
            ),
            platform=self.platform,
        )


#: The architecture of a spec that names none.
DEFAULT_ARCHITECTURE = next(iter(ARCHITECTURES))

#: The robots a spec can give by a shorthand instead of by legs, by architecture.
SHORTHANDS: dict[str, type[_SpecModel]] = {PRR.name: PrrRobot}

#: The spec's model of every architecture's robot by legs, by its name.
ROBOT_MODELS: dict[str, type[_LegsRobot]] = {
    name: _legs_robot_model(
        architecture,
        f"{architecture.model_name}{'Legs' * (name in SHORTHANDS)}Robot",
        name == DEFAULT_ARCHITECTURE,
    )
    for name, architecture in ARCHITECTURES.items()
}


def _architecture_of(value: Any) -> str:
    """The robot's architecture (default :data:`DEFAULT_ARCHITECTURE`), from a mapping or a
    model."""
    if isinstance(value, dict):
        architecture = value.get("architecture", DEFAULT_ARCHITECTURE)
        return architecture if isinstance(architecture, str) else repr(architecture)
    return str(getattr(value, "architecture", DEFAULT_ARCHITECTURE))


def _robot_form(value: Any) -> str:
    """Which robot model validates ``value`` (its tag): by architecture; one that has a
    shorthand by shorthand or (tag ``"<name> legs"``) by legs."""
    architecture = _architecture_of(value)
    if architecture in SHORTHANDS:
        legs = value.get("legs") if isinstance(value, dict) else getattr(value, "legs", None)
        return f"{architecture} legs" if legs is not None else architecture
    return architecture


#: Every form of robot a spec can give, by its tag (a shorthand before its robot by legs).
_ROBOT_FORMS: dict[str, Any] = {}
for _name, _model in ROBOT_MODELS.items():
    if _name in SHORTHANDS:
        _ROBOT_FORMS[_name] = SHORTHANDS[_name]
    _ROBOT_FORMS[f"{_name} legs" if _name in SHORTHANDS else _name] = _model

if TYPE_CHECKING:
    Robot = PrrRobot | _LegsRobot
else:
    Robot = Annotated[
        Union[tuple(Annotated[model, Tag(tag)] for tag, model in _ROBOT_FORMS.items())],  # noqa: UP007
        Discriminator(
            _robot_form,
            custom_error_type="architecture",
            custom_error_message="robot.architecture must be " + either(tuple(ARCHITECTURES)),
        ),
    ]
"""The robot, by ``architecture`` (default :data:`DEFAULT_ARCHITECTURE`); one with a shorthand
by it or by legs."""


class SpringMaterial(_SpecModel):
    """A spring material given by its values (units allowed: ``"200 GPa"``, ``"1800 MPa"``)."""

    E: Stress
    """Young's modulus [Pa]."""
    G: Stress | None = None
    """Shear modulus [Pa] (recorded; the bending springs do not use it)."""
    yield_strength: Stress | None = None
    """Static strength the largest stress is compared with [Pa] (default: tensile_strength)."""
    tensile_strength: Stress | None = None
    """Ultimate tensile strength [Pa] (Goodman's line)."""
    fatigue_strength: Stress | None = None
    """Fully reversed endurance limit [Pa] (Goodman's line)."""
    density: Annotated[Number, Field(gt=0)] | None = None
    """[kg/m^3], for the least-material sizing and the part's mass."""

    @model_validator(mode="after")
    def _a_strength(self) -> SpringMaterial:
        if self.yield_strength is None and self.tensile_strength is None:
            raise ValueError("give yield_strength or tensile_strength (the static limit needs one)")
        return self

    def material(self) -> spring_parts.Material:
        """The material the spring formulas use (:class:`preloadcli.core.springs.Material`)."""
        return spring_parts.Material(
            "the spec's material",
            youngs_modulus=self.E,
            shear_modulus=self.G,
            yield_strength=self.yield_strength,
            tensile_strength=self.tensile_strength,
            fatigue_strength=self.fatigue_strength,
            density=self.density,
        )


class HelicalPart(_SpecModel):
    """A helical torsion spring of round wire."""

    wire: PositiveLength
    """Wire diameter d [m]."""
    coil_diameter: PositiveLength
    """Mean coil diameter D [m] (outside diameter minus d)."""
    body_turns: Annotated[Number, Field(gt=0)]
    """Body turns N_b [-]."""
    legs: Annotated[Length, Field(ge=0)] = 0.0
    """The two straight legs' lengths together, l1 + l2 [m] (their bending adds turns)."""
    arbor: Annotated[Length, Field(ge=0)] = 0.0
    """Diameter of the pin the spring winds onto [m] (0: none, no clearance limit)."""
    rate_formula: Literal["shigley", "theory"] = "shigley"
    """``shigley``: d^4 E/(10.8 D N_a) per turn (friction included, Shigley Eq. 10-52);
    ``theory``: d^4 E/(64 D N_a) per radian (beam theory, EN 13906-3)."""


class LeafPart(_SpecModel):
    """A blade (leaf) flexure bent by the joint's moment."""

    length: PositiveLength
    """Free length L [m]."""
    thickness: PositiveLength
    """Thickness t [m] (in the plane of bending)."""
    width: PositiveLength
    """Width b [m]."""


class NotchPart(_SpecModel):
    """A right circular notch hinge."""

    radius: PositiveLength
    """Notch radius R [m]."""
    thickness: PositiveLength
    """Least thickness t [m]."""
    width: PositiveLength
    """Width b [m]."""


_PARTS: dict[str, type[_SpecModel]] = {
    "helical_torsion": HelicalPart,
    "leaf": LeafPart,
    "notch": NotchPart,
}


SizeValue = Annotated[
    Any,
    WithJsonSchema(
        {
            "anyOf": [
                {"type": ["number", "string"], "description": "a fixed value"},
                {"type": "array", "minItems": 2, "maxItems": 2, "description": "[min, max]"},
            ]
        }
    ),
]
"""A dimension of a part to size: fixed, or a range ``[min, max]``."""


class SpringSize(_SpecModel):
    """What ``preload solve`` may choose for the spring part (``springs.kind`` and ``material``
    given, ``part`` not): per dimension of the kind's part a fixed value or a range, the
    catalogue steps, and what is best."""

    dimensions: Annotated[dict[str, SizeValue], Field(min_length=1)]
    """Per dimension of the part (helical_torsion: wire, coil_diameter, body_turns, legs,
    arbor; leaf: length, thickness, width; notch: radius, thickness, width): a value or a
    range ``[min, max]``; dimensions left out take the part's default (legs, arbor: 0)."""
    steps: dict[str, SizeValue] = {}
    """Per ranged dimension, the catalogue step (``0.5 mm``; ``0.25`` turns); default: the range
    in 8 equal steps."""
    series: dict[str, list[Any]] = {}
    """Per dimension, the catalogue values to choose from instead of a range (e.g. the wire
    diameters of a standard series)."""
    objective: Literal["material", "stiffness"] = "material"
    """``material``: the least mass (volume without a density) that meets every limit;
    ``stiffness``: the stiffest springs that do."""
    max_solves: Annotated[StrictInt, Field(ge=1, le=10_000)] = 60
    """Most candidate parts to solve the preloads for (best first) before giving up."""


class Springs(_SpecModel):
    """The torsional springs at the passive joints."""

    stiffness: TorsionalStiffness3 | None = None  # a real part: filled by the validator
    """Torsional stiffness [N m/rad], one value for all three springs or one per spring; for a
    real part (``kind`` other than ideal) its rate, computed from the part when not given."""
    location: Literal["platform", "elbow", "base"] = "platform"
    """Which passive joint of each leg carries the spring: ``platform`` (every architecture;
    the angle of the leg's last link seen from the platform joint), ``elbow`` (3-RRR) or
    ``base`` (3-RPR)."""
    kind: SpringKind = SpringKind.ideal
    """``ideal`` (a rate only), ``helical_torsion``, ``leaf`` or ``notch``: one part for the
    three springs, checked for stress, fatigue and travel over the task."""
    material: str | dict[str, Any] | list[str | dict[str, Any]] | None = None
    """A real part's material: a bundled name (music_wire, chrome_silicon, stainless_302,
    en10270_1_sm, en10270_3_1_4310_ns, aluminium_7075_t6, titanium_6al4v) or its values {E, G,
    yield_strength, tensile_strength, fatigue_strength, density} (:class:`SpringMaterial`);
    one for all springs, or a list of three (one per spring)."""
    part: dict[str, Any] | list[dict[str, Any]] | None = None
    """A real part's dimensions: helical_torsion {wire, coil_diameter, body_turns, legs, arbor,
    rate_formula}, leaf {length, thickness, width}, notch {radius, thickness, width}; one part
    for all springs, or a list of three (one per spring, of the one kind)."""

    size: SpringSize | None = None
    """For ``preload solve``: size the part (with ``kind`` and ``material``, without ``part``)
    together with the preloads; the solve prints the part list."""

    @model_validator(mode="after")
    def _part_gives_the_rate(self) -> Springs:
        for name in ("material", "part"):
            value = getattr(self, name)
            if isinstance(value, list) and len(value) != 3:
                raise ValueError(
                    f"{name}: one {name} for all springs, or a list of exactly 3 (one per "
                    f"spring); got a list of {len(value)}"
                )
        if self.size is not None:
            if self.kind is SpringKind.ideal or self.material is None:
                raise ValueError("size: give kind (helical_torsion, leaf or notch) and material")
            if isinstance(self.material, list):
                raise ValueError("material: a sized part has one material for all springs")
            if self.part is not None or self.stiffness is not None:
                raise ValueError(
                    "size: the solve chooses the part and its rate; leave part and stiffness out"
                )
            self.size_grids()  # refuse bad dimensions here
            return self
        if self.kind is SpringKind.ideal:
            if self.stiffness is None:
                raise ValueError("stiffness: required for kind ideal")
            for name in ("material", "part"):
                if getattr(self, name) is not None:
                    raise ValueError(
                        f"{name}: only for a real spring (kind helical_torsion, leaf or notch)"
                    )
            return self
        if self.material is None or self.part is None:
            raise ValueError(f"kind {self.kind}: give material and part")
        properties = self.part_properties()
        rates = tuple(float(p.rate) for p in properties)
        if self.stiffness is None:
            object.__setattr__(self, "stiffness", rates)
        elif any(abs(k - r) > 1e-9 * r for k, r in zip(self.stiffness, rates, strict=True)):
            shown = ", ".join(f"{r:.6g}" for r in dict.fromkeys(rates))
            raise ValueError(
                f"stiffness: a {self.kind} spring's rate follows from its part "
                f"({shown} N m/rad); leave stiffness out"
            )
        return self

    @property
    def per_spring(self) -> bool:
        """Whether each spring has a part or material of its own."""
        return isinstance(self.part, list) or isinstance(self.material, list)

    def size_grids(self) -> dict[str, list[float]]:
        """The candidate values of each dimension of ``size`` (SI). Raises ValueError naming
        the field (``size.dimensions.wire``, ``size.series.wire``)."""
        assert self.size is not None
        model = _PARTS[self.kind]
        names = [name for name in model.model_fields if name != "rate_formula"]
        grids: dict[str, list[float]] = {}
        unknown = set(self.size.dimensions) | set(self.size.steps) | set(self.size.series)
        unknown -= set(names)
        if unknown:
            raise ValueError(
                f"size: {sorted(unknown)[0]} is not a dimension of a {self.kind} part "
                f"(dimensions: {', '.join(names)})"
            )

        def parse(name: str, value: object, where: str) -> float:
            base: dict[str, object] = {n: 1.0 for n in names}  # each dimension on its own
            base[name] = value
            try:
                checked = model.model_validate(base)
            except ValidationError as error:
                item = error.errors(include_url=False)[0]
                message = item["msg"].removeprefix("Value error, ")
                raise ValueError(f"size.{where}: {message}") from None
            return float(getattr(checked, name))

        for name in names:
            if name in self.size.series:
                values = self.size.series[name]
                if not values:
                    raise ValueError(f"size.series.{name}: list at least one value")
                grids[name] = [parse(name, v, f"series.{name}[{i}]") for i, v in enumerate(values)]
                continue
            if name not in self.size.dimensions:
                continue
            value = self.size.dimensions[name]
            if not isinstance(value, list):
                grids[name] = [parse(name, value, f"dimensions.{name}")]
                continue
            if len(value) != 2:
                raise ValueError(f"size.dimensions.{name}: a value or [min, max]")
            low = parse(name, value[0], f"dimensions.{name}[0]")
            high = parse(name, value[1], f"dimensions.{name}[1]")
            if low > high:
                raise ValueError(f"size.dimensions.{name}: min {value[0]} is above max {value[1]}")
            if name in self.size.steps:
                step = parse(name, self.size.steps[name], f"steps.{name}")
                if step <= 0:
                    raise ValueError(f"size.steps.{name}: must be > 0")
                count = int(math.floor((high - low) / step + 1e-9)) + 1
                if count > 2000:
                    raise ValueError(f"size.steps.{name}: {count} values; use a larger step")
                grids[name] = [low + i * step for i in range(count)]
            else:
                grids[name] = [low + (high - low) * i / 8 for i in range(9)]
        missing = [
            name for name in names if name not in grids and model.model_fields[name].is_required()
        ]
        if missing:
            raise ValueError(f"size.dimensions: give {', '.join(missing)}")
        total = math.prod(len(v) for v in grids.values())
        if total > 200_000:
            raise ValueError(f"size: {total} candidate parts; narrow the ranges or enlarge steps")
        return grids

    def sized(self, dimensions: dict[str, float]) -> Springs:
        """These springs with the part of the given dimensions (SI) instead of ``size``."""
        data = self.model_dump(mode="json", exclude={"size", "stiffness"})
        data["part"] = dict(dimensions)
        return Springs.model_validate(data)

    def part_properties(self) -> Any:
        """Each spring's part (:class:`preloadcli.core.springs.PartProperties`, a tuple of
        three, the same object thrice where one part serves all), or None for an ideal spring.
        Raises ValueError naming the field the formulas cannot take (``part.wire``; with a
        list, ``part[1].wire``, ``material[2]``)."""
        from preloadcli.core import springs as core

        if self.kind is SpringKind.ideal or self.part is None or self.material is None:
            return None  # ideal, or to be sized
        materials = (
            [(f"material[{i}]", m) for i, m in enumerate(self.material)]
            if isinstance(self.material, list)
            else [("material", self.material)] * 3
        )
        parts = (
            [(f"part[{i}]", d) for i, d in enumerate(self.part)]
            if isinstance(self.part, list)
            else [("part", self.part)] * 3
        )
        cache: dict[tuple[str, str], Any] = {}
        result = []
        for (m_where, m_value), (p_where, p_value) in zip(materials, parts, strict=True):
            key = (m_where, p_where)
            if key not in cache:
                cache[key] = self._one_part(core, m_where, m_value, p_where, p_value)
            result.append(cache[key])
        return tuple(result)

    def _one_part(
        self, core: Any, m_where: str, m_value: object, p_where: str, p_value: object
    ) -> Any:
        """One part as a spring; errors name ``m_where`` / ``p_where``."""
        if isinstance(m_value, str):
            try:
                material = core.MATERIALS[m_value]
            except KeyError:
                close = difflib.get_close_matches(m_value, list(core.MATERIALS), n=1)
                hint = f"; did you mean {close[0]}?" if close else ""
                raise ValueError(
                    f"{m_where}: unknown material {m_value!r} (bundled: "
                    f"{', '.join(core.MATERIALS)}){hint}"
                ) from None
        else:
            try:
                given = SpringMaterial.model_validate(m_value)
            except ValidationError as error:
                first = error.errors(include_url=False)[0]
                where = "".join(f".{v}" for v in first["loc"] if "[" not in str(v))
                message = first["msg"].removeprefix("Value error, ")
                raise ValueError(f"{m_where}{where}: {message}") from None
            material = given.material()
        model = _PARTS[self.kind]
        try:
            dims = model.model_validate(p_value)
        except ValidationError as error:
            first = error.errors(include_url=False)[0]
            where = ".".join(str(v) for v in first["loc"])
            message = first["msg"].removeprefix("Value error, ")
            raise ValueError(f"{p_where}.{where}: {message}") from None
        part: core.Part
        if isinstance(dims, HelicalPart):
            part = core.HelicalTorsion(
                dims.wire,
                dims.coil_diameter,
                dims.body_turns,
                dims.legs,
                dims.arbor,
                dims.rate_formula == "shigley",
            )
        elif isinstance(dims, LeafPart):
            part = core.Leaf(dims.length, dims.thickness, dims.width)
        else:
            assert isinstance(dims, NotchPart)
            part = core.Notch(dims.radius, dims.thickness, dims.width)
        try:
            return core.properties(part, material)
        except core.PartError as error:
            prefix = m_where if error.field == "material" else f"{p_where}.{error.field}"
            raise ValueError(f"{prefix}: {error}") from None


class Actuators(_SpecModel):
    """The actuators: linear for the 3-PRR and 3-RPR, revolute for the 3-RRR."""

    epsilon: Effort
    """Backlash-free while every actuator effort is > -epsilon [N; N m for revolute
    actuators]."""
    stiffness: ActuatorStiffness3 | None = None
    """Optional actuator stiffness for the stiffness analysis, one value or one per leg [N/m;
    N m/rad for revolute actuators]."""
    moving_mass: MovingMass3 | None = OMITTED_WHEN_NONE
    """Optional moving mass of each actuator on the load side of its backlash, one value or
    one per leg: a carriage [kg] (3-PRR), a rotor's inertia [kg m^2] (3-RRR), the drive's
    inertia reflected on the leg's length [kg] (3-RPR); docs/dynamics.md."""


class Wrench(_SpecModel):
    """The admissible set of external wrenches ``[fx, fy, mz]`` the environment applies."""

    # Kinds of admissible set; exactly one is given (force_bound goes with moment_bound).
    norm_bound: Annotated[Number, Field(ge=0)] | None = None
    """Bound on the Euclidean norm of [fx, fy, mz] in SI (mixed units N and N m)."""
    reference: WrenchVector | None = None
    """A wrench whose Euclidean norm is the bound (as in the paper) [N, N, N m]."""
    force_bound: Force | None = None
    """Bound on the force magnitude ||(fx, fy)|| [N]; needs moment_bound."""
    moment_bound: Moment | None = None
    """Bound on the moment |mz| [N m], with force_bound."""
    box: WrenchVector | None = None
    """Half-widths of an axis box |fx| <= bx, |fy| <= by, |mz| <= bm [N, N, N m]."""
    ellipsoid: WrenchVector | None = None
    """Semi-axes (a, b, c) of (fx/a)^2 + (fy/b)^2 + (mz/c)^2 <= 1 [N, N, N m]."""
    offset: WrenchVector = (0.0, 0.0, 0.0)
    """A constant wrench added to every admissible one (payload, gravity, process force)."""
    cases: tuple[WrenchVector, ...] = ()
    """Particular wrenches to evaluate as well [N, N, N m]."""

    #: Fields that giving any kind but ``force_bound`` also excludes (its partner).
    _PARTNERS: ClassVar[tuple[str, ...]] = ("moment_bound",)
    _KINDS: ClassVar[tuple[str, ...]] = (
        "norm_bound",
        "reference",
        "force_bound",
        "box",
        "ellipsoid",
    )

    @model_validator(mode="after")
    def _one_kind(self) -> Wrench:
        kind = _exactly_one(self, self._KINDS, "wrench.")
        if self.norm_bound is not None and self.norm_bound > MAX_MAGNITUDE:
            raise ValueError(
                f"wrench.norm_bound must be <= {MAX_MAGNITUDE:g}, got {self.norm_bound:g}"
            )
        if (kind == "force_bound") != (self.moment_bound is not None):
            raise ValueError("wrench.force_bound and wrench.moment_bound go together")
        for name in ("force_bound", "moment_bound"):
            value = getattr(self, name)
            if value is not None and value < 0:
                raise ValueError(f"wrench.{name} must be >= 0, got {value:g}")
        for name in ("box", "ellipsoid"):
            value = getattr(self, name)
            if value is not None and min(value) < 0:
                raise ValueError(f"wrench.{name}: every half-width must be >= 0, got {value}")
        return self

    @property
    def kind(self) -> str:
        """Which admissible set: norm_bound (also for reference), force_bound, box, ellipsoid."""
        kind = _exactly_one(self, self._KINDS, "wrench.")
        return "norm_bound" if kind == "reference" else kind

    @property
    def bound(self) -> float:
        """Bound on ``||[fx, fy, mz]||`` in SI [N / N m]: norm_bound, or the reference's norm."""
        if self.norm_bound is not None:
            return self.norm_bound
        if self.reference is not None:
            return math.hypot(*self.reference)
        raise ValueError("wrench has neither norm_bound nor reference")


# --- paths --------------------------------------------------------------------------------------


class Circle(_SpecModel):
    """A full circle, traversed once from ``start_angle``."""

    center: Point = (0.0, 0.0)
    """Centre [m]."""
    radius: PositiveLength
    """Radius [m]."""
    start_angle: Angle = 0.0
    """Polar angle of the first pose about the centre, from the base x axis [rad]."""
    direction: Direction = "ccw"
    """Counter-clockwise (ccw) or clockwise (cw)."""


class Segment(_SpecModel):
    """A straight segment from ``start`` to ``end``, both included."""

    start: Point
    """First point [m]."""
    end: Point
    """Last point [m]."""

    @model_validator(mode="after")
    def _distinct(self) -> Segment:
        if self.start == self.end:
            raise ValueError("start and end must differ")
        return self


def _consecutive_distinct(points: tuple[tuple[float, float], ...]) -> None:
    for i in range(len(points) - 1):
        if points[i] == points[i + 1]:
            raise ValueError(f"consecutive points [{i}] and [{i + 1}] coincide")


class Polyline(_SpecModel):
    """Straight segments through waypoints, sampled evenly by arc length."""

    waypoints: Annotated[tuple[Point, ...], Field(min_length=2)]
    """At least two points [m]; consecutive points distinct; each is a sample of the path."""
    closed: bool = False
    """Whether the path returns from the last waypoint to the first."""

    @field_validator("waypoints")
    @classmethod
    def _distinct(cls, value: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
        _consecutive_distinct(value)
        return value

    @model_validator(mode="after")
    def _not_repeated(self) -> Polyline:
        if self.closed and self.waypoints[0] == self.waypoints[-1]:
            raise ValueError(
                "a closed polyline must not repeat its first waypoint at the end "
                "(closed: true joins the last waypoint to the first)"
            )
        return self


class Spiral(_SpecModel):
    """An Archimedean spiral from the edge to the centre (Sec. 7.2.2 of the paper)."""

    center: Point = (0.0, 0.0)
    """Centre, where the spiral ends [m]."""
    radius: PositiveLength
    """Outer radius, where the spiral starts [m]."""
    turns: Annotated[Number, Field(gt=0)]
    """Number of turns from the edge to the centre."""
    start_angle: Angle = 0.0
    """Polar angle of the first (outermost) pose [rad]."""
    direction: Direction = "ccw"
    """Counter-clockwise (ccw) or clockwise (cw)."""


class Timing(_SpecModel):
    """A time law along the path (docs/dynamics.md): rest to rest (``trapezoidal``,
    ``s_curve``) or at one speed (``constant``), given its duration or its speed."""

    profile: Literal["trapezoidal", "s_curve", "constant"] = "trapezoidal"
    """``trapezoidal`` (acceleration limited), ``s_curve`` (acceleration and jerk limited) or
    ``constant`` (one speed throughout: a periodic motion round a closed path)."""
    duration: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("time", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("time", minimum=0.0)),
        ]
        | None
    ) = None
    """The time to travel the path [s]; or give speed."""
    speed: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("speed", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("speed", minimum=0.0)),
        ]
        | None
    ) = None
    """The cruise speed of the platform's reference point [m/s]; or give duration."""
    acceleration: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("acceleration", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("acceleration", minimum=0.0)),
        ]
        | None
    ) = None
    """The acceleration limit along the path [m/s^2] (trapezoidal, s_curve)."""
    jerk: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("jerk", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("jerk", minimum=0.0)),
        ]
        | None
    ) = None
    """The jerk limit along the path [m/s^3] (s_curve)."""

    @model_validator(mode="after")
    def _complete(self) -> Timing:
        if (self.duration is None) == (self.speed is None):
            raise ValueError("give exactly one of task.path.timing.duration or speed")
        needs = {
            "trapezoidal": ("acceleration",),
            "s_curve": ("acceleration", "jerk"),
            "constant": (),
        }[self.profile]
        for name in ("acceleration", "jerk"):
            given = getattr(self, name) is not None
            if name in needs and not given:
                raise ValueError(f"task.path.timing.{name} is needed by profile {self.profile}")
            if name not in needs and given:
                raise ValueError(
                    f"task.path.timing.{name} does not apply to profile {self.profile}"
                )
        return self


class Path(_SpecModel):
    """A path of the platform centre at a constant orientation: exactly one kind of path."""

    circle: Circle | None = None
    segment: Segment | None = None
    polyline: Polyline | None = None
    spiral: Spiral | None = None
    csv: str | None = None
    """A CSV file of poses, relative to the spec file's folder (the current folder for a spec on
    standard input), with a header such as ``x [mm], y [mm], theta [deg]``, and optionally a
    ``t [s]`` column: the instant of each pose, increasing (a timed path, followed as the cubic
    spline through the rows in time; docs/dynamics.md). It must be inside that folder, once
    symbolic links and ``..`` are resolved, unless allow_outside is true."""
    allow_outside: bool = False
    """With csv: allow a file outside the spec's folder. Off by default, so that a spec from
    elsewhere cannot make preloadcli read (and quote) any file on the machine."""
    orientation: Angle = 0.0
    """Platform orientation along the path [rad] (not used with csv)."""
    samples: Annotated[StrictInt, Field(ge=2, le=MAX_COUNT)] = 360
    """Number of poses along the path (not with csv: its rows are the samples)."""
    timing: Timing | None = OMITTED_WHEN_NONE
    """Optional time law along the path (a circle or a segment): the motion's inertial loads
    are then part of the check (docs/dynamics.md)."""

    _KINDS: ClassVar[tuple[str, ...]] = ("circle", "segment", "polyline", "spiral", "csv")

    @model_validator(mode="after")
    def _one_kind(self) -> Path:
        kind = _exactly_one(self, self._KINDS, "task.path.")
        if kind == "csv":
            given = {"samples", "orientation"} & self.model_fields_set
            if given:
                raise ValueError(
                    f"{' and '.join(sorted(given))} must not be given with csv "
                    "(the file's rows are the poses)"
                )
        elif self.allow_outside:
            raise ValueError("allow_outside applies to a csv path only")
        if self.timing is not None and kind not in ("circle", "segment"):
            raise ValueError(
                f"task.path.timing applies to a circle or a segment, not a {kind} path"
                + (" (a csv path is timed by a t column)" if kind == "csv" else "")
            )
        return self

    @property
    def kind(self) -> str:
        """Which kind of path is given: circle, segment, polyline, spiral or csv."""
        return _exactly_one(self, self._KINDS, "task.path.")


# --- workspaces -----------------------------------------------------------------------------------


class Disk(_SpecModel):
    """A disk of positions."""

    center: Point = (0.0, 0.0)
    """Centre [m]."""
    radius: PositiveLength
    """Radius [m]."""


class Rectangle(_SpecModel):
    """An axis-aligned rectangle of positions."""

    min: Point
    """Lower-left corner [m]."""
    max: Point
    """Upper-right corner [m]."""

    @model_validator(mode="after")
    def _ordered(self) -> Rectangle:
        for axis, name in enumerate("xy"):
            if not self.min[axis] < self.max[axis]:
                raise ValueError(
                    f"min must be < max on each axis, got {name}: "
                    f"{self.min[axis]:g} m >= {self.max[axis]:g} m"
                )
        return self


def polygon_signed_area(vertices: tuple[tuple[float, float], ...]) -> float:
    """Signed area of a polygon by the shoelace formula [m^2], > 0 counter-clockwise."""
    area = 0.0
    n = len(vertices)
    for i in range(n):
        x0, y0 = vertices[i]
        x1, y1 = vertices[(i + 1) % n]
        area += x0 * y1 - x1 * y0
    return 0.5 * area


def polygon_area(vertices: tuple[tuple[float, float], ...]) -> float:
    """Area of a polygon's even-odd region [m^2]: its shoelace area's magnitude when it is
    simple, and each lobe counted once when it is self-intersecting (a bow-tie's two)."""
    return even_odd_area(vertices)


class Polygon(_SpecModel):
    """A simple polygon of positions (self-intersecting ones are read by the even-odd rule)."""

    vertices: Annotated[tuple[Point, ...], Field(min_length=3)]
    """At least three vertices [m], in order along the boundary, not repeating the first."""

    @field_validator("vertices")
    @classmethod
    def _non_degenerate(
        cls, value: tuple[tuple[float, float], ...]
    ) -> tuple[tuple[float, float], ...]:
        _consecutive_distinct(value)
        if value[0] == value[-1]:
            raise ValueError("the last vertex must not repeat the first (the polygon is closed)")
        xs = [p[0] for p in value]
        ys = [p[1] for p in value]
        scale = (max(xs) - min(xs)) ** 2 + (max(ys) - min(ys)) ** 2
        if not polygon_area(value) > 1e-12 * scale:
            raise ValueError("the polygon has zero area (are the vertices collinear?)")
        return value


class OrientationRange(_SpecModel):
    """Evenly spaced platform orientations, both ends included."""

    min: Angle
    """Smallest orientation [rad]."""
    max: Angle
    """Largest orientation [rad]."""
    samples: Annotated[StrictInt, Field(ge=1, le=MAX_COUNT)]
    """Number of orientations; 1 exactly when min == max."""

    @model_validator(mode="after")
    def _ordered(self) -> OrientationRange:
        if not self.min <= self.max:
            raise ValueError(f"min must be <= max, got {self.min:g} rad > {self.max:g} rad")
        if (self.samples == 1) != (self.min == self.max):
            raise ValueError("samples must be 1 exactly when min == max")
        return self


def _orientation_kind(value: Any) -> str:
    return "range" if isinstance(value, dict | OrientationRange) else "angle"


TAGGED_UNIONS: dict[str, frozenset[str]] = {
    "robot": frozenset(_ROBOT_FORMS),
    "orientation": frozenset({"angle", "range"}),
}
"""Fields whose type is a tagged union, and the union's Tag names: pydantic names the tag after
the field in an error's location (``orientation.range.max``), though the document has no such
key. A new tagged union adds its field and tags here."""

OrientationSpec = Annotated[
    Annotated[Angle, Tag("angle")] | Annotated[OrientationRange, Tag("range")],
    Discriminator(_orientation_kind),
]
"""One orientation [rad], or a range of them."""


class Workspace(_SpecModel):
    """A region of positions, sampled on a square grid, times one or more orientations."""

    disk: Disk | None = None
    rectangle: Rectangle | None = None
    polygon: Polygon | None = None
    resolution: PositiveLength
    """Grid spacing [m]."""
    orientation: OrientationSpec = 0.0
    """Platform orientation [rad], or {min, max, samples}."""
    boundary_samples: Annotated[StrictInt, Field(ge=2, le=MAX_COUNT)] = 360
    """Number of poses along the region's boundary (for plots and boundary scans)."""

    _KINDS: ClassVar[tuple[str, ...]] = ("disk", "rectangle", "polygon")

    @model_validator(mode="after")
    def _one_kind(self) -> Workspace:
        _exactly_one(self, self._KINDS, "task.workspace.")
        return self

    @property
    def region(self) -> Disk | Rectangle | Polygon:
        """The region that is given."""
        region = getattr(self, _exactly_one(self, self._KINDS, "task.workspace."))
        assert isinstance(region, Disk | Rectangle | Polygon)
        return region


def _motion_bound(dimension: str) -> Any:
    return Annotated[
        float,
        BeforeValidator(quantity_validator(dimension, minimum=0.0, exclusive=False)),
        WithJsonSchema(quantity_json_schema(dimension, minimum=0.0, exclusive=False)),
    ]


class Motion(_SpecModel):
    """Bounds on the platform's motion anywhere in the task (docs/dynamics.md)."""

    max_speed: _motion_bound("speed") = 0.0  # type: ignore[valid-type]
    """Bound on the speed of the platform's reference point [m/s]."""
    max_acceleration: _motion_bound("acceleration") = 0.0  # type: ignore[valid-type]
    """Bound on its acceleration [m/s^2]."""
    max_angular_speed: _motion_bound("angular_speed") = 0.0  # type: ignore[valid-type]
    """Bound on the platform's angular speed [rad/s]."""
    max_angular_acceleration: _motion_bound(  # type: ignore[valid-type]
        "angular_acceleration"
    ) = 0.0
    """Bound on its angular acceleration [rad/s^2]."""


class Task(_SpecModel):
    """What the robot must do: a path or a workspace, exactly one."""

    path: Path | None = None
    workspace: Workspace | None = None
    home_pose: Pose | None = None
    """Pose where the springs are mounted and the preloads stated [m, m, rad]; default: a
    path's first pose, a workspace's centre at its middle orientation."""
    motion: Motion | None = OMITTED_WHEN_NONE
    """Optional bounds on the platform's motion: every motion within them is admissible, and
    its inertial loads are part of the check (docs/dynamics.md)."""

    _KINDS: ClassVar[tuple[str, ...]] = ("path", "workspace")

    @model_validator(mode="after")
    def _one_kind(self) -> Task:
        _exactly_one(self, self._KINDS, "task.")
        if self.motion is not None and self.path is not None and self.path.timing is not None:
            raise ValueError("give task.motion or task.path.timing, not both")
        return self


# --- analysis, design, spec ----------------------------------------------------------------------


class Certify(_SpecModel):
    """Budgets of the certifier's branch and bound (``check --certify``, the certified solve):
    when one is spent with boxes still unproven, the verdict is undecided."""

    max_boxes: Annotated[StrictInt, Field(ge=1)] = 2_000_000
    """Most boxes to evaluate."""
    time_limit: Annotated[Number, Field(gt=0)] = 600.0
    """Most seconds for the whole command's certification: the certified solve's refinement of
    its design and the certifier's proof together (one budget)."""
    min_width: Annotated[Number, Field(gt=0, lt=1)] = 1e-9
    """Smallest box, as a fraction of a task parameter's range (a path's step between two
    samples, a workspace's grid cell)."""
    precision: Annotated[Number, Field(ge=0)] = 0.01
    """Tighten each actuator's certified lower bound to within this of the least sampled
    effort [N, or N m for revolute actuators]; 0 proves the verdict only."""
    max_memory: Annotated[
        float,
        BeforeValidator(parse_bytes),
        WithJsonSchema({"type": ["number", "string"], "examples": ["2GiB", "300MB"]}),
    ] = 2.0 * 2**30
    """Most memory the certifier may hold beyond the process's own: a size such as "300MB"
    or "2GiB", or a number of bytes. Reaching it ends the proof undecided (never a crash)."""


def _fraction(value: object) -> object:
    """A relative tolerance: a number (0.1) or a percentage string ("10 %")."""
    if isinstance(value, str):
        text = value.strip()
        if not text.endswith("%"):
            raise ValueError(
                f'must be a fraction such as 0.1 or a percentage such as "10 %", got {value!r}'
            )
        try:
            return float(text[:-1]) / 100.0
        except ValueError:
            raise ValueError(f'must be a percentage such as "10 %", got {value!r}') from None
    return value


Fraction = Annotated[
    StrictFloat, BeforeValidator(_fraction), Field(ge=0, lt=1, allow_inf_nan=False)
]
"""A relative half-width in [0, 1): a number or a percentage string."""


class _ShorthandTolerances(_SpecModel):
    """Manufacturing tolerances of the robot, +- half-widths, each leg independently.

    The shorthand's keys apply to the paper's symmetric 3-PRR given by its shorthand; the
    others to the legs of any architecture that has the dimension.
    """

    base_radius: PositiveLength | None = None
    """Shorthand: each slider line moves along its normal by up to half this (the base
    triangle's inradius is half its circumradius) [m]."""
    platform_radius: PositiveLength | None = None
    """Shorthand: each platform joint moves radially by up to this [m]."""
    leg_length: PositiveLength | None = None
    """Shorthand: each leg's length [m]."""


#: The tolerances a spec can give of a shorthand robot beside its legs' own.
SHORTHAND_TOLERANCES = tuple(_ShorthandTolerances.model_fields)


def tolerated(architecture: Architecture) -> tuple[str, ...]:
    """The dimensions of a leg of ``architecture`` that ``tolerances.robot`` can tolerance."""
    return tuple(field.name for field in architecture.leg_fields if field.tolerance)


def _robot_tolerances() -> type[_SpecModel]:
    """The model of ``tolerances.robot``: every leg dimension of any architecture that has a
    tolerance (its type: a length, an angle for an angle), after the shorthand's."""
    fields: dict[str, Any] = {}
    for architecture in ARCHITECTURES.values():
        for field in architecture.leg_fields:
            if field.tolerance and field.name not in fields:
                kind = Angle if field.dimension == "angle" else PositiveLength
                fields[field.name] = (kind | None, Field(None, description=field.tolerance))
    return create_model(
        "RobotTolerances",
        __base__=_ShorthandTolerances,
        __doc__=_ShorthandTolerances.__doc__,
        __module__=__name__,
        **fields,
    )


if TYPE_CHECKING:
    RobotTolerances = _ShorthandTolerances
else:
    RobotTolerances = _robot_tolerances()


class SpringTolerances(_SpecModel):
    """Manufacturing tolerances of the springs, each spring independently."""

    stiffness: Fraction | None = None
    """Relative half-width of each spring's rate: 0.1 or "10 %" [-]."""
    assembly_angle: Angle | None = None
    """Half-width of each spring's assembly (wind-up) angle [rad]; a spring's actual preload is
    its actual rate times its actual assembly angle."""


class Tolerances(_SpecModel):
    """Manufacturing tolerances: ``check --certify`` proves the verdict for every robot within
    them; ``check --tolerance-samples N`` draws N of them."""

    robot: RobotTolerances = RobotTolerances()
    springs: SpringTolerances = SpringTolerances()


class Analysis(_SpecModel):
    """Numerical settings."""

    psi_mode: PsiMode = PsiMode.exact
    """How the passive joint angles are found along the task."""
    integration_steps: Annotated[StrictInt, Field(ge=2, le=MAX_COUNT)] = 24
    """Forward-Euler steps along the path for psi_mode: integrated."""
    condition_limit: Annotated[Number, Field(gt=1)] = 1e6
    """Poses where the Frobenius condition number of J (SI units; for the paper's method also
    of J_psi_q) exceeds this are treated as singular, an error naming the pose."""
    max_poses: Annotated[StrictInt, Field(ge=1, le=MAX_COUNT)] = 10_000_000
    """Largest number of task poses to analyse."""
    tolerance_samples: Annotated[StrictInt, Field(ge=0, le=MAX_COUNT)] = 100
    """Manufactured robots drawn within the tolerances (uniformly, seeded) and checked at the
    sampled poses by a sampled verdict (--no-certify) of a spec with tolerances: any of them in
    backlash fails the design; 0 checks the nominal robot only. A certified verdict covers
    every robot within the tolerances instead. --tolerance-samples N overrides it."""
    certify: Certify = Certify()
    """Budgets of the certifier."""


class Design(_SpecModel):
    """A design to check: preloads or assembly angles, exactly one."""

    preloads: Moments | None = None
    """Spring torques at the home pose [N m]."""
    assembly_angles: Angles | None = None
    """How far each spring is wound from its free angle at the home pose [rad]."""
    home_pose: Pose | None = None
    """Pose at which the preloads or assembly angles are stated [m, m, rad]."""

    _KINDS: ClassVar[tuple[str, ...]] = ("preloads", "assembly_angles")

    @model_validator(mode="after")
    def _one_kind(self) -> Design:
        _exactly_one(self, self._KINDS, "design.")
        return self


class Limits(_SpecModel):
    """Design limits: what the robust method must meet and the checks verify."""

    margin: Effort = 0.0
    """Extra margin on top of epsilon: every actuator effort >= -epsilon + margin [N; N m for
    revolute actuators]."""
    max_spring_torque: Moment3 | None = None
    """Largest torque each spring can take anywhere on the task [N m]."""
    min_spring_torque: Moment3 | None = None
    """Smallest torque each spring may have anywhere on the task [N m] (e.g. 0: never reverses)."""
    max_spring_travel: Angle3 | None = None
    """Largest range each spring's angle may sweep over the task [rad] (a magnitude)."""
    max_assembly_angle: Angle3 | None = None
    """Largest magnitude of each spring's assembly angle, how far it is wound from its free
    angle when mounted at the home pose (preload / K_S) [rad]."""
    stress_safety: Annotated[Number, Field(gt=0)] = 1.0
    """A real spring part (``springs.kind``): required static safety factor, strength over the
    largest stress anywhere on the task [-]."""
    fatigue_safety: Annotated[Number, Field(gt=0)] | None = None
    """A real spring part: required Goodman safety factor of the stress amplitude and mean over
    the task [-]; default 1 where the material has fatigue data, not checked otherwise."""

    @model_validator(mode="after")
    def _ordered(self) -> Limits:
        if self.max_spring_torque is not None and self.min_spring_torque is not None:
            for i, (low, high) in enumerate(
                zip(self.min_spring_torque, self.max_spring_torque, strict=True)
            ):
                if low >= high:
                    raise ValueError(
                        f"limits: spring {i + 1}: min_spring_torque {low:g} N m must be below "
                        f"max_spring_torque {high:g} N m"
                    )
        return self


def _vary_values(value: object) -> object:
    """A ``sweep.vary`` entry: a range or list text, one value, or a list of values."""
    if value is None or isinstance(value, dict):
        raise ValueError(
            f'must be "START..STOP:N", "v1,v2,v3", one value or a list of values, got '
            f"{describe(value)}"
        )
    if isinstance(value, list | tuple) and not value:
        raise ValueError("must list at least one value")
    return list(value) if isinstance(value, tuple) else value


VaryValues = Annotated[
    Any,
    PlainValidator(_vary_values),
    WithJsonSchema(
        {
            "anyOf": [
                {"type": "string", "description": '"START..STOP:N" or "v1,v2,v3" or one value'},
                {"type": "number"},
                {"type": "boolean"},
                {"type": "array", "minItems": 1},
            ]
        }
    ),
]
"""The values of one swept key."""


class Sweep(_SpecModel):
    """A design-space sweep for ``preload sweep``: every combination of the values of some keys
    (``solve``, ``check`` and the studies leave this section aside)."""

    vary: Annotated[dict[str, VaryValues], Field(min_length=1)]
    """Per dotted key (``robot.leg_length``, ``springs.stiffness``, ``robot.legs.0.length``,
    ``wrench.norm_bound``, ...), its values: ``"START..STOP:N"`` (N evenly spaced, both ends
    included; units allowed, an end without a unit takes the other's: ``"40 mm..70 mm:7"``),
    ``"v1,v2,v3"``, one value or a list. The designs are every combination, the last key
    varying fastest."""
    objective: DesignObjective | None = None
    """What ranks the designs (best first): energy, max_torque, sum (least first; the robust
    method then minimises the same), margin or spi1-spi4 (the least over the task, largest
    first); default the spec's objective."""


class Spec(_SpecModel):
    """A preloadcli spec, schema_version 1."""

    model_config = ConfigDict(title="preloadcli spec")

    schema_version: Annotated[Literal[1], BeforeValidator(_exact_int)]
    """Version of this format; 1."""
    name: str = ""
    """Free text, copied into reports."""
    robot: Robot
    springs: Springs
    actuators: Actuators
    wrench: Wrench
    task: Task
    method: Method = Method.robust
    """The algorithm: ``robust`` (the exact minimum preload, a convex program over every pose
    and actuator; default) or ``paper`` (the paper's Sec. 4, Eq. 31)."""
    objective: Objective = Objective.energy
    """For ``method: robust``: minimise the springs' elastic energy at the home pose (the paper's
    F), the largest preload, or the sum of the preloads."""
    limits: Limits = Limits()
    """Design limits beyond epsilon: a force margin and spring torque limits."""
    tolerances: Tolerances = Tolerances()
    """Manufacturing tolerances the certified verdict and design must hold for."""
    analysis: Analysis = Analysis()
    design: Design | None = None
    """Optional design to check with ``preload check``."""
    sweep: Sweep | None = None
    """Optional design-space sweep for ``preload sweep`` (the other commands leave it aside)."""
    gravity: Annotated[tuple[Acceleration, Acceleration], _list_of(2)] | None = OMITTED_WHEN_NONE
    """Optional gravity in the robot's plane, base frame [m/s^2] (a vertical robot:
    [0, -9.81 m/s^2]); it loads the actuators through the bodies' masses."""

    @field_validator("sweep")
    @classmethod
    def _sweep_fits_the_spec(cls, sweep: Sweep | None, info: ValidationInfo) -> Sweep | None:
        """Every key of ``sweep.vary`` names a value of this spec, and its values fit it."""
        if sweep is None:
            return None
        from ..errors import SpecError
        from .parameters import parse_values

        for key, values in sweep.vary.items():
            try:
                parse_values(info.data, key, values, model=cls)
            except SpecError as error:
                raise ValueError(f"vary: {error}") from None
        return sweep

    @field_validator("springs")
    @classmethod
    def _springs_fit_the_robot(cls, springs: Springs, info: ValidationInfo) -> Springs:
        architecture = _architecture_model(info)
        if architecture is not None and springs.location not in architecture.spring_locations:
            raise ValueError(
                f"location {springs.location}: a {architecture.name} has its springs at "
                f"{' or '.join(architecture.spring_locations)}"
            )
        return springs

    @field_validator("limits")
    @classmethod
    def _limits_fit_the_springs(cls, limits: Limits, info: ValidationInfo) -> Limits:
        """A fatigue factor needs a material with fatigue data."""
        springs = info.data.get("springs")
        if springs is None or limits.fatigue_safety is None or springs.size is not None:
            return limits  # a sized part is checked when the solve builds its spec
        properties = springs.part_properties()
        if properties is None:
            raise ValueError("fatigue_safety: applies to a real spring part (springs.kind)")
        for i, part in enumerate(properties):
            if part.endurance is None or part.tensile_strength is None:
                which = f" of spring {i + 1}" if springs.per_spring else ""
                raise ValueError(
                    f"fatigue_safety: the spring material{which} needs fatigue_strength and "
                    "tensile_strength for Goodman's line"
                )
        return limits

    @field_validator("tolerances")
    @classmethod
    def _tolerances_fit_the_robot(cls, tolerances: Tolerances, info: ValidationInfo) -> Tolerances:
        robot = info.data.get("robot")
        if robot is None:
            return tolerances
        given = [name for name, value in tolerances.robot if value is not None]
        shorthand = robot.architecture in SHORTHANDS and robot.legs is None
        allowed = (SHORTHAND_TOLERANCES if shorthand else ()) + tolerated(
            ARCHITECTURES[robot.architecture]
        )
        for name in given:
            if name not in allowed:
                raise ValueError(
                    f"robot.{name}: a {robot.architecture} "
                    f"{'given by its shorthand ' if shorthand else ''}has no "
                    f"such dimension to tolerance; allowed: {', '.join(allowed)}"
                )
        return tolerances

    @field_validator("actuators", "limits")
    @classmethod
    def _efforts_fit_the_actuators(
        cls, section: Actuators | Limits, info: ValidationInfo
    ) -> Actuators | Limits:
        """A prismatic actuator's quantities are forces, a revolute one's moments."""
        architecture = _architecture_model(info)
        if architecture is None:
            return section
        revolute = architecture.actuator == "revolute"
        expected = {
            "force": "moment",
            "linear_stiffness": "torsional_stiffness",
            "mass": "inertia",
        }
        if not revolute:
            expected = {value: key for key, value in expected.items()}
        if isinstance(section, Actuators):
            fields = [
                ("epsilon", (section.epsilon,)),
                ("stiffness", section.stiffness or ()),
                ("moving_mass", section.moving_mass or ()),
            ]
        else:
            fields = [("margin", (section.margin,))]
        for name, values in fields:
            for value in values:
                given = getattr(value, "dimension", None)
                if given in expected:
                    kind = "revolute" if revolute else "linear"
                    raise ValueError(
                        f"{name} must be {_DIMENSION_WORDS[expected[given]]} for the "
                        f"{architecture.name}'s {kind} actuators, got {_DIMENSION_WORDS[given]}"
                    )
        return section


def _architecture_model(info: ValidationInfo) -> Any:
    """The core architecture of the already validated ``robot`` (None if it failed)."""
    from preloadcli.core.architectures import ARCHITECTURES

    robot = info.data.get("robot")
    return None if robot is None else ARCHITECTURES[robot.architecture]


#: How messages name the dimensions of actuator quantities.
_DIMENSION_WORDS = {
    "force": "a force [N]",
    "moment": "a moment [N m]",
    "linear_stiffness": "a linear stiffness [N/m]",
    "torsional_stiffness": "a torsional stiffness [N m/rad]",
    "mass": "a mass [kg]",
    "inertia": "a moment of inertia [kg m^2]",
}
