"""The transcendental functions over Intervals: sin, cos, arctan and arctan2.

Each takes Intervals or plain numbers (on plain numbers it is numpy's) and rounds outward by
:data:`~preloadcli.core.intervals.TRANSCENDENTAL_ULPS` (numpy's implementations are not
correctly rounded; :mod:`preloadcli.core.intervals` says why that many). They stay on numpy
whichever implementation runs the elementary operations; on a traced interval
(:mod:`preloadcli.core.tape`) they record the operation, whose compiled kernels
(:mod:`preloadcli.core.compiled_intervals`) are these formulas. ``preloadcli.core.numeric`` is
the namespace that dispatches to them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from preloadcli.core.intervals import (
    PI,
    TRANSCENDENTAL_ULPS,
    TWO_PI,
    FloatArray,
    Interval,
    Real,
    as_interval,
    from_ends,
    round_down,
    round_up,
)

#: Slack of the extremum test of sin/cos, relative to the argument in quarter periods: at least
#: 32 times the rounding error of ``x * (2 / pi)`` and the phase subtraction.
_PHASE_SLACK = 2.0**-46
_TWO_OVER_PI = 2.0 / np.pi
_PI_LO = float(PI.lo)  # the double nearest pi, below pi
_PI_HI = float(PI.hi)


def traced(*parts: object) -> Any:
    """The first of ``parts`` that is a traced Interval (of a subclass: core/tape.py's, which
    records the operations on it), or None."""
    return next((p for p in parts if isinstance(p, Interval) and type(p) is not Interval), None)


def _periodic(
    x: Interval, function: Callable[[FloatArray], FloatArray], peak: float, trough: float
) -> Interval:
    """sin or cos: the values at the ends, and +-1 where a peak or trough lies inside.

    ``peak`` and ``trough`` are the phases, in quarter periods, of the maxima and minima
    (cos: 0 and 2, sin: 1 and 3). The phase of each end is computed in floating point and
    widened by a slack far beyond its rounding error, so an extremum within about 1e-13 rad
    outside the interval may be counted (harmless: the function is within 1e-26 of +-1 there),
    one inside never missed. Width >= 2 pi always contains both.
    """
    with np.errstate(all="ignore"):
        a = x.lo * _TWO_OVER_PI
        b = x.hi * _TWO_OVER_PI
        a = a - (np.abs(a) + 4.0) * _PHASE_SLACK
        b = b + (np.abs(b) + 4.0) * _PHASE_SLACK
        has_peak = np.floor((b - peak) * 0.25) >= np.ceil((a - peak) * 0.25)
        has_trough = np.floor((b - trough) * 0.25) >= np.ceil((a - trough) * 0.25)
        at_lo, at_hi = function(x.lo), function(x.hi)
        lo = np.maximum(round_down(np.minimum(at_lo, at_hi), TRANSCENDENTAL_ULPS), -1.0)
        hi = np.minimum(round_up(np.maximum(at_lo, at_hi), TRANSCENDENTAL_ULPS), 1.0)
    if has_trough.any():
        lo = np.where(has_trough, -1.0, lo)
    if has_peak.any():
        hi = np.where(has_peak, 1.0, hi)
    return from_ends(lo, hi)


def sin(x: Interval | Real) -> Interval | Any:
    """Sine, with the extrema inside the interval (width >= 2 pi gives [-1, 1])."""
    if not isinstance(x, Interval):
        return np.sin(x)
    if type(x) is not Interval:  # traced (core/tape.py): recorded
        return x.unary("sin")  # type: ignore[attr-defined]
    return _periodic(x, np.sin, 1.0, 3.0)


def cos(x: Interval | Real) -> Interval | Any:
    """Cosine, with the extrema inside the interval (width >= 2 pi gives [-1, 1])."""
    if not isinstance(x, Interval):
        return np.cos(x)
    if type(x) is not Interval:
        return x.unary("cos")  # type: ignore[attr-defined]
    return _periodic(x, np.cos, 0.0, 2.0)


def arctan(x: Interval | Real) -> Interval | Any:
    """Arctangent (increasing), in ``[-pi/2, pi/2]``."""
    if not isinstance(x, Interval):
        return np.arctan(x)
    if type(x) is not Interval:
        return x.unary("arctan")  # type: ignore[attr-defined]
    with np.errstate(all="ignore"):
        lo = np.maximum(round_down(np.arctan(x.lo), TRANSCENDENTAL_ULPS), -_PI_HI / 2)
        hi = np.minimum(round_up(np.arctan(x.hi), TRANSCENDENTAL_ULPS), _PI_HI / 2)
    return from_ends(lo, hi)


def _wrap_near(angle: Any, near: ArrayLike | None) -> Any:
    """Float angles shifted by multiples of 2 pi to within pi of ``near`` (none: as they are)."""
    if near is None:
        return angle
    turns = np.round((np.asarray(near, dtype=np.float64) - angle) / (2 * np.pi))
    return angle + turns * (2 * np.pi)


def arctan2(
    y: Interval | Real, x: Interval | Real, near: ArrayLike | None = None
) -> Interval | Any:
    """The angle of ``(x, y)`` over boxes, as one contiguous interval [rad].

    Parameters
    ----------
    y, x : Interval or array_like
        Coordinates.
    near : array_like, optional
        Reference angles [rad], broadcast with the result, for unwrapped angles. On plain
        numbers the result is ``np.arctan2`` shifted by a multiple of 2 pi to within pi of
        ``near`` (the float rule); without ``near`` it is ``np.arctan2``.

    Returns
    -------
    Interval or ndarray
        For a box that does not contain the origin, the hull of its corner angles (the extreme
        ones) on a continuous branch: measured from the negative x axis
        (``pi + atan2(-y, -x)``) when the box meets that axis, so it is contiguous across
        +-pi, and shifted by a multiple of 2 pi to have its midpoint within pi of ``near``
        (of 0 without ``near``; a box that needs no shift is left as it is, whatever the other
        boxes of the batch need: each box's result depends on that box alone).

        With ``near``, where that branch leaves ``[near - pi, near + pi]``, and for a box
        containing the origin, the result is ``[near - pi, near + pi]``: so the result always
        contains the float rule's value at every point of the box. Without ``near``, a box
        containing the origin gives ``[-pi, pi]``, and a box across the negative x axis a
        contiguous branch that may differ by 2 pi from ``np.arctan2`` at some of its points.

    See Also
    --------
    branch_interior : where the result is a continuous function of the box.
    """
    if not isinstance(y, Interval) and not isinstance(x, Interval):
        return _wrap_near(np.arctan2(y, x), near)
    if (recording := traced(y, x)) is not None:
        return recording.arctan2(y, x, near)
    ys, xs = as_interval(y), as_interval(x)
    reference = np.zeros(()) if near is None else np.asarray(near, dtype=np.float64)
    with np.errstate(all="ignore"):
        meets_axis = (ys.lo <= 0.0) & (ys.hi >= 0.0)
        behind = meets_axis & (xs.hi < 0.0)  # meets the negative x axis, not the origin
        origin = meets_axis & (xs.lo <= 0.0) & (xs.hi >= 0.0)
        sign = 1.0 - 2.0 * behind
        y1, y2, x1, x2 = ys.lo * sign, ys.hi * sign, xs.lo * sign, xs.hi * sign
        c1, c2 = np.arctan2(y1, x1), np.arctan2(y1, x2)
        c3, c4 = np.arctan2(y2, x1), np.arctan2(y2, x2)
        lo = np.minimum(np.minimum(c1, c2), np.minimum(c3, c4))
        hi = np.maximum(np.maximum(c1, c2), np.maximum(c3, c4))
        ulps = TRANSCENDENTAL_ULPS + 1  # and the rounding of the sum with pi
        lo = np.maximum(round_down(lo + behind * _PI_LO, ulps), -_PI_HI)
        hi = np.minimum(round_up(hi + behind * _PI_HI, ulps), _PI_HI * (1.0 + behind))
        turns = np.round((reference - (0.5 * lo + 0.5 * hi)) / (2 * np.pi))
        shift = turns != 0.0  # each box's own: the others' turns do not widen it (nor NaN's)
        if np.any(shift):
            shifted = from_ends(lo, hi) + TWO_PI * turns
            lo, hi = np.where(shift, shifted.lo, lo), np.where(shift, shifted.hi, hi)
        window_lo: Any = -_PI_HI
        window_hi: Any = _PI_HI
        if near is None:
            window = origin
        else:
            window = origin | ~branch_interior(from_ends(*np.broadcast_arrays(lo, hi)), near)
            window_lo, window_hi = round_down(reference - _PI_HI), round_up(reference + _PI_HI)
        if np.any(window):
            lo = np.where(window, window_lo, lo)
            hi = np.where(window, window_hi, hi)
    return from_ends(*np.broadcast_arrays(lo, hi))


def branch_interior(angle: Interval, near: ArrayLike | None = None) -> NDArray[np.bool_]:
    """Whether each angle interval lies strictly inside ``(near - pi, near + pi)``.

    The float rule of :func:`arctan2` jumps by 2 pi at ``near +- pi`` (at +-pi without
    ``near``): an :func:`arctan2` result is a continuous function of its box where this is
    True, and a derivative bound (a mean-value form) holds only there. Decided rigorously: False
    where in doubt.
    """
    reference = np.zeros(()) if near is None else np.asarray(near, dtype=np.float64)
    with np.errstate(all="ignore"):
        return np.asarray(
            (angle.lo > round_up(reference - _PI_LO)) & (angle.hi < round_down(reference + _PI_LO))
        )
