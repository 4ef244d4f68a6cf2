"""The robot's kinematics along a task: poses, Jacobians, validation, pose budgets.

SI units throughout; errors name the field or the task pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli import tasks
from preloadcli.core.integration import integrate_spring_angles
from preloadcli.core.jacobians import jacobian, spring_jacobian
from preloadcli.core.linalg import frobenius_condition, inverse3
from preloadcli.core.robot import (
    FloatArray,
    Geometry,
    inverse_kinematics,
    reach,
    unwrap_along_path,
    wrap_near,
)
from preloadcli.core.wrench import WrenchSet
from preloadcli.errors import TaskError
from preloadcli.spec import LoadedSpec, Spec, Workspace

#: Relative tolerance [-] below -epsilon that still counts as "at the threshold" when deciding
#: ``backlash_free``: forces are compared as ``tau_p >= -epsilon - TOLERANCE * max(1, epsilon)``.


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
    if q is not None:
        unreached = np.any(~np.isfinite(q), axis=-1)
        if np.any(unreached):
            raise_unreachable(spec, poses, int(np.argmax(unreached)), label)
        return
    reached = reach(geometry_of(spec), poses)
    bad = np.any(~reached.reachable | ~np.isfinite(reached.discriminant), axis=-1)
    if np.any(bad):
        raise_unreachable(spec, poses, int(np.argmax(bad)), label)


def raise_unreachable(spec: Spec, poses: FloatArray, index: int, label: str) -> None:
    """Raise TaskError for pose ``index``, naming the first leg that cannot reach it."""
    geometry = geometry_of(spec)
    reached = reach(geometry, poses[index : index + 1])
    bad = ~reached.reachable[0] | ~np.isfinite(reached.discriminant[0])
    leg = int(np.argmax(bad))
    raise TaskError(
        f"{_where(label, index, len(poses), poses[index])}: leg {leg + 1} cannot reach it "
        f"(its platform joint is {reached.offset[0, leg] * 1e3:.3f} mm from the slider "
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
        raise_out_of_stroke(spec, poses, int(index), int(leg), float(q[index, leg]), label)


def raise_out_of_stroke(
    spec: Spec, poses: FloatArray, index: int, leg: int, position: float, label: str
) -> None:
    """Raise TaskError: slider ``leg`` at ``position`` [m] leaves the stroke at pose ``index``."""
    stroke = spec.robot.stroke
    assert stroke is not None
    raise TaskError(
        f"{_where(label, index, len(poses), poses[index])}: slider {leg + 1} at "
        f"{position * 1e3:.3f} mm leaves the stroke [{stroke[0] * 1e3:g} mm, "
        f"{stroke[1] * 1e3:g} mm] (robot.stroke)"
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
    spec: Spec, poses: FloatArray, index: int, name: str, condition: float, label: str
) -> None:
    """Raise TaskError: the matrix ``name`` is (nearly) singular at pose ``index``."""
    limit = spec.analysis.condition_limit
    raise TaskError(
        f"{_where(label, index, len(poses), poses[index])}: the robot is singular or nearly "
        f"so (Frobenius condition number of {name} {condition:.3g} exceeds "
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


def workspace_edge(workspace: Workspace) -> FloatArray:
    """A workspace's boundary as poses, at every orientation sample in turn, ``(M, 3)``."""
    return np.concatenate(
        [
            tasks.workspace_boundary(workspace.region, workspace.boundary_samples, float(t)).poses
            for t in tasks.workspace_orientations(workspace)  # a few orientation samples
        ]
    )


def _task_with_boundary(
    loaded: LoadedSpec, command: str
) -> tuple[tasks.TaskPoses, FloatArray, int]:
    """The task's poses, plus a workspace's boundary (at every orientation sample); and the
    number of grid poses, which come first (0 for a path)."""
    spec = loaded.spec
    task = task_poses_of(loaded, command)
    if task.kind != "workspace":
        return task, task.poses, 0
    assert spec.task.workspace is not None
    return task, np.concatenate([task.poses, workspace_edge(spec.task.workspace)]), len(task)
