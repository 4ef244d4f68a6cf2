"""The paper method's stationary points as implemented before the vectorised root finding.

A verbatim copy of ``preloadcli.core.preload`` (companion matrices of the degree-6 secular
polynomial, ``np.linalg.eigvals`` per pose, eight Newton steps of polish), kept as the reference the
vectorised implementation is tested against (tests/core/test_preload_vectorised.py) and timed
against (benchmarks/paper_method.py).
"""

from __future__ import annotations

import numpy as np

from preloadcli.core.preload import KKTRequirement, StationaryPoints
from preloadcli.core.robot import FloatArray

_NEWTON_STEPS = 8
_CHUNK = 16384
_ROOT_IMAG_TOL = 1e-6
_SPHERE_TOL = 1e-8
_STATIONARY_TOL = 1e-7


def _poly_mul(a: FloatArray, b: FloatArray) -> FloatArray:
    """Batched product of polynomials with coefficients on the last axis (highest first)."""
    out = np.zeros(a.shape[:-1] + (a.shape[-1] + b.shape[-1] - 1,))
    for k in range(a.shape[-1]):  # loop over a handful of coefficients, not poses
        out[..., k : k + b.shape[-1]] += a[..., k : k + 1] * b
    return out


def _secular_roots(h: FloatArray, c2: FloatArray, m: float) -> FloatArray:
    """Real roots ``mu`` of ``sum_k c2_k / (h_k + mu)^2 = m``, shape ``(N, 6)``, NaN-padded.

    ``h`` and ``c2`` are scaled by the caller so that ``max |h| ~ 1``.
    """
    one = np.ones_like(h[:, 0])
    quad = [np.stack([one, 2 * h[:, k], h[:, k] ** 2], axis=-1) for k in range(3)]  # (h_k + mu)^2
    all_three = _poly_mul(_poly_mul(quad[0], quad[1]), quad[2])  # degree 6
    poly = -m * all_three
    for k in range(3):
        others = _poly_mul(quad[(k + 1) % 3], quad[(k + 2) % 3])  # degree 4
        poly[:, 2:] += c2[:, k : k + 1] * others
    # Companion matrices of the monic polynomial (leading coefficient -m).
    monic = poly[:, 1:] / poly[:, :1]
    n = poly.shape[0]
    companion = np.zeros((n, 6, 6))
    companion[:, 0, :] = -monic
    companion[:, np.arange(1, 6), np.arange(5)] = 1.0
    roots = np.linalg.eigvals(companion)
    scale = 1.0 + np.abs(roots)
    real = np.abs(roots.imag) <= _ROOT_IMAG_TOL * scale
    mu = np.where(real, roots.real, np.nan)
    # Newton polishing of f(mu) = sum c2 / (h + mu)^2 - m.
    for _ in range(_NEWTON_STEPS):
        # near a pole (h_k + mu ~ 0, e.g. a symmetric pose) the step is not finite: not taken
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            inv = 1.0 / (h[:, None, :] + mu[..., None])
            f = np.sum(c2[:, None, :] * inv**2, axis=-1) - m
            df = -2.0 * np.sum(c2[:, None, :] * inv**3, axis=-1)
            step = np.where(np.isfinite(f / df), f / df, 0.0)
        mu = mu - step
    return mu


def reference_stationary_points(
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
    """
    n = j.shape[0]
    m = float(bound) ** 2
    jt = np.swapaxes(j, -1, -2)
    jpsi_t = np.swapaxes(j_psi_q, -1, -2)
    k = np.asarray(stiffness, dtype=np.float64)
    k_inv = 1.0 / k
    # dzeta = a + B w (Eq. 22 with tau_p = -epsilon 1, first block of Q read as -K^-1 Jpsi^-T).
    a = k_inv * np.linalg.solve(jpsi_t, np.full((n, 3, 1), float(epsilon)))[..., 0]
    b = -k_inv[:, None] * np.linalg.solve(jpsi_t, np.linalg.inv(jt))
    if m == 0.0:
        return StationaryPoints(
            wrench=np.zeros((n, 1, 3)),
            dzeta=a[:, None, :],
            valid=np.ones((n, 1), dtype=bool),
            multiplier=np.zeros((n, 1)),
        )

    h_mat = np.einsum("nki,k,nkj->nij", b, k, b)  # Q_F restricted to the wrench (Eq. 23)
    g = np.einsum("nki,k,nk->ni", b, k, a)
    h, v = np.linalg.eigh(h_mat)
    c = np.einsum("nki,nk->ni", v, g)
    scale = np.maximum(np.max(np.abs(h), axis=-1), np.finfo(float).tiny)
    hs = h / scale[:, None]
    cs = c / scale[:, None]
    mu_s = _secular_roots(hs, cs**2, m)  # (N, 6)

    # Candidate wrenches in the eigenbasis: regular roots ...
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # poles: not valid below
        y_regular = -cs[:, None, :] / (hs[:, None, :] + mu_s[..., None])  # (N, 6, 3)
    # ... and the hard case mu = -h_k, with the free component set to reach the sphere.
    mu_hard = np.repeat(-hs, 2, axis=1)  # (N, 6): each eigenvalue twice, for the +/- root
    free_axis = np.repeat(np.arange(3), 2)
    sign = np.tile([1.0, -1.0], 3)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        y_hard = -cs[:, None, :] / (hs[:, None, :] + mu_hard[..., None])
        mask = np.arange(3)[None, :] == free_axis[:, None]  # (6, 3): the free component
        y_hard = np.where(mask[None], 0.0, y_hard)
        rest = m - np.sum(np.where(np.isfinite(y_hard), y_hard, np.inf) ** 2, axis=-1)
    free = sign * np.sqrt(np.where(rest >= 0.0, rest, np.nan))
    y_hard = np.where(mask[None], free[..., None], y_hard)

    y = np.concatenate([y_regular, y_hard], axis=1)  # (N, 12, 3)
    mu_all = np.concatenate([mu_s, mu_hard], axis=1)
    with np.errstate(invalid="ignore", over="ignore"):
        on_sphere = np.abs(np.sum(y**2, axis=-1) - m) <= _SPHERE_TOL * max(m, 1.0)
        residual = (hs[:, None, :] + mu_all[..., None]) * y + cs[:, None, :]
        stationary = np.linalg.norm(residual, axis=-1) <= _STATIONARY_TOL * (
            1.0 + np.linalg.norm(cs, axis=-1)[:, None]
        )
    valid = on_sphere & stationary & np.all(np.isfinite(y), axis=-1)
    w = np.einsum("nij,ncj->nci", v, np.where(valid[..., None], y, 0.0))  # back to wrench space
    dzeta = a[:, None, :] + np.einsum("nij,ncj->nci", b, w)  # Eq. 22 at every candidate
    return StationaryPoints(wrench=w, dzeta=dzeta, valid=valid, multiplier=mu_all * scale[:, None])


def reference_kkt_requirements(
    j: FloatArray,
    j_psi_q: FloatArray,
    stiffness: FloatArray,
    epsilon: float,
    bound: float,
) -> KKTRequirement:
    """Per-pose spring requirement of the paper's Lagrangian problem (Eqs. 22-30).

    Parameters are those of :func:`reference_stationary_points`.

    Returns
    -------
    KKTRequirement
        The stationary point with the largest ``sum_i dzeta_i`` at each pose (the paper's choice,
        see the module notes); NaN where a pose has no stationary point.
    """
    n = j.shape[0]
    dzeta = np.empty((n, 3))
    wrench = np.empty((n, 3))
    multiplier = np.empty(n)
    count = np.empty(n, dtype=np.int64)
    for start in range(0, n, _CHUNK):  # chunks bound the (poses x 12 candidates) temporaries
        part = slice(start, min(n, start + _CHUNK))
        points = reference_stationary_points(j[part], j_psi_q[part], stiffness, epsilon, bound)
        total = np.where(points.valid, np.sum(points.dzeta, axis=-1), -np.inf)
        best = np.argmax(total, axis=1)
        pick = np.arange(best.shape[0])
        found = points.valid[pick, best]
        dzeta[part] = np.where(found[:, None], points.dzeta[pick, best], np.nan)
        wrench[part] = np.where(found[:, None], points.wrench[pick, best], np.nan)
        multiplier[part] = np.where(found, points.multiplier[pick, best], np.nan)
        count[part] = _count_distinct(points.wrench, points.valid)
    return KKTRequirement(
        dzeta=dzeta, wrench=wrench, multiplier=multiplier, stationary_points=count
    )


def _count_distinct(w: FloatArray, valid: np.ndarray) -> np.ndarray:
    """Number of distinct valid candidate wrenches per pose (regular and hard case may coincide).

    Candidates are compared through a fixed generic projection of the wrench, sorted: two
    distinct stationary points share it only on a measure-zero set.
    """
    key = np.where(valid, w @ np.array([1.0, np.pi, np.e]), np.inf)
    key.sort(axis=1)
    finite = np.isfinite(key)
    largest = np.max(np.where(finite, np.abs(key), 0.0), axis=1, keepdims=True)
    with np.errstate(invalid="ignore"):
        new = np.diff(key, axis=1) > 1e-6 * (1.0 + largest)
    return finite[:, 0] + np.sum(new & finite[:, 1:], axis=1)
