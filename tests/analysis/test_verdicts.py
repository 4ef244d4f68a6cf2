"""One verdict: ``solve``, ``check``, ``batch``, the reports' ``passed`` and the exit codes all
take pass or fail from :func:`preloadcli.analysis.judge`, and so cannot disagree."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import judge, solve
from preloadcli.cli import app
from preloadcli.runs.batch import run_batch
from preloadcli.spec import load_spec
from tests.conftest import SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
runner = CliRunner()


def _paper_spec_with_margin(folder: Path, margin: str) -> Path:
    """The Sec. 6.2.1 spec (method: paper) with ``limits: {margin: MARGIN}``."""
    data = yaml.safe_load(PATH_SPEC.read_text(encoding="utf-8"))
    assert data["method"] == "paper"
    data["limits"] = {"margin": margin}
    target = folder / f"margin-{margin.replace(' ', '')}.yaml"
    target.write_text(yaml.safe_dump(data), encoding="utf-8")
    return target


def test_a_missed_margin_fails_solve_check_and_batch_alike(tmp_path: Path) -> None:
    """Issue 14's example: the paper's design is backlash-free with a margin of 7.83 N, so
    ``limits: {margin: 100 N}`` is missed. solve exits 1, and batch (which used to read only
    backlash_free and passed it) fails it too; check of the solved design says the same."""
    spec = _paper_spec_with_margin(tmp_path, "100 N")
    solved = runner.invoke(app, ["solve", str(spec), "--format", "json"])
    assert solved.exit_code == 1, solved.stderr
    report = json.loads(solved.stdout)
    assert report["backlash_free"] is True and report["limits"]["meets_margin"] is False
    assert report["passed"] is False
    assert len(report["reasons"]) == 1 and "limits.margin 100 N" in report["reasons"][0]
    assert "limits.margin 100 N" in solved.stderr

    batch = run_batch([spec], jobs=1)
    (outcome,) = batch.outcomes
    assert (outcome.mode, outcome.verdict, outcome.exit_code) == ("solve", "fail", 1)
    assert "limits.margin 100 N" in outcome.message
    assert batch.exit_code == 1
    assert runner.invoke(app, ["batch", str(spec), "--jobs", "1"]).exit_code == 1

    preloads = ",".join(repr(v) for v in report["preloads"])
    checked = runner.invoke(app, ["check", str(spec), "--preloads", preloads, "-f", "json"])
    assert checked.exit_code == 1
    assert json.loads(checked.stdout)["reasons"] == report["reasons"]


def test_a_met_margin_passes_solve_check_and_batch_alike(tmp_path: Path) -> None:
    """The same design with a margin it meets (5 N < 7.83 N) passes all three."""
    spec = _paper_spec_with_margin(tmp_path, "5 N")
    solved = runner.invoke(app, ["solve", str(spec), "--format", "json"])
    assert solved.exit_code == 0, solved.stderr
    report = json.loads(solved.stdout)
    assert report["passed"] is True and report["reasons"] == []
    assert report["min_margin"] > 5.0
    (outcome,) = run_batch([spec], jobs=1).outcomes
    assert (outcome.verdict, outcome.exit_code) == ("pass", 0)
    preloads = ",".join(repr(v) for v in report["preloads"])
    assert runner.invoke(app, ["check", str(spec), "--preloads", preloads]).exit_code == 0


def test_the_batch_margin_is_the_verdict_s_margin_over_set_and_cases() -> None:
    """batch's min_margin is the report's min_margin_with_cases: the least actuator force under
    the worst admissible wrench or any case, plus epsilon, taken here from the report's own
    per-case minima."""
    solved = runner.invoke(app, ["solve", str(PATH_SPEC), "--format", "json"])
    report = json.loads(solved.stdout)
    forces = report["min_actuator_force"] + [
        force for case in report["cases"] for force in case["min_actuator_force"]
    ]
    assert report["min_margin_with_cases"] == pytest.approx(min(forces) + report["epsilon"])
    assert report["min_margin_with_cases"] <= report["min_margin"]
    (outcome,) = run_batch([PATH_SPEC], jobs=1).outcomes
    assert outcome.min_margin == report["min_margin_with_cases"]


def test_judge_fails_on_each_cause_alone() -> None:
    """Backlash, a missed margin, a spring torque limit, a refused certificate: each one alone
    fails the design and is given as a reason; none of them passes it."""
    result = solve(load_spec(PATH_SPEC))
    evaluation, limits = result.evaluation, result.limits
    passing = judge(evaluation, limits)
    assert passing.passed and passing.exit_code == 0 and passing.reasons == ()
    assert result.passed is passing.passed

    backlash = dataclasses.replace(evaluation, backlash_free=False)
    margin = dataclasses.replace(limits, meets_margin=False, margin=100.0)
    torque = dataclasses.replace(limits, meets_torque_limits=False)
    for verdict, needle in (
        (judge(backlash, limits), "backlash possible"),
        (judge(evaluation, margin), "limits.margin 100 N"),
        (judge(evaluation, torque), "limits.max_spring_torque"),
        (judge(evaluation, limits, certified=False), "not certified"),
    ):
        assert not verdict.passed and verdict.exit_code == 1
        assert len(verdict.reasons) == 1 and needle in verdict.reasons[0]
    assert judge(evaluation, limits, certified=True).passed


def test_an_uncertified_design_fails_solve_and_batch_alike(tmp_path: Path) -> None:
    """The red team's case: slider strokes exactly the range the 12 samples of the circle
    reach (every slider leaves it between the samples, by 0.21 mm): solve's certificate is
    not certified and it exits 1; batch, which solved it certified but judged the sampled
    margins and limits only, passed it; it fails it now, with the same reason."""
    data = yaml.safe_load(PATH_SPEC.read_text(encoding="utf-8"))
    data["method"] = "robust"
    data["task"]["path"]["samples"] = 12
    data["robot"]["stroke"] = [-0.05635731410869168, -0.03464091615137752]
    data["analysis"] = {"certify": {"max_boxes": 20_000}}
    spec = tmp_path / "tiny-budget.yaml"
    spec.write_text(yaml.safe_dump(data), encoding="utf-8")
    solved = runner.invoke(app, ["solve", str(spec), "--format", "json"])
    assert solved.exit_code == 1, solved.stderr
    report = json.loads(solved.stdout)
    assert report["backlash_free"] is True and report["limits"]["ok"] is True  # at the samples
    assert report["certificate"]["status"] != "certified"
    assert report["passed"] is False
    (outcome,) = run_batch([spec], jobs=1).outcomes
    assert (outcome.verdict, outcome.exit_code) == ("fail", 1)
    assert "not certified" in outcome.message
    markdown = runner.invoke(app, ["solve", str(spec), "--format", "md"]).stdout
    status = report["certificate"]["status"]
    assert f"## Verdict: FAIL, certificate {status}: " in markdown  # no "FAIL certified over"


def test_a_batch_pass_says_what_it_covers(tmp_path: Path) -> None:
    """A solved spec and a checked design section both pass certified by default (issue 21:
    batch used to check a design section at its samples only), and at their samples with
    --no-certify (the batch's message says which, as solve and check do)."""
    checked = SPECS / "wei-simaan-2010-experiment.yaml"  # has a design section: checked
    outcomes = {o.path: o for o in run_batch([PATH_SPEC, checked], jobs=1).outcomes}
    assert outcomes[str(PATH_SPEC)].message.endswith(", certified over the continuous task")
    assert outcomes[str(checked)].message.endswith(", certified over the continuous task")
    sampled = {o.path: o for o in run_batch([PATH_SPEC, checked], jobs=1, certify=False).outcomes}
    assert sampled[str(PATH_SPEC)].message.endswith(" sampled poses")
    assert sampled[str(checked)].message.endswith(" sampled poses")


def _spring_angle_spec(folder: Path, limits: dict[str, str] | None) -> Path:
    """The paper robot on its circle (90 samples) under a 50 N m moment bound: the robust
    preloads wind the 1 N m/rad springs several turns (Eq. 21: angle = preload / K_S)."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["wrench"] = {"force_bound": "1 N", "moment_bound": "50 N*m"}
    data["task"]["path"]["samples"] = 90
    data["method"] = "robust"
    if limits is not None:
        data["limits"] = limits
    path = folder / "wound.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_springs_wound_more_than_a_turn_warn_and_the_angle_limits_refuse_them(
    tmp_path: Path,
) -> None:
    """Issue 23, item 13: a moment bound of 50 N m gave assembly angles of several turns,
    reported as a pass without a word. A warning says so; ``limits.max_assembly_angle`` and
    ``limits.max_spring_travel`` (magnitudes) make such a design fail (exit 1)."""
    spec = _spring_angle_spec(tmp_path, None)
    result = runner.invoke(app, ["solve", str(spec), "--no-certify", "-f", "json"])
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    angles = [p / k for p, k in zip(report["preloads"], report["spring_stiffness"], strict=True)]
    assert all(abs(a) > 2 * 3.141592653589793 for a in angles)  # the premise: beyond a turn
    warnings = [line for line in result.stderr.splitlines() if line.startswith("warning: ")]
    assert len(warnings) == 3 and warnings == [
        f"warning: {w}" for w in report["limits"]["warnings"]
    ]
    for i, angle in enumerate(angles):
        degrees = round(float(np.degrees(angle)))
        assert f"spring {i + 1} is wound {degrees} deg when mounted" in warnings[i]
        assert "limits.max_assembly_angle" in warnings[i]
    largest = max(abs(float(np.degrees(a))) for a in angles)
    for limit, code in ((f"{largest - 1:.0f} deg", 1), (f"{largest + 1:.0f} deg", 0)):
        bounded = _spring_angle_spec(tmp_path, {"max_assembly_angle": limit})
        judged = runner.invoke(app, ["solve", str(bounded), "--no-certify", "-f", "json"])
        assert judged.exit_code == code, judged.stderr
        document = json.loads(judged.stdout)
        assert document["limits"]["meets_spring_angle_limits"] is (code == 0)
        assert document["limits"]["warnings"] == []  # a limit is given: no warning
        if code:
            assert "an assembly angle exceeds limits.max_assembly_angle" in judged.stderr
    # the travel over the task, (tau_max - tau_min) / K_S, against max_spring_travel (check)
    travel = max(report["limits"]["spring_travel_deg"])
    preloads = ",".join(repr(p) for p in report["preloads"])
    for limit, code in ((travel * 0.99, 1), (travel * 1.01, 0)):
        bounded = _spring_angle_spec(
            tmp_path, {"max_spring_travel": f"{limit} deg", "max_assembly_angle": "3600 deg"}
        )
        checked = runner.invoke(
            app, ["check", str(bounded), "--preloads", preloads, "--no-certify"]
        )
        assert checked.exit_code == code, checked.stderr
        if code:
            assert "limits.max_spring_travel" in checked.stderr
