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


def _circling_the_motors() -> tuple[Robot, np.ndarray]:
    """Motors 20 mm apart, the end effector on a 120 mm circle around them: along it each
    distal link turns a whole turn, so one passes pi from home while the other does not."""
    legs = (
        FiveBarLeg(base_x=-0.01, base_y=0.0, proximal=0.1, distal=0.1, working_mode=1),
        FiveBarLeg(base_x=0.01, base_y=0.0, proximal=0.1, distal=0.1, working_mode=-1),
    )
    t = np.linspace(0, 2 * np.pi, 721)[:-1]
    return Robot(FIVE_BAR, legs, "distal"), np.column_stack([0.12 * np.cos(t), 0.12 * np.sin(t)])


@pytest.mark.parametrize("home_index", [9, 200, 350, 700])
def test_a_distal_spring_stays_continuous_where_one_distal_link_passes_pi(home_index: int) -> None:
    """The spring between the distal links turns little while each link turns by more than
    pi from home: the kernel (workspace and path) and the certifier's angle changes take the
    spring's own change within pi, equal to the reference's (psi from the kinematics, wrapped
    near home), not 2 pi off where one link has passed pi and the other has not."""
    from preloadcli.core.effort import angle_changes, model_at
    from preloadcli.core.kernel import check_kernel
    from preloadcli.core.robot import wrap_near
    from preloadcli.core.statics import spring_torques, worst_case_margins
    from preloadcli.core.wrench import WrenchSet

    robot, points = _circling_the_motors()
    kin = kinematics(robot, points)
    assert np.ptp(kin.psi) < 0.5  # the spring turns little ...
    link = np.unwrap(np.arctan2(kin.spring[:, 0, 1], kin.spring[:, 0, 0]))
    assert np.ptp(link) > 2 * np.pi - 0.1  # ... while a distal link turns a whole turn
    home, psi_home = points[home_index], kin.psi[home_index]
    stiffness, preloads = np.array([0.5]), np.array([0.3])
    ball = WrenchSet.norm_ball(0.1, dimension=2)
    psi = wrap_near(kin.psi, psi_home)
    tau = spring_torques(stiffness, preloads, psi, psi_home)
    reference = worst_case_margins(kin.j, kin.j_psi @ np.linalg.inv(kin.j), tau, ball)
    for ordered, poses in ((False, points), (True, points[383:420])):
        out = check_kernel(
            robot,
            poses,
            home,
            psi_home,
            stiffness,
            preloads,
            ball,
            np.zeros((0, 2)),
            threshold=0.02,
            ordered=ordered,
            chunk=64,
        )
        expected = (
            reference.worst_force[: len(points)] if not ordered else reference.worst_force[383:420]
        )
        np.testing.assert_allclose(out.worst_force, expected, atol=1e-12)
    model = model_at(np, robot, points[:, 0], points[:, 1], 0.0)
    start = model_at(np, robot, float(home[0]), float(home[1]), 0.0)
    (change,) = angle_changes(np, model.states, start.states, 0.0, None, model.spring_rows)
    np.testing.assert_allclose(change, psi[:, 0] - psi_home[0], atol=1e-12)


def test_bad_shapes_are_refused_not_reshaped() -> None:
    """Poses with an orientation column, wrenches with a moment and a leg given by position
    (whose values would fill the anchor) are refused with what is expected."""
    from preloadcli.core.kernel import check_kernel
    from preloadcli.core.wrench import WrenchSet

    robot, points = _circling_the_motors()
    with pytest.raises(ValueError, match=r"poses are \(N, 2\) \[x, y\], got \(4, 3\)"):
        kinematics(robot, np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"takes poses \(N, 2\) and wrenches \(C, 2\)"):
        check_kernel(
            robot,
            points,
            points[0],
            np.zeros(1),
            np.ones(1),
            np.ones(1),
            WrenchSet.norm_ball(1.0, dimension=2),
            np.zeros((2, 3)),
            threshold=0.0,
            ordered=False,
        )
    with pytest.raises(ValueError, match="no anchor"):
        FiveBarLeg(-0.05, 0.0, 0.08, 0.11)  # type: ignore[misc]
    box = WrenchSet("box", np.array([1.0, 2.0]))  # a force box: its offset has 2 components
    assert box.dimension == 2 and box.boundary(5, np.random.default_rng(0)).shape == (5, 2)
    with pytest.raises(ValueError, match="bounds a moment"):
        WrenchSet("force_moment", np.array([1.0, 0.1]), np.zeros(2))
