"""What the check kernel reduces a task to: its results and the running reductions over
chunks, shared by the numpy kernel (:mod:`preloadcli.core.kernel`) and the compiled one
(:mod:`preloadcli.core.compiled_kernel`), so that both merge alike."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from preloadcli.core.architecture import Robot
from preloadcli.core.robot import FloatArray

__all__ = ["ChunkReductions", "KernelResult", "KernelConstants", "ScaleBound", "fold_least"]


@dataclass(frozen=True)
class KernelConstants:
    """What both kernels hold constant over a check: the robot and the mounted design.

    Attributes
    ----------
    robot : Robot
        The robot.
    spring_home : ndarray, shape (n,)
        ``angle(s_i)`` per leg at the home pose [rad].
    theta_home : float
        The home pose's orientation [rad] (0 for a robot without one).
    stiffness, preloads : ndarray, shape (s,)
        ``K_S,i`` [N m/rad] and the spring torques at the home pose [N m].
    threshold : float
        ``epsilon`` plus its comparison tolerance [N], for the scale bounds.
    strokes : tuple of (tuple of float or None)
        Per leg, limits of the actuated coordinate [m or rad].
    condition_limit : float
        Poses beyond this Frobenius condition number of ``J`` are reported as singular.
    home_cos, home_sin : ndarray, shape (n,)
        ``cos`` and ``sin`` of ``spring_home`` (derived).
    """

    robot: Robot
    spring_home: FloatArray
    theta_home: float
    stiffness: FloatArray
    preloads: FloatArray
    threshold: float
    strokes: tuple[tuple[float, float] | None, ...]
    condition_limit: float
    home_cos: FloatArray = field(init=False, repr=False)
    home_sin: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "home_cos", np.cos(self.spring_home))
        object.__setattr__(self, "home_sin", np.sin(self.spring_home))


class ScaleBound:
    """Running ``largest s >= 0 with numerator - s * growth >= 0`` over chunks.

    Same rule as :func:`preloadcli.core.statics.largest_scale`: None once a numerator is
    negative, inf while no growth is positive.
    """

    def __init__(self) -> None:
        self.negative = False
        self.ratio = np.inf

    def add(self, numerator: FloatArray, growth: FloatArray) -> None:
        """Fold in one chunk's numerators and growths (any matching shapes)."""
        if numerator.size == 0:
            return
        if np.min(numerator) < 0.0:
            self.negative = True
        if np.min(growth) > 0.0:  # the common case (a ball: every row grows): no masking
            self.ratio = min(self.ratio, float(np.min(numerator / growth)))
            return
        limiting = growth > 0.0
        if np.any(limiting):
            self.ratio = min(self.ratio, float(np.min(numerator[limiting] / growth[limiting])))

    def absorb(self, other: ScaleBound) -> None:
        """Fold in another chunk's bound."""
        self.negative |= other.negative
        self.ratio = min(self.ratio, other.ratio)

    @property
    def value(self) -> float | None:
        """The bound (None when some numerator is negative), a zero's sign dropped
        (:meth:`ChunkReductions.result_fields`)."""
        return None if self.negative else float(self.ratio) + 0.0


def fold_least(
    least: FloatArray, where: np.ndarray, value: FloatArray, at: np.ndarray
) -> tuple[FloatArray, np.ndarray]:
    """Least forces and their poses of earlier poses (``least``, ``where``) combined with those
    of later ones (``value``, ``at``), any matching shapes, as ``np.argmin`` over all of them
    picks: the first NaN, else the first least value; ``where`` -1 where none seen yet (its
    ``least`` then ignored)."""
    take = (at >= 0) & ((where < 0) | (value < least) | (np.isnan(value) & ~np.isnan(least)))
    return np.where(take, value, least), np.where(take, at, where)


@dataclass(frozen=True)
class KernelResult:
    """Per-pose forces and whole-task reductions of :func:`check_kernel`.

    Attributes
    ----------
    worst_force : ndarray, shape (N, n) or None
        ``min_{w in W} tau_p,i`` at each pose [N] (Eq. 20 in closed form); None when the
        kernel ran with ``per_pose=False`` (then only its reductions are kept).
    case_forces : ndarray, shape (C, N, n) or None
        ``tau_p`` under each particular wrench [N]; None with ``per_pose=False``.
    set_scale : float or None
        Largest ``s`` with ``-c - r.offset - s h_W1(r) >= -threshold`` everywhere (the bound of
        the set scaled to unit size); None when it fails at ``s = 0``.
    case_scales : list of float or None
        Largest ``s`` with ``-c - s r.w >= -threshold`` for each case.
    spring_torque_min, spring_torque_max : ndarray, shape (s,)
        Per spring, the extreme torques over the task [N m].
    first_unreachable : int
        First pose a leg cannot reach (-1: none).
    first_out_of_stroke : tuple of (int, int)
        First (pose, leg) whose slider leaves the stroke ((-1, -1): none).
    first_singular : int
        First pose whose Frobenius condition number of ``J`` exceeds the limit (-1: none).
    first_singular_condition : float
        Its condition number.
    det : ndarray, shape (N,) or None
        ``det J`` at each pose (a sign change between neighbouring poses is a crossed
        singularity); None with ``per_pose=False``.
    det_sign : ndarray of int8, shape (N,), or None
        The sign of ``det J`` at each pose (-1, 0 or 1; 0 where it is NaN), kept with
        ``per_pose`` or ``signs`` (None otherwise).
    det_sign_range : tuple of int
        The least and the greatest sign of ``det J`` over the poses (``(1, -1)`` for none):
        where it is not ``(-1, 1)``, no two poses have opposite signs, so no neighbours do.
    least_force : ndarray, shape (2, 1 + C, n)
        Per part of the poses (before ``split``, from ``split`` on), per row (0: the worst
        case, ``1 + c``: case ``c``) and actuator, the least force [N] (``np.min``'s value:
        NaN once one is NaN); inf where the part is empty.
    least_index : ndarray of int64, shape (2, 1 + C, n)
        The pose of each (``np.argmin``'s: the first least), -1 where the part is empty.
    """

    worst_force: FloatArray | None
    case_forces: FloatArray | None
    set_scale: float | None
    case_scales: list[float | None]
    spring_torque_min: FloatArray
    spring_torque_max: FloatArray
    first_unreachable: int
    first_out_of_stroke: tuple[int, int]
    first_singular: int
    first_singular_condition: float
    det: FloatArray | None
    det_sign: np.ndarray | None
    least_force: FloatArray
    least_index: np.ndarray
    det_sign_range: tuple[int, int]


class ChunkReductions:
    """The kernel's reductions over one chunk, merged over chunks in order (the compiled
    kernel fills the same per chunk, so that both merge alike)."""

    @classmethod
    def merge(
        cls, states: list[ChunkReductions], cases: int, springs: int = 3, actuators: int = 3
    ) -> ChunkReductions:
        """The reductions of consecutive chunks combined (first invalid poses in order)."""
        total = cls(cases, springs, actuators)
        for part in states:
            total.set_scale.absorb(part.set_scale)
            for mine, theirs in zip(total.case_scales, part.case_scales, strict=True):
                mine.absorb(theirs)
            total.torque_min = np.minimum(total.torque_min, part.torque_min)
            total.torque_max = np.maximum(total.torque_max, part.torque_max)
            if total.first_unreachable < 0:
                total.first_unreachable = part.first_unreachable
            if total.first_out_of_stroke[0] < 0:
                total.first_out_of_stroke = part.first_out_of_stroke
            if total.first_singular < 0:
                total.first_singular = part.first_singular
                total.first_singular_condition = part.first_singular_condition
            total.least, total.least_at = fold_least(
                total.least, total.least_at, part.least, part.least_at
            )
            total.sign_range = (
                min(total.sign_range[0], part.sign_range[0]),
                max(total.sign_range[1], part.sign_range[1]),
            )
        return total

    def result_fields(self) -> dict[str, Any]:
        """The fields of :class:`KernelResult` these reductions give (all but the per-pose
        arrays).

        The least and largest values are given with a zero's sign dropped (``+ 0.0``): which of
        a ``-0.0`` and a ``+0.0`` a minimum keeps is the order of its reduction's operations
        (numpy's vectorised ``min``, the compiled kernel's loop), not a fact of the design, and
        a report must not print ``-0.0000`` with one kernel and ``0.0000`` with the other."""
        return {
            "set_scale": self.set_scale.value,
            "case_scales": [bound.value for bound in self.case_scales],
            "spring_torque_min": self.torque_min + 0.0,
            "spring_torque_max": self.torque_max + 0.0,
            "first_unreachable": self.first_unreachable,
            "first_out_of_stroke": self.first_out_of_stroke,
            "first_singular": self.first_singular,
            "first_singular_condition": self.first_singular_condition,
            "least_force": self.least,
            "least_index": self.least_at,
            "det_sign_range": self.sign_range,
        }

    def __init__(self, cases: int, springs: int = 3, actuators: int = 3) -> None:
        self.set_scale = ScaleBound()
        self.case_scales = [ScaleBound() for _ in range(cases)]
        self.torque_min = np.full(springs, np.inf)
        self.torque_max = np.full(springs, -np.inf)
        self.first_unreachable = -1
        self.first_out_of_stroke = (-1, -1)
        self.first_singular = -1
        self.first_singular_condition = np.nan
        # per part of the poses (before the split, after), row (worst case, each case) and
        # actuator: the least force so far and its pose (-1: none yet)
        self.least = np.full((2, 1 + cases, actuators), np.inf)
        self.least_at = np.full((2, 1 + cases, actuators), -1, dtype=np.int64)
        self.sign_range = (1, -1)  # the least and greatest sign of det J (none yet)
