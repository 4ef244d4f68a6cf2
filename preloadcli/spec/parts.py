"""The springs (ideal or real parts, their materials and sizing), the actuators and the wrench."""

from __future__ import annotations

import difflib
import math
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    Field,
    StrictInt,
    ValidationError,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from preloadcli.core import springs as spring_parts
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.vocabulary import SpringKind

from .fields import (
    OMITTED_WHEN_NONE,
    ActuatorStiffness3,
    Effort,
    MovingMass3,
    Number,
    SpecModel,
    TorsionalStiffness3,
    WrenchVector,
    current_shape,
    exactly_one,
)
from .units import (
    MAX_MAGNITUDE,
    Force,
    Length,
    Moment,
    PositiveLength,
    Stress,
)


class SpringMaterial(SpecModel):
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


class HelicalPart(SpecModel):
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


class LeafPart(SpecModel):
    """A blade (leaf) flexure bent by the joint's moment."""

    length: PositiveLength
    """Free length L [m]."""
    thickness: PositiveLength
    """Thickness t [m] (in the plane of bending)."""
    width: PositiveLength
    """Width b [m]."""


class NotchPart(SpecModel):
    """A right circular notch hinge."""

    radius: PositiveLength
    """Notch radius R [m]."""
    thickness: PositiveLength
    """Least thickness t [m]."""
    width: PositiveLength
    """Width b [m]."""


_PARTS: dict[str, type[SpecModel]] = {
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


class SpringSize(SpecModel):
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


#: Every spring location of the registry's architectures, in their order.
_LOCATIONS = tuple(
    dict.fromkeys(place for arch in ARCHITECTURES.values() for place in arch.spring_locations)
)
SpringLocation = Literal[_LOCATIONS]  # type: ignore[valid-type]
_LOCATION_DOC = (
    "Which passive joints carry the springs (``platform``: the angle of each leg's last link "
    "seen from its platform joint): "
    + "; ".join(
        f"a {arch.name}: {' or '.join(arch.spring_locations)}" for arch in ARCHITECTURES.values()
    )
    + "."
)


class Springs(SpecModel):
    """The torsional springs at the passive joints."""

    stiffness: TorsionalStiffness3 | None = None  # a real part: filled by the validator
    """Torsional stiffness [N m/rad], one value for all three springs or one per spring; for a
    real part (``kind`` other than ideal) its rate, computed from the part when not given."""
    location: SpringLocation = Field("platform", description=_LOCATION_DOC)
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
        count = current_shape().springs
        for name in ("material", "part"):
            value = getattr(self, name)
            if isinstance(value, list) and len(value) != count:
                raise ValueError(
                    f"{name}: one {name} for all springs, or a list of exactly {count} (one "
                    f"per spring); got a list of {len(value)}"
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
        count = len(self.stiffness) if self.stiffness is not None else current_shape().springs
        materials = (
            [(f"material[{i}]", m) for i, m in enumerate(self.material)]
            if isinstance(self.material, list)
            else [("material", self.material)] * count
        )
        parts = (
            [(f"part[{i}]", d) for i, d in enumerate(self.part)]
            if isinstance(self.part, list)
            else [("part", self.part)] * count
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


class Actuators(SpecModel):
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


class Wrench(SpecModel):
    """The admissible set of external wrenches ``[fx, fy, mz]`` the environment applies."""

    # Kinds of admissible set; exactly one is given (force_bound goes with moment_bound).
    norm_bound: Annotated[Number, Field(ge=0)] | None = None
    """Bound on the Euclidean norm of [fx, fy, mz] in SI (mixed units N and N m)."""
    reference: WrenchVector | None = None
    """A wrench whose Euclidean norm is the bound (as in the paper) [N, N, N m]."""
    force_bound: Force | None = None
    """Bound on the force magnitude ||(fx, fy)|| [N]; needs moment_bound (alone for a robot
    without orientation, whose wrench is a force)."""
    moment_bound: Moment | None = None
    """Bound on the moment |mz| [N m], with force_bound (not for a robot without
    orientation)."""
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

    @field_validator("moment_bound")
    @classmethod
    def _a_moment_needs_an_orientation(cls, value: float | None) -> float | None:
        shape = current_shape()
        if value is not None and not shape.oriented:
            raise ValueError(
                f"a {shape.name}'s end effector is a point: its wrench is a force [fx, fy], no "
                "moment"
            )
        return value

    @model_validator(mode="after")
    def _one_kind(self) -> Wrench:
        shape = current_shape()
        if not shape.oriented:
            if "offset" not in self.model_fields_set:
                object.__setattr__(self, "offset", (0.0, 0.0))
        kind = exactly_one(self, self._KINDS, "wrench.")
        if self.norm_bound is not None and self.norm_bound > MAX_MAGNITUDE:
            raise ValueError(
                f"wrench.norm_bound must be <= {MAX_MAGNITUDE:g}, got {self.norm_bound:g}"
            )
        if shape.oriented and (kind == "force_bound") != (self.moment_bound is not None):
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
        kind = exactly_one(self, self._KINDS, "wrench.")
        return "norm_bound" if kind == "reference" else kind

    @property
    def bound(self) -> float:
        """Bound on ``||[fx, fy, mz]||`` in SI [N / N m]: norm_bound, or the reference's norm."""
        if self.norm_bound is not None:
            return self.norm_bound
        if self.reference is not None:
            return math.hypot(*self.reference)
        raise ValueError("wrench has neither norm_bound nor reference")
