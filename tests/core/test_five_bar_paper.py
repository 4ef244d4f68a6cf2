"""The paper's method (Sec. 4, Eqs. 22-31) on a five-bar with a spring at each elbow (two
springs, two motors: ``J_psi_q`` is 2 x 2): every stationary point of the elastic energy F
(Eq. 23) on the circle ``||w'||^2 = m`` of forces, against an independent search over the
circle's angle (a dense scan of dF/dphi, each sign change refined by Brent's method)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from preloadcli.core.preload import kkt_requirements, paper_preload, stationary_points
from preloadcli.core.robot import kinematics
from tests.architectures.five_bar import random_five_bar

EPSILON = 0.02  # N m


def _dzeta(j: np.ndarray, j_psi_q: np.ndarray, k: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Eq. 22 at one pose: ``K^-1 J_psi_q^-T (epsilon 1 - J^-T w)`` (solved, not inverted), for
    wrenches ``w`` ``(..., 2)``."""
    tau = np.linalg.solve(j.T, -np.atleast_2d(w).T)  # the motors' share of the wrench, -J^-T w
    d = np.linalg.solve(j_psi_q.T, EPSILON + tau) / k[:, None]  # ... with tau_p = -epsilon
    return d.T.reshape(np.shape(w))


def _stationary_by_scan(j, j_psi_q, k, bound) -> np.ndarray:
    """The stationary points of F(phi) = sum K dzeta^2 / 2 at w = bound (cos phi, sin phi):
    dF/dphi = sum K dzeta . d(dzeta)/dphi, with d(dzeta)/dphi = dzeta(w') - dzeta(0) at
    ``w' = dw/dphi`` (Eq. 22 is affine in w)."""

    def slope(phi: np.ndarray) -> np.ndarray:
        w = bound * np.stack([np.cos(phi), np.sin(phi)], -1)
        turn = bound * np.stack([-np.sin(phi), np.cos(phi)], -1)
        linear = _dzeta(j, j_psi_q, k, turn) - _dzeta(j, j_psi_q, k, np.zeros(2))
        return np.sum(k * _dzeta(j, j_psi_q, k, w) * linear, axis=-1)

    grid = np.linspace(0.0, 2 * np.pi, 20001)
    values = slope(grid)
    roots = [
        brentq(lambda p: float(slope(np.array([p]))[0]), grid[i], grid[i + 1], xtol=1e-14)
        for i in np.flatnonzero(values[:-1] * values[1:] <= 0.0)
    ]
    roots = np.unique(np.round(np.mod(roots, 2 * np.pi), 12))
    return bound * np.column_stack([np.cos(roots), np.sin(roots)])


@pytest.mark.parametrize("seed", range(3))
def test_every_stationary_point_of_f_on_the_circle_of_forces(seed: int) -> None:
    rng = np.random.default_rng(seed)
    robot, points = random_five_bar(rng, "elbow", (1, -1), 6)
    kin = kinematics(robot, points)
    j_psi_q = kin.j_psi @ np.linalg.inv(kin.j)
    k = rng.uniform(0.2, 2.0, 2)
    bound = float(rng.uniform(0.5, 5.0))
    found = stationary_points(kin.j, j_psi_q, k, EPSILON, bound)
    assert found.wrench.shape[1:] == (8, 2)  # 2 d regular and 2 d hard-case candidates
    chosen = kkt_requirements(kin.j, j_psi_q, k, EPSILON, bound)
    for n in range(len(points)):
        expected = _stationary_by_scan(kin.j[n], j_psi_q[n], k, bound)
        ours = found.wrench[n][found.valid[n]]
        # the same set of points (the method's may list a point twice: regular and hard case)
        distance = np.linalg.norm(ours[:, None, :] - expected[None], axis=-1)
        assert np.all(distance.min(axis=1) < 1e-6 * bound)
        assert np.all(distance.min(axis=0) < 1e-6 * bound)
        assert chosen.stationary_points[n] == len(expected)
        # the paper's choice: the stationary point with the largest total requirement
        totals = np.sum(_dzeta(kin.j[n], j_psi_q[n], k, expected), axis=-1)
        best = expected[int(np.argmax(totals))]
        np.testing.assert_allclose(chosen.wrench[n], best, atol=1e-6 * bound)
        np.testing.assert_allclose(
            chosen.dzeta[n], _dzeta(kin.j[n], j_psi_q[n], k, best), rtol=1e-6, atol=1e-12
        )


def test_eq_31_preloads_of_two_springs() -> None:
    """Eq. 31 per spring: the largest requirement plus the largest travel from home."""
    rng = np.random.default_rng(4)
    robot, points = random_five_bar(rng, "elbow", (1, -1), 40)
    kin = kinematics(robot, points)
    j_psi_q = kin.j_psi @ np.linalg.inv(kin.j)
    k = np.array([0.5, 0.8])
    kkt = kkt_requirements(kin.j, j_psi_q, k, EPSILON, 2.0)
    psi = kin.psi
    result = paper_preload(kkt.dzeta, psi, psi[0], k)
    expected = k * kkt.dzeta.max(axis=0) + k * (psi.max(axis=0) - psi[0])
    np.testing.assert_allclose(result.preloads, expected, rtol=1e-15)
    assert result.preloads.shape == (2,)
