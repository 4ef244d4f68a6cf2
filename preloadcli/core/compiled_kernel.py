"""The check kernel compiled by numba: the same results as :mod:`preloadcli.core.kernel`, two
loops over each chunk's poses.

Where numpy makes about 370 passes over arrays per pose, this makes two (see below), each
keeping every intermediate in registers; it releases the GIL, so that a pool of threads runs it
on disjoint groups of chunks, one per core (numba's ``parallel`` loops compile twice as slowly
and wait for idle threads on a loaded machine). It is no third definition of the robots:
:func:`check_chunks` calls the architecture's own leg function (bound to the name ``leg`` when
compiled, :func:`preloadcli.core.compiled.compile_pure`) and the generic functions of
:mod:`preloadcli.core.architecture` (platform joints, Jacobian rows, ``J^-T`` by the adjugate)
and :mod:`preloadcli.core.effort` (the wrench sets' support functions), in the order of
operations of the numpy kernel.

Per chunk of the numpy kernel's size it records the same reductions
(:class:`~preloadcli.core.reductions.ChunkReductions`), so that the scale bounds and the first
invalid poses merge to the same values.

**The same numbers as numpy's, bit for bit.** The body is compiled without fast-math (each
operation numpy's double, in the numpy kernel's order), and the spring angles' ``arctan2``
is numpy's own: numpy computes it with vectorised code of its own on some machines (AVX-512),
which the C library's ``atan2`` differs from by an ulp at some arguments. So each call of the
body runs twice over its poses: first it writes the cross and dot products of the springs with
their home directions (mode :data:`ARGUMENTS`), then numpy takes their ``arctan2`` and folds
it within pi (:func:`preloadcli.core.robot.turns_within_pi`, the numpy kernel's code), and
the body computes the rest from those angles (mode :data:`GIVEN_ANGLES`). A path's angles are
unwrapped between the passes, chunk by chunk as the numpy kernel does (:func:`unwrap_chunks`).
What can still differ: ``sin`` and ``cos`` where the C library's are not numpy's
(:func:`preloadcli.core.compiled_intervals.library_matches`), and a 3-RRR's actuated angle
everywhere (by the compiled :func:`~preloadcli.core.compiled.arctan2`, an ulp from numpy's at
some poses), which only its stroke test reads (a 3-RRR spec has no strokes).

Compiled once per architecture and spring location (a few seconds), then loaded from numba's
on-disk cache (about half a second per process, numba's import included): see
:func:`compiled_pays` for when that pays.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from preloadcli.core import compiled
from preloadcli.core.architecture import (
    Robot,
    dot3,
    inverse_transpose3,
    jacobian_row,
    platform_joint,
)
from preloadcli.core.effort import worst_effort
from preloadcli.core.robot import FloatArray
from preloadcli.core.wrench import (
    SHAPES,
    ball_support,
    box_support,
    ellipsoid_support,
    force_moment_support,
)

#: Poses from which ``backend="auto"`` uses the compiled kernel: the loading (numba's import
#: and the on-disk cache, about 0.5 s) costs what the numpy kernel takes for about this many
#: poses on 2 cores (``benchmarks/run.py``: ``check kernel`` rows). The rule depends on the task
#: alone, never on what the process ran before, so that one spec gives one report whatever the
#: executor (a batch in this process or in workers).
BREAK_EVEN = 2_000_000

#: The wrench set kinds in the order of :func:`support_of`'s index.
KINDS = tuple(SHAPES)
#: :func:`support_of` branches on the index into :data:`KINDS`: the functions in its order.
_BRANCHES = (ball_support, force_moment_support, box_support, ellipsoid_support)
if tuple(SHAPES[kind].support for kind in KINDS) != _BRANCHES:
    raise ImportError("support_of's branches are out of step with the wrench kinds")
#: What :func:`check_chunks` computes: the springs' ``arctan2`` arguments, or everything from
#: given spring angles (module docstring).
ARGUMENTS, GIVEN_ANGLES = 1, 2
#: ``numerator / growth < ratio`` implies ``numerator < ratio * growth * SLACK`` in floating
#: point: the bounds divide only where the quotient may be a new minimum.
SLACK = 1.0 + 2.0**-50


def leg(xp: Any, cx: float, cy: float, *parameters: float) -> tuple[Any, ...]:
    """The architecture's leg function inside :func:`check_chunks`: bound when it is compiled
    (an architecture's ``leg_functions[location]``), never called as it stands."""
    raise NotImplementedError("check_chunks is compiled with an architecture's leg function")


#: The numbers' namespace inside :func:`check_chunks`, bound to
#: :func:`preloadcli.core.compiled.namespace` when compiled.
xp: Any = np


def support_of(
    kind: int, p0: float, p1: float, p2: float, r0: float, r1: float, r2: float
) -> float:
    """The unit support function of wrench set kind ``KINDS[kind]`` (one branch per kind)."""
    if kind == 0:
        return ball_support(xp, p0, p1, p2, r0, r1, r2)
    if kind == 1:
        return force_moment_support(xp, p0, p1, p2, r0, r1, r2)
    if kind == 2:
        return box_support(xp, p0, p1, p2, r0, r1, r2)
    return ellipsoid_support(xp, p0, p1, p2, r0, r1, r2)


def least(low: float, value: float) -> float:
    """``numpy.minimum``: NaN once either is NaN (the numpy kernel's reductions)."""
    if low != low or value >= low:
        return low
    return value


def greatest(high: float, value: float) -> float:
    """``numpy.maximum``: NaN once either is NaN."""
    if high != high or value <= high:
        return high
    return value


def smaller_quotient(quotient: float, numerator: float, growth: float) -> float:
    """``min(quotient, numerator / growth)`` where ``growth > 0``, NaN once a quotient is NaN
    (``ScaleBound.add``'s ``np.min``); divides only where the quotient may be smaller."""
    if not growth > 0.0 or quotient != quotient:
        return quotient
    if numerator != numerator:
        return numerator
    if numerator < quotient * growth * SLACK:
        return min(quotient, numerator / growth)
    return quotient


def bounded(ratio: float, quotient: float) -> float:
    """``ScaleBound.add``'s ``min(ratio, quotient)`` in Python (a NaN quotient is no bound)."""
    return quotient if quotient < ratio else ratio


@compiled.inlined
def spring_arguments(
    relative: FloatArray,
    leg_index: int,
    row: int,
    home: tuple[float, float],
    spring: tuple[float, float],
    turns: int,
    turned: float,
) -> None:
    """Into column ``row`` of ``relative`` (9, m), for leg ``leg_index``: the cross and dot
    products of its spring vector ``spring`` with its home direction ``home = (cos, sin)``
    (rows ``i`` and ``3 + i``), and what its angle change loses to the platform's turn
    (row ``6 + i``: ``theta - theta_home`` where the spring turns with the platform, else
    0.0; ``x - 0.0`` is ``x`` to the bit). ``psi - psi_home`` is the ``arctan2`` of the first
    two minus the third (:func:`preloadcli.core.robot.turns_within_pi`)."""
    (hc, hs), (sx, sy) = home, spring
    relative[leg_index, row] = hc * sy - hs * sx
    relative[3 + leg_index, row] = hc * sx + hs * sy
    relative[6 + leg_index, row] = turned if turns else 0.0


def actuator_force(
    u0: float,
    u1: float,
    u2: float,
    e00: float,
    e01: float,
    e02: float,
    e10: float,
    e11: float,
    e12: float,
    e20: float,
    e21: float,
    e22: float,
    tau0: float,
    tau1: float,
    tau2: float,
    kind: int,
    w0: float,
    w1: float,
    w2: float,
    threshold: float,
    size: float,
    has_offset: bool,
    o0: float,
    o1: float,
    o2: float,
) -> tuple[float, float, float, float]:
    """One actuator's spring share, bound numerator, unit support and worst force (Eq. 20,
    :func:`preloadcli.core.effort.worst_effort`) from its row ``u`` of ``J^-T`` and the rows
    ``e_k`` of ``J_psi`` (the numpy kernel's order of operations)."""
    spring_row = (  # row i of J^-T J_psi^T
        dot3(u0, u1, u2, e00, e01, e02),
        dot3(u0, u1, u2, e10, e11, e12),
        dot3(u0, u1, u2, e20, e21, e22),
    )
    unit = support_of(kind, w0, w1, w2, u0, u1, u2)
    share, numerator, worst = worst_effort(
        spring_row,
        (tau0, tau1, tau2),
        (u0, u1, u2),
        unit,
        size,
        (o0, o1, o2),
        has_offset,
        threshold,
    )
    return share, numerator, unit, worst


def check_chunks(
    poses: FloatArray,
    base: int,
    mode: int,
    relative: FloatArray,
    anchors: tuple[float, float, float, float, float, float],
    p0: tuple[float, ...],
    p1: tuple[float, ...],
    p2: tuple[float, ...],
    constants: FloatArray,
    cases: FloatArray,
    strokes: FloatArray,
    chunk: int,
    first_chunk: int,
    last_chunk: int,
    split: int,
    keep: bool,
    worst: FloatArray,
    case_forces: FloatArray,
    det: FloatArray,
    signs: np.ndarray,
    sign_range: np.ndarray,
    lowest: FloatArray,
    lowest_at: np.ndarray,
    negative: np.ndarray,
    ratio: FloatArray,
    quotients: FloatArray,
    torque_min: FloatArray,
    torque_max: FloatArray,
    firsts: np.ndarray,
    singular_condition: FloatArray,
) -> None:
    """The kernel over chunks ``first_chunk`` to ``last_chunk - 1`` of the N poses (chunk
    ``c``: poses ``c * chunk`` to ``(c + 1) * chunk - 1``) (module docstring), of which
    ``poses`` holds those from pose ``base`` on (``poses[k - base]`` is pose ``k``).

    ``constants``: home spring directions (cos, sin) x 3, ``theta_home``, stiffness x 3,
    preloads x 3, threshold, wrench kind index, support parameters x 3, set size, offset x 3,
    condition limit (23 numbers). ``strokes`` (3, 2): limits per leg (+-inf for none).
    In mode :data:`ARGUMENTS` it writes only the springs' ``arctan2`` arguments into
    ``relative`` (9, rows of ``poses``; :func:`spring_arguments`). In mode
    :data:`GIVEN_ANGLES`, from the spring angle changes ``relative`` (3, rows of ``poses``),
    it writes per pose the sign of ``det J`` into ``signs`` (N, int8; unless it is empty),
    with ``keep`` also ``worst`` (3, N), ``case_forces`` (C, 3, N), ``det`` (N) (else they may
    be empty), per chunk the least and greatest sign into ``sign_range[c]``, and the reductions:
    ``lowest[c, part, row, i]`` / ``lowest_at[c, part, row, i]`` the least force of actuator
    ``i`` and its pose (``np.argmin``'s: the first NaN, else the first least; -1 for none)
    over the chunk's poses before ``split`` (part 0) and from it on (part 1), of the worst
    case (row 0) and each case (row ``1 + case``),
    ``negative[c, j]`` / ``ratio[c, j]`` for the set (j = 0) and each case (j = 1 + case),
    (``quotients`` (chunks, C, 3), all inf, is room for the cases' quotients per actuator),
    ``torque_min/max[c]`` (3), ``firsts[c]`` = first unreachable pose, first pose out of
    stroke per leg (3), first singular pose (-1: none), with that pose's condition number.
    """
    n = base + poses.shape[0]  # this call's last pose + 1 (a grid's rows end there; N)
    # each chunk's forces and det J go to this call's room for one chunk, then are reduced
    # (and with keep copied out)
    room = (np.empty((3, chunk)), np.empty((cases.shape[0], 3, chunk)), np.empty(chunk))
    for c in range(first_chunk, last_chunk):
        start = c * chunk
        stop = min(n, start + chunk)
        reductions = check_chunk(
            poses, base, start, stop, c, mode, relative, anchors, p0, p1, p2, constants, cases,
            strokes, room[0], room[1], room[2], quotients,
        )  # fmt: skip
        if mode == ARGUMENTS:
            continue
        chunk_least(room, start, stop, split, c, signs, sign_range, lowest, lowest_at)
        if keep:
            worst[:, start:stop] = room[0][:, : stop - start]
            case_forces[:, :, start:stop] = room[1][:, :, : stop - start]
            det[start:stop] = room[2][: stop - start]
        chunk_reductions(
            c, reductions, quotients, negative, ratio, torque_min, torque_max, firsts,
            singular_condition,
        )  # fmt: skip


#: What :func:`check_chunk` keeps per actuator over a chunk: the least bound numerators of the
#: set and of the cases, the least quotient of the set, the least and greatest spring torque.
RUNNING = (np.inf, np.inf, np.inf, np.inf, -np.inf)


def check_chunk(
    poses: FloatArray,
    base: int,
    start: int,
    stop: int,
    c: int,
    mode: int,
    relative: FloatArray,
    anchors: tuple[float, float, float, float, float, float],
    p0: tuple[float, ...],
    p1: tuple[float, ...],
    p2: tuple[float, ...],
    constants: FloatArray,
    cases: FloatArray,
    strokes: FloatArray,
    worst: FloatArray,
    case_forces: FloatArray,
    det: FloatArray,
    quotients: FloatArray,
) -> tuple[Any, ...]:
    """Poses ``start`` to ``stop - 1`` (chunk ``c``) of :func:`check_chunks`, their outputs
    from column 0; returns the chunk's reductions: :data:`RUNNING` per actuator, the first
    unreachable pose, out of stroke per leg and singular, that pose's condition number."""
    hc0, hs0, hc1 = triple(constants, 0)  # the home spring directions (cos, sin)
    hs1, hc2, hs2 = triple(constants, 3)
    theta_home, condition_limit = constants[6], constants[22]
    k0, k1, k2 = triple(constants, 7)
    z0, z1, z2 = triple(constants, 10)
    wrench = wrench_constants(constants)
    square_limit = condition_limit * condition_limit * (1.0 - 2.0**-50)
    running0, running1, running2 = RUNNING, RUNNING, RUNNING
    unreachable, out0, out1, out2, singular = -1, -1, -1, -1, -1
    condition_at, last_theta, cos_t, sin_t = np.nan, np.nan, 1.0, 0.0  # the orientation last seen
    for row in range(start - base, stop - base):  # pose k = row + base
        k = row + base
        theta = poses[row, 2]
        if theta != last_theta:  # a workspace's orientation changes rarely
            cos_t, sin_t = xp.cos(theta), xp.sin(theta)
            last_theta = theta
        at = (poses[row, 0], poses[row, 1], cos_t, sin_t, theta - theta_home)
        q0, ok0, s0x, s0y, n0, a00, a01, a02, e00, e01, e02 = leg_row(
            at, anchors[0], anchors[1], p0
        )
        q1, ok1, s1x, s1y, n1, a10, a11, a12, e10, e11, e12 = leg_row(
            at, anchors[2], anchors[3], p1
        )
        q2, ok2, s2x, s2y, n2, a20, a21, a22, e20, e21, e22 = leg_row(
            at, anchors[4], anchors[5], p2
        )
        if mode == ARGUMENTS:
            spring_arguments(relative, 0, row, (hc0, hs0), (s0x, s0y), n0, at[4])
            spring_arguments(relative, 1, row, (hc1, hs1), (s1x, s1y), n1, at[4])
            spring_arguments(relative, 2, row, (hc2, hs2), (s2x, s2y), n2, at[4])
            continue
        r0, r1, r2 = relative[0, row], relative[1, row], relative[2, row]
        if unreachable < 0 and not (ok0 and ok1 and ok2):
            unreachable = k
        out0 = k if out0 < 0 and (q0 < strokes[0, 0] or q0 > strokes[0, 1]) else out0
        out1 = k if out1 < 0 and (q1 < strokes[1, 0] or q1 > strokes[1, 1]) else out1
        out2 = k if out2 < 0 and (q2 < strokes[2, 0] or q2 > strokes[2, 1]) else out2
        t00, t01, t02, t10, t11, t12, t20, t21, t22, det_j, product = inverse_and_condition(
            a00, a01, a02, a10, a11, a12, a20, a21, a22
        )
        det[k - start] = det_j
        # the root only near the limit; '<': a limit whose square overflows still tests inf
        if singular < 0 and not (product < square_limit):
            condition = xp.sqrt(product)
            if not (condition <= condition_limit):
                singular, condition_at = k, condition
        taus = (z0 - k0 * r0, z1 - k1 * r1, z2 - k2 * r2)  # Eq. 21
        e = (e00, e01, e02, e10, e11, e12, e20, e21, e22)
        outputs = (k - start, c, cases, worst, case_forces, quotients)
        running0 = actuator_efforts(running0, 0, t00, t01, t02, e, taus, wrench, outputs)
        running1 = actuator_efforts(running1, 1, t10, t11, t12, e, taus, wrench, outputs)
        running2 = actuator_efforts(running2, 2, t20, t21, t22, e, taus, wrench, outputs)
    firsts = (unreachable, out0, out1, out2, singular)
    return running0, running1, running2, firsts, condition_at


@compiled.inlined
def triple(values: FloatArray, first: int) -> tuple[float, float, float]:
    """``values[first]``, ``values[first + 1]`` and ``values[first + 2]``."""
    return values[first], values[first + 1], values[first + 2]


@compiled.inlined
def wrench_constants(constants: FloatArray) -> tuple[Any, ...]:
    """The wrench set's numbers of :func:`check_chunks`'s ``constants``: its kind's index, its
    support parameters (3), ``threshold``, its size, whether it has an offset, the offset."""
    o0, o1, o2 = triple(constants, 19)
    w0, w1, w2 = triple(constants, 15)
    has_offset = o0 != 0.0 or o1 != 0.0 or o2 != 0.0
    return int(constants[14]), w0, w1, w2, constants[13], constants[18], has_offset, o0, o1, o2


@compiled.inlined
def leg_row(
    at: tuple[float, float, float, float, float],
    anchor_x: float,
    anchor_y: float,
    parameters: tuple[float, ...],
) -> tuple[Any, ...]:
    """One leg at a pose ``at = (x, y, cos theta, sin theta, theta - theta_home)``: its
    actuated coordinate, whether it reaches the pose, its spring's vector and turns (as the
    leg function gives them) and its rows of ``J`` and ``J_psi``."""
    x, y, cos_t, sin_t, _ = at
    cx, cy, mx, my = platform_joint(cos_t, sin_t, x, y, anchor_x, anchor_y)
    q, dqx, dqy, sx, sy, gx, gy, turns, reach, _ = leg(xp, cx, cy, *parameters)
    a0, a1, a2, e0, e1, e2 = jacobian_row(dqx, dqy, gx, gy, turns, mx, my)
    return q, reach >= 0.0, sx, sy, turns, a0, a1, a2, e0, e1, e2


@compiled.inlined
def inverse_and_condition(
    a00: float,
    a01: float,
    a02: float,
    a10: float,
    a11: float,
    a12: float,
    a20: float,
    a21: float,
    a22: float,
) -> tuple[float, ...]:
    """``J^-T`` (nine numbers, row-major), ``det J`` and the Frobenius condition number of
    ``J`` squared, of ``J = [[a00, a01, a02], [a10, a11, a12], [a20, a21, a22]]``."""
    t00, t01, t02, t10, t11, t12, t20, t21, t22, det_j = inverse_transpose3(
        a00, a01, a02, a10, a11, a12, a20, a21, a22
    )
    norm_j = a00 * a00 + a01 * a01 + a02 * a02 + a10 * a10 + a11 * a11
    norm_j = norm_j + a12 * a12 + a20 * a20 + a21 * a21 + a22 * a22
    norm_inv = t00 * t00 + t01 * t01 + t02 * t02 + t10 * t10 + t11 * t11
    norm_inv = norm_inv + t12 * t12 + t20 * t20 + t21 * t21 + t22 * t22
    return t00, t01, t02, t10, t11, t12, t20, t21, t22, det_j, norm_j * norm_inv


@compiled.inlined
def actuator_efforts(
    running: tuple[float, float, float, float, float],
    i: int,
    u0: float,
    u1: float,
    u2: float,
    e: tuple[float, ...],
    taus: tuple[float, float, float],
    wrench: tuple[Any, ...],
    outputs: tuple[Any, ...],
) -> tuple[float, float, float, float, float]:
    """Actuator ``i``'s efforts at a pose from its row ``u`` of ``J^-T``, the rows ``e`` of
    ``J_psi`` (nine numbers) and the spring torques: the worst one and those under the cases
    written into ``outputs = (k, c, cases, worst, case_forces, quotients)`` (``k``: the
    pose's column); returns its ``running`` reductions (:data:`RUNNING`) updated."""
    k, c, cases, worst, case_forces, quotients = outputs
    kind, w0, w1, w2, threshold, size, has_offset, o0, o1, o2 = wrench
    tau0, tau1, tau2 = taus
    share, numerator, unit, force = actuator_force(
        u0, u1, u2, e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8], tau0, tau1, tau2,
        kind, w0, w1, w2, threshold, size, has_offset, o0, o1, o2,
    )  # fmt: skip
    worst[i, k] = force
    free = threshold - share  # the cases' bound numerator
    for index in range(cases.shape[0]):
        along = dot3(u0, u1, u2, cases[index, 0], cases[index, 1], cases[index, 2])
        case_forces[index, i, k] = -(along + share)  # Eq. 20 under it
        quotients[c, index, i] = smaller_quotient(quotients[c, index, i], free, along)
    least_set, least_free, quotient, low, high = running
    tau = taus[i]  # spring i is leg i's
    return (
        least(least_set, numerator),
        least(least_free, free),
        smaller_quotient(quotient, numerator, unit),
        least(low, tau),
        greatest(high, tau),
    )


def chunk_least(
    room: tuple[FloatArray, FloatArray, FloatArray],
    start: int,
    stop: int,
    split: int,
    c: int,
    signs: np.ndarray,
    sign_range: np.ndarray,
    lowest: FloatArray,
    lowest_at: np.ndarray,
) -> None:
    """Chunk ``c``'s signs of ``det J`` and least forces (:func:`check_chunks`) from what
    :func:`check_chunk` wrote into ``room = (worst, case_forces, det)`` (pose ``k`` in column
    ``k - start``): per part (poses before ``split``, from it on), row and actuator."""
    worst, case_forces, det = room
    offset = start
    low, high, keep = 1, -1, signs.shape[0] > 0
    for k in range(start, stop):
        value = det[k - offset]
        sign = 1 if value > 0.0 else (-1 if value < 0.0 else 0)
        low, high = min(low, sign), max(high, sign)
        if keep:
            signs[k] = sign
    sign_range[c, 0], sign_range[c, 1] = low, high
    parts = ((start, min(stop, split)), (max(start, split), stop))
    for part in range(2):
        low, high = parts[part][0] - offset, parts[part][1] - offset
        if high <= low:
            continue
        for i in range(3):
            value, at = first_least(worst[i, low:high])
            lowest[c, part, 0, i], lowest_at[c, part, 0, i] = value, at + low + offset
            for index in range(case_forces.shape[0]):
                value, at = first_least(case_forces[index, i, low:high])
                lowest[c, part, 1 + index, i] = value
                lowest_at[c, part, 1 + index, i] = at + low + offset


def first_least(values: FloatArray) -> tuple[float, int]:
    """``np.min`` and ``np.argmin`` of a non-empty array: the first NaN, else the first
    least value, and where it is."""
    best, at = values[0], 0
    for k in range(1, values.shape[0]):
        value = values[k]
        if value < best or (value != value and best == best):
            best, at = value, k
    return best, at


def chunk_reductions(
    c: int,
    reductions: tuple[Any, ...],
    quotients: FloatArray,
    negative: np.ndarray,
    ratio: FloatArray,
    torque_min: FloatArray,
    torque_max: FloatArray,
    firsts: np.ndarray,
    singular_condition: FloatArray,
) -> None:
    """Chunk ``c``'s row of the reductions from :func:`check_chunk`'s ``reductions``:
    ``ScaleBound.add`` per actuator, negative where the least numerator is (NaN is not), the
    least quotient unless it is NaN."""
    running0, running1, running2, found, condition_at = reductions
    negative[c, 0] = running0[0] < 0.0 or running1[0] < 0.0 or running2[0] < 0.0
    ratio[c, 0] = bounded(bounded(bounded(np.inf, running0[2]), running1[2]), running2[2])
    for index in range(quotients.shape[1]):
        negative[c, 1 + index] = running0[1] < 0.0 or running1[1] < 0.0 or running2[1] < 0.0
        bound = np.inf
        for i in range(3):
            bound = bounded(bound, quotients[c, index, i])
        ratio[c, 1 + index] = bound
    torque_min[c, 0], torque_min[c, 1], torque_min[c, 2] = running0[3], running1[3], running2[3]
    torque_max[c, 0], torque_max[c, 1], torque_max[c, 2] = running0[4], running1[4], running2[4]
    for j in range(5):
        firsts[c, j] = found[j]
    singular_condition[c] = condition_at


def unwrap_chunks(relative: FloatArray, chunk: int) -> None:
    """A path's spring angles (3, N) unwrapped in place as the numpy kernel does: ``np.unwrap``
    chunk by chunk, each chunk continued from the previous one's last unwrapped angle.

    As ``np.unwrap``, a NaN step (an unreachable pose) makes its correction and so every later
    angle of that leg NaN: ``not abs(step) < pi`` is true for NaN where ``>= pi`` is not."""
    n = relative.shape[1]
    for leg_index in range(3):
        previous = relative[leg_index, 0]
        for start in range(0, n, chunk):
            stop = min(n, start + chunk)
            correction = 0.0
            before = previous
            for k in range(start, stop):
                value = relative[leg_index, k]
                step = value - before
                before = value
                wrapped = np.mod(step + np.pi, 2 * np.pi) - np.pi
                if wrapped == -np.pi and step > 0.0:
                    wrapped = np.pi
                if not abs(step) < np.pi:  # np.unwrap's rule, NaN included
                    correction += wrapped - step
                relative[leg_index, k] = value + correction
            previous = relative[leg_index, stop - 1]


_LOADED: dict[tuple[str, str], Any] = {}


def compiled_body(robot: Robot) -> Any:
    """:func:`check_chunks` compiled with the robot's leg function (cached on disk)."""
    arch = robot.architecture
    key = (arch.name, robot.spring_location)
    if key not in _LOADED:
        function = arch.leg_functions[robot.spring_location]
        space = compiled.namespace()
        bindings = {
            "leg": compiled.compile_pure(function),
            "xp": space,
        }
        # one compiled copy per leg function, named after it and after its code's digest
        # (numba's cache checks only this file's time stamp)
        suffix = f"_{function.__module__.rsplit('.', 1)[-1]}_{function.__name__}_"
        suffix += compiled.fingerprint(check_chunks, {"leg": function})
        _LOADED[key] = compiled.compile_pure(check_chunks, bindings, suffix=suffix, cache=True)
    return _LOADED[key]


def compiled_pays(robot: Robot, poses: int) -> bool:
    """Whether the compiled kernel is installed and worth loading for ``poses`` poses (from
    :data:`BREAK_EVEN` on, for any robot).

    Not "always once loaded": where the C library's sin and cos are not numpy's the two
    kernels agree to rounding only (module docstring), and a report must not depend on which
    specs the process checked before it."""
    del robot  # every architecture's kernel costs about the same to load
    return compiled.available() and poses >= BREAK_EVEN


__all__ = ["ARGUMENTS", "BREAK_EVEN", "GIVEN_ANGLES", "compiled_body", "compiled_pays"]
