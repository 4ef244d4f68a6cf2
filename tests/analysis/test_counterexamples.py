"""Issue 23, items 5 and 20: a counterexample says what fails, in the user's units.

Item 5: a counterexample under tolerances at a sampled pose was explained as "backlash between
the samples"; the cause is the manufactured robot. The explanation must say whether the pose is a
sample (then the robot is a manufactured one, and which) or between which samples it lies.
Item 20: the manufactured robot was printed as normalised fractions with legs numbered from 0;
it is printed as the dimensions that differ from nominal, in mm / deg / %, legs from 1.
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.cli import app
from preloadcli.spec import spec_from_dict
from tests.conftest import SPECS

runner = CliRunner()
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"


def _data(**changes: Any) -> dict[str, Any]:
    data = yaml.safe_load(PATH_SPEC.read_text())
    data.update(copy.deepcopy(changes))
    return data


def _nominal_design(data: dict[str, Any]) -> Any:
    """The robust design of the spec without its tolerances, certified (nominal robot)."""
    nominal = copy.deepcopy(data)
    nominal.pop("tolerances", None)
    return solve(spec_from_dict(nominal))


def test_a_counterexample_at_a_sample_names_the_tolerance_corner(tmp_path: Path) -> None:
    """The nominal certified design under springs +-10 % and legs +-0.05 mm: check --certify
    finds backlash; the counterexample is a manufactured robot, each dimension that differs
    is printed in mm or % (legs from 1) and agrees with the normalised tolerances it comes
    from (a second computation from the report's own fractions)."""
    data = _data(method="robust")
    data["tolerances"] = {
        "springs": {"stiffness": "10 %"},
        "robot": {"leg_length": "0.05 mm"},
    }
    designed = _nominal_design(data)
    spec = tmp_path / "toleranced.yaml"
    data["design"] = {"preloads": [f"{v:.9f} N*m" for v in designed.preloads]}
    spec.write_text(yaml.safe_dump(data))
    figures = tmp_path / "figures"
    result = runner.invoke(
        app, ["check", str(spec), "--certify", "-f", "json", "--plot", str(figures)]
    )
    assert result.exit_code == 1, result.stderr
    assert (figures / "check-certificate.png").is_file()  # a counterexample under tolerances
    report = json.loads(result.stdout)
    x = report["certificate"]["counterexample"]
    assert x is not None
    fractions = x["tolerances"]
    assert "robot.leg_length (leg 1)" in fractions  # legs numbered from 1
    assert not any("[0]" in name for name in fractions)
    manufactured = {m["name"]: m for m in x["manufactured"]}
    assert manufactured, x
    for k in range(3):
        fraction = fractions[f"springs.stiffness (spring {k + 1})"]
        name = f"spring {k + 1} stiffness"
        if fraction == 0.0:
            assert name not in manufactured
            continue
        row = manufactured[name]
        assert row["manufactured"] == np.float64(row["nominal"]) * (1 + 0.1 * fraction)
        assert f"({100 * 0.1 * fraction:+.2f} %)" in row["text"]
    for k in range(3):
        fraction = fractions[f"robot.leg_length (leg {k + 1})"]
        if fraction != 0.0:
            row = manufactured[f"leg {k + 1} length"]
            assert abs(row["manufactured"] - row["nominal"] - 0.05e-3 * fraction) < 1e-15
            assert f"({0.05 * fraction:+.3f} mm)" in row["text"]
    # where: a sample, or between two named samples; and never a bare "between the samples"
    where = x["where"]
    if x["at_sample"] is not None:
        assert where.startswith(f"at path sample {x['at_sample']} of 360")
        assert "manufactured robot" in where
    else:
        assert re.match(r"between path samples \d+ and \d+ of 360", where), where
    assert "backlash between the samples" not in result.stderr
    assert where in result.stderr
    for row in x["manufactured"]:
        assert row["text"] in where


def test_a_counterexample_of_the_nominal_robot_between_samples_names_them() -> None:
    """A sampled design at 12 samples without tolerances: the counterexample lies between two
    consecutive path samples, named (1-based), for the nominal robot."""
    data = _data(method="robust")
    data["task"]["path"]["samples"] = 12
    loaded = spec_from_dict(data)
    sampled = solve(loaded, certify=False)
    verdict = check(
        loaded, DesignPreloads(sampled.preloads, sampled.home_pose, "sampled"), certify=True
    )
    assert verdict.certification is not None
    cause = verdict.certification.cause
    assert cause is not None and cause.at_sample is None and cause.between is not None
    first, second = cause.between
    assert (second - first) % 12 == 1
    assert cause.manufactured == ()
    expected = f"between path samples {first + 1} and {second + 1} of 12, for the nominal robot"
    assert cause.text == expected
    # the counterexample's angle on the circle lies between those two samples' angles
    pose = verdict.certification.certificate.counterexample.pose  # type: ignore[union-attr]
    angle = np.rad2deg(np.arctan2(pose[1], pose[0])) % 360
    assert first * 30 <= angle <= first * 30 + 30


def test_a_counterexample_at_a_task_sample_is_said_to_be_of_the_manufactured_robot() -> None:
    """The explanation of a counterexample placed exactly at a sample of the task (where the
    sampled check of the nominal robot passed) names that sample and the manufactured robot;
    one off the grid of a workspace names the nearest sample and its distance."""
    from preloadcli.analysis.certification import certification_problem, counterexample_cause
    from preloadcli.core.certifier import Counterexample

    data = _data(method="robust")
    data["tolerances"] = {"springs": {"stiffness": "10 %", "assembly_angle": "0.5 deg"}}
    loaded = spec_from_dict(data)
    setup = certification_problem(loaded, np.array([10e-3, 0.0, 0.0]))
    sample = np.asarray(setup.task.poses[36])
    deltas = np.array([0.0, -1.0, 0.0, 1.0, 0.0, 0.0])  # spring 2 rate, spring 1 angle
    example = Counterexample(sample, 2, -1.2, np.zeros(3), None, deltas)
    cause = counterexample_cause(setup.problem, setup.task, example)
    assert cause.at_sample == 36 and cause.between is None and cause.corner
    assert [m.name for m in cause.manufactured] == [
        "spring 2 stiffness",
        "spring 1 assembly angle",
    ]
    assert cause.text == (  # sample 37 is at 36 deg on the 10 mm circle
        "at path sample 37 of 360 ([8.090 mm, 5.878 mm, 0.000 deg]), for the manufactured "
        "robot (a tolerance corner) spring 2 stiffness 0.9 N m/rad (-10.00 %), spring 1 "
        "assembly angle +0.500 deg"
    )
    halfway = Counterexample(sample, 2, -1.2, np.zeros(3), None, deltas * 0.5)
    assert (
        "(within the tolerances)" in counterexample_cause(setup.problem, setup.task, halfway).text
    )


def test_a_workspace_counterexample_off_the_grid_names_the_nearest_sample(tmp_path: Path) -> None:
    """A rectangle of -9.75 .. 9.75 mm at 0.5 mm, its sampled robust design under springs
    +-5 %: the counterexample's explanation gives the manufactured rates and, off the grid,
    the nearest grid pose and its distance (never a grid pose called between samples)."""
    data = yaml.safe_load((SPECS / "wei-simaan-2010-disk.yaml").read_text())
    data["method"] = "robust"
    data["task"] = {
        "workspace": {
            "rectangle": {"min": ["-9.75 mm", "-9.75 mm"], "max": ["9.75 mm", "9.75 mm"]},
            "resolution": "1.5 mm",
            "orientation": "0 deg",
        }
    }
    sampled = solve(spec_from_dict(data), certify=False)
    data["tolerances"] = {"springs": {"stiffness": "5 %"}}
    loaded = spec_from_dict(data)
    verdict = check(
        loaded, DesignPreloads(sampled.preloads, sampled.home_pose, "sampled"), certify=True
    )
    assert verdict.certification is not None
    cause = verdict.certification.cause
    example = verdict.certification.certificate.counterexample
    assert cause is not None and example is not None
    assert "spring" in cause.text and "stiffness" in cause.text
    assert any(m.text.endswith(("(-5.00 %)", "(+5.00 %)")) for m in cause.manufactured)
    from preloadcli.analysis.certification import certification_problem

    poses = certification_problem(loaded, sampled.home_pose).task.poses
    gaps = np.max(np.abs(poses - example.pose), axis=1)
    if cause.at_sample is None:
        assert gaps.min() > 1e-9
        assert cause.text.startswith("between the task's samples (the nearest sample is ")
        gap = np.linalg.norm(poses[gaps.argmin(), :2] - example.pose[:2]) * 1e3
        assert f"{gap:.3g} mm away)" in cause.text
    else:
        assert gaps[cause.at_sample] <= 1e-9
        assert cause.text.startswith(f"at task sample {cause.at_sample + 1} of ")


def test_a_counterexample_of_many_dimensions_is_one_short_line() -> None:
    """Twelve toleranced parameters at a corner: the sentence names six and says how many more
    (the report lists them all), so that the message stays one line of the fuzz harness's
    length (600 characters)."""
    from preloadcli.analysis.certification import certification_problem, counterexample_cause
    from preloadcli.core.certifier import Counterexample

    data = _data(method="robust")
    data["tolerances"] = {
        "robot": {"leg_length": "0.05 mm", "base_radius": "0.1 mm"},
        "springs": {"stiffness": "10 %", "assembly_angle": "0.5 deg"},
    }
    setup = certification_problem(spec_from_dict(data), np.array([10e-3, 0.0, 0.0]))
    count = setup.problem.tolerances.count
    assert count == 12
    deltas = np.where(np.arange(count) % 2 == 0, 1.0, -1.0)
    example = Counterexample(np.array([0.0, 0.0, 0.0]), 1, -2.0, np.zeros(3), None, deltas)
    cause = counterexample_cause(setup.problem, setup.task, example)
    assert len(cause.manufactured) > 6
    assert f"and {len(cause.manufactured) - 6} more" in cause.text
    assert len(cause.text) < 600 and "\n" not in cause.text
