"""The paper's algorithm (Sec. 4, Eq. 31): the preload each spring needs over the scanned poses."""

from __future__ import annotations

import numpy as np

from preloadcli import tasks
from preloadcli.analysis.evaluation import (
    Evaluation,
    check_limits,
    evaluate_design,
    evaluate_design_fast,
)
from preloadcli.analysis.model import (
    PoseModel,
    build_model,
    check_crossings,
    home_spring_angles,
    in_robot_dimension,
    locate_pose,
    pose_budget,
    pose_dimension,
    task_poses_of,
    workspace_edge,
    wrench_set_of,
)
from preloadcli.analysis.motion import has_motion
from preloadcli.analysis.solve_results import Requirement, SolveResult
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.core.preload import KKTRequirement, PaperPreload, kkt_requirements, paper_preload
from preloadcli.core.robot import (
    FloatArray,
)
from preloadcli.errors import SpecError, TaskError
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.tasks import TaskPoses
from preloadcli.vocabulary import Method, PsiMode, TaskKind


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
            return in_robot_dimension(spec, poses).poses, True
        poses = tasks.task_poses(task, loaded.base_dir, budget, source, pose_dimension(spec) == 3)
        return in_robot_dimension(spec, poses).poses, True
    assert task.workspace is not None
    return workspace_edge(task.workspace)[:, : pose_dimension(spec)], False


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
    mode, n_steps = _paper_settings(spec, psi_mode, steps)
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
    kkt, eq31 = paper_requirement(spec, scan, scan_model, ordered, psi_home)
    evaluation = _paper_evaluation(
        spec, task_poses, scan, scan_model, mode, home_pose, psi_home, eq31.preloads
    )
    notes = _paper_notes(mode, n_steps, task_poses.kind)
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
            ordered=task_poses.kind == TaskKind.path,
        ),
        notes=notes,
    )


def _paper_settings(
    spec: Spec, psi_mode: PsiMode | str | None, steps: int | None
) -> tuple[PsiMode, int]:
    """The psi mode and the integration steps a paper solve runs with, checked against the spec.

    Raises
    ------
    SpecError
        Fewer than two steps, the integrated mode where it does not apply, or a wrench set the
        paper's algorithm does not cover.
    """
    mode = spec.analysis.psi_mode if psi_mode is None else PsiMode.parse(psi_mode, "psi_mode")
    n_steps = steps if steps is not None else spec.analysis.integration_steps
    if n_steps < 2:
        raise SpecError(f"integration steps {n_steps}: must be >= 2")
    if mode is PsiMode.integrated and spec.task.path is None:
        raise SpecError("analysis.psi_mode: integrated applies to a task.path only")
    integrates = hasattr(ARCHITECTURES[spec.robot.architecture], "leg_from_angle")
    if mode is PsiMode.integrated and not integrates:
        raise SpecError(
            "analysis.psi_mode: integrated (the paper's diagnostic) applies to a 3-PRR only, "
            f"not a {spec.robot.architecture}; use exact"
        )
    reason = paper_method_refuses(spec)
    if reason:
        raise SpecError(f"method paper: {reason}; use method robust")
    return mode, n_steps


def _paper_evaluation(
    spec: Spec,
    task_poses: TaskPoses,
    scan: FloatArray,
    scan_model: PoseModel,
    mode: PsiMode,
    home_pose: FloatArray,
    psi_home: FloatArray,
    preloads: FloatArray,
) -> Evaluation:
    """The margins of the paper's design over the whole task, with exact kinematics.

    A workspace is evaluated over its grid and its scanned boundary through the fast check
    kernel; a path over its poses as sampled (reusing the scan's model when they are the same).
    """
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    if task_poses.kind == TaskKind.workspace:
        verify_poses = np.concatenate([task_poses.poses, scan], axis=0)
    else:
        verify_poses = task_poses.poses
    if task_poses.kind == TaskKind.workspace:  # the whole grid: through the fast check kernel
        evaluation = evaluate_design_fast(
            spec, verify_poses, home_pose, psi_home, preloads, ordered=False, times=None
        )
        check_crossings(spec, task_poses, verify_poses, len(task_poses), evaluation.kept_det)
        return evaluation
    if mode is PsiMode.exact and np.array_equal(scan, verify_poses):
        verify = scan_model  # the path scanned as sampled: its model, validated the stricter way
    else:
        verify = build_model(spec, verify_poses, psi_home, ordered=True, springs_needed=False)
    check_crossings(spec, task_poses, verify_poses, 0, verify.det)
    return evaluate_design(
        verify,
        stiffness,
        preloads,
        psi_home,
        wrench_set_of(spec),
        spec.actuators.epsilon,
        np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, pose_dimension(spec)),
    )


def _paper_notes(mode: PsiMode, n_steps: int, kind: str) -> tuple[str, ...]:
    """The notes of a paper solve: the integrated-psi diagnostic and the workspace reading."""
    notes = []
    if mode is PsiMode.integrated:
        notes.append(
            f"Diagnostic integrated-psi mode: spring angles by forward Euler of Eq. 9 over "
            f"{n_steps} steps of the path (conventions.md, 'How close'); the margins use exact "
            "kinematics."
        )
    if kind == TaskKind.workspace:
        notes.append(
            "Workspace: preloads from its boundary scanned as a path (the paper's Sec. 4.2); "
            "margins evaluated over the whole grid and the boundary."
        )
    return tuple(notes)


def paper_method_refuses(spec: Spec) -> str:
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


def paper_requirement(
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
