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

from dataclasses import dataclass, field

import numpy as np

from preloadcli import tasks
from preloadcli.core.integration import integrate_spring_angles
from preloadcli.core.jacobians import condition_number, jacobian, spring_jacobian
from preloadcli.core.preload import KKTRequirement, PaperPreload, kkt_requirements, paper_preload
from preloadcli.core.robot import (
    FloatArray,
    Geometry,
    LegKinematics,
    inverse_kinematics,
    reach,
    unwrap_along_path,
    wrap_near,
)
from preloadcli.core.statics import largest_scale, spring_torques, worst_case_margins
from preloadcli.core.wrench import WrenchSet
from preloadcli.errors import SpecError, TaskError
from preloadcli.spec import LoadedSpec, OrientationRange, Spec

#: Relative tolerance [-] below -epsilon that still counts as "at the threshold" when deciding
#: ``backlash_free``: forces are compared as ``tau_p >= -epsilon - TOLERANCE * max(1, epsilon)``.
FORCE_TOLERANCE = 1e-9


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
    """The admissible wrench set of a spec (the paper's norm ball, Eq. 2)."""
    return WrenchSet.norm_ball(spec.wrench.bound)


def describe_pose(pose: FloatArray) -> str:
    """A pose in the user's units: ``[12.000 mm, -4.000 mm, 0.000 deg]``."""
    x, y, theta = (float(v) for v in pose)
    return f"[{x * 1e3:.3f} mm, {y * 1e3:.3f} mm, {np.rad2deg(theta):.3f} deg]"


def _where(label: str, index: int, count: int, pose: FloatArray) -> str:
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
    """

    poses: FloatArray
    q: FloatArray
    psi: FloatArray
    j: FloatArray
    j_psi_q: FloatArray


def _validate_poses(spec: Spec, poses: FloatArray, label: str) -> None:
    """Raise TaskError naming the first pose no leg of the robot can reach."""
    geometry = geometry_of(spec)
    reached = reach(geometry, poses)
    bad = ~reached.reachable | ~np.isfinite(reached.discriminant)
    if np.any(bad):
        index, leg = np.argwhere(bad)[0]
        raise TaskError(
            f"{_where(label, index, len(poses), poses[index])}: leg {leg + 1} cannot reach it "
            f"(its platform joint is {reached.offset[index, leg] * 1e3:.3f} mm from the slider "
            f"line; the leg is {geometry.leg_length * 1e3:.3f} mm long)"
        )


def _check_model(
    spec: Spec,
    kin: LegKinematics,
    j: FloatArray,
    j_psi_q: FloatArray,
    label: str,
    springs_needed: bool,
) -> None:
    poses = kin.poses
    count = len(poses)
    stroke = spec.robot.stroke
    if stroke is not None:
        outside = (kin.q < stroke[0]) | (kin.q > stroke[1])
        if np.any(outside):
            index, leg = np.argwhere(outside)[0]
            raise TaskError(
                f"{_where(label, index, count, poses[index])}: slider {leg + 1} at "
                f"{kin.q[index, leg] * 1e3:.3f} mm leaves the stroke [{stroke[0] * 1e3:g} mm, "
                f"{stroke[1] * 1e3:g} mm] (robot.stroke)"
            )
    limit = spec.analysis.condition_limit
    checks = [("J", j)] + ([("J_psi_q", j_psi_q)] if springs_needed else [])
    for name, matrix in checks:
        finite = np.all(np.isfinite(matrix), axis=(-1, -2))
        cond = np.full(count, np.inf)
        cond[finite] = condition_number(matrix[finite])
        singular = ~(cond <= limit)
        if np.any(singular):
            index = int(np.argmax(singular))
            raise TaskError(
                f"{_where(label, index, count, poses[index])}: the robot is singular or nearly so "
                f"(condition number of {name} {cond[index]:.3g} exceeds analysis.condition_limit "
                f"{limit:.3g})"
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
    _validate_poses(spec, poses, label)
    geometry = geometry_of(spec)
    kin = inverse_kinematics(geometry, poses)
    if ordered:
        psi = unwrap_along_path(kin.psi)
        psi = psi + 2 * np.pi * np.round((psi_home - psi[0]) / (2 * np.pi))
    else:
        psi = wrap_near(kin.psi, psi_home)
    if integrated:
        kin = integrate_spring_angles(geometry, poses, psi[0])
        psi = kin.psi
    j = jacobian(kin)
    j_psi_q = spring_jacobian(kin, j)
    _check_model(spec, kin, j, j_psi_q, label, springs_needed)
    return PoseModel(poses=poses, q=kin.q, psi=psi, j=j, j_psi_q=j_psi_q)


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
        Largest bound of the wrench set for which the design stays backlash-free (None when it
        fails under zero wrench).
    wrench_set_backlash_free : bool
        ``min_actuator_force >= -epsilon`` for every actuator (the admissible set alone).
    backlash_free : bool
        Backlash-free under the admissible set and under every listed case: the verdict.
    epsilon : float
        The threshold [N].
    cases : tuple of CaseResult
        The particular wrenches of the spec.
    spring_torques : ndarray, shape (N, 3)
        Spring torques at each pose [N m].
    """

    poses: FloatArray
    forces: FloatArray
    min_actuator_force: FloatArray
    worst_index: np.ndarray
    worst_pose: FloatArray
    worst_wrench: FloatArray
    max_wrench_norm: float | None
    wrench_set_backlash_free: bool
    backlash_free: bool
    epsilon: float
    cases: tuple[CaseResult, ...]
    spring_torques: FloatArray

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
    margins = worst_case_margins(model.j, model.j_psi_q, tau_s, wrench_set)
    forces = margins.worst_force
    worst_index = np.argmin(forces, axis=0)
    actuators = np.arange(3)
    worst_rows = margins.rows[worst_index, actuators]  # (3, 3): row i of J^-T at i's worst pose
    threshold = epsilon + FORCE_TOLERANCE * max(1.0, epsilon)
    # Largest bound: -c - r.offset - s h0(r) >= -epsilon  <=>  s <= (epsilon - c - r.offset)/h0(r).
    numerator = threshold - margins.spring_share - margins.rows @ wrench_set.offset
    scale = largest_scale(numerator, wrench_set.unit_support(margins.rows))
    case_results = []
    for wrench in np.asarray(cases, dtype=np.float64).reshape(-1, 3):
        along = margins.rows @ wrench  # r_i . w  (N, 3)
        case_forces = -along - margins.spring_share  # Eq. 20 under this wrench
        case_index = np.argmin(case_forces, axis=0)
        case_results.append(
            CaseResult(
                wrench=wrench,
                min_force=case_forces[case_index, actuators],
                worst_pose=model.poses[case_index],
                backlash_free=bool(np.all(case_forces >= -threshold)),
                max_scale=largest_scale(threshold - margins.spring_share, along),
                forces=case_forces,
            )
        )
    min_force = forces[worst_index, actuators]
    set_free = bool(np.all(min_force >= -threshold))
    return Evaluation(
        poses=model.poses,
        forces=forces,
        min_actuator_force=min_force,
        worst_index=worst_index,
        worst_pose=model.poses[worst_index],
        worst_wrench=wrench_set.maximiser(worst_rows),
        max_wrench_norm=scale,
        wrench_set_backlash_free=set_free,
        backlash_free=set_free and all(case.backlash_free for case in case_results),
        epsilon=float(epsilon),
        cases=tuple(case_results),
        spring_torques=tau_s,
    )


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
    requirement : Requirement
        How the preloads were found.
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
    requirement: Requirement
    evaluation: Evaluation
    spec: Spec
    notes: tuple[str, ...] = field(default=())


def orientation_values(orientation: float | OrientationRange) -> FloatArray:
    """The orientation samples of a workspace [rad]."""
    if isinstance(orientation, OrientationRange):
        return np.linspace(orientation.min, orientation.max, orientation.samples)
    return np.array([float(orientation)])


def _scan_poses(loaded: LoadedSpec, psi_mode: str, steps: int) -> tuple[FloatArray, bool]:
    """The poses the paper's algorithm scans, and whether they are ordered along a path."""
    spec = loaded.spec
    task = spec.task
    budget = spec.analysis.max_poses
    if task.path is not None:
        path = task.path
        if psi_mode == "integrated" and path.csv is None:
            closed = path.circle is not None or (path.polyline is not None and path.polyline.closed)
            samples = steps if closed else steps + 1  # a closed path's last step returns to start
            poses = tasks.task_poses(
                task.model_copy(update={"path": path.model_copy(update={"samples": samples})}),
                loaded.base_dir,
                max_poses=budget,
            )
            return poses.poses, True
        return tasks.task_poses(task, loaded.base_dir, max_poses=budget).poses, True
    workspace = task.workspace
    assert workspace is not None
    region = workspace.region
    orientations = orientation_values(workspace.orientation)
    boundaries = [
        tasks.workspace_boundary(region, workspace.boundary_samples, float(theta)).poses
        for theta in orientations  # a handful of orientation samples, each a batched path
    ]
    return np.concatenate(boundaries, axis=0), False


def solve(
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
    task_poses = tasks.task_poses(spec.task, loaded.base_dir, max_poses=spec.analysis.max_poses)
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
        method=spec.method,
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
        notes=tuple(notes),
    )
