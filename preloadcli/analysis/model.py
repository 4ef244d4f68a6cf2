"""The robot's kinematics along a task: poses, Jacobians, validation, pose budgets.

SI units throughout; errors name the field or the task pose.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from preloadcli import tasks
from preloadcli.core.architecture import Robot
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.core.grid_poses import PoseSource
from preloadcli.core.integration import integrate_spring_angles
from preloadcli.core.jacobians import spring_joint_jacobian
from preloadcli.core.linalg import frobenius_condition, inverse
from preloadcli.core.robot import (
    FloatArray,
    Kinematics,
    kinematics,
    unwrap_along_path,
    wrap_near,
)
from preloadcli.core.wrench import WrenchSet
from preloadcli.errors import SpecError, TaskError
from preloadcli.spec import LoadedSpec, Spec, Workspace
from preloadcli.vocabulary import TaskKind, WrenchKind

#: Relative tolerance [-] below -epsilon that still counts as "at the threshold" when deciding
#: ``backlash_free``: forces are compared as ``tau_p >= -epsilon - TOLERANCE * max(1, epsilon)``.
FORCE_TOLERANCE = 1e-9


#: Memory each command keeps per task pose, relative to ``check``'s (about 100 bytes; measured
#: with benchmarks/run.py): the pose budget of a command is ``analysis.max_poses`` over this,
#: so that every command stays within about 1 GB at the default budget.
POSE_COST = {"check": 1, "solve": 10, "statics": 100, "stiffness": 100}


def pose_budget(spec: Spec, command: str) -> tuple[int, str]:
    """The pose budget of a command and how the message names it.

    Raises SpecError for springs still to be sized (``springs.size``) in a command other than
    ``solve``, which is the one that sizes them.
    """
    if spec.springs.size is not None and command != "solve":
        raise SpecError(
            f"springs.size: only `preload solve` sizes the spring part; give springs.part "
            f"(the part list of a solve) to {command}"
        )
    cost = POSE_COST[command]
    if cost == 1:
        return spec.analysis.max_poses, "analysis.max_poses"
    return max(1, spec.analysis.max_poses // cost), (
        f"analysis.max_poses / {cost}: {command} keeps about {cost} times the memory per pose "
        "of check"
    )


#: Commands that evaluate every wrench case at every task pose, keeping an N x 3 array of forces
#: per case: for them ``poses x wrench.cases`` must fit ``analysis.max_poses`` as well.
CASE_COMMANDS = ("check", "solve")


def task_poses_of(loaded: LoadedSpec, command: str, with_boundary: bool = False) -> tasks.TaskPoses:
    """The spec's task poses within the command's pose budget (and, for check and solve, within
    ``analysis.max_poses / len(wrench.cases)``); ``with_boundary``: a workspace's boundary
    after its grid in one array (``with_tail``, :func:`preloadcli.tasks.task_poses`)."""
    task = task_stream_of(loaded, command, with_boundary)
    return task.materialised() if isinstance(task, tasks.WorkspaceStream) else task


def task_stream_of(
    loaded: LoadedSpec, command: str, with_boundary: bool = False
) -> tasks.TaskPoses | tasks.WorkspaceStream:
    """:func:`task_poses_of` with a workspace's grid not made: its
    :class:`~preloadcli.tasks.WorkspaceStream` (:func:`preloadcli.tasks.task_stream`)."""
    spec = loaded.spec
    budget, source = pose_budget(spec, command)
    cases = len(spec.wrench.cases)
    if command in CASE_COMMANDS and cases > 1 and spec.analysis.max_poses // cases < budget:
        budget = max(1, spec.analysis.max_poses // cases)
        source = (
            f"analysis.max_poses / {cases}: {command} keeps an N x 3 array of forces for each "
            f"of the {cases} wrench.cases, and poses x cases must fit analysis.max_poses"
        )
    oriented = pose_dimension(spec) == 3
    poses = tasks.task_stream(spec.task, loaded.base_dir, budget, source, oriented, with_boundary)
    if isinstance(poses, tasks.WorkspaceStream):
        return stream_in_robot_dimension(spec, poses)
    return in_robot_dimension(spec, poses)


def pose_dimension(spec: Spec) -> int:
    """Entries of the spec's robot's pose: 3 ``[x, y, theta]``, or 2 ``[x, y]`` for a robot
    without orientation (its pose's names :attr:`Architecture.pose_names`)."""
    return ARCHITECTURES[spec.robot.architecture].dof


def in_robot_dimension(spec: Spec, task: tasks.TaskPoses) -> tasks.TaskPoses:
    """The task's poses ``(N, 3)`` as the robot's, ``(N, dof)``: without orientation its
    ``theta`` column (0: the spec refuses an orientation for such a robot) is dropped."""
    dof = pose_dimension(spec)
    if task.poses.shape[-1] == dof:
        return task
    turned = np.flatnonzero(task.poses[:, dof:].any(axis=-1))
    if turned.size:  # only a CSV path states an orientation per pose
        name = ARCHITECTURES[spec.robot.architecture].name
        raise SpecError(
            f"task.path.csv: row {int(turned[0]) + 1} has an orientation "
            f"{np.rad2deg(task.poses[turned[0], dof]):g} deg; a {name}'s end effector is a "
            "point: leave the theta column out (or 0)"
        )
    tail = None if task.with_tail is None else task.with_tail[:, :dof]
    return dataclasses.replace(task, poses=task.poses[:, :dof], with_tail=tail)


def stream_in_robot_dimension(spec: Spec, task: tasks.WorkspaceStream) -> tasks.WorkspaceStream:
    """A workspace's stream with poses of the robot's width (:func:`in_robot_dimension`; the
    spec gives a robot without orientation none)."""
    dof = pose_dimension(spec)
    grid = task.poses
    if grid.width == dof:
        return task
    narrow = dataclasses.replace(grid, tail=grid.tail[:, :dof], width=dof)
    return dataclasses.replace(task, poses=narrow)


def robot_of(spec: Spec) -> Robot:
    """The core :class:`~preloadcli.core.architecture.Robot` of a spec (shorthand expanded)."""
    robot = spec.robot.expanded()
    return Robot(
        architecture=ARCHITECTURES[robot.architecture],
        legs=tuple(leg.to_core() for leg in robot.legs),
        spring_location=spec.springs.location,
    )


def strokes_of(spec: Spec) -> tuple[tuple[float, float] | None, ...]:
    """Per leg, the limits of the actuated coordinate (None: no limit)."""
    robot = spec.robot.expanded()
    limit = ARCHITECTURES[robot.architecture].range_field
    return tuple(getattr(leg, limit) if limit else None for leg in robot.legs)


def torque_limits_of(spec: Spec) -> tuple[FloatArray | None, FloatArray | None]:
    """The spring torques' bounds ``(low, high)`` [N m] of ``spec.limits``:
    ``max_spring_torque`` is a magnitude (``|tau| <= max``: springs wound the negative way are
    limited too), ``min_spring_torque`` keeps its signed meaning (``tau >= min``)."""
    limits = spec.limits
    low = None if limits.min_spring_torque is None else np.asarray(limits.min_spring_torque)
    if limits.max_spring_torque is None:
        return low, None
    high = np.abs(np.asarray(limits.max_spring_torque, dtype=np.float64))
    return (-high if low is None else np.maximum(low, -high)), high


def wrench_set_of(spec: Spec) -> WrenchSet:
    """The admissible wrench set of a spec, with its constant offset: of dimension 2 (a force
    ``[fx, fy]`` [N]) for a robot without orientation, whose ``force_bound`` alone bounds the
    force's magnitude."""
    wrench = spec.wrench
    offset = np.asarray(wrench.offset, dtype=np.float64)
    kind = wrench.kind
    if kind == "norm_bound":
        return WrenchSet.norm_ball(wrench.bound, offset, offset.size)  # Eq. 2, m = bound**2
    if kind == "force_bound" and wrench.moment_bound is None:  # a force only: its norm ball
        assert wrench.force_bound is not None and offset.size == 2
        return WrenchSet.norm_ball(wrench.force_bound, offset, dimension=2)
    if kind == "force_bound":
        assert wrench.force_bound is not None and wrench.moment_bound is not None
        parameters = np.array([wrench.force_bound, wrench.moment_bound])
        return WrenchSet(WrenchKind.force_moment, parameters, offset)
    values = getattr(wrench, kind)
    return WrenchSet(WrenchKind(kind), np.asarray(values, dtype=np.float64), offset)


def wrench_cases_of(spec: Spec) -> FloatArray:
    """The spec's ``wrench.cases``, ``(C, 3)`` [N, N, N m] (``(C, 2)`` [N, N] for a robot
    without orientation)."""
    return np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, pose_dimension(spec))


def describe_pose(pose: FloatArray) -> str:
    """A pose in the user's units: ``[12.000 mm, -4.000 mm, 0.000 deg]`` (``[12.000 mm,
    -4.000 mm]`` without orientation)."""
    x, y, *theta = (float(v) for v in pose)
    angle = "".join(f", {np.rad2deg(t):.3f} deg" for t in theta)
    return f"[{x * 1e3:.3f} mm, {y * 1e3:.3f} mm{angle}]"


def locate_pose(label: str, index: int, count: int, pose: FloatArray) -> str:
    """Where a pose is, for a message: ``task pose 3 of 360 at [...]`` (one pose: no number)."""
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
        Actuated joint coordinates [m or rad].
    psi : ndarray, shape (N, 3)
        Spring angles [rad], continuous with the home pose's (unwrapped along a path).
    j, j_psi : ndarray, shape (N, 3, 3)
        ``J = dq/dx`` (Eqs. 3-6) and ``J_psi = dpsi/dx``.
    j_psi_q : ndarray, shape (N, 3, 3)
        ``J_psi_q = J_psi J^-1`` (Eq. 9); ``J_psi_q^T = J^-T J_psi^T`` maps spring torques to
        actuator efforts (Eq. 20).
    j_inv : ndarray, shape (N, 3, 3)
        ``J^-1``.
    det : ndarray, shape (N,)
        ``det J``.
    kinematics : Kinematics
        The per-leg kinematics the matrices come from (joints, spring vectors, reach).
    """

    poses: FloatArray
    q: FloatArray
    psi: FloatArray
    j: FloatArray
    j_psi: FloatArray
    j_psi_q: FloatArray
    j_inv: FloatArray
    det: FloatArray
    kinematics: Kinematics


def _validate_poses(
    spec: Spec, poses: FloatArray, label: str, kin: Kinematics | None = None
) -> None:
    """Raise TaskError naming the first pose a leg of the robot cannot reach."""
    kin = kin if kin is not None else kinematics(robot_of(spec), poses)
    bad = np.any(~(kin.reach >= 0.0) | ~np.isfinite(kin.q), axis=-1)
    if np.any(bad):
        raise_unreachable(spec, poses, int(np.argmax(bad)), label)


def raise_unreachable(spec: Spec, poses: PoseSource, index: int, label: str) -> None:
    """Raise TaskError for pose ``index``, naming the first leg that cannot reach it."""
    robot = robot_of(spec)
    kin = kinematics(robot, poses[index : index + 1])
    bad = ~(kin.reach[0] >= 0.0) | ~np.isfinite(kin.q[0])
    leg = int(np.argmax(bad))
    detail = robot.architecture.reach_detail(robot.legs[leg], kin.joints[0, leg])
    raise TaskError(
        f"{locate_pose(label, index, len(poses), poses[index])}: leg {leg + 1} cannot reach it"
        + (f" ({detail})" if detail else ""),
        reason="unreachable",
    )


def _stroke_field(spec: Spec, leg: int) -> str:
    return (
        "robot.stroke"
        if getattr(spec.robot, "legs", None) is None
        else (f"robot.legs[{leg}].stroke")
    )


def _check_stroke(spec: Spec, poses: FloatArray, q: FloatArray, label: str) -> None:
    """Raise TaskError naming the first pose where an actuator leaves its stroke."""
    for leg, stroke in enumerate(strokes_of(spec)):
        if stroke is None:
            continue
        outside = np.flatnonzero((q[:, leg] < stroke[0]) | (q[:, leg] > stroke[1]))
        if outside.size:
            index = int(outside[0])
            raise_out_of_stroke(spec, poses, index, leg, float(q[index, leg]), label)


def raise_out_of_stroke(
    spec: Spec, poses: PoseSource, index: int, leg: int, position: float, label: str
) -> None:
    """Raise TaskError: actuator ``leg`` at ``position`` [m] leaves its stroke at ``index``."""
    stroke = strokes_of(spec)[leg]
    assert stroke is not None
    raise TaskError(
        f"{locate_pose(label, index, len(poses), poses[index])}: "
        f"{robot_of(spec).architecture.actuator_name} {leg + 1} at "
        f"{position * 1e3:.3f} mm leaves the stroke [{stroke[0] * 1e3:g} mm, "
        f"{stroke[1] * 1e3:g} mm] ({_stroke_field(spec, leg)})",
        reason="out_of_stroke",
    )


def _check_condition(
    spec: Spec, poses: FloatArray, name: str, condition: FloatArray, label: str
) -> None:
    """Raise TaskError naming the first pose whose condition number exceeds the limit."""
    singular = ~(condition <= spec.analysis.condition_limit)  # NaN and inf count as singular
    if np.any(singular):
        index = int(np.argmax(singular))
        raise_singular(spec, poses, index, name, float(condition[index]), label)


def raise_singular(
    spec: Spec, poses: PoseSource, index: int, name: str, condition: float, label: str
) -> None:
    """Raise TaskError: the matrix ``name`` is (nearly) singular at pose ``index``."""
    limit = spec.analysis.condition_limit
    where = locate_pose(label, index, len(poses), poses[index])
    if not math.isfinite(condition):  # det = 0 exactly (NaN from 0/0, inf): no inverse at all
        raise TaskError(
            f"{where}: the robot is singular there ({name} has no inverse: its condition number "
            f"is infinite, above analysis.condition_limit {limit:.3g})",
            reason="singular",
        )
    raise TaskError(
        f"{where}: the robot is singular or nearly so (Frobenius condition number of {name} "
        f"{condition:.3g} exceeds analysis.condition_limit {limit:.3g})",
        reason="singular",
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
        :mod:`preloadcli.core.integration`, 3-PRR only) instead of exact inverse kinematics.

    Raises
    ------
    TaskError
        A pose no leg can reach, an actuator out of its stroke, or a (nearly) singular pose.
    """
    poses = np.asarray(poses, dtype=np.float64)
    robot = robot_of(spec)
    kin = kinematics(robot, poses)
    _validate_poses(spec, poses, label, kin)
    if ordered:
        psi = unwrap_along_path(kin.psi)
        psi = psi + 2 * np.pi * np.round((psi_home - psi[0]) / (2 * np.pi))
    else:
        psi = wrap_near(kin.psi, psi_home)
    if integrated:
        kin = integrate_spring_angles(robot, poses, psi[0])
        psi = kin.psi
    j_inv, det = inverse(kin.j)
    _check_stroke(spec, poses, kin.q, label)
    _check_condition(spec, poses, "J", frobenius_condition(kin.j, j_inv), label)
    j_psi_q = spring_joint_jacobian(kin.j_psi, j_inv)  # after the check: J^-1 is finite
    if springs_needed:
        jpsi_inv = inverse(j_psi_q)[0]
        _check_condition(spec, poses, "J_psi_q", frobenius_condition(j_psi_q, jpsi_inv), label)
    return PoseModel(
        poses=poses,
        q=kin.q,
        psi=psi,
        j=kin.j,
        j_psi=kin.j_psi,
        j_psi_q=j_psi_q,
        j_inv=j_inv,
        det=det,
        kinematics=kin,
    )


def home_spring_angles(spec: Spec, home_pose: FloatArray) -> FloatArray:
    """Spring angles at the home pose by exact inverse kinematics [rad]."""
    pose = np.asarray(home_pose, dtype=np.float64).reshape(1, pose_dimension(spec))
    kin = kinematics(robot_of(spec), pose)
    _validate_poses(spec, pose, "home pose", kin)
    return kin.psi[0]


def workspace_edge(workspace: Workspace) -> FloatArray:
    """A workspace's boundary as poses, at every orientation sample in turn, ``(M, 3)``."""
    return tasks.workspace_edge(workspace)


def task_stream_with_boundary(
    loaded: LoadedSpec, command: str
) -> tuple[tasks.TaskPoses | tasks.WorkspaceStream, PoseSource, int]:
    """:func:`task_with_boundary` with a workspace's poses not made: its
    :class:`~preloadcli.tasks.WorkspaceStream` and its grid's
    :class:`~preloadcli.core.grid_poses.GridPoses` (grid, then boundary)."""
    task = task_stream_of(loaded, command, with_boundary=True)
    if isinstance(task, tasks.WorkspaceStream):
        return task, task.poses, len(task)
    return task_with_boundary(loaded, command, task)


def task_with_boundary(
    loaded: LoadedSpec, command: str, made: tasks.TaskPoses | None = None
) -> tuple[tasks.TaskPoses, FloatArray, int]:
    """The task's poses, plus a workspace's boundary (at every orientation sample); and the
    number of grid poses, which come first (0 for a path). ``made``: the task's poses, if
    already made (with the boundary)."""
    task = task_poses_of(loaded, command, with_boundary=True) if made is None else made
    if task.kind != TaskKind.workspace:
        return task, task.poses, 0
    assert task.with_tail is not None  # the grid and the boundary in one array
    return task, task.with_tail, len(task)


def check_crossings(
    spec: Spec,
    task: tasks.TaskPoses | tasks.WorkspaceStream,
    poses: PoseSource,
    grid_size: int,
    det: FloatArray | np.ndarray,
    label: str = "task pose",
) -> None:
    """Raise TaskError where ``det J`` changes sign between neighbouring samples of the task.

    A sign change of ``det J`` between two neighbouring poses means that the continuous task
    between them crosses a direct (parallel) singularity, where the actuator efforts are
    unbounded, however well conditioned the samples themselves are. Neighbours: consecutive
    poses of a path (and its last and first if closed); grid neighbours along x and y at each
    orientation and the same position at consecutive orientations of a workspace grid (its
    first ``grid_size`` poses); consecutive poses of each closed boundary that follows the grid.

    Parameters
    ----------
    spec : Spec
        For the workspace's resolution.
    task : TaskPoses or WorkspaceStream
        The task the poses come from (a stream's grid positions are made only where the
        signs differ, to find the neighbours).
    poses : ndarray, shape (N, 3), or GridPoses
        The evaluated poses: the task's, then (for a workspace) its boundary at each
        orientation sample.
    grid_size : int
        How many of ``poses`` are the task's grid (0 for a path).
    det : ndarray, shape (N,)
        ``det J`` at each pose, or its signs (int8: -1, 0, 1) as the check kernel keeps them.

    Most tasks keep one sign of ``det J`` throughout: then no pair of neighbours can have
    opposite signs, and two passes over the signs decide it (before any neighbour is sought).
    """
    sign = det if det.dtype == np.int8 else np.sign(det).astype(np.int8)
    if not (sign.size and sign.min() < 0 < sign.max()):  # one sign (or 0) everywhere
        return
    if task.kind == TaskKind.path:
        _first_path_crossing(poses, sign, task.closed, 0, label)
        return
    workspace = spec.task.workspace
    grid_xy = task.grid_xy
    assert workspace is not None and grid_xy is not None and task.orientations is not None
    _first_grid_crossing(poses, sign[:grid_size], grid_xy, workspace.resolution, label)
    edge = len(poses) - grid_size
    blocks = len(task.orientations)
    for k in range(blocks):  # the boundary at each orientation sample: closed paths
        start = grid_size + k * (edge // blocks)
        stop = grid_size + (k + 1) * (edge // blocks)
        _first_path_crossing(poses, sign[start:stop], True, start, "boundary pose")


def _raise_crossing(poses: PoseSource, first: int, second: int, label: str) -> None:
    raise TaskError(
        f"{label}s {first + 1} and {second + 1} of {len(poses)} at {describe_pose(poses[first])} "
        f"and {describe_pose(poses[second])}: det J changes sign between them, so the task "
        "crosses a direct singularity there (unbounded actuator efforts); change the task or "
        "the robot",
        reason="singular",
    )


def _first_path_crossing(
    poses: PoseSource, sign: np.ndarray, closed: bool, offset: int, label: str
) -> None:
    """Raise at the first consecutive pair (and last-first if closed) of opposite signs."""
    if sign.size < 2:
        return
    changes = np.flatnonzero(sign[1:] * sign[:-1] < 0)
    if changes.size:
        first = offset + int(changes[0])
        _raise_crossing(poses, first, first + 1, label)
    if closed and sign[-1] * sign[0] < 0:
        _raise_crossing(poses, offset + sign.size - 1, offset, label)


def _first_grid_crossing(
    poses: PoseSource, sign: np.ndarray, grid_xy: FloatArray, resolution: float, label: str
) -> None:
    """Raise at the first pair of grid neighbours (x, y, orientation) of opposite signs.

    The signs are laid on a raster of the grid's bounding box per orientation (int8, 0 outside
    the region), so that neighbours are shifted rasters: no list of pairs is built.
    """
    positions = grid_xy.shape[0]
    if positions == 0:
        return
    orientations = sign.size // positions
    cells = np.rint((grid_xy - grid_xy.min(axis=0)) / resolution).astype(np.int64)
    nx, ny = (int(v) + 1 for v in cells.max(axis=0))
    raster = np.zeros((orientations, nx, ny), dtype=np.int8)
    raster[:, cells[:, 0], cells[:, 1]] = sign.reshape(orientations, positions)
    for axis in (1, 2, 0):  # along x, along y, then between orientations
        if raster.shape[axis] < 2:
            continue
        low = [slice(None)] * 3
        high = [slice(None)] * 3
        low[axis], high[axis] = slice(None, -1), slice(1, None)
        product = raster[tuple(low)].astype(np.int16) * raster[tuple(high)]
        where = np.argwhere(product < 0)
        if where.size == 0:
            continue
        k, ix, iy = (int(v) for v in where[0])
        step = [0, 0, 0]
        step[axis] = 1

        def index(k: int, ix: int, iy: int) -> int:
            position = int(np.flatnonzero((cells[:, 0] == ix) & (cells[:, 1] == iy))[0])
            return k * positions + position

        _raise_crossing(
            poses, index(k, ix, iy), index(k + step[0], ix + step[1], iy + step[2]), label
        )
