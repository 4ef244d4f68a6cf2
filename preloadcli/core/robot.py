"""The reference evaluation of a robot's kinematics at a batch of poses (numpy).

:mod:`preloadcli.core.architecture` defines the model (legs, Jacobian rows) once for every
evaluator; this module runs it on numpy arrays and assembles per-pose matrices: the readable
reference against which the fused kernel (:mod:`preloadcli.core.kernel`) is tested, and the input
of the statics, stiffness and paper-method functions.

Arrays: poses ``(N, 3)`` as ``[x, y, theta]`` [m, m, rad]; per-leg values ``(N, 3)``, per-leg
vectors ``(N, 3, 2)``, matrices ``(N, 3, 3)``; batch axes lead, physical axes trail.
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
)

__all__ = [
    "FloatArray",
    "Kinematics",
    "assemble",
    "kinematics",
    "unwrap_along_path",
    "wrap_angle",
    "wrap_near",
]


@dataclass(frozen=True)
class Kinematics:
    """A robot's kinematics at a batch of poses.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        Platform poses ``[x, y, theta]`` [m, m, rad].
    q : ndarray, shape (N, 3)
        Actuated joint coordinates [m or rad]; NaN where a leg does not reach.
    psi : ndarray, shape (N, 3)
        Spring angles [rad], wrapped to [-pi, pi) (see :func:`unwrap_along_path`).
    j, j_psi : ndarray, shape (N, 3, 3)
        ``J = dq/dx`` and ``J_psi = dpsi/dx`` (columns [1, 1, m] for a prismatic ``q``).
    reach : ndarray, shape (N, 3)
        >= 0 exactly where each leg reaches its platform joint.
    transmission : ndarray, shape (N, 3)
        Each leg's transmission term (zero at its own singularity; its sign is fixed within
        a working mode).
    spring : ndarray, shape (N, 3, 2)
        Vectors ``s_i`` with ``psi_i = angle(s_i) - k_i theta``.
    turns : tuple of int
        ``k_i``: 1 where a spring's angle is measured from the platform.
    pm : ndarray, shape (N, 3, 2)
        ``PM_i = R(theta) a_i``, from the platform centre to its joints [m].
    joints : ndarray, shape (N, 3, 2)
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
    turns: tuple[int, int, int]
    pm: FloatArray
    joints: FloatArray

    @property
    def reachable(self) -> np.ndarray:
        """``(N, 3)`` mask of the legs that reach their pose."""
        return self.reach >= 0.0


def kinematics(robot: Robot, poses: FloatArray) -> Kinematics:
    """Inverse kinematics and both pose Jacobians at a batch of poses.

    Parameters
    ----------
    robot : Robot
        The robot.
    poses : ndarray, shape (N, 3)
        ``[x, y, theta]`` [m, m, rad]. Where a leg does not reach a pose its results are NaN.

    Returns
    -------
    Kinematics
        ``psi`` is wrapped; use :func:`unwrap_along_path` or :func:`wrap_near`.
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    platform = platform_joints(np, robot, poses[:, 0], poses[:, 1], poses[:, 2])
    with np.errstate(invalid="ignore", divide="ignore"):
        states = leg_states(np, robot, platform)
    return assemble(poses, platform, states)


def assemble(
    poses: FloatArray,
    platform: Platform,
    states: tuple[LegState, LegState, LegState],
    psi: FloatArray | None = None,
) -> Kinematics:
    """Per-pose arrays and matrices from the legs' states (``psi`` from the spring vectors
    unless given)."""
    shape = poses.shape[:1]

    def per_leg(values: tuple[Any, ...]) -> FloatArray:
        return np.stack([np.broadcast_to(v, shape) for v in values], axis=-1).astype(np.float64)

    def field(name: str) -> FloatArray:
        return per_leg(tuple(getattr(state, name) for state in states))

    with np.errstate(invalid="ignore", divide="ignore"):
        rows = jacobian_rows(states, platform)
    spring = np.stack([field("spring_x"), field("spring_y")], axis=-1)
    turns = tuple(state.turns for state in states)
    if psi is None:
        psi = wrap_angle(
            np.arctan2(spring[..., 1], spring[..., 0]) - np.asarray(turns) * poses[:, 2:3]
        )
    return Kinematics(
        poses=poses,
        q=field("q"),
        psi=np.asarray(psi, dtype=np.float64),
        j=np.stack([per_leg(row) for row in rows.j], axis=-2),
        j_psi=np.stack([per_leg(row) for row in rows.j_psi], axis=-2),
        reach=field("reach"),
        transmission=field("transmission"),
        spring=spring,
        turns=turns,  # type: ignore[arg-type]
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
