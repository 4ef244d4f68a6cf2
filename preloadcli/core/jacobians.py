"""The Jacobians of the 3-PRR robot: J (Eqs. 3-6) and J_psi_q (Eqs. 9-12), batched over poses.

Both are built from :class:`preloadcli.core.robot.LegKinematics` (per-leg unit vectors), in the
leg-normal form of ``design/conventions.md``, which equals the paper's expressions wherever those
are defined.
"""

from __future__ import annotations

import numpy as np

from preloadcli.core.linalg import inverse3
from preloadcli.core.robot import FloatArray, LegKinematics


def _cross_z(a: FloatArray, b: FloatArray) -> FloatArray:
    """z-component of the planar cross product ``a x b`` over the last axis."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def jacobian(kin: LegKinematics) -> FloatArray:
    """Robot Jacobian ``J`` with ``dq = J dx``, ``dx = (dx, dy, dtheta)``; shape ``(N, 3, 3)``.

    Row i is ``[e_i^T, (PM_i x e_i)_z] / (e_i . u_i)``, which equals ``B^-1 A`` of Eqs. 3-6: the
    rows of ``A`` are ``[e_i^T, (PM_i x e_i)_z]`` (Eq. 5) and ``B = diag(u_i . e_i)`` (Eq. 6).
    Units: columns [1, 1, m].
    """
    dot_eu = np.einsum("nij,ij->ni", kin.e, kin.u)  # diagonal of B (Eq. 6)
    a = np.concatenate([kin.e, _cross_z(kin.pm, kin.e)[..., None]], axis=-1)  # rows of A (Eq. 5)
    return a / dot_eu[..., None]  # J = B^-1 A (Eq. 3)


def spring_jacobian(
    kin: LegKinematics, j: FloatArray, j_inv: FloatArray | None = None
) -> FloatArray:
    """Spring Jacobian ``J_psi_q`` with ``dpsi = J_psi_q dq`` (Eq. 9); shape ``(N, 3, 3)`` [1/m].

    ``J_psi_q = diag(n_i . u_i / l) - G J^-1`` with ``n_i = z x e_i`` and
    ``G_i = [n_i^T, n_i . (z x PM_i) + l] / l``. ``j_inv`` is ``J^-1`` if the caller has it.

    Notes
    -----
    Deviation from the paper, declared: Eqs. 10-12 write the same matrix with the x-components of
    the leg equation only and divide by ``-l sin(psi_i + (i-1) 2 pi/3 + theta)`` (Eq. 10), which is
    zero when a leg is horizontal. The leg-normal form used here projects the differentiated Eq. 8
    on ``n_i`` instead, so it is defined at every non-singular pose; where Eqs. 10-12 are defined
    the two agree (tests compare both against finite differences).
    """
    length = kin.leg_length
    n = np.stack([-kin.e[..., 1], kin.e[..., 0]], axis=-1)  # n_i = z x e_i
    z_cross_pm = np.stack([-kin.pm[..., 1], kin.pm[..., 0]], axis=-1)
    g = (
        np.concatenate([n, (np.einsum("nik,nik->ni", n, z_cross_pm) + length)[..., None]], axis=-1)
        / length
    )
    direct = np.einsum("nij,ij->ni", n, kin.u) / length
    if j_inv is None:
        j_inv = inverse3(j)[0]
    result = -(g @ j_inv)  # -G J^-1
    idx = np.arange(3)
    result[:, idx, idx] += direct  # Eq. 9 in leg-normal form
    return result


def spring_jacobian_paper(kin: LegKinematics, j: FloatArray) -> FloatArray:
    """``J_psi_q`` exactly as printed, Eqs. 9-12: ``J_psi_q1^-1 (J_psi_q2 - J_psi_q3 J^-1)``.

    Kept as a second method for the tests. It divides by ``sin(phi_i)`` (Eq. 10) and is undefined
    where a leg is horizontal. ``phi_i = psi_i + (i-1) 2 pi/3 + theta`` and ``beta_i`` is the
    slider direction angle.
    """
    length = kin.leg_length
    theta = kin.poses[:, 2]
    phi = np.arctan2(kin.e[..., 1], kin.e[..., 0])
    beta = np.arctan2(kin.u[:, 1], kin.u[:, 0])
    j1 = -length * np.sin(phi)  # Eq. 10 (diagonal)
    j2 = np.cos(beta)  # Eq. 11 (diagonal)
    alpha = np.deg2rad([150.0, 270.0, 30.0])
    radius = np.linalg.norm(kin.pm[:, 0, :], axis=-1)
    j3 = np.zeros_like(j)
    j3[:, :, 0] = 1.0
    j3[:, :, 2] = -(
        radius[:, None] * np.sin(theta[:, None] + alpha) + length * np.sin(phi)
    )  # Eq. 12
    j3_jinv = np.swapaxes(np.linalg.solve(np.swapaxes(j, -1, -2), np.swapaxes(j3, -1, -2)), -1, -2)
    idx = np.arange(3)
    inner = -j3_jinv
    inner[:, idx, idx] += j2
    return inner / j1[..., None]  # Eq. 9


def condition_number(matrices: FloatArray) -> FloatArray:
    """2-norm condition number of each ``(3, 3)`` matrix in SI units; inf where singular."""
    singular_values = np.linalg.svd(matrices, compute_uv=False)
    with np.errstate(divide="ignore"):
        return singular_values[..., 0] / singular_values[..., -1]
