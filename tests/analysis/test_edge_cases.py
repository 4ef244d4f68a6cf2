"""Numerical edge cases, handled on purpose: poses near a singularity, sliders at the ends of
their stroke, epsilon 0, a zero wrench bound, springs of very different stiffness; each under
both methods (``paper`` and ``robust``) where it applies."""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import (
    DesignPreloads,
    build_model,
    check,
    evaluation,
    home_spring_angles,
    robot_of,
    solve,
)
from preloadcli.analysis.studies import nearest_singularity
from preloadcli.cli import app
from preloadcli.core.robot import kinematics
from preloadcli.core.statics import actuator_forces, equilibrium_residual, spring_torques
from preloadcli.errors import TaskError
from preloadcli.spec import spec_from_dict
from preloadcli.tasks import task_poses
from tests.conftest import SPECS

METHODS = ["paper", "robust"]


def _data(name: str) -> dict[str, Any]:
    return yaml.safe_load((SPECS / name).read_text(encoding="utf-8"))


def _path_spec(**changes: Any) -> dict[str, Any]:
    data = _data("wei-simaan-2010-path.yaml")
    data["wrench"].pop("cases")
    for dotted, value in changes.items():
        node = data
        *parents, last = dotted.split("__")
        for key in parents:
            node = node.setdefault(key, {})
        node[last] = value
    return data


def _verified(data: dict[str, Any], method: str) -> tuple[np.ndarray, Any]:
    """Solve, then check the solved design independently of the solver: same verdict, and the
    forces at its worst poses satisfy Eq. 20."""
    loaded = spec_from_dict(data)
    solved = solve(loaded, method=method, certify=False)
    design = DesignPreloads(solved.preloads, solved.home_pose, "solved")
    checked = check(loaded, design, monte_carlo=20)
    assert checked.evaluation.backlash_free == solved.evaluation.backlash_free
    assert checked.monte_carlo is not None and checked.monte_carlo.sound
    spec = loaded.spec
    poses = checked.evaluation.worst_pose
    model = build_model(spec, poses, home_spring_angles(spec, solved.home_pose), ordered=False)
    tau_s = spring_torques(
        np.asarray(spec.springs.stiffness), solved.preloads, model.psi, solved.psi_home
    )
    wrench = checked.evaluation.worst_wrench
    tau_p = actuator_forces(model.j, model.j_psi_q, tau_s, wrench)
    residual = equilibrium_residual(model.j, model.j_psi_q, tau_s, tau_p, wrench)
    assert np.abs(residual).max() <= 1e-9 * (1 + np.abs(tau_p).max())
    worst = np.diagonal(tau_p)  # actuator i at its own worst pose and wrench
    assert worst == pytest.approx(checked.evaluation.min_actuator_force, rel=1e-9, abs=1e-9)
    return solved.preloads, checked


def _printing_guard(data: dict[str, Any]) -> float:
    """How far inside the margin the robust design may sit [N]: twice its printing guard (the
    guard it aimed at, and as much again from rounding the preloads as printed)."""
    solved = solve(spec_from_dict(data), method="robust")
    assert solved.robust is not None and solved.robust.guard > 0.0
    return 2.0 * solved.robust.guard


# --- near a singularity ---------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_a_path_into_a_singularity_is_refused_naming_the_pose_and_the_limit(method: str) -> None:
    data = _data("wei-simaan-2010-singularity.yaml")
    singular = nearest_singularity(spec_from_dict(data).spec, resolution=0.0005)
    assert singular.condition_number > 1e6
    data["task"]["path"]["segment"]["end"] = [float(v) for v in singular.pose[:2]]
    with pytest.raises(TaskError) as info:
        solve(spec_from_dict(data), method=method)
    message = str(info.value)
    assert "singular or nearly so" in message and "analysis.condition_limit 1e+06" in message
    assert "pose 101 of 101" in message  # the end of the segment, where the singularity is


def _radial_3rpr(tmp_path: Any) -> str:
    """A 3-RPR whose platform triangle is the base's scaled by 1/4 about the origin (radial
    legs), under an offset wrench: at orientation 0 its three leg lines meet in one point at
    every position (the centre of similitude), so det J = 0 exactly and J has no inverse."""
    bases = [[0.0, 0.2], [-0.2, -0.1], [0.2, -0.1]]
    legs = [{"base": b, "anchor": [v / 4 for v in b], "stroke": [0.1, 0.26]} for b in bases]
    data = {
        "schema_version": 1,
        "robot": {"architecture": "3-RPR", "legs": legs},
        "springs": {"stiffness": 20.0, "location": "base"},
        "actuators": {"epsilon": 1.0},
        "wrench": {"reference": [1.0, 1.0, 0.1], "offset": [0.0, -2.0, 0.0]},
        "task": {"workspace": {"disk": {"radius": 0.02}, "resolution": 0.002, "orientation": 0.0}},
    }
    path = tmp_path / "radial.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


@pytest.mark.parametrize("command", [["solve"], ["check", "--preloads", "1,1,1"]])
def test_an_exactly_singular_robot_is_refused_without_a_warning_or_a_nan(
    command: list[str], tmp_path: Any
) -> None:
    """Issue 23, item 2: numpy's "invalid value" warnings reached stderr (pytest turns them
    into errors here), and the message gave the condition number as nan."""
    result = CliRunner().invoke(app, [*command, _radial_3rpr(tmp_path)])
    assert result.exit_code == 2, result.stderr
    assert "Warning" not in result.stderr and "nan" not in result.stderr
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1
    assert "task pose 1 of " in message and "[0.000 mm, -20.000 mm, 0.000 deg]" in message
    assert "J has no inverse" in message


def test_a_singular_pose_the_kernel_passed_is_named_by_its_task_index(
    tmp_path: Any, monkeypatch: Any
) -> None:
    """The report's re-evaluation of the least forces' few poses validates them again; where it
    finds a pose singular that the kernel passed (an adversarial pass's condition limit of
    1e200 did that to the compiled kernel), the message named it by its index among those few
    ("task pose 1 of 3"), not the task's. Simulated: the kernel's singular pose is hidden."""
    singular = [
        0.008495100294463277,
        0.019219587004826896,
        -0.7953576375829734,
    ]  # det J = 0 (poses 50, 51)
    data = _data("wei-simaan-2010-path.yaml")
    data["robot"] = {"base_radius": 0.1, "platform_radius": 0.03, "leg_length": 0.05}
    rows = np.vstack([np.linspace(0.0, 1.0, 50)[:, None] * singular, singular])
    np.savetxt(
        tmp_path / "path.csv", rows, delimiter=",", header="x [m], y [m], theta [rad]", comments=""
    )
    data["task"] = {"path": {"csv": "path.csv"}, "home_pose": [0.0, 0.0, 0.0]}
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump(data))
    kernel = evaluation.check_kernel

    def hiding(*args: Any, **options: Any) -> Any:
        result = kernel(*args, **options)
        return dataclasses.replace(result, first_singular=-1)

    monkeypatch.setattr(evaluation, "check_kernel", hiding)
    result = CliRunner().invoke(app, ["check", str(spec), "-p", "0.6,0.8,0.99", "--no-certify"])
    assert result.exit_code == 2, result.stderr
    assert "task pose 50 of 51 at [8.495 mm, 19.220 mm, -45.571 deg]" in result.stderr
    assert "J has no inverse" in result.stderr


def test_the_condition_limit_is_the_spec_s_and_statics_warns_before_it() -> None:
    data = _data("wei-simaan-2010-singularity.yaml")
    data["analysis"] = {"condition_limit": 20.0}  # stricter than the path allows
    with pytest.raises(TaskError, match="exceeds analysis.condition_limit 20"):
        solve(spec_from_dict(data), method="robust")
    path = SPECS / "wei-simaan-2010-singularity.yaml"
    result = CliRunner().invoke(app, ["statics", str(path), "--warn-condition", "60"])
    assert result.exit_code == 0
    assert result.stderr.startswith("warning: ") and "near a singularity" in result.stderr
    assert len(result.stderr.splitlines()) == 1


# --- stroke ends ------------------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_sliders_exactly_at_their_stroke_ends_pass_and_a_micrometre_beyond_is_refused(
    method: str,
) -> None:
    data = _path_spec()
    loaded = spec_from_dict(data)
    poses = task_poses(loaded.spec.task, loaded.base_dir).poses
    q = kinematics(robot_of(loaded.spec), poses).q
    low, high = float(q.min()), float(q.max())
    exact = copy.deepcopy(data)
    exact["robot"]["stroke"] = [low, high]
    preloads, checked = _verified(exact, method)
    assert checked.evaluation.backlash_free
    for stroke in ([low + 1e-6, high], [low, high - 1e-6]):
        tight = copy.deepcopy(data)
        tight["robot"]["stroke"] = stroke
        with pytest.raises(TaskError, match=r"slider \d at .* leaves the stroke .*robot.stroke"):
            solve(spec_from_dict(tight), method=method)


# --- epsilon 0 and a zero wrench bound --------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_epsilon_zero(method: str) -> None:
    """No tolerance at all: the design keeps every force >= 0 (the robust one exactly at 0)."""
    preloads, checked = _verified(_path_spec(actuators__epsilon=0), method)
    assert checked.evaluation.backlash_free
    lowest = float(np.min(checked.evaluation.min_actuator_force))
    assert lowest >= -1e-9
    if method == "robust":  # on the threshold, inside it only by the printing guard
        assert lowest <= _printing_guard(_path_spec(actuators__epsilon=0))
    if method == "robust":  # the paper's design is conservative; the robust one is tight
        loaded = spec_from_dict(_path_spec(actuators__epsilon=0))
        weaker = check(loaded, DesignPreloads(preloads * 0.98, None, "weaker"))
        assert not weaker.evaluation.backlash_free  # any less preload: a force goes negative


@pytest.mark.parametrize("method", METHODS)
def test_a_zero_wrench_bound(method: str) -> None:
    """norm_bound 0: only the springs load the actuators; the worst wrench is zero."""
    data = _path_spec()
    data["wrench"] = {"norm_bound": 0}
    preloads, checked = _verified(data, method)
    evaluation = checked.evaluation
    assert evaluation.backlash_free
    assert np.all(evaluation.worst_wrench == 0.0)
    assert evaluation.max_wrench_norm is not None and evaluation.max_wrench_norm >= 0.0
    if method == "robust":  # at -epsilon = -1 N, inside it only by the printing guard
        lowest = float(np.min(evaluation.min_actuator_force))
        assert -1.0 - 1e-9 <= lowest <= -1.0 + _printing_guard(data)
    zero_preload = check(spec_from_dict(data), DesignPreloads(np.zeros(3), None, "zero"))
    assert zero_preload.evaluation.min_actuator_force.shape == (3,)
    assert np.all(np.isfinite(zero_preload.evaluation.min_actuator_force))


# --- springs of very different stiffness ------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_springs_of_very_different_stiffness(method: str) -> None:
    """1e-3 vs 1e3 N m/rad: the robust design is backlash-free and verified; the paper's
    heuristic may fail such a design, and then says so (its verdict is the check's)."""
    data = _path_spec(springs__stiffness=["1e-3 N*m/rad", "1e3 N*m/rad", "1 N*m/rad"])
    preloads, checked = _verified(data, method)
    assert np.all(np.isfinite(preloads))
    if method == "robust":
        assert checked.evaluation.backlash_free
