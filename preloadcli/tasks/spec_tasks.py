"""A spec's task as poses: the path or workspace it names, and its home pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..core.polygon import even_odd_triangles, is_simple
from ..spec.models import (
    Disk,
    OrientationRange,
    Polygon,
    Rectangle,
    Task,
    Workspace,
)
from ..spec.models import Path as PathModel
from .base import DEFAULT_MAX_POSES, GRID_TOLERANCE, FloatArray, Region, TaskPoses
from .csv_paths import csv_file, csv_path
from .paths import circle_path, polyline_path, segment_path, spiral_path
from .workspaces import (
    WorkspaceStream,
    check_budget,
    points_in_polygon,
    workspace_boundary,
    workspace_orientations,
    workspace_stream,
)


def task_poses(
    task: Task,
    base_dir: Path,
    max_poses: int | None = DEFAULT_MAX_POSES,
    budget_source: str = "analysis.max_poses",
    oriented: bool = True,
    with_boundary: bool = False,
) -> TaskPoses:
    """The poses of a spec's task.

    Parameters
    ----------
    task : Task
        The spec's task (SI).
    base_dir : Path
        Folder that ``task.path.csv`` is relative to and must stay inside (the spec file's
        folder; see :func:`csv_file`).
    max_poses : int, optional
        Pose budget (``analysis.max_poses``); None for none.
    budget_source : str
        Where the budget comes from, for the message.
    oriented : bool
        Whether the robot's end effector has an orientation (a CSV path then has a theta
        column; see :func:`csv_path`).
    with_boundary : bool
        For a workspace, also its boundary at every orientation sample after the grid, in the
        same array (the result's ``with_tail``; :func:`workspace_edge`).

    Returns
    -------
    TaskPoses
        A path's poses in order, or a workspace's grid (see :func:`workspace_grid`).

    Raises
    ------
    SpecError
        If the task would have more than ``max_poses`` poses (checked before they are made,
        where the count is known in advance), or a CSV file is invalid.
    """
    if task.workspace is not None:
        ws = task.workspace
        return _workspace_poses(ws, max_poses, budget_source, with_boundary).materialised()
    return _task_path(task, base_dir, max_poses, budget_source, oriented)


def task_stream(
    task: Task,
    base_dir: Path,
    max_poses: int | None = DEFAULT_MAX_POSES,
    budget_source: str = "analysis.max_poses",
    oriented: bool = True,
    with_boundary: bool = False,
) -> TaskPoses | WorkspaceStream:
    """:func:`task_poses` (same parameters and checks), a workspace's grid not made: its
    :class:`~preloadcli.tasks.workspaces.WorkspaceStream` (a path's poses are made)."""
    if task.workspace is not None:
        return _workspace_poses(task.workspace, max_poses, budget_source, with_boundary)
    return _task_path(task, base_dir, max_poses, budget_source, oriented)


def _task_path(
    task: Task, base_dir: Path, max_poses: int | None, budget_source: str, oriented: bool
) -> TaskPoses:
    """The poses of a task that is a path (:func:`_path_poses`)."""
    path = task.path
    if path is None:
        raise ValueError("the task has neither a path nor a workspace")
    return _path_poses(path, base_dir, max_poses, budget_source, oriented)


def _workspace_poses(
    ws: Workspace,
    max_poses: int | None,
    budget_source: str,
    with_boundary: bool = False,
) -> WorkspaceStream:
    """A workspace's grid, once its orientation samples, and its boundary poses at each of
    them, are within the pose budget (the commands evaluate the boundary besides the grid;
    ``with_boundary``: stored after the grid), not yet made."""
    k = ws.orientation.samples if isinstance(ws.orientation, OrientationRange) else 1
    check_budget(k, max_poses, "lower task.workspace.orientation.samples", source=budget_source)
    edge = ws.boundary_samples
    if isinstance(ws.region, Polygon):
        edge = max(edge, len(ws.region.vertices))
    # the commands evaluate the boundary at every orientation besides the grid
    check_budget(
        edge * k,
        max_poses,
        "lower task.workspace.boundary_samples",
        False,
        "boundary poses",
        source=budget_source,
    )
    return workspace_stream(
        ws.region,
        ws.resolution,
        workspace_orientations(ws),
        max_poses,
        budget_source=budget_source,
        tail=workspace_edge(ws) if with_boundary else None,
    )


def workspace_edge(workspace: Workspace) -> FloatArray:
    """A workspace's boundary as poses, at every orientation sample in turn, ``(M, 3)``."""
    return np.concatenate(
        [
            workspace_boundary(workspace.region, workspace.boundary_samples, float(t)).poses
            for t in workspace_orientations(workspace)  # a few orientation samples
        ]
    )


def _path_poses(
    path: PathModel, base_dir: Path, max_poses: int | None, budget_source: str, oriented: bool
) -> TaskPoses:
    """A path's poses in order, of whichever kind it is, within the pose budget (a sampled
    path's count checked before its poses are made)."""
    hint = "lower task.path.samples"
    if path.csv is None:
        check_budget(path.samples, max_poses, hint, source=budget_source)
    if path.circle is not None:
        c = path.circle
        result = circle_path(
            c.center, c.radius, c.start_angle, c.direction, path.samples, path.orientation
        )
    elif path.segment is not None:
        s = path.segment
        result = segment_path(s.start, s.end, path.samples, path.orientation)
    elif path.polyline is not None:
        p = path.polyline
        result = polyline_path(p.waypoints, p.closed, path.samples, path.orientation)
    elif path.spiral is not None:
        sp = path.spiral
        result = spiral_path(
            sp.center,
            sp.radius,
            sp.turns,
            sp.start_angle,
            sp.direction,
            path.samples,
            path.orientation,
        )
    elif path.csv is not None:
        result = csv_path(
            csv_file(base_dir, path.csv, path.allow_outside), max_poses, budget_source, oriented
        )
        hint = "use a shorter task.path.csv"
    else:
        raise ValueError("the path has no kind")
    check_budget(len(result), max_poses, hint, source=budget_source)
    return result


def _region_center(region: Region) -> tuple[float, float]:
    if isinstance(region, Disk):
        return region.center
    if isinstance(region, Rectangle):
        return (
            0.5 * (region.min[0] + region.max[0]),
            0.5 * (region.min[1] + region.max[1]),
        )
    v = np.asarray(region.vertices, dtype=np.float64)
    if not is_simple(v):  # the even-odd region's: its triangles' centroids, area-weighted
        t = even_odd_triangles(v)
        e1, e2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
        weight = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        centroid = (t.mean(axis=1) * weight[:, None]).sum(axis=0) / weight.sum()
        return (float(centroid[0]), float(centroid[1]))
    w = np.roll(v, -1, axis=0)
    cross = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
    area = 0.5 * cross.sum()
    # centroid of a polygon: C = sum((v_i + v_{i+1}) cross_i) / (6 A)
    centroid = ((v + w) * cross[:, None]).sum(axis=0) / (6.0 * area)
    return (float(centroid[0]), float(centroid[1]))


def home_pose_source(task: Task) -> str:
    """Where :func:`home_pose` takes a task's home pose from, in words for a report:
    ``"task.home_pose"``, ``"the path's first pose"`` or ``"the workspace's centre"``."""
    if task.home_pose is not None:
        return "task.home_pose"
    return "the path's first pose" if task.workspace is None else "the workspace's centre"


def home_pose(task: Task, poses: TaskPoses | WorkspaceStream | npt.ArrayLike) -> FloatArray:
    """The pose where the springs are mounted and the preloads are stated.

    Parameters
    ----------
    task : Task
        The spec's task.
    poses : TaskPoses, WorkspaceStream or array_like, shape (N, 3) or (N, 2)
        Its poses, from :func:`task_poses` (the object or its ``poses`` array); ``(N, 2)``
        ``[x, y]`` for a robot without orientation.

    Returns
    -------
    ndarray, shape (3,) or (2,)
        ``task.home_pose`` if given; else a path's first pose; else the workspace region's
        centre (a disk's centre, a rectangle's centre, a polygon's centroid) at the middle of its
        orientation range, ``(min + max) / 2`` [m, m, rad].
    """
    if task.home_pose is not None:
        return np.array(task.home_pose, dtype=np.float64)
    array = poses.poses if isinstance(poses, TaskPoses | WorkspaceStream) else np.asarray(poses)
    if task.workspace is None:
        return np.array(array[0], dtype=np.float64)
    ws = task.workspace
    cx, cy = _region_center(ws.region)
    orientation = ws.orientation
    if isinstance(orientation, OrientationRange):
        theta = 0.5 * (orientation.min + orientation.max)
    else:
        theta = orientation
    return np.array([cx, cy, theta], dtype=np.float64)[: array.shape[-1]]


def points_in_region(region: Region, points: npt.ArrayLike) -> npt.NDArray[np.bool_]:
    """Which positions ``(N, 2)`` [m] lie in a region (its boundary included, within a relative
    1e-12)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if isinstance(region, Disk):
        distance = np.hypot(points[:, 0] - region.center[0], points[:, 1] - region.center[1])
        return distance <= region.radius * (1.0 + GRID_TOLERANCE)
    if isinstance(region, Rectangle):
        span = np.asarray(region.max) - np.asarray(region.min)
        slack = GRID_TOLERANCE * span
        return np.all(
            (points >= np.asarray(region.min) - slack) & (points <= np.asarray(region.max) + slack),
            axis=-1,
        )
    return points_in_polygon(points, np.asarray(region.vertices, dtype=np.float64))
