"""The fused check kernel: kinematics, Jacobians and closed-form margins in one pass.

The same mathematics as :func:`preloadcli.core.robot.kinematics` and
:func:`preloadcli.core.statics.worst_case_margins`, from the same definition of the robot (the
architecture's leg model, :mod:`preloadcli.core.architecture`), written for millions of poses:

- struct of arrays: every per-leg number and every entry of ``J``, ``J_psi``, ``J^-T`` is a
  separate ``(n,)`` array, so each operation is one contiguous, vectorised pass (no small-matrix
  LAPACK calls); ``J^-T`` and ``J^-T J_psi^T`` by the adjugate
  (:func:`~preloadcli.core.architecture.actuator_maps`);
- the spring angle relative to the home pose from one ``arctan2`` of the cross and dot products
  of the spring vectors, which is already wrapped (no remainder);
- chunked over poses, with the reductions (minima, bounds, first invalid pose) done per chunk,
  so that only the per-pose worst-case forces (and case forces) and ``det J`` are kept: about
  32 bytes per pose and wrench case, whatever the task size.

The reference implementation (``preloadcli.analysis.build_model`` and ``evaluate_design``) is
tested equal to this one.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Literal

import numpy as np

from preloadcli.core.architecture import (
    ActuatorMaps,
    Robot,
    actuator_maps,
    combine_springs,
    dot,
    jacobian_rows,
    leg_states,
    platform_joints,
    pose_coordinates,
)
from preloadcli.core.effort import unit_support, worst_effort
from preloadcli.core.grid_poses import GridPoses, PoseSource
from preloadcli.core.reductions import (
    ChunkReductions,
    KernelConstants,
    KernelResult,
    fold_least,
)
from preloadcli.core.robot import FloatArray, turns_within_pi, wrap_angle
from preloadcli.core.wrench import WrenchSet

#: Poses per chunk: large enough that the Python overhead per numpy call is small and that
#: threads rarely wait for the GIL, small enough for ~30 MB of temporaries per thread.
CHUNK = 65536
#: Threads for workspace chunks: the machine's cores, at most 8.
THREADS = min(8, os.cpu_count() or 1)

#: Which implementation of the kernel runs (:func:`check_kernel`).
Backend = Literal["auto", "numpy", "numba"]


def check_kernel(
    robot: Robot,
    poses: PoseSource,
    home_pose: FloatArray,
    psi_home: FloatArray,
    stiffness: FloatArray,
    preloads: FloatArray,
    wrench_set: WrenchSet,
    cases: FloatArray,
    *,
    threshold: float,
    ordered: bool,
    strokes: tuple[tuple[float, float] | None, ...] = (None, None, None),
    condition_limit: float = np.inf,
    chunk: int = CHUNK,
    threads: int = THREADS,
    progress: Callable[[int, int], None] | None = None,
    backend: Backend = "auto",
    per_pose: bool = True,
    split: int | None = None,
    signs: bool = False,
) -> KernelResult:
    """Closed-form backlash margins of a mounted design at every pose.

    Parameters
    ----------
    robot : Robot
        The robot.
    poses : ndarray, shape (N, n), or GridPoses
        [m, m, rad] (``[x, y]`` [m] without orientation; ``n`` the DOF); a grid: made by chunks.
    home_pose : ndarray, shape (n,)
        The home pose [m, m, rad].
    psi_home : ndarray, shape (s,)
        The home pose's spring angles [rad] (by exact inverse kinematics).
    stiffness, preloads : ndarray, shape (s,)
        ``K_S,i`` [N m/rad] and the spring torques at the home pose [N m].
    wrench_set : WrenchSet
        The admissible wrenches.
    cases : ndarray, shape (C, n)
        Particular wrenches [N, N, N m].
    threshold : float
        ``epsilon`` plus its comparison tolerance [N], for the scale bounds.
    ordered : bool
        A path (spring angles unwrapped along it) or a set of workspace poses (each angle taken
        within pi of the home pose's).
    strokes : tuple of (tuple of float or None)
        Per leg, limits of the actuated coordinate [m or rad]; the first pose beyond them is
        reported.
    condition_limit : float
        Poses beyond this Frobenius condition number of ``J`` are reported as singular.
    chunk : int
        Poses per pass.
    threads : int
        Threads for a workspace's chunks (numpy releases the GIL in its loops); a path's run
        in one, unwrapped chunk by chunk (the compiled kernel's in threads, in two passes).
    progress : callable, optional
        Called as ``progress(done, total)`` poses after each chunk (from the worker threads;
        the compiled kernel: after each of its calls, two per thread).
    backend : {"auto", "numpy", "numba"}
        ``"numpy"``: this module (the reference); ``"numba"``: the compiled kernel
        (:mod:`preloadcli.core.compiled_kernel`, the same numbers bit for bit where the C
        library's sin and cos are numpy's, else to rounding; needs the ``[fast]``
        extra); ``"auto"``: the compiled kernel where it is installed and pays for its loading
        (:func:`~preloadcli.core.compiled_kernel.compiled_pays`: from 2e6 poses, whatever the
        process ran before), else numpy.
    per_pose, signs : bool
        Keep the per-pose arrays; else only the reductions (least forces, their poses, the
        range of the signs of ``det J``) and, with ``signs``, the sign at each pose (a byte).
    split : int, optional
        The least forces of the poses before ``split`` and of those from it on, apart (a
        workspace's grid and boundary); None: all poses are the first part.
    """
    poses, cases = _validated(robot, poses, cases, ordered)
    split = len(poses) if split is None else min(max(int(split), 0), len(poses))
    limits = (threshold, strokes, condition_limit)
    design = _constants(robot, home_pose, psi_home, stiffness, preloads, *limits)
    run = (design, poses, wrench_set, cases, ordered, chunk, threads, progress, per_pose, split)
    return _dispatched(robot, backend, (*run, signs))


def _dispatched(robot: Robot, backend: Backend, run: tuple[Any, ...]) -> KernelResult:
    """The kernel run on the backend :func:`check_kernel` chooses (:func:`_runs_compiled`);
    ``run``: the two kernels' arguments."""
    if _runs_compiled(robot, len(run[1]), backend):
        from preloadcli.core import compiled_runs

        return compiled_runs.compiled_check(*run)
    return _numpy_kernel(*run)


def _constants(
    robot: Robot,
    home_pose: FloatArray,
    psi_home: FloatArray,
    stiffness: FloatArray,
    preloads: FloatArray,
    threshold: float,
    strokes: tuple[tuple[float, float] | None, ...],
    condition_limit: float,
) -> KernelConstants:
    """The constants of :func:`check_kernel` (its parameters) gathered."""
    return KernelConstants(
        robot=robot,
        spring_home=_leg_spring_angles(robot, home_pose, psi_home),  # angle(s_i) at home
        theta_home=float(home_pose[2]) if robot.dof > 2 else 0.0,
        stiffness=np.asarray(stiffness, dtype=np.float64),
        preloads=np.asarray(preloads, dtype=np.float64),
        threshold=float(threshold),
        strokes=tuple(strokes),
        condition_limit=float(condition_limit),
    )


def _runs_compiled(robot: Robot, poses: int, backend: Backend) -> bool:
    """Whether :func:`check_kernel` runs the compiled kernel for ``backend`` (its docstring);
    ``"numba"`` for a robot it does not compile is refused."""
    if backend not in ("auto", "numpy", "numba"):
        raise ValueError(f'backend must be "auto", "numpy" or "numba", got {backend!r}')
    if backend == "numba" and not _compiles(robot):
        raise ValueError(
            f"the compiled kernel runs 3-DOF robots with a spring per leg, not a "
            f"{robot.architecture.name} with springs at {robot.spring_location}"
        )
    if backend == "numpy" or not _compiles(robot):
        return False
    from preloadcli.core import compiled_kernel

    return backend == "numba" or compiled_kernel.compiled_pays(robot, poses)


def _validated(
    robot: Robot, poses: PoseSource, cases: FloatArray, ordered: bool
) -> tuple[PoseSource, FloatArray]:
    """The poses ``(N, n)`` (an array, or a grid unless ``ordered``: a path's are an array)
    and cases ``(C, n)`` as float arrays, of the robot's width."""
    if ordered and isinstance(poses, GridPoses):
        raise ValueError("a path's poses are an array, not a workspace grid")
    dof = robot.dof
    if not isinstance(poses, GridPoses):
        poses = np.asarray(poses, dtype=np.float64)
    cases = np.asarray(cases, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != dof or (cases.size and cases.shape[-1] != dof):
        raise ValueError(
            f"a {robot.architecture.name} takes poses (N, {dof}) and wrenches (C, {dof}), got "
            f"poses {poses.shape} and cases {cases.shape}"
        )
    return poses, cases.reshape(-1, dof)


def _numpy_kernel(
    constants: KernelConstants,
    poses: PoseSource,
    wrench_set: WrenchSet,
    cases: FloatArray,
    ordered: bool,
    chunk: int,
    threads: int,
    progress: Callable[[int, int], None] | None,
    per_pose: bool,
    split: int,
    signs: bool,
) -> KernelResult:
    """:func:`check_kernel` by numpy: chunk by chunk (a workspace's in threads), the chunks'
    reductions merged."""
    robot = constants.robot
    n, dof = poses.shape
    room = n if per_pose else 0  # the per-pose arrays, or chunk-local ones
    worst = np.empty((dof, room))  # component-major: contiguous writes, transposed on return
    case_forces = np.empty((len(cases), dof, room))
    det = np.empty(room)
    det_sign = np.empty(n if per_pose or signs else 0, dtype=np.int8)
    starts = range(0, n, chunk)
    lock = threading.Lock()
    finished = [0]

    def run(start: int, previous: FloatArray | None) -> tuple[ChunkReductions, FloatArray]:
        stop = min(n, start + chunk)
        state = ChunkReductions(len(cases), robot.spring_count, dof)
        part = slice(start, stop) if per_pose else slice(0, stop - start)
        forces, along, determinant = (
            (worst, case_forces, det[part]) if per_pose else _room(dof, len(cases), stop - start)
        )
        last = _chunk(
            constants,
            poses.chunk(start, stop) if isinstance(poses, GridPoses) else poses[start:stop],
            wrench_set,
            cases,
            ordered,
            previous,
            start,
            forces[:, part],
            along[:, :, part],
            determinant,
            state,
        )
        sign = (determinant > 0.0).view(np.int8) - (determinant < 0.0)
        if det_sign.size:
            det_sign[start:stop] = sign
        if sign.size:
            state.sign_range = (int(sign.min()), int(sign.max()))
        _least(state, forces[:, part], along[:, :, part], start, split)
        if progress is not None:
            with lock:
                finished[0] += stop - start
                progress(finished[0], n)
        return state, last

    states: list[ChunkReductions] = []
    if ordered or threads <= 1 or len(starts) < 2:
        previous: FloatArray | None = None
        for start in starts:  # a path's unwrapping runs from chunk to chunk, in order
            state, previous = run(start, previous if ordered else None)
            states.append(state)
    else:
        # numpy releases the GIL in its loops: independent workspace chunks in threads.
        with ThreadPoolExecutor(max_workers=threads) as pool:
            states = [state for state, _ in pool.map(lambda s: run(s, None), starts)]
    state = ChunkReductions.merge(states, len(cases), robot.spring_count, dof)
    return KernelResult(
        worst_force=worst.T if per_pose else None,
        case_forces=np.swapaxes(case_forces, 1, 2) if per_pose else None,
        det=det if per_pose else None,
        det_sign=det_sign if per_pose or signs else None,
        **state.result_fields(),
    )


def _room(dof: int, count: int, length: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Room for one chunk's forces ``(dof, length)``, case forces and ``det J``."""
    return np.empty((dof, length)), np.empty((count, dof, length)), np.empty(length)


def _least(
    state: ChunkReductions, worst: FloatArray, cases: FloatArray, start: int, split: int
) -> None:
    """A chunk's least forces and their poses (``np.argmin``'s rule) into ``state``, apart
    before and from pose ``split``: ``worst`` (n, L) and ``cases`` (C, n, L) are the chunk's
    forces from pose ``start`` on."""
    rows = np.concatenate([worst[None], cases])  # (1 + C, n, L)
    length = rows.shape[-1]
    cut = min(max(split - start, 0), length)
    for part, (low, high) in enumerate(((0, cut), (cut, length))):
        if high <= low:
            continue
        piece = rows[..., low:high]
        index = np.argmin(piece, axis=-1)
        value = np.take_along_axis(piece, index[..., None], axis=-1)[..., 0]
        state.least[part], state.least_at[part] = fold_least(
            state.least[part], state.least_at[part], value, index + start + low
        )


def _compiles(robot: Robot) -> bool:
    """Whether the compiled kernel runs this robot: 3 DOF, one spring per leg (its body is
    written for those; others run here)."""
    arch = robot.architecture
    return arch.dof == 3 and robot.spring_location not in arch.spring_maps


def _leg_spring_angles(robot: Robot, home_pose: FloatArray, psi_home: FloatArray) -> FloatArray:
    """``angle(s_i)`` per leg at the home pose [rad]: ``psi_i,home + k_i theta_home`` with one
    spring per leg, else from the legs' spring vectors there (exact inverse kinematics at
    ``home_pose``: the springs' ``psi_home`` is then not used, since it does not give the legs'
    angles)."""
    if robot.spring_location not in robot.architecture.spring_maps:
        theta = float(home_pose[2]) if robot.dof > 2 else 0.0
        return np.asarray(psi_home + robot.turns * theta, dtype=np.float64)
    x, y, angle = pose_coordinates(np.asarray(home_pose, dtype=np.float64).reshape(1, -1))
    legs = leg_states(np, robot, platform_joints(np, robot, x, y, angle))
    return np.array([float(np.arctan2(leg.spring_y, leg.spring_x)[0]) for leg in legs])


# NaN and inf at unreachable or singular poses run through the whole chunk (Eq. 20 with them
# too); the state reports those poses and the caller refuses the task, so no warning is due.
@np.errstate(invalid="ignore", divide="ignore", over="ignore")
def _chunk(
    k: KernelConstants,
    poses: FloatArray,
    wrench_set: WrenchSet,
    cases: FloatArray,
    ordered: bool,
    previous: FloatArray | None,
    offset_index: int,
    worst: FloatArray,
    case_forces: FloatArray,
    det: FloatArray,
    state: ChunkReductions,
) -> FloatArray:
    """One chunk of :func:`check_kernel`; returns the chunk's last spring angle changes (for
    a path's unwrapping across chunks).

    Springs between legs (a spring map): the legs' angle changes are combined into each
    spring's before it is wrapped within pi of the home pose's (a workspace) or unwrapped
    along the path, so that a leg turning past pi from home does not shift a spring by 2 pi.
    """
    x = np.ascontiguousarray(poses[:, 0])
    y = np.ascontiguousarray(poses[:, 1])
    theta: FloatArray | float = 0.0  # no orientation: theta = 0
    if poses.shape[1] > 2:
        angles = np.ascontiguousarray(poses[:, 2])
        theta = angles
        if angles[0] == angles[-1] and np.all(angles == angles[0]):
            theta = float(angles[0])  # one orientation (most workspace chunks): scalars broadcast
    robot = k.robot
    spring_rows = robot.architecture.spring_maps.get(robot.spring_location)
    relative = np.empty((robot.dof, poses.shape[0]))  # angle(s_i) - angle(s_i,home) per leg
    turned = theta - k.theta_home  # the platform's rotation from the home pose
    with np.errstate(invalid="ignore", divide="ignore"):
        platform = platform_joints(np, k.robot, x, y, theta)
        legs = leg_states(np, k.robot, platform)  # the architecture's model, once per leg
        unreachable = np.zeros(poses.shape[0], dtype=bool)
        for i, leg in enumerate(legs):
            unreachable |= ~(leg.reach >= 0.0)  # NaN counts as unreachable
            stroke = k.strokes[i]
            if stroke is not None and state.first_out_of_stroke[0] < 0:
                outside = np.flatnonzero((leg.q < stroke[0]) | (leg.q > stroke[1]))
                if outside.size:
                    state.first_out_of_stroke = (offset_index + int(outside[0]), i)
            # psi_i - psi_i,home = angle(s_i) - angle(s_i,home) - k_i (theta - theta_home), the
            # first difference from one arctan2 of the cross and dot products (in (-pi, pi]).
            hc, hs = k.home_cos[i], k.home_sin[i]
            turn = np.arctan2(
                hc * leg.spring_y - hs * leg.spring_x, hc * leg.spring_x + hs * leg.spring_y
            )
            if leg.turns:
                np.subtract(turn, turned, out=relative[i])
            else:
                relative[i] = turn
        rows = jacobian_rows(legs, platform, robot.dof, spring_rows)
        maps = actuator_maps(rows)  # J^-T and J^-T J_psi^T by the adjugate
        norm_j = sum(v * v for row in rows.j for v in row)
        norm_inv = sum(v * v for row in maps.rows for v in row)
        condition = np.sqrt(norm_j * norm_inv)  # Frobenius condition number of J
        det[:] = maps.det

    if state.first_unreachable < 0 and np.any(unreachable):
        state.first_unreachable = offset_index + int(np.argmax(unreachable))
    if state.first_singular < 0:
        singular = ~(condition <= k.condition_limit)  # NaN and inf count as singular
        if np.any(singular):
            first = int(np.argmax(singular))
            state.first_singular = offset_index + first
            state.first_singular_condition = float(np.broadcast_to(condition, x.shape)[first])

    relative = _spring_changes(relative, spring_rows, ordered, previous)
    _efforts(k, maps, relative, wrench_set, cases, worst, case_forces, state)
    return relative[:, -1]


def _spring_changes(
    relative: FloatArray,
    spring_rows: tuple[tuple[int, ...], ...] | None,
    ordered: bool,
    previous: FloatArray | None,
) -> FloatArray:
    """The springs' angle changes ``(s, N)`` from the legs' ``relative`` ``(n, N)`` [rad]: each
    within pi of the home pose's, and for a path continuous along it from ``previous`` (the
    last chunk's)."""
    if spring_rows is not None:  # springs between legs: each spring's change, then wrapped
        combined = np.stack(combine_springs(spring_rows, relative))
        relative = wrap_angle(combined)
    else:
        relative = turns_within_pi(relative)
    if ordered:  # ... and for a path, continuous along it and across chunks
        start = relative[:, :1] if previous is None else previous[:, None]
        relative = np.unwrap(np.hstack([start, relative]), axis=1)[:, 1:]
    return relative


def _efforts(
    k: KernelConstants,
    maps: ActuatorMaps,
    dpsi: FloatArray,
    wrench_set: WrenchSet,
    cases: FloatArray,
    worst: FloatArray,
    case_forces: FloatArray,
    state: ChunkReductions,
) -> None:
    """Eq. 21's spring torques and Eq. 20's efforts of a chunk, into ``worst`` and
    ``case_forces``, with the chunk's reductions (torque range, scale bounds)."""
    tau = k.preloads[:, None] - k.stiffness[:, None] * dpsi  # Eq. 21
    state.torque_min = np.minimum(state.torque_min, tau.min(axis=1))
    state.torque_max = np.maximum(state.torque_max, tau.max(axis=1))
    has_offset = bool(np.any(wrench_set.offset))
    offset = tuple(wrench_set.offset)
    for i in range(k.robot.dof):  # one actuator per leg
        row = maps.rows[i]  # r_i: row i of J^-T
        unit = unit_support(np, wrench_set, *row)  # h_W at unit size
        share, numerator, worst[i] = worst_effort(
            maps.springs[i], tuple(tau), row, unit, wrench_set.size, offset, has_offset, k.threshold
        )
        state.set_scale.add(numerator, unit)
        for index, wrench in enumerate(cases):
            along = dot(row, tuple(wrench))
            np.add(along, share, out=case_forces[index, i])
            np.negative(case_forces[index, i], out=case_forces[index, i])  # Eq. 20 under it
            state.case_scales[index].add(k.threshold - share, along)
