"""``preload solve``: the paper's algorithm (Sec. 4, Eq. 31) and the exact robust minimum."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from preloadcli import tasks
from preloadcli.analysis.certification import (
    CertificationResult,
    ToleranceSample,
    budget_of,
    certify_design,
    design_certified,
    sample_tolerances,
    tolerances_of,
)
from preloadcli.analysis.evaluation import (
    Evaluation,
    LimitsCheck,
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
    pose_budget,
    robot_of,
    task_poses_of,
    task_with_boundary,
    torque_limits_of,
    workspace_edge,
    wrench_set_of,
)
from preloadcli.analysis.motion import has_motion, motion_efforts
from preloadcli.analysis.results import (
    CertificationPrice,
    MountedDesign,
    PaperComparison,
    TaskSummary,
)
from preloadcli.analysis.springs import certified_limits, check_springs, is_real
from preloadcli.analysis.verdict import tolerance_robots
from preloadcli.core.certifier_problem import Budget
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.linalg import frobenius_condition, inverse3
from preloadcli.core.preload import KKTRequirement, PaperPreload, kkt_requirements, paper_preload
from preloadcli.core.robot import (
    FloatArray,
)
from preloadcli.core.statics import (
    wrench_rows,
)
from preloadcli.errors import InfeasibleError, SolverError, SpecError, TaskError
from preloadcli.solvers.certified import CertifiedDesign, InfeasibleRows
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
from preloadcli.vocabulary import Method, Objective, PsiMode, SpringKind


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
    stiffness: FloatArray
    """``K_S`` [N m/rad]."""
    home_pose: FloatArray
    """The home pose [m, m, rad]."""
    psi_home: FloatArray
    """The spring angles there [rad]."""

    @property
    def scanned_poses(self) -> int:
        """Poses scanned."""
        return int(self.poses.shape[0])

    @property
    def max_required_torque(self) -> FloatArray:
        """Per spring, the largest torque the stationary points require, ``K_S`` times the
        first term of Eq. 31 [N m]."""
        return self.stiffness * self.eq31.max_requirement

    @property
    def max_required_torque_pose(self) -> FloatArray:
        """Per spring, the scanned pose of that maximum."""
        return self.poses[self.eq31.max_requirement_index]

    @property
    def max_required_torque_wrench(self) -> FloatArray:
        """Per spring, the stationary wrench selected there [N, N, N m]."""
        return self.kkt.wrench[self.eq31.max_requirement_index, :]

    @property
    def spring_travel_deg(self) -> FloatArray:
        """Per spring, the travel of Eq. 31's second term [deg]."""
        return np.rad2deg(self.eq31.travel)

    @property
    def max_spring_angle_pose(self) -> FloatArray:
        """Per spring, the pose of that largest travel (the scan, then the home pose)."""
        return np.vstack([self.poses, self.home_pose[None]])[self.eq31.travel_index]

    @property
    def spring_angles_home_deg(self) -> FloatArray:
        """The spring angles at the home pose [deg]."""
        return np.rad2deg(self.psi_home)


@dataclass(frozen=True)
class SolveResult(MountedDesign):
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
    home_pose_source : str
        Where that pose comes from (:func:`preloadcli.tasks.home_pose_source`):
        ``task.home_pose`` or the task's start.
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
    certification : CertificationResult or None
        The design's certificate over the continuous task and the tolerances (None with
        ``certify=False``).
    sampled_preloads : ndarray, shape (3,) or None
        Robust method, certified: the sampled optimum the certified design was refined from
        [N m] (its price: :attr:`certification_price`).
    certified_design : CertifiedDesign or None
        Robust method, certified: how the certified design was found.
    nominal_preloads : ndarray, shape (3,) or None
        Robust method, certified, with tolerances: the certified design of the nominal robot
        (no tolerances) [N m], the reference of :attr:`tolerance_price`; None without
        tolerances, or when it could not be found within the budget.
    tolerance_sample : ToleranceSample or None
        Manufactured robots drawn within the tolerances and checked at the sampled poses (a
        sampled verdict of a spec with tolerances, or ``tolerance_samples``); None otherwise.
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
    home_pose_source: str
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
    certification: CertificationResult | None = None
    sampled_preloads: FloatArray | None = None
    certified_design: CertifiedDesign | None = None
    tolerance_sample: ToleranceSample | None = None
    nominal_preloads: FloatArray | None = None

    @property
    def tolerance_price(self) -> tuple[float, float] | None:
        """What the tolerances cost over the nominal robot's certified design: extra elastic
        energy [J] and extra largest preload [N m] (None without :attr:`nominal_preloads`)."""
        if self.nominal_preloads is None:
            return None
        from preloadcli.solvers.robust import energy

        return (
            energy(self.preloads, self.stiffness) - energy(self.nominal_preloads, self.stiffness),
            float(np.max(np.abs(self.preloads)) - np.max(np.abs(self.nominal_preloads))),
        )

    @property
    def certification_price(self) -> CertificationPrice | None:
        """What the certified robust design costs over the sampled optimum it was refined from
        (and, with tolerances, over the nominal robot's certified design); None without a
        certified robust design."""
        design, sampled = self.certified_design, self.sampled_preloads
        if design is None or sampled is None:
            return None
        from preloadcli.solvers.robust import energy

        nominal, tolerance = self.nominal_preloads, self.tolerance_price
        return CertificationPrice(
            nominal_certified_preloads=nominal,
            nominal_certified_energy=None if nominal is None else energy(nominal, self.stiffness),
            tolerance_extra_energy=None if tolerance is None else tolerance[0],
            tolerance_extra_largest_preload=None if tolerance is None else tolerance[1],
            sampled_preloads=sampled,
            sampled_energy=energy(sampled, self.stiffness),
            extra_energy=energy(self.preloads, self.stiffness) - energy(sampled, self.stiffness),
            extra_largest_preload=float(np.max(np.abs(self.preloads)) - np.max(np.abs(sampled))),
            iterations=design.iterations,
            boxes=design.boxes,
        )

    @property
    def feasible(self) -> bool:
        """A preload was found (an infeasible task raises :class:`InfeasibleError`)."""
        return True

    @property
    def task(self) -> TaskSummary:
        """What the task is."""
        return TaskSummary(self.task_kind, self.evaluated_poses)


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
    certify: bool = True,
    budget: Budget | None = None,
    tolerance_samples: int | None = None,
    seed: int = 0,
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
    certify : bool
        Certify the design over the continuous task and the spec's tolerances: the robust
        method refines its sampled optimum into a certified one (:func:`certified`), the
        paper method's design is certified as it is. False: the sampled design only.
    budget : Budget, optional
        The certifier's budgets (default: ``analysis.certify``).
    tolerance_samples : int, optional
        Also check the solved design on this many manufactured robots drawn within the
        tolerances (seeded by ``seed``); default
        (:func:`~preloadcli.analysis.verdict.tolerance_robots`): ``analysis.tolerance_samples``
        for a sampled verdict (``certify=False``) of a spec with tolerances, else none. Any of
        them in backlash fails the design.
    seed : int
        Seed of those manufactured robots.

    Raises
    ------
    SpecError
        Bad input, or an option that does not apply to the method.
    InfeasibleError
        Robust method: no preload meets every constraint (the message names the conflict).
    """
    if loaded.spec.springs.size is not None:  # size the part with the preloads
        from preloadcli.analysis.sizing import size_springs

        def sampled(candidate: LoadedSpec) -> SolveResult:
            return solve(
                candidate,
                method=method,
                objective=objective,
                psi_mode=psi_mode,
                steps=steps,
                certify=False,
            )

        sized, sizing = size_springs(loaded, sampled)
        result = solve(
            sized,
            method=method,
            objective=objective,
            psi_mode=psi_mode,
            steps=steps,
            certify=certify,
            budget=budget,
        )
        return dataclasses.replace(result, notes=(sizing.note, *result.notes))
    spec = loaded.spec
    chosen = spec.method if method is None else Method.parse(method, "method")
    if chosen is Method.paper:
        result = solve_paper(loaded, psi_mode=psi_mode, steps=steps)
    elif (psi_mode or spec.analysis.psi_mode) == PsiMode.integrated:
        raise SpecError(
            "psi mode integrated: the diagnostic applies to method paper only (choose method paper)"
        )
    else:
        result = solve_robust(loaded, objective=objective)
    if certify:
        result = certified(loaded, result, budget)
    robots = tolerance_robots(spec, certify=certify, requested=tolerance_samples)
    if robots:
        sample = sample_tolerances(loaded, result.preloads, result.home_pose, robots, seed)
        result = dataclasses.replace(result, tolerance_sample=sample)
    return result


def certified(loaded: LoadedSpec, result: SolveResult, budget: Budget | None = None) -> SolveResult:
    """A solve's design certified over the continuous task and the tolerances.

    Robust method: the sampled optimum is refined into preloads whose constraints hold over
    boxes covering the whole task and every robot within tolerance
    (:func:`~preloadcli.analysis.certification.design_certified`), then re-evaluated at the
    samples and verified by the certifier. Paper method: its design is certified as it is.

    Raises
    ------
    InfeasibleError
        No certified design exists within the certified design's trust region.
    """
    spec = loaded.spec
    budget = budget or budget_of(spec)  # one deadline for the refinement and the proof
    worst = int(np.argmin(result.evaluation.min_actuator_force))
    if result.method != Method.robust or result.robust is None:
        certificate = certify_design(
            loaded,
            result.preloads,
            result.home_pose,
            budget=budget,
            worst_pose=result.evaluation.worst_pose[worst],
            torque_range=(
                result.evaluation.spring_torque_min,
                result.evaluation.spring_torque_max,
            ),
        )
        return dataclasses.replace(result, certification=certificate)
    objective = result.robust.objective
    design = _refined_design(loaded, result, objective, budget)
    task, poses, grid_size = task_with_boundary(loaded, "solve")
    evaluation = evaluate_design_fast(
        spec,
        poses,
        result.home_pose,
        result.psi_home,
        design.preloads,
        ordered=task.kind == "path",
        times=task.times,
    )
    worst = int(np.argmin(evaluation.min_actuator_force))
    if design.exhausted == "interrupted":  # Ctrl-C: the proof ends at once, undecided
        budget = dataclasses.replace(budget, interrupted=True)
    certificate = certify_design(
        loaded,
        design.preloads,
        result.home_pose,
        budget=budget,
        worst_pose=evaluation.worst_pose[worst],
        cover=design,
        torque_range=(evaluation.spring_torque_min, evaluation.spring_torque_max),
    )
    robust = dataclasses.replace(
        result.robust, energy=energy(design.preloads, result.stiffness), preloads=design.preloads
    )
    toleranced = tolerances_of(spec).count > 0
    nominal = _nominal_design(loaded, result, objective, budget) if toleranced else None
    return dataclasses.replace(
        result,
        preloads=design.preloads,
        assembly_angles=design.preloads / result.stiffness,
        evaluation=evaluation,
        limits=check_limits(
            spec,
            evaluation,
            preloads=design.preloads,
            home_pose=result.home_pose,
            ordered=task.kind == "path",
        ),
        robust=robust,
        certification=certificate,
        sampled_preloads=result.preloads,
        certified_design=design,
        nominal_preloads=nominal,
    )


def _refined_design(
    loaded: LoadedSpec, result: SolveResult, objective: str, budget: Budget
) -> CertifiedDesign:
    """The robust method's sampled optimum refined into a certified design, as printed.

    Raises
    ------
    InfeasibleError
        No certified design exists within the certified design's trust region.
    SolverError
        The certified design could not be found (a box gives no rows at the smallest width,
        or the solvers failed).
    """
    try:
        design = design_certified(
            loaded,
            result.preloads,
            result.home_pose,
            objective,
            budget=budget,
            rounding=BUILD_ROUNDING,
        )
    except InfeasibleRows:
        raise InfeasibleError(
            "no design is certified over the continuous task (and the tolerances) within "
            f"{SETTINGS.max_trust:g} times the sampled optimum's assembly angles; the sampled "
            "optimum is "
            f"{', '.join(f'{v:.6f}' for v in result.preloads)} N m (solved without certification)"
            + _why_uncertifiable(loaded, result, budget)
        ) from None
    except SolverError as error:
        raise SolverError(f"the certified design could not be found: {error}") from None
    return dataclasses.replace(  # the design as printed (its rows allow the rounding)
        design, preloads=np.round(design.preloads, PRELOAD_DECIMALS)
    )


def _nominal_design(
    loaded: LoadedSpec,
    result: SolveResult,
    objective: str,
    budget: Budget,
) -> FloatArray | None:
    """The nominal robot's certified design (the spec without its tolerances), refined from
    the same sampled optimum within what is left of the budget; None when it is not found
    (the price of the tolerances is then not reported)."""
    nominal = dataclasses.replace(
        loaded, spec=loaded.spec.model_copy(update={"tolerances": type(loaded.spec.tolerances)()})
    )
    try:
        design = design_certified(
            nominal,
            result.preloads,
            result.home_pose,
            objective,
            budget=budget,
            rounding=BUILD_ROUNDING,
        )
    except (InfeasibleRows, SolverError):
        return None
    if design.exhausted or not design.complete:
        return None
    return np.round(design.preloads, PRELOAD_DECIMALS)


def _why_uncertifiable(loaded: LoadedSpec, result: SolveResult, budget: Budget | None) -> str:
    """What the certifier finds in the sampled optimum (a singularity between the samples, or
    where it has backlash), to explain why no design is certified; "" when it finds nothing."""
    certificate = certify_design(loaded, result.preloads, result.home_pose, budget=budget)
    found = certificate.certificate
    unit = robot_of(loaded.spec).architecture.effort_unit
    if found.singular is not None:
        return f"; det J changes sign near {describe_pose(found.singular)}: a singularity"
    if found.counterexample is not None:
        example = found.counterexample
        cause = certificate.cause
        between = cause is None or cause.at_sample is None
        where = "between its samples" if between else "under the tolerances"
        said = "" if cause is None else f" ({cause.text})"
        return (
            f"; {where} the sampled optimum has actuator {example.actuator} at "
            f"{example.force:.6g} {unit} at {describe_pose(example.pose)}{said}"
        )
    return ""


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
    if mode is PsiMode.integrated and spec.robot.architecture != "3-PRR":
        raise SpecError(
            "analysis.psi_mode: integrated (the paper's diagnostic) applies to a 3-PRR only, "
            f"not a {spec.robot.architecture}; use exact"
        )
    reason = _paper_method_refuses(spec)
    if reason:
        raise SpecError(f"method paper: {reason}; use method robust")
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
    kkt, eq31 = _paper_requirement(spec, scan, scan_model, ordered, psi_home)

    if task_poses.kind == "workspace":
        verify_poses = np.concatenate([task_poses.poses, scan], axis=0)
    else:
        verify_poses = task_poses.poses
    if task_poses.kind == "workspace":  # the whole grid: through the fast check kernel
        evaluation = evaluate_design_fast(
            spec, verify_poses, home_pose, psi_home, eq31.preloads, ordered=False, times=None
        )
        check_crossings(spec, task_poses, verify_poses, len(task_poses), evaluation.det)
    else:
        if mode is PsiMode.exact and np.array_equal(scan, verify_poses):
            verify = (
                scan_model  # the path scanned as sampled: its model, validated the stricter way
            )
        else:
            verify = build_model(spec, verify_poses, psi_home, ordered=True, springs_needed=False)
        check_crossings(spec, task_poses, verify_poses, 0, verify.det)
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
        home_pose_source=tasks.home_pose_source(spec.task),
        psi_home=psi_home,
        preloads=eq31.preloads,
        assembly_angles=eq31.assembly_angles,
        stiffness=stiffness,
        requirement=Requirement(
            poses=scan,
            kkt=kkt,
            eq31=eq31,
            psi=scan_model.psi,
            stiffness=stiffness,
            home_pose=home_pose,
            psi_home=psi_home,
        ),
        evaluation=evaluation,
        spec=spec,
        limits=check_limits(
            spec,
            evaluation,
            preloads=eq31.preloads,
            home_pose=home_pose,
            ordered=task_poses.kind == "path",
        ),
        notes=tuple(notes),
    )


def _paper_method_refuses(spec: Spec) -> str:
    """Why the paper's algorithm does not apply to a spec's wrench set ("" when it does)."""
    if spec.wrench.kind != "norm_bound":
        return (
            "the paper's algorithm (Eqs. 22-30) needs a norm-bound wrench set "
            f"(wrench.norm_bound or wrench.reference), not wrench.{spec.wrench.kind}"
        )
    if np.any(np.asarray(spec.wrench.offset) != 0.0):
        return "wrench.offset is not part of the paper's algorithm"
    if has_motion(spec):
        return "mass properties (the dynamics) are not part of the paper's algorithm"
    return ""


def _paper_requirement(
    spec: Spec, scan: FloatArray, scan_model: PoseModel, ordered: bool, psi_home: FloatArray
) -> tuple[KKTRequirement, PaperPreload]:
    """The paper's per-pose requirement over its scan (Eqs. 22-30) and the preloads of Eq. 31.

    Raises
    ------
    TaskError
        A scanned pose where the Lagrangian problem has no stationary point.
    """
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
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
    return kkt, paper_preload(kkt.dzeta, psi_for_travel, psi_home, stiffness)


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

    @property
    def spring(self) -> int:
        """A spring limit's spring, 1-based (the ``actuator`` field)."""
        return self.actuator

    @property
    def side(self) -> str | None:
        """A spring limit's side, ``upper`` or ``lower``; None for a backlash constraint."""
        return self.detail or None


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
    guard : float
        The printing guard at the binding constraints [N or N m, the actuators' effort unit]:
        the solve aimed this far inside the margin, so that the preloads rounded as printed
        still meet it (0 without the guard).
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
    guard: float = 0.0
    preloads: FloatArray | None = None
    """The optimum's preloads [N m] (the certified design's, once refined)."""

    @property
    def max_torque(self) -> float:
        """The optimum's largest preload magnitude [N m]."""
        assert self.preloads is not None
        return float(np.max(np.abs(self.preloads)))

    @property
    def paper_method(self) -> PaperComparison | None:
        """The paper's method on the same spec beside this optimum; None where it does not
        apply (see ``paper_note``)."""
        if self.paper_preloads is None or self.paper_energy is None:
            return None
        return PaperComparison(self.paper_preloads, self.paper_energy, self.energy, self.max_torque)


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
    from preloadcli.solvers.robust import UnboundedProblem, energy

    spec = loaded.spec
    goal = spec.objective if objective is None else Objective.parse(objective, "objective")
    task, poses, grid_size = task_with_boundary(loaded, "solve")
    home = tasks.home_pose(spec.task, task.poses)
    psi_home = home_spring_angles(spec, home)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)

    def robust(limits: _Limits | None) -> tuple[_RobustRun, PoseModel]:
        if task.kind == "path":
            return _robust_path(spec, task, poses, psi_home, goal, limits)
        return _robust_workspace(spec, task, poses, grid_size, home, psi_home, goal, limits)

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
    solution, problem = run.solution, run.problem
    binding = _distinct_rows(problem, poses, solution.active)
    active = [
        ActiveConstraint("backlash", int(problem.actuator[row]) + 1, poses[problem.pose_index[row]])
        for row in binding[:12]
    ] + [ActiveConstraint("spring limit", k + 1, None, side) for k, side in solution.active_bounds]
    paper_preloads, paper_energy, paper_note = None, None, ""
    scan = poses if task.kind == "path" else poses[grid_size:]
    try:
        paper = _paper_comparison(spec, scan, scan_model, task.kind == "path", psi_home)
        paper_preloads, paper_energy = paper, energy(paper, stiffness)
    except SpecError as error:
        paper_note = f"the paper's method does not apply: {error}"
    except _NotComputed as reason:
        paper_note = str(reason)
    notes = [
        f"Robust method: the exact minimum of {goal} over {3 * len(poses)} (pose, actuator) "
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
    guard = float(np.max(problem.guard[solution.active], initial=0.0))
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
            spec, evaluation, preloads=run.preloads, home_pose=home, ordered=task.kind == "path"
        ),
        robust=RobustDetails(
            objective=goal,
            solver=solution.solver,
            energy=energy(run.preloads, stiffness),
            active=tuple(active),
            active_count=len(binding),
            constraints=3 * len(poses),
            paper_preloads=paper_preloads,
            paper_energy=paper_energy,
            paper_note=paper_note,
            guard=guard if run.rounded else 0.0,
            preloads=run.preloads,
        ),
        notes=tuple(notes),
    )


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


class _NotComputed(Exception):
    """The paper comparison was not computed (why, in the message)."""


def _paper_comparison(
    spec: Spec, scan: FloatArray, model: PoseModel, ordered: bool, psi_home: FloatArray
) -> FloatArray:
    """The paper method's preloads (Eq. 31) from a model of its scan that the robust solve built.

    Raises SpecError where the method does not apply, _NotComputed where the scan is too long
    (:data:`PAPER_COMPARISON_POSES`).
    """
    reason = _paper_method_refuses(spec)
    if reason:
        raise SpecError(reason)
    if len(scan) > PAPER_COMPARISON_POSES:
        raise _NotComputed(
            f"not computed for a scan of {len(scan)} poses (more than {PAPER_COMPARISON_POSES}); "
            "solve with method paper for it"
        )
    # the paper's method inverts J_psi_q (the robust model did not need it well conditioned)
    condition = frobenius_condition(model.j_psi_q, inverse3(model.j_psi_q)[0])
    singular = ~(condition <= spec.analysis.condition_limit)
    if np.any(singular):
        index = int(np.argmax(singular))
        value = float(condition[index])
        size = f"Frobenius condition number {value:.3g}" if np.isfinite(value) else "no inverse"
        raise SpecError(
            f"{locate_pose('scanned pose', index, len(scan), scan[index])}: J_psi_q is singular or "
            f"nearly so ({size})"
        )
    return _paper_requirement(spec, scan, model, ordered, psi_home)[1].preloads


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
    cases = np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, 3)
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
        np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, 3),
        motion=motion_efforts(
            spec, robot_of(spec), poses, wrench_rows(model.j, model.j_inv), times=task.times
        ),
    )
    return _RobustRun(problem, solution, preloads, rounded, evaluation), model


def _robust_workspace(
    spec: Spec,
    task: tasks.TaskPoses,
    poses: FloatArray,
    grid_size: int,
    home: FloatArray,
    psi_home: FloatArray,
    goal: str,
    torque_limits: _Limits | None = None,
) -> tuple[_RobustRun, PoseModel]:
    """A workspace: a sample's rows to the solver, every pose checked by the fast kernel."""
    epsilon = spec.actuators.epsilon
    limits = spec.limits
    allowed = -epsilon + limits.margin - 0.5 * FORCE_TOLERANCE * max(1.0, epsilon)
    boundary = np.arange(grid_size, len(poses))
    assert spec.task.workspace is not None
    cells = _lattice_cells(task, spec.task.workspace.resolution)
    lattice, spacing = _coarse_lattice(cells, grid_size)
    pieces: list[tuple[np.ndarray, PoseModel]] = []
    in_sample = np.zeros(len(poses), dtype=bool)
    travel: tuple[FloatArray, FloatArray] | None = None

    def validate() -> None:
        """The whole task's poses and crossings, as ``check`` validates them: before any verdict
        on a sample, an invalid task is reported as such, naming its first invalid pose."""
        whole = evaluate_design_fast(
            spec, poses, home, psi_home, np.zeros(3), ordered=False, times=None
        )
        check_crossings(spec, task, poses, grid_size, whole.det)

    def add(index: np.ndarray) -> None:
        index = index[~in_sample[index]]
        if index.size:
            in_sample[index] = True
            try:
                model = build_model(
                    spec, poses[index], psi_home, ordered=False, springs_needed=False
                )
            except TaskError:
                validate()
                raise
            pieces.append((index, model))

    def solve_sample() -> tuple[RobustProblem, RobustSolution, bool]:
        builders = [
            _rows_builder(spec, model, psi_home, index, travel, torque_limits, times=None)
            for index, model in pieces
        ]
        return _solve_guarded(
            lambda rounding: stack_problems([build(rounding) for build in builders]),
            goal,
            poses,
            spec,
            part=torque_limits is not None,
        )

    add(boundary)
    scan_model = pieces[0][1] if pieces else None
    add(lattice)
    try:
        problem, solution, rounded = solve_sample()
        if spacing > 1:  # refine: the full-resolution grid around the poses that bind
            binding = np.unique(problem.pose_index[solution.active])
            add(_neighbourhood(cells, binding[binding < grid_size], spacing))
            problem, solution, rounded = solve_sample()
    except (InfeasibleError, SolverError):
        validate()
        raise
    passes = 0
    for _ in range(_KERNEL_ROUNDS):
        passes += 1
        preloads = _printed(solution, rounded)
        evaluation = evaluate_design_fast(
            spec, poses, home, psi_home, preloads, ordered=False, times=None
        )
        if passes == 1:
            check_crossings(spec, task, poses, grid_size, evaluation.det)
        # K dpsi over every pose, from the kernel's torque range (tau_s = T - K dpsi)
        travel = (preloads - evaluation.spring_torque_max, preloads - evaluation.spring_torque_min)
        short = allowed - evaluation.forces  # > 0: below the margin
        for case in evaluation.cases:  # every case must keep the forces above -epsilon
            short = np.maximum(short, allowed - limits.margin - case.forces)
        lowest, highest = torque_limits_of(spec) if torque_limits is None else torque_limits
        over = (highest is not None and np.any(evaluation.spring_torque_max > highest + 5e-10)) or (
            lowest is not None and np.any(evaluation.spring_torque_min < lowest - 5e-10)
        )
        if not np.any(short > 0.0) and not over:
            break
        for i in range(3):  # the poses where each actuator falls short most
            failing = np.flatnonzero((short[:, i] > 0.0) & ~in_sample)
            add(failing[np.argsort(-short[failing, i])[:_ADDED_POSES]])
        problem, solution, rounded = solve_sample()
    else:
        raise SolverError(
            f"the robust workspace solve did not settle in {_KERNEL_ROUNDS} rounds of checking "
            "every pose (a solver failure, not a verdict)"
        )
    assert scan_model is not None
    note = (
        f"The solver saw the rows of {int(in_sample.sum())} of {len(poses)} poses (the boundary, "
        f"a lattice of the grid refined where the design binds, and the poses found short); the "
        f"fast check evaluated the design at every pose ({passes} pass(es))."
    )
    return _RobustRun(problem, solution, preloads, rounded, evaluation, note), scan_model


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
