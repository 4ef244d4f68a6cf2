"""Backlash margins of a mounted design: closed-form worst case, cases, design limits.

Two implementations, one summary: :func:`evaluate_design` from the reference functions of
:mod:`preloadcli.core`, and :func:`evaluate_design_fast` through the fused kernel of
:mod:`preloadcli.core.kernel` (tested equal).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from preloadcli.analysis.model import (
    FORCE_TOLERANCE,
    PoseModel,
    build_model,
    raise_out_of_stroke,
    raise_singular,
    raise_unreachable,
    robot_of,
    strokes_of,
    torque_limits_of,
    wrench_cases_of,
    wrench_set_of,
)
from preloadcli.analysis.motion import MotionEfforts, has_motion, motion_efforts
from preloadcli.analysis.springs import (
    SpringsCheck,
    check_springs,
    is_real,
    spring_torques_at,
)
from preloadcli.core.grid_poses import GridPoses, PoseSource
from preloadcli.core.kernel import check_kernel
from preloadcli.core.reductions import KernelResult, fold_least
from preloadcli.core.robot import FloatArray, kinematics
from preloadcli.core.statics import (
    largest_scale,
    spring_torques,
    worst_case_margins,
    wrench_rows,
)
from preloadcli.core.wrench import WrenchSet
from preloadcli.errors import TaskError
from preloadcli.spec import Spec
from preloadcli.vocabulary import WrenchKind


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
    forces : ndarray, shape (N, 3) or None
        Actuator forces at every pose [N]; None where the evaluation kept only its reductions
        (:func:`evaluate_design_fast` with ``per_pose=False``).
    """

    wrench: FloatArray
    min_force: FloatArray
    worst_pose: FloatArray
    backlash_free: bool
    max_scale: float | None
    forces: FloatArray | None

    @property
    def kept_forces(self) -> FloatArray:
        """:attr:`forces`, which must have been kept (ValueError otherwise)."""
        return _kept(self.forces, "case forces")

    @property
    def max_scale_unbounded(self) -> bool:
        """No actuator force falls along this wrench: every scale keeps the design
        backlash-free (``max_scale`` is inf)."""
        return self.max_scale is not None and bool(np.isinf(self.max_scale))


@dataclass(frozen=True)
class BacklashEvent:
    """Where one actuator can fall into backlash: its lowest effort under the worst admissible
    wrench or a case, at which pose and under which wrench.

    Attributes
    ----------
    actuator : int
        The actuator, 1-based.
    force : float
        Its lowest effort [effort unit], below ``-epsilon``.
    below_threshold_by : float
        ``-epsilon - force`` (> 0).
    pose : ndarray, shape (3,)
        Where it occurs.
    wrench : ndarray, shape (3,)
        The wrench that produces it [N, N, N m].
    under : str
        ``"worst admissible wrench"`` or ``"case K"`` (1-based, of ``wrench.cases``).
    """

    actuator: int
    force: float
    below_threshold_by: float
    pose: FloatArray
    wrench: FloatArray
    under: str


@dataclass(frozen=True)
class WorstMotion:
    """The loads of a robot with mass at each actuator's worst pose.

    Attributes
    ----------
    kind : str
        ``timed``, ``bounds`` or ``weight``.
    duration : float or None
        A timed path's duration [s].
    scales_exist : bool
        Some scale of the motion keeps the design backlash-free.
    min_scale, max_scale : float or None
        The range of those scales (``max_scale`` inf when unbounded); None without one.
    worst_time : ndarray, shape (3,) or None
        A timed path: per actuator, the instant of its worst pose [s].
    motion_effort : ndarray, shape (3,)
        Per actuator, the motion's share of its effort there [effort unit].
    """

    kind: str
    duration: float | None
    scales_exist: bool
    min_scale: float | None
    max_scale: float | None
    worst_time: FloatArray | None
    motion_effort: FloatArray


@dataclass(frozen=True)
class Evaluation:
    """Backlash margins of a mounted design over a set of poses.

    Attributes
    ----------
    poses : ndarray, shape (N, 3), or GridPoses
        The evaluated poses (a workspace's grid made on demand where
        :func:`evaluate_design_fast` streamed it: indexing it makes the poses asked for).
    forces : ndarray, shape (N, 3) or None
        Worst-case actuator force at each pose over the admissible wrench set [N]; None where
        the evaluation kept only its reductions (:func:`evaluate_design_fast` with
        ``per_pose=False``: the minima, their poses and the signs of ``det J`` are kept).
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
    det : ndarray, shape (N,) or None
        ``det J`` at each pose (its sign changes where the task crosses a singularity); None
        with ``per_pose=False``.
    """

    poses: PoseSource
    forces: FloatArray | None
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
    det: FloatArray | None
    motion: MotionEfforts | None = None
    """The motion's share of the worst efforts (a spec with mass; docs/dynamics.md)."""
    spring_share: FloatArray | None = None
    """With ``motion``: the springs' share ``c`` of each effort at each pose (``-c`` is the
    springs' effort), for the figure of the efforts' parts."""
    motion_scales: tuple[float, float] | None = None
    """With ``motion``: the smallest and the largest time scale (a timed path) or
    acceleration-bound scale (motion bounds) between which the design stays backlash-free
    (the largest may be inf); None when no scale does, or when the motion has no scale (mass
    without timing or bounds)."""
    det_sign: np.ndarray | None = None
    """From :func:`evaluate_design_fast`: the sign of ``det J`` at each pose (int8: -1, 0,
    1), what the crossing test needs (:func:`~preloadcli.analysis.model.check_crossings`);
    without the per-pose arrays, None where ``det J`` has one sign (or 0) at every pose
    (:attr:`det_sign_range`): then no neighbours can have opposite signs."""
    det_sign_range: tuple[int, int] | None = None
    """From :func:`evaluate_design_fast`: the least and greatest sign of ``det J`` over the
    poses."""
    split_min_force: FloatArray | None = None
    """From :func:`evaluate_design_fast` with ``split``: per actuator, the least of
    ``forces`` over the poses from ``split`` on (a workspace's boundary) [N]."""

    @property
    def kept_forces(self) -> FloatArray:
        """:attr:`forces`, which must have been kept (ValueError otherwise)."""
        return _kept(self.forces, "forces")

    @property
    def kept_det(self) -> FloatArray:
        """:attr:`det`, which must have been kept (ValueError otherwise)."""
        return _kept(self.det, "det J")

    @property
    def failing_actuators(self) -> list[int]:
        """Actuators (1-based) whose force can fall below ``-epsilon`` (set or any case)."""
        limit = -self.epsilon - FORCE_TOLERANCE * max(1.0, self.epsilon)
        lowest = np.min(
            np.vstack([self.min_actuator_force] + [case.min_force for case in self.cases]), axis=0
        )
        return [i + 1 for i in range(lowest.size) if lowest[i] < limit]

    @property
    def backlash(self) -> tuple[BacklashEvent, ...]:
        """Per failing actuator, its lowest effort under the worst admissible wrench or a case
        (the lowest of them), where and under which wrench."""
        events = []
        for actuator in self.failing_actuators:
            i = actuator - 1
            candidates = [
                (
                    float(self.min_actuator_force[i]),
                    self.worst_pose[i],
                    self.worst_wrench[i],
                    "worst admissible wrench",
                )
            ] + [
                (float(case.min_force[i]), case.worst_pose[i], case.wrench, f"case {k + 1}")
                for k, case in enumerate(self.cases)
            ]
            force, pose, wrench, source = min(candidates, key=lambda item: item[0])
            below = -self.epsilon - force
            events.append(BacklashEvent(actuator, force, below, pose, wrench, source))
        return tuple(events)

    @property
    def worst_motion(self) -> WorstMotion | None:
        """The loads of a robot with mass at each actuator's worst pose; None without mass."""
        motion = self.motion
        if motion is None:
            return None
        index = self.worst_index
        scales = self.motion_scales
        return WorstMotion(
            kind=motion.kind,
            duration=motion.duration,
            scales_exist=scales is not None,
            min_scale=None if scales is None else scales[0],
            max_scale=None if scales is None else scales[1],
            worst_time=None if motion.times is None else motion.times[index],
            motion_effort=motion.total[index, np.arange(index.size)],
        )


def _kept(array: FloatArray | None, what: str) -> FloatArray:
    """``array``, or a ValueError where the evaluation kept no per-pose arrays."""
    if array is None:
        raise ValueError(
            f"{what}: the evaluation kept no per-pose arrays (check(..., per_pose=True) keeps them)"
        )
    return array


def evaluate_design(
    model: PoseModel,
    stiffness: FloatArray,
    preloads: FloatArray,
    psi_home: FloatArray,
    wrench_set: WrenchSet,
    epsilon: float,
    cases: FloatArray,
    motion: MotionEfforts | None = None,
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
    motion : MotionEfforts, optional
        The motion's share of the worst efforts at the poses (:mod:`.motion`), subtracted from
        every effort (the admissible set's worst case and each case).
    """
    stiffness = np.asarray(stiffness, dtype=np.float64)
    tau_s = spring_torques(stiffness, np.asarray(preloads, dtype=np.float64), model.psi, psi_home)
    margins = worst_case_margins(model.j, model.j_psi_q, tau_s, wrench_set, model.j_inv)
    cases = np.asarray(cases, dtype=np.float64).reshape(-1, wrench_set.dimension)
    threshold = _threshold(epsilon)
    share = margins.spring_share
    along = [margins.rows @ wrench for wrench in cases]  # r_i . w per case, (N, 3)
    numerator = threshold - share - margins.rows @ wrench_set.offset
    forces = margins.worst_force
    motion_scales = None
    if motion is not None:  # the motion's effort adds to the wrench's (docs/dynamics.md)
        load = motion.total
        motion_scales = motion.scale_range(threshold + forces - motion.fixed)
        forces = forces - load
        numerator = numerator - load
    else:
        load = np.zeros_like(share)
    evaluation = _summarise(
        poses=model.poses,
        forces=forces,
        case_forces=[-a - share - load for a in along],  # Eq. 20 under each case
        unit_scale=largest_scale(numerator, wrench_set.unit_support(margins.rows)),
        case_scales=[largest_scale(threshold - share - load, a) for a in along],
        rows_at=lambda index: margins.rows[index],
        wrench_set=wrench_set,
        epsilon=epsilon,
        cases=cases,
        torque_range=(tau_s.min(axis=0), tau_s.max(axis=0)),
        tau_s=tau_s,
        det=model.det,
    )
    if motion is None:
        return evaluation
    return dataclasses.replace(
        evaluation, motion=motion, motion_scales=motion_scales, spring_share=share
    )


def _threshold(epsilon: float) -> float:
    """``epsilon`` plus the comparison tolerance: forces >= ``-threshold`` are backlash-free."""
    return epsilon + FORCE_TOLERANCE * max(1.0, epsilon)


def _summarise(
    *,
    poses: PoseSource,
    forces: FloatArray | None,
    case_forces: list[FloatArray] | FloatArray | None,
    unit_scale: float | None,
    case_scales: list[float | None],
    rows_at: Callable[[np.ndarray], FloatArray],
    wrench_set: WrenchSet,
    epsilon: float,
    cases: FloatArray,
    torque_range: tuple[FloatArray, FloatArray],
    tau_s: FloatArray | None,
    det: FloatArray | None,
    least: tuple[FloatArray, np.ndarray] | None = None,
) -> Evaluation:
    """Reduce per-pose forces and the scale bounds to the report's minima and verdicts.

    ``unit_scale`` is the largest size of the unit-size centred set that keeps every force at
    or above ``-epsilon``; ``case_scales`` the same factor per case; ``rows_at(index)`` returns
    rows ``r`` of ``J^-T`` at the given pose indices (for the worst wrenches). ``least``: the
    least forces ``(1 + C, n)`` (the worst case, then each case) and their pose indices as
    ``np.argmin`` gives them, where the kernel reduced them (then ``forces`` and
    ``case_forces`` may be None); else they are taken from ``forces`` and ``case_forces``.
    """
    if least is None:
        assert forces is not None and case_forces is not None
        rows = [forces, *case_forces]
        indices = np.array([np.argmin(row, axis=0) for row in rows]).reshape(len(rows), -1)
        actuators = np.arange(indices.shape[1])
        values = np.array([row[index, actuators] for row, index in zip(rows, indices, strict=True)])
        least = (values.reshape(indices.shape), indices)
    least_force, least_index = least
    worst_index = least_index[0]
    actuators = np.arange(worst_index.size)
    worst_rows = rows_at(worst_index)[actuators, actuators]  # row i of J^-T at i's worst pose
    threshold = _threshold(epsilon)
    size = wrench_set.size
    set_scale = None if unit_scale is None or size == 0 else unit_scale / size
    case_results = []
    per_case = [None] * len(cases) if case_forces is None else list(case_forces)
    for k, (wrench, case_force, case_scale) in enumerate(
        zip(cases, per_case, case_scales, strict=True)
    ):
        case_index, minimum = least_index[1 + k], least_force[1 + k]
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
    min_force = least_force[0]
    set_free = bool(np.all(min_force >= -threshold))
    return Evaluation(
        poses=poses,
        forces=forces,
        min_actuator_force=min_force,
        worst_index=worst_index,
        worst_pose=poses[worst_index],
        worst_wrench=wrench_set.maximiser(worst_rows),
        max_wrench_norm=unit_scale if wrench_set.kind == WrenchKind.norm_bound else None,
        max_wrench_scale=set_scale,
        wrench_set_backlash_free=set_free,
        backlash_free=set_free and all(case.backlash_free for case in case_results),
        epsilon=float(epsilon),
        cases=tuple(case_results),
        spring_torque_min=torque_range[0],
        spring_torque_max=torque_range[1],
        spring_torques=tau_s,
        det=det,
    )


def evaluate_design_fast(
    spec: Spec,
    poses: PoseSource,
    home_pose: FloatArray,
    psi_home: FloatArray,
    preloads: FloatArray,
    *,
    ordered: bool,
    times: FloatArray | None,
    label: str = "task pose",
    progress: Callable[[int, int], None] | None = None,
    per_pose: bool = True,
    split: int | None = None,
) -> Evaluation:
    """:func:`build_model` and :func:`evaluate_design` in one pass of the fused kernel.

    ``times``: a timed CSV path's instants (``TaskPoses.times``), None otherwise.

    Same validation (reach, stroke, singularity of ``J``) and the same results as the reference
    pair (tested equal), in bounded memory: only the per-pose forces are kept
    (``Evaluation.spring_torques`` is None; the torque range is there). With
    ``per_pose=False`` not even those: the kernel reduces each chunk to the minima and their
    poses and the range of the signs of ``det J``, so that ``forces``, the cases' ``forces``
    and ``det`` are None (a spec with mass keeps them: its motion needs them); where ``det J``
    takes both signs, a second pass keeps its sign at each pose (a byte a pose) for the
    crossing test (:func:`~preloadcli.analysis.model.check_crossings`).
    ``split``: a workspace's grid size, whose boundary's least forces (the poses from
    ``split`` on) the result keeps as ``split_min_force``. ``poses`` may be a workspace's
    :class:`~preloadcli.core.grid_poses.GridPoses`, which the kernel makes chunk by chunk
    (the result's ``poses``; a spec with mass makes them all, for its motion).
    """
    if not isinstance(poses, GridPoses) or has_motion(spec):
        poses = np.asarray(poses, dtype=np.float64)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    preloads = np.asarray(preloads, dtype=np.float64)
    wrench_set = wrench_set_of(spec)
    cases = wrench_cases_of(spec)
    robot = robot_of(spec)
    home = np.asarray(home_pose, dtype=np.float64)

    def kernel(signs: bool, shown: Callable[[int, int], None] | None) -> KernelResult:
        return check_kernel(
            *(robot, poses, home, psi_home, stiffness, preloads, wrench_set, cases),
            threshold=_threshold(spec.actuators.epsilon),
            ordered=ordered,
            strokes=strokes_of(spec),
            condition_limit=spec.analysis.condition_limit,
            progress=shown,
            per_pose=per_pose or has_motion(spec),
            split=split,
            signs=signs,
        )

    out = kernel(False, progress)
    _raise_first_invalid(spec, poses, out, label)
    low, high = out.det_sign_range
    if out.det_sign is None and low < 0 < high:
        # det J takes both signs: the crossing test needs each pose's, which the kernel kept
        # only as their range (a byte a pose otherwise, for a task that rarely needs it)
        out = kernel(True, None)
    if has_motion(spec):  # the motion's loads need every pose's Jacobians: the reference pair
        array = np.asarray(poses)  # (made above)
        model = build_model(
            spec, array, psi_home, ordered=ordered, label=label, springs_needed=False
        )
        motion = motion_efforts(spec, robot, array, wrench_rows(model.j, model.j_inv), times=times)
        return evaluate_design(
            model,
            stiffness,
            preloads,
            psi_home,
            wrench_set,
            spec.actuators.epsilon,
            cases,
            motion=motion,
        )
    return _kernel_evaluation(spec, poses, psi_home, out, split)


def _kernel_evaluation(
    spec: Spec, poses: PoseSource, psi_home: FloatArray, out: KernelResult, split: int | None
) -> Evaluation:
    """The evaluation of :func:`evaluate_design_fast` from the kernel's result (a design
    without mass)."""
    wrench_set, cases = wrench_set_of(spec), wrench_cases_of(spec)

    def rows_at(index: np.ndarray) -> FloatArray:
        try:
            few = build_model(spec, poses[index], psi_home, ordered=False, springs_needed=False)
        except TaskError:  # a pose the kernel passed, validated again: named as the task's
            for i in np.unique(index):  # the first in the task's order
                label = f"task pose {int(i) + 1} of {len(poses)}"
                one = poses[np.array([int(i)])]
                build_model(spec, one, psi_home, ordered=False, label=label, springs_needed=False)
            raise
        return wrench_rows(few.j, few.j_inv)

    evaluation = _summarise(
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
        det=out.det,
        least=_whole_least(out.least_force, out.least_index),
    )
    return dataclasses.replace(
        evaluation,
        det_sign=out.det_sign,
        det_sign_range=out.det_sign_range,
        split_min_force=None if split is None else out.least_force[1, 0],
    )


def _whole_least(least_force: FloatArray, least_index: np.ndarray) -> tuple[FloatArray, np.ndarray]:
    """The least forces ``(1 + C, n)`` and their poses over all poses from the kernel's two
    parts (before its split and after, :class:`~preloadcli.core.reductions.KernelResult`)."""
    return fold_least(least_force[0], least_index[0], least_force[1], least_index[1])


def _raise_first_invalid(spec: Spec, poses: PoseSource, out: KernelResult, label: str) -> None:
    """The check kernel's first invalid pose reported as :func:`build_model` reports it: out of
    reach, then out of stroke, then ``J`` singular (the first of each the kernel found).

    Raises
    ------
    TaskError
        A pose out of reach, out of stroke, or where ``J`` is singular or nearly so.
    """
    if out.first_unreachable >= 0:
        raise_unreachable(spec, poses, out.first_unreachable, label)
    if out.first_out_of_stroke[0] >= 0:
        index, leg = out.first_out_of_stroke
        position = kinematics(robot_of(spec), poses[index : index + 1]).q[0, leg]
        raise_out_of_stroke(spec, poses, index, leg, float(position), label)
    if out.first_singular >= 0:
        raise_singular(spec, poses, out.first_singular, "J", out.first_singular_condition, label)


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
    meets_travel_limits, meets_assembly_limits : bool
        Each spring's travel over the task within ``limits.max_spring_travel``, each assembly
        angle's magnitude within ``limits.max_assembly_angle``, where given (and known).
    warnings : tuple of str
        Springs wound more than one turn (travel or assembly angle) with no limit given.
    """

    margin: float
    min_margin: float
    meets_margin: bool
    spring_torque_min: FloatArray
    spring_torque_max: FloatArray
    meets_torque_limits: bool
    meets_travel_limits: bool = True
    meets_assembly_limits: bool = True
    warnings: tuple[str, ...] = ()
    springs: SpringsCheck | None = None
    spring_travel: FloatArray | None = None
    """Per spring, how far its angle moves over the task, ``(tau_max - tau_min) / K_S``
    [rad]."""

    @property
    def spring_travel_deg(self) -> FloatArray | None:
        """:attr:`spring_travel` in degrees."""
        return None if self.spring_travel is None else np.rad2deg(self.spring_travel)

    @property
    def meets_spring_angle_limits(self) -> bool:
        """The travel and the assembly-angle limits both met."""
        return self.meets_travel_limits and self.meets_assembly_limits

    @property
    def ok(self) -> bool:
        """Every limit met."""
        parts_ok = self.springs is None or self.springs.ok
        return (
            self.meets_margin
            and self.meets_torque_limits
            and self.meets_travel_limits
            and self.meets_assembly_limits
            and parts_ok
        )


def check_limits(
    spec: Spec,
    evaluation: Evaluation,
    *,
    preloads: FloatArray | None = None,
    home_pose: FloatArray | None = None,
    ordered: bool = True,
) -> LimitsCheck:
    """Compare a design's margins and spring torques with ``spec.limits``; with ``preloads``
    [N m] also its assembly angles (:func:`spring_angle_limits`) and, for real spring parts
    (``springs.kind``), the parts' limits, with the pose deciding a failing one (from
    ``home_pose`` where the evaluation kept no torques).
    """
    limits = spec.limits
    min_margin = float(np.min(evaluation.min_actuator_force) + evaluation.epsilon)
    tolerance = FORCE_TOLERANCE * max(1.0, evaluation.epsilon)
    low = evaluation.spring_torque_min
    high = evaluation.spring_torque_max
    torque_ok = True
    lowest, highest = torque_limits_of(spec)  # max_spring_torque: a magnitude
    if highest is not None:
        torque_ok &= bool(np.all(high <= highest + 1e-9))
    if lowest is not None:
        torque_ok &= bool(np.all(low >= lowest - 1e-9))
    springs = None
    if is_real(spec) and preloads is not None:
        springs = check_springs(spec, preloads, low, high)
        if springs is not None and not springs.ok:  # name the poses that decide it
            torques = evaluation.spring_torques
            poses = np.asarray(evaluation.poses)  # (a streamed grid made: a failing part)
            if torques is None and home_pose is not None:
                torques = spring_torques_at(spec, poses, home_pose, preloads, ordered=ordered)
            springs = check_springs(spec, preloads, low, high, poses=poses, torques=torques)
    return LimitsCheck(
        margin=limits.margin,
        min_margin=min_margin,
        meets_margin=min_margin >= limits.margin - tolerance,
        spring_torque_min=low,
        spring_torque_max=high,
        meets_torque_limits=torque_ok,
        **spring_angle_limits(spec, low, high, preloads),
        springs=springs,
    )


#: One turn [rad]: a spring wound further (travel or assembly angle) is worth a warning.
ONE_TURN = 2 * np.pi


def spring_angle_limits(
    spec: Spec, low: FloatArray, high: FloatArray, preloads: FloatArray | None
) -> dict[str, Any]:
    """The spring-angle limits at a design: its springs' travel over the task,
    ``(tau_max - tau_min) / K_S`` (Eq. 21: the torque is linear in the angle), against
    ``limits.max_spring_travel``, and its assembly angles ``preload / K_S`` (Eq. 21 at the home
    pose) against ``limits.max_assembly_angle``, both magnitudes [rad]; warnings for more than
    one turn where no limit is given. The fields of :class:`LimitsCheck` they set."""
    limits = spec.limits
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    travel = (np.asarray(high) - np.asarray(low)) / stiffness
    angles = None if preloads is None else np.asarray(preloads, dtype=np.float64) / stiffness
    travel_ok = assembly_ok = True
    if limits.max_spring_travel is not None:
        travel_ok = bool(np.all(travel <= np.asarray(limits.max_spring_travel) + 1e-9))
    if limits.max_assembly_angle is not None and angles is not None:
        assembly_ok = bool(np.all(np.abs(angles) <= np.asarray(limits.max_assembly_angle) + 1e-9))
    warnings = []
    for i in range(travel.size):
        if limits.max_spring_travel is None and travel[i] > ONE_TURN:
            warnings.append(
                f"spring {i + 1} travels {np.degrees(travel[i]):.0f} deg over the task "
                f"({travel[i] / ONE_TURN:.2g} turns); limits.max_spring_travel bounds it"
            )
        if limits.max_assembly_angle is None and angles is not None and abs(angles[i]) > ONE_TURN:
            warnings.append(
                f"spring {i + 1} is wound {np.degrees(angles[i]):.0f} deg when mounted "
                f"({abs(angles[i]) / ONE_TURN:.2g} turns); limits.max_assembly_angle bounds it"
            )
    return {
        "meets_travel_limits": travel_ok,
        "meets_assembly_limits": assembly_ok,
        "warnings": tuple(warnings),
        "spring_travel": travel,
    }
