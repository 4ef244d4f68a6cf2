"""``preload synthesize``: it finds the optimum of a problem small enough to enumerate; its best
design is a spec that ``solve`` reproduces; failing designs are penalised; the same search
whatever runs it; bad input is exit 2."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.runs.executors import Execution
from preloadcli.runs.sweep import run_sweep
from preloadcli.runs.synthesis import PENALTY, synthesize
from preloadcli.spec import load_spec
from tests.conftest import SPECS

runner = CliRunner()
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"


def test_synthesis_finds_the_enumerated_optimum() -> None:
    """The paper's robot and method on its 10 mm circle, the spring rate free in [1, 4] N m/rad:
    the spring energy has one minimum inside (stiffer springs need less preload torque per
    angle of travel, then more; here near 2.1 N m/rad). A sweep of 31 rates (step 0.1)
    enumerates it; the search must do at least as well as the best rate of the sweep and land
    within one step of it."""
    loaded = load_spec(PATH_SPEC)
    grid = run_sweep(
        loaded, {"springs.stiffness": "1..4:31"}, execution=Execution(jobs=1), certify=False
    )
    energies = np.array([design.outcome.energy for design in grid.designs])
    rates = np.array([design.values[0] for design in grid.designs])
    best_rate = rates[int(np.argmin(energies))]
    assert 1.1 < best_rate < 3.9  # inside: the enumeration has an interior optimum
    found = synthesize(
        loaded,
        {"springs.stiffness": "1..4"},
        seed=3,
        generations=15,
        population=8,
        execution=Execution(jobs=1),
        certify=False,
    )
    assert found.best.passed and found.best_score == found.best.energy
    assert found.best.energy is not None and found.best.energy <= energies.min() + 1e-12
    assert abs(found.best_values[0] - best_rate) <= 0.1
    scores = [generation.best_score for generation in found.history]
    assert scores == sorted(scores, reverse=True)  # the best so far never gets worse
    assert found.evaluations == found.history[-1].evaluations <= 8 * 16


@pytest.fixture(scope="module")
def searched(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Leg length and spring rate of the paper's robot, robust method, legs short enough to miss
    the circle at the lower bound: the JSON report and the best design's spec file."""
    folder = tmp_path_factory.mktemp("synthesis")
    arguments = ["synthesize", str(PATH_SPEC), "--method", "robust", "--jobs", "1"]
    arguments += ["--free", "robot.leg_length=20mm..70mm", "--free", "springs.stiffness=0.5..6"]
    arguments += ["--generations", "3", "--population", "6", "--seed", "1", "--no-certify"]
    report = runner.invoke(app, [*arguments, "--format", "json"])
    assert report.exit_code == 0, report.stderr
    best = folder / "best.yaml"
    written = runner.invoke(app, [*arguments, "-o", str(best)])
    assert written.exit_code == 0, written.stderr
    return {"report": json.loads(report.stdout), "best": best, "arguments": arguments}


def test_the_best_design_is_a_spec_that_solve_reproduces(searched: dict[str, Any]) -> None:
    report, best = searched["report"], searched["best"]
    text = best.read_text()
    assert text.startswith("# The best design of preload synthesize (energy, robust method")
    result = runner.invoke(app, ["solve", str(best), "--no-certify", "--format", "json"])
    assert result.exit_code == 0, result.stderr
    solved = json.loads(result.stdout)
    assert solved["preloads"] == report["best"]["preloads"]
    assert solved["energy"] == report["best"]["energy"] == report["best"]["objective"]
    assert solved["spec"]["robot"]["leg_length"] == report["best"]["values"]["robot.leg_length"]
    assert solved["method"] == "robust"
    assert report["best"]["spec"] == solved["spec"]


def test_the_best_spec_is_written_as_a_user_would(searched: dict[str, Any], tmp_path: Path) -> None:
    """Issue 23, item 22: the best spec was bare SI numbers one per line. It is the spec file as
    written (its comments, layout and units), the free values replaced in the unit of their
    bounds, the method the search used written in, each change marked; standard input (no
    file to edit) gives the SI dump."""
    report, text = searched["report"], searched["best"].read_text()
    source = PATH_SPEC.read_text()
    leg = report["best"]["values"]["robot.leg_length"]
    rate = report["best"]["values"]["springs.stiffness"]
    lines = text.splitlines()
    assert "# Run:  preload solve specs/wei-simaan-2010-path.yaml" in lines  # comments kept
    assert "  base_radius: 100 mm          # circumradius of the equilateral base triangle" in lines
    written = next(line for line in lines if line.startswith("  leg_length: "))
    number, unit = written.split()[1:3]
    assert unit == "mm" and float(number) * 1e-3 == leg  # exactly the design, in mm
    assert written.endswith("# synthesize: was 50 mm")
    was = "# synthesize: was 1 N\\*m/rad; Sec\\. 6\\.2\\.1, assumption 5$"
    assert re.search(rf"^  stiffness: {re.escape(repr(rate))} +{was}", text, re.MULTILINE)
    assert "method: robust  # synthesize: was paper" in lines
    unchanged = [line for line in lines if "synthesize" not in line and not line.startswith("# ")]
    assert unchanged == [
        line for line in source.splitlines()
        if not line.startswith("# ") and not line.startswith(("  leg_length", "  stiffness"))
        and not line.startswith("method:")
    ]  # fmt: skip
    piped = runner.invoke(
        app,
        ["synthesize", "-", *searched["arguments"][2:], "-o", str(tmp_path / "stdin.yaml")],
        input=source,
    )
    assert piped.exit_code == 0, piped.stderr
    assert "# Every quantity is a number in SI units" in (tmp_path / "stdin.yaml").read_text()


def test_failing_designs_are_penalised_and_the_history_told(searched: dict[str, Any]) -> None:
    report = searched["report"]
    assert report["penalty"] == PENALTY
    first = report["history"][0]
    assert first["generation"] == 0 and first["evaluations"] == 6
    assert first["passing"] < 6  # some initial legs cannot reach the circle
    assert all(g["best_score"] < PENALTY for g in report["history"])
    assert report["best"]["passed"] and report["best"]["failure"] is None
    assert report["best"]["values"]["robot.leg_length"] > 0.05  # longer legs need less energy
    assert report["evaluations"] == report["history"][-1]["evaluations"]
    assert [free["key"] for free in report["free"]] == ["robot.leg_length", "springs.stiffness"]
    assert report["free"][0] == {"key": "robot.leg_length", "low": 0.02, "high": 0.07, "unit": "mm"}


def test_the_search_is_the_same_on_two_workers(searched: dict[str, Any]) -> None:
    arguments = list(searched["arguments"])
    arguments[arguments.index("--jobs") + 1] = "2"
    result = runner.invoke(app, [*arguments, "--format", "json"])
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout) == searched["report"]


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--free", "robot.leg_lenght=40mm..70mm"], "--free robot.leg_lenght: unknown key"),
        (["--free", "robot.leg_length=70mm..40mm"], "must have LO < HI"),
        (["--free", "robot.leg_length=40mm..70mm:3"], "expected a length"),
        (["--free", "springs.stiffness=1..2", "--objective", "spi4"], "needs actuators.stiffness"),
        (["--free", "springs.stiffness=1..2", "--population", "4"], "--population"),
    ],
)
def test_bad_input_is_exit_2(arguments: list[str], message: str, tmp_path: Path) -> None:
    result = runner.invoke(app, ["synthesize", str(PATH_SPEC), *arguments])
    assert result.exit_code == 2, result.stderr
    assert message in result.stderr and "Traceback" not in result.stderr


def test_an_interrupted_search_reports_the_best_so_far() -> None:
    seen: list[int] = []

    def interrupt(done: int, total: int) -> None:
        seen.append(done)
        if done == 7:
            raise KeyboardInterrupt

    found = synthesize(
        load_spec(PATH_SPEC),
        {"springs.stiffness": "1..4"},
        generations=3,
        population=5,
        execution=Execution(jobs=1),
        progress=interrupt,
        certify=False,
    )
    assert not found.complete and found.evaluations == 7 and found.message == "interrupted"
    assert len(found.history) == 1 and found.best.passed  # the first generation, and two more
    assert seen == list(range(1, 8))


def test_a_search_where_nothing_passes_says_why_and_does_not_claim_convergence(
    tmp_path: Path,
) -> None:
    """Issue 23, item 1: legs too short to reach the circle anywhere in the bounds; the report
    names the reason of the best design and does not say the search converged."""
    arguments = ["synthesize", str(PATH_SPEC), "--jobs", "1", "--free", "robot.leg_length=5mm..9mm"]
    arguments += ["--generations", "1", "--population", "5"]
    result = runner.invoke(app, arguments)
    assert result.exit_code == 1, result.stderr
    assert "it does not pass (fail: unreachable: " in result.stdout
    assert "Converged" not in result.stdout
    assert "Stopped: no design evaluated passes" in result.stdout
    report = json.loads(runner.invoke(app, [*arguments, "--format", "json"]).stdout)
    assert report["converged"] is False
