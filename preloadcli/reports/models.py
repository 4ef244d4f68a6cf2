"""The reports as typed models: the one definition of every report field.

Each command's report is a frozen pydantic model (unknown fields forbidden, like the spec):
:class:`SolveReport` (and :class:`InfeasibleSolveReport` when no preload exists),
:class:`CheckReport`, :class:`StaticsReport`, :class:`StiffnessReport` and :class:`BatchReport`.
The JSON report is the model's dump (:func:`preloadcli.reports.output.to_json`); Markdown, the
text tables, JUnit and the figure captions read the same model. ``preload schema --report KIND``
prints a model's JSON Schema (checked in as ``specs/report-KIND.schema.json``), and the field
tables of ``docs/interface.md`` are generated from the field docstrings below.

Units are SI (m, rad, N, N m, N m/rad, N/m) unless a field's name says otherwise
(``assembly_angles_deg``). An actuator effort (a "force" field, epsilon, a margin) is in the
report's ``effort_unit``: N for prismatic actuators (a 3-PRR, a 3-RPR), N m for revolute ones (a
3-RRR). A pose is ``[x, y, theta]`` [m, m, rad], a wrench ``[fx, fy, mz]``
[N, N, N m] applied by the environment to the platform; per-actuator and per-spring triples are
in the order 1, 2, 3.

A report is its analysis result's dump: ``SolveReport.model_validate(result)`` reads each field
from the result's attribute of the same name (``from_attributes``), or from the attribute its
``validation_alias`` names (``min_force`` for ``min_actuator_force``, ``evaluation.epsilon`` for
``epsilon``), nested results becoming the nested models. numpy arrays become lists of numbers
and non-finite numbers null (:data:`Real`); a derived value (an angle in degrees, an energy) is
a property of the result. The fields every report starts with (the format and the version) are
added by :func:`preloadcli.reports.convert.report_of`. A report's JSON read back validates by
the field names.

To add a field: declare it on the model with a docstring, give the result an attribute (or a
property) of that name, and regenerate the checked-in schemas and field tables
(``python -m preloadcli.reports.schema``); a test fails until they are up to date.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AliasChoices,
    AliasPath,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    JsonValue,
)

from preloadcli.spec import Spec
from preloadcli.vocabulary import (
    BatchMode,
    DesignFailure,
    DesignObjective,
    Method,
    Objective,
    PsiMode,
    TaskKind,
    Verdict,
    VertexMap,
)

__all__ = [
    "REPORT_SCHEMA_VERSION",
    "BacklashConstraint",
    "BacklashEvent",
    "BatchEntry",
    "BatchReport",
    "BatchRun",
    "BatchTotals",
    "BoundaryCheck",
    "CaseMargin",
    "CertificateReport",
    "CertificationPrice",
    "CheckReport",
    "CheckTask",
    "Counterexample",
    "ManufacturedDimension",
    "DesignReport",
    "DesignRow",
    "InfeasibleSolveReport",
    "LimitsReport",
    "SpringLimitReport",
    "SpringsReport",
    "MarginMap",
    "MonteCarloReport",
    "NearSingularity",
    "PaperComparison",
    "Report",
    "RequirementReport",
    "RobustReport",
    "SingularityReport",
    "SolveReport",
    "SolveTask",
    "SpiReport",
    "SpringLimitConstraint",
    "StaticsMap",
    "StaticsReport",
    "StiffnessReport",
    "StudyReport",
    "StudyTask",
    "SummaryEntry",
    "SweepParameter",
    "SweepReport",
    "SweepRow",
    "SweepTotals",
    "SynthesisBest",
    "SynthesisFree",
    "SynthesisGeneration",
    "SynthesisReport",
    "ToleranceSampleReport",
]

#: Version of the report formats; bumped when a field is renamed, dropped or changes meaning.
REPORT_SCHEMA_VERSION = 1

Vector3 = tuple[float, float, float]
"""Three numbers, one per actuator or spring (1, 2, 3)."""
Pose = tuple[float, float, float]
"""A platform pose ``[x, y, theta]`` [m, m, rad]."""
WrenchVector = tuple[float, float, float]
"""A wrench ``[fx, fy, mz]`` [N, N, N m]."""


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


def _none_if_empty(value: object) -> object:
    return value or None


def _read(*path: str) -> Any:
    """A field read from the result's attribute ``path[0]`` (its attribute ``path[1]``, ...)."""
    return Field(validation_alias=path[0] if len(path) == 1 else AliasPath(*path))


ARRAYS = BeforeValidator(_lists)
"""Marks a per-pose list field: a numpy array is converted to lists at once."""
Real = Annotated[float | None, BeforeValidator(_finite)]
"""A number, or null where it is not finite (a singular pose: inf or NaN)."""
Real3 = tuple[Real, Real, Real]
Real2 = tuple[Real, Real]
Real6 = tuple[Real, Real, Real, Real, Real, Real]


def _absent_when_none(value: object) -> bool:
    return value is None


class ReportModel(BaseModel):
    """Base of every report model: frozen, no unknown fields, finite numbers only."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        allow_inf_nan=False,
        use_attribute_docstrings=True,
        json_schema_serialization_defaults_required=True,
        serialize_by_alias=True,
        validate_by_name=True,
        from_attributes=True,
    )


# --- shared parts --------------------------------------------------------------------------------


class CaseMargin(ReportModel):
    """The margins of the design under one wrench of ``wrench.cases``."""

    wrench: WrenchVector
    """The case's wrench [N, N, N m]."""
    min_actuator_force: Vector3 = _read("min_force")
    """Per actuator, the smallest effort at the task's sampled poses under this wrench
    [effort_unit]."""
    worst_pose: tuple[Pose, Pose, Pose]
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
    met: tuple[bool, bool, bool]
    """Per spring, whether the limit holds at the sampled poses."""
    counterexample: tuple[Vector3 | None, Vector3 | None, Vector3 | None] = _read("failing_poses")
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

    pose: Pose = _read("found", "pose")
    """The pose [m, m, rad]."""
    actuator: int = _read("found", "actuator")
    """The actuator in backlash (1-based)."""
    force: float = _read("found", "force")
    """Its effort there [effort_unit]: below -epsilon + limits.margin."""
    wrench: WrenchVector = _read("found", "wrench")
    """The admissible wrench (or listed case) that gives it [N, N, N m]."""
    case: int | None = _read("found", "case")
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
            "a larger budget would not help: the lowest bound did not move over the last half "
            "of the run"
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
    bound: Real = _read("box", "bound")
    """The certified lower bound of the least effort over it [effort_unit]; null: never
    evaluated (the budget ran out first)."""
    actuator: int = _read("box", "actuator")
    """The actuator of that bound (1-based)."""
    sampled: Real = _read("box", "sampled")
    """The least effort by ordinary evaluation at its centre [effort_unit]."""
    widest: str | None
    """The parameter causing the largest share of the enclosure's width there ("task" for the
    pose, else a tolerance's name): what splitting further or a tighter tolerance narrows."""
    advice: Annotated[str, BeforeValidator(_advice_text)]
    """What would decide it, in words."""


class CertificateReport(ReportModel):
    """The certifier's verdict over the continuous task and every robot within tolerance."""

    status: Literal["certified", "backlash", "undecided"] = _read("certificate", "status")
    """certified: proven backlash-free (and within the limits) over every pose of the task
    between and beyond its samples, under every admissible wrench and listed case, for every
    robot within the spec's tolerances; backlash: a counterexample was found; undecided: some
    boxes could be proven neither way before a budget ran out (never "backlash-free")."""
    lower_bound: Real3 = _read("certificate", "lower_bound")
    """Per actuator, a certified lower bound of its minimum effort over the continuum (and the
    cases and tolerances) [effort_unit]; null where unknown (a budget ran out first)."""
    sampled_min: Real3 = _read("certificate", "sampled_min")
    """Per actuator, the least effort found by ordinary evaluation at the boxes' points
    [effort_unit]: the bound lies below it; null where no box was evaluated (a run stopped
    before its first batch)."""
    boxes: int = _read("certificate", "boxes")
    """Boxes evaluated by the branch and bound (its time is said on standard error: a report
    holds no run metadata)."""
    counterexample: Counterexample | None
    """With status backlash: where and how; null otherwise."""
    undecided_boxes: int
    """With status undecided: how many boxes stayed unproven."""
    reasons: list[str] = _read("certificate", "reasons")
    """Why boxes stayed unproven: effort (an enclosure below the threshold), reach (a leg may
    not reach), singular (det J may vanish), limits, budget."""
    raise_budget: Annotated[str | None, BeforeValidator(_budget_text)]
    """With status undecided: the budget that ran out, as the setting to raise."""
    singularity: Pose | None = _read("certificate", "singular")
    """A pose where det J changes sign inside one box (a singularity of the continuous task)."""
    unreachable: Pose | None = _read("certificate", "unreachable")
    """A pose of the continuous task that some leg cannot reach."""
    tolerances: list[str] = _read("tolerance_names")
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
    last half of the run, so a larger budget of the same kind would not help."""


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
    spring_stiffness: Vector3 = _read("stiffness")
    """K_S of each spring [N m/rad]."""
    energy: float
    """Elastic energy of the springs at the home pose, sum T_k^2 / (2 K_S,k) [J] (the paper's
    F, Eq. 23)."""
    epsilon: float = _read("evaluation", "epsilon")
    """The backlash threshold of the spec, actuators.epsilon [effort_unit]: an actuator effort
    below -epsilon is backlash."""
    evaluated_poses: int
    """How many poses the margins were evaluated at (a workspace: its grid and its boundary)."""
    min_actuator_force: Vector3 = _read("evaluation", "min_actuator_force")
    """Per actuator, the minimum effort at the task's sampled poses (evaluated_poses) under the
    worst admissible wrench [effort_unit]; over the continuous task see
    certificate.lower_bound."""
    worst_pose: tuple[Pose, Pose, Pose] = _read("evaluation", "worst_pose")
    """Per actuator, the pose where that minimum occurs."""
    worst_wrench: tuple[WrenchVector, WrenchVector, WrenchVector] = _read(
        "evaluation", "worst_wrench"
    )
    """Per actuator, the admissible wrench that produces that minimum [N, N, N m]."""
    max_wrench_norm: Real = _read("evaluation", "max_wrench_norm")
    """For a norm-bound wrench set: the largest bound (same norm as the spec's) for which the
    design stays backlash-free at the sampled poses [N / N m]; null for other sets, or when the
    design fails even under no wrench."""
    max_wrench_scale: Real = _read("evaluation", "max_wrench_scale")
    """The largest factor on the spec's wrench set (its centred part; the offset kept) for which
    the design stays backlash-free at the sampled poses; null when even the offset alone fails
    (or the set is a point)."""
    min_margin: float = _read("limits", "min_margin")
    """The smallest actuator effort at the sampled poses under the worst admissible wrench, plus
    epsilon [effort_unit]: what limits.margin is compared with there (the certificate proves
    the margin over the continuous task)."""
    min_margin_with_cases: float = _read("verdict", "min_margin_with_cases")
    """min_margin taken also over every wrench of wrench.cases [effort_unit]: negative where
    backlash is possible (the batch summary's margin)."""
    wrench_set_backlash_free: bool = _read("evaluation", "wrench_set_backlash_free")
    """Every actuator force stays at or above -epsilon under every admissible wrench (the cases
    not included)."""
    backlash_free: bool = _read("verdict", "backlash_free")
    """Every actuator force stays at or above -epsilon at every pose, for every admissible
    wrench and every case."""
    failing_actuators: list[int] = _read("verdict", "failing_actuators")
    """Actuators (1-based) whose force can fall below -epsilon (under the set or any case)."""
    cases: list[CaseMargin] = _read("evaluation", "cases")
    """Per wrench of wrench.cases, its margins."""
    backlash: list[BacklashEvent] = _read("evaluation", "backlash")
    """Per failing actuator, where its force is lowest: pose, wrench and force."""
    limits: LimitsReport
    """The spec's design limits at this design."""
    passed: bool
    """The verdict and the exit code: true (exit 0) when the design is backlash_free and meets
    every limit (limits.ok) at the sampled poses, no manufactured robot of tolerance_samples
    and no Monte Carlo wrench (check) found it failing, and, where a certificate was computed,
    it is certified; false (exit 1) otherwise."""
    reasons: list[str] = _read("verdict", "reasons")
    """Why passed is false, one line each; empty when the design passes."""
    verdict_scope: Literal["sampled", "certified"]
    """What the verdict covers: certified (the default: a certificate over the continuous task
    and the tolerances was computed, see certificate) or sampled (--no-certify: only the
    evaluated_poses sampled poses, and the manufactured robots of tolerance_samples where
    drawn; nothing is proven between them)."""
    certificate: CertificateReport | None = _read("certification")
    """The certificate over the continuous task; null for a sampled verdict."""
    most_sensitive_tolerance: str | None
    """With tolerances: the one the worst margin is most sensitive to (at the worst sampled
    pose); null without tolerances."""
    tolerance_effect: float | None
    """How much the worst effort changes across that tolerance's half-width [effort_unit]."""
    tolerance_sensitivity: dict[str, float] = Field(default_factory=dict)
    """With tolerances: every toleranced parameter and the margin its half-width costs at the
    worst sampled pose [effort_unit], largest first (empty without tolerances)."""
    tolerance_samples: ToleranceSampleReport | None = _read("tolerance_sample")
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


class _Header(ReportModel):
    schema_version: Literal[1]
    """Version of the report format; 1."""
    version: str
    """The preloadcli version that made the report."""
    command: str
    """The command that made the report."""
    name: str
    """The spec's name."""
    architecture: str
    """The robot's architecture: 3-PRR, 3-RRR or 3-RPR."""
    effort_unit: Literal["N", "N m"]
    """The unit of an actuator effort, of epsilon and of the margins: N (a force) for prismatic
    actuators, N m (a torque) for revolute ones."""


class _Trailer(ReportModel):
    notes: list[str]
    """Interpretations and warnings the reader should know about."""
    spec: Spec
    """The spec as understood, in SI units."""
    figures: list[str] | None = Field(default=None, exclude_if=_absent_when_none)
    """With --plot: the figure files, relative to the report's folder (with -o), in report
    order; absent without --plot."""


# --- solve ---------------------------------------------------------------------------------------


class SolveTask(ReportModel):
    """What the task is."""

    kind: TaskKind
    """path or workspace."""


class RequirementReport(ReportModel):
    """How the paper's method found the preloads (Sec. 4, Eq. 31)."""

    scanned_poses: int
    """Poses scanned: the path, or a workspace's boundary (at each orientation sample)."""
    max_required_torque: Vector3
    """Per spring, the largest torque the stationary points of Eq. 23 require over the scan,
    K_S times the first term of Eq. 31 [N m]."""
    max_required_torque_pose: tuple[Pose, Pose, Pose]
    """Per spring, the scanned pose of that maximum."""
    max_required_torque_wrench: tuple[WrenchVector, WrenchVector, WrenchVector]
    """Per spring, the stationary wrench selected there [N, N, N m]."""
    spring_travel_deg: Vector3
    """Per spring, the travel of Eq. 31's second term: how far its angle moves from the home
    pose over the scan [deg]."""
    max_spring_angle_pose: tuple[Pose, Pose, Pose]
    """Per spring, the pose of that largest travel."""
    spring_angles_home_deg: Vector3
    """The spring angles psi at the home pose [deg]."""


class PaperComparison(ReportModel):
    """The paper's method (Eq. 31) on the same spec, beside the robust optimum."""

    preloads: Vector3
    """The paper method's preloads [N m]."""
    energy: float
    """Their elastic energy at the home pose [J]."""
    max_torque: float
    """Their largest magnitude [N m]."""
    energy_saving: float
    """How much less energy the robust design needs [J]."""
    energy_saving_fraction: float | None
    """energy_saving over the paper method's energy; null when that energy is 0."""
    max_torque_saving: float
    """How much smaller the robust design's largest preload is [N m]."""


class BacklashConstraint(ReportModel):
    """A backlash constraint that binds at the robust optimum: an actuator at -epsilon + margin."""

    kind: Literal["backlash"]
    """"backlash": an actuator at -epsilon + limits.margin."""
    actuator: int
    """The actuator, 1-based."""
    pose: Pose
    """The pose of the constraint."""
    side: None
    """null for a backlash constraint."""


class SpringLimitConstraint(ReportModel):
    """A spring torque limit that binds at the robust optimum."""

    kind: Literal["spring limit"]
    """"spring limit": a spring at its torque limit."""
    spring: int
    """The spring, 1-based."""
    pose: None
    """null for a spring limit (it bounds the torque over the whole task)."""
    side: Literal["upper", "lower"]
    """Which limit: upper (limits.max_spring_torque) or lower (limits.min_spring_torque)."""


ActiveConstraint = Annotated[
    BacklashConstraint | SpringLimitConstraint, Field(discriminator="kind")
]


class RobustReport(ReportModel):
    """The robust method's optimum (method: robust)."""

    objective: Objective
    """What was minimised: energy, max_torque or sum."""
    solver: str
    """The solver and its status."""
    energy: float
    """The optimum's elastic energy at the home pose [J]."""
    max_torque: float
    """The optimum's largest preload magnitude [N m]."""
    constraints: int
    """(pose, actuator) constraints of the problem."""
    active_constraints: list[ActiveConstraint] = _read("active")
    """The binding constraints, most binding first (at most 12 backlash constraints)."""
    active_count: int
    """How many constraint rows bind in all."""
    paper_method: PaperComparison | None
    """The paper's method on the same spec; null where it does not apply (see paper_note)."""
    paper_note: Annotated[str | None, BeforeValidator(_none_if_empty)]
    """Why there is no paper_method, if there is none."""


class CertificationPrice(ReportModel):
    """What the certified robust design costs over the sampled optimum it was refined from."""

    sampled_preloads: Vector3
    """The sampled optimum's preloads [N m] (solve --no-certify gives this design)."""
    sampled_energy: float
    """Its elastic energy [J]."""
    extra_energy: float
    """energy - sampled_energy [J]."""
    extra_largest_preload: float
    """The certified design's largest preload less the sampled one's [N m]."""
    iterations: int
    """Rounds of solving and refining the box constraints."""
    boxes: int
    """Boxes of the final constraints."""
    nominal_certified_preloads: Vector3 | None = None
    """With tolerances: the nominal robot's certified design (the spec without its
    tolerances) [N m]; null without tolerances or when it was not found within the budget."""
    nominal_certified_energy: float | None = None
    """Its elastic energy [J]."""
    tolerance_extra_energy: float | None = None
    """The price of the tolerances: energy - nominal_certified_energy [J]."""
    tolerance_extra_largest_preload: float | None = None
    """The largest preload less the nominal certified design's [N m]."""


class _SolveHead(_Header):
    command: Literal["solve"]
    """The command that made the report."""
    method: Method
    """The design method: paper (Sec. 4, Eq. 31) or robust (the exact minimum)."""
    psi_mode: PsiMode
    """How the spring angles were found: exact, or integrated (the diagnostic Euler mode)."""
    integration_steps: int | None
    """Euler steps along the path with psi_mode integrated; null otherwise."""
    task: SolveTask
    """What the task is."""
    feasible: Literal[True]
    """true: a preload was found (see InfeasibleSolveReport for false)."""
    requirement: RequirementReport | None
    """The paper method's requirement along the scan; null for the robust method."""
    robust: RobustReport | None
    """The robust method's optimum; null for the paper method."""
    certification_price: CertificationPrice | None
    """The certified robust design beside the sampled optimum; null for the paper method or
    with --no-certify."""


class SolveReport(_Trailer, DesignReport, _SolveHead):
    """The report of ``preload solve``: the solved preloads and the margins of that design."""

    model_config = ConfigDict(title="preloadcli solve report")


class InfeasibleSolveReport(_Header):
    """The report of ``preload solve`` when no preload meets the constraints (exit 1)."""

    model_config = ConfigDict(title="preloadcli infeasible solve report")

    command: Literal["solve"]
    """The command that made the report."""
    method: Method
    """The design method that was asked for."""
    feasible: Literal[False]
    """false: no preload meets the constraints."""
    passed: Literal[False]
    """false: there is no design to pass."""
    backlash_free: Literal[False]
    """false: there is no design that is."""
    message: str
    """Why: the constraints (poses, actuators, spring limits) that conflict."""
    spec: Spec
    """The spec as understood, in SI units."""


# --- check ---------------------------------------------------------------------------------------


class CheckTask(ReportModel):
    """What the task is."""

    kind: TaskKind
    """path or workspace."""
    grid_poses: int
    """For a workspace, its grid poses (the first grid_poses evaluated poses); 0 for a path."""


class BoundaryCheck(ReportModel):
    """The paper's Sec. 4.2 assumption tested: does the workspace boundary hold the worst pose?"""

    boundary_min_actuator_force: Vector3 = _read("boundary_min_force")
    """Per actuator, the minimum worst-case effort over the boundary alone [effort_unit]."""
    area_min_actuator_force: Vector3 = _read("area_min_force")
    """The same over the whole area, grid and boundary [effort_unit]."""
    boundary_finds_worst: tuple[bool, bool, bool]
    """Per actuator, the boundary's minimum equals the area's (within 1e-9 relative)."""
    assumption_holds: bool
    """boundary_finds_worst for every actuator."""


class MarginMap(ReportModel):
    """The margin at every grid pose of a workspace (also as CSV with --map)."""

    x: Annotated[list[float], ARRAYS]
    """Grid pose x [m]."""
    y: Annotated[list[float], ARRAYS]
    """Grid pose y [m]."""
    theta: Annotated[list[float], ARRAYS]
    """Grid pose orientation [rad]."""
    margin: Annotated[list[float], ARRAYS]
    """The smallest worst-case actuator effort there, plus epsilon [effort_unit]."""
    limiting_actuator: Annotated[list[int], ARRAYS]
    """The actuator (1-based) of that smallest force."""


class MonteCarloReport(ReportModel):
    """An independent check of the closed-form worst case by sampling admissible wrenches."""

    samples_per_pose: int = _read("samples")
    """Wrenches sampled (on the set's boundary) at every evaluated pose."""
    seed: int
    """Seed of the generator."""
    lowest_actuator_force: Vector3 = _read("lowest_force")
    """Per actuator, the lowest effort found over every pose and sample [effort_unit]."""
    lowest_pose: tuple[Pose, Pose, Pose]
    """Per actuator, where it was found."""
    lowest_wrench: tuple[WrenchVector, WrenchVector, WrenchVector]
    """Per actuator, the sampled wrench that gave it [N, N, N m]."""
    largest_gap: float
    """The largest sampled minimum minus closed-form minimum over poses and actuators
    [effort_unit]
    (>= 0 when sound; it shrinks as the sample count grows)."""
    sound: bool
    """No sampled effort fell below the closed-form worst case (beyond 1e-9 relative); false
    would be an internal error (exit 3)."""


class _CheckHead(_Header):
    command: Literal["check"]
    """The command that made the report."""
    task: CheckTask
    """What the task is."""
    preload_source: str
    """Where the preloads came from: given (the --preloads option), a report file, or the
    spec's design section."""
    boundary_check: BoundaryCheck | None = _read("boundary")
    """For a workspace, the Sec. 4.2 comparison; null for a path."""
    margin_map: MarginMap | None
    """For a workspace, the margin at every grid pose; null for a path, or when the grid is too
    large for a JSON report (see notes; --map writes it as CSV)."""
    monte_carlo: MonteCarloReport | None
    """With --monte-carlo N, the sampling check; null without."""


class CheckReport(_Trailer, DesignReport, _CheckHead):
    """The report of ``preload check``: a given design verified over the whole task."""

    model_config = ConfigDict(title="preloadcli check report")


# --- statics and stiffness -----------------------------------------------------------------------


class StudyTask(ReportModel):
    """What the task is."""

    kind: TaskKind
    """path or workspace."""
    poses: int
    """Its poses (the length of every per-pose array)."""


class SummaryEntry(ReportModel):
    """The minimum and maximum of one per-pose quantity over the task, and where they occur."""

    label: str
    """What the quantity is."""
    unit: str
    """Its unit ("-" for none, "SI" for mixed SI units)."""
    min: float | None
    """Its minimum over the task (non-finite values ignored); null when none is finite."""
    min_pose: Pose | None
    """The pose of the minimum."""
    max: float | None
    """Its maximum over the task; null when none is finite."""
    max_pose: Pose | None
    """The pose of the maximum."""


class StaticsMap(ReportModel):
    """Force ellipses and conditioning of one statics map at every task pose (Eqs. 16-18)."""

    unit: str
    """The map and its units."""
    singular_values: Annotated[list[Real3], ARRAYS] = _read("ellipses", "singular_values")
    """Per pose, the map's singular values, largest first (SI)."""
    axes: Annotated[list[tuple[Real3, Real3, Real3]], ARRAYS] = _read("ellipses", "axes")
    """Per pose, the wrench-ellipsoid axes (left singular vectors, one row each)."""
    force_ellipse_semi_axes: Annotated[list[Real2], ARRAYS] = _read("ellipses", "planar_semi_axes")
    """Per pose, the force ellipse's semi-axes (major, minor), projected on (fx, fy)."""
    force_ellipse_angles_deg: Annotated[list[Real2], ARRAYS]
    """Per pose, the angles of those axes from the base x axis [deg]."""
    manipulability: Annotated[list[Real], ARRAYS]
    """Per pose, sqrt(det(A A^T)) (SI)."""
    inverse_condition_number: Annotated[list[Real], ARRAYS]
    """Per pose, sigma_min / sigma_max (SI)."""
    condition_number: Annotated[list[Real], ARRAYS]
    """Per pose, sigma_max / sigma_min (SI); null where singular."""
    smallest_singular_value: Annotated[list[Real], ARRAYS]
    """Per pose, sigma_min (SI; 0 at a singularity)."""


class NearSingularity(ReportModel):
    """The task poses near a singularity of J^T."""

    condition_threshold: float
    """The threshold on cond(J^T) (SI), --warn-condition."""
    count: int
    """How many task poses reach it."""
    indices: list[int]
    """Their indices in poses (0-based)."""


class SingularityReport(ReportModel):
    """The direct (parallel) singularities of J over a grid of reachable poses
    (--locate-singularity)."""

    pose: Pose
    """With found: the singular pose (det J = 0 on a grid edge where it changes sign) nearest to
    the reference pose; else the grid pose of the least sigma_min(J^T)."""
    found: bool
    """A direct singularity (det J changing sign between neighbouring reachable grid poses)
    lies within the scanned set."""
    crossings: int
    """Grid edges across which det J changes sign."""
    smallest_singular_value: float
    """sigma_min(J^T) there (SI; 0 at a parallel singularity)."""
    condition_number: Real
    """cond(J^T) there (SI); null where sigma_min is 0."""
    scanned_poses: int
    """Grid poses every leg reaches (with J finite, inside the stroke if one is given)."""
    grid_poses: int
    """Grid poses in the region before that filter."""
    resolution: float
    """Grid spacing [m]."""
    orientation: float
    """Platform orientation of the scan [rad]."""
    region: str
    """What was scanned."""


class StudyReport(_Header):
    """The fields a ``statics`` and a ``stiffness`` report share."""

    task: StudyTask
    """What the task is."""
    home_pose: Pose
    """The task's home pose."""


class _StaticsHead(StudyReport):
    command: Literal["statics"]
    """The command that made the report."""
    poses: Annotated[list[Pose], ARRAYS]
    """The task's poses."""
    actuator_map: StaticsMap
    """J^T: actuator efforts [effort_unit] to the wrench [N, N, N m] (Eq. 15)."""
    spring_map: StaticsMap
    """J^T J_psi_q^T: spring torques [N m] to the wrench (the b^T b term of Eq. 18)."""
    manipulability_ratio: Annotated[list[Real], ARRAYS]
    """Per pose, the manipulability of J^T J_psi_q^T over that of J^T (Fig. 6(a)), |det J_psi_q|
    [1/m^3]."""
    near_singularity: NearSingularity
    """The task poses near a singularity of J^T."""
    summary: list[SummaryEntry]
    """Minimum and maximum of each scalar series over the task, and where."""
    nearest_singularity: SingularityReport | None = _read("singularity")
    """The workspace scan of --locate-singularity; null without it."""


class StaticsReport(_Trailer, _StaticsHead):
    """The report of ``preload statics``: force ellipses, conditioning and singularity along the
    task (Secs. 3, 6.1; Figs. 5-6)."""

    model_config = ConfigDict(title="preloadcli statics report")


class SpiReport(ReportModel):
    """The stiffness performance indices of Table 1 at every task pose."""

    spi1: Annotated[list[Real], ARRAYS]
    """SPI 1, the Frobenius-norm ratio [-]."""
    spi2: Annotated[list[Real], ARRAYS]
    """SPI 2, the stiffness-manipulability ratio [-]."""
    spi3: Annotated[list[Real], ARRAYS]
    """SPI 3, the ellipsoid-volume ratio [-] (equal to SPI 2)."""
    spi4: Annotated[list[Real], ARRAYS]
    """SPI 4, the isotropy ratio [-]."""


class _StiffnessHead(StudyReport):
    command: Literal["stiffness"]
    """The command that made the report."""
    actuator_stiffness: Vector3
    """K_P of each actuator [N/m; N m/rad for revolute actuators, a 3-RRR]."""
    spring_stiffness: Vector3
    """K_S of each spring [N m/rad]."""
    vertex_map: VertexMap
    """The vertex-velocity transformation of K~: paper (Eqs. 40-41) or least_squares."""
    poses: Annotated[list[Pose], ARRAYS]
    """The task's poses."""
    k_flex: Annotated[list[tuple[Real3, Real3, Real3]], ARRAYS]
    """Per pose, the stiffness with flexures, Eq. 37 [N/m, N/m, N; N, N, N m]."""
    k_without: Annotated[list[tuple[Real3, Real3, Real3]], ARRAYS]
    """Per pose, the stiffness without flexures, J^T K_P J."""
    k_tilde_with: Annotated[list[tuple[Real6, Real6, Real6]], ARRAYS]
    """Per pose, the homogeneous stiffness with flexures, dw = K~ dm (Eq. 42)."""
    k_tilde_without: Annotated[list[tuple[Real6, Real6, Real6]], ARRAYS]
    """Per pose, the homogeneous stiffness without flexures."""
    spi: SpiReport = _read("indices")
    """SPI 1-4 of Table 1 at every pose."""
    positive_definite: bool = _read("positive_definite_everywhere")
    """K_flex is symmetric positive definite at every pose."""
    summary: list[SummaryEntry]
    """Minimum and maximum of each scalar series over the task, and where."""


class StiffnessReport(_Trailer, _StiffnessHead):
    """The report of ``preload stiffness``: stiffness with and without flexures and SPI 1-4 along
    the task (Secs. 5, 6.3; Figs. 10-11)."""

    model_config = ConfigDict(title="preloadcli stiffness report")


# --- batch ---------------------------------------------------------------------------------------


class BatchEntry(ReportModel):
    """What happened to one spec of a batch."""

    path: str
    """The spec file, as found."""
    name: str
    """The spec's name ("" when it could not be read)."""
    mode: Literal["solve", "check"] | None
    """What was run; null when the spec could not be read far enough to choose."""
    verdict: Verdict
    """pass (the design passes, as solve or check would say: exit 0), fail (it does not, or no
    preload exists: exit 1) or error (invalid spec: exit 2; a crash: exit 3)."""
    exit_code: int
    """What solve or check would have exited with: 0, 1, 2 or 3."""
    message: str
    """Why it failed or errored, one line per problem; for a pass, a short description."""
    preloads: Vector3 | None
    """The solved or checked preloads [N m]; null on error or when infeasible."""
    min_margin: float | None
    """The report's min_margin_with_cases [effort_unit]: negative where backlash is possible;
    null on error or when infeasible."""
    effort_unit: Literal["N", "N m"] | None
    """The unit of min_margin: N for prismatic actuators, N m for revolute ones; null when the
    spec could not be read."""
    verdict_scope: Literal["sampled", "certified"] | None
    """What the pass or fail covers: certified (the default: over the continuous task and the
    spec's tolerances) or sampled (--no-certify: at the sampled poses, and on the spec's
    analysis.tolerance_samples manufactured robots where it has tolerances); null on error or
    when infeasible."""


class BatchTotals(ReportModel):
    """How many specs had each verdict."""

    specs: int
    """Specs in the batch."""
    passed: int = Field(alias="pass")
    """Specs that pass."""
    failed: int = Field(alias="fail")
    """Specs that fail."""
    error: int
    """Specs that are invalid or crashed."""
    exit_code: int
    """The batch's exit code: the largest of the specs' (0 all pass)."""


class BatchRun(ReportModel):
    """Run metadata: wall times, the only part of the report that depends on the machine and
    on --jobs."""

    seconds: float
    """Wall time of the whole batch [s]."""
    spec_seconds: dict[str, float]
    """Per spec path, the time to load and analyse it in its worker [s]."""


class BatchReport(ReportModel):
    """The JSON summary of ``preload batch`` (--json): one entry per spec, sorted by path."""

    model_config = ConfigDict(title="preloadcli batch report")

    schema_version: Literal[1]
    """Version of the report format; 1."""
    command: Literal["batch"]
    """The command that made the report."""
    version: str
    """The preloadcli version that made the report."""
    mode: BatchMode
    """The requested mode: auto, solve or check."""
    verdict_scope: Literal["sampled", "certified"]
    """certified: each spec's design certified over the continuous task and its tolerances (the
    default); sampled (--no-certify): each verdict at the sampled poses and manufactured
    robots."""
    specs: list[BatchEntry] = _read("outcomes")
    """One entry per spec, sorted by path."""
    totals: BatchTotals
    """How many specs had each verdict."""
    run: BatchRun
    """Wall times, kept apart: the rest of the report is the same for the same specs on any
    machine and for any --jobs."""
    complete: bool
    """false when the batch was interrupted (Ctrl-C, exit 130): specs lists the specs that had
    finished, not_run the others."""
    not_run: list[str]
    """The specs that had not finished when the batch was interrupted (empty otherwise)."""


# --- sweep and synthesis ------------------------------------------------------------------------


class DesignRow(ReportModel):
    """One design of a sweep or a synthesis: solved (the spec's method) and checked."""

    passed: bool
    """The verdict solve would give the design (exit 0): backlash-free and within the limits,
    certified over the continuous task and the tolerances (the default), or with --no-certify
    at the sampled poses and on the sampled manufactured robots of a spec with tolerances."""
    failure: DesignFailure | None
    """Why it does not pass: backlash, limits, tolerances (a sampled manufactured robot fails,
    --no-certify) or not_certified (its check fails), infeasible (no
    preload meets the constraints), unreachable, out_of_stroke, singular or task (a task pose
    the robot cannot serve), invalid (the spec with these values does not validate), or
    solver_failure, timeout, error (the run failed); null when it passes."""
    message: str
    """The verdict's summary, or what made the design fail (one line)."""
    preloads: Vector3 | None
    """Spring torques at the home pose [N m]; null without a design."""
    assembly_angles_deg: Vector3 | None
    """How far each spring is wound from its free angle at the home pose [deg]."""
    home_pose: Pose | None
    """Where the springs are mounted and the preloads stated."""
    energy: float | None
    """Elastic energy of the springs at the home pose [J] (the paper's F, Eq. 23)."""
    max_torque: float | None = _read("max_preload")
    """The largest preload magnitude [N m]."""
    preload_sum: float | None
    """The sum of the preloads [N m]."""
    max_spring_torque: float | None
    """The largest spring torque magnitude anywhere on the task [N m]."""
    max_spring_travel_deg: float | None
    """The largest travel of a spring's angle over the task [deg]."""
    min_margin: float | None
    """The least actuator effort over the task (worst admissible wrench and every case) plus
    epsilon [effort_unit]: negative where backlash is possible."""
    spi_min: tuple[float, float, float, float] | None
    """The least SPI 1, 2, 3 and 4 of Table 1 over the task (the stiffness study, with
    actuators.stiffness); null without actuator stiffness."""
    certified: bool | None
    """Whether the design is certified over the continuous task (the default); null for a
    sampled verdict (--no-certify)."""
    effort_unit: Literal["N", "N m"] | None
    """The unit of min_margin; null without a design."""
    notes: list[str]
    """What the reader should know about this design (a stiffness study that failed)."""


class SweepParameter(ReportModel):
    """One varied key of a sweep."""

    key: str = _read("key", "text")
    """The dotted key of the spec (robot.leg_length, springs.stiffness, robot.legs.0.length)."""
    values: list[JsonValue]
    """Its values in the factorial, in SI (m, rad, N, N m, N m/rad)."""
    unit: str
    """The unit they were given in, which the tables use ("" where they were SI numbers)."""


class SweepRow(DesignRow):
    """One design of a sweep."""

    index: int
    """Its place in the factorial order (0-based; the last key varies fastest)."""
    values: dict[str, JsonValue]
    """Per varied key, the design's value (SI)."""
    objective: float | None
    """The design's value of the report's objective (energy [J], max_torque and sum [N m],
    margin [effort_unit], spi1-spi4 [-]); null without a design."""


class SweepTotals(ReportModel):
    """How many designs had each outcome."""

    designs: int
    """Designs in the factorial."""
    finished: int
    """Designs that finished (all, unless the sweep was interrupted)."""
    passed: int
    """Designs that pass."""
    failed: int
    """Finished designs that do not pass (failure says why)."""
    failures: dict[str, int]
    """Per failure reason, how many designs."""


class SweepReport(ReportModel):
    """The report of ``preload sweep``: every design of a full factorial, solved and checked."""

    model_config = ConfigDict(title="preloadcli sweep report")

    schema_version: Literal[1]
    """Version of the report format; 1."""
    version: str
    """The preloadcli version that made the report."""
    command: Literal["sweep"]
    """The command that made the report."""
    name: str
    """The spec's name."""
    method: Method
    """How each design was solved: robust or paper."""
    objective: DesignObjective
    """What ranks the designs: energy, max_torque or sum (least first; the robust method
    minimises the same), margin or spi1-spi4 (largest first)."""
    verdict_scope: Literal["sampled", "certified"]
    """certified (the default): each design is certified over the continuous task and the
    tolerances; sampled (--no-certify): each design is the sampled optimum and its verdict
    holds at the sampled poses (and sampled manufactured robots of a spec with tolerances)."""
    parameters: list[SweepParameter]
    """The varied keys and their values, in factorial order (the last fastest)."""
    complete: bool
    """false when the sweep was interrupted (Ctrl-C, exit 130): rows holds the designs that had
    finished."""
    rows: list[SweepRow]
    """One per design, in factorial order (the last key fastest)."""
    ranking: list[int]
    """The rows' index fields, best first: designs that pass by their objective, then those
    that fail, in factorial order."""
    best: int | None
    """The index of the best design that passes; null when none does."""
    totals: SweepTotals
    """How many designs had each outcome."""
    notes: list[str]
    """Interpretations the reader should know about."""
    spec: Spec
    """The spec as understood, in SI units: each design is it with the values of its row."""
    figures: list[str] | None = Field(default=None, exclude_if=_absent_when_none)
    """With --plot: the figure files, relative to the report's folder (with -o); absent
    without --plot."""


class SynthesisFree(ReportModel):
    """One free key of a synthesis and its bounds."""

    key: str = _read("key", "text")
    """The dotted key of the spec."""
    low: float
    """Its lower bound (SI)."""
    high: float
    """Its upper bound (SI)."""
    unit: str
    """The unit the bounds were given in ("" where SI numbers)."""


class SynthesisBest(DesignRow):
    """The best design a synthesis found."""

    values: dict[str, float]
    """Per free key, its value (SI)."""
    objective: float | None
    """Its value of the objective; null without a design."""
    score: float
    """What the search minimised: the objective (negated for margin and spi1-spi4) when the
    design passes, else the penalty."""
    spec: Spec | None
    """The design as a full spec (the free values set, the method and the robust objective
    used written in): solve reproduces it (solve --no-certify for a sampled synthesis)."""


class SynthesisGeneration(ReportModel):
    """The search after one generation."""

    generation: int
    """0 for the initial population, then 1, 2, ..."""
    evaluations: int
    """Designs evaluated so far."""
    passing: int
    """Designs of this generation that pass."""
    best_score: float
    """The best score so far (the penalty while no design passes)."""
    best_values: dict[str, float]
    """The free values of the best design so far (SI)."""


class SynthesisReport(ReportModel):
    """The report of ``preload synthesize``: the best design over the free values, and the
    search's history."""

    model_config = ConfigDict(title="preloadcli synthesize report")

    schema_version: Literal[1]
    """Version of the report format; 1."""
    version: str
    """The preloadcli version that made the report."""
    command: Literal["synthesize"]
    """The command that made the report."""
    name: str
    """The spec's name."""
    method: Method
    """How each design was solved: robust or paper."""
    objective: DesignObjective
    """What was optimised: energy, max_torque or sum (minimised), margin or spi1-spi4 (the
    least over the task, maximised)."""
    verdict_scope: Literal["sampled", "certified"]
    """certified (the default): a design passes only when certified over the continuous task
    and the tolerances; sampled (--no-certify): each design's verdict holds at the sampled poses
    (and sampled manufactured robots of a spec with tolerances)."""
    optimiser: str
    """The search: scipy's differential evolution and its settings."""
    seed: int
    """The search's seed (--seed)."""
    generations: int
    """Most generations after the initial population (--generations)."""
    population: int
    """Designs per generation (--population)."""
    penalty: float
    """The score of a design that does not pass (invalid, unreachable, singular, infeasible,
    failing its check, a solver failure or timeout): above every passing design's."""
    free: list[SynthesisFree]
    """The free keys and their bounds."""
    best: SynthesisBest
    """The best design found."""
    history: list[SynthesisGeneration]
    """The search after each generation (its convergence)."""
    evaluations: int
    """Designs evaluated in all."""
    converged: bool
    """The search stopped on its tolerance before the budget ran out."""
    message: str
    """The optimiser's message."""
    complete: bool
    """false when the search was interrupted (Ctrl-C, exit 130): best is the best design found
    until then."""
    notes: list[str]
    """Interpretations the reader should know about."""
    spec: Spec
    """The spec as understood, in SI units."""
    figures: list[str] | None = Field(default=None, exclude_if=_absent_when_none)
    """With --plot: the figure files, relative to the report's folder (with -o); absent
    without --plot."""


Report = SolveReport | InfeasibleSolveReport | CheckReport | StaticsReport | StiffnessReport
"""A report of one spec."""
