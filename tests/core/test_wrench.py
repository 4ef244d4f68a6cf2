"""Wrench sets: closed-form support functions against sampling, maximisers inside the set."""

from __future__ import annotations

import numpy as np
import pytest

from preloadcli.analysis import sample_wrench_surface
from preloadcli.core.wrench import WrenchSet
from preloadcli.vocabulary import WrenchKind

SETS = [
    WrenchSet.norm_ball(1.7),
    WrenchSet(WrenchKind.force_moment, np.array([2.0, 0.5])),
    WrenchSet(WrenchKind.box, np.array([1.0, 2.0, 0.3]), np.array([0.5, 0.0, 0.1])),
    WrenchSet(WrenchKind.ellipsoid, np.array([1.5, 0.5, 0.4]), np.array([0.0, -1.0, 0.0])),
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


def test_every_wrench_kind_is_one_shape_and_an_unknown_kind_is_refused() -> None:
    from preloadcli.core.wrench import SHAPES

    assert set(SHAPES) == set(WrenchKind)
    assert all(shape.kind is kind for kind, shape in SHAPES.items())
    with pytest.raises(ValueError, match="unknown wrench set kind"):
        WrenchSet("cone", np.array([1.0]))  # type: ignore[arg-type]


@pytest.mark.parametrize("wrench_set", SETS, ids=lambda s: s.kind)
def test_the_support_function_on_intervals_encloses_it_on_floats(wrench_set: WrenchSet) -> None:
    """The one support function of a kind, run by the interval namespace over boxes of rows
    (the certifier's evaluation), contains its numpy values at points of the boxes."""
    from preloadcli.core import numeric
    from preloadcli.core.intervals import Interval

    rng = np.random.default_rng(11)
    centre = rng.normal(size=(40, 3))
    radius = rng.uniform(0.0, 0.3, size=(40, 3))
    rows = [Interval(centre[:, k] - radius[:, k], centre[:, k] + radius[:, k]) for k in range(3)]
    enclosure = wrench_set.shape.support(numeric, *wrench_set.support_parameters, *rows)
    for _ in range(20):
        point = centre + radius * rng.uniform(-1.0, 1.0, size=centre.shape)
        value = wrench_set.unit_support(point)
        assert np.all((enclosure.lo <= value) & (value <= enclosure.hi))
