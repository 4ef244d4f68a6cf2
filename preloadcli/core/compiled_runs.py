"""Running the compiled check kernel over a task: what :func:`check_kernel` calls for the
``[fast]`` extra (:mod:`preloadcli.core.kernel`).

The compiled body (:func:`preloadcli.core.compiled_kernel.check_chunks`) runs over groups of
chunks in a pool of threads (it releases the GIL, as numpy's ``arctan2`` does), a grid's poses
made for each group (:class:`~preloadcli.core.grid_poses.GridPoses`, at most
:data:`STREAMED_CHUNKS` chunks at once). Over each chunk it runs twice: the springs'
``arctan2`` arguments first, numpy's ``arctan2`` of them between, the rest from the angles
after (:mod:`preloadcli.core.compiled_kernel`: the numpy kernel's numbers bit for bit); a
path's angles are unwrapped over the whole path between a first pass over all chunks and the
second. The per-chunk reductions are then merged as the numpy kernel merges its chunks.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from preloadcli.core import compiled
from preloadcli.core.compiled_kernel import (
    ARGUMENTS,
    GIVEN_ANGLES,
    KINDS,
    compiled_body,
    unwrap_chunks,
)
from preloadcli.core.grid_poses import GridPoses, fill_poses
from preloadcli.core.reductions import ChunkReductions, KernelConstants, KernelResult
from preloadcli.core.robot import FloatArray, turns_within_pi
from preloadcli.core.wrench import WrenchSet
from preloadcli.vocabulary import WrenchKind

#: Calls of the compiled body per thread: the chunks are split into ``CALLS_PER_THREAD *
#: threads`` calls run in a pool of threads (the body releases the GIL), progress reported
#: after each. Few large calls are fastest (the two-pass body, 1e7 poses on 2 threads, best of
#: 3, benchmarks/run.py's kernel inputs, 2026-12-24: 0.60 s in 1 call a thread, 0.49 s in 2,
#: 0.50 s in 4, 0.51 s in 10); two per thread leave some room for a thread the machine slows.
CALLS_PER_THREAD = 2
#: Chunks of a grid's poses made at once for a call of the compiled body (6 MB per call of
#: 4 chunks of 65536 poses; ``benchmarks/whole_check.py``).
STREAMED_CHUNKS = 4
#: Chunks the two passes of the body (:data:`ARGUMENTS`, then :data:`GIVEN_ANGLES`) run over
#: at a time (their springs' ``arctan2`` arguments, 72 bytes a pose, kept between them): 1 and
#: 4 cost the same (0.492 and 0.494 s in the measurement above).
PASS_CHUNKS = 1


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
    design's constants gathered in ``design``): the same numbers (module docstring)."""
    robot = design.robot
    cases = np.array(cases, dtype=np.float64, order="C").reshape(-1, 3)
    n = len(poses)
    legs = [tuple(float(v) for v in robot.architecture.leg_parameters(leg)) for leg in robot.legs]
    anchors = tuple(float(v) for leg in robot.legs for v in (leg.anchor_x, leg.anchor_y))
    limits = np.array(
        [(-np.inf, np.inf) if s is None else (float(s[0]), float(s[1])) for s in design.strokes]
    )
    chunks = -(-n // chunk)
    per_call = max(1, -(-chunks // (CALLS_PER_THREAD * max(threads, 1))))
    if isinstance(poses, GridPoses):
        per_call = min(per_call, STREAMED_CHUNKS)
    out = _Outputs.allocated(n, len(cases), chunks, per_pose, per_pose or signs)
    split = n if split is None else split
    common = (anchors, *legs, _packed_constants(design, wrench_set), cases, limits, chunk)
    run = _Run(
        compiled_body(robot), common, (split, per_pose), out, _pose_rows(poses), n, chunk,
        per_call, np.empty((3, n if ordered else 0)), progress,
    )  # fmt: skip
    if ordered and n:
        run.all_calls(threads, 1)
        compiled.compile_cached(unwrap_chunks)(run.unwrapped, chunk)
        run.all_calls(threads, 2)
    else:
        run.all_calls(threads, 0)
    return KernelResult(
        worst_force=out.worst.T if per_pose else None,
        case_forces=np.swapaxes(out.case_forces, 1, 2) if per_pose else None,
        det=out.det if per_pose else None,
        det_sign=out.signs if per_pose or signs else None,
        **_merged(out),
    )


@dataclass
class _Run:
    """The calls of the compiled ``body`` over ``n`` poses in chunks of ``chunk``, ``per_call``
    chunks a call: ``common`` and ``tail`` its arguments before and after the chunk range,
    ``out`` what it writes, ``make`` the poses of a call (:func:`_pose_rows`), ``unwrapped``
    a path's spring angles (3, n) between its two passes."""

    body: Any
    common: tuple[Any, ...]
    tail: tuple[int, bool]
    out: _Outputs
    make: Callable[[int, int], tuple[FloatArray, int]]
    n: int
    chunk: int
    per_call: int
    unwrapped: FloatArray
    progress: Callable[[int, int], None] | None
    lock: threading.Lock = field(default_factory=threading.Lock)
    finished: int = 0

    def all_calls(self, threads: int, path_pass: int) -> None:
        """Every call (of a workspace: ``path_pass`` 0; of a path's pass 1 or 2), in threads."""
        starts = range(0, -(-self.n // self.chunk), self.per_call)
        if threads <= 1 or len(starts) < 2:
            for c0 in starts:
                self.call(c0, path_pass)
            return
        with ThreadPoolExecutor(max_workers=threads) as pool:
            list(pool.map(lambda c0: self.call(c0, path_pass), starts))

    def call(self, c0: int, path_pass: int) -> None:
        """Chunks ``c0`` to ``c0 + per_call - 1``, :data:`PASS_CHUNKS` at a time."""
        chunk, n = self.chunk, self.n
        c1 = min(-(-n // chunk), c0 + self.per_call)
        start, stop = c0 * chunk, min(n, c1 * chunk)
        rows, base = self.make(start, stop)
        for b0 in range(c0, c1, PASS_CHUNKS):
            b1 = min(c1, b0 + PASS_CHUNKS)
            self.passes(rows[b0 * chunk - base : min(n, b1 * chunk) - base], b0, b1, path_pass)
        if self.progress is not None and path_pass != 1:
            with self.lock:
                self.finished += stop - start
                self.progress(self.finished, n)

    def passes(self, rows: FloatArray, b0: int, b1: int, path_pass: int) -> None:
        """Chunks ``b0`` to ``b1 - 1`` (``rows`` their poses): their springs' angles (a path's
        first pass: kept, to be unwrapped), then (a workspace, or a path's second pass) the
        rest from them."""
        start, stop = b0 * self.chunk, min(self.n, b1 * self.chunk)
        if path_pass == 2:
            relative = np.ascontiguousarray(self.unwrapped[:, start:stop])
        else:
            arguments = np.empty((9, stop - start))
            self.body(
                rows, start, ARGUMENTS, arguments, *self.common, b0, b1, *self.tail,
                *self.out.arrays(),
            )  # fmt: skip
            relative = turns_within_pi(spring_angle_changes(arguments))
            if path_pass == 1:
                self.unwrapped[:, start:stop] = relative
                return
        self.body(
            rows, start, GIVEN_ANGLES, relative, *self.common, b0, b1, *self.tail,
            *self.out.arrays(),
        )  # fmt: skip


def spring_angle_changes(arguments: FloatArray) -> FloatArray:
    """``psi - psi_home`` per leg ``(3, m)`` from the springs' ``arctan2`` arguments ``(9, m)``
    (:func:`~preloadcli.core.compiled_kernel.spring_arguments`): numpy's ``arctan2`` of the
    cross and dot products, minus the platform's turn, as the numpy kernel computes them
    (:func:`preloadcli.core.kernel._chunk`)."""
    relative = np.arctan2(arguments[:3], arguments[3:6])
    return np.subtract(relative, arguments[6:], out=relative)


def _pose_rows(poses: FloatArray | GridPoses) -> Callable[[int, int], tuple[FloatArray, int]]:
    """``rows(start, stop)``: poses ``start`` to ``stop - 1`` for the compiled body and the
    index of the first (read-only and contiguous, whatever the caller's poses: one compiled
    signature): a grid's made then, an array's a view of its rows."""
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
    return lambda start, stop: (whole[start:stop], start)


def _packed_constants(design: KernelConstants, wrench_set: WrenchSet) -> FloatArray:
    """The 23 numbers :func:`check_chunks` reads from ``constants`` (its docstring)."""
    return np.array(
        [
            # the numpy kernel's own cos and sin of the home angles (an array's, not a scalar's)
            *(v for pair in zip(design.home_cos, design.home_sin, strict=True) for v in pair),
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


__all__ = ["CALLS_PER_THREAD", "PASS_CHUNKS", "STREAMED_CHUNKS", "compiled_check"]
