"""The numeric namespace for model code: one body, three evaluators.

Kinematics written once as ``f(xp, ...)`` with the arithmetic operators and ``xp.sqrt``,
``xp.sin``, ... run with ``xp = numpy`` on float arrays (the fast path) or with
``xp = preloadcli.core.numeric`` on any mix of float arrays,
:class:`~preloadcli.core.intervals.Interval` (rigorous enclosures) and
:class:`~preloadcli.core.dual.Dual` (derivatives, over floats or Intervals). Each function
dispatches on its arguments' types:

- a Dual -> the chain rule, calling these functions on its components (so a Dual over Intervals
  gets enclosures of its derivatives);
- an Interval -> the interval function of :mod:`preloadcli.core.intervals`;
- anything else -> numpy's function.

``arctan2`` takes a ``near`` argument (numpy's does not): call model code that needs it with
this namespace on the fast path too; on float arrays it costs one type check and numpy's call.
``pi`` is numpy's float; :data:`~preloadcli.core.intervals.PI` encloses the real one.

Derivatives where a function is not differentiable: ``sqrt`` at 0 gives an unbounded
(or infinite) derivative; ``absolute``, ``minimum`` and ``maximum`` use Clarke's generalised
gradient (the hull of the one-sided derivatives: ``sign`` of an interval containing 0 is
``[-1, 1]``), for which the mean-value theorem still holds (Lebourg's theorem).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from preloadcli.core import affine, intervals, transcendental
from preloadcli.core.affine import Affine
from preloadcli.core.dual import Component, Dual, trailing
from preloadcli.core.intervals import Interval

pi = float(np.pi)


def _grad(x: Any) -> Component | None:
    return x.grad if isinstance(x, Dual) else None


def _value(x: Any) -> Any:
    return x.value if isinstance(x, Dual) else x


def _chain(value: Any, *terms: tuple[Any, Component | None]) -> Dual:
    """``Dual(value, sum of trailing(factor) * grad)`` over the terms of Dual arguments."""
    grad: Any = None
    for factor, direction in terms:
        if direction is not None:
            term = trailing(factor) * direction
            grad = term if grad is None else grad + term
    return Dual(value, grad)


def sqrt(x: Any) -> Any:
    """Square root; on an Interval, of its part ``>= 0`` (the caller checks the domain)."""
    if isinstance(x, Affine):
        return affine.sqrt(x)
    if isinstance(x, Dual):
        root = intervals.sqrt(x.value)
        return Dual(root, trailing(0.5 / root) * x.grad)
    return intervals.sqrt(x)


def square(x: Any) -> Any:
    """``x**2`` (tight on Intervals)."""
    if isinstance(x, Affine):
        return affine.square(x)
    if isinstance(x, Dual):
        return Dual(intervals.square(x.value), trailing(2.0 * x.value) * x.grad)
    return intervals.square(x)


def sin(x: Any) -> Any:
    """Sine."""
    if isinstance(x, Affine):
        return affine.sin(x)
    if isinstance(x, Dual):
        return Dual(transcendental.sin(x.value), trailing(transcendental.cos(x.value)) * x.grad)
    return transcendental.sin(x)


def cos(x: Any) -> Any:
    """Cosine."""
    if isinstance(x, Affine):
        return affine.cos(x)
    if isinstance(x, Dual):
        return Dual(transcendental.cos(x.value), -trailing(transcendental.sin(x.value)) * x.grad)
    return transcendental.cos(x)


def arctan(x: Any) -> Any:
    """Arctangent."""
    if isinstance(x, Affine):
        return affine.arctan(x)
    if isinstance(x, Dual):
        slope = 1.0 / (1.0 + intervals.square(x.value))
        return Dual(transcendental.arctan(x.value), trailing(slope) * x.grad)
    return transcendental.arctan(x)


def arctan2(y: Any, x: Any, near: ArrayLike | None = None) -> Any:
    """Angle of ``(x, y)`` [rad], shifted to within pi of ``near`` when given.

    See :func:`preloadcli.core.transcendental.arctan2` for Intervals. The derivative is
    ``(x dy - y dx) / (x**2 + y**2)``; over Intervals it is unbounded where the angle reaches
    the rule's jump at ``near +- pi`` (see :func:`~preloadcli.core.transcendental.branch_interior`),
    so that a mean-value form falls back to the natural enclosure there.
    """
    if isinstance(y, Affine) or isinstance(x, Affine):
        return affine.arctan2(y, x, near=near)
    yv, xv = _value(y), _value(x)
    angle = transcendental.arctan2(yv, xv, near=near)
    if not isinstance(y, Dual) and not isinstance(x, Dual):
        return angle
    radius2 = intervals.square(xv) + intervals.square(yv)
    result = _chain(angle, (xv / radius2, _grad(y)), (-yv / radius2, _grad(x)))
    if isinstance(angle, Interval):
        if type(angle) is not Interval:  # traced (core/tape.py): the same rule, recorded
            return Dual(angle, angle.unbounded_at_jumps(result.grad, near))  # type: ignore[attr-defined]
        jumps = ~transcendental.branch_interior(angle, near)
        if jumps.any():  # the angle is not continuous over these boxes: no derivative bound
            return Dual(angle, _unbounded_where(jumps, result.grad))
    return result


def _unbounded_where(mask: Any, grad: Any) -> Interval:
    grad = intervals.as_interval(grad)
    spread = np.asarray(mask)[..., None]
    return Interval(np.where(spread, -np.inf, grad.lo), np.where(spread, np.inf, grad.hi))


def hypot(x: Any, y: Any) -> Any:
    """``sqrt(x**2 + y**2)``."""
    if isinstance(x, Affine) or isinstance(y, Affine):
        return affine.sqrt(
            affine.square(affine.as_affine(x, y)) + affine.square(affine.as_affine(y, x))
        )
    xv, yv = _value(x), _value(y)
    radius = intervals.hypot(xv, yv)
    if not isinstance(y, Dual) and not isinstance(x, Dual):
        return radius
    return _chain(radius, (xv / radius, _grad(x)), (yv / radius, _grad(y)))


def _sign(x: Any) -> Any:
    """Clarke's generalised derivative of ``|x|``: ``sign``, ``[-1, 1]`` across 0."""
    if isinstance(x, Interval):
        if type(x) is not Interval:  # traced (core/tape.py): recorded
            return x.unary("sign")  # type: ignore[attr-defined]
        return Interval(np.sign(x.lo), np.sign(x.hi))
    return np.sign(x)


def absolute(x: Any) -> Any:
    """``|x|``."""
    if isinstance(x, Affine):
        return affine.absolute(x)
    if isinstance(x, Dual):
        return Dual(intervals.absolute(x.value), trailing(_sign(x.value)) * x.grad)
    return intervals.absolute(x)


#: numpy's alias: model code calls ``xp.abs``.
abs = absolute


def _extremum(a: Any, b: Any, take_a: Any, take_b: Any, value: Any) -> Dual:
    """min/max of Duals: the gradient of the side certainly taken, else the hull of both."""
    directions = next(g.shape[-1] for g in (_grad(a), _grad(b)) if g is not None)
    shape = tuple(value.shape) + (directions,)
    grads: list[Any] = [np.zeros(shape) if g is None else g for g in (_grad(a), _grad(b))]
    pick_a, pick_b = np.asarray(take_a)[..., None], np.asarray(take_b)[..., None]
    if not isinstance(value, Interval):
        return Dual(value, np.where(pick_a, grads[0], grads[1]))
    first, second = (intervals.as_interval(g).broadcast_to(shape) for g in grads)
    hull = Interval.hull(first, second)
    lo = np.where(pick_a, first.lo, np.where(pick_b, second.lo, hull.lo))
    hi = np.where(pick_a, first.hi, np.where(pick_b, second.hi, hull.hi))
    return Dual(value, Interval(lo, hi))


def minimum(a: Any, b: Any) -> Any:
    """Elementwise minimum."""
    if isinstance(a, Affine) or isinstance(b, Affine):
        return affine.minimum(a, b)
    if (recording := transcendental.traced(a, b)) is not None:  # core/tape.py: recorded
        return recording.extremum("min", a, b)
    av, bv = _value(a), _value(b)
    value = intervals.minimum(av, bv)
    if not isinstance(a, Dual) and not isinstance(b, Dual):
        return value
    if isinstance(value, Interval):
        first, second = intervals.as_interval(av), intervals.as_interval(bv)
        return _extremum(a, b, first.hi < second.lo, second.hi < first.lo, value)
    return _extremum(a, b, av <= bv, ~(av <= bv), value)


def maximum(a: Any, b: Any) -> Any:
    """Elementwise maximum: ``-minimum(-a, -b)`` for Duals (negation is exact)."""
    if isinstance(a, Affine) or isinstance(b, Affine):
        return affine.maximum(a, b)
    if (recording := transcendental.traced(a, b)) is not None:
        return recording.extremum("max", a, b)
    if not isinstance(a, Dual) and not isinstance(b, Dual):
        return intervals.maximum(a, b)
    return -minimum(-a, -b)


def _broadcast(x: Any, shape: tuple[int, ...]) -> Any:
    if isinstance(x, Interval):
        return x.broadcast_to(shape)
    return np.broadcast_to(np.asarray(x, dtype=np.float64), shape)


def stack(parts: Sequence[Any], axis: int = 0) -> Any:
    """Join numbers, Intervals and Duals along a new axis (``np.stack``, after broadcasting).

    For Duals the new axis is placed among the value's axes (the directions stay last); a
    constant part gets a zero gradient.
    """
    if any(isinstance(part, Affine) for part in parts):
        return affine.stack(parts, axis)
    values = [_value(part) for part in parts]
    shape = np.broadcast_shapes(
        *(v.shape if isinstance(v, Interval) else np.shape(v) for v in values)
    )
    values = [_broadcast(v, shape) for v in values]
    position = axis if axis >= 0 else axis + len(shape) + 1
    join = intervals.stack if any(isinstance(v, Interval) for v in values) else np.stack
    value = join(values, axis=position)
    directions = next((part.directions for part in parts if isinstance(part, Dual)), None)
    if directions is None:
        return value
    full = shape + (directions,)
    grads: list[Any] = [
        _broadcast(part.grad, full) if isinstance(part, Dual) else np.zeros(full) for part in parts
    ]
    join = intervals.stack if any(isinstance(g, Interval) for g in grads) else np.stack
    return Dual(value, join(grads, axis=position))
