"""The tightening of a certified bound is counted in boxes, never timed (stop 34).

It took at most 5 s, so a certificate's box count and tightened bounds changed with the
machine's speed and the interval layer, where a report is meant to be the same on every
machine. These tests run one certification on a clock that runs 1000 times faster than the
real one (a machine 1000 times slower) and on the real clock: the certificates are the same.
"""

from __future__ import annotations

import types

import numpy as np
import pytest

from preloadcli.analysis.certification import budget_of, certify_design
from preloadcli.core import certifier
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.spec import load_spec
from tests.conftest import SPECS

#: Table 2 of the paper: the preloads on the 10 mm circle [N m].
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])
HOME = np.array([0.01, 0.0, 0.0])  # the circle's start [m, m, rad]


def _certificate(slow: float) -> certifier.Certificate:
    loaded = load_spec(SPECS / "wei-simaan-2010-path.yaml")
    budget = budget_of(loaded.spec)
    real = certifier.time.perf_counter
    start = real()
    clock = types.SimpleNamespace(perf_counter=lambda: start + slow * (real() - start))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(certifier, "time", clock)
        return certify_design(loaded, TABLE_2, HOME, budget=budget).certificate


def test_a_slower_machine_gives_the_same_certificate() -> None:
    slow = 1000.0  # the circle's 0.1-2 s of proof as 100-2000 s: past the old 5 s, inside 600 s
    fast, slowed = _certificate(1.0), _certificate(slow)
    assert fast.status == slowed.status == "certified"
    assert fast.boxes == slowed.boxes
    np.testing.assert_array_equal(fast.lower_bound, slowed.lower_bound)
    np.testing.assert_array_equal(fast.sampled_min, slowed.sampled_min)


def test_the_tightening_takes_at_most_its_share_of_boxes() -> None:
    """Boxes evaluated inside proven ones, over the certification of the circle: at most
    ``tighten_share`` of the verdict's boxes (or of ``tighten_floor``), and some (the bound is
    tightened: 226 of the circle's 586 boxes)."""
    counted = {"inside": 0, "all": 0}
    step = certifier._Run.step

    def counting(run: certifier._Run, boxes: certifier.Boxes) -> certifier.Boxes | None:
        counted["inside"] += int(np.count_nonzero(boxes.inside_proven))
        counted["all"] += len(boxes)
        return step(run, boxes)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(certifier._Run, "step", counting)
        certificate = _certificate(1.0)
    verdict = counted["all"] - counted["inside"]
    assert certificate.boxes == counted["all"]
    assert 0 < counted["inside"]
    assert counted["inside"] <= SETTINGS.tighten_share * max(verdict, SETTINGS.tighten_floor)
