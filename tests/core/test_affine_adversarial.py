"""Adversarial review of the affine forms (:mod:`preloadcli.core.affine`) and of how the
certifier combines them with the centred form (:func:`~preloadcli.core.enclosure.combined`).

The randomized campaign draws expression trees over every operation the model code uses
(arithmetic with floats, arrays and Intervals on either side, sqrt, square, sin, cos, arctan,
arctan2 with and without ``near``, absolute, minimum, maximum, hypot, integer powers, stack and
indexing), over boxes of 1 to 25 parameters with widths from 1e-12 to 1, touching 0 from
either side, across 0, and thin; and checks every value computed by python-flint's arb (200
bits) at corners and random points against both statements the certifier relies on: the
value is in ``enclosure``, and in ``centre + sum_j gradient_j (u_j - mid_j)``. No
RuntimeWarning may escape. The xfail tests are the reproducers of what the review found.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
from flint import arb

from preloadcli.core import numeric
from preloadcli.core.design_rows import effort_row
from preloadcli.core.enclosure import affine_form, centred_form, combined
from preloadcli.core.intervals import Interval

pytestmark = pytest.mark.usefixtures("arb_precision")

UNARY = ["sqrt", "square", "sin", "cos", "arctan", "abs", "neg", "recip"]
UNARY += ["pow0", "pow1", "pow2", "pow3"]
BINARY = ["+", "-", "*", "/", "min", "max", "hypot", "atan2", "atan2near", "stack"]
Node = tuple[Any, ...]


class Undecided(Exception):
    """The reference value is not defined (or not decided) at this point."""


def tree(rng: np.random.Generator, k: int, depth: int, batch: int) -> Node:
    """A random expression: ("var", j), ("const", value, kind) or (op, children...)."""
    if depth == 0 or rng.random() < 0.25:
        if rng.random() < 0.6:
            return ("var", int(rng.integers(k)))
        kind = str(rng.choice(["float", "array", "interval"]))
        scale = 10.0 ** rng.uniform(-3, 1)
        if kind == "float":
            return ("const", float(rng.normal() * scale), kind)
        if kind == "array":
            return ("const", rng.normal(size=batch) * scale, kind)
        lo = rng.normal(size=batch) * scale
        return ("const", (lo, lo + rng.uniform(0, 1e-3, size=batch) * scale), kind)
    if rng.random() < 0.45:
        return (str(rng.choice(UNARY)), tree(rng, k, depth - 1, batch))
    op = str(rng.choice(BINARY))
    a, b = tree(rng, k, depth - 1, batch), tree(rng, k, depth - 1, batch)
    if op == "atan2near":
        return (op, a, b, float(rng.uniform(-7, 7)))
    if op == "stack":
        return (op, a, b, int(rng.integers(3)))
    return (op, a, b)


def evaluate(node: Node, xp: Any, u: Any) -> Any:
    """The expression in a namespace (numeric, on Affine forms, floats or Intervals)."""
    op = node[0]
    if op == "var":
        return u[node[1]]
    if op == "const":
        return Interval(*node[1]) if node[2] == "interval" else node[1]
    a = evaluate(node[1], xp, u)
    unary = {
        "sqrt": xp.sqrt,
        "square": xp.square,
        "sin": xp.sin,
        "cos": xp.cos,
        "arctan": xp.arctan,
        "abs": xp.absolute,
        "neg": lambda v: -v,
        "recip": lambda v: 1.0 / v,
    }
    if op in unary:
        return unary[op](a)
    if op.startswith("pow"):
        return a ** int(op[3:])
    b = evaluate(node[2], xp, u)
    if op == "stack":  # a (B, 3) value, broadcast with a (3,) array, one component taken
        joined = xp.stack([a, b, a - b], axis=-1) * np.array([1.0, -0.5, 2.0])
        return joined[..., node[3]]
    binary = {
        "+": lambda: a + b,
        "-": lambda: a - b,
        "*": lambda: a * b,
        "/": lambda: a / b,
        "min": lambda: xp.minimum(a, b),
        "max": lambda: xp.maximum(a, b),
        "hypot": lambda: xp.hypot(a, b),
        "atan2": lambda: xp.arctan2(a, b),
        "atan2near": lambda: xp.arctan2(a, b, near=node[3]),
    }
    return binary[op]()


def has_variable(node: Node) -> bool:
    if node[0] in ("var", "const"):
        return node[0] == "var"
    return any(has_variable(child) for child in node[1:] if isinstance(child, tuple))


def reference(node: Node, u: list[arb], b: int, pick: int) -> arb:
    """The exact value at batch element ``b`` (an Interval constant at its lo, hi or middle).

    Constant subexpressions are the model's own floats (as the model code computes them)."""
    op = node[0]
    if op == "var":
        return u[node[1]]
    if not has_variable(node):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            value = evaluate(node, numeric, [])
        if isinstance(value, Interval):
            lo, hi = np.broadcast_to(value.lo, (3,))[b], np.broadcast_to(value.hi, (3,))[b]
            value = [lo, hi, 0.5 * lo + 0.5 * hi][pick]
        value = float(np.broadcast_to(value, (3,))[b])
        if not np.isfinite(value):
            raise Undecided
        return arb(value)
    a = reference(node[1], u, b, pick)
    if op == "sqrt":
        if a == 0:
            return arb(0)
        if not a > 0:
            raise Undecided
        return a.sqrt()
    if op in ("abs", "recip") and a.contains(0) and not a == 0:
        raise Undecided
    simple = {
        "square": lambda: a * a,
        "sin": lambda: a.sin(),
        "cos": lambda: a.cos(),
        "arctan": lambda: a.atan(),
        "abs": lambda: abs(a),
        "neg": lambda: -a,
        "recip": lambda: 1 / a,
    }
    if op in simple:
        if op == "recip" and a == 0:
            raise Undecided
        return simple[op]()
    if op.startswith("pow"):
        return a ** int(op[3:])
    c = reference(node[2], u, b, pick)
    if op == "stack":
        return [a, -0.5 * c, 2 * (a - c)][node[3]]
    if op == "/":
        if c.contains(0):
            raise Undecided
        return a / c
    if op in ("min", "max"):
        if (a - c).contains(0) and not a == c:
            raise Undecided
        return (a if a <= c else c) if op == "min" else (a if a >= c else c)
    if op == "hypot":
        return (a * a + c * c).sqrt()
    if op in ("+", "-", "*"):
        return {"+": a + c, "-": a - c, "*": a * c}[op]
    if a.contains(0) and c.contains(0):
        raise Undecided
    angle = arb.atan2(a, c)
    if op == "atan2":
        # documented: across the negative x axis the Interval's branch may differ by 2 pi
        if not abs(angle) < 1.5:
            raise Undecided
        return angle
    turns = (node[3] - angle) / (2 * arb.pi())
    n = round(float(turns.mid()))
    if not abs(turns - n) < 0.5:  # the float rule's rounding undecided
        raise Undecided
    return angle + n * 2 * arb.pi()


def random_box(rng: np.random.Generator, k: int, batch: int) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.empty((batch, k)), np.empty((batch, k))
    for j in range(k):
        centre = rng.normal(size=batch) * 10.0 ** rng.uniform(-2, 1)
        width = 10.0 ** rng.uniform(-12, 0, size=batch)
        r = rng.random()
        if r < 0.15:  # touching 0 from above
            lo[:, j], hi[:, j] = 0.0, width
        elif r < 0.25:  # touching 0 from below
            lo[:, j], hi[:, j] = -width, 0.0
        elif r < 0.35:  # across 0
            share = rng.uniform(0, 1, size=batch)
            lo[:, j], hi[:, j] = -share * width, (1 - share) * width
        elif r < 0.45:  # thin
            lo[:, j] = hi[:, j] = centre
        else:
            lo[:, j], hi[:, j] = centre - width / 2, centre + width / 2
    return lo, hi


def violations(
    form: Any, nodes: list[Node], lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator
) -> list[str]:
    """Points where an arb value is certainly outside ``enclosure`` or the linear bound."""
    batch, k = lo.shape
    mids = np.stack([Interval(lo[:, j], hi[:, j]).mid for j in range(k)], -1)
    found = []
    for p in range(6):
        if p < 3:
            u = np.where(rng.random(size=(batch, k)) < 0.5, lo, hi)  # corners
        else:
            u = np.clip(lo + rng.random(size=(batch, k)) * (hi - lo), lo, hi)
        pick = int(rng.integers(3))
        for b in range(batch):
            point = [arb(float(u[b, j])) for j in range(k)]
            for n, node in enumerate(nodes):
                try:
                    value = reference(node, point, b, pick)
                except Undecided:
                    continue
                if not value.is_finite():
                    continue
                enc_lo, enc_hi = form.enclosure[n].lo[b], form.enclosure[n].hi[b]
                if np.isnan(enc_lo) or np.isnan(enc_hi):
                    continue  # no statement (test_a_nan_form_does_not_hide_the_other_form)
                if value < arb(float(enc_lo)) or value > arb(float(enc_hi)):
                    found.append(f"enclosure {n} {node} at {u[b].tolist()}")
                    continue
                centre, gradient = form.centre[n], form.gradient[n]
                c_lo, c_hi, g_lo, g_hi = centre.lo[b], centre.hi[b], gradient.lo[b], gradient.hi[b]
                bounds = np.concatenate([[c_lo, c_hi], g_lo, g_hi])
                if not np.all(np.isfinite(bounds)):
                    continue
                low, high = arb(float(c_lo)), arb(float(c_hi))
                for j in range(k):
                    step = point[j] - arb(float(mids[b, j]))
                    ends = sorted([arb(float(g_lo[j])) * step, arb(float(g_hi[j])) * step])
                    low, high = low + ends[0], high + ends[1]
                if value < low or value > high:
                    found.append(f"linear bound {n} {node} at {u[b].tolist()}")
    return found


@pytest.mark.parametrize("seed", [11, 12])
def test_random_expressions_the_affine_and_combined_forms_contain_the_arb_values(
    seed: int,
) -> None:
    rng = np.random.default_rng(seed)
    batch, checked, found = 3, 0, []
    for _ in range(45):
        k = int(rng.integers(1, 26))
        nodes = [tree(rng, k, int(rng.integers(1, 6)), batch) for _ in range(3)]
        lo, hi = random_box(rng, k, batch)
        box = [Interval(lo[:, j], hi[:, j]) for j in range(k)]

        def function(xp: Any, *u: Any, nodes: list[Node] = nodes) -> list[Any]:
            return [evaluate(node, xp, u) + np.zeros(batch) for node in nodes]

        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                affine = affine_form(function, box)
            except ValueError:  # test_a_half_unbounded_operand_does_not_crash_the_affine_form
                continue
            with np.errstate(all="ignore"):  # the float constants of a random tree
                centred = centred_form(function, box)
            both = combined(centred, affine, 0.5 * (hi - lo))
        found += violations(affine, nodes, lo, hi, rng)
        found += violations(both, nodes, lo, hi, rng)
        checked += 1
    assert checked > 30
    assert not found, found[:5]


# --- reproducers -----------------------------------------------------------------------------


def _effort_parts(xp: Any, u1: Any, *s_parts: Any) -> list[Any]:
    """A toy of the certifier's effort terms at one actuator: offset ``B = -1/u1`` (concave:
    its centred form is narrower), one coefficient ``A = (sum s)^2`` and ``worst = B - A z_ref``
    at ``z_ref = 1`` (both narrower as affine forms): the combined form takes ``B``'s centre
    from the centred form but ``worst``'s gradient from the affine form."""
    offset = -1.0 / u1
    coefficient = xp.square(sum(s_parts))
    return [offset, coefficient, offset - coefficient * 1.0]


def test_a_design_row_from_a_combined_form_bounds_the_effort() -> None:
    """The row of design_rows.design_rows (its :func:`effort_row`, the code the certifier runs)
    over one box at the reference design, against the true effort at the box's corners. The
    review found rows built from one output's centre and another's gradient (offsets from one
    form, 'worst' from the other): -4.75 against a true -5 here; on the singularity spec with
    tolerances 0.5 mm / 10 % / 1 deg about 3 % of the boxes took the outputs from two forms."""
    lo = np.array([[1.0, -0.5, -0.5, -0.5, -0.5]])
    hi = np.array([[3.0, 0.5, 0.5, 0.5, 0.5]])
    box = [Interval(lo[:, j], hi[:, j]) for j in range(5)]
    radius = 0.5 * (hi - lo)
    form = combined(centred_form(_effort_parts, box), affine_form(_effort_parts, box), radius)
    coefficient, worst = form.centre[1], form.centre[2]
    z = np.array([1.0, 0.0, 0.0])  # the reference design itself (rho = 0)
    spread = np.sum(form.gradient[2].mag * radius, axis=-1)
    a_spread = np.sum(form.gradient[1].mag * radius, axis=-1)
    a_mid = np.stack([coefficient.mid, 0 * coefficient.mid, 0 * coefficient.mid], -1)
    a_rad = np.stack([coefficient.rad, 0 * coefficient.rad, 0 * coefficient.rad], -1)
    a_spread3 = np.stack([a_spread, 0 * a_spread, 0 * a_spread], -1)
    right = effort_row(worst, spread, a_mid, a_rad, a_spread3, z, np.zeros(3))
    row = right - a_mid @ z  # the least effort the row allows at z
    corners = np.array([[1.0, 0.5, 0.5, 0.5, 0.5], [3.0, 0.5, 0.5, 0.5, 0.5]])
    effort = -1.0 / corners[:, 0] - np.sum(corners[:, 1:], axis=-1) ** 2 * z[0]
    assert np.all(row <= effort.min()), (row, effort.min())


@pytest.mark.parametrize(
    "function",
    [
        lambda xp, u: [1.0 / xp.abs(1.0 / u)],
        lambda xp, u: [xp.sin(xp.sqrt(1.0 / u))],
        lambda xp, u: [xp.arctan2(1.0, xp.abs(1.0 / u), near=0.5)],
    ],
    ids=["1/abs(1/u)", "sin(sqrt(1/u))", "arctan2(1, abs(1/u))"],
)
def test_a_half_unbounded_operand_does_not_crash_the_affine_form(function: Any) -> None:
    box = [Interval(np.array([0.0]), np.array([1.0]))]
    centred = centred_form(function, box).enclosure[0]  # the centred form copes
    assert centred.lo <= centred.hi
    affine_form(function, box)


def test_arctan_of_an_unbounded_quotient_keeps_its_natural_range() -> None:
    box = [Interval(np.array([1.0]), np.array([2.0])), Interval(np.array([-1.0]), np.array([1.0]))]
    form = affine_form(lambda xp, u, v: [xp.arctan(u / v)], box)
    assert not np.isnan(form.centre[0].lo).any()
    assert form.enclosure[0].hi <= 1.6 and form.enclosure[0].lo >= -1.6


@pytest.mark.xfail(
    strict=True,
    reason="combined() intersects the enclosures: a NaN of the centred form (sqrt over a box "
    "that reaches 0 from below) hides the affine form's bound",
)
def test_a_nan_form_does_not_hide_the_other_form() -> None:
    box = [Interval(np.array([-1e-3]), np.array([0.0]))]
    centred = centred_form(lambda xp, u: [xp.sqrt(u)], box)
    affine = affine_form(lambda xp, u: [xp.sqrt(u)], box)
    assert np.isfinite(affine.enclosure[0].hi).all()
    both = combined(centred, affine, np.array([[0.5e-3]]))
    assert not np.isnan(both.enclosure[0].hi).any()
