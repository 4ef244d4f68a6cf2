"""The command line: reports, formats, output files, exit codes and bad input."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from tests.conftest import ROOT, SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
runner = CliRunner()


def _invoke(*args: str) -> tuple[int, str, str]:
    result = runner.invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_solve_prints_preloads_angles_and_margin() -> None:
    code, out, err = _invoke("solve", str(PATH_SPEC))
    assert code == 0, err
    for text in (
        "preload [N m]",
        "assembly angle [deg]",
        "min force [N]",
        "0.614844",
        "0.813739",
        "0.996471",
        "backlash-free",
    ):
        assert text in out


def test_solve_json_on_stdout_has_the_interface_fields() -> None:
    code, out, _ = _invoke("solve", str(PATH_SPEC), "--format", "json")
    assert code == 0
    document = json.loads(out)
    for name in (
        "home_pose",
        "preloads",
        "assembly_angles_deg",
        "min_actuator_force",
        "worst_pose",
        "max_wrench_norm",
        "cases",
        "backlash_free",
        "spec",
        "version",
    ):
        assert name in document
    assert document["backlash_free"] is True
    assert len(document["worst_pose"]) == 3 and len(document["worst_pose"][0]) == 3
    assert document["cases"][0]["max_scale"] > 1.0
    np_home = document["home_pose"]
    assert np_home == pytest.approx([0.01, 0.0, 0.0])
    assert document["spec"]["robot"]["base_radius"] == pytest.approx(0.1)


def test_solve_output_file_follows_suffix_and_is_complete(tmp_path: Path) -> None:
    target = tmp_path / "report.json"
    code, out, err = _invoke("solve", str(PATH_SPEC), "-o", str(target))
    assert code == 0
    assert out == ""
    assert "wrote" in err
    document = json.loads(target.read_text())
    assert document["command"] == "solve"
    markdown = tmp_path / "report.md"
    assert _invoke("solve", str(PATH_SPEC), "-o", str(markdown))[0] == 0
    assert markdown.read_text().startswith("# preload solve")
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_json_report_is_reproducible() -> None:
    first = _invoke("solve", str(PATH_SPEC), "--format", "json")[1]
    second = _invoke("solve", str(PATH_SPEC), "--format", "json")[1]
    assert first == second


def test_integrated_mode_is_labelled() -> None:
    code, out, _ = _invoke(
        "solve", str(PATH_SPEC), "--psi", "integrated", "--steps", "24", "--format", "json"
    )
    assert code == 0
    document = json.loads(out)
    assert document["psi_mode"] == "integrated"
    assert document["integration_steps"] == 24
    assert any("Diagnostic" in note for note in document["notes"])
    markdown = _invoke("solve", str(PATH_SPEC), "--psi", "integrated", "-f", "markdown")[1]
    assert "integrated psi (24 Euler steps, diagnostic)" in markdown


def _write_spec(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return path


def _paper_text() -> str:
    return PATH_SPEC.read_text()


def _assert_bad_input(path: Path, *needles: str) -> str:
    code, out, err = _invoke("solve", str(path))
    assert code == 2, (out, err)
    assert out == ""
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def test_bad_input_unreadable_yaml(tmp_path: Path) -> None:
    _assert_bad_input(_write_spec(tmp_path, "robot: [1, 2\nsprings: {"), "spec.yaml", "line")


def test_bad_input_missing_file(tmp_path: Path) -> None:
    _assert_bad_input(tmp_path / "nope.yaml", "nope.yaml")


def test_bad_input_unknown_key(tmp_path: Path) -> None:
    text = _paper_text().replace("leg_length:", "leg_lenght:")
    _assert_bad_input(_write_spec(tmp_path, text), "robot.leg_lenght", "leg_length")


def test_bad_input_missing_field(tmp_path: Path) -> None:
    text = _paper_text().replace("  epsilon: 1 N", "  stiffness: 2000 N/m")
    _assert_bad_input(_write_spec(tmp_path, text), "actuators.epsilon", "missing")


def test_bad_input_negative_length(tmp_path: Path) -> None:
    text = _paper_text().replace("leg_length: 50 mm", "leg_length: -50 mm")
    _assert_bad_input(_write_spec(tmp_path, text), "robot.leg_length", "> 0")


def test_bad_input_bad_unit(tmp_path: Path) -> None:
    text = _paper_text().replace("base_radius: 100 mm", "base_radius: 100 parsecs")
    _assert_bad_input(_write_spec(tmp_path, text), "robot.base_radius", "parsecs")


def test_bad_input_unreachable_pose(tmp_path: Path) -> None:
    text = _paper_text().replace("radius: 10 mm", "radius: 40 mm")
    line = _assert_bad_input(_write_spec(tmp_path, text), "pose", "cannot reach")
    assert " mm" in line and "leg " in line


def test_bad_input_zero_samples(tmp_path: Path) -> None:
    text = _paper_text().replace("samples: 360", "samples: 0")
    _assert_bad_input(_write_spec(tmp_path, text), "task.path.samples")


def test_bad_input_out_of_stroke(tmp_path: Path) -> None:
    text = _paper_text().replace(
        "working_mode: [-1, -1, -1]", "working_mode: [-1, -1, -1]\n  stroke: [-40 mm, 40 mm]"
    )
    _assert_bad_input(_write_spec(tmp_path, text), "slider", "robot.stroke")


def test_bad_option_exits_2() -> None:
    code, _, _ = _invoke("solve", str(PATH_SPEC), "--format", "pdf")
    assert code == 2


def test_output_into_missing_folder_is_bad_input(tmp_path: Path) -> None:
    code, _, err = _invoke("solve", str(PATH_SPEC), "-o", str(tmp_path / "no" / "r.json"))
    assert code == 2 and "does not exist" in err


def test_every_command_has_help() -> None:
    for command in ([], ["solve"], ["schema"]):
        result = runner.invoke(app, [*command, "--help"])
        assert result.exit_code == 0
        assert "Usage" in result.stdout


def test_schema_is_json() -> None:
    code, out, _ = _invoke("schema")
    assert code == 0
    assert "robot" in json.loads(out)["properties"]


def _installed_preload() -> str | None:
    """The ``preload`` console script next to this interpreter, if the package is installed."""
    candidate = Path(sys.executable).parent / ("preload.exe" if os.name == "nt" else "preload")
    return str(candidate) if candidate.exists() else shutil.which("preload")


def test_installed_entry_point_runs_the_bundled_spec(tmp_path: Path) -> None:
    """The README's main job through the installed ``preload`` script (not the test runner)."""
    script = _installed_preload()
    if script is None:
        pytest.skip("preloadcli is not installed (pip install '.[test]' installs the script)")
    done = subprocess.run(
        [script, "solve", str(PATH_SPEC), "--format", "json"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["backlash_free"] is True
    module = subprocess.run(
        [sys.executable, "-m", "preloadcli", "--version"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        check=False,
        timeout=60,
    )
    assert module.returncode == 0 and "preloadcli" in module.stdout


def test_output_with_an_unknown_suffix_is_bad_input(tmp_path: Path) -> None:
    code, _, err = _invoke("solve", str(PATH_SPEC), "-o", str(tmp_path / "report.pdf"))
    assert code == 2 and "--format" in err
    assert not (tmp_path / "report.pdf").exists()


def test_steps_without_integrated_psi_is_bad_input() -> None:
    code, _, err = _invoke("solve", str(PATH_SPEC), "--steps", "10")
    assert code == 2 and "--psi integrated" in err


def test_infeasible_solve_still_writes_a_report(tmp_path: Path) -> None:
    text = _paper_text().replace(
        "method: paper", "method: robust\nlimits:\n  max_spring_torque: 0.05 N*m"
    )
    spec = _write_spec(tmp_path, text)
    target = tmp_path / "out.json"
    code, _, err = _invoke("solve", str(spec), "-o", str(target))
    assert code == 1 and "infeasible" in err
    document = json.loads(target.read_text())
    assert document["feasible"] is False and document["passed"] is False
    assert "max_spring_torque" in document["message"]


def test_batch_output_folder_is_checked_before_running(tmp_path: Path) -> None:
    code, _, err = _invoke("batch", str(PATH_SPEC), "--json", str(tmp_path / "no" / "s.json"))
    assert code == 2 and "--json" in err


def test_task_errors_name_the_spec_file(tmp_path: Path) -> None:
    text = _paper_text().replace("radius: 10 mm", "radius: 40 mm")
    line = _assert_bad_input(_write_spec(tmp_path, text), "cannot reach")
    assert line.startswith(f"error: {tmp_path / 'spec.yaml'}: ")


def test_statics_scan_options_need_the_scan() -> None:
    singularity = SPECS / "wei-simaan-2010-singularity.yaml"
    code, _, err = _invoke("statics", str(singularity), "--orientation", "5 deg")
    assert code == 2 and "--locate-singularity" in err
