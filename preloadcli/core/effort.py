"""Actuator efforts of a mounted design at a batch of poses, once for every evaluator.

The statics of ``design/conventions.md`` ("General planar robots") on top of the robot model
(:mod:`preloadcli.core.architecture`), written in the array-API style so that the same body runs
on floats (the sampled check), and on intervals and dual numbers (the certifier):

    tau_s,k = K'_k (zeta0_k + da_k - dpsi_k)                        (Eq. 21 with tolerances)
    tau_a,i = -r_i . w' - c_i,    c_i = (J^-T J_psi^T tau_s)_i          (Eq. 20)
    worst_i = -c_i - r_i . offset - h_W(r_i)                          (the worst admissible w')

with ``r_i`` row i of ``J^-T``, ``h_W`` the wrench set's support function and ``dpsi_k`` the
spring angle's change from the home pose. Manufactured springs: ``K'_k = K_k (1 + dk_k)`` and
the assembly (wind-up) angle ``zeta0_k + da_k``, so a spring's actual preload is its actual rate
times its actual assembly angle; ``dk = da = 0`` is the nominal robot.

Efforts are linear in the assembly angles: ``worst_i = -A_i . zeta0 + B_i`` with
``A_ik = c_ik K'_k`` (:class:`EffortTerms`), which is what a preload design constrains.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from preloadcli.core.architecture import (
    ActuatorMaps,
    LegState,
    Number,
    Robot,
    actuator_maps,
    combine_springs,
    dot,
    jacobian_rows,
    leg_states,
    platform_joints,
)
from preloadcli.core.robot import FloatArray, wrap_angle
from preloadcli.core.wrench import WrenchSet


def unit_support(xp: Any, wrench_set: WrenchSet, *row: Number) -> Number:
    """``h_W(r) = max_{w in W} r . w`` of the centred set scaled to size 1 (without the offset;
    see ``WrenchSet.unit_support``), component-wise, by its kind's support function
    (:mod:`preloadcli.core.wrench`); a force-only row (two numbers) has a zero moment's entry."""
    r0, r1, r2 = row if len(row) == 3 else (*row, 0.0)
    return wrench_set.shape.support(xp, *wrench_set.support_parameters, r0, r1, r2)


def worst_effort(
    spring_row: tuple[Number, ...],
    tau: tuple[Number, ...],
    row: tuple[Number, ...],
    unit: Number,
    size: float,
    offset: tuple[float, ...],
    has_offset: bool,
    threshold: float | None,
) -> tuple[Number, Number, Number]:
    """Eq. 20 at the worst admissible wrench, for one actuator and any evaluator: the one
    formulation every layer evaluates (the numpy and compiled check kernels, the certifier's
    interval and dual terms, the statics study).

    Parameters
    ----------
    spring_row : tuple of numbers
        Row i of ``J^-T J_psi^T`` (one entry per spring) [1 or 1/m].
    tau : tuple of numbers
        The springs' torques ``tau_s,k`` [N m] (Eq. 21).
    row : tuple of numbers
        Row ``r_i`` of ``J^-T``.
    unit : number
        ``h_W1(r_i)``, the support function of the centred set at unit size
        (:func:`unit_support`).
    size : float
        The set's size (its norm bound; 1 for the other kinds).
    offset, has_offset : tuple of float, bool
        The set's centre [N, N, N m] and whether it is not zero.
    threshold : float or None
        ``epsilon`` plus its comparison tolerance [N], for the bound numerator; None for the
        efforts alone.

    Returns
    -------
    share : number
        ``c_i = (J^-T J_psi^T tau_s)_i``: with no wrench, ``tau_p,i = -c_i`` [N].
    numerator : number
        ``threshold - c_i - r_i . offset`` (``-c_i - r_i . offset`` without a threshold): the
        margin above ``-epsilon`` that the set's centred part may use up.
    worst : number
        ``min_{w in W} tau_p,i = -c_i - r_i . offset - size h_W1(r_i)`` [N], computed as
        ``(numerator - threshold) - size h_W1(r_i)``.
    """
    share = dot(spring_row, tau)  # (J_psi_q^T tau_s)_i, J_psi_q^T = J^-T J_psi^T (Eq. 20)
    numerator = -share if threshold is None else threshold - share
    if has_offset:
        numerator = numerator - dot(row, offset)
    # at the worst wrench: tau_p,i = -c_i - r_i . offset - h_W(r_i)
    effort = numerator if threshold is None else numerator - threshold
    return share, numerator, effort - size * unit


def angle_changes(
    xp: Any,
    states: tuple[LegState, ...],
    home: tuple[LegState, ...],
    turned: Number,
    near: Any = None,
    spring_rows: tuple[tuple[int, ...], ...] | None = None,
) -> tuple[Number, ...]:
    """``psi_k - psi_k,home`` per spring [rad] (``turned = theta - theta_home``).

    Per leg, ``angle(s_i) - angle(s_i,home)`` from one ``arctan2`` of the cross and dot
    products of the spring vectors, then ``- k_i turned``; the springs' changes are the legs'
    combined by ``spring_rows`` (the architecture's spring map; None: one spring per leg).
    ``near`` ``(..., legs)``: reference values of the ``arctan2`` term per leg (its branch),
    passed to ``xp.arctan2`` (the interval namespace's); None takes numpy's principal branch,
    and the combined springs' changes are then :func:`wrapped` within pi of the home pose's.
    """
    out = []
    for k, (state, start) in enumerate(zip(states, home, strict=True)):
        cross = start.spring_x * state.spring_y - start.spring_y * state.spring_x
        dot = start.spring_x * state.spring_x + start.spring_y * state.spring_y
        if near is None:
            turn = xp.arctan2(cross, dot)
        else:
            turn = xp.arctan2(cross, dot, near=near[..., k])
        out.append(turn - state.turns * turned if state.turns else turn)
    combined = combine_springs(spring_rows, tuple(out))
    if spring_rows is None or near is not None:  # with branches: the caller's (box_quantities)
        return combined
    return tuple(wrapped(value) for value in combined)


def wrapped(change: Number) -> Number:
    """A spring's angle change moved by a multiple of 2 pi to within pi of 0 (the home pose's):
    wrapped where it is an array, shifted by the wrap of its value where it is a dual number.

    Springs between legs (a spring map) combine the legs' changes, each within pi, so their sum
    may lie 2 pi off; one spring per leg never needs this (its change is already within pi).
    """
    value = getattr(change, "value", None)
    if value is None:
        return wrap_angle(change)
    centre = np.asarray(value, dtype=np.float64)
    return change + (wrap_angle(centre) - centre)


def aligned_legs(
    legs: FloatArray, spring_rows: tuple[tuple[int, ...], ...], springs: FloatArray
) -> FloatArray:
    """The legs' angle changes ``(..., legs)`` (branch references) with each spring's last leg
    moved by the multiple of 2 pi that makes the springs' combination ``S legs`` equal
    ``springs`` ``(..., springs)`` up to less than pi: the combination's branch is then the
    springs'. Each leg may belong to one spring between legs only."""
    legs = np.array(legs, dtype=np.float64)
    if np.any(np.count_nonzero(np.array(spring_rows), axis=0) > 1):
        raise ValueError("springs between legs share a leg: not handled")
    for k, row in enumerate(spring_rows):
        combined = legs @ np.asarray(row, dtype=np.float64)
        turns = np.round((springs[..., k] - combined) / (2 * np.pi))
        last = max(leg for leg, sign in enumerate(row) if sign)
        legs[..., last] += row[last] * 2 * np.pi * turns
    return legs


@dataclass(frozen=True)
class Kinematics:
    """What the statics needs of the robot at the poses (generic numbers): the legs' states,
    the maps of Eq. 20 and the spring map that combines the legs' spring angles."""

    states: tuple[LegState, ...]
    maps: ActuatorMaps
    spring_rows: tuple[tuple[int, ...], ...] | None = None


def model_at(xp: Any, robot: Robot, x: Number, y: Number, theta: Number) -> Kinematics:
    """Legs, ``J^-T`` and ``J^-T J_psi^T`` at poses (any evaluator; ``theta`` 0 for a robot
    without orientation)."""
    platform = platform_joints(xp, robot, x, y, theta)
    states = leg_states(xp, robot, platform)
    rows = robot.architecture.spring_maps.get(robot.spring_location)
    return Kinematics(states, actuator_maps(jacobian_rows(states, platform, robot.dof, rows)), rows)


@dataclass(frozen=True)
class EffortTerms:
    """Actuator efforts as affine functions of the assembly angles, per actuator i.

    ``worst_i = -sum_k coefficients[i][k] zeta0_k + offsets[i]``, and under case c
    ``-sum_k coefficients[i][k] zeta0_k + case_offsets[c][i]``; spring torques
    ``tau_k = rates[k] zeta0_k + torque_offsets[k]``.
    """

    coefficients: tuple[tuple[Number, ...], ...]
    offsets: tuple[Number, ...]
    case_offsets: tuple[tuple[Number, ...], ...]
    rates: tuple[Number, ...]
    torque_offsets: tuple[Number, ...]


def effort_terms(
    xp: Any,
    model: Kinematics,
    dpsi: tuple[Number, ...],
    rates: tuple[Number, ...],
    angle_offsets: tuple[Number, ...],
    wrench_set: WrenchSet,
    cases: np.ndarray,
) -> EffortTerms:
    """The affine terms of :class:`EffortTerms` (module docstring).

    ``rates`` are the springs' actual rates ``K'_k`` [N m/rad] and ``angle_offsets`` their
    assembly-angle errors ``da_k`` [rad] (0 for the nominal robot).
    """
    maps = model.maps
    free = tuple(  # torque of spring k at zero assembly angle: K' (da - dpsi)
        rates[k] * (angle_offsets[k] - dpsi[k]) for k in range(len(rates))
    )
    coefficients = []
    offsets = []
    cases_out: list[list[Number]] = [[] for _ in range(len(cases))]
    offset = tuple(float(o) for o in wrench_set.offset)
    has_offset = any(offset)
    for i in range(len(maps.rows)):  # one actuator per leg
        c = maps.springs[i]  # row i of J^-T J_psi^T
        row = maps.rows[i]  # row i of J^-T
        coefficients.append(tuple(c[k] * rates[k] for k in range(len(rates))))
        unit = unit_support(xp, wrench_set, *row)
        share, _, worst = worst_effort(
            c, free, row, unit, float(wrench_set.size), offset, has_offset, None
        )
        offsets.append(worst)
        for index, w in enumerate(cases):  # Eq. 20 under each listed wrench
            along = dot(row, tuple(float(v) for v in w))
            cases_out[index].append(-share - along)
    return EffortTerms(
        coefficients=tuple(coefficients),
        offsets=tuple(offsets),
        case_offsets=tuple(tuple(case) for case in cases_out),
        rates=rates,
        torque_offsets=free,
    )
