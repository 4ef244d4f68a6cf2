"""Input files: specs, CSV files of poses and ``--preloads`` reports are regular files within a
size limit (FIFOs, devices and huge files are refused before reading), ``-`` reads a spec from
standard input, and oversize cells and integers are one-line errors (issue 15)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.errors import SpecError
from preloadcli.spec import load_spec
from preloadcli.spec.files import MAX_CSV_BYTES, MAX_REPORT_BYTES, MAX_SPEC_BYTES
from preloadcli.tasks import csv_path
from tests.conftest import SPECS
from tests.fuzz.harness import bounded

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
PATH_TEXT = PATH_SPEC.read_text(encoding="utf-8")
HEADER = "x [mm], y [mm], theta [deg]\n"
runner = CliRunner()


def _not_regular(tmp_path: Path, kind: str) -> Path:
    """A FIFO, a character device or a folder, named like the file it stands in for."""
    if kind == "fifo":
        path = tmp_path / "input.yaml"
        os.mkfifo(path)
        return path
    if kind == "device":
        return Path("/dev/zero")
    path = tmp_path / "folder.yaml"
    path.mkdir()
    return path


def _huge(path: Path, size: int) -> Path:
    """A sparse file of ``size`` bytes (no disk space, and nothing should read it)."""
    with open(path, "wb") as stream:
        stream.truncate(size)
    return path


KINDS = {"fifo": "a named pipe (FIFO)", "device": "a character device", "folder": "a folder"}


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_spec_that_is_not_a_regular_file_is_refused(tmp_path: Path, kind: str) -> None:
    path = _not_regular(tmp_path, kind)
    with bounded(10), pytest.raises(SpecError) as info:  # bounded: a hang fails, not stalls
        load_spec(path)
    assert str(info.value) == f"{path}: is {KINDS[kind]}, not a regular file"


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_csv_that_is_not_a_regular_file_is_refused(tmp_path: Path, kind: str) -> None:
    path = _not_regular(tmp_path, kind)
    with bounded(10), pytest.raises(SpecError) as info:
        csv_path(path)
    assert str(info.value) == f"{path}: is {KINDS[kind]}, not a regular file"


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_preloads_report_that_is_not_a_regular_file_is_refused(tmp_path: Path, kind: str) -> None:
    path = _not_regular(tmp_path, kind)
    with bounded(20):
        result = runner.invoke(app, ["check", str(PATH_SPEC), "--preloads", str(path)])
    assert result.exit_code == 2, result.stderr
    assert result.stderr == f"error: --preloads {path}: is {KINDS[kind]}, not a regular file\n"


def test_files_over_their_size_limit_are_refused_before_reading(tmp_path: Path) -> None:
    """Sparse files one byte over each limit: refused from their size (reading them would
    take the limit's worth of memory first)."""
    spec = _huge(tmp_path / "big.yaml", MAX_SPEC_BYTES + 1)
    with pytest.raises(SpecError, match=r"big.yaml: 1.0 MB, larger than the limit of 1.0 MB"):
        load_spec(spec)
    poses = _huge(tmp_path / "big.csv", MAX_CSV_BYTES + 1)
    with pytest.raises(SpecError, match=r"larger than the limit of 268.4 MB for a CSV file"):
        csv_path(poses)
    report = _huge(tmp_path / "big.json", MAX_REPORT_BYTES + 1)
    result = runner.invoke(app, ["check", str(PATH_SPEC), "--preloads", str(report)])
    assert result.exit_code == 2
    assert "larger than the limit of 16.8 MB for a report" in result.stderr


def test_a_spec_on_standard_input(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """``-`` reads the spec from stdin; its CSV path is relative to the current folder and its
    messages name <stdin>."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "poses.csv").write_text(HEADER + "0, 0, 0\n1, 0, 0\n2, 0, 0\n")
    text = PATH_TEXT.replace(
        PATH_TEXT[PATH_TEXT.index("task:") : PATH_TEXT.index("method:")],
        "task:\n  path:\n    csv: poses.csv\n",
    )
    result = runner.invoke(app, ["solve", "-", "--format", "json"], input=text)
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["evaluated_poses"] == 3
    bad = runner.invoke(app, ["solve", "-"], input=text.replace("leg_length", "leg_lenght"))
    assert bad.exit_code == 2
    assert bad.stderr.startswith("error: <stdin>: robot.leg_lenght: unknown key")


def test_standard_input_is_read_to_the_spec_limit_only() -> None:
    result = runner.invoke(app, ["solve", "-"], input="#" * (2 * MAX_SPEC_BYTES))
    assert result.exit_code == 2
    assert result.stderr == ("error: <stdin>: larger than the limit of 1.0 MB for a spec\n")


def test_a_csv_cell_over_the_csv_field_limit_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "poses.csv"
    path.write_text(HEADER + "0, 0, 0\n" + "1" * 200_000 + ", 0, 0\n")
    with pytest.raises(SpecError) as info:
        csv_path(path)
    assert str(info.value) == f"{path}: line 3: field larger than field limit (131072)"


def test_a_5000_digit_csv_cell_is_refused_without_quoting_it(tmp_path: Path) -> None:
    path = tmp_path / "poses.csv"
    path.write_text(HEADER + "0, 0, 0\n" + "1" * 5000 + ", 0, 0\n")
    with pytest.raises(SpecError) as info:
        csv_path(path)
    assert str(info.value) == f"{path}: line 3, column x [mm]: must be a finite number, got inf"


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("1" * 5000, "line 8, column 15: an integer of more than 4300 digits; refused"),
        ("1" + "0" * 400, "robot.leg_length: expected a length such as \"50 mm\" or a number in m, "
         "got an integer of 401 digits (magnitude beyond 1e+12 m) (line 8)"),
    ],
)  # fmt: skip
def test_huge_integers_in_a_spec_are_one_line(tmp_path: Path, value: str, expected: str) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(PATH_TEXT.replace("leg_length: 50 mm", f"leg_length: {value}"))
    with pytest.raises(SpecError) as info:
        load_spec(path)
    assert str(info.value) == f"{path}: {expected}"


def test_a_huge_sample_count_is_refused_by_the_budget(tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(PATH_TEXT.replace("samples: 360", "samples: 1" + "0" * 400))
    result = runner.invoke(app, ["solve", str(path)])
    assert result.exit_code == 2
    assert "task: more than 1e400 poses exceeds the pose budget" in result.stderr


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"preloads": [' + "1" * 5000 + ", 1, 1]}", "an integer of more than 4300 digits"),
        ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
        ("\xff", "not UTF-8 text"),
        ('{"preloads": [1, 2', "Expecting"),
    ],
)
def test_broken_reports_are_one_line(tmp_path: Path, text: str, expected: str) -> None:
    report = tmp_path / "report.json"
    report.write_bytes(text.encode("latin-1"))
    result = runner.invoke(app, ["check", str(PATH_SPEC), "--preloads", str(report)])
    assert result.exit_code == 2
    assert result.stderr.startswith(f"error: --preloads {report}: not a JSON report (")
    assert expected in result.stderr and len(result.stderr.splitlines()) == 1
