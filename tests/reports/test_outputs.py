"""Outputs are whole or absent, and reproducible: an interrupted or failed run leaves no partial
report and no temporary file, a failing run leaves an existing report untouched, and the same
spec gives byte-identical JSON across runs and across ``batch --jobs``."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.errors import SpecError
from preloadcli.reports import output
from preloadcli.reports.output import write_atomic
from tests.conftest import SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
DISK_SPEC = SPECS / "wei-simaan-2010-disk.yaml"
runner = CliRunner()


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


@pytest.mark.parametrize("where", ["write", "fsync", "replace"])
@pytest.mark.parametrize("error", [OSError("disk full"), KeyboardInterrupt()])
def test_a_write_interrupted_anywhere_leaves_the_old_file_or_nothing(
    where: str, error: BaseException, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    old = tmp_path / "old.json"
    old.write_text("old report\n")
    new = tmp_path / "new.json"

    def fail(*args: Any, **kwargs: Any) -> None:
        raise error

    if where == "write":
        real_fdopen = os.fdopen

        def fdopen(*args: Any, **kwargs: Any) -> Any:
            stream = real_fdopen(*args, **kwargs)
            stream.write = fail  # type: ignore[method-assign]
            return stream

        monkeypatch.setattr(output.os, "fdopen", fdopen)
    else:
        monkeypatch.setattr(output.os, where, fail)
    expected = SpecError if isinstance(error, OSError) else type(error)  # disk full: exit 2
    for target in (old, new):
        with pytest.raises(expected):
            write_atomic(target, "x" * 100_000)
    assert old.read_text() == "old report\n"
    assert not new.exists()
    assert _leftovers(tmp_path) == []


def test_an_unwritable_folder_is_a_spec_error_and_leaves_nothing(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="does not exist"):
        write_atomic(tmp_path / "missing" / "report.json", "{}")
    assert list(tmp_path.iterdir()) == []


def test_a_crash_while_rendering_writes_no_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "report.json"
    target.write_text("previous\n")

    def broken(document: dict[str, Any]) -> str:
        raise RuntimeError("renderer crashed")

    monkeypatch.setattr(output, "to_json", broken)
    result = runner.invoke(app, ["solve", str(PATH_SPEC), "--no-certify", "-o", str(target)])
    assert result.exit_code == 3 and "Traceback" not in result.stderr
    assert result.stderr.splitlines()[-1].startswith("internal error: RuntimeError: renderer")
    assert target.read_text() == "previous\n"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize(
    "args",
    [
        ["solve", "{bad}", "-o", "{out}"],
        ["check", "{bad}", "--preloads", "1,1,1", "-o", "{out}"],
        ["statics", "{bad}", "-o", "{out}"],
        ["stiffness", "{bad}", "-o", "{out}"],
        ["check", str(PATH_SPEC), "--preloads", "1,1", "-o", "{out}"],
        ["check", str(PATH_SPEC), "--preloads", "1,1,1", "--map", "{out}"],  # a path: no map
        ["solve", str(PATH_SPEC), "--psi", "integrated", "--method", "robust", "-o", "{out}"],
    ],
)
def test_a_failing_run_leaves_an_existing_report_untouched(args: list[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(PATH_SPEC.read_text().replace("leg_length: 50 mm", "leg_length: -50 mm"))
    out = tmp_path / "report.json"
    out.write_text('{"previous": true}\n')
    filled = [a.format(bad=bad, out=out) for a in args]
    result = runner.invoke(app, filled)
    assert result.exit_code == 2, result.stderr
    assert result.stderr.startswith("error: ")
    assert out.read_text() == '{"previous": true}\n'
    assert _leftovers(tmp_path) == []


def _json(args: list[str]) -> str:
    result = runner.invoke(app, [*args, "--format", "json"])
    assert result.exit_code in (0, 1), result.stderr
    return result.stdout


@pytest.mark.parametrize(
    "args",
    [
        ["solve", str(PATH_SPEC)],
        ["solve", str(PATH_SPEC), "--method", "paper"],
        ["solve", str(DISK_SPEC), "--method", "robust"],
        [
            "check",
            str(DISK_SPEC),
            "-p",
            "0.6048,0.8102,0.9913",
            "--monte-carlo",
            "5",
            "--no-certify",
        ],
        ["statics", str(SPECS / "wei-simaan-2010-singularity.yaml"), "--locate-singularity"],
        ["stiffness", str(SPECS / "wei-simaan-2010-stiffness.yaml")],
    ],
)
def test_the_same_spec_gives_byte_identical_json(args: list[str]) -> None:
    first = _json(args)
    assert first == _json(args)
    # no run metadata in a report (settings such as analysis.certify.time_limit are spec)
    keys = _keys(json.loads(first))
    timings = {"time", "date", "seconds", "elapsed", "timestamp", "duration"}
    assert not keys & timings and not any(key.endswith(("_seconds", "_time")) for key in keys)


def _keys(document: Any) -> set[str]:
    """Every key of a JSON document, nested ones included."""
    if isinstance(document, dict):
        return set(document) | set().union(*(_keys(v) for v in document.values()))
    if isinstance(document, list):
        return set().union(*(_keys(v) for v in document)) if document else set()
    return set()


def _drop_timings(document: Any) -> Any:
    """The batch summary without its run metadata (the separate ``run`` field)."""
    assert "seconds" in document["run"]
    return {k: v for k, v in document.items() if k != "run"}


def test_batch_json_is_the_same_for_any_jobs_apart_from_timings(tmp_path: Path) -> None:
    """The JSON summary of every bundled spec is the same file for 1 and 2 jobs and again for
    1. The sampled verdicts (--no-certify) keep it to seconds; certified results are the same
    for any jobs by tests/runs/test_batch.py::test_two_jobs_give_the_same_results_as_one."""
    folder = tmp_path / "specs"
    shutil.copytree(SPECS, folder, ignore=shutil.ignore_patterns("*.json"))
    (folder / "broken.yaml").write_text("schema_version: 1\nrobot: [\n")
    summaries = []
    for jobs in ("1", "2", "1"):
        target = tmp_path / f"summary-{jobs}.json"
        result = runner.invoke(
            app,
            ["batch", str(folder), "--no-certify", "--jobs", jobs, "--json", str(target)],
            catch_exceptions=False,
        )
        assert result.exit_code == 2  # the broken spec
        summaries.append(target.read_text())
    documents = [_drop_timings(json.loads(text)) for text in summaries]
    assert documents[0] == documents[1] == documents[2]
    texts = [json.dumps(d, indent=2) for d in documents]
    assert texts[0] == texts[1]


def test_an_interrupt_right_after_the_temporary_is_created_leaves_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A Ctrl-C that reaches another thread is not held back by the signal mask and can
    interrupt the writer just after the temporary file exists (CI saw one left behind): the
    name is known before the file is created, so it is removed."""
    real_open = os.open

    def interrupted(path: Any, flags: int, mode: int = 0o777, **kwargs: Any) -> int:
        os.close(real_open(path, flags, mode, **kwargs))  # the file exists, then Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr(output.os, "open", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(tmp_path / "report.json", "{}")
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []
