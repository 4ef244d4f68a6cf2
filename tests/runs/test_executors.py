"""The executors: results in order whatever ran them, timeouts, retries, lost workers, Ctrl-C;
and ``batch`` through them (``--timeout``, Ctrl-C writes what finished)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.errors import OptionError
from preloadcli.runs.executors import Execution, TaskFailure, run_tasks
from tests.conftest import ROOT, SPECS
from tests.executor_tasks import task

runner = CliRunner()

#: Every kind of task once, the long sleep past the timeout of the runs below.
ITEMS = [
    ("double", 1),
    ("sleep", 60),
    ("raise", 2),
    ("raise-once", 3),
    ("die-once", 4),
    ("double", 5),
]


def _check_outcomes(
    results: list[object], retries: int, local_pool: bool, execution: Execution
) -> None:
    assert results[0] == ("double", 2) and results[5] == ("double", 10)  # the others kept
    timeout = results[1]
    assert isinstance(timeout, TaskFailure) and timeout.kind == "timeout"
    assert timeout.attempts == 1  # a timeout is not run again
    assert timeout.seconds >= execution.timeout  # how long it ran (issue 23, item 4)
    error = results[2]
    assert isinstance(error, TaskFailure) and error.kind == "error"
    assert error.seconds > 0.0
    assert error.attempts == retries + 1 and "task 2 always fails" in error.message
    assert results[3] == ("raise-once", 3)  # retried, then it succeeds
    if local_pool:
        assert results[4] == ("die-once", 4)  # its worker was killed; run again elsewhere


def test_local_workers_keep_order_time_out_retry_and_survive_a_killed_worker(
    tmp_path: Path,
) -> None:
    """Two forkserver workers: a task past the timeout is killed and recorded, the others
    finish; a task that raises is retried, then recorded; one whose worker dies (SIGKILL) is
    run again; every result sits at its item's place."""
    seen: list[int] = []
    execution = Execution(jobs=2, timeout=1.0, retries=1)
    start = time.monotonic()
    results = run_tasks(task, str(tmp_path), ITEMS, execution, progress=lambda i, _: seen.append(i))
    assert time.monotonic() - start < 30  # the sleeping worker was stopped, not waited for
    _check_outcomes(results, retries=1, local_pool=True, execution=execution)
    assert sorted(seen) == list(range(len(ITEMS)))  # one progress call per task
    always = run_tasks(
        task, str(tmp_path), [("die", 7), ("double", 8)], Execution(jobs=2, retries=2)
    )
    assert always[1] == ("double", 16)
    assert isinstance(always[0], TaskFailure) and always[0].kind == "lost"
    assert always[0].attempts == 3 and "signal 9" in always[0].message


def test_this_process_times_out_and_retries_too(tmp_path: Path) -> None:
    """``jobs=1``: the interval timer stops the sleeping task; retries as in the workers (no
    worker to kill here: the fourth item is a plain one)."""
    items = [*ITEMS[:4], ("double", 4), ITEMS[5]]
    execution = Execution(jobs=1, timeout=0.5, retries=2)
    results = run_tasks(task, str(tmp_path), items, execution)
    _check_outcomes(results, retries=2, local_pool=False, execution=execution)
    assert results[4] == ("double", 8)


@pytest.mark.parametrize(
    ("arguments", "parameter"),
    [
        ({"jobs": 0}, "jobs"),
        ({"timeout": 0}, "timeout"),
        ({"retries": -1}, "retries"),
        ({"scheduler": " "}, "scheduler"),
    ],
)
def test_bad_executions_name_the_parameter(arguments: dict[str, object], parameter: str) -> None:
    with pytest.raises(OptionError) as raised:
        Execution(**arguments)  # type: ignore[arg-type]
    assert raised.value.parameter == parameter


def _batch_folder(root: Path, count: int) -> Path:
    folder = root / "specs"
    folder.mkdir()
    text = (SPECS / "wei-simaan-2010-path.yaml").read_text()
    for index in range(count):
        (folder / f"spec-{index:02d}.yaml").write_text(text)
    return folder


def test_batch_timeout_records_every_spec_and_writes_every_output(tmp_path: Path) -> None:
    """A time limit no spec can meet: each is an error that says so (exit 3), and the table,
    the JSON and the JUnit file are written."""
    folder = _batch_folder(tmp_path, 3)
    json_file, junit_file = tmp_path / "summary.json", tmp_path / "results.xml"
    result = runner.invoke(
        app,
        ["batch", str(folder), "--jobs", "2", "--timeout", "0.001"]
        + ["--json", str(json_file), "--junit", str(junit_file)],
    )
    assert result.exit_code == 3, result.stderr
    document = json.loads(json_file.read_text())
    assert [entry["verdict"] for entry in document["specs"]] == ["error"] * 3
    assert all("timed out after 0.001 s" in entry["message"] for entry in document["specs"])
    assert document["complete"] is True and document["not_run"] == []
    junit = ET.parse(junit_file).getroot()
    assert junit.get("errors") == "3"
    assert [error.get("type") for error in junit.iter("error")] == ["timeout"] * 3
    assert "3 specs: 0 pass, 0 fail, 3 error" in result.stdout
    # each spec ran until its timeout, and the JUnit file and the JSON say so (not 0.000)
    assert all(float(case.get("time", "0")) >= 0.001 for case in junit.iter("testcase"))
    assert all(seconds >= 0.001 for seconds in document["run"]["spec_seconds"].values())


@pytest.mark.skipif(not hasattr(os, "killpg"), reason="needs process groups")
def test_batch_ctrl_c_stops_cleanly_and_writes_what_finished(tmp_path: Path) -> None:
    """Ctrl-C at a terminal (SIGINT to the whole process group: the command, its fork server
    and its workers) during ``batch --jobs 2``: exit 130, no traceback, and the table, JSON and
    JUnit of the specs that had finished."""
    folder = _batch_folder(tmp_path, 40)
    json_file, junit_file = tmp_path / "summary.json", tmp_path / "results.xml"
    process = subprocess.Popen(
        [sys.executable, "-m", "preloadcli", "batch", str(folder), "--jobs", "2"]
        + ["--json", str(json_file), "--junit", str(junit_file)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        start_new_session=True,
    )
    assert process.stderr is not None
    lines = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        lines.append(line)
        if line.startswith("[2/40]") or not line:
            break
    os.killpg(process.pid, signal.SIGINT)
    out, err = process.communicate(timeout=60)
    stderr = "".join(lines) + err
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    document = json.loads(json_file.read_text())
    finished = len(document["specs"])
    assert document["complete"] is False and 2 <= finished < 40
    assert len(document["not_run"]) == 40 - finished
    assert all(entry["verdict"] == "pass" for entry in document["specs"])
    assert int(ET.parse(junit_file).getroot().get("tests", "0")) == finished
    assert f"{finished} specs: {finished} pass" in out
    assert f"interrupted: {finished} of 40 specs had finished" in stderr
