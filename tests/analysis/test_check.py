"""`preload check`: the paper's verifications, Monte Carlo soundness, tightness, bad input."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import (
    DesignPreloads,
    build_model,
    check,
    home_spring_angles,
    preloads_from_text,
    solve,
)
from preloadcli.cli import app
from preloadcli.core.statics import wrench_rows
from preloadcli.errors import OptionError, SpecError
from preloadcli.spec import load_spec, spec_from_dict
from tests.conftest import SPECS, random_spec_base

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
DISK_SPEC = SPECS / "wei-simaan-2010-disk.yaml"
#: Wei & Simaan 2010, Table 2 [N m].
TABLE_2 = "0.6048,0.8102,0.9913"
runner = CliRunner()


def _check(*args: str) -> tuple[int, dict[str, Any] | None, str]:
    result = runner.invoke(app, ["check", *args, "--format", "json"])
    document = json.loads(result.stdout) if result.stdout.strip() else None
    return result.exit_code, document, result.stderr


def test_table_2_preloads_on_the_10_mm_circle_are_backlash_free() -> None:
    """Sec. 6.2.1: with the Table 2 preloads "all points along this path" are backlash-free."""
    code, document, _ = _check(str(PATH_SPEC), "--preloads", TABLE_2)
    assert code == 0
    assert document is not None and document["backlash_free"] is True
    assert document["failing_actuators"] == []
    assert min(document["min_actuator_force"]) > -1.0


def test_sec_6_2_2_two_mm_preloads_on_the_10_mm_circle(tmp_path: Path) -> None:
    """Sec. 6.2.2 / Fig. 9: the 2 mm circle's preloads on the 10 mm circle under
    [0, 0, 1.73 N m] leave actuators 1 and 2 in backlash and actuator 3 not.

    The 2 mm preloads are computed by `solve`, not typed in; they are mounted at the start of
    the traced 10 mm circle (the paper's reading: "used to trace the 10 mm circle").
    """
    solved = runner.invoke(
        app, ["solve", str(SPECS / "wei-simaan-2010-circle-2mm.yaml"), "--format", "json"]
    )
    assert solved.exit_code == 0
    preloads = ",".join(repr(v) for v in json.loads(solved.stdout)["preloads"])
    code, document, err = _check(str(PATH_SPEC), "--preloads", preloads)
    assert code == 1
    assert document is not None
    assert document["failing_actuators"] == [1, 2]
    case = next(c for c in document["cases"] if c["wrench"] == pytest.approx([0, 0, 1.73]))
    assert case["backlash_free"] is False
    forces = case["min_actuator_force"]
    assert forces[0] < -1.0 and forces[1] < -1.0 and forces[2] > -1.0
    assert [event["actuator"] for event in document["backlash"]] == [1, 2]
    assert "actuator 1" in err and "actuator 2" in err and "actuator 3" not in err


def test_table_2_preloads_over_the_whole_10_mm_disk(tmp_path: Path) -> None:
    """Sec. 6.2.2: "the robot has no backlash ... at all points within the workspace"."""
    target = tmp_path / "map.csv"
    code, document, _ = _check(str(DISK_SPEC), "--preloads", TABLE_2, "--map", str(target))
    assert code == 0
    assert document is not None and document["backlash_free"] is True
    assert document["task"]["grid_poses"] > 1000
    assert document["boundary_check"]["assumption_holds"] is True
    with target.open() as stream:
        rows = list(csv.reader(stream))
    assert rows[0][0] == "x [mm]" and len(rows) - 1 == document["task"]["grid_poses"]
    assert len(document["margin_map"]["margin"]) == document["task"]["grid_poses"]
    margins = np.array(document["margin_map"]["margin"])
    assert margins.min() >= min(document["min_actuator_force"]) + 1.0 - 1e-12


def _random_spec(rng: np.random.Generator) -> dict[str, Any]:
    """A random robot, a small circle it reaches, random springs, epsilon and wrench bound."""
    base, pose, gap = random_spec_base(rng)
    return {
        **base,
        "name": "random",
        "wrench": {
            "norm_bound": float(rng.uniform(0.1, 3.0)),
            "cases": [rng.normal(size=3).tolist()],
        },
        "task": {
            "path": {
                "circle": {
                    "center": pose[:2].tolist(),
                    "radius": float(0.05 * gap),
                },
                "orientation": float(pose[2]),
                "samples": 24,
            }
        },
    }


@pytest.mark.parametrize("seed", range(6))
def test_monte_carlo_never_beats_the_closed_form_and_comes_within_1_percent(seed: int) -> None:
    rng = np.random.default_rng(seed)
    loaded = spec_from_dict(_random_spec(rng))
    design = DesignPreloads(rng.uniform(-1.0, 2.0, 3), None, "random")
    result = check(loaded, design, monte_carlo=3000, seed=seed)
    mc = result.monte_carlo
    assert mc is not None and mc.sound
    closed = result.evaluation.min_actuator_force
    assert np.all(mc.lowest_force >= closed - 1e-9 * np.maximum(1, np.abs(closed)))
    # "within 1 %" of the closed-form worst case, measured on the scale of the wrench's share
    # of the force at the worst pose, bound * ||row_i(J^-T)|| (the closed-form value itself can
    # be near zero); with N samples on the sphere the expected gap is about 2/N of that scale.
    worst = result.evaluation.worst_pose
    psi_home = home_spring_angles(loaded.spec, result.home_pose)
    model = build_model(loaded.spec, worst, psi_home, ordered=False, springs_needed=False)
    rows = wrench_rows(model.j)[np.arange(3), np.arange(3)]
    spread = loaded.spec.wrench.bound * np.linalg.norm(rows, axis=-1)
    gap = mc.lowest_force - closed
    assert np.all(gap <= 0.01 * np.maximum(np.abs(closed), spread))


def _spec_with(path: Path, tmp_path: Path, edit: dict[str, Any]) -> Path:
    data = yaml.safe_load(path.read_text())
    for dotted, value in edit.items():
        node = data
        keys = dotted.split(".")
        for key in keys[:-1]:
            node = node[key]
        node[keys[-1]] = value
    target = tmp_path / f"edited-{len(list(tmp_path.iterdir()))}.yaml"
    target.write_text(yaml.safe_dump(data))
    return target


def test_max_wrench_norm_is_tight(tmp_path: Path) -> None:
    """Scaling the wrench bound to 1.001 x max_wrench_norm fails the check, 0.999 x passes."""
    code, document, _ = _check(str(PATH_SPEC), "--preloads", TABLE_2)
    assert code == 0 and document is not None
    bound = document["max_wrench_norm"]
    for factor, expected in ((1.001, 1), (0.999, 0)):
        spec = _spec_with(PATH_SPEC, tmp_path, {"wrench": {"norm_bound": factor * bound}})
        assert _check(str(spec), "--preloads", TABLE_2)[0] == expected


def test_case_max_scale_is_tight(tmp_path: Path) -> None:
    code, document, _ = _check(str(PATH_SPEC), "--preloads", TABLE_2)
    assert code == 0 and document is not None
    for case in document["cases"]:
        for factor, expected in ((1.001, 1), (0.999, 0)):
            wrench = [factor * case["max_scale"] * w for w in case["wrench"]]
            spec = _spec_with(
                PATH_SPEC, tmp_path, {"wrench": {"norm_bound": 0.0, "cases": [wrench]}}
            )
            assert _check(str(spec), "--preloads", TABLE_2)[0] == expected


def test_preloads_from_a_solve_report_carry_its_home_pose(tmp_path: Path) -> None:
    report = tmp_path / "solve.json"
    assert runner.invoke(app, ["solve", str(PATH_SPEC), "-o", str(report)]).exit_code == 0
    code, document, _ = _check(str(PATH_SPEC), "--preloads", str(report))
    assert code == 0 and document is not None
    solved = json.loads(report.read_text())
    assert document["preloads"] == solved["preloads"]
    assert document["home_pose"] == solved["home_pose"]
    assert document["min_actuator_force"] == pytest.approx(solved["min_actuator_force"])


def test_preloads_from_the_spec_design_section(tmp_path: Path) -> None:
    with_preloads = _spec_with(
        PATH_SPEC, tmp_path, {"design": {"preloads": [0.6048, 0.8102, 0.9913]}}
    )
    with_angles = _spec_with(
        PATH_SPEC,
        tmp_path,
        {"design": {"assembly_angles": ["34.653 deg", "46.421 deg", "56.797 deg"]}},
    )
    first = _check(str(with_preloads))
    second = _check(str(with_angles))
    assert first[0] == 0 and second[0] == 0
    assert first[1] is not None and second[1] is not None
    np.testing.assert_allclose(first[1]["preloads"], second[1]["preloads"], atol=1e-4)


def test_design_home_pose_changes_the_mounting(tmp_path: Path) -> None:
    """The same numbers stated at another home pose are different springs."""
    moved = _spec_with(
        PATH_SPEC,
        tmp_path,
        {"design": {"preloads": [0.6048, 0.8102, 0.9913], "home_pose": ["0 mm", "0 mm", 0]}},
    )
    code, document, _ = _check(str(moved))
    assert document is not None and document["home_pose"] == [0.0, 0.0, 0.0]
    baseline = _check(str(PATH_SPEC), "--preloads", TABLE_2)[1]
    assert baseline is not None
    assert document["min_actuator_force"] != pytest.approx(baseline["min_actuator_force"])


def test_preloads_text_with_units() -> None:
    parsed = preloads_from_text("600 mN*m, 0.8 N*m,1")
    np.testing.assert_allclose(parsed.preloads, [0.6, 0.8, 1.0])


@pytest.mark.parametrize("text", ["1,2", "a,b,c", "1,2,3,4", "1 N,2,3", "nan,1,1", ""])
def test_bad_preloads_option(text: str) -> None:
    with pytest.raises(OptionError, match="^preloads ") as raised:  # the API's own word
        preloads_from_text(text)
    assert "--" not in str(raised.value)  # the command line names its option
    code, _, err = _check(str(PATH_SPEC), "--preloads", text)
    assert code == 2 and "--preloads" in err and "Traceback" not in err


def test_missing_design_is_bad_input() -> None:
    code, _, err = _check(str(PATH_SPEC))
    assert code == 2 and "design" in err


def test_bad_report_file(tmp_path: Path) -> None:
    broken = tmp_path / "r.json"
    broken.write_text("{not json")
    assert _check(str(PATH_SPEC), "--preloads", str(broken))[0] == 2
    broken.write_text(json.dumps({"preloads": [1, 2]}))
    assert _check(str(PATH_SPEC), "--preloads", str(broken))[0] == 2
    assert _check(str(PATH_SPEC), "--preloads", str(tmp_path / "missing.json"))[0] == 2


def test_map_needs_a_workspace(tmp_path: Path) -> None:
    code, _, err = _check(str(PATH_SPEC), "--preloads", TABLE_2, "--map", str(tmp_path / "m.csv"))
    assert code == 2 and "--map" in err
    assert not (tmp_path / "m.csv").exists()


def test_unreachable_task_pose_is_bad_input(tmp_path: Path) -> None:
    far = _spec_with(PATH_SPEC, tmp_path, {"task.path.circle.radius": "40 mm"})
    code, _, err = _check(str(far), "--preloads", TABLE_2)
    assert code == 2 and "cannot reach" in err


def test_check_and_solve_agree_on_their_own_design() -> None:
    """Second method: check of solve's preloads reproduces solve's margins exactly."""
    loaded = load_spec(PATH_SPEC)
    solved = solve(loaded)
    checked = check(loaded, DesignPreloads(solved.preloads, solved.home_pose, "solve"))
    np.testing.assert_allclose(
        checked.evaluation.min_actuator_force, solved.evaluation.min_actuator_force, rtol=1e-12
    )
    assert checked.evaluation.max_wrench_norm == pytest.approx(solved.evaluation.max_wrench_norm)


def test_fast_check_equals_the_reference_evaluation() -> None:
    """`check` runs the fused kernel; `solve` verifies with the reference functions."""
    from preloadcli.analysis import (
        build_model,
        evaluate_design,
        evaluate_design_fast,
        wrench_set_of,
    )

    loaded = load_spec(DISK_SPEC)
    spec = loaded.spec
    result = check(loaded, preloads_from_text(TABLE_2))
    poses = result.evaluation.poses
    model = build_model(spec, poses, result.psi_home, ordered=False, springs_needed=False)
    reference = evaluate_design(
        model,
        np.asarray(spec.springs.stiffness),
        result.preloads,
        result.psi_home,
        wrench_set_of(spec),
        spec.actuators.epsilon,
        np.asarray(spec.wrench.cases),
    )
    fast = evaluate_design_fast(
        spec, poses, result.home_pose, result.psi_home, result.preloads, ordered=False, times=None
    )
    np.testing.assert_allclose(fast.forces, reference.forces, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fast.worst_wrench, reference.worst_wrench, rtol=1e-9, atol=1e-12)
    assert fast.max_wrench_norm == pytest.approx(reference.max_wrench_norm, rel=1e-9)


def test_a_report_of_another_robot_is_flagged(tmp_path: Path) -> None:
    report = tmp_path / "other.json"
    stiffness_spec = SPECS / "wei-simaan-2010-stiffness.yaml"
    assert runner.invoke(app, ["solve", str(stiffness_spec), "-o", str(report)]).exit_code == 0
    result = runner.invoke(app, ["check", str(PATH_SPEC), "--preloads", str(report)])
    assert "Warning: the springs of report" in result.stderr


MAGNITUDE = "got 1e+308 (magnitude beyond 1e+12 N m)"


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("text", "--preloads '1e308,1,1': torque 1 ('1e308'): expected a moment"),
        ("report", "error: --preloads {report}: preload 1: expected a moment"),
        ("design", "design.preloads[0]: expected a moment"),
        ("assembly", "spec design: preload 1: expected a moment"),
    ],
)
def test_preloads_from_every_source_have_the_same_range_check(
    tmp_path: Path, source: str, expected: str
) -> None:
    """1e308 N m is refused (exit 2, one line) whether typed, read from a report or the spec's
    design; it used to pass from a report and end in NaN rows or an inf JSON traceback."""
    report = tmp_path / "report.json"
    spec = tmp_path / "spec.yaml"
    text = PATH_SPEC.read_text(encoding="utf-8")
    options = ["--preloads", "1e308,1,1"]
    if source == "report":
        report.write_text(json.dumps({"preloads": [1e308, 1, 1], "home_pose": [0.01, 0, 0]}))
        options = ["--preloads", str(report)]
    elif source == "design":
        text += "design: {preloads: [1e308, 1, 1]}\n"
        options = []
    elif source == "assembly":  # each factor within range, the product not
        text = text.replace("stiffness: 1 N*m/rad", "stiffness: 1e12 N*m/rad")
        text += "design: {assembly_angles: [1e11 rad, 1 rad, 1 rad]}\n"
        options = []
    spec.write_text(text, encoding="utf-8")
    code, out, err = _check(str(spec), *options)
    assert code == 2 and out is None
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert expected.format(report=report) in err
    if source != "assembly":
        assert MAGNITUDE in err
    else:
        assert "got 1e+23 (magnitude beyond 1e+12 N m)" in err


def test_a_report_home_pose_is_range_checked(tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    report.write_text(json.dumps({"preloads": [1, 1, 1], "home_pose": [1e308, 0, 0]}))
    code, _, err = _check(str(PATH_SPEC), "--preloads", str(report))
    assert code == 2
    assert err.startswith(f"error: --preloads {report}: home_pose: x: expected a length")


@pytest.mark.parametrize("values", [[math.nan, 1, 1], [1, math.inf, 1], [1, 1], [[1, 1, 1]]])
def test_design_preloads_validate_themselves(values: list[float]) -> None:
    """The Python API gets the same check as every other source."""
    with pytest.raises(SpecError, match="^mine: "):
        DesignPreloads(np.array(values, dtype=object), None, "mine")


@pytest.mark.parametrize("command", ["check", "solve"])
def test_wrench_cases_count_against_the_pose_budget(command: str, tmp_path: Path) -> None:
    """check and solve keep an N x 3 array per wrench case: poses x cases must fit
    analysis.max_poses (20 000 cases x 20 000 poses used to allocate 9 GB)."""
    data = yaml.safe_load(PATH_SPEC.read_text(encoding="utf-8"))
    data["wrench"]["cases"] = [[0.1, 0.0, 0.01 * k] for k in range(50)]
    data["analysis"] = {"max_poses": 360 * 50 - 1}
    spec = tmp_path / "cases.yaml"
    spec.write_text(yaml.safe_dump(data), encoding="utf-8")
    options = ["--preloads", TABLE_2] if command == "check" else []
    result = runner.invoke(app, [command, str(spec), *options])
    assert result.exit_code == 2
    assert (
        f"task: 360 poses exceeds the pose budget of 359 (analysis.max_poses / 50: {command} "
        "keeps an N x 3 array of forces for each of the 50 wrench.cases"
    ) in result.stderr
    data["analysis"] = {"max_poses": 360 * 50}
    spec.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert runner.invoke(app, [command, str(spec), *options]).exit_code in (0, 1)
