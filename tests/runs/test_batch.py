"""``preload batch``: discovery, verdicts, exit codes, summary, JSON, JUnit, and --jobs."""

from __future__ import annotations

import dataclasses
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli import analysis
from preloadcli.cli import app
from preloadcli.errors import SpecError
from preloadcli.runs.batch import BatchResult, discover_specs, run_batch
from tests.conftest import SPECS

runner = CliRunner()

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
SMALL_CIRCLE_SPEC = SPECS / "wei-simaan-2010-circle-2mm.yaml"

#: What the batch of :func:`folder` must say about each spec.
EXPECTED = {
    "bad.yaml": "error",
    "good-10mm.yaml": "pass",
    "nested/good-2mm.yml": "pass",
    "unpreloaded.yaml": "fail",
}


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two good specs (one in a subfolder, as .yml), a failing design and an invalid spec.

    The failing design is the paper's 10 mm circle checked with no preload at all: under the
    worst admissible wrench every actuator force falls far below -epsilon. Also a schema file
    and a hidden folder, which a folder argument must not pick up.
    """
    root = tmp_path_factory.mktemp("batch")
    (root / "nested").mkdir()
    (root / ".hidden").mkdir()
    paper = PATH_SPEC.read_text()
    (root / "good-10mm.yaml").write_text(paper)
    (root / "nested" / "good-2mm.yml").write_text(SMALL_CIRCLE_SPEC.read_text())
    (root / "unpreloaded.yaml").write_text(paper + "design:\n  preloads: [0.0, 0.0, 0.0]\n")
    (root / "bad.yaml").write_text(paper.replace("leg_length: 50 mm", "leg_length: -50 mm"))
    (root / "spec.schema.json").write_text("{}")
    (root / ".hidden" / "ignored.yaml").write_text("not: a spec")
    return root


def _verdicts(result: BatchResult, root: Path) -> dict[str, str]:
    return {Path(o.path).relative_to(root).as_posix(): o.verdict for o in result.outcomes}


@pytest.fixture(scope="module")
def cli_run(folder: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    """``preload batch FOLDER --jobs 1 --json --junit``, run once for the tests below."""
    out = tmp_path_factory.mktemp("out")
    json_file, junit_file = out / "summary.json", out / "results.xml"
    result = runner.invoke(
        app,
        ["batch", str(folder), "--jobs", "1", "--json", str(json_file), "--junit", str(junit_file)],
    )
    return {
        "code": result.exit_code,
        "stdout": result.stdout,
        "stderr": result.stderr,
        "json": json.loads(json_file.read_text()),
        "junit": ET.parse(junit_file).getroot(),
    }


def test_batch_exit_code_is_2_with_an_invalid_spec(cli_run: dict[str, object]) -> None:
    assert cli_run["code"] == 2, cli_run["stderr"]


def test_batch_summary_table_says_each_verdict(folder: Path, cli_run: dict[str, object]) -> None:
    stdout = str(cli_run["stdout"])
    rows = {}
    for line in stdout.splitlines():
        fields = line.split()
        if fields and fields[0].startswith(str(folder)):
            rows[Path(fields[0]).relative_to(folder).as_posix()] = fields[1]
    assert rows == EXPECTED
    assert "4 specs: 2 pass, 1 fail, 1 error" in stdout
    assert "Traceback" not in str(cli_run["stderr"])


def test_batch_reports_progress_and_messages_on_stderr(
    folder: Path, cli_run: dict[str, object]
) -> None:
    stderr = str(cli_run["stderr"])
    for index in range(1, 5):
        assert f"[{index}/4] " in stderr
    assert f"[4/4] {(folder / 'unpreloaded.yaml').as_posix()}: fail" in stderr
    assert f"{(folder / 'bad.yaml').as_posix()}: error: robot.leg_length: must be > 0" in stderr
    assert "backlash possible: actuator(s) 1, 2, 3" in stderr


def test_batch_json_says_exactly_that(folder: Path, cli_run: dict[str, object]) -> None:
    document = cli_run["json"]
    assert isinstance(document, dict)
    specs = {Path(s["path"]).relative_to(folder).as_posix(): s for s in document["specs"]}
    assert {name: s["verdict"] for name, s in specs.items()} == EXPECTED
    assert [s["path"] for s in document["specs"]] == sorted(s["path"] for s in document["specs"])
    assert {name: s["exit_code"] for name, s in specs.items()} == {
        "bad.yaml": 2,
        "good-10mm.yaml": 0,
        "nested/good-2mm.yml": 0,
        "unpreloaded.yaml": 1,
    }
    assert {name: s["mode"] for name, s in specs.items()} == {
        "bad.yaml": None,  # could not be read far enough to choose
        "good-10mm.yaml": "solve",
        "nested/good-2mm.yml": "solve",
        "unpreloaded.yaml": "check",
    }
    assert specs["bad.yaml"]["preloads"] is None and specs["bad.yaml"]["min_margin"] is None
    assert "robot.leg_length" in specs["bad.yaml"]["message"]
    assert specs["unpreloaded.yaml"]["preloads"] == [0.0, 0.0, 0.0]
    assert specs["unpreloaded.yaml"]["min_margin"] < 0
    assert specs["good-10mm.yaml"]["min_margin"] > 0
    assert all(t >= 0 for t in document["run"]["spec_seconds"].values())
    assert len(document["run"]["spec_seconds"]) == 4
    assert document["totals"] == {"specs": 4, "pass": 2, "fail": 1, "error": 1, "exit_code": 2}


def test_batch_margin_and_preloads_agree_with_solve(
    folder: Path, cli_run: dict[str, object]
) -> None:
    """Cross-check against ``preload solve --format json`` of the same spec: the batch's
    preloads are the report's, its margin the least force (worst wrench or any case) + epsilon."""
    document = cli_run["json"]
    assert isinstance(document, dict)
    entry = next(s for s in document["specs"] if s["path"].endswith("good-10mm.yaml"))
    solved = runner.invoke(app, ["solve", str(folder / "good-10mm.yaml"), "--format", "json"])
    report = json.loads(solved.stdout)
    case_forces = [force for case in report["cases"] for force in case["min_actuator_force"]]
    least = min(report["min_actuator_force"] + case_forces)
    assert entry["preloads"] == pytest.approx(report["preloads"], rel=1e-12)
    assert entry["min_margin"] == pytest.approx(least + report["epsilon"], rel=1e-12)


def test_batch_junit_says_exactly_that(folder: Path, cli_run: dict[str, object]) -> None:
    root = cli_run["junit"]
    assert isinstance(root, ET.Element)
    assert root.tag == "testsuites"
    suite = root.find("testsuite")
    assert suite is not None
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("4", "1", "1")
    cases = {Path(c.get("name", "")).relative_to(folder).as_posix(): c for c in suite}
    assert set(cases) == set(EXPECTED)
    for name, verdict in EXPECTED.items():
        case = cases[name]
        assert (case.find("failure") is not None) == (verdict == "fail"), name
        assert (case.find("error") is not None) == (verdict == "error"), name
        assert float(case.get("time", "nan")) >= 0
    error = cases["bad.yaml"].find("error")
    assert error is not None and "robot.leg_length" in error.get("message", "")
    failure = cases["unpreloaded.yaml"].find("failure")
    assert failure is not None and "actuator(s) 1, 2, 3" in failure.get("message", "")
    assert cases["good-10mm.yaml"].get("classname") == "preload.solve"
    assert cases["unpreloaded.yaml"].get("classname") == "preload.check"


def _without_times(result: BatchResult) -> BatchResult:
    return dataclasses.replace(
        result,
        seconds=0.0,
        outcomes=tuple(dataclasses.replace(o, seconds=0.0) for o in result.outcomes),
    )


def test_two_jobs_give_the_same_results_as_one(folder: Path) -> None:
    one = run_batch([folder], "auto", jobs=1)
    arrived: list[str] = []
    two = run_batch([folder], "auto", jobs=2, progress=lambda o: arrived.append(o.path))
    assert _verdicts(one, folder) == EXPECTED
    assert _without_times(two) == _without_times(one)
    assert sorted(arrived) == [o.path for o in one.outcomes]


def test_exit_codes_without_invalid_specs(folder: Path) -> None:
    good = str(folder / "good-10mm.yaml")
    assert runner.invoke(app, ["batch", good, "-j", "1"]).exit_code == 0
    both = runner.invoke(app, ["batch", good, str(folder / "unpreloaded.yaml"), "-j", "1"])
    assert both.exit_code == 1
    assert "2 specs: 1 pass, 1 fail, 0 error" in both.stdout


def test_mode_overrides_the_design_section(folder: Path) -> None:
    solved = run_batch([folder / "unpreloaded.yaml"], "solve", jobs=1).outcomes[0]
    assert (solved.mode, solved.verdict) == ("solve", "pass")
    checked = run_batch([folder / "good-10mm.yaml"], "check", jobs=1).outcomes[0]
    assert (checked.mode, checked.verdict, checked.exit_code) == ("check", "error", 2)
    assert checked.message.startswith("design: missing")


def test_discovery_takes_files_folders_and_globs_once_each(folder: Path) -> None:
    found = discover_specs([folder, f"{folder}/*.yaml", folder / "bad.yaml"])
    assert [p.relative_to(folder).as_posix() for p in found] == sorted(EXPECTED)
    nested = discover_specs([f"{folder}/**/*.yml"])
    assert [p.name for p in nested] == ["good-2mm.yml"]
    with pytest.raises(SpecError, match="no file or folder matches"):
        discover_specs([f"{folder}/*.toml"])
    empty = folder / "empty"
    empty.mkdir(exist_ok=True)
    with pytest.raises(SpecError, match="no spec files"):
        discover_specs([empty])


def test_a_missing_file_is_an_error_outcome_not_an_abort(folder: Path) -> None:
    result = run_batch([folder / "good-10mm.yaml", folder / "missing.yaml"], jobs=1)
    assert [o.verdict for o in result.outcomes] == ["pass", "error"]
    assert "no such file" in result.outcomes[1].message and result.exit_code == 2


def test_a_crash_is_reported_and_the_batch_goes_on(
    folder: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def crash(*_: object, **__: object) -> None:
        raise RuntimeError("boom")

    monkeypatch.setattr(analysis, "solve", crash)
    result = run_batch([folder], jobs=1)
    verdicts = {Path(o.path).name: (o.verdict, o.exit_code) for o in result.outcomes}
    assert verdicts["good-10mm.yaml"] == ("error", 3)
    assert verdicts["unpreloaded.yaml"] == ("fail", 1)  # check is not affected
    assert "internal error: RuntimeError: boom" in result.outcomes[1].message
    assert result.exit_code == 3


def test_batch_bad_arguments_exit_2(folder: Path) -> None:
    assert runner.invoke(app, ["batch", f"{folder}/*.toml"]).exit_code == 2
    assert runner.invoke(app, ["batch", str(folder), "--jobs", "0"]).exit_code == 2
    assert runner.invoke(app, ["batch", str(folder), "--mode", "fast"]).exit_code == 2
    assert runner.invoke(app, ["batch"]).exit_code == 2


def test_batch_help() -> None:
    result = runner.invoke(app, ["batch", "--help"])
    assert result.exit_code == 0
    for option in ("--mode", "--jobs", "--json", "--junit", "PATH..."):
        assert option in result.stdout


def test_rich_summary_and_terminal_progress_render(folder: Path) -> None:
    import io

    from preloadcli.reports.batch import render_summary
    from preloadcli.reports.convert import batch_report
    from preloadcli.reports.progress import BatchProgress

    stream = io.StringIO()
    with BatchProgress(2, stream, terminal=True) as progress:
        result = run_batch(
            [folder / "good-10mm.yaml", folder / "bad.yaml"], jobs=1, progress=progress.advance
        )
    assert progress.done == 2 and "[1/2]" not in stream.getvalue()  # a bar, not plain lines
    table = render_summary(batch_report(result), rich=True, width=160)
    assert "good-10mm.yaml" in table and "bad.yaml" in table
    assert "\x1b[" in table  # coloured verdicts
    assert "2 specs: 1 pass, 0 fail, 1 error" in table
