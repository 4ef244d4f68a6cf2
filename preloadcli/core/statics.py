"""Statics of the preloaded robot (Eqs. 14, 20, 21) and its closed-form backlash margins.

Sign conventions (``design/conventions.md``): all forces act on the robot (Sec. 4.1),

    w' + J^T tau_p + J^T J_psi_q^T tau_s = 0                                   (Eq. 20)

with ``w'`` the wrench the environment applies to the platform, so

    tau_p = -J^-T w' - J_psi_q^T tau_s.

Spring torques: ``tau_s,i = K_S,i (zeta0_i - (psi_i - psi_i_home))``, where ``K_S,i zeta0_i`` is the
preload of spring i mounted at the home pose (Eq. 21 with ``dzeta = zeta0 - (psi - psi_home)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.core.effort import worst_effort
from preloadcli.core.linalg import inverse
from preloadcli.core.robot import FloatArray
from preloadcli.core.wrench import WrenchSet


def spring_torques(
    stiffness: FloatArray, preloads: FloatArray, psi: FloatArray, psi_home: FloatArray
) -> FloatArray:
    """Spring torques ``tau_s`` [N m] at each pose, shape ``(N, s)`` (``s`` springs; 3 on the
    paper's robot).

    Parameters
    ----------
    stiffness : ndarray, shape (s,)
        ``K_S,i`` [N m/rad].
    preloads : ndarray, shape (s,)
        Spring torques at the home pose ``K_S,i zeta0_i`` [N m].
    psi : ndarray, shape (N, s)
        Spring angles along the task [rad], continuous with ``psi_home``.
    psi_home : ndarray, shape (s,)
        Spring angles at the home pose [rad].
    """
    return preloads - stiffness * (psi - psi_home)  # Eq. 21, torque falls as psi grows


def wrench_rows(j: FloatArray, j_inv: FloatArray | None = None) -> FloatArray:
    """Rows ``r_i`` of ``J^-T``, shape ``(N, n, n)``: actuator force i is ``-r_i . w' - ...``."""
    return np.swapaxes(inverse(j)[0] if j_inv is None else j_inv, -1, -2)


def spring_actuator_forces(j_psi_q: FloatArray, tau_s: FloatArray) -> FloatArray:
    """``J_psi_q^T tau_s`` [N], shape ``(N, n)``: the springs' share of Eq. 20 in actuator space
    (``J_psi_q`` is ``(N, s, n)``)."""
    return np.einsum("nki,nk->ni", j_psi_q, tau_s)


def actuator_forces(
    j: FloatArray, j_psi_q: FloatArray, tau_s: FloatArray, wrench: FloatArray
) -> FloatArray:
    """Actuator forces ``tau_p`` [N] from Eq. 20 under given wrenches, shape ``(N, n)``.

    ``wrench`` is ``(n,)`` or ``(N, n)`` [N, N, N m] (``[N, N]`` without orientation). Solved
    directly from Eq. 20, ``J^T (tau_p + J_psi_q^T tau_s) = -w'``.
    """
    rhs = -np.broadcast_to(np.asarray(wrench, dtype=np.float64), j.shape[:-1])
    jt = np.swapaxes(j, -1, -2)
    return np.linalg.solve(jt, rhs[..., None])[..., 0] - spring_actuator_forces(j_psi_q, tau_s)


def equilibrium_residual(
    j: FloatArray, j_psi_q: FloatArray, tau_s: FloatArray, tau_p: FloatArray, wrench: FloatArray
) -> FloatArray:
    """Residual of Eq. 20, ``w' + J^T tau_p + J^T J_psi_q^T tau_s``, shape ``(N, n)``."""
    jt = np.swapaxes(j, -1, -2)
    total = tau_p + spring_actuator_forces(j_psi_q, tau_s)
    return np.asarray(wrench) + np.einsum("nij,nj->ni", jt, total)


@dataclass(frozen=True)
class Margins:
    """Closed-form worst-case actuator forces over a wrench set at every pose.

    Attributes
    ----------
    spring_share : ndarray, shape (N, n)
        ``c = J_psi_q^T tau_s`` [N]; with no wrench ``tau_p = -c``.
    worst_force : ndarray, shape (N, n)
        ``min_{w in W} tau_p,i = -c_i - h_W(r_i)`` [N].
    rows : ndarray, shape (N, n, n)
        Rows ``r_i`` of ``J^-T``.
    """

    spring_share: FloatArray
    worst_force: FloatArray
    rows: FloatArray


def worst_case_margins(
    j: FloatArray,
    j_psi_q: FloatArray,
    tau_s: FloatArray,
    wrench_set: WrenchSet,
    j_inv: FloatArray | None = None,
) -> Margins:
    """Smallest actuator forces over the admissible wrench set, in closed form.

    ``tau_p,i = -r_i . w' - c_i`` is linear in the wrench, so its minimum over a convex set is
    ``-c_i - h_W(r_i)`` with ``h_W`` the set's support function (conventions.md, last section;
    for the paper's ball ``h_W(r) = sqrt(m) ||r||``), evaluated by
    :func:`preloadcli.core.effort.worst_effort` as the kernels and the certifier evaluate it.
    """
    rows = wrench_rows(j, j_inv)
    units = wrench_set.unit_support(rows)  # h_W1(r_i), (N, n)
    offset = tuple(float(v) for v in wrench_set.offset)
    tau = tuple(tau_s[:, k] for k in range(tau_s.shape[1]))
    shares, worst = [], []
    for i in range(rows.shape[1]):  # one actuator per leg: Eq. 20 as every layer evaluates it
        share, _, force = worst_effort(
            tuple(j_psi_q[:, k, i] for k in range(j_psi_q.shape[1])),
            tau,
            tuple(rows[:, i, m] for m in range(rows.shape[2])),
            units[:, i],
            wrench_set.size,
            offset,
            any(offset),
            None,
        )
        shares.append(share)
        worst.append(force)
    return Margins(
        spring_share=np.stack(shares, axis=-1), worst_force=np.stack(worst, axis=-1), rows=rows
    )


def largest_scale(numerator: FloatArray, growth: FloatArray) -> float | None:
    """Largest ``s >= 0`` with ``numerator - s * growth >= 0`` everywhere.

    Returns None when even ``s = 0`` fails (some ``numerator < 0``), and ``inf`` when no entry
    limits ``s`` (every ``growth <= 0``).
    """
    if numerator.size == 0:
        return float("inf")
    if np.min(numerator) < 0.0:
        return None
    limiting = growth > 0.0
    if not np.any(limiting):
        return float("inf")
    return float(np.min(numerator[limiting] / growth[limiting]))
