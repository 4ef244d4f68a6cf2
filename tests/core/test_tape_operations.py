"""The tape's transcendental operations (sin, cos, arctan, arctan2 with and without its branch
reference, the jump of arctan2's derivative, ``|x|``, sign, min, max), one by one, against the
numpy interval layer (the reference): bit-identical end for end on random intervals (wide,
narrow, thin, across the extrema of sin and cos, across arctan2's branch cut and its origin,
containing 0, infinite and empty ones), on float arrays (the float rules) and on Duals (their
derivatives). Bit-identity needs the C library's sin, cos, atan and atan2 that the compiled
interpreter calls to be numpy's: the first test checks that, on 10^6 arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from preloadcli.core import compiled, compiled_intervals, numeric, tape
from preloadcli.core import intervals as iv
from preloadcli.core.dual import Dual
from preloadcli.core.intervals import Interval

pytest.importorskip("numba")

COUNT = 4000


def arguments(rng: np.random.Generator, count: int) -> np.ndarray:
    """Floats of every scale: small, around multiples of pi/2, large, tiny, zeros, inf, NaN."""
    quarter = rng.integers(-40, 40, count) * (np.pi / 2)
    parts = [
        rng.uniform(-4.0, 4.0, count),
        quarter + rng.normal(0.0, 1e-9, count) * (rng.uniform(size=count) < 0.5),
        rng.uniform(-1e6, 1e6, count),
        np.exp(rng.uniform(-700.0, 700.0, count)) * rng.choice([-1.0, 1.0], count),
        rng.uniform(-1e-300, 1e-300, count),
    ]
    values = rng.permuted(np.concatenate(parts))[:count]
    values[:8] = [0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1e308, -np.pi]
    return values


def intervals_of(rng: np.random.Generator, count: int, scale: float = 4.0) -> Interval:
    """Random intervals: wide, narrow, thin, across multiples of pi/2 and 0, half-infinite,
    entire, and empty ones."""
    centre = np.where(
        rng.uniform(size=count) < 0.3,
        rng.integers(-8, 8, count) * (np.pi / 2),
        rng.uniform(-scale, scale, count),
    )
    width = rng.choice([0.0, 1e-12, 1e-6, 0.1, 1.0, 3.0, 7.0], count) * rng.uniform(size=count)
    lo = centre - width * rng.uniform(size=count)
    hi = lo + width
    kind = rng.uniform(size=count)
    lo = np.where(kind < 0.02, -np.inf, lo)
    hi = np.where((kind > 0.01) & (kind < 0.03), np.inf, hi)
    lo[:4], hi[:4] = [np.nan, 0.0, -0.0, -np.inf], [np.nan, 0.0, 0.0, np.inf]
    return Interval(lo, hi)


def traced_run(function: Callable[..., Any], *values: Any, deferred: int = 0) -> Any:
    """``function`` traced on Symbols of ``values``' kinds (an Interval, a float array, a Dual
    of them) and run by the compiled interpreter over all of them (with ``deferred`` calls
    replayed by numpy)."""
    recorder = tape.Recorder()
    leaves: list[Any] = []

    def symbol(leaf: Any) -> Any:
        leaves.append(leaf)
        return recorder.input(np.shape(leaf)[1:], exact=isinstance(leaf, np.ndarray))

    symbols = [
        Dual(symbol(v.value), symbol(v.grad)) if isinstance(v, Dual) else symbol(v) for v in values
    ]
    traced = tape.finish(recorder, function(*symbols))
    assert sum(isinstance(step, tape.Deferred) for step in traced.steps) == deferred
    return tape.run(traced, leaves, len(leaves[0]), compiled_intervals.load_tape())


def _value(x: Any) -> Any:
    return x.value if isinstance(x, Dual) else x


def assert_identical(reference: Any, fused: Any) -> None:
    """Both ends (or the floats) equal bit for bit (zeros of either sign equal), NaN alike."""
    if isinstance(reference, Dual):
        assert isinstance(fused, Dual)
        assert_identical(reference.value, fused.value)
        assert_identical(reference.grad, fused.grad)
        return
    if isinstance(reference, Interval):
        assert isinstance(fused, Interval)
        pairs = [(reference.lo, fused.lo), (reference.hi, fused.hi)]
    else:
        assert not isinstance(fused, Interval)
        pairs = [(np.asarray(reference), np.asarray(fused))]
    for x, y in pairs:
        assert x.shape == y.shape
        same = (x == y) | (np.isnan(x) & np.isnan(y))
        assert same.all(), (np.flatnonzero(~same)[:3], x[~same][:3], y[~same][:3])


def reference_of(function: Callable[..., Any], *values: Any) -> Any:
    iv.use("numpy")
    try:
        with np.errstate(all="ignore"):
            return function(*values)
    finally:
        iv.use(None)


def test_the_tape_has_the_c_library_functions_where_they_are_numpys() -> None:
    """numba's sin, cos, atan and atan2 (the C library's) give numpy's float64 results bit for
    bit on 10^6 arguments of every scale exactly where the process's check on 4 096 says so
    (here they do: numpy vectorises them only with AVX-512), the premise of the bit-identity of
    the tape's transcendental instructions."""
    import math

    def kernel(x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
        for i in range(x.size):
            out[0, i] = math.sin(x[i])
            out[1, i] = math.cos(x[i])
            out[2, i] = math.atan(x[i])
            out[3, i] = math.atan2(y[i], x[i])

    rng = np.random.default_rng(0)
    x, y = arguments(rng, 10**6), arguments(rng, 10**6)
    out = np.empty((4, x.size))
    compiled.compile_pure(kernel)(x, y, out)
    with np.errstate(all="ignore"):
        expected = np.stack([np.sin(x), np.cos(x), np.arctan(x), np.arctan2(y, x)])
    same = (out.view(np.int64) == expected.view(np.int64)) | (np.isnan(out) & np.isnan(expected))
    matches = compiled_intervals.library_matches()
    assert list(matches) == list(compiled_intervals.LIBRARY)
    for name, row in zip(compiled_intervals.LIBRARY, same, strict=True):
        assert matches[name] == bool(row.all()), (name, int((~row).sum()))
        assert compiled_intervals.transcendentals_are_numpys(name) == matches[name]
    assert compiled_intervals.transcendentals_are_numpys() == all(matches.values())


def test_where_they_are_not_the_tape_defers_them(monkeypatch: pytest.MonkeyPatch) -> None:
    """With the C library's functions taken as not numpy's, the traced model's sin and arctan2
    are replayed by numpy between compiled segments: the numpy layer's results still."""
    monkeypatch.setattr(compiled_intervals, "transcendentals_are_numpys", lambda *names: False)
    rng = np.random.default_rng(8)
    y, x = boxes_around_the_axes(rng, COUNT)
    near = rng.uniform(-10.0, 10.0, COUNT)

    def model(yv: Any, xv: Any, reference: Any) -> Any:
        return tape.SPACE.arctan2(tape.SPACE.sin(yv) * 2.0, xv, near=reference) - xv

    reference = reference_of(model, y, x, near)
    assert_identical(reference, traced_run(model, y, x, near, deferred=2))


def needs_the_library(*names: str) -> None:
    if not compiled_intervals.transcendentals_are_numpys(*names):
        deferred = ", ".join(names) or "sin, cos, atan, atan2"
        pytest.skip(f"the C library's {deferred}: not numpy's here, so deferred")


UNARY = {
    "sin": numeric.sin,
    "cos": numeric.cos,
    "arctan": numeric.arctan,
    "absolute": numeric.absolute,
}


@pytest.mark.parametrize("name", sorted(UNARY))
def test_a_unary_operation_is_the_numpy_layers(name: str) -> None:
    """On Intervals, on float arrays (numpy's function) and on Duals over Intervals (the
    derivative: cos, -sin, 1 / (1 + x^2), the sign's hull): the numpy layer's, bit for bit."""
    if name != "absolute":  # a Dual's sin or cos calls both
        needs_the_library(*(("arctan",) if name == "arctan" else ("sin", "cos")))
    rng = np.random.default_rng(len(name))
    function = UNARY[name]
    x = intervals_of(rng, COUNT, scale=1e3 if name == "arctan" else 40.0)
    floats = arguments(rng, COUNT)
    grad = intervals_of(rng, COUNT).reshape(COUNT, 1) * np.array([1.0, -2.0])
    for value in (x, floats, Dual(x, grad), Dual(floats, rng.normal(size=(COUNT, 2)))):
        assert_identical(reference_of(function, value), traced_run(function, value))


def test_sin_and_cos_enclose_their_values_and_extrema() -> None:
    """The tape's sin and cos contain the float function at the ends and at points inside, and
    reach +-1 over an interval containing a peak or trough (an independent check)."""
    needs_the_library("sin", "cos")
    rng = np.random.default_rng(5)
    x = intervals_of(rng, COUNT, scale=20.0)
    finite = np.isfinite(x.lo) & np.isfinite(x.hi)
    lo, hi = np.where(finite, x.lo, 0.0), np.where(finite, x.hi, 0.0)
    t = np.minimum(lo + (hi - lo) * rng.uniform(size=COUNT), hi)
    for function, peaks in ((numeric.sin, 0.5 * np.pi), (numeric.cos, 0.0)):
        result = traced_run(function, x)
        with np.errstate(all="ignore"):
            values = np.sin(t) if function is numeric.sin else np.cos(t)
        inside = (result.lo <= values) & (values <= result.hi)
        assert inside[finite].all()
        k = np.ceil((lo - peaks) / (2 * np.pi))  # the first peak at or above lo
        has_peak = finite & (peaks + 2 * np.pi * k <= hi)
        assert (result.hi[has_peak] == 1.0).all()


def boxes_around_the_axes(rng: np.random.Generator, count: int) -> tuple[Interval, Interval]:
    """Boxes ``(y, x)``: across the negative x axis (the branch cut), containing the origin,
    thin, on the axes, far out and wide."""
    centre = rng.normal(size=(2, count)) * rng.choice([1e-3, 1.0, 1e3], (2, count))
    centre[0] *= rng.uniform(size=count) > 0.3  # on the x axis: the cut where x < 0
    width = rng.choice([0.0, 1e-9, 0.01, 1.0, 10.0], (2, count)) * rng.uniform(size=(2, count))
    lo = centre - width * rng.uniform(size=(2, count))
    hi = lo + width
    lo[:, :3], hi[:, :3] = [[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0], [-0.5, 0.0, 0.0]]
    return Interval(lo[0], hi[0]), Interval(lo[1], hi[1])


@pytest.mark.parametrize("with_near", [False, True], ids=["principal", "near"])
def test_arctan2_is_the_numpy_layers(with_near: bool) -> None:
    """Intervals (across the cut, around the origin, thin), floats (the float rule, shifted to
    within pi of the reference), one of each, and Duals (the derivative, entire where the angle
    reaches the rule's jump): the numpy layer's, bit for bit; references in a few turns."""
    needs_the_library("arctan2")
    rng = np.random.default_rng(11 + with_near)
    y, x = boxes_around_the_axes(rng, COUNT)
    near = rng.uniform(-10.0, 10.0, COUNT) if with_near else None

    def angle(yv: Any, xv: Any, *reference: Any) -> Any:
        return numeric.arctan2(yv, xv, near=reference[0] if reference else None)

    references = (near,) if near is not None else ()
    gy = intervals_of(rng, COUNT).reshape(COUNT, 1) * np.array([1.0, 0.5, 0.0])
    gx = rng.normal(size=(COUNT, 3))
    floats = (arguments(rng, COUNT), arguments(rng, COUNT))
    finite = [np.nan_to_num(f, posinf=1e300, neginf=-1e300) for f in floats]  # beside an Interval
    for pair in ((y, x), floats, (y, finite[1]), (finite[0], x), (Dual(y, gy), Dual(x, gx))):
        reference = reference_of(angle, *pair, *references)
        assert_identical(reference, traced_run(angle, *pair, *references))
    jumps = ~np.isfinite(traced_run(angle, Dual(y, gy), Dual(x, gx), *references).grad.hi)
    assert 0 < jumps.sum() < jumps.size  # some derivatives entire, not all


@pytest.mark.parametrize("name", ["minimum", "maximum"])
def test_min_and_max_are_the_numpy_layers(name: str) -> None:
    """Intervals (overlapping, apart, infinite, empty), an Interval and floats, floats."""
    rng = np.random.default_rng(3)
    function = getattr(numeric, name)
    a, b = intervals_of(rng, COUNT), intervals_of(rng, COUNT)
    u, v = arguments(rng, COUNT), arguments(rng, COUNT)
    finite = np.nan_to_num(u, posinf=1e300, neginf=-1e300)  # beside an Interval
    for pair in ((a, b), (a, finite), (finite, b), (u, v)):
        assert_identical(reference_of(function, *pair), traced_run(function, *pair))


def test_the_kernels_round_as_the_numpy_layer() -> None:
    """The compiled kernels' constants are the numpy layer's: the outward rounding after sin,
    cos, arctan (``TRANSCENDENTAL_ULPS``) and arctan2 (one more), the phase slack, pi's doubles."""
    from preloadcli.core import transcendental

    eps = 2.0**-52
    assert compiled_intervals._TRANSCENDENTAL == iv.TRANSCENDENTAL_ULPS * eps
    assert compiled_intervals._ANGLE == (iv.TRANSCENDENTAL_ULPS + 1) * eps
    assert compiled_intervals._PHASE_SLACK == transcendental._PHASE_SLACK
    assert (compiled_intervals._PI_LO, compiled_intervals._PI_HI) == (iv.PI.lo, iv.PI.hi)
