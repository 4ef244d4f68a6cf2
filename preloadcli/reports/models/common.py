"""The parts every report shares: the base model, the number types, the design's margins, limits,
spring parts and certificate, and the fields a report of one spec starts and ends with."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal, TypeVar, get_args

import numpy as np
from pydantic import (
    AliasChoices,
    AliasPath,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
)

from preloadcli import __version__
from preloadcli.spec import Spec
from preloadcli.spec.docstrings import describe_fields

#: Version of the report formats; bumped when a field is renamed, dropped or changes meaning.
REPORT_SCHEMA_VERSION = 1

Vector3 = Annotated[tuple[float, ...], Field(min_length=1, max_length=3)]
"""One number per actuator or spring (1, 2, 3: a robot of two degrees of freedom has two
actuators and one or two springs)."""
Pose = Annotated[tuple[float, ...], Field(min_length=2, max_length=3)]
"""A platform pose ``[x, y, theta]`` [m, m, rad] (``[x, y]`` [m] without orientation)."""
WrenchVector = Annotated[tuple[float, ...], Field(min_length=2, max_length=3)]
"""A wrench ``[fx, fy, mz]`` [N, N, N m] (a force ``[fx, fy]`` [N] without orientation)."""


def _finite(value: object) -> object:
    """A non-finite number (inf: unbounded, NaN: a singular pose) is null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _lists(value: object) -> object:
    """A numpy array as nested lists of Python numbers (at once, not element by element), its
    non-finite values null; anything else as it is."""
    if not isinstance(value, np.ndarray):
        return value
    if value.dtype.kind in "biu":
        return value.tolist()
    array = np.asarray(value, dtype=np.float64)
    if np.all(np.isfinite(array)):
        return array.tolist()
    cells = array.astype(object)
    cells[~np.isfinite(array)] = None
    return cells.tolist()


def read(*path: str) -> Any:
    """A field read from the result's attribute ``path[0]`` (its attribute ``path[1]``, ...)."""
    return Field(validation_alias=path[0] if len(path) == 1 else AliasPath(*path))


ARRAYS = BeforeValidator(_lists)
"""Marks a per-pose list field: a numpy array is converted to lists at once."""
Real = Annotated[float | None, BeforeValidator(_finite)]
"""A number, or null where it is not finite (a singular pose: inf or NaN)."""
Real3 = Annotated[tuple[Real, ...], Field(min_length=1, max_length=3)]
"""One number (or null) per coordinate of the pose, actuator or spring (2 or 3)."""
Real2 = tuple[Real, Real]
Real6 = Annotated[tuple[Real, ...], Field(min_length=1, max_length=6)]
"""A row of a 6-column matrix (4 columns for a robot without orientation)."""

#: One pose, wrench or matrix row per actuator (three, or two without orientation) or spring
#: (three, or two or one without orientation).
Poses = Annotated[tuple[Pose, ...], Field(min_length=2, max_length=3)]
Wrenches = Annotated[tuple[WrenchVector, ...], Field(min_length=2, max_length=3)]
OptionalPoses = Annotated[tuple[Vector3 | None, ...], Field(min_length=1, max_length=3)]
Matrix3 = Annotated[tuple[Real3, ...], Field(min_length=1, max_length=3)]
Matrix6 = Annotated[tuple[Real6, ...], Field(min_length=1, max_length=3)]


def absent_when_none(value: object) -> bool:
    """Whether a field is None (then it is left out of the report)."""
    return value is None


class ReportModel(BaseModel):
    """Base of every report model: frozen, no unknown fields, finite numbers only."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        allow_inf_nan=False,
        json_schema_serialization_defaults_required=True,
        serialize_by_alias=True,
        validate_by_name=True,
        from_attributes=True,
        defer_build=True,
    )

    @classmethod
    def __pydantic_init_subclass__(cls, **kwargs: Any) -> None:
        """Attribute docstrings become the fields' descriptions (see
        :mod:`preloadcli.spec.docstrings`)."""
        super().__pydantic_init_subclass__(**kwargs)
        describe_fields(cls)


Model = TypeVar("Model", bound=ReportModel)


class With:
    """An object's attributes, some of them added or replaced."""

    def __init__(self, base: object, extra: dict[str, Any]) -> None:
        self._base = base
        self._extra = extra

    def __getattr__(self, name: str) -> Any:
        extra = self.__dict__["_extra"]
        return extra[name] if name in extra else getattr(self.__dict__["_base"], name)


def report_of(model: type[Model], result: object, **fields: Any) -> Model:
    """The report ``model`` of ``result``: its attributes, the report's format, version and
    command (where the model has them) and ``fields`` (which replace attributes)."""
    command = model.model_fields.get("command")
    stamp = {"schema_version": REPORT_SCHEMA_VERSION, "version": __version__}
    if command is not None:
        stamp["command"] = get_args(command.annotation)[0]
    return model.model_validate(With(result, {**stamp, **fields}))


# --- shared parts --------------------------------------------------------------------------------


class CaseMargin(ReportModel):
    """The margins of the design under one wrench of ``wrench.cases``."""

    wrench: WrenchVector
    """The case's wrench [N, N, N m]."""
    min_actuator_force: Vector3 = read("min_force")
    """Per actuator, the smallest effort at the task's sampled poses under this wrench
    [effort_unit]."""
    worst_pose: Poses
    """Per actuator, the pose of that minimum."""
    backlash_free: bool
    """Every actuator force stays at or above -epsilon under this wrench."""
    max_scale: Real
    """The largest factor s >= 0 for which s times this wrench keeps the design backlash-free
    over the task; null when unbounded (see max_scale_unbounded) or when even s = 0 fails."""
    max_scale_unbounded: bool
    """No actuator force falls along this wrench: every scale keeps the design backlash-free."""


class MotionReport(ReportModel):
    """The loads of a robot with mass (docs/dynamics.md): its motion along a timed path, every
    motion within bounds, or its weight alone; part of every effort of the report."""

    kind: Literal["timed", "bounds", "weight"]
    """timed (task.path.timing), bounds (task.motion) or weight (mass and gravity only)."""
    duration: float | None
    """A timed path's duration [s]; null otherwise."""
    scales_exist: bool
    """Some scale of the motion keeps the design backlash-free at the sampled poses (false for
    the weight, which has no scale)."""
    min_scale: float | None
    """The smallest scale that keeps the design backlash-free (see max_scale); null when
    scales_exist is false."""
    max_scale: Real
    """A timed path: the largest time scale k (the time law run k times faster: speeds times
    k, accelerations times k^2) that keeps the design backlash-free at the sampled poses;
    motion bounds: the largest factor on the acceleration bounds (the speed bounds kept).
    Every scale from min_scale to max_scale is backlash-free; null when unbounded or when
    scales_exist is false."""
    worst_time: Vector3 | None
    """A timed path: per actuator, the instant of its smallest effort (worst_pose) [s]."""
    motion_effort: Vector3
    """Per actuator, the motion's share of its smallest effort there (subtracted from the
    effort: positive loads it towards backlash) [effort_unit]."""


class BacklashEvent(ReportModel):
    """Where one actuator can fall into backlash: its lowest force, the pose and the wrench."""

    actuator: int
    """The actuator, 1-based."""
    force: float
    """Its lowest effort [effort_unit], below -epsilon."""
    below_threshold_by: float
    """How far that effort is below -epsilon [effort_unit] (> 0)."""
    pose: Pose
    """The pose where it occurs."""
    wrench: WrenchVector
    """The wrench that produces it [N, N, N m]: the worst admissible one or a case."""
    under: str
    """Which wrench: "worst admissible wrench" or "case K" (1-based, of wrench.cases)."""


class LimitsReport(ReportModel):
    """The spec's design limits at the design."""

    margin: float
    """The required margin above -epsilon, limits.margin [effort_unit]."""
    meets_margin: bool
    """min_margin >= margin (within the force tolerance)."""
    spring_torque_min: Vector3
    """Per spring, the smallest torque over the task [N m]."""
    spring_torque_max: Vector3
    """Per spring, the largest torque over the task [N m]."""
    spring_travel_deg: Vector3
    """Per spring, how far its angle moves over the task, the range its torque sweeps over
    K_S: (spring_torque_max - spring_torque_min) / K_S [deg]."""
    meets_torque_limits: bool
    """The spring torques stay within limits.min_spring_torque and limits.max_spring_torque
    (true where none is given)."""
    meets_spring_angle_limits: bool
    """Each spring's travel over the task (at the evaluated poses) within
    limits.max_spring_travel and each assembly angle's magnitude within
    limits.max_assembly_angle (true where none is given)."""
    warnings: list[str]
    """Springs wound more than one turn (travel over the task or assembly angle) where no
    limit bounds it."""
    ok: bool
    """Every limit met: meets_margin, meets_torque_limits and meets_spring_angle_limits (and
    the spring parts' limits)."""
    springs: SpringsReport | None = None
    """Real spring parts (springs.kind): the part list and its limits over the task; null for
    ideal springs."""


class SpringLimitReport(ReportModel):
    """One limit of the spring parts over the task."""

    limit: str
    """stress (static safety factor), fatigue (Goodman factor), direction (least torque in the
    winding direction [N m]) or coil_clearance (least inside-diameter clearance on the arbor
    [m])."""
    required: float
    """What the value must reach."""
    value: Vector3
    """Per spring, what is achieved."""
    margin: Vector3
    """Per spring, value - required (>= 0 where met)."""
    met: Annotated[tuple[bool, ...], Field(min_length=1, max_length=3)]
    """Per spring, whether the limit holds at the sampled poses."""
    counterexample: OptionalPoses = read("failing_poses")
    """Per spring where it fails, the task pose deciding it [m, m, rad]; null where met."""


class SpringPartReport(ReportModel):
    """One spring's part."""

    material: str
    """The bundled material's name, or "given in the spec"."""
    dimensions: dict[str, float]
    """The part's dimensions [m] (body_turns [-])."""
    rate: float
    """The part's rate, this spring's springs.stiffness [N m/rad]."""
    yield_strength: float
    """The static strength the stress is compared with [Pa]."""
    endurance: float | None
    """The fully reversed endurance limit [Pa]; null without fatigue data."""
    factor: float
    """The curvature (helical K_i) or concentration (notch K_t) factor; 1 for a leaf [-]."""
    mass: float | None
    """The part's mass [kg]; null without a density."""
    pivot_shift: float | None
    """Leaf: the tip's distance from the circle about the blade's middle at this spring's
    largest rotation [m]; null otherwise."""


class SpringsReport(ReportModel):
    """The spring parts of a design: a part list and its limits over the task. Where each
    spring has a part of its own (per_spring), material ... pivot_shift are spring 1's and
    parts gives each spring's."""

    kind: str
    """helical_torsion, leaf or notch."""
    material: str
    """The bundled material's name, or "given in the spec" (spring 1's where per_spring)."""
    dimensions: dict[str, float]
    """The part's dimensions [m] (body_turns [-]; spring 1's where per_spring)."""
    rate: float
    """The part's rate, used as springs.stiffness [N m/rad] (spring 1's where per_spring)."""
    preloads: Vector3
    """Torques at the home pose [N m]."""
    assembly_angles_deg: Vector3
    """Wind-up from the free angle at the home pose [deg]."""
    max_stress: Vector3
    """Per spring, the largest stress over the task (preload plus travel) [Pa]."""
    yield_strength: float
    """The static strength the stress is compared with [Pa]."""
    endurance: float | None
    """The fully reversed endurance limit [Pa]; null without fatigue data."""
    factor: float
    """The curvature (helical K_i) or concentration (notch K_t) factor; 1 for a leaf [-]."""
    max_turns: Vector3
    """Per spring, the largest wind-up from the free angle over the task [turns]."""
    mass: float | None
    """One part's mass [kg]; null without a density."""
    pivot_shift: float | None
    """Leaf: the tip's distance from the circle about the blade's middle at the largest
    rotation [m]; null otherwise."""
    limits: list[SpringLimitReport]
    """Each limit with its verdict."""
    ok: bool
    """Every limit met by every spring."""
    per_spring: bool = False
    """Each spring has a part or material of its own (springs.part or springs.material a list
    of three)."""
    parts: list[SpringPartReport] = []
    """Each spring's part (springs 1, 2, 3)."""


class ManufacturedDimension(ReportModel):
    """One dimension of a counterexample's manufactured robot that differs from nominal."""

    name: str
    """Which (legs and springs numbered from 1): "leg 2 length", "spring 1 stiffness",
    "spring 3 assembly angle"."""
    nominal: float
    """The nominal value [m, rad or N m/rad; an assembly angle's error: 0 rad]."""
    manufactured: float
    """The manufactured value [same unit]."""
    text: str
    """In the user's units: "leg 2 length 50.050 mm (+0.050 mm)", "spring 1 stiffness
    0.9 N m/rad (-10.00 %)", "spring 3 assembly angle +0.500 deg"."""


class Counterexample(ReportModel):
    """A real pose (of a real robot within tolerance) where an effort falls below the threshold,
    by ordinary floating point."""

    pose: Pose = read("found", "pose")
    """The pose [m, m, rad]."""
    actuator: int = read("found", "actuator")
    """The actuator in backlash (1-based)."""
    force: float = read("found", "force")
    """Its effort there [effort_unit]: below -epsilon + limits.margin."""
    wrench: WrenchVector = read("found", "wrench")
    """The admissible wrench (or listed case) that gives it [N, N, N m]."""
    case: int | None = read("found", "case")
    """The listed case (0-based) of wrench.cases, or null for the admissible set."""
    tolerances: dict[str, float]
    """The manufactured robot: each toleranced parameter's offset as a fraction of its
    half-width, in [-1, 1] (empty without tolerances; legs and springs numbered from 1)."""
    kind: Literal["effort", "spring_torque", "stroke"] = Field(
        default="effort", validation_alias=AliasChoices(AliasPath("found", "kind"), "kind")
    )
    """What fails there: effort (backlash: actuator and force as above), spring_torque (the
    spring numbered by actuator leaves its torque limit; force is its torque [N m]) or stroke
    (the actuator's coordinate, in force [m or rad], leaves its stroke)."""
    limit: float | None = None
    """For spring_torque and stroke: the limit it leaves (SI); null for backlash."""
    where: str = ""
    """Where it lies against the task's samples and for which robot, in words: "at path sample
    37 of 360 (...), for the manufactured robot (a tolerance corner) leg 1 length 50.050 mm
    (+0.050 mm)", or "between path samples 12 and 13 of 360, for the nominal robot"."""
    at_sample: int | None = None
    """The task sample it is at (1-based), or null when it lies between samples (at a sample,
    the sampled check of the nominal robot passed: the cause is the manufactured robot)."""
    manufactured: list[ManufacturedDimension] = []
    """The manufactured robot's dimensions that differ from nominal (empty: the nominal robot)."""


#: How the certifier's exhausted budgets are raised, by the name of their setting.
BUDGET_SETTINGS = {
    "max_boxes": "analysis.certify.max_boxes (or --max-boxes)",
    "time_limit": "analysis.certify.time_limit (or --time-limit)",
    "min_width": "analysis.certify.min_width",
    "max_memory": "analysis.certify.max_memory (or --max-memory)",
}


def _budget_text(value: Any) -> Any:
    """A budget's name (``max_boxes``) as the setting that raises it."""
    return BUDGET_SETTINGS.get(value, value) if isinstance(value, str) else value


def _advice_text(value: Any) -> Any:
    """What would decide an unproven box
    (:class:`~preloadcli.analysis.certification.BoxAdvice`), in words."""
    if isinstance(value, str):
        return value
    advice: list[str] = []
    if value.interrupted:
        advice.append("the run was interrupted: run it again to finish")
    if value.unevaluated:
        advice.append("the budget ran out before this box was evaluated")
    if value.thin_margin is not None:
        sampled, threshold = value.thin_margin
        advice.append(
            f"the design has almost no margin there (least effort {sampled:.6g} against "
            f"the threshold {threshold:g}): more preload (limits.margin) would decide it"
        )
    if value.tighter is not None:
        advice.append(
            f"a tighter {value.tighter} would narrow the enclosure most (it causes most of its "
            "width)"
        )
    if value.stalled:
        advice.append(
            "a larger budget may not help: the lowest bound did not move over the last half "
            "of the run (a guess from the run so far, not a proof)"
        )
    elif value.budget is not None:
        advice.append(f"a larger {BUDGET_SETTINGS[value.budget]} would split it further")
    return "; ".join(advice) or "a larger budget would split it further"


class UndecidedBoxReport(ReportModel):
    """The unproven box of the lowest certified bound, and what would decide it."""

    pose_min: Pose
    """The low corner of its poses' range [m, m, rad]."""
    pose_max: Pose
    """The high corner of its poses' range [m, m, rad]."""
    tolerances: dict[str, tuple[float, float]]
    """Each toleranced parameter's range over it, as fractions of its half-width."""
    bound: Real = read("box", "bound")
    """The certified lower bound of the least effort over it [effort_unit]; null: never
    evaluated (the budget ran out first)."""
    actuator: int = read("box", "actuator")
    """The actuator of that bound (1-based)."""
    sampled: Real = read("box", "sampled")
    """The least effort by ordinary evaluation at its centre [effort_unit]."""
    widest: str | None
    """The parameter causing the largest share of the enclosure's width there ("task" for the
    pose, else a tolerance's name): what splitting further or a tighter tolerance narrows."""
    advice: Annotated[str, BeforeValidator(_advice_text)]
    """What would decide it, in words."""


class CertificateReport(ReportModel):
    """The certifier's verdict over the continuous task and every robot within tolerance."""

    status: Literal["certified", "backlash", "undecided"] = read("certificate", "status")
    """certified: proven backlash-free (and within the limits) over every pose of the task
    between and beyond its samples, under every admissible wrench and listed case, for every
    robot within the spec's tolerances; backlash: a counterexample was found; undecided: some
    boxes could be proven neither way before a budget ran out (never "backlash-free")."""
    lower_bound: Real3 = read("certificate", "lower_bound")
    """Per actuator, a certified lower bound of its minimum effort over the continuum (and the
    cases and tolerances) [effort_unit]; null where unknown (a budget ran out first)."""
    sampled_min: Real3 = read("certificate", "sampled_min")
    """Per actuator, the least effort found by ordinary evaluation at the boxes' points
    [effort_unit]: the bound lies below it; null where no box was evaluated (a run stopped
    before its first batch)."""
    boxes: int = read("certificate", "boxes")
    """Boxes evaluated by the branch and bound (its time is said on standard error: a report
    holds no run metadata)."""
    counterexample: Counterexample | None
    """With status backlash: where and how; null otherwise."""
    undecided_boxes: int
    """With status undecided: how many boxes stayed unproven."""
    reasons: list[str] = read("certificate", "reasons")
    """Why boxes stayed unproven: effort (an enclosure below the threshold), reach (a leg may
    not reach), singular (det J may vanish), limits, budget."""
    raise_budget: Annotated[str | None, BeforeValidator(_budget_text)]
    """With status undecided: the budget that ran out, as the setting to raise."""
    singularity: Pose | None = read("certificate", "singular")
    """A pose where det J changes sign inside one box (a singularity of the continuous task)."""
    unreachable: Pose | None = read("certificate", "unreachable")
    """A pose of the continuous task that some leg cannot reach."""
    tolerances: list[str] = read("tolerance_names")
    """The toleranced parameters (each leg and each spring independently)."""
    proven_share: float = Field(
        default=1.0,
        validation_alias=AliasChoices(AliasPath("certificate", "proven_share"), "proven_share"),
    )
    """Share of the task-and-tolerance volume proven, in [0, 1] (1 when certified)."""
    worst_box: UndecidedBoxReport | None = None
    """With status undecided: the unproven box of the lowest bound, and what would decide it."""
    stalled: bool = Field(
        default=False, validation_alias=AliasChoices(AliasPath("certificate", "stalled"), "stalled")
    )
    """With status undecided: the lowest bound over the unproven boxes did not move over the
    last half of the run, so a larger budget of the same kind may not help (a guess from the
    run so far: a larger budget can still decide it)."""


class ToleranceSampleReport(ReportModel):
    """Manufactured robots drawn within the tolerances (uniformly, seeded) and checked at the
    sampled poses: any of them failing fails the design."""

    robots: int
    """How many."""
    seed: int
    """Seed of the generator (check --seed; 0 in solve, batch, sweep and synthesize)."""
    failing: int
    """How many can have backlash somewhere on the sampled task."""
    worst_margin: float
    """The least margin above -epsilon + limits.margin over all of them [effort_unit]."""
    worst_tolerances: dict[str, float]
    """The worst robot: each toleranced parameter's offset as a fraction of its half-width."""


def _is_none(value: object) -> bool:
    return value is None


def _motion_optional(schema: dict[str, Any]) -> None:
    """``motion`` is left out of a massless robot's report: not a required field."""
    required = schema.get("required")
    if isinstance(required, list) and "motion" in required:
        required.remove("motion")


class DesignReport(ReportModel):
    """The fields a ``solve`` and a ``check`` report share: the design and its margins."""

    model_config = ConfigDict(json_schema_extra=_motion_optional)

    home_pose: Pose
    """The pose at which the springs are mounted and the preloads stated."""
    home_pose_source: str
    """Where the home pose comes from: "design.home_pose", "the home pose of report FILE" (a
    --preloads report: where its preloads are stated), "task.home_pose", "the path's first
    pose" or "the workspace's centre"."""
    preloads: Vector3
    """Spring torque of each spring at the home pose, as mounted [N m]."""
    assembly_angles_deg: Vector3
    """How far each spring is wound from its free angle when mounted at the home pose [deg]."""
    spring_angles_home_deg: Vector3
    """The angle psi of each spring's joint at the home pose, as the architecture's model
    defines it (Eq. 8 for the paper's 3-PRR) [deg]."""
    spring_stiffness: Vector3 = read("stiffness")
    """K_S of each spring [N m/rad]."""
    energy: float
    """Elastic energy of the springs at the home pose, sum T_k^2 / (2 K_S,k) [J] (the paper's
    F, Eq. 23)."""
    epsilon: float = read("evaluation", "epsilon")
    """The backlash threshold of the spec, actuators.epsilon [effort_unit]: an actuator effort
    below -epsilon is backlash."""
    evaluated_poses: int
    """How many poses the margins were evaluated at (a workspace: its grid and its boundary)."""
    min_actuator_force: Vector3 = read("evaluation", "min_actuator_force")
    """Per actuator, the minimum effort at the task's sampled poses (evaluated_poses) under the
    worst admissible wrench [effort_unit]; over the continuous task see
    certificate.lower_bound."""
    worst_pose: Poses = read("evaluation", "worst_pose")
    """Per actuator, the pose where that minimum occurs."""
    worst_wrench: Wrenches = read("evaluation", "worst_wrench")
    """Per actuator, the admissible wrench that produces that minimum [N, N, N m]."""
    max_wrench_norm: Real = read("evaluation", "max_wrench_norm")
    """For a norm-bound wrench set: the largest bound (same norm as the spec's) for which the
    design stays backlash-free at the sampled poses [N / N m]; null for other sets, or when the
    design fails even under no wrench."""
    max_wrench_scale: Real = read("evaluation", "max_wrench_scale")
    """The largest factor on the spec's wrench set (its centred part; the offset kept) for which
    the design stays backlash-free at the sampled poses; null when even the offset alone fails
    (or the set is a point)."""
    min_margin: float = read("limits", "min_margin")
    """The smallest actuator effort at the sampled poses under the worst admissible wrench, plus
    epsilon [effort_unit]: what limits.margin is compared with there (the certificate proves
    the margin over the continuous task)."""
    min_margin_with_cases: float = read("verdict", "min_margin_with_cases")
    """min_margin taken also over every wrench of wrench.cases [effort_unit]: negative where
    backlash is possible (the batch summary's margin)."""
    wrench_set_backlash_free: bool = read("evaluation", "wrench_set_backlash_free")
    """Every actuator force stays at or above -epsilon under every admissible wrench (the cases
    not included)."""
    backlash_free: bool = read("verdict", "backlash_free")
    """Every actuator force stays at or above -epsilon at every pose, for every admissible
    wrench and every case."""
    failing_actuators: list[int] = read("verdict", "failing_actuators")
    """Actuators (1-based) whose force can fall below -epsilon (under the set or any case)."""
    cases: list[CaseMargin] = read("evaluation", "cases")
    """Per wrench of wrench.cases, its margins."""
    backlash: list[BacklashEvent] = read("evaluation", "backlash")
    """Per failing actuator, where its force is lowest: pose, wrench and force."""
    limits: LimitsReport
    """The spec's design limits at this design."""
    passed: bool
    """The verdict and the exit code: true (exit 0) when the design is backlash_free and meets
    every limit (limits.ok) at the sampled poses, no manufactured robot of tolerance_samples
    and no Monte Carlo wrench (check) found it failing, and, where a certificate was computed,
    it is certified; false (exit 1) otherwise."""
    reasons: list[str] = read("verdict", "reasons")
    """Why passed is false, one line each; empty when the design passes."""
    verdict_scope: Literal["sampled", "certified"]
    """What the verdict covers: certified (the default: a certificate over the continuous task
    and the tolerances was computed, see certificate) or sampled (--no-certify: only the
    evaluated_poses sampled poses, and the manufactured robots of tolerance_samples where
    drawn; nothing is proven between them)."""
    certificate: CertificateReport | None = read("certification")
    """The certificate over the continuous task; null for a sampled verdict."""
    most_sensitive_tolerance: str | None
    """With tolerances: the one the worst margin is most sensitive to (at the worst sampled
    pose); null without tolerances."""
    tolerance_effect: float | None
    """How much the worst effort changes across that tolerance's half-width [effort_unit]."""
    tolerance_sensitivity: dict[str, float] = Field(default_factory=dict)
    """With tolerances: every toleranced parameter and the margin its half-width costs at the
    worst sampled pose [effort_unit], largest first (empty without tolerances)."""
    tolerance_samples: ToleranceSampleReport | None = read("tolerance_sample")
    """Manufactured robots drawn within the tolerances and checked at the sampled poses (any
    failing fails the design): with --tolerance-samples N, or analysis.tolerance_samples of
    them for a sampled verdict (--no-certify) of a spec with tolerances; null when none were
    drawn."""
    motion: MotionReport | None = Field(
        default=None,
        exclude_if=_is_none,
        validation_alias=AliasChoices(AliasPath("evaluation", "worst_motion"), "motion"),
    )
    """A robot with mass: the loads of its motion or weight (left out for a massless robot)."""


class ReportHeader(ReportModel):
    """The fields every report starts with."""

    schema_version: Literal[1]
    """Version of the report format; 1."""
    version: str
    """The preloadcli version that made the report."""
    command: str
    """The command that made the report."""
    name: str
    """The spec's name."""
    architecture: str
    """The robot's architecture: one of ``ARCHITECTURES``."""
    effort_unit: Literal["N", "N m"]
    """The unit of an actuator effort, of epsilon and of the margins: N (a force) for prismatic
    actuators, N m (a torque) for revolute ones."""


class ReportTrailer(ReportModel):
    """The fields every report ends with."""

    notes: list[str]
    """Interpretations and warnings the reader should know about."""
    spec: Spec
    """The spec as understood, in SI units."""
    figures: list[str] | None = Field(default=None, exclude_if=absent_when_none)
    """With --plot: the figure files, relative to the report's folder (with -o), in report
    order; absent without --plot."""
