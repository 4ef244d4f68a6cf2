"""Wrench sets: closed-form support functions against sampling, maximisers inside the set."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.analysis import sample_wrench_surface
from preloadcli.core.wrench import WrenchSet

SETS = [
    WrenchSet.norm_ball(1.7),
    WrenchSet("force_moment", np.array([2.0, 0.5])),
    WrenchSet("box", np.array([1.0, 2.0, 0.3]), np.array([0.5, 0.0, 0.1])),
    WrenchSet("ellipsoid", np.array([1.5, 0.5, 0.4]), np.array([0.0, -1.0, 0.0])),
]


def _inside(wrench_set: WrenchSet, w: np.ndarray) -> np.ndarray:
    """Membership from each set's definition (tolerance 1e-9)."""
    c = w - wrench_set.offset
    p = wrench_set.parameters
    if wrench_set.kind == "norm_bound":
        return np.linalg.norm(c, axis=-1) <= p + 1e-9
    if wrench_set.kind == "force_moment":
        return (np.linalg.norm(c[:, :2], axis=-1) <= p[0] + 1e-9) & (np.abs(c[:, 2]) <= p[1] + 1e-9)
    if wrench_set.kind == "box":
        return np.all(np.abs(c) <= p + 1e-9, axis=-1)
    return np.sum((c / p) ** 2, axis=-1) <= 1 + 1e-9


@pytest.mark.parametrize("wrench_set", SETS, ids=lambda s: s.kind)
def test_support_bounds_and_approaches_sampled_maximum(wrench_set: WrenchSet) -> None:
    rng = np.random.default_rng(7)
    rows = rng.normal(size=(20, 3))
    samples = sample_wrench_surface(wrench_set, 200_000, rng)
    assert np.all(_inside(wrench_set, samples))
    sampled = (rows @ samples.T).max(axis=1)
    support = wrench_set.support(rows)
    scale = np.linalg.norm(rows, axis=-1) * np.max(wrench_set.parameters)
    assert np.all(sampled <= support + 1e-9)
    assert np.all(support - sampled <= 0.02 * scale)


@pytest.mark.parametrize("wrench_set", SETS, ids=lambda s: s.kind)
def test_maximiser_is_admissible_and_attains_the_support(wrench_set: WrenchSet) -> None:
    rows = np.random.default_rng(3).normal(size=(50, 3))
    worst = wrench_set.maximiser(rows)
    assert np.all(_inside(wrench_set, worst))
    np.testing.assert_allclose(
        np.sum(rows * worst, axis=-1), wrench_set.support(rows), rtol=1e-12, atol=1e-12
    )
