"""The check kernel compiled by numba: the same results as :mod:`preloadcli.core.kernel`, one
loop over the poses.

Where numpy makes about 370 passes over arrays per pose, this is one loop that keeps every
intermediate in registers; it releases the GIL, so that a pool of threads runs it on disjoint
groups of chunks, one per core (numba's ``parallel`` loops compile twice as slowly and wait for
idle threads on a loaded machine). It is no third definition of the robots: :func:`check_chunks`
calls the architecture's own leg function (bound to the name ``leg`` when compiled,
:func:`preloadcli.core.compiled.compile_pure`) and the generic functions of
:mod:`preloadcli.core.architecture` (platform joints, Jacobian rows, ``J^-T`` by the adjugate)
and :mod:`preloadcli.core.effort` (the wrench sets' support functions), in the order of
operations of the numpy kernel.

Per chunk of the numpy kernel's size it records the same reductions
(:class:`~preloadcli.core.reductions.ChunkReductions`), so that the scale bounds and the first
invalid poses merge to the same values; a path's spring angles are unwrapped chunk by chunk as
the numpy kernel does (:func:`unwrap_chunks`, a second pass).

The body and the leg functions are compiled with fused multiply-adds and reciprocals
(:data:`preloadcli.core.compiled.FAST_MATH`: about 10 % faster; NaN, infinities and the order
of sums as in numpy), the spring angles' ``arctan2`` with fused multiply-adds only.

Compiled once per architecture and spring location (a few seconds), then loaded from numba's
on-disk cache (about half a second per process, numba's import included): see
:func:`compiled_pays` for when that pays.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, fields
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
from preloadcli.core.grid_poses import GridPoses, fill_poses
from preloadcli.core.reductions import ChunkReductions, KernelConstants, KernelResult, ScaleBound
from preloadcli.core.robot import FloatArray
from preloadcli.core.wrench import (
    SHAPES,
    WrenchSet,
    ball_support,
    box_support,
    ellipsoid_support,
    force_moment_support,
)
from preloadcli.vocabulary import WrenchKind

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
#: What :func:`check_chunks` computes: everything (spring angles folded within pi of the home
#: pose's), the spring angles only, or everything from given (unwrapped) spring angles.
FULL, ANGLES, GIVEN_ANGLES = 0, 1, 2
#: ``numerator / growth < ratio`` implies ``numerator < ratio * growth * SLACK`` in floating
#: point: the bounds divide only where the quotient may be a new minimum.
SLACK = 1.0 + 2.0**-50
#: Calls of the compiled body per thread: the chunks are split into ``CALLS_PER_THREAD *
#: threads`` calls run in a pool of threads (the body releases the GIL), progress reported
#: after each. Few large calls are fastest (1e7 poses on 2 threads, ``benchmarks/run.py
#: --child kernel-numba 10000000 3``: 0.47 s in 4 calls, 0.49 s in 20, 0.63 s in 77); two per
#: thread leave some room for a thread the machine slows down.
CALLS_PER_THREAD = 2
#: Chunks of a grid's poses made at once for a call of the compiled body (6 MB per call of
#: 4 chunks of 65536 poses; ``benchmarks/whole_check.py``).
STREAMED_CHUNKS = 4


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


def spring_turn(
    home_cos: float, home_sin: float, sx: float, sy: float, turns: int, turned: float
) -> float:
    """``psi - psi_home`` of one spring, within pi of 0 (the numpy kernel's rule): one
    ``arctan2`` of the cross and dot products with the home direction, minus ``k turned``."""
    turn = xp.arctan2(home_cos * sy - home_sin * sx, home_cos * sx + home_sin * sy)
    relative = turn - turned if turns else turn
    if relative > np.pi:
        return relative - 2 * np.pi
    if relative <= -np.pi:
        return relative + 2 * np.pi
    return relative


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
    Per pose it writes the sign of ``det J`` into ``signs`` (N, int8; unless it is empty),
    with ``keep`` also ``worst`` (3, N), ``case_forces`` (C, 3, N), ``det`` (N) (else they may
    be empty), per chunk the least and greatest sign into ``sign_range[c]`` and, in
    mode ANGLES, ``relative`` (3, N) (read in mode GIVEN_ANGLES); per chunk c the reductions:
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
        if mode != ANGLES:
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
    given = mode == GIVEN_ANGLES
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
        if given:
            r0, r1, r2 = relative[0, k], relative[1, k], relative[2, k]
        else:
            r0 = spring_turn(hc0, hs0, s0x, s0y, n0, at[4])
            r1 = spring_turn(hc1, hs1, s1x, s1y, n1, at[4])
            r2 = spring_turn(hc2, hs2, s2x, s2y, n2, at[4])
            if mode == ANGLES:
                relative[0, k], relative[1, k], relative[2, k] = r0, r1, r2
                continue
        if unreachable < 0 and not (ok0 and ok1 and ok2):
            unreachable = k
        out0 = k if out0 < 0 and (q0 < strokes[0, 0] or q0 > strokes[0, 1]) else out0
        out1 = k if out1 < 0 and (q1 < strokes[1, 0] or q1 > strokes[1, 1]) else out1
        out2 = k if out2 < 0 and (q2 < strokes[2, 0] or q2 > strokes[2, 1]) else out2
        t00, t01, t02, t10, t11, t12, t20, t21, t22, det_j, product = inverse_and_condition(
            a00, a01, a02, a10, a11, a12, a20, a21, a22
        )
        det[k - start] = det_j
        if singular < 0 and not (product <= square_limit):  # the root only near the limit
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
    chunk by chunk, each chunk continued from the previous one's last unwrapped angle."""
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
                if abs(step) >= np.pi:
                    correction += wrapped - step
                relative[leg_index, k] = value + correction
            previous = relative[leg_index, stop - 1]


_LOADED: dict[tuple[str, str], Any] = {}


def _compiled_body(robot: Robot) -> Any:
    """:func:`check_chunks` compiled with the robot's leg function (cached on disk)."""
    arch = robot.architecture
    key = (arch.name, robot.spring_location)
    if key not in _LOADED:
        function = arch.leg_functions[robot.spring_location]
        space = compiled.namespace()
        bindings = {
            "leg": compiled.compile_pure(function, fastmath=compiled.FAST_MATH),
            "xp": space,
        }
        # one compiled copy per leg function, named after it and after its code's digest
        # (numba's cache checks only this file's time stamp)
        suffix = f"_{function.__module__.rsplit('.', 1)[-1]}_{function.__name__}_"
        suffix += compiled.fingerprint(check_chunks, {"leg": function})
        _LOADED[key] = compiled.compile_pure(
            check_chunks, bindings, suffix=suffix, cache=True, fastmath=compiled.FAST_MATH
        )
    return _LOADED[key]


def compiled_pays(robot: Robot, poses: int) -> bool:
    """Whether the compiled kernel is installed and worth loading for ``poses`` poses (from
    :data:`BREAK_EVEN` on, for any robot).

    Not "always once loaded": the two kernels agree to rounding only, and a report must not
    depend on which specs the process checked before it."""
    del robot  # every architecture's kernel costs about the same to load
    return compiled.available() and poses >= BREAK_EVEN


def compiled_check(
    design: KernelConstants,
    poses: FloatArray | GridPoses,
    wrench_set: WrenchSet,
    cases: FloatArray,
    ordered: bool,
    chunk: int,
    threads: int,
    progress: Callable[[int, int], None] | None = None,
    per_pose: bool = True,
    split: int | None = None,
    signs: bool = False,
) -> KernelResult:
    """:func:`preloadcli.core.kernel.check_kernel` compiled (same parameters, the mounted
    design's constants gathered in ``design``; same results to rounding). A grid's poses
    (:class:`~preloadcli.core.grid_poses.GridPoses`) are made for each call of the body, at
    most :data:`STREAMED_CHUNKS` chunks at once."""
    robot = design.robot
    body = _compiled_body(robot)
    cases = np.array(cases, dtype=np.float64, order="C").reshape(-1, 3)
    n = len(poses)
    legs = [tuple(float(v) for v in robot.architecture.leg_parameters(leg)) for leg in robot.legs]
    anchors = tuple(float(v) for leg in robot.legs for v in (leg.anchor_x, leg.anchor_y))
    constants = _packed_constants(design, wrench_set)
    limits = np.array(
        [(-np.inf, np.inf) if s is None else (float(s[0]), float(s[1])) for s in design.strokes]
    )
    chunks = -(-n // chunk)
    out = _Outputs.allocated(n, len(cases), chunks, per_pose, per_pose or signs)
    split = n if split is None else split
    lock = threading.Lock()
    finished = [0]
    per_call = max(1, -(-chunks // (CALLS_PER_THREAD * max(threads, 1))))
    if isinstance(poses, GridPoses):
        per_call = min(per_call, STREAMED_CHUNKS)
    make = _pose_rows(poses)

    def call(c0: int, mode: int, relative: FloatArray) -> None:
        c1 = min(chunks, c0 + per_call)
        rows, base = make(c0 * chunk, min(n, c1 * chunk))
        body(
            rows, base, mode, relative, anchors, *legs, constants, cases, limits, chunk, c0, c1,
            split, per_pose, *out.arrays(),
        )  # fmt: skip
        if progress is not None and mode != ANGLES:
            with lock:
                finished[0] += min(n, c1 * chunk) - c0 * chunk
                progress(finished[0], n)

    def run(mode: int, relative: FloatArray) -> None:
        starts = range(0, chunks, per_call)  # whole arrays: one compiled signature
        if threads <= 1 or len(starts) < 2:
            for c0 in starts:
                call(c0, mode, relative)
            return
        # the compiled body releases the GIL: calls on disjoint chunks in threads
        with ThreadPoolExecutor(max_workers=threads) as pool:
            list(pool.map(lambda c0: call(c0, mode, relative), starts))

    relative = np.empty((3, n if ordered else 0))
    if ordered and n:
        run(ANGLES, relative)
        compiled.compile_cached(unwrap_chunks)(relative, chunk)
        run(GIVEN_ANGLES, relative)
    else:
        run(FULL, relative)
    return KernelResult(
        worst_force=out.worst.T if per_pose else None,
        case_forces=np.swapaxes(out.case_forces, 1, 2) if per_pose else None,
        det=out.det if per_pose else None,
        det_sign=out.signs if per_pose or signs else None,
        **_merged(out),
    )


def _pose_rows(poses: FloatArray | GridPoses) -> Callable[[int, int], tuple[FloatArray, int]]:
    """``rows(start, stop)``: an array holding poses ``start`` to ``stop - 1`` for the
    compiled body and the index of its first row's pose (read-only and contiguous, whatever
    the caller's poses: one compiled signature): a grid's made then, an array's whole."""
    if isinstance(poses, GridPoses):
        fill = compiled.compile_cached(fill_poses)
        runs = (poses.rows, poses.first, poses.last, poses.ends)
        origin = (float(poses.origin[0]), float(poses.origin[1]), float(poses.spacing))
        turns, tail, width = poses.orientations, poses.tail, poses.width

        def made(start: int, stop: int) -> tuple[FloatArray, int]:
            rows = np.empty((stop - start, width))
            fill(rows, runs, origin, turns, tail, start)  # releases the GIL, as the body
            rows.flags.writeable = False
            return rows, start

        return made
    whole = np.ascontiguousarray(poses, dtype=np.float64).view()
    whole.flags.writeable = False
    return lambda start, stop: (whole, 0)


def _packed_constants(design: KernelConstants, wrench_set: WrenchSet) -> FloatArray:
    """The 23 numbers :func:`check_chunks` reads from ``constants`` (its docstring)."""
    return np.array(
        [
            *(v for angle in design.spring_home for v in (np.cos(angle), np.sin(angle))),
            design.theta_home,
            *design.stiffness,
            *design.preloads,
            design.threshold,
            KINDS.index(WrenchKind(wrench_set.kind)),
            *wrench_set.support_parameters,
            wrench_set.size,
            *np.asarray(wrench_set.offset, dtype=np.float64),
            design.condition_limit,
        ],
        dtype=np.float64,
    )


@dataclass(frozen=True)
class _Outputs:
    """The arrays :func:`check_chunks` writes, in the order of its parameters: per pose
    (``worst``, ``case_forces``, ``det``) and per chunk (the reductions)."""

    worst: FloatArray
    case_forces: FloatArray
    det: FloatArray
    signs: np.ndarray
    sign_range: np.ndarray
    lowest: FloatArray
    lowest_at: np.ndarray
    negative: np.ndarray
    ratio: FloatArray
    quotients: FloatArray
    torque_min: FloatArray
    torque_max: FloatArray
    firsts: np.ndarray
    singular_condition: FloatArray

    @classmethod
    def allocated(
        cls, n: int, count: int, chunks: int, per_pose: bool = True, signs: bool = True
    ) -> _Outputs:
        """Room for ``n`` poses, ``count`` wrench cases and ``chunks`` chunks (the per-pose
        forces and ``det J`` only with ``per_pose``, the signs of ``det J`` with ``signs``)."""
        room = n if per_pose else 0
        return cls(
            worst=np.empty((3, room)),
            case_forces=np.empty((count, 3, room)),
            det=np.empty(room),
            signs=np.empty(n if signs else 0, dtype=np.int8),
            sign_range=np.tile(np.array([1, -1], dtype=np.int8), (chunks, 1)),
            lowest=np.full((chunks, 2, 1 + count, 3), np.inf),
            lowest_at=np.full((chunks, 2, 1 + count, 3), -1, dtype=np.int64),
            negative=np.zeros((chunks, 1 + count), dtype=np.bool_),
            ratio=np.full((chunks, 1 + count), np.inf),
            quotients=np.full((chunks, count, 3), np.inf),
            torque_min=np.full((chunks, 3), np.inf),
            torque_max=np.full((chunks, 3), -np.inf),
            firsts=np.full((chunks, 5), -1, dtype=np.int64),
            singular_condition=np.full(chunks, np.nan),
        )

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The arrays in :func:`check_chunks`'s order (not copies)."""
        return tuple(getattr(self, item.name) for item in fields(self))


def _merged(out: _Outputs) -> dict[str, Any]:
    """The per-chunk reductions merged as the numpy kernel merges its chunks."""
    negative, firsts = out.negative, out.firsts
    states = []
    for c in range(negative.shape[0]):
        state = ChunkReductions(negative.shape[1] - 1)
        for bound, flag, value in zip(
            [state.set_scale, *state.case_scales], negative[c], out.ratio[c], strict=True
        ):
            bound.negative, bound.ratio = bool(flag), float(value)
        state.torque_min, state.torque_max = out.torque_min[c], out.torque_max[c]
        state.first_unreachable = int(firsts[c, 0])
        outside = [int(v) for v in firsts[c, 1:4]]
        for leg_index, first in enumerate(outside):  # the first leg out of stroke in the chunk
            if first >= 0:
                state.first_out_of_stroke = (first, leg_index)
                break
        state.first_singular = int(firsts[c, 4])
        state.first_singular_condition = float(out.singular_condition[c])
        state.least, state.least_at = out.lowest[c], out.lowest_at[c]
        state.sign_range = (int(out.sign_range[c, 0]), int(out.sign_range[c, 1]))
        states.append(state)
    return ChunkReductions.merge(states, negative.shape[1] - 1).result_fields()


__all__ = ["BREAK_EVEN", "ScaleBound", "compiled_check", "compiled_pays"]
