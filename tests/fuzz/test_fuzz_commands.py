"""Fuzzing every command (solve, check, statics, stiffness, batch) with mutated bundled specs,
bad options, unreachable and singular tasks and huge sample counts: exit 0, 1 or 2 with short
messages, never a traceback, a warning or a hang (see :mod:`tests.fuzz.harness`)."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import event, given
from hypothesis import strategies as st
from hypothesis.control import currently_in_test_context

from preloadcli.spec.models import MAX_COUNT
from tests.fuzz.harness import (
    BUNDLED_DATA,
    FUZZ_BUDGET,
    assert_clean,
    dump,
    fuzz_settings,
    invoke,
    mutated_specs,
)

formats = st.sampled_from([[], ["--format", "json"], ["--format", "markdown"], ["-f", "text"]])
preload_texts = st.one_of(
    st.sampled_from(
        ["0.6048,0.8102,0.9913", "1,1,1", "0,0,0", "-1,-1,-1", "1e12,1e12,1e12", "1e13,0,0",
         "nan,1,1", "1,2", "a,b,c", "0.6 N*m,0.8 N*m,1 N*m", "1 N,1 N,1 N", ",,", "1,,1"]
    ),
    st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3).map(lambda v: ",".join(map(str, v))),
)  # fmt: skip


def _write(tmp: Path, document: Any, name: str = "spec.yaml") -> Path:
    path = tmp / name
    path.write_text(dump(document), encoding="utf-8")
    return path


def _run(args: list[str], allowed: tuple[int, ...] = (0, 1, 2)) -> Any:
    result = invoke(args)
    assert_clean(result, args, allowed)
    if currently_in_test_context():  # --hypothesis-show-statistics: how often each exit code
        event(f"{args[0]} exit {result.exit_code}")
    return result


@fuzz_settings(examples=120)
@given(
    document=mutated_specs(),
    method=st.sampled_from([[], ["--method", "paper"], ["--method", "robust"]]),
    extra=st.sampled_from(
        [[], ["--objective", "max_torque"], ["--objective", "sum"], ["--psi", "integrated"],
         ["--psi", "integrated", "--steps", "12"], ["--psi", "exact"]]
    ),
    report=formats,
)  # fmt: skip
def test_solve(
    document: Any, method: list[str], extra: list[str], report: list[str], tmp_path: Path
) -> None:
    _run(["solve", str(_write(tmp_path, document)), *method, *extra, *report])


@fuzz_settings(examples=120)
@given(
    document=mutated_specs(),
    preloads=st.one_of(st.just(None), preload_texts, preload_texts),
    monte_carlo=st.sampled_from([0, 0, 1, 3]),
    report=formats,
)
def test_check(
    document: Any, preloads: str | None, monte_carlo: int, report: list[str], tmp_path: Path
) -> None:
    args = ["check", str(_write(tmp_path, document)), "--monte-carlo", str(monte_carlo), *report]
    if preloads is not None:
        args += ["--preloads", preloads]
    result = _run(args)
    if result.exit_code == 1 and "backlash possible" in result.stderr:
        assert "under" in result.stderr  # the report names the wrench


@fuzz_settings(examples=60)
@given(
    document=mutated_specs(),
    options=st.sampled_from(
        [[], ["--warn-condition", "10"], ["--warn-condition", "0.5"], ["--warn-condition", "nan"],
         ["--locate-singularity", "--resolution", "2 mm"],
         ["--locate-singularity", "--resolution", "1e-6 mm"],
         ["--locate-singularity", "--resolution", "-1 mm"],
         ["--locate-singularity", "--resolution", "5 deg"],
         ["--locate-singularity", "--resolution", "3 mm", "--orientation", "30 deg"],
         ["--locate-singularity", "--resolution", "3 mm", "--orientation", "1e13 rad"]]
    ),
    report=formats,
)  # fmt: skip
def test_statics(document: Any, options: list[str], report: list[str], tmp_path: Path) -> None:
    _run(["statics", str(_write(tmp_path, document)), *options, *report])


@fuzz_settings(examples=60)
@given(
    document=mutated_specs(["wei-simaan-2010-stiffness.yaml", "wei-simaan-2010-path.yaml"]),
    vertex_map=st.sampled_from(["paper", "least_squares"]),
    report=formats,
)
def test_stiffness(document: Any, vertex_map: str, report: list[str], tmp_path: Path) -> None:
    _run(["stiffness", str(_write(tmp_path, document)), "--vertex-map", vertex_map, *report])


@fuzz_settings(examples=20)
@given(
    documents=st.lists(mutated_specs(), min_size=1, max_size=3),
    mode=st.sampled_from(["auto", "solve", "check"]),
)
def test_batch(documents: list[Any], mode: str, tmp_path: Path) -> None:
    """A folder of mutated specs; batch's internal-error code 3 must never appear."""
    folder = tmp_path / "specs"
    folder.mkdir(exist_ok=True)
    for old in folder.iterdir():
        old.unlink()
    for index, document in enumerate(documents):
        _write(folder, document, f"spec{index}.yaml")
    summary = tmp_path / "summary.json"
    args = ["batch", str(folder), "--mode", mode, "--jobs", "1", "--json", str(summary)]
    _run(args)
    assert all(entry["exit_code"] != 3 for entry in json.loads(summary.read_text())["specs"])


# --- huge sample counts are refused by the pose budget, naming it ---------------------------

HUGE = st.sampled_from([FUZZ_BUDGET + 1, 10**7, 10**9, 10**15, 10**30, 10**400])


def _huge(kind: str, count: int) -> tuple[dict[str, Any], list[str]]:
    """A bundled spec (or options) asking for ``count`` of something."""
    if kind in ("samples", "steps"):
        document = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-path.yaml"])
        if kind == "samples":
            document["task"]["path"]["samples"] = count
            return document, []
        return document, ["--psi", "integrated", "--steps", str(count)]
    document = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-disk.yaml"])
    workspace = document["task"]["workspace"]
    if kind == "orientations":
        workspace["orientation"] = {"min": "-1 deg", "max": "1 deg", "samples": count}
    elif kind == "boundary":
        workspace["boundary_samples"] = count
    elif kind == "resolution":
        workspace["resolution"] = f"{10 / count**0.5:.6g} mm"  # about pi * count grid poses
    elif kind == "cases":  # wrench cases x poses against the budget (distinct: no aliases)
        document = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-path.yaml"])
        cases = min(count, 2000)
        document["wrench"]["cases"] = [[0.1, 0.0, 1e-4 * k] for k in range(cases)]
        document["task"]["path"]["samples"] = max(2, FUZZ_BUDGET // cases + 1)
        return document, []
    elif kind == "polygon":  # a sliver: small area, big bounding box
        del workspace["disk"]
        workspace["polygon"] = {"vertices": [[0, 0], [0.01, 0.01], [0.01, 0.0100001]]}
        workspace["resolution"] = f"{0.01 / count**0.5:.6g} m"
    return document, []


@fuzz_settings(examples=40)
@given(
    kind=st.sampled_from(
        ["samples", "steps", "orientations", "boundary", "resolution", "polygon", "monte-carlo",
         "singularity-scan", "cases"]
    ),
    count=HUGE,
    command=st.sampled_from(["solve", "check", "statics", "stiffness"]),
)  # fmt: skip
def test_huge_counts_are_refused_by_the_pose_budget(
    kind: str, count: int, command: str, tmp_path: Path
) -> None:
    if kind in ("resolution", "polygon", "singularity-scan"):
        count = min(count, 10**15)  # finer grids are refused as below 1e-12 m anyway
    document, options = _huge(kind, count)
    if kind == "monte-carlo":
        command, options = "check", ["--monte-carlo", str(count)]
    if kind == "singularity-scan":
        command = "statics"
        options = ["--locate-singularity", "--resolution", f"{100 / count**0.5:.6g} mm"]
    if kind == "steps" or (kind == "cases" and command in ("statics", "stiffness")):
        command = "solve"  # statics and stiffness do not evaluate wrench cases
    if command == "check":
        options += ["--preloads", "1,1,1"]
    if command == "stiffness":
        document["actuators"]["stiffness"] = "2000 N/m"
    args = [command, str(_write(tmp_path, document)), *options]
    result = _run(args, allowed=(2,))
    bound = f"must be <= {MAX_COUNT}"  # the spec's bound on any count (beyond it: overflow)
    assert "raise analysis.max_poses" in result.stderr or bound in result.stderr, result.stderr


# --- unreachable, singular, out-of-stroke and degenerate tasks -------------------------------


@fuzz_settings(examples=80)
@given(
    radius=st.floats(1e-6, 0.2) | st.floats(1e-3, 0.03),
    center=st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)),
    orientation=st.floats(-3.2, 3.2),
    modes=st.tuples(*[st.sampled_from([-1, 1])] * 3),
    stroke=st.one_of(st.none(), st.tuples(st.floats(-0.1, 0.0), st.floats(0.0, 0.1))),
    command=st.sampled_from(["solve", "check", "statics"]),
)
def test_unreachable_and_singular_tasks(
    radius: float,
    center: tuple[float, float],
    orientation: float,
    modes: tuple[int, int, int],
    stroke: tuple[float, float] | None,
    command: str,
    tmp_path: Path,
) -> None:
    document = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-path.yaml"])
    document["robot"]["working_mode"] = list(modes)
    if stroke is not None and stroke[0] < stroke[1]:
        document["robot"]["stroke"] = list(stroke)
    path = document["task"]["path"]
    path["circle"] = {"center": list(center), "radius": radius}
    path["orientation"] = orientation
    path["samples"] = 36
    options = ["--preloads", "1,1,1"] if command == "check" else []
    result = _run([command, str(_write(tmp_path, document)), *options])
    if result.exit_code == 2:
        assert any(
            word in result.stderr for word in ("cannot reach", "singular", "stroke", "error: ")
        )


@pytest.mark.parametrize(
    "task",
    [
        {"path": {"polyline": {"waypoints": [[0, 0]]}}},
        {"path": {"polyline": {"waypoints": []}}},
        {"path": {"segment": {"start": [0, 0], "end": [0, 0]}}},
        {"path": {"circle": {"radius": 0}}},
        {"path": {"csv": "missing.csv"}},
        {"path": {"csv": "empty.csv"}},
        {"path": {"csv": "header.csv"}},
        {"path": {"csv": "huge.csv"}},
        {"path": {}},
        {"workspace": {"polygon": {"vertices": [[0, 0], [1e-3, 0], [2e-3, 0]]},
                       "resolution": 1e-3}},
        {"workspace": {"polygon": {"vertices": [[1e-4, 1e-4], [2e-4, 1e-4], [1e-4, 2e-4]]},
                       "resolution": 1e-3}},
        {"workspace": {"disk": {"radius": 0.01}, "resolution": 0.001,
                       "orientation": {"min": 0, "max": 0, "samples": 3}}},
    ],
)  # fmt: skip
@pytest.mark.parametrize("command", ["solve", "check", "statics"])
def test_empty_and_degenerate_tasks(task: dict[str, Any], command: str, tmp_path: Path) -> None:
    (tmp_path / "empty.csv").write_text("")
    (tmp_path / "header.csv").write_text("x [mm], y [mm], theta [deg]\n")
    (tmp_path / "huge.csv").write_text("x [mm], y [mm], theta [deg]\n1e300,0,0\n1e300,1,0\n")
    document = copy.deepcopy(BUNDLED_DATA["wei-simaan-2010-path.yaml"])
    document["task"] = task
    options = ["--preloads", "1,1,1"] if command == "check" else []
    _run([command, str(_write(tmp_path, document)), *options])
