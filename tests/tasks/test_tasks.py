"""Tests of preloadcli.tasks: paths and workspaces -> arrays of poses."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from preloadcli.errors import SpecError
from preloadcli.spec import Disk, Polygon, Rectangle, Task
from preloadcli.spec.models import polygon_signed_area
from preloadcli.tasks import (
    TaskPoses,
    circle_path,
    csv_path,
    home_pose,
    points_in_polygon,
    polyline_path,
    segment_path,
    spiral_path,
    task_poses,
    workspace_boundary,
    workspace_grid,
)


def _task(data: dict[str, Any]) -> Task:
    return Task.model_validate(data)


# --- paths --------------------------------------------------------------------------------------


def test_paper_circle_first_pose_and_count() -> None:
    # Sec. 6.2.1 of the paper: circle of radius 10 mm about the origin, from angle 0, ccw.
    path = circle_path((0.0, 0.0), 0.01, 0.0, "ccw", 360, 0.0)
    assert path.poses.shape == (360, 3)
    np.testing.assert_array_equal(path.poses[0], [0.01, 0.0, 0.0])
    assert path.kind == "path" and path.closed
    np.testing.assert_allclose(np.hypot(path.poses[:, 0], path.poses[:, 1]), 0.01, rtol=1e-15)
    steps = np.diff(np.unwrap(np.arctan2(path.poses[:, 1], path.poses[:, 0])))
    np.testing.assert_allclose(steps, 2 * np.pi / 360, rtol=1e-9)  # ccw, start not repeated


def test_circle_cw_and_offset() -> None:
    path = circle_path((1.0, 2.0), 0.5, np.pi / 2, "cw", 4, 0.3)
    np.testing.assert_allclose(
        path.poses,
        [[1.0, 2.5, 0.3], [1.5, 2.0, 0.3], [1.0, 1.5, 0.3], [0.5, 2.0, 0.3]],
        atol=1e-15,
    )


def test_segment_includes_both_ends() -> None:
    path = segment_path((0.0, 0.0), (0.03, -0.01), 7, 0.1)
    assert len(path) == 7 and not path.closed
    np.testing.assert_array_equal(path.poses[0], [0.0, 0.0, 0.1])
    np.testing.assert_array_equal(path.poses[-1], [0.03, -0.01, 0.1])
    np.testing.assert_allclose(np.diff(path.poses[:, 0]), 0.005)


def _contains_rows(poses: np.ndarray, points: np.ndarray) -> bool:
    return all(np.any(np.all(poses[:, :2] == p, axis=1)) for p in points)


def test_polyline_includes_waypoints_and_spaces_evenly() -> None:
    waypoints = np.array([[0.0, 0.0], [0.02, 0.0], [0.02, 0.01]])
    path = polyline_path(waypoints, False, 31, 0.0)
    assert len(path) == 31
    assert _contains_rows(path.poses, waypoints)
    np.testing.assert_array_equal(path.poses[-1, :2], waypoints[-1])
    spacing = np.hypot(*np.diff(path.poses[:, :2], axis=0).T)
    np.testing.assert_allclose(spacing, 0.001, rtol=1e-12)  # 30 mm in 30 steps


def test_closed_polyline_does_not_repeat_start() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    path = polyline_path(square, True, 8, 0.0)
    assert path.closed and len(path) == 8
    assert _contains_rows(path.poses, square)
    spacing = np.hypot(*np.diff(np.vstack((path.poses, path.poses[:1]))[:, :2], axis=0).T)
    np.testing.assert_allclose(spacing, 0.5)


def test_polyline_uneven_segments_split_proportionally() -> None:
    path = polyline_path([(0.0, 0.0), (3.0, 0.0), (3.0, 1.0)], False, 5, 0.0)
    np.testing.assert_allclose(path.poses[:, :2], [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1]])


def test_polyline_with_fewer_samples_than_waypoints_keeps_every_waypoint() -> None:
    waypoints = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 2.0]])
    path = polyline_path(waypoints, False, 2, 0.0)
    np.testing.assert_array_equal(path.poses[:, :2], waypoints)


def test_spiral_from_edge_to_centre() -> None:
    path = spiral_path((0.001, 0.002), 0.01, 3.0, 0.0, "ccw", 301, 0.0)
    np.testing.assert_allclose(path.poses[0], [0.011, 0.002, 0.0])
    np.testing.assert_array_equal(path.poses[-1], [0.001, 0.002, 0.0])
    r = np.hypot(path.poses[:, 0] - 0.001, path.poses[:, 1] - 0.002)
    np.testing.assert_allclose(r, 0.01 * (1 - np.linspace(0, 1, 301)), atol=1e-15)
    assert path.poses[1, 1] > 0.002  # ccw
    assert spiral_path((0, 0), 0.01, 3.0, 0.0, "cw", 301, 0.0).poses[1, 1] < 0


def test_poses_are_read_only() -> None:
    path = segment_path((0.0, 0.0), (1.0, 0.0), 3, 0.0)
    with pytest.raises(ValueError):
        path.poses[0, 0] = 1.0
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        TaskPoses(poses=np.zeros((3, 4)), kind="path", closed=False, description="")


# --- CSV ----------------------------------------------------------------------------------------


def test_csv_round_trip_converts_units(tmp_path: Path) -> None:
    file = tmp_path / "poses.csv"
    file.write_text("theta [deg], X (mm), y [cm]\n0, 10, 0\n\n90, 0, 1.5\n", encoding="utf-8")
    path = csv_path(file)
    np.testing.assert_allclose(path.poses, [[0.01, 0.0, 0.0], [0.0, 0.015, np.pi / 2]])
    assert path.kind == "path" and not path.closed


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("x [mm], y [mm]\n1, 2\n3, 4\n", "line 1: missing column theta"),
        ("x [mm], y [mm], theta [mm]\n1, 2, 3\n3, 4, 5\n", 'column 3 "theta \\[mm\\]".*an angle'),
        ("x [mmm], y [mm], theta [deg]\n1, 2, 3\n3, 4, 5\n", 'unknown unit "mmm"'),
        ("x, y [mm], theta [deg]\n1, 2, 3\n3, 4, 5\n", 'column 1 "x": expected a column name'),
        ("x [], y [mm], theta [deg]\n1, 2, 3\n3, 4, 5\n", "missing unit"),
        ("x [mm], z [mm], theta [deg]\n1, 2, 3\n3, 4, 5\n", 'unknown column "z"'),
        ("x [mm], x [mm], theta [deg]\n1, 2, 3\n3, 4, 5\n", "column x is given twice"),
        ("x [mm], y [mm], theta [deg]\n1, 2, 3\n3, four, 5\n", 'line 3, column y .*"four"'),
        ("x [mm], y [mm], theta [deg]\n1, 2, 3\n3, 4, nan\n", "line 3, column theta .*finite"),
        ("x [mm], y [mm], theta [deg]\n1, 2, 3\n", "at least 2 rows of poses, got 1"),
        ("x [mm], y [mm], theta [deg]\n1, 2, 3\n3, 4\n", "line 3: expected 3 cells, got 2"),
        ("\n\n", "empty"),
    ],
)
def test_csv_errors_name_file_row_and_column(tmp_path: Path, text: str, match: str) -> None:
    file = tmp_path / "poses.csv"
    file.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError, match=match) as info:
        csv_path(file)
    assert str(info.value).startswith(str(file))


def test_csv_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="no such file"):
        csv_path(tmp_path / "nope.csv")


def test_task_csv_is_relative_to_base_dir(tmp_path: Path) -> None:
    (tmp_path / "p.csv").write_text("x [m], y [m], theta [rad]\n0, 0, 0\n1, 1, 1\n")
    poses = task_poses(_task({"path": {"csv": "p.csv"}}), base_dir=tmp_path)
    np.testing.assert_array_equal(poses.poses, [[0, 0, 0], [1, 1, 1]])


# --- workspaces ---------------------------------------------------------------------------------


def test_disk_grid_count_close_to_area() -> None:
    radius, resolution = 0.01, 0.0002
    grid = workspace_grid(Disk(center=(0.003, -0.002), radius=radius), resolution, [0.0])
    expected = math.pi * (radius / resolution) ** 2
    # Gauss circle problem: the error is well below the number of boundary cells
    assert abs(len(grid) - expected) < 2 * math.pi * radius / resolution
    assert grid.grid_xy is not None
    distance = np.hypot(grid.grid_xy[:, 0] - 0.003, grid.grid_xy[:, 1] + 0.002)
    assert distance.max() <= radius * (1 + 1e-12)
    assert np.any(np.all(grid.grid_xy == [0.003, -0.002], axis=1))  # centre is a grid point
    assert np.any(np.isclose(distance, radius, rtol=1e-12))  # boundary points are inside


def test_rectangle_grid_count_is_exact() -> None:
    grid = workspace_grid(Rectangle(min=(0.0, 0.0), max=(0.02, 0.01)), 0.001, [0.0])
    assert len(grid) == 21 * 11  # both edges included
    assert grid.grid_xy is not None
    np.testing.assert_allclose(grid.grid_xy.min(axis=0), [0.0, 0.0])
    np.testing.assert_allclose(grid.grid_xy.max(axis=0), [0.02, 0.01])


def test_points_in_polygon_against_square() -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform(-2.0, 2.0, size=(5000, 2))
    square = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
    expected = np.all(np.abs(points) <= 1.0, axis=1)
    np.testing.assert_array_equal(points_in_polygon(points, square), expected)
    edges = np.array([[1.0, 0.3], [-1.0, -1.0], [0.0, 1.0], [1.0 + 1e-9, 0.0]])
    np.testing.assert_array_equal(points_in_polygon(edges, square), [True, True, True, False])


def test_points_in_concave_polygon() -> None:
    ell = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]  # an L
    points = [(0.5, 0.5), (1.5, 0.5), (0.5, 1.5), (1.5, 1.5), (1.0, 1.5), (3.0, 0.5)]
    np.testing.assert_array_equal(
        points_in_polygon(points, ell), [True, True, True, False, True, False]
    )


def test_polygon_grid_matches_rectangle_grid() -> None:
    square = Polygon(vertices=((0.0, 0.0), (0.02, 0.0), (0.02, 0.01), (0.0, 0.01)))
    grid = workspace_grid(square, 0.001, [0.0])
    assert len(grid) == 21 * 11


def _mesh_grid(region: Disk | Rectangle | Polygon, h: float) -> np.ndarray:
    """The grid positions as the first implementation made them: the bounding box's whole
    mesh, then the points inside (the reference of the row-by-row generation)."""
    tolerance = 1e-12
    if isinstance(region, Disk):
        n = math.floor(region.radius / h * (1.0 + tolerance))
        offsets = np.arange(-n, n + 1) * h
        dx, dy = (a.ravel() for a in np.meshgrid(offsets, offsets))
        keep = np.hypot(dx, dy) <= region.radius * (1.0 + tolerance)
        return np.column_stack((region.center[0] + dx[keep], region.center[1] + dy[keep]))
    if isinstance(region, Rectangle):
        (x0, y0), (x1, y1) = region.min, region.max
    else:
        (x0, y0), (x1, y1) = np.min(region.vertices, axis=0), np.max(region.vertices, axis=0)
    nx = math.floor((x1 - x0) / h * (1.0 + tolerance)) + 1
    ny = math.floor((y1 - y0) / h * (1.0 + tolerance)) + 1
    gx, gy = (a.ravel() for a in np.meshgrid(x0 + np.arange(nx) * h, y0 + np.arange(ny) * h))
    points = np.column_stack((gx, gy))
    if isinstance(region, Rectangle):
        return points
    return points[points_in_polygon(points, region.vertices)]


@pytest.mark.parametrize(
    ("region", "resolution"),
    [
        (Disk(center=(0.003, -0.002), radius=0.01), 0.0002),
        (Disk(center=(0.0, 0.0), radius=0.01), 0.001),  # boundary points on the grid
        (Disk(center=(1e-3, 0.0), radius=0.0104), 0.0007),
        (Rectangle(min=(-0.01, 0.002), max=(0.02, 0.011)), 0.0003),
        (Polygon(vertices=((0.0, 0.0), (0.02, 0.0), (0.02, 0.01), (0.0, 0.01))), 0.001),
        (
            Polygon(
                vertices=((0, 0), (0.02, 0), (0.02, 0.01), (0.01, 0.01), (0.01, 0.02), (0, 0.02))
            ),
            0.0005,
        ),  # an L: vertices and edges on grid lines
        (Polygon(vertices=((0.0, 0.0), (0.03, 0.001), (0.0011, 0.0017))), 0.0001),  # sliver
        (
            Polygon(
                vertices=(
                    (0.0, 0.0),
                    (0.01, 0.004),
                    (0.02, 0.0),
                    (0.015, 0.012),
                    (0.01, 0.006),
                    (0.004, 0.013),
                )
            ),
            0.00037,
        ),  # concave, two lobes
    ],  # fmt: skip
)
def test_row_by_row_grid_equals_the_bounding_box_mesh(
    region: Disk | Rectangle | Polygon, resolution: float
) -> None:
    """Issue 16: the rows of the region are generated directly; the same positions in the
    same order as the whole mesh of the bounding box, masked."""
    thetas = np.array([-0.1, 0.2])
    grid = workspace_grid(region, resolution, thetas)
    expected = _mesh_grid(region, resolution)
    assert grid.grid_xy is not None
    np.testing.assert_array_equal(grid.grid_xy, expected)
    m = expected.shape[0]
    assert len(grid) == 2 * m
    np.testing.assert_array_equal(grid.poses[m:, :2], expected)
    np.testing.assert_array_equal(grid.poses[:, 2], np.repeat(thetas, m))


def test_orientation_major_order() -> None:
    thetas = np.array([-0.1, 0.0, 0.1])
    grid = workspace_grid(Rectangle(min=(0.0, 0.0), max=(0.002, 0.001)), 0.001, thetas)
    assert grid.grid_xy is not None and grid.orientations is not None
    m = grid.grid_xy.shape[0]
    assert m == 6 and len(grid) == 18
    for k, theta in enumerate(thetas):
        np.testing.assert_array_equal(grid.poses[k * m : (k + 1) * m, :2], grid.grid_xy)
        np.testing.assert_array_equal(grid.poses[k * m : (k + 1) * m, 2], theta)


def test_workspace_orientation_range_from_task() -> None:
    task = _task(
        {
            "workspace": {
                "rectangle": {"min": [0, 0], "max": [0.001, 0.001]},
                "resolution": 0.001,
                "orientation": {"min": "-5 deg", "max": "5 deg", "samples": 11},
            }
        }
    )
    poses = task_poses(task, Path.cwd())
    assert poses.orientations is not None
    np.testing.assert_allclose(poses.orientations, np.radians(np.linspace(-5, 5, 11)))
    assert len(poses) == 4 * 11


def test_workspace_boundaries() -> None:
    disk = workspace_boundary(Disk(center=(0.001, 0.0), radius=0.01), 360, 0.2)
    np.testing.assert_array_equal(disk.poses[0], [0.011, 0.0, 0.2])
    assert disk.closed and disk.poses[1, 1] > 0  # ccw
    rect = workspace_boundary(Rectangle(min=(0.0, 0.0), max=(2.0, 1.0)), 6, 0.0)
    np.testing.assert_allclose(
        rect.poses[:, :2], [[0, 0], [1, 0], [2, 0], [2, 1], [1, 1], [0, 1]], atol=1e-15
    )
    triangle = Polygon(vertices=((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)))
    assert _contains_rows(workspace_boundary(triangle, 30, 0.0).poses, np.eye(3, 2)[[2, 0, 1]])


def test_pose_budget() -> None:
    task = _task(
        {
            "workspace": {
                "rectangle": {"min": [0, 0], "max": ["1999 mm", "1999 mm"]},
                "resolution": "1 mm",
            }
        }
    )
    with pytest.raises(SpecError) as info:
        task_poses(task, Path.cwd(), max_poses=1_000_000)
    assert str(info.value) == (
        "task: 4000000 poses exceeds the pose budget of 1000000 (analysis.max_poses); "
        "raise analysis.max_poses or coarsen task.workspace.resolution"
    )
    disk = _task({"workspace": {"disk": {"radius": 1.0}, "resolution": 1e-5}})
    with pytest.raises(SpecError, match="about 31415926536 poses exceeds"):
        task_poses(disk, Path.cwd())  # refused before any grid is built
    path = _task({"path": {"circle": {"radius": 0.01}, "samples": 1000}})
    with pytest.raises(SpecError, match="raise analysis.max_poses or lower task.path.samples"):
        task_poses(path, Path.cwd(), max_poses=999)
    assert len(task_poses(path, Path.cwd(), max_poses=1000)) == 1000


# --- task dispatch and home pose ----------------------------------------------------------------


def test_task_poses_dispatches_paths() -> None:
    circle = task_poses(_task({"path": {"circle": {"radius": "10 mm"}}}), Path.cwd())
    assert len(circle) == 360 and circle.closed
    spiral = _task({"path": {"spiral": {"radius": 0.01, "turns": 2}, "samples": 50}})
    assert len(task_poses(spiral, Path.cwd())) == 50
    segment = _task({"path": {"segment": {"start": [0, 0], "end": [0.01, 0]}, "samples": 11}})
    np.testing.assert_allclose(task_poses(segment, Path.cwd()).poses[-1], [0.01, 0.0, 0.0])
    polyline = _task(
        {"path": {"polyline": {"waypoints": [[0, 0], [0.01, 0], [0.01, 0.01]]}, "samples": 21}}
    )
    assert len(task_poses(polyline, Path.cwd())) == 21


def test_home_pose_defaults() -> None:
    path = _task({"path": {"circle": {"radius": "10 mm"}}})
    poses = task_poses(path, Path.cwd())
    np.testing.assert_array_equal(home_pose(path, poses), [0.01, 0, 0])
    np.testing.assert_array_equal(home_pose(path, poses.poses), [0.01, 0, 0])
    disk = _task(
        {
            "workspace": {
                "disk": {"center": ["1 mm", "2 mm"], "radius": "10 mm"},
                "resolution": "1 mm",
                "orientation": {"min": "-4 deg", "max": "6 deg", "samples": 3},
            }
        }
    )
    np.testing.assert_allclose(
        home_pose(disk, task_poses(disk, Path.cwd())), [0.001, 0.002, math.radians(1)]
    )
    triangle = _task(
        {"workspace": {"polygon": {"vertices": [[0, 0], [3, 0], [0, 3]]}, "resolution": 0.5}}
    )
    np.testing.assert_allclose(home_pose(triangle, task_poses(triangle, Path.cwd())), [1, 1, 0])
    rectangle = _task(
        {"workspace": {"rectangle": {"min": [0, 0], "max": [2, 4]}, "resolution": 0.5}}
    )
    np.testing.assert_allclose(home_pose(rectangle, task_poses(rectangle, Path.cwd())), [1, 2, 0])


def test_explicit_home_pose_wins() -> None:
    task = _task({"path": {"circle": {"radius": "10 mm"}}, "home_pose": ["1 mm", 0, "90 deg"]})
    np.testing.assert_allclose(
        home_pose(task, task_poses(task, Path.cwd())), [0.001, 0.0, math.pi / 2]
    )


def test_row_by_row_grid_equals_the_mesh_for_random_polygons() -> None:
    rng = np.random.default_rng(4)
    for _ in range(25):
        count = int(rng.integers(3, 12))
        angles = np.sort(rng.uniform(0.0, 2 * np.pi, count))
        radii = rng.uniform(0.2, 1.0, count) * 0.01
        vertices = np.column_stack((radii * np.cos(angles), radii * np.sin(angles)))
        vertices = np.round(vertices / 0.0005) * 0.0005 if rng.uniform() < 0.5 else vertices
        region = Polygon(vertices=tuple(map(tuple, vertices)))
        if abs(polygon_signed_area(region.vertices)) < 1e-9:
            continue
        resolution = float(rng.choice([0.0005, 0.00031, 0.0002]))
        grid = workspace_grid(region, resolution, [0.0])
        np.testing.assert_array_equal(grid.grid_xy, _mesh_grid(region, resolution))
