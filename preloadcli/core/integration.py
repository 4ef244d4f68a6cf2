"""Spring angles integrated along a path: the diagnostic "integrated-psi" mode.

``design/conventions.md`` ("How close"): exact inverse kinematics gives Table 2 about 1 % high,
a residual consistent with the paper having obtained ``psi`` by integrating Eq. 9 numerically in
coarse steps. This module reproduces that: forward Euler of ``dpsi = J_psi_q J dx`` (Eqs. 3, 9)
from the exact angles at the first pose, with both Jacobians evaluated at the integrated angles.
It is a diagnostic for reproducing published numbers, not the default.
"""

from __future__ import annotations

import numpy as np

from preloadcli.core.jacobians import jacobian, spring_jacobian
from preloadcli.core.robot import FloatArray, Geometry, LegKinematics, legs_from_angles


def integrate_spring_angles(
    geometry: Geometry, poses: FloatArray, psi_start: FloatArray
) -> LegKinematics:
    """Leg geometry along a path with ``psi`` from forward Euler of Eq. 9.

    Parameters
    ----------
    geometry : Geometry
        Robot dimensions.
    poses : ndarray, shape (N, 3)
        The path's poses in order [m, m, rad]; each step goes from pose k to pose k + 1.
    psi_start : ndarray, shape (3,)
        Spring angles at the first pose, from exact inverse kinematics [rad].

    Returns
    -------
    LegKinematics
        Built by :func:`preloadcli.core.robot.legs_from_angles` from the integrated angles.

    Notes
    -----
    Each Euler step depends on the previous one, so this loops over the path's steps (a few
    dozen in the diagnostic); every step is one batched evaluation of the Jacobians.
    """
    poses = np.asarray(poses, dtype=np.float64)
    psi = np.empty((poses.shape[0], 3))
    psi[0] = psi_start
    for k in range(poses.shape[0] - 1):  # sequential by nature: forward Euler
        kin = legs_from_angles(geometry, poses[k : k + 1], psi[k : k + 1])
        j = jacobian(kin)
        j_psi_q = spring_jacobian(kin, j)
        psi[k + 1] = psi[k] + j_psi_q[0] @ (j[0] @ (poses[k + 1] - poses[k]))  # Eqs. 3, 9
    return legs_from_angles(geometry, poses, psi)
