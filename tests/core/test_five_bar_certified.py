"""The certifier and the certified design on the five-bar (issue 22 item 8: "its robust design
certified"), at the core level: the sampled optimum is refuted between its samples with a real
counterexample, the certified design is proven (from its own cover and from scratch), and its
certified lower bounds hold under a dense check and under manufacturing tolerances."""

from __future__ import annotations

import math

import numpy as np
import pytest

from preloadcli.core.architecture import Robot
from preloadcli.core.certifier import certify
from preloadcli.core.certifier_problem import Budget, Problem, Tolerances
from preloadcli.core.kernel import check_kernel
from preloadcli.core.pieces import Pieces
from preloadcli.core.robot import kinematics, unwrap_along_path
from preloadcli.core.statics import wrench_rows
from preloadcli.core.wrench import WrenchSet
from preloadcli.solvers.certified import certified_design
from preloadcli.solvers.robust import build_problem, solve_problem
from preloadcli.vocabulary import CertificateStatus
from tests.solvers.test_five_bar_robust import EPSILON, _circle, _robot

CENTRE, RADIUS = (0.0, 0.13), 0.015
BALL = WrenchSet.norm_ball(2.0, dimension=2)
#: the places a single distal spring can press both motors forwards (both elbows to the left)
LAYOUTS = [("elbow", (1, -1)), ("distal", (1, 1))]


def _problem(robot: Robot, tolerances: Tolerances | None = None) -> Problem:
    s = robot.spring_count
    table = np.array([[*CENTRE, RADIUS, 0.0, 2 * math.pi, 0.0]])  # the circle from angle 0
    return Problem(
        robot,
        tolerances or Tolerances(stiffness=(0.0,) * s, assembly_angle=(0.0,) * s),
        np.array([CENTRE[0] + RADIUS, CENTRE[1], 0.0]),  # the home pose (theta 0: none)
        np.full(s, 0.5),
        BALL,
        np.zeros((0, 2)),
        -EPSILON,
        [Pieces("arc", table, (0.0, 0.0), (360,))],
        True,
        strokes=(None, None),
    )


def _sampled_optimum(robot: Robot, count: int) -> tuple[np.ndarray, np.ndarray]:
    points = _circle(count)
    kin = kinematics(robot, points)
    psi = unwrap_along_path(kin.psi)
    j_psi_q = kin.j_psi @ np.linalg.inv(kin.j)
    support = BALL.support(wrench_rows(kin.j))
    stiffness = np.full(robot.spring_count, 0.5)
    problem = build_problem(j_psi_q, psi, psi[0], stiffness, support, EPSILON)
    return solve_problem(problem, "energy").preloads, psi[0]


def _dense_minimum(robot: Robot, preloads: np.ndarray, psi_home: np.ndarray) -> np.ndarray:
    dense = _circle(20001)
    out = check_kernel(
        robot,
        dense,
        dense[0],
        psi_home,
        np.full(robot.spring_count, 0.5),
        preloads,
        BALL,
        np.zeros((0, 2)),
        threshold=EPSILON,
        ordered=True,
    )
    return np.min(out.worst_force, axis=0)


REFERENCES = [np.zeros((1, 2))]  # each leg's spring angle change at the path's start (home)


@pytest.mark.parametrize(("location", "modes"), LAYOUTS)
def test_the_sampled_optimum_is_refuted_and_the_certified_design_proven(
    location: str, modes: tuple[int, int]
) -> None:
    robot = _robot(location, modes)
    problem = _problem(robot)
    k = problem.stiffness
    sampled, psi_home = _sampled_optimum(robot, 720)
    refuted = certify(problem, sampled / k, Budget(time_limit=60), REFERENCES)
    assert refuted.status == CertificateStatus.backlash
    x = refuted.counterexample
    assert x is not None and x.force < -EPSILON  # a real pose, below the threshold ...
    poses = np.array([x.pose[:2]])
    kin = kinematics(robot, poses)  # ... confirmed by the closed form at that pose
    out = check_kernel(
        robot,
        poses,
        _circle(2)[0],
        psi_home,
        k,
        sampled,
        BALL,
        np.zeros((0, 2)),
        threshold=EPSILON,
        ordered=False,
    )
    assert out.worst_force[0, x.actuator - 1] == pytest.approx(x.force, abs=1e-9)
    assert np.all(np.isfinite(kin.j))

    design = certified_design(problem, sampled, "energy", Budget(time_limit=120), REFERENCES)
    assert design.preloads.shape == (robot.spring_count,)
    for cover in (design.cover, None):
        proof = certify(
            problem, design.preloads / k, Budget(time_limit=60), REFERENCES, cover=cover
        )
        assert proof.status == CertificateStatus.certified
        assert np.all(proof.lower_bound >= -EPSILON)
        dense = _dense_minimum(robot, design.preloads, psi_home)
        assert np.all(dense >= proof.lower_bound - 1e-12)  # the bound is below every sample
    # the certified design costs little more than the sampled one
    assert np.max(np.abs(design.preloads - sampled)) < 0.05 * np.max(np.abs(sampled))


@pytest.mark.parametrize(("margin", "status"), [(0.05, "certified"), (0.0, "backlash")])
def test_link_length_tolerances_are_certified_or_refuted_soundly(
    margin: float, status: str
) -> None:
    """0.05 mm on each link's length (four parameters). With 0.05 N m added to the sampled
    optimum the design is certified over every manufactured robot, and its bound is below the
    closed form at eight corners of the tolerance box (each robot with its springs mounted at
    its own home pose); the sampled optimum itself is refuted, with a manufactured robot (its
    tolerance parameters within [-1, 1]) whose closed form confirms the counterexample."""
    robot = _robot("elbow", (1, -1))
    geometry = tuple((leg, ((name, 5e-5),)) for leg in range(2) for name in ("proximal", "distal"))
    tolerances = Tolerances(geometry=geometry, stiffness=(0.0, 0.0), assembly_angle=(0.0, 0.0))
    problem = _problem(robot, tolerances)
    sampled, _ = _sampled_optimum(robot, 720)
    preloads = sampled + margin
    proof = certify(problem, preloads / problem.stiffness, Budget(time_limit=120), REFERENCES)
    assert proof.status == CertificateStatus(status)
    if proof.status == CertificateStatus.certified:
        rng = np.random.default_rng(1)
        for corner in rng.choice([-1.0, 1.0], size=(8, 4)):
            made, _, _ = tolerances.apply(robot, tuple(corner))
            home = kinematics(made, _circle(2)[:1]).psi[0]  # mounted on the robot as made
            assert np.all(_dense_minimum(made, preloads, home) >= proof.lower_bound - 1e-12)
        return
    x = proof.counterexample
    assert x is not None and x.force < -EPSILON and np.all(np.abs(x.deltas) <= 1.0)
    made, _, _ = tolerances.apply(robot, tuple(x.deltas))
    home = kinematics(made, _circle(2)[:1]).psi[0]
    out = check_kernel(
        made,
        np.array([x.pose[:2]]),
        _circle(2)[0],
        home,
        problem.stiffness,
        preloads,
        BALL,
        np.zeros((0, 2)),
        threshold=EPSILON,
        ordered=False,
    )
    assert out.worst_force[0, x.actuator - 1] == pytest.approx(x.force, abs=1e-9)


def test_a_workspace_where_a_distal_link_passes_pi_is_bounded_like_the_sampled_check() -> None:
    """The certifier over a 8 x 8 mm square where one distal link has turned past pi from home
    and the other has not: its bound of each motor's torque is below the closed form on a dense
    grid of the square and within the bound's precision of it (a spring angle taken 2 pi off
    would move the torque by 2 pi K = 3.1 N m)."""
    from tests.core.test_five_bar import _circling_the_motors

    robot, points = _circling_the_motors()
    home = points[9]
    centre = points[383]
    half = 0.004
    table = np.array([[centre[0] - half, centre[1] - half, centre[0] + half, centre[1] + half]])
    stiffness, preloads = np.array([0.5]), np.array([0.3])
    ball = WrenchSet.norm_ball(0.1, dimension=2)
    problem = Problem(
        robot,
        Tolerances(stiffness=(0.0,), assembly_angle=(0.0,)),
        np.array([home[0], home[1], 0.0]),
        stiffness,
        ball,
        np.zeros((0, 2)),
        -10.0,  # far below: the proof is certain, its bound is what is tested
        [Pieces("rectangle", table, (0.0, 0.0), (4, 4))],
        False,
        strokes=(None, None),
    )
    proof = certify(problem, preloads / stiffness, Budget(time_limit=60, precision=0.002))
    assert proof.status == CertificateStatus.certified
    u = np.linspace(-half, half, 81)
    grid = np.stack(np.meshgrid(centre[0] + u, centre[1] + u), -1).reshape(-1, 2)
    psi_home = kinematics(robot, home[None]).psi[0]
    out = check_kernel(
        robot,
        grid,
        home,
        psi_home,
        stiffness,
        preloads,
        ball,
        np.zeros((0, 2)),
        threshold=0.02,
        ordered=False,
    )
    dense = np.min(out.worst_force, axis=0)
    assert np.all(proof.lower_bound <= dense)
    assert np.all(dense - proof.lower_bound < 0.01)
