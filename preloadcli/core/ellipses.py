"""Force ellipses and conditioning of the statics maps (Sec. 3, Eqs. 14-18; Sec. 6.1, Figs. 5-6).

Eq. 14 splits the wrench the robot balances into two maps,

    w = J^T tau_p + J^T J_psi_q^T tau_s = a + b,                               (Eq. 14)

``a = J^T tau_p`` from the actuator forces and ``b = J^T J_psi_q^T tau_s`` from the spring
torques. Sec. 3 plots the ellipses of the terms ``a^T a`` and ``b^T b`` of Eq. 18 separately; this
module computes them, and the conditioning measures of Fig. 6, for any batch of square maps
``(N, 3, 3)``.

Definitions used here (the paper shows the ellipses only as figures):

- The *force ellipsoid* of a map ``A`` is the image ``{A t : ||t|| <= 1}`` of the unit ball of its
  inputs (Eq. 16 for ``A = J^T``, the ``b^T b`` term of Eq. 18 for ``A = J^T J_psi_q^T``). Its
  semi-axes are the singular values of ``A`` and its axes the left singular vectors.
  Deviation, declared: read literally, Eq. 16 (``tau^T J J^T tau = 1``) is a quadric in
  actuator-force space with semi-axes ``1 / sigma``; the image in wrench space used here is its
  dual, the only reading consistent with Fig. 5 (the ``J^T`` ellipses inside the spring ones) and
  with an ellipse that "degenerates to a line" near a singularity.
- The planar *force ellipse* (Fig. 5) is that ellipsoid projected on the force plane
  ``(f_x, f_y)``: the forces reachable with unit input when the moment is left free,
  ``{F t : ||t|| <= 1}`` with ``F`` the first two rows of ``A``. Its semi-axes are the singular
  values of ``F`` and its axis angles are those of the left singular vectors of ``F`` in the base
  frame. (A section at zero moment would be another reading; the projection is the one whose
  boundary is traced by unit inputs, as the paper's "actuation force ellipsoid" is.)
- Manipulability ``sqrt(det(A A^T)) = prod(sigma_i)``, inverse condition number
  ``sigma_min / sigma_max`` (Fig. 6(b)) and the manipulability ratio of two maps (Fig. 6(a)).

Units: everything is in SI, as the paper computes Fig. 6. ``J^T`` maps actuator forces [N] to
``[f_x, f_y, m_z]`` [N, N, N m] (its third row is in m); ``J^T J_psi_q^T`` maps spring torques
[N m] to the same wrench (rows in 1/m, 1/m, 1). Singular values of such mixed-unit matrices depend
on the choice of units (their zeros do not), so conditioning numbers are comparable only in the
same units; the projected force ellipse involves only the force rows ([1] for ``J^T``, [1/m] for
``J^T J_psi_q^T``). The manipulability ratio of ``J^T J_psi_q^T`` to ``J^T`` is exactly
``|det J_psi_q|`` [rad^3/m^3], so its order of magnitude (1e3 in Fig. 6(a)) is a statement in SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.core.robot import FloatArray


@dataclass(frozen=True)
class ForceEllipses:
    """Force ellipsoids of a batch of maps and their projections on the force plane.

    Attributes
    ----------
    singular_values : ndarray, shape (N, 3)
        Semi-axes of the wrench ellipsoid ``{A t : ||t|| <= 1}``, descending [units of A].
    axes : ndarray, shape (N, 3, 3)
        Its unit axes: column k is the direction of semi-axis k in ``[f_x, f_y, m_z]`` space.
    planar_semi_axes : ndarray, shape (N, 2)
        Major and minor semi-axes of the projected force ellipse ``{F t : ||t|| <= 1}``
        [units of the force rows of A].
    planar_angles : ndarray, shape (N, 2)
        Angles of the major and minor axes from the base x axis, in [-pi/2, pi/2) [rad].
    """

    singular_values: FloatArray
    axes: FloatArray
    planar_semi_axes: FloatArray
    planar_angles: FloatArray


def _axis_angle(vectors: FloatArray) -> FloatArray:
    """Angle of the line along each 2-vector (last axis), in [-pi/2, pi/2) [rad]."""
    angle = np.arctan2(vectors[..., 1], vectors[..., 0])
    return (angle + np.pi / 2) % np.pi - np.pi / 2  # an axis is a line: angles mod pi


def force_ellipses(maps: FloatArray) -> ForceEllipses:
    """Force ellipsoid and projected force ellipse of each map (Eqs. 16-18).

    Parameters
    ----------
    maps : ndarray, shape (N, n, k)
        ``J^T`` (Eq. 16, the ``a^T a`` term of Eq. 18) or ``J^T J_psi_q^T`` (the ``b^T b`` term);
        ``n`` wrench components, ``k`` actuators or springs.

    Returns
    -------
    ForceEllipses
        See the module docstring for the definitions.
    """
    maps = np.asarray(maps, dtype=np.float64)
    u, sigma, _ = np.linalg.svd(maps)  # {A t : ||t|| <= 1} has semi-axes sigma along u (Eq. 16)
    force_rows = maps[:, :2, :]  # projection on (f_x, f_y): F = [I_2 0] A
    u2, sigma2, _ = np.linalg.svd(force_rows)
    # A map of fewer columns than rows (one spring between two legs: 2 x 1) maps the unit ball
    # onto a degenerate ellipse, a segment: its missing semi-axes are 0.
    sigma = _padded(sigma, maps.shape[1])
    sigma2 = _padded(sigma2, 2)
    angles = _axis_angle(np.swapaxes(u2, -1, -2))  # rows of u2^T are the axis directions
    return ForceEllipses(
        singular_values=sigma, axes=u, planar_semi_axes=sigma2, planar_angles=angles
    )


def _padded(values: FloatArray, count: int) -> FloatArray:
    """``(N, k)`` values with zeros after them to ``(N, count)``."""
    missing = count - values.shape[-1]
    return values if missing <= 0 else np.pad(values, ((0, 0), (0, missing)))


def singular_values(matrices: FloatArray) -> FloatArray:
    """Singular values of each matrix, descending, shape ``(N, k)`` [units of the matrices]."""
    return np.linalg.svd(np.asarray(matrices, dtype=np.float64), compute_uv=False)


def smallest_singular_value(matrices: FloatArray) -> FloatArray:
    """Smallest singular value of each matrix, shape ``(N,)``: zero exactly where it is singular.

    For ``J^T`` it is the smallest wrench norm that unit actuator forces can produce, a distance
    to the (parallel, type II) singularity in SI units.
    """
    return singular_values(matrices)[..., -1]


def manipulability(matrices: FloatArray) -> FloatArray:
    """Manipulability ``sqrt(det(A A^T))`` of each matrix, shape ``(N,)`` (Fig. 6(a)).

    Computed as the product of the singular values, which is the same for square and wide
    matrices and never takes the square root of a negative rounding error.
    """
    return np.prod(singular_values(matrices), axis=-1)


def manipulability_ratio(numerator: FloatArray, denominator: FloatArray) -> FloatArray:
    """Ratio of the manipulabilities of two batches of maps, shape ``(N,)`` (Fig. 6(a)).

    For ``numerator = J^T J_psi_q^T`` and ``denominator = J^T`` this is ``|det J_psi_q|``.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return manipulability(numerator) / manipulability(denominator)


def inverse_condition_number(matrices: FloatArray) -> FloatArray:
    """``sigma_min / sigma_max`` of each matrix in [0, 1], shape ``(N,)`` (Fig. 6(b)).

    1 for an isotropic map, 0 at a singularity; 0 also for a zero matrix.
    """
    sigma = singular_values(matrices)
    largest = sigma[..., 0]
    safe = np.where(largest > 0.0, largest, 1.0)
    return np.where(largest > 0.0, sigma[..., -1] / safe, 0.0)
