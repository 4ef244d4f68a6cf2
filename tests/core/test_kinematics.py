"""Inverse kinematics and Jacobians: sanity values of conventions.md, finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.jacobians import jacobian, spring_jacobian, spring_jacobian_paper
from preloadcli.core.robot import Geometry, inverse_kinematics, legs_from_angles
from tests.conftest import PAPER_GEOMETRY, random_robot_and_poses


def test_centre_pose_sanity_values_of_conventions() -> None:
    """conventions.md: at (0, 0, 0) of the Sec. 6.2 robot psi_i = 83.58 deg, q_i = -45.83 mm."""
    kin = inverse_kinematics(PAPER_GEOMETRY, np.zeros((1, 3)))
    np.testing.assert_allclose(np.rad2deg(kin.psi[0]), 83.58, atol=0.005)
    np.testing.assert_allclose(kin.q[0] * 1e3, -45.83, atol=0.005)


def test_slider_directions_follow_the_sides() -> None:
    """Leg 1 on the upper-left side (beta = -120 deg), leg 2 bottom (0), leg 3 right (+120)."""
    _, directions = PAPER_GEOMETRY.slider_frames()
    beta = np.rad2deg(np.arctan2(directions[:, 1], directions[:, 0]))
    np.testing.assert_allclose(beta, [-120.0, 0.0, 120.0], atol=1e-12)


def test_loop_closes(rng: np.random.Generator) -> None:
    """Every leg has length l and its slider lies on its side line, at random poses."""
    geometry, poses = random_robot_and_poses(rng, 50)
    kin = inverse_kinematics(geometry, poses)
    centres, directions = geometry.slider_frames()
    sliders = centres + kin.q[..., None] * directions
    joints = poses[:, None, :2] + kin.pm
    np.testing.assert_allclose(np.linalg.norm(sliders - joints, axis=-1), geometry.leg_length)
    np.testing.assert_allclose(kin.e * geometry.leg_length, sliders - joints, atol=1e-15)


def test_legs_from_exact_angles_reproduce_inverse_kinematics(rng: np.random.Generator) -> None:
    geometry, poses = random_robot_and_poses(rng, 20)
    kin = inverse_kinematics(geometry, poses)
    again = legs_from_angles(geometry, poses, kin.psi)
    np.testing.assert_allclose(again.q, kin.q, atol=1e-14)
    np.testing.assert_allclose(again.e, kin.e, atol=1e-14)


def _finite_difference(geometry: Geometry, poses: np.ndarray, field: str, h: float) -> np.ndarray:
    """Central differences of q or psi with respect to the pose, shape (N, 3, 3)."""
    columns = []
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        plus = getattr(inverse_kinematics(geometry, poses + step), field)
        minus = getattr(inverse_kinematics(geometry, poses - step), field)
        diff = np.angle(np.exp(1j * (plus - minus))) if field == "psi" else plus - minus
        columns.append(diff / (2 * h))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("seed", range(5))
def test_jacobians_against_central_finite_differences(seed: int) -> None:
    """J = dq/dx and J_psi_q J = dpsi/dx agree with central differences (relative 1e-6)."""
    geometry, poses = random_robot_and_poses(np.random.default_rng(seed), 40)
    kin = inverse_kinematics(geometry, poses)
    j = jacobian(kin)
    j_psi_q = spring_jacobian(kin, j)
    h = 1e-6 * geometry.leg_length
    fd_q = _finite_difference(geometry, poses, "q", h)
    fd_psi = _finite_difference(geometry, poses, "psi", h)
    scale_q = np.max(np.abs(j), axis=(-1, -2), keepdims=True)
    scale_psi = np.max(np.abs(j_psi_q @ j), axis=(-1, -2), keepdims=True)
    assert np.max(np.abs(j - fd_q) / scale_q) < 1e-6
    assert np.max(np.abs(j_psi_q @ j - fd_psi) / scale_psi) < 1e-6


def test_leg_normal_form_equals_eqs_10_to_12(rng: np.random.Generator) -> None:
    """The leg-normal J_psi_q equals Eqs. 9-12 as printed, wherever those are defined."""
    geometry, poses = random_robot_and_poses(rng, 100)
    kin = inverse_kinematics(geometry, poses)
    j = jacobian(kin)
    defined = np.all(np.abs(kin.e[..., 1]) > 0.05, axis=-1)  # sin(phi_i) not ~0 (Eq. 10)
    paper = spring_jacobian_paper(kin, j)
    ours = spring_jacobian(kin, j)
    np.testing.assert_allclose(ours[defined], paper[defined], rtol=1e-9, atol=1e-9)


def test_batched_equals_pose_by_pose(rng: np.random.Generator) -> None:
    geometry, poses = random_robot_and_poses(rng, 30)
    kin = inverse_kinematics(geometry, poses)
    j = jacobian(kin)
    j_psi_q = spring_jacobian(kin, j)
    for index in range(len(poses)):  # the reference: one pose at a time
        single = inverse_kinematics(geometry, poses[index : index + 1])
        j1 = jacobian(single)
        np.testing.assert_array_equal(single.q[0], kin.q[index])
        np.testing.assert_allclose(j1[0], j[index], rtol=0, atol=1e-15)
        np.testing.assert_allclose(spring_jacobian(single, j1)[0], j_psi_q[index], atol=1e-12)


def test_unreachable_pose_gives_nan_not_garbage() -> None:
    far = np.array([[0.04, 0.0, 0.0]])  # 40 mm off centre: leg 3's joint is beyond 50 mm
    kin = inverse_kinematics(PAPER_GEOMETRY, far)
    assert np.isnan(kin.q).any()
