"""Issue 21 (items 1-5) and issue 23 (items 7, 15): certification that finishes on real
tolerances, within bounded memory and one time limit, and says what it could not decide.

The timed claims (seconds, peak memory) are benchmark rows (``benchmarks/certifier.py``); these
tests check the behaviour: a design under tolerances certified from its own boxes and confirmed
by an independent proof and by Monte Carlo over manufactured robots at 10x the samples, a
memory cap that ends the proof undecided with a bounded frontier, an undecided report that says
what it proved and where it is stuck, limits refuted with a counterexample recomputed by the
kinematics, Ctrl-C ending with exit 130 and the partial report, progress only on a terminal.
"""

from __future__ import annotations

import copy
import io
import json
import os
import pty
import select
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.analysis.certification import (
    budget_of,
    certification_problem,
    certify_design,
    sample_tolerances,
)
from preloadcli.analysis.model import robot_of, torque_limits_of
from preloadcli.cli import app
from preloadcli.core import certifier
from preloadcli.core.certifier import certify
from preloadcli.core.certifier_problem import Budget, Progress, batch_size, torque_bounds
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.robot import kinematics
from preloadcli.reports.progress import CertifierProgress
from preloadcli.spec import spec_from_dict
from preloadcli.spec.units import parse_bytes
from tests.conftest import SPECS

runner = CliRunner()

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
#: Table 2 of the paper: the preloads on the 10 mm circle [N m].
TABLE_2 = [0.6048, 0.8102, 0.9913]
#: The tolerances of issue 21's acceptance on the paper's robot.
TOLERANCES = {
    "robot": {"base_radius": "0.1 mm", "platform_radius": "0.05 mm", "leg_length": "0.05 mm"},
    "springs": {"stiffness": "5 %", "assembly_angle": "0.2 deg"},
}


def _path(samples: int = 360, **changes: Any) -> dict[str, Any]:
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["task"]["path"]["samples"] = samples
    data.update(copy.deepcopy(changes))
    return data


@pytest.mark.slow
def test_a_design_under_tolerances_is_certified_and_no_manufactured_robot_has_backlash() -> None:
    """The paper's circle (36 samples) with issue 21's tolerances, robust method: the certified
    solve ends certified; an independent proof of the printed design from the task's initial
    boxes (not the design's) certifies it too; and 2000 manufactured robots drawn within the
    tolerances, checked at 10x the samples, all stay above -epsilon (soundness)."""
    data = _path(36, method="robust", tolerances=TOLERANCES)
    loaded = spec_from_dict(data)
    result = solve(loaded)
    certification = result.certification
    assert certification is not None and certification.certified
    assert certification.certificate.proven_share == 1.0
    assert result.certified_design is not None and result.certified_design.cover
    again = certify_design(loaded, result.preloads, result.home_pose)  # no cover: from scratch
    assert again.certified
    dense = spec_from_dict(_path(360, method="robust", tolerances=TOLERANCES))
    robots = sample_tolerances(dense, result.preloads, result.home_pose, 2000, seed=3)
    assert robots.failing == 0 and robots.worst_margin >= 0.0


def test_a_nominal_design_under_the_same_tolerances_is_refuted_not_certified() -> None:
    """The sampled optimum of the nominal robot (no tolerances in its design) under the same
    tolerances: the certifier finds a counterexample (a real robot within tolerance in backlash,
    recomputed here by Monte Carlo too)."""
    nominal = solve(spec_from_dict(_path(36, method="robust")), certify=False)
    loaded = spec_from_dict(_path(36, method="robust", tolerances=TOLERANCES))
    result = certify_design(loaded, nominal.preloads, nominal.home_pose)
    assert result.certificate.status == "backlash"
    robots = sample_tolerances(loaded, nominal.preloads, nominal.home_pose, 500, seed=1)
    assert robots.failing > 0


def test_the_memory_cap_ends_the_proof_undecided_with_a_bounded_frontier(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A cap of 40 MB on the paper circle under tolerances with Table 2's preloads (a design
    with margin, whose proof needs many boxes): the batches are sized from the cap, the
    frontier of boxes never holds more than the cap, and the run ends undecided (max_memory)
    or certified, never with an error."""
    loaded = spec_from_dict(_path(360, tolerances=TOLERANCES))
    setup = certification_problem(loaded, np.array([0.01, 0.0, 0.0]))
    problem = setup.problem
    cap = 40e6
    budget = Budget(max_memory=cap, time_limit=60.0)
    batch = batch_size(problem, budget)
    assert SETTINGS.min_batch <= batch < SETTINGS.batch  # smaller batches than the default
    seen: list[int] = []
    tick = certifier._Run.tick

    def recording(run: Any, queue: list[Any]) -> None:
        seen.append(sum(boxes.nbytes for boxes in queue))
        tick(run, queue)

    monkeypatch.setattr(certifier._Run, "tick", recording)
    monkeypatch.setattr(certifier, "resident_bytes", lambda: 0)  # the frontier's bytes only
    found = certify(problem, np.asarray(TABLE_2), budget, setup.references)
    assert seen and max(seen) <= cap
    assert found.status in {"undecided", "certified"}
    if found.status == "undecided":
        assert found.exhausted in {"max_memory", "time_limit"}
        assert 0.0 <= found.proven_share < 1.0 and found.worst_box is not None


def test_an_undecided_report_gives_the_proven_share_the_worst_box_and_what_decides_it(
    tmp_path: Path,
) -> None:
    """A budget of one batch (the 360 initial boxes) on the certified robust design (tight):
    undecided, exit 1; the JSON gives the proven share (strictly between 0 and 1), the worst
    box (its poses on the circle, its bound and advice), the text says the same; a budget to
    raise is named only when the bound moved."""
    solved = tmp_path / "solved.json"
    done = runner.invoke(app, ["solve", str(PATH_SPEC), "--method", "robust", "-o", str(solved)])
    assert done.exit_code == 0, done.stderr
    arguments = ["check", str(PATH_SPEC), "--preloads", str(solved)]
    arguments += ["--certify", "--max-boxes", "300"]
    result = runner.invoke(app, [*arguments, "-f", "json"])
    assert result.exit_code == 1, result.stderr
    certificate = json.loads(result.stdout)["certificate"]
    assert certificate["status"] == "undecided"
    assert 0.0 < certificate["proven_share"] < 1.0
    box = certificate["worst_box"]
    radius = np.hypot(*np.array([box["pose_min"][:2], box["pose_max"][:2]]).T)
    assert np.all(radius > 0.0095) and np.all(radius < 0.0105)  # on the 10 mm circle
    assert box["advice"]
    assert (certificate["raise_budget"] is None) == certificate["stalled"]
    text = runner.invoke(app, arguments)
    assert "Worst undecided box" in text.stdout and "% of the task-and-tolerance" in text.stdout


def test_a_stalled_run_never_advises_raising_its_budget() -> None:
    """The stall rule: a lowest bound that did not move over the last half of the run says so,
    and the report gives no budget to raise (issue 21 item 4)."""
    run = certifier._Run(
        certification_problem(spec_from_dict(_path(8)), np.array([0.01, 0, 0])).problem,
        np.zeros(3),
        Budget(),
    )
    run.history = [(0.0, -2.0), (1.0, -1.5), (2.0, -1.5), (3.0, -1.5), (4.0, -1.5)]
    assert run.stalled()
    run.history = [(0.0, -2.0), (1.0, -1.8), (2.0, -1.6), (3.0, -1.3), (4.0, -1.1)]
    assert not run.stalled()


def test_a_stroke_left_between_the_samples_is_refuted_with_a_counterexample() -> None:
    """Issue 21's case: 8 samples of the paper circle, stroke [-56.53 mm, -30 mm], Table 2's
    preloads: exit 1 with a stroke counterexample; the inverse kinematics at its pose (an
    independent evaluation) puts that actuator beyond the stroke, though every sample is
    within it."""
    data = _path(8)
    data["robot"]["stroke"] = ["-56.53 mm", "-30 mm"]
    loaded = spec_from_dict(data)
    sampled = check(loaded, DesignPreloads(np.asarray(TABLE_2), np.array([0.01, 0, 0]), "t"))
    robot = robot_of(loaded.spec)
    q_samples = kinematics(robot, sampled.evaluation.poses).q
    assert np.all((q_samples >= -0.05653) & (q_samples <= -0.030))  # the samples are within
    result = certify_design(loaded, np.asarray(TABLE_2), np.array([0.01, 0.0, 0.0]))
    example = result.certificate.counterexample
    assert result.certificate.status == "backlash" and example is not None
    assert example.kind == "stroke"
    assert example.limit == pytest.approx(-0.05653) or example.limit == pytest.approx(-0.030)
    q = kinematics(robot, example.pose[None]).q[0, example.actuator - 1]
    assert q == pytest.approx(example.force, abs=1e-12)
    assert q < -0.05653 or q > -0.030


def test_max_spring_torque_is_a_magnitude_and_min_spring_torque_keeps_its_sign() -> None:
    """Issue 23 item 7: springs wound the negative way are limited by max_spring_torque too;
    min_spring_torque stays a signed lower bound (the tighter of the two applies)."""
    data = _path(36, limits={"max_spring_torque": "0.05 N*m"})
    low, high = torque_limits_of(spec_from_dict(data).spec)
    assert high is not None and low is not None
    np.testing.assert_allclose(high, 0.05)
    np.testing.assert_allclose(low, -0.05)
    data["limits"]["min_spring_torque"] = "0.01 N*m"
    low, _ = torque_limits_of(spec_from_dict(data).spec)
    np.testing.assert_allclose(low, 0.01)
    problem = certification_problem(spec_from_dict(data), np.array([0.01, 0, 0])).problem
    core_low, core_high = torque_bounds(problem)
    np.testing.assert_allclose(core_low, 0.01)
    np.testing.assert_allclose(core_high, 0.05)
    # a design wound negatively (-0.25 ... -0.01 N m) under a 0.05 N m limit fails its check
    negative = _path(36, limits={"max_spring_torque": "0.05 N*m"}, wrench={"bound": 0.01})
    negative["wrench"] = {"reference": ["0.001 N", "0.001 N", "0.001 N*m"]}
    negative["actuators"] = {"epsilon": "100 N"}
    loaded = spec_from_dict(negative)
    result = check(
        loaded, DesignPreloads(np.array([-0.25, -0.1, -0.01]), np.array([0.01, 0, 0]), "t")
    )
    assert not result.limits.meets_torque_limits


def test_a_spring_torque_limit_left_between_the_samples_is_refuted() -> None:
    """A max_spring_torque per spring just above the sampled spring torques of Table 2's
    design on 8 samples: the certifier finds a pose between the samples whose spring torque
    exceeds it (a spring_torque counterexample, value beyond the limit)."""
    loaded = spec_from_dict(_path(8))
    sampled = check(loaded, DesignPreloads(np.asarray(TABLE_2), np.array([0.01, 0, 0]), "t"))
    low, high = sampled.evaluation.spring_torque_min, sampled.evaluation.spring_torque_max
    top = np.maximum(np.abs(low), np.abs(high)) + 1e-6  # per spring, above every sample
    limited = spec_from_dict(_path(8, limits={"max_spring_torque": top.tolist()}))
    result = certify_design(limited, np.asarray(TABLE_2), np.array([0.01, 0.0, 0.0]))
    example = result.certificate.counterexample
    assert result.certificate.status == "backlash" and example is not None
    assert example.kind == "spring_torque" and abs(example.force) > top[example.actuator - 1]


def test_one_deadline_for_the_whole_certification() -> None:
    """budget_of sets one deadline when the command starts; a proof given a budget whose
    deadline has passed ends at once, undecided (time_limit), with nothing proven."""
    loaded = spec_from_dict(_path(36))
    budget = budget_of(loaded.spec, time_limit=1e-3)
    assert np.isfinite(budget.deadline)
    assert budget.started_now().deadline == budget.deadline  # kept, not restarted
    while budget.seconds_left() > 0:
        time.sleep(1e-3)
    result = certify_design(loaded, np.asarray(TABLE_2), np.array([0.01, 0, 0]), budget=budget)
    assert result.certificate.status == "undecided"
    assert result.certificate.exhausted == "time_limit" and result.certificate.boxes == 0


def test_max_boxes_bounds_the_first_round_too() -> None:
    """The red team's F1: ``--max-boxes 10`` on the paper circle (360 initial boxes, one per
    sample step) certified Table 2's design after evaluating all 360. The cap holds from the
    first batch: undecided, exit 1, never more boxes evaluated than allowed."""
    args = ["check", str(PATH_SPEC), "--preloads", ",".join(map(str, TABLE_2)), "-f", "json"]
    capped = runner.invoke(app, [*args, "--max-boxes", "10"])
    assert capped.exit_code == 1, capped.stderr
    certificate = json.loads(capped.stdout)["certificate"]
    assert certificate["status"] == "undecided" and certificate["boxes"] <= 10
    assert certificate["raise_budget"].startswith("analysis.certify.max_boxes")
    whole = runner.invoke(app, args)
    assert whole.exit_code == 0, whole.stderr
    assert json.loads(whole.stdout)["certificate"]["boxes"] > 10


def test_memory_sizes_are_read_with_their_units() -> None:
    """analysis.certify.max_memory and --max-memory: "300MB" (decimal), "2GiB" (binary) or
    bytes; anything else is a spec error naming the field (exit 2)."""
    assert parse_bytes("300MB") == 300e6
    assert parse_bytes("2GiB") == 2 * 2**30
    assert parse_bytes(1e9) == 1e9
    data = _path(8, analysis={"certify": {"max_memory": "300 MB"}})
    assert spec_from_dict(data).spec.analysis.certify.max_memory == 300e6
    for bad in ("lots", "-1 MB", "3 parsecs"):
        with pytest.raises(ValueError, match="max_memory"):
            spec_from_dict(_path(8, analysis={"certify": {"max_memory": bad}}))
    result = runner.invoke(
        app, ["check", str(PATH_SPEC), "--preloads", "1,1,1", "--certify", "--max-memory", "lots"]
    )
    assert result.exit_code == 2 and "--max-memory" in result.stderr


def test_progress_is_drawn_on_a_terminal_only() -> None:
    """The progress line: on a terminal, boxes proven, the share of the volume, the lowest
    bound and the time left, erased at the end; off a terminal nothing (and a command run off
    a terminal prints no progress at all)."""
    status = Progress("proof", 1200, 900, 0.625, -0.93, 41.0)
    quiet = io.StringIO()
    CertifierProgress(quiet, terminal=False)(status)
    assert quiet.getvalue() == ""
    shown = io.StringIO()
    line = CertifierProgress(shown, terminal=True)
    line(status)
    line(None)
    text = shown.getvalue()
    assert "900 boxes proven" in text and "62.5 %" in text and "-0.93 N" in text
    assert "41 s left" in text and text.endswith("\r\x1b[K")
    result = runner.invoke(
        app, ["check", str(PATH_SPEC), "--preloads", ",".join(map(str, TABLE_2)), "--certify"]
    )
    assert result.exit_code == 0 and "certifying:" not in result.stderr + result.stdout


def test_ctrl_c_ends_with_exit_130_and_the_partial_report(tmp_path: Path) -> None:
    """SIGINT while certifying (the certified solve of the paper circle under tolerances), its
    standard error a terminal: the progress line appears there (and not on standard output),
    and on SIGINT the command exits 130 with the JSON report written, undecided
    (interrupted)."""
    data = _path(360, method="robust", tolerances=TOLERANCES)
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(data))
    report = tmp_path / "report.json"
    command = [sys.executable, "-m", "preloadcli", "solve", str(spec), "-o"]
    master, slave = pty.openpty()
    process = subprocess.Popen(  # SIGINT at its default even from a background shell (conftest)
        [*command, str(report)],
        stdout=subprocess.PIPE,
        stderr=slave,
        env=dict(os.environ),
    )
    os.close(slave)
    seen = b""
    while b"certifying:" not in seen:  # the progress line: the proof has started
        ready, _, _ = select.select([master], [], [], 120.0)
        assert ready, "no progress line on the terminal"
        seen += os.read(master, 4096)
    process.send_signal(signal.SIGINT)
    stdout, _ = process.communicate(timeout=120)
    os.close(master)
    assert process.returncode == 130
    assert b"certifying" not in stdout
    certificate = json.loads(report.read_text())["certificate"]
    assert certificate["status"] == "undecided" and "interrupted" in certificate["reasons"]


def test_the_memory_budget_leaves_out_what_loading_the_compiled_intervals_added(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A run's memory is its growth since it started less what the compiled interval layer
    loaded meanwhile (numba's code, about 120 MB, is not the run's working memory, issue 24):
    the same growth counts whole when nothing was loaded."""
    run = certifier._Run(
        certification_problem(spec_from_dict(_path(8)), np.array([0.01, 0, 0])).problem,
        np.zeros(3),
        Budget(max_memory=100e6),
    )
    floor = run._memory([])  # a batch's share of the budget, nothing grown
    grown = 500e6
    monkeypatch.setattr(certifier, "resident_bytes", lambda: run.baseline + grown)
    assert run._memory([]) == grown
    monkeypatch.setattr(certifier, "library_bytes", lambda: run.library + grown)
    assert run._memory([]) == floor
