"""From a spec to results: poses, the model along them, the preload design and its margins.

This is the Python API the command line is built on::

    from preloadcli.analysis import solve
    from preloadcli.spec import load_spec

    result = solve(load_spec("specs/wei-simaan-2010-path.yaml"))
    result.preloads          # [N m], spring torques at the home pose

Everything here is in SI units; the spec layer has already converted the user's units.
Errors: :class:`~preloadcli.errors.SpecError` (and its :class:`~preloadcli.errors.TaskError`) for
bad input, naming the field or the task pose.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from preloadcli import tasks
from preloadcli.core.integration import integrate_spring_angles
from preloadcli.core.jacobians import jacobian, spring_jacobian
from preloadcli.core.kernel import check_kernel
from preloadcli.core.linalg import frobenius_condition, inverse3
from preloadcli.core.preload import KKTRequirement, PaperPreload, kkt_requirements, paper_preload
from preloadcli.core.robot import (
    FloatArray,
    Geometry,
    inverse_kinematics,
    reach,
    unwrap_along_path,
    wrap_near,
)
from preloadcli.core.statics import (
    largest_scale,
    spring_torques,
    worst_case_margins,
    wrench_rows,
)
from preloadcli.core.wrench import WrenchSet
from preloadcli.errors import InfeasibleError, SpecError, TaskError
from preloadcli.solvers.robust import Conflict, RobustProblem
from preloadcli.spec import LoadedSpec, Spec

#: Relative tolerance [-] below -epsilon that still counts as "at the threshold" when deciding
#: ``backlash_free``: forces are compared as ``tau_p >= -epsilon - TOLERANCE * max(1, epsilon)``.
FORCE_TOLERANCE = 1e-9


#: Memory each command keeps per task pose, relative to ``check``'s (about 100 bytes; measured
#: with benchmarks/run.py): the pose budget of a command is ``analysis.max_poses`` over this,
#: so that every command stays within about 1 GB at the default budget.
POSE_COST = {"check": 1, "solve": 10, "statics": 100, "stiffness": 100}


def pose_budget(spec: Spec, command: str) -> tuple[int, str]:
    """The pose budget of a command and how the message names it."""
    cost = POSE_COST[command]
    if cost == 1:
        return spec.analysis.max_poses, "analysis.max_poses"
    return max(1, spec.analysis.max_poses // cost), (
        f"analysis.max_poses / {cost}: {command} keeps about {cost} times the memory per pose "
        "of check"
    )


def task_poses_of(loaded: LoadedSpec, command: str) -> tasks.TaskPoses:
    """The spec's task poses within the command's pose budget."""
    budget, source = pose_budget(loaded.spec, command)
    return tasks.task_poses(loaded.spec.task, loaded.base_dir, budget, source)


def geometry_of(spec: Spec) -> Geometry:
    """The core :class:`Geometry` of a spec's robot."""
    robot = spec.robot
    return Geometry(
        base_radius=robot.base_radius,
        platform_radius=robot.platform_radius,
        leg_length=robot.leg_length,
        working_mode=tuple(int(s) for s in robot.working_mode),  # type: ignore[arg-type]
    )


def wrench_set_of(spec: Spec) -> WrenchSet:
    """The admissible wrench set of a spec, with its constant offset."""
    wrench = spec.wrench
    offset = np.asarray(wrench.offset, dtype=np.float64)
    kind = wrench.kind
    if kind == "norm_bound":
        return WrenchSet.norm_ball(wrench.bound, offset)  # Eq. 2, m = bound**2
    if kind == "force_bound":
        assert wrench.force_bound is not None and wrench.moment_bound is not None
        parameters = np.array([wrench.force_bound, wrench.moment_bound])
        return WrenchSet("force_moment", parameters, offset)
    values = getattr(wrench, kind)
    return WrenchSet(kind, np.asarray(values, dtype=np.float64), offset)


def describe_pose(pose: FloatArray) -> str:
    """A pose in the user's units: ``[12.000 mm, -4.000 mm, 0.000 deg]``."""
    x, y, theta = (float(v) for v in pose)
    return f"[{x * 1e3:.3f} mm, {y * 1e3:.3f} mm, {np.rad2deg(theta):.3f} deg]"


def _where(label: str, index: int, count: int, pose: FloatArray) -> str:
    if count == 1:
        return f"{label} at {describe_pose(pose)}"
    return f"{label} {index + 1} of {count} at {describe_pose(pose)}"


@dataclass(frozen=True)
class PoseModel:
    """The robot's kinematics along a set of poses.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        [m, m, rad].
    q : ndarray, shape (N, 3)
        Slider positions [m].
    psi : ndarray, shape (N, 3)
        Spring angles [rad], continuous with the home pose's (unwrapped along a path).
    j, j_psi_q : ndarray, shape (N, 3, 3)
        ``J`` (Eqs. 3-6) and ``J_psi_q`` (Eq. 9).
    j_inv : ndarray, shape (N, 3, 3)
        ``J^-1``.
    """

    poses: FloatArray
    q: FloatArray
    psi: FloatArray
    j: FloatArray
    j_psi_q: FloatArray
    j_inv: FloatArray


def _validate_poses(spec: Spec, poses: FloatArray, label: str, q: FloatArray | None = None) -> None:
    """Raise TaskError naming the first pose a leg of the robot cannot reach.

    ``q`` (slider positions from the inverse kinematics, NaN where a leg does not reach) saves
    recomputing the reach of every pose: only the first failing pose is looked at again.
    """
    geometry = geometry_of(spec)
    if q is not None:
        unreached = np.any(~np.isfinite(q), axis=-1)
        if not np.any(unreached):
            return
        candidates = np.array([int(np.argmax(unreached))])
    else:
        candidates = np.arange(len(poses))
    reached = reach(geometry, poses[candidates])
    bad = ~reached.reachable | ~np.isfinite(reached.discriminant)
    if np.any(bad):
        row, leg = np.argwhere(bad)[0]
        index = int(candidates[row])
        raise TaskError(
            f"{_where(label, index, len(poses), poses[index])}: leg {leg + 1} cannot reach it "
            f"(its platform joint is {reached.offset[row, leg] * 1e3:.3f} mm from the slider "
            f"line; the leg is {geometry.leg_length * 1e3:.3f} mm long)"
        )


def _check_stroke(spec: Spec, poses: FloatArray, q: FloatArray, label: str) -> None:
    """Raise TaskError naming the first pose where a slider leaves ``robot.stroke``."""
    stroke = spec.robot.stroke
    if stroke is None:
        return
    outside = (q < stroke[0]) | (q > stroke[1])
    if np.any(outside):
        index, leg = np.argwhere(outside)[0]
        raise TaskError(
            f"{_where(label, index, len(poses), poses[index])}: slider {leg + 1} at "
            f"{q[index, leg] * 1e3:.3f} mm leaves the stroke [{stroke[0] * 1e3:g} mm, "
            f"{stroke[1] * 1e3:g} mm] (robot.stroke)"
        )


def _check_condition(
    spec: Spec, poses: FloatArray, name: str, condition: FloatArray, label: str
) -> None:
    """Raise TaskError naming the first pose whose condition number exceeds the limit."""
    limit = spec.analysis.condition_limit
    singular = ~(condition <= limit)  # NaN and inf count as singular
    if np.any(singular):
        index = int(np.argmax(singular))
        raise TaskError(
            f"{_where(label, index, len(poses), poses[index])}: the robot is singular or nearly "
            f"so (Frobenius condition number of {name} {condition[index]:.3g} exceeds "
            f"analysis.condition_limit {limit:.3g})"
        )


def build_model(
    spec: Spec,
    poses: FloatArray,
    psi_home: FloatArray,
    *,
    ordered: bool,
    label: str = "task pose",
    springs_needed: bool = True,
    integrated: bool = False,
) -> PoseModel:
    """Kinematics, Jacobians and validation at a batch of poses.

    Parameters
    ----------
    spec : Spec
        The robot and analysis options.
    poses : ndarray, shape (N, 3)
        [m, m, rad].
    psi_home : ndarray, shape (3,)
        Spring angles at the home pose [rad]; the result's angles are made continuous with them.
    ordered : bool
        True for a path (angles unwrapped along it), False for a set of workspace poses
        (each angle taken within pi of the home pose's).
    label : str
        How errors name a pose ("task pose 3 of 360 at [...]").
    springs_needed : bool
        Also require ``J_psi_q`` to be well conditioned (the paper's method inverts it).
    integrated : bool
        Spring angles by forward Euler along the path (the diagnostic of
        :mod:`preloadcli.core.integration`) instead of exact inverse kinematics.

    Raises
    ------
    TaskError
        A pose no leg can reach, a slider out of its stroke, or a (nearly) singular pose.
    """
    poses = np.asarray(poses, dtype=np.float64)
    geometry = geometry_of(spec)
    kin = inverse_kinematics(geometry, poses)
    _validate_poses(spec, poses, label, kin.q)
    if ordered:
        psi = unwrap_along_path(kin.psi)
        psi = psi + 2 * np.pi * np.round((psi_home - psi[0]) / (2 * np.pi))
    else:
        psi = wrap_near(kin.psi, psi_home)
    if integrated:
        kin = integrate_spring_angles(geometry, poses, psi[0])
        psi = kin.psi
    j = jacobian(kin)
    j_inv = inverse3(j)[0]
    j_psi_q = spring_jacobian(kin, j, j_inv)
    _check_stroke(spec, poses, kin.q, label)
    _check_condition(spec, poses, "J", frobenius_condition(j, j_inv), label)
    if springs_needed:
        jpsi_inv = inverse3(j_psi_q)[0]
        _check_condition(spec, poses, "J_psi_q", frobenius_condition(j_psi_q, jpsi_inv), label)
    return PoseModel(poses=poses, q=kin.q, psi=psi, j=j, j_psi_q=j_psi_q, j_inv=j_inv)


def home_spring_angles(spec: Spec, home_pose: FloatArray) -> FloatArray:
    """Spring angles at the home pose by exact inverse kinematics [rad]."""
    pose = np.asarray(home_pose, dtype=np.float64).reshape(1, 3)
    _validate_poses(spec, pose, "home pose")
    return inverse_kinematics(geometry_of(spec), pose).psi[0]


@dataclass(frozen=True)
class CaseResult:
    """Margins under one particular wrench of ``wrench.cases``.

    Attributes
    ----------
    wrench : ndarray, shape (3,)
        [N, N, N m].
    min_force : ndarray, shape (3,)
        Per actuator, the smallest force over the task under this wrench [N].
    worst_pose : ndarray, shape (3, 3)
        Per actuator, the pose of that minimum.
    backlash_free : bool
        Every force stays at or above ``-epsilon``.
    max_scale : float or None
        Largest ``s >= 0`` for which ``s * wrench`` keeps the design backlash-free; ``inf`` when
        no actuator force falls along this wrench, None when even ``s = 0`` fails.
    forces : ndarray, shape (N, 3)
        Actuator forces at every pose [N].
    """

    wrench: FloatArray
    min_force: FloatArray
    worst_pose: FloatArray
    backlash_free: bool
    max_scale: float | None
    forces: FloatArray


@dataclass(frozen=True)
class Evaluation:
    """Backlash margins of a mounted design over a set of poses.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        The evaluated poses.
    forces : ndarray, shape (N, 3)
        Worst-case actuator force at each pose over the admissible wrench set [N].
    min_actuator_force : ndarray, shape (3,)
        Per actuator, the minimum of ``forces`` [N].
    worst_index : ndarray, shape (3,)
        Index of that minimum.
    worst_pose : ndarray, shape (3, 3)
        Per actuator, the pose of that minimum.
    worst_wrench : ndarray, shape (3, 3)
        Per actuator, the admissible wrench that produces it [N, N, N m].
    max_wrench_norm : float or None
        For a norm-bound set: the largest bound for which the design stays backlash-free (None
        when it fails even under zero wrench, or for the other kinds of set).
    max_wrench_scale : float or None
        The largest factor on the spec's set (its centred part; the offset kept) for which the
        design stays backlash-free; None when even the offset alone fails.
    wrench_set_backlash_free : bool
        ``min_actuator_force >= -epsilon`` for every actuator (the admissible set alone).
    backlash_free : bool
        Backlash-free under the admissible set and under every listed case: the verdict.
    epsilon : float
        The threshold [N].
    cases : tuple of CaseResult
        The particular wrenches of the spec.
    spring_torque_min, spring_torque_max : ndarray, shape (3,)
        Per spring, the extreme torques over the task [N m].
    spring_torques : ndarray, shape (N, 3) or None
        Spring torques at each pose [N m] (None from the fused kernel, which keeps memory
        bounded).
    """

    poses: FloatArray
    forces: FloatArray
    min_actuator_force: FloatArray
    worst_index: np.ndarray
    worst_pose: FloatArray
    worst_wrench: FloatArray
    max_wrench_norm: float | None
    max_wrench_scale: float | None
    wrench_set_backlash_free: bool
    backlash_free: bool
    epsilon: float
    cases: tuple[CaseResult, ...]
    spring_torque_min: FloatArray
    spring_torque_max: FloatArray
    spring_torques: FloatArray | None

    @property
    def failing_actuators(self) -> list[int]:
        """Actuators (1-based) whose force can fall below ``-epsilon`` (set or any case)."""
        limit = -self.epsilon - FORCE_TOLERANCE * max(1.0, self.epsilon)
        lowest = np.min(
            np.vstack([self.min_actuator_force] + [case.min_force for case in self.cases]), axis=0
        )
        return [i + 1 for i in range(3) if lowest[i] < limit]


def evaluate_design(
    model: PoseModel,
    stiffness: FloatArray,
    preloads: FloatArray,
    psi_home: FloatArray,
    wrench_set: WrenchSet,
    epsilon: float,
    cases: FloatArray,
) -> Evaluation:
    """Worst-case and per-case actuator forces of a mounted design (Eq. 20), in closed form.

    Parameters
    ----------
    model : PoseModel
        The task's poses and Jacobians.
    stiffness : ndarray, shape (3,)
        ``K_S,i`` [N m/rad].
    preloads : ndarray, shape (3,)
        Spring torques at the home pose [N m].
    psi_home : ndarray, shape (3,)
        Spring angles at the home pose [rad].
    wrench_set : WrenchSet
        The admissible wrenches.
    epsilon : float
        Backlash threshold [N] (Eq. 1).
    cases : ndarray, shape (C, 3)
        Particular wrenches [N, N, N m].
    """
    stiffness = np.asarray(stiffness, dtype=np.float64)
    tau_s = spring_torques(stiffness, np.asarray(preloads, dtype=np.float64), model.psi, psi_home)
    margins = worst_case_margins(model.j, model.j_psi_q, tau_s, wrench_set, model.j_inv)
    cases = np.asarray(cases, dtype=np.float64).reshape(-1, 3)
    threshold = _threshold(epsilon)
    share = margins.spring_share
    along = [margins.rows @ wrench for wrench in cases]  # r_i . w per case, (N, 3)
    numerator = threshold - share - margins.rows @ wrench_set.offset
    return _summarise(
        poses=model.poses,
        forces=margins.worst_force,
        case_forces=[-a - share for a in along],  # Eq. 20 under each case
        unit_scale=largest_scale(numerator, wrench_set.unit_support(margins.rows)),
        case_scales=[largest_scale(threshold - share, a) for a in along],
        rows_at=lambda index: margins.rows[index],
        wrench_set=wrench_set,
        epsilon=epsilon,
        cases=cases,
        torque_range=(tau_s.min(axis=0), tau_s.max(axis=0)),
        tau_s=tau_s,
    )


def _threshold(epsilon: float) -> float:
    """``epsilon`` plus the comparison tolerance: forces >= ``-threshold`` are backlash-free."""
    return epsilon + FORCE_TOLERANCE * max(1.0, epsilon)


def _summarise(
    *,
    poses: FloatArray,
    forces: FloatArray,
    case_forces: list[FloatArray] | FloatArray,
    unit_scale: float | None,
    case_scales: list[float | None],
    rows_at: Callable[[np.ndarray], FloatArray],
    wrench_set: WrenchSet,
    epsilon: float,
    cases: FloatArray,
    torque_range: tuple[FloatArray, FloatArray],
    tau_s: FloatArray | None,
) -> Evaluation:
    """Reduce per-pose forces and the scale bounds to the report's minima and verdicts.

    ``unit_scale`` is the largest size of the unit-size centred set that keeps every force at
    or above ``-epsilon``; ``case_scales`` the same factor per case; ``rows_at(index)`` returns
    rows ``r`` of ``J^-T`` at the given pose indices (for the worst wrenches).
    """
    worst_index = np.argmin(forces, axis=0)
    actuators = np.arange(3)
    worst_rows = rows_at(worst_index)[actuators, actuators]  # row i of J^-T at i's worst pose
    threshold = _threshold(epsilon)
    size = wrench_set.size
    set_scale = None if unit_scale is None or size == 0 else unit_scale / size
    case_results = []
    for wrench, case_force, case_scale in zip(cases, case_forces, case_scales, strict=True):
        case_index = np.argmin(case_force, axis=0)
        minimum = case_force[case_index, actuators]
        case_results.append(
            CaseResult(
                wrench=wrench,
                min_force=minimum,
                worst_pose=poses[case_index],
                backlash_free=bool(np.all(minimum >= -threshold)),
                max_scale=case_scale,
                forces=case_force,
            )
        )
    min_force = forces[worst_index, actuators]
    set_free = bool(np.all(min_force >= -threshold))
    return Evaluation(
        poses=poses,
        forces=forces,
        min_actuator_force=min_force,
        worst_index=worst_index,
        worst_pose=poses[worst_index],
        worst_wrench=wrench_set.maximiser(worst_rows),
        max_wrench_norm=unit_scale if wrench_set.kind == "norm_bound" else None,
        max_wrench_scale=set_scale,
        wrench_set_backlash_free=set_free,
        backlash_free=set_free and all(case.backlash_free for case in case_results),
        epsilon=float(epsilon),
        cases=tuple(case_results),
        spring_torque_min=torque_range[0],
        spring_torque_max=torque_range[1],
        spring_torques=tau_s,
    )


def evaluate_design_fast(
    spec: Spec,
    poses: FloatArray,
    home_pose: FloatArray,
    psi_home: FloatArray,
    preloads: FloatArray,
    *,
    ordered: bool,
    label: str = "task pose",
    progress: Callable[[int, int], None] | None = None,
) -> Evaluation:
    """:func:`build_model` and :func:`evaluate_design` in one pass of the fused kernel.

    Same validation (reach, stroke, singularity of ``J``) and the same results as the reference
    pair (tested equal), in bounded memory: only the per-pose forces are kept
    (``Evaluation.spring_torques`` is None; the torque range is there).
    """
    poses = np.asarray(poses, dtype=np.float64)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    preloads = np.asarray(preloads, dtype=np.float64)
    wrench_set = wrench_set_of(spec)
    cases = np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, 3)
    out = check_kernel(
        geometry_of(spec),
        poses,
        np.asarray(home_pose, dtype=np.float64),
        psi_home,
        stiffness,
        preloads,
        wrench_set,
        cases,
        threshold=_threshold(spec.actuators.epsilon),
        ordered=ordered,
        stroke=spec.robot.stroke,
        condition_limit=spec.analysis.condition_limit,
        progress=progress,
    )
    if out.first_unreachable >= 0:  # name it with its reach
        index = out.first_unreachable
        _validate_poses(spec, poses, label, q=_nan_row(len(poses), index))
    if out.first_out_of_stroke[0] >= 0:
        index = out.first_out_of_stroke[0]
        kin = inverse_kinematics(geometry_of(spec), poses[index : index + 1])
        q = np.zeros((len(poses), 3))
        q[index] = kin.q[0]
        _check_stroke(spec, poses, q, label)
    if out.first_singular >= 0:
        condition = np.zeros(len(poses))
        condition[out.first_singular] = out.first_singular_condition
        _check_condition(spec, poses, "J", condition, label)

    def rows_at(index: np.ndarray) -> FloatArray:
        few = build_model(spec, poses[index], psi_home, ordered=False, springs_needed=False)
        return wrench_rows(few.j, few.j_inv)

    return _summarise(
        poses=poses,
        forces=out.worst_force,
        case_forces=out.case_forces,
        unit_scale=out.set_scale,
        case_scales=out.case_scales,
        rows_at=rows_at,
        wrench_set=wrench_set,
        epsilon=spec.actuators.epsilon,
        cases=cases,
        torque_range=(out.spring_torque_min, out.spring_torque_max),
        tau_s=None,
    )


def _nan_row(count: int, index: int) -> FloatArray:
    """Slider positions that mark pose ``index`` (only) as unreached."""
    q = np.zeros((count, 3))
    q[index] = np.nan
    return q


@dataclass(frozen=True)
class Requirement:
    """The paper's per-pose requirement along the scanned path, and where Eq. 31 took its maxima.

    Attributes
    ----------
    poses : ndarray, shape (M, 3)
        The scanned poses (the path, or a workspace's boundary).
    kkt : KKTRequirement
        Per-pose ``dzeta`` and the selected stationary wrench.
    eq31 : PaperPreload
        The maxima and the preloads of Eq. 31.
    psi : ndarray, shape (M, 3)
        Spring angles along the scan [rad].
    """

    poses: FloatArray
    kkt: KKTRequirement
    eq31: PaperPreload
    psi: FloatArray


@dataclass(frozen=True)
class SolveResult:
    """The outcome of ``preload solve``.

    Attributes
    ----------
    name : str
        The spec's name.
    method : str
        ``"paper"``.
    psi_mode : str
        ``"exact"`` or ``"integrated"`` (the diagnostic; ``integration_steps`` Euler steps).
    integration_steps : int or None
        Euler steps in integrated mode.
    task_kind : str
        ``"path"`` or ``"workspace"``.
    home_pose : ndarray, shape (3,)
        Where the springs are mounted [m, m, rad].
    psi_home : ndarray, shape (3,)
        Spring angles there [rad].
    preloads : ndarray, shape (3,)
        Spring torques at the home pose [N m].
    assembly_angles : ndarray, shape (3,)
        Wind-up of each spring from its free angle at the home pose [rad].
    stiffness : ndarray, shape (3,)
        ``K_S,i`` [N m/rad].
    requirement : Requirement or None
        How the paper's method found the preloads (None for the robust method).
    robust : RobustDetails or None
        The robust method's optimum, active constraints and the paper's method beside it.
    limits : LimitsCheck
        The design limits (margin, spring torques) at the solved design.
    evaluation : Evaluation
        The margins of the mounted design over the task.
    spec : Spec
        The spec as understood.
    notes : tuple of str
        Interpretations the reader should know about.
    """

    name: str
    method: str
    psi_mode: str
    integration_steps: int | None
    task_kind: str
    home_pose: FloatArray
    psi_home: FloatArray
    preloads: FloatArray
    assembly_angles: FloatArray
    stiffness: FloatArray
    requirement: Requirement | None
    evaluation: Evaluation
    spec: Spec
    limits: LimitsCheck
    robust: RobustDetails | None = None
    notes: tuple[str, ...] = field(default=())

    @property
    def passed(self) -> bool:
        """Backlash-free and within every design limit: the exit-0 verdict."""
        return self.evaluation.backlash_free and self.limits.ok


def _scan_poses(loaded: LoadedSpec, psi_mode: str, steps: int) -> tuple[FloatArray, bool]:
    """The poses the paper's algorithm scans, and whether they are ordered along a path."""
    spec = loaded.spec
    task = spec.task
    budget, source = pose_budget(spec, "solve")
    if task.path is not None:
        path = task.path
        if psi_mode == "integrated" and path.csv is None:
            closed = path.circle is not None or (path.polyline is not None and path.polyline.closed)
            samples = steps if closed else steps + 1  # a closed path's last step returns to start
            poses = tasks.task_poses(
                task.model_copy(update={"path": path.model_copy(update={"samples": samples})}),
                loaded.base_dir,
                max_poses=budget,
                budget_source=source,
            )
            return poses.poses, True
        return tasks.task_poses(task, loaded.base_dir, budget, source).poses, True
    workspace = task.workspace
    assert workspace is not None
    region = workspace.region
    orientations = tasks.workspace_orientations(workspace)
    boundaries = [
        tasks.workspace_boundary(region, workspace.boundary_samples, float(theta)).poses
        for theta in orientations  # a handful of orientation samples, each a batched path
    ]
    return np.concatenate(boundaries, axis=0), False


def solve(
    loaded: LoadedSpec,
    *,
    method: str | None = None,
    objective: str | None = None,
    psi_mode: str | None = None,
    steps: int | None = None,
) -> SolveResult:
    """Required preloads and the margins of that design, by the spec's (or the given) method.

    Parameters
    ----------
    loaded : LoadedSpec
        The spec and the folder its relative file names refer to.
    method : {"robust", "paper"}, optional
        Overrides the spec's ``method``.
    objective : {"energy", "max_torque", "sum"}, optional
        Overrides the spec's ``objective`` (robust method).
    psi_mode, steps : optional
        The paper method's psi mode and Euler steps (see :func:`solve_paper`).

    Raises
    ------
    SpecError
        Bad input, or an option that does not apply to the method.
    InfeasibleError
        Robust method: no preload meets every constraint (the message names the conflict).
    """
    spec = loaded.spec
    chosen = method or spec.method
    if chosen not in ("robust", "paper"):
        raise SpecError(f"method {chosen!r}: must be robust or paper")
    if chosen == "paper":
        return solve_paper(loaded, psi_mode=psi_mode, steps=steps)
    if (psi_mode or spec.analysis.psi_mode) == "integrated":
        raise SpecError(
            "psi mode integrated: the diagnostic applies to method paper only (use --method paper)"
        )
    return solve_robust(loaded, objective=objective)


def solve_paper(
    loaded: LoadedSpec, *, psi_mode: str | None = None, steps: int | None = None
) -> SolveResult:
    """Required preloads by the paper's algorithm (Sec. 4) and the margins of that design.

    Parameters
    ----------
    loaded : LoadedSpec
        The spec and the folder its relative file names refer to.
    psi_mode : {"exact", "integrated"}, optional
        Overrides ``analysis.psi_mode``.
    steps : int, optional
        Overrides ``analysis.integration_steps``.

    Notes
    -----
    Path: every pose of the path is scanned (Sec. 4.1); Eq. 31 refers the spring travel to the
    home pose (the path's first pose unless ``task.home_pose`` is given). Workspace: the paper's
    reading of Sec. 4.2, the boundary is scanned as a path (at each orientation sample); the home
    pose is included in the spring-travel maximum so that Eq. 31's travel is never negative. The
    margins are then evaluated with exact kinematics over the whole task (the path as sampled in
    the spec; for a workspace its grid and its boundary).
    """
    spec = loaded.spec
    mode = psi_mode or spec.analysis.psi_mode
    n_steps = steps if steps is not None else spec.analysis.integration_steps
    if mode not in ("exact", "integrated"):
        raise SpecError(f"psi mode {mode!r}: must be exact or integrated")
    if n_steps < 2:
        raise SpecError(f"integration steps {n_steps}: must be >= 2")
    if mode == "integrated" and spec.task.path is None:
        raise SpecError("analysis.psi_mode: integrated applies to a task.path only")
    if spec.wrench.kind != "norm_bound":
        raise SpecError(
            f"method paper: the paper's algorithm (Eqs. 22-30) needs a norm-bound wrench set "
            f"(wrench.norm_bound or wrench.reference), not wrench.{spec.wrench.kind}; use "
            "method robust"
        )
    if np.any(np.asarray(spec.wrench.offset) != 0.0):
        raise SpecError(
            "method paper: wrench.offset is not part of the paper's algorithm; use method robust"
        )
    task_poses = task_poses_of(loaded, "solve")
    home_pose = tasks.home_pose(spec.task, task_poses.poses)
    psi_home = home_spring_angles(spec, home_pose)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)

    scan, ordered = _scan_poses(loaded, mode, n_steps)
    scan_model = build_model(
        spec, scan, psi_home, ordered=ordered, label="scanned pose", integrated=mode == "integrated"
    )
    kkt = kkt_requirements(
        scan_model.j, scan_model.j_psi_q, stiffness, spec.actuators.epsilon, spec.wrench.bound
    )
    missing = ~np.all(np.isfinite(kkt.dzeta), axis=-1)
    if np.any(missing):
        index = int(np.argmax(missing))
        raise TaskError(
            f"{_where('scanned pose', index, len(scan), scan[index])}: the paper's Lagrangian "
            "problem (Eqs. 22-30) has no stationary point here"
        )
    psi_for_travel = scan_model.psi if ordered else np.vstack([scan_model.psi, psi_home])
    eq31 = paper_preload(kkt.dzeta, psi_for_travel, psi_home, stiffness)

    if task_poses.kind == "workspace":
        verify_poses = np.concatenate([task_poses.poses, scan], axis=0)
    else:
        verify_poses = task_poses.poses
    verify = build_model(
        spec, verify_poses, psi_home, ordered=task_poses.kind == "path", springs_needed=False
    )
    evaluation = evaluate_design(
        verify,
        stiffness,
        eq31.preloads,
        psi_home,
        wrench_set_of(spec),
        spec.actuators.epsilon,
        np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, 3),
    )
    notes = []
    if mode == "integrated":
        notes.append(
            f"Diagnostic integrated-psi mode: spring angles by forward Euler of Eq. 9 over "
            f"{n_steps} steps of the path (conventions.md, 'How close'); the margins use exact "
            "kinematics."
        )
    if task_poses.kind == "workspace":
        notes.append(
            "Workspace: preloads from its boundary scanned as a path (the paper's Sec. 4.2); "
            "margins evaluated over the whole grid and the boundary."
        )
    return SolveResult(
        name=spec.name,
        method="paper",
        psi_mode=mode,
        integration_steps=n_steps if mode == "integrated" else None,
        task_kind=task_poses.kind,
        home_pose=home_pose,
        psi_home=psi_home,
        preloads=eq31.preloads,
        assembly_angles=eq31.assembly_angles,
        stiffness=stiffness,
        requirement=Requirement(poses=scan, kkt=kkt, eq31=eq31, psi=scan_model.psi),
        evaluation=evaluation,
        spec=spec,
        limits=check_limits(spec, evaluation),
        notes=tuple(notes),
    )


@dataclass(frozen=True)
class DesignPreloads:
    """A design to check: spring torques at a home pose, and where they came from.

    Attributes
    ----------
    preloads : ndarray, shape (3,)
        Spring torques at the home pose [N m].
    home_pose : ndarray, shape (3,) or None
        Where they are stated, if the source says (a report, ``design.home_pose``).
    source : str
        ``"the --preloads option"``, ``"report FILE"`` or ``"spec design"``.
    """

    preloads: FloatArray
    home_pose: FloatArray | None
    source: str


def preloads_from_text(text: str) -> DesignPreloads:
    """Three spring torques from ``"T1,T2,T3"`` (N m, or strings with units such as ``0.6 N*m``).

    Raises
    ------
    SpecError
        Not three valid torques; the message names ``--preloads``.
    """
    from preloadcli.spec.units import parse_quantity

    parts = [part.strip() for part in text.split(",")]
    if len(parts) != 3 or not all(parts):
        raise SpecError(
            f"--preloads {text!r}: give three spring torques T1,T2,T3 in N m (e.g. "
            "0.6048,0.8102,0.9913 or '0.6 N*m,0.8 N*m,1 N*m') or a solve report .json"
        )
    values = []
    for index, part in enumerate(parts):
        try:
            number: object = float(part)
        except ValueError:
            number = part
        try:
            values.append(parse_quantity(number, "moment"))
        except ValueError as error:
            raise SpecError(f"--preloads: torque {index + 1} ({part!r}): {error}") from None
    return DesignPreloads(np.array(values), None, "the --preloads option")


def preloads_from_report(path: Path) -> DesignPreloads:
    """Preloads and their home pose from a ``preload solve`` (or ``check``) JSON report."""
    import json

    try:
        document = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as error:
        raise SpecError(f"--preloads {path}: cannot read it ({error.strerror})") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise SpecError(f"--preloads {path}: not a JSON report ({error})") from None
    preloads = document.get("preloads") if isinstance(document, dict) else None
    home = document.get("home_pose") if isinstance(document, dict) else None
    if not _is_vector(preloads) or not (home is None or _is_vector(home)):
        raise SpecError(
            f"--preloads {path}: expected a preloadcli report with 'preloads' (three numbers) "
            "and 'home_pose' ([x, y, theta])"
        )
    return DesignPreloads(
        np.asarray(preloads, dtype=np.float64),
        None if home is None else np.asarray(home, dtype=np.float64),
        f"report {path}",
    )


def _is_vector(value: object) -> bool:
    return (
        isinstance(value, list)
        and len(value) == 3
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        and all(np.isfinite(float(v)) for v in value)
    )


def preloads_from_spec(spec: Spec) -> DesignPreloads:
    """The spec's ``design`` section: preloads, or assembly angles times the spring rates."""
    design = spec.design
    if design is None:
        raise SpecError(
            "design: missing; give --preloads T1,T2,T3 (or a solve report .json) or a design "
            "section with preloads or assembly_angles"
        )
    if design.preloads is not None:
        preloads = np.asarray(design.preloads, dtype=np.float64)
    else:
        assert design.assembly_angles is not None
        preloads = np.asarray(spec.springs.stiffness) * np.asarray(design.assembly_angles)
    home = None if design.home_pose is None else np.asarray(design.home_pose, dtype=np.float64)
    return DesignPreloads(preloads, home, "spec design")


@dataclass(frozen=True)
class BoundaryComparison:
    """The paper's Sec. 4.2 assumption tested: does the boundary hold the worst pose?

    Attributes
    ----------
    boundary_min_force : ndarray, shape (3,)
        Per actuator, the minimum worst-case force over the boundary alone [N].
    area_min_force : ndarray, shape (3,)
        The same over the whole area (grid and boundary) [N].
    boundary_finds_worst : ndarray of bool, shape (3,)
        True where the boundary's minimum equals the area's (within 1e-9 N relative).
    """

    boundary_min_force: FloatArray
    area_min_force: FloatArray
    boundary_finds_worst: np.ndarray


@dataclass(frozen=True)
class MonteCarloResult:
    """An independent check of the closed-form worst case by sampling admissible wrenches.

    Attributes
    ----------
    samples : int
        Wrenches sampled at every evaluated pose.
    seed : int
        Seed of the generator.
    lowest_force : ndarray, shape (3,)
        Per actuator, the lowest force found over all poses and samples [N].
    lowest_pose : ndarray, shape (3, 3)
        Where it was found.
    lowest_wrench : ndarray, shape (3, 3)
        The sampled wrench that gave it.
    largest_gap : float
        Largest ``sampled minimum - closed-form minimum`` over poses and actuators [N] (>= 0
        when sound; it shrinks as the sample count grows).
    sound : bool
        No sampled force fell below the closed-form worst case (beyond 1e-9 N relative).
    """

    samples: int
    seed: int
    lowest_force: FloatArray
    lowest_pose: FloatArray
    lowest_wrench: FloatArray
    largest_gap: float
    sound: bool


@dataclass(frozen=True)
class CheckResult:
    """The outcome of ``preload check``.

    Attributes
    ----------
    name : str
        The spec's name.
    task_kind : str
        ``"path"`` or ``"workspace"``.
    home_pose, psi_home : ndarray, shape (3,)
        Where the springs are mounted [m, m, rad] and their angles there [rad].
    preloads, assembly_angles, stiffness : ndarray, shape (3,)
        [N m], [rad], [N m/rad].
    preload_source : str
        Where the preloads came from.
    evaluation : Evaluation
        Margins over every evaluated pose (for a workspace: grid and boundary).
    boundary : BoundaryComparison or None
        For a workspace, the Sec. 4.2 comparison.
    grid_size : int
        For a workspace, the number of grid poses (the first ``grid_size`` evaluated poses).
    monte_carlo : MonteCarloResult or None
        With ``--monte-carlo N``.
    spec : Spec
        The spec as understood.
    limits : LimitsCheck
        The spec's design limits at this design.
    notes : tuple of str
        What the reader should know.
    """

    name: str
    task_kind: str
    home_pose: FloatArray
    psi_home: FloatArray
    preloads: FloatArray
    assembly_angles: FloatArray
    stiffness: FloatArray
    preload_source: str
    evaluation: Evaluation
    boundary: BoundaryComparison | None
    grid_size: int
    monte_carlo: MonteCarloResult | None
    spec: Spec
    limits: LimitsCheck
    notes: tuple[str, ...] = field(default=())

    @property
    def passed(self) -> bool:
        """Backlash-free and within every design limit: the exit-0 verdict."""
        return self.evaluation.backlash_free and self.limits.ok


def sample_wrench_surface(
    wrench_set: WrenchSet, count: int, rng: np.random.Generator
) -> FloatArray:
    """``count`` wrenches on the boundary of the admissible set, ``(count, 3)``, offset added.

    A linear function is least on a convex set's boundary, so sampling the boundary is the
    sharpest sampling test; every sample is admissible. The samplers are written from each
    set's definition, independently of its support function.
    """
    p = wrench_set.parameters
    if wrench_set.kind in ("norm_bound", "ellipsoid"):
        g = rng.normal(size=(count, 3))
        unit = g / np.linalg.norm(g, axis=-1, keepdims=True)  # uniform on the unit sphere
        centred = p * unit
    elif wrench_set.kind == "box":
        centred = rng.uniform(-1.0, 1.0, size=(count, 3)) * p
        face = rng.integers(0, 3, size=count)  # push one coordinate to a face of the box
        side = rng.choice([-1.0, 1.0], size=count)
        centred[np.arange(count), face] = side * p[face]
    elif wrench_set.kind == "force_moment":
        angle = rng.uniform(0.0, 2 * np.pi, size=count)
        radius = p[0] * np.sqrt(rng.uniform(0.0, 1.0, size=count))
        moment = rng.uniform(-p[1], p[1], size=count)
        rim = rng.random(count) < 0.5  # half on the force rim, half on the moment caps
        radius = np.where(rim, p[0], radius)
        moment = np.where(rim, moment, p[1] * np.sign(moment))
        centred = np.column_stack([radius * np.cos(angle), radius * np.sin(angle), moment])
    else:
        raise ValueError(f"unknown wrench set kind {wrench_set.kind!r}")
    return centred + wrench_set.offset


def monte_carlo_check(
    model: PoseModel,
    tau_s: FloatArray,
    wrench_set: WrenchSet,
    closed_form: FloatArray,
    samples: int,
    seed: int,
    chunk: int = 1_000_000,
) -> MonteCarloResult:
    """Sample admissible wrenches at every pose and solve Eq. 20 directly for the forces.

    Independent of the closed form: the forces come from ``J^T (tau_p + J_psi_q^T tau_s) = -w'``
    solved pose by pose (batched), not from the support function. ``closed_form`` is the
    closed-form worst-case force per pose, ``(N, 3)``.
    """
    from preloadcli.core.statics import actuator_forces

    rng = np.random.default_rng(seed)
    n = model.poses.shape[0]
    lowest = np.full(3, np.inf)
    lowest_pose = np.zeros((3, 3))
    lowest_wrench = np.zeros((3, 3))
    largest_gap = -np.inf
    per_block = max(1, chunk // max(samples, 1))
    for start in range(0, n, per_block):  # chunks of poses bound the memory
        stop = min(n, start + per_block)
        m = stop - start
        wrenches = sample_wrench_surface(wrench_set, m * samples, rng).reshape(m, samples, 3)
        forces = actuator_forces(
            np.repeat(model.j[start:stop], samples, axis=0),
            np.repeat(model.j_psi_q[start:stop], samples, axis=0),
            np.repeat(tau_s[start:stop], samples, axis=0),
            wrenches.reshape(-1, 3),
        ).reshape(m, samples, 3)
        block_min = forces.min(axis=1)  # (m, 3)
        largest_gap = max(largest_gap, float(np.max(block_min - closed_form[start:stop])))
        flat = forces.reshape(-1, 3)
        where = np.argmin(flat, axis=0)
        for i in range(3):  # three actuators
            if flat[where[i], i] < lowest[i]:
                lowest[i] = flat[where[i], i]
                lowest_pose[i] = model.poses[start + where[i] // samples]
                lowest_wrench[i] = wrenches.reshape(-1, 3)[where[i]]
    tolerance = FORCE_TOLERANCE * max(1.0, float(np.max(np.abs(closed_form))))
    sound = bool(np.all(lowest >= closed_form.min(axis=0) - tolerance))
    return MonteCarloResult(
        samples=samples,
        seed=seed,
        lowest_force=lowest,
        lowest_pose=lowest_pose,
        lowest_wrench=lowest_wrench,
        largest_gap=largest_gap,
        sound=sound,
    )


def check(
    loaded: LoadedSpec,
    design: DesignPreloads | None = None,
    *,
    monte_carlo: int = 0,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> CheckResult:
    """Verify a design over the whole task: closed-form worst case, cases, margins.

    Parameters
    ----------
    loaded : LoadedSpec
        The spec.
    design : DesignPreloads, optional
        The preloads to check; default: the spec's ``design`` section.
    monte_carlo : int
        Wrenches to sample at every pose for the independent check (0: none).
    seed : int
        Seed of the Monte Carlo generator.
    progress : callable, optional
        ``progress(done, total)`` poses evaluated, for a progress display.

    Notes
    -----
    Home pose: ``design.home_pose`` if given, else the home pose the preloads' source states (a
    solve report), else ``task.home_pose``, else the task's start (a path's first pose, a
    workspace's centre). A workspace is evaluated over its whole area (grid at the stated
    resolution, at every orientation sample) and its boundary; the boundary's minimum is
    compared with the area's (the paper's Sec. 4.2 assumption).
    """
    spec = loaded.spec
    if monte_carlo < 0:
        raise SpecError(f"--monte-carlo {monte_carlo}: must be >= 0")
    chosen = design if design is not None else preloads_from_spec(spec)
    if not np.all(np.isfinite(chosen.preloads)):
        raise SpecError(f"preloads {chosen.preloads.tolist()}: must be finite numbers")
    task, poses, grid_size = _task_with_boundary(loaded, "check")
    notes = []
    if spec.design is not None and spec.design.home_pose is not None:
        home = np.asarray(spec.design.home_pose, dtype=np.float64)
    elif chosen.home_pose is not None:
        home = chosen.home_pose
        notes.append(f"Springs mounted at the home pose of the {chosen.source}.")
    else:
        home = tasks.home_pose(spec.task, task.poses)
    psi_home = home_spring_angles(spec, home)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    wrench_set = wrench_set_of(spec)

    boundary = None
    if grid_size:
        assert spec.task.workspace is not None
        notes.append(
            f"Workspace: {grid_size} grid poses at {spec.task.workspace.resolution * 1e3:g} mm "
            f"and {len(poses) - grid_size} boundary poses evaluated."
        )
    evaluation = evaluate_design_fast(
        spec,
        poses,
        home,
        psi_home,
        chosen.preloads,
        ordered=task.kind == "path",
        progress=progress,
    )
    if task.kind == "workspace":
        boundary_min = evaluation.forces[grid_size:].min(axis=0)
        area_min = evaluation.min_actuator_force
        tolerance = FORCE_TOLERANCE * np.maximum(1.0, np.abs(area_min))
        boundary = BoundaryComparison(
            boundary_min_force=boundary_min,
            area_min_force=area_min,
            boundary_finds_worst=boundary_min <= area_min + tolerance,
        )
    mc = None
    if monte_carlo > 0:
        solves = monte_carlo * len(poses)
        if solves > spec.analysis.max_poses:
            raise SpecError(
                f"--monte-carlo {monte_carlo}: {monte_carlo} wrenches at each of {len(poses)} "
                f"poses is {solves} statics solves, beyond the pose budget of "
                f"{spec.analysis.max_poses} (analysis.max_poses); raise analysis.max_poses or "
                "lower --monte-carlo"
            )
        model = build_model(
            spec, poses, psi_home, ordered=task.kind == "path", springs_needed=False
        )
        tau_s = spring_torques(stiffness, chosen.preloads, model.psi, psi_home)
        mc = monte_carlo_check(model, tau_s, wrench_set, evaluation.forces, monte_carlo, seed)
    return CheckResult(
        name=spec.name,
        task_kind=task.kind,
        home_pose=home,
        psi_home=psi_home,
        preloads=chosen.preloads,
        assembly_angles=chosen.preloads / stiffness,
        stiffness=stiffness,
        preload_source=chosen.source,
        evaluation=evaluation,
        boundary=boundary,
        grid_size=grid_size,
        monte_carlo=mc,
        spec=spec,
        limits=check_limits(spec, evaluation),
        notes=tuple(notes),
    )


@dataclass(frozen=True)
class LimitsCheck:
    """The spec's design limits at a design.

    Attributes
    ----------
    margin : float
        Required margin above ``-epsilon`` [N].
    min_margin : float
        Achieved: the smallest actuator force over the task and wrench set plus epsilon [N].
    meets_margin : bool
        ``min_margin >= margin`` (within the force tolerance).
    spring_torque_min, spring_torque_max : ndarray, shape (3,)
        Per spring, the smallest and largest torque over the task [N m].
    meets_torque_limits : bool
        Within ``limits.min_spring_torque`` / ``max_spring_torque`` where given.
    """

    margin: float
    min_margin: float
    meets_margin: bool
    spring_torque_min: FloatArray
    spring_torque_max: FloatArray
    meets_torque_limits: bool

    @property
    def ok(self) -> bool:
        """Every limit met."""
        return self.meets_margin and self.meets_torque_limits


def check_limits(spec: Spec, evaluation: Evaluation) -> LimitsCheck:
    """Compare a design's margins and spring torques with ``spec.limits``."""
    limits = spec.limits
    min_margin = float(np.min(evaluation.min_actuator_force) + evaluation.epsilon)
    tolerance = FORCE_TOLERANCE * max(1.0, evaluation.epsilon)
    low = evaluation.spring_torque_min
    high = evaluation.spring_torque_max
    torque_ok = True
    if limits.max_spring_torque is not None:
        torque_ok &= bool(np.all(high <= np.asarray(limits.max_spring_torque) + 1e-9))
    if limits.min_spring_torque is not None:
        torque_ok &= bool(np.all(low >= np.asarray(limits.min_spring_torque) - 1e-9))
    return LimitsCheck(
        margin=limits.margin,
        min_margin=min_margin,
        meets_margin=min_margin >= limits.margin - tolerance,
        spring_torque_min=low,
        spring_torque_max=high,
        meets_torque_limits=torque_ok,
    )


@dataclass(frozen=True)
class ActiveConstraint:
    """A constraint that binds at the robust optimum.

    Attributes
    ----------
    kind : str
        ``"backlash"`` (an actuator at ``-epsilon + margin``) or ``"spring limit"``.
    actuator : int
        Actuator or spring, 1-based.
    pose : ndarray, shape (3,) or None
        The pose of a backlash constraint.
    detail : str
        ``"upper"`` / ``"lower"`` for a spring limit, "" otherwise.
    """

    kind: str
    actuator: int
    pose: FloatArray | None
    detail: str = ""


@dataclass(frozen=True)
class RobustDetails:
    """What the robust method adds to a solve report.

    Attributes
    ----------
    objective : str
        ``energy``, ``max_torque`` or ``sum``.
    solver : str
        Solver and status.
    energy : float
        Elastic energy of the springs at the home pose [J] (the paper's F).
    active : tuple of ActiveConstraint
        The binding constraints (most binding first, at most 12).
    active_count : int
        How many constraint rows bind in all.
    constraints : int
        (pose, actuator) constraints of the problem.
    paper_preloads : ndarray or None
        The paper method's preloads for the same spec [N m] (None where it does not apply).
    paper_energy : float or None
        Their energy [J].
    paper_note : str
        Why there is no paper comparison, if there is none.
    """

    objective: str
    solver: str
    energy: float
    active: tuple[ActiveConstraint, ...]
    active_count: int
    constraints: int
    paper_preloads: FloatArray | None
    paper_energy: float | None
    paper_note: str = ""


def _task_with_boundary(
    loaded: LoadedSpec, command: str
) -> tuple[tasks.TaskPoses, FloatArray, int]:
    """The task's poses, plus a workspace's boundary (at every orientation sample); and the
    number of grid poses, which come first (0 for a path)."""
    spec = loaded.spec
    task = task_poses_of(loaded, command)
    if task.kind != "workspace":
        return task, task.poses, 0
    workspace = spec.task.workspace
    assert workspace is not None
    edge = np.concatenate(
        [
            tasks.workspace_boundary(workspace.region, workspace.boundary_samples, float(t)).poses
            for t in tasks.workspace_orientations(workspace)  # a few orientation samples
        ]
    )
    return task, np.concatenate([task.poses, edge]), len(task)


def solve_robust(loaded: LoadedSpec, *, objective: str | None = None) -> SolveResult:
    """The exact minimum preload for the spec's objective (:mod:`preloadcli.solvers.robust`).

    Every (pose, actuator) pair of the task, a workspace's whole grid and boundary included, gives
    one linear constraint on the three mounted torques; the design meets ``-epsilon + margin``
    at every pose under every admissible wrench and the spring torque limits.
    """
    from preloadcli.solvers.robust import (
        InfeasibleProblem,
        UnboundedProblem,
        build_problem,
        energy,
        solve_problem,
    )

    spec = loaded.spec
    goal = objective or spec.objective
    if goal not in ("energy", "max_torque", "sum"):
        raise SpecError(f"objective {goal!r}: must be energy, max_torque or sum")
    task, poses, grid_size = _task_with_boundary(loaded, "solve")
    home = tasks.home_pose(spec.task, task.poses)
    psi_home = home_spring_angles(spec, home)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    wrench_set = wrench_set_of(spec)
    model = build_model(spec, poses, psi_home, ordered=task.kind == "path", springs_needed=False)
    support = wrench_set.support(wrench_rows(model.j, model.j_inv))
    limits = spec.limits
    problem = build_problem(
        model.j_psi_q,
        model.psi,
        psi_home,
        stiffness,
        support,
        spec.actuators.epsilon,
        limits.margin,
        None if limits.max_spring_torque is None else np.asarray(limits.max_spring_torque),
        None if limits.min_spring_torque is None else np.asarray(limits.min_spring_torque),
    )
    try:
        solution = solve_problem(problem, goal)
    except InfeasibleProblem as error:
        raise InfeasibleError(_explain_conflict(error.conflict, problem, poses, spec)) from None
    except UnboundedProblem as error:
        raise SpecError(str(error)) from None
    except RuntimeError as error:
        raise InfeasibleError(f"the robust problem could not be solved: {error}") from None
    evaluation = evaluate_design(
        model,
        stiffness,
        solution.preloads,
        psi_home,
        wrench_set,
        spec.actuators.epsilon,
        np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, 3),
    )
    active = [
        ActiveConstraint("backlash", int(problem.actuator[row]) + 1, poses[problem.pose_index[row]])
        for row in solution.active[:12]
    ] + [ActiveConstraint("spring limit", k + 1, None, side) for k, side in solution.active_bounds]
    paper_preloads, paper_energy, paper_note = None, None, ""
    try:
        paper = solve_paper(loaded)
        paper_preloads = paper.preloads
        paper_energy = energy(paper.preloads, stiffness)
    except (SpecError, InfeasibleError) as error:
        paper_note = f"the paper's method does not apply: {error}"
    notes = [
        f"Robust method: the exact minimum of {goal} over {len(problem.b)} (pose, actuator) "
        "constraints; every admissible wrench at every pose."
    ]
    if grid_size:
        notes.append(
            f"Workspace: {grid_size} grid poses and {len(poses) - grid_size} boundary "
            "poses constrain the design."
        )
    return SolveResult(
        name=spec.name,
        method="robust",
        psi_mode="exact",
        integration_steps=None,
        task_kind=task.kind,
        home_pose=home,
        psi_home=psi_home,
        preloads=solution.preloads,
        assembly_angles=solution.preloads / stiffness,
        stiffness=stiffness,
        requirement=None,
        evaluation=evaluation,
        spec=spec,
        limits=check_limits(spec, evaluation),
        robust=RobustDetails(
            objective=goal,
            solver=solution.solver,
            energy=energy(solution.preloads, stiffness),
            active=tuple(active),
            active_count=len(solution.active),
            constraints=len(problem.b),
            paper_preloads=paper_preloads,
            paper_energy=paper_energy,
            paper_note=paper_note,
        ),
        notes=tuple(notes),
    )


def _explain_conflict(
    conflict: Conflict, problem: RobustProblem, poses: FloatArray, spec: Spec
) -> str:
    """The phase-1 certificate in words: which poses, actuators and limits conflict."""
    parts = []
    seen: set[tuple[int, int]] = set()
    for row in conflict.rows:
        key = (int(problem.pose_index[row]), int(problem.actuator[row]))
        if key in seen:
            continue
        seen.add(key)
        parts.append(f"actuator {key[1] + 1} at {describe_pose(poses[key[0]])}")
        if len(parts) == 6:
            break
    names = {"upper": "limits.max_spring_torque", "lower": "limits.min_spring_torque"}
    parts += [f"spring {k + 1} {names[side]}" for k, side in conflict.bounds]
    margin = spec.limits.margin
    required = f"-epsilon + margin = {-spec.actuators.epsilon + margin:g} N"
    return (
        f"no preload keeps every actuator force >= {required} under every admissible wrench "
        f"within the spring limits (short by at least {conflict.shortfall:.4g} N); these "
        "constraints conflict: " + "; ".join(parts)
    )
