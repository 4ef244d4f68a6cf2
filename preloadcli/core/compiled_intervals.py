"""The interval layer's elementary operations compiled (numba, the optional extra ``[fast]``).

:class:`~preloadcli.core.intervals.Interval` spends its time on per-call overhead, not on
arithmetic: the certifier's generations are small (tens of boxes), and each numpy operation is
a dozen passes (four products, their extremes, the outward rounding's four in-place passes,
NaN checks, an ``np.errstate``). Here each operation is one compiled ufunc: numpy broadcasts
the operands, and one loop computes both ends of each result, returned as one complex array
``lo + 1j hi`` whose ``.real`` and ``.imag`` views are the new Interval's ends.

The kernels are the numpy layer's formulas, operation for operation, so that their results are
bit-identical to it (``tests/core/test_compiled_intervals.py`` checks it on edge cases):

- the same outward rounding ``x -/+ (|x| + 2**-1022) * (k 2**-52)`` with the same ``k``
  (:data:`~preloadcli.core.intervals.BASIC_ULPS`, :data:`~preloadcli.core.intervals.SQRT_ULPS`),
  ``+inf`` rounded down to the largest float and ``-inf`` up to its negative;
- the same candidate ends in the same order, their extremes ignoring NaN (numpy's ``fmin``,
  ``fmax``; which zero such a tie returns does not matter: the outward rounding of ``+0`` and
  ``-0`` is the same), NaN propagated where numpy's ``maximum`` propagates it;
- a product that is NaN only because 0 met an infinity is 0; a division by an interval that
  contains 0 is the entire line.

``+ - * /`` and ``sqrt`` are correctly rounded by IEEE 754 in numpy and in LLVM alike, and the
kernels are compiled without fast-math (no fused multiply-adds, no reassociation), so every
intermediate is the same double. As ufuncs, sin, cos, arctan and arctan2 stay numpy's, and so
do the sums (numpy's pairwise order); the tape interpreter (:func:`run_tape`) has them as
kernels too, calling the C library's functions, which are numpy's own for float64 where numpy
has no vectorised version of them (without AVX-512: ``tests/core/test_tape_operations.py``
checks it bit for bit).

numpy checks the floating-point status after every ufunc and warns on an overflow, an invalid
operation (``inf - inf``) or a division by zero, which interval ends meet routinely: the numpy
layer silences them with ``np.errstate``, which costs more than a compiled operation; the
operations here set numpy's error state to ignore for the call through its context variable
(:func:`_quietly`), a tenth of the cost, and ``np.errstate`` where that numpy internal is absent.

Loaded by :func:`load`, from numba's on-disk cache after the first time; numba is imported
only then.
"""

from __future__ import annotations

import importlib
import math
import os
import types
from collections.abc import Callable
from functools import cache as memoised
from typing import Any

import numpy as np

from preloadcli.core import compiled

_EPS = 2.0**-52
_TINY = 2.0**-1022
_MAX = float(np.finfo(np.float64).max)
#: ``k 2**-52`` of the outward rounding after ``+ - * /`` (k = 1) and after ``sqrt`` (k = 2),
#: as :mod:`preloadcli.core.intervals` computes it (``ulps * _EPS``).
_BASIC = 1 * _EPS
_SQRT = 2 * _EPS


def supported() -> bool:
    """Whether the compiled operations can run here (numba installed: the ``[fast]`` extra)."""
    return compiled.available()


def _down(x: float, step: float) -> float:
    """``x - (|x| + 2**-1022) * step`` (``intervals.round_down``); ``+inf``: the largest float."""
    return _MAX if x == math.inf else x - (abs(x) + _TINY) * step


def _up(x: float, step: float) -> float:
    """``x + (|x| + 2**-1022) * step`` (``intervals.round_up``); ``-inf``: the smallest float."""
    return -_MAX if x == -math.inf else x + (abs(x) + _TINY) * step


def _fmin(a: float, b: float) -> float:
    """numpy's ``fmin``: the smaller, ignoring a NaN (``b`` if ``a`` is NaN, ``a`` if ``b``)."""
    return a if (a <= b) | (b != b) else b


def _fmax(a: float, b: float) -> float:
    """numpy's ``fmax``: the larger, ignoring a NaN."""
    return a if (a >= b) | (b != b) else b


def _maximum(a: float, b: float) -> float:
    """numpy's ``maximum``: the larger, NaN if either is (``a >= b or isnan(a) ? a : b``)."""
    return a if (a >= b) | (a != a) else b


for _helper in (_down, _up, _fmin, _fmax, _maximum):
    compiled.inlined(_helper)


def add_kernel(alo: float, ahi: float, blo: float, bhi: float) -> complex:
    """``[alo, ahi] + [blo, bhi]`` (``Interval.__add__``; a number ``v`` is ``[v, v]``)."""
    low = alo + blo
    high = ahi + bhi
    return complex(_down(low, _BASIC), _up(high, _BASIC))


def sub_kernel(alo: float, ahi: float, blo: float, bhi: float) -> complex:
    """``[alo, ahi] - [blo, bhi]`` (``Interval.__sub__``, ``__rsub__``)."""
    low = alo - bhi
    high = ahi - blo
    return complex(_down(low, _BASIC), _up(high, _BASIC))


def _product(alo: float, ahi: float, blo: float, bhi: float) -> tuple[float, float]:
    """``[alo, ahi] * [blo, bhi]`` before the outward rounding (``Interval.__mul__``): the
    extremes of the four products (of two for a number ``[v, v]``: the same ones twice; a thin
    interval is such a number), 0 where only ``0 * inf`` is NaN."""
    p1 = alo * blo
    p2 = alo * bhi
    p3 = ahi * blo
    p4 = ahi * bhi
    low = _fmin(_fmin(_fmin(p1, p2), p3), p4)
    high = _fmax(_fmax(_fmax(p1, p2), p3), p4)
    defined = (alo == alo) & (blo == blo)  # neither empty (intervals._fix_zero_products)
    low = 0.0 if (low != low) & defined else low
    high = 0.0 if (high != high) & defined else high
    return low, high


compiled.inlined(_product)


def mul_kernel(alo: float, ahi: float, blo: float, bhi: float) -> complex:
    """``[alo, ahi] * [blo, bhi]`` (``Interval.__mul__``)."""
    low, high = _product(alo, ahi, blo, bhi)
    return complex(_down(low, _BASIC), _up(high, _BASIC))


def product_rule_kernel(
    dalo: float,
    dahi: float,
    blo: float,
    bhi: float,
    alo: float,
    ahi: float,
    dblo: float,
    dbhi: float,
) -> complex:
    """``da * b + a * db`` (``Dual.__mul__``'s gradient), each operation as ``mul_kernel`` and
    ``add_kernel`` do it: one pass instead of three, the same doubles."""
    plo, phi = _product(dalo, dahi, blo, bhi)
    qlo, qhi = _product(alo, ahi, dblo, dbhi)
    low = _down(plo, _BASIC) + _down(qlo, _BASIC)
    high = _up(phi, _BASIC) + _up(qhi, _BASIC)
    return complex(_down(low, _BASIC), _up(high, _BASIC))


def div_kernel(alo: float, ahi: float, blo: float, bhi: float) -> complex:
    """``[alo, ahi] / [blo, bhi]`` (``Interval.__truediv__``, ``__rtruediv__``): the extremes
    of the four quotients; the entire line where ``[blo, bhi]`` contains 0."""
    q1 = alo / blo
    q2 = alo / bhi
    q3 = ahi / blo
    q4 = ahi / bhi
    low = _down(_fmin(_fmin(_fmin(q1, q2), q3), q4), _BASIC)
    high = _up(_fmax(_fmax(_fmax(q1, q2), q3), q4), _BASIC)
    zero = (blo <= 0.0) & (bhi >= 0.0)
    return complex(-math.inf if zero else low, math.inf if zero else high)


def square_kernel(xlo: float, xhi: float) -> complex:
    """``x**2`` (``intervals.square``): ``[mig**2, mag**2]``."""
    small = _maximum(_maximum(xlo, -xhi), 0.0)
    large = _maximum(-xlo, xhi)
    low = small * small
    high = large * large
    return complex(_maximum(_down(low, _BASIC), 0.0), _up(high, _BASIC))


def sqrt_kernel(xlo: float, xhi: float) -> complex:
    """``sqrt`` of the part ``>= 0`` (``intervals.sqrt``); empty where ``xhi < 0``."""
    root_lo = np.sqrt(_maximum(xlo, 0.0))
    root_hi = np.sqrt(xhi)
    high = _up(root_hi, _SQRT)
    low = _maximum(_down(root_lo, _SQRT), 0.0)
    return complex(math.nan if high != high else low, high)


# -- sin, cos, arctan, arctan2, |x|, min, max: the tape's (preloadcli.core.tape) ---------------
#
# The C library's sin, cos, atan and atan2 that numba calls are numpy's own on this machine's
# float64 loops (no vectorised implementation of them without AVX-512): the test of the tape
# compares them bitwise on every run. The candidate ends are taken as numpy's ``minimum`` and
# ``maximum`` take them (NaN if either is, the second of two equal ones).

#: ``k 2**-52`` after sin, cos, arctan (k = :data:`~preloadcli.core.intervals.TRANSCENDENTAL_ULPS`)
#: and (one ulp more: the sum with pi) after arctan2; the constants of
#: :mod:`preloadcli.core.transcendental` (its phase slack, the two doubles around pi).
_TRANSCENDENTAL = 8 * _EPS
_ANGLE = 9 * _EPS
_PHASE_SLACK = 2.0**-46
_PI_LO = float(np.pi)
_PI_HI = float(np.nextafter(np.pi, np.inf))
_TWO_OVER_PI = 2.0 / np.pi
_TURN = 2 * np.pi


def _smaller(a: float, b: float) -> float:
    """numpy's ``minimum``: NaN if either is, else the smaller (of equal ones the second)."""
    return a if (a < b) | (a != a) else b


def _larger(a: float, b: float) -> float:
    """numpy's ``maximum``: NaN if either is, else the larger (of equal ones the second)."""
    return a if (a > b) | (a != a) else b


def _sign(x: float) -> float:
    """numpy's ``sign``: -1, 0 (for either zero) or 1; NaN stays."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else (x if x != x else 0.0))


def _periodic(
    xlo: float, xhi: float, at_lo: float, at_hi: float, peak: float, trough: float
) -> complex:
    """sin or cos of ``[xlo, xhi]`` from its values at the ends (``transcendental._periodic``):
    rounded outward, +-1 where a peak or trough (phases in quarter periods) may lie inside."""
    a = xlo * _TWO_OVER_PI
    b = xhi * _TWO_OVER_PI
    a = a - (abs(a) + 4.0) * _PHASE_SLACK
    b = b + (abs(b) + 4.0) * _PHASE_SLACK
    has_peak = np.floor((b - peak) * 0.25) >= np.ceil((a - peak) * 0.25)
    has_trough = np.floor((b - trough) * 0.25) >= np.ceil((a - trough) * 0.25)
    low = _larger(_down(_smaller(at_lo, at_hi), _TRANSCENDENTAL), -1.0)
    high = _smaller(_up(_larger(at_lo, at_hi), _TRANSCENDENTAL), 1.0)
    return complex(-1.0 if has_trough else low, 1.0 if has_peak else high)


def sin_kernel(xlo: float, xhi: float) -> complex:
    """``sin`` (``transcendental.sin``)."""
    return _periodic(xlo, xhi, math.sin(xlo), math.sin(xhi), 1.0, 3.0)


def cos_kernel(xlo: float, xhi: float) -> complex:
    """``cos`` (``transcendental.cos``)."""
    return _periodic(xlo, xhi, math.cos(xlo), math.cos(xhi), 0.0, 2.0)


def arctan_kernel(xlo: float, xhi: float) -> complex:
    """``arctan`` (``transcendental.arctan``), in ``[-pi/2, pi/2]``."""
    low = _larger(_down(math.atan(xlo), _TRANSCENDENTAL), -_PI_HI / 2)
    high = _smaller(_up(math.atan(xhi), _TRANSCENDENTAL), _PI_HI / 2)
    return complex(low, high)


def _angles(
    ylo: float, yhi: float, xlo: float, xhi: float, reference: float
) -> tuple[float, float, bool]:
    """The hull of a box's corner angles on its continuous branch, shifted by whole turns to
    have its midpoint within pi of ``reference`` (``transcendental.arctan2``, before its
    window), and whether the box contains the origin."""
    meets = (ylo <= 0.0) & (yhi >= 0.0)
    behind = 1.0 if meets & (xhi < 0.0) else 0.0  # meets the negative x axis, not the origin
    sign = 1.0 - 2.0 * behind
    y1, y2, x1, x2 = ylo * sign, yhi * sign, xlo * sign, xhi * sign
    c1, c2 = math.atan2(y1, x1), math.atan2(y1, x2)
    c3, c4 = math.atan2(y2, x1), math.atan2(y2, x2)
    low = _smaller(_smaller(c1, c2), _smaller(c3, c4))
    high = _larger(_larger(c1, c2), _larger(c3, c4))
    low = _larger(_down(low + behind * _PI_LO, _ANGLE), -_PI_HI)
    high = _smaller(_up(high + behind * _PI_HI, _ANGLE), _PI_HI * (1.0 + behind))
    turns = np.rint((reference - (0.5 * low + 0.5 * high)) / _TURN)
    if turns != 0.0:  # the interval [2 pi] times the turns, added (NaN turns: NaN)
        shift_lo, shift_hi = _product(2 * _PI_LO, 2 * _PI_HI, turns, turns)
        low = _down(low + _down(shift_lo, _BASIC), _BASIC)
        high = _up(high + _up(shift_hi, _BASIC), _BASIC)
    return low, high, meets & (xlo <= 0.0) & (xhi >= 0.0)


def arctan2_kernel(ylo: float, yhi: float, xlo: float, xhi: float) -> complex:
    """``arctan2`` without a reference (``transcendental.arctan2``): ``[-pi, pi]`` where the
    box contains the origin."""
    low, high, origin = _angles(ylo, yhi, xlo, xhi, 0.0)
    if origin:
        return complex(-_PI_HI, _PI_HI)
    return complex(low, high)


def _interior(low: float, high: float, near: float) -> bool:
    """Whether ``[low, high]`` lies strictly inside ``(near - pi, near + pi)``
    (``transcendental.branch_interior``)."""
    return (low > _up(near - _PI_LO, _BASIC)) & (high < _down(near + _PI_LO, _BASIC))


def arctan2_near_kernel(ylo: float, yhi: float, xlo: float, xhi: float, near: float) -> complex:
    """``arctan2`` with the reference ``near`` (``transcendental.arctan2``): ``[near - pi,
    near + pi]`` where the box contains the origin or its branch leaves that window."""
    low, high, origin = _angles(ylo, yhi, xlo, xhi, near)
    if origin or not _interior(low, high, near):  # NaN ends: not inside
        return complex(_down(near - _PI_HI, _BASIC), _up(near + _PI_HI, _BASIC))
    return complex(low, high)


def jump_kernel(glo: float, ghi: float, alo: float, ahi: float, near: float) -> complex:
    """A derivative ``[glo, ghi]`` of the angle ``[alo, ahi]`` of ``arctan2``, the entire line
    where the angle reaches the rule's jump at ``near +- pi`` (``numeric.arctan2``)."""
    if _interior(alo, ahi, near):
        return complex(glo, ghi)
    return complex(-math.inf, math.inf)


def absolute_kernel(xlo: float, xhi: float) -> complex:
    """``|x|``: ``[mig, mag]`` (``Interval.__abs__``)."""
    return complex(_larger(_larger(xlo, -xhi), 0.0), _larger(-xlo, xhi))


def _float_wrap(y: float, x: float, near: float) -> float:
    """``atan2(y, x)`` shifted by whole turns to within pi of ``near`` (the float rule)."""
    angle = math.atan2(y, x)
    return angle + np.rint((near - angle) / _TURN) * _TURN


for _function in (_smaller, _larger, _sign, _periodic, _angles, _interior, _float_wrap):
    compiled.inlined(_function)


_KERNELS: dict[str, Callable[..., complex]] = {
    "add": add_kernel,
    "sub": sub_kernel,
    "mul": mul_kernel,
    "product_rule": product_rule_kernel,
    "div": div_kernel,
    "square": square_kernel,
    "sqrt": sqrt_kernel,
}
_SIGNATURES = {
    8: "c16(f8, f8, f8, f8, f8, f8, f8, f8)",
    4: "c16(f8, f8, f8, f8)",
    2: "c16(f8, f8)",
}


def _quietly(ufunc: Any) -> Callable[..., Any]:
    """``ufunc`` called with numpy's floating-point errors ignored (as ``np.errstate``)."""
    try:
        config = importlib.import_module("numpy._core._ufunc_config")
    except ImportError:  # numpy 1
        config = None
    state = getattr(config, "_extobj_contextvar", None)
    if state is None:  # another numpy: its public context manager

        def guarded(*args: Any) -> Any:
            with np.errstate(all="ignore"):
                return ufunc(*args)

        return guarded
    with np.errstate(all="ignore"):
        ignore = state.get()
    enter, leave = state.set, state.reset

    def quiet(*args: Any) -> Any:
        token = enter(ignore)
        try:
            return ufunc(*args)
        finally:
            leave(token)

    return quiet


@memoised
def load() -> types.SimpleNamespace:
    """The compiled operations (compiled once, then loaded from numba's on-disk cache).

    Returns
    -------
    types.SimpleNamespace
        ``add, sub, mul, div (alo, ahi, blo, bhi)``, ``square, sqrt (xlo, xhi)`` and
        ``product_rule (dalo, dahi, blo, bhi, alo, ahi, dblo, dbhi)``, each returning the
        complex array ``lo + 1j hi`` (a number ``v`` is passed as ``v, v``).

    Raises
    ------
    RuntimeError
        Where numba is not installed (:func:`supported`).
    """
    if not supported():
        raise RuntimeError("the compiled interval operations need numba (the [fast] extra)")
    operations = {}
    for name, kernel in _KERNELS.items():
        signature = _SIGNATURES[kernel.__code__.co_argcount]
        # numba's cache checks only this file's time stamp: the digest names the helpers' code
        suffix = "_" + compiled.fingerprint(kernel)
        ufunc = compiled.compile_ufunc(kernel, signature, suffix=suffix, cache=True)
        operations[name] = _quietly(ufunc)
    return types.SimpleNamespace(**operations)


def fused_setting() -> str:
    """``PRELOADCLI_FUSED``: ``auto`` (the default), ``always`` or ``never``.

    Raises
    ------
    ValueError
        If it is set to anything else.
    """
    setting = os.environ.get(FUSED_VARIABLE, "auto").strip().lower() or "auto"
    if setting not in ("auto", "always", "never"):
        raise ValueError(f"{FUSED_VARIABLE}={setting!r}: expected auto, always or never")
    return setting


#: The environment variable that chooses when the enclosures run as compiled tapes (``auto``,
#: ``always``, ``never``; ``preloadcli.core.box_quantities.fused_engaged``).
FUSED_VARIABLE = "PRELOADCLI_FUSED"


# -- the tape interpreter (preloadcli.core.tape) ----------------------------------------------

#: Boxes a tape runs through together, instruction by instruction: their registers stay in the
#: cache, and the boxes' independent operations overlap in the processor.
CHUNK = 64


def _binary_step(op: int, o: int, a: int, b: int, regs: Any, first: int, last: int) -> None:
    """Interval ``+ - * /`` (``ADD`` ... ``DIV`` of :mod:`preloadcli.core.tape`) for boxes
    ``first:last``: ``regs[register, end, box]``, ``end`` 0 the lower, 1 the upper. Each
    operation has its own loop over rows of the registers, which the compiler vectorises."""
    alo, ahi = regs[a, 0, first:last], regs[a, 1, first:last]
    blo, bhi = regs[b, 0, first:last], regs[b, 1, first:last]
    olo, ohi = regs[o, 0, first:last], regs[o, 1, first:last]
    if op == 0:
        for k in range(last - first):
            r = add_kernel(alo[k], ahi[k], blo[k], bhi[k])
            olo[k], ohi[k] = r.real, r.imag
    elif op == 1:
        for k in range(last - first):
            r = sub_kernel(alo[k], ahi[k], blo[k], bhi[k])
            olo[k], ohi[k] = r.real, r.imag
    elif op == 2:
        for k in range(last - first):
            r = mul_kernel(alo[k], ahi[k], blo[k], bhi[k])
            olo[k], ohi[k] = r.real, r.imag
    else:
        for k in range(last - first):
            r = div_kernel(alo[k], ahi[k], blo[k], bhi[k])
            olo[k], ohi[k] = r.real, r.imag


def _unary_step(op: int, o: int, a: int, regs: Any, first: int, last: int) -> None:
    """Interval ``square``, ``sqrt`` and negation (``SQUARE``, ``SQRT``, ``NEG``)."""
    alo, ahi = regs[a, 0, first:last], regs[a, 1, first:last]
    olo, ohi = regs[o, 0, first:last], regs[o, 1, first:last]
    if op == 4:
        for k in range(last - first):
            r = square_kernel(alo[k], ahi[k])
            olo[k], ohi[k] = r.real, r.imag
    elif op == 5:
        for k in range(last - first):
            r = sqrt_kernel(alo[k], ahi[k])
            olo[k], ohi[k] = r.real, r.imag
    else:
        for k in range(last - first):
            low, high = -ahi[k], -alo[k]
            olo[k], ohi[k] = low, high


def _product_step(
    o: int, da: int, b: int, a: int, db: int, regs: Any, first: int, last: int
) -> None:
    """The product rule ``da * b + a * db`` (``PRODUCT_RULE``)."""
    dalo, dahi = regs[da, 0, first:last], regs[da, 1, first:last]
    blo, bhi = regs[b, 0, first:last], regs[b, 1, first:last]
    alo, ahi = regs[a, 0, first:last], regs[a, 1, first:last]
    dblo, dbhi = regs[db, 0, first:last], regs[db, 1, first:last]
    olo, ohi = regs[o, 0, first:last], regs[o, 1, first:last]
    for k in range(last - first):
        r = product_rule_kernel(dalo[k], dahi[k], blo[k], bhi[k], alo[k], ahi[k], dblo[k], dbhi[k])
        olo[k], ohi[k] = r.real, r.imag


def _float_step(op: int, o: int, a: int, b: int, regs: Any, first: int, last: int) -> None:
    """Float instruction ``op`` (``FADD`` ... ``FNEG``) on the lower ends, for boxes
    ``first:last``: rounded to nearest, as numpy computes on float arrays."""
    x, y = regs[a, 0, first:last], regs[b, 0, first:last]
    olo, ohi = regs[o, 0, first:last], regs[o, 1, first:last]
    for k in range(last - first):
        if op == 8:
            value = x[k] + y[k]
        elif op == 9:
            value = x[k] - y[k]
        elif op == 10:
            value = x[k] * y[k]
        elif op == 11:
            value = x[k] / y[k]
        elif op == 12:
            value = x[k] * x[k]
        elif op == 13:
            value = np.sqrt(x[k])
        else:
            value = -x[k]
        olo[k], ohi[k] = value, value


def _elementary_step(
    op: int, o: int, a: int, b: int, c: int, regs: Any, first: int, last: int
) -> None:
    """Interval sin, cos, arctan, ``|x|``, sign, arctan2 (``a`` the y, ``b`` the x, ``c`` the
    reference), the jump of a derivative of arctan2 (``a`` the derivative, ``b`` the angle),
    min and max (``SIN`` ... ``MAXIMUM`` of :mod:`preloadcli.core.tape`)."""
    alo, ahi = regs[a, 0, first:last], regs[a, 1, first:last]
    blo, bhi = regs[b, 0, first:last], regs[b, 1, first:last]
    near = regs[c, 0, first:last]
    olo, ohi = regs[o, 0, first:last], regs[o, 1, first:last]
    for k in range(last - first):
        if op == 15:
            r = sin_kernel(alo[k], ahi[k])
        elif op == 16:
            r = cos_kernel(alo[k], ahi[k])
        elif op == 17:
            r = arctan_kernel(alo[k], ahi[k])
        elif op == 18:
            r = absolute_kernel(alo[k], ahi[k])
        elif op == 19:
            r = complex(_sign(alo[k]), _sign(ahi[k]))
        elif op == 20:
            r = arctan2_kernel(alo[k], ahi[k], blo[k], bhi[k])
        elif op == 21:
            r = arctan2_near_kernel(alo[k], ahi[k], blo[k], bhi[k], near[k])
        elif op == 22:
            r = jump_kernel(alo[k], ahi[k], blo[k], bhi[k], near[k])
        elif op == 23:
            r = complex(_smaller(alo[k], blo[k]), _smaller(ahi[k], bhi[k]))
        else:
            r = complex(_larger(alo[k], blo[k]), _larger(ahi[k], bhi[k]))
        olo[k], ohi[k] = r.real, r.imag


def _float_elementary_step(
    op: int, o: int, a: int, b: int, c: int, regs: Any, first: int, last: int
) -> None:
    """The float sin ... max (``FSIN`` ... ``FMAXIMUM``) on the lower ends, as numpy computes
    them on float arrays (arctan2 with a reference: shifted to within pi of it)."""
    x, y, near = regs[a, 0, first:last], regs[b, 0, first:last], regs[c, 0, first:last]
    olo, ohi = regs[o, 0, first:last], regs[o, 1, first:last]
    for k in range(last - first):
        if op == 25:
            value = math.sin(x[k])
        elif op == 26:
            value = math.cos(x[k])
        elif op == 27:
            value = math.atan(x[k])
        elif op == 28:
            value = abs(x[k])
        elif op == 29:
            value = _sign(x[k])
        elif op == 30:
            value = math.atan2(x[k], y[k])
        elif op == 31:
            value = _float_wrap(x[k], y[k], near[k])
        elif op == 32:
            value = _smaller(x[k], y[k])
        else:
            value = _larger(x[k], y[k])
        olo[k], ohi[k] = value, value


# the kernels inlined into the steps' loops (vectorised there); the steps are called
for _kernel in (
    add_kernel,
    sub_kernel,
    mul_kernel,
    div_kernel,
    square_kernel,
    sqrt_kernel,
    product_rule_kernel,
    sin_kernel,
    cos_kernel,
    arctan_kernel,
    arctan2_kernel,
    arctan2_near_kernel,
    jump_kernel,
    absolute_kernel,
):
    compiled.inlined(_kernel)


def run_tape(code: Any, start: int, stop: int, regs: Any) -> None:
    """Instructions ``code[start:stop]`` (rows ``op, out, a, b, c, d`` of registers) of a tape
    for every box: ``regs`` (R, 2, B) are the boxes' registers, the tape's constants first."""
    count = regs.shape[2]
    for first in range(0, count, CHUNK):
        last = min(first + CHUNK, count)
        for i in range(start, stop):
            op, o, a, b = code[i, 0], code[i, 1], code[i, 2], code[i, 3]
            if op < 4:
                _binary_step(op, o, a, b, regs, first, last)
            elif op < 7:
                _unary_step(op, o, a, regs, first, last)
            elif op == 7:
                _product_step(o, a, b, code[i, 4], code[i, 5], regs, first, last)
            elif op < 15:
                _float_step(op, o, a, b, regs, first, last)
            elif op < 25:
                _elementary_step(op, o, a, b, code[i, 4], regs, first, last)
            else:
                _float_elementary_step(op, o, a, b, code[i, 4], regs, first, last)


def _library_values(x: Any, y: Any, out: Any) -> None:
    """The C library's sin, cos, atan of ``x`` and atan2 of ``y, x``, as the kernels call them."""
    for i in range(x.size):
        out[0, i] = math.sin(x[i])
        out[1, i] = math.cos(x[i])
        out[2, i] = math.atan(x[i])
        out[3, i] = math.atan2(y[i], x[i])


#: The C library's functions :func:`library_matches` compares with numpy's, in the rows of
#: :func:`_library_values`.
LIBRARY = ("sin", "cos", "arctan", "arctan2")


@memoised
def library_matches() -> dict[str, bool]:
    """Whether each of the C library's sin, cos, atan and atan2 that the tape's kernels call
    gives numpy's float64 results bit for bit, on 4 096 arguments of every scale (by
    :data:`LIBRARY` name). numpy calls the same functions where it has no vectorised version of
    its own: without AVX-512 all four match; with it (an AMD EPYC of 2026-12-24) sin and cos
    still do, atan and atan2 differ by an ulp at some arguments. The tape leaves a function
    that does not match to numpy (:mod:`preloadcli.core.tape`).

    Raises
    ------
    RuntimeError
        Where numba is not installed (:func:`supported`).
    """
    if not supported():
        raise RuntimeError("the compiled tape interpreter needs numba (the [fast] extra)")
    rng = np.random.default_rng(0)
    scales = np.exp(rng.uniform(-50.0, 50.0, 4096)) * rng.choice([-1.0, 1.0], 4096)
    x = rng.uniform(-4.0, 4.0, 4096) * np.where(rng.uniform(size=4096) < 0.5, 1.0, scales)
    y = rng.permutation(x)
    out = np.empty((4, x.size))
    compiled.compile_cached(_library_values)(x, y, out)
    expected = np.stack([np.sin(x), np.cos(x), np.arctan(x), np.arctan2(y, x)])
    same = np.all(out.view(np.int64) == expected.view(np.int64), axis=1)
    return {name: bool(match) for name, match in zip(LIBRARY, same, strict=True)}


def transcendentals_are_numpys(*names: str) -> bool:
    """Whether the C library's functions ``names`` (of :data:`LIBRARY`; all four by default)
    are numpy's here (:func:`library_matches`)."""
    matches = library_matches()
    return all(matches[name] for name in names or LIBRARY)


@memoised
def load_tape() -> Callable[..., None]:
    """The compiled tape interpreter :func:`run_tape` (compiled once, then loaded from numba's
    on-disk cache).

    Raises
    ------
    RuntimeError
        Where numba is not installed (:func:`supported`).
    """
    if not supported():
        raise RuntimeError("the compiled tape interpreter needs numba (the [fast] extra)")
    return compiled.compile_cached(run_tape)
