"""The fused check kernel: kinematics, Jacobians and closed-form margins in one pass.

The same mathematics as :func:`preloadcli.core.robot.inverse_kinematics`,
:func:`preloadcli.core.jacobians.jacobian`, :func:`~preloadcli.core.jacobians.spring_jacobian`
and :func:`preloadcli.core.statics.worst_case_margins`, written for millions of poses:

- struct of arrays: every 3-vector and 3 x 3 matrix is held as separate ``(n,)`` component
  arrays, so each operation is one contiguous, vectorised pass (no small-matrix LAPACK calls);
- ``J^-1`` by the adjugate; the springs' share ``J_psi_q^T tau_s`` as a matrix-vector product
  (``J_psi_q`` itself is never formed):
  ``(J_psi_q^T tau_s)_i = (n_i . u_i / l) tau_i - sum_m (G^T tau)_m (J^-1)_{m i}`` (Eq. 9);
- chunked over poses, so temporaries stay bounded whatever the task size.

The reference implementation (the separate functions above, through
``preloadcli.analysis.build_model`` and ``evaluate_design``) is tested equal to this one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.core.robot import (
    LEG_ANGLE_OFFSETS,
    PLATFORM_JOINT_ANGLES,
    FloatArray,
    Geometry,
    wrap_angle,
)
from preloadcli.core.wrench import WrenchSet

#: Poses per chunk: about 100 temporaries of this many float64 stay within ~50 MB.
CHUNK = 65_536


@dataclass(frozen=True)
class KernelResult:
    """Per-pose results of :func:`check_kernel`.

    Attributes
    ----------
    worst_force : ndarray, shape (N, 3)
        ``min_{w in W} tau_p,i`` at each pose [N] (Eq. 20 in closed form).
    case_forces : ndarray, shape (C, N, 3)
        ``tau_p`` under each particular wrench [N].
    spring_share : ndarray, shape (N, 3)
        ``J_psi_q^T tau_s`` [N].
    unit_support : ndarray, shape (N, 3)
        ``h_W1(r_i)``: the support of the unit-size centred set on row i of ``J^-T``.
    offset_share : ndarray, shape (N, 3)
        ``r_i . offset`` [N].
    case_share : ndarray, shape (C, N, 3)
        ``r_i . w_case`` [N].
    q : ndarray, shape (N, 3)
        Slider positions [m] (NaN where a leg cannot reach the pose).
    condition : ndarray, shape (N,)
        Frobenius condition number of ``J`` (inf where singular or unreachable).
    psi : ndarray, shape (N, 3)
        Spring angles [rad], continuous with the home pose's.
    """

    worst_force: FloatArray
    case_forces: FloatArray
    spring_share: FloatArray
    unit_support: FloatArray
    offset_share: FloatArray
    case_share: FloatArray
    q: FloatArray
    condition: FloatArray
    psi: FloatArray


def check_kernel(
    geometry: Geometry,
    poses: FloatArray,
    psi_home: FloatArray,
    stiffness: FloatArray,
    preloads: FloatArray,
    wrench_set: WrenchSet,
    cases: FloatArray,
    *,
    ordered: bool,
    chunk: int = CHUNK,
) -> KernelResult:
    """Closed-form backlash margins of a mounted design at every pose.

    Parameters
    ----------
    geometry : Geometry
        Robot dimensions.
    poses : ndarray, shape (N, 3)
        [m, m, rad].
    psi_home : ndarray, shape (3,)
        Spring angles at the home pose [rad].
    stiffness, preloads : ndarray, shape (3,)
        ``K_S,i`` [N m/rad] and the spring torques at the home pose [N m].
    wrench_set : WrenchSet
        The admissible wrenches.
    cases : ndarray, shape (C, 3)
        Particular wrenches [N, N, N m].
    ordered : bool
        A path (angles unwrapped along it, the first within pi of ``psi_home``) or a set of
        workspace poses (each angle within pi of ``psi_home``).
    chunk : int
        Poses per pass.
    """
    poses = np.ascontiguousarray(poses, dtype=np.float64)
    n = poses.shape[0]
    cases = np.asarray(cases, dtype=np.float64).reshape(-1, 3)
    out = KernelResult(
        worst_force=np.empty((n, 3)),
        case_forces=np.empty((len(cases), n, 3)),
        spring_share=np.empty((n, 3)),
        unit_support=np.empty((n, 3)),
        offset_share=np.empty((n, 3)),
        case_share=np.empty((len(cases), n, 3)),
        q=np.empty((n, 3)),
        condition=np.empty(n),
        psi=np.empty((n, 3)),
    )
    previous: FloatArray | None = None
    for start in range(0, n, chunk):  # chunks of poses, each one vectorised pass
        stop = min(n, start + chunk)
        previous = _chunk(
            geometry,
            poses[start:stop],
            psi_home,
            stiffness,
            preloads,
            wrench_set,
            cases,
            ordered,
            previous,
            out,
            slice(start, stop),
        )
    return out


def _chunk(
    geometry: Geometry,
    poses: FloatArray,
    psi_home: FloatArray,
    stiffness: FloatArray,
    preloads: FloatArray,
    wrench_set: WrenchSet,
    cases: FloatArray,
    ordered: bool,
    previous: FloatArray | None,
    out: KernelResult,
    rows: slice,
) -> FloatArray:
    """One chunk of :func:`check_kernel`; returns the chunk's last spring angles (for unwrap)."""
    x, y, theta = poses[:, 0], poses[:, 1], poses[:, 2]
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    centres, directions = geometry.slider_frames()
    length = geometry.leg_length
    r = geometry.platform_radius
    j_rows = []  # per leg: J row components (3 arrays)
    g_rows = []  # per leg: G row components
    direct = []  # per leg: n_i . u_i / l
    psi = np.empty((poses.shape[0], 3))
    with np.errstate(invalid="ignore", divide="ignore"):
        for i in range(3):  # the three legs, each a vectorised pass over the chunk's poses
            ux, uy = directions[i]
            ca, sa = r * np.cos(PLATFORM_JOINT_ANGLES[i]), r * np.sin(PLATFORM_JOINT_ANGLES[i])
            pm_x = cos_t * ca - sin_t * sa  # PM_i = R(theta) r (cos alpha_i, sin alpha_i)
            pm_y = sin_t * ca + cos_t * sa
            dx = x + pm_x - centres[i, 0]  # d = M_i - c_i
            dy = y + pm_y - centres[i, 1]
            du = dx * ux + dy * uy
            dn = uy * -dx + ux * dy  # d . n_i with n_i = z x u_i = (-uy, ux)
            q = du + geometry.working_mode[i] * np.sqrt(length * length - dn * dn)  # IK
            out.q[rows, i] = q
            ex = (q * ux - dx) / length  # e_i = (S_i - M_i) / l (Eq. 8)
            ey = (q * uy - dy) / length
            psi[:, i] = np.arctan2(ey, ex) - LEG_ANGLE_OFFSETS[i] - theta
            eu = ex * ux + ey * uy
            j_rows.append((ex / eu, ey / eu, (pm_x * ey - pm_y * ex) / eu))  # J = B^-1 A (Eq. 3)
            # n_i = z x e_i = (-ey, ex); G_i = [n^T, n . (z x PM_i) + l] / l (Eq. 9)
            g_rows.append((-ey / length, ex / length, (ey * pm_y + ex * pm_x) / length + 1.0))
            direct.append((-ey * ux + ex * uy) / length)

        (a, b, c), (d, e, f), (g, h, k) = j_rows
        c00, c01, c02 = e * k - f * h, f * g - d * k, d * h - e * g
        det = a * c00 + b * c01 + c * c02
        inv = (  # J^-1 by the adjugate, inv[m][i] = (J^-1)_{m i}
            (c00 / det, (c * h - b * k) / det, (b * f - c * e) / det),
            (c01 / det, (a * k - c * g) / det, (c * d - a * f) / det),
            (c02 / det, (b * g - a * h) / det, (a * e - b * d) / det),
        )
        norm_j = a * a + b * b + c * c + d * d + e * e + f * f + g * g + h * h + k * k
        norm_inv = sum(v * v for row in inv for v in row)
        condition = np.sqrt(norm_j * norm_inv)
        out.condition[rows] = np.where(np.isfinite(condition), condition, np.inf)

    if ordered:
        start = psi[:1] if previous is None else previous[None]
        unwrapped = np.unwrap(np.vstack([start, psi]), axis=0)[1:]
        if previous is None:
            unwrapped += 2 * np.pi * np.round((psi_home - unwrapped[0]) / (2 * np.pi))
        psi = unwrapped
    else:
        psi = psi_home + wrap_angle(psi - psi_home)
    out.psi[rows] = psi

    tau = preloads - stiffness * (psi - psi_home)  # Eq. 21
    gt = [sum(tau[:, kk] * g_rows[kk][m] for kk in range(3)) for m in range(3)]  # G^T tau_s
    offset = wrench_set.offset
    for i in range(3):  # three actuators
        share = direct[i] * tau[:, i] - (gt[0] * inv[0][i] + gt[1] * inv[1][i] + gt[2] * inv[2][i])
        row = np.stack([inv[0][i], inv[1][i], inv[2][i]], axis=-1)  # r_i: row i of J^-T
        unit = wrench_set.unit_support(row)
        off = row @ offset
        out.spring_share[rows, i] = share
        out.unit_support[rows, i] = unit
        out.offset_share[rows, i] = off
        # Eq. 20 at the worst wrench: tau_p,i = -c_i - h_W(r_i)
        out.worst_force[rows, i] = -share - wrench_set.size * unit - off
        for index, wrench in enumerate(cases):
            along = row @ wrench
            out.case_share[index, rows, i] = along
            out.case_forces[index, rows, i] = -along - share
    return psi[-1]
