"""Forward-mode derivatives against analytic derivatives, central differences and arb slopes.

- Duals over float arrays: each function's derivative equals its analytic derivative (to a few
  ulps) and central finite differences (``h = 1e-6``, to 1e-7 relative); the whole Jacobian of a
  3-PRR leg (three parameters, three legs in a trailing axis) against central differences.
- Duals over Intervals: the gradient over a box encloses every secant slope between two points
  of the box, computed exactly in arb (by the mean-value theorem each is a derivative at some
  point of the box).
- The namespace dispatches: numpy on floats (bit-identical), intervals on Intervals.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from flint import arb

from preloadcli.core import numeric
from preloadcli.core.architectures.prr import symmetric_robot
from preloadcli.core.dual import Dual, variables
from preloadcli.core.intervals import Interval
from preloadcli.core.robot import kinematics

STEP = 1e-6


pytestmark = pytest.mark.usefixtures("arb_precision")


#: name: (function of xp and one argument, analytic derivative, sample range, arb function)
UNARY: dict[str, tuple[Callable, Callable, tuple[float, float], Callable[[arb], arb]]] = {
    "sqrt": (lambda xp, x: xp.sqrt(x), lambda x: 0.5 / np.sqrt(x), (0.1, 5.0), lambda a: a.sqrt()),
    "square": (lambda xp, x: xp.square(x), lambda x: 2 * x, (-3.0, 3.0), lambda a: a * a),
    "sin": (lambda xp, x: xp.sin(x), np.cos, (-4.0, 4.0), lambda a: a.sin()),
    "cos": (lambda xp, x: xp.cos(x), lambda x: -np.sin(x), (-4.0, 4.0), lambda a: a.cos()),
    "arctan": (
        lambda xp, x: xp.arctan(x),
        lambda x: 1 / (1 + x * x),
        (-3.0, 3.0),
        lambda a: a.atan(),
    ),
    "abs": (lambda xp, x: xp.abs(x), np.sign, (0.2, 3.0), abs),
    "reciprocal": (lambda xp, x: 2.0 / x, lambda x: -2.0 / x**2, (0.5, 3.0), lambda a: 2 / a),
    "cube": (lambda xp, x: x**3, lambda x: 3 * x**2, (-2.0, 2.0), lambda a: a**3),
    "affine": (
        lambda xp, x: 3.0 - 2 * x + x / 4,
        lambda x: -1.75 + 0 * x,
        (-2.0, 2.0),
        lambda a: 3 - 2 * a + a / 4,
    ),
}


def central_difference(function: Callable[[np.ndarray], np.ndarray], x: np.ndarray) -> np.ndarray:
    return (function(x + STEP) - function(x - STEP)) / (2 * STEP)


@pytest.mark.parametrize("name", sorted(UNARY))
def test_float_duals_match_analytic_derivatives_and_central_differences(name: str) -> None:
    function, derivative, (low, high), _ = UNARY[name]
    rng = np.random.default_rng(0)
    x = rng.uniform(low, high, 200)
    result = function(numeric, Dual.variable(x, 0, 1))
    np.testing.assert_array_equal(result.value, function(np, x))
    np.testing.assert_allclose(result.grad[:, 0], derivative(x), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(
        result.grad[:, 0], central_difference(lambda v: function(np, v), x), rtol=1e-7, atol=1e-8
    )


def test_two_argument_functions_have_both_partial_derivatives() -> None:
    rng = np.random.default_rng(1)
    y, x = rng.uniform(0.2, 2.0, 100), rng.uniform(-2.0, 2.0, 100)
    dy, dx = variables([y, x])
    radius2 = x * x + y * y
    cases = {
        "arctan2": (numeric.arctan2(dy, dx), [x / radius2, -y / radius2]),
        "hypot": (numeric.hypot(dy, dx), [y / np.hypot(x, y), x / np.hypot(x, y)]),
        "product": (dy * dx, [x, y]),
        "quotient": (dy / dx, [1 / x, -y / x**2]),
        "minimum": (numeric.minimum(dy, dx), [y <= x, y > x]),
        "maximum": (numeric.maximum(dy, dx), [y >= x, y < x]),
    }
    for name, (result, expected) in cases.items():
        np.testing.assert_allclose(
            result.grad, np.stack(expected, axis=-1), rtol=1e-13, err_msg=name
        )


def _leg(xp: Any, x: Any, y: Any, theta: Any) -> tuple[Any, Any]:
    """Slider position and leg angle of the three legs of a 3-PRR robot (conventions.md)."""
    base, platform, length = 0.1, 0.03, 0.05
    beta = np.deg2rad([-120.0, 0.0, 120.0])  # slider directions u_i
    alpha = np.deg2rad([150.0, 270.0, 30.0])  # platform joints
    ux, uy = np.cos(beta), np.sin(beta)
    cx, cy = 0.5 * base * uy, -0.5 * base * ux  # side midpoints c_i = -(R/2) n_i
    ax, ay = platform * np.cos(alpha), platform * np.sin(alpha)
    c, s = xp.cos(theta), xp.sin(theta)
    dx = x + (c * ax - s * ay) - cx
    dy = y + (s * ax + c * ay) - cy
    du = dx * ux + dy * uy
    dn = dy * ux - dx * uy
    q = du - xp.sqrt(length * length - xp.square(dn))
    angle = xp.arctan2(q * uy - dy, q * ux - dx)
    return q, angle


def test_the_leg_jacobian_matches_central_differences() -> None:
    rng = np.random.default_rng(2)
    n = 50
    poses = np.stack(
        [rng.uniform(-0.01, 0.01, n), rng.uniform(-0.01, 0.01, n), rng.uniform(-0.2, 0.2, n)]
    )
    reference = kinematics(symmetric_robot(0.1, 0.03, 0.05), poses.T)
    np.testing.assert_allclose(_leg(np, *(p[:, None] for p in poses))[0], reference.q, atol=1e-15)
    duals = variables([p[:, None] for p in poses])  # (n, 1) parameters, three legs -> (n, 3)
    outputs = _leg(numeric, *duals)
    for k, output in enumerate(outputs):
        assert output.value.shape == (n, 3) and output.grad.shape == (n, 3, 3)
        np.testing.assert_array_equal(output.value, _leg(np, *(p[:, None] for p in poses))[k])
        for j in range(3):
            step = np.zeros((3, 1))
            step[j] = STEP
            ahead = _leg(np, *(p[:, None] for p in poses + step))[k]
            behind = _leg(np, *(p[:, None] for p in poses - step))[k]
            np.testing.assert_allclose(
                output.grad[..., j], (ahead - behind) / (2 * STEP), rtol=1e-6, atol=1e-9
            )


@pytest.mark.parametrize("name", sorted(UNARY))
def test_interval_gradients_enclose_every_secant_slope_in_the_box(name: str) -> None:
    function, _, (low, high), arb_function = UNARY[name]
    rng = np.random.default_rng(3)
    centre = rng.uniform(low + 0.1, high - 0.1, 40)
    half = 10.0 ** rng.uniform(-8, -1.3, 40)
    box = Interval(centre - half, centre + half)
    gradient = function(numeric, Dual.variable(box, 0, 1)).grad[:, 0]
    for i in range(box.size):
        points = np.sort(rng.uniform(box.lo[i], box.hi[i], 6))
        for a, b in zip(points[:-1], points[1:], strict=True):
            if a == b:
                continue
            slope = (arb_function(arb(b)) - arb_function(arb(a))) / (arb(b) - arb(a))
            assert bool(arb(gradient.lo[i]) <= slope) and bool(slope <= arb(gradient.hi[i])), (
                name,
                i,
            )


def test_interval_leg_gradients_enclose_the_partial_secant_slopes() -> None:
    rng = np.random.default_rng(4)
    n = 20
    centre = np.stack(
        [rng.uniform(-0.01, 0.01, n), rng.uniform(-0.01, 0.01, n), rng.uniform(-0.2, 0.2, n)]
    )
    half = np.array([1e-4, 1e-4, 1e-3])[:, None]
    box = [Interval(c - h, c + h)[:, None] for c, h in zip(centre, half, strict=True)]
    outputs = _leg(numeric, *variables(box))
    for _ in range(5):
        point = [rng.uniform(b.lo, b.hi) for b in box]
        for j in range(3):
            other = list(point)
            other[j] = rng.uniform(box[j].lo, box[j].hi)
            here, there = _leg(np, *point), _leg(np, *other)
            for k in range(2):  # secant slopes along direction j, in floats: enclosed with margin
                slope = (there[k] - here[k]) / (other[j] - point[j])
                gradient = outputs[k].grad[..., j]
                margin = 1e-7 * (1 + np.abs(slope))  # float rounding of the secant itself
                assert np.all(gradient.lo <= slope + margin) and np.all(
                    slope - margin <= gradient.hi
                )


def test_operators_accept_constants_on_either_side_and_broadcast() -> None:
    x = Dual.variable(np.array([1.0, 2.0]), 0, 2)
    column = np.array([[1.0], [2.0], [3.0]])
    for result in (
        x + column,
        column + x,
        x - column,
        column - x,
        x * column,
        column * x,
        column / x,
    ):
        assert (
            isinstance(result, Dual)
            and result.value.shape == (3, 2)
            and result.grad.shape == (3, 2, 2)
        )
    np.testing.assert_array_equal((column - x).grad[..., 0], -np.ones((3, 2)))
    np.testing.assert_array_equal((3 * x).grad[..., 0], [3.0, 3.0])
    np.testing.assert_array_equal((x / 4).grad[..., 1], [0.0, 0.0])
    np.testing.assert_allclose((column / x).grad[..., 0], -column / np.array([1.0, 4.0]))


def test_an_interval_anywhere_makes_value_and_gradient_intervals() -> None:
    x = Dual.variable(np.array([1.0, 2.0]), 0, 1)
    length = Interval(0.049, 0.051)
    for result in (x * length, length + x, length - x, x / length, numeric.arctan2(length, x)):
        assert isinstance(result.value, Interval) and isinstance(result.grad, Interval)
    box = Dual.variable(Interval([1.0, 2.0], [1.1, 2.1]), 0, 1)
    assert isinstance(box.grad, Interval)
    assert bool(np.all((box * 2.0).grad.contains(2.0)))


def test_duals_with_different_direction_counts_do_not_combine() -> None:
    a = Dual.variable(np.ones(3), 0, 2)
    b = Dual.variable(np.ones(3), 0, 1)
    with pytest.raises(ValueError, match="2 and 1 derivative directions"):
        _ = a + b
    with pytest.raises(ValueError, match="trailing axis of directions"):
        Dual(np.ones(3), np.ones(3))
    with pytest.raises(ValueError, match="not in range"):
        Dual.variable(1.0, 2, 2)


def test_indexing_keeps_the_direction_axis() -> None:
    x = Dual.variable(np.arange(6.0).reshape(2, 3), 1, 2)
    assert x[0].grad.shape == (3, 2) and x[..., 0].grad.shape == (2, 2)
    assert x[..., None].value.shape == (2, 3, 1) and x[..., None].grad.shape == (2, 3, 1, 2)
    assert x[x.value > 2].grad.shape == (3, 2)
    assert x[1, 2].grad.tolist() == [0.0, 1.0]


def test_the_namespace_is_numpy_on_floats() -> None:
    rng = np.random.default_rng(5)
    a, b = rng.uniform(0.1, 2.0, 100), rng.normal(size=100)
    for name in ("sqrt", "sin", "cos", "arctan", "square", "abs"):
        np.testing.assert_array_equal(getattr(numeric, name)(a), getattr(np, name)(a))
    for name in ("arctan2", "hypot", "minimum", "maximum"):
        np.testing.assert_array_equal(getattr(numeric, name)(a, b), getattr(np, name)(a, b))
    q, angle = _leg(numeric, 0.001, -0.002, 0.1)
    np.testing.assert_array_equal(q, _leg(np, 0.001, -0.002, 0.1)[0])


def test_arctan2_gradient_is_unbounded_where_the_angle_jumps() -> None:
    y = Dual.variable(Interval([0.5, -0.1], [0.6, 0.1]), 0, 1)
    x = Interval([-2.0, -2.0], [-1.0, -1.0])
    near = np.array([0.0, 0.0])
    result = numeric.arctan2(y, x, near=near)  # the first stays below pi; the second crosses it
    assert np.isfinite(result.grad.lo[0, 0]) and np.isfinite(result.grad.hi[0, 0])
    assert result.grad.lo[1, 0] == -np.inf and result.grad.hi[1, 0] == np.inf


def test_nonsmooth_functions_use_the_hull_of_one_sided_derivatives() -> None:
    box = Dual.variable(Interval([-1.0, 0.5, 0.0], [1.0, 1.0, 0.05]), 0, 1)
    slope = numeric.abs(box).grad[:, 0]
    assert slope.lo[0] == pytest.approx(-1.0) and slope.hi[0] == pytest.approx(1.0)
    assert slope.lo[1] == pytest.approx(1.0) and slope.hi[1] == pytest.approx(1.0)
    smaller = numeric.minimum(box, 0.1).grad[:, 0]  # undecided, the constant, the variable
    assert (float(smaller.lo[0]), float(smaller.hi[0])) == (0.0, 1.0)
    assert (float(smaller.lo[1]), float(smaller.hi[1])) == (0.0, 0.0)
    assert (float(smaller.lo[2]), float(smaller.hi[2])) == (1.0, 1.0)
    larger = numeric.maximum(0.1, box).grad[:, 0]
    assert (float(larger.lo[1]), float(larger.hi[1])) == (1.0, 1.0)
    assert (float(larger.lo[2]), float(larger.hi[2])) == (0.0, 0.0)


def test_stack_joins_duals_constants_and_intervals_keeping_directions_last() -> None:
    x = Dual.variable(np.array([1.0, 2.0]), 0, 2)
    joined = numeric.stack([x, 3.0, 2 * x], axis=-1)
    assert joined.value.shape == (2, 3) and joined.grad.shape == (2, 3, 2)
    np.testing.assert_array_equal(joined.grad[:, :, 0], [[1.0, 0.0, 2.0], [1.0, 0.0, 2.0]])
    rows = numeric.stack([x, x], axis=0)
    assert rows.value.shape == (2, 2) and rows.grad.shape == (2, 2, 2)
    mixed = numeric.stack([x, Interval(0.0, 1.0)], axis=-1)
    assert isinstance(mixed.value, Interval) and isinstance(mixed.grad, Interval)
    assert numeric.stack([1.0, np.array([2.0, 3.0])]).shape == (2, 2)


def test_an_infinite_float_derivative_meeting_an_interval_is_unbounded() -> None:
    with np.errstate(divide="ignore"):  # floats behave as numpy's: d sqrt(x) at 0 is inf
        root = numeric.sqrt(Dual.variable(np.array([0.0, 4.0]), 0, 1))
    shifted = root + Interval(0.0, 1.0)
    assert isinstance(shifted.grad, Interval)
    assert shifted.grad.lo[0, 0] == -np.inf and shifted.grad.hi[0, 0] == np.inf
    assert float(shifted.grad.lo[1, 0]) == 0.25 == float(shifted.grad.hi[1, 0])
