"""Derived Jacobians and conditioning, batched over poses.

``J = dq/dx`` and ``J_psi = dpsi/dx`` come from the architecture's leg model
(:func:`preloadcli.core.robot.kinematics`). The paper works with ``J_psi_q = dpsi/dq``
(Eq. 9, ``J_psi = J_psi_q J``); its transpose ``J_psi_q^T = J^-T J_psi^T`` maps spring torques to
actuator efforts in Eq. 20, so every statics function takes it.
"""

from __future__ import annotations

import numpy as np

from preloadcli.core.robot import FloatArray


def spring_joint_jacobian(j_psi: FloatArray, j_inv: FloatArray) -> FloatArray:
    """``J_psi_q = J_psi J^-1`` with ``dpsi = J_psi_q dq`` (Eq. 9), shape ``(N, 3, 3)``."""
    return j_psi @ j_inv


def condition_number(matrices: FloatArray) -> FloatArray:
    """2-norm condition number of each ``(3, 3)`` matrix in SI units; inf where singular."""
    singular_values = np.linalg.svd(matrices, compute_uv=False)
    with np.errstate(divide="ignore"):
        return singular_values[..., 0] / singular_values[..., -1]
