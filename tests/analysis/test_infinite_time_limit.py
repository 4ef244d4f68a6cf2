"""An infinite time limit: no clock at all, every stage of the certifier ends on boxes only.

``benchmarks/certify_campaign.py --time-limit inf --max-boxes N`` compares interval layers of
different speeds this way (a clock lets the faster one get further). These tests run a
certified solve (the certified design's refinement, whose share of the deadline is
``started + design_time * (deadline - started)``, then its proof) with ``time_limit=inf`` on
the real clock and on one a million times faster (the path's 0.5 s as six days, far past the
spec's 600 s): the results are the same. And ``--time-limit inf`` is taken on the command line.
"""

from __future__ import annotations

import json
import math
import types
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from preloadcli.analysis import solve
from preloadcli.analysis.certification import budget_of
from preloadcli.cli import app
from preloadcli.core import certifier
from preloadcli.solvers import certified
from preloadcli.spec import load_spec
from tests.conftest import SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"


def _solved(slow: float, max_boxes: int) -> Any:
    loaded = load_spec(PATH_SPEC)
    budget = budget_of(loaded.spec, time_limit=math.inf, max_boxes=max_boxes)
    assert budget.deadline == math.inf and budget.seconds_left() == math.inf
    real = certifier.time.perf_counter
    start = real()
    clock = types.SimpleNamespace(perf_counter=lambda: start + slow * (real() - start))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(certifier, "time", clock)
        patch.setattr(certified, "time", clock)
        return solve(loaded, budget=budget)


@pytest.mark.parametrize("max_boxes", [100_000, 200])
def test_no_time_limit_gives_the_same_certified_solve_on_a_faster_clock(max_boxes: int) -> None:
    """Certified with a budget that suffices; undecided on ``max_boxes`` (never
    ``time_limit``) with one that does not."""
    fast, slowed = _solved(1.0, max_boxes), _solved(1e6, max_boxes)
    np.testing.assert_array_equal(fast.preloads, slowed.preloads)
    one, other = fast.certification.certificate, slowed.certification.certificate
    assert one.status == other.status == ("certified" if max_boxes > 1000 else "undecided")
    assert one.exhausted == other.exhausted == ("" if max_boxes > 1000 else "max_boxes")
    assert one.boxes == other.boxes <= max_boxes
    np.testing.assert_array_equal(one.lower_bound, other.lower_bound)


def test_the_command_line_takes_an_infinite_time_limit() -> None:
    """``preload solve --time-limit inf``: a certified design, its report strict JSON."""
    done = CliRunner().invoke(app, ["solve", str(PATH_SPEC), "--time-limit", "inf", "-f", "json"])
    assert done.exit_code == 0, done.stderr

    def refuse(constant: str) -> None:
        raise AssertionError(f"{constant} in the report")

    report = json.loads(done.stdout, parse_constant=refuse)
    assert report["certificate"]["status"] == "certified"
