"""The certified design (:mod:`preloadcli.solvers.certified`), tested by status and feasibility:
the design it returns meets every row of its final cover, each row a rigorous bound over its
box, so the cover proves it without another evaluation; a task that gives no rows at the
smallest width is a typed solver failure, not a bare RuntimeError."""

from __future__ import annotations

import copy
import json
import math
from typing import Any

import numpy as np
import pytest
import yaml

from preloadcli.analysis import solve
from preloadcli.analysis.certification import certification_problem
from preloadcli.core.certifier import certify
from preloadcli.core.certifier_problem import Budget
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.errors import SolverError
from preloadcli.solvers.certified import certified_design
from preloadcli.spec import spec_from_dict
from tests.conftest import SPECS
from tests.soundness import random_spec

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"


def _path(samples: int, **task: Any) -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    data["task"]["path"]["samples"] = samples
    data["task"]["path"].update(copy.deepcopy(task))
    return data


def test_the_certified_design_meets_every_row_of_its_cover_and_is_certified() -> None:
    """The 10 mm circle at 36 samples: the refined design is complete, every box of its cover
    is proven by its rows (primal feasibility of the last program), it lies above the sampled
    optimum's energy (the rows are a restriction of the samples' constraints), and the
    certifier started from the cover certifies it."""
    loaded = spec_from_dict(_path(36))
    sampled = solve(loaded, certify=False)
    setup = certification_problem(loaded, sampled.home_pose, preloads=sampled.preloads)
    problem = setup.problem
    design = certified_design(problem, sampled.preloads, "energy", Budget(), setup.references)
    assert design.complete and design.exhausted == ""
    assembly = design.preloads / problem.stiffness
    for part in design.cover:
        by_rows = part.proven_by_rows(problem, assembly)
        assert by_rows is not None
        proven, bound = by_rows
        assert np.all(proven) and np.all(bound >= problem.threshold)
    k = problem.stiffness
    assert np.sum(design.preloads**2 / k) >= np.sum(sampled.preloads**2 / k) - 1e-12
    certificate = certify(problem, assembly, Budget(), setup.references, cover=design.cover)
    assert certificate.status == "certified"
    assert np.all(certificate.lower_bound >= problem.threshold)


def test_a_design_on_the_trust_regions_edge_grows_it_no_wider_than_max_trust() -> None:
    """The campaign's seed 46 (a random robot): its rows have no solution until the trust
    region is about three times the sampled optimum, and the design then sat on the region's
    edge round after round. Each round grew the region, whose looser rows pushed the design out
    again: 4.5 N m became 3785 N m in 18 rounds, 440 984 boxes against a budget of 300 000. The
    region now grows no wider than ``SETTINGS.max_trust`` of the start, and the refinement
    comes back to the sampled optimum (0.6 % more energy), complete."""
    data = json.loads(json.dumps(random_spec(np.random.default_rng(46)), default=float))
    loaded = spec_from_dict(data)
    sampled = solve(loaded, certify=False)
    # the case itself (a change of random_spec would make this another, maybe easy, case)
    np.testing.assert_allclose(sampled.preloads, [4.497074, -2.743566, -0.104183], atol=1e-6)
    setup = certification_problem(loaded, sampled.home_pose, preloads=sampled.preloads)
    problem = setup.problem
    budget = Budget(max_boxes=300_000, time_limit=math.inf)
    design = certified_design(problem, sampled.preloads, "energy", budget, setup.references)
    start = sampled.preloads / problem.stiffness
    limit = SETTINGS.max_trust * (np.abs(start) + SETTINGS.max_trust_floor)
    assert np.all(np.abs(design.preloads / problem.stiffness - start) <= limit)  # 3785 N m before
    assert design.complete and design.exhausted == ""
    k = problem.stiffness
    energy, sampled_energy = np.sum(design.preloads**2 / k), np.sum(sampled.preloads**2 / k)
    assert sampled_energy - 1e-12 <= energy <= 1.02 * sampled_energy


def test_a_box_without_rows_at_the_smallest_width_is_a_solver_error() -> None:
    """A segment at -50 deg that crosses the robot's direct singularity twice between its two
    samples (tests/analysis/test_certify.py): a box over the crossing never gives rows (det J
    may vanish in it), so with a smallest width of half the segment the design fails at once, with a
    SolverError that says why."""
    data = _path(2)
    data["task"] = {
        "path": {
            "segment": {"start": ["10.58825 mm", "-4.8 mm"], "end": ["19.87925 mm", "4.8 mm"]},
            "orientation": "-50 deg",
            "samples": 2,
        }
    }
    loaded = spec_from_dict(data)
    sampled = solve(loaded, certify=False)
    setup = certification_problem(loaded, sampled.home_pose, preloads=sampled.preloads)
    budget = Budget(min_width=0.5)
    with pytest.raises(SolverError, match="cannot be certified at the smallest width"):
        certified_design(setup.problem, sampled.preloads, "energy", budget, setup.references)


def test_a_failed_retry_chain_falls_back_to_highs_and_slsqp(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """When every attempt of the robust method's retry chain fails (``SolverFailure``), a round
    of the certified design is solved by the fallback: its result meets the rows and the trust
    region, and equals the optimum the chain would have given (a small energy QP)."""
    from preloadcli.solvers import certified as module
    from preloadcli.solvers.robust import SolverFailure

    k = np.array([0.755, 0.755, 0.755])
    a = -np.eye(3)  # T_k >= 0.1 k + 0.2
    b = -(0.2 + 0.1 * np.arange(3))
    lower, upper = np.full(3, -5.0), np.full(3, 5.0)
    expected = module.row_solver("energy", k)(a, b, lower, upper)

    def fail(*args: Any, **kwargs: Any) -> Any:
        raise SolverFailure(["OSQP stopped: maximum iterations reached"])

    monkeypatch.setattr(module, "solve_problem", fail)
    fallen_back = module.row_solver("energy", k)(a, b, lower, upper)
    assert np.all(a @ fallen_back <= b + 1e-9)
    assert np.all((fallen_back >= lower) & (fallen_back <= upper))
    np.testing.assert_allclose(fallen_back, expected, atol=1e-6)
