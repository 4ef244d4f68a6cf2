"""Inverse kinematics and Jacobians of every architecture: the sanity values of conventions.md,
loop closure, and the analytic Jacobians against central finite differences (issue 13)."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.architecture import Robot
from preloadcli.core.architectures.prr import spring_jacobian_eqs_9_to_12
from preloadcli.core.integration import legs_from_angles
from preloadcli.core.robot import kinematics
from tests.conftest import (
    PAPER_ROBOT,
    random_general_robot,
    random_robot_and_poses,
    spring_joints,
)

#: Every architecture with every spring location it offers.
LAYOUTS = [
    ("3-PRR", "platform"),
    ("3-RRR", "platform"),
    ("3-RRR", "elbow"),
    ("3-RPR", "platform"),
    ("3-RPR", "base"),
]


def test_centre_pose_sanity_values_of_conventions() -> None:
    """conventions.md: at (0, 0, 0) of the Sec. 6.2 robot psi_1 = 83.58 deg and q_i = -45.83 mm
    for every leg; psi_i = angle(S_i - M_i) - theta, so legs 2 and 3 differ by the paper's
    constant (i - 1) 120 deg (wrapped to [-180, 180))."""
    kin = kinematics(PAPER_ROBOT, np.zeros((1, 3)))
    np.testing.assert_allclose(np.rad2deg(kin.psi[0]), [83.58, -156.42, -36.42], atol=0.005)
    np.testing.assert_allclose(kin.q[0] * 1e3, -45.83, atol=0.005)


def test_slider_directions_follow_the_sides() -> None:
    """Leg 1 on the upper-left side (beta = -120 deg), leg 2 bottom (0), leg 3 right (+120)."""
    beta = np.rad2deg([leg.direction for leg in PAPER_ROBOT.legs])
    np.testing.assert_allclose(beta, [-120.0, 0.0, 120.0], atol=1e-12)


@pytest.mark.parametrize(("architecture", "location"), LAYOUTS)
def test_loop_closes(architecture: str, location: str, rng: np.random.Generator) -> None:
    """Each leg's links have their lengths and its joints lie where the architecture says."""
    robot, poses = random_general_robot(rng, architecture, 50, location)
    kin = kinematics(robot, poses)
    for i, leg in enumerate(robot.legs):
        c = kin.joints[:, i]
        points = robot.architecture.leg_points(c[:, 0], c[:, 1], leg)
        base = np.array([leg.base_x, leg.base_y])
        if architecture == "3-PRR":
            slider = points[:, 0]
            u = np.array([np.cos(leg.direction), np.sin(leg.direction)])
            np.testing.assert_allclose(np.linalg.norm(slider - c, axis=-1), leg.length)
            np.testing.assert_allclose(slider, base + kin.q[:, i, None] * u, atol=1e-15)
        elif architecture == "3-RRR":
            a, b = points[:, 0], points[:, 1]
            np.testing.assert_allclose(np.linalg.norm(b - a, axis=-1), leg.proximal)
            np.testing.assert_allclose(np.linalg.norm(c - b, axis=-1), leg.distal)
            np.testing.assert_allclose(np.arctan2(*(b - a).T[::-1]), kin.q[:, i])
            ac, ab = c - a, b - a
            left = ac[:, 0] * ab[:, 1] - ac[:, 1] * ab[:, 0] > 0  # B to the left of A -> C
            assert np.all(left == (leg.working_mode == 1))
        else:
            np.testing.assert_allclose(np.linalg.norm(c - base, axis=-1), kin.q[:, i])


def test_legs_from_exact_angles_reproduce_inverse_kinematics(rng: np.random.Generator) -> None:
    geometry, poses = random_robot_and_poses(rng, 20)
    kin = kinematics(geometry.robot, poses)
    again = legs_from_angles(geometry.robot, poses, kin.psi)
    np.testing.assert_allclose(again.q, kin.q, atol=1e-14)
    np.testing.assert_allclose(again.j, kin.j, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(again.j_psi, kin.j_psi, rtol=1e-12, atol=1e-9)


def _finite_difference(robot: Robot, poses: np.ndarray, field: str, h: float) -> np.ndarray:
    """Central differences of q or psi with respect to the pose, shape (N, 3, 3)."""
    columns = []
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        plus = getattr(kinematics(robot, poses + step), field)
        minus = getattr(kinematics(robot, poses - step), field)
        diff = np.angle(np.exp(1j * (plus - minus))) if field == "psi" else plus - minus
        if field == "q" and robot.architecture.actuator == "revolute":
            diff = np.angle(np.exp(1j * diff))  # q is an angle
        columns.append(diff / (2 * h))
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize(("architecture", "location"), LAYOUTS)
def test_jacobians_against_central_finite_differences(
    architecture: str, location: str, seed: int
) -> None:
    """Issue 13: for every architecture, spring location and random working modes, J = dq/dx
    and J_psi = dpsi/dx equal central differences of the inverse kinematics (relative 1e-6)."""
    robot, poses = random_general_robot(np.random.default_rng(seed), architecture, 40, location)
    kin = kinematics(robot, poses)
    h = 1e-7 * robot.size()
    fd_q = _finite_difference(robot, poses, "q", h)
    fd_psi = _finite_difference(robot, poses, "psi", h)
    scale_q = np.max(np.abs(kin.j), axis=(-1, -2), keepdims=True)
    scale_psi = np.max(np.abs(kin.j_psi), axis=(-1, -2), keepdims=True)
    assert np.max(np.abs(kin.j - fd_q) / scale_q) < 1e-6
    assert np.max(np.abs(kin.j_psi - fd_psi) / scale_psi) < 1e-6


@pytest.mark.parametrize("seed", range(3))
def test_symmetric_prr_jacobians_against_finite_differences(seed: int) -> None:
    """The paper's symmetric robot with random working modes (the shorthand's expansion)."""
    geometry, poses = random_robot_and_poses(np.random.default_rng(seed), 40)
    kin = kinematics(geometry.robot, poses)
    h = 1e-6 * geometry.leg_length
    fd_q = _finite_difference(geometry.robot, poses, "q", h)
    fd_psi = _finite_difference(geometry.robot, poses, "psi", h)
    assert np.max(np.abs(kin.j - fd_q) / np.max(np.abs(kin.j))) < 1e-6
    assert np.max(np.abs(kin.j_psi - fd_psi) / np.max(np.abs(kin.j_psi))) < 1e-6


def test_leg_normal_form_equals_eqs_10_to_12(rng: np.random.Generator) -> None:
    """J_psi_q = J_psi J^-1 equals Eqs. 9-12 as printed, wherever those are defined."""
    geometry, poses = random_robot_and_poses(rng, 100)
    kin = kinematics(geometry.robot, poses)
    phi = np.arctan2(kin.spring[..., 1], kin.spring[..., 0])  # angle(S_i - M_i)
    defined = np.all(np.abs(np.sin(phi)) > 0.05, axis=-1)  # sin(phi_i) not ~0 (Eq. 10)
    paper = spring_jacobian_eqs_9_to_12(
        kin.j, phi, poses[:, 2], geometry.platform_radius, geometry.leg_length
    )
    np.testing.assert_allclose(spring_joints(kin)[defined], paper[defined], rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(("architecture", "location"), LAYOUTS)
def test_batched_equals_pose_by_pose(
    architecture: str, location: str, rng: np.random.Generator
) -> None:
    robot, poses = random_general_robot(rng, architecture, 20, location)
    kin = kinematics(robot, poses)
    for index in range(len(poses)):  # the reference: one pose at a time
        single = kinematics(robot, poses[index : index + 1])
        np.testing.assert_array_equal(single.q[0], kin.q[index])
        np.testing.assert_allclose(single.j[0], kin.j[index], rtol=0, atol=1e-15)
        np.testing.assert_allclose(single.j_psi[0], kin.j_psi[index], rtol=0, atol=1e-12)


@pytest.mark.parametrize(("architecture", "location"), LAYOUTS)
def test_spring_turns_agree_with_the_robot(
    architecture: str, location: str, rng: np.random.Generator
) -> None:
    """k_i of the legs' states (psi measured from the platform) is the robot's rule."""
    robot, poses = random_general_robot(rng, architecture, 2, location)
    assert np.array_equal(np.asarray(kinematics(robot, poses).turns), robot.turns)


def test_unreachable_pose_gives_nan_not_garbage() -> None:
    far = np.array([[0.04, 0.0, 0.0]])  # 40 mm off centre: leg 3's joint is beyond 50 mm
    kin = kinematics(PAPER_ROBOT, far)
    assert np.isnan(kin.q).any()
    assert np.any(kin.reach < 0)
