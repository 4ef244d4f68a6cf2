"""Tasks -> arrays of platform poses.

A task is a path of the platform centre (circle, segment, polyline, spiral, or a CSV file of
poses) or a workspace (a disk, rectangle or polygon of positions sampled on a square grid, times
one or more orientations). Everything here is pure numpy in SI units: poses are ``(N, 3)`` arrays
of ``[x, y, theta]`` [m, m, rad] in the base frame.

By kind: :mod:`.paths`, :mod:`.csv_paths`, :mod:`.workspaces`; :mod:`.spec_tasks` turns a spec's
task into poses, :mod:`.base` holds what they share.
"""

from preloadcli.tasks.base import DEFAULT_MAX_POSES, TaskPoses
from preloadcli.tasks.csv_paths import csv_file, csv_path
from preloadcli.tasks.paths import circle_path, polyline_path, segment_path, spiral_path
from preloadcli.tasks.spec_tasks import (
    home_pose,
    home_pose_source,
    points_in_region,
    task_poses,
    task_stream,
    workspace_edge,
)
from preloadcli.tasks.workspaces import (
    WorkspaceStream,
    points_in_polygon,
    workspace_boundary,
    workspace_grid,
    workspace_orientations,
    workspace_stream,
)

__all__ = [
    "points_in_region",
    "DEFAULT_MAX_POSES",
    "TaskPoses",
    "circle_path",
    "csv_file",
    "csv_path",
    "home_pose",
    "home_pose_source",
    "points_in_polygon",
    "polyline_path",
    "segment_path",
    "spiral_path",
    "task_poses",
    "task_stream",
    "WorkspaceStream",
    "workspace_boundary",
    "workspace_edge",
    "workspace_grid",
    "workspace_orientations",
    "workspace_stream",
]
