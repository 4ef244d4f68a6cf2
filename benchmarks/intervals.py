"""Interval enclosures of a 3-PRR leg expression: boxes per second and tightness (issue 12).

Run:  python benchmarks/intervals.py                 # N = 1e3, 1e4, 1e5 boxes
      python benchmarks/intervals.py --sizes 200 --per-box 20 --quick   # tiny, as the tests run it

The expression, for all three legs at once (a trailing axis of 3): the slider position
``q = d.u - sqrt(l^2 - (d.n)^2)`` with ``d = p + R(theta) a - c``, the leg angle
``arctan2(q u_y - d_y, q u_x - d_x)`` (unwrapped near its home value) and the three entries of
a Jacobian row ``e_x / (e.u), e_y / (e.u), (PM x e) / (e.u)``, ``e`` the unit leg vector: five
outputs, about 40 operations per leg. Boxes are
- k = 1: arcs of the 10 mm circle ``p = 0.01 (cos t, sin t)``, theta = 0, over a path parameter t;
- k = 3: boxes of (x, y, theta) in the 10 mm disk and +-5 deg.

Rows: our vectorised intervals (natural extension, centred form with k = 1 and k = 3) on N boxes
in one call; python-flint arb (ball arithmetic at 53 bits, natural) and codac 2 (natural and
centred ``AnalyticFunction`` evaluation) one box a call, timed on ``--per-box`` boxes (a per-box
loop's rate does not depend on N). A second table gives the mean width of the enclosure of q
on boxes of three widths, for the same methods.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from preloadcli.core import numeric
from preloadcli.core.architectures.prr import symmetric_legs
from preloadcli.core.enclosure import centred_enclosure, natural_enclosure
from preloadcli.core.intervals import Interval

#: The paper's robot (Sec. 6.2): slider origins c_i, slider directions u_i, platform joints a_i.
LEGS = symmetric_legs(base_radius=0.1, platform_radius=0.03, leg_length=0.05)
CENTRES = np.array([[leg.base_x, leg.base_y] for leg in LEGS])
DIRECTIONS = np.array([[np.cos(leg.direction), np.sin(leg.direction)] for leg in LEGS])
JOINTS = np.array([[leg.anchor_x, leg.anchor_y] for leg in LEGS])
LENGTH = 0.05
RADIUS = 0.01


def leg_terms(xp: Any, x: Any, y: Any, theta: Any, leg: Any = slice(None)) -> tuple[Any, ...]:
    """q, the leg angle and a Jacobian row, for legs ``leg`` (all three: a trailing axis)."""
    ux, uy = _pick(DIRECTIONS[:, 0], leg), _pick(DIRECTIONS[:, 1], leg)
    cx, cy = _pick(CENTRES[:, 0], leg), _pick(CENTRES[:, 1], leg)
    ax, ay = _pick(JOINTS[:, 0], leg), _pick(JOINTS[:, 1], leg)
    length = LENGTH
    c, s = xp.cos(theta), xp.sin(theta)
    pmx, pmy = c * ax - s * ay, s * ax + c * ay
    dx, dy = x + pmx - cx, y + pmy - cy
    du, dn = dx * ux + dy * uy, dy * ux - dx * uy
    q = du - xp.sqrt(length * length - xp.square(dn))
    lx, ly = q * ux - dx, q * uy - dy
    phi = xp.arctan2(ly, lx, near=_pick(HOME_PHI, leg))
    ex, ey = lx / length, ly / length
    eu = ex * ux + ey * uy
    return q, phi, ex / eu, ey / eu, (pmx * ey - pmy * ex) / eu


def _pick(values: np.ndarray, leg: Any) -> Any:
    """One leg's constant as a python float (for arb and codac), or the array of all three."""
    return float(values[leg]) if isinstance(leg, int) else values[leg]


def on_path(xp: Any, t: Any, leg: Any = slice(None)) -> tuple[Any, ...]:
    """The leg terms along the 10 mm circle at theta = 0 (one parameter)."""
    return leg_terms(xp, RADIUS * xp.cos(t), RADIUS * xp.sin(t), 0.0, leg)


def _home_angles() -> np.ndarray:
    """The legs' directions at the home pose (x = 10 mm on the circle), for ``near`` [rad]."""
    d = np.array([RADIUS, 0.0]) + JOINTS - CENTRES
    along = np.sum(d * DIRECTIONS, axis=-1)
    normal = d[:, 1] * DIRECTIONS[:, 0] - d[:, 0] * DIRECTIONS[:, 1]
    q = along - np.sqrt(LENGTH**2 - normal**2)
    leg = q[:, None] * DIRECTIONS - d
    return np.arctan2(leg[:, 1], leg[:, 0])


HOME_PHI = _home_angles()


def path_boxes(n: int, width: float | None = None) -> list[Interval]:
    """n equal arcs of the circle (or arcs of ``width`` around n points), shape (n, 1)."""
    if width is None:
        edges = np.linspace(0.0, 2 * np.pi, n + 1)
        return [Interval(edges[:-1], edges[1:])[:, None]]
    centres = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return [Interval(centres - width / 2, centres + width / 2)[:, None]]


def pose_boxes(n: int, width: float | None = None) -> list[Interval]:
    """n boxes of (x, y, theta) in the 10 mm disk and +-5 deg, each (n, 1)."""
    rng = np.random.default_rng(0)
    radius, angle = RADIUS * np.sqrt(rng.uniform(0, 1, n)), rng.uniform(0, 2 * np.pi, n)
    centre = [radius * np.cos(angle), radius * np.sin(angle), np.deg2rad(rng.uniform(-5, 5, n))]
    half = [5e-4, 5e-4, np.deg2rad(0.5)] if width is None else [width / 2, width / 2, width / 2]
    return [Interval(c - h, c + h)[:, None] for c, h in zip(centre, half, strict=True)]


def best_time(run: Callable[[], object], repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best


def sampled_width(
    function: Callable[..., Any], boxes: list[Interval], samples: int = 2000
) -> float:
    """Mean over boxes of the range of q at random points (and the corners) of each box."""
    rng = np.random.default_rng(1)
    corners = [np.stack([b.lo, b.hi], axis=0) for b in boxes]
    grids = np.meshgrid(*[np.arange(2)] * len(boxes), indexing="ij")
    points = [c[g.ravel()] for c, g in zip(corners, grids, strict=True)]
    points = [
        np.concatenate([p, rng.uniform(b.lo, b.hi, (samples,) + b.shape)])
        for p, b in zip(points, boxes, strict=True)
    ]
    q = function(numeric, *points)[0]
    return float(np.mean(q.max(axis=0) - q.min(axis=0)))


# -- one box at a time: python-flint and codac ------------------------------------------------


class ArbMath:
    """The namespace functions on arb balls (``near`` shifts by 2 pi like the float rule)."""

    @staticmethod
    def sqrt(a: Any) -> Any:
        return a.sqrt()

    @staticmethod
    def square(a: Any) -> Any:
        return a * a

    @staticmethod
    def sin(a: Any) -> Any:
        import flint

        return flint.arb(a).sin()

    @staticmethod
    def cos(a: Any) -> Any:
        import flint

        return flint.arb(a).cos()

    @staticmethod
    def arctan2(y: Any, x: Any, near: float | None = None) -> Any:
        import flint

        angle = flint.arb.atan2(y, x)
        if near is None:
            return angle
        return angle + round((near - float(angle.mid())) / (2 * np.pi)) * 2 * flint.arb.pi()


def arb_rows(boxes: list[Interval], count: int, repeat: int) -> list[tuple[str, float, Any]]:
    """Natural ball evaluation with python-flint, one box (and leg) at a time."""
    try:
        import flint
    except ImportError:
        return [("python-flint arb: not installed", math.nan, None)]
    flint.ctx.prec = 53
    sides = [
        [
            flint.arb(float(m), float(r))
            for m, r in zip(b.mid[:count, 0], b.rad[:count, 0], strict=True)
        ]
        for b in boxes
    ]
    function = on_path if len(boxes) == 1 else leg_terms

    def run() -> list[Any]:
        return [
            function(ArbMath, *(s[i] for s in sides), leg) for i in range(count) for leg in range(3)
        ]

    seconds = best_time(run, repeat)
    results = run()
    widths = np.array([2 * float(r[0].rad()) for r in results])
    return [(f"python-flint arb, natural, k={len(boxes)}", count / seconds, widths)]


class CodacMath:
    """The namespace functions on codac expressions (arctan2 without ``near``: principal)."""

    def __init__(self, codac: Any) -> None:
        self.codac = codac

    def sqrt(self, a: Any) -> Any:
        return self.codac.sqrt(a)

    def square(self, a: Any) -> Any:
        return self.codac.sqr(a)

    def sin(self, a: Any) -> Any:
        return math.sin(a) if isinstance(a, float) else self.codac.sin(a)

    def cos(self, a: Any) -> Any:
        return math.cos(a) if isinstance(a, float) else self.codac.cos(a)

    def arctan2(self, y: Any, x: Any, near: float | None = None) -> Any:
        return self.codac.atan2(y, x)


def codac_rows(boxes: list[Interval], count: int, repeat: int) -> list[tuple[str, float, Any]]:
    """codac 2 AnalyticFunctions of each leg's five outputs, natural and centred, a box a call."""
    try:
        import codac
    except ImportError:
        return [("codac 2: not installed (pip install codac)", math.nan, None)]
    xp = CodacMath(codac)
    k = len(boxes)
    if k == 1:
        variable = codac.ScalarVar()
        legs = [on_path(xp, variable, leg) for leg in range(3)]
        inputs = [
            codac.Interval(float(boxes[0].lo[i, 0]), float(boxes[0].hi[i, 0])) for i in range(count)
        ]
    else:
        variable = codac.VectorVar(3)
        legs = [leg_terms(xp, variable[0], variable[1], variable[2], leg) for leg in range(3)]
        inputs = [
            codac.IntervalVector([[float(b.lo[i, 0]), float(b.hi[i, 0])] for b in boxes])
            for i in range(count)
        ]
    # one function per leg: codac's vec() takes at most 10 entries
    functions = [codac.AnalyticFunction([variable], codac.vec(*terms)) for terms in legs]
    rows = []
    for mode, label in ((codac.EvalMode.NATURAL, "natural"), (codac.EvalMode.CENTERED, "centred")):

        def run(mode: Any = mode) -> list[Any]:
            return [f.eval(mode, box) for box in inputs for f in functions]

        seconds = best_time(run, repeat)
        widths = np.array([r[0].diam() for r in run()])
        rows.append((f"codac 2, {label}, k={k}", count / seconds, widths))
    return rows


# -- the tables -------------------------------------------------------------------------------

OURS: dict[
    str, tuple[Callable[..., Any], Callable[[int, float | None], list[Interval]], Callable]
] = {
    "natural, k=1": (natural_enclosure, path_boxes, on_path),
    "centred, k=1": (centred_enclosure, path_boxes, on_path),
    "natural, k=3": (natural_enclosure, pose_boxes, leg_terms),
    "centred, k=3": (centred_enclosure, pose_boxes, leg_terms),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument(
        "--per-box", type=int, default=2000, help="boxes for the one-box-a-call rows"
    )
    parser.add_argument("--quick", action="store_true", help="one repeat (for the tests)")
    args = parser.parse_args()
    repeat = 1 if args.quick else 3

    print(f"{'what':<48} {'N':>8} {'seconds':>10} {'boxes/s':>12}")
    for n in args.sizes:
        for label, (method, make_boxes, function) in OURS.items():
            boxes = make_boxes(n, None)
            seconds = best_time(lambda: method(function, boxes), repeat)  # noqa: B023
            print(f"{'ours, ' + label:<48} {n:>8} {seconds:>10.4f} {n / seconds:>12.3g}")
    count = min(args.per_box, max(args.sizes))
    for make_boxes in (path_boxes, pose_boxes):
        boxes = make_boxes(count, None)
        for label, rate, _ in arb_rows(boxes, count, repeat) + codac_rows(boxes, count, repeat):
            print(
                f"{label + ', one box a call':<48} {count:>8} {count / rate:>10.4f} {rate:>12.3g}"
            )
    print()
    print(
        "mean width of the enclosure of q [m] on boxes of width w (t for k=1; x, y, theta for k=3)"
    )
    widths = [1e-2, 1e-3, 1e-4]
    count = min(200, count)
    print(f"{'what':<48} " + " ".join(f"{'w=' + format(w, '.0e'):>12}" for w in widths))
    for k, make_boxes, function in ((1, path_boxes, on_path), (3, pose_boxes, leg_terms)):
        table: dict[str, list[float]] = {}
        for w in widths:
            boxes = make_boxes(count, w)
            table.setdefault(f"sampled range (a lower bound), k={k}", []).append(
                sampled_width(function, boxes)
            )
            for label, method in (("natural", natural_enclosure), ("centred", centred_enclosure)):
                q = method(function, boxes)[0]
                table.setdefault(f"ours, {label}, k={k}", []).append(float(np.mean(q.width)))
            for label, _, found in arb_rows(boxes, count, 1) + codac_rows(boxes, count, 1):
                table.setdefault(label, []).append(
                    math.nan if found is None else float(np.mean(found))
                )
        for label, values in table.items():
            print(f"{label:<48} " + " ".join(f"{v:>12.3e}" for v in values))


if __name__ == "__main__":
    main()
