"""The robust method: the Sec. 6.2.1 design, optimality two ways, soundness, infeasibility."""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from scipy.optimize import minimize
from typer.testing import CliRunner

from preloadcli.analysis import (
    DesignPreloads,
    build_model,
    check,
    home_spring_angles,
    solve,
    wrench_set_of,
)
from preloadcli.cli import app
from preloadcli.core.statics import wrench_rows
from preloadcli.errors import InfeasibleError, SpecError
from preloadcli.solvers.robust import (
    BUILD_ROUNDING,
    PRELOAD_DECIMALS,
    PRINT_ROUNDING,
    RobustProblem,
    UnboundedProblem,
    build_problem,
    solve_problem,
)
from preloadcli.spec import load_spec, spec_from_dict
from tests.conftest import SPECS, random_spec_base

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
#: Wei & Simaan 2010, Table 2 [N m]; springs of 1 N m/rad.
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])
runner = CliRunner()


def _problem(loaded: Any, rounding: float = 0.0) -> tuple[Any, Any]:
    """The robust problem of a path spec, built here from the public pieces (with the printing
    guard when ``rounding`` is given)."""
    spec = loaded.spec
    result = solve(loaded, method="robust", certify=False)
    psi_home = home_spring_angles(spec, result.home_pose)
    model = build_model(spec, result.evaluation.poses, psi_home, ordered=True, springs_needed=False)
    support = wrench_set_of(spec).support(wrench_rows(model.j, model.j_inv))
    problem = build_problem(
        model.j_psi_q,
        model.psi,
        psi_home,
        np.asarray(spec.springs.stiffness),
        support,
        spec.actuators.epsilon,
        spec.limits.margin,
        rounding=rounding,
    )
    return result, problem


def _inside(result: Any) -> float:
    """How far above the required margin the robust design may sit [N]: its printing guard at
    the binding constraints, and as much again from rounding the preloads as printed."""
    assert result.robust is not None and result.robust.guard > 0.0
    return 2.0 * result.robust.guard


def test_sec_6_2_1_robust_design_passes_check_with_zero_margin() -> None:
    """The robust design passes `check` with a minimum margin of 0 (above it by at most twice
    the printing guard, about 4e-5 N), and its energy is below that of the Table 2 preloads; the
    report gives both energies."""
    solved = runner.invoke(
        app, ["solve", str(PATH_SPEC), "--method", "robust", "--no-certify", "-f", "json"]
    )
    assert solved.exit_code == 0, solved.stderr
    document = json.loads(solved.stdout)
    preloads = ",".join(repr(v) for v in document["preloads"])
    checked = runner.invoke(
        app, ["check", str(PATH_SPEC), "--preloads", preloads, "--no-certify", "-f", "json"]
    )
    assert checked.exit_code == 0
    report = json.loads(checked.stdout)
    assert report["backlash_free"] is True
    assert (
        0.0
        <= report["min_margin"]
        <= _inside(solve(load_spec(PATH_SPEC), method="robust", certify=False))
    )
    # F = sum T_k^2 / (2 K_S,k) (Eq. 23) with K_S = 1 N m/rad, written out here
    table_2_energy = 0.5 * float(np.sum(TABLE_2**2))
    assert table_2_energy == pytest.approx(1.00244, abs=1e-5)  # from Table 2's printed digits
    assert document["robust"]["energy"] < table_2_energy
    assert document["robust"]["energy"] == pytest.approx(
        0.5 * sum(t * t for t in document["preloads"])
    )
    paper = document["robust"]["paper_method"]
    assert paper["energy"] == pytest.approx(0.5 * sum(t * t for t in paper["preloads"]))
    assert paper["energy_saving"] > 0 and paper["max_torque_saving"] > 0


def test_robust_optimum_equals_an_independent_scipy_solve() -> None:
    """The same QP (with the printing guard, BUILD_ROUNDING) solved by SLSQP from a feasible
    start gives the same preloads, to the printed decimals."""
    result, problem = _problem(load_spec(PATH_SPEC), rounding=BUILD_ROUNDING)
    k = problem.stiffness
    start = np.full(3, 5.0)  # feasible: a large preload satisfies every constraint here
    assert np.all(problem.a @ start <= problem.b)
    independent = minimize(
        lambda t: float(np.sum(t * t / (2 * k))),
        start,
        jac=lambda t: t / k,
        constraints=[
            {
                "type": "ineq",
                "fun": lambda t: problem.b - problem.a @ t,
                "jac": lambda t: -problem.a,
            }
        ],
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 500},
    )
    assert independent.success
    np.testing.assert_allclose(result.preloads, independent.x, atol=PRINT_ROUNDING + 1e-7)
    exact = solve_problem(problem).preloads
    np.testing.assert_allclose(exact, independent.x, atol=1e-7)
    np.testing.assert_array_equal(result.preloads, np.round(exact, PRELOAD_DECIMALS))


def test_every_feasible_descent_perturbation_violates_a_constraint(
    rng: np.random.Generator,
) -> None:
    """At the optimum no direction decreases the energy and stays feasible."""
    _, problem = _problem(load_spec(PATH_SPEC))
    optimum = solve_problem(problem).preloads
    gradient = optimum / problem.stiffness
    tried = 0
    for direction in rng.normal(size=(2000, 3)):
        if gradient @ direction >= 0:
            continue  # not a descent direction
        tried += 1
        moved = optimum + 1e-5 * direction / np.linalg.norm(direction)
        assert np.max(problem.a @ moved - problem.b) > 0
    assert tried > 500


def _vertex_optimum(problem: Any, cost: np.ndarray) -> float:
    """An LP's optimum by enumerating every vertex (every 3 constraints), independently."""
    best = np.inf
    for rows in itertools.combinations(range(len(problem.b)), 3):
        a = problem.a[list(rows)]
        if abs(np.linalg.det(a)) < 1e-12:
            continue
        vertex = np.linalg.solve(a, problem.b[list(rows)])
        if np.all(problem.a @ vertex <= problem.b + 1e-9):
            best = min(best, float(cost @ vertex))
    return best


def test_lp_objectives_against_vertex_enumeration(tmp_path: Path) -> None:
    """`sum` with spring torques >= 0 (bounded LP): HiGHS equals a brute-force vertex search."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["task"]["path"]["samples"] = 8
    data["limits"] = {"min_spring_torque": 0.0}
    data["objective"] = "sum"
    data["method"] = "robust"
    loaded = spec_from_dict(data)
    result = solve(loaded, certify=False)
    spec = loaded.spec
    psi_home = home_spring_angles(spec, result.home_pose)
    model = build_model(spec, result.evaluation.poses, psi_home, ordered=True, springs_needed=False)
    support = wrench_set_of(spec).support(wrench_rows(model.j, model.j_inv))
    problem = build_problem(
        model.j_psi_q, model.psi, psi_home, np.ones(3), support, 1.0, min_torque=np.zeros(3)
    )
    lower = problem.lower
    bounded = type(problem)(
        a=np.vstack([problem.a, -np.eye(3)]),
        b=np.concatenate([problem.b, -lower]),
        pose_index=problem.pose_index,
        actuator=problem.actuator,
        lower=lower,
        upper=problem.upper,
        stiffness=problem.stiffness,
    )
    best = _vertex_optimum(bounded, np.ones(3))
    assert float(np.sum(solve_problem(problem, "sum").preloads)) == pytest.approx(best, abs=1e-7)
    assert result.robust is not None and result.robust.objective == "sum"
    guarded = build_problem(
        model.j_psi_q,
        model.psi,
        psi_home,
        np.ones(3),
        support,
        1.0,
        min_torque=np.zeros(3),
        rounding=BUILD_ROUNDING,
    )
    solved = solve_problem(guarded, "sum").preloads  # the solve's design is this, rounded
    assert float(np.sum(solved)) >= best - 1e-9  # the guard costs, never gains
    np.testing.assert_array_equal(result.preloads, np.round(solved, PRELOAD_DECIMALS))


def test_max_torque_objective_gives_the_smallest_largest_preload() -> None:
    loaded = load_spec(PATH_SPEC)
    by_energy = solve(loaded, method="robust", objective="energy", certify=False)
    by_max = solve(loaded, method="robust", objective="max_torque", certify=False)
    assert np.max(np.abs(by_max.preloads)) <= np.max(np.abs(by_energy.preloads)) + 1e-9
    assert by_max.evaluation.backlash_free


def test_sum_objective_on_the_paper_circle_is_bounded_and_sound() -> None:
    """On the Sec. 6.2.1 circle the sum LP has a minimum (no lower torque limit is needed)."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["objective"] = "sum"
    data["method"] = "robust"
    result = solve(spec_from_dict(data), certify=False)
    assert result.passed and result.robust is not None
    assert result.robust.solver.startswith("highs")
    assert 0.0 <= result.limits.min_margin <= _inside(result)


def test_unbounded_sum_objective_is_reported() -> None:
    """An LP with a descent direction that no constraint stops: UnboundedProblem, naming the
    limit that would bound it (the analysis layer turns it into a SpecError, exit 2)."""
    problem = RobustProblem(
        a=np.array([[1.0, 0.0, 0.0]]),
        b=np.array([1.0]),
        pose_index=np.array([0]),
        actuator=np.array([0]),
        lower=np.full(3, -np.inf),
        upper=np.full(3, np.inf),
        stiffness=np.ones(3),
    )
    with pytest.raises(UnboundedProblem, match="limits.min_spring_torque"):
        solve_problem(problem, "sum")


def test_margin_is_met_with_the_printing_guard() -> None:
    """``limits.margin: 0.5 N``: the design meets it, above it by at most twice the guard."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    data["limits"] = {"margin": "0.5 N"}
    result = solve(spec_from_dict(data), certify=False)
    assert 0.5 <= result.limits.min_margin <= 0.5 + _inside(result)
    assert result.limits.meets_margin and result.passed


def test_binding_constraints_are_distinct_pose_actuator_pairs() -> None:
    """Issue 23, item 3: a rectangle's corners are grid and boundary poses both, and their rows
    bound twice, so the report listed each binding (pose, actuator) twice. Each listed pair
    binds: its worst force is -epsilon, within the printing guard."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    data["task"] = {
        "workspace": {
            "rectangle": {"min": ["-10 mm", "-10 mm"], "max": ["10 mm", "10 mm"]},
            "resolution": "1 mm",
            "orientation": "0 deg",
        }
    }
    result = solve(spec_from_dict(data), certify=False)
    assert result.robust is not None
    poses = result.evaluation.poses
    corner = np.all(np.isclose(poses, [-0.01, -0.01, 0.0], rtol=0, atol=1e-12), axis=1)
    assert corner.sum() == 2  # the premise: a corner is a grid and a boundary pose
    pairs = [(c.actuator, tuple(np.round(c.pose, 12))) for c in result.robust.active]
    assert pairs and len(set(pairs)) == len(pairs) == result.robust.active_count
    for actuator, pose in pairs:
        at = np.all(np.isclose(poses, pose, rtol=0, atol=1e-12), axis=1)
        forces = result.evaluation.forces[at, actuator - 1]
        assert np.all(np.abs(forces + 1.0) <= _inside(result))  # epsilon 1 N
    text = runner.invoke(app, ["solve", "-", "--no-certify"], input=yaml.safe_dump(data))
    assert f"Binding constraints ({len(pairs)} (pose, actuator) rows)" in text.stdout


def test_infeasible_spring_limit_exits_1_and_names_the_conflict(tmp_path: Path) -> None:
    """A wrench bound too large for the springs' torque limit: exit 1, the conflict named."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    data["wrench"] = {"norm_bound": 6.0}
    data["limits"] = {"max_spring_torque": "0.5 N*m"}
    spec = tmp_path / "infeasible.yaml"
    spec.write_text(yaml.safe_dump(data))
    result = runner.invoke(app, ["solve", str(spec), "--no-certify"])
    assert result.exit_code == 1
    assert result.stderr.startswith("infeasible: ")
    assert "short by at least" in result.stderr  # phase 1 proved it (not a solver's say-so)
    assert "actuator" in result.stderr and "spring" in result.stderr
    assert "max_spring_torque" in result.stderr
    with pytest.raises(InfeasibleError, match="conflict"):
        solve(spec_from_dict(data), certify=False)


def test_infeasible_without_spring_limits_names_none(tmp_path: Path) -> None:
    """Issue 23, item 9: the 3-RRR example with its springs at the elbows cannot be preloaded
    against its wrench bound; no spring limit is given, so the message names none, and the
    efforts of revolute actuators are in N m."""
    data = yaml.safe_load((SPECS / "3rrr.yaml").read_text())
    data["springs"]["location"] = "elbow"
    spec = tmp_path / "elbow.yaml"
    spec.write_text(yaml.safe_dump(data))
    result = runner.invoke(app, ["solve", str(spec), "--method", "robust", "--no-certify"])
    assert result.exit_code == 1, result.stderr
    assert result.stderr.startswith("infeasible: ") and "short by at least" in result.stderr
    assert "limit" not in result.stderr
    assert "-epsilon + margin = -0.02 N m under" in result.stderr
    assert re.search(r"short by at least [0-9.e+-]+ N m\)", result.stderr)


def _random_spec(rng: np.random.Generator, wrench: dict[str, Any]) -> dict[str, Any]:
    base, pose, gap = random_spec_base(rng)
    return {
        **base,
        "wrench": wrench,
        "task": {
            "workspace": {
                "disk": {"center": pose[:2].tolist(), "radius": float(0.05 * gap)},
                "resolution": float(0.02 * gap),
                "orientation": {
                    "min": float(pose[2]) - 0.02,
                    "max": float(pose[2]) + 0.02,
                    "samples": 3,
                },
                "boundary_samples": 24,
            }
        },
        "method": "robust",
    }


WRENCH_SETS = [
    {"norm_bound": 1.5},
    {"force_bound": "2 N", "moment_bound": "0.5 N*m"},
    {"box": ["1 N", "2 N", "0.3 N*m"], "offset": ["0.5 N", "0 N", "0.1 N*m"]},
    {"ellipsoid": ["1.5 N", "0.5 N", "0.4 N*m"], "offset": ["0 N", "-1 N", "0 N*m"]},
]


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("wrench", WRENCH_SETS, ids=["ball", "force_moment", "box", "ellipsoid"])
def test_robust_design_passes_check_monte_carlo(seed: int, wrench: dict[str, Any]) -> None:
    """Soundness: random robots, workspaces and wrench sets; the design survives sampling."""
    loaded = spec_from_dict(_random_spec(np.random.default_rng(seed), wrench))
    result = solve(loaded, certify=False)
    assert result.passed
    checked = check(
        loaded,
        DesignPreloads(result.preloads, result.home_pose, "robust"),
        monte_carlo=200,
        seed=seed,
    )
    assert checked.passed
    assert checked.monte_carlo is not None and checked.monte_carlo.sound
    epsilon = loaded.spec.actuators.epsilon
    assert np.all(checked.monte_carlo.lowest_force >= -epsilon - 1e-9)
    assert 0.0 <= checked.limits.min_margin <= _inside(result)  # the optimum, guarded


def test_paper_method_refuses_other_wrench_sets() -> None:
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["wrench"] = {"box": [1, 1, 1]}
    with pytest.raises(SpecError, match="norm-bound"):
        solve(spec_from_dict(data), method="paper", certify=False)


def test_a_wrench_case_outside_the_set_constrains_the_design() -> None:
    """``check`` holds every listed case to -epsilon: a case beyond the admissible set (a pure
    moment of 3 N m against a bound of 1.7) binds the robust design, which then passes."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["method"] = "robust"
    data["wrench"]["cases"] = [[0.0, 0.0, 3.0]]
    result = solve(spec_from_dict(data), certify=False)
    assert result.passed
    case = result.evaluation.cases[0]
    epsilon = result.evaluation.epsilon
    assert case.backlash_free and np.min(case.min_force) >= -epsilon
    assert np.min(case.min_force) <= -epsilon + _inside(result)  # the case binds
    without = solve(load_spec(PATH_SPEC), method="robust", certify=False)
    assert np.any(without.preloads < result.preloads - 1e-3)  # it asked for more preload


@pytest.mark.parametrize("name", ["wei-simaan-2010-path.yaml", "wei-simaan-2010-disk.yaml"])
def test_the_paper_comparison_equals_the_paper_solve(name: str) -> None:
    """The robust report's paper-method preloads, from the models the robust solve built (the
    path; the workspace's boundary), equal those of ``solve --method paper``."""
    loaded = load_spec(SPECS / name)
    robust_result = solve(loaded, method="robust", certify=False)
    paper = solve(loaded, method="paper", certify=False)
    assert robust_result.robust is not None and robust_result.robust.paper_preloads is not None
    np.testing.assert_allclose(robust_result.robust.paper_preloads, paper.preloads, rtol=1e-13)


def _whole_task_optimum(loaded: Any, objective: str) -> np.ndarray:
    """The robust optimum with every pose's rows given to the solver at once (the guarded
    problem the sampled solve approximates from inside), built here from the public pieces."""
    from preloadcli.analysis.model import task_with_boundary
    from preloadcli.tasks import home_pose

    spec = loaded.spec
    task, poses, _ = task_with_boundary(loaded, "solve")
    psi_home = home_spring_angles(spec, home_pose(spec.task, task.poses))
    model = build_model(spec, poses, psi_home, ordered=False, springs_needed=False)
    support = wrench_set_of(spec).support(wrench_rows(model.j, model.j_inv))
    limits = spec.limits
    # max_spring_torque is a magnitude (issue 23 item 7): |tau| <= max, and tau >= min
    high = None if limits.max_spring_torque is None else np.abs(limits.max_spring_torque)
    low = None if limits.min_spring_torque is None else np.asarray(limits.min_spring_torque)
    if high is not None:
        low = -high if low is None else np.maximum(low, -high)
    problem = build_problem(
        model.j_psi_q,
        model.psi,
        psi_home,
        np.asarray(spec.springs.stiffness) * np.ones(3),
        support,
        spec.actuators.epsilon,
        limits.margin,
        high,
        low,
        rounding=BUILD_ROUNDING,
    )
    return solve_problem(problem, objective).preloads


@pytest.mark.parametrize("limits", [False, True], ids=["margin 0", "a torque limit binds"])
@pytest.mark.parametrize("objective", ["energy", "max_torque"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_sampled_workspace_solve_equals_the_whole_task_optimum(
    seed: int, objective: str, limits: bool
) -> None:
    """A workspace of about 2e4 poses, more than the first sample (its lattice is coarser than
    the grid): the sampled solve, checked at every pose by the fast kernel, gives the optimum of
    every pose's rows solved at once, to the printed decimals, and its design passes check.
    With limits, a lower spring torque limit 5 % of the free design's torque span above its
    lowest torque (over the whole task, which the first sample only approximates) binds."""
    data = _random_spec(np.random.default_rng(100 + seed), {"norm_bound": 1.5})
    workspace = data["task"]["workspace"]
    workspace["resolution"] = workspace["disk"]["radius"] / 45  # ~6400 positions x 3 orientations
    data["analysis"] = {"max_poses": 10_000_000}
    if limits:
        free = solve(spec_from_dict(data), objective=objective, certify=False).evaluation
        low, high = free.spring_torque_min, free.spring_torque_max
        span = high - low
        data["limits"] = {
            "min_spring_torque": (low + 0.05 * span).tolist(),
            # a magnitude (issue 23 item 7), far above every torque: it does not bind
            "max_spring_torque": (np.maximum(np.abs(low), np.abs(high)) + 10 * span).tolist(),
        }
    loaded = spec_from_dict(data)
    result = solve(loaded, objective=objective, certify=False)
    assert result.robust is not None
    if limits:
        assert any(c.kind == "spring limit" for c in result.robust.active)
    sampled = next(note for note in result.notes if note.startswith("The solver saw"))
    seen, total = (int(word) for word in re.findall(r"rows of (\d+) of (\d+) poses", sampled)[0])
    assert seen < total / 2  # the solver saw a sample, not the whole task
    whole = _whole_task_optimum(loaded, objective)
    np.testing.assert_allclose(result.preloads, whole, rtol=0, atol=PRINT_ROUNDING + 1e-9)
    design = DesignPreloads(result.preloads, result.home_pose, "solve")
    assert result.passed and check(loaded, design).passed
