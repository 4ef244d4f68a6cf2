"""Geometry and inverse kinematics of the 3-PRR planar parallel robot, batched over poses.

Conventions (``design/conventions.md``, reproducing the paper's Fig. 3, which is not in its text):

- Base: an equilateral triangle of circumradius ``R_b`` with vertices
  ``V_k = R_b (cos(90 + 120 k), sin(90 + 120 k))`` [deg], k = 0, 1, 2 (apex up).
- Leg i (i = 1, 2, 3; index 0, 1, 2 here) slides on the side ``V_{i-1} -> V_i``, along
  ``u_i = (V_i - V_{i-1}) / |V_i - V_{i-1}|``; ``q_i`` is measured from the side's midpoint
  ``c_i``.
- Platform joints: ``M_i = p + R(theta) r (cos alpha_i, sin alpha_i)``, alpha = 150, 270, 30 deg.
- Legs: ``S_i - M_i = l (cos phi_i, sin phi_i)`` (Eq. 8) with
  ``phi_i = psi_i + (i-1) 120 deg + theta``; ``psi_i`` is the relative angle at joint ``M_i``,
  the angle the spring measures.
- Inverse kinematics: ``q_i = d.u_i + s_i sqrt(l^2 - (d.n_i)^2)`` with ``d = M_i - c_i``,
  ``n_i = z x u_i`` and ``s_i`` the working mode (-1 for the paper's robot).

Arrays: poses ``(N, 3)`` as ``[x, y, theta]`` [m, m, rad]; per-leg vectors ``(N, 3, 2)``; batch axes
lead, physical axes trail.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Angular position of the platform joints M_1..M_3 in the platform frame [rad] (read off Eq. 12).
PLATFORM_JOINT_ANGLES = np.deg2rad([150.0, 270.0, 30.0])
#: Offset of leg i's angle phi_i from psi_i + theta: (i - 1) 120 deg [rad].
LEG_ANGLE_OFFSETS = np.deg2rad([0.0, 120.0, 240.0])


@dataclass(frozen=True)
class Geometry:
    """Dimensions of the 3-PRR robot in SI units.

    Attributes
    ----------
    base_radius : float
        Circumradius ``R_b`` of the equilateral base triangle [m].
    platform_radius : float
        Circumradius ``r`` of the equilateral platform triangle [m].
    leg_length : float
        Leg length ``l`` [m].
    working_mode : tuple of int
        Inverse-kinematics branch ``s_i`` in {-1, +1} per leg.
    """

    base_radius: float
    platform_radius: float
    leg_length: float
    working_mode: tuple[int, int, int] = (-1, -1, -1)

    def base_vertices(self) -> FloatArray:
        """Base vertices ``V_0, V_1, V_2`` as a ``(3, 2)`` array [m]."""
        angles = np.deg2rad(90.0 + 120.0 * np.arange(3))
        return self.base_radius * np.stack([np.cos(angles), np.sin(angles)], axis=-1)

    def slider_frames(self) -> tuple[FloatArray, FloatArray]:
        """Slider-side midpoints ``c_i`` [m] and unit directions ``u_i``, each ``(3, 2)``.

        Leg i runs on side ``V_{i-1} -> V_i`` (indices mod 3), so ``u`` points at
        beta = -120, 0, +120 deg for legs 1, 2, 3.
        """
        vertices = self.base_vertices()
        start = vertices  # V_{i-1} for leg i = 1, 2, 3
        end = np.roll(vertices, -1, axis=0)  # V_i
        side = end - start
        directions = side / np.linalg.norm(side, axis=-1, keepdims=True)
        return 0.5 * (start + end), directions


@dataclass(frozen=True)
class LegKinematics:
    """Per-pose, per-leg geometry of the robot: the inputs of both Jacobians.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        Platform poses ``[x, y, theta]`` [m, m, rad].
    q : ndarray, shape (N, 3)
        Slider positions along ``u_i`` from the side midpoints [m].
    psi : ndarray, shape (N, 3)
        Spring (relative joint) angles at ``M_i`` [rad], not wrapped.
    pm : ndarray, shape (N, 3, 2)
        Vectors ``PM_i`` from the platform centre to the platform joints [m].
    e : ndarray, shape (N, 3, 2)
        Unit leg vectors ``e_i = (S_i - M_i) / l``.
    u : ndarray, shape (3, 2)
        Slider directions ``u_i``.
    leg_length : float
        ``l`` [m].
    """

    poses: FloatArray
    q: FloatArray
    psi: FloatArray
    pm: FloatArray
    e: FloatArray
    u: FloatArray
    leg_length: float


def platform_vectors(geometry: Geometry, poses: FloatArray) -> FloatArray:
    """Vectors ``PM_i = R(theta) r (cos alpha_i, sin alpha_i)`` [m], shape ``(N, 3, 2)``."""
    cos_t = np.cos(poses[:, 2:3])
    sin_t = np.sin(poses[:, 2:3])
    ca = geometry.platform_radius * np.cos(PLATFORM_JOINT_ANGLES)
    sa = geometry.platform_radius * np.sin(PLATFORM_JOINT_ANGLES)
    out = np.empty((poses.shape[0], 3, 2))
    out[..., 0] = cos_t * ca - sin_t * sa  # angle-sum form of r cos(theta + alpha_i)
    out[..., 1] = sin_t * ca + cos_t * sa
    return out


@dataclass(frozen=True)
class Reach:
    """Reachability of each leg at each pose.

    Attributes
    ----------
    discriminant : ndarray, shape (N, 3)
        ``l^2 - (d.n_i)^2`` [m^2]; leg i reaches the pose where it is >= 0.
    offset : ndarray, shape (N, 3)
        ``|d.n_i|``, the distance of ``M_i`` from the slider line [m].
    """

    discriminant: FloatArray
    offset: FloatArray

    @property
    def reachable(self) -> NDArray[np.bool_]:
        """``(N, 3)`` mask of legs that reach their pose."""
        return self.discriminant >= 0.0


def reach(geometry: Geometry, poses: FloatArray) -> Reach:
    """Whether each leg can reach each pose (the square root of the inverse kinematics is real)."""
    centres, directions = geometry.slider_frames()
    normals = np.stack([-directions[:, 1], directions[:, 0]], axis=-1)  # n_i = z x u_i
    d = poses[:, None, :2] + platform_vectors(geometry, poses) - centres
    dn = np.einsum("nij,ij->ni", d, normals)
    return Reach(discriminant=geometry.leg_length**2 - dn**2, offset=np.abs(dn))


def inverse_kinematics(geometry: Geometry, poses: FloatArray) -> LegKinematics:
    """Exact inverse kinematics at a batch of poses.

    Parameters
    ----------
    geometry : Geometry
        Robot dimensions.
    poses : ndarray, shape (N, 3)
        ``[x, y, theta]`` [m, m, rad]. Every leg must reach every pose (see :func:`reach`);
        where one does not, its results are NaN.

    Returns
    -------
    LegKinematics
        ``psi`` is wrapped to (-pi, pi]; use :func:`unwrap_along_path` for a path.

    Notes
    -----
    ``q_i = d.u_i + s_i sqrt(l^2 - (d.n_i)^2)`` (conventions.md), from Eq. 8 with
    ``|S_i - M_i| = l``.
    """
    poses = np.asarray(poses, dtype=np.float64)
    centres, directions = geometry.slider_frames()
    normals = np.stack([-directions[:, 1], directions[:, 0]], axis=-1)
    pm = platform_vectors(geometry, poses)
    joints = poses[:, None, :2] + pm  # M_i, (N, 3, 2)
    d = joints - centres
    du = np.einsum("nij,ij->ni", d, directions)
    dn = np.einsum("nij,ij->ni", d, normals)
    length = geometry.leg_length
    with np.errstate(invalid="ignore"):
        root = np.sqrt(length**2 - dn**2)
    q = du + np.asarray(geometry.working_mode, dtype=np.float64) * root
    leg = q[..., None] * directions - d  # S_i - M_i (Eq. 8)
    e = leg / length
    phi = np.arctan2(leg[..., 1], leg[..., 0])
    psi = wrap_angle(phi - LEG_ANGLE_OFFSETS - poses[:, 2:3])
    return LegKinematics(poses=poses, q=q, psi=psi, pm=pm, e=e, u=directions, leg_length=length)


def legs_from_angles(geometry: Geometry, poses: FloatArray, psi: FloatArray) -> LegKinematics:
    """Leg geometry from given spring angles instead of exact inverse kinematics.

    Used by the integrated-psi diagnostic (conventions.md, "How close"): the leg direction follows
    ``phi_i = psi_i + (i-1) 120 deg + theta`` and the slider position is the projection of
    ``S_i = M_i + l e_i`` on the slider line, so the loop need not close exactly.
    """
    poses = np.asarray(poses, dtype=np.float64)
    centres, directions = geometry.slider_frames()
    pm = platform_vectors(geometry, poses)
    phi = psi + LEG_ANGLE_OFFSETS + poses[:, 2:3]
    e = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    sliders = poses[:, None, :2] + pm + geometry.leg_length * e
    q = np.einsum("nij,ij->ni", sliders - centres, directions)
    return LegKinematics(
        poses=poses, q=q, psi=psi, pm=pm, e=e, u=directions, leg_length=geometry.leg_length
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
