"""The exact robust minimum: the preloads of least energy (or torque) that keep every actuator
above -epsilon at every pose of the task, by convex programs over the poses that bind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from preloadcli import tasks
from preloadcli.analysis.evaluation import (
    Evaluation,
    check_limits,
    evaluate_design,
    evaluate_design_fast,
)
from preloadcli.analysis.model import (
    FORCE_TOLERANCE,
    PoseModel,
    build_model,
    check_crossings,
    describe_pose,
    home_spring_angles,
    locate_pose,
    robot_of,
    task_with_boundary,
    torque_limits_of,
    wrench_cases_of,
    wrench_set_of,
)
from preloadcli.analysis.motion import motion_efforts
from preloadcli.analysis.paper_design import paper_method_refuses, paper_requirement
from preloadcli.analysis.solve_results import ActiveConstraint, RobustDetails, SolveResult
from preloadcli.analysis.springs import certified_limits, check_springs, is_real
from preloadcli.core.linalg import frobenius_condition, inverse
from preloadcli.core.robot import (
    FloatArray,
)
from preloadcli.core.statics import (
    wrench_rows,
)
from preloadcli.errors import InfeasibleError, SolverError, SpecError, TaskError
from preloadcli.solvers.robust import (
    BUILD_ROUNDING,
    PRELOAD_DECIMALS,
    Conflict,
    InfeasibleProblem,
    RobustProblem,
    RobustSolution,
    energy,
    stack_problems,
)
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.vocabulary import Method, Objective, PsiMode, SpringKind, TaskKind

#: The paper's method is computed beside a robust solve when its scan (a path's poses, a
#: workspace's boundary) has at most this many poses: about 0.4 s of stationary points. It
#: reuses the robust solve's model of those poses, and never evaluates the paper's design.
PAPER_COMPARISON_POSES = 200_000


#: Workspace: poses of the grid's coarse lattice in the first constraint sample.
_LATTICE_POSES = 4096


#: Workspace: poses added per actuator and round where the design falls short.
_ADDED_POSES = 32


#: Workspace: rounds of (solve, check every pose) at most.
_KERNEL_ROUNDS = 40


@dataclass(frozen=True, eq=False)
class _RobustTask:
    """What a robust solve is given: the spec, the task's poses (a workspace's grid poses, then
    its boundary's: ``grid_size`` of them first) and the home pose with its spring angles."""

    spec: Spec
    task: tasks.TaskPoses
    poses: FloatArray
    grid_size: int
    home: FloatArray
    psi_home: FloatArray


@dataclass(frozen=True)
class _RobustRun:
    """What a robust solve found, before it is reported."""

    problem: RobustProblem  # the rows the solver saw; pose_index refers to the task's poses
    solution: RobustSolution
    preloads: FloatArray  # as printed (rounded to PRELOAD_DECIMALS), or as solved
    rounded: bool
    evaluation: Evaluation
    sample_note: str = ""


def solve_robust(loaded: LoadedSpec, *, objective: Objective | str | None = None) -> SolveResult:
    """The exact minimum preload for the spec's objective (:mod:`preloadcli.solvers.robust`).

    Every (pose, actuator) pair of the task, a workspace's whole grid and boundary included, gives
    one linear constraint on the three mounted torques; the design meets ``-epsilon + margin``
    at every pose under every admissible wrench and the spring torque limits.

    Notes
    -----
    Printed designs pass ``check``: the solve aims at the margin plus a guard, for every row
    ``BUILD_ROUNDING * ||a_r||_1`` (the most rounding the preloads to
    :data:`~preloadcli.solvers.robust.PRELOAD_DECIMALS` decimals, and then building a spring
    from its printed assembly angle, can move that actuator force; about 4e-5 N for the paper's
    robot, growing as 1 / size) and ``BUILD_ROUNDING`` inside each spring torque limit, and the
    preloads are then rounded to those decimals: the design reported, printed and evaluated is
    the rounded one. Where the guard leaves no feasible
    point (a feasible set thinner than the printing), the unguarded optimum is reported
    unrounded, with a note.

    A path: the model of every pose is built once and every row given to the solver (it
    generates the rows that bind). A workspace: the rows of a sample (the boundary, a coarse
    lattice of the grid, refined around the poses where the design binds) go to the solver,
    and the fast check kernel evaluates the design at every pose; the poses where it falls
    short join the sample until none does. The design then passes the check at every pose, and
    its objective lies between the unguarded and the guarded optimum of the whole task (the
    rounding to the printed decimals aside; tested equal to the guarded optimum).
    """
    spec = loaded.spec
    goal = spec.objective if objective is None else Objective.parse(objective, "objective")
    task, poses, grid_size = task_with_boundary(loaded, "solve")
    home = tasks.home_pose(spec.task, task.poses)
    psi_home = home_spring_angles(spec, home)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    given = _RobustTask(spec, task, poses, grid_size, home, psi_home)
    run, scan_model, part_note = _robust_run(given, goal)
    solution, problem = run.solution, run.problem
    active, active_count = _active_constraints(problem, solution, poses)
    ordered = task.kind == TaskKind.path
    scan = poses if ordered else poses[grid_size:]
    paper_preloads, paper_energy, paper_note = _paper_beside(
        spec, scan, scan_model, ordered, psi_home
    )
    guard = float(np.max(problem.guard[solution.active], initial=0.0))
    notes = _robust_notes(spec, goal, poses, grid_size, run, part_note, guard)
    evaluation = run.evaluation
    return SolveResult(
        name=spec.name,
        method=Method.robust,
        psi_mode=PsiMode.exact,
        integration_steps=None,
        task_kind=task.kind,
        home_pose=home,
        home_pose_source=tasks.home_pose_source(spec.task),
        psi_home=psi_home,
        preloads=run.preloads,
        assembly_angles=run.preloads / stiffness,
        stiffness=stiffness,
        requirement=None,
        evaluation=evaluation,
        spec=spec,
        limits=check_limits(
            spec, evaluation, preloads=run.preloads, home_pose=home, ordered=ordered
        ),
        robust=RobustDetails(
            objective=goal,
            solver=solution.solver,
            energy=energy(run.preloads, stiffness),
            active=active,
            active_count=active_count,
            constraints=poses.size,  # a pose's entries: one per actuator
            paper_preloads=paper_preloads,
            paper_energy=paper_energy,
            paper_note=paper_note,
            guard=guard if run.rounded else 0.0,
            preloads=run.preloads,
        ),
        notes=notes,
    )


def _robust_run(given: _RobustTask, goal: Objective) -> tuple[_RobustRun, PoseModel, str]:
    """The robust optimum, solved again within a spring part's static limits where it leaves them.

    Returns the run, the model of the paper's scan (a path's poses, a workspace's boundary) and
    a note saying that the part's limits were kept ("" when they were not needed).

    Raises
    ------
    SpecError
        The problem is unbounded.
    InfeasibleError
        No preload meets the constraints (with the part's limits: why the free optimum fails them).
    """
    from preloadcli.solvers.robust import UnboundedProblem

    spec = given.spec

    def robust(limits: _Limits | None) -> tuple[_RobustRun, PoseModel]:
        if given.task.kind == TaskKind.path:
            return _robust_path(spec, given.task, given.poses, given.psi_home, goal, limits)
        return _robust_workspace(given, goal, limits)

    part_note = ""
    try:
        run, scan_model = robust(None)
        if is_real(spec):  # a spring part: keep its static limits (as the certified design does)
            part_limits = certified_limits(spec, run.preloads, None)
            if _leaves(run.evaluation, part_limits):
                free = run
                try:
                    run, scan_model = robust(part_limits)
                except InfeasibleError as error:
                    raise InfeasibleError(f"{error}. {_part_failure(spec, free)}") from None
                part_note = (
                    "The unconstrained optimum left the spring part's static limits (stress at "
                    "limits.stress_safety, winding direction, arbor): the solve kept them as "
                    "spring torque bounds (winding directions of that optimum's preloads)."
                )
    except UnboundedProblem as error:
        raise SpecError(str(error)) from None
    return run, scan_model, part_note


def _paper_beside(
    spec: Spec, scan: FloatArray, model: PoseModel, ordered: bool, psi_home: FloatArray
) -> tuple[FloatArray | None, float | None, str]:
    """The paper method's preloads and energy beside a robust solve, or why they are missing.

    Returns ``(preloads, energy, note)``: the preloads and energy are None, and the note says
    why, where the paper's method does not apply or was not computed (:func:`_paper_comparison`).
    """
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    try:
        paper = _paper_comparison(spec, scan, model, ordered, psi_home)
    except SpecError as error:
        return None, None, f"the paper's method does not apply: {error}"
    except _NotComputed as reason:
        return None, None, str(reason)
    return paper, energy(paper, stiffness), ""


def _robust_notes(
    spec: Spec,
    goal: Objective,
    poses: FloatArray,
    grid_size: int,
    run: _RobustRun,
    part_note: str,
    guard: float,
) -> tuple[str, ...]:
    """The notes of a robust solve: its constraints, the workspace's sample, the spring part's
    limits, and the printing guard (or why the preloads are unguarded)."""
    notes = [
        f"Robust method: the exact minimum of {goal} over {poses.size} (pose, actuator) "
        "constraints; every admissible wrench at every pose."
    ]
    if grid_size:
        notes.append(
            f"Workspace: {grid_size} grid poses and {len(poses) - grid_size} boundary "
            "poses constrain the design."
        )
    if run.sample_note:
        notes.append(run.sample_note)
    if part_note:
        notes.append(part_note)
    if run.rounded:
        unit = robot_of(spec).architecture.effort_unit
        notes.append(
            f"Preloads rounded to {PRELOAD_DECIMALS} decimals as printed; the solve aimed "
            f"{guard:.2g} {unit} inside the margin (at the binding constraints) so that the "
            "printed design passes check."
        )
    else:
        notes.append(
            "No design meets the limits with the printing guard (the feasible set is thinner "
            f"than the printing's rounding, {2 * BUILD_ROUNDING:g} N m): the preloads are the "
            "unguarded optimum, unrounded; use them at full precision (JSON report)."
        )
    return tuple(notes)


def _active_constraints(
    problem: RobustProblem, solution: RobustSolution, poses: FloatArray
) -> tuple[tuple[ActiveConstraint, ...], int]:
    """The constraints that bind at the optimum, and how many distinct backlash rows bind.

    The first 12 distinct backlash rows (:func:`_distinct_rows`) are listed, then every spring
    torque bound that binds.
    """
    binding = _distinct_rows(problem, poses, solution.active)
    active = [
        ActiveConstraint("backlash", int(problem.actuator[row]) + 1, poses[problem.pose_index[row]])
        for row in binding[:12]
    ] + [ActiveConstraint("spring limit", k + 1, None, side) for k, side in solution.active_bounds]
    return tuple(active), len(binding)


def _distinct_rows(problem: RobustProblem, poses: FloatArray, active: np.ndarray) -> list[int]:
    """The binding rows, one per (pose, actuator) in their order: a pose can be in the sample
    twice (a rectangle's corner is a grid and a boundary pose), its rows then bind together."""
    rows = np.asarray(active, dtype=np.int64)
    if rows.size == 0:
        return []
    # the same pose to 1e-12 m / rad (the grid and the boundary compute it apart)
    keys = np.column_stack([problem.actuator[rows], np.round(poses[problem.pose_index[rows]], 12)])
    first = np.unique(keys, axis=0, return_index=True)[1]
    return [int(row) for row in rows[np.sort(first)]]


def paper_method_needs_square(spec: Spec) -> str:
    """Why the paper's method (Sec. 4) does not take the spec's robot ("" when it does): Eq. 22
    inverts ``J_psi_q`` (springs x actuators), so it needs one spring per actuator."""
    robot = robot_of(spec)
    if robot.spring_count == robot.dof:
        return ""
    return (
        f"the paper's method needs one spring per actuator (Eq. 22 inverts J_psi_q): a "
        f"{robot.architecture.name} with springs at {robot.spring_location} has "
        f"{robot.spring_count} spring{'s' * (robot.spring_count > 1)} and {robot.dof} "
        "actuators; use method robust"
    )


class _NotComputed(Exception):
    """The paper comparison was not computed (why, in the message)."""


def _paper_comparison(
    spec: Spec, scan: FloatArray, model: PoseModel, ordered: bool, psi_home: FloatArray
) -> FloatArray:
    """The paper method's preloads (Eq. 31) from a model of its scan that the robust solve built.

    Raises SpecError where the method does not apply, _NotComputed where the scan is too long
    (:data:`PAPER_COMPARISON_POSES`).
    """
    reason = paper_method_refuses(spec) or paper_method_needs_square(spec)
    if reason:
        raise SpecError(reason)
    if len(scan) > PAPER_COMPARISON_POSES:
        raise _NotComputed(
            f"not computed for a scan of {len(scan)} poses (more than {PAPER_COMPARISON_POSES}); "
            "solve with method paper for it"
        )
    # the paper's method inverts J_psi_q (the robust model did not need it well conditioned)
    condition = frobenius_condition(model.j_psi_q, inverse(model.j_psi_q)[0])
    singular = ~(condition <= spec.analysis.condition_limit)
    if np.any(singular):
        index = int(np.argmax(singular))
        value = float(condition[index])
        size = f"Frobenius condition number {value:.3g}" if np.isfinite(value) else "no inverse"
        raise SpecError(
            f"{locate_pose('scanned pose', index, len(scan), scan[index])}: J_psi_q is singular or "
            f"nearly so ({size})"
        )
    return paper_requirement(spec, scan, model, ordered, psi_home)[1].preloads


_Limits = tuple[FloatArray | None, FloatArray | None]
"""Signed spring torque bounds ``(low, high)`` [N m], None where unbounded."""


def _part_failure(spec: Spec, run: _RobustRun) -> str:
    """How the optimum without the spring part's limits fails them, in words."""
    evaluation = run.evaluation
    check = check_springs(
        spec, run.preloads, evaluation.spring_torque_min, evaluation.spring_torque_max
    )
    reasons = () if check is None else check.reasons
    found = "; ".join(reasons) if reasons else "it leaves the part's torque interval"
    return f"The optimum without the spring part's static limits fails them: {found}"


def _leaves(evaluation: Evaluation, limits: _Limits) -> bool:
    """Whether a design's spring torques over the task leave the bounds ``limits``."""
    low, high = limits
    return bool(
        (high is not None and np.any(evaluation.spring_torque_max > high + 5e-10))
        or (low is not None and np.any(evaluation.spring_torque_min < low - 5e-10))
    )


def _solve_guarded(
    build: Callable[[float], RobustProblem],
    goal: str,
    poses: FloatArray,
    spec: Spec,
    *,
    part: bool = False,
) -> tuple[RobustProblem, RobustSolution, bool]:
    """Solve with the printing guard; without it where the guard leaves no feasible point.

    Returns the problem solved, its solution and whether the guard was kept.

    Raises
    ------
    InfeasibleError
        No preload meets the constraints even without the guard (the phase-1 certificate).
    SolverError
        The retry chain found no checked solution.
    """
    from preloadcli.solvers.robust import SolverFailure, solve_problem

    problem = build(BUILD_ROUNDING)
    try:
        try:
            return problem, solve_problem(problem, goal), True
        except InfeasibleProblem:
            problem = build(0.0)
            return problem, solve_problem(problem, goal), False
    except InfeasibleProblem as error:
        raise InfeasibleError(
            _explain_conflict(error.conflict, problem, poses, spec, part=part)
        ) from None
    except SolverFailure as error:
        raise SolverError(
            f"the robust problem could not be solved (a solver failure, not a verdict); tried: "
            f"{error}"
        ) from None


def _printed(solution: RobustSolution, rounded: bool) -> FloatArray:
    """The preloads as printed: rounded to the reports' decimals when the guard allows it."""
    if not rounded:
        return solution.preloads
    return np.round(solution.preloads, PRELOAD_DECIMALS)


def _rows_builder(
    spec: Spec,
    model: PoseModel,
    psi_home: FloatArray,
    pose_index: np.ndarray,
    travel: tuple[FloatArray, FloatArray] | None,
    torque_limits: _Limits | None = None,
    *,
    times: FloatArray | None,
) -> Callable[[float], RobustProblem]:
    """``rounding -> RobustProblem`` for the poses of a model (rows referring to the task's
    poses through ``pose_index``); the spring torque bounds ``torque_limits`` (signed
    ``(low, high)``), default the spec's."""
    from preloadcli.solvers.robust import build_problem

    rows = wrench_rows(model.j, model.j_inv)
    support = wrench_set_of(spec).support(rows)
    cases = wrench_cases_of(spec)
    case_load = np.max(rows @ cases.T, axis=-1) if len(cases) else None  # max_c r_i . w_c
    motion = motion_efforts(spec, robot_of(spec), model.poses, rows, times=times)
    if motion is not None:  # the motion's load adds to every wrench's (docs/dynamics.md)
        support = support + motion.total
        case_load = None if case_load is None else case_load + motion.total
    limits = spec.limits
    low, high = torque_limits_of(spec) if torque_limits is None else torque_limits

    def build(rounding: float) -> RobustProblem:
        problem = build_problem(
            model.j_psi_q,
            model.psi,
            psi_home,
            np.asarray(spec.springs.stiffness, dtype=np.float64),
            support,
            spec.actuators.epsilon,
            limits.margin,
            high,  # signed bounds: max_spring_torque a magnitude (torque_limits_of)
            low,
            case_load=case_load,
            rounding=rounding,
            travel_range=travel,
        )
        return replace(problem, pose_index=pose_index[problem.pose_index])

    return build


def _robust_path(
    spec: Spec,
    task: tasks.TaskPoses,
    poses: FloatArray,
    psi_home: FloatArray,
    goal: str,
    torque_limits: _Limits | None = None,
) -> tuple[_RobustRun, PoseModel]:
    """A path: every pose's rows to the solver, the design evaluated on the same model."""
    model = build_model(spec, poses, psi_home, ordered=True, springs_needed=False)
    check_crossings(spec, task, poses, 0, model.det)
    build = _rows_builder(
        spec, model, psi_home, np.arange(len(poses)), None, torque_limits, times=task.times
    )
    problem, solution, rounded = _solve_guarded(
        build, goal, poses, spec, part=torque_limits is not None
    )
    preloads = _printed(solution, rounded)
    evaluation = evaluate_design(
        model,
        np.asarray(spec.springs.stiffness, dtype=np.float64),
        preloads,
        psi_home,
        wrench_set_of(spec),
        spec.actuators.epsilon,
        wrench_cases_of(spec),
        motion=motion_efforts(
            spec, robot_of(spec), poses, wrench_rows(model.j, model.j_inv), times=task.times
        ),
    )
    return _RobustRun(problem, solution, preloads, rounded, evaluation), model


@dataclass(eq=False)
class _WorkspaceSample:
    """The poses of a workspace whose rows the solver sees, and the models built for them.

    Poses join the sample in pieces (each pose once), each piece with its model; ``travel`` is
    ``K dpsi`` over every pose of the last design checked (None before the first check).
    """

    given: _RobustTask
    goal: str
    torque_limits: _Limits | None
    pieces: list[tuple[np.ndarray, PoseModel]] = field(default_factory=list)
    travel: tuple[FloatArray, FloatArray] | None = None
    in_sample: np.ndarray = field(init=False)  # whether each of the task's poses is in it

    def __post_init__(self) -> None:
        self.in_sample = np.zeros(len(self.given.poses), dtype=bool)

    def validate(self) -> None:
        """The whole task's poses and crossings, as ``check`` validates them: before any verdict
        on a sample, an invalid task is reported as such, naming its first invalid pose."""
        given = self.given
        whole = evaluate_design_fast(
            given.spec,
            given.poses,
            given.home,
            given.psi_home,
            np.zeros(robot_of(given.spec).spring_count),
            ordered=False,
            times=None,
        )
        check_crossings(given.spec, given.task, given.poses, given.grid_size, whole.kept_det)

    def add(self, index: np.ndarray) -> None:
        """Add the poses ``index`` not yet in the sample, with their model (validating the whole
        task first where a pose has none)."""
        index = index[~self.in_sample[index]]
        if index.size:
            self.in_sample[index] = True
            try:
                given = self.given
                model = build_model(
                    given.spec,
                    given.poses[index],
                    given.psi_home,
                    ordered=False,
                    springs_needed=False,
                )
            except TaskError:
                self.validate()
                raise
            self.pieces.append((index, model))

    def solve(self) -> tuple[RobustProblem, RobustSolution, bool]:
        """The guarded solve of the sample's rows (:func:`_solve_guarded`)."""
        builders = [
            _rows_builder(
                self.given.spec,
                model,
                self.given.psi_home,
                index,
                self.travel,
                self.torque_limits,
                times=None,
            )
            for index, model in self.pieces
        ]
        return _solve_guarded(
            lambda rounding: stack_problems([build(rounding) for build in builders]),
            self.goal,
            self.given.poses,
            self.given.spec,
            part=self.torque_limits is not None,
        )


def _robust_workspace(
    given: _RobustTask, goal: str, torque_limits: _Limits | None = None
) -> tuple[_RobustRun, PoseModel]:
    """A workspace: a sample's rows to the solver, every pose checked by the fast kernel."""
    spec, task, poses, grid_size = given.spec, given.task, given.poses, given.grid_size
    home, psi_home = given.home, given.psi_home
    epsilon = spec.actuators.epsilon
    limits = spec.limits
    allowed = -epsilon + limits.margin - 0.5 * FORCE_TOLERANCE * max(1.0, epsilon)
    boundary = np.arange(grid_size, len(poses))
    assert spec.task.workspace is not None
    cells = _lattice_cells(task, spec.task.workspace.resolution)
    lattice, spacing = _coarse_lattice(cells, grid_size)
    sample = _WorkspaceSample(given, goal, torque_limits)

    sample.add(boundary)
    scan_model = sample.pieces[0][1] if sample.pieces else None
    sample.add(lattice)
    try:
        problem, solution, rounded = sample.solve()
        if spacing > 1:  # refine: the full-resolution grid around the poses that bind
            binding = np.unique(problem.pose_index[solution.active])
            sample.add(_neighbourhood(cells, binding[binding < grid_size], spacing))
            problem, solution, rounded = sample.solve()
    except (InfeasibleError, SolverError):
        sample.validate()
        raise
    passes = 0
    for _ in range(_KERNEL_ROUNDS):
        passes += 1
        preloads = _printed(solution, rounded)
        evaluation = evaluate_design_fast(
            spec, poses, home, psi_home, preloads, ordered=False, times=None
        )
        if passes == 1:
            check_crossings(spec, task, poses, grid_size, evaluation.kept_det)
        # K dpsi over every pose, from the kernel's torque range (tau_s = T - K dpsi)
        sample.travel = (
            preloads - evaluation.spring_torque_max,
            preloads - evaluation.spring_torque_min,
        )
        short = _shortfall(evaluation, allowed, limits.margin)
        over = _leaves(
            evaluation, torque_limits_of(spec) if torque_limits is None else torque_limits
        )
        if not np.any(short > 0.0) and not over:
            break
        for i in range(short.shape[1]):  # the poses where each actuator falls short most
            failing = np.flatnonzero((short[:, i] > 0.0) & ~sample.in_sample)
            sample.add(failing[np.argsort(-short[failing, i])[:_ADDED_POSES]])
        problem, solution, rounded = sample.solve()
    else:
        raise SolverError(
            f"the robust workspace solve did not settle in {_KERNEL_ROUNDS} rounds of checking "
            "every pose (a solver failure, not a verdict)"
        )
    assert scan_model is not None
    note = (
        f"The solver saw the rows of {int(sample.in_sample.sum())} of {len(poses)} poses (the "
        f"boundary, a lattice of the grid refined where the design binds, and the poses found "
        f"short); the fast check evaluated the design at every pose ({passes} pass(es))."
    )
    return _RobustRun(problem, solution, preloads, rounded, evaluation, note), scan_model


def _shortfall(evaluation: Evaluation, allowed: float, margin: float) -> FloatArray:
    """How far each actuator falls below what it must keep at each pose, ``(N, actuators)``:
    ``allowed`` under the worst admissible wrench, ``allowed - margin`` (that is, -epsilon) under
    every wrench case; > 0 where the design falls short."""
    short = allowed - evaluation.kept_forces  # > 0: below the margin
    for case in evaluation.cases:  # every case must keep the forces above -epsilon
        short = np.maximum(short, allowed - margin - case.kept_forces)
    return short


def _lattice_cells(task: tasks.TaskPoses, resolution: float) -> np.ndarray:
    """Integer lattice coordinates ``(M, 2)`` of a workspace's grid positions (the grid is
    square with spacing ``resolution``; :func:`preloadcli.tasks.workspace_grid`)."""
    xy = np.zeros((0, 2)) if task.grid_xy is None else task.grid_xy
    if xy.shape[0] == 0:
        return np.zeros((0, 2), dtype=np.int64)
    return np.rint((xy - xy.min(axis=0)) / resolution).astype(np.int64)


def _coarse_lattice(cells: np.ndarray, grid_size: int) -> tuple[np.ndarray, int]:
    """Grid poses on a coarser lattice (every ``spacing``-th grid point each way, at every
    orientation), about :data:`_LATTICE_POSES` of them, and that ``spacing``."""
    positions = cells.shape[0]
    if grid_size == 0 or positions == 0:
        return np.zeros(0, dtype=np.int64), 1
    orientations = grid_size // positions
    spacing = max(1, int(np.sqrt(grid_size / _LATTICE_POSES)))
    keep = np.flatnonzero(np.all(cells % spacing == 0, axis=1))
    index = (keep[None, :] + positions * np.arange(orientations)[:, None]).ravel()
    return index, spacing


def _neighbourhood(cells: np.ndarray, grid_poses: np.ndarray, spacing: int) -> np.ndarray:
    """Every grid pose within ``spacing`` lattice steps (each way) of the given grid poses, at
    their orientation."""
    if grid_poses.size == 0:
        return np.zeros(0, dtype=np.int64)
    positions = cells.shape[0]
    found = []
    for pose in grid_poses:  # the few poses where the design binds
        centre = cells[pose % positions]
        near = np.flatnonzero(np.all(np.abs(cells - centre) <= spacing, axis=1))
        found.append(near + positions * (pose // positions))
    return np.unique(np.concatenate(found))


def _explain_conflict(
    conflict: Conflict, problem: RobustProblem, poses: FloatArray, spec: Spec, *, part: bool = False
) -> str:
    """The phase-1 certificate in words: which poses, actuators and limits conflict (``part``:
    the torque bounds include the spring part's static limits)."""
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
    if part:  # the part's static limits, with the spec's own where it gives them
        given = {
            "upper": spec.limits.max_spring_torque is not None,
            "lower": spec.limits.min_spring_torque is not None
            or spec.limits.max_spring_torque is not None,
        }
        helical = spec.springs.kind is SpringKind.helical_torsion
        static = (
            f"part's static torque limit (stress at limits.stress_safety "
            f"{spec.limits.stress_safety:g}{', winding direction, arbor' if helical else ''})"
        )
        names = {
            side: f"{name} or its {static}" if given[side] else static
            for side, name in names.items()
        }
    parts += [f"spring {k + 1} {names[side]}" for k, side in conflict.bounds]
    margin = spec.limits.margin
    architecture = robot_of(spec).architecture
    unit = architecture.effort_unit
    required = f"-epsilon + margin = {-spec.actuators.epsilon + margin:g} {unit}"
    cases = " (and >= -epsilon under every wrench case)" if spec.wrench.cases else ""
    limited = spec.limits.max_spring_torque is not None or spec.limits.min_spring_torque is not None
    within = " within the spring limits" if limited or part or conflict.bounds else ""
    return (
        f"no preload keeps every actuator {architecture.effort_noun} >= {required} under every "
        "admissible wrench"
        f"{cases}{within} (short by at least {conflict.shortfall:.4g} {unit}); "
        "these constraints conflict: " + "; ".join(parts)
    )
