"""A workspace's grid poses made chunk by chunk: the kernel's stream, and the materialised grid.

A grid is stored as runs of consecutive grid columns (one row each), the positions of its
region in row-major order, and the poses are every position at each orientation in turn
(orientation-major), then a tail of poses (a workspace's boundary). Any range of poses is made
from the runs by the grid's one formula, ``x = x0 + column * h`` and ``y = y0 + row * h``, so
that a chunk holds the very floats the whole array would: the check kernel consumes the grid
chunk by chunk without the ``(N, 3)`` array, and a pose found there (the argmin of a force) is
made again, bit for bit, by its index.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from preloadcli.core.robot import FloatArray

__all__ = ["GRID_BLOCK", "GridPoses", "PoseSource"]

IntArray = npt.NDArray[np.int64]

#: Positions made at once when a grid is materialised (about 40 bytes of temporaries each).
GRID_BLOCK = 1 << 18


@dataclass(frozen=True, eq=False)
class GridPoses:
    """The poses of a grid over a region at each orientation, and a tail, made on demand.

    Attributes
    ----------
    rows, first, last : ndarray of int64, shape (R,)
        The runs of the region's grid points: run ``r`` holds the columns ``first[r]`` to
        ``last[r]`` (inclusive) of row ``rows[r]``; sorted by row, then column, disjoint.
    origin : tuple of float
        ``(x0, y0)`` [m]: the position of column 0 of row 0.
    spacing : float
        The grid's spacing ``h`` [m].
    orientations : ndarray, shape (K,)
        [rad]; poses ``k M`` to ``(k + 1) M - 1`` are the ``M`` positions at orientation ``k``.
    tail : ndarray, shape (T, width)
        Poses after the grid's (a workspace's boundary at each orientation).
    width : int
        Entries of a pose: 3 ``[x, y, theta]``, or 2 ``[x, y]`` (a robot without orientation).
    """

    rows: IntArray
    first: IntArray
    last: IntArray
    origin: tuple[float, float]
    spacing: float
    orientations: FloatArray
    tail: FloatArray
    width: int = 3
    ends: IntArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        lengths = np.maximum(self.last - self.first + 1, 0)
        object.__setattr__(self, "ends", np.cumsum(lengths, dtype=np.int64))
        if self.tail.ndim != 2 or self.tail.shape[1] != self.width:
            raise ValueError(f"tail must have shape (T, {self.width}), got {self.tail.shape}")

    @property
    def positions(self) -> int:
        """``M``, the grid's positions."""
        return int(self.ends[-1]) if self.ends.size else 0

    @property
    def grid_size(self) -> int:
        """The grid's poses, ``M K`` (the tail's follow them)."""
        return self.positions * int(self.orientations.size)

    def __len__(self) -> int:
        return self.grid_size + int(self.tail.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        """The shape of the whole array of poses, ``(M K + T, width)``."""
        return (len(self), self.width)

    @property
    def ndim(self) -> int:
        """2, as the array's."""
        return 2

    def xy(self, start: int, stop: int) -> tuple[FloatArray, FloatArray]:
        """The positions ``start`` to ``stop - 1`` of the grid's ``M`` [m]."""
        out = np.empty((2, max(stop - start, 0)))
        self._positions(out[0], out[1], start, stop)
        return out[0], out[1]

    def _positions(self, x: FloatArray, y: FloatArray, start: int, stop: int) -> None:
        """Positions ``start`` to ``stop - 1`` written into ``x`` and ``y`` (any strides)."""
        if stop <= start:
            return
        ends = self.ends
        low = int(np.searchsorted(ends, start, "right"))
        high = int(np.searchsorted(ends, stop - 1, "right")) + 1
        begins = ends[low:high] - (self.last[low:high] - self.first[low:high] + 1)
        offset = np.maximum(begins, start)  # each run's first position in the range
        size = np.minimum(ends[low:high], stop) - offset
        column_start = self.first[low:high] + (offset - begins)
        starts = np.cumsum(size) - size
        column = np.arange(stop - start) - np.repeat(starts - column_start, size)
        x0, y0 = self.origin
        # x0 + column * h, y0 + row * h: the product rounded, then the sum (as the whole grid)
        np.multiply(column, self.spacing, out=x, dtype=np.float64)
        np.add(x, x0, out=x)
        np.multiply(np.repeat(self.rows[low:high], size), self.spacing, out=y, dtype=np.float64)
        np.add(y, y0, out=y)

    def fill(self, out: FloatArray, start: int, stop: int) -> None:
        """Write poses ``start`` to ``stop - 1`` into ``out`` ``(stop - start, width)``, in
        blocks of :data:`GRID_BLOCK` positions."""
        m, grid = self.positions, self.grid_size
        at = start
        while at < min(stop, grid):
            k = at // m
            begin = at - k * m
            end = min(m, begin + GRID_BLOCK, stop - k * m)
            rows = slice(at - start, at - start + end - begin)
            self._positions(out[rows, 0], out[rows, 1], begin, end)
            if self.width > 2:
                out[rows, 2] = self.orientations[k]
            at += end - begin
        if stop > grid:
            out[max(grid, start) - start :] = self.tail[max(start - grid, 0) : stop - grid]

    def chunk(self, start: int, stop: int) -> FloatArray:
        """Poses ``start`` to ``stop - 1``, ``(stop - start, width)``, as the whole array holds
        them (bit for bit)."""
        start, stop = max(start, 0), min(stop, len(self))
        out = np.empty((max(stop - start, 0), self.width))
        self.fill(out, start, stop)
        return out

    def take(self, indices: npt.ArrayLike) -> FloatArray:
        """The poses at ``indices`` (negative from the end), ``indices.shape + (width,)``."""
        index = np.asarray(indices)
        if index.dtype.kind not in "iu":  # a boolean mask would be read as indices 0 and 1
            raise IndexError(f"GridPoses takes integer indices, not {index.dtype} ones")
        index = index.astype(np.int64)
        count = len(self)
        flat = np.where(index < 0, index + count, index).reshape(-1)
        if flat.size and not (0 <= flat.min() and flat.max() < count):
            raise IndexError(f"pose index out of range for {count} poses")
        out = np.empty((flat.size, self.width))
        grid, m = self.grid_size, max(self.positions, 1)
        on_grid = flat < grid
        k, position = np.divmod(flat[on_grid], m)
        run = np.searchsorted(self.ends, position, "right")
        begins = self.ends[run] - (self.last[run] - self.first[run] + 1)
        column = self.first[run] + (position - begins)
        x0, y0 = self.origin
        # x0 + column * h, y0 + row * h: the product rounded, then the sum (as _positions)
        out[on_grid, 0] = np.multiply(column, self.spacing, dtype=np.float64) + x0
        out[on_grid, 1] = np.multiply(self.rows[run], self.spacing, dtype=np.float64) + y0
        if self.width > 2:
            out[on_grid, 2] = self.orientations[k]
        out[~on_grid] = self.tail[flat[~on_grid] - grid]
        return out.reshape(index.shape + (self.width,))

    def __getitem__(self, key: Any) -> FloatArray:
        """``poses[key]`` of the whole array for an index, an integer array, or a slice of
        step 1, optionally with a column index: ``poses[:m, :2]``."""
        rest: Any = ()
        if isinstance(key, tuple):
            key, rest = key[0], key[1:]
        if isinstance(key, slice):
            start, stop, step = key.indices(len(self))
            if step != 1:
                raise IndexError("GridPoses takes slices of step 1")
            rows = self.chunk(start, max(start, stop))
        else:
            rows = self.take(key)
        return rows[(slice(None), *rest)] if rest else rows

    def __array__(self, dtype: Any = None, copy: Any = None) -> FloatArray:
        """The whole array ``(M K + T, width)`` (it costs ``24 (M K + T)`` bytes)."""
        whole = self.chunk(0, len(self))
        return whole if dtype is None else whole.astype(dtype)


#: Poses as the check takes them: an array ``(N, n)``, or a workspace grid made on demand.
PoseSource = FloatArray | GridPoses


def fill_poses(
    out: FloatArray,
    grid: tuple[IntArray, IntArray, IntArray, IntArray],
    origin: tuple[float, float, float],
    orientations: FloatArray,
    tail: FloatArray,
    start: int,
) -> None:
    """:meth:`GridPoses.fill` one pose at a time, for the compiled kernel (compiled without
    fast-math: ``x0 + column * h`` rounded as numpy rounds it, the product then the sum):
    poses ``start`` to ``start + len(out) - 1`` into ``out``; ``grid`` is the runs' ``rows``,
    ``first``, ``last`` and ``ends``, ``origin`` ``(x0, y0, h)``."""
    rows, first, last, ends = grid
    x0, y0, h = origin
    width = out.shape[1]
    m = ends[-1] if ends.shape[0] else 0
    size = m * orientations.shape[0]
    stop = start + out.shape[0]
    k = start
    while k < min(stop, size):
        turn = k // m
        p = k - turn * m  # the position
        low, high = 0, ends.shape[0]  # its run: the first whose end is beyond it
        while low < high:
            middle = (low + high) // 2
            if ends[middle] > p:
                high = middle
            else:
                low = middle + 1
        r = low
        block_end = min(stop, (turn + 1) * m)
        while k < block_end:
            column = first[r] + (p - (ends[r] - (last[r] - first[r] + 1)))
            y = y0 + rows[r] * h
            run_stop = min(block_end, k + (ends[r] - p))
            while k < run_stop:
                out[k - start, 0] = x0 + column * h
                out[k - start, 1] = y
                if width > 2:
                    out[k - start, 2] = orientations[turn]
                k += 1
                column += 1
            p = ends[r]
            r += 1
    for k in range(max(start, size), stop):
        for j in range(width):
            out[k - start, j] = tail[k - size, j]
