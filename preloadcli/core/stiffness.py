"""Stiffness of the robot with and without flexures (Sec. 5, Eqs. 32-42, Table 1), batched.

Eq. 37 gives the stiffness ``K = dw/dx`` of the robot whose actuators are linear springs of
stiffness ``K_P`` on ``q`` and whose passive joints carry torsional springs ``K_S`` on ``psi``::

    K_flex = J^T K_P J + J^T J_psi_q^T K_S J_psi_q J                            (Eq. 37)

(the robot without flexures has the first term only). Like the paper (Eqs. 33-34) it neglects the
second-order kinematic terms ``(dJ^T/dx) tau``: it is the exact derivative of the restoring wrench
where the actuator forces and spring torques vanish. Elsewhere the true derivative is symmetric
too (the wrench derives from a potential) and differs from Eq. 37 by that omitted second-order
term, about 3 % of ``K_xx`` at the Table 2 preloads on the Sec. 6.3 robot.

Sec. 5.2 makes the stiffness unit-homogeneous by describing a small motion of the platform by the
displacements of its three joints ``M_i`` instead of the twist (Eqs. 40-42), and compares the two
robots by the indices of Table 1.

Units: ``x = [x, y, theta]`` [m, m, rad], ``w = [f_x, f_y, m_z]`` [N, N, N m]; ``K`` has the mixed
units of Eq. 39. Vertex displacements ``dm = [dm1_x, dm1_y, dm2_x, dm2_y, dm3_x, dm3_y]`` are all
in [m], so the columns of ``K~`` are homogeneous ([N/m, N/m, N] by row); its rows still mix
forces and a moment, and the indices are ratios of the same measure with and without flexures.
SPI 2 and SPI 3 do not depend on the unit of length; SPI 1 and SPI 4 do, because they weigh the
moment row against the force rows: on the Sec. 6.3 circle SPI 4 is +1.16 to +1.21 in SI and
-0.40 to -0.38 with lengths in mm. The indices are reported in SI, as the paper computes them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.core.robot import FloatArray

#: The printed vertex transformation is refused where ``|tr P|`` falls below this fraction of the
#: platform's scale (about +-15 deg around its two singular orientations): there ``D^-1 C``
#: amplifies the non-rigid part of the joint displacements several times and SPI 1 and SPI 4
#: become artefacts of the transformation (e.g. SPI 4 -0.79 against +3.67 by least squares at
#: theta = -74 deg).
MIN_TRACE = 0.5

#: ``C`` of Eq. 40 as printed (Sec. 5.2), acting on ``[dm_1; dm_2; dm_3]`` with 3-D ``dm_i``.
#: Row k is ``vect`` of ``[dm_1 - v, dm_2 - v, dm_3 - v]``, ``v`` the mean, component k (see
#: :func:`twist_from_vertices_paper`).
VERTEX_C = (
    np.array(
        [
            [0, 1, -1, 0, 1, 2, 0, -2, -1],
            [-1, 0, -2, -1, 0, 1, 2, 0, 1],
            [1, 2, 0, -2, -1, 0, 1, -1, 0],
        ],
        dtype=np.float64,
    )
    / 6.0
)

#: Eq. 41: the planar twist ``[v_x, v_y, omega_z]`` out of the 6-D twist ``[v; omega]``.
PLANAR_TWIST = np.array(
    [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1]], dtype=np.float64
)

#: Planar vertex displacements (6) to the 3-D ones of Eq. 40 (9), with zero z components.
_PLANAR_VERTICES = np.zeros((9, 6))
_PLANAR_VERTICES[[0, 1, 3, 4, 6, 7], np.arange(6)] = 1.0


def _diagonal(values: FloatArray) -> FloatArray:
    """``(n,)`` per-joint stiffnesses as an ``(n, n)`` diagonal matrix (Eq. 21 layout)."""
    return np.diag(np.asarray(values, dtype=np.float64).reshape(-1))


def stiffness_without_flexures(j: FloatArray, actuator_stiffness: FloatArray) -> FloatArray:
    """Stiffness ``J^T K_P J`` of the robot without flexures, shape ``(N, 3, 3)``.

    Parameters
    ----------
    j : ndarray, shape (N, 3, 3)
        Robot Jacobian ``dq = J dx`` (Eqs. 3-6) [1, 1, m by column].
    actuator_stiffness : ndarray, shape (3,)
        Diagonal of ``K_P`` [N/m] (Eq. 35).

    Returns
    -------
    ndarray, shape (N, 3, 3)
        [N/m, N/m, N; N/m, N/m, N; N, N, N m] (Eq. 39).
    """
    kp = _diagonal(actuator_stiffness)
    return np.swapaxes(j, -1, -2) @ kp @ j  # first term of Eq. 37 (Eqs. 34-35)


def stiffness_with_flexures(
    j: FloatArray,
    j_psi_q: FloatArray,
    actuator_stiffness: FloatArray,
    spring_stiffness: FloatArray,
) -> FloatArray:
    """Stiffness ``K_flex`` of the robot with flexures (Eq. 37), shape ``(N, 3, 3)``.

    Parameters
    ----------
    j : ndarray, shape (N, 3, 3)
        Robot Jacobian ``J`` (Eqs. 3-6).
    j_psi_q : ndarray, shape (N, 3, 3)
        Spring Jacobian ``dpsi = J_psi_q dq`` (Eq. 9) [rad/m].
    actuator_stiffness : ndarray, shape (3,)
        Diagonal of ``K_P`` [N/m].
    spring_stiffness : ndarray, shape (3,)
        Diagonal of ``K_S`` [N m/rad] (Eq. 21).

    Notes
    -----
    Symmetric positive definite wherever ``J`` is invertible: the first term is, and the second
    is positive semi-definite. The second-order terms of Eq. 33 are neglected, as in Eq. 34.
    """
    ks = _diagonal(spring_stiffness)
    spring_map = j_psi_q @ j  # dpsi/dx = J_psi_q J (Eq. 36)
    springs = np.swapaxes(spring_map, -1, -2) @ ks @ spring_map
    return stiffness_without_flexures(j, actuator_stiffness) + springs  # Eq. 37


def vertex_displacement_map(pm: FloatArray) -> FloatArray:
    """Displacements of the platform joints under a small planar motion, shape ``(N, 6, 3)``.

    ``dm_i = dp + dtheta z x (m_i - p)`` for a rigid motion ``dx = [dp; dtheta]``: the direct
    computation that Eq. 40 inverts. Rows are ``[dm1_x, dm1_y, dm2_x, dm2_y, dm3_x, dm3_y]`` [m].

    Parameters
    ----------
    pm : ndarray, shape (N, 3, 2)
        ``m_i - p``, the vectors from the platform centre to its joints ``M_i`` [m].
    """
    pm = np.asarray(pm, dtype=np.float64)
    count = pm.shape[0]
    result = np.zeros((count, 3, 2, 3))
    result[:, :, 0, 0] = 1.0
    result[:, :, 1, 1] = 1.0
    result[:, :, 0, 2] = -pm[..., 1]  # z x rho = (-rho_y, rho_x)
    result[:, :, 1, 2] = pm[..., 0]
    return result.reshape(count, 6, 3)


def twist_from_vertices_paper(pm: FloatArray) -> FloatArray:
    """The vertex-velocity transformation of Eqs. 40-41 as printed, shape ``(N, 3, 6)``.

    ``dx = T dm`` with ``dx = [dx, dy, dtheta]`` and planar ``dm`` as in
    :func:`vertex_displacement_map`. Eq. 40 gives the 6-D twist ``[1/3 [I I I]; D^-1 C] dm``
    (with zero z components of ``dm``) and Eq. 41 keeps ``[v_x, v_y, omega_z]``.

    Parameters
    ----------
    pm : ndarray, shape (N, 3, 2)
        ``m_i - p`` [m].

    Returns
    -------
    ndarray, shape (N, 3, 6)
        [1, 1 by row; 1/m for the last]. NaN where ``D`` is singular (see Notes).

    Notes
    -----
    How the printed matrices are read (checked against :func:`vertex_displacement_map`: the
    tests show ``T V = I`` for random rigid motions): ``P = [m_1 - p, m_2 - p, m_3 - p]`` is the
    3 x 3 matrix with those vectors as *columns*. A rigid motion gives
    ``dP = [dm_1 - v, dm_2 - v, dm_3 - v] = Omega P`` with ``v`` the mean of the ``dm_i`` (the
    platform centre is the joints' centroid) and ``Omega`` the cross-product matrix of ``omega``;
    the identity ``vect(Omega P) = 1/2 (tr(P) I - P) omega = D omega`` then gives
    ``omega = D^-1 vect(dP)``, and ``vect(dP) = C dm`` with exactly the printed ``C``
    (``vect(M) = 1/2 [M_32 - M_23, M_13 - M_31, M_21 - M_12]``). So the printed ``C`` and ``D``
    are right, with no correction.

    Limitation (declared): for a planar platform ``det D = tr(P) (rho_1 x rho_2)_z / 8`` with
    ``tr(P) = rho_1,x + rho_2,y``, which vanishes at two platform orientations (theta = -75 and
    105 deg with this package's joint angles 150, 270, 30 deg). There the printed transformation
    is undefined although the motion is not; :func:`twist_from_vertices_least_squares` is defined
    at every orientation. Both are exact on rigid motions; they differ on vertex displacements that
    no rigid motion produces, and so give different ``K~`` (Eq. 42).
    """
    pm = np.asarray(pm, dtype=np.float64)
    count = pm.shape[0]
    p_matrix = np.zeros((count, 3, 3))
    p_matrix[:, :2, :] = np.swapaxes(pm, -1, -2)  # columns m_i - p, zero z components
    trace = np.trace(p_matrix, axis1=-2, axis2=-1)
    d = 0.5 * (trace[:, None, None] * np.eye(3) - p_matrix)  # D of Eq. 40
    scale = np.max(np.linalg.norm(pm, axis=-1), axis=-1)  # the platform radius
    # tr(P) = 0 makes D singular (planar platform); near it D^-1 C amplifies every non-rigid
    # part of dm, so the map is refused where |tr P| < MIN_TRACE x the platform radius.
    singular = np.abs(trace) < MIN_TRACE * scale
    d[singular] = np.eye(3)
    rotation = np.linalg.solve(d, np.broadcast_to(VERTEX_C, (count, 3, 9)))  # D^-1 C (Eq. 40)
    mean = np.tile(np.eye(3), (1, 3)) / 3.0  # 1/3 [I I I] (Eq. 40)
    twist6 = np.concatenate([np.broadcast_to(mean, (count, 3, 9)), rotation], axis=1)
    result = PLANAR_TWIST @ twist6 @ _PLANAR_VERTICES  # Eq. 41
    result[singular] = np.nan
    return result


def twist_from_vertices_least_squares(pm: FloatArray) -> FloatArray:
    """Least-squares vertex-velocity transformation ``T = (V^T V)^-1 V^T``, shape ``(N, 3, 6)``.

    The Moore-Penrose left inverse of :func:`vertex_displacement_map` ``V``: the rigid motion
    whose joint displacements are nearest to ``dm``. Because the platform centre is the joints'
    centroid, ``V^T V = diag(3, 3, sum |m_i - p|^2)``, so ``v`` is the mean of the ``dm_i`` (as in
    Eq. 40) and ``omega_z = sum (rho_i x dm_i)_z / sum |rho_i|^2``. Defined at every orientation;
    an alternative to the printed Eq. 40 (see :func:`twist_from_vertices_paper`).
    """
    v = vertex_displacement_map(pm)
    vt = np.swapaxes(v, -1, -2)
    return np.asarray(np.linalg.solve(vt @ v, vt), dtype=np.float64)


def homogeneous_stiffness(stiffness: FloatArray, twist_from_vertices: FloatArray) -> FloatArray:
    """Homogeneous stiffness ``K~ = K T`` with ``dw = K~ dm`` (Eq. 42), shape ``(N, 3, 6)``.

    Parameters
    ----------
    stiffness : ndarray, shape (N, 3, 3)
        ``K_flex`` (Eq. 37) or ``J^T K_P J``.
    twist_from_vertices : ndarray, shape (N, 3, 6)
        ``T`` with ``dx = T dm`` (Eqs. 40-41).

    Returns
    -------
    ndarray, shape (N, 3, 6)
        [N/m by column; rows f_x, f_y, m_z in N/m, N/m, N].
    """
    return stiffness @ twist_from_vertices  # Eq. 37 with Eqs. 40-41 substituted (Eq. 42)


def stiffness_ellipsoid_volume(k_tilde: FloatArray) -> FloatArray:
    """Volume ``V_E`` of the stiffness ellipsoid of ``K~`` (Table 1, SPI 3), shape ``(N,)``.

    Definition (the paper names ``V_E`` without defining it): the ellipsoid is the set of wrenches
    ``{K~ dm : ||dm|| <= 1}`` that joint displacements of unit norm call for, whose semi-axes are
    the three singular values of ``K~``; its volume is ``4/3 pi sigma_1 sigma_2 sigma_3``
    (in the mixed units of a product of singular values of K~). Computed from the semi-axes (an
    SVD).
    """
    sigma = np.linalg.svd(np.asarray(k_tilde, dtype=np.float64), compute_uv=False)
    return 4.0 / 3.0 * np.pi * np.prod(sigma, axis=-1)


@dataclass(frozen=True)
class StiffnessIndices:
    """The stiffness performance indices of Table 1 at each pose (all dimensionless).

    Attributes
    ----------
    spi1 : ndarray, shape (N,)
        Frobenius norm of ``K~ K~^T``, with over without flexures, minus 1.
    spi2 : ndarray, shape (N,)
        ``sqrt(det(K~ K~^T))`` (stiffness manipulability), with over without, minus 1.
    spi3 : ndarray, shape (N,)
        Stiffness-ellipsoid volume (:func:`stiffness_ellipsoid_volume`), with over without,
        minus 1.
    spi4 : ndarray, shape (N,)
        Inverse condition number ``sigma_min / sigma_max`` of ``K~`` (isotropy), with over
        without, minus 1.
    """

    spi1: FloatArray
    spi2: FloatArray
    spi3: FloatArray
    spi4: FloatArray

    def as_array(self) -> FloatArray:
        """The four indices as columns, shape ``(N, 4)``."""
        return np.stack([self.spi1, self.spi2, self.spi3, self.spi4], axis=-1)


def stiffness_indices(k_tilde_with: FloatArray, k_tilde_without: FloatArray) -> StiffnessIndices:
    """SPI 1-4 of Table 1 from the homogeneous stiffnesses with and without flexures.

    Parameters
    ----------
    k_tilde_with, k_tilde_without : ndarray, shape (N, 3, 6)
        ``K~`` (Eq. 42) of the robot with flexures (from ``K_flex``) and without (``J^T K_P J``).

    Returns
    -------
    StiffnessIndices

    Notes
    -----
    ``||.||`` of SPI 1 is the Frobenius norm (Sec. 5.2: "the Frobenius norm of the stiffness
    matrix"), applied, as Table 1 prints it, to ``K~ K~^T``. SPI 2's ``sqrt(det(K~ K~^T))`` is
    computed as the product of the singular values of ``K~``.
    With the ellipsoid volume defined as in :func:`stiffness_ellipsoid_volume`, SPI 3 equals SPI 2
    identically (``sqrt(det(K~ K~^T)) = prod(sigma_i)``): the paper calls them "directly
    related"; here SPI 3 is computed from the semi-axes, independently of SPI 2.
    """
    gram_with = k_tilde_with @ np.swapaxes(k_tilde_with, -1, -2)
    gram_without = k_tilde_without @ np.swapaxes(k_tilde_without, -1, -2)
    spi1 = (
        np.linalg.norm(gram_with, ord="fro", axis=(-2, -1))
        / np.linalg.norm(gram_without, ord="fro", axis=(-2, -1))
        - 1.0
    )  # Table 1, index 1
    sigma_with = np.linalg.svd(k_tilde_with, compute_uv=False)
    sigma_without = np.linalg.svd(k_tilde_without, compute_uv=False)
    # Index 2: sqrt(det(K~ K~^T)) = prod(sigma), taken from the singular values (better
    # conditioned than the determinant of the Gram matrix, which squares the condition number).
    spi2 = np.prod(sigma_with, axis=-1) / np.prod(sigma_without, axis=-1) - 1.0
    spi3 = (
        stiffness_ellipsoid_volume(k_tilde_with) / stiffness_ellipsoid_volume(k_tilde_without) - 1.0
    )  # index 3
    spi4 = (
        sigma_with[..., -1] / sigma_with[..., 0] * sigma_without[..., 0] / sigma_without[..., -1]
        - 1.0
    )  # index 4
    return StiffnessIndices(spi1=spi1, spi2=spi2, spi3=spi3, spi4=spi4)
