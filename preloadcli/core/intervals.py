"""Rigorous interval arithmetic over numpy, vectorised over batches of intervals.

An :class:`Interval` holds two float64 arrays ``lo`` and ``hi`` of one shape: a batch of
closed real intervals ``[lo, hi]`` (boxes lead, like poses). Every result encloses the exact
range of the real operation over its arguments:

- **Outward rounding.** numpy computes in round-to-nearest, so every lower end is pushed down
  and every upper end up after each operation, by :func:`round_down` / :func:`round_up`:
  ``x -/+ (|x| + 2**-1022) * k * 2**-52``, which moves ``x`` by at least ``k`` units in the
  last place (ulps; the ``2**-1022`` term covers zero and subnormals), in four in-place numpy
  passes and a NaN check, where one ``np.nextafter`` costs as much as 35 additions here.
  ``k = 1`` for ``+ - * /`` (IEEE 754 rounds each to nearest, half an ulp off); ``k = 2`` for
  ``sqrt`` (IEEE 754 also rounds it correctly; the second ulp is insurance against a build
  that does not); ``k = 8`` for ``sin``, ``cos``, ``arctan`` and ``arctan2``, whose numpy
  implementations are not correctly rounded: the largest documented error of the libraries
  numpy dispatches them to on x86-64 is 4 ulps (Intel SVML for AVX-512, numpy pull request
  19478), glibc's table states at most 2; ``k`` doubles the larger.
  ``tests/core/test_intervals.py`` measures numpy's error on this machine against arb.
- **Floats are exact.** A float operand (python float, numpy scalar or float array) stands for
  exactly that double. ``0.1`` is not the real one tenth; the constants :data:`PI`,
  :data:`HALF_PI` and :data:`TWO_PI` enclose the real ones. Integers beyond ``2**53`` and long
  doubles are enclosed when they do not convert exactly.
- **Unbounded and empty.** An end may be infinite (``[-inf, 2]``); an overflowing end becomes
  infinite in the safe direction. Division by an interval that contains 0 gives the entire line
  ``[-inf, inf]``. ``sqrt`` takes the part of its argument ``>= 0``; the caller checks the
  domain. An empty result (``sqrt`` of a negative interval, the intersection of disjoint
  intervals) is ``[nan, nan]``: every comparison on it is False, so it never proves anything,
  and it stays empty through arithmetic.

**Two implementations.** ``+ - * /``, :func:`square`, :func:`sqrt` and :func:`product_rule`
run either as the numpy code here (the reference, and the fallback without numba) or, once
engaged (:func:`use`, :func:`accelerate`; ``PRELOADCLI_INTERVALS``), as one compiled ufunc each
(:mod:`preloadcli.core.compiled_intervals`, the same formulas: bit-identical results). The
other functions are numpy's in both. A traced Interval (:mod:`preloadcli.core.tape`) records them.

The module functions (:func:`sqrt`, :func:`square`, ...) take Intervals or plain numbers (then
numpy's); sin, cos, arctan and arctan2 are in :mod:`preloadcli.core.transcendental`.
``preloadcli.core.numeric`` adds derivatives and is the namespace to pass as ``xp`` to models.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any, NoReturn, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

from preloadcli.core.linalg import axis_sum

FloatArray: TypeAlias = NDArray[np.float64]
#: Plain numbers an Interval operation accepts beside Intervals: each stands for its exact value.
Real: TypeAlias = float | int | np.floating[Any] | np.integer[Any] | NDArray[Any]

#: Ulps added outward after ``+ - * /`` (each correctly rounded to nearest by IEEE 754).
BASIC_ULPS = 1
#: Ulps added outward after ``sqrt`` (correctly rounded by IEEE 754; one ulp of insurance).
SQRT_ULPS = 2
#: Ulps added outward after sin, cos, arctan, arctan2: twice the largest documented error (4).
TRANSCENDENTAL_ULPS = 8

_EPS = 2.0**-52
_TINY = 2.0**-1022
_MAX = float(np.finfo(np.float64).max)
_EXACT_INTEGER = 2.0**53
_PI_LO = float(np.pi)  # the double nearest pi lies below pi
_PI_HI = float(np.nextafter(np.pi, np.inf))


#: The environment variable that chooses the implementation of the elementary operations
#: (:func:`use`): ``numpy``, ``compiled`` or ``auto`` (the default).
IMPLEMENTATION_VARIABLE = "PRELOADCLI_INTERVALS"
IMPLEMENTATIONS = ("auto", "numpy", "compiled")
#: The compiled operations (:mod:`preloadcli.core.compiled_intervals`) once engaged, else None.
_FAST: Any = None
#: The most numbers of a compiled result whose ends stay views of it (:func:`_pair`).
_VIEWED = 1024
#: The implementation :func:`use` chose (None: the environment's).
_CHOSEN: str | None = None
#: Whether :func:`accelerate` found numba missing under ``auto`` (it does not look again).
_UNSUPPORTED = False


def implementation_setting() -> str:
    """The chosen implementation: :func:`use`'s, else the environment variable's, else auto.

    Raises
    ------
    ValueError
        If ``PRELOADCLI_INTERVALS`` is set to anything else than one of :data:`IMPLEMENTATIONS`.
    """
    if _CHOSEN is not None:
        return _CHOSEN
    setting = os.environ.get(IMPLEMENTATION_VARIABLE, "auto").strip().lower() or "auto"
    if setting not in IMPLEMENTATIONS:
        raise ValueError(
            f"{IMPLEMENTATION_VARIABLE}={setting!r}: expected one of {', '.join(IMPLEMENTATIONS)}"
        )
    return setting


def implementation() -> str:
    """Which implementation runs the elementary operations now: ``compiled`` or ``numpy``."""
    return "numpy" if _FAST is None else "compiled"


def use(setting: str | None) -> None:
    """Choose the implementation of ``+ - * /``, :func:`square` and :func:`sqrt` on Intervals.

    Parameters
    ----------
    setting : {"auto", "numpy", "compiled"} or None
        ``numpy``: the numpy code of this module (the reference). ``compiled``: one compiled
        pass per operation (:mod:`preloadcli.core.compiled_intervals`), loaded now. ``auto``:
        numpy until a caller that runs long enough calls :func:`accelerate` (the certifier
        does), then compiled where it is supported. None: back to the environment variable
        ``PRELOADCLI_INTERVALS`` (default ``auto``). The results are bit-identical either way.

    Raises
    ------
    ValueError
        If ``setting`` is not one of :data:`IMPLEMENTATIONS` or None.
    RuntimeError
        If ``compiled`` is asked for where numba is not installed.
    """
    global _CHOSEN, _FAST, _UNSUPPORTED
    if setting is not None and setting not in IMPLEMENTATIONS:
        raise ValueError(f"interval implementation {setting!r}: expected one of {IMPLEMENTATIONS}")
    previous, _CHOSEN = _CHOSEN, setting
    _FAST, _UNSUPPORTED = None, False
    if implementation_setting() == "compiled":
        try:
            accelerate()
        except RuntimeError:  # numba is not installed: the choice is not made
            _CHOSEN = previous
            raise


def accelerate() -> bool:
    """Engage the compiled operations unless the setting is ``numpy`` (:func:`use`).

    Loading them imports numba and builds their ufunc loops (about 0.9 s on the idle 2-core
    machine), so a caller engages them when the work ahead pays for it. Returns whether they
    run (False where numba is not installed, under ``auto``; ``compiled`` there raises
    RuntimeError).
    """
    global _FAST, _UNSUPPORTED
    if _FAST is None and not _UNSUPPORTED and implementation_setting() != "numpy":
        from preloadcli.core import compiled_intervals

        if implementation_setting() == "compiled" or compiled_intervals.supported():
            _FAST = compiled_intervals.load()
        else:  # asked again after every enclosure: the answer does not change
            _UNSUPPORTED = True
    return _FAST is not None


def round_down(x: FloatArray, ulps: int = BASIC_ULPS) -> FloatArray:
    """A float at least ``ulps`` ulps below each element of ``x`` (``-inf`` stays)."""
    step = np.abs(x)
    if np.ndim(step) == 0:
        low = x - (step + _TINY) * (ulps * _EPS)
    else:  # in place: no temporaries beyond the result
        step += _TINY
        step *= ulps * _EPS
        low = np.subtract(x, step, out=step)
    if np.isnan(low).any():  # +inf - inf: an overflowed lower end, truly a finite real
        low = np.where(x == np.inf, _MAX, low)
    return low


def round_up(x: FloatArray, ulps: int = BASIC_ULPS) -> FloatArray:
    """A float at least ``ulps`` ulps above each element of ``x`` (``inf`` stays)."""
    step = np.abs(x)
    if np.ndim(step) == 0:
        high = x + (step + _TINY) * (ulps * _EPS)
    else:
        step += _TINY
        step *= ulps * _EPS
        high = np.add(x, step, out=step)
    if np.isnan(high).any():
        high = np.where(x == -np.inf, -_MAX, high)
    return high


def _pair(both: Any) -> Interval:
    """An Interval from a compiled operation's result ``lo + 1j hi``: its ``.real`` and ``.imag``
    views (read-only), copied past :data:`_VIEWED` numbers: compiled loops read a view's stride
    of two doubles one number at a time, 3 to 10 times slower than contiguous ends."""
    both = np.asarray(both)  # a numpy scalar from 0-d operands
    both.setflags(write=False)
    copied = both.size > _VIEWED
    result = object.__new__(Interval)
    object.__setattr__(result, "lo", _frozen(both.real.copy()) if copied else both.real)
    object.__setattr__(result, "hi", _frozen(both.imag.copy()) if copied else both.imag)
    return result


def _compiled(name: str, x: Interval | Real, y: Interval | Real) -> Interval | None:
    """The compiled operation ``name`` (add, sub, mul, div) of ``x`` and ``y`` (an Interval's
    ends; an exact number ``v`` as ``v, v``), or None where the compiled ones are not engaged."""
    fast = _FAST  # read once: another thread's use() may reset it
    if fast is None:
        return None
    x_lo, x_hi = (x.lo, x.hi) if isinstance(x, Interval) else (x, x)
    y_lo, y_hi = (y.lo, y.hi) if isinstance(y, Interval) else (y, y)
    return _pair(getattr(fast, name)(x_lo, x_hi, y_lo, y_hi))


def _frozen(values: Any) -> FloatArray:
    array = np.asarray(values)
    array.flags.writeable = False
    return array


def from_ends(lo: Any, hi: Any) -> Interval:
    """An Interval from fresh endpoint arrays, without copies or checks."""
    result = object.__new__(Interval)
    object.__setattr__(result, "lo", _frozen(lo))
    object.__setattr__(result, "hi", _frozen(hi))
    return result


def exact_operand(value: object) -> Interval | FloatArray | float | None:
    """A number as exact float64, or an Interval enclosing it when conversion would round.

    Returns
    -------
    Interval, ndarray, float or None
        An Interval as it is; a python or numpy float, or an integer up to ``2**53``, as a
        float; a float, integer or long double array as a float64 array where that conversion
        is exact, else as an Interval around it; None for anything else (not a real number).
    """
    if isinstance(value, Interval):
        return value
    if isinstance(value, float | np.float64 | np.float32 | np.float16):
        return float(value)
    if isinstance(value, int) and not isinstance(value, bool):
        if abs(value) <= _EXACT_INTEGER:
            return float(value)
        try:
            nearest = float(value)
        except OverflowError:
            beyond = from_ends(np.float64(_MAX), np.float64(np.inf))
            return beyond if value > 0 else -beyond
        return from_ends(np.nextafter(nearest, -np.inf), np.nextafter(nearest, np.inf))
    if isinstance(value, np.generic) and not isinstance(value, np.bool_):
        value = np.asarray(value)
    if not isinstance(value, np.ndarray):
        return None
    kind = value.dtype.kind
    if kind == "f" and value.dtype.itemsize <= 8:
        return value.astype(np.float64, copy=False)
    if kind not in "fiu":
        return None
    converted = value.astype(np.float64)
    with np.errstate(all="ignore"):
        if kind == "f":
            inexact = converted.astype(value.dtype) != value
        else:
            inexact = np.abs(converted) > _EXACT_INTEGER
    if not inexact.any():
        return converted
    return from_ends(
        np.where(inexact, np.nextafter(converted, -np.inf), converted),
        np.where(inexact, np.nextafter(converted, np.inf), converted),
    )


def as_interval(value: Interval | Real) -> Interval:
    """An Interval enclosing ``value``: itself, or the thin interval of a number.

    Raises
    ------
    TypeError
        If ``value`` is neither an Interval nor a real number or array.
    """
    operand = exact_operand(value)
    if operand is None:
        raise TypeError(f"expected an Interval or real numbers, got {type(value).__name__}")
    if isinstance(operand, Interval):
        return operand
    return Interval.point(operand)


def _fix_zero_products(lo: FloatArray, hi: FloatArray, *factors: Any) -> tuple[Any, Any]:
    """Products that are NaN only because 0 met inf (``[0, 0] * [-inf, inf]``) are 0."""
    if not np.isnan(lo).any():
        return lo, hi
    defined = ~np.isnan(factors[0])
    for factor in factors[1:]:
        defined = defined & ~np.isnan(factor)  # broadcast: the factors' shapes may differ
    return np.where(np.isnan(lo) & defined, 0.0, lo), np.where(np.isnan(hi) & defined, 0.0, hi)


class Interval:
    """A batch of closed real intervals ``[lo, hi]``, immutable.

    Parameters
    ----------
    lo, hi : array_like
        Lower and upper ends, broadcast to one shape and copied. ``lo <= hi`` elementwise;
        both NaN marks an empty interval. Infinite ends are allowed (``lo`` not ``+inf``,
        ``hi`` not ``-inf``).

    Attributes
    ----------
    lo, hi : ndarray of float64
        Read-only arrays of one shape.

    Raises
    ------
    ValueError
        If some ``lo > hi``, only one end is NaN, ``lo`` is ``+inf`` or ``hi`` is ``-inf``;
        the message names the first such element.

    Notes
    -----
    Arithmetic with Intervals, python and numpy numbers and float arrays, on either side, is
    rounded outward (module docstring). ``__array_ufunc__ = None`` makes ``ndarray * Interval``
    defer to :class:`Interval`. An Interval has no truth value: compare ``lo`` or ``hi``.

    Examples
    --------
    >>> x = Interval([0.0, 1.0], [0.5, 2.0])
    >>> (x * x - 1.0).shape
    (2,)
    """

    __slots__ = ("lo", "hi")
    __array_ufunc__ = None

    lo: FloatArray
    hi: FloatArray

    def __init__(self, lo: ArrayLike, hi: ArrayLike) -> None:
        low, high = np.broadcast_arrays(np.array(lo, dtype=float), np.array(hi, dtype=float))
        low, high = np.array(low), np.array(high)
        bad = (low > high) | (np.isnan(low) != np.isnan(high)) | (low == np.inf) | (high == -np.inf)
        if bad.any():
            where = tuple(int(i) for i in np.argwhere(bad)[0])
            raise ValueError(
                f"Interval ends at index {where} are [{low[where]!r}, {high[where]!r}]: "
                "expected lo <= hi, both NaN (empty) or neither, lo < inf and hi > -inf"
            )
        object.__setattr__(self, "lo", _frozen(low))
        object.__setattr__(self, "hi", _frozen(high))

    def __setattr__(self, name: str, value: object) -> NoReturn:
        raise AttributeError("Interval is immutable")

    def __delattr__(self, name: str) -> NoReturn:
        raise AttributeError("Interval is immutable")

    # -- construction -----------------------------------------------------------------------

    @classmethod
    def point(cls, x: ArrayLike) -> Interval:
        """The thin intervals ``[x, x]`` (``x`` taken exactly; see :func:`as_interval`)."""
        value = np.array(x, dtype=np.float64)
        if (value == np.inf).any() or (value == -np.inf).any():
            raise ValueError("a point interval needs finite values (or NaN for empty)")
        return from_ends(value, value)

    @classmethod
    def hull(cls, a: Interval | Real, b: Interval | Real) -> Interval:
        """The smallest intervals containing both ``a`` and ``b`` (an empty one is ignored)."""
        first, second = as_interval(a), as_interval(b)
        return from_ends(np.fmin(first.lo, second.lo), np.fmax(first.hi, second.hi))

    @classmethod
    def entire(cls, shape: tuple[int, ...] = ()) -> Interval:
        """Intervals ``[-inf, inf]`` of the given shape."""
        return from_ends(np.full(shape, -np.inf), np.full(shape, np.inf))

    # -- shape ------------------------------------------------------------------------------

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the batch."""
        return self.lo.shape

    @property
    def ndim(self) -> int:
        """Number of batch axes."""
        return self.lo.ndim

    @property
    def size(self) -> int:
        """Number of intervals."""
        return self.lo.size

    def __len__(self) -> int:
        if self.lo.ndim == 0:
            raise TypeError("len() of a 0-d Interval")
        return self.lo.shape[0]

    def _view(self, view: Callable[[FloatArray], FloatArray]) -> Interval:
        """The same view of both ends (one array for a thin interval: it stays thin)."""
        lo = view(self.lo)
        return from_ends(lo, lo if self.hi is self.lo else view(self.hi))

    def __getitem__(self, key: Any) -> Interval:
        return self._view(lambda end: end[key])

    def reshape(self, *shape: Any) -> Interval:
        """The same intervals in another shape (as ``ndarray.reshape``)."""
        return self._view(lambda end: end.reshape(*shape))

    def broadcast_to(self, shape: tuple[int, ...]) -> Interval:
        """A read-only view broadcast to ``shape`` (as ``np.broadcast_to``)."""
        return self._view(lambda end: np.broadcast_to(end, shape))

    def __repr__(self) -> str:
        if self.lo.ndim == 0:
            return f"Interval({float(self.lo)!r}, {float(self.hi)!r})"
        return f"Interval(lo={self.lo!r}, hi={self.hi!r})"

    def __bool__(self) -> NoReturn:
        raise TypeError("the truth value of an Interval is ambiguous; compare .lo or .hi")

    # -- measures ---------------------------------------------------------------------------

    @property
    def mid(self) -> FloatArray:
        """A float in each interval near its midpoint (0 for the entire line, NaN if empty)."""
        with np.errstate(all="ignore"):
            middle = np.clip(0.5 * self.lo + 0.5 * self.hi, self.lo, self.hi)
        if np.isnan(middle).any():
            middle = np.where((self.lo == -np.inf) & (self.hi == np.inf), 0.0, middle)
        return np.asarray(middle)

    @property
    def rad(self) -> FloatArray:
        """An upper bound of the distance from :attr:`mid` to either end."""
        middle = self.mid
        with np.errstate(all="ignore"):
            return np.asarray(round_up(np.maximum(middle - self.lo, self.hi - middle)))

    @property
    def width(self) -> FloatArray:
        """An upper bound of ``hi - lo``."""
        with np.errstate(all="ignore"):
            return np.asarray(round_up(self.hi - self.lo))

    @property
    def mag(self) -> FloatArray:
        """Magnitude: the largest ``|x|`` in each interval."""
        return np.asarray(np.maximum(-self.lo, self.hi))

    @property
    def mig(self) -> FloatArray:
        """Mignitude: the smallest ``|x|`` in each interval."""
        return np.asarray(np.maximum(np.maximum(self.lo, -self.hi), 0.0))

    @property
    def is_empty(self) -> NDArray[np.bool_]:
        """Which intervals are empty (``[nan, nan]``)."""
        return np.isnan(self.lo)

    def contains(self, x: Interval | Real) -> NDArray[np.bool_]:
        """Whether each interval contains the number ``x`` (or, for an Interval, all of it).

        An empty interval contains nothing and is contained in nothing (False).
        """
        other = as_interval(x)
        return (self.lo <= other.lo) & (other.hi <= self.hi)

    def contains_zero(self) -> NDArray[np.bool_]:
        """Whether each interval contains 0."""
        return (self.lo <= 0.0) & (self.hi >= 0.0)

    def intersect(self, other: Interval | Real) -> Interval:
        """The intersections with ``other``; ``[nan, nan]`` where they are disjoint."""
        second = as_interval(other)
        lo = np.maximum(self.lo, second.lo)
        hi = np.minimum(self.hi, second.hi)
        disjoint = lo > hi
        if disjoint.any():
            lo = np.where(disjoint, np.nan, lo)
            hi = np.where(disjoint, np.nan, hi)
        return from_ends(lo, hi)

    def sum(self, axis: int | None = None) -> Interval:
        """Enclosure of the sums along ``axis`` (all elements if None): a float sum of ``n``
        terms (:func:`~preloadcli.core.linalg.axis_sum`), in any order, is within ``gamma_(n-1)
        sum |x_i|`` of the exact sum, ``gamma_m = m u / (1 - m u)``, ``u = 2**-53`` (Higham,
        Accuracy and Stability of Numerical Algorithms, 2nd ed., Eq. 4.4). Each end is moved
        outward by ``n 2**-52`` times the computed ``sum |x_i|`` (twice ``gamma_(n-1)``, which
        also covers the rounding of that sum) plus ``n 2**-1074`` for underflow, then rounded
        outward."""
        count = self.lo.size if axis is None else self.lo.shape[axis]
        scale = count * _EPS
        floor = count * 2.0**-1074
        with np.errstate(all="ignore"):
            low, high = axis_sum(self.lo, axis), axis_sum(self.hi, axis)
            lo = round_down(low - (axis_sum(np.abs(self.lo), axis) * scale + floor))
            hi = round_up(high + (axis_sum(np.abs(self.hi), axis) * scale + floor))
            if np.isnan(lo).any() or np.isnan(hi).any():  # an overflowed partial sum
                lo = np.where(np.isnan(lo) & (low == np.inf), _MAX, lo)
                hi = np.where(np.isnan(hi) & (high == -np.inf), -_MAX, hi)
        return from_ends(lo, hi)

    # -- arithmetic -------------------------------------------------------------------------

    def __pos__(self) -> Interval:
        return self

    def __neg__(self) -> Interval:
        return from_ends(-self.hi, -self.lo)

    def __abs__(self) -> Interval:
        return from_ends(self.mig, self.mag)

    def __add__(self, other: object) -> Interval:
        value = exact_operand(other)
        if value is None:
            return NotImplemented
        if (compiled := _compiled("add", self, value)) is not None:
            return compiled
        with np.errstate(all="ignore"):
            if isinstance(value, Interval):
                return from_ends(round_down(self.lo + value.lo), round_up(self.hi + value.hi))
            return from_ends(round_down(self.lo + value), round_up(self.hi + value))

    __radd__ = __add__

    def __sub__(self, other: object) -> Interval:
        value = exact_operand(other)
        if value is None:
            return NotImplemented
        if (compiled := _compiled("sub", self, value)) is not None:
            return compiled
        with np.errstate(all="ignore"):
            if isinstance(value, Interval):
                return from_ends(round_down(self.lo - value.hi), round_up(self.hi - value.lo))
            return from_ends(round_down(self.lo - value), round_up(self.hi - value))

    def __rsub__(self, other: object) -> Interval:
        value = exact_operand(other)
        if value is None:
            return NotImplemented
        if isinstance(value, Interval):
            return value - self
        if (compiled := _compiled("sub", value, self)) is not None:
            return compiled
        with np.errstate(all="ignore"):
            return from_ends(round_down(value - self.hi), round_up(value - self.lo))

    def __mul__(self, other: object) -> Interval:
        value = exact_operand(other)
        if value is None:
            return NotImplemented
        if isinstance(value, Interval) and value.lo is value.hi:  # thin: as a number
            value = value.lo
        elif isinstance(value, Interval) and self.lo is self.hi:
            return value * self.lo
        if (compiled := _compiled("mul", self, value)) is not None:
            return compiled
        with np.errstate(all="ignore"):
            if isinstance(value, Interval):
                p1, p2 = self.lo * value.lo, self.lo * value.hi
                p3, p4 = self.hi * value.lo, self.hi * value.hi
                lo, hi = _extremes(p1, p2, p3, p4)
                lo, hi = _fix_zero_products(lo, hi, self.lo, value.lo)
            else:
                p1, p2 = self.lo * value, self.hi * value
                lo, hi = _fix_zero_products(np.fmin(p1, p2), np.fmax(p1, p2), self.lo, value)
            return from_ends(round_down(lo), round_up(hi))

    __rmul__ = __mul__

    def __truediv__(self, other: object) -> Interval:
        value = exact_operand(other)
        if value is None:
            return NotImplemented
        if (compiled := _compiled("div", self, value)) is not None:
            return compiled
        with np.errstate(all="ignore"):
            if isinstance(value, Interval):
                q1, q2 = self.lo / value.lo, self.lo / value.hi
                q3, q4 = self.hi / value.lo, self.hi / value.hi
                lo, hi = _extremes(q1, q2, q3, q4)
                zero = value.contains_zero()
            else:
                q1, q2 = self.lo / value, self.hi / value
                lo, hi = np.fmin(q1, q2), np.fmax(q1, q2)
                zero = np.asarray(value) == 0.0
            return _entire_where(zero, round_down(lo), round_up(hi))

    def __rtruediv__(self, other: object) -> Interval:
        value = exact_operand(other)
        if value is None:
            return NotImplemented
        if isinstance(value, Interval):
            return value / self
        if (compiled := _compiled("div", value, self)) is not None:
            return compiled
        with np.errstate(all="ignore"):
            q1, q2 = value / self.lo, value / self.hi
            lo, hi = np.fmin(q1, q2), np.fmax(q1, q2)
            return _entire_where(self.contains_zero(), round_down(lo), round_up(hi))

    def __pow__(self, exponent: int) -> Interval:
        """Integer powers, tight (``x**2`` is :func:`square`; negative powers divide 1)."""
        if not isinstance(exponent, int | np.integer) or isinstance(exponent, bool):
            return NotImplemented
        n = int(exponent)
        if n < 0:
            return 1.0 / self ** (-n)
        if n == 0:
            one = np.where(self.is_empty, np.nan, 1.0)
            return from_ends(one, one.copy())
        if n == 1:
            return self
        if n == 2:
            return square(self)
        if n % 2 == 0:
            base = abs(self)
            return from_ends(_thin_power(base.lo, n).lo, _thin_power(base.hi, n).hi)
        return from_ends(_thin_power(self.lo, n).lo, _thin_power(self.hi, n).hi)


def product_rule(
    da: Interval | FloatArray,
    b: Interval | FloatArray,
    a: Interval | FloatArray,
    db: Interval | FloatArray,
) -> Interval | FloatArray:
    """``da * b[..., None] + a[..., None] * db``: the gradient of a product of two duals
    (:class:`~preloadcli.core.dual.Dual`, values ``a, b`` and gradients ``da, db``).

    With an Interval among the operands, the result encloses the exact one: a product of two
    floats (a float gradient times a float value) is rounded outward as ``Interval.__mul__``
    rounds a product, not left to round to nearest (whose half ulp a cancellation in the sum
    would expose). With the compiled operations engaged (the other operands float64 arrays),
    one compiled pass with the same results as the three operations; else those.
    """
    fast = _FAST  # read once: another thread's use() may reset it
    rigorous = any(isinstance(part, Interval) for part in (da, b, a, db))
    for part in (da, b, a, db) if rigorous else ():
        if isinstance(part, Interval) and type(part) is not Interval:  # traced: core/tape.py
            return part.product_rule(da, b, a, db)  # type: ignore[attr-defined]
    if fast is not None and rigorous:
        ends: list[FloatArray] = []
        for part, trailing in ((da, False), (b, True), (a, True), (db, False)):
            if isinstance(part, Interval):
                low, high = part.lo, part.hi
            elif isinstance(part, np.ndarray) and part.dtype == np.float64:
                low = high = part
            else:
                break
            ends += (low[..., None], high[..., None]) if trailing else (low, high)
        else:
            return _pair(fast.product_rule(*ends))
    if not rigorous:
        return da * b[..., None] + a[..., None] * db
    return _rounded_product(da, b[..., None]) + _rounded_product(a[..., None], db)


def _rounded_product(x: Interval | FloatArray, y: Interval | FloatArray) -> Interval:
    """``x * y`` as an Interval: a product of two floats rounded outward (``x`` as ``[x, x]``,
    as the compiled operations take a float)."""
    if isinstance(x, Interval) or isinstance(y, Interval):
        return as_interval(x * y)
    value = np.asarray(x, dtype=np.float64)
    return from_ends(value, value) * y


def _extremes(p1: Any, p2: Any, p3: Any, p4: Any) -> tuple[Any, Any]:
    """Smallest and largest of four candidate ends, ignoring NaN (0 * inf, inf / inf)."""
    if np.ndim(p1) == 0 or np.shape(p1) != np.shape(p4):
        return np.fmin(np.fmin(p1, p2), np.fmin(p3, p4)), np.fmax(np.fmax(p1, p2), np.fmax(p3, p4))
    hi = np.fmax(p1, p2)
    np.fmax(hi, p3, out=hi)
    np.fmax(hi, p4, out=hi)
    lo = np.fmin(p1, p2, out=p1)
    np.fmin(lo, p3, out=lo)
    np.fmin(lo, p4, out=lo)
    return lo, hi


def _entire_where(mask: NDArray[np.bool_], lo: FloatArray, hi: FloatArray) -> Interval:
    if mask.any():
        lo = np.where(mask, -np.inf, lo)
        hi = np.where(mask, np.inf, hi)
    return from_ends(lo, hi)


def _thin_power(x: FloatArray, n: int) -> Interval:
    """Enclosure of ``x**n`` (n >= 1) by outward-rounded repeated squaring."""
    base = from_ends(x, x)
    result: Interval | None = None
    while n:
        if n & 1:
            result = base if result is None else result * base
        n >>= 1
        if n:
            base = base * base
    assert result is not None
    return result


#: The real number pi, enclosed.
PI = from_ends(np.float64(_PI_LO), np.float64(_PI_HI))
#: pi / 2, enclosed.
HALF_PI = from_ends(np.float64(_PI_LO / 2), np.float64(_PI_HI / 2))
#: 2 pi, enclosed.
TWO_PI = from_ends(np.float64(2 * _PI_LO), np.float64(2 * _PI_HI))


# -- elementary functions ---------------------------------------------------------------------


def square(x: Interval | Real) -> Interval | Any:
    """``x**2``, tight: ``[mig**2, mag**2]`` (0 at the bottom when ``x`` contains 0)."""
    if not isinstance(x, Interval):
        return np.square(x)
    if type(x) is not Interval:  # a traced interval (core/tape.py) records the operation
        return x.unary("square")  # type: ignore[attr-defined]
    fast = _FAST  # read once: another thread's use() may reset it
    if fast is not None:
        return _pair(fast.square(x.lo, x.hi))
    with np.errstate(all="ignore"):
        small, large = x.mig, x.mag
        return from_ends(np.maximum(round_down(small * small), 0.0), round_up(large * large))


def sqrt(x: Interval | Real) -> Interval | Any:
    """Square root of the part of ``x`` that is ``>= 0``.

    The caller checks the domain: ``sqrt([-1, 4])`` is ``[0, 2]`` and ``sqrt([-4, -1])`` empty.
    Rounded outward by :data:`SQRT_ULPS`.
    """
    if not isinstance(x, Interval):
        return np.sqrt(x)
    if type(x) is not Interval:
        return x.unary("sqrt")  # type: ignore[attr-defined]
    fast = _FAST  # read once: another thread's use() may reset it
    if fast is not None:
        return _pair(fast.sqrt(x.lo, x.hi))
    with np.errstate(all="ignore"):
        lo = np.maximum(round_down(np.sqrt(np.maximum(x.lo, 0.0)), SQRT_ULPS), 0.0)
        hi = round_up(np.sqrt(x.hi), SQRT_ULPS)
        if np.isnan(hi).any():  # hi < 0: empty
            lo = np.where(np.isnan(hi), np.nan, lo)
    return from_ends(lo, hi)


def absolute(x: Interval | Real) -> Interval | Any:
    """``|x|``: ``[mig, mag]`` (exact)."""
    if not isinstance(x, Interval):
        return np.abs(x)
    return abs(x)


def hypot(x: Interval | Real, y: Interval | Real) -> Interval | Any:
    """``sqrt(x**2 + y**2)``."""
    if not isinstance(x, Interval) and not isinstance(y, Interval):
        return np.hypot(x, y)
    return sqrt(square(as_interval(x)) + square(as_interval(y)))


def minimum(a: Interval | Real, b: Interval | Real) -> Interval | Any:
    """Elementwise minimum (exact)."""
    if not isinstance(a, Interval) and not isinstance(b, Interval):
        return np.minimum(a, b)
    first, second = as_interval(a), as_interval(b)
    return from_ends(np.minimum(first.lo, second.lo), np.minimum(first.hi, second.hi))


def maximum(a: Interval | Real, b: Interval | Real) -> Interval | Any:
    """Elementwise maximum (exact)."""
    if not isinstance(a, Interval) and not isinstance(b, Interval):
        return np.maximum(a, b)
    first, second = as_interval(a), as_interval(b)
    return from_ends(np.maximum(first.lo, second.lo), np.maximum(first.hi, second.hi))


def where(mask: ArrayLike, a: Interval, b: Interval) -> Interval:
    """Elementwise ``a`` where ``mask`` else ``b`` (``np.where`` on both ends)."""
    return from_ends(*np.broadcast_arrays(np.where(mask, a.lo, b.lo), np.where(mask, a.hi, b.hi)))


def concatenate(parts: Sequence[Interval | Real], axis: int = 0) -> Interval:
    """Join Intervals (or numbers, as thin intervals) along an existing axis."""
    pieces = [as_interval(part) for part in parts]
    return from_ends(
        np.concatenate([p.lo for p in pieces], axis=axis),
        np.concatenate([p.hi for p in pieces], axis=axis),
    )


def stack(parts: Sequence[Interval | Real], axis: int = 0) -> Interval:
    """Join Intervals (or numbers, as thin intervals) along a new axis."""
    pieces = [as_interval(part) for part in parts]
    lo = np.stack(np.broadcast_arrays(*[p.lo for p in pieces]), axis=axis)
    hi = np.stack(np.broadcast_arrays(*[p.hi for p in pieces]), axis=axis)
    return from_ends(lo, hi)
