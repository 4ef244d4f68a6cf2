"""Certified verdicts of robots with mass (docs/dynamics.md): the certifier encloses the motion's
loads over the continuous task, so a dense sampled check never finds an effort below the
certified bound, and what the certifier refutes between the samples is real."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from tests.analysis.test_dynamics import TABLE_2, _spec, _write
from tests.conftest import SPECS

runner = CliRunner()


def _run(*args: str) -> tuple[int, dict[str, Any]]:
    result = runner.invoke(app, [*args, "--format", "json"])
    assert result.stdout.strip(), result.stderr
    return result.exit_code, json.loads(result.stdout)


def _fast_circle(duration: float, profile: str = "trapezoidal") -> dict[str, Any]:
    data = _spec()
    timing: dict[str, Any] = {"profile": profile, "duration": f"{duration} s"}
    timing["acceleration"] = "40 m/s^2"
    if profile == "s_curve":
        timing["jerk"] = "20000 m/s^3"
    data["task"]["path"]["timing"] = timing
    return data


def _segment() -> dict[str, Any]:
    data = _spec()
    data["task"]["path"] = {
        "segment": {"start": ["-10 mm", "-5 mm"], "end": ["10 mm", "5 mm"]},
        "samples": 200,
        "timing": {"profile": "trapezoidal", "duration": "0.06 s", "acceleration": "30 m/s^2"},
    }
    return data


def _vertical() -> dict[str, Any]:
    data = _spec(SPECS / "wei-simaan-2010-path.yaml")
    data["method"] = "robust"
    data["wrench"].pop("cases")
    data["robot"]["platform"] = {"mass": "2 kg", "inertia": "4.5e-4 kg*m^2"}
    data["gravity"] = ["0 m/s^2", "-9.81 m/s^2"]
    return data


def _dense(data: dict[str, Any], samples: int = 20_000) -> dict[str, Any]:
    dense = copy.deepcopy(data)
    dense["task"]["path"]["samples"] = samples
    return dense


CASES = {
    "timed circle (trapezoidal, 1 s)": (_spec, TABLE_2),
    "timed circle (trapezoidal, 0.1 s)": (lambda: _fast_circle(0.1), TABLE_2),
    "timed circle (s-curve, 0.11 s)": (lambda: _fast_circle(0.11, "s_curve"), TABLE_2),
    "timed segment": (_segment, TABLE_2),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_dense_check_never_beats_the_certified_bound(tmp_path: Path, case: str) -> None:
    """The certified lower bound of each actuator's effort (with the motion's load) is never
    above what a check at 20 000 samples finds (an independent, float code path: the path's
    tangent and curvature written out, the time law inverted at each sample)."""
    build, preloads = CASES[case]
    data = build()
    code, certified = _run("check", str(_write(tmp_path, data)), "-p", preloads)
    certificate = certified["certificate"]
    assert code == 0 and certificate["status"] == "certified", certificate
    bound = np.asarray(certificate["lower_bound"])
    code, dense = _run(
        "check", str(_write(tmp_path, _dense(data), "dense.yaml")), "-p", preloads, "--no-certify"
    )
    assert code == 0
    found = np.asarray(dense["min_actuator_force"])
    assert np.all(found >= bound - 1e-9), (found, bound)
    assert np.max(found - bound) < 0.5  # N: the bound is tight enough to mean something


def test_a_backlash_between_the_samples_is_found_and_real(tmp_path: Path) -> None:
    """The Table 2 design on the circle in 0.0985 s (40 m/s^2): backlash-free at the 360
    samples, but the certifier finds actuator 2 below -epsilon between two of them (at the
    end of the acceleration phase), and a check at 36 000 samples confirms it."""
    data = _fast_circle(0.0985)
    path = _write(tmp_path, data)
    code, sampled = _run("check", str(path), "-p", TABLE_2, "--no-certify")
    assert code == 0 and sampled["backlash_free"]
    code, certified = _run("check", str(path), "-p", TABLE_2)
    certificate = certified["certificate"]
    assert code == 1 and certificate["status"] == "backlash"
    counterexample = certificate["counterexample"]
    assert counterexample["actuator"] == 2 and counterexample["force"] < -1.0
    code, dense = _run(
        "check",
        str(_write(tmp_path, _dense(data, 36_000), "dense.yaml")),
        "-p",
        TABLE_2,
        "--no-certify",
    )
    assert code == 1 and dense["min_actuator_force"][1] < -1.0


def test_a_vertical_robots_certified_design_passes_check(tmp_path: Path) -> None:
    """A heavy platform under gravity: the certified solve needs measurably more preload on
    the legs that carry it than the weightless robot, and its design passes check (certified
    by default) and a check at 20 000 samples."""
    heavy = _vertical()
    weightless = _spec(SPECS / "wei-simaan-2010-path.yaml")
    weightless["method"] = "robust"
    weightless["wrench"].pop("cases")
    code, solved = _run("solve", str(_write(tmp_path, heavy, "heavy.yaml")))
    assert code == 0 and solved["verdict_scope"] == "certified"
    code, base = _run("solve", str(_write(tmp_path, weightless, "base.yaml")))
    assert code == 0
    grown = np.asarray(solved["preloads"]) - np.asarray(base["preloads"])
    assert np.max(grown) > 0.1  # N m
    preloads = ",".join(repr(v) for v in solved["preloads"])
    code, checked = _run("check", str(_write(tmp_path, heavy, "heavy.yaml")), "-p", preloads)
    assert code == 0 and checked["certificate"]["status"] == "certified"
    code, dense = _run(
        "check",
        str(_write(tmp_path, _dense(heavy), "dense.yaml")),
        "-p",
        preloads,
        "--no-certify",
    )
    assert code == 0 and dense["backlash_free"]
    weightless_design = ",".join(repr(v) for v in base["preloads"])
    code, failing = _run(
        "check", str(_write(tmp_path, heavy, "heavy.yaml")), "-p", weightless_design
    )
    assert code == 1 and failing["certificate"]["status"] == "backlash"


def test_motion_bounds_over_a_disk_are_certified(tmp_path: Path) -> None:
    """A disk workspace with motion bounds: the robust design solved at the samples with a
    0.2 N margin is certified over the disk by check, and a check on a finer grid finds no
    effort below the certified bound."""
    data = _spec(SPECS / "wei-simaan-2010-disk.yaml")
    data["method"] = "robust"
    data["robot"]["platform"] = {"mass": "0.2 kg", "inertia": "4.5e-5 kg*m^2"}
    data["actuators"]["moving_mass"] = "0.05 kg"
    data["task"]["workspace"]["disk"]["radius"] = "4 mm"  # small: the test stays quick
    data["task"]["workspace"]["resolution"] = "1 mm"
    data["task"]["motion"] = {"max_speed": "0.1 m/s", "max_acceleration": "2 m/s^2"}
    data["limits"] = {"margin": "0.2 N"}
    path = _write(tmp_path, data)
    code, solved = _run("solve", str(path), "--no-certify")
    assert code == 0
    preloads = ",".join(repr(v) for v in solved["preloads"])
    data["limits"] = {"margin": "0 N"}
    code, checked = _run("check", str(_write(tmp_path, data)), "-p", preloads)
    assert code == 0 and checked["certificate"]["status"] == "certified"
    bound = np.asarray(checked["certificate"]["lower_bound"])
    fine = copy.deepcopy(data)
    fine["task"]["workspace"]["resolution"] = "0.1 mm"
    code, dense = _run(
        "check", str(_write(tmp_path, fine, "fine.yaml")), "-p", preloads, "--no-certify"
    )
    assert code == 0 and np.all(np.asarray(dense["min_actuator_force"]) >= bound - 1e-9)


def _quintic_circle_csv(path: Path, rows: int, duration: float = 0.5) -> None:
    """The 10 mm circle once round, rest to rest, its angle a quintic in time."""
    t = np.linspace(0.0, duration, rows)
    u = t / duration
    phase = 2 * np.pi * (10 * u**3 - 15 * u**4 + 6 * u**5)
    lines = ["t [s], x [mm], y [mm], theta [deg]"]
    lines += [
        f"{float(a)!r}, {float(10 * np.cos(p))!r}, {float(10 * np.sin(p))!r}, 0"
        for a, p in zip(t, phase, strict=True)
    ]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _csv_spec(tmp_path: Path) -> Path:
    data = _spec()
    data["task"]["path"] = {"csv": "circle.csv"}
    return _write(tmp_path, data)


def test_a_timed_csv_path_follows_its_spline_and_is_certified(tmp_path: Path) -> None:
    """A CSV path with a t column: the motion at its rows (the spline's derivatives) is
    within 0.1 % of the analytic quintic motion's loads, and check certifies the Table 2
    design over the spline, with a dense check (more rows of the same motion) above the
    certified bound."""
    from preloadcli.analysis.model import robot_of, task_poses_of
    from preloadcli.analysis.motion import motion_efforts
    from preloadcli.core.dynamics import motion_wrench
    from preloadcli.core.robot import kinematics
    from preloadcli.spec import load_spec

    _quintic_circle_csv(tmp_path / "circle.csv", 241)
    spec_path = _csv_spec(tmp_path)
    loaded = load_spec(spec_path)
    task = task_poses_of(loaded, "check")
    assert task.times is not None and task.times[-1] == pytest.approx(0.5)
    robot = robot_of(loaded.spec)
    rows = np.swapaxes(np.linalg.inv(kinematics(robot, task.poses).j), -1, -2)
    ours = motion_efforts(loaded.spec, robot, task.poses, rows, times=task.times)
    assert ours is not None and ours.kind == "timed"
    u = task.times / 0.5
    phase = 2 * np.pi * (10 * u**3 - 15 * u**4 + 6 * u**5)
    rate = 2 * np.pi * (30 * u**2 - 60 * u**3 + 30 * u**4) / 0.5
    accel = 2 * np.pi * (60 * u - 180 * u**2 + 120 * u**3) / 0.25
    c, s = np.cos(phase), np.sin(phase)
    zero = 0 * u
    velocity = 0.01 * np.column_stack([-s * rate, c * rate, zero])
    acceleration = 0.01 * np.column_stack(
        [-c * rate**2 - s * accel, -s * rate**2 + c * accel, zero]
    )
    mass = _mass_of(loaded.spec)
    exact = np.einsum(
        "nik,nk->ni", rows, motion_wrench(robot, mass, task.poses, velocity, acceleration)
    )
    assert np.max(np.abs(ours.scaled - exact)) <= 1e-3 * np.max(np.abs(exact))
    code, certified = _run("check", str(spec_path), "-p", TABLE_2)
    assert code == 0 and certified["certificate"]["status"] == "certified"
    assert certified["motion"]["kind"] == "timed"
    bound = np.asarray(certified["certificate"]["lower_bound"])
    _quintic_circle_csv(tmp_path / "circle.csv", 4001)
    code, dense = _run("check", str(spec_path), "-p", TABLE_2, "--no-certify")
    assert code == 0
    # the dense rows' spline is another (closer) approximation of the quintic motion
    assert np.all(np.asarray(dense["min_actuator_force"]) >= bound - 1e-3)


def _mass_of(spec: Any) -> Any:
    from preloadcli.analysis.motion import mass_model_of

    mass = mass_model_of(spec)
    assert mass is not None
    from preloadcli.core.dynamics import MassModel

    return MassModel(mass.platform, mass.links, mass.actuators, np.zeros(2))


@pytest.mark.parametrize(
    ("rows", "named"),
    [
        (["0.0, 10, 0, 0", "0.1, 9, 1, 0", "0.1, 8, 2, 0"], "line 4, column t [s]"),
        (["0.0, 10, 0, 0", "0.2, 9, 1, 0", "0.1, 8, 2, 0"], "line 4, column t [s]"),
    ],
)
def test_a_csv_whose_t_does_not_increase_exits_2_naming_the_row(
    tmp_path: Path, rows: list[str], named: str
) -> None:
    (tmp_path / "circle.csv").write_text(
        "t [s], x [mm], y [mm], theta [deg]\n" + "\n".join(rows) + "\n", encoding="utf-8"
    )
    result = runner.invoke(app, ["check", str(_csv_spec(tmp_path)), "-p", TABLE_2])
    assert result.exit_code == 2, result.output
    assert named in result.stderr and "t must increase" in result.stderr
    assert "Traceback" not in result.output
    assert len(result.stderr.strip().splitlines()) == 1


def test_tolerance_samples_carry_each_robots_motion(tmp_path: Path) -> None:
    """`--tolerance-samples` on a robot with mass: each manufactured robot is checked with its
    own motion's load, so with zero-width tolerances every sampled robot has the nominal
    robot's margin, motion included (the kernel alone would miss the motion)."""
    data = _fast_circle(0.1)
    data["tolerances"] = {"robot": {"leg_length": "1e-9 mm"}}
    path = _write(tmp_path, data)
    code, sampled = _run(
        "check", str(path), "-p", TABLE_2, "--no-certify", "--tolerance-samples", "3"
    )
    nominal = min(sampled["min_actuator_force"]) + 1.0  # epsilon 1 N
    worst = sampled["tolerance_samples"]["worst_margin"]
    assert worst == pytest.approx(nominal, abs=1e-6)
    assert nominal < 0.7  # the motion takes a good part of the massless margin (6.48 N)


def test_a_certified_solve_whose_boxes_give_no_rows_keeps_the_sampled_design(
    tmp_path: Path,
) -> None:
    """Motion bounds over an orientation range (the red team's case): the first rounds of the
    certified design get no rows (every box too wide to enclose). The solve must not shrink
    the design to the trust region's corner (it printed 0, 0, 0 N m): out of time, it reports
    the sampled optimum, undecided."""
    data = _spec(SPECS / "wei-simaan-2010-disk.yaml")
    data["method"] = "robust"
    data["robot"]["platform"] = {
        "mass": "0.2 kg",
        "inertia": "4.5e-5 kg*m^2",
        "center": ["4 mm", "-3 mm"],
    }
    data["robot"]["links"] = [
        {"mass": "0.04 kg", "inertia": "1e-5 kg*m^2", "center": ["25 mm", "5 mm"]}
    ]
    data["actuators"]["moving_mass"] = "0.05 kg"
    data["gravity"] = [2, -9.81]
    data["task"]["workspace"] = {
        "disk": {"center": ["0 mm", "0 mm"], "radius": "5 mm"},
        "resolution": "2 mm",
        "orientation": {"min": "-5 deg", "max": "5 deg", "samples": 3},
        "boundary_samples": 360,
    }
    data["task"]["home_pose"] = ["0 mm", "0 mm", "0 deg"]
    data["task"]["motion"] = {"max_speed": "0.2 m/s", "max_acceleration": "3 m/s^2"}
    path = _write(tmp_path, data)
    code, sampled = _run("solve", str(path), "--no-certify")
    assert code == 0
    code, solved = _run("solve", str(path), "--time-limit", "4")
    assert code == 1 and solved["certificate"]["status"] != "certified"
    ours, theirs = np.asarray(solved["preloads"]), np.asarray(sampled["preloads"])
    assert np.min(np.abs(ours)) > 0.1
    # the sampled optimum itself (no round had rows for every box in time), or a design of a
    # round that had: never one that ignored the boxes without rows
    assert np.sum(ours**2) >= 0.99 * np.sum(theirs**2)
