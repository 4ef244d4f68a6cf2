"""Workspaces: a disk, rectangle or polygon of positions on a square grid, times
orientations, and its boundary."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from preloadcli.vocabulary import TaskKind

from ..core.grid_poses import GridPoses
from ..errors import SpecError
from ..spec.models import (
    Disk,
    OrientationRange,
    Polygon,
    Rectangle,
    Workspace,
    polygon_area,
)
from ..spec.text import count_text
from .base import GRID_TOLERANCE, FloatArray, Region, TaskPoses
from .paths import circle_path, polyline_path


def points_in_polygon(points: npt.ArrayLike, vertices: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """Which points lie inside a polygon or on its boundary (even-odd rule).

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Positions [m].
    vertices : array_like, shape (P, 2)
        The polygon's vertices in order [m], P >= 3; the last joins the first.

    Returns
    -------
    ndarray of bool, shape (N,)
        True inside, or within ``1e-12`` times the polygon's bounding-box diagonal of an edge.

    Notes
    -----
    A ray cast to +x from each point crosses the edges an odd number of times iff the point is
    inside; the loop is over the edges, vectorised over the points.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3:
        raise ValueError(f"vertices must have shape (P, 2) with P >= 3, got {v.shape}")
    px, py = p[:, 0], p[:, 1]
    tolerance = GRID_TOLERANCE * float(np.hypot(*np.ptp(v, axis=0)))
    inside = np.zeros(p.shape[0], dtype=bool)
    on_edge = np.zeros(p.shape[0], dtype=bool)
    for (x0, y0), (x1, y1) in zip(v, np.roll(v, -1, axis=0), strict=True):
        straddles = (y0 > py) != (y1 > py)
        dy = y1 - y0 if y1 != y0 else 1.0  # horizontal edges never straddle
        x_cross = x0 + (py - y0) * (x1 - x0) / dy
        inside ^= straddles & (px < x_cross)
        ex, ey = x1 - x0, y1 - y0
        length2 = ex * ex + ey * ey
        t = np.clip(((px - x0) * ex + (py - y0) * ey) / length2, 0.0, 1.0) if length2 else 0.0
        on_edge |= np.hypot(px - (x0 + t * ex), py - (y0 + t * ey)) <= tolerance
    return inside | on_edge


def _grid_count(extent: float, resolution: float) -> int:
    """Grid points from 0 to ``extent`` in steps of ``resolution``, the end within tolerance."""
    return math.floor(extent / resolution * (1.0 + GRID_TOLERANCE)) + 1


def check_budget(
    count: float,
    max_poses: int | None,
    hint: str,
    about: bool = False,
    what: str = "poses",
    label: str = "task",
    source: str = "analysis.max_poses",
) -> None:
    """Refuse ``count`` (an estimate when ``about``; may be huge or inf) beyond ``max_poses``.

    ``source`` names where the budget comes from in the message.
    """
    if max_poses is not None and not count <= max_poses:
        number = count_text(count)
        approx = "about " if about and not number.startswith("more") else ""
        raise SpecError(
            f"{label}: {approx}{number} {what} exceeds the pose budget of {max_poses} "
            f"({source}); raise analysis.max_poses or {hint}"
        )


def _grid_estimate(extent_x: float, extent_y: float, resolution: float) -> float:
    """Grid points of a ``extent_x`` by ``extent_y`` box, as a float (inf rather than overflow)."""
    return (extent_x / resolution + 1.0) * (extent_y / resolution + 1.0)


_COARSEN = "coarsen task.workspace.resolution"


IntArray = npt.NDArray[np.int64]


Mask = npt.NDArray[np.bool_]


#: Candidate grid points tested at once (about 50 bytes each of temporaries).
_GRID_BLOCK = 1 << 18


def _tested_runs(
    rows: IntArray,
    first: IntArray,
    last: IntArray,
    inside: Callable[[IntArray, IntArray], Mask],
) -> tuple[IntArray, IntArray, IntArray]:
    """The runs of a region's grid points (:class:`~preloadcli.core.grid_poses.GridPoses`),
    without the bounding box's mesh or the points themselves.

    ``rows[r]``, ``first[r]``, ``last[r]``: spans of columns (inclusive, sorted by row then
    column, disjoint) that hold every grid point of the region; ``inside(columns, rows)``
    decides which are in it (the exact test). Candidates are tested in blocks of
    ``_GRID_BLOCK``; each block's points in it become runs of consecutive columns.
    """
    lengths = np.maximum(last - first + 1, 0)
    ends = np.cumsum(lengths)
    found: list[tuple[IntArray, IntArray, IntArray]] = []
    span = 0
    while span < rows.size:
        stop = int(np.searchsorted(ends, ends[span] - lengths[span] + _GRID_BLOCK, "right"))
        stop = max(stop, span + 1)
        size = lengths[span:stop]
        starts = np.cumsum(size) - size  # each span's first candidate in the block
        column = np.arange(int(size.sum())) - np.repeat(starts - first[span:stop], size)
        row = np.repeat(rows[span:stop], size)
        kept = np.flatnonzero(inside(column, row))
        column, row = column[kept], row[kept]
        fresh = np.ones(kept.size, dtype=bool)  # a run starts at a new row or after a gap
        fresh[1:] = (row[1:] != row[:-1]) | (column[1:] != column[:-1] + 1)
        begin = np.flatnonzero(fresh)
        close = np.append(begin[1:], kept.size) - 1
        found.append((row[begin], column[begin], column[close]))
        span = stop
    if not found:
        empty = np.empty(0, dtype=np.int64)
        return empty, empty, empty
    run_rows, run_first, run_last = (np.concatenate(part) for part in zip(*found, strict=True))
    return run_rows, run_first, run_last


def _polygon_row_spans(
    vertices: FloatArray, x0: float, y0: float, h: float, nx: int, ny: int
) -> tuple[IntArray, IntArray, IntArray]:
    """Per grid row, the spans of columns that can hold points of the polygon as
    :func:`points_in_polygon` decides: between pairs of its edges' crossings (even-odd rule),
    and within the boundary tolerance of an edge, each widened by a column."""
    y = y0 + np.arange(ny) * h
    start, end = vertices, np.roll(vertices, -1, axis=0)
    tolerance = GRID_TOLERANCE * float(np.hypot(*np.ptp(vertices, axis=0)))
    crossings = np.full((ny, start.shape[0]), np.nan)
    low, high = [], []
    for e, ((ax, ay), (bx, by)) in enumerate(zip(start, end, strict=True)):
        straddles = (ay > y) != (by > y)
        dy = by - ay if by != ay else 1.0  # as points_in_polygon
        crossings[straddles, e] = (ax + (y - ay) * (bx - ax) / dy)[straddles]
        # the edge's x over the band |y' - y| <= tolerance (empty where the band misses it)
        band_low = np.maximum(y - tolerance, min(ay, by))
        band_high = np.minimum(y + tolerance, max(ay, by))
        near = band_low <= band_high
        if by != ay:
            xa = ax + (band_low - ay) * (bx - ax) / (by - ay)
            xb = ax + (band_high - ay) * (bx - ax) / (by - ay)
        else:
            xa, xb = np.full(ny, ax), np.full(ny, bx)
        low.append(np.where(near, np.minimum(xa, xb) - tolerance, np.inf))
        high.append(np.where(near, np.maximum(xa, xb) + tolerance, -np.inf))
    crossings.sort(axis=1)  # NaN last; a row crosses the boundary an even number of times
    pairs = crossings.shape[1] // 2
    low.extend(crossings[:, 0 : 2 * pairs : 2].T)
    high.extend(crossings[:, 1 : 2 * pairs : 2].T)
    lows, highs = np.concatenate(low), np.concatenate(high)
    rows = np.tile(np.arange(ny), len(low))
    valid = lows <= highs  # NaN (no such crossing) and empty bands drop out
    rows, lows, highs = rows[valid], lows[valid], highs[valid]
    first = np.clip(np.floor((lows - x0) / h) - 1, 0, nx - 1).astype(np.int64)
    last = np.clip(np.ceil((highs - x0) / h) + 1, 0, nx - 1).astype(np.int64)
    # merge overlapping spans of a row: sort by (row, first), then a running maximum of the
    # ends (keys of different rows are nx + 2 apart, so that rows never merge)
    key = rows * (nx + 2)
    order = np.lexsort((first, rows))
    begin, finish, rows = key[order] + first[order], key[order] + last[order], rows[order]
    reach = np.maximum.accumulate(finish)
    fresh = np.ones(begin.size, dtype=bool)
    fresh[1:] = begin[1:] > reach[:-1] + 1
    groups = np.flatnonzero(fresh)
    closing = np.append(groups[1:], begin.size) - 1
    merged_rows = rows[groups]
    offset = merged_rows * (nx + 2)
    return merged_rows, begin[groups] - offset, reach[closing] - offset


@dataclass(frozen=True)
class _GridBudget:
    """The pose budget a workspace grid is held to, and how its refusals read: what names the
    grid (``label``), what to change (``coarsen``) and where the budget comes from."""

    max_poses: int | None
    coarsen: str
    label: str
    source: str

    def check(self, count: float, about: bool = False, what: str = "poses") -> None:
        """Refuse ``count`` (an estimate when ``about``) beyond the budget: :func:`check_budget`."""
        check_budget(count, self.max_poses, self.coarsen, about, what, self.label, self.source)


@dataclass(frozen=True, eq=False)
class _RegionGrid:
    """A region's grid positions as runs of columns per row (sorted, disjoint; the fields of
    :class:`~preloadcli.core.grid_poses.GridPoses`), the position of column 0 of row 0 and the
    region in words."""

    rows: IntArray
    first: IntArray
    last: IntArray
    origin: tuple[float, float]
    what: str


def _disk_grid(region: Disk, h: float, k: int, budget: _GridBudget) -> _RegionGrid:
    """A disk's grid (its centre a grid point), row by row; the budget checked first from the
    disk's area."""
    cx, cy = region.center
    ratio = region.radius / h  # (ratio * ratio, not ratio**2: inf, never OverflowError)
    budget.check(math.pi * ratio * ratio * k, True)
    n = math.floor(ratio * (1.0 + GRID_TOLERANCE))
    limit = region.radius * (1.0 + GRID_TOLERANCE)
    rows = np.arange(-n, n + 1)
    dy = rows * h
    # per row, the columns |i| <= the disk's half-width / h, and one more each side
    half = np.sqrt(np.maximum(limit * limit - dy * dy, 0.0)) / h
    width = np.minimum(np.floor(half).astype(np.int64) + 1, n)
    runs = _disk_runs(rows, width, h, limit)
    what = f"disk of radius {region.radius:g} m about ({cx:g}, {cy:g}) m"
    return _RegionGrid(*runs, (cx, cy), what)


def _disk_runs(
    rows: IntArray, width: IntArray, h: float, limit: float
) -> tuple[IntArray, IntArray, IntArray]:
    """The runs of the columns ``|i| <= width`` of each row whose offsets ``(i h, row h)``
    are :func:`_within` ``limit``, without testing them one by one.

    ``ox * ox + oy * oy`` grows with ``|i|`` (each rounding is monotonic), so that the columns
    it puts below :func:`_within`'s lower bound are ``|i| <= a`` and those within its band
    ``a < |i| <= b``, ``a`` and ``b`` found by bisection; only the band's (a column or none per
    row) are decided by ``hypot``, as :func:`_within` decides them. Where the squares cannot
    decide (``limit`` beyond ``1e+-145``) every column is tested (:func:`_tested_runs`).
    """

    def inside(column: IntArray, row: IntArray) -> Mask:
        ox = np.multiply(column, h, dtype=np.float64)  # as np.arange(-n, n + 1) * h
        return _within(ox, np.multiply(row, h, dtype=np.float64), limit)

    if not 1e-145 < limit < 1e145:
        return _tested_runs(rows, -width, width, inside)
    oy = np.multiply(rows, h, dtype=np.float64)

    def square(column: IntArray) -> FloatArray:
        ox = np.multiply(column, h, dtype=np.float64)
        return ox * ox + oy * oy  # as _within

    core = _last_column(square, width, (limit * (1.0 - 1e-9)) ** 2)
    band = _last_column(square, width, (limit * (1.0 + 1e-9)) ** 2)
    # the band's columns a + 1 to b (right) and -b to -max(a + 1, 1) (left): tested
    right = np.arange(int((band - core).sum())) + np.repeat(
        core + 1 - (np.cumsum(band - core) - (band - core)), band - core
    )
    row_of = np.repeat(rows, band - core)
    columns = np.concatenate([right, -right[right > 0]])
    band_rows = np.concatenate([row_of, row_of[right > 0]])
    kept = inside(columns, band_rows)
    has_core = core >= 0
    run_rows = np.concatenate([rows[has_core], band_rows[kept]])
    run_first = np.concatenate([-core[has_core], columns[kept]])
    run_last = np.concatenate([core[has_core], columns[kept]])
    order = np.lexsort((run_first, run_rows))
    return run_rows[order], run_first[order], run_last[order]


def _last_column(
    value: Callable[[IntArray], FloatArray], width: IntArray, bound: float
) -> IntArray:
    """Per row, the largest column ``0 <= i <= width`` with ``value(i) <= bound`` (-1 for
    none), by bisection: ``value`` (per row, of a column per row) grows with ``i``."""
    low = np.full(width.shape, -1, dtype=np.int64)  # value(low) <= bound (or low = -1)
    high = width + 1  # value(high) > bound (or high = width + 1)
    while True:
        open_ = high - low > 1
        if not open_.any():
            return low
        middle = (low + high) // 2
        below = value(middle) <= bound
        low = np.where(open_ & below, middle, low)
        high = np.where(open_ & ~below, middle, high)


def _within(ox: FloatArray, oy: FloatArray, limit: float) -> Mask:
    """``np.hypot(ox, oy) <= limit``, with ``hypot`` only where the squares cannot decide it:
    ``ox**2 + oy**2`` is within a few ulp of ``hypot**2``, so a relative margin of 1e-9 on
    either side of ``limit**2`` leaves no point to doubt (where ``limit**2`` would under- or
    overflow, ``hypot`` decides every point)."""
    if not 1e-145 < limit < 1e145:
        return np.hypot(ox, oy) <= limit
    square = ox * ox + oy * oy
    inside = square <= (limit * (1.0 - 1e-9)) ** 2
    near = np.flatnonzero(~inside & (square <= (limit * (1.0 + 1e-9)) ** 2))
    inside[near] = np.hypot(ox[near], oy[near]) <= limit
    return inside


def _rectangle_grid(region: Rectangle, h: float, k: int, budget: _GridBudget) -> _RegionGrid:
    """A rectangle's grid from its lower-left corner, row by row (as ``np.meshgrid``)."""
    (x0, y0), (x1, y1) = region.min, region.max
    estimate = _grid_estimate(x1 - x0, y1 - y0, h) * k
    if not estimate <= 1e18:  # too many to count exactly (or to floor() at all)
        budget.check(estimate, True)
    nx, ny = _grid_count(x1 - x0, h), _grid_count(y1 - y0, h)
    budget.check(nx * ny * k)
    rows = np.arange(ny)  # every row whole: x0 + arange(nx) * h, y0 + arange(ny) * h
    what = f"rectangle [{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] m"
    return _RegionGrid(rows, np.zeros(ny, dtype=np.int64), np.full(ny, nx - 1), (x0, y0), what)


def _polygon_grid(region: Polygon, h: float, k: int, budget: _GridBudget) -> _RegionGrid:
    """A polygon's grid from its bounding box's lower-left corner: each row's spans that can
    hold points of it tested (:func:`_polygon_row_spans`); the budget checked first from its
    area and its bounding box."""
    vertices = np.asarray(region.vertices, dtype=np.float64)
    area = polygon_area(region.vertices)
    area_points = area / h / h  # not area / h**2: h**2 may underflow to 0
    budget.check(area_points * k, True)
    (x0, y0), (x1, y1) = vertices.min(axis=0), vertices.max(axis=0)
    # grid points of the bounding box, of which the rows' spans inside are tested
    box = _grid_estimate(float(x1 - x0), float(y1 - y0), h)
    budget.check(box, True, "grid points in the polygon's bounding box")
    nx, ny = _grid_count(x1 - x0, h), _grid_count(y1 - y0, h)
    rows, first, last = _polygon_row_spans(vertices, x0, y0, h, nx, ny)

    def inside(column: IntArray, row: IntArray) -> Mask:
        x, y = x0 + column * h, y0 + row * h  # as np.meshgrid(x0 + arange(nx) * h, ...)
        return points_in_polygon(np.column_stack((x, y)), vertices)

    runs = _tested_runs(rows, first, last, inside)
    what = f"polygon of {vertices.shape[0]} vertices, area {area:g} m^2"
    return _RegionGrid(*runs, (float(x0), float(y0)), what)


def _region_grid(region: Region, h: float, k: int, budget: _GridBudget) -> _RegionGrid:
    """The grid of a disk, rectangle or polygon (``k`` orientations: for the budget)."""
    if isinstance(region, Disk):
        return _disk_grid(region, h, k, budget)
    if isinstance(region, Rectangle):
        return _rectangle_grid(region, h, k, budget)
    if isinstance(region, Polygon):
        return _polygon_grid(region, h, k, budget)
    raise TypeError(f"region must be a Disk, Rectangle or Polygon, got {type(region)}")


def workspace_grid(
    region: Region,
    resolution: float,
    orientations: npt.ArrayLike,
    max_poses: int | None = None,
    *,
    label: str = "task",
    budget_source: str = "analysis.max_poses",
    coarsen: str = _COARSEN,
    tail: npt.ArrayLike | None = None,
) -> TaskPoses:
    """Grid positions inside a region, times each orientation.

    The grid is square with spacing ``resolution``, aligned so that a disk's centre, or the
    lower-left corner of a rectangle or of a polygon's bounding box, is a grid point. Points on
    the boundary (within a relative ``1e-12``) are inside.

    Parameters
    ----------
    region : Disk, Rectangle or Polygon
        The region of positions (spec models, SI).
    resolution : float
        Grid spacing [m], > 0.
    orientations : array_like, shape (K,)
        Platform orientations [rad].
    max_poses : int, optional
        Pose budget; None for none.
    label, coarsen : str
        How a refusal names the grid ("task") and what to change ("coarsen
        task.workspace.resolution").
    tail : array_like, shape (T, 3), optional
        Poses stored after the grid's in its array (a workspace's boundary): ``with_tail``.

    Returns
    -------
    TaskPoses
        ``kind=TaskKind.workspace``, with ``grid_xy`` (M, 2) and ``orientations`` (K,); the
        poses are orientation-major: all M positions at ``orientations[0]``, then at
        ``orientations[1]``...

    Raises
    ------
    SpecError
        If the poses would exceed ``max_poses`` (checked before the grid is built, from the
        region's area, then exactly).
    """
    stream = workspace_stream(
        region,
        resolution,
        orientations,
        max_poses,
        label=label,
        budget_source=budget_source,
        coarsen=coarsen,
        tail=tail,
    )
    return stream.materialised()


def workspace_stream(
    region: Region,
    resolution: float,
    orientations: npt.ArrayLike,
    max_poses: int | None = None,
    *,
    label: str = "task",
    budget_source: str = "analysis.max_poses",
    coarsen: str = _COARSEN,
    tail: npt.ArrayLike | None = None,
) -> WorkspaceStream:
    """:func:`workspace_grid`'s poses not yet made: the region's grid as runs of columns, of
    which any range of poses is made on demand (same parameters, same checks of the budget)."""
    if not resolution > 0:
        raise ValueError(f"resolution must be > 0, got {resolution!r}")
    thetas = np.atleast_1d(np.asarray(orientations, dtype=np.float64))
    if thetas.ndim != 1 or thetas.size == 0:
        raise ValueError(f"orientations must be a non-empty 1-D array, got shape {thetas.shape}")
    k = thetas.size
    h = resolution
    budget = _GridBudget(max_poses, coarsen, label, budget_source)
    after = np.empty((0, 3)) if tail is None else np.asarray(tail, dtype=np.float64)
    grid = _region_grid(region, h, k, budget)
    poses = GridPoses(
        grid.rows, grid.first, grid.last, grid.origin, h, thetas, after.reshape(-1, 3)
    )
    m = poses.positions
    budget.check(m * k)
    span = (
        f"orientation {thetas[0]:g} rad"
        if k == 1
        else f"{k} orientations from {thetas[0]:g} to {thetas[-1]:g} rad"
    )
    description = f"{grid.what}, grid of {m} positions at {h:g} m spacing, {span}"
    return WorkspaceStream(poses, description, tail is not None)


@dataclass(frozen=True, eq=False)
class WorkspaceStream:
    """A workspace's grid poses, and a tail after them, made on demand (the check kernel's
    chunks, a reported pose) rather than held: what :func:`workspace_grid`'s
    :class:`TaskPoses` holds (:meth:`materialised`), bit for bit.

    Attributes
    ----------
    poses : GridPoses
        The grid's poses (orientation-major), then the tail's.
    description : str
        One line for reports.
    has_tail : bool
        Whether a tail was given (the materialised task's ``with_tail``).
    """

    poses: GridPoses
    description: str
    has_tail: bool = False
    kind: TaskKind = TaskKind.workspace
    closed: bool = False
    times: None = None

    def __len__(self) -> int:
        return self.poses.grid_size

    @property
    def orientations(self) -> FloatArray:
        """The orientations [rad]."""
        return self.poses.orientations

    @property
    def grid_xy(self) -> FloatArray:
        """The grid positions ``(M, 2)`` [m], made now (``16 M`` bytes)."""
        x, y = self.poses.xy(0, self.poses.positions)
        return np.column_stack((x, y))

    def materialised(self) -> TaskPoses:
        """The task as :func:`workspace_grid` returns it: every pose in one array."""
        whole = self.poses.chunk(0, len(self.poses))
        m, size = self.poses.positions, self.poses.grid_size
        return TaskPoses(
            poses=whole[:size],
            kind=TaskKind.workspace,
            closed=False,
            description=self.description,
            grid_xy=whole[:m, :2],  # a view: the positions are stored once
            orientations=self.poses.orientations,
            with_tail=whole if self.has_tail else None,
        )


def workspace_boundary(region: Region, samples: int, orientation: float) -> TaskPoses:
    """The boundary of a region as a closed path.

    Parameters
    ----------
    region : Disk, Rectangle or Polygon
        The region (spec models, SI).
    samples : int
        Number of poses, >= 2 (a polygon's boundary includes every vertex, so it may have more).
    orientation : float
        Platform orientation at every pose [rad].

    Returns
    -------
    TaskPoses
        ``kind=TaskKind.path``, ``closed=True``. A disk's boundary starts at ``(cx + R, cy)`` and
        runs counter-clockwise; a rectangle's starts at ``min`` and runs counter-clockwise; a
        polygon's starts at its first vertex and follows the vertices.
    """
    if isinstance(region, Disk):
        return circle_path(region.center, region.radius, 0.0, "ccw", samples, orientation)
    if isinstance(region, Rectangle):
        (x0, y0), (x1, y1) = region.min, region.max
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        return polyline_path(corners, True, samples, orientation)
    if isinstance(region, Polygon):
        return polyline_path(region.vertices, True, samples, orientation)
    raise TypeError(f"region must be a Disk, Rectangle or Polygon, got {type(region)}")


def workspace_orientations(workspace: Workspace) -> FloatArray:
    """The orientations of a workspace [rad]: one, or ``linspace(min, max, samples)``."""
    orientation = workspace.orientation
    if isinstance(orientation, OrientationRange):
        return np.linspace(orientation.min, orientation.max, orientation.samples)
    return np.array([orientation])
