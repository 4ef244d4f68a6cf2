"""Admissible external wrench sets and their closed-form worst cases (support functions).

A wrench ``w' = [fx, fy, mz]`` [N, N, N m] is applied by the environment to the platform, about
its centre (Sec. 4.1). An actuator force that is linear in the wrench, ``tau = -r . w' - c``,
is smallest over a convex set ``W`` where ``r . w'`` is largest, i.e. at the support function
``h_W(r) = max_{w in W} r . w``; for every set here that maximum is known in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from preloadcli.core.robot import FloatArray


@dataclass(frozen=True)
class WrenchSet:
    """A centred convex wrench set, scaled by ``scale``, plus a constant ``offset`` wrench.

    Attributes
    ----------
    kind : str
        ``"norm_bound"``: ``||w|| <= bound`` in the paper's mixed units (Eq. 2, ``m = bound**2``);
        ``"force_moment"``: ``||(fx, fy)|| <= force`` and ``|mz| <= moment``;
        ``"box"``: ``|w_k| <= half_widths_k``; ``"ellipsoid"``: ``sum (w_k / a_k)^2 <= 1``.
    parameters : ndarray, shape (3,) or (2,) or ()
        The bound(s) of the kind, SI.
    offset : ndarray, shape (3,)
        Constant wrench added to every member of the set [N, N, N m].
    """

    kind: str
    parameters: FloatArray
    offset: FloatArray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def norm_ball(cls, bound: float, offset: FloatArray | None = None) -> WrenchSet:
        """The paper's set ``||w'|| <= bound`` (Eq. 2 with ``m = bound**2``)."""
        return cls("norm_bound", np.asarray(float(bound)), _offset(offset))

    def support(self, rows: FloatArray) -> FloatArray:
        """``max_{w in W} rows . w`` over the trailing axis (offset included).

        ``rows`` has shape ``(..., 3)``; the result has shape ``(...)``.
        """
        centred = self.centred_support(rows)
        return centred + rows @ self.offset if np.any(self.offset) else centred

    def centred_support(self, rows: FloatArray) -> FloatArray:
        """Support function of the centred part of the set (without the offset)."""
        p = self.parameters
        if self.kind == "norm_bound":
            return p * _norm(rows)
        if self.kind == "force_moment":
            return p[0] * np.linalg.norm(rows[..., :2], axis=-1) + p[1] * np.abs(rows[..., 2])
        if self.kind == "box":
            return np.abs(rows) @ p
        if self.kind == "ellipsoid":
            return np.linalg.norm(rows * p, axis=-1)
        raise ValueError(f"unknown wrench set kind {self.kind!r}")

    def maximiser(self, rows: FloatArray) -> FloatArray:
        """A wrench of the set at which ``rows . w`` is largest (the worst wrench), ``(..., 3)``."""
        p = self.parameters
        if self.kind == "norm_bound":
            centred = p * _unit(rows)
        elif self.kind == "force_moment":
            centred = np.concatenate(
                [p[0] * _unit(rows[..., :2]), p[1] * np.sign(rows[..., 2:3])], axis=-1
            )
        elif self.kind == "box":
            centred = p * np.sign(rows)
        elif self.kind == "ellipsoid":
            centred = p * _unit(rows * p)
        else:
            raise ValueError(f"unknown wrench set kind {self.kind!r}")
        return centred + self.offset

    @property
    def size(self) -> float:
        """The set's size in its own measure: the bound of a norm ball, 1 for the other kinds.

        ``max_wrench_norm`` reports the largest ``size`` of the same-shaped set that keeps a
        design backlash-free.
        """
        return float(self.parameters) if self.kind == "norm_bound" else 1.0

    def unit_support(self, rows: FloatArray) -> FloatArray:
        """Support function of the centred set scaled to ``size == 1`` (for a ball: unit ball)."""
        if self.kind == "norm_bound":
            return _norm(rows)
        return self.centred_support(rows)

    def scaled(self, factor: float) -> WrenchSet:
        """The set with its centred part scaled by ``factor`` (the offset kept)."""
        return WrenchSet(self.kind, self.parameters * factor, self.offset)


def _offset(offset: FloatArray | None) -> FloatArray:
    return np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64).reshape(3)


def _norm(rows: FloatArray) -> FloatArray:
    """Euclidean norm over a trailing axis of 3 (explicit: faster than linalg.norm here)."""
    return np.sqrt(rows[..., 0] ** 2 + rows[..., 1] ** 2 + rows[..., 2] ** 2)


def _unit(vectors: FloatArray) -> FloatArray:
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm > 0.0, vectors / norm, 0.0)
