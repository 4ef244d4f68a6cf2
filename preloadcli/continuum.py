"""A task as a continuum: pieces of unit boxes mapped onto poses, for the certifier.

The sampled commands see a task at its samples (:mod:`preloadcli.tasks`); the certifier proves a
verdict over every pose of it. Here a task is cut into **pieces**, each a map from the unit box
``[0, 1]^d`` of its parameters onto poses ``(x, y, theta)``, written once in the array-API style
(``xp``), so that it evaluates on floats, intervals and dual numbers alike:

- a path: one piece per interval between consecutive samples (so the samples are the pieces'
  ends and nothing between them is skipped): a straight ``line`` (segment, polyline, CSV rows,
  with ``theta`` interpolated linearly between CSV rows), an ``arc`` of the circle, a stretch of
  the ``spiral``, or for a timed CSV path (a ``t`` column) a ``cubic``: the cubic spline
  through its rows in time (:func:`timed_spline`), which the robot follows; ``d = 1``;
- a workspace: its region as ``polar`` (a disk, by radius and polar angle), ``rectangle`` or
  ``triangle`` pieces (a polygon, triangulated by ear clipping, or by trapezoids of its even-odd
  region where it is self-intersecting, each triangle covered exactly by
  the collapsed square ``v0 + u (v1 - v0) + u w (v2 - v1)``), times the orientation range as a
  third parameter (``d = 3``) or one orientation (``d = 2``).

Each piece's parameters map affinely onto its region, so that every point of the task is the
image of some point of some piece's unit box, and only such points are.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from preloadcli import tasks
from preloadcli.core.architecture import planar_poses
from preloadcli.core.pieces import CUBIC_DURATION, DIMENSIONS, Pieces, pose
from preloadcli.core.polygon import even_odd_triangles, is_simple
from preloadcli.core.robot import FloatArray
from preloadcli.spec import Disk, OrientationRange, Polygon, Rectangle, Task

__all__ = [
    "CUBIC_DURATION",
    "DIMENSIONS",
    "Pieces",
    "continuum",
    "cubic_table",
    "piece_starts",
    "pose",
    "timed_spline",
    "triangulate",
]


def continuum(task: Task, sampled: tasks.TaskPoses) -> list[Pieces]:
    """The task's pieces (module docstring), consistent with its samples ``sampled`` (poses
    ``[x, y, theta]``, or ``[x, y]`` of a robot without orientation).

    Raises
    ------
    ValueError
        The task has no continuum here (it should not happen for a validated spec).
    """
    if task.workspace is not None:
        return _workspace(task)
    path = task.path
    assert path is not None
    poses = planar_poses(np.asarray(sampled.poses))  # a point's poses: theta 0
    n = len(poses)
    if path.circle is not None:  # the whole circle, one box per step between samples
        c = path.circle
        turn = (1.0 if c.direction == "ccw" else -1.0) * 2.0 * math.pi
        table = np.array([[*c.center, c.radius, c.start_angle, turn, path.orientation]])
        return [Pieces("arc", table, (path.orientation,) * 2, (_boxes_for(n),))]
    if path.spiral is not None:
        s = path.spiral
        turn = (1.0 if s.direction == "ccw" else -1.0) * 2.0 * math.pi * s.turns
        table = np.array([[*s.center, s.radius, -s.radius, s.start_angle, turn, path.orientation]])
        return [Pieces("spiral", table, (path.orientation,) * 2, (_boxes_for(n - 1),))]
    if path.segment is not None:
        start, end = poses[0], poses[-1]
        table = np.hstack([start, end])[None, :]
        return [Pieces("line", table, (float(start[2]),) * 2, (_boxes_for(n - 1),))]
    if sampled.times is not None:  # a timed CSV path: the spline the robot follows
        return [Pieces("cubic", cubic_table(sampled.times, poses), (0.0, 0.0), (1,))]
    # polyline and CSV rows: straight pieces between consecutive samples
    ends = np.roll(poses, -1, axis=0) if sampled.closed else poses[1:]
    starts = poses if sampled.closed else poses[:-1]
    table = np.hstack([starts, ends])
    theta = float(poses[0, 2])
    return [Pieces("line", table, (theta, theta), (1,))]


def timed_spline(times: FloatArray, poses: FloatArray) -> Any:
    """The cubic spline of a timed path through its poses at their instants (scipy's
    ``CubicSpline``, not-a-knot ends): the motion the robot follows, twice continuously
    differentiable, so that its velocities and accelerations exist everywhere."""
    from scipy.interpolate import CubicSpline

    return CubicSpline(np.asarray(times, np.float64), np.asarray(poses, np.float64), axis=0)


def cubic_table(times: FloatArray, poses: FloatArray) -> FloatArray:
    """The ``cubic`` pieces' rows of the spline through timed poses (:func:`pose`)."""
    spline = timed_spline(times, poses)
    dt = np.diff(np.asarray(times, np.float64))
    c = spline.c  # (4, N - 1, 3): c[0] tau^3 + c[1] tau^2 + c[2] tau + c[3], tau = u dt
    table = np.empty((len(dt), 13))
    for k in range(3):
        table[:, 4 * k] = c[3, :, k]
        table[:, 4 * k + 1] = c[2, :, k] * dt
        table[:, 4 * k + 2] = c[1, :, k] * dt**2
        table[:, 4 * k + 3] = c[0, :, k] * dt**3
    table[:, CUBIC_DURATION] = dt
    return table


#: Most initial boxes along one piece of a path (more samples share boxes).
MAX_INITIAL_BOXES = 4096


def _boxes_for(steps: int) -> int:
    """Initial boxes of a piece with ``steps`` sample intervals: one each, at most the cap."""
    return max(1, min(steps, MAX_INITIAL_BOXES))


def piece_starts(pieces: Pieces, sampled: tasks.TaskPoses) -> np.ndarray:
    """Which sample each piece starts at (for the sampled branch of its spring angles)."""
    if len(pieces.table) == 1:
        return np.zeros(1, dtype=np.int64)
    return np.arange(len(pieces.table))


#: Most initial boxes of a workspace (a finer grid shares them; the branch and bound refines).
MAX_WORKSPACE_BOXES = 4096


def _workspace(task: Task) -> list[Pieces]:
    workspace = task.workspace
    assert workspace is not None
    orientation = workspace.orientation
    if isinstance(orientation, OrientationRange):
        span = (orientation.min, orientation.max)
        angle_splits = max(1, orientation.samples - 1)
    else:
        span = (orientation, orientation)
        angle_splits = 1
    h = workspace.resolution
    region = workspace.region
    splits: tuple[int, ...]
    if isinstance(region, Disk):
        radius = region.radius
        splits = (max(1, math.ceil(radius / h)), max(4, math.ceil(2 * math.pi * radius / h)))
        table = np.array([[region.center[0], region.center[1], radius]])
        kind = "polar"
    elif isinstance(region, Rectangle):
        (x0, y0), (x1, y1) = region.min, region.max
        splits = (max(1, math.ceil((x1 - x0) / h)), max(1, math.ceil((y1 - y0) / h)))
        table = np.array([[x0, y0, x1, y1]])
        kind = "rectangle"
    else:
        assert isinstance(region, Polygon)
        triangles = triangulate(np.asarray(region.vertices, dtype=np.float64))
        size = float(np.max(np.ptp(triangles.reshape(-1, 2), axis=0)))
        count = max(1, math.ceil(size / h))
        splits = (count, count)
        table = triangles.reshape(-1, 6)
        kind = "triangle"
    if span[0] != span[1]:
        splits = splits + (angle_splits,)
    total = len(table) * math.prod(splits)
    if total > MAX_WORKSPACE_BOXES:  # coarser, keeping the proportions
        factor = (MAX_WORKSPACE_BOXES / total) ** (1.0 / len(splits))
        splits = tuple(max(1, math.floor(n * factor)) for n in splits)
    return [Pieces(kind, table, span, splits)]


def triangulate(vertices: FloatArray) -> FloatArray:
    """Triangles ``(T, 3, 2)`` covering a polygon exactly: a simple one by ear clipping (``P - 2``
    triangles), a self-intersecting one's even-odd region by trapezoids
    (:func:`~preloadcli.core.polygon.even_odd_triangles`).

    The polygon's vertices ``(P, 2)`` are in order along its boundary (either orientation).
    """
    if not is_simple(vertices):
        return even_odd_triangles(vertices)
    points = [tuple(v) for v in np.asarray(vertices, dtype=np.float64)]
    if _area(points) < 0:
        points.reverse()
    triangles = []
    remaining = list(range(len(points)))
    guard = 0
    while len(remaining) > 3 and guard < 10 * len(points) ** 2:
        guard += 1
        for k in range(len(remaining)):
            i, j, m = remaining[k - 1], remaining[k], remaining[(k + 1) % len(remaining)]
            a, b, c = points[i], points[j], points[m]
            if _cross(a, b, c) <= 0:
                continue  # a reflex (or flat) corner is no ear
            inside = any(_in_triangle(points[p], a, b, c) for p in remaining if p not in (i, j, m))
            if not inside:
                triangles.append((a, b, c))
                remaining.pop(k)
                break
        else:
            raise ValueError("the polygon could not be triangulated (is it simple?)")
    a, b, c = (points[p] for p in remaining)
    triangles.append((a, b, c))
    return np.asarray(triangles, dtype=np.float64)


def _area(points: list[tuple[float, ...]]) -> float:
    return 0.5 * sum(
        points[i][0] * points[(i + 1) % len(points)][1]
        - points[(i + 1) % len(points)][0] * points[i][1]
        for i in range(len(points))
    )


def _cross(a: tuple[float, ...], b: tuple[float, ...], c: tuple[float, ...]) -> float:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _in_triangle(
    p: tuple[float, ...], a: tuple[float, ...], b: tuple[float, ...], c: tuple[float, ...]
) -> bool:
    return _cross(a, b, p) >= 0 and _cross(b, c, p) >= 0 and _cross(c, a, p) >= 0
