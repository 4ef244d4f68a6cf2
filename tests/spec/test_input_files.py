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
from preloadcli.spec.text import MAX_QUOTED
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
    assert result.stderr == "error: <stdin>: larger than the limit of 1.0 MB for a spec\n"


@pytest.mark.parametrize(
    ("cell", "expected"),
    [
        ("1" * 200_000, "line 3: field larger than field limit (131072)"),  # csv.Error
        ("1" * 5000, "line 3, column x [mm]: must be a finite number, got inf"),  # not quoted
    ],
)
def test_oversize_csv_cells_are_one_line(tmp_path: Path, cell: str, expected: str) -> None:
    path = tmp_path / "poses.csv"
    path.write_text(HEADER + "0, 0, 0\n" + cell + ", 0, 0\n")
    with pytest.raises(SpecError) as info:
        csv_path(path)
    assert str(info.value) == f"{path}: {expected}"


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


def test_a_huge_sample_count_is_refused_by_the_spec(tmp_path: Path) -> None:
    """Counts are bounded (beyond 1e12 they overflow floats wherever they meet one)."""
    path = tmp_path / "spec.yaml"
    path.write_text(PATH_TEXT.replace("samples: 360", "samples: 1" + "0" * 400))
    result = runner.invoke(app, ["solve", str(path)])
    assert result.exit_code == 2
    assert result.stderr == (
        f"error: {path}: task.path.samples: must be <= 1000000000000, got "
        "1000000000000000000000000000000000000... (line 23)\n"
    )


def test_huge_counts_from_options_are_refused_by_the_budget() -> None:
    result = runner.invoke(app, ["solve", str(PATH_SPEC), "--psi", "integrated", "--steps",
                                 "1" + "0" * 400, "--method", "paper"])  # fmt: skip
    assert result.exit_code == 2
    assert "task: more than 1e308 poses exceeds the pose budget" in result.stderr
    result = runner.invoke(app, ["check", str(PATH_SPEC), "--preloads", "1,1,1",
                                 "--monte-carlo", "1" + "0" * 400])  # fmt: skip
    assert result.exit_code == 2
    assert result.stderr.startswith(
        "error: --monte-carlo 'more than 1e308': more than 1e308 wrenches at each of 360 poses"
    )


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


# --- CSV paths stay in the spec's folder --------------------------------------------------------

SECRET = "root:$6$saltsaltsalt$0123456789abcdefghijklmnopqrstuvwxyz:19000:0:99999:7:::"


def _csv_spec(folder: Path, csv: str, extra: str = "") -> Path:
    """The paper's path spec in ``folder`` with ``task.path.csv: csv``."""
    folder.mkdir(parents=True, exist_ok=True)
    task = PATH_TEXT[PATH_TEXT.index("task:") : PATH_TEXT.index("method:")]
    spec = folder / "spec.yaml"
    spec.write_text(
        PATH_TEXT.replace(task, f"task:\n  path:\n    csv: {json.dumps(csv)}\n{extra}"),
        encoding="utf-8",
    )
    return spec


@pytest.mark.parametrize("how", ["dotdot", "absolute", "symlink"])
def test_a_csv_path_outside_the_spec_folder_is_refused(tmp_path: Path, how: str) -> None:
    secret = tmp_path / "secret.csv"
    secret.write_text(SECRET + "\n")
    folder = tmp_path / "specs"
    folder.mkdir()
    name = {"dotdot": "../secret.csv", "absolute": str(secret), "symlink": "link.csv"}[how]
    if how == "symlink":
        (folder / "link.csv").symlink_to(secret)
    spec = _csv_spec(folder, name)
    result = runner.invoke(app, ["solve", str(spec)])
    assert result.exit_code == 2
    assert result.stderr == (
        f'error: {spec}: task.path.csv "{name}": the file is outside the spec\'s folder '
        f"{folder.resolve()} (it is {secret.resolve()}); move it into that folder or set "
        "task.path.allow_outside: true (or give --allow-outside)\n"
    )
    assert "root:" not in result.stderr


@pytest.mark.parametrize("how", ["option", "spec"])
def test_allow_outside_reads_it_and_quotes_at_most_40_characters(tmp_path: Path, how: str) -> None:
    secret = tmp_path / "secret.csv"
    secret.write_text(SECRET + "\n")
    extra = "    allow_outside: true\n" if how == "spec" else ""
    spec = _csv_spec(tmp_path / "specs", "../secret.csv", extra)
    options = ["--allow-outside"] if how == "option" else []
    result = runner.invoke(app, ["solve", str(spec), *options])
    assert result.exit_code == 2
    assert f'column 1 "{SECRET[:37]}...": expected a column name and a unit' in result.stderr
    assert SECRET[37:] not in result.stderr


def test_a_csv_path_may_use_dotdot_inside_the_folder(tmp_path: Path) -> None:
    folder = tmp_path / "specs"
    (folder / "sub").mkdir(parents=True)
    (folder / "poses.csv").write_text(HEADER + "0, 0, 0\n1, 0, 0\n")
    spec = _csv_spec(folder, "sub/../poses.csv")
    assert runner.invoke(app, ["solve", str(spec)]).exit_code == 0


def test_allow_outside_applies_to_a_csv_path_only() -> None:
    text = PATH_TEXT.replace("    samples: 360\n", "    samples: 360\n    allow_outside: true\n")
    result = runner.invoke(app, ["solve", "-"], input=text)
    assert result.exit_code == 2
    assert "task.path: allow_outside applies to a csv path only" in result.stderr


def test_process_environment_is_quoted_40_characters_at_most(tmp_path: Path) -> None:
    """/proc/self/environ (a regular file of size 0, NUL-separated) through --allow-outside:
    one line, quoting no more than 40 characters of it."""
    spec = _csv_spec(tmp_path, "/proc/self/environ")
    result = runner.invoke(app, ["check", str(spec), "--preloads", "1,1,1", "--allow-outside"])
    assert result.exit_code == 2 and len(result.stderr.splitlines()) == 1
    prefix = f"error: {spec}: /proc/self/environ: line 1, column 1 "
    assert result.stderr.startswith(prefix)
    quoted = result.stderr[len(prefix) :].split('": ')[0] + '"'
    assert len(quoted) <= MAX_QUOTED + 2, quoted  # and the two quotes
