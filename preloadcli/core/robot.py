"""The reference evaluation of a robot's kinematics at a batch of poses (numpy).

:mod:`preloadcli.core.architecture` defines the model (legs, Jacobian rows) once for every
evaluator; this module runs it on numpy arrays and assembles per-pose matrices: the readable
reference against which the fused kernel (:mod:`preloadcli.core.kernel`) is tested, and the input
of the statics, stiffness and paper-method functions.

Arrays: poses ``(N, n)`` as ``[x, y, theta]`` [m, m, rad] (``[x, y]`` for a robot without
orientation, ``n`` its degrees of freedom); per-leg values ``(N, n)``, per-leg vectors
``(N, n, 2)``, per-spring values ``(N, s)``, matrices ``(N, n, n)`` and ``(N, s, n)``; batch axes
lead, physical axes trail. The 3-DOF robots have ``n = s = 3``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from preloadcli.core.architecture import (
    FloatArray,
    LegState,
    Platform,
    Robot,
    jacobian_rows,
    leg_states,
    platform_joints,
    pose_coordinates,
)

__all__ = [
    "FloatArray",
    "Kinematics",
    "assemble",
    "kinematics",
    "turns_within_pi",
    "unwrap_along_path",
    "wrap_angle",
    "wrap_near",
]


@dataclass(frozen=True)
class Kinematics:
    """A robot's kinematics at a batch of poses.

    Attributes
    ----------
    poses : ndarray, shape (N, n)
        Platform poses ``[x, y, theta]`` [m, m, rad] (``[x, y]`` without orientation).
    q : ndarray, shape (N, n)
        Actuated joint coordinates [m or rad]; NaN where a leg does not reach.
    psi : ndarray, shape (N, s)
        Spring angles [rad], wrapped to [-pi, pi) (see :func:`unwrap_along_path`).
    j : ndarray, shape (N, n, n)
        ``J = dq/dx`` (columns [1, 1, m] for a prismatic ``q``).
    j_psi : ndarray, shape (N, s, n)
        ``J_psi = dpsi/dx``.
    reach : ndarray, shape (N, n)
        >= 0 exactly where each leg reaches its platform joint.
    transmission : ndarray, shape (N, n)
        Each leg's transmission term (zero at its own singularity; its sign is fixed within
        a working mode).
    spring : ndarray, shape (N, n, 2)
        Per leg, vectors ``s_i`` with ``angle(s_i) - k_i theta`` its spring angle (the springs'
        angles are these combined by the architecture's spring map).
    turns : tuple of int
        ``k_i`` per leg: 1 where its spring's angle is measured from the platform.
    pm : ndarray, shape (N, n, 2)
        ``PM_i = R(theta) a_i``, from the platform centre to its joints [m].
    joints : ndarray, shape (N, n, 2)
        The platform joints ``C_i`` in the base frame [m].
    """

    poses: FloatArray
    q: FloatArray
    psi: FloatArray
    j: FloatArray
    j_psi: FloatArray
    reach: FloatArray
    transmission: FloatArray
    spring: FloatArray
    turns: tuple[int, ...]
    pm: FloatArray
    joints: FloatArray

    @property
    def reachable(self) -> np.ndarray:
        """``(N, n)`` mask of the legs that reach their pose."""
        return self.reach >= 0.0


def kinematics(robot: Robot, poses: FloatArray) -> Kinematics:
    """Inverse kinematics and both pose Jacobians at a batch of poses.

    Parameters
    ----------
    robot : Robot
        The robot.
    poses : ndarray, shape (N, n)
        ``[x, y, theta]`` [m, m, rad] (``[x, y]`` without orientation). Where a leg does not
        reach a pose its results are NaN.

    Returns
    -------
    Kinematics
        ``psi`` is wrapped; use :func:`unwrap_along_path` or :func:`wrap_near`.
    """
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim == 1:
        poses = poses.reshape(-1, robot.dof)
    if poses.ndim != 2 or poses.shape[1] != robot.dof:
        raise ValueError(
            f"a {robot.architecture.name}'s poses are (N, {robot.dof}) "
            f"[{', '.join(robot.architecture.pose_names)}], got {poses.shape}"
        )
    platform = platform_joints(np, robot, *pose_coordinates(poses))
    with np.errstate(invalid="ignore", divide="ignore"):
        states = leg_states(np, robot, platform)
    return assemble(poses, platform, states, robot=robot)


def assemble(
    poses: FloatArray,
    platform: Platform,
    states: tuple[LegState, ...],
    psi: FloatArray | None = None,
    robot: Robot | None = None,
) -> Kinematics:
    """Per-pose arrays and matrices from the legs' states (``psi`` from the spring vectors
    unless given; the springs combined by ``robot``'s spring map, one per leg without it)."""
    shape = poses.shape[:1]

    def per_leg(values: tuple[Any, ...]) -> FloatArray:
        return np.stack([np.broadcast_to(v, shape) for v in values], axis=-1).astype(np.float64)

    def field(name: str) -> FloatArray:
        return per_leg(tuple(getattr(state, name) for state in states))

    dof = poses.shape[-1]
    spring_rows = (
        None if robot is None else robot.architecture.spring_maps.get(robot.spring_location)
    )
    with np.errstate(invalid="ignore", divide="ignore"):
        rows = jacobian_rows(states, platform, dof, spring_rows)
    spring = np.stack([field("spring_x"), field("spring_y")], axis=-1)
    turns = tuple(state.turns for state in states) if dof > 2 else (0,) * len(states)
    if psi is None:
        leg_angles = np.arctan2(spring[..., 1], spring[..., 0])
        if dof > 2:
            leg_angles = leg_angles - np.asarray(turns) * poses[:, 2:3]
        if spring_rows is not None:
            leg_angles = leg_angles @ np.array(spring_rows, dtype=np.float64).T
        psi = wrap_angle(leg_angles)
    return Kinematics(
        poses=poses,
        q=field("q"),
        psi=np.asarray(psi, dtype=np.float64),
        j=np.stack([per_leg(row) for row in rows.j], axis=-2),
        j_psi=np.stack([per_leg(row) for row in rows.j_psi], axis=-2),
        reach=field("reach"),
        transmission=field("transmission"),
        spring=spring,
        turns=turns,
        pm=np.stack([per_leg(platform.pm_x), per_leg(platform.pm_y)], axis=-1),
        joints=np.stack([per_leg(platform.cx), per_leg(platform.cy)], axis=-1),
    )


def unwrap_along_path(psi: FloatArray) -> FloatArray:
    """Spring angles made continuous along a path (leading axis) [rad]."""
    return np.unwrap(psi, axis=0)


def wrap_near(psi: FloatArray, reference: FloatArray) -> FloatArray:
    """Spring angles shifted by multiples of 2 pi to lie within pi of ``reference`` [rad].

    For a workspace, where poses are not ordered along a path, the angles are referred to the
    home pose's angles.
    """
    return reference + wrap_angle(psi - reference)


def wrap_angle(angle: FloatArray) -> FloatArray:
    """Angles wrapped to [-pi, pi) [rad]."""
    return np.remainder(angle + np.pi, 2 * np.pi) - np.pi


def turns_within_pi(relative: FloatArray) -> FloatArray:
    """Spring angle changes ``(n, N)`` [rad] each within pi of the home pose's: the
    ``arctan2`` of the cross and dot products is in (-pi, pi], and ``|theta - theta_home| < pi``
    takes what a spring turning with the platform loses at most one turn outside; both check
    kernels fold with this (:mod:`preloadcli.core.kernel`, :mod:`preloadcli.core.compiled_runs`)."""
    if np.max(np.abs(relative), initial=0.0) < np.pi:  # rarely needed: skip the two passes
        return relative
    relative = np.where(relative > np.pi, relative - 2 * np.pi, relative)
    return np.where(relative <= -np.pi, relative + 2 * np.pi, relative)
