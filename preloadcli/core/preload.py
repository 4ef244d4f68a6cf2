"""The paper's preload algorithm (Sec. 4, Eqs. 19-31), batched over poses.

Per pose, the paper minimises the elastic energy ``F`` of Eq. 23 over the wrenches on the sphere
``||w'||^2 = m`` with every actuator at its threshold, ``tau_p = -epsilon 1`` (all slacks zero in
Eqs. 28-30). Then ``dzeta`` is affine in the wrench:

    dzeta = K_S^-1 J_psi_q^-T (epsilon 1 - J^-T w') = a + B w'                 (Eq. 22)

Deviations from the printed paper, declared (conventions.md):

- Eq. 22's first block of ``Q`` is read as ``-K_S^-1 J_psi_q^-T``; the printed ``J_psi_q^T`` is a
  typo (it does not follow from Eq. 20).
- Eq. 24 is printed as a square, which is never negative; it is read as the linear Eq. 1.
- The paper's KKT point is not the global minimum of F (that reading gives preloads near
  0.07-0.46 N m, far from Table 2). At every pose of the paper's examples its choice is the
  stationary point of F on the sphere with the largest total requirement ``sum_i dzeta_i``
  (near the pure moment ``w' = +sqrt(m) z``; a local maximum of F), i.e. the worst wrench.
  :func:`kkt_requirements` selects that point.

All stationary points are found exactly: with ``H = B^T K_S B = V diag(h) V^T`` and
``g = B^T K_S a``, they satisfy ``(H + mu I) w = -g`` and ``||w||^2 = m`` (a trust-region-type
problem), so ``w = -V (c / (h + mu))`` with ``c = V^T g`` and ``mu`` a real root of the secular
equation ``phi(mu) = sum_k c_k^2 / (h_k + mu)^2 = m``. The "hard case" points ``mu = -h_k``
(where ``c_k = 0``, e.g. ``epsilon = 0``) are added as candidates too.

How, for millions of poses at once (no per-pose LAPACK call, no per-pose Python loop):

- every 3-vector and 3 x 3 matrix is held component-major, ``(3, n)`` and ``(3, 3, n)``, so each
  step is one vectorised pass over a chunk of poses; ``B = -K_S^-1 (J_psi_q J)^-T`` and
  ``H = (J_psi_q J)^-1 K_S^-1 (J_psi_q J)^-T`` by the adjugate;
- ``H`` is diagonalised by cyclic Jacobi rotations, all poses at once, until every off-diagonal
  entry is below rounding (quadratic convergence: about five sweeps);
- the secular equation's real roots are bracketed exactly by its structure. Between consecutive
  poles ``-h_k`` (those with ``c_k != 0``) ``phi`` is convex, so each interval holds 0 or 2 roots
  (one or the other side of its minimiser), and each outer interval exactly one. Bounds follow
  from ``c_k^2 / (h_k + mu)^2 <= phi``; an interval whose two-pole lower bound of ``phi``
  exceeds ``m`` is skipped. Each root is found by Newton's method on ``phi^(-1/2)`` (nearly
  linear near a pole; concave on the outer intervals, where it converges monotonically, as in
  More and Sorensen's trust-region solver), safeguarded by bisection within its bracket, to
  machine precision.

- a hard-case point of a repeated eigenvalue of ``H`` (two eigenvalues equal to rounding, e.g.
  the centre pose of a symmetric robot) is a whole circle of stationary points; of it, the two
  points with the largest and smallest total requirement are taken (the selection rule above
  applied to the whole circle), where eigenvalues that differ by rounding used to give
  rounding-dependent points of it.

The previous implementation (companion matrices of the degree-6 secular polynomial, eigenvalues
per pose) is kept in the tests as the reference these stationary points are tested equal to
(tests/core/test_preload_vectorised.py), and timed against in benchmarks/paper_method.py.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from preloadcli.core.robot import FloatArray

_CHUNK = 8192  # poses per batch: most temporaries stay in the processor's cache
_SPHERE_TOL = 1e-8
_STATIONARY_TOL = 1e-7
#: Jacobi sweeps at most (each sweep is three rotations; five sweeps usually reach rounding).
_JACOBI_SWEEPS = 20
#: Off-diagonal size [-] relative to the diagonal at which Jacobi stops: below its rounding.
_JACOBI_DONE = 2.2e-16
#: Newton iterations at most per bracketed root (bisection guarantees progress).
_NEWTON_STEPS = 100
#: Relative step [-] at which a root counts as converged (a few units in the last place).
_NEWTON_DONE = 4e-16
#: Relative Newton step [-] after which the root has converged (its error is about the square).
_NEWTON_LAST = 1e-9
#: Eigenvalues of H closer than this (relative to the largest; a few hundred rounding units, where
#: eigenvectors are no longer determined) count as one eigenspace in the hard case.
_CLUSTER = 1e-13
#: Where a pole with ``c_k = 0`` is moved: its term vanishes and it bounds no interval.
_FAR = 1e150


@dataclass(frozen=True)
class KKTRequirement:
    """The paper's per-pose requirement.

    Attributes
    ----------
    dzeta : ndarray, shape (N, 3)
        Required spring deflections ``dzeta`` [rad] (times ``K_S``: the required torques).
    wrench : ndarray, shape (N, 3)
        The selected stationary wrench ``w'`` [N, N, N m] on the sphere ``||w'||^2 = m``.
    multiplier : ndarray, shape (N,)
        Its multiplier ``mu`` (``lambda_4`` of Eq. 26 up to the energy scaling).
    stationary_points : ndarray, shape (N,)
        How many stationary points the pose has (2 to 6 for a generic pose).
    """

    dzeta: FloatArray
    wrench: FloatArray
    multiplier: FloatArray
    stationary_points: np.ndarray


@dataclass(frozen=True)
class StationaryPoints:
    """All candidate stationary points of F (Eq. 23) on the sphere ``||w'||^2 = m`` per pose.

    Attributes
    ----------
    wrench : ndarray, shape (N, C, 3)
        Candidate wrenches [N, N, N m] (zero where not valid).
    dzeta : ndarray, shape (N, C, 3)
        ``dzeta`` of Eq. 22 at each candidate [rad].
    valid : ndarray of bool, shape (N, C)
        Candidates that are stationary points on the sphere.
    multiplier : ndarray, shape (N, C)
        Their multipliers ``mu``.
    """

    wrench: FloatArray
    dzeta: FloatArray
    valid: np.ndarray
    multiplier: FloatArray


def _total(rows: Any) -> Any:
    """The sum of the rows of a component-major array (or of a sequence of arrays), added
    left to right: ``rows[0] + rows[1] + ...``, the order of operations of the 3 x 3 code."""
    total = rows[0]
    for row in rows[1:]:
        total = total + row
    return total


def _inverse(m: FloatArray) -> FloatArray:
    """Inverse of each 2 x 2 or 3 x 3 matrix of a component-major ``(d, d, n)`` array, by the
    adjugate."""
    if m.shape[0] == 2:
        (a, b), (c, d) = m
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.array([[d, -b], [-c, a]]) / (a * d - b * c)
    (a, b, c), (d, e, f), (g, h, i) = m
    c00, c01, c02 = e * i - f * h, f * g - d * i, d * h - e * g
    adjugate = np.array(
        [
            [c00, c * h - b * i, b * f - c * e],
            [c01, a * i - c * g, c * d - a * f],
            [c02, b * g - a * h, a * e - b * d],
        ]
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        return adjugate / (a * c00 + b * c01 + c * c02)


def _symmetric_eigen(h: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Eigenvalues (ascending, ``(d, n)``) and eigenvectors (columns, ``(d, d, n)``) of symmetric
    ``d x d`` matrices ``(d, d, n)`` (``d`` 2 or 3), by cyclic Jacobi rotations on all matrices
    at once.

    Each rotation zeroes one off-diagonal entry (Golub and Van Loan, Sec. 8.5; the rotation of
    Numerical Recipes' ``jacobi``); sweeps repeat until every off-diagonal entry of every matrix
    is below rounding of its diagonal (a 2 x 2 matrix: after its one rotation).
    """
    dim = h.shape[0]
    diagonal = [h[k, k].copy() for k in range(dim)]
    pairs = [(p, q) for p in range(dim) for q in range(p + 1, dim)]
    off = {pair: h[pair].copy() for pair in pairs}
    n = h.shape[-1]
    vectors = np.zeros((dim, dim, n), dtype=h.dtype)
    for k in range(dim):
        vectors[k, k] = 1.0
    rotations = ((0, 1, 2), (0, 2, 1), (1, 2, 0)) if dim == 3 else ((0, 1, None),)
    for _ in range(_JACOBI_SWEEPS):  # a few sweeps, each over every matrix
        size = _total([np.abs(value) for value in diagonal])
        rest = _total([np.abs(off[pair]) for pair in pairs])
        if not np.any(rest > _JACOBI_DONE * size):  # NaN (a singular pose) counts as done
            break
        for p, q, r in rotations:
            apq = off[p, q]
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                theta = (diagonal[q] - diagonal[p]) / (2.0 * apq)
                t = np.copysign(1.0 / (np.abs(theta) + np.sqrt(theta * theta + 1.0)), theta)
            t = np.where(apq == 0.0, 0.0, t)  # nothing to rotate (also 0/0 above)
            cos = 1.0 / np.sqrt(t * t + 1.0)
            sin = t * cos
            diagonal[p] = diagonal[p] - t * apq
            diagonal[q] = diagonal[q] + t * apq
            off[p, q] = np.zeros(n, dtype=h.dtype)
            if r is not None:
                rp, rq = (min(r, p), max(r, p)), (min(r, q), max(r, q))
                arp, arq = off[rp], off[rq]
                off[rp] = cos * arp - sin * arq
                off[rq] = sin * arp + cos * arq
            vp = vectors[:, p].copy()
            vectors[:, p] = cos * vp - sin * vectors[:, q]
            vectors[:, q] = sin * vp + cos * vectors[:, q]
    values = np.array(diagonal)
    order = np.argsort(values, axis=0)
    values = np.take_along_axis(values, order, axis=0)
    vectors = np.take_along_axis(vectors, np.broadcast_to(order[None], vectors.shape), axis=1)
    return values, vectors


def _bracketed(
    pole: FloatArray,
    weight: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    start: FloatArray,
    rising: FloatArray,
    m: float,
) -> FloatArray:
    """Roots ``x`` of ``phi(x) = sum_k weight_k / (pole_k - x)^2 = m`` on monotone branches.

    ``pole`` and ``weight`` are ``(d, k)``, the rest ``(k,)``: ``lower <= root <= upper``
    brackets each root and ``rising`` (+1 or -1) says whether ``phi^(-1/2)`` increases along
    the branch. Newton's method on ``phi^(-1/2) - m^(-1/2)`` from ``start``, a bisection step
    wherever Newton leaves the bracket, which shrinks at every step; converged roots leave the
    working set.
    """
    x = start.copy()
    todo = np.arange(x.shape[0])  # roots still moving
    poles, weights = list(pole), list(weight)
    xs, lo, hi, sign = x.copy(), lower, upper, rising
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(_NEWTON_STEPS):
            inverses = [1.0 / (p - xs) for p in poles]
            terms = [w * i * i for w, i in zip(weights, inverses, strict=True)]
            phi = _total(terms)
            slope = _total([t * i for t, i in zip(terms, inverses, strict=True)])  # phi' / 2
            right = sign * (phi - m) > 0.0  # the root lies beyond x
            lo = np.where(right, xs, lo)
            hi = np.where(right, hi, xs)
            new = xs + phi * (1.0 - np.sqrt(phi / m)) / slope  # Newton on phi^(-1/2)
            newton = (new >= lo) & (new <= hi)
            new = np.where(newton, new, 0.5 * (lo + hi))
            # Converged, relative to the distance to the nearest pole (the candidate's
            # components c_k / (x - pole_k) depend on it): a Newton step below _NEWTON_LAST
            # (quadratic convergence: the step just taken leaves an error near its square), or
            # a bracket of a few ulps. NaN counts as converged.
            near = np.abs(inverses[0])
            for i in inverses[1:]:
                near = np.maximum(near, np.abs(i))
            step = np.abs(new - xs)
            moving = np.where(newton, step * near > _NEWTON_LAST, (hi - lo) * near > _NEWTON_DONE)
            x[todo] = new
            still = np.count_nonzero(moving)
            if still == 0:
                break
            xs = new
            if 2 * still < xs.shape[0]:  # compact the working set once half of it is done
                keep = np.flatnonzero(moving)
                todo = todo[keep]
                xs, lo, hi = xs[keep], lo[keep], hi[keep]
                poles, weights = [p[keep] for p in poles], [w[keep] for w in weights]
                sign = sign[keep]
    return x


def _separator(
    pole: FloatArray,
    weight: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    start: FloatArray,
    m: float,
) -> FloatArray:
    """A point between the two roots of ``phi = m`` on an interval between two poles, if any.

    ``phi`` is convex there, so it is the minimiser of ``phi``, the root of
    ``phi'/2 = sum_k weight_k / (pole_k - x)^3`` (increasing from -inf to +inf), found by
    bracketed Newton from ``start``; the search stops early at any point with ``phi <= m``.
    Returns ``x`` with ``phi(x) <= m``, or NaN where the minimum of ``phi`` exceeds ``m``.
    """
    x = start.copy()
    todo = np.arange(x.shape[0])
    xs, lo, hi, p, w = x.copy(), lower, upper, pole, weight
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(_NEWTON_STEPS):
            inverse = 1.0 / (p - xs)
            term = w * inverse * inverse
            phi = _total(term)
            below = phi <= m
            x[todo] = np.where(below, xs, np.nan)
            term *= inverse
            slope = _total(term)
            term *= inverse
            curvature = _total(term)  # phi'' / 6
            right = slope < 0.0
            lo = np.where(right, xs, lo)
            hi = np.where(right, hi, xs)
            new = xs - slope / (3.0 * curvature)
            new = np.where((new >= lo) & (new <= hi), new, 0.5 * (lo + hi))
            moving = ~below & (np.abs(new - xs) > _NEWTON_DONE * (1.0 + np.abs(xs)))
            if not np.any(moving):  # NaN counts as converged
                break
            keep = np.flatnonzero(moving)
            todo, xs, lo, hi, p, w = (
                todo[keep],
                new[keep],
                lo[keep],
                hi[keep],
                p[:, keep],
                w[:, keep],
            )
    return x


def _secular_roots(d: FloatArray, c2: FloatArray, m: float) -> FloatArray:
    """Every real root ``x`` of ``sum_k c2_k / (d_k - x)^2 = m`` (``x = -mu``), NaN-padded.

    ``d`` (ascending) and ``c2`` are ``(D, n)`` (``D`` 2 or 3), scaled so that ``max |d| = 1``.
    Returns ``(2 D, n)``: slot 0 left of every pole, ``1 + 2 i`` and ``2 + 2 i`` between poles
    ``i`` and ``i + 1`` (left and right of the minimiser), ``2 D - 1`` right of every pole.
    """
    dim, n = d.shape
    active = c2 > 0.0
    if np.all(active):  # the generic case: d is already ascending
        pole, weight, count = d, c2, np.full(n, dim)
    else:  # c_k = 0: no pole there, and its term is zero
        pole = np.where(active, d, _FAR)
        order = np.argsort(pole, axis=0)
        pole = np.take_along_axis(pole, order, axis=0)
        weight = np.take_along_axis(c2, order, axis=0)
        active = np.take_along_axis(active, order, axis=0)
        count = _total([active[0].astype(np.int64), *active[1:]])
    size = np.sqrt(weight)  # |c_k|
    root_m = np.sqrt(m)
    reach = np.sqrt(_total(weight)) / root_m  # ||c|| / sqrt(m)
    roots = np.full((2 * dim, n), np.nan, dtype=d.dtype)

    # Each root is found on a monotone branch: (slot, poses, lower, upper, start, rising).
    branches: list[_Branch] = []

    # Outer intervals: exactly one root each where there is a pole. Bounds from
    # c_k^2 / (d_k - x)^2 <= phi(x) <= ||c||^2 / (d_nearest - x)^2; started on the pole side,
    # where Newton on phi^(-1/2) converges monotonically.
    index = np.flatnonzero(count > 0)
    if index.size:
        p, w, s, r = pole[:, index], weight[:, index], size[:, index] / root_m, reach[index]
        c = count[index]
        last = np.take_along_axis(p, (c - 1)[None], axis=0)[0]  # the last active pole
        reached = np.where(w > 0.0, p + s, -np.inf)
        nearest = np.min(p - s, axis=0)  # inactive poles sit at _FAR: never the minimum
        farthest = reached[0]
        for row in reached[1:]:
            farthest = np.maximum(farthest, row)
        branches.append((0, index, p[0] - r, nearest, nearest, -1.0))
        branches.append((2 * dim - 1, index, farthest, last + r, farthest, 1.0))

    branches += _inner_branches(pole, weight, size / root_m, count, m)

    if branches:  # every branch's root at once
        index = np.concatenate([b[1] for b in branches])
        found_roots = _bracketed(
            pole[:, index],
            weight[:, index],
            np.nextafter(np.concatenate([b[2] for b in branches]), -np.inf),  # the bounds
            np.nextafter(np.concatenate([b[3] for b in branches]), np.inf),  # may be the roots
            np.concatenate([b[4] for b in branches]),
            np.concatenate([np.full(b[1].size, b[5]) for b in branches]),
            m,
        )
        start = 0
        for slot, at, *_ in branches:
            roots[slot, at] = found_roots[start : start + at.size]
            start += at.size
    return roots


#: A monotone branch of the secular equation holding one root per pose it lists:
#: ``(slot, poses, lower, upper, start, rising)`` (:func:`_bracketed`).
_Branch = tuple[int, np.ndarray, FloatArray, FloatArray, FloatArray, float]


def _inner_branches(
    pole: FloatArray, weight: FloatArray, scaled: FloatArray, count: np.ndarray, m: float
) -> list[_Branch]:
    """The branches of the intervals between consecutive poles: two roots where the minimum of
    phi is at most m (one either side of a point where phi <= m), none otherwise (``scaled``:
    ``|c_k| / sqrt(m)``)."""
    dim = pole.shape[0]
    branches: list[_Branch] = []
    found = []
    for i in range(dim - 1):  # interval (pole_i, pole_i+1), the other poles o
        left, right = pole[i], pole[i + 1]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            cube_l, cube_r = np.cbrt(weight[i]), np.cbrt(weight[i + 1])
            # a lower bound of phi on the interval: the two poles' minimum plus the other terms
            bound = (cube_l + cube_r) ** 3 / (right - left) ** 2
            for o in (2, 0)[i : i + 1] if dim == 3 else ():
                far = np.maximum(np.abs(pole[o] - left), np.abs(pole[o] - right))
                bound = bound + weight[o] / far**2
            two_pole = left + (right - left) * cube_l / (cube_l + cube_r)
        index = np.flatnonzero((count >= i + 2) & (bound <= m))
        found.append((i, index, two_pole[index]))
    if not any(index.size for _, index, _ in found):
        return branches
    index = np.concatenate([index for _, index, _ in found])
    side = np.concatenate([np.full(index.size, i) for i, index, _ in found])
    lo, hi = pole[side, index], pole[side + 1, index]
    below = _separator(
        pole[:, index], weight[:, index], lo, hi, np.concatenate([x for *_, x in found]), m
    )
    keep = np.isfinite(below)
    for i in range(dim - 1):
        mine = keep & (side == i)
        if np.any(mine):
            at, low = index[mine], below[mine]
            near_left = np.minimum(pole[i, at] + scaled[i, at], low)
            near_right = np.maximum(pole[i + 1, at] - scaled[i + 1, at], low)
            branches.append((1 + 2 * i, at, near_left, low, near_left, 1.0))
            branches.append((2 + 2 * i, at, low, near_right, near_right, -1.0))
    return branches


@dataclass(frozen=True)
class _Candidates:
    """Candidate stationary points of a chunk, component-major, and Eq. 22's pieces."""

    wrench: FloatArray  # (d, C, n), zero where not valid
    valid: np.ndarray  # (C, n)
    multiplier: FloatArray  # (C, n)
    a: FloatArray  # (d, n): dzeta = a - K^-1 mm^T w
    mm: FloatArray  # (d, d, n): (J_psi_q J)^-1
    hard: np.ndarray  # poses whose hard-case candidates were looked at (the others: none)

    def dzeta(self, stiffness: FloatArray, w: FloatArray) -> FloatArray:
        """Eq. 22 at wrenches ``w`` (``(d, ..., n)``): ``dzeta = a + B w = a - K^-1 mm^T w``."""
        k = np.asarray(stiffness, dtype=np.float64).reshape((-1,) + (1,) * (w.ndim - 1))
        a = self.a.reshape(self.a.shape[:1] + (1,) * (w.ndim - 2) + self.a.shape[1:])
        return a - np.einsum("cr...n,c...n->r...n", self.mm, w) / k


def _candidates(
    j: FloatArray,
    j_psi_q: FloatArray,
    stiffness: FloatArray,
    epsilon: float,
    m: float,
) -> _Candidates:
    """Every candidate of :func:`stationary_points` for ``(n, d, d)`` inputs, component-major."""
    n, dim = j.shape[0], j.shape[-1]
    k = np.asarray(stiffness, dtype=np.float64)[:, None]
    jc = np.ascontiguousarray(np.moveaxis(j, 0, -1))  # (3, 3, n)
    psi_c = np.ascontiguousarray(np.moveaxis(j_psi_q, 0, -1))
    # a = K^-1 J_psi_q^-T epsilon 1 and B = -K^-1 (J_psi_q J)^-T (Eq. 22, tau_p = -epsilon 1).
    inverse_psi = _inverse(psi_c)
    a = float(epsilon) * _total(inverse_psi) / k
    mm = _inverse(np.einsum("rkn,kcn->rcn", psi_c, jc))  # (J_psi_q J)^-1; B = -K^-1 mm^T
    if m == 0.0:
        return _Candidates(
            wrench=np.zeros((dim, 1, n)),
            valid=np.ones((1, n), dtype=bool),
            multiplier=np.zeros((1, n)),
            a=a,
            mm=mm,
            hard=np.zeros(0, dtype=np.int64),
        )
    # Q_F restricted to the wrench (Eq. 23): H = B^T K B = mm K^-1 mm^T, g = B^T K a = -mm a.
    h_mat = np.einsum("rkn,ckn->rcn", mm / k[None], mm)
    g = -np.einsum("rkn,kn->rn", mm, a)
    h, v = _symmetric_eigen(h_mat)
    scale = np.maximum(np.max(np.abs(h), axis=0), np.finfo(float).tiny)
    hs = h / scale
    cs = np.einsum("rkn,rn->kn", v, g) / scale  # V^T g, scaled
    x = _secular_roots(hs, cs * cs, m)  # (2 d, n), x = -mu
    regular = 2 * dim  # candidate slots of the regular roots, then as many of the hard case

    mu = np.empty((2 * regular, n), dtype=x.dtype)
    mu[:regular] = -x
    mu[regular:] = np.repeat(-hs, 2, axis=0)  # the hard case: each eigenvalue twice, +/- roots
    tolerance = _STATIONARY_TOL * (1.0 + np.sqrt(_total([c**2 for c in cs])))
    valid = np.zeros((2 * regular, n), dtype=bool)
    w = np.zeros((dim, 2 * regular, n), dtype=v.dtype)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # Candidates in the eigenbasis: regular roots ...
        y = cs[:, None, :] / (x[None] - hs[:, None, :])  # (d, 2 d, n)
        valid[:regular] = _is_stationary(y, mu[:regular], hs, cs, tolerance, m)
        w[:, :regular] = np.einsum("rkn,kcn->rcn", v, np.where(valid[None, :regular], y, 0.0))
        # ... and the hard case mu = -h_k, the free component chosen to reach the sphere. Its
        # residual's component k is c_k itself, so only poses with a small c_k can have one.
        hard = np.flatnonzero(np.min(np.abs(cs), axis=0) <= tolerance)
        if hard.size:
            y, mh = _hard_case(hs[:, hard], cs[:, hard], v[:, :, hard], mm[:, :, hard], k, m)
            ok = _is_stationary(y, mh, hs[:, hard], cs[:, hard], tolerance[hard], m)
            valid[regular:, hard] = ok
            w[:, regular:, hard] = np.einsum(
                "rkn,kcn->rcn", v[:, :, hard], np.where(ok[None], y, 0.0)
            )
    return _Candidates(wrench=w, valid=valid, multiplier=mu * scale, a=a, mm=mm, hard=hard)


def _hard_case(
    h: FloatArray, c: FloatArray, v: FloatArray, mm: FloatArray, k: FloatArray, m: float
) -> tuple[FloatArray, FloatArray]:
    """Hard-case candidates ``mu = -h_f`` for each eigenvalue ``f``, in the eigenbasis.

    Components outside ``h_f``'s eigenspace are ``-c_j / (h_j - h_f)``; the rest of the sphere,
    ``m - sum of their squares``, goes to the eigenspace, taken as the eigenvalues within
    :data:`_CLUSTER` of ``h_f``. In a one-dimensional eigenspace that gives the two points
    ``+/- e_f``; in a repeated one (a circle or sphere of stationary points, e.g. the centre pose
    of a symmetric robot) the two points where the total requirement ``sum_i dzeta_i`` is
    largest and smallest, the paper's selection rule applied to the whole set. Returns
    ``y (d, 2 d, n)`` (slots ``2 f`` largest, ``2 f + 1`` smallest) and the multipliers
    ``(2 d, n)``.
    """
    dim = h.shape[0]
    mu = np.repeat(-h, 2, axis=0)  # (2 d, n)
    diff = h[:, None, :] + mu[None]  # h_j - h_f, (d, 2 d, n)
    cluster = np.abs(diff) <= _CLUSTER
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        y = np.where(cluster, 0.0, -c[:, None, :] / diff)
        rest = m - np.sum(np.where(np.isfinite(y), y, np.inf) ** 2, axis=0)
        # sum_i dzeta_i = sum_i a_i - u . w, u_c = sum_r mm_cr / K_r: in the eigenbasis V^T u
        gradient = np.einsum("rkn,rn->kn", v, np.einsum("crn,r->cn", mm, 1.0 / k[:, 0]))
        toward = np.where(cluster, -gradient[:, None, :], 0.0)
        length = np.sqrt(np.sum(toward * toward, axis=0))
        single = np.repeat(np.eye(dim), 2, axis=1)[..., None]  # the free axis e_f itself
        direction = np.where(length > 0.0, toward / length, single)
        sign = np.tile([1.0, -1.0], dim)[:, None]
        radius = sign * np.sqrt(np.where(rest >= 0.0, rest, np.nan))
    return np.where(cluster, radius[None] * direction, y), mu


def _is_stationary(
    y: FloatArray, mu: FloatArray, h: FloatArray, c: FloatArray, tolerance: FloatArray, m: float
) -> np.ndarray:
    """Candidates ``y`` (eigenbasis, ``(d, C, n)``) that are stationary points on the sphere:
    ``|y|^2 = m`` and ``(h + mu) y + c = 0``, within the tolerances (NaN: not)."""
    on_sphere = np.abs(_total([c**2 for c in y]) - m) <= _SPHERE_TOL * max(m, 1.0)
    residual = (h[:, None, :] + mu[None]) * y + c[:, None, :]
    stationary = _total([r**2 for r in residual]) <= tolerance**2
    return on_sphere & stationary & np.isfinite(_total(y))


def stationary_points(
    j: FloatArray,
    j_psi_q: FloatArray,
    stiffness: FloatArray,
    epsilon: float,
    bound: float,
) -> StationaryPoints:
    """Every stationary point of the paper's per-pose problem (Eqs. 22-30), exactly.

    Parameters
    ----------
    j, j_psi_q : ndarray, shape (N, 3, 3)
        ``J`` (Eqs. 3-6) and ``J_psi_q`` (Eq. 9) at each pose.
    stiffness : ndarray, shape (3,)
        Spring rates ``K_S,i`` [N m/rad].
    epsilon : float
        Backlash threshold [N] (Eq. 1).
    bound : float
        Wrench norm bound ``sqrt(m)`` (Eq. 2), mixed units.

    Returns
    -------
    StationaryPoints
        12 candidates per pose (6 regular roots of the secular equation, 6 hard-case points),
        the valid ones flagged. Computed in the inputs' floating type (float64, or wider: the
        tests run ``numpy.longdouble`` inputs as an extended-precision check of rounding).
    """
    dtype = np.result_type(np.asarray(j).dtype, np.asarray(j_psi_q).dtype, np.float64)
    points = _candidates(
        np.asarray(j, dtype=dtype), np.asarray(j_psi_q, dtype=dtype), stiffness, epsilon, bound**2
    )
    dzeta = points.dzeta(stiffness, points.wrench)  # Eq. 22 at every candidate
    return StationaryPoints(
        wrench=np.moveaxis(points.wrench, -1, 0).swapaxes(1, 2),
        dzeta=np.moveaxis(dzeta, -1, 0).swapaxes(1, 2),
        valid=points.valid.T,
        multiplier=points.multiplier.T,
    )


def kkt_requirements(
    j: FloatArray,
    j_psi_q: FloatArray,
    stiffness: FloatArray,
    epsilon: float,
    bound: float,
) -> KKTRequirement:
    """Per-pose spring requirement of the paper's Lagrangian problem (Eqs. 22-30).

    Parameters are those of :func:`stationary_points`.

    Returns
    -------
    KKTRequirement
        The stationary point with the largest ``sum_i dzeta_i`` at each pose (the paper's choice,
        see the module notes); NaN where a pose has no stationary point.
    """
    j = np.asarray(j, dtype=np.float64)
    j_psi_q = np.asarray(j_psi_q, dtype=np.float64)
    k = np.asarray(stiffness, dtype=np.float64)
    n, dim = j.shape[0], j.shape[-1]
    m = float(bound) ** 2
    dzeta = np.empty((n, dim))
    wrench = np.empty((n, dim))
    multiplier = np.empty(n)
    count = np.empty(n, dtype=np.int64)
    for start in range(0, n, _CHUNK):  # chunks bound the (12 candidates x poses) temporaries
        part = slice(start, min(n, start + _CHUNK))
        points = _candidates(j[part], j_psi_q[part], k, epsilon, m)
        # sum_i dzeta_i = sum_i a_i - u . w with u_c = sum_r mm_cr / K_r (Eq. 22)
        u = np.einsum("crn,r->cn", points.mm, 1.0 / k)
        total = np.sum(points.a, axis=0) - np.einsum("cn,ckn->kn", u, points.wrench)
        total = np.where(points.valid, total, -np.inf)
        best = np.argmax(total, axis=0)[None]  # (1, n)
        found = np.take_along_axis(points.valid, best, axis=0)[0]
        chosen = np.take_along_axis(points.wrench, best[None], axis=1)[:, 0]  # (d, n)
        wrench[part] = np.where(found, chosen, np.nan).T
        dzeta[part] = np.where(found, points.dzeta(k, chosen), np.nan).T
        multiplier[part] = np.where(
            found, np.take_along_axis(points.multiplier, best, axis=0)[0], np.nan
        )
        count[part] = _count_points(points)
    return KKTRequirement(
        dzeta=dzeta, wrench=wrench, multiplier=multiplier, stationary_points=count
    )


def _count_points(points: _Candidates) -> np.ndarray:
    """Distinct stationary points per pose of a chunk.

    Regular roots in different slots are distinct points, except the two of an interval that
    touch at a tangency; hard-case points may repeat regular ones. Only poses where a repeat is
    possible are compared (:func:`_count_distinct`).
    """
    valid = points.valid
    if valid.shape[0] == 1:  # m = 0: the one point a
        return valid[0].astype(np.int64)
    regular = 2 * points.wrench.shape[0]
    count = np.sum(valid[:regular], axis=0)
    w = points.wrench
    close = np.zeros(valid.shape[1], dtype=bool)
    for slot in range(1, regular - 1, 2):  # the two roots of an inner interval
        gap = np.abs(w[:, slot] - w[:, slot + 1])
        close |= (
            valid[slot]
            & valid[slot + 1]
            & (np.max(gap, axis=0) <= 1e-6 * (1.0 + np.abs(w[:, slot]).max(axis=0)))
        )
    close[points.hard] = True  # with the hard-case poses (np.union1d: numpy.ma's import)
    check = np.flatnonzero(close)
    if check.size:
        count[check] = _count_distinct(w[:, :, check].transpose(2, 1, 0), valid[:, check].T)
    return count


def _count_distinct(w: FloatArray, valid: np.ndarray) -> np.ndarray:
    """Number of distinct valid candidate wrenches per pose (regular and hard case may coincide).

    Candidates are compared through a fixed generic projection of the wrench, sorted: two
    distinct stationary points share it only on a measure-zero set.
    """
    key = np.where(valid, w @ np.array([1.0, np.pi, np.e])[: w.shape[-1]], np.inf)
    key.sort(axis=1)
    finite = np.isfinite(key)
    largest = np.max(np.where(finite, np.abs(key), 0.0), axis=1, keepdims=True)
    with np.errstate(invalid="ignore"):
        new = np.diff(key, axis=1) > 1e-6 * (1.0 + largest)
    return finite[:, 0] + np.sum(new & finite[:, 1:], axis=1)


@dataclass(frozen=True)
class PaperPreload:
    """Result of Eq. 31.

    Attributes
    ----------
    preloads : ndarray, shape (3,)
        Spring torques at the home pose [N m].
    assembly_angles : ndarray, shape (3,)
        Wind-up of each spring from its free angle when mounted at the home pose [rad].
    max_requirement : ndarray, shape (3,)
        ``max_path dzeta_i`` [rad] (first term of Eq. 31 over ``K_S``).
    max_requirement_index : ndarray, shape (3,)
        The pose index of that maximum.
    travel : ndarray, shape (3,)
        ``max_path psi_i - psi_i_home`` [rad] (second term of Eq. 31 over ``K_S``).
    travel_index : ndarray, shape (3,)
        The pose index of ``max_path psi_i``.
    """

    preloads: FloatArray
    assembly_angles: FloatArray
    max_requirement: FloatArray
    max_requirement_index: np.ndarray
    travel: FloatArray
    travel_index: np.ndarray


def paper_preload(
    dzeta: FloatArray, psi: FloatArray, psi_home: FloatArray, stiffness: FloatArray
) -> PaperPreload:
    """Preloads at the home pose by Eq. 31.

    ``preload_i = K_S max_path(dzeta_i) + K_S (max_path psi_i - psi_i_home)``; the assembly angle is
    ``preload_i / K_S,i``. The two maxima fall at different poses, so the result is conservative.
    ``psi`` must be continuous with ``psi_home`` (unwrapped along the path).
    """
    k = np.asarray(stiffness, dtype=np.float64)
    springs = np.arange(dzeta.shape[1])
    req_index = np.argmax(dzeta, axis=0)
    max_req = dzeta[req_index, springs]
    psi_index = np.argmax(psi, axis=0)
    travel = psi[psi_index, springs] - psi_home
    preloads = k * max_req + k * travel  # Eq. 31
    return PaperPreload(
        preloads=preloads,
        assembly_angles=preloads / k,
        max_requirement=max_req,
        max_requirement_index=req_index,
        travel=travel,
        travel_index=psi_index,
    )
