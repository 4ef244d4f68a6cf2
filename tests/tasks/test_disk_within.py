"""A disk's grid points decided by squares where they can, by ``np.hypot`` where they cannot
(issue 24: half the grid's time): the same points as ``np.hypot`` alone decides."""

from __future__ import annotations

import math

import numpy as np
import pytest

from preloadcli.spec import Disk
from preloadcli.tasks import workspace_grid
from preloadcli.tasks.base import GRID_TOLERANCE
from preloadcli.tasks.workspaces import _within


@pytest.mark.parametrize("seed", range(5))
def test_within_is_hypots_rule_at_and_near_the_circle(seed: int) -> None:
    rng = np.random.default_rng(seed)
    limit = float(rng.uniform(1e-4, 1.0))
    angle = rng.uniform(0, 2 * np.pi, 20000)
    # points at the circle to within a few ulp either side, and spread over the disk's box
    radius = limit * (1.0 + rng.integers(-8, 9, angle.size) * 2.0**-52)
    ox = np.concatenate([radius * np.cos(angle), rng.uniform(-2 * limit, 2 * limit, 20000)])
    oy = np.concatenate([radius * np.sin(angle), rng.uniform(-2 * limit, 2 * limit, 20000)])
    np.testing.assert_array_equal(_within(ox, oy, limit), np.hypot(ox, oy) <= limit)


@pytest.mark.parametrize(("radius", "resolution"), [(0.01, 0.0005), (0.05, 0.003), (1.0, 0.125)])
def test_a_disks_grid_is_hypots(radius: float, resolution: float) -> None:
    """Against the grid by ``np.hypot`` over the bounding box's mesh (Pythagorean points such
    as (6, 8) of a radius of 10 lie on the circle exactly)."""
    grid = workspace_grid(Disk(center=(0.0, 0.0), radius=radius), resolution, [0.0])
    n = math.floor(radius / resolution * (1.0 + GRID_TOLERANCE))
    steps = np.arange(-n, n + 1) * resolution
    x, y = np.meshgrid(steps, steps)  # row by row, as the grid
    inside = np.hypot(x, y) <= radius * (1.0 + GRID_TOLERANCE)
    np.testing.assert_array_equal(grid.grid_xy, np.column_stack([x[inside], y[inside]]))


@pytest.mark.parametrize("limit", [1e160, 1e-160])
def test_within_is_hypots_rule_where_the_squares_would_overflow_or_underflow(limit: float) -> None:
    """Review of issue 24: at these scales ``x**2 + y**2`` is inf or 0, so squares alone would
    count points outside the circle as inside."""
    rng = np.random.default_rng(3)
    ox, oy = rng.uniform(-2 * limit, 2 * limit, (2, 5000))
    np.testing.assert_array_equal(_within(ox, oy, limit), np.hypot(ox, oy) <= limit)
    assert not _within(np.array([1.5 * limit]), np.array([1.5 * limit]), limit)[0]
