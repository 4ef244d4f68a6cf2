"""Interval arithmetic against python-flint's arb (200-bit ball arithmetic) on random boxes.

For every operation, on seeded random boxes (thin, narrow and wide; across zero; across the
negative x axis for arctan2):

- soundness: the exact values at both ends, at interior points and at the interior extrema (the
  true range, computed in arb) lie inside our enclosure, decided by arb's rigorous comparisons;
- tightness: our width exceeds the true range by at most ``EXCESS_ULPS`` ulps of the magnitude
  (4 for + - * /, 8 for sqrt, 16 for the integer powers made of two products, 32 for
  the transcendental functions), and our enclosure lies inside
  arb's own ball evaluation over the box widened by the same: our width is at most 1.0 times
  arb's plus those ulps (arb's balls are often much wider: ``[1, 3]**2`` is ``[-1, 9]`` there).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
import pytest
from flint import arb

from preloadcli.core import intervals as iv
from preloadcli.core import transcendental
from preloadcli.core.intervals import HALF_PI, PI, TWO_PI, Interval
from preloadcli.core.linalg import axis_sum

EPS = 2.0**-52
#: Largest excess width over the true range, in ulps of the result's magnitude.
EXCESS_ULPS = {"basic": 4, "sqrt": 8, "power": 16, "transcendental": 32}


pytestmark = pytest.mark.usefixtures("arb_precision")


@pytest.fixture(params=["numpy", "compiled"], autouse=True)
def implementation(request: pytest.FixtureRequest) -> Iterator[str]:
    """Every test with the numpy layer and with the compiled operations (where numba is)."""
    if request.param == "compiled":
        pytest.importorskip("numba")
    iv.use(request.param)
    yield request.param
    iv.use(None)


def exact(x: float) -> arb:
    """The double ``x`` as an exact arb."""
    return arb(float(x))


def inside(box: Interval, index: int | tuple[int, ...], value: arb) -> bool:
    """Whether arb's ball ``value`` certainly lies in ``box[index]``."""
    return bool(exact(box.lo[index]) <= value) and bool(value <= exact(box.hi[index]))


def arb_box(lo: float, hi: float) -> arb:
    """An arb ball containing ``[lo, hi]``."""
    return exact(lo).union(exact(hi))


def random_boxes(rng: np.random.Generator, n: int, scale: float = 10.0) -> Interval:
    """Boxes with centres in [-scale, scale] and widths from 0 (thin) to about 2 scale."""
    centre = rng.uniform(-scale, scale, n)
    width = scale * 10.0 ** rng.uniform(-16.0, 0.3, n)
    width[::8] = 0.0
    lo = centre - width * rng.uniform(0.0, 1.0, n)
    return Interval(lo, lo + width)


def interior_points(rng: np.random.Generator, lo: float, hi: float, count: int = 12) -> list[float]:
    return [lo, hi, *rng.uniform(lo, hi, count).tolist()]


def check_tight(
    ours: Interval, index: int, true_lo: float, true_hi: float, reference: arb, kind: str
) -> None:
    """Our width vs the true range, and our enclosure vs arb's ball evaluation over the box."""
    ulps = EXCESS_ULPS[kind]
    magnitude = max(abs(true_lo), abs(true_hi), 2.0**-1022)
    slack = ulps * EPS * magnitude
    lo, hi = float(ours.lo[index]), float(ours.hi[index])
    assert hi - lo <= (true_hi - true_lo) + slack, (index, lo, hi, true_lo, true_hi)
    if reference.is_finite():
        assert lo >= float(reference.lower()) - slack, (index, lo, reference)
        assert hi <= float(reference.upper()) + slack, (index, hi, reference)


def lower(values: list[arb]) -> float:
    return min(float(v.lower()) for v in values)


def upper(values: list[arb]) -> float:
    return max(float(v.upper()) for v in values)


# -- unary functions --------------------------------------------------------------------------


def _quarter_turns(lo: float, hi: float) -> list[int]:
    """The k with k pi/2 certainly or possibly in [lo, hi] (where sin and cos peak or vanish)."""
    if hi - lo >= 50:
        return []  # the box holds every value of [-1, 1]: checked separately
    quarter = arb.pi() / 2
    first = int(np.floor(lo / (np.pi / 2))) - 1
    last = int(np.ceil(hi / (np.pi / 2))) + 1
    return [
        k
        for k in range(first, last + 1)
        if bool(k * quarter >= exact(lo)) and bool(k * quarter <= exact(hi))
    ]


def _sin_extrema(lo: float, hi: float) -> list[arb]:
    """Exact values of sin at the multiples of pi/2 inside the box."""
    return [arb((0, 1, 0, -1)[k % 4]) for k in _quarter_turns(lo, hi)]


def _cos_extrema(lo: float, hi: float) -> list[arb]:
    return [arb((1, 0, -1, 0)[k % 4]) for k in _quarter_turns(lo, hi)]


def _zero_inside(lo: float, hi: float) -> list[arb]:
    return [arb(0)] if lo < 0 < hi else []


def _none(lo: float, hi: float) -> list[arb]:
    return []


#: name: (ours, arb's, exact values at the interior extrema, rounding kind)
UNARY: dict[str, tuple[Callable, Callable[[arb], arb], Callable[[float, float], list], str]] = {
    "square": (iv.square, lambda a: a * a, _zero_inside, "basic"),
    "neg": (lambda x: -x, lambda a: -a, _none, "basic"),
    "abs": (iv.absolute, abs, _zero_inside, "basic"),
    "cube": (lambda x: x**3, lambda a: a**3, _none, "power"),  # two products
    "fourth": (lambda x: x**4, lambda a: a**4, _zero_inside, "power"),
    "sin": (transcendental.sin, lambda a: a.sin(), _sin_extrema, "transcendental"),
    "cos": (transcendental.cos, lambda a: a.cos(), _cos_extrema, "transcendental"),
    "arctan": (transcendental.arctan, lambda a: a.atan(), _none, "transcendental"),
}


@pytest.mark.parametrize("name", sorted(UNARY))
@pytest.mark.parametrize("seed", range(2))
def test_unary_functions_enclose_the_true_range_tightly(name: str, seed: int) -> None:
    ours_fn, arb_fn, extrema, kind = UNARY[name]
    rng = np.random.default_rng(seed)
    boxes = random_boxes(rng, 150)
    ours = ours_fn(boxes)
    assert ours.shape == boxes.shape
    for i in range(boxes.size):
        lo, hi = float(boxes.lo[i]), float(boxes.hi[i])
        values = [arb_fn(exact(p)) for p in interior_points(rng, lo, hi)]
        values += extrema(lo, hi)
        assert all(inside(ours, i, v) for v in values), (name, lo, hi, ours[i])
        if kind == "transcendental" and hi - lo >= 2 * np.pi:
            assert ours.lo[i] <= -1 or name == "arctan"
        check_tight(ours, i, lower(values), upper(values), arb_fn(arb_box(lo, hi)), kind)


def test_sin_and_cos_find_the_extrema_inside_and_wide_boxes_give_minus_one_to_one() -> None:
    boxes = Interval([1.0, 3.0, 4.0, -1.0, 0.0, 100.0], [2.0, 3.5, 5.0, 1.0, 7.0, 106.3])
    sine, cosine = transcendental.sin(boxes), transcendental.cos(boxes)
    np.testing.assert_array_equal(sine.hi[[0, 4, 5]], 1.0)  # pi/2, pi/2 and 33.5 pi inside
    np.testing.assert_array_equal(sine.lo[[2, 4, 5]], -1.0)  # 3 pi/2 inside
    np.testing.assert_array_equal(cosine.lo[[1, 4, 5]], -1.0)  # pi inside
    np.testing.assert_array_equal(cosine.hi[[3, 4, 5]], 1.0)  # 0, 2 pi inside
    assert sine.hi[1] < 0.15 and cosine.hi[0] < 0.55  # monotone pieces: no spurious extremum


def test_sin_of_huge_and_unbounded_arguments_is_sound() -> None:
    boxes = Interval([1e6, -np.inf, 1e15, 0.0], [1e6 + 1e-9, 0.0, 1e15, np.inf])
    sine = transcendental.sin(boxes)
    assert inside(sine, 0, exact(1e6).sin()) and inside(sine, 0, exact(1e6 + 1e-9).sin())
    assert inside(sine, 2, exact(1e15).sin())
    np.testing.assert_array_equal(sine.lo[[1, 3]], -1.0)
    np.testing.assert_array_equal(sine.hi[[1, 3]], 1.0)


@pytest.mark.parametrize("seed", range(2))
def test_sqrt_encloses_the_nonnegative_part_tightly(seed: int) -> None:
    rng = np.random.default_rng(seed)
    boxes = random_boxes(rng, 150) + 3.0  # most positive, some across 0, some negative
    ours = iv.sqrt(boxes)
    for i in range(boxes.size):
        lo, hi = float(boxes.lo[i]), float(boxes.hi[i])
        if hi < 0:
            assert ours.is_empty[i]
            continue
        points = [p for p in interior_points(rng, max(lo, 0.0), hi)]
        values = [exact(p).sqrt() for p in points]
        assert all(inside(ours, i, v) for v in values), (lo, hi, ours[i])
        reference = arb_box(max(lo, 0.0), hi).sqrt()
        check_tight(ours, i, lower(values), upper(values), reference, "sqrt")
    assert float(iv.sqrt(Interval(-1.0, 4.0)).lo) == 0.0


# -- binary operations ------------------------------------------------------------------------

BINARY: dict[str, tuple[Callable, Callable[[arb, arb], arb]]] = {
    "add": (lambda a, b: a + b, lambda a, b: a + b),
    "sub": (lambda a, b: a - b, lambda a, b: a - b),
    "mul": (lambda a, b: a * b, lambda a, b: a * b),
    "div": (lambda a, b: a / b, lambda a, b: a / b),
    "hypot": (iv.hypot, lambda a, b: (a * a + b * b).sqrt()),
    "minimum": (iv.minimum, lambda a, b: a.min(b)),
    "maximum": (iv.maximum, lambda a, b: a.max(b)),
}


@pytest.mark.parametrize("name", sorted(BINARY))
@pytest.mark.parametrize("seed", range(2))
def test_binary_operations_enclose_the_true_range_tightly(name: str, seed: int) -> None:
    ours_fn, arb_fn = BINARY[name]
    rng = np.random.default_rng(10 + seed)
    a, b = random_boxes(rng, 120), random_boxes(rng, 120)
    ours = ours_fn(a, b)
    for i in range(a.size):
        alo, ahi, blo, bhi = (float(v[i]) for v in (a.lo, a.hi, b.lo, b.hi))
        if name == "div" and blo <= 0.0 <= bhi:
            assert ours.lo[i] == -np.inf and ours.hi[i] == np.inf
            continue
        corners = [arb_fn(exact(p), exact(q)) for p in (alo, ahi) for q in (blo, bhi)]
        samples = [
            arb_fn(exact(p), exact(q))
            for p, q in zip(rng.uniform(alo, ahi, 8), rng.uniform(blo, bhi, 8), strict=True)
        ]
        values = corners + samples
        if name == "hypot":  # the minimum of |(p, q)| may lie on an edge, not at a corner
            values += [
                arb_fn(exact(p), exact(q))
                for p in (alo, ahi, 0.0)
                for q in (blo, bhi, 0.0)
                if alo <= p <= ahi and blo <= q <= bhi
            ]
        assert all(inside(ours, i, v) for v in values), (name, i, ours[i])
        kind = "sqrt" if name == "hypot" else "basic"
        reference = arb_fn(arb_box(alo, ahi), arb_box(blo, bhi))
        check_tight(ours, i, lower(values), upper(values), reference, kind)


OPERAND_KINDS: dict[str, Callable[[np.ndarray], object]] = {
    "float": lambda v: float(v[0]),
    "int": lambda v: int(np.round(v[0])),
    "numpy scalar": lambda v: np.float64(v[0]),
    "float array": lambda v: v,
    "float32 array": lambda v: v.astype(np.float32),
    "int array": lambda v: np.round(v).astype(np.int64),
}


@pytest.mark.parametrize("kind", sorted(OPERAND_KINDS))
@pytest.mark.parametrize("name", ["add", "sub", "mul", "div"])
def test_numbers_on_either_side_act_as_thin_intervals(kind: str, name: str) -> None:
    ours_fn = BINARY[name][0]
    rng = np.random.default_rng(3)
    box = random_boxes(rng, 6, scale=3.0) + 5.0
    number = OPERAND_KINDS[kind](rng.uniform(1.0, 4.0, 6))
    thin = Interval.point(np.asarray(number, dtype=np.float64))
    left, right = ours_fn(box, number), ours_fn(number, box)
    assert isinstance(left, Interval) and isinstance(right, Interval)
    for got, expected in ((left, ours_fn(box, thin)), (right, ours_fn(thin, box))):
        np.testing.assert_array_equal(got.lo, np.broadcast_to(expected.lo, got.shape))
        np.testing.assert_array_equal(got.hi, np.broadcast_to(expected.hi, got.shape))


def test_integers_beyond_two_to_the_53_are_enclosed_not_rounded() -> None:
    big = 2**60 + 1
    result = Interval.point(0.0) + big
    assert inside(result, (), arb(big))
    array = np.array([2**60 + 1, 3], dtype=np.int64)
    result = Interval.point(np.zeros(2)) + array
    assert inside(result, 0, arb(2**60 + 1)) and float(result.lo[1]) < 3 < float(result.hi[1])


# -- arctan2 ----------------------------------------------------------------------------------


def _angle_boxes(rng: np.random.Generator, n: int) -> tuple[Interval, Interval]:
    """Boxes around random points at distance 0.5..2 from the origin, none containing it."""
    angle = rng.uniform(-np.pi, np.pi, n)
    angle[: n // 4] = np.pi + rng.uniform(-0.3, 0.3, n // 4)  # across the negative x axis
    radius = rng.uniform(0.5, 2.0, n)
    half = 10.0 ** rng.uniform(-12, np.log10(0.3), n) * radius
    half[::9] = 0.0
    x0, y0 = radius * np.cos(angle), radius * np.sin(angle)
    return Interval(y0 - half, y0 + half), Interval(x0 - half, x0 + half)


def _branch_angle(y: arb, x: arb, behind: bool) -> arb:
    """The angle of (x, y) on the branch measured from the negative x axis when ``behind``."""
    return arb.atan2(-y, -x) + arb.pi() if behind else arb.atan2(y, x)


@pytest.mark.parametrize("seed", range(2))
def test_arctan2_encloses_the_box_angles_contiguously(seed: int) -> None:
    rng = np.random.default_rng(20 + seed)
    y, x = _angle_boxes(rng, 160)
    ours = transcendental.arctan2(y, x)
    assert np.all(ours.hi - ours.lo < np.pi)  # one contiguous piece, never [-pi, pi]
    for i in range(y.size):
        ylo, yhi, xlo, xhi = (float(v[i]) for v in (y.lo, y.hi, x.lo, x.hi))
        behind = xhi < 0.0 and ylo <= 0.0 <= yhi
        points = [(p, q) for p in (ylo, yhi) for q in (xlo, xhi)]
        points += list(zip(rng.uniform(ylo, yhi, 8), rng.uniform(xlo, xhi, 8), strict=True))
        values = [_branch_angle(exact(p), exact(q), behind) for p, q in points]
        # our branch: midpoint within pi of 0, so shift the reference by the same 2 pi k
        turns = round((float(ours.mid[i]) - float(values[0].mid())) / (2 * np.pi))
        values = [v + turns * 2 * arb.pi() for v in values]
        assert all(inside(ours, i, v) for v in values), (i, ours[i], values[:4])
        assert abs(float(ours.mid[i])) <= np.pi + 1e-12
        reference = _branch_angle(arb_box(ylo, yhi), arb_box(xlo, xhi), behind)
        check_tight(
            ours,
            i,
            lower(values),
            upper(values),
            reference + turns * 2 * arb.pi(),
            "transcendental",
        )


def test_arctan2_near_shifts_to_the_reference_and_agrees_with_the_float_rule() -> None:
    rng = np.random.default_rng(5)
    y, x = _angle_boxes(rng, 200)
    near = rng.uniform(-20.0, 20.0, 200)
    ours = transcendental.arctan2(y, x, near=near)
    assert np.all(np.abs(ours.mid - near) <= np.pi + 1e-9)
    for _ in range(20):  # the float rule at points of the boxes lies inside
        ys, xs = rng.uniform(y.lo, y.hi), rng.uniform(x.lo, x.hi)
        rule = transcendental.arctan2(ys, xs, near=near)
        assert np.all(np.abs(rule - near) <= np.pi + 1e-12)
        assert np.all((ours.lo <= rule) & (rule <= ours.hi))


def test_arctan2_gives_the_whole_window_where_the_branch_leaves_it() -> None:
    y, x = Interval([0.5, -0.1], [0.6, 0.1]), Interval([-2.0, -0.1], [-1.0, 0.1])
    # angles 2.60..2.90 rad: beyond -0.5 + pi; the second box contains the origin
    ours = transcendental.arctan2(y, x, near=np.array([-0.5, 1.0]))
    assert ours.lo[0] <= -0.5 - np.pi and ours.hi[0] >= -0.5 + np.pi  # 2.7 > -0.5 + pi
    assert ours.lo[1] <= 1.0 - np.pi and ours.hi[1] >= 1.0 + np.pi  # the origin is inside
    np.testing.assert_array_equal(
        transcendental.branch_interior(ours, np.array([-0.5, 1.0])), False
    )
    plain = transcendental.arctan2(y, x)
    assert plain.hi[0] - plain.lo[0] < 0.4 and bool(transcendental.branch_interior(plain)[0])
    assert plain.lo[1] <= -np.pi and plain.hi[1] >= np.pi


def test_arctan2_on_floats_is_numpy_with_the_near_rule() -> None:
    rng = np.random.default_rng(6)
    y, x = rng.normal(size=50), rng.normal(size=50)
    np.testing.assert_array_equal(transcendental.arctan2(y, x), np.arctan2(y, x))
    near = rng.uniform(-10, 10, 50)
    shifted = transcendental.arctan2(y, x, near=near)
    np.testing.assert_allclose(np.cos(shifted), np.cos(np.arctan2(y, x)), atol=1e-12)
    assert np.all(np.abs(shifted - near) <= np.pi + 1e-12)


# -- rounding ---------------------------------------------------------------------------------


def test_round_to_nearest_would_exclude_the_true_value() -> None:
    """0.1 + 0.2 (the doubles) is 0.30000000000000001665...; numpy rounds it to ...04 above."""
    naive = 0.1 + 0.2
    true = exact(0.1) + exact(0.2)
    assert bool(exact(naive) > true)  # the thin interval [naive, naive] misses the true sum
    assert inside(Interval.point(0.1) + 0.2, (), true)
    rng = np.random.default_rng(7)
    a, b = rng.uniform(-2.0, 2.0, 400), rng.uniform(-2.0, 2.0, 400)
    ours = Interval.point(a) * Interval.point(b)
    naive_misses = 0
    for i in range(a.size):
        product = exact(a[i]) * exact(b[i])
        naive_misses += not (
            bool(exact(a[i] * b[i]) <= product) and bool(product <= exact(a[i] * b[i]))
        )
        assert inside(ours, i, product)
    assert naive_misses > 300  # almost every rounded product differs from the exact one


def test_numpy_errors_stay_within_the_documented_bound_that_the_widening_covers() -> None:
    """numpy's sin, cos, arctan, arctan2 err by at most 4 ulps; the intervals add 8."""
    rng = np.random.default_rng(8)
    x = np.concatenate([rng.uniform(-10, 10, 600), rng.uniform(-1e6, 1e6, 200)])
    y = rng.normal(size=x.size)
    cases = {
        "sin": (np.sin(x), [exact(v).sin() for v in x]),
        "cos": (np.cos(x), [exact(v).cos() for v in x]),
        "arctan": (np.arctan(x), [exact(v).atan() for v in x]),
        "arctan2": (
            np.arctan2(y, x),
            [arb.atan2(exact(p), exact(q)) for p, q in zip(y, x, strict=True)],
        ),
        "sqrt": (np.sqrt(np.abs(x)), [exact(abs(v)).sqrt() for v in x]),
    }
    for name, (computed, truth) in cases.items():
        errors = [
            abs(float((exact(c) - t).mid())) / np.spacing(abs(float(t.mid())))
            for c, t in zip(computed, truth, strict=True)
        ]
        limit = 0.5 if name == "sqrt" else 4.0  # IEEE 754 rounds sqrt correctly
        assert max(errors) <= limit, (name, max(errors))
        assert 2 * 4 <= iv.TRANSCENDENTAL_ULPS


@pytest.mark.parametrize("n", [2, 3, 7, 8, 17, 1000])
def test_sum_encloses_the_exact_sum(n: int) -> None:
    rng = np.random.default_rng(n)
    lo = rng.normal(size=(5, n)) * 10.0 ** rng.uniform(-3, 3, (5, n))
    box = Interval(lo, lo + rng.uniform(0, 1e-3, (5, n)))
    total = box.sum(axis=-1)
    assert total.shape == (5,)
    for row in range(5):
        exact_lo = sum((exact(v) for v in box.lo[row]), arb(0))
        exact_hi = sum((exact(v) for v in box.hi[row]), arb(0))
        assert inside(total, row, exact_lo) and inside(total, row, exact_hi)
        slack = 4 * n * EPS * float(np.sum(np.abs(box.hi[row])))
        assert total.width[row] <= float((exact_hi - exact_lo).upper()) + slack
    whole = box.sum()
    assert whole.shape == () and bool(whole.contains(float(np.sum(box.mid))))


@pytest.mark.parametrize("axis", [0, 1, -1, None])
def test_the_sum_of_a_short_axis_is_numpys_to_the_bit(axis: int | None) -> None:
    """``axis_sum`` adds a short axis's slices from the first: numpy's order for fewer than 8
    terms, so that the faster sum changed no enclosure (NaN, inf and signed zeros too)."""
    rng = np.random.default_rng(5)
    for length in range(1, 10):
        x = rng.normal(size=(length, length, length)) * 10.0 ** rng.uniform(-300, 300)
        x.flat[::7] = rng.choice([np.inf, -np.inf, np.nan, -0.0, 0.0, 1e308], x.flat[::7].size)
        with np.errstate(all="ignore"):  # inf - inf, overflow: the same NaN and inf
            mine, numpys = axis_sum(x, axis), np.sum(x, axis=axis)
        assert np.shape(mine) == np.shape(numpys)
        assert np.array_equal(np.asarray(mine).view(np.int64), np.asarray(numpys).view(np.int64))


def test_pi_constants_enclose_pi() -> None:
    for constant, multiple in ((PI, 1), (HALF_PI, 0.5), (TWO_PI, 2)):
        assert inside(constant, (), arb.pi() * multiple)
        assert float(constant.width) <= 4 * EPS * 2 * np.pi


# -- special values ---------------------------------------------------------------------------


def test_division_by_an_interval_containing_zero_is_the_entire_line() -> None:
    a = Interval([1.0, 1.0, -1.0, 0.0], [2.0, 2.0, 1.0, 0.0])
    b = Interval([-1.0, 0.0, 0.0, 0.0], [1.0, 3.0, 0.0, 1.0])
    for quotient in (a / b, 1.0 / b, a / np.zeros(4)):
        np.testing.assert_array_equal(quotient.lo, -np.inf)
        np.testing.assert_array_equal(quotient.hi, np.inf)


def test_unbounded_ends_stay_sound() -> None:
    a = Interval([1.0, -np.inf, 0.0, 2.0], [np.inf, 3.0, 0.0, np.inf])
    b = Interval([1.0, -1.0, -np.inf, 2.0], [2.0, 2.0, np.inf, np.inf])
    total, product, quotient = a + b, a * b, a / b
    assert (total.lo[0], total.hi[0]) == (pytest.approx(2.0), np.inf)
    assert (product.lo[1], product.hi[1]) == (-np.inf, np.inf)
    assert abs(product.lo[2]) < 1e-300 and abs(product.hi[2]) < 1e-300  # 0 * entire = 0
    assert quotient.lo[3] <= 0.0 and quotient.hi[3] == np.inf  # [2, inf] / [2, inf] = (0, inf]
    assert not np.any(product.is_empty) and not np.any(quotient.is_empty)


def test_overflow_rounds_to_the_largest_float_not_beyond() -> None:
    big = Interval.point(1e308)
    product = big * 10.0
    assert product.lo == np.finfo(np.float64).max and product.hi == np.inf
    assert (-big * 10.0).hi == -np.finfo(np.float64).max


def test_empty_intervals_propagate_and_prove_nothing() -> None:
    empty = iv.sqrt(Interval(-4.0, -1.0))
    assert bool(empty.is_empty)
    for result in (
        empty + 1.0,
        empty * 2.0,
        transcendental.sin(empty),
        transcendental.arctan2(empty, 1.0),
        empty / 3.0,
    ):
        assert bool(result.is_empty)
    assert not bool(empty.contains(0.0)) and not bool(empty.lo >= 0.0)
    assert bool(Interval(0.0, 1.0).intersect(Interval(2.0, 3.0)).is_empty)
    hull = Interval.hull(empty, Interval(1.0, 2.0))
    assert (float(hull.lo), float(hull.hi)) == (1.0, 2.0)


# -- construction, shape and measures ---------------------------------------------------------


@pytest.mark.parametrize(
    ("lo", "hi"),
    [([0.0, 2.0], [1.0, 1.0]), (np.nan, 1.0), (np.inf, np.inf), (-np.inf, -np.inf)],
)
def test_construction_rejects_reversed_or_half_empty_ends(lo: object, hi: object) -> None:
    with pytest.raises(ValueError, match="Interval ends at index"):
        Interval(lo, hi)


def test_intervals_are_immutable() -> None:
    source = np.array([0.0, 1.0])
    box = Interval(source, source + 1.0)
    source[0] = 5.0  # the constructor copied
    assert box.lo[0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        box.lo[0] = 3.0
    with pytest.raises(AttributeError, match="immutable"):
        box.lo = np.zeros(2)  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        (box + 1.0).hi[0] = 0.0
    with pytest.raises(TypeError, match="ambiguous"):
        bool(box)


def test_indexing_reshaping_and_joining_follow_numpy() -> None:
    box = Interval(np.arange(6.0).reshape(2, 3), np.arange(6.0).reshape(2, 3) + 0.5)
    assert box[..., None].shape == (2, 3, 1)
    assert box[1].shape == (3,) and float(box[1, 2].lo) == 5.0
    masked = box[box.lo > 2.5]
    np.testing.assert_array_equal(masked.lo, [3.0, 4.0, 5.0])
    assert box.reshape(3, 2).shape == (3, 2) and box.reshape(-1).shape == (6,)
    assert box[0].broadcast_to((4, 3)).shape == (4, 3)
    assert iv.concatenate([box, box[:1]]).shape == (3, 3)
    stacked = iv.stack([box[:, 0], 7.0], axis=-1)
    assert stacked.shape == (2, 2) and float(stacked.lo[1, 1]) == 7.0
    assert len(box) == 2 and box.size == 6 and box.ndim == 2


def test_arrays_on_the_left_defer_to_the_interval() -> None:
    box = Interval([1.0, 2.0], [1.5, 2.5])
    for result in (np.array([2.0, 3.0]) * box, np.float64(2.0) * box, np.ones(2) - box):
        assert isinstance(result, Interval)
    assert (np.ones((3, 1)) + box).shape == (3, 2)


def test_measures() -> None:
    box = Interval([-1.0, 2.0, -3.0, -np.inf], [3.0, 5.0, -2.0, np.inf])
    np.testing.assert_array_equal(box.mag, [3.0, 5.0, 3.0, np.inf])
    np.testing.assert_array_equal(box.mig, [0.0, 2.0, 2.0, 0.0])
    np.testing.assert_array_equal(box.contains_zero(), [True, False, False, True])
    np.testing.assert_array_equal(box.contains(2.5), [True, True, False, True])
    assert np.all(box.contains(box.mid))
    assert box.mid[3] == 0.0
    finite = box[:3]
    assert np.all(finite.mid - finite.rad <= finite.lo) and np.all(
        finite.mid + finite.rad >= finite.hi
    )
    assert np.all(finite.width >= finite.hi - finite.lo)
    assert bool(Interval(0.0, 10.0).contains(Interval(1.0, 2.0)))
    assert not bool(Interval(0.0, 10.0).contains(Interval(1.0, 20.0)))


def test_integer_powers_are_tight() -> None:
    box = Interval([-2.0, 1.0, -3.0], [1.0, 2.0, -1.0])
    cube, fourth = box**3, box**4
    assert (cube.lo[0], cube.hi[0]) == (pytest.approx(-8.0), pytest.approx(1.0))
    assert fourth.lo[0] <= 0.0 <= fourth.lo[0] + 1e-300 and fourth.hi[0] == pytest.approx(16.0)
    assert (fourth.lo[2], fourth.hi[2]) == (pytest.approx(1.0), pytest.approx(81.0))
    inverse = box[1] ** -2
    assert inverse.lo == pytest.approx(0.25) and inverse.hi == pytest.approx(1.0)


def test_the_floating_point_environment_is_the_default_one_the_rounding_assumes() -> None:
    """Round to nearest and no flush-to-zero (a library built with -ffast-math can set it)."""
    smallest = np.nextafter(0.0, 1.0)  # 2**-1074, a subnormal
    assert np.array([smallest]) * 1.0 > 0.0  # not flushed (DAZ) in a numpy loop
    assert np.array([2.0**-1022]) * 0.5 > 0.0  # a subnormal result is kept (FTZ)
    tie = np.array([1.0]) + 2.0**-53  # exactly half an ulp above 1: to nearest (even) is 1
    assert tie[0] == 1.0 and (np.array([1.0]) + 2.0**-52)[0] > 1.0
    assert (np.array([-1.0]) - 2.0**-53)[0] == -1.0  # not rounded toward -inf either
    assert float((Interval.point(0.0) + smallest).hi) > smallest  # the subnormal step works


def test_zero_times_the_entire_line_broadcasts_in_either_order() -> None:
    """[0, 0] (B, k) times [-inf, inf] (B, 1) is [0, 0] (rounded outward) in either order; the
    entire factor first used to raise numpy's broadcast error (the red team: a spring-only
    tolerance's zero gradient times an unbounded J^-T entry, exit 3)."""
    entire = Interval(np.full((2, 1), -np.inf), np.full((2, 1), np.inf))
    zeros = Interval(np.zeros((2, 3)), np.zeros((2, 3)))
    for product in (entire * zeros, zeros * entire):
        assert product.lo.shape == (2, 3)
        assert np.all(product.lo <= 0.0) and np.all(product.hi >= 0.0)
        assert np.all(np.isfinite(product.lo)) and np.all(np.abs(product.hi) < 1e-300)
