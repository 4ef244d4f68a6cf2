"""Paths of the platform centre: circle, segment, polyline and spiral."""

from __future__ import annotations

from typing import Literal

import numpy as np
import numpy.typing as npt

from preloadcli.vocabulary import TaskKind

from .base import FloatArray, TaskPoses, as_point, check_samples, direction_sign, with_orientation


def circle_path(
    center: npt.ArrayLike,
    radius: float,
    start_angle: float,
    direction: Literal["ccw", "cw"],
    samples: int,
    orientation: float,
) -> TaskPoses:
    """Poses evenly spaced on a full circle (a closed path; the first pose is not repeated).

    Parameters
    ----------
    center : array_like, shape (2,)
        Centre [m].
    radius : float
        Radius [m], > 0.
    start_angle : float
        Polar angle of the first pose about the centre, from the base x axis [rad].
    direction : {"ccw", "cw"}
        Counter-clockwise or clockwise.
    samples : int
        Number of poses, >= 2; pose ``k`` is at polar angle
        ``start_angle + sign * 2 pi k / samples``, ``sign = +1`` for ccw.
    orientation : float
        Platform orientation at every pose [rad].

    Returns
    -------
    TaskPoses
        ``samples`` poses, ``kind=TaskKind.path``, ``closed=True``.
    """
    c = as_point(center, "center")
    check_samples(samples, 2)
    if not radius > 0:
        raise ValueError(f"radius must be > 0, got {radius!r}")
    phi = start_angle + direction_sign(direction) * 2.0 * np.pi * np.arange(samples) / samples
    xy = c + radius * np.column_stack((np.cos(phi), np.sin(phi)))
    return TaskPoses(
        poses=with_orientation(xy, orientation),
        kind=TaskKind.path,
        closed=True,
        description=(
            f"circle of radius {radius:g} m about ({c[0]:g}, {c[1]:g}) m from {start_angle:g} rad "
            f"{direction}, {samples} poses at orientation {orientation:g} rad"
        ),
    )


def segment_path(
    start: npt.ArrayLike, end: npt.ArrayLike, samples: int, orientation: float
) -> TaskPoses:
    """Poses evenly spaced on a straight segment, both ends included.

    Parameters
    ----------
    start, end : array_like, shape (2,)
        First and last position [m].
    samples : int
        Number of poses, >= 2.
    orientation : float
        Platform orientation at every pose [rad].

    Returns
    -------
    TaskPoses
        ``samples`` poses from ``start`` to ``end``, ``kind=TaskKind.path``, ``closed=False``.
    """
    a, b = as_point(start, "start"), as_point(end, "end")
    check_samples(samples, 2)
    t = np.linspace(0.0, 1.0, samples)
    xy = a + t[:, None] * (b - a)
    xy[-1] = b  # exactly
    return TaskPoses(
        poses=with_orientation(xy, orientation),
        kind=TaskKind.path,
        closed=False,
        description=(
            f"segment from ({a[0]:g}, {a[1]:g}) m to ({b[0]:g}, {b[1]:g}) m, {samples} poses "
            f"at orientation {orientation:g} rad"
        ),
    )


def _allocate_intervals(lengths: FloatArray, total: int) -> npt.NDArray[np.int64]:
    """Intervals per segment, >= 1 each, proportional to length, summing to ``total`` if possible.

    Largest-remainder rounding of ``lengths / sum(lengths) * total``; when ``total`` is less than
    the number of segments every segment gets one interval (the sum is then the segment count).
    """
    share = lengths / lengths.sum() * total
    counts = np.maximum(1, np.floor(share)).astype(np.int64)
    short = total - int(counts.sum())
    if short > 0:  # give the missing intervals to the largest remainders
        counts[np.argsort(counts - share, kind="stable")[:short]] += 1
    while short < 0:  # min-1 clamping overshot: take from the most over-served segments
        over = np.where(counts > 1, counts - share, -np.inf)
        if not np.isfinite(over.max()):
            break
        counts[int(np.argmax(over))] -= 1
        short += 1
    return counts


def polyline_path(
    waypoints: npt.ArrayLike, closed: bool, samples: int, orientation: float
) -> TaskPoses:
    """Poses spread evenly by arc length along straight segments through waypoints.

    Every waypoint is one of the poses, exactly. Each segment gets a number of equal steps
    proportional to its length (at least one; largest-remainder rounding), so the spacing is
    as even as including every waypoint allows.

    Parameters
    ----------
    waypoints : array_like, shape (P, 2)
        At least two positions [m]; consecutive ones distinct. A closed polyline must not
        repeat its first waypoint at the end.
    closed : bool
        Whether the path returns from the last waypoint to the first.
    samples : int
        Number of poses wanted, >= 2. The count is exactly ``samples`` when ``samples >= P``;
        otherwise it is ``P``, the least that includes every waypoint.
    orientation : float
        Platform orientation at every pose [rad].

    Returns
    -------
    TaskPoses
        ``kind=TaskKind.path``; for a closed polyline the first pose is not repeated at the end.
    """
    points = np.asarray(waypoints, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 2:
        raise ValueError(f"waypoints must have shape (P, 2) with P >= 2, got {points.shape}")
    check_samples(samples, 2)
    ends = np.roll(points, -1, axis=0) if closed else points[1:]
    starts = points if closed else points[:-1]
    lengths = np.hypot(*(ends - starts).T)
    if not np.all(lengths > 0):
        raise ValueError("consecutive waypoints must be distinct")
    counts = _allocate_intervals(lengths, samples if closed else samples - 1)
    segment = np.repeat(np.arange(lengths.size), counts)
    step = np.arange(segment.size) - np.repeat(np.cumsum(counts) - counts, counts)
    t = step / counts[segment]
    xy = starts[segment] + t[:, None] * (ends - starts)[segment]
    if not closed:
        xy = np.vstack((xy, points[-1]))
    return TaskPoses(
        poses=with_orientation(xy, orientation),
        kind=TaskKind.path,
        closed=closed,
        description=(
            f"{'closed ' if closed else ''}polyline through {points.shape[0]} waypoints, "
            f"length {lengths.sum():g} m, {xy.shape[0]} poses at orientation {orientation:g} rad"
        ),
    )


def spiral_path(
    center: npt.ArrayLike,
    radius: float,
    turns: float,
    start_angle: float,
    direction: Literal["ccw", "cw"],
    samples: int,
    orientation: float,
) -> TaskPoses:
    """Poses on an Archimedean spiral from the edge to the centre (Sec. 7.2.2 of the paper).

    ``r(t) = radius (1 - t)``, polar angle ``start_angle + sign 2 pi turns t``, for ``t`` evenly
    spaced in [0, 1], both ends included: the first pose is on the circle of ``radius``, the
    last at the centre.

    Parameters
    ----------
    center : array_like, shape (2,)
        Centre [m].
    radius : float
        Outer radius [m], > 0.
    turns : float
        Number of turns, > 0.
    start_angle : float
        Polar angle of the first pose [rad].
    direction : {"ccw", "cw"}
        Counter-clockwise or clockwise.
    samples : int
        Number of poses, >= 2.
    orientation : float
        Platform orientation at every pose [rad].

    Returns
    -------
    TaskPoses
        ``samples`` poses, ``kind=TaskKind.path``, ``closed=False``.
    """
    c = as_point(center, "center")
    check_samples(samples, 2)
    if not radius > 0 or not turns > 0:
        raise ValueError(f"radius and turns must be > 0, got {radius!r} and {turns!r}")
    t = np.linspace(0.0, 1.0, samples)
    r = radius * (1.0 - t)
    phi = start_angle + direction_sign(direction) * 2.0 * np.pi * turns * t
    xy = c + r[:, None] * np.column_stack((np.cos(phi), np.sin(phi)))
    xy[-1] = c  # exactly
    return TaskPoses(
        poses=with_orientation(xy, orientation),
        kind=TaskKind.path,
        closed=False,
        description=(
            f"spiral of {turns:g} turns from radius {radius:g} m to the centre "
            f"({c[0]:g}, {c[1]:g}) m, {direction}, {samples} poses at orientation "
            f"{orientation:g} rad"
        ),
    )
