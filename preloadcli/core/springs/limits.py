"""A part's limits over a task: stress, fatigue (Goodman), travel and coil clearance from the
torque range each spring sees, and the torque interval that implies them all."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from preloadcli.vocabulary import SpringLimit

from ..robot import FloatArray
from .formulas import coil_diameter_under_windup
from .parts import HelicalTorsion, PartProperties


@dataclass(frozen=True)
class LimitResult:
    """One limit of the parts over the task, per spring.

    Attributes
    ----------
    limit : SpringLimit
    value : ndarray, shape (3,)
        What is achieved: a safety factor (stress, fatigue) [-], the least torque in the winding
        direction [N m] (direction), the least diametral clearance on the arbor [m].
    required : float
        What it must reach: ``limits.stress_safety``, ``limits.fatigue_safety``, 0 or 0.
    margin : ndarray, shape (3,)
        ``value - required`` (>= 0 where met).
    extreme : ndarray, shape (3,) of int
        Which end of the torque range decides it: 1 the largest torque, 0 the least.
    """

    limit: SpringLimit
    value: FloatArray
    required: float
    margin: FloatArray
    extreme: np.ndarray = field(default_factory=lambda: np.ones(3, dtype=int))

    @property
    def met(self) -> np.ndarray:
        """Per spring, whether the limit holds."""
        return self.margin >= -1e-12 * np.maximum(1.0, abs(self.required))


def _winding(preloads: FloatArray) -> FloatArray:
    """+1 or -1 per spring: the direction it is wound in (the preload's sign; +1 at 0)."""
    return np.where(np.asarray(preloads) < 0, -1.0, 1.0)


Parts = PartProperties | Sequence[PartProperties]
"""One part for the three springs, or one per spring (a sequence of three)."""


def per_spring(props: Parts, count: int = 3) -> tuple[PartProperties, ...]:
    """The part of each spring (the one part ``count`` times where it serves all; a sequence:
    one per spring, as many as the robot has)."""
    if isinstance(props, PartProperties):
        return (props,) * count
    return tuple(props)


def _clearance(parts: tuple[PartProperties, ...]) -> bool:
    """Whether the arbor clearance is a limit: some helical spring winds onto an arbor."""
    return any(isinstance(p.part, HelicalTorsion) and p.part.arbor > 0 for p in parts)


def part_limits(
    props: Parts,
    torque_min: FloatArray,
    torque_max: FloatArray,
    preloads: FloatArray,
    *,
    stress_safety: float,
    fatigue_safety: float | None,
    clearance: bool | None = None,
) -> tuple[LimitResult, ...]:
    """The part's limits over a task whose spring torques range over ``[torque_min, torque_max]``.

    Parameters
    ----------
    props : PartProperties or sequence of three
        The part (one for the three springs), or each spring's (of one kind).
    torque_min, torque_max : ndarray, shape (3,)
        Per spring, the least and largest torque over the task [N m].
    preloads : ndarray, shape (3,)
        The torques at the home pose [N m]: their signs are the directions the springs are wound.
    stress_safety : float
        Required ``S_y / sigma_max`` [-].
    fatigue_safety : float or None
        Required Goodman factor ``1/(sigma_a/S_e + sigma_m/S_ut)`` [-]; None: not checked.
    clearance : bool, optional
        Check the coil's inside diameter on the arbor (a spring without one: the inside
        diameter itself); default: where some spring's arbor is given.

    Returns
    -------
    tuple of LimitResult
        stress, fatigue (where asked for), and for a helical spring direction (the torque keeps
        the winding direction: a torsion spring is loaded to close its coils) and
        coil_clearance (where an arbor is given).
    """
    if not isinstance(props, PartProperties):  # one part per spring: each spring's own limits
        return _limits_per_spring(
            per_spring(props),
            torque_min,
            torque_max,
            preloads,
            stress_safety=stress_safety,
            fatigue_safety=fatigue_safety,
            clearance=clearance,
        )
    lo = np.asarray(torque_min, dtype=np.float64)
    hi = np.asarray(torque_max, dtype=np.float64)
    results = _strength_limits(props, lo, hi, stress_safety, fatigue_safety)
    part = props.part
    if isinstance(part, HelicalTorsion):
        results += _coil_limits(props, part, lo, hi, preloads, clearance)
    return tuple(results)


def _limits_per_spring(
    parts: tuple[PartProperties, ...],
    torque_min: FloatArray,
    torque_max: FloatArray,
    preloads: FloatArray,
    *,
    stress_safety: float,
    fatigue_safety: float | None,
    clearance: bool | None,
) -> tuple[LimitResult, ...]:
    """The limits of a part per spring: spring ``i``'s entries from its own part's limits.

    The arbor clearance is checked for all springs where some part has an arbor (``clearance``
    None), so that every spring's part gives the same list of limits. Arguments as
    :func:`part_limits`.
    """
    check = _clearance(parts) if clearance is None else clearance
    each = [
        part_limits(
            part,
            torque_min,
            torque_max,
            preloads,
            stress_safety=stress_safety,
            fatigue_safety=fatigue_safety,
            clearance=check,
        )
        for part in parts
    ]
    return tuple(
        LimitResult(
            rows[0].limit,
            np.array([rows[i].value[i] for i in range(len(parts))]),
            rows[0].required,
            np.array([rows[i].margin[i] for i in range(len(parts))]),
            np.array([rows[i].extreme[i] for i in range(len(parts))]),
        )
        for rows in zip(*each, strict=True)
    )


def _strength_limits(
    props: PartProperties,
    lo: FloatArray,
    hi: FloatArray,
    stress_safety: float,
    fatigue_safety: float | None,
) -> list[LimitResult]:
    """The stress limit (the yield strength over the largest stress) and, where
    ``fatigue_safety`` is given, Goodman's fatigue factor of the torque range ``[lo, hi]``.

    Arguments as :func:`part_limits`, ``lo`` and ``hi`` as float arrays [N m].
    """
    s = props.stress_per_torque
    largest = np.maximum(np.abs(lo), np.abs(hi))
    sigma = s * largest
    static = props.yield_strength / np.maximum(sigma, 1e-300)
    results = [
        LimitResult(
            SpringLimit.stress,
            static,
            stress_safety,
            static - stress_safety,
            (np.abs(hi) >= np.abs(lo)).astype(int),
        )
    ]
    if fatigue_safety is not None:
        assert props.endurance is not None and props.tensile_strength is not None
        amplitude = s * (hi - lo) / 2
        mean = s * np.abs(hi + lo) / 2
        goodman = 1 / np.maximum(
            amplitude / props.endurance + mean / props.tensile_strength, 1e-300
        )
        results.append(
            LimitResult(
                SpringLimit.fatigue,
                goodman,
                fatigue_safety,
                goodman - fatigue_safety,
                (np.abs(hi) >= np.abs(lo)).astype(int),
            )
        )
    return results


def _coil_limits(
    props: PartProperties,
    part: HelicalTorsion,
    lo: FloatArray,
    hi: FloatArray,
    preloads: FloatArray,
    clearance: bool | None,
) -> list[LimitResult]:
    """A helical torsion spring's winding direction (the least torque in the direction it is
    wound must stay >= 0) and, where checked, the coil's inside diameter on its arbor when
    most wound up.

    Arguments as :func:`part_limits`, ``lo`` and ``hi`` as float arrays [N m].
    """
    sign = _winding(preloads)
    least = np.minimum(sign * lo, sign * hi)  # the least torque in the winding direction
    results = [LimitResult(SpringLimit.direction, least, 0.0, least, np.where(sign > 0, 0, 1))]
    if part.arbor if clearance is None else clearance:
        wound = np.maximum(sign * lo, sign * hi) / props.rate / (2 * np.pi)
        inside = coil_diameter_under_windup(part.coil_diameter, part.body_turns, wound) - part.wire
        results.append(
            LimitResult(
                SpringLimit.coil_clearance,
                inside - part.arbor,
                0.0,
                inside - part.arbor,
                np.where(sign > 0, 1, 0),
            )
        )
    return results


def static_torque_box(
    props: Parts, preloads: FloatArray, stress_safety: float, *, clearance: bool | None = None
) -> tuple[FloatArray, FloatArray]:
    """Torques ``[low, high]`` per spring that meet the preload-independent limits: the stress,
    the winding direction and the arbor clearance [N m] (``props``, ``clearance``: as
    :func:`part_limits`)."""
    if not isinstance(props, PartProperties):
        parts = per_spring(props)
        check = _clearance(parts) if clearance is None else clearance
        boxes = [static_torque_box(p, preloads, stress_safety, clearance=check) for p in parts]
        return (
            np.array([boxes[i][0][i] for i in range(len(parts))]),
            np.array([boxes[i][1][i] for i in range(len(parts))]),
        )
    limit = props.yield_strength / (stress_safety * props.stress_per_torque)
    low = np.full(3, -limit)
    high = np.full(3, limit)
    part = props.part
    if isinstance(part, HelicalTorsion):
        sign = _winding(preloads)
        closing = limit
        if part.arbor if clearance is None else clearance:  # turns until the inside diameter
            # meets the arbor (Eq. 10-53 inverted)
            turns = part.body_turns * (part.coil_diameter / (part.arbor + part.wire) - 1)
            closing = min(limit, props.rate * 2 * np.pi * turns)
        low = np.where(sign > 0, 0.0, -closing)
        high = np.where(sign > 0, closing, 0.0)
    return low, high


def certified_torque_box(
    props: Parts,
    torque_min: FloatArray,
    torque_max: FloatArray,
    preloads: FloatArray,
    *,
    stress_safety: float,
    fatigue_safety: float | None,
    clearance: bool | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Torques ``[low, high]`` per spring within which every part limit holds [N m].

    The static limits give an interval of their own (:func:`static_torque_box`). Goodman's line
    couples the range's ends; it is made an interval around the sampled range: with the sampled
    factor's slack ``g = 1/(n s) - (sigma_a/S_e + sigma_m/S_ut)/s`` (per unit stress per torque),
    the largest torque may grow by half the slack over its coefficient and the least fall by the
    other half over its own, so any range inside the interval meets the factor. A certifier
    that proves the torques within these bounds over the continuous task proves the limits.
    Where a sampled limit already fails the interval is the sampled range's (it cannot hold).
    ``props`` and ``clearance`` as :func:`part_limits` (one part per spring: each its own).
    """
    if not isinstance(props, PartProperties):
        parts = per_spring(props)
        check = _clearance(parts) if clearance is None else clearance
        boxes = [
            certified_torque_box(
                p,
                torque_min,
                torque_max,
                preloads,
                stress_safety=stress_safety,
                fatigue_safety=fatigue_safety,
                clearance=check,
            )
            for p in parts
        ]
        return (
            np.array([boxes[i][0][i] for i in range(len(parts))]),
            np.array([boxes[i][1][i] for i in range(len(parts))]),
        )
    low, high = static_torque_box(props, preloads, stress_safety, clearance=clearance)
    lo = np.asarray(torque_min, dtype=np.float64)
    hi = np.asarray(torque_max, dtype=np.float64)
    if fatigue_safety is not None and props.endurance is not None and props.tensile_strength:
        se, sut, s = props.endurance, props.tensile_strength, props.stress_per_torque
        sign = np.where(hi + lo < 0, -1.0, 1.0)  # work where the mean torque is >= 0
        top, bottom = np.maximum(sign * hi, sign * lo), np.minimum(sign * hi, sign * lo)
        c_top = 1 / (2 * se) + 1 / (2 * sut)
        c_bottom = 1 / (2 * se) - 1 / (2 * sut)  # the least torque lowers the factor by this
        slack = 1 / (fatigue_safety * s) - (c_top * top - c_bottom * bottom)
        slack = np.maximum(slack, 0.0)
        top_limit = top + slack / 2 / c_top
        bottom_limit = bottom - slack / 2 / c_bottom
        f_high = np.where(sign > 0, top_limit, -bottom_limit)
        f_low = np.where(sign > 0, bottom_limit, -top_limit)
        low, high = np.maximum(low, f_low), np.minimum(high, f_high)
    return low, high


def mass_of(props: PartProperties) -> float:
    """The part's mass [kg], or its volume [m^3] where the material has no density."""
    return math.nan if props.mass is None else props.mass
