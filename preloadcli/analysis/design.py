"""``preload solve``: the paper's algorithm (Sec. 4, Eq. 31) and the exact robust minimum."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from preloadcli import tasks
from preloadcli.analysis.evaluation import Evaluation, LimitsCheck, check_limits, evaluate_design

#: Relative tolerance [-] below -epsilon that still counts as "at the threshold" when deciding
#: ``backlash_free``: forces are compared as ``tau_p >= -epsilon - TOLERANCE * max(1, epsilon)``.
from preloadcli.analysis.model import (
    build_model,
    check_crossings,
    describe_pose,
    home_spring_angles,
    locate_pose,
    pose_budget,
    task_poses_of,
    task_with_boundary,
    workspace_edge,
    wrench_set_of,
)
from preloadcli.analysis.verdict import judge
from preloadcli.core.preload import KKTRequirement, PaperPreload, kkt_requirements, paper_preload
from preloadcli.core.robot import (
    FloatArray,
)
from preloadcli.core.statics import (
    wrench_rows,
)
from preloadcli.errors import InfeasibleError, SpecError, TaskError
from preloadcli.solvers.robust import Conflict, RobustProblem
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.vocabulary import Method, Objective, PsiMode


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
        """Backlash-free and within every design limit: the exit-0 verdict (:func:`judge`)."""
        return judge(self.evaluation, self.limits).passed


def _scan_poses(loaded: LoadedSpec, psi_mode: PsiMode, steps: int) -> tuple[FloatArray, bool]:
    """The poses the paper's algorithm scans, and whether they are ordered along a path."""
    spec = loaded.spec
    task = spec.task
    budget, source = pose_budget(spec, "solve")
    if task.path is not None:
        path = task.path
        if psi_mode == PsiMode.integrated and path.csv is None:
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
    assert task.workspace is not None
    return workspace_edge(task.workspace), False


def solve(
    loaded: LoadedSpec,
    *,
    method: Method | str | None = None,
    objective: Objective | str | None = None,
    psi_mode: PsiMode | str | None = None,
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
    chosen = spec.method if method is None else Method.parse(method, "method")
    if chosen is Method.paper:
        return solve_paper(loaded, psi_mode=psi_mode, steps=steps)
    if (psi_mode or spec.analysis.psi_mode) == PsiMode.integrated:
        raise SpecError(
            "psi mode integrated: the diagnostic applies to method paper only (choose method paper)"
        )
    return solve_robust(loaded, objective=objective)


def solve_paper(
    loaded: LoadedSpec, *, psi_mode: PsiMode | str | None = None, steps: int | None = None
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
    mode = spec.analysis.psi_mode if psi_mode is None else PsiMode.parse(psi_mode, "psi_mode")
    n_steps = steps if steps is not None else spec.analysis.integration_steps
    if n_steps < 2:
        raise SpecError(f"integration steps {n_steps}: must be >= 2")
    if mode is PsiMode.integrated and spec.task.path is None:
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
        spec,
        scan,
        psi_home,
        ordered=ordered,
        label="scanned pose",
        integrated=mode is PsiMode.integrated,
    )
    kkt = kkt_requirements(
        scan_model.j, scan_model.j_psi_q, stiffness, spec.actuators.epsilon, spec.wrench.bound
    )
    missing = ~np.all(np.isfinite(kkt.dzeta), axis=-1)
    if np.any(missing):
        index = int(np.argmax(missing))
        raise TaskError(
            f"{locate_pose('scanned pose', index, len(scan), scan[index])}: the paper's Lagrangian "
            "problem (Eqs. 22-30) has no stationary point here"
        )
    psi_for_travel = scan_model.psi if ordered else np.vstack([scan_model.psi, psi_home])
    eq31 = paper_preload(kkt.dzeta, psi_for_travel, psi_home, stiffness)

    if task_poses.kind == "workspace":
        verify_poses = np.concatenate([task_poses.poses, scan], axis=0)
    else:
        verify_poses = task_poses.poses
    if mode is PsiMode.exact and ordered and np.array_equal(scan, verify_poses):
        verify = scan_model  # a path scanned as sampled: its model, validated the stricter way
    else:
        verify = build_model(
            spec, verify_poses, psi_home, ordered=task_poses.kind == "path", springs_needed=False
        )
    grid_size = len(task_poses) if task_poses.kind == "workspace" else 0
    check_crossings(spec, task_poses, verify_poses, grid_size, verify.det)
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
    if mode is PsiMode.integrated:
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
        method=Method.paper,
        psi_mode=mode,
        integration_steps=n_steps if mode is PsiMode.integrated else None,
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


def solve_robust(loaded: LoadedSpec, *, objective: Objective | str | None = None) -> SolveResult:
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
    goal = spec.objective if objective is None else Objective.parse(objective, "objective")
    task, poses, grid_size = task_with_boundary(loaded, "solve")
    home = tasks.home_pose(spec.task, task.poses)
    psi_home = home_spring_angles(spec, home)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    wrench_set = wrench_set_of(spec)
    model = build_model(spec, poses, psi_home, ordered=task.kind == "path", springs_needed=False)
    check_crossings(spec, task, poses, grid_size, model.det)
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
        method=Method.robust,
        psi_mode=PsiMode.exact,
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
