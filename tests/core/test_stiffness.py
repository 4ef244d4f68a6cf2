"""Stiffness (Eq. 37), the vertex-velocity transformation (Eqs. 40-42) and Table 1's indices."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.architectures.prr import symmetric_robot
from preloadcli.core.robot import kinematics
from preloadcli.core.stiffness import (
    VERTEX_C,
    homogeneous_stiffness,
    stiffness_indices,
    stiffness_with_flexures,
    stiffness_without_flexures,
    twist_from_vertices_least_squares,
    twist_from_vertices_paper,
    vertex_displacement_map,
)
from tests.conftest import PAPER_ROBOT, RandomPrr, random_robot_and_poses, spring_joints


def _restoring_wrench(
    geometry: RandomPrr,
    poses: np.ndarray,
    q0: np.ndarray,
    psi0: np.ndarray,
    kp: np.ndarray,
    ks: np.ndarray,
    spring_torque0: np.ndarray,
) -> np.ndarray:
    """Wrench of actuators as springs K_P on q and flexures K_S on psi about (q0, psi0).

    ``w(x) = J^T K_P (q - q0) + J^T J_psi_q^T (tau0 + K_S (psi - psi0))`` with every Jacobian
    at ``x`` (Eq. 14 with tau_p = K_P dq, tau_s = tau0 + K_S dpsi); ``tau0`` is a preload torque.
    """
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    j_psi_q = spring_joints(kin)
    tau_p = kp * (kin.q - q0)
    tau_s = spring_torque0 + ks * np.angle(np.exp(1j * (kin.psi - psi0)))
    total = tau_p + np.einsum("nki,nk->ni", j_psi_q, tau_s)
    return np.einsum("nji,nj->ni", j, total)  # J^T (tau_p + J_psi_q^T tau_s)


def _finite_difference_stiffness(
    geometry: RandomPrr,
    poses: np.ndarray,
    kp: np.ndarray,
    ks: np.ndarray,
    spring_torque0: np.ndarray,
) -> np.ndarray:
    """Central differences dw/dx at ``poses``, shape (N, 3, 3)."""
    kin0 = kinematics(geometry.robot, poses)
    h = 1e-6 * geometry.leg_length  # also 1e-6 rad for theta
    columns = []
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        plus = _restoring_wrench(geometry, poses + step, kin0.q, kin0.psi, kp, ks, spring_torque0)
        minus = _restoring_wrench(geometry, poses - step, kin0.q, kin0.psi, kp, ks, spring_torque0)
        columns.append((plus - minus) / (2 * h))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("seed", range(4))
def test_eq37_equals_finite_differences_of_the_restoring_wrench(seed: int) -> None:
    """With zero preload and zero actuator force, dw/dx by central differences equals K_flex.

    h = 1e-6 l: the truncation error is O(h^2) relative (~1e-12) and the rounding of q - q0
    (~1e-17 m over differences ~h) is ~1e-10 relative, so 1e-6 of the largest entry is safe.
    """
    rng = np.random.default_rng(seed)
    geometry, poses = random_robot_and_poses(rng, 25)
    kp = rng.uniform(500.0, 5000.0, 3)
    ks = rng.uniform(0.5, 10.0, 3)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    k_flex = stiffness_with_flexures(j, spring_joints(kin), kp, ks)
    numeric = _finite_difference_stiffness(geometry, poses, kp, ks, np.zeros(3))
    scale = np.max(np.abs(k_flex), axis=(-1, -2), keepdims=True)
    assert np.max(np.abs(k_flex - numeric) / scale) < 1e-6
    without = _finite_difference_stiffness(geometry, poses, kp, np.zeros(3), np.zeros(3))
    assert np.max(np.abs(stiffness_without_flexures(j, kp) - without) / scale) < 1e-6


def test_a_preload_adds_the_neglected_second_order_terms() -> None:
    """With a 1 N m preload torque the derivative is no longer Eq. 37 (so the test above can
    fail): the terms of Eq. 33 that Eq. 34 neglects are then of order tau_s |dJ/dx|."""
    rng = np.random.default_rng(9)
    geometry, poses = random_robot_and_poses(rng, 10)
    kp, ks = np.full(3, 2000.0), np.full(3, 5.0)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    k_flex = stiffness_with_flexures(j, spring_joints(kin), kp, ks)
    numeric = _finite_difference_stiffness(geometry, poses, kp, ks, np.ones(3))
    scale = np.max(np.abs(k_flex), axis=(-1, -2), keepdims=True)
    assert np.max(np.abs(k_flex - numeric) / scale) > 1e-3


def _random_pm(rng: np.random.Generator, count: int) -> np.ndarray:
    """Platform vectors of random robots at random orientations, away from D's singular ones."""
    theta = rng.uniform(-np.pi, np.pi, count)
    for bad in np.deg2rad([-75.0, 105.0]):
        theta = np.where(np.abs(np.angle(np.exp(1j * (theta - bad)))) < 0.05, theta + 0.1, theta)
    radius = rng.uniform(0.01, 0.1, count)
    unit = symmetric_robot(base_radius=3.0, platform_radius=1.0, leg_length=1.0)
    poses = np.column_stack([np.zeros(count), np.zeros(count), theta])
    return radius[:, None, None] * kinematics(unit, poses).pm


@pytest.mark.parametrize(
    "transformation", [twist_from_vertices_paper, twist_from_vertices_least_squares]
)
def test_vertex_transformation_recovers_rigid_twists(
    rng: np.random.Generator, transformation
) -> None:  # type: ignore[no-untyped-def]
    """dm_i = dp + dtheta z x (m_i - p) computed directly for random rigid planar motions, then
    mapped back through Eqs. 40-41, gives the twist to rounding (1e-12 relative)."""
    pm = _random_pm(rng, 200)
    twists = rng.normal(size=(200, 3)) * np.array([1e-3, 1e-3, 1e-2])
    joints = np.zeros((200, 3, 2))
    rotated = np.stack([-pm[..., 1], pm[..., 0]], axis=-1)  # z x rho
    joints[:] = twists[:, None, :2] + twists[:, None, 2:3] * rotated
    dm = joints.reshape(200, 6)
    np.testing.assert_allclose(vertex_displacement_map(pm) @ twists[..., None], dm[..., None])
    mapping = transformation(pm)
    defined = np.all(np.isfinite(mapping), axis=(-1, -2))  # the printed map skips two bands
    assert np.count_nonzero(defined) > 100
    back = np.einsum("nij,nj->ni", mapping[defined], dm[defined])
    np.testing.assert_allclose(back, twists[defined], rtol=1e-12, atol=1e-15)


def test_printed_c_is_vect_of_the_centred_vertex_displacements() -> None:
    """C of Eq. 40 equals the map dm -> vect([dm_1 - v, dm_2 - v, dm_3 - v]) built from vect."""
    built = np.zeros((3, 9))
    for column in range(9):
        dm = np.zeros(9)
        dm[column] = 1.0
        centred = dm.reshape(3, 3) - dm.reshape(3, 3).mean(axis=0)  # row k is dm_k - v
        m = centred.T  # column k is dm_k - v
        built[:, column] = 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])
    np.testing.assert_allclose(VERTEX_C, built, atol=1e-15)


def test_printed_d_is_singular_at_two_orientations() -> None:
    """tr(P) = rho_1,x + rho_2,y vanishes at theta = -75 and 105 deg: Eq. 40 is undefined there
    while the least-squares transformation is not; elsewhere the two differ off rigid motions."""
    theta = np.deg2rad([-75.0, 105.0, 0.0])
    pm = kinematics(PAPER_ROBOT, np.column_stack([0 * theta, 0 * theta, theta])).pm
    paper = twist_from_vertices_paper(pm)
    assert np.all(np.isnan(paper[:2]))
    assert np.all(np.isfinite(paper[2]))
    least = twist_from_vertices_least_squares(pm)
    assert np.all(np.isfinite(least))
    np.testing.assert_allclose(paper[2, :2], least[2, :2], atol=1e-12)  # the same mean
    assert np.max(np.abs(paper[2, 2] - least[2, 2])) > 1.0  # different omega rows [1/m]


def test_indices_of_a_uniformly_doubled_stiffness(rng: np.random.Generator) -> None:
    """K~_with = 2 K~_without: SPI 1 = 4 - 1, SPI 2 = SPI 3 = 8 - 1, SPI 4 = 0 (Table 1)."""
    without = rng.normal(size=(5, 3, 6))
    indices = stiffness_indices(2.0 * without, without)
    np.testing.assert_allclose(indices.as_array(), np.tile([3.0, 7.0, 7.0, 0.0], (5, 1)), atol=1e-9)


def test_spi3_volume_ratio_equals_spi2_and_spi2_is_independent_of_the_vertex_map() -> None:
    """SPI 3 (from the semi-axes) equals SPI 2 (from det); K~ K~^T = K T T^T K^T, so the
    determinant ratio does not depend on T. All indices vanish when K_S = 0."""
    rng = np.random.default_rng(4)
    geometry, poses = random_robot_and_poses(rng, 30)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    j_psi_q = spring_joints(kin)
    kp, ks = np.full(3, 2000.0), np.full(3, 5.0)
    with_flex = stiffness_with_flexures(j, j_psi_q, kp, ks)
    without = stiffness_without_flexures(j, kp)
    by_map = []
    for transformation in (twist_from_vertices_paper, twist_from_vertices_least_squares):
        t = transformation(kin.pm)
        by_map.append(
            stiffness_indices(
                homogeneous_stiffness(with_flex, t), homogeneous_stiffness(without, t)
            )
        )
    np.testing.assert_allclose(by_map[0].spi3, by_map[0].spi2, rtol=1e-9)
    np.testing.assert_allclose(by_map[1].spi2, by_map[0].spi2, rtol=1e-9)
    t = twist_from_vertices_paper(kin.pm)
    same = stiffness_with_flexures(j, j_psi_q, kp, np.zeros(3))
    zero = stiffness_indices(homogeneous_stiffness(same, t), homogeneous_stiffness(without, t))
    np.testing.assert_allclose(zero.as_array(), 0.0, atol=1e-9)


def test_k_flex_is_symmetric_positive_definite_at_random_poses() -> None:
    """Cholesky succeeds and K_flex - J^T K_P J is positive semi-definite (Eq. 37's second term)."""
    rng = np.random.default_rng(12)
    geometry, poses = random_robot_and_poses(rng, 40)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    k_flex = stiffness_with_flexures(j, spring_joints(kin), [1000.0, 2000.0, 3000.0], [1, 2, 3])
    scale = np.max(np.abs(k_flex))
    np.testing.assert_allclose(k_flex, np.swapaxes(k_flex, -1, -2), rtol=0, atol=1e-13 * scale)
    np.linalg.cholesky(k_flex)
    extra = k_flex - stiffness_without_flexures(j, [1000.0, 2000.0, 3000.0])
    scale = np.max(np.abs(extra), axis=(-1, -2))  # per pose
    assert np.all(np.linalg.eigvalsh(extra)[:, 0] >= -1e-12 * scale)


def test_indices_of_known_singular_values() -> None:
    """K~ with singular values (4, 2, 1) against the identity's (1, 1, 1), same singular
    vectors: SPI 1 = sqrt(4^4 + 2^4 + 1)/sqrt(3) - 1, SPI 2 = SPI 3 = 4*2*1 - 1 = 7,
    SPI 4 = (1/4) * (1/1) - 1 = -0.75 (Table 1, computed by hand)."""
    rng = np.random.default_rng(5)
    u, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    v, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    with_flexures = (u @ np.diag([4.0, 2.0, 1.0]) @ v[:3])[None]
    without = (u @ v[:3])[None]
    indices = stiffness_indices(with_flexures, without)
    np.testing.assert_allclose(indices.spi1, np.sqrt(4.0**4 + 2.0**4 + 1.0) / np.sqrt(3.0) - 1)
    np.testing.assert_allclose(indices.spi2, 7.0)
    np.testing.assert_allclose(indices.spi3, 7.0)
    np.testing.assert_allclose(indices.spi4, -0.75)


def test_printed_map_is_refused_near_its_singular_orientations() -> None:
    """|tr P| < 0.5 r (within about 15 deg of theta = -75 deg) gives NaN; far from it, finite."""
    poses = np.array(
        [[0.0, 0.0, np.radians(-74.0)], [0.0, 0.0, np.radians(-60.0)], [0.0, 0.0, 0.0]]
    )
    transformation = twist_from_vertices_paper(kinematics(PAPER_ROBOT, poses).pm)
    finite = np.all(np.isfinite(transformation), axis=(-1, -2))
    assert finite.tolist() == [False, True, True]
