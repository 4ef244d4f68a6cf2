"""The five-bar (2-RRR, issue 22 item 8): its Jacobians against central finite differences of
its inverse kinematics, and its statics and stiffness against finite differences of the joints'
energy, for both spring locations, both working modes of each half and random robots."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.architecture import Robot
from preloadcli.core.architectures import FIVE_BAR, FiveBarLeg
from preloadcli.core.robot import kinematics
from preloadcli.core.statics import actuator_forces, equilibrium_residual
from preloadcli.core.stiffness import stiffness_with_flexures
from tests.architectures.five_bar import random_five_bar

LOCATIONS = ("elbow", "distal")


def _angle_difference(plus: np.ndarray, minus: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * (plus - minus)))


def _finite_difference(robot: Robot, points: np.ndarray, field: str, h: float) -> np.ndarray:
    """Central differences of q or psi with respect to the end effector, ``(N, rows, 2)``."""
    columns = []
    for k in range(2):
        step = np.zeros(2)
        step[k] = h
        plus = getattr(kinematics(robot, points + step), field)
        minus = getattr(kinematics(robot, points - step), field)
        columns.append(_angle_difference(plus, minus) / (2 * h))  # q and psi are angles
    return np.stack(columns, axis=-1)


MODES = [(1, 1), (1, -1), (-1, 1), (-1, -1)]


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("modes", MODES)
@pytest.mark.parametrize("location", LOCATIONS)
def test_jacobians_against_central_finite_differences(
    location: str, modes: tuple[int, int], seed: int
) -> None:
    """J = dq/dx (2 x 2) and J_psi = dpsi/dx (2 x 2 at the elbows, 1 x 2 at the distal joint)
    equal central differences of the inverse kinematics (relative 1e-6)."""
    robot, points = random_five_bar(np.random.default_rng(seed), location, modes, 30)
    kin = kinematics(robot, points)
    springs = 2 if location == "elbow" else 1
    assert kin.j.shape == (30, 2, 2)
    assert kin.j_psi.shape == (30, springs, 2)
    assert kin.psi.shape == (30, springs)
    h = 1e-7 * robot.size()
    fd_q = _finite_difference(robot, points, "q", h)
    fd_psi = _finite_difference(robot, points, "psi", h)
    scale_q = np.max(np.abs(kin.j), axis=(-1, -2), keepdims=True)
    scale_psi = np.max(np.abs(kin.j_psi), axis=(-1, -2), keepdims=True)
    assert np.max(np.abs(kin.j - fd_q) / scale_q) < 1e-6
    assert np.max(np.abs(kin.j_psi - fd_psi) / scale_psi) < 1e-6


def test_the_distal_spring_is_the_angle_between_the_distal_links() -> None:
    """Independently of the spring map: the distal spring's angle is the angle from the
    direction P -> B_1 to P -> B_2, read off the elbows the kinematics places; the elbow
    springs' angles are the links' relative angles at each elbow."""
    robot, points = random_five_bar(np.random.default_rng(5), "distal", (1, -1), 20)
    kin = kinematics(robot, points)
    elbows = np.stack(
        [
            np.column_stack(
                [
                    leg.base_x + leg.proximal * np.cos(kin.q[:, i]),
                    leg.base_y + leg.proximal * np.sin(kin.q[:, i]),
                ]
            )
            for i, leg in enumerate(robot.legs)
        ],
        axis=1,
    )
    for i, leg in enumerate(robot.legs):  # the distal links have their length
        assert np.allclose(np.linalg.norm(points - elbows[:, i], axis=-1), leg.distal)
    to_b = elbows - points[:, None, :]
    between = np.arctan2(to_b[:, 1, 1], to_b[:, 1, 0]) - np.arctan2(to_b[:, 0, 1], to_b[:, 0, 0])
    assert np.allclose(_angle_difference(kin.psi[:, 0], between), 0.0, atol=1e-12)
    elbow = kinematics(Robot(FIVE_BAR, robot.legs, "elbow"), points)
    for i in range(2):
        link = elbows[:, i] - np.array([robot.legs[i].base_x, robot.legs[i].base_y])
        distal = points - elbows[:, i]
        relative = np.arctan2(distal[:, 1], distal[:, 0]) - np.arctan2(link[:, 1], link[:, 0])
        assert np.allclose(_angle_difference(elbow.psi[:, i], relative), 0.0, atol=1e-12)


def _energy(
    robot: Robot,
    points: np.ndarray,
    q0: np.ndarray,
    psi0: np.ndarray,
    kp: np.ndarray,
    ks: np.ndarray,
) -> np.ndarray:
    """The joints' elastic energy ``1/2 K_P (q - q0)^2 + 1/2 K_S (psi - psi0)^2`` [J]."""
    kin = kinematics(robot, points)
    dq = _angle_difference(kin.q, q0)
    dpsi = _angle_difference(kin.psi, psi0)
    return 0.5 * np.sum(kp * dq**2, axis=-1) + 0.5 * np.sum(ks * dpsi**2, axis=-1)


@pytest.mark.parametrize("seed", range(2))
@pytest.mark.parametrize("modes", MODES)
@pytest.mark.parametrize("location", LOCATIONS)
def test_stiffness_against_the_finite_difference_hessian_of_the_joint_energy(
    location: str, modes: tuple[int, int], seed: int
) -> None:
    """Eq. 37 for the five-bar, ``J^T K_P J + J_psi^T K_S J_psi`` (2 x 2, N/m), equals the
    Hessian of the joints' energy by central differences at the unloaded pose (where the energy's
    gradient vanishes, so the Hessian has no second-order terms of the kinematics)."""
    rng = np.random.default_rng(100 + seed)
    robot, points = random_five_bar(rng, location, modes, 10)
    kin = kinematics(robot, points)
    kp = rng.uniform(5.0, 50.0, 2)  # N m/rad
    ks = rng.uniform(0.1, 2.0, robot.spring_count)
    k_flex = stiffness_with_flexures(kin.j, kin.j_psi @ np.linalg.inv(kin.j), kp, ks)
    h = 1e-5 * robot.size()
    hessian = np.empty((len(points), 2, 2))
    for a in range(2):
        for b in range(2):
            da, db = np.eye(2)[a] * h, np.eye(2)[b] * h
            corners = [
                _energy(robot, points + sa * da + sb * db, kin.q, kin.psi, kp, ks)
                for sa, sb in ((1, 1), (1, -1), (-1, 1), (-1, -1))
            ]
            hessian[:, a, b] = (corners[0] - corners[1] - corners[2] + corners[3]) / (4 * h * h)
    scale = np.max(np.abs(k_flex), axis=(-1, -2), keepdims=True)
    assert np.allclose(k_flex, np.swapaxes(k_flex, -1, -2))
    assert np.max(np.abs(k_flex - hessian) / scale) < 1e-5


@pytest.mark.parametrize("modes", MODES)
@pytest.mark.parametrize("location", LOCATIONS)
def test_statics_against_the_finite_difference_gradient_of_the_joint_work(
    location: str, modes: tuple[int, int]
) -> None:
    """The actuator torques of Eq. 20 hold the end effector in equilibrium by virtual work:
    with every joint effort fixed, ``w . dx + tau_a . dq + tau_s . dpsi = 0`` for every small
    ``dx``, i.e. ``w + grad_x(tau_a . q + tau_s . psi) = 0`` by central differences."""
    rng = np.random.default_rng(7)
    robot, points = random_five_bar(rng, location, modes, 12)
    kin = kinematics(robot, points)
    tau_s = rng.uniform(-0.5, 0.5, (len(points), robot.spring_count))  # N m
    wrench = rng.uniform(-5.0, 5.0, (len(points), 2))  # N
    j_psi_q = kin.j_psi @ np.linalg.inv(kin.j)
    tau_a = actuator_forces(kin.j, j_psi_q, tau_s, wrench)
    assert tau_a.shape == (len(points), 2)
    assert np.max(np.abs(equilibrium_residual(kin.j, j_psi_q, tau_s, tau_a, wrench))) < 1e-9
    h = 1e-7 * robot.size()
    gradient = np.empty((len(points), 2))
    for k in range(2):
        step = np.eye(2)[k] * h
        plus, minus = kinematics(robot, points + step), kinematics(robot, points - step)
        work = np.sum(tau_a * _angle_difference(plus.q, minus.q), axis=-1) + np.sum(
            tau_s * _angle_difference(plus.psi, minus.psi), axis=-1
        )
        gradient[:, k] = work / (2 * h)
    scale = np.max(np.abs(wrench))
    assert np.max(np.abs(wrench + gradient)) / scale < 1e-6


def test_a_five_bar_has_two_legs() -> None:
    """The robot's leg count comes from the architecture: two halves, not three legs."""
    leg = FiveBarLeg(base_x=0.0, base_y=0.0, proximal=0.1, distal=0.1)
    with pytest.raises(ValueError, match="2-RRR robot has 2 legs, got 3"):
        Robot(FIVE_BAR, (leg, leg, leg), "elbow")
    assert Robot(FIVE_BAR, (leg, leg), "distal").spring_count == 1
    assert FIVE_BAR.dof == 2 and not FIVE_BAR.oriented
