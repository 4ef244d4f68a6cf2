"""The robust design (the exact LP/QP of backlash-free operation) of a five-bar, at the solver
level: its preloads keep every motor torque above ``-epsilon`` under the worst force of the set
at every pose of the task, checked by the kernel's closed form and by a denser path and random
forces (Monte Carlo), and an infeasible task is refused."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.architecture import Robot
from preloadcli.core.architectures import FIVE_BAR, FiveBarLeg
from preloadcli.core.kernel import check_kernel
from preloadcli.core.robot import kinematics, unwrap_along_path
from preloadcli.core.statics import actuator_forces, spring_torques, wrench_rows
from preloadcli.core.wrench import WrenchSet
from preloadcli.solvers.robust import InfeasibleProblem, build_problem, solve_problem

EPSILON = 0.02  # N m


def _robot(location: str, modes: tuple[int, int] = (1, -1)) -> Robot:
    """Motors 100 mm apart, links 80 and 110 mm; ``(1, -1)``: both elbows out."""
    legs = (
        FiveBarLeg(base_x=-0.05, base_y=0.0, proximal=0.08, distal=0.11, working_mode=modes[0]),
        FiveBarLeg(base_x=0.05, base_y=0.0, proximal=0.08, distal=0.11, working_mode=modes[1]),
    )
    return Robot(FIVE_BAR, legs, location)


def _circle(count: int) -> np.ndarray:
    t = np.linspace(0.0, 2 * np.pi, count)
    return np.column_stack([0.015 * np.cos(t), 0.13 + 0.015 * np.sin(t)])


def _design(robot: Robot, points: np.ndarray, wrench_set: WrenchSet, stiffness: np.ndarray):
    kin = kinematics(robot, points)
    psi = unwrap_along_path(kin.psi)
    j_psi_q = kin.j_psi @ np.linalg.inv(kin.j)
    support = wrench_set.support(wrench_rows(kin.j))
    problem = build_problem(j_psi_q, psi, psi[0], stiffness, support, EPSILON)
    return solve_problem(problem, "energy"), psi[0]


@pytest.mark.parametrize(
    ("location", "modes"),
    [("elbow", (1, -1)), ("elbow", (1, 1)), ("distal", (1, 1))],
)
def test_the_robust_design_keeps_every_motor_above_minus_epsilon(
    location: str, modes: tuple[int, int]
) -> None:
    """Both elbows out with a spring at each elbow, and both elbows to the left, where one
    distal spring loads both motors the same way (``J^-T J_psi^T``'s column of one sign)."""
    robot = _robot(location, modes)
    stiffness = np.full(robot.spring_count, 0.5)
    ball = WrenchSet.norm_ball(2.0, dimension=2)  # |f| <= 2 N
    solution, psi_home = _design(robot, _circle(180), ball, stiffness)
    assert solution.preloads.shape == (robot.spring_count,)
    dense = _circle(1801)  # ten times denser than the design's poses
    out = check_kernel(
        robot,
        dense,
        dense[0],
        psi_home,
        stiffness,
        solution.preloads,
        ball,
        np.zeros((0, 2)),
        threshold=EPSILON,
        ordered=True,
    )
    assert out.worst_force.shape == (1801, 2)
    assert np.min(out.worst_force) >= -EPSILON - 1e-4  # between samples: within 0.1 mN m
    assert np.min(out.worst_force) < -EPSILON + 1e-3  # and it binds: not a needlessly big preload
    # Monte Carlo: random forces in the ball never push a motor below the closed form
    rng = np.random.default_rng(3)
    kin = kinematics(robot, dense)
    tau_s = spring_torques(stiffness, solution.preloads, unwrap_along_path(kin.psi), psi_home)
    j_psi_q = kin.j_psi @ np.linalg.inv(kin.j)
    for force in ball.boundary(50, rng):
        forces = actuator_forces(kin.j, j_psi_q, tau_s, force)
        assert np.all(forces >= out.worst_force - 1e-9)


def test_a_distal_spring_of_an_elbows_out_five_bar_cannot_press_both_motors_forwards() -> None:
    """One spring between the distal links loads the motors through one column of
    ``J^-T J_psi^T``; with both elbows out its entries have opposite signs along the whole
    circle (about +1 and -1), so whatever its preload one motor is pulled backwards: under a
    2 N force set both cannot stay above ``-epsilon``, and the LP proves it infeasible."""
    robot = _robot("distal", (1, -1))
    kin = kinematics(robot, _circle(90))
    column = (kin.j_psi @ np.linalg.inv(kin.j))[:, 0, :]
    assert np.all(column[:, 0] > 0.5) and np.all(column[:, 1] < -0.5)
    with pytest.raises(InfeasibleProblem):
        _design(robot, _circle(90), WrenchSet.norm_ball(2.0, dimension=2), np.array([0.5]))
