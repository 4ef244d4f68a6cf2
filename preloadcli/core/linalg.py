"""Closed-form 2 x 2 and 3 x 3 linear algebra, batched over the leading axis.

LAPACK's batched ``inv``/``solve``/``svd`` pay a per-matrix call overhead that dominates for
millions of 3 x 3 matrices; the adjugate formula is exact algebra, vectorised over poses.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from preloadcli.core.robot import FloatArray


def inverse(m: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Inverse and determinant of each ``(n, n)`` matrix, ``n`` 2 or 3 (:func:`inverse2`,
    :func:`inverse3`)."""
    return inverse2(m) if m.shape[-1] == 2 else inverse3(m)


def inverse2(m: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Inverse and determinant of each ``(2, 2)`` matrix by the adjugate: ``m^-1 = adj(m)/det``
    with ``adj([[a, b], [c, d]]) = [[d, -b], [-c, a]]``; inf/NaN where ``det`` is zero."""
    a, b = m[..., 0, 0], m[..., 0, 1]
    c, d = m[..., 1, 0], m[..., 1, 1]
    det = a * d - b * c
    adj = np.empty(m.shape)
    adj[..., 0, 0] = d
    adj[..., 0, 1] = -b
    adj[..., 1, 0] = -c
    adj[..., 1, 1] = a
    with np.errstate(divide="ignore", invalid="ignore"):
        return adj / det[..., None, None], det


def inverse3(m: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Inverse and determinant of each ``(3, 3)`` matrix by the adjugate: ``m^-1 = adj(m)/det``.

    Returns ``(inverse (N, 3, 3), determinant (N,))``; the inverse is inf/NaN where the
    determinant is zero (callers check the condition number first).
    """
    a, b, c = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    d, e, f = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    g, h, i = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    c00 = e * i - f * h
    c01 = f * g - d * i
    c02 = d * h - e * g
    det = a * c00 + b * c01 + c * c02
    adj = np.empty(m.shape)
    adj[..., 0, 0] = c00
    adj[..., 1, 0] = c01
    adj[..., 2, 0] = c02
    adj[..., 0, 1] = c * h - b * i
    adj[..., 1, 1] = a * i - c * g
    adj[..., 2, 1] = b * g - a * h
    adj[..., 0, 2] = b * f - c * e
    adj[..., 1, 2] = c * d - a * f
    adj[..., 2, 2] = a * e - b * d
    with np.errstate(divide="ignore", invalid="ignore"):
        return adj / det[..., None, None], det


def frobenius_condition(m: FloatArray, m_inv: FloatArray) -> FloatArray:
    """Condition number in the Frobenius norm, ``||m||_F ||m^-1||_F`` [-].

    It bounds the 2-norm condition number: ``cond_2 <= cond_F <= n cond_2`` for n x n matrices,
    and costs no decomposition. inf where ``m`` is singular.
    """
    value = np.sqrt(np.sum(m * m, axis=(-1, -2)) * np.sum(m_inv * m_inv, axis=(-1, -2)))
    return np.where(np.isfinite(value), value, np.inf)


#: Terms of an axis up to which :func:`axis_sum` adds its slices rather than calling ``np.sum``
#: (numpy's sum of fewer than 8 terms adds them one by one, left to right: the same doubles).
SHORT_AXIS = 7


def axis_sum(x: FloatArray, axis: int | None) -> FloatArray:
    """``np.sum(x, axis=axis)``, a short axis (2 to :data:`SHORT_AXIS` terms) added slice by
    slice from the first: the interval layer's sums along a box's few directions, which
    ``np.sum`` reduces 10 times more slowly over a short last axis ((4096, 37, 3): 2.3 ms
    against 0.22 ms). Any order of the terms is one :meth:`Interval.sum
    <preloadcli.core.intervals.Interval.sum>` bounds; this one is numpy's own for fewer than 8
    terms (``tests/core/test_intervals.py`` compares them)."""
    if axis is None or not 2 <= x.shape[axis] <= SHORT_AXIS:
        return cast(FloatArray, np.sum(x, axis=axis))  # a numpy scalar for axis None
    terms = np.moveaxis(x, axis, 0)
    total = terms[0] + terms[1]
    for term in terms[2:]:
        total += term
    return total
