"""The compiled interval operations (numba, issue 24 item 2) are bit-identical to the numpy layer.

Every compiled operation (``+ - * /`` with Interval and number operands on either side,
``square``, ``sqrt`` and what is built on them) is compared with the numpy layer's result on
batches of intervals with every edge case the layer handles (signed zeros, subnormals, the
largest doubles, infinite ends, empty intervals, intervals containing 0, thin intervals) and in
the broadcasting shapes the certifier uses: the same doubles bit for bit (the sign of a zero
included), NaN in the same places. Independently of the numpy layer, a sample of compiled
results is checked to contain python-flint's arb values; and the certifier's certificate on a
small case is the same with either layer. Skipped where numba is not installed.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest
from flint import arb

from preloadcli.core import intervals as iv
from preloadcli.core.certifier_problem import Budget
from preloadcli.core.intervals import Interval
from tests.conftest import SPECS

pytest.importorskip("numba")

MAX = float(np.finfo(np.float64).max)
#: Ends of the edge-case intervals: zeros of both signs, subnormals, the smallest normal,
#: tiny, ordinary, huge and the largest doubles, infinities.
EDGES = [
    0.0,
    -0.0,
    5e-324,
    -5e-324,
    2.2250738585072014e-308,
    -1e-310,
    1e-300,
    -3e-200,
    1e-16,
    0.5,
    -1.0,
    1.0,
    3.0,
    -7.25,
    np.pi,
    1e15,
    1e154,
    -1e200,
    1e300,
    MAX,
    -MAX,
    np.inf,
    -np.inf,
]


@pytest.fixture
def layer() -> Iterator[Callable[[str], None]]:
    """Switch the interval layer's implementation; the environment's afterwards."""
    yield iv.use
    iv.use(None)


def edge_intervals(rng: np.random.Generator, n: int) -> Interval:
    """``n`` intervals whose ends are edge cases or random doubles of every magnitude, with
    empty, thin and zero-containing intervals among them."""
    pool = np.array(EDGES)
    random = rng.standard_normal(n) * 10.0 ** rng.uniform(-320.0, 308.0, n)
    first = np.where(rng.random(n) < 0.5, rng.choice(pool, n), random)
    second = np.where(rng.random(n) < 0.5, rng.choice(pool, n), rng.standard_normal(n))
    second = np.where(rng.random(n) < 0.15, first, second)  # thin
    with np.errstate(invalid="ignore"):
        lo, hi = np.fmin(first, second), np.fmax(first, second)
    lo = np.where(lo == np.inf, MAX, lo)
    hi = np.where(hi == -np.inf, -MAX, hi)
    empty = rng.random(n) < 0.05
    return Interval(np.where(empty, np.nan, lo), np.where(empty, np.nan, hi))


def numbers(rng: np.random.Generator, n: int) -> np.ndarray:
    """Float operands: edge cases (NaN among them) and random doubles."""
    pool = np.array([*EDGES, np.nan])
    random = rng.standard_normal(n) * 10.0 ** rng.uniform(-300.0, 300.0, n)
    return np.where(rng.random(n) < 0.5, rng.choice(pool, n), random)


def both_layers(layer: Callable[[str], None], operation: Callable[[], Any]) -> tuple[Any, Any]:
    """``operation()`` with the numpy layer, then with the compiled one; no warnings either."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        layer("numpy")
        reference = operation()
        layer("compiled")
        assert iv.implementation() == "compiled"
        fast = operation()
    return reference, fast


def assert_identical(reference: Any, fast: Any) -> None:
    """The same doubles bit for bit (signed zeros too), NaN in the same places."""
    if isinstance(reference, Interval):
        assert isinstance(fast, Interval)
        assert_identical(reference.lo, fast.lo)
        assert_identical(reference.hi, fast.hi)
        return
    reference, fast = np.asarray(reference), np.asarray(fast)
    assert reference.shape == fast.shape and fast.dtype == np.float64
    nan = np.isnan(reference)
    assert np.array_equal(nan, np.isnan(fast)), np.argwhere(nan != np.isnan(fast))[:5]
    same = reference.view(np.uint64) == fast.view(np.uint64)
    wrong = ~same & ~nan
    assert not wrong.any(), [(reference[i], fast[i]) for i in map(tuple, np.argwhere(wrong)[:5])]


BINARY: dict[str, Callable[[Any, Any], Any]] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "div": lambda a, b: a / b,
}


@pytest.mark.parametrize("name", sorted(BINARY))
@pytest.mark.parametrize("seed", range(3))
def test_interval_with_interval_is_bit_identical(
    layer: Callable[[str], None], name: str, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    a, b = edge_intervals(rng, 4000), edge_intervals(rng, 4000)
    operation = BINARY[name]
    assert_identical(*both_layers(layer, lambda: operation(a, b)))
    assert_identical(*both_layers(layer, lambda: operation(b, a)))


def test_every_pair_of_edge_intervals_is_bit_identical(layer: Callable[[str], None]) -> None:
    """All pairs of intervals with edge-case ends, each operation on every pair."""
    ends = [(lo, hi) for lo in EDGES for hi in EDGES if lo <= hi and lo < np.inf and hi > -np.inf]
    ends += [(np.nan, np.nan), (-np.inf, np.inf), (-0.0, 0.0), (0.0, 0.0), (-0.0, -0.0)]
    lo, hi = np.array(ends).T
    box = Interval(lo, hi)
    a, b = box.reshape(-1, 1), box.reshape(1, -1)  # broadcast: every pair
    for operation in BINARY.values():
        assert_identical(*both_layers(layer, lambda op=operation: op(a, b)))
    for unary in (iv.square, iv.sqrt, abs, lambda x: x**3, lambda x: x**-2, lambda x: 2.0 / x):
        assert_identical(*both_layers(layer, lambda f=unary: f(box)))


OPERANDS: dict[str, Callable[[np.ndarray], Any]] = {
    "float": lambda v: float(v[1]),
    "zero": lambda v: 0.0,
    "negative zero": lambda v: -0.0,
    "infinity": lambda v: np.inf,
    "nan": lambda v: np.nan,
    "int": lambda v: 3,
    "huge int": lambda v: 2**60 + 1,
    "numpy scalar": lambda v: np.float64(v[2]),
    "float array": lambda v: v,
    "float32 array": lambda v: v.astype(np.float32),
    "int array": lambda v: np.arange(v.size) - 7,
    "thin interval": lambda v: Interval.point(np.where(np.isinf(v), -0.0, v)),
    "0-d interval": lambda v: Interval(-0.5, 2.0),
}


@pytest.mark.parametrize("kind", sorted(OPERANDS))
@pytest.mark.parametrize("name", sorted(BINARY))
def test_numbers_on_either_side_are_bit_identical(
    layer: Callable[[str], None], kind: str, name: str
) -> None:
    rng = np.random.default_rng(7)
    a = edge_intervals(rng, 2000)
    with np.errstate(over="ignore", invalid="ignore"):
        other = OPERANDS[kind](numbers(rng, 2000))
    operation = BINARY[name]
    assert_identical(*both_layers(layer, lambda: operation(a, other)))
    assert_identical(*both_layers(layer, lambda: operation(other, a)))


#: Shapes the certifier combines: boxes, boxes by outputs, by derivative directions, and
#: values made to broadcast against gradients (``trailing``).
SHAPES = [
    ((70,), ()),
    ((70,), (70,)),
    ((70, 3), (70, 1)),
    ((70, 1), (70, 3)),
    ((70, 3, 4), (70, 3, 1)),
    ((70, 3, 4), (3, 4)),
    ((), (70, 2)),
    ((), ()),
    ((0,), ()),
    ((0, 3), (0, 1)),
]


@pytest.mark.parametrize(("left", "right"), SHAPES)
def test_broadcasting_shapes_are_bit_identical(
    layer: Callable[[str], None], left: tuple[int, ...], right: tuple[int, ...]
) -> None:
    rng = np.random.default_rng(11)
    a = edge_intervals(rng, max(1, int(np.prod(left))))[: int(np.prod(left))].reshape(left)
    b = edge_intervals(rng, max(1, int(np.prod(right))))[: int(np.prod(right))].reshape(right)
    view = edge_intervals(rng, 140)[::2].reshape(70)  # strided ends
    for operation in BINARY.values():
        assert_identical(*both_layers(layer, lambda op=operation: op(a, b)))
        if left == (70,):
            assert_identical(*both_layers(layer, lambda op=operation: op(view, b)))


@pytest.mark.parametrize("seed", range(3))
def test_square_sqrt_and_the_functions_built_on_them_are_bit_identical(
    layer: Callable[[str], None], seed: int
) -> None:
    rng = np.random.default_rng(20 + seed)
    x, y = edge_intervals(rng, 3000), edge_intervals(rng, 3000)
    for function in (
        iv.square,
        iv.sqrt,
        lambda v: v**2,
        lambda v: v**5,
        lambda v: v**-1,
        lambda v: iv.hypot(v, y),
        lambda v: iv.sqrt(iv.square(v) + 1.0),
        lambda v: (v * y - 2.5) / (y + 0.5),
    ):
        assert_identical(*both_layers(layer, lambda f=function: f(x)))


@pytest.mark.parametrize("seed", range(3))
def test_dual_products_fused_are_bit_identical(layer: Callable[[str], None], seed: int) -> None:
    """The product rule of two duals (one compiled pass, ``intervals.product_rule``) gives the
    numpy layer's value and gradient, with Interval, thin and float components."""
    from preloadcli.core.dual import Dual

    rng = np.random.default_rng(40 + seed)
    a, b = edge_intervals(rng, 300), edge_intervals(rng, 300)
    da, db = edge_intervals(rng, 900).reshape(300, 3), edge_intervals(rng, 900).reshape(300, 3)
    floats = rng.standard_normal(300)
    pairs = [
        (Dual(a, da), Dual(b, db)),
        (Dual(a, da), Dual(Interval.point(floats), db)),
        (Dual(floats, rng.standard_normal((300, 3))), Dual(b, db)),
        (Dual(b, db), Dual(floats, np.zeros((300, 3)))),
        # a float gradient times a float value beside Intervals (review of issue 24)
        (Dual(a, rng.standard_normal((300, 3))), Dual(floats, db)),
    ]
    for x, y in pairs:
        for first, second in ((x, y), (y, x)):
            reference, fast = both_layers(layer, lambda f=first, s=second: f * s)
            assert_identical(reference.value, fast.value)
            assert_identical(reference.grad, fast.grad)


def test_compiled_operations_leave_numpy_warnings_as_they_were(
    layer: Callable[[str], None],
) -> None:
    """The compiled operations ignore floating-point errors for their own call only."""
    layer("compiled")
    ends = Interval([-np.inf, 0.0], [np.inf, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ends * Interval.entire((2,))
        ends / ends
    with pytest.warns(RuntimeWarning, match="invalid value"):
        np.array([np.inf]) - np.inf


def test_the_setting_chooses_the_layer_and_rejects_unknown_names(
    layer: Callable[[str], None], monkeypatch: pytest.MonkeyPatch
) -> None:
    layer("numpy")
    iv.accelerate()
    assert iv.implementation() == "numpy"
    layer("compiled")
    assert iv.implementation() == "compiled"
    with pytest.raises(ValueError, match="interval implementation 'fast'"):
        iv.use("fast")
    iv.use(None)
    monkeypatch.setenv("PRELOADCLI_INTERVALS", "numpy")
    assert not iv.accelerate() and iv.implementation() == "numpy"
    monkeypatch.setenv("PRELOADCLI_INTERVALS", "gpu")
    with pytest.raises(ValueError, match="PRELOADCLI_INTERVALS='gpu'"):
        iv.accelerate()
    monkeypatch.setenv("PRELOADCLI_INTERVALS", "auto")
    assert iv.accelerate() and iv.implementation() == "compiled"


# -- against arb: the compiled results contain the true values ----------------------------------

ARB: dict[str, Callable[[arb, arb], arb]] = {
    "add": lambda p, q: p + q,
    "sub": lambda p, q: p - q,
    "mul": lambda p, q: p * q,
    "div": lambda p, q: p / q,
}


@pytest.mark.usefixtures("arb_precision")
@pytest.mark.parametrize("name", sorted(ARB))
def test_compiled_results_contain_arb_values(layer: Callable[[str], None], name: str) -> None:
    """At the corners and at random points of random bounded boxes, arb's value of each
    operation lies in the compiled enclosure (arb at 200 bits: exact far below an ulp)."""
    layer("compiled")
    rng = np.random.default_rng(30)
    centre = rng.uniform(-10.0, 10.0, (2, 150))
    width = 10.0 ** rng.uniform(-16.0, 0.5, (2, 150))
    width[:, ::7] = 0.0
    a = Interval(centre[0] - width[0], centre[0] + width[0])
    b = Interval(centre[1] - width[1], centre[1] + width[1])
    ours = BINARY[name](a, b)
    for i in range(150):
        alo, ahi, blo, bhi = (float(v[i]) for v in (a.lo, a.hi, b.lo, b.hi))
        if name == "div" and blo <= 0.0 <= bhi:
            assert ours.lo[i] == -np.inf and ours.hi[i] == np.inf
            continue
        points = [(p, q) for p in (alo, ahi) for q in (blo, bhi)]
        points += list(zip(rng.uniform(alo, ahi, 6), rng.uniform(blo, bhi, 6), strict=True))
        for p, q in points:
            value = ARB[name](arb(float(p)), arb(float(q)))
            assert arb(float(ours.lo[i])) <= value <= arb(float(ours.hi[i])), (name, i, p, q)


@pytest.mark.usefixtures("arb_precision")
def test_compiled_square_and_sqrt_contain_arb_values(layer: Callable[[str], None]) -> None:
    layer("compiled")
    rng = np.random.default_rng(31)
    lo = rng.uniform(-3.0, 5.0, 200)
    box = Interval(lo, lo + 10.0 ** rng.uniform(-16.0, 0.5, 200))
    squared, root = iv.square(box), iv.sqrt(box)
    for i in range(200):
        for p in (float(box.lo[i]), float(box.hi[i]), *rng.uniform(box.lo[i], box.hi[i], 6)):
            assert arb(float(squared.lo[i])) <= arb(p) ** 2 <= arb(float(squared.hi[i]))
            if p >= 0.0:
                assert arb(float(root.lo[i])) <= arb(p).sqrt() <= arb(float(root.hi[i]))


# -- the certifier: the same certificate with either layer --------------------------------------


def same_value(reference: Any, fast: Any) -> bool:
    """Equal values, arrays equal element for element (NaN in the same places)."""
    if dataclasses.is_dataclass(reference) and not isinstance(reference, type):
        return type(reference) is type(fast) and all(
            same_value(getattr(reference, f.name), getattr(fast, f.name))
            for f in dataclasses.fields(reference)
        )
    if isinstance(reference, np.ndarray) or isinstance(fast, np.ndarray):
        return np.array_equal(np.asarray(reference), np.asarray(fast), equal_nan=True)
    if isinstance(reference, tuple | list):
        return len(reference) == len(fast) and all(map(same_value, reference, fast))
    return bool(reference == fast)


def test_the_certificate_is_the_same_with_either_layer(
    layer: Callable[[str], None], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The paper's circle with the Table 2 design (a few hundred boxes): every field of the
    certificate but its timings is the same with the compiled layer, with the fused tapes from
    the first box (core/tape.py) and with the numpy layer."""
    from preloadcli.analysis.certification import certify_design
    from preloadcli.core.compiled_intervals import FUSED_VARIABLE
    from preloadcli.spec import load_spec

    loaded = load_spec(SPECS / "wei-simaan-2010-path.yaml")
    preloads = np.array([0.6048, 0.8102, 0.9913])  # Table 2 [N m]
    home = np.array([0.01, 0.0, 0.0])
    certificates = []
    for name, fused in (("numpy", "never"), ("compiled", "never"), ("compiled", "always")):
        monkeypatch.setenv(FUSED_VARIABLE, fused)
        layer(name)
        certificates.append(certify_design(loaded, preloads, home).certificate)
        assert iv.implementation() == name
    reference, *others = certificates
    assert reference.boxes > 100
    for fast in others:
        for field in dataclasses.fields(reference):
            if field.name not in ("seconds", "enclosure_seconds"):
                assert same_value(getattr(reference, field.name), getattr(fast, field.name)), (
                    field.name
                )


def test_the_enclosures_engage_the_compiled_layer_once_they_have_run_long_enough(
    layer: Callable[[str], None], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Under ``auto`` the certifier starts on the numpy layer; the enclosures switch to the
    compiled one once they have taken ``SETTINGS.compile_after`` seconds in the process."""
    from preloadcli.analysis.certification import certify_design
    from preloadcli.core import box_quantities
    from preloadcli.spec import load_spec

    monkeypatch.delenv("PRELOADCLI_INTERVALS", raising=False)
    monkeypatch.setattr(box_quantities, "_numba_loaded", lambda: False)  # as if not loaded
    layer("auto")
    loaded = load_spec(SPECS / "wei-simaan-2010-path.yaml")
    design = (np.array([0.6048, 0.8102, 0.9913]), np.array([0.01, 0.0, 0.0]))
    budget = Budget(max_boxes=64)
    spent = box_quantities._ENGAGE.seconds
    never = dataclasses.replace(box_quantities.SETTINGS, compile_after=spent + 1e9)
    monkeypatch.setattr(box_quantities, "SETTINGS", never)
    certify_design(loaded, *design, budget=budget)
    assert iv.implementation() == "numpy"
    assert box_quantities._ENGAGE.seconds > spent  # the enclosures' time is counted
    at_once = dataclasses.replace(box_quantities.SETTINGS, compile_after=0.0)
    monkeypatch.setattr(box_quantities, "SETTINGS", at_once)
    certify_design(loaded, *design, budget=budget)
    assert iv.implementation() == "compiled"


def test_a_product_of_two_floats_in_the_product_rule_is_rounded_outward(
    layer: Callable[[str], None],
) -> None:
    """``da * b + a * db`` with ``da`` and ``b`` floats: their product rounds to nearest, and a
    cancellation against ``a * db`` would expose that half ulp unless it is rounded outward.
    Both layers enclose the exact sum (by fractions)."""
    from fractions import Fraction

    da = np.array([[1.0 + 2.0**-30]])
    b = np.array([1.0 + 2.0**-30])
    a = Interval([-1.0], [-1.0])
    db = Interval([[1.0 + 2.0**-29]], [[1.0 + 2.0**-29]])
    exact = Fraction(1.0 + 2.0**-30) ** 2 - Fraction(1.0 + 2.0**-29)  # 2**-60
    for name in ("numpy", "compiled"):
        layer(name)
        result = iv.product_rule(da, b, a, db)
        assert isinstance(result, Interval)
        assert Fraction(float(result.lo[0, 0])) <= exact <= Fraction(float(result.hi[0, 0])), name
