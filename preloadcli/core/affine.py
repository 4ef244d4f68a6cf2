"""Affine forms over boxes: first-order Taylor models with a rigorous remainder.

An :class:`Affine` ``x`` encloses a function of the box parameters ``u_j = c_j + r_j e_j``
(``e_j in [-1, 1]``) as

    x(u) in centre + sum_j coef_j e_j + [-err, err]

with ``centre`` and ``coef_j`` Intervals (thin but for rounding) and ``err >= 0`` a bound on
everything nonlinear. Every operation keeps that statement true: sums and products of the
linear parts exactly (in interval arithmetic), a product's quadratic term and an elementary
function's second-order Taylor remainder (``|f''| / 2`` over the operand's range times the
square of its radius) into ``err``.

Why: the centred form of :mod:`preloadcli.core.enclosure` bounds the gradient over the whole
box by the natural interval extension of the derivatives, whose dependency effect does not
shrink with the box's width in the parameters that are not split (manufacturing tolerances:
the 3-RRR's 21 of them gave derivative enclosures three times wider than the derivatives).
An affine form carries the correlation between intermediate values through the whole
computation, so its excess is second order in every parameter: the linear part is the
derivative at the centre, which is exactly what the worst case over a small tolerance box
needs. It is the lower order of the Taylor models of Berz and Makino (first order with an
interval remainder), and the affine arithmetic of Comba and Stolfi with the derivatives'
noise symbols tied to the box's parameters.

Only what the model code uses is implemented: arithmetic, ``sqrt``, ``square``, ``sin``,
``cos``, ``arctan``, ``arctan2`` (with ``near``), ``absolute``, ``minimum``, ``maximum``,
``stack`` (dispatched from :mod:`preloadcli.core.numeric`). Where a function's remainder is
unbounded over the operand's range (``sqrt`` or a division near 0, an angle across its
branch), the result falls back to the natural interval of the operands (a constant form).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NoReturn

import numpy as np

from preloadcli.core import intervals, transcendental
from preloadcli.core.intervals import FloatArray, Interval, exact_operand

_EPS = float(np.finfo(np.float64).eps)
_TINY = float(np.finfo(np.float64).tiny)


def _up(x: Any, ulps: int = 2) -> FloatArray:
    """An upper bound of a nonnegative float result rounded to nearest (``inf`` and NaN stay)."""
    return np.asarray(x + (np.abs(x) + _TINY) * (ulps * _EPS))


def _sum_up(x: FloatArray) -> FloatArray:
    """An upper bound of the sum of nonnegative terms over the last axis."""
    return _up(np.sum(x, axis=-1), x.shape[-1] + 2)


def _mag(x: Interval) -> FloatArray:
    return np.asarray(x.mag)


class Affine:
    """``centre + sum_j coef[..., j] e_j + [-err, err]`` over ``e in [-1, 1]^k``, immutable.

    Parameters
    ----------
    centre : Interval
        Shape ``S``.
    coef : Interval
        Shape ``S + (k,)``: the linear part along each box parameter (in units of its
        half-width).
    err : ndarray
        Shape ``S``, ``>= 0``: the bound of the nonlinear rest.
    """

    __slots__ = ("centre", "coef", "err")
    __array_ufunc__ = None

    centre: Interval
    coef: Interval
    err: FloatArray

    def __init__(self, centre: Interval, coef: Interval, err: Any) -> None:
        object.__setattr__(self, "centre", centre)
        object.__setattr__(self, "coef", coef)
        object.__setattr__(self, "err", np.broadcast_to(np.asarray(err, np.float64), centre.shape))

    def __setattr__(self, name: str, value: object) -> NoReturn:
        raise AttributeError("Affine is immutable")

    @classmethod
    def variable(cls, box: Interval, index: int, directions: int) -> Affine:
        """Box parameter ``index`` of ``directions`` as a form: its midpoint plus its
        half-width times ``e_index`` (both enclosed: the midpoint and radius of a float
        interval are rounded)."""
        mid = np.asarray(box.mid, dtype=np.float64)
        radius = Interval.hull(Interval.point(mid) - box.lo, box.hi - Interval.point(mid)).hi
        coef = np.zeros(mid.shape + (directions,))
        coef[..., index] = radius
        return cls(Interval.point(mid), Interval.point(coef), np.zeros(mid.shape))

    @classmethod
    def constant(cls, value: Interval, directions: int) -> Affine:
        """An Interval as a form without linear part."""
        shape = value.shape
        return cls(value, Interval.point(np.zeros(shape + (directions,))), np.zeros(shape))

    @property
    def shape(self) -> tuple[int, ...]:
        """The shape of the numbers the form stands for."""
        return self.centre.shape

    @property
    def ndim(self) -> int:
        """Their number of axes."""
        return len(self.centre.shape)

    @property
    def directions(self) -> int:
        """How many box parameters the linear part runs along."""
        return self.coef.shape[-1]

    def radius(self) -> FloatArray:
        """An upper bound of ``|x - mid(centre)|`` over the box."""
        spread = _sum_up(_mag(self.coef)) + self.err
        return _up(spread + np.asarray(self.centre.rad))

    def range(self) -> Interval:
        """The Interval the form encloses."""
        spread = _up(_sum_up(_mag(self.coef)) + self.err)
        return self.centre + Interval(-spread, spread)

    def broadcast_to(self, shape: tuple[int, ...]) -> Affine:
        """The form broadcast to ``shape`` (numpy's rules)."""
        if self.shape == shape:
            return self
        return Affine(
            self.centre.broadcast_to(shape),
            self.coef.broadcast_to(shape + (self.directions,)),
            np.broadcast_to(self.err, shape),
        )

    def __getitem__(self, key: Any) -> Affine:
        keys = key if isinstance(key, tuple) else (key,)
        coef_key = keys + (slice(None),) if any(k is Ellipsis for k in keys) else keys
        return Affine(self.centre[key], self.coef[coef_key], self.err[key])

    def __repr__(self) -> str:
        return f"Affine(centre={self.centre!r}, coef={self.coef!r}, err={self.err!r})"

    def __bool__(self) -> NoReturn:
        raise TypeError("the truth value of an Affine is ambiguous; compare its range()")

    # -- arithmetic -------------------------------------------------------------------------

    def __pos__(self) -> Affine:
        return self

    def __neg__(self) -> Affine:
        return Affine(-self.centre, -self.coef, self.err)

    def __add__(self, other: object) -> Affine:
        if isinstance(other, Affine):
            err = _up(self.err + other.err)
            return Affine(self.centre + other.centre, self.coef + other.coef, err)
        constant = _constant(other)
        if constant is None:
            return NotImplemented
        centre = self.centre + constant
        return _shaped(centre, self.coef, self.err)

    __radd__ = __add__

    def __sub__(self, other: object) -> Affine:
        if isinstance(other, Affine):
            err = _up(self.err + other.err)
            return Affine(self.centre - other.centre, self.coef - other.coef, err)
        constant = _constant(other)
        if constant is None:
            return NotImplemented
        return _shaped(self.centre - constant, self.coef, self.err)

    def __rsub__(self, other: object) -> Affine:
        constant = _constant(other)
        if constant is None:
            return NotImplemented
        return _shaped(constant - self.centre, -self.coef, self.err)

    def __mul__(self, other: object) -> Affine:
        if isinstance(other, Affine):
            return _product(self, other)
        constant = _constant(other)
        if constant is None:
            return NotImplemented
        factor = intervals.as_interval(constant)
        coef = self.coef * factor[..., None]
        return _shaped(self.centre * factor, coef, _up(self.err * _mag(factor)))

    __rmul__ = __mul__

    def __truediv__(self, other: object) -> Affine:
        if isinstance(other, Affine):
            return _product(self, reciprocal(other))
        constant = _constant(other)
        if constant is None:
            return NotImplemented
        return self * (1.0 / intervals.as_interval(constant))

    def __rtruediv__(self, other: object) -> Affine:
        constant = _constant(other)
        if constant is None:
            return NotImplemented
        return reciprocal(self) * constant

    def __pow__(self, exponent: int) -> Affine:
        if not isinstance(exponent, int | np.integer) or isinstance(exponent, bool) or exponent < 0:
            return NotImplemented
        if exponent == 0:
            return Affine.constant(Interval.point(np.ones(self.shape)), self.directions)
        result = self
        for _ in range(int(exponent) - 1):
            result = _product(result, self)
        return result


def _constant(value: object) -> Interval | FloatArray | float | None:
    """A constant operand (a number, an array, an Interval) exactly or enclosed; None else."""
    if isinstance(value, Affine):
        return None
    return exact_operand(value)


def _shaped(centre: Interval, coef: Interval, err: Any) -> Affine:
    """A form whose centre may have been broadcast by a constant: its parts follow."""
    shape = centre.shape
    if coef.shape[:-1] != shape:
        coef = coef.broadcast_to(shape + (coef.shape[-1],))
    return Affine(centre, coef, np.broadcast_to(err, shape))


def _product(x: Affine, y: Affine) -> Affine:
    """``x y``: the linear part exactly, ``c_x e_y + c_y e_x + R_x R_y`` into ``err``."""
    coef = x.coef * y.centre[..., None] + y.coef * x.centre[..., None]
    rx = _up(_sum_up(_mag(x.coef)) + x.err)
    ry = _up(_sum_up(_mag(y.coef)) + y.err)
    with np.errstate(invalid="ignore"):
        err = _up(_mag(x.centre) * y.err + _mag(y.centre) * x.err + rx * ry, 4)
    err = np.where(np.isnan(err), np.inf, err)  # 0 * inf: unbounded, not undefined
    return _shaped(x.centre * y.centre, coef, err)


def _unary(
    x: Affine,
    value: Callable[[Interval], Interval],
    slope: Callable[[Interval], Interval],
    curvature: Callable[[Interval], FloatArray],
) -> Affine:
    """``f(x)`` by Taylor's theorem at the centre's midpoint ``m``:
    ``f(m) + f'(m) (x - m) + f''(xi) (x - m)^2 / 2``, ``xi`` in the range of ``x``.

    ``curvature(X)`` bounds ``|f''|`` over ``X`` (``inf`` where it is unbounded: the result
    is then the natural ``value(range(x))``).
    """
    middle = np.asarray(x.centre.mid, dtype=np.float64)
    unbounded = ~np.isfinite(middle)  # a half-unbounded centre (a natural fallback's)
    m = np.where(unbounded, 0.0, middle)
    point = Interval.point(m)
    at, rate = value(point), slope(point)
    reach = x.radius()
    bound = curvature(x.range())
    with np.errstate(all="ignore"):
        remainder = _up(0.5 * bound * reach * reach, 4)
        err = _up(_mag(rate) * x.err + remainder, 2)
    centre = at + rate * (x.centre - point)
    result = _shaped(centre, x.coef * rate[..., None], err)
    bad = ~np.isfinite(err) | unbounded
    if np.any(bad):
        result = _where(bad, Affine.constant(value(x.range()), x.directions), result)
    return result


def _where(mask: Any, a: Affine, b: Affine) -> Affine:
    """Elementwise ``a`` where ``mask`` else ``b`` (same shapes)."""
    mask = np.asarray(mask)
    return Affine(
        intervals.where(mask, a.centre, b.centre),
        intervals.where(mask[..., None], a.coef, b.coef),
        np.where(mask, a.err, b.err),
    )


def _lower_curvature(power: float, factor: float) -> Callable[[Interval], FloatArray]:
    """``factor * lo^-power`` (upward) for ``X > 0``, ``inf`` else: ``|f''|`` of ``sqrt``
    (``1/4 x^(-3/2)``) and of ``1/x`` (``2 |x|^-3``, on ``|X|``)."""

    def bound(x: Interval) -> FloatArray:
        low = np.asarray(x.mig, dtype=np.float64)
        with np.errstate(all="ignore"):
            # low^-power is decreasing: round low down, the power up
            base = np.nextafter(low, 0.0)
            value = factor / base**power
        return np.where(base > 0.0, _up(value, 8), np.inf)

    return bound


def reciprocal(x: Affine) -> Affine:
    """``1 / x``; unbounded (natural) where the range of ``x`` contains 0."""
    inverse = _lower_curvature(3.0, 2.0)
    return _unary(x, lambda v: 1.0 / v, lambda v: -1.0 / intervals.square(v), inverse)


def sqrt(x: Affine) -> Affine:
    """Square root of the part ``>= 0``; natural where the range reaches 0."""
    return _unary(x, intervals.sqrt, lambda v: 0.5 / intervals.sqrt(v), _lower_curvature(1.5, 0.25))


def square(x: Affine) -> Affine:
    """``x**2``."""
    return _product(x, x)


def sin(x: Affine) -> Affine:
    """Sine (``|f''| = |sin|`` over the range)."""
    return _unary(x, transcendental.sin, transcendental.cos, lambda v: _mag(transcendental.sin(v)))


def cos(x: Affine) -> Affine:
    """Cosine (``|f''| = |cos|`` over the range)."""
    return _unary(
        x,
        transcendental.cos,
        lambda v: -transcendental.sin(v),
        lambda v: _mag(transcendental.cos(v)),
    )


def arctan(x: Affine) -> Affine:
    """Arctangent (``|f''| = 2 |x| / (1 + x^2)^2 <= 3 sqrt(3) / 8 < 0.65``)."""
    return _unary(
        x,
        transcendental.arctan,
        lambda v: 1.0 / (1.0 + intervals.square(v)),
        lambda v: np.full(v.shape, 0.65),
    )


def as_affine(value: Any, like: Affine) -> Affine:
    """A form, or a constant as one with ``like``'s directions."""
    if isinstance(value, Affine):
        return value
    return Affine.constant(intervals.as_interval(value), like.directions)


def arctan2(y: Any, x: Any, near: Any = None) -> Affine:
    """The angle of ``(x, y)`` (:func:`preloadcli.core.transcendental.arctan2`'s branch rule).

    Taylor at the midpoints: the gradient ``(-y, x) / r^2``; every second partial is at most
    ``1 / r^2`` in magnitude, so the remainder is at most ``(R_x + R_y)^2 / (2 r_min^2)``. Where
    the angle's range reaches the rule's jump (``near +- pi``) the result is the natural
    interval (no Taylor bound holds across the jump).
    """
    like = y if isinstance(y, Affine) else x
    ys, xs = as_affine(y, like), as_affine(x, like)
    shape = np.broadcast_shapes(ys.shape, xs.shape)
    ys, xs = ys.broadcast_to(shape), xs.broadcast_to(shape)
    y_range, x_range = ys.range(), xs.range()
    natural = transcendental.arctan2(y_range, x_range, near=near)
    y_mid = np.asarray(ys.centre.mid, dtype=np.float64)
    x_mid = np.asarray(xs.centre.mid, dtype=np.float64)
    unbounded = ~(np.isfinite(y_mid) & np.isfinite(x_mid))  # a natural fallback's centre
    y0 = Interval.point(np.where(unbounded, 0.0, y_mid))
    x0 = Interval.point(np.where(unbounded, 1.0, x_mid))
    angle = transcendental.arctan2(y0, x0, near=near)
    r2 = intervals.square(x0) + intervals.square(y0)
    dx, dy = -y0 / r2, x0 / r2
    reach = _up(xs.radius() + ys.radius())
    with np.errstate(all="ignore"):
        curvature = (1.0 / (intervals.square(x_range) + intervals.square(y_range))).hi
        remainder = np.where(curvature >= 0.0, _up(0.5 * curvature * reach * reach, 4), np.inf)
        err = _up(_mag(dx) * xs.err + _mag(dy) * ys.err + remainder, 3)
    centre = angle + dx * (xs.centre - x0) + dy * (ys.centre - y0)
    coef = xs.coef * dx[..., None] + ys.coef * dy[..., None]
    result = _shaped(centre, coef, err)
    natural_only = ~transcendental.branch_interior(natural, near) | ~np.isfinite(err) | unbounded
    if np.any(natural_only):
        result = _where(natural_only, Affine.constant(natural, like.directions), result)
    return result


def absolute(x: Affine) -> Affine:
    """``|x|``: ``x`` or ``-x`` where the sign is certain, the natural ``[mig, mag]`` else."""
    span = x.range()
    result = _where(span.hi < 0.0, -x, x)
    across = (span.lo <= 0.0) & (span.hi >= 0.0)
    if np.any(across):
        result = _where(across, Affine.constant(abs(span), x.directions), result)
    return result


def minimum(a: Any, b: Any) -> Affine:
    """``(a + b - |a - b|) / 2``."""
    like = a if isinstance(a, Affine) else b
    first, second = as_affine(a, like), as_affine(b, like)
    return (first + second - absolute(first - second)) * 0.5


def maximum(a: Any, b: Any) -> Affine:
    """``(a + b + |a - b|) / 2``."""
    like = a if isinstance(a, Affine) else b
    first, second = as_affine(a, like), as_affine(b, like)
    return (first + second + absolute(first - second)) * 0.5


def stack(parts: Sequence[Any], axis: int = 0) -> Affine:
    """Join forms (and constants) along a new axis of the value (the directions stay last)."""
    like = next(part for part in parts if isinstance(part, Affine))
    forms = [as_affine(part, like) for part in parts]
    shape = np.broadcast_shapes(*(form.shape for form in forms))
    forms = [form.broadcast_to(shape) for form in forms]
    position = axis if axis >= 0 else axis + len(shape) + 1
    return Affine(
        intervals.stack([form.centre for form in forms], axis=position),
        intervals.stack([form.coef for form in forms], axis=position),
        np.stack([form.err for form in forms], axis=position),
    )


def variables(box: Sequence[Interval]) -> tuple[Affine, ...]:
    """The box's parameters as forms (:meth:`Affine.variable`)."""
    return tuple(Affine.variable(side, j, len(box)) for j, side in enumerate(box))
