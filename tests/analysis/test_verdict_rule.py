"""Issue 21, item 6: one verdict rule for every command.

No command exits 0, prints PASS or writes ``passed: true`` while an evaluation it made found a
failure: a sampled pose, a wrench case, a Monte Carlo wrench, a ``--tolerance-samples`` robot.
``solve``, ``check``, ``batch``, ``sweep`` and ``synthesize`` certify by default; ``--no-certify``
gives the sampled verdict, labelled sampled in every format.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import DesignPreloads, check, judge
from preloadcli.analysis.certification import sample_tolerances
from preloadcli.cli import app
from preloadcli.runs.executors import Execution
from preloadcli.runs.sweep import run_sweep
from preloadcli.spec import load_spec, spec_from_dict
from preloadcli.vocabulary import DesignFailure
from tests.conftest import SPECS

runner = CliRunner()

EXPERIMENT_SPEC = SPECS / "wei-simaan-2010-experiment.yaml"
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
#: Springs whose rates and wind-up vary this much: some of the experiment's manufactured robots
#: (its measured preloads 0.94, 0.97, 0.96 N m) fall into backlash, the nominal one does not.
LOOSE_SPRINGS = {"springs": {"stiffness": "40 %", "assembly_angle": "25 deg"}}
ROBOTS = 50


def _experiment_with_loose_springs(folder: Path) -> Path:
    """The Sec. 7 experiment (a design section: batch checks it) with loose spring tolerances."""
    data = yaml.safe_load(EXPERIMENT_SPEC.read_text(encoding="utf-8"))
    data["tolerances"] = copy.deepcopy(LOOSE_SPRINGS)
    target = folder / "loose-springs.yaml"
    target.write_text(yaml.safe_dump(data), encoding="utf-8")
    return target


def _invoke(arguments: list[str]) -> Any:
    return runner.invoke(app, arguments)


def test_check_tolerance_samples_in_backlash_fail_in_every_format(tmp_path: Path) -> None:
    """The issue's reproduction: the nominal robot is backlash-free at every sample, but some
    of the manufactured robots drawn within the tolerances are not. The sampled verdict used to
    print "Verdict: backlash-free", ``## Verdict: PASS`` and exit 0; it fails now in text,
    JSON and Markdown, and so does the default (certified) check."""
    spec = _experiment_with_loose_springs(tmp_path)
    loaded = load_spec(spec)
    independent = sample_tolerances(
        loaded, np.array([0.94, 0.97, 0.96]), np.zeros(3), ROBOTS, seed=0
    )
    assert independent.failing > 0 and independent.worst_margin < 0  # the case is real
    sampled = ["check", str(spec), "--preloads", "0.94,0.97,0.96", "--no-certify"]
    sampled += ["--tolerance-samples", str(ROBOTS)]

    text = _invoke(sampled)
    assert text.exit_code == 1, text.stderr
    first = " ".join(text.stdout.split("Home pose")[0].split())
    assert f"Verdict: FAIL at 360 sampled poses and {ROBOTS} sampled manufactured robots" in first
    assert f"{independent.failing} of {ROBOTS} manufactured robots" in first
    assert "PASS" not in text.stdout

    report = json.loads(_invoke([*sampled, "-f", "json"]).stdout)
    assert report["backlash_free"] is True  # the nominal robot, at its samples
    assert report["passed"] is False and report["verdict_scope"] == "sampled"
    assert report["tolerance_samples"]["failing"] == independent.failing
    assert report["tolerance_samples"]["worst_margin"] == pytest.approx(independent.worst_margin)
    assert any("manufactured robots" in reason for reason in report["reasons"])

    markdown = _invoke([*sampled, "-f", "markdown"])
    assert markdown.exit_code == 1
    heading = markdown.stdout.splitlines()[2]
    assert heading.startswith(f"## Verdict: FAIL at 360 sampled poses and {ROBOTS} sampled"), (
        heading
    )
    assert "PASS" not in markdown.stdout

    certified = _invoke([*sampled[:-3], "--tolerance-samples", str(ROBOTS), "-f", "json"])
    assert certified.exit_code == 1
    document = json.loads(certified.stdout)
    assert document["verdict_scope"] == "certified" and document["passed"] is False
    assert document["certificate"]["status"] != "certified"


def test_batch_fails_a_spec_whose_manufactured_robots_fail(tmp_path: Path) -> None:
    """batch over a folder holding that spec (and the paper's, which passes): it fails in the
    table, the JSON and the JUnit XML, certified by default; with --no-certify the sampled
    verdict fails it too, because its analysis.tolerance_samples robots do, and every output
    says the verdict is sampled."""
    folder = tmp_path / "specs"
    folder.mkdir()
    spec = _experiment_with_loose_springs(folder)
    (folder / "path.yaml").write_text(PATH_SPEC.read_text(encoding="utf-8"), encoding="utf-8")
    for scope, extra in (("certified", []), ("sampled", ["--no-certify"])):
        summary, junit = tmp_path / f"{scope}.json", tmp_path / f"{scope}.xml"
        result = _invoke(
            ["batch", str(folder), "--jobs", "1", *extra, "--json", str(summary)]
            + ["--junit", str(junit)]
        )
        assert result.exit_code == 1, (scope, result.stderr)
        rows = {line.split()[0]: line.split() for line in result.stdout.splitlines()[1:-1]}
        assert rows[str(spec)][1:3] == ["fail", scope]
        assert rows[str(folder / "path.yaml")][1:3] == ["pass", scope]
        report = json.loads(summary.read_text())
        assert report["verdict_scope"] == scope
        entries = {entry["path"]: entry for entry in report["specs"]}
        failed = entries[str(spec)]
        assert (failed["mode"], failed["verdict"], failed["exit_code"]) == ("check", "fail", 1)
        assert failed["verdict_scope"] == scope
        assert report["totals"]["exit_code"] == 1
        cases = {case.get("name"): case for case in ET.parse(junit).iter("testcase")}
        failure = cases[str(spec)].find("failure")
        assert failure is not None and failure.get("type") == "backlash"
        assert cases[str(folder / "path.yaml")].find("failure") is None
        if scope == "sampled":
            assert "manufactured robots" in failed["message"]
            assert "sampled" in failure.get("message", "")
            assert "sampled" in entries[str(folder / "path.yaml")]["message"]
        else:
            assert "certificate: backlash" in failed["message"]


def test_every_command_certifies_by_default_and_no_certify_says_sampled(tmp_path: Path) -> None:
    """check, batch and sweep certify unless --no-certify (solve did already; synthesize is
    below), and --certify is still accepted as the default; the sampled verdict says sampled
    in its text, Markdown heading, rows and JSON."""
    table_2 = "0.6048,0.8102,0.9913"
    for certify in ([], ["--certify"]):
        report = json.loads(
            _invoke(["check", str(PATH_SPEC), "-p", table_2, *certify, "-f", "json"]).stdout
        )
        assert report["verdict_scope"] == "certified" and report["certificate"] is not None
    sampled = _invoke(["check", str(PATH_SPEC), "-p", table_2, "--no-certify", "-f", "json"])
    assert sampled.exit_code == 0
    report = json.loads(sampled.stdout)
    assert report["verdict_scope"] == "sampled" and report["certificate"] is None
    text = _invoke(["check", str(PATH_SPEC), "-p", table_2, "--no-certify"]).stdout
    assert "Verdict: PASS, backlash-free at 360 sampled poses" in " ".join(text.split())
    assert "Sampled verdict (--no-certify)" in " ".join(text.split())

    summary = tmp_path / "batch.json"
    assert _invoke(["batch", str(PATH_SPEC), "-j", "1", "--json", str(summary)]).exit_code == 0
    assert json.loads(summary.read_text())["specs"][0]["verdict_scope"] == "certified"

    vary = ["sweep", str(PATH_SPEC), "--vary", "springs.stiffness=2", "--jobs", "1"]
    certified = json.loads(_invoke([*vary, "-f", "json"]).stdout)
    assert certified["verdict_scope"] == "certified"
    assert [row["certified"] for row in certified["rows"]] == [True]
    assert (
        json.loads(_invoke([*vary, "--no-certify", "-f", "json"]).stdout)["verdict_scope"]
        == "sampled"
    )
    table = _invoke([*vary, "--no-certify"]).stdout
    assert "pass (sampled)" in table and "verdicts at the sampled poses" in table
    assert "(sampled)" not in _invoke(vary).stdout


def test_synthesize_certifies_by_default(tmp_path: Path) -> None:
    """synthesize's best design is certified unless --no-certify, which says sampled."""
    free = ["synthesize", str(PATH_SPEC), "--free", "springs.stiffness=1..4 N*m/rad"]
    free += ["--generations", "1", "--population", "5", "--jobs", "1"]
    certified = json.loads(_invoke([*free, "-f", "json"]).stdout)
    assert certified["verdict_scope"] == "certified" and certified["best"]["certified"] is True
    sampled = _invoke([*free, "--no-certify"])
    assert sampled.exit_code == 0
    assert "at the sampled poses (--no-certify)" in sampled.stdout
    assert "pass (sampled)" in sampled.stdout


def test_a_sampled_verdict_of_a_toleranced_spec_draws_its_manufactured_robots() -> None:
    """--no-certify on a spec with tolerances checks analysis.tolerance_samples manufactured
    robots (default 100) besides the nominal one: the sampled robust optimum, which sits on
    -epsilon at its samples, fails once its springs vary by 10 % (a sweep row of it fails with
    the reason tolerances); analysis.tolerance_samples sets the number."""
    data = yaml.safe_load(PATH_SPEC.read_text(encoding="utf-8"))
    data["method"] = "robust"
    data["tolerances"] = {"springs": {"stiffness": "10 %"}}
    loaded = spec_from_dict(data)
    from preloadcli.analysis import solve

    sampled = solve(loaded, certify=False)
    assert sampled.evaluation.backlash_free  # the nominal robot, at its samples
    assert sampled.tolerance_sample is not None and sampled.tolerance_sample.robots == 100
    assert sampled.tolerance_sample.failing > 0
    assert not sampled.passed and sampled.verdict_scope == "sampled"
    nominal_only = solve(loaded, certify=False, tolerance_samples=0)
    assert nominal_only.tolerance_sample is None and nominal_only.passed
    swept = run_sweep(
        loaded, {"springs.stiffness": "1"}, execution=Execution(jobs=1), certify=False
    )
    (row,) = (design.outcome for design in swept.designs)
    assert not row.passed and row.failure is DesignFailure.tolerances
    assert "manufactured robots" in row.message
    data["analysis"] = {"tolerance_samples": 7}
    fewer = check(spec_from_dict(data), DesignPreloads(sampled.preloads, sampled.home_pose, "test"))
    assert fewer.tolerance_sample is not None and fewer.tolerance_sample.robots == 7


def test_a_failing_wrench_case_fails_every_format(tmp_path: Path) -> None:
    """A listed wrench case beyond what the design can hold (the admissible set alone it
    holds) fails the design in text, JSON and the Markdown heading."""
    data = yaml.safe_load(EXPERIMENT_SPEC.read_text(encoding="utf-8"))
    data["wrench"]["cases"] = [["-40 N", "0 N", "0 N*m"]]
    spec = tmp_path / "heavy-case.yaml"
    spec.write_text(yaml.safe_dump(data), encoding="utf-8")
    arguments = ["check", str(spec), "--no-certify"]
    report = json.loads(_invoke([*arguments, "-f", "json"]).stdout)
    assert report["wrench_set_backlash_free"] is True and report["backlash_free"] is False
    assert report["passed"] is False
    text = _invoke(arguments)
    assert text.exit_code == 1 and "Verdict: FAIL" in text.stdout
    assert _invoke([*arguments, "-f", "md"]).stdout.splitlines()[2].startswith("## Verdict: FAIL")


def test_a_monte_carlo_wrench_below_epsilon_fails_the_design() -> None:
    """A sampled admissible wrench that puts an actuator below -epsilon fails the verdict even
    where the closed form saw none (which would be an unsound closed form, exit 3 in check):
    the rule counts every evaluation. Here the Monte Carlo result of a passing design is
    lowered below -epsilon by hand."""
    loaded = load_spec(EXPERIMENT_SPEC)
    result = check(loaded, monte_carlo=3, seed=1)
    assert result.monte_carlo is not None and result.passed
    assert result.verdict.monte_carlo_backlash_free is True
    low = dataclasses.replace(
        result.monte_carlo, lowest_force=np.array([5.0, -1.5, 5.0]), sound=False
    )
    failing = dataclasses.replace(result, monte_carlo=low)
    assert not failing.passed and failing.verdict.exit_code == 1
    assert failing.verdict.monte_carlo_backlash_free is False
    (reason,) = failing.verdict.reasons
    assert "Monte Carlo" in reason and "actuator(s) 2" in reason
    direct = judge(result.evaluation, result.limits, monte_carlo=low)
    assert not direct.passed


def test_judge_fails_on_a_failing_manufactured_robot_alone() -> None:
    """The rule itself: one manufactured robot of a thousand below -epsilon fails the design;
    none passes it."""
    loaded = load_spec(EXPERIMENT_SPEC)
    result = check(loaded)
    assert result.passed
    sample = sample_tolerances(loaded, result.preloads, result.home_pose, 3, seed=0)
    assert (
        sample.failing == 0
        and judge(result.evaluation, result.limits, tolerance_sample=sample).passed
    )
    one = dataclasses.replace(sample, robots=1000, failing=1, worst_margin=-0.01)
    verdict = judge(result.evaluation, result.limits, tolerance_sample=one)
    assert not verdict.passed and verdict.tolerance_robots_failing == 1
    assert verdict.reasons == (
        "1 of 1000 manufactured robots drawn within the tolerances can have backlash at the "
        "sampled poses (worst margin -0.01 N)",
    )
