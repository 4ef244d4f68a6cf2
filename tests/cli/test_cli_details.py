"""The smaller command-line defects of issue 15, one test each: -h, -V, --format md, init's
FILE, batch --mode check, the binding constraints' count, the progress count, JUnit's
infeasible, the Markdown verdict heading, spring torque ranges and travel, the README's
figure caption."""

from __future__ import annotations

import io
import json
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from typer.testing import CliRunner

from preloadcli import __version__, api
from preloadcli.cli import app
from preloadcli.reports.markdown import binding_lines
from preloadcli.reports.models import BacklashConstraint, RobustReport, SpringLimitConstraint
from preloadcli.reports.progress import ProgressBar
from preloadcli.vocabulary import ReportFormat
from tests.conftest import ROOT, SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
runner = CliRunner()
COMMANDS = ["solve", "check", "statics", "stiffness", "batch", "init", "schema"]


@pytest.mark.parametrize("command", [[], *([c] for c in COMMANDS)])
def test_h_is_help(command: list[str]) -> None:
    short = runner.invoke(app, [*command, "-h"])
    long = runner.invoke(app, [*command, "--help"])
    assert short.exit_code == long.exit_code == 0
    assert short.stdout == long.stdout and "Usage:" in short.stdout
    assert "-h, --help" in short.stdout


@pytest.mark.parametrize("flag", ["--version", "-V"])
def test_version(flag: str) -> None:
    result = runner.invoke(app, [flag])
    assert result.exit_code == 0 and result.stdout == f"preloadcli {__version__}\n"


@pytest.mark.parametrize("word", ["md", "MD", "markdown", "Markdown"])
def test_format_md_is_markdown(word: str) -> None:
    result = runner.invoke(app, ["solve", str(PATH_SPEC), "--no-certify", "--format", word])
    assert result.exit_code == 0, result.stderr
    assert result.stdout.startswith("# preload solve: ")
    assert ReportFormat(word) is ReportFormat.markdown


def test_an_unknown_format_names_the_words() -> None:
    result = runner.invoke(app, ["solve", str(PATH_SPEC), "-f", "pdf"])
    assert result.exit_code == 2 and "must be text, markdown (or md) or json" in result.stderr


def test_init_errors_name_file(tmp_path: Path) -> None:
    for target, problem in (
        (tmp_path / "missing" / "spec.yaml", "does not exist"),
        (tmp_path, "is a folder"),
    ):
        result = runner.invoke(app, ["init", str(target), "--force"])
        assert result.exit_code == 2
        assert result.stderr.startswith(f"error: FILE {target}: ") and problem in result.stderr
        assert "--output" not in result.stderr
    existing = tmp_path / "spec.yaml"
    assert runner.invoke(app, ["init", str(existing)]).exit_code == 0
    again = runner.invoke(app, ["init", str(existing)])
    assert again.exit_code == 2
    assert again.stderr == f"error: FILE {existing}: exists already; give --force to overwrite it\n"


def test_batch_mode_check_without_a_design_names_the_batch_option(tmp_path: Path) -> None:
    summary = tmp_path / "summary.json"
    result = runner.invoke(
        app, ["batch", str(PATH_SPEC), "--mode", "check", "--jobs", "1", "--json", str(summary)]
    )
    assert result.exit_code == 2
    message = json.loads(summary.read_text())["specs"][0]["message"]
    assert "--mode check" in message and "--mode auto" in message
    assert "--preloads" not in message and "--mode check" in result.stderr


def _robust(count: int, shown: int, limits: int = 0) -> RobustReport:
    backlash = [
        BacklashConstraint(
            kind="backlash", actuator=1 + k % 3, pose=(0.001 * k, 0.0, 0.0), side=None
        )
        for k in range(shown)
    ]
    springs = [
        SpringLimitConstraint(kind="spring limit", spring=2, pose=None, side="upper")
    ] * limits
    return RobustReport(
        objective="energy",
        solver="test",
        energy=1.0,
        max_torque=1.0,
        constraints=1000,
        active_constraints=[*backlash, *springs],
        active_count=count,
        paper_method=None,
        paper_note=None,
    )


def test_binding_constraints_say_how_many_are_listed() -> None:
    lines = binding_lines(_robust(21, 12, limits=1))
    assert lines[0].startswith("Binding constraints: 21 (pose, actuator) rows, the 12 most ")
    assert lines[0].count("actuator ") == 12
    assert lines[1] == "Binding spring limits: spring 2 upper torque limit."
    every = binding_lines(_robust(3, 3))
    assert every == [
        "Binding constraints (3 (pose, actuator) rows): actuator 1 at (0.000 mm, 0.000 mm, "
        "0.00 deg); actuator 2 at (1.000 mm, 0.000 mm, 0.00 deg); actuator 3 at (2.000 mm, "
        "0.000 mm, 0.00 deg)."
    ]


def test_a_robust_solve_lists_its_binding_rows() -> None:
    result = runner.invoke(app, ["solve", str(PATH_SPEC), "--method", "robust", "--no-certify"])
    assert result.exit_code == 0, result.stderr
    report = api.solve(api.load_spec(PATH_SPEC), method="robust", certify=False)
    assert report.robust is not None
    count = report.robust.active_count
    shown = sum(1 for c in report.robust.active_constraints if c.kind == "backlash")
    text = " ".join(result.stdout.split())  # the text report wraps its lines
    if shown == count:
        assert f"Binding constraints ({count} (pose, actuator) rows): actuator " in text
    else:
        assert f"Binding constraints: {count} (pose, actuator) rows, the {shown} most" in text


def test_the_progress_description_counts_what_the_bar_counts() -> None:
    """The bar's label is the total the evaluation reports (grid and boundary poses), not the
    estimate that chose to show a bar."""
    with ProgressBar("checking", io.StringIO(), terminal=True, counting="poses") as bar:
        bar.update(10, 3_142_001)
        task = bar._progress.tasks[0]  # noqa: SLF001  (the rich task behind the bar)
        assert task.description == "checking 3,142,001 poses" and task.total == 3_142_001
    assert ProgressBar("x", io.StringIO(), terminal=False, counting="poses").label(5) == "x 5 poses"


def test_junit_marks_an_infeasible_spec_infeasible(tmp_path: Path) -> None:
    spec = tmp_path / "infeasible.yaml"
    spec.write_text(
        PATH_SPEC.read_text().replace(
            "method: paper", "method: robust\nlimits:\n  max_spring_torque: 0.05 N*m"
        )
    )
    junit = tmp_path / "results.xml"
    result = runner.invoke(app, ["batch", str(spec), "--jobs", "1", "--junit", str(junit)])
    assert result.exit_code == 1, result.stderr
    failure = ET.parse(junit).getroot().find("testsuite/testcase/failure")
    assert failure is not None and failure.get("type") == "infeasible"
    assert (failure.get("message") or "").startswith("infeasible: no preload keeps")


def _markdown(args: list[str]) -> list[str]:
    result = runner.invoke(app, [*args, "-f", "md"])
    assert result.exit_code in (0, 1), result.stderr
    return [line for line in result.stdout.splitlines() if line]


def test_the_markdown_verdict_is_a_heading_at_the_top(tmp_path: Path) -> None:
    passed = _markdown(["solve", str(PATH_SPEC), "--no-certify"])
    assert passed[1] == "## Verdict: PASS, backlash-free at 360 sampled poses and within the limits"
    failed = _markdown(["check", str(PATH_SPEC), "--preloads", "0.1,0.1,0.1", "--no-certify"])
    assert failed[1].startswith("## Verdict: FAIL at 360 sampled poses: backlash possible")
    spec = tmp_path / "infeasible.yaml"
    spec.write_text(
        PATH_SPEC.read_text().replace(
            "method: paper", "method: robust\nlimits:\n  max_spring_torque: 0.05 N*m"
        )
    )
    result = runner.invoke(app, ["solve", str(spec), "-f", "md"])
    assert result.exit_code == 1
    lines = [line for line in result.stdout.splitlines() if line]
    assert lines[1] == "## Verdict: INFEASIBLE, no design was found (why below)"
    assert "max_spring_torque" in result.stdout  # why: the limit that conflicts


def test_the_text_report_shows_spring_torque_ranges_travel_and_a_sign_change() -> None:
    args = ["check", str(PATH_SPEC), "--preloads", "0.02,0.8,0.9"]
    document = json.loads(runner.invoke(app, [*args, "-f", "json"]).stdout)
    limits = document["limits"]
    ranges = zip(limits["spring_torque_min"], limits["spring_torque_max"], strict=True)
    travel = [
        math.degrees((high - low) / k)
        for (low, high), k in zip(ranges, document["spring_stiffness"], strict=True)
    ]
    assert limits["spring_travel_deg"] == pytest.approx(travel, rel=1e-12)
    text = runner.invoke(app, args).stdout
    assert "torque over the task [N m]" in text and "travel over the task [deg]" in text
    low, high = limits["spring_torque_min"][0], limits["spring_torque_max"][0]
    assert low < 0 < high
    assert f"{low:.4f} to {high:.4f} (changes sign)" in text
    assert f"Spring 1's torque changes sign over the task ({low:.4f} to {high:.4f} N m)" in text
    assert "Spring 2's torque changes sign" not in text
    assert f"{travel[1]:.3f}" in text


def test_the_readme_figure_caption_states_the_design_drawn() -> None:
    """The README's figure is `solve specs/wei-simaan-2010-path.yaml --plot docs/figures`: its
    caption states that design's preloads and least force."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    caption = readme[readme.index("--plot\ndocs/figures` drew this one") :]
    caption = caption[: caption.index("(docs/figures/solve-forces.png)")]
    assert (ROOT / "docs" / "figures" / "solve-forces.png").exists()
    report = api.solve(api.load_spec(PATH_SPEC), certify=False)
    preloads = ", ".join(f"{value:.4f}" for value in report.preloads)
    assert caption.count(preloads) == 2  # the sentence and the image's text
    assert f"least force is {min(report.min_actuator_force):.2f} N" in caption
    assert report.method == "paper" and report.psi_mode == "exact"
    assert "exact kinematics" in caption and re.search(r"Table 2 design\b", caption) is None


def test_a_bad_interval_implementation_variable_is_a_usage_error(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """PRELOADCLI_INTERVALS is checked before a command runs: exit 2, one line naming it."""
    from preloadcli.core import compiled

    monkeypatch.setenv("PRELOADCLI_INTERVALS", "fastest")
    result = runner.invoke(app, ["solve", str(PATH_SPEC), "--no-certify"])
    assert result.exit_code == 2 and result.stdout == ""
    assert result.stderr == (
        "error: environment variable PRELOADCLI_INTERVALS='fastest': expected one of auto, "
        "numpy, compiled\n"
    )
    monkeypatch.setenv("PRELOADCLI_INTERVALS", "compiled")
    monkeypatch.setattr(compiled, "available", lambda: False)  # as without the [fast] extra
    result = runner.invoke(app, ["check", str(PATH_SPEC), "--preloads", "1,1,1"])
    assert result.exit_code == 2
    assert "PRELOADCLI_INTERVALS=compiled: needs numba (pip install 'preloadcli[fast]')" in (
        result.stderr
    )
