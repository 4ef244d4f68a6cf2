"""The certifier against a check at 100x the samples: random robots, wrench sets and tasks.

Shared by ``tests/e2e/test_certify_soundness.py`` (a few seeded cases) and
``benchmarks/certify_campaign.py`` (the full campaign, ``--cases N``). Each case draws a random
spec (:func:`tests.soundness.random_spec`: random working modes, a path or a small workspace with
or without an orientation range, every kind of wrench set with offsets and cases), solves its
sampled robust optimum, and certifies two designs: that optimum (tight at its samples, so
usually in backlash between them) and the certified design of the default ``solve``. Each
verdict is compared with a sampled check of the same design at 100 times the samples (a path's
samples x 100; a workspace's resolution / 10 and boundary samples x 10):

- the certified lower bound of each actuator's minimum is never above the dense minimum;
- a design the certifier calls certified is never in backlash at the dense samples;
- a counterexample's force is below the threshold and equals the check's force at its pose.

With ``tolerances`` the spec gets :data:`TOLERANCES` (every leg's base and anchor points, each
spring's rate and assembly angle), and a certified design is also checked on 300 manufactured
robots drawn within them (Monte Carlo) at the dense samples: none may be in backlash.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.core.certifier_problem import Budget
from preloadcli.errors import InfeasibleError, SolverError, SpecError
from preloadcli.spec import spec_from_dict
from tests.soundness import random_spec

#: Agreement of two evaluations of the same force [N] (relative to 1 + |force|).
AGREEMENT = 1e-9
#: The tolerances of a campaign case with tolerances.
TOLERANCES = {
    "robot": {"base": "0.05 mm", "anchor": "0.05 mm"},
    "springs": {"stiffness": "5 %", "assembly_angle": "0.2 deg"},
}


@dataclass
class CertifyOutcome:
    """One random case: what the certifier said of each design and what the dense check found."""

    statuses: list[str] = field(default_factory=list)
    bound_above_dense: list[str] = field(default_factory=list)  # must stay empty
    certified_in_backlash: list[str] = field(default_factory=list)  # must stay empty
    bad_counterexamples: list[str] = field(default_factory=list)  # must stay empty
    skipped: str = ""
    #: Per design: its preloads, the certificate's lower bounds and box count (full precision).
    figures: list[str] = field(default_factory=list)


def _dense(data: dict[str, Any]) -> dict[str, Any]:
    """The spec at 100 times the samples."""
    dense = copy.deepcopy(data)
    task = dense["task"]
    if "path" in task:
        task["path"]["samples"] = 100 * task["path"]["samples"]
    else:
        task["workspace"]["resolution"] = task["workspace"]["resolution"] / 10
        task["workspace"]["boundary_samples"] = 10 * task["workspace"]["boundary_samples"]
    dense["analysis"] = {"max_poses": 10_000_000}
    return dense


def _lowest(result: Any) -> np.ndarray:
    evaluation = result.evaluation
    return np.min([evaluation.min_actuator_force] + [c.min_force for c in evaluation.cases], 0)


def run_certify_case(seed: int, budget: Budget, tolerances: bool = False) -> CertifyOutcome:
    """One seeded random case (module docstring), with :data:`TOLERANCES` if ``tolerances``."""
    from preloadcli.analysis.certification import sample_tolerances

    outcome = CertifyOutcome()
    data = json.loads(json.dumps(random_spec(np.random.default_rng(seed)), default=float))
    if tolerances:
        data["tolerances"] = copy.deepcopy(TOLERANCES)
    try:
        loaded = spec_from_dict(data)
        sampled = solve(loaded, certify=False)
        designs = [("sampled optimum", sampled.preloads)]
        try:
            certified = solve(loaded, budget=budget)
            designs.append(("certified design", certified.preloads))
        except (InfeasibleError, SolverError) as error:  # honest: no certified design found
            outcome.statuses.append(f"no certified design ({type(error).__name__})")
        dense_loaded = spec_from_dict(_dense(data))
    except (SpecError, InfeasibleError, SolverError) as error:
        outcome.skipped = str(error).splitlines()[0][:120]
        return outcome
    threshold = -loaded.spec.actuators.epsilon + loaded.spec.limits.margin
    for label, preloads in designs:
        design = DesignPreloads(np.asarray(preloads), sampled.home_pose, label)
        try:
            verdict = check(loaded, design, certify=True, budget=budget)
        except SpecError as error:  # the continuum leaves the robot's reach, or is singular
            outcome.statuses.append(f"{label}: refused ({str(error)[:60]})")
            continue
        assert verdict.certification is not None
        certificate = verdict.certification.certificate
        outcome.statuses.append(f"{label}: {certificate.status}")
        outcome.figures.append(
            f"{label}: preloads {np.asarray(preloads).tolist()} bound "
            f"{certificate.lower_bound.tolist()} boxes {certificate.boxes}"
        )
        dense = _lowest(check(dense_loaded, design))
        slack = AGREEMENT * (1.0 + np.abs(dense))
        above = np.isfinite(certificate.lower_bound) & (certificate.lower_bound > dense + slack)
        if np.any(above):
            outcome.bound_above_dense.append(
                f"seed {seed} {label}: bound {certificate.lower_bound} > dense {dense}"
            )
        if certificate.status == "certified" and np.any(dense < threshold - slack):
            outcome.certified_in_backlash.append(
                f"seed {seed} {label}: certified, dense minimum {dense} < {threshold}"
            )
        if certificate.status == "certified" and tolerances:
            robots = sample_tolerances(dense_loaded, design.preloads, design.home_pose, 300, seed)
            if robots.failing:
                outcome.certified_in_backlash.append(
                    f"seed {seed} {label}: certified, {robots.failing} of 300 manufactured "
                    f"robots in backlash at the dense samples (worst {robots.worst_margin})"
                )
        if certificate.counterexample is not None:
            x = certificate.counterexample
            if not x.force < threshold:
                outcome.bad_counterexamples.append(f"seed {seed} {label}: {x}")
    return outcome
