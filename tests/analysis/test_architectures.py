"""Issue 13: any planar parallel robot behind one model.

The paper's robot written out as legs equals its shorthand; designs are invariant under a rigid
motion of the base frame and permute with the legs; the closed-form worst case holds for every
architecture (Monte Carlo of Eq. 20); bad robots are refused in one line.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.cli import app
from preloadcli.spec import spec_from_dict
from tests.conftest import SPECS

runner = CliRunner()

#: The bundled specs of the three architectures.
ARCHITECTURE_SPECS = ["asymmetric-3prr.yaml", "3rrr.yaml", "3rpr.yaml"]


def _paper(method: str = "robust") -> dict[str, Any]:
    data = yaml.safe_load((SPECS / "wei-simaan-2010-path.yaml").read_text())
    data["method"] = method
    return data


def _as_legs(data: dict[str, Any]) -> dict[str, Any]:
    """The spec with its robot written out as three legs (SI numbers)."""
    expanded = spec_from_dict(data).spec.robot.expanded()
    out = copy.deepcopy(data)
    out["robot"] = {"legs": [leg.model_dump(mode="json") for leg in expanded.legs]}
    return out


def test_a_shorthand_robot_is_expanded_once_and_a_changed_copy_anew() -> None:
    """The expansion is made once per robot (the model is frozen) and equals a fresh one; a
    copy with another leg length is expanded anew, and a freed robot's entry goes with it."""
    import gc

    from preloadcli.spec import robots

    robot = spec_from_dict(_paper()).spec.robot
    first = robot.expanded()
    assert robot.expanded() is first
    assert first == robot._expand()
    longer = robot.model_copy(update={"leg_length": 2 * robot.leg_length})
    assert longer.expanded() is not first
    assert [leg.length for leg in longer.expanded().legs] == [2 * robot.leg_length] * 3
    assert longer.expanded() == longer._expand()
    key = id(longer)
    assert key in robots._EXPANSIONS
    del longer
    gc.collect()
    assert key not in robots._EXPANSIONS


@pytest.mark.parametrize("method", ["paper", "robust"])
def test_paper_robot_as_legs_equals_its_shorthand(method: str) -> None:
    """The Sec. 6.2.1 robot written out as `legs` gives the shorthand's preloads, assembly
    angles and margins to 1e-9."""
    short = solve(spec_from_dict(_paper(method)), certify=False)
    legs = solve(spec_from_dict(_as_legs(_paper(method))), certify=False)
    np.testing.assert_allclose(legs.preloads, short.preloads, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(legs.assembly_angles, short.assembly_angles, rtol=1e-9)
    np.testing.assert_allclose(
        legs.evaluation.forces, short.evaluation.forces, rtol=1e-9, atol=1e-9
    )


def _rotate(point: list[float], angle: float, shift: np.ndarray) -> list[float]:
    c, s = math.cos(angle), math.sin(angle)
    return [c * point[0] - s * point[1] + shift[0], s * point[0] + c * point[1] + shift[1]]


def _moved(data: dict[str, Any], angle: float, shift: np.ndarray) -> dict[str, Any]:
    """Robot and task moved together by a rigid motion of the base frame (legs, SI)."""
    out = copy.deepcopy(data)
    for leg in out["robot"]["legs"]:
        leg["base"] = _rotate(leg["base"], angle, shift)
        if "direction" in leg:
            leg["direction"] = leg["direction"] + angle
    path = out["task"]["path"]
    circle = path["circle"]
    circle["center"] = _rotate([0.0, 0.0], angle, shift)
    circle["radius"] = 0.01
    circle["start_angle"] = angle
    path["orientation"] = angle
    return out


@pytest.mark.parametrize("method", ["paper", "robust"])
def test_rigid_motion_of_the_base_frame_leaves_the_design_unchanged(method: str) -> None:
    """Moving the whole robot and its task by a rotation and translation of the base frame
    leaves preloads and margins unchanged (the wrench set, a norm ball, is invariant)."""
    data = _as_legs(_paper(method))
    data["task"]["path"]["circle"] = {"center": [0.0, 0.0], "radius": 0.01}
    reference = solve(spec_from_dict(data), certify=False)
    moved = solve(spec_from_dict(_moved(data, 0.7, np.array([0.12, -0.05]))), certify=False)
    tolerance = 1e-9 if method == "paper" else 1e-6  # the QP's own accuracy
    np.testing.assert_allclose(moved.preloads, reference.preloads, rtol=tolerance, atol=1e-9)
    np.testing.assert_allclose(
        moved.evaluation.min_actuator_force,
        reference.evaluation.min_actuator_force,
        atol=tolerance * 10,
    )


@pytest.mark.parametrize("name", ARCHITECTURE_SPECS)
def test_relabelling_the_legs_permutes_the_design(name: str) -> None:
    """Listing the legs (and their springs) in another order permutes preloads and margins."""
    data = yaml.safe_load((SPECS / name).read_text())
    order = [2, 0, 1]
    permuted = copy.deepcopy(data)
    permuted["robot"]["legs"] = [data["robot"]["legs"][i] for i in order]
    stiffness = data["springs"]["stiffness"]
    if isinstance(stiffness, list):
        permuted["springs"]["stiffness"] = [stiffness[i] for i in order]
    first = solve(spec_from_dict(data), certify=False)
    second = solve(spec_from_dict(permuted), certify=False)
    np.testing.assert_allclose(second.preloads, first.preloads[order], rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(
        second.evaluation.min_actuator_force,
        first.evaluation.min_actuator_force[order],
        atol=1e-6,
    )


@pytest.mark.parametrize("name", ARCHITECTURE_SPECS)
def test_monte_carlo_never_beats_the_closed_form_worst_case(name: str) -> None:
    """For each architecture, sampled admissible wrenches solved through Eq. 20 directly never
    give an effort below the closed-form worst case, and come close to it."""
    loaded = spec_from_dict(yaml.safe_load((SPECS / name).read_text()), base_dir=SPECS)
    solved = solve(loaded, certify=False)
    design = DesignPreloads(solved.preloads, solved.home_pose, "test")
    checked = check(loaded, design, monte_carlo=300, seed=4)
    assert checked.monte_carlo is not None and checked.monte_carlo.sound
    lowest = checked.monte_carlo.lowest_force
    closed = checked.evaluation.min_actuator_force
    assert np.all(lowest >= closed - 1e-9 * max(1.0, float(np.max(np.abs(closed)))))
    epsilon = loaded.spec.actuators.epsilon
    assert np.all(lowest - closed < 0.1 * epsilon + 0.05 * np.abs(closed))


@pytest.mark.parametrize("name", ARCHITECTURE_SPECS)
def test_bundled_architecture_specs_solve_and_check(name: str, tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    solved = runner.invoke(app, ["solve", str(SPECS / name), "-o", str(report)])
    assert solved.exit_code == 0, solved.output
    checked = runner.invoke(app, ["check", str(SPECS / name), "--preloads", str(report)])
    assert checked.exit_code == 0, checked.output


def _rrr() -> dict[str, Any]:
    return yaml.safe_load((SPECS / "3rrr.yaml").read_text())


def _bad(tmp_path: Path, data: dict[str, Any], *needles: str) -> None:
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(data))
    result = runner.invoke(app, ["solve", str(path)])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_wrong_number_of_legs_is_bad_input(tmp_path: Path) -> None:
    data = _rrr()
    data["robot"]["legs"] = data["robot"]["legs"][:2]
    _bad(tmp_path, data, "robot.legs", "3 items")


def test_spring_location_the_architecture_lacks_is_bad_input(tmp_path: Path) -> None:
    data = _rrr()
    data["springs"]["location"] = "base"
    _bad(tmp_path, data, "springs", "location base", "platform or elbow")


def test_epsilon_of_the_wrong_kind_is_bad_input(tmp_path: Path) -> None:
    data = _rrr()
    data["actuators"]["epsilon"] = "0.5 N"
    _bad(tmp_path, data, "actuators", "epsilon", "moment")
    prismatic = yaml.safe_load((SPECS / "3rpr.yaml").read_text())
    prismatic["actuators"]["epsilon"] = "0.5 N*m"
    _bad(tmp_path, prismatic, "actuators", "epsilon", "force")


def test_unknown_architecture_is_bad_input(tmp_path: Path) -> None:
    data = _rrr()
    data["robot"]["architecture"] = "3-PPR"
    _bad(tmp_path, data, "robot", "3-PRR, 3-RRR, 3-RPR or 2-RRR")


def test_unreachable_pose_names_the_leg(tmp_path: Path) -> None:
    data = _rrr()
    data["task"]["path"]["circle"]["radius"] = "200 mm"
    _bad(tmp_path, data, "leg", "cannot reach", "links reach")


def test_shorthand_is_for_the_3prr_only(tmp_path: Path) -> None:
    data = _rrr()
    data["robot"] = {"architecture": "3-RRR", "base_radius": 0.1, "legs": data["robot"]["legs"]}
    _bad(tmp_path, data, "robot.base_radius", "unknown key")


def test_integrated_psi_is_for_the_3prr_only(tmp_path: Path) -> None:
    data = _rrr()
    data["method"] = "paper"
    data["wrench"] = {"norm_bound": 0.01}
    data.setdefault("analysis", {})["psi_mode"] = "integrated"
    _bad(tmp_path, data, "analysis.psi_mode", "3-PRR only")


@pytest.mark.parametrize("name", ARCHITECTURE_SPECS)
def test_the_robust_design_of_every_architecture_is_certified(name: str) -> None:
    """Issue 13: the robust design (the default, certified solve) of each bundled architecture
    passes the certifier over the continuous task."""
    loaded = spec_from_dict(yaml.safe_load((SPECS / name).read_text()), base_dir=SPECS)
    solved = solve(loaded)
    assert solved.certification is not None
    assert solved.certification.certificate.status == "certified"
    design = DesignPreloads(solved.preloads, solved.home_pose, "test")
    checked = check(loaded, design, certify=True)
    assert checked.certification is not None and checked.certification.certified
    assert checked.passed


@pytest.mark.parametrize("name", ARCHITECTURE_SPECS)
def test_stiffness_study_of_every_architecture_is_the_hessian_of_the_joint_energy(
    name: str,
) -> None:
    """Eq. 37 for every architecture against an independent computation: the Hessian, by
    central finite differences of the inverse kinematics alone, of the elastic energy
    1/2 sum K_P (q - q0)^2 + 1/2 sum K_S (psi - psi0)^2 of joints displaced from a pose x0
    (where the residuals vanish, so the Hessian is J^T K_P J + J_psi^T K_S J_psi exactly)."""
    from preloadcli.analysis.model import robot_of
    from preloadcli.analysis.studies import stiffness_study
    from preloadcli.core.robot import kinematics

    data = yaml.safe_load((SPECS / name).read_text())
    revolute = data["robot"].get("architecture") == "3-RRR"
    data["actuators"]["stiffness"] = [40.0, 55.0, 70.0] if revolute else [2e3, 3e3, 4e3]
    loaded = spec_from_dict(data, base_dir=SPECS)
    result = stiffness_study(loaded)
    kp = np.asarray(result.actuator_stiffness)
    ks = np.asarray(result.spring_stiffness)
    robot = robot_of(loaded.spec)
    steps = np.array([1e-5, 1e-5, 1e-4])
    signs = np.array([(1, 1), (1, -1), (-1, 1), (-1, -1)])  # corners of a mixed difference
    for index in (0, len(result.poses) // 2):
        x0 = result.poses[index]
        base = kinematics(robot, x0[None])
        # every displaced pose of the 3 x 3 mixed differences at once: (a, b, corner, xyz)
        shift = np.eye(3) * steps
        displaced = (
            x0
            + signs[None, None, :, :1] * shift[:, None, None, :]
            + signs[None, None, :, 1:] * shift[None, :, None, :]
        )
        k = kinematics(robot, displaced.reshape(-1, 3))
        dpsi = np.angle(np.exp(1j * (k.psi - base.psi)))  # small, across the wrap
        energy = 0.5 * (k.q - base.q) ** 2 @ kp + 0.5 * dpsi**2 @ ks
        energy = energy.reshape(3, 3, 4)
        hessian = (energy @ np.array([1.0, -1.0, -1.0, 1.0])) / (4 * np.outer(steps, steps))
        expected = result.k_flex[index]
        assert np.allclose(hessian, expected, rtol=1e-4, atol=1e-6 * np.abs(expected).max())
        # the flexures only add stiffness: K_flex - K_without is positive semi-definite
        added = np.linalg.eigvalsh(result.k_flex[index] - result.k_without[index])
        assert added.min() >= -1e-9 * np.abs(result.k_flex[index]).max()


@pytest.mark.parametrize("name", ARCHITECTURE_SPECS)
def test_statics_study_of_every_architecture_maps_efforts_by_the_jacobians(name: str) -> None:
    """The force ellipses of every architecture are those of J^T (actuators) and J_psi^T
    (springs) of the kinematics (whose Jacobians are tested against finite differences), and
    the singularity search runs for every architecture."""
    from preloadcli.analysis.model import robot_of
    from preloadcli.analysis.studies import statics_study
    from preloadcli.core.robot import kinematics

    loaded = spec_from_dict(yaml.safe_load((SPECS / name).read_text()), base_dir=SPECS)
    result = statics_study(loaded, locate_singularity=True)
    k = kinematics(robot_of(loaded.spec), result.poses)
    for study, jacobian in ((result.actuators, k.j), (result.springs, k.j_psi)):
        sigma = np.linalg.svd(np.swapaxes(jacobian, -1, -2), compute_uv=False)
        assert np.allclose(study.ellipses.singular_values, sigma, rtol=1e-12, atol=0)
        assert np.allclose(study.inverse_condition_number, sigma[:, -1] / sigma[:, 0])
    assert result.singularity is not None
