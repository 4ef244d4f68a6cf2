"""Issue 12 soundness: the certifier against a sampled check at 100x the samples (seeded).

A few random robots, wrench sets and tasks (paths and small workspaces); the full campaign of
200 and more is ``python benchmarks/certify_campaign.py --cases 200``. See
:mod:`tests.certify_campaign` for what each case does.
"""

from __future__ import annotations

from preloadcli.core.certifier_problem import Budget
from tests.certify_campaign import run_certify_case

#: Seeds of the suite's cases: twelve of the campaign's first thirty whose certificates take a
#: few seconds each (the campaign runs every seed 0..N-1, the slow ones included).
SEEDS = (1, 3, 6, 7, 8, 9, 11, 12, 13, 17, 19, 20)
#: Budgets that keep each case to seconds; an undecided verdict is honest, never a failure.
BUDGET = Budget(max_boxes=200_000, time_limit=20.0)


def test_certified_bounds_and_verdicts_survive_a_dense_check() -> None:
    outcomes = [run_certify_case(seed, BUDGET) for seed in SEEDS]
    problems = [
        message
        for outcome in outcomes
        for message in (
            outcome.bound_above_dense + outcome.certified_in_backlash + outcome.bad_counterexamples
        )
    ]
    assert problems == [], problems
    statuses = [status for outcome in outcomes for status in outcome.statuses]
    # the campaign has teeth: both certified and backlash verdicts occur
    assert sum("certified" in s and "design" in s for s in statuses) >= 4, statuses
    assert sum(s.endswith("backlash") for s in statuses) >= 3, statuses
