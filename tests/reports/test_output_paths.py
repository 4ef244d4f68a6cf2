"""Where outputs may go (issue 15): a folder, a device, an input of the run or another output
is refused before any work (exit 2, one line); a name too long for the file system too; a
temporary file left by a killed run is removed by the next write; and any unexpected exception
is one line ``internal error: ...`` with exit 3, never a traceback."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli import cli
from preloadcli.cli import app
from preloadcli.errors import SpecError
from preloadcli.reports.output import (
    TEMPORARY_PATTERN,
    atomic_path,
    check_output,
    remove_stale_temporaries,
    write_atomic,
)
from tests.conftest import ROOT, SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
DISK_SPEC = SPECS / "wei-simaan-2010-disk.yaml"
runner = CliRunner()


def _one_line_error(args: list[str], code: int = 2) -> str:
    result = runner.invoke(app, args)
    assert result.exit_code == code, (result.exit_code, result.stderr)
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


def _spec_copy(folder: Path, name: str = "spec.yaml") -> Path:
    spec = folder / name
    spec.write_text(PATH_SPEC.read_text().replace("samples: 360", "samples: 24"))
    return spec


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["solve", str(PATH_SPEC), "--no-certify", "-o", "{dir}"], "--output"),
        (["statics", str(PATH_SPEC), "-o", "{dir}"], "--output"),
        (["check", str(DISK_SPEC), "--preloads", "1,1,1", "--map", "{dir}"], "--map"),
        (["check", str(PATH_SPEC), "--preloads", "1,1,1", "--forces", "{dir}"], "--forces"),
        (["batch", str(PATH_SPEC), "--jobs", "1", "--json", "{dir}"], "--json"),
        (["batch", str(PATH_SPEC), "--jobs", "1", "--junit", "{dir}"], "--junit"),
        (["init", "{dir}", "--force"], "FILE"),
    ],
)
def test_an_output_that_is_a_folder_is_refused_before_any_work(
    args: list[str], option: str, tmp_path: Path
) -> None:
    line = _one_line_error([a.format(dir=tmp_path) for a in args])
    assert line == f"error: {option} {tmp_path}: is a folder, not a file"


def test_plot_into_a_file_or_onto_a_folder_named_like_a_figure(tmp_path: Path) -> None:
    spec = _spec_copy(tmp_path)
    line = _one_line_error(["solve", str(spec), "--no-certify", "--plot", str(spec)])
    assert "exists and is not a folder" in line
    (tmp_path / "figures" / "solve-robot.png").mkdir(parents=True)
    figures = tmp_path / "figures"
    line = _one_line_error(["solve", str(spec), "--no-certify", "--plot", str(figures)])
    assert line.startswith("error: --plot ") and "solve-robot.png: is a folder" in line


@pytest.mark.parametrize("spelling", ["same", "dotted", "symlink", "hardlink"])
def test_an_output_that_is_the_spec_is_refused_and_the_spec_kept(
    spelling: str, tmp_path: Path
) -> None:
    spec = _spec_copy(tmp_path, "s.json")  # a JSON spec is YAML too
    before = spec.read_bytes()
    (tmp_path / "sub").mkdir()
    target = {
        "same": spec,
        "dotted": tmp_path / "sub" / ".." / "s.json",
        "symlink": tmp_path / "link.json",
        "hardlink": tmp_path / "hard.json",
    }[spelling]
    if spelling == "symlink":
        target.symlink_to(spec)
    elif spelling == "hardlink":
        os.link(spec, target)
    line = _one_line_error(["solve", str(spec), "--no-certify", "-o", str(target)])
    assert "is the spec" in line and "would overwrite it" in line
    assert spec.read_bytes() == before


def test_check_outputs_that_are_its_inputs_or_each_other(tmp_path: Path) -> None:
    spec = _spec_copy(tmp_path)
    report = tmp_path / "r.json"
    solved = runner.invoke(app, ["solve", str(spec), "--no-certify", "-o", str(report)])
    assert solved.exit_code == 0, solved.stderr
    text = report.read_bytes()
    line = _one_line_error(["check", str(spec), "--preloads", str(report), "-o", str(report)])
    assert "is the --preloads report" in line
    assert report.read_bytes() == text
    disk = tmp_path / "disk.yaml"
    disk.write_text(DISK_SPEC.read_text())
    line = _one_line_error(["check", str(disk), "--preloads", "1,1,1", "--map", str(disk)])
    assert line.startswith("error: --map ") and "is the spec" in line
    out = tmp_path / "out.csv"
    line = _one_line_error(
        ["check", str(disk), "--preloads", "1,1,1", "--map", str(out), "-o", str(out)]
    )
    assert "is also --map" in line


def test_an_output_that_is_the_spec_csv_file_is_refused(tmp_path: Path) -> None:
    poses = tmp_path / "poses.csv"
    poses.write_text("x [mm], y [mm], theta [deg]\n0, 0, 0\n1, 0, 0\n")
    spec = tmp_path / "spec.yaml"
    text = PATH_SPEC.read_text()
    start = text.index("task:")
    end = text.index("method:")
    spec.write_text(text[:start] + "task:\n  path:\n    csv: poses.csv\n" + text[end:])
    line = _one_line_error(["solve", str(spec), "--no-certify", "-o", str(poses)])
    assert "task.path.csv" in line
    assert poses.read_text().startswith("x [mm]")


def test_batch_outputs_that_are_specs_of_the_batch(tmp_path: Path) -> None:
    spec = _spec_copy(tmp_path)
    line = _one_line_error(["batch", str(tmp_path), "--jobs", "1", "--junit", str(spec)])
    assert "is a spec of the batch" in line
    line = _one_line_error(
        ["batch", str(tmp_path), "--json", str(tmp_path / "a"), "--junit", str(tmp_path / "a")]
    )
    assert line.startswith("error: --json ") and "is also --junit" in line


@pytest.mark.parametrize(
    "name",
    ["a" * 300 + ".json", "sub/" + "b" * 256, ("c" * 255 + "/") * 20 + "r.json"],
)
def test_names_the_file_system_cannot_take(name: str, tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    line = _one_line_error(["solve", str(PATH_SPEC), "--no-certify", "-o", str(tmp_path / name)])
    assert line.startswith("error: --output ")
    assert any(words in line for words in ("too long", "does not exist")), line
    assert len(line) < 600


def test_devices_are_refused_and_links_to_files_followed(tmp_path: Path) -> None:
    line = _one_line_error(["solve", str(PATH_SPEC), "--no-certify", "-o", "/dev/null"])
    assert "not a regular file" in line
    real = tmp_path / "real.json"
    real.write_text("old\n")
    real.chmod(0o640)
    link = tmp_path / "link.json"
    link.symlink_to(real)
    write_atomic(link, "new\n")
    assert link.is_symlink() and real.read_text() == "new\n"
    assert oct(real.stat().st_mode & 0o777) == oct(0o640)  # the old file's permissions kept


def test_a_long_name_still_gets_a_temporary_file_beside_it(tmp_path: Path) -> None:
    name = "é" * 120 + ".json"  # 245 bytes: the name fits, ".NAME.preload-PID..." would not
    write_atomic(tmp_path / name, "{}\n")
    assert (tmp_path / name).read_text() == "{}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


_KILLED_WRITER = textwrap.dedent(
    """
    import sys, time
    from preloadcli.reports.output import atomic_path
    with atomic_path(sys.argv[1]) as temporary:
        temporary.write_text("partial")
        print(temporary, flush=True)
        time.sleep(60)
    """
)


def test_a_temporary_file_of_a_killed_run_is_removed_by_the_next_write(tmp_path: Path) -> None:
    target = tmp_path / "report.json"
    with subprocess.Popen(
        [sys.executable, "-c", _KILLED_WRITER, str(target)],
        stdout=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    ) as writer:
        assert writer.stdout is not None
        temporary = Path(writer.stdout.readline().strip())
        writer.send_signal(signal.SIGKILL)
        writer.wait(timeout=30)
    match = TEMPORARY_PATTERN.match(temporary.name)
    assert temporary.exists() and match is not None and int(match["pid"]) == writer.pid
    assert temporary.name.startswith(".report.json.preload-")
    ours = tmp_path / f".other.json.preload-{os.getpid()}.abcdefgh.tmp"  # a live writer's
    ours.write_text("in progress")
    unrelated = tmp_path / ".notes.tmp"
    unrelated.write_text("not ours")
    write_atomic(tmp_path / "summary.json", "{}\n")  # any later write into the folder
    assert not temporary.exists()
    assert ours.exists() and unrelated.exists() and not target.exists()
    assert remove_stale_temporaries(tmp_path) == []


def test_check_output_accepts_a_new_file_and_an_old_one(tmp_path: Path) -> None:
    assert check_output(tmp_path / "new.json") == (tmp_path / "new.json").resolve()
    (tmp_path / "old.json").write_text("x")
    assert check_output(tmp_path / "old.json", inputs=[("the spec", PATH_SPEC)]).exists()
    with atomic_path(tmp_path / "old.json") as temporary:
        assert temporary.parent == tmp_path and TEMPORARY_PATTERN.match(temporary.name)
        temporary.write_text("y")
    assert (tmp_path / "old.json").read_text() == "y"


# --- unexpected exceptions ----------------------------------------------------------------------


@pytest.mark.parametrize("kind", [ZeroDivisionError, KeyError, OSError, MemoryError])
def test_an_unexpected_exception_is_one_line_and_exit_3(
    kind: type[Exception], monkeypatch: pytest.MonkeyPatch
) -> None:
    from preloadcli import analysis

    def broken(*args: object, **kwargs: object) -> None:
        raise kind("something\nwent wrong")

    monkeypatch.setattr(analysis, "solve", broken)
    line = _one_line_error(["solve", str(PATH_SPEC), "--no-certify"], code=3)
    assert line.startswith(f"internal error: {kind.__name__}: ")
    assert "something\\nwent wrong" in line and cli.TRACEBACK_VARIABLE in line


def test_the_traceback_only_when_asked_for(monkeypatch: pytest.MonkeyPatch) -> None:
    from preloadcli import analysis

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("boom")

    monkeypatch.setattr(analysis, "statics_study", broken, raising=False)
    monkeypatch.setattr("preloadcli.analysis.studies.statics_study", broken)
    monkeypatch.setenv(cli.TRACEBACK_VARIABLE, "1")
    result = runner.invoke(app, ["statics", str(PATH_SPEC)])
    assert result.exit_code == 3
    assert "Traceback" in result.stderr and "internal error: RuntimeError: boom" in result.stderr


def test_an_exception_outside_the_commands_is_exit_3(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def broken() -> None:
        raise LookupError("outside")

    monkeypatch.setattr(cli, "app", broken)
    with pytest.raises(SystemExit) as stopped:
        cli.main()
    assert stopped.value.code == 3
    assert capsys.readouterr().err.startswith("internal error: LookupError: outside")


def test_a_closed_standard_output_is_one_line_and_exit_2() -> None:
    with subprocess.Popen(
        [sys.executable, "-m", "preloadcli", "schema"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        cwd=ROOT,
    ) as process:
        assert process.stdout is not None and process.stderr is not None
        process.stdout.close()  # the reader goes away before the schema is written
        err = process.stderr.read().decode()
        assert process.wait(timeout=60) == 2, err
    assert err == "error: standard output was closed before the report was written whole\n"


def test_the_writer_names_its_option_in_every_refusal(tmp_path: Path) -> None:
    for option in ("--map", "FILE", "--junit"):
        with pytest.raises(SpecError, match=f"^{option} "):
            write_atomic(tmp_path, "x", option)
