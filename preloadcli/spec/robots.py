"""The robot as a spec gives it: each architecture's leg and robot models, derived from the
architectures' registry (:data:`preloadcli.core.architectures.ARCHITECTURES`), and the paper's
shorthand."""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal, Union

from pydantic import (
    AfterValidator,
    Discriminator,
    Field,
    Tag,
    ValidationInfo,
    create_model,
    field_validator,
)

from preloadcli.core.architecture import Architecture
from preloadcli.core.architectures import ARCHITECTURES, PRR
from preloadcli.vocabulary import either

from .fields import (
    OMITTED_WHEN_NONE,
    Body,
    LengthRange,
    Modes,
    Point,
    Sign,
    SpecModel,
    is_none,
    list_of,
    tuple_of,
)
from .units import (
    Angle,
    PositiveLength,
)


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


def _links_field(architecture: Architecture, description: str) -> tuple[Any, Any]:
    """The optional ``links`` field: one body per moving link of ``architecture``'s legs."""
    count = Annotated[
        tuple[Body, ...] | None,
        AfterValidator(lambda links: _links_of(architecture, links)),
    ]
    return count, Field(default=None, exclude_if=is_none, description=description)


def _ordered_pair(value: tuple[float, float] | None) -> tuple[float, float] | None:
    if value is not None and not value[0] < value[1]:
        raise ValueError(f"must be [min, max] with min < max, got [{value[0]:g}, {value[1]:g}]")
    return value


#: The spec's type of each :data:`~preloadcli.core.architecture.LegDimension`.
_LEG_TYPES: dict[str, Any] = {
    "point": Point,
    "length": PositiveLength,
    "angle": Angle,
    "sign": Sign,
    "position_range": Annotated[LengthRange, AfterValidator(_ordered_pair)] | None,
    "length_range": Annotated[
        tuple[PositiveLength, PositiveLength], list_of(2), AfterValidator(_ordered_pair)
    ]
    | None,
}


class _LegModel(SpecModel):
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


class _LegsRobot(SpecModel):
    """A robot by its legs (each architecture's model sets the first two fields' types)."""

    architecture: str
    """The architecture."""
    legs: tuple[Any, ...]
    """The legs, one per degree of freedom."""
    platform: Body | None = OMITTED_WHEN_NONE
    """Optional mass properties of the platform (its frame the pose's); massless when absent."""

    def expanded(self) -> Any:
        """The robot by its legs (it is already)."""
        return self


def _links_after(architecture: Architecture) -> str:
    """The leg field the ``links`` field follows: the anchor (the last of the leg's points),
    or the last point where the leg has no anchor (its legs meet at the end effector)."""
    points = [field.name for field in architecture.leg_fields if field.dimension == "point"]
    return "anchor" if "anchor" in points else points[-1]


def _leg_model(architecture: Architecture) -> type[_LegModel]:
    """The spec's model of a leg of ``architecture``, from its ``leg_fields``: the moving links'
    mass properties (``links``) follow its points."""
    fields: dict[str, Any] = {}
    for field in architecture.leg_fields:
        required = field.default is None and not field.dimension.endswith("_range")
        default = ... if required else field.default
        fields[field.name] = (_LEG_TYPES[field.dimension], Field(default, description=field.doc))
        if field.name == _links_after(architecture):
            fields["links"] = _links_field(
                architecture,
                "Optional mass properties of the leg's moving links, base to platform "
                f"({', '.join(architecture.link_names)}); massless when absent.",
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
    count = architecture.dof
    legs: Any = Annotated[tuple_of(leg, count), list_of(count)]
    return create_model(
        name,
        __base__=_LegsRobot,
        __doc__=architecture.robot_doc,
        __module__=__name__,
        architecture=(
            kind,
            Field(architecture.name if default else ..., description="The architecture."),
        ),
        legs=(legs, Field(description=f"The {_NUMBERS[count]} legs.")),
    )


#: How descriptions say a number of legs.
_NUMBERS = {2: "two", 3: "three"}


#: Each spec leg model's architecture.
_ARCHITECTURE_OF: dict[type, Architecture] = {}


#: The spec's leg model of every architecture, by its name.
LEG_MODELS: dict[str, type[_LegModel]] = {
    name: _leg_model(architecture) for name, architecture in ARCHITECTURES.items()
}


class _ShorthandRobot(SpecModel):
    """A robot by its architecture's shorthand (each architecture's model sets the fields)."""

    architecture: str

    #: The shorthand has no ``legs``; :meth:`expanded` writes them out.
    legs: ClassVar[None] = None

    def expanded(self) -> _LegsRobot:
        """The robot with its shorthand written out as three legs (conventions.md).

        Made once per robot (the model is frozen): a solve or a check asks for it many times,
        and each expansion validates three leg models."""
        key = id(self)
        known = _EXPANSIONS.get(key)
        if known is not None and known[0]() is self:
            return known[1]
        robot = self._expand()
        _EXPANSIONS[key] = (weakref.ref(self, _forget(key)), robot)
        return robot

    def _expand(self) -> _LegsRobot:
        architecture = _ARCHITECTURE_OF[type(self)]
        assert architecture.shorthand is not None
        values = dict(self)
        legs = architecture.shorthand.legs(values)
        extra = {  # a range given once for all legs
            field.name: values[field.name]
            for field in architecture.shorthand.fields
            if field.dimension.endswith("_range")
        }
        leg_model: Any = LEG_MODELS[architecture.name]
        robot_model: Any = ROBOT_MODELS[architecture.name]
        return robot_model(
            architecture=architecture.name,
            legs=tuple(
                leg_model(**_spec_values(architecture, leg), **extra, links=self.links)  # type: ignore[attr-defined]
                for leg in legs
            ),
            platform=self.platform,  # type: ignore[attr-defined]
        )


#: Each shorthand robot's expansion by the robot's identity, dropped with the robot.
_EXPANSIONS: dict[int, tuple[weakref.ref[_ShorthandRobot], _LegsRobot]] = {}


def _forget(key: int) -> Callable[[weakref.ref[_ShorthandRobot]], None]:
    """The callback that drops the expansion of the robot of identity ``key`` as it is freed."""

    def forget(_: weakref.ref[_ShorthandRobot]) -> None:
        _EXPANSIONS.pop(key, None)

    return forget


def _spec_values(architecture: Architecture, leg: Any) -> dict[str, Any]:
    """A core leg's fields as its spec model states them (points as pairs)."""
    values: dict[str, Any] = {}
    for field in architecture.leg_fields:
        if field.dimension == "point":
            values[field.name] = tuple(getattr(leg, name) for name in field.core_fields)
        elif field.core_fields:
            values[field.name] = getattr(leg, field.name)
    return values


def _shorthand_model(architecture: Architecture, default: bool) -> type[_ShorthandRobot]:
    """The spec's model of a robot of ``architecture`` by its shorthand: the shorthand's
    dimensions, a working mode per leg, the legs' ranges once for all, mass properties."""
    shorthand = architecture.shorthand
    assert shorthand is not None
    leg_fields = {field.name: field for field in architecture.leg_fields}
    kind: Any = Literal[architecture.name]
    fields: dict[str, Any] = {
        "architecture": (
            kind,
            Field(
                architecture.name if default else ...,
                description="The architecture: "
                + either(
                    tuple(f"{n} (default)" if i == 0 else n for i, n in enumerate(ARCHITECTURES))
                )
                + ".",
            ),
        )
    }
    for field in shorthand.fields:
        if field.dimension == "length":
            fields[field.name] = (PositiveLength, Field(description=field.doc))
    mode = leg_fields["working_mode"]
    fields["working_mode"] = (
        Modes,
        Field(
            (mode.default,) * 3,
            description="Inverse-kinematics branch per leg (design/conventions.md).",
        ),
    )
    for field in shorthand.fields:
        if field.dimension.endswith("_range"):
            fields[field.name] = (_LEG_TYPES[field.dimension], Field(None, description=field.doc))
    fields["platform"] = (
        Body | None,
        Field(
            default=None,
            exclude_if=is_none,
            description="Optional mass properties of the platform (its frame the pose's); "
            "massless when absent.",
        ),
    )
    fields["links"] = _links_field(
        architecture,
        "Optional mass properties of each leg's moving links "
        f"({', '.join(architecture.link_names)}), the same for all.",
    )

    def check(cls: Any, value: Any, info: ValidationInfo) -> Any:
        name = info.field_name or ""
        found = shorthand.check({**info.data, name: value})
        if found is not None and found[0] == name:
            raise ValueError(found[1])
        return value

    names = [field.name for field in shorthand.fields if field.dimension == "length"]
    model = create_model(
        f"{architecture.model_name}Robot",
        __base__=_ShorthandRobot,
        __doc__=shorthand.doc,
        __module__=__name__,
        __validators__={"_shorthand_check": field_validator(*names)(check)},
        **fields,
    )
    _ARCHITECTURE_OF[model] = architecture
    return model


#: The architecture of a spec that names none.
DEFAULT_ARCHITECTURE = next(iter(ARCHITECTURES))


#: The robots a spec can give by a shorthand instead of by legs, by architecture.
SHORTHANDS: dict[str, type[_ShorthandRobot]] = {
    name: _shorthand_model(architecture, name == DEFAULT_ARCHITECTURE)
    for name, architecture in ARCHITECTURES.items()
    if architecture.shorthand is not None
}
#: The paper's 3-PRR by its shorthand.
PrrRobot = SHORTHANDS[PRR.name]


#: The spec's model of every architecture's robot by legs, by its name.
ROBOT_MODELS: dict[str, type[_LegsRobot]] = {
    name: _legs_robot_model(
        architecture,
        f"{architecture.model_name}{'Legs' * (name in SHORTHANDS)}Robot",
        name == DEFAULT_ARCHITECTURE,
    )
    for name, architecture in ARCHITECTURES.items()
}


def model_named(name: str) -> type[SpecModel]:
    """The spec model of a robot or leg by its class name (``PrrLeg``, ``RrrRobot``, ...), as
    :mod:`preloadcli.spec` exported them before the registry built them."""
    models: list[type[SpecModel]] = [*LEG_MODELS.values(), *ROBOT_MODELS.values()]
    models += SHORTHANDS.values()
    for model in models:
        if model.__name__ == name:
            return model
    raise AttributeError(name)


def architecture_of(value: Any) -> str:
    """The robot's architecture (default :data:`DEFAULT_ARCHITECTURE`), from a mapping or a
    model."""
    if isinstance(value, dict):
        architecture = value.get("architecture", DEFAULT_ARCHITECTURE)
        return architecture if isinstance(architecture, str) else repr(architecture)
    return str(getattr(value, "architecture", DEFAULT_ARCHITECTURE))


def _robot_form(value: Any) -> str:
    """Which robot model validates ``value`` (its tag): by architecture; one that has a
    shorthand by shorthand or (tag ``"<name> legs"``) by legs."""
    architecture = architecture_of(value)
    if architecture in SHORTHANDS:
        legs = value.get("legs") if isinstance(value, dict) else getattr(value, "legs", None)
        return f"{architecture} legs" if legs is not None else architecture
    return architecture


#: Every form of robot a spec can give, by its tag (a shorthand before its robot by legs).
ROBOT_FORMS: dict[str, Any] = {}


for _name, _model in ROBOT_MODELS.items():
    if _name in SHORTHANDS:
        ROBOT_FORMS[_name] = SHORTHANDS[_name]
    ROBOT_FORMS[f"{_name} legs" if _name in SHORTHANDS else _name] = _model


if TYPE_CHECKING:
    Robot = _ShorthandRobot | _LegsRobot
else:
    Robot = Annotated[
        Union[tuple(Annotated[model, Tag(tag)] for tag, model in ROBOT_FORMS.items())],  # noqa: UP007
        Discriminator(
            _robot_form,
            custom_error_type="architecture",
            custom_error_message="robot.architecture must be " + either(tuple(ARCHITECTURES)),
        ),
    ]
"""The robot, by ``architecture`` (default :data:`DEFAULT_ARCHITECTURE`); one with a shorthand
by it or by legs."""
