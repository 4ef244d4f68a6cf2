"""Issue 24, item 1: a check that keeps only its reductions equals the one that keeps every pose.

The check kernel reduces each chunk to the least forces and their poses (a workspace's grid and
boundary apart) and keeps the signs of det J; the per-pose arrays are materialised only where
an output reads them. These tests run both ways (``check(..., per_pose=False)`` and
``per_pose=True``) and compare every number of the evaluation, the JSON and Markdown reports
and the crossing error, on both kernels; the kernel's reductions are compared with numpy's
``min`` and ``argmin`` of its own per-pose arrays (an independent reduction).
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

import numpy as np
import pytest
import yaml

from preloadcli.analysis import DesignPreloads, check, robot_of, wrench_set_of
from preloadcli.analysis.model import home_spring_angles, task_with_boundary
from preloadcli.core import compiled
from preloadcli.core.kernel import check_kernel
from preloadcli.errors import TaskError
from preloadcli.reports.convert import check_report
from preloadcli.reports.output import render
from preloadcli.spec import spec_from_dict
from preloadcli.tasks import workspace_edge, workspace_grid
from preloadcli.vocabulary import ReportFormat
from tests.conftest import SPECS

TABLE_2 = np.array([0.6048, 0.8102, 0.9913])  # [N m]
BACKENDS = ["numpy", *(["numba"] if compiled.available() else [])]


def _disk(**task: Any) -> dict[str, Any]:
    """The paper's disk spec (specs/wei-simaan-2010-disk.yaml), its task edited, two cases."""
    data = copy.deepcopy(yaml.safe_load((SPECS / "wei-simaan-2010-disk.yaml").read_text()))
    data["task"]["workspace"].update(task)
    data["wrench"]["cases"] = [["0 N", "0 N", "1.73 N*m"], ["1 N", "-1 N", "0.5 N*m"]]
    return data


ORIENTED = _disk(resolution="1 mm", orientation={"min": "-3 deg", "max": "3 deg", "samples": 3})
PATH = yaml.safe_load((SPECS / "wei-simaan-2010-path.yaml").read_text())
PATH["wrench"]["cases"] = [[0.0, 0.0, 1.73], [1.0, -1.0, 0.5]]
#: The Sec. 6.2 robot's direct singularity at -50 deg on the x axis (tests/analysis/
#: test_crossings.py): a grid over it.
CROSSING = copy.deepcopy(PATH)
CROSSING["task"] = {
    "workspace": {
        "rectangle": {"min": ["13 mm", "-1 mm"], "max": ["16 mm", "1 mm"]},
        "resolution": "1 mm",
        "orientation": "-50 deg",
        "boundary_samples": 4,
    }
}


def _both(data: dict[str, Any], preloads: np.ndarray, backend: str) -> tuple[Any, Any]:
    """The check kept per pose and reduced, on one kernel."""
    loaded = spec_from_dict(data)
    design = DesignPreloads(preloads, None, "test")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("preloadcli.analysis.evaluation.check_kernel", _on(backend))
        kept = check(loaded, design, per_pose=True)
        reduced = check(loaded, design, per_pose=False)
    return kept, reduced


def _on(backend: str) -> Any:
    def kernel(*args: Any, **kwargs: Any) -> Any:
        return check_kernel(*args, **kwargs, backend=backend)

    return kernel


def _reports(result: Any) -> tuple[str, str]:
    """The JSON and Markdown reports of a check, as of a grid beyond the JSON margin map's
    limit (whose per-pose forces a check keeps only where told)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("preloadcli.reports.convert.MARGIN_MAP_JSON_LIMIT", 10)
        report = check_report(result)
    return render(report, ReportFormat.json), render(report, ReportFormat.markdown)


def _numbers(evaluation: Any) -> dict[str, Any]:
    """Every field of an evaluation but the per-pose ones (and their signs)."""
    skip = {"forces", "det", "det_sign", "spring_torques", "cases"}
    numbers = {
        item.name: getattr(evaluation, item.name)
        for item in dataclasses.fields(evaluation)
        if item.name not in skip
    }
    numbers["cases"] = [
        {k: v for k, v in dataclasses.asdict(case).items() if k != "forces"}
        for case in evaluation.cases
    ]
    return numbers


def _equal(first: Any, second: Any) -> None:
    if isinstance(first, dict):
        assert first.keys() == second.keys()
        for key in first:
            _equal(first[key], second[key])
    elif isinstance(first, (list, tuple)):
        assert len(first) == len(second)
        for a, b in zip(first, second, strict=True):
            _equal(a, b)
    elif isinstance(first, np.ndarray):
        np.testing.assert_array_equal(first, second)
    else:
        assert first == second or (first != first and second != second)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    ("data", "preloads"),
    [
        (ORIENTED, TABLE_2),  # a workspace at three orientations, two cases
        (PATH, TABLE_2),  # a path
        (ORIENTED, 0.2 * TABLE_2),  # a failing design
    ],
    ids=["workspace-orientations", "path", "failing"],
)
def test_the_reduced_check_equals_the_kept_one(
    data: dict[str, Any], preloads: np.ndarray, backend: str
) -> None:
    kept, reduced = _both(data, preloads, backend)
    assert reduced.evaluation.forces is None and reduced.evaluation.det is None
    assert all(case.forces is None for case in reduced.evaluation.cases)
    assert kept.evaluation.forces is not None
    _equal(_numbers(kept.evaluation), _numbers(reduced.evaluation))
    signs = kept.evaluation.det_sign  # kept with the per-pose arrays
    assert signs is not None and signs.min() == signs.max() == 1  # det J > 0 throughout
    assert reduced.evaluation.det_sign is None  # one sign: the range alone is kept
    assert reduced.evaluation.det_sign_range == kept.evaluation.det_sign_range == (1, 1)
    assert _reports(kept) == _reports(reduced)
    if preloads is not TABLE_2:
        assert not reduced.evaluation.backlash_free  # the failing design fails


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_kept_minima_are_numpys_of_the_forces(backend: str) -> None:
    """Against an independent reduction: numpy's min and argmin of the kept forces, the
    boundary's apart, and numpy's sign of det J."""
    kept, _ = _both(ORIENTED, TABLE_2, backend)
    evaluation, grid = kept.evaluation, kept.grid_size
    forces = evaluation.forces
    index = np.argmin(forces, axis=0)
    np.testing.assert_array_equal(evaluation.worst_index, index)
    np.testing.assert_array_equal(evaluation.min_actuator_force, forces.min(axis=0))
    np.testing.assert_array_equal(evaluation.split_min_force, forces[grid:].min(axis=0))
    np.testing.assert_array_equal(kept.boundary.boundary_min_force, forces[grid:].min(axis=0))
    for case in evaluation.cases:
        np.testing.assert_array_equal(case.min_force, case.forces.min(axis=0))
        at = np.argmin(case.forces, axis=0)
        np.testing.assert_array_equal(case.worst_pose, evaluation.poses[at])
    np.testing.assert_array_equal(evaluation.det_sign, np.sign(evaluation.det).astype(np.int8))


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_crossed_singularity_is_refused_alike(backend: str) -> None:
    with pytest.raises(TaskError) as kept:
        _both(CROSSING, TABLE_2, backend)
    loaded = spec_from_dict(CROSSING)
    with pytest.raises(TaskError) as reduced:
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr("preloadcli.analysis.evaluation.check_kernel", _on(backend))
            check(loaded, DesignPreloads(TABLE_2, None, "test"), per_pose=False)
    assert str(kept.value) == str(reduced.value)
    assert "det J changes sign between them" in str(reduced.value)
    assert "task poses 1 and 2 of 16" in str(reduced.value)  # the same pair, by index


@pytest.mark.parametrize("data", [CROSSING, ORIENTED], ids=["both signs", "one sign"])
def test_the_signs_of_det_j_are_kept_only_where_they_take_both(data: dict[str, Any]) -> None:
    """A reduced check keeps the range of the signs of det J; only where it holds both signs
    does a second pass keep each pose's, for the crossing test."""
    calls: list[tuple[bool, Any]] = []

    def kernel(*args: Any, **kwargs: Any) -> Any:
        out = check_kernel(*args, **kwargs)
        calls.append((kwargs["signs"], out))
        return out

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("preloadcli.analysis.evaluation.check_kernel", kernel)
        design = DesignPreloads(TABLE_2, None, "test")
        if data is CROSSING:
            with pytest.raises(TaskError, match="det J changes sign"):
                check(spec_from_dict(data), design, per_pose=False)
        else:
            assert check(spec_from_dict(data), design, per_pose=False).evaluation.det is None
    if data is CROSSING:
        assert [signs for signs, _ in calls] == [False, True]
        assert calls[0][1].det_sign is None and calls[0][1].det_sign_range == (-1, 1)
        signs = calls[1][1].det_sign
        assert signs is not None and signs.min() == -1 and signs.max() == 1
    else:
        assert [signs for signs, _ in calls] == [False]
        assert calls[0][1].det_sign is None and calls[0][1].det_sign_range == (1, 1)


def test_a_reduced_check_has_no_margin_map() -> None:
    loaded = spec_from_dict(ORIENTED)
    reduced = check(loaded, DesignPreloads(TABLE_2, None, "test"), per_pose=False)
    with pytest.raises(ValueError, match="per_pose=True"):
        _ = reduced.grid_margins
    kept = check(loaded, DesignPreloads(TABLE_2, None, "test"))  # small: kept by default
    assert kept.grid_margins.forces.shape == (kept.grid_size, 3)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("ordered", [False, True])
def test_kernel_reductions_are_numpys_of_its_arrays(backend: str, ordered: bool) -> None:
    """Chunked (7 poses a chunk), split in the middle of a chunk: the least forces and their
    poses of each part equal numpy's of the kernel's own per-pose arrays, kept or not."""
    loaded = spec_from_dict(ORIENTED)
    spec = loaded.spec
    task, poses, grid = task_with_boundary(loaded, "check")
    home = np.array([0.01, 0.0, 0.0])
    arguments = (
        robot_of(spec), poses, home, home_spring_angles(spec, home), np.ones(3), TABLE_2,
        wrench_set_of(spec), np.array([[0.0, 0.0, 1.73], [1.0, -1.0, 0.5]]),
    )  # fmt: skip
    options = {"threshold": 1.0, "ordered": ordered, "chunk": 7, "split": grid - 3}
    full = check_kernel(*arguments, **options, backend=backend)
    reduced = check_kernel(*arguments, **options, backend=backend, per_pose=False)
    rows = np.concatenate([full.worst_force[None], full.case_forces])  # (1 + C, N, 3)
    for part, span in enumerate((slice(0, grid - 3), slice(grid - 3, None))):
        least = rows[:, span].min(axis=1)
        where = np.argmin(rows[:, span], axis=1) + span.indices(len(poses))[0]
        for out in (full, reduced):
            np.testing.assert_array_equal(out.least_force[part], least)
            np.testing.assert_array_equal(out.least_index[part], where)
    signs = np.sign(full.det).astype(np.int8)
    np.testing.assert_array_equal(full.det_sign, signs)
    assert reduced.det_sign is None  # only the range: no byte a pose
    assert full.det_sign_range == reduced.det_sign_range == (signs.min(), signs.max())
    with_signs = check_kernel(*arguments, **options, backend=backend, per_pose=False, signs=True)
    np.testing.assert_array_equal(with_signs.det_sign, signs)
    assert reduced.worst_force is None and reduced.case_forces is None and reduced.det is None
    assert (full.set_scale, full.case_scales) == (reduced.set_scale, reduced.case_scales)


@pytest.mark.skipif(not compiled.available(), reason="needs numba")
def test_both_kernels_find_the_same_least_poses() -> None:
    loaded = spec_from_dict(ORIENTED)
    numpy_check, numpy_reduced = _both(ORIENTED, TABLE_2, "numpy")
    numba_check, numba_reduced = _both(ORIENTED, TABLE_2, "numba")
    del loaded
    for first, second in ((numpy_check, numba_check), (numpy_reduced, numba_reduced)):
        np.testing.assert_array_equal(first.evaluation.worst_index, second.evaluation.worst_index)
        np.testing.assert_allclose(
            first.evaluation.min_actuator_force, second.evaluation.min_actuator_force, rtol=1e-12
        )
        np.testing.assert_array_equal(first.evaluation.det_sign, second.evaluation.det_sign)
        assert first.evaluation.det_sign_range == second.evaluation.det_sign_range


def test_the_boundary_is_stored_after_the_grid() -> None:
    """``task_with_boundary``'s poses: the grid, then the boundary at every orientation, as
    concatenated, in the grid's own array (no copy of it)."""
    loaded = spec_from_dict(ORIENTED)
    workspace = loaded.spec.task.workspace
    task, poses, grid = task_with_boundary(loaded, "check")
    assert np.shares_memory(poses, task.poses)
    alone = workspace_grid(
        workspace.region, workspace.resolution, task.orientations
    )  # as before, without the boundary
    np.testing.assert_array_equal(poses, np.concatenate([alone.poses, workspace_edge(workspace)]))
    assert grid == len(alone)


def test_the_command_line_keeps_every_pose_for_a_map(tmp_path: Any) -> None:
    """A grid beyond the limit (lowered to 10 poses here): the JSON report holds no margin map
    and is the same with ``--map``, which writes every grid pose's margin."""
    from typer.testing import CliRunner

    from preloadcli.cli import app

    spec = tmp_path / "disk.yaml"
    spec.write_text(yaml.safe_dump(ORIENTED))
    base = ["check", str(spec), "--preloads", "0.6048,0.8102,0.9913", "--no-certify"]
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr("preloadcli.analysis.verification.PER_POSE_LIMIT", 10)
        patch.setattr("preloadcli.reports.convert.MARGIN_MAP_JSON_LIMIT", 10)
        plain = CliRunner().invoke(app, [*base, "-o", str(tmp_path / "a.json")])
        mapped = CliRunner().invoke(
            app, [*base, "-o", str(tmp_path / "b.json"), "--map", str(tmp_path / "map.csv")]
        )
    assert plain.exit_code == mapped.exit_code == 0, (plain.output, mapped.output)
    assert (tmp_path / "a.json").read_text() == (tmp_path / "b.json").read_text()
    assert '"margin_map": null' in (tmp_path / "a.json").read_text()
    rows = (tmp_path / "map.csv").read_text().splitlines()
    grid = spec_from_dict(ORIENTED)
    assert len(rows) == 1 + len(task_with_boundary(grid, "check")[0])  # header, every pose
