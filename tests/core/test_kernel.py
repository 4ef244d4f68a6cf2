"""The fused check kernel equals the reference functions (issue 8: to 1e-9 relative)."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.jacobians import jacobian, spring_jacobian
from preloadcli.core.kernel import check_kernel
from preloadcli.core.robot import inverse_kinematics, unwrap_along_path, wrap_near
from preloadcli.core.statics import spring_torques, worst_case_margins
from preloadcli.core.wrench import WrenchSet
from tests.conftest import PAPER_GEOMETRY, circle_poses, random_robot_and_poses


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("chunk", [5, 65_536])
def test_kernel_equals_reference_on_random_workspaces(seed: int, chunk: int) -> None:
    rng = np.random.default_rng(seed)
    geometry, poses = random_robot_and_poses(rng, 200)
    home = inverse_kinematics(geometry, poses[:1]).psi[0]
    stiffness = rng.uniform(0.2, 3.0, 3)
    preloads = rng.uniform(-1.0, 2.0, 3)
    ball = WrenchSet.norm_ball(rng.uniform(0.1, 3.0), offset=rng.normal(size=3) * 0.2)
    cases = rng.normal(size=(2, 3))
    out = check_kernel(
        geometry, poses, home, stiffness, preloads, ball, cases, ordered=False, chunk=chunk
    )
    kin = inverse_kinematics(geometry, poses)  # the reference, one function at a time
    psi = wrap_near(kin.psi, home)
    j = jacobian(kin)
    j_psi_q = spring_jacobian(kin, j)
    tau_s = spring_torques(stiffness, preloads, psi, home)
    margins = worst_case_margins(j, j_psi_q, tau_s, ball)
    assert _relative(out.q, kin.q) < 1e-9
    assert _relative(out.psi, psi) < 1e-9
    assert _relative(out.spring_share, margins.spring_share) < 1e-9
    assert _relative(out.worst_force, margins.worst_force) < 1e-9
    for k, wrench in enumerate(cases):
        reference = -(margins.rows @ wrench) - margins.spring_share
        assert _relative(out.case_forces[k], reference) < 1e-9


def test_kernel_unwraps_a_path_across_chunks() -> None:
    """A circle around a point where psi crosses +-pi: continuous whatever the chunking."""
    poses = circle_poses(0.01, 97)
    home = inverse_kinematics(PAPER_GEOMETRY, poses[:1]).psi[0] + 2 * np.pi  # another branch
    ball = WrenchSet.norm_ball(1.0)
    whole = check_kernel(
        PAPER_GEOMETRY, poses, home, np.ones(3), np.ones(3), ball, np.zeros((0, 3)), ordered=True
    )
    pieces = check_kernel(
        PAPER_GEOMETRY,
        poses,
        home,
        np.ones(3),
        np.ones(3),
        ball,
        np.zeros((0, 3)),
        ordered=True,
        chunk=7,
    )
    reference = unwrap_along_path(inverse_kinematics(PAPER_GEOMETRY, poses).psi) + 2 * np.pi
    np.testing.assert_allclose(whole.psi, reference, atol=1e-12)
    np.testing.assert_allclose(pieces.psi, reference, atol=1e-12)


def test_kernel_marks_unreachable_and_singular_poses() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [0.04, 0.0, 0.0]])
    out = check_kernel(
        PAPER_GEOMETRY,
        poses,
        np.zeros(3),
        np.ones(3),
        np.ones(3),
        WrenchSet.norm_ball(1.0),
        np.zeros((0, 3)),
        ordered=False,
    )
    assert np.all(np.isfinite(out.q[0])) and np.isnan(out.q[1]).any()
    assert np.isfinite(out.condition[0]) and out.condition[1] == np.inf
