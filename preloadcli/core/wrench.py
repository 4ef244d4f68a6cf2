"""Admissible external wrench sets and their closed-form worst cases (support functions).

A wrench ``w' = [fx, fy, mz]`` [N, N, N m] is applied by the environment to the platform, about
its centre (Sec. 4.1); on a robot without orientation (a point end effector) it is a force
``[fx, fy]`` [N], and a set's support function is its three-component one with the moment's
component of the row zero (every kind but ``force_moment``, whose moment bound needs a moment).
An actuator force that is linear in the wrench, ``tau = -r . w' - c``, is smallest over a
convex set ``W`` where ``r . w'`` is largest, i.e. at the support function
``h_W(r) = max_{w in W} r . w``; for every set here that maximum is known in closed form.

Each kind of set is one class (:class:`WrenchShape`): its support function, written once in the
array-API style of the leg functions (numpy, the interval and dual namespace of the certifier
and numba's compiled kernel run the same function), the wrench that attains it, and samples of
its boundary for the sampled checks (written from the set's definition, independently of its
support function, so that they test it).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from preloadcli.core.robot import FloatArray
from preloadcli.vocabulary import WrenchKind

#: A support function ``h(xp, p0, p1, p2, r0, r1, r2)`` of a centred set at size 1, component-
#: wise over the row ``r`` (``p`` the set's parameters, unused ones 0).
SupportFunction = Callable[..., Any]


def ball_support(xp: Any, p0: float, p1: float, p2: float, r0: Any, r1: Any, r2: Any) -> Any:
    """Support of the unit ball: ``|r|`` (the ball's bound is its size, not a parameter)."""
    return xp.sqrt(xp.square(r0) + xp.square(r1) + xp.square(r2))


def force_moment_support(
    xp: Any, p0: float, p1: float, p2: float, r0: Any, r1: Any, r2: Any
) -> Any:
    """Support of ``|(fx, fy)| <= p0`` and ``|mz| <= p1``: ``p0 |(r0, r1)| + p1 |r2|``."""
    return p0 * xp.sqrt(xp.square(r0) + xp.square(r1)) + p1 * xp.absolute(r2)


def box_support(xp: Any, p0: float, p1: float, p2: float, r0: Any, r1: Any, r2: Any) -> Any:
    """Support of the box ``|w_k| <= p_k``: ``sum_k p_k |r_k|``."""
    return p0 * xp.absolute(r0) + p1 * xp.absolute(r1) + p2 * xp.absolute(r2)


def ellipsoid_support(xp: Any, p0: float, p1: float, p2: float, r0: Any, r1: Any, r2: Any) -> Any:
    """Support of the ellipsoid with semi-axes ``p_k``: ``|(p0 r0, p1 r1, p2 r2)|``."""
    return xp.sqrt(xp.square(p0 * r0) + xp.square(p1 * r1) + xp.square(p2 * r2))


class WrenchShape(ABC):
    """One kind of centred convex wrench set (its parameters are given to each method)."""

    #: Its kind.
    kind: ClassVar[WrenchKind]
    #: Its support function at size 1 (module docstring), a module-level pure function so
    #: that the compiled kernel compiles it.
    support: ClassVar[SupportFunction]

    @abstractmethod
    def maximiser(self, p: FloatArray, rows: FloatArray) -> FloatArray:
        """A member of the centred set at which ``rows . w`` is largest, ``(..., 3)``."""

    @abstractmethod
    def boundary(
        self, p: FloatArray, count: int, rng: np.random.Generator, dimension: int = 3
    ) -> FloatArray:
        """``count`` members of the centred set's boundary, ``(count, dimension)``."""


class NormBall(WrenchShape):
    """The paper's ``||w'|| <= bound`` in mixed units (Eq. 2 with ``m = bound**2``)."""

    kind = WrenchKind.norm_bound
    support = staticmethod(ball_support)

    def maximiser(self, p: FloatArray, rows: FloatArray) -> FloatArray:
        """``bound r / |r|``."""
        return p * _unit(rows)

    def boundary(
        self, p: FloatArray, count: int, rng: np.random.Generator, dimension: int = 3
    ) -> FloatArray:
        """Uniform on the sphere of radius ``bound``."""
        return p * _sphere(count, rng, dimension)


class ForceMoment(WrenchShape):
    """``|(fx, fy)| <= force`` and ``|mz| <= moment``: a disk of forces times an interval."""

    kind = WrenchKind.force_moment
    support = staticmethod(force_moment_support)

    def maximiser(self, p: FloatArray, rows: FloatArray) -> FloatArray:
        """The force along ``(r0, r1)`` at the rim, the moment at the cap of ``r2``'s sign."""
        return np.concatenate(
            [p[0] * _unit(rows[..., :2]), p[1] * np.sign(rows[..., 2:3])], axis=-1
        )

    def boundary(
        self, p: FloatArray, count: int, rng: np.random.Generator, dimension: int = 3
    ) -> FloatArray:
        """Half on the force rim (any moment), half on the moment caps (any force)."""
        angle = rng.uniform(0.0, 2 * np.pi, size=count)
        radius = p[0] * np.sqrt(rng.uniform(0.0, 1.0, size=count))
        moment = rng.uniform(-p[1], p[1], size=count)
        rim = rng.random(count) < 0.5
        radius = np.where(rim, p[0], radius)
        moment = np.where(rim, moment, p[1] * np.sign(moment))
        return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), moment])


class Box(WrenchShape):
    """``|w_k| <= half_widths_k``."""

    kind = WrenchKind.box
    support = staticmethod(box_support)

    def maximiser(self, p: FloatArray, rows: FloatArray) -> FloatArray:
        """The corner of the signs of ``r``."""
        return p * np.sign(rows)

    def boundary(
        self, p: FloatArray, count: int, rng: np.random.Generator, dimension: int = 3
    ) -> FloatArray:
        """Uniform in the box, then one coordinate pushed to a face."""
        centred = rng.uniform(-1.0, 1.0, size=(count, dimension)) * p
        face = rng.integers(0, dimension, size=count)
        side = rng.choice([-1.0, 1.0], size=count)
        centred[np.arange(count), face] = side * p[face]
        return centred


class Ellipsoid(WrenchShape):
    """``sum_k (w_k / a_k)^2 <= 1``."""

    kind = WrenchKind.ellipsoid
    support = staticmethod(ellipsoid_support)

    def maximiser(self, p: FloatArray, rows: FloatArray) -> FloatArray:
        """``a * u`` with ``u`` the unit vector along ``a * r``."""
        return p * _unit(rows * p)

    def boundary(
        self, p: FloatArray, count: int, rng: np.random.Generator, dimension: int = 3
    ) -> FloatArray:
        """The unit sphere's uniform samples stretched by the semi-axes."""
        return p * _sphere(count, rng, dimension)


#: Every kind of wrench set, by its kind.
SHAPES: dict[WrenchKind, WrenchShape] = {
    shape.kind: shape for shape in (NormBall(), ForceMoment(), Box(), Ellipsoid())
}


@dataclass(frozen=True)
class WrenchSet:
    """A centred convex wrench set, scaled by ``scale``, plus a constant ``offset`` wrench.

    Attributes
    ----------
    kind : WrenchKind
        ``"norm_bound"``: ``||w|| <= bound`` in the paper's mixed units (Eq. 2, ``m = bound**2``);
        ``"force_moment"``: ``||(fx, fy)|| <= force`` and ``|mz| <= moment``;
        ``"box"``: ``|w_k| <= half_widths_k``; ``"ellipsoid"``: ``sum (w_k / a_k)^2 <= 1``.
    parameters : ndarray, shape (3,) or (2,) or ()
        The bound(s) of the kind, SI (per force component only, without orientation).
    offset : ndarray, shape (3,) or (2,)
        Constant wrench added to every member of the set [N, N, N m]; its length is the
        wrench's (:attr:`dimension`): 2 for a robot without orientation (a force [N, N]).
    """

    kind: WrenchKind
    parameters: FloatArray
    offset: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        if self.kind not in SHAPES:
            raise ValueError(f"unknown wrench set kind {self.kind!r}")
        size = np.size(self.parameters)
        if self.kind in (WrenchKind.box, WrenchKind.ellipsoid) and size != self.dimension:
            if size == 2 and not np.any(self.offset):  # a force set given without an offset
                object.__setattr__(self, "offset", np.zeros(2))
            else:
                raise ValueError(
                    f"a {self.kind} of {size} half-widths needs an offset of as many "
                    f"components, got {np.size(self.offset)}"
                )
        if self.kind == WrenchKind.force_moment and self.dimension != 3:
            raise ValueError("a force_moment set bounds a moment: its wrenches have 3 components")

    @classmethod
    def norm_ball(
        cls, bound: float, offset: FloatArray | None = None, dimension: int = 3
    ) -> WrenchSet:
        """The paper's set ``||w'|| <= bound`` (Eq. 2 with ``m = bound**2``)."""
        return cls(WrenchKind.norm_bound, np.asarray(float(bound)), _offset(offset, dimension))

    @property
    def dimension(self) -> int:
        """The number of a wrench's components: 3 (a force and a moment) or 2 (a force)."""
        return int(np.size(self.offset))

    @property
    def shape(self) -> WrenchShape:
        """Its kind's class."""
        return SHAPES[WrenchKind(self.kind)]

    @property
    def support_parameters(self) -> tuple[float, float, float]:
        """Its parameters as three floats (unused ones 0), as its support function takes them."""
        values = np.zeros(3)
        flat = np.asarray(self.parameters, dtype=np.float64).reshape(-1)
        values[: flat.size] = flat
        return float(values[0]), float(values[1]), float(values[2])

    def support(self, rows: FloatArray) -> FloatArray:
        """``max_{w in W} rows . w`` over the trailing axis (offset included).

        ``rows`` has shape ``(..., dimension)``; the result has shape ``(...)``.
        """
        centred = self.centred_support(rows)
        return centred + rows @ self.offset if np.any(self.offset) else centred

    def centred_support(self, rows: FloatArray) -> FloatArray:
        """Support function of the centred part of the set (without the offset)."""
        unit = self.unit_support(rows)
        return self.size * unit if self.kind == WrenchKind.norm_bound else unit

    def unit_support(self, rows: FloatArray) -> FloatArray:
        """Support function of the centred set scaled to ``size == 1`` (for a ball: unit ball)."""
        third = rows[..., 2] if rows.shape[-1] > 2 else 0.0  # a force only: no moment's row
        return np.asarray(
            self.shape.support(np, *self.support_parameters, rows[..., 0], rows[..., 1], third)
        )

    def maximiser(self, rows: FloatArray) -> FloatArray:
        """A wrench of the set at which ``rows . w`` is largest (the worst wrench),
        ``(..., dimension)``."""
        return self.shape.maximiser(self.parameters, rows) + self.offset

    def boundary(self, count: int, rng: np.random.Generator) -> FloatArray:
        """``count`` wrenches on the set's boundary, offset added, ``(count, dimension)``."""
        return self.shape.boundary(self.parameters, count, rng, self.dimension) + self.offset

    @property
    def size(self) -> float:
        """The set's size in its own measure: the bound of a norm ball, 1 for the other kinds.

        ``max_wrench_norm`` reports the largest ``size`` of the same-shaped set that keeps a
        design backlash-free.
        """
        return float(self.parameters) if self.kind == WrenchKind.norm_bound else 1.0

    def scaled(self, factor: float) -> WrenchSet:
        """The set with its centred part scaled by ``factor`` (the offset kept)."""
        return WrenchSet(self.kind, self.parameters * factor, self.offset)


def _offset(offset: FloatArray | None, dimension: int = 3) -> FloatArray:
    if offset is None:
        return np.zeros(dimension)
    return np.asarray(offset, dtype=np.float64).reshape(dimension)


def _sphere(count: int, rng: np.random.Generator, dimension: int = 3) -> FloatArray:
    """``count`` points uniform on the unit sphere (normalised Gaussians)."""
    g = rng.normal(size=(count, dimension))
    return g / np.linalg.norm(g, axis=-1, keepdims=True)


def _unit(vectors: FloatArray) -> FloatArray:
    norm = np.linalg.norm(vectors, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm > 0.0, vectors / norm, 0.0)
