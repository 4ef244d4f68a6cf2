"""Robots with mass through solve and check (docs/dynamics.md): the time law's scale, the
weight against an equal wrench offset, zero mass against today's reports, bad input."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.core.architectures import ARCHITECTURES
from tests.conftest import SPECS

runner = CliRunner()
DYNAMICS_SPEC = SPECS / "wei-simaan-2010-dynamics.yaml"
#: Wei & Simaan 2010, Table 2 [N m].
TABLE_2 = "0.6048,0.8102,0.9913"


def _spec(path: Path = DYNAMICS_SPEC) -> dict[str, Any]:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


def _write(tmp_path: Path, data: dict[str, Any], name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _run(*args: str) -> tuple[int, dict[str, Any] | None, str]:
    result = runner.invoke(app, [*args, "--format", "json"])
    document = json.loads(result.stdout) if result.stdout.strip() else None
    return result.exit_code, document, result.stderr


def test_the_largest_time_scale_is_where_the_margin_closes(tmp_path: Path) -> None:
    """Check the Table 2 design on the timed circle, then the same time law run at the
    reported largest scale k (duration / k, acceleration * k^2): the smallest margin is 0
    there, and a little faster the design fails (an independent run of the dynamics)."""
    code, report, _ = _run("check", str(DYNAMICS_SPEC), "-p", TABLE_2)
    assert code == 0 and report is not None
    motion = report["motion"]
    assert motion["kind"] == "timed" and motion["scales_exist"]
    k = motion["max_scale"]
    assert k is not None and k > 1.0
    for factor, passes in ((1.0, True), (1.001, False)):
        data = _spec()
        timing = data["task"]["path"]["timing"]
        timing["duration"] = f"{1.0 / (k * factor)!r} s"
        timing["acceleration"] = f"{0.5 * (k * factor) ** 2!r} m/s^2"
        code, faster, _ = _run(
            "check", str(_write(tmp_path, data)), "-p", TABLE_2, "--no-certify"
        )  # the largest scale is the samples' (the certifier may refute it between them)
        assert faster is not None
        assert (code == 0) is passes
        if passes:
            assert abs(faster["min_margin"]) < 1e-6
            assert faster["motion"]["max_scale"] == pytest.approx(1.0, rel=1e-6)


def test_a_solve_for_the_motion_passes_its_check(tmp_path: Path) -> None:
    """The design solved for the timed circle passes check on it; a design solved without
    mass, checked with the motion made three times faster, fails (the motion matters)."""
    code, solved, _ = _run("solve", str(DYNAMICS_SPEC))
    assert code == 0 and solved is not None and solved["verdict_scope"] == "certified"
    preloads = ",".join(repr(v) for v in solved["preloads"])
    code, checked, _ = _run("check", str(DYNAMICS_SPEC), "-p", preloads)
    assert code == 0 and checked is not None
    assert checked["motion"]["min_scale"] <= 1.0 <= checked["motion"]["max_scale"]
    data = _spec()
    data["task"]["path"]["timing"].update({"duration": "0.2 s", "acceleration": "12.5 m/s^2"})
    code, fast, _ = _run("check", str(_write(tmp_path, data)), "-p", preloads)
    assert code == 1 and fast is not None and not fast["backlash_free"]


def test_weight_equals_the_same_wrench_offset(tmp_path: Path) -> None:
    """A vertical robot: a 2 kg platform (centre at its reference point) under gravity loads
    the actuators exactly as a wrench offset [0, -m g, 0]: the same solved preloads. And it
    needs more preload than the weightless robot on the legs that carry it."""
    base = _spec(SPECS / "wei-simaan-2010-path.yaml")
    base["method"] = "robust"
    base["wrench"].pop("cases")
    heavy = copy.deepcopy(base)
    heavy["robot"]["platform"] = {"mass": "2 kg", "inertia": "4.5e-4 kg*m^2"}
    heavy["gravity"] = ["0 m/s^2", "-9.81 m/s^2"]
    offset = copy.deepcopy(base)
    offset["wrench"]["offset"] = ["0 N", f"{-2 * 9.81!r} N", "0 N*m"]
    results = {}
    for name, data in (("base", base), ("heavy", heavy), ("offset", offset)):
        code, report, _ = _run("solve", str(_write(tmp_path, data, f"{name}.yaml")), "--no-certify")
        assert code == 0 and report is not None
        results[name] = report
    assert np.allclose(results["heavy"]["preloads"], results["offset"]["preloads"], atol=2e-6)
    assert results["heavy"]["motion"]["kind"] == "weight"
    grown = np.asarray(results["heavy"]["preloads"]) - np.asarray(results["base"]["preloads"])
    assert np.max(grown) > 0.01  # N m: measurably more on the legs that carry the weight
    preloads = ",".join(repr(v) for v in results["heavy"]["preloads"])
    code, checked, _ = _run("check", str(_write(tmp_path, heavy, "heavy.yaml")), "-p", preloads)
    assert code == 0 and checked is not None and checked["passed"]
    weightless = ",".join(repr(v) for v in results["base"]["preloads"])
    code, _, _ = _run("check", str(_write(tmp_path, heavy, "heavy.yaml")), "-p", weightless)
    assert code == 1


def test_motion_bounds_scale_of_the_accelerations(tmp_path: Path) -> None:
    """A workspace with motion bounds: the reported largest factor on the acceleration bounds
    closes the margin when the bounds are scaled by it (an independent run)."""
    data = _spec(SPECS / "wei-simaan-2010-disk.yaml")
    data["method"] = "robust"
    data["robot"]["platform"] = {"mass": "0.2 kg", "inertia": "4.5e-5 kg*m^2"}
    data["robot"]["links"] = [
        {"mass": "0.02 kg", "inertia": "4e-6 kg*m^2", "center": ["25 mm", "0 mm"]}
    ]
    data["actuators"]["moving_mass"] = "0.05 kg"
    data["task"]["workspace"]["resolution"] = "2 mm"
    data["task"]["motion"] = {
        "max_speed": "0.1 m/s",
        "max_acceleration": "2 m/s^2",
        "max_angular_speed": "1 rad/s",
        "max_angular_acceleration": "20 rad/s^2",
    }
    code, report, _ = _run("check", str(_write(tmp_path, data)), "-p", TABLE_2, "--no-certify")
    assert report is not None and report["motion"]["kind"] == "bounds"
    s = report["motion"]["max_scale"]
    assert s is not None and s > 0
    scaled = copy.deepcopy(data)
    motion = scaled["task"]["motion"]
    motion["max_acceleration"] = f"{2 * s!r} m/s^2"
    motion["max_angular_acceleration"] = f"{20 * s!r} rad/s^2"
    code, at_scale, _ = _run(
        "check", str(_write(tmp_path, scaled)), "-p", TABLE_2, "--no-certify"
    )  # the samples' scale: the certifier may refute it between them
    assert at_scale is not None and abs(at_scale["min_margin"]) < 1e-6


def _drop_spec(report: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in report.items() if key not in ("spec", "name")}


@pytest.mark.parametrize(
    "name",
    sorted(p.name for p in SPECS.glob("*.yaml") if p.name != DYNAMICS_SPEC.name),
)
def test_zero_mass_gives_the_massless_report(tmp_path: Path, name: str) -> None:
    """Every bundled spec with every body's mass given as zero (and gravity): the same solve
    report as without (the spec's echo aside), and a spec without them serialises without
    them (the report of the bundled spec has no motion section)."""
    data = _spec(SPECS / name)
    code, plain, _ = _run("solve", str(SPECS / name), "--no-certify")
    assert plain is not None and "motion" not in plain
    assert not {"platform", "links", "gravity"} & (set(plain["spec"]["robot"]) | set(plain["spec"]))
    zero = copy.deepcopy(data)
    zero["robot"]["platform"] = {"mass": 0.0, "inertia": 0.0}
    zero["gravity"] = [0.0, -9.81]
    zero["actuators"]["moving_mass"] = 0.0
    path = _write(tmp_path, zero, name)
    code_zero, massless, err = _run("solve", str(path), "--no-certify")
    if not ARCHITECTURES[data["robot"].get("architecture", "3-PRR")].dynamics:
        # dynamics not modelled (the registry says so): refused, naming the keys
        assert code_zero == 2 and "robot: platform: a " in err and "not modelled" in err, err
        return
    assert code_zero == code and massless is not None
    assert _drop_spec(massless) == _drop_spec(plain)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (
            {"task": {"path": {"timing": {"duration": "0.1 s", "acceleration": "0.5 m/s^2"}}}},
            "task.path.timing",
        ),
        ({"robot": {"platform": {"mass": "-0.2 kg"}}}, "robot.platform.mass"),
        (
            {
                "robot": {
                    "platform": {"mass": "0.2 kg", "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, -1e-5]]}
                }
            },
            "robot.platform.inertia",
        ),
        ({"robot": {"platform": {"inertia": "-1e-5 kg*m^2"}}}, "robot.platform.inertia"),
        ({"robot": {"links": [{"mass": 0.1}, {"mass": 0.1}]}}, "robot.links"),
        ({"actuators": {"moving_mass": "1e-5 kg*m^2"}}, "actuators: moving_mass"),
        ({"task": {"path": {"timing": {"duration": "1 s"}}}}, "task.path.timing"),
        ({"gravity": ["9.81 m/s", 0]}, "gravity"),
    ],
)
def test_bad_dynamics_input_exits_2_naming_the_field(
    tmp_path: Path, change: dict[str, Any], field: str
) -> None:
    data = _spec()

    def merge(target: dict[str, Any], update: dict[str, Any]) -> None:
        for key, value in update.items():
            if isinstance(value, dict) and isinstance(target.get(key), dict):
                merge(target[key], value)
            else:
                target[key] = value

    merge(data, change)
    if "timing" in change.get("task", {}).get("path", {}):
        data["task"]["path"]["timing"] = change["task"]["path"]["timing"]
    result = runner.invoke(app, ["check", str(_write(tmp_path, data)), "-p", TABLE_2])
    assert result.exit_code == 2, result.output
    assert field in result.stderr
    assert "Traceback" not in result.output


def test_a_robot_with_mass_gets_a_certified_verdict() -> None:
    """The certifier encloses the motion's loads: check (certified by default, or with
    --certify) certifies the Table 2 design on the timed circle; --no-certify is sampled."""
    for options, scope in (
        ((), "certified"),
        (("--certify",), "certified"),
        (("--no-certify",), "sampled"),
    ):
        result = runner.invoke(
            app, ["check", str(DYNAMICS_SPEC), "-p", TABLE_2, *options, "-f", "json"]
        )
        assert result.exit_code == 0, result.stderr
        report = json.loads(result.stdout)
        assert report["verdict_scope"] == scope
        if scope == "certified":
            assert report["certificate"]["status"] == "certified"


def test_the_efforts_figure_is_drawn_for_a_robot_with_mass(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    result = runner.invoke(
        app, ["check", str(DYNAMICS_SPEC), "-p", TABLE_2, "--plot", str(tmp_path)]
    )
    assert result.exit_code == 0
    assert (tmp_path / "check-efforts.png").stat().st_size > 0


def test_monte_carlo_wrenches_with_the_motion_never_beat_the_closed_form() -> None:
    """Sampled wrenches plus the motion's load never fall below the closed-form worst case."""
    code, report, _ = _run("check", str(DYNAMICS_SPEC), "-p", TABLE_2, "--monte-carlo", "40")
    assert code == 0 and report is not None
    assert report["monte_carlo"]["sound"]
