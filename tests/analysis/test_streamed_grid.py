"""Issue 24, item 1: a workspace's grid streamed to the check kernel equals the grid made whole.

Where a check keeps no per-pose output, the grid is never made as one ``(N, 3)`` array: the
kernel makes it chunk by chunk from its runs of columns (:class:`GridPoses`), and a pose it
reports (an argmin, an invalid pose) is made again from its index. These tests compare the
streamed grid with the materialised one: the poses bit for bit (any range, any index), the
kernels' every reduction (numpy and compiled, small chunks forced so that a grid spans many),
the check's evaluation and its argmin poses, and the errors; and a disk's runs, found by
bisection, with every candidate tested one by one (the rule of ``_within``).
"""

from __future__ import annotations

import copy
import dataclasses
import tracemalloc
from typing import Any

import numpy as np
import pytest
import yaml

from preloadcli.analysis import DesignPreloads, check, robot_of, wrench_set_of
from preloadcli.analysis.model import home_spring_angles, task_stream_with_boundary
from preloadcli.core import compiled
from preloadcli.core.grid_poses import GridPoses, fill_poses
from preloadcli.core.kernel import check_kernel
from preloadcli.errors import TaskError
from preloadcli.spec import spec_from_dict
from preloadcli.spec.models import Disk, Polygon, Rectangle
from preloadcli.tasks import workspace_grid, workspace_stream
from preloadcli.tasks.workspaces import _disk_runs, _tested_runs, _within
from tests.conftest import SPECS

TABLE_2 = np.array([0.6048, 0.8102, 0.9913])  # [N m]
BACKENDS = ["numpy", *(["numba"] if compiled.available() else [])]
CASES = np.array([[0.0, 0.0, 1.73], [1.0, -1.0, 0.5]])  # [N, N, N m]

REGIONS = {
    "disk": Disk(center=(0.001, -0.002), radius=0.008),
    "rectangle": Rectangle(min=(-0.007, -0.004), max=(0.006, 0.0085)),
    "polygon": Polygon(
        vertices=[(-0.009, -0.008), (0.009, -0.006), (0.002, 0.0), (0.008, 0.009), (-0.007, 0.007)]
    ),
}
TURNS = np.deg2rad([-3.0, 0.0, 3.0])


def _spec(region: str, resolution: str = "0.7 mm") -> dict[str, Any]:
    """The paper's disk spec (specs/wei-simaan-2010-disk.yaml) over one of :data:`REGIONS`
    at three orientations, with two wrench cases."""
    data = copy.deepcopy(yaml.safe_load((SPECS / "wei-simaan-2010-disk.yaml").read_text()))
    workspace = data["task"]["workspace"]
    workspace.pop("disk")
    shape = REGIONS[region]
    if isinstance(shape, Disk):
        workspace["disk"] = {"center": list(shape.center), "radius": shape.radius}
    elif isinstance(shape, Rectangle):
        workspace["rectangle"] = {"min": list(shape.min), "max": list(shape.max)}
    else:
        workspace["polygon"] = {"vertices": [list(v) for v in shape.vertices]}
    workspace["resolution"] = resolution
    workspace["orientation"] = {"min": "-3 deg", "max": "3 deg", "samples": 3}
    workspace["boundary_samples"] = 40
    data["wrench"]["cases"] = CASES.tolist()
    return data


@pytest.mark.parametrize("region", sorted(REGIONS))
def test_any_range_or_index_of_the_stream_is_the_whole_arrays(region: str) -> None:
    tail = np.random.default_rng(0).normal(size=(11, 3))
    whole = workspace_grid(REGIONS[region], 0.0007, TURNS, tail=tail).with_tail
    assert whole is not None
    stream = workspace_stream(REGIONS[region], 0.0007, TURNS, tail=tail).poses
    assert stream.shape == whole.shape and len(stream) == whole.shape[0]
    rng = np.random.default_rng(1)
    for _ in range(50):
        start = int(rng.integers(0, len(stream)))
        stop = start + int(rng.integers(0, 400))
        np.testing.assert_array_equal(stream.chunk(start, stop), whole[start:stop])
        np.testing.assert_array_equal(stream[start:stop, :2], whole[start:stop, :2])
    index = rng.integers(-len(stream), len(stream), (4, 5))
    np.testing.assert_array_equal(stream[index], whole[index])
    np.testing.assert_array_equal(stream[int(index[0, 0])], whole[int(index[0, 0])])
    ends = np.array([0, len(stream) - 12, len(stream) - 11, -1])  # the grid's edges, the tail
    np.testing.assert_array_equal(stream[ends], whole[ends])
    np.testing.assert_array_equal(np.asarray(stream), whole)
    with pytest.raises(IndexError):
        _ = stream[len(stream)]
    with pytest.raises(IndexError, match="integer indices"):  # a mask is not two indices
        _ = stream[np.arange(len(stream)) % 2 == 1]
    with pytest.raises(IndexError, match="integer indices"):
        _ = stream[np.array([0.0, 1.0])]


@pytest.mark.skipif(not compiled.available(), reason="needs numba")
@pytest.mark.parametrize("width", [3, 2])
@pytest.mark.parametrize("region", sorted(REGIONS))
def test_the_compiled_kernels_poses_are_the_streams(region: str, width: int) -> None:
    """The compiled kernel makes a grid's poses one by one (without fast-math): the same
    floats as the numpy stream and the whole array, for any range."""
    tail = np.random.default_rng(2).normal(size=(9, width))
    stream = dataclasses.replace(
        workspace_stream(REGIONS[region], 0.0007, TURNS).poses, tail=tail, width=width
    )
    fill = compiled.compile_pure(fill_poses, suffix="_" + compiled.fingerprint(fill_poses))
    runs = (stream.rows, stream.first, stream.last, stream.ends)
    origin = (*stream.origin, stream.spacing)
    rng = np.random.default_rng(3)
    for start, length in [(0, len(stream)), *rng.integers(0, len(stream), (40, 2)).tolist()]:
        out = np.full((min(length, len(stream) - start), width), np.nan)
        fill(out, runs, origin, stream.orientations, stream.tail, start)
        assert out.tobytes() == stream.chunk(start, start + length).tobytes()


@pytest.mark.parametrize(
    "limit",
    [0.01 * (1 + 1e-12), 1.0 + 2e-12, 7.0 * (1 + 1e-12), 1e-150, 1e150],
    ids=["10mm", "1m", "7m", "tiny", "huge"],
)
def test_a_disks_runs_by_bisection_are_every_candidates_test(limit: float) -> None:
    """Radii of whole numbers of spacings: grid points on the circle, decided by ``hypot``
    in ``_within``'s band; beyond 1e+-145 every candidate is tested."""
    for steps in (1, 2, 7, 40, 333):
        h = limit / steps / (1 + 1e-12)
        n = steps
        rows = np.arange(-n, n + 1)
        width = np.full(rows.size, n, dtype=np.int64)

        def inside(column: np.ndarray, row: np.ndarray, h: float = h) -> np.ndarray:
            return _within(column * h, np.multiply(row, h, dtype=np.float64), limit)

        tested = _tested_runs(rows, -width, width, inside)
        bisected = _disk_runs(rows, width, h, limit)
        grids = [
            GridPoses(*runs, (0.0, 0.0), h, np.zeros(1), np.empty((0, 3)))
            for runs in (tested, bisected)
        ]
        np.testing.assert_array_equal(np.asarray(grids[0]), np.asarray(grids[1]))
        assert grids[0].positions > 0


def _kernel_arguments(region: str) -> tuple[tuple[Any, ...], GridPoses, int]:
    loaded = spec_from_dict(_spec(region))
    spec = loaded.spec
    _, stream, grid = task_stream_with_boundary(loaded, "check")
    assert isinstance(stream, GridPoses)
    home = np.array([0.001, 0.0, 0.0])
    arguments = (
        robot_of(spec), home, home_spring_angles(spec, home), np.ones(3), TABLE_2,
        wrench_set_of(spec), CASES,
    )  # fmt: skip
    return arguments, stream, grid


def _run(arguments: tuple[Any, ...], poses: Any, **options: Any) -> Any:
    robot, *rest = arguments
    return check_kernel(robot, poses, *rest, threshold=1.0, ordered=False, **options)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("region", sorted(REGIONS))
def test_the_kernels_reductions_over_the_stream_are_over_the_array(
    region: str, backend: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Chunks of 61 poses (the compiled kernel: one chunk per call), the split inside one."""
    monkeypatch.setattr("preloadcli.core.compiled_runs.STREAMED_CHUNKS", 1)
    arguments, stream, grid = _kernel_arguments(region)
    options = {"chunk": 61, "split": grid, "backend": backend, "per_pose": False}
    streamed = _run(arguments, stream, **options)
    made = _run(arguments, np.asarray(stream), **options)
    assert len(stream) > 15 * 61
    for item in dataclasses.fields(streamed):
        first, second = getattr(streamed, item.name), getattr(made, item.name)
        if isinstance(first, np.ndarray):
            np.testing.assert_array_equal(first, second)
        else:
            assert first == second or (first != first and second != second), item.name


def _checks(data: dict[str, Any], preloads: np.ndarray, backend: str) -> tuple[Any, Any]:
    """The check with every pose kept (the grid made) and streamed, on one kernel."""
    loaded = spec_from_dict(data)
    design = DesignPreloads(preloads, None, "test")

    def kernel(*args: Any, **kwargs: Any) -> Any:
        return check_kernel(*args, **kwargs, backend=backend)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("preloadcli.analysis.evaluation.check_kernel", kernel)
        kept = check(loaded, design, per_pose=True)
        streamed = check(loaded, design, per_pose=False)
    return kept, streamed


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("region", sorted(REGIONS))
def test_a_streamed_check_finds_the_same_numbers_and_poses(region: str, backend: str) -> None:
    kept, streamed = _checks(_spec(region), TABLE_2, backend)
    assert isinstance(streamed.evaluation.poses, GridPoses)
    assert isinstance(kept.evaluation.poses, np.ndarray)
    a, b = kept.evaluation, streamed.evaluation
    np.testing.assert_array_equal(a.min_actuator_force, b.min_actuator_force)
    np.testing.assert_array_equal(a.worst_index, b.worst_index)
    assert a.worst_pose.tobytes() == b.worst_pose.tobytes()  # bit for bit
    np.testing.assert_array_equal(a.worst_pose, a.poses[a.worst_index])
    np.testing.assert_array_equal(a.worst_wrench, b.worst_wrench)
    assert (a.max_wrench_scale, a.backlash_free) == (b.max_wrench_scale, b.backlash_free)
    for first, second in zip(a.cases, b.cases, strict=True):
        np.testing.assert_array_equal(first.min_force, second.min_force)
        assert first.worst_pose.tobytes() == second.worst_pose.tobytes()
        assert first.max_scale == second.max_scale
    assert a.det_sign is not None and b.det_sign is None  # the stream keeps their range
    assert b.det_sign_range == (a.det_sign.min(), a.det_sign.max())
    np.testing.assert_array_equal(
        kept.boundary.boundary_min_force, streamed.boundary.boundary_min_force
    )
    assert kept.grid_size == streamed.grid_size and kept.notes == streamed.notes


@pytest.mark.parametrize("backend", BACKENDS)
def test_an_unreachable_pose_of_a_stream_is_named_alike(backend: str) -> None:
    data = _spec("disk", "2 mm")
    data["task"]["workspace"]["disk"] = {"center": [0.0, 0.0], "radius": "60 mm"}
    messages = []
    for per_pose in (True, False):
        with pytest.raises(TaskError) as error:
            loaded = spec_from_dict(data)
            with pytest.MonkeyPatch.context() as patch:
                patch.setattr(
                    "preloadcli.analysis.evaluation.check_kernel",
                    lambda *a, **k: check_kernel(*a, **k, backend=backend),
                )
                check(loaded, DesignPreloads(TABLE_2, None, "test"), per_pose=per_pose)
        messages.append(str(error.value))
    assert messages[0] == messages[1]
    assert "cannot reach it" in messages[0]


def test_a_streamed_kernel_holds_no_array_of_the_grid() -> None:
    """The numpy kernel over a 1.2e5-pose stream in chunks of 512 poses: its traced peak is
    a few chunks' temporaries and each chunk's reductions (merged at the end), well below the
    24 bytes per pose of the grid's array (and the poses' copy the kernel makes of it); the
    signs of det J are kept as their range."""
    loaded = spec_from_dict(_spec("disk", "0.04 mm"))
    spec = loaded.spec
    _, stream, grid = task_stream_with_boundary(loaded, "check")
    assert isinstance(stream, GridPoses) and len(stream) > 100_000
    home = np.array([0.001, 0.0, 0.0])
    arguments = (
        robot_of(spec), home, home_spring_angles(spec, home), np.ones(3), TABLE_2,
        wrench_set_of(spec), CASES,
    )  # fmt: skip
    options = {"chunk": 512, "threads": 1, "backend": "numpy", "per_pose": False, "split": grid}
    tracemalloc.start()
    try:
        _run(arguments, stream, **options)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 8 * len(stream), (peak, len(stream))
