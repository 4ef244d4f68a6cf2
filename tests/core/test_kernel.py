"""The fused check kernel equals the reference functions (issue 8: to 1e-9 relative)."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core import compiled_kernel
from preloadcli.core.architecture import Robot
from preloadcli.core.kernel import check_kernel
from preloadcli.core.robot import kinematics, unwrap_along_path, wrap_near
from preloadcli.core.statics import largest_scale, spring_torques, worst_case_margins
from preloadcli.core.wrench import WrenchSet
from tests.conftest import (
    PAPER_ROBOT,
    SPRING_PLACES,
    circle_poses,
    random_general_robot,
    random_robot_and_poses,
    spring_joints,
)

THRESHOLD = 1.0 + 1e-9


@pytest.fixture(autouse=True)
def _numpy_kernel(monkeypatch: pytest.MonkeyPatch) -> None:
    """These small tasks run the numpy kernel (the reference) even where an earlier test has
    loaded the compiled one (tests/core/test_compiled_kernel.py compares the two)."""
    monkeypatch.setattr(compiled_kernel, "_LOADED", {})


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def _reference(
    robot: Robot,
    poses: np.ndarray,
    psi: np.ndarray,
    home: np.ndarray,
    stiffness: np.ndarray,
    preloads: np.ndarray,
    wrench_set: WrenchSet,
) -> dict:
    """The same quantities from the separate reference functions."""
    kin = kinematics(robot, poses)
    j = kin.j
    tau_s = spring_torques(stiffness, preloads, psi, home)
    margins = worst_case_margins(j, spring_joints(kin), tau_s, wrench_set)
    return {"tau": tau_s, "margins": margins}


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("chunk", [5, 8192])
def test_kernel_equals_reference_on_random_workspaces(seed: int, chunk: int) -> None:
    rng = np.random.default_rng(seed)
    geometry, poses = random_robot_and_poses(rng, 200)
    home_pose = poses[0]
    home = kinematics(geometry.robot, poses[:1]).psi[0]
    stiffness = rng.uniform(0.2, 3.0, 3)
    preloads = rng.uniform(-1.0, 2.0, 3)
    ball = WrenchSet.norm_ball(rng.uniform(0.1, 3.0), offset=rng.normal(size=3) * 0.2)
    cases = rng.normal(size=(2, 3))
    out = check_kernel(
        geometry.robot,
        poses,
        home_pose,
        home,
        stiffness,
        preloads,
        ball,
        cases,
        threshold=THRESHOLD,
        ordered=False,
        chunk=chunk,
    )
    psi = wrap_near(kinematics(geometry.robot, poses).psi, home)
    ref = _reference(geometry.robot, poses, psi, home, stiffness, preloads, ball)
    margins = ref["margins"]
    assert _relative(out.worst_force, margins.worst_force) < 1e-9
    np.testing.assert_allclose(out.spring_torque_min, ref["tau"].min(axis=0), atol=1e-12)
    np.testing.assert_allclose(out.spring_torque_max, ref["tau"].max(axis=0), atol=1e-12)
    numerator = THRESHOLD - margins.spring_share - margins.rows @ ball.offset
    expected = largest_scale(numerator, ball.unit_support(margins.rows))
    assert (out.set_scale is None) == (expected is None)
    if expected is not None:
        assert out.set_scale == pytest.approx(expected, rel=1e-9)
    for k, wrench in enumerate(cases):
        along = margins.rows @ wrench
        assert _relative(out.case_forces[k], -along - margins.spring_share) < 1e-9
        expected_case = largest_scale(THRESHOLD - margins.spring_share, along)
        assert (out.case_scales[k] is None) == (expected_case is None)
        if expected_case is not None:
            assert out.case_scales[k] == pytest.approx(expected_case, rel=1e-9)
    assert out.first_unreachable == -1 and out.first_singular == -1


@pytest.mark.parametrize(
    "kind,parameters",
    [
        ("force_moment", [2.0, 0.5]),
        ("box", [1.0, 2.0, 0.3]),
        ("ellipsoid", [1.5, 0.5, 0.4]),
    ],
)
def test_kernel_equals_reference_for_every_wrench_set(kind: str, parameters: list) -> None:
    rng = np.random.default_rng(11)
    geometry, poses = random_robot_and_poses(rng, 100)
    home = kinematics(geometry.robot, poses[:1]).psi[0]
    wrench_set = WrenchSet(kind, np.array(parameters), np.array([0.3, -0.2, 0.05]))
    out = check_kernel(
        geometry.robot,
        poses,
        poses[0],
        home,
        np.ones(3),
        np.ones(3),
        wrench_set,
        np.zeros((0, 3)),
        threshold=THRESHOLD,
        ordered=False,
    )
    psi = wrap_near(kinematics(geometry.robot, poses).psi, home)
    ref = _reference(geometry.robot, poses, psi, home, np.ones(3), np.ones(3), wrench_set)
    assert _relative(out.worst_force, ref["margins"].worst_force) < 1e-9


def test_kernel_unwraps_a_path_across_chunks() -> None:
    """A path's spring angles are continuous whatever the chunking (torques compared)."""
    poses = circle_poses(0.01, 97)
    poses[:, 2] = np.linspace(0.0, 0.6, 97)  # rotating, so the relative angles drift
    home = kinematics(PAPER_ROBOT, poses[:1]).psi[0]
    ball = WrenchSet.norm_ball(1.0)
    args = (PAPER_ROBOT, poses, poses[0], home, np.ones(3), np.ones(3), ball, np.zeros((0, 3)))
    whole = check_kernel(*args, threshold=THRESHOLD, ordered=True)
    pieces = check_kernel(*args, threshold=THRESHOLD, ordered=True, chunk=7)
    psi = unwrap_along_path(kinematics(PAPER_ROBOT, poses).psi)
    ref = _reference(PAPER_ROBOT, poses, psi, home, np.ones(3), np.ones(3), ball)
    assert _relative(whole.worst_force, ref["margins"].worst_force) < 1e-9
    assert _relative(pieces.worst_force, ref["margins"].worst_force) < 1e-9


def test_kernel_reports_unreachable_out_of_stroke_and_singular_poses() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [0.005, 0.0, 0.0], [0.04, 0.0, 0.0]])
    home = kinematics(PAPER_ROBOT, poses[:1]).psi[0]
    out = check_kernel(
        PAPER_ROBOT,
        poses,
        poses[0],
        home,
        np.ones(3),
        np.ones(3),
        WrenchSet.norm_ball(1.0),
        np.zeros((0, 3)),
        threshold=THRESHOLD,
        ordered=False,
        strokes=((-0.0459, 0.1),) * 3,
        condition_limit=1e6,
    )
    assert out.first_unreachable == 2
    assert out.first_singular == 2  # the unreachable pose has no finite Jacobian
    assert out.first_out_of_stroke[0] == 1  # a slider at about -46 mm or beyond


@pytest.mark.parametrize("ordered", [False, True])
def test_kernel_reports_progress_to_the_last_pose(ordered: bool) -> None:
    poses = circle_poses(0.01, 50)
    home = kinematics(PAPER_ROBOT, poses[:1]).psi[0]
    calls: list[tuple[int, int]] = []
    check_kernel(
        PAPER_ROBOT,
        poses,
        poses[0],
        home,
        np.ones(3),
        np.ones(3),
        WrenchSet.norm_ball(1.0),
        np.zeros((0, 3)),
        threshold=THRESHOLD,
        ordered=ordered,
        chunk=8,
        progress=lambda done, total: calls.append((done, total)),
    )
    assert len(calls) == 7 and calls[-1] == (50, 50)
    assert [done for done, _ in calls] == sorted(done for done, _ in calls)


@pytest.mark.parametrize(("architecture", "location"), SPRING_PLACES)
@pytest.mark.parametrize("ordered", [False, True])
def test_kernel_equals_reference_for_every_architecture(
    architecture: str, location: str, ordered: bool
) -> None:
    """Issue 13: the fused kernel and the reference functions come from one leg definition,
    and agree for general robots of every architecture and spring location."""
    rng = np.random.default_rng(5)
    robot, poses = random_general_robot(rng, architecture, 150, location)
    if ordered:  # a path: sort the poses into a continuous-ish order
        poses = poses[np.argsort(poses[:, 0])]
    home = kinematics(robot, poses[:1]).psi[0]
    springs, dof = robot.spring_count, robot.dof
    stiffness = rng.uniform(0.2, 3.0, springs)
    preloads = rng.uniform(-1.0, 2.0, springs)
    offset = rng.normal(size=dof) * 0.2
    ball = WrenchSet.norm_ball(rng.uniform(0.1, 3.0), offset=offset, dimension=dof)
    out = check_kernel(
        robot,
        poses,
        poses[0],
        home,
        stiffness,
        preloads,
        ball,
        np.zeros((0, dof)),
        threshold=THRESHOLD,
        ordered=ordered,
        chunk=40,
    )
    psi = kinematics(robot, poses).psi
    psi = unwrap_along_path(psi) if ordered else wrap_near(psi, home)
    psi = psi + 2 * np.pi * np.round((home - psi[0]) / (2 * np.pi))
    ref = _reference(robot, poses, psi, home, stiffness, preloads, ball)
    assert _relative(out.worst_force, ref["margins"].worst_force) < 1e-9
    np.testing.assert_allclose(out.det, np.linalg.det(kinematics(robot, poses).j), rtol=1e-9)
