"""Pydantic models of a spec (``schema_version: 1``), the contract of design/interface.md.

Every model forbids unknown keys and is frozen. Quantities are accepted as SI numbers or strings
with a unit (see :mod:`preloadcli.spec.units`) and are SI floats after validation: lengths [m],
angles [rad], forces [N], moments [N m], stiffnesses [N m/rad] and [N/m]. Fixed-length vectors are
tuples. Integer fields refuse floats and booleans; no field takes NaN or infinity.

Groups of which exactly one must be given (``wrench.norm_bound`` / ``wrench.reference``,
``task.path`` / ``task.workspace``, the kinds of path and of workspace region, ``design.preloads``
/ ``design.assembly_angles``) are optional fields checked by a model validator, so that new kinds
can be added as new optional fields without breaking existing specs.

The models are split by section: :mod:`.fields` (field types and the base model), :mod:`.robots`,
:mod:`.parts` (springs, actuators, wrench), :mod:`.task`; this module holds the rest and the
:class:`Spec`, and exports them all.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import (
    BeforeValidator,
    ConfigDict,
    Field,
    PlainValidator,
    StrictFloat,
    StrictInt,
    ValidationInfo,
    ValidatorFunctionWrapHandler,
    WithJsonSchema,
    create_model,
    field_validator,
    model_validator,
)

from preloadcli.core.architecture import Architecture
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.vocabulary import DesignObjective, Method, Objective, PsiMode

from .fields import (
    MAX_COUNT,
    OMITTED_WHEN_NONE,
    SHAPE,
    Acceleration,
    Angle3,
    Angles,
    Effort,
    Moment3,
    Moments,
    Number,
    Pose,
    Shape,
    SpecModel,
    exact_int,
    exactly_one,
    list_of,
    modelled_dynamics,
)
from .parts import (
    Actuators,
    HelicalPart,
    LeafPart,
    NotchPart,
    SpringMaterial,
    Springs,
    SpringSize,
    Wrench,
)
from .robots import (
    DEFAULT_ARCHITECTURE,
    LEG_MODELS,
    ROBOT_MODELS,
    PrrRobot,
    Robot,
    architecture_of,
)
from .task import (
    TAGGED_UNIONS,
    Circle,
    Disk,
    OrientationRange,
    Path,
    Polygon,
    Polyline,
    Rectangle,
    Segment,
    Spiral,
    Task,
    Timing,
    Workspace,
    polygon_area,
    polygon_signed_area,
)
from .text import describe
from .units import (
    Angle,
    PositiveLength,
    parse_bytes,
)

__all__ = [
    "Timing",
    "polygon_area",
    "polygon_signed_area",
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


class Certify(SpecModel):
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


class _RobotTolerancesBase(SpecModel):
    """Manufacturing tolerances of the robot, +- half-widths, each leg independently.

    The shorthand's keys apply to the paper's symmetric 3-PRR given by its shorthand; the
    others to the legs of any architecture that has the dimension.
    """


def tolerated(architecture: Architecture) -> tuple[str, ...]:
    """The dimensions of a leg of ``architecture`` that ``tolerances.robot`` can tolerance."""
    return tuple(field.name for field in architecture.tolerance_fields())


def _robot_tolerances() -> type[SpecModel]:
    """The model of ``tolerances.robot``: the shorthands' tolerances, then every leg dimension
    of any architecture that has a tolerance (its type: a length, an angle for an angle)."""
    fields: dict[str, Any] = {}
    for architecture in ARCHITECTURES.values():
        shorthand = architecture.shorthand
        for field in shorthand.tolerances if shorthand is not None else ():
            fields.setdefault(
                field.name, (PositiveLength | None, Field(None, description=field.tolerance))
            )
    for architecture in ARCHITECTURES.values():
        for field in architecture.tolerance_fields():
            if field.name not in fields:
                kind = Angle if field.dimension == "angle" else PositiveLength
                fields[field.name] = (kind | None, Field(None, description=field.tolerance))
    return create_model(
        "RobotTolerances",
        __base__=_RobotTolerancesBase,
        __doc__=_RobotTolerancesBase.__doc__,
        __module__=__name__,
        **fields,
    )


class _ShorthandTolerances(_RobotTolerancesBase):
    """What the type checker knows of ``tolerances.robot`` (the model is built at import)."""

    base_radius: float | None = None
    platform_radius: float | None = None
    leg_length: float | None = None


if TYPE_CHECKING:
    RobotTolerances = _ShorthandTolerances
else:
    RobotTolerances = _robot_tolerances()


class SpringTolerances(SpecModel):
    """Manufacturing tolerances of the springs, each spring independently."""

    stiffness: Fraction | None = None
    """Relative half-width of each spring's rate: 0.1 or "10 %" [-]."""
    assembly_angle: Angle | None = None
    """Half-width of each spring's assembly (wind-up) angle [rad]; a spring's actual preload is
    its actual rate times its actual assembly angle."""


class Tolerances(SpecModel):
    """Manufacturing tolerances: ``check --certify`` proves the verdict for every robot within
    them; ``check --tolerance-samples N`` draws N of them."""

    robot: RobotTolerances = RobotTolerances()
    springs: SpringTolerances = SpringTolerances()


class Analysis(SpecModel):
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


class Design(SpecModel):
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
        exactly_one(self, self._KINDS, "design.")
        return self


class Limits(SpecModel):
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


class Sweep(SpecModel):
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


class Spec(SpecModel):
    """A preloadcli spec, schema_version 1."""

    model_config = ConfigDict(title="preloadcli spec")

    schema_version: Annotated[Literal[1], BeforeValidator(exact_int)]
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
    gravity: Annotated[tuple[Acceleration, Acceleration], list_of(2)] | None = OMITTED_WHEN_NONE
    """Optional gravity in the robot's plane, base frame [m/s^2] (a vertical robot:
    [0, -9.81 m/s^2]); it loads the actuators through the bodies' masses."""

    @model_validator(mode="wrap")
    @classmethod
    def _sized_by_the_robot(cls, value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        """Its sections validated with the robot's :class:`~preloadcli.spec.fields.Shape`: a
        value per leg and per spring, and a pose and a wrench with or without orientation."""
        token = SHAPE.set(shape_of(value))
        try:
            return handler(value)
        finally:
            SHAPE.reset(token)

    @field_validator("robot", "actuators", "task", "gravity")
    @classmethod
    def _dynamics_modelled(cls, value: Any, info: ValidationInfo) -> Any:
        """The dynamics keys (``robot.platform``, ``robot.links``, ``actuators.moving_mass``,
        ``gravity``, ``task.path.timing``, ``task.motion``) only for a robot whose dynamics
        are modelled."""
        if info.field_name == "gravity":
            return modelled_dynamics(value, "the gravity")
        path = getattr(value, "path", None)
        keys = {
            "robot": (("platform", getattr(value, "platform", None)),
                      ("links", getattr(value, "links", None))),
            "actuators": (("moving_mass", getattr(value, "moving_mass", None)),),
            "task": (("motion", getattr(value, "motion", None)),
                     ("path.timing", getattr(path, "timing", None))),
        }[str(info.field_name)]  # fmt: skip
        for key, given in keys:
            modelled_dynamics(given, key)
        return value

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
        architecture = ARCHITECTURES[robot.architecture]
        shorthand = architecture.shorthand is not None and robot.legs is None
        own = (
            tuple(field.name for field in architecture.shorthand.tolerances)
            if shorthand and architecture.shorthand is not None
            else ()
        )
        allowed = own + tolerated(architecture)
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


def shape_of(value: Any) -> Shape:
    """The :class:`~preloadcli.spec.fields.Shape` of a spec (a mapping or a model) by its
    robot's architecture and its springs' location; the 3-DOF one where they are not known."""
    robot: Any
    springs: Any
    if isinstance(value, Spec):
        robot, springs = value.robot, value.springs
    elif isinstance(value, dict):
        robot, springs = value.get("robot"), value.get("springs")
    else:
        return Shape()
    architecture = ARCHITECTURES.get(architecture_of(robot if robot is not None else {}))
    if architecture is None:
        return Shape()
    location = (
        springs.get("location", "platform")
        if isinstance(springs, dict)
        else getattr(springs, "location", "platform")
    )
    springs_at = location if isinstance(location, str) else "platform"
    return Shape(
        legs=architecture.dof,
        springs=architecture.spring_count(springs_at),
        oriented=architecture.oriented,
        name=architecture.name,
        dynamics=architecture.dynamics,
    )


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


def __getattr__(name: str) -> object:
    """Each architecture's leg and robot model by its class name (``PrrLeg``, ``RrrRobot``)."""
    from .robots import model_named

    return model_named(name)
