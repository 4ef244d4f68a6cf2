"""Spring angles integrated along a path: the diagnostic "integrated-psi" mode (3-PRR).

``design/conventions.md`` ("How close"): exact inverse kinematics gives Table 2 about 1 % high,
a residual consistent with the paper having obtained ``psi`` by integrating Eq. 9 numerically in
coarse steps. This module reproduces that: forward Euler of ``dpsi = J_psi dx = J_psi_q J dx``
(Eqs. 3, 9) from the exact angles at the first pose, with both Jacobians evaluated at the
integrated angles. It is a diagnostic for reproducing published numbers, not the default, and
is defined for the paper's architecture only (its legs are placed by their angle).
"""

from __future__ import annotations

import numpy as np

from preloadcli.core.architecture import Robot, platform_joints
from preloadcli.core.architectures.prr import PRR
from preloadcli.core.robot import FloatArray, Kinematics, assemble


def legs_from_angles(robot: Robot, poses: FloatArray, psi: FloatArray) -> Kinematics:
    """The 3-PRR's kinematics with the spring angles given instead of solved.

    The leg direction is ``angle(S_i - C_i) = psi_i + theta`` and the slider position is the
    projection of ``S_i`` on the slider line, so the loop need not close exactly.
    """
    if robot.architecture is not PRR:
        raise ValueError(f"integrated spring angles: a 3-PRR only, not a {robot.architecture.name}")
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    x, y, theta = poses[:, 0], poses[:, 1], poses[:, 2]
    platform = platform_joints(np, robot, x, y, theta)
    states = tuple(
        PRR.leg_from_angle(np, platform.cx[i], platform.cy[i], robot.legs[i], psi[:, i] + theta)
        for i in range(3)
    )
    return assemble(poses, platform, states, psi)


def integrate_spring_angles(robot: Robot, poses: FloatArray, psi_start: FloatArray) -> Kinematics:
    """Kinematics along a path with ``psi`` from forward Euler of Eq. 9.

    Parameters
    ----------
    robot : Robot
        A 3-PRR.
    poses : ndarray, shape (N, 3)
        The path's poses in order [m, m, rad]; each step goes from pose k to pose k + 1.
    psi_start : ndarray, shape (3,)
        Spring angles at the first pose, from exact inverse kinematics [rad].

    Returns
    -------
    Kinematics
        Built by :func:`legs_from_angles` from the integrated angles.

    Notes
    -----
    Each Euler step depends on the previous one, so this loops over the path's steps (a few
    dozen in the diagnostic); every step is one batched evaluation of the Jacobians.
    """
    poses = np.asarray(poses, dtype=np.float64)
    psi = np.empty((poses.shape[0], 3))
    psi[0] = psi_start
    for k in range(poses.shape[0] - 1):  # sequential by nature: forward Euler
        kin = legs_from_angles(robot, poses[k : k + 1], psi[k : k + 1])
        psi[k + 1] = psi[k] + kin.j_psi[0] @ (poses[k + 1] - poses[k])  # Eqs. 3, 9
    return legs_from_angles(robot, poses, psi)
