"""The split shares (which parameter of a box to halve), taken for all outputs at once, are the
per-output rule's: the largest over the outputs of each parameter's share of the width."""

from __future__ import annotations

import numpy as np

from preloadcli.core.box_quantities import overestimate, split_shares
from preloadcli.core.enclosure import CentredForm
from preloadcli.core.intervals import Interval


def one_by_one(gradients: list[Interval], radius: np.ndarray, task: int) -> np.ndarray:
    """The rule output by output: ``|gradient| r`` for the task parameters, the
    overestimation for the others, relative to each output's widest, the largest of them."""
    share = np.zeros_like(radius)
    for gradient in gradients:
        magnitude = np.where(np.isfinite(gradient.mag), gradient.mag, 1e300)
        over = np.minimum(overestimate(gradient), 1e300)
        weight = np.concatenate([magnitude[:, :task], over[:, task:]], axis=-1)
        widths = weight * radius
        scale = np.maximum(np.max(widths, axis=-1, keepdims=True), 1e-300)
        share = np.maximum(share, widths / scale)
    return np.where(radius > 0, share, -1.0)


def test_the_shares_of_all_outputs_at_once_are_the_per_output_rule() -> None:
    """Random gradients (unbounded ones, thin ones among them), some boxes of zero width in a
    parameter, a mask selecting boxes: the same shares, and the outputs outside the split's
    quantities ignored."""
    rng = np.random.default_rng(2)
    count, k, task = 300, 5, 2
    gradients = []
    for _ in range(9):
        lo = rng.normal(size=(count, k)) * rng.choice([1e-6, 1.0, 1e3], (count, k))
        hi = lo + rng.exponential(size=(count, k)) * (rng.uniform(size=(count, k)) > 0.2)
        lo = np.where(rng.uniform(size=(count, k)) < 0.03, -np.inf, lo)
        hi = np.where(rng.uniform(size=(count, k)) < 0.03, np.inf, hi)
        gradients.append(Interval(lo, hi))
    form = CentredForm((), (), (), tuple(gradients), ())
    layout = {"worst": slice(0, 3), "torque": slice(3, 4), "det": slice(4, 5), "reach": slice(5, 9)}
    split_by = gradients[:3] + gradients[4:]
    rows = rng.uniform(size=count) < 0.6
    radius = rng.uniform(size=(count, k)) * (rng.uniform(size=(count, k)) > 0.1)
    np.testing.assert_array_equal(
        split_shares(form, layout, radius, task), one_by_one(split_by, radius, task)
    )
    picked = [g[rows] for g in split_by]
    np.testing.assert_array_equal(
        split_shares(form, layout, radius[rows], task, rows),
        one_by_one(picked, radius[rows], task),
    )
    assert (
        split_shares(form, {"torque": slice(3, 4)}, radius, task) == np.where(radius > 0, 0.0, -1.0)
    ).all()
