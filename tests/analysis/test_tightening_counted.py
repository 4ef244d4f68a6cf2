"""The tightening of a certified bound is counted in boxes, never timed (stop 34).

It took at most 5 s, so a certificate's box count and tightened bounds changed with the
machine's speed and the interval layer, where a report is meant to be the same on every
machine. These tests run one certification on a clock that runs 1000 times faster than the
real one (a machine 1000 times slower) and on the real clock: the certificates are the same.
"""

from __future__ import annotations

import dataclasses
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
    budget = budget_of(loaded.spec, time_limit=1e9)  # no time limit, on either clock
    real = certifier.time.perf_counter
    start = real()
    clock = types.SimpleNamespace(perf_counter=lambda: start + slow * (real() - start))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(certifier, "time", clock)
        return certify_design(loaded, TABLE_2, HOME, budget=budget).certificate


def test_a_slower_machine_gives_the_same_certificate() -> None:
    slow = 1000.0  # the circle's 0.1-2 s of proof as 100-2000 s: far past the old 5 s cap
    fast, slowed = _certificate(1.0), _certificate(slow)
    assert fast.status == slowed.status == "certified"
    assert fast.boxes == slowed.boxes
    np.testing.assert_array_equal(fast.lower_bound, slowed.lower_bound)
    np.testing.assert_array_equal(fast.sampled_min, slowed.sampled_min)


@pytest.mark.parametrize("floor", [SETTINGS.tighten_floor, 100, 400])
def test_the_tightening_takes_at_most_its_share_of_boxes(floor: int) -> None:
    """Boxes evaluated inside proven ones, over the certification of the circle: at most
    ``tighten_share`` of the verdict's boxes (or of ``tighten_floor``), and some (the bound
    is tightened: 226 of the circle's 586 boxes with the default floor). A lower floor makes
    the share bind (the reviewer's case: 198 boxes tightened against an allowance of 90)."""
    counted = {"inside": 0, "all": 0}
    step = certifier._Run.step

    def counting(run: certifier._Run, boxes: certifier.Boxes) -> certifier.Boxes | None:
        counted["inside"] += int(np.count_nonzero(boxes.inside_proven))
        counted["all"] += len(boxes)
        return step(run, boxes)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(certifier._Run, "step", counting)
        patch.setattr(certifier, "SETTINGS", dataclasses.replace(SETTINGS, tighten_floor=floor))
        certificate = _certificate(1.0)
    verdict = counted["all"] - counted["inside"]
    assert certificate.status == "certified"
    assert certificate.boxes == counted["all"]
    assert 0 < counted["inside"] <= SETTINGS.tighten_share * max(verdict, floor)


def test_the_verdict_does_not_wait_for_the_tightening() -> None:
    """Every box the verdict needs is evaluated before any box inside a proven one: the disk's
    sampled robust optimum (in backlash between its samples) is refuted without a box evaluated
    to tighten a bound (212 of its 12 720 boxes were, before the verdict, with one queue)."""
    import copy

    import yaml

    from preloadcli.analysis import solve
    from preloadcli.spec import spec_from_dict

    data = copy.deepcopy(yaml.safe_load((SPECS / "wei-simaan-2010-disk.yaml").read_text()))
    data["method"] = "robust"
    loaded = spec_from_dict(data, base_dir=SPECS)
    sampled = solve(loaded, certify=False)
    inside: list[int] = []
    step = certifier._Run.step

    def recording(run: certifier._Run, boxes: certifier.Boxes) -> certifier.Boxes | None:
        inside.append(int(np.count_nonzero(boxes.inside_proven)))
        return step(run, boxes)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(certifier._Run, "step", recording)
        result = certify_design(loaded, np.asarray(sampled.preloads), np.asarray(sampled.home_pose))
    assert result.certificate.status == "backlash"
    assert len(inside) > 1 and sum(inside) == 0
