"""Solver failures are never verdicts (issue 15): the retry chain, exit 3, proven infeasibility.

Before the retry chain, OSQP stopping at its iteration limit was reported as "Infeasible"
(exit 1) although a design existed. The seeds below reproduce it on the random specs of the
soundness campaign (tests/soundness.py), found by solving seeds 0-119 with the old solver: these
two stopped at OSQP's iteration limit while ``--objective max_torque`` found a design; every other
"infeasible" seed had a phase-1 shortfall of 0.1 N or more.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import preloadcli.solvers.robust as robust
from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.cli import app
from preloadcli.errors import SolverError
from preloadcli.runs.batch import run_spec
from preloadcli.solvers.robust import Attempt, energy
from preloadcli.spec import spec_from_dict
from tests.conftest import SPECS
from tests.soundness import random_spec

#: Seeds of tests/soundness.random_spec falsely reported infeasible by the old energy solve.
FALSE_INFEASIBLE = (63, 118)
#: The old solver: OSQP alone, as it was configured.
OLD_CHAIN = (
    Attempt(
        "osqp",
        (("eps_abs", 1e-10), ("eps_rel", 1e-10), ("max_iter", 200_000), ("polish_refine_iter", 10)),
    ),
)
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
runner = CliRunner()


@pytest.mark.parametrize("seed", FALSE_INFEASIBLE)
def test_the_old_solver_stopped_on_these_specs_and_that_is_no_verdict(
    seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the old solver alone the energy solve fails here: now a SolverError (exit 3), not
    the InfeasibleError (exit 1) it used to be."""
    monkeypatch.setattr(robust, "ENERGY_CHAIN", OLD_CHAIN)
    with pytest.raises(SolverError, match="maximum iterations reached"):
        solve(spec_from_dict(random_spec(np.random.default_rng(seed))))


@pytest.mark.parametrize("seed", FALSE_INFEASIBLE)
def test_the_retry_chain_finds_the_design_that_exists(seed: int) -> None:
    """A design exists (the max_torque LP finds one); the energy solve now finds the optimum:
    it passes check, and its energy is no more than the max_torque design's (a feasible point
    of the same problem), up to the printing's rounding."""
    loaded = spec_from_dict(random_spec(np.random.default_rng(seed)))
    by_max = solve(loaded, objective="max_torque", certify=False)
    assert by_max.passed
    by_energy = solve(loaded, certify=False)
    assert by_energy.passed and by_energy.robust is not None
    k = np.asarray(loaded.spec.springs.stiffness) * np.ones(3)
    rounding = 2 * robust.PRINT_ROUNDING * np.sum((np.abs(by_max.preloads) + 1.0) / k)
    assert energy(by_energy.preloads, k) <= energy(by_max.preloads, k) + rounding
    checked = check(loaded, DesignPreloads(by_energy.preloads, by_energy.home_pose, "solve"))
    assert checked.passed


def _fail_every_attempt(monkeypatch: pytest.MonkeyPatch) -> None:
    """OSQP allowed a single iteration and nothing after it: every energy solve stops there."""
    monkeypatch.setattr(robust, "ENERGY_CHAIN", (Attempt("osqp", (("max_iter", 1),)),))


def test_an_iteration_limit_failure_exits_3(monkeypatch: pytest.MonkeyPatch) -> None:
    _fail_every_attempt(monkeypatch)
    result = runner.invoke(app, ["solve", str(PATH_SPEC), "--method", "robust"])
    assert result.exit_code == 3
    assert result.stderr.startswith("solver failure: ")
    assert "maximum iterations reached" in result.stderr
    assert "not a verdict" in result.stderr and "infeasible:" not in result.stderr


def test_batch_records_a_solver_failure_as_an_error(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    _fail_every_attempt(monkeypatch)
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    path = tmp_path / "robust.yaml"
    path.write_text(yaml.safe_dump(data))
    outcome = run_spec(str(path), "solve")
    assert outcome.verdict == "error" and outcome.exit_code == 3
    assert outcome.message.startswith("solver failure: ")


def test_an_unproven_infeasibility_is_a_solver_failure(monkeypatch: pytest.MonkeyPatch) -> None:
    """A solver that claims "infeasible" on a feasible problem: phase 1 finds no shortfall, so
    no verdict is given (exit 3), never exit 1."""

    def claims_infeasible(*_: object) -> tuple[None, str]:
        return None, "least-distance: no feasible point (claimed)"

    monkeypatch.setattr(robust, "_least_distance", claims_infeasible)
    monkeypatch.setattr(robust, "ENERGY_CHAIN", (Attempt("least-distance"),))
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    with pytest.raises(SolverError, match="not proven"):
        solve(spec_from_dict(data))
