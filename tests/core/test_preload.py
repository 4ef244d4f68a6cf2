"""The paper's algorithm: Table 2 in both psi modes, the KKT points, Eq. 20 residuals."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.core.integration import integrate_spring_angles
from preloadcli.core.preload import kkt_requirements, paper_preload, stationary_points
from preloadcli.core.robot import kinematics, unwrap_along_path
from preloadcli.core.statics import (
    actuator_forces,
    equilibrium_residual,
    spring_torques,
    worst_case_margins,
)
from preloadcli.core.wrench import WrenchSet
from tests.conftest import PAPER_ROBOT, circle_poses, random_robot_and_poses, spring_joints

#: Table 2 of the paper: preloads of springs 1-3 for the 10 mm circle of Sec. 6.2.1 [N m],
#: printed to 4 decimals.
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])
#: Sec. 6.2.1 assumptions: K_S = 1 N m/rad, epsilon = 1 N, m = 3.
STIFFNESS = np.ones(3)
EPSILON = 1.0
BOUND = np.sqrt(3.0)


def _model(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    kin = kinematics(PAPER_ROBOT, poses)
    j = kin.j
    return unwrap_along_path(kin.psi), j, spring_joints(kin)


def test_table_2_exact_kinematics() -> None:
    """Table 2 with exact kinematics: each preload within 0.012 N m above the printed value.

    conventions.md ("How close"): exact kinematics lands about 1 % high, never below.
    """
    psi, j, j_psi_q = _model(circle_poses(0.01, 360))
    kkt = kkt_requirements(j, j_psi_q, STIFFNESS, EPSILON, BOUND)
    preloads = paper_preload(kkt.dzeta, psi, psi[0], STIFFNESS).preloads
    assert np.all(preloads >= TABLE_2)
    assert np.all(preloads - TABLE_2 <= 0.012)


def test_table_2_integrated_psi_24_euler_steps() -> None:
    """Table 2 with psi by forward Euler of Eq. 9 in 24 steps around the circle: within 6e-4."""
    poses = circle_poses(0.01, 24)
    psi_start = kinematics(PAPER_ROBOT, poses[:1]).psi[0]
    kin = integrate_spring_angles(PAPER_ROBOT, poses, psi_start)
    j = kin.j
    kkt = kkt_requirements(j, spring_joints(kin), STIFFNESS, EPSILON, BOUND)
    preloads = paper_preload(kkt.dzeta, kin.psi, kin.psi[0], STIFFNESS).preloads
    np.testing.assert_allclose(preloads, TABLE_2, rtol=0, atol=6e-4)


def test_integration_converges_to_exact_kinematics() -> None:
    """Independent check of the integrator: fine steps approach the exact spring angles."""
    poses = circle_poses(0.01, 2000)
    exact = unwrap_along_path(kinematics(PAPER_ROBOT, poses).psi)
    kin = integrate_spring_angles(PAPER_ROBOT, poses, exact[0])
    assert np.max(np.abs(kin.psi - exact)) < 2e-4


def _energy(b: np.ndarray, a: np.ndarray, w: np.ndarray) -> np.ndarray:
    dzeta = a + w @ b.T
    return 0.5 * np.sum(dzeta * STIFFNESS * dzeta, axis=-1)


def test_kkt_points_are_stationary_and_include_the_extremes(rng: np.random.Generator) -> None:
    """Second method: dense sampling of the sphere ||w||^2 = m.

    The selected point is stationary (tangential gradient ~0) and on the sphere; the set of
    stationary points contains the global minimum and maximum of F that dense sampling finds;
    the selected point's total requirement does not exceed the exact maximum of the (linear)
    total over the sphere.
    """
    _, j, j_psi_q = _model(circle_poses(0.01, 12))
    kkt = kkt_requirements(j, j_psi_q, STIFFNESS, EPSILON, BOUND)
    points = stationary_points(j, j_psi_q, STIFFNESS, EPSILON, BOUND)
    np.testing.assert_allclose(np.linalg.norm(kkt.wrench, axis=-1), BOUND, rtol=1e-9)
    # dzeta = a + B w (Eq. 22) for the same poses, built independently with inverses.
    jpsi_inv_t = np.linalg.inv(np.swapaxes(j_psi_q, -1, -2))
    j_inv_t = np.linalg.inv(np.swapaxes(j, -1, -2))
    a = jpsi_inv_t @ np.full(3, EPSILON) / STIFFNESS
    b = -(jpsi_inv_t @ j_inv_t) / STIFFNESS[:, None]
    np.testing.assert_allclose(kkt.dzeta, a + np.einsum("nij,nj->ni", b, kkt.wrench), atol=1e-9)
    samples = rng.normal(size=(400_000, 3))
    sphere = BOUND * samples / np.linalg.norm(samples, axis=-1, keepdims=True)
    for n in range(len(j)):
        grad = b[n].T @ (STIFFNESS * (a[n] + b[n] @ kkt.wrench[n]))
        tangential = grad - (grad @ kkt.wrench[n]) * kkt.wrench[n] / BOUND**2
        assert np.linalg.norm(tangential) <= 1e-8 * (1 + np.linalg.norm(grad))
        sampled = _energy(b[n], a[n], sphere)
        found = _energy(b[n], a[n], points.wrench[n][points.valid[n]])
        spread = sampled.max() - sampled.min()
        assert found.min() <= sampled.min() + 1e-9 * spread
        assert found.max() >= sampled.max() - 1e-9 * spread
        assert abs(found.min() - sampled.min()) < 1e-3 * spread  # sampling is dense enough
        exact_total_max = np.sum(a[n]) + BOUND * np.linalg.norm(b[n].sum(axis=0))
        assert np.sum(kkt.dzeta[n]) <= exact_total_max + 1e-12


def test_kkt_point_near_pure_moment_on_the_paper_circle() -> None:
    """conventions.md: the paper's point lies near the pure moment w' = +sqrt(m) z."""
    _, j, j_psi_q = _model(circle_poses(0.01, 36))
    kkt = kkt_requirements(j, j_psi_q, STIFFNESS, EPSILON, BOUND)
    direction = kkt.wrench / BOUND
    assert np.all(direction[:, 2] > 0.99)


def test_zero_wrench_bound_requirement_is_the_threshold_alone() -> None:
    """m = 0: only tau_p = -epsilon remains, dzeta = K_S^-1 J_psi_q^-T epsilon 1."""
    _, j, j_psi_q = _model(circle_poses(0.01, 8))
    kkt = kkt_requirements(j, j_psi_q, STIFFNESS, EPSILON, 0.0)
    expected = np.linalg.solve(np.swapaxes(j_psi_q, -1, -2), np.full((8, 3, 1), EPSILON))[..., 0]
    np.testing.assert_allclose(kkt.dzeta, expected, rtol=1e-12)


def test_zero_epsilon_uses_the_hard_case() -> None:
    """epsilon = 0 makes a = 0: every stationary point is an eigenvector (the hard case)."""
    _, j, j_psi_q = _model(circle_poses(0.01, 8))
    kkt = kkt_requirements(j, j_psi_q, STIFFNESS, 0.0, BOUND)
    assert np.all(np.isfinite(kkt.dzeta))
    np.testing.assert_allclose(np.linalg.norm(kkt.wrench, axis=-1), BOUND, rtol=1e-9)


def test_kkt_batched_equals_pose_by_pose(rng: np.random.Generator) -> None:
    geometry, poses = random_robot_and_poses(rng, 25)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    j_psi_q = spring_joints(kin)
    stiffness = np.array([0.5, 1.0, 2.0])
    batch = kkt_requirements(j, j_psi_q, stiffness, 0.7, 2.0)
    for n in range(len(poses)):  # reference: one pose at a time
        single = kkt_requirements(j[n : n + 1], j_psi_q[n : n + 1], stiffness, 0.7, 2.0)
        np.testing.assert_allclose(single.dzeta[0], batch.dzeta[n], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_eq_20_residual_is_zero_at_computed_forces(seed: int) -> None:
    geometry, poses = random_robot_and_poses(np.random.default_rng(seed), 50)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    j_psi_q = spring_joints(kin)
    rng = np.random.default_rng(seed + 100)
    tau_s = spring_torques(rng.uniform(0.5, 2, 3), rng.uniform(0, 1, 3), kin.psi, kin.psi[0])
    wrench = rng.normal(size=(50, 3))
    tau_p = actuator_forces(j, j_psi_q, tau_s, wrench)
    residual = equilibrium_residual(j, j_psi_q, tau_s, tau_p, wrench)
    assert np.max(np.abs(residual)) < 1e-10 * (1 + np.max(np.abs(tau_p)))


def test_worst_case_equals_minimum_over_sampled_wrenches(rng: np.random.Generator) -> None:
    """Closed form against Monte Carlo: never beaten, and approached within 1 %."""
    geometry, poses = random_robot_and_poses(rng, 10)
    kin = kinematics(geometry.robot, poses)
    j = kin.j
    j_psi_q = spring_joints(kin)
    tau_s = spring_torques(np.ones(3), np.full(3, 0.8), kin.psi, kin.psi[0])
    ball = WrenchSet.norm_ball(BOUND)
    worst = worst_case_margins(j, j_psi_q, tau_s, ball).worst_force
    samples = rng.normal(size=(20_000, 3))
    wrenches = BOUND * samples / np.linalg.norm(samples, axis=-1, keepdims=True)
    for n in range(len(poses)):
        forces = actuator_forces(
            np.broadcast_to(j[n], (len(wrenches), 3, 3)),
            np.broadcast_to(j_psi_q[n], (len(wrenches), 3, 3)),
            np.broadcast_to(tau_s[n], (len(wrenches), 3)),
            wrenches,
        )
        lowest = forces.min(axis=0)
        assert np.all(lowest >= worst[n] - 1e-9)
        spread = (
            np.abs(worst[n])
            + np.linalg.norm(
                worst_case_margins(j[n : n + 1], j_psi_q[n : n + 1], tau_s[n : n + 1], ball).rows[
                    0
                ],
                axis=-1,
            )
            * BOUND
        )
        assert np.all(lowest - worst[n] <= 0.01 * spread)


def test_count_distinct_stationary_points_merges_duplicates() -> None:
    from preloadcli.core.preload import _count_distinct

    w = np.array([[[1.0, 0, 0], [1.0 + 1e-12, 0, 0], [0, 1.0, 0], [0, 0, 0]]])
    assert _count_distinct(w, np.array([[True, True, True, False]]))[0] == 2
    assert _count_distinct(w, np.array([[False, False, False, False]]))[0] == 0
