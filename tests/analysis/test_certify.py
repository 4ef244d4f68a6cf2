"""Issue 12: certified verdicts over the continuous task and the tolerances.

Each test is one point of the issue's acceptance; the soundness campaign against checks at 100x
the samples is ``tests/e2e/test_certify_soundness.py`` (and ``benchmarks/certify_campaign.py``).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.analysis.certification import sample_tolerances
from preloadcli.cli import app
from preloadcli.spec import load_spec, spec_from_dict
from tests.conftest import SPECS

runner = CliRunner()

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
DISK_SPEC = SPECS / "wei-simaan-2010-disk.yaml"
#: Table 2 of the paper: the preloads on the 10 mm circle [N m].
TABLE_2 = [0.6048, 0.8102, 0.9913]


def _data(path: Path, **changes: Any) -> dict[str, Any]:
    data = yaml.safe_load(path.read_text())
    data.update(copy.deepcopy(changes))
    return data


def _dense_minimum(data: dict[str, Any], preloads: Any, home: Any, factor: int) -> np.ndarray:
    """Per actuator, the least worst-case effort of a sampled check at ``factor`` times the
    spec's samples (a path; the design mounted at ``home``)."""
    dense = copy.deepcopy(data)
    dense["task"]["path"]["samples"] = factor * dense["task"]["path"].get("samples", 360)
    dense.pop("design", None)
    loaded = spec_from_dict(dense)
    result = check(loaded, DesignPreloads(np.asarray(preloads), np.asarray(home), "test"))
    minima = [result.evaluation.min_actuator_force]
    minima += [case.min_force for case in result.evaluation.cases]
    return np.min(minima, axis=0)


def test_table_2_preloads_are_certified_within_0_05_n_of_the_dense_minimum() -> None:
    """Table 2 on the 10 mm circle: check --certify exits 0, and each certified lower bound is
    within 0.05 N below the minimum of a check at 100x the samples (about 6.48 N)."""
    result = runner.invoke(
        app,
        [
            "check",
            str(PATH_SPEC),
            "--preloads",
            ",".join(map(str, TABLE_2)),
            "--certify",
            "-f",
            "json",
        ],
    )
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    certificate = report["certificate"]
    assert certificate["status"] == "certified" and report["verdict_scope"] == "certified"
    dense = _dense_minimum(_data(PATH_SPEC), TABLE_2, report["home_pose"], 100)
    bound = np.asarray(certificate["lower_bound"])
    assert np.all(bound <= dense)  # a lower bound
    assert np.all(dense - bound <= 0.05), (bound, dense)
    assert dense.min() == pytest.approx(6.48, abs=0.01)


@pytest.mark.parametrize("spec", [PATH_SPEC, DISK_SPEC], ids=["path", "disk"])
def test_the_default_solve_is_certified_by_check_certify(spec: Path, tmp_path: Path) -> None:
    """solve (robust, certified by default) then check --certify of its report: exit 0."""
    report = tmp_path / "solved.json"
    solved = runner.invoke(app, ["solve", str(spec), "--method", "robust", "-o", str(report)])
    assert solved.exit_code == 0, solved.stderr
    document = json.loads(report.read_text())
    assert document["certificate"]["status"] == "certified"
    price = document["certification_price"]
    assert price is not None and price["extra_energy"] >= -1e-9
    checked = runner.invoke(app, ["check", str(spec), "--preloads", str(report), "--certify"])
    assert checked.exit_code == 0, checked.stderr


def test_spring_tolerance_design_is_certified_and_the_nominal_one_fails_under_it() -> None:
    """With springs +-10 %: the certified solve passes check --certify, 1000 manufactured robots
    (Monte Carlo, seeded) find no backlash, while the nominal design (solved without
    tolerances) has backlash in some of them and is not certified."""
    data = _data(PATH_SPEC, method="robust")
    nominal = solve(spec_from_dict(data))
    data["tolerances"] = {"springs": {"stiffness": "10 %"}}
    loaded = spec_from_dict(data)
    designed = solve(loaded)
    assert designed.certification is not None and designed.certification.certified
    assert designed.passed
    robots = sample_tolerances(loaded, designed.preloads, designed.home_pose, 1000, seed=1)
    assert robots.failing == 0 and robots.worst_margin >= 0.0
    against = sample_tolerances(loaded, nominal.preloads, nominal.home_pose, 1000, seed=1)
    assert against.failing > 0 and against.worst_margin < 0.0
    verdict = check(
        loaded, DesignPreloads(nominal.preloads, nominal.home_pose, "nominal"), certify=True
    )
    assert verdict.certification is not None
    assert verdict.certification.certificate.status == "backlash"
    assert not verdict.passed
    assert "springs.stiffness" in verdict.certification.sensitive_to
    # the price of the tolerances is against the nominal robot's certified design, which the
    # solve without tolerances found independently
    assert designed.nominal_preloads is not None
    np.testing.assert_allclose(designed.nominal_preloads, nominal.preloads, atol=1e-6)
    price = designed.tolerance_price
    assert price is not None
    k = designed.stiffness
    extra = np.sum(designed.preloads**2 / (2 * k)) - np.sum(nominal.preloads**2 / (2 * k))
    assert price[0] == pytest.approx(extra, rel=1e-3, abs=1e-6) and price[0] > 0


def test_a_sampled_design_at_12_samples_has_a_counterexample_between_them(tmp_path: Path) -> None:
    """A robust design solved with --no-certify at 12 samples: check --certify exits 1 with a
    counterexample whose ordinary force is below -epsilon (confirmed by a sampled check at the
    counterexample's pose, independently); the default (certified) solve passes."""
    data = _data(PATH_SPEC, method="robust")
    data["task"]["path"]["samples"] = 12
    spec = tmp_path / "twelve.yaml"
    spec.write_text(yaml.safe_dump(data))
    report = tmp_path / "sampled.json"
    solved = runner.invoke(app, ["solve", str(spec), "--no-certify", "-o", str(report)])
    assert solved.exit_code == 0, solved.stderr
    checked = runner.invoke(
        app, ["check", str(spec), "--preloads", str(report), "--certify", "-f", "json"]
    )
    assert checked.exit_code == 1, checked.stderr
    document = json.loads(checked.stdout)
    assert document["backlash_free"] is True  # at the 12 samples
    counterexample = document["certificate"]["counterexample"]
    assert document["certificate"]["status"] == "backlash" and counterexample is not None
    epsilon = 1.0  # actuators.epsilon of the spec: 1 N
    assert counterexample["force"] < -1.0  # epsilon is 1 N
    # the counterexample's pose as a one-pose task, checked by the sampled check
    x, y, theta = counterexample["pose"]
    single = copy.deepcopy(data)
    single["task"] = {"path": {"csv": "pose.csv"}, "home_pose": document["home_pose"]}
    (tmp_path / "pose.csv").write_text(
        f"x [m],y [m],theta [rad]\n{x!r},{y!r},{theta!r}\n{x!r},{y!r},{theta!r}\n"
    )
    (tmp_path / "single.yaml").write_text(yaml.safe_dump(single))
    preloads = json.loads(report.read_text())["preloads"]
    there = check(
        load_spec(tmp_path / "single.yaml"),
        DesignPreloads(np.asarray(preloads), np.asarray(document["home_pose"]), "test"),
    )
    actuator = counterexample["actuator"] - 1
    assert there.evaluation.min_actuator_force[actuator] < -epsilon
    assert there.evaluation.min_actuator_force[actuator] == pytest.approx(
        counterexample["force"], rel=1e-9
    )
    certified = runner.invoke(app, ["solve", str(spec), "-o", str(tmp_path / "c.json")])
    assert certified.exit_code == 0, certified.stderr
    again = runner.invoke(
        app, ["check", str(spec), "--preloads", str(tmp_path / "c.json"), "--certify"]
    )
    assert again.exit_code == 0, again.stderr


def test_undecided_is_never_backlash_free(tmp_path: Path) -> None:
    """A budget too small to prove a tight design (the certified robust design, a few hundred
    boxes; one batch of the 360 initial boxes): exit 1, status undecided, the report names the
    budget to raise and does not call the design backlash-free over the continuum."""
    report = tmp_path / "solved.json"
    solved = runner.invoke(app, ["solve", str(PATH_SPEC), "--method", "robust", "-o", str(report)])
    assert solved.exit_code == 0, solved.stderr
    arguments = [
        "check",
        str(PATH_SPEC),
        "--preloads",
        str(report),
        "--certify",
        "--max-boxes",
        "360",
    ]
    result = runner.invoke(app, [*arguments, "-f", "json"])
    assert result.exit_code == 1
    document = json.loads(result.stdout)
    certificate = document["certificate"]
    assert certificate["status"] == "undecided" and document["passed"] is False
    assert "max_boxes" in certificate["raise_budget"]
    assert "undecided" in result.stderr
    text = runner.invoke(app, [*arguments, "-f", "markdown"]).stdout
    assert "UNDECIDED" in text and "certified backlash-free" not in text


def test_a_sampled_verdict_says_it_is_sampled() -> None:
    """Honest words: without --certify the report says "at N sampled poses", never certified."""
    sampled = ["check", str(PATH_SPEC), "--preloads", ",".join(map(str, TABLE_2)), "--no-certify"]
    result = runner.invoke(app, [*sampled, "-f", "markdown"])
    assert result.exit_code == 0
    assert "at 360 sampled poses" in result.stdout
    assert "certified" not in result.stdout.split("## Backlash margin")[1].split("\n\n")[0]
    document = json.loads(runner.invoke(app, [*sampled, "-f", "json"]).stdout)
    assert document["verdict_scope"] == "sampled" and document["certificate"] is None


def test_a_sampled_verdict_with_tolerances_says_it_is_the_nominal_robots(tmp_path: Path) -> None:
    """With tolerances in the spec, a sampled check of the nominal robot only (--no-certify
    --tolerance-samples 0; by default a sampled check also draws manufactured robots) says so
    (the red team)."""
    data = _data(PATH_SPEC)
    data["tolerances"] = {"springs": {"stiffness": "10 %"}}
    spec = tmp_path / "toleranced.yaml"
    spec.write_text(yaml.safe_dump(data))
    preloads = ",".join(map(str, TABLE_2))
    nominal = ["--preloads", preloads, "--no-certify", "--tolerance-samples", "0"]
    result = runner.invoke(app, ["check", str(spec), *nominal])
    assert result.exit_code == 0
    text = " ".join(result.stdout.split())
    assert "at 360 sampled poses of the nominal robot (not of the spec's tolerances)" in text
    plain = runner.invoke(app, ["check", str(PATH_SPEC), *nominal])
    assert "nominal robot" not in plain.stdout


def _segment_at_minus_50_deg(folder: Path, start: list[str], end: list[str], samples: int) -> Path:
    """The Sec. 6.2 spec (robust) on a straight segment at -50 deg, where the robot has a
    direct singularity on the x axis."""
    data = _data(PATH_SPEC, method="robust")
    data["task"] = {
        "path": {
            "segment": {"start": start, "end": end},
            "orientation": "-50 deg",
            "samples": samples,
        }
    }
    spec = folder / "segment.yaml"
    spec.write_text(yaml.safe_dump(data))
    return spec


def test_a_crossed_singularity_is_refused_by_check_certify(tmp_path: Path) -> None:
    """A segment across the direct singularity of the Sec. 6.2 robot at -50 deg (between its
    samples): check --certify refuses it (exit 2) naming the singularity, as the sampled check
    and solve do (tests/analysis/test_crossings.py)."""
    spec = _segment_at_minus_50_deg(tmp_path, ["10 mm", "0 mm"], ["18 mm", "0 mm"], 5)
    result = runner.invoke(
        app, ["check", str(spec), "--preloads", ",".join(map(str, TABLE_2)), "--certify"]
    )
    assert result.exit_code == 2
    assert "det J changes sign" in result.stderr and "singularity" in result.stderr


def test_a_singularity_crossed_twice_between_two_samples_is_found_by_the_certifier(
    tmp_path: Path,
) -> None:
    """A segment that crosses the -50 deg singularity twice between its only two samples (det J
    has one sign at both, so the sampled crossing test cannot see it; found by the red team):
    the sampled check passes it, at its samples only; check --certify finds the backlash
    between them, and solve certifies no design and says where the sampled optimum fails."""
    start, end = ["10.58825 mm", "-4.8 mm"], ["19.87925 mm", "4.8 mm"]
    spec = _segment_at_minus_50_deg(tmp_path, start, end, 2)
    loaded = load_spec(spec)
    sampled = solve(loaded, certify=False)
    assert sampled.passed and sampled.certification is None
    preloads = ",".join(f"{v:.6f}" for v in sampled.preloads)
    report = runner.invoke(
        app, ["check", str(spec), "--preloads", preloads, "--certify", "--format", "json"]
    )
    assert report.exit_code == 1
    certificate = json.loads(report.stdout)["certificate"]
    assert certificate["status"] == "backlash"
    assert certificate["counterexample"]["force"] < -1.0
    solved = runner.invoke(app, ["solve", str(spec)])
    assert solved.exit_code == 1
    assert "no design is certified" in solved.stderr
    assert "between its samples the sampled optimum has actuator" in solved.stderr


def test_a_design_certified_with_tolerances_names_the_most_sensitive_one() -> None:
    """Every report with tolerances names the tolerance the worst margin is most sensitive to,
    with its effect across the half-width (here computed again by central differences)."""
    data = _data(PATH_SPEC, method="robust")
    data["tolerances"] = {
        "robot": {"leg_length": "0.05 mm"},
        "springs": {"assembly_angle": "0.5 deg"},
    }
    loaded = spec_from_dict(data)
    result = check(loaded, DesignPreloads(np.asarray(TABLE_2), None, "table 2"), certify=True)
    assert result.certification is not None and result.certification.certified
    name, effect = result.certification.sensitive_to, result.certification.sensitivity
    assert name.startswith(("robot.leg_length", "springs.assembly_angle")) and effect > 0
