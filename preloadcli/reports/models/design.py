"""The reports of ``solve`` and ``check``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BeforeValidator, ConfigDict, Field

from preloadcli.reports.models.common import (
    ARRAYS,
    DesignReport,
    Pose,
    Poses,
    ReportHeader,
    ReportModel,
    ReportTrailer,
    Vector3,
    Wrenches,
    read,
)
from preloadcli.spec import Spec
from preloadcli.vocabulary import Method, Objective, PsiMode, TaskKind

# --- solve ---------------------------------------------------------------------------------------


def _none_if_empty(value: object) -> object:
    return value or None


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
    max_required_torque_pose: Poses
    """Per spring, the scanned pose of that maximum."""
    max_required_torque_wrench: Wrenches
    """Per spring, the stationary wrench selected there [N, N, N m]."""
    spring_travel_deg: Vector3
    """Per spring, the travel of Eq. 31's second term: how far its angle moves from the home
    pose over the scan [deg]."""
    max_spring_angle_pose: Poses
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
    active_constraints: list[ActiveConstraint] = read("active")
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


class _SolveHead(ReportHeader):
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


class SolveReport(ReportTrailer, DesignReport, _SolveHead):
    """The report of ``preload solve``: the solved preloads and the margins of that design."""

    model_config = ConfigDict(title="preloadcli solve report")


class InfeasibleSolveReport(ReportHeader):
    """The report of ``preload solve`` that found no design (exit 1): no preload meets the
    sampled constraints, or none is certified near the sampled optimum (``message`` says
    which)."""

    model_config = ConfigDict(title="preloadcli infeasible solve report")

    command: Literal["solve"]
    """The command that made the report."""
    method: Method
    """The design method that was asked for."""
    feasible: Literal[False]
    """false: no design was found (``message``: no preload meets the sampled constraints, or
    none is certified near the sampled optimum)."""
    passed: Literal[False]
    """false: there is no design to pass."""
    backlash_free: Literal[False]
    """false: there is no design that is."""
    message: str
    """Why: the constraints (poses, actuators, spring limits) that conflict, or how far from
    the sampled optimum no design was certified."""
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

    boundary_min_actuator_force: Vector3 = read("boundary_min_force")
    """Per actuator, the minimum worst-case effort over the boundary alone [effort_unit]."""
    area_min_actuator_force: Vector3 = read("area_min_force")
    """The same over the whole area, grid and boundary [effort_unit]."""
    boundary_finds_worst: Annotated[tuple[bool, ...], Field(min_length=2, max_length=3)]
    """Per actuator, the boundary's minimum equals the area's (within 1e-9 relative)."""
    assumption_holds: bool
    """boundary_finds_worst for every actuator."""


class MarginMap(ReportModel):
    """The margin at every grid pose of a workspace (also as CSV with --map)."""

    x: Annotated[list[float], ARRAYS]
    """Grid pose x [m]."""
    y: Annotated[list[float], ARRAYS]
    """Grid pose y [m]."""
    theta: Annotated[list[float], ARRAYS] | None
    """Grid pose orientation [rad]; null for a robot without orientation (a point end effector)."""
    margin: Annotated[list[float], ARRAYS]
    """The smallest worst-case actuator effort there, plus epsilon [effort_unit]."""
    limiting_actuator: Annotated[list[int], ARRAYS]
    """The actuator (1-based) of that smallest force."""


class MonteCarloReport(ReportModel):
    """An independent check of the closed-form worst case by sampling admissible wrenches."""

    samples_per_pose: int = read("samples")
    """Wrenches sampled (on the set's boundary) at every evaluated pose."""
    seed: int
    """Seed of the generator."""
    lowest_actuator_force: Vector3 = read("lowest_force")
    """Per actuator, the lowest effort found over every pose and sample [effort_unit]."""
    lowest_pose: Poses
    """Per actuator, where it was found."""
    lowest_wrench: Wrenches
    """Per actuator, the sampled wrench that gave it [N, N, N m]."""
    largest_gap: float
    """The largest sampled minimum minus closed-form minimum over poses and actuators
    [effort_unit]
    (>= 0 when sound; it shrinks as the sample count grows)."""
    sound: bool
    """No sampled effort fell below the closed-form worst case (beyond 1e-9 relative); false
    would be an internal error (exit 3)."""


class _CheckHead(ReportHeader):
    command: Literal["check"]
    """The command that made the report."""
    task: CheckTask
    """What the task is."""
    preload_source: str
    """Where the preloads came from: given (the --preloads option), a report file, or the
    spec's design section."""
    boundary_check: BoundaryCheck | None = read("boundary")
    """For a workspace, the Sec. 4.2 comparison; null for a path."""
    margin_map: MarginMap | None
    """For a workspace, the margin at every grid pose; null for a path, or when the grid is too
    large for a JSON report (see notes; --map writes it as CSV)."""
    monte_carlo: MonteCarloReport | None
    """With --monte-carlo N, the sampling check; null without."""


class CheckReport(ReportTrailer, DesignReport, _CheckHead):
    """The report of ``preload check``: a given design verified over the whole task."""

    model_config = ConfigDict(title="preloadcli check report")
