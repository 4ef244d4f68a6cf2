"""Issue 22 item 8: the five-bar (2-RRR) through the command line, end to end, on the bundled
``specs/five-bar.yaml``: solve -> check round trip (sampled verdict), Monte Carlo against the
closed form, statics and the 2 x 2 stiffness (against a finite-difference Hessian of the
elastic energy), every report's tables of two rows, and bad input (exit 2, one line naming the
field)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.analysis import robot_of
from preloadcli.cli import app
from preloadcli.core.robot import kinematics
from preloadcli.spec import spec_from_dict
from tests.conftest import SPECS

runner = CliRunner()
FIVE_BAR = SPECS / "five-bar.yaml"
EPSILON = 0.02  # the bundled spec's actuators.epsilon [N m]


def _data() -> dict[str, Any]:
    return yaml.safe_load(FIVE_BAR.read_text(encoding="utf-8"))


def _json(*args: str) -> tuple[int, dict[str, Any], str]:
    result = runner.invoke(app, [*args, "--format", "json"])
    document = json.loads(result.stdout) if result.stdout.strip() else {}
    return result.exit_code, document, result.stderr


@pytest.fixture(scope="module")
def solved(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """The bundled five-bar's sampled robust solve, written as JSON."""
    report = tmp_path_factory.mktemp("five-bar") / "solve.json"
    result = runner.invoke(app, ["solve", str(FIVE_BAR), "--no-certify", "-o", str(report)])
    assert result.exit_code == 0, result.stderr
    return report, json.loads(report.read_text(encoding="utf-8"))


def test_the_solve_gives_a_preload_per_elbow_and_poses_without_orientation(
    solved: tuple[Path, dict[str, Any]],
) -> None:
    """Two springs (at the elbows), two actuators of torques [N m], poses [x, y] and worst
    forces [fx, fy] [N] within the spec's force_bound of 2 N."""
    _, report = solved
    assert report["architecture"] == "2-RRR" and report["effort_unit"] == "N m"
    assert len(report["preloads"]) == 2 and len(report["spring_stiffness"]) == 2
    assert len(report["home_pose"]) == 2 and len(report["min_actuator_force"]) == 2
    assert all(len(pose) == 2 for pose in report["worst_pose"])
    assert all(len(force) == 2 for force in report["worst_wrench"])
    assert max(float(np.hypot(*force)) for force in report["worst_wrench"]) == pytest.approx(2.0)
    assert report["passed"] and report["robust"]["constraints"] == 2 * 360


def test_the_solved_design_passes_check_with_margins_of_at_least_minus_epsilon(
    solved: tuple[Path, dict[str, Any]],
) -> None:
    """solve -> check --preloads REPORT: exit 0, every actuator's least torque >= -epsilon
    (the robust solve's optimum binds at -epsilon: it is not far above it either)."""
    path, report = solved
    code, checked, stderr = _json("check", str(FIVE_BAR), "--no-certify", "--preloads", str(path))
    assert code == 0, stderr
    least = np.array(checked["min_actuator_force"])
    assert least.shape == (2,) and np.all(least >= -EPSILON - 1e-9)
    assert np.min(least) < -EPSILON + 1e-3  # the optimum binds
    assert checked["preloads"] == report["preloads"]


def test_monte_carlo_never_finds_a_torque_below_the_closed_form(
    solved: tuple[Path, dict[str, Any]],
) -> None:
    """400 sampled forces on the boundary of the 2 N disk at every pose (an independent
    computation of the efforts): never below the closed-form worst case, and close to it."""
    path, _ = solved
    code, checked, stderr = _json(
        "check", str(FIVE_BAR), "--no-certify", "--preloads", str(path), "--monte-carlo", "400"
    )
    assert code == 0, stderr
    sampled = np.array(checked["monte_carlo"]["lowest_actuator_force"])
    closed = np.array(checked["min_actuator_force"])
    assert checked["monte_carlo"]["sound"]
    assert np.all(sampled >= closed - 1e-9) and np.all(sampled - closed < 1e-3)
    assert all(len(force) == 2 for force in checked["monte_carlo"]["lowest_wrench"])


def test_the_printed_preloads_pass_check_as_text(solved: tuple[Path, dict[str, Any]]) -> None:
    """The Markdown design table has one row per spring (two), no third; its printed preloads
    given back as ``--preloads T1,T2`` pass."""
    result = runner.invoke(app, ["solve", str(FIVE_BAR), "--no-certify", "-f", "markdown"])
    assert result.exit_code == 0, result.stderr
    design = result.stdout.split("## Design", 1)[1].split("\n## ", 1)[0]
    rows = [line.split("|")[1:3] for line in design.splitlines() if line.startswith("| ")][1:]
    assert [spring.strip() for spring, _ in rows] == ["1", "2"]
    printed = ",".join(value.strip() for _, value in rows)
    checked = runner.invoke(app, ["check", str(FIVE_BAR), "--no-certify", "--preloads", printed])
    assert checked.exit_code == 0, checked.stderr


def test_text_and_markdown_reports_have_no_orientation_column() -> None:
    """No pose in any report is printed with an angle, and every wrench header is [N, N]."""
    for command in ("solve", "statics", "stiffness"):
        for fmt in ("text", "markdown"):
            args = [command, str(FIVE_BAR), "-f", fmt]
            result = runner.invoke(app, args + (["--no-certify"] if command == "solve" else []))
            assert result.exit_code == 0, (command, fmt, result.stderr)
            assert " deg)" not in result.stdout and "N, N, N m" not in result.stdout


def test_statics_maps_forces_in_the_plane() -> None:
    """J^T maps the two motor torques [N m] to a force [N, N]: 2 singular values per pose; the
    singularity scan runs over positions."""
    code, report, stderr = _json("statics", str(FIVE_BAR), "--locate-singularity")
    assert code == 0, stderr
    assert report["actuator_map"]["unit"] == "J^T: actuator efforts [N m] to [N, N]"
    assert np.array(report["actuator_map"]["singular_values"]).shape == (360, 2)
    assert np.array(report["poses"]).shape == (360, 2)
    # the scan of the reachable positions finds a direct singularity (det J = 0) at a position
    found = report["nearest_singularity"]
    assert found["crossings"] > 0 and len(found["pose"]) == 2
    assert found["found"] and found["smallest_singular_value"] < 1e-9


def test_the_stiffness_is_the_hessian_of_the_elastic_energy() -> None:
    """K_flex (Eq. 37) at the first pose against a central-difference Hessian of the energy
    1/2 K_P |q - q0|^2 + 1/2 K_S |psi - psi0|^2 over x, y, with q and psi from the inverse
    kinematics alone (an independent computation, not the Jacobians). K~ and the SPIs, which
    need a platform's three vertices, are left out (null) and the report says so."""
    code, report, stderr = _json("stiffness", str(FIVE_BAR))
    assert code == 0, stderr
    k_flex = np.array(report["k_flex"])
    assert k_flex.shape == (360, 2, 2)
    assert report["spi"] is None and report["k_tilde_with"] is None and report["vertex_map"] is None
    assert any("SPI 1-4" in note and "null" in note for note in report["notes"])
    spec = spec_from_dict(_data()).spec
    robot = robot_of(spec)
    pose = np.array(report["poses"][0])
    base = kinematics(robot, pose[None])
    kp, ks = np.array(report["actuator_stiffness"]), np.array(report["spring_stiffness"])

    def energy(x: np.ndarray) -> float:
        kin = kinematics(robot, x[None])
        dq, dpsi = kin.q[0] - base.q[0], kin.psi[0] - base.psi[0]
        return 0.5 * float(kp @ dq**2 + ks @ dpsi**2)

    h = 1e-5
    hessian = np.zeros((2, 2))
    for a in range(2):
        for b in range(2):
            da, db = np.eye(2)[a] * h, np.eye(2)[b] * h
            hessian[a, b] = (
                energy(pose + da + db)
                - energy(pose + da - db)
                - energy(pose - da + db)
                + energy(pose - da - db)
            ) / (4 * h * h)
    np.testing.assert_allclose(k_flex[0], hessian, rtol=1e-4)


def test_the_figures_draw_two_legs(tmp_path: Path) -> None:
    """--plot draws the five-bar and its efforts (matplotlib), and no SPI figure."""
    pytest.importorskip("matplotlib")
    for command in ("solve", "stiffness"):
        args = [command, str(FIVE_BAR), "--plot", str(tmp_path), "-o", str(tmp_path / "r.txt")]
        result = runner.invoke(app, args + (["--no-certify"] if command == "solve" else []))
        assert result.exit_code == 0, result.stderr
    names = sorted(path.stem for path in tmp_path.glob("*.png"))
    assert names == ["solve-forces", "solve-robot", "stiffness-ellipses", "stiffness-robot"]


def _bad(tmp_path: Path, data: dict[str, Any], *args: str) -> str:
    """Solve a changed spec: exit 2 and the one line it says (no traceback)."""
    path = tmp_path / "five-bar.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    result = runner.invoke(app, ["solve", str(path), *(args or ("--no-certify",))])
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr
    return lines[0]


def test_a_pose_out_of_reach_names_the_pose_and_the_leg(tmp_path: Path) -> None:
    data = _data()
    data["task"]["path"]["circle"]["radius"] = "80 mm"
    line = _bad(tmp_path, data)
    assert "task pose 8 of 360 at [79.404 mm, 139.750 mm]: leg 1 cannot reach it" in line
    assert "the end effector is 190.461 mm from its base joint" in line


def test_an_orientation_is_refused(tmp_path: Path) -> None:
    data = _data()
    data["task"]["path"]["orientation"] = "5 deg"
    line = _bad(tmp_path, data)
    assert "task.path.orientation: a 2-RRR's end effector is a point: it has no orientation" in line


def test_a_csv_row_with_an_angle_is_refused(tmp_path: Path) -> None:
    """A CSV path's theta column must be 0 for a robot without orientation (not dropped)."""
    (tmp_path / "path.csv").write_text("x [mm], y [mm], theta [deg]\n0, 130, 0\n5, 130, 2\n")
    data = _data()
    data["task"] = {"path": {"csv": "path.csv"}}
    line = _bad(tmp_path, data)
    assert "task.path.csv: row 2 has an orientation 2 deg; a 2-RRR's end effector is a point" in (
        line
    )


def test_a_home_pose_with_an_angle_is_refused(tmp_path: Path) -> None:
    data = _data()
    data["task"]["home_pose"] = ["0 mm", "130 mm", "0 deg"]
    assert "task.home_pose: must have exactly 2 items, got 3" in _bad(tmp_path, data)


def test_a_moment_in_the_wrench_set_is_refused(tmp_path: Path) -> None:
    data = _data()
    data["wrench"]["moment_bound"] = "0.1 N*m"
    line = _bad(tmp_path, data)
    assert "wrench.moment_bound: a 2-RRR's end effector is a point: its wrench is a force" in line
    data["wrench"] = {"box": ["1 N", "1 N", "0.1 N*m"]}
    assert "wrench.box: must have exactly 2 items, got 3" in _bad(tmp_path, data)


def test_three_stiffnesses_for_two_springs_are_refused(tmp_path: Path) -> None:
    data = _data()
    data["springs"]["stiffness"] = ["0.5 N*m/rad"] * 3
    line = _bad(tmp_path, data)
    assert "springs.stiffness: must have exactly 2 items, got 3 (or give one value)" in line


def test_the_certified_solve_and_check_of_the_bundled_five_bar(tmp_path: Path) -> None:
    """The default (certified) solve: certified over the continuous circle, its certified lower
    bounds above -epsilon and below the sampled minima; its report checks, certified, and with
    0.05 mm on every link and base point and 5 % on the spring rates the design is certified
    for every robot within them (its price: more energy than the nominal design)."""
    report = tmp_path / "solve.json"
    result = runner.invoke(app, ["solve", str(FIVE_BAR), "-o", str(report)])
    assert result.exit_code == 0, result.stderr
    solved = json.loads(report.read_text(encoding="utf-8"))
    certificate = solved["certificate"]
    assert certificate["status"] == "certified"
    lower, sampled = np.array(certificate["lower_bound"]), np.array(solved["min_actuator_force"])
    assert np.all(lower >= -EPSILON) and np.all(lower <= sampled)
    code, checked, err = _json("check", str(FIVE_BAR), "--preloads", str(report))
    assert code == 0 and checked["certificate"]["status"] == "certified", err
    data = _data()
    data["tolerances"] = {
        "robot": {"proximal": "0.05 mm", "distal": "0.05 mm", "base": "0.05 mm"},
        "springs": {"stiffness": "5 %"},
    }
    path = tmp_path / "toleranced.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    code, toleranced, err = _json("solve", str(path))
    assert code == 0 and toleranced["certificate"]["status"] == "certified", err

    def energy(r: dict[str, Any]) -> float:
        pairs = zip(r["preloads"], r["spring_stiffness"], strict=True)
        return sum(t * t / (2 * k) for t, k in pairs)

    assert energy(toleranced) > energy(solved)


def test_the_paper_method_needs_a_spring_per_actuator(tmp_path: Path) -> None:
    """With a spring at each elbow J_psi_q is 2 x 2 and the paper's method (Eqs. 22-31) runs;
    with one spring between the distal links it does not apply: one line saying why."""
    data = _data()
    data["wrench"] = {"norm_bound": 2.0}
    path = tmp_path / "paper.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    code, report, err = _json("solve", str(path), "--no-certify", "--method", "paper")
    assert code in (0, 1) and len(report["preloads"]) == 2, err
    assert report["method"] == "paper"
    data["springs"]["location"] = "distal"
    data["robot"]["legs"][1]["working_mode"] = 1
    line = _bad(tmp_path, data, "--no-certify", "--method", "paper")
    assert "method paper: the paper's method needs one spring per actuator" in line
    assert "has 1 spring and 2 actuators" in line


def test_a_five_bar_report_does_not_check_a_three_dof_design(
    solved: tuple[Path, dict[str, Any]],
) -> None:
    """A five-bar's two preloads given to a 3-RRR spec: exit 2, one line naming the report."""
    path, _ = solved
    result = runner.invoke(
        app, ["check", str(SPECS / "3rrr.yaml"), "--no-certify", "--preloads", str(path)]
    )
    assert result.exit_code == 2
    assert "2 preloads, the spec's 3-RRR has 3 springs" in result.stderr.strip()


def test_a_helical_spring_part_per_elbow(tmp_path: Path) -> None:
    """Real parts: one helical torsion spring for both elbows (its rate from the part), or a
    list of two; the part table has two rows and the design passes its check."""
    part = {"wire": "1.8 mm", "coil_diameter": "12 mm", "body_turns": 6, "legs": "30 mm"}
    for parts in (dict(part, arbor="8 mm"), [dict(part, arbor="8 mm")] * 2):
        data = _data()
        data["springs"] = {
            "location": "elbow",
            "kind": "helical_torsion",
            "material": "music_wire",
            "part": parts,
        }
        path = tmp_path / "parts.yaml"
        path.write_text(yaml.safe_dump(data), encoding="utf-8")
        code, report, stderr = _json("solve", str(path), "--no-certify")
        assert code == 0, stderr
        springs = report["limits"]["springs"]
        assert len(report["spring_stiffness"]) == 2 and len(springs["max_stress"]) == 2
        assert all(len(item["met"]) == 2 and all(item["met"]) for item in springs["limits"])
        assert report["spring_stiffness"][0] == pytest.approx(0.418521, rel=1e-5)


def test_batch_and_sweep_run_the_five_bar(tmp_path: Path) -> None:
    """A batch's row and a sweep's designs have two preloads; the sweep's CSV leaves the third
    preload and the home pose's angle empty."""
    summary = tmp_path / "batch.json"
    args = ["batch", str(FIVE_BAR), "--no-certify", "--json", str(summary)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.stderr
    (row,) = json.loads(summary.read_text())["specs"]
    assert len(row["preloads"]) == 2
    table = tmp_path / "sweep.csv"
    args = ["sweep", str(FIVE_BAR), "--vary", "springs.stiffness=0.4,0.6", "--no-certify"]
    result = runner.invoke(app, [*args, "-o", str(table)])
    assert result.exit_code == 0, result.stderr
    header, *rows = [line.split(",") for line in table.read_text().splitlines()]
    assert len(rows) == 2
    for row in rows:
        cells = dict(zip(header, row, strict=False))
        assert cells["passed"] == "true" and cells["preload_3"] == "" and cells["home_theta"] == ""
        assert float(cells["preload_1"]) > 0 and float(cells["home_y"]) == pytest.approx(0.13)


def test_a_workspace_of_positions(tmp_path: Path) -> None:
    """A disk of positions: solve and check it, its margin map (CSV and JSON) without an
    orientation column, the path-forces table of the bundled circle likewise, and the
    workspace figures (margin map, preload against radius)."""
    data = _data()
    disk = {"center": ["0 mm", "130 mm"], "radius": "10 mm"}
    data["task"] = {"workspace": {"disk": disk, "resolution": "2 mm"}}
    spec = tmp_path / "disk.yaml"
    spec.write_text(yaml.safe_dump(data), encoding="utf-8")
    solved = tmp_path / "solve.json"
    result = runner.invoke(app, ["solve", str(spec), "--no-certify", "-o", str(solved)])
    assert result.exit_code == 0, result.stderr
    table = tmp_path / "map.csv"
    code, checked, stderr = _json(
        "check", str(spec), "--no-certify", "--preloads", str(solved), "--map", str(table)
    )
    assert code == 0, stderr
    assert checked["margin_map"]["theta"] is None and len(checked["margin_map"]["x"]) > 50
    header = table.read_text().splitlines()[0]
    assert header == "x [mm],y [mm],force_1 [N m],force_2 [N m],margin [N m]"
    forces = tmp_path / "forces.csv"
    args = ["check", str(FIVE_BAR), "--no-certify", "--preloads", str(solved)]
    result = runner.invoke(app, [*args, "--forces", str(forces)])
    assert result.exit_code in (0, 1), result.stderr  # the disk's design on the circle
    assert forces.read_text().splitlines()[0] == (
        "x [mm],y [mm],force_1 [N m],force_2 [N m],spring_torque_1 [N m],spring_torque_2 [N m]"
    )
    pytest.importorskip("matplotlib")
    folder = tmp_path / "figures"
    result = runner.invoke(app, ["solve", str(spec), "--no-certify", "--plot", str(folder)])
    assert result.exit_code == 0, result.stderr
    assert {"solve-margin-map", "solve-preload-vs-radius"} <= {p.stem for p in folder.iterdir()}


def test_the_python_api_checks_two_preloads(solved: tuple[Path, dict[str, Any]]) -> None:
    """``preloadcli.check(spec, [T1, T2])`` on the five-bar: the solve's design passes; three
    torques, or a home pose with an angle, are refused naming the parameter."""
    import preloadcli
    from preloadcli.errors import OptionError

    _, report = solved
    spec = preloadcli.load_spec(FIVE_BAR)
    checked = preloadcli.check(spec, report["preloads"], certify=False)
    assert checked.passed and len(checked.min_actuator_force) == 2
    with pytest.raises(OptionError, match="preloads"):
        preloadcli.check(spec, [*report["preloads"], 0.1], certify=False)
    with pytest.raises(OptionError, match="home_pose"):
        preloadcli.check(spec, report["preloads"], home_pose=[0.0, 0.13, 0.0], certify=False)


def test_workspace_solves_say_why_they_fail(tmp_path: Path) -> None:
    """An adversarial pass's finds: a five-bar workspace that no preload serves (one distal
    spring, elbows out) is infeasible (exit 1, its message), and one with a pose out of reach
    names the pose and the leg (exit 2); both exited 3 (the whole task's check sized 3 springs)."""
    data = _data()
    data["springs"]["location"] = "distal"
    data["task"] = {
        "workspace": {
            "disk": {"center": ["0 mm", "130 mm"], "radius": "15 mm"},
            "resolution": "2 mm",
        }
    }
    path = tmp_path / "infeasible.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    result = runner.invoke(app, ["solve", str(path), "--no-certify"])
    assert result.exit_code == 1 and result.stderr.startswith("infeasible:"), result.stderr
    data = _data()
    data["task"] = {
        "workspace": {
            "disk": {"center": ["0 mm", "130 mm"], "radius": "60 mm"},
            "resolution": "2 mm",
        }
    }
    line = _bad(tmp_path, data)
    assert "leg 2 cannot reach it" in line and "task pose" in line


def test_statics_of_one_distal_spring_and_the_certificate_figure(tmp_path: Path) -> None:
    """One spring maps the unit interval of its torque onto a segment of forces (semi-axes
    [sigma, 0]), and a certified solve draws its certificate figure (two actuators)."""
    data = _data()
    data["springs"]["location"] = "distal"
    data["robot"]["legs"][1]["working_mode"] = 1
    path = tmp_path / "distal.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    code, report, err = _json("statics", str(path))
    assert code == 0, err
    axes = np.array(report["spring_map"]["force_ellipse_semi_axes"])
    assert axes.shape[1] == 2 and np.all(axes[:, 0] > 0) and np.all(axes[:, 1] == 0)
    folder = tmp_path / "plots"
    result = runner.invoke(app, ["solve", str(FIVE_BAR), "--plot", str(folder)])
    assert result.exit_code == 0, result.stderr
    assert (folder / "solve-certificate.png").is_file()


POLYGONAL_PATHS = {
    "polyline": {
        "polyline": {
            "waypoints": [["-10 mm", "120 mm"], ["10 mm", "120 mm"], ["10 mm", "135 mm"]],
            "closed": True,
        },
        "samples": 60,
    },
    "segment": {"segment": {"start": ["-10 mm", "120 mm"], "end": ["10 mm", "135 mm"]}},
    "csv": {"csv": "path.csv"},
}


@pytest.mark.parametrize("kind", list(POLYGONAL_PATHS))
def test_straight_piece_paths_are_certified(kind: str, tmp_path: Path) -> None:
    """A polyline, a segment and a CSV path of [x, y] rows (no theta column: a point has no
    orientation) are certified over their straight pieces, each piece between samples in the
    plane (they crashed before: the certifier's pieces read a theta the poses do not have)."""
    data = _data()
    data["task"] = {"path": POLYGONAL_PATHS[kind]}
    angles = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    rows = [f"{10 * np.cos(a):.4f}, {128 + 10 * np.sin(a):.4f}" for a in angles]
    (tmp_path / "path.csv").write_text("x [mm], y [mm]\n" + "\n".join(rows) + "\n")
    spec = tmp_path / "five-bar.yaml"
    spec.write_text(yaml.safe_dump(data), encoding="utf-8")
    code, report, err = _json("solve", str(spec))
    assert code == 0, err
    assert report["certificate"]["status"] == "certified"
    assert min(report["certificate"]["lower_bound"]) >= -EPSILON
    assert all(len(pose) == 2 for pose in report["worst_pose"])


def test_a_csv_path_s_theta_column_may_be_given_all_zero_and_an_angle_is_refused(
    tmp_path: Path,
) -> None:
    """A point has no orientation: a CSV path's theta column is optional, and where it is
    given every row must be 0 (one line naming the row, exit 2)."""
    data = _data()
    data["task"] = {"path": {"csv": "path.csv"}}
    spec = tmp_path / "five-bar.yaml"
    spec.write_text(yaml.safe_dump(data), encoding="utf-8")
    header = "x [mm], y [mm], theta [deg]\n"
    (tmp_path / "path.csv").write_text(header + "0, 120, 0\n5, 125, 0\n", encoding="utf-8")
    given = runner.invoke(app, ["solve", str(spec), "--no-certify"])
    (tmp_path / "path.csv").write_text(header + "0, 120, 0\n5, 125, 1\n", encoding="utf-8")
    angled = runner.invoke(app, ["solve", str(spec), "--no-certify"])
    assert given.exit_code == 0, given.stderr
    lines = angled.stderr.strip().splitlines()
    assert angled.exit_code == 2 and len(lines) == 1, angled.stderr
    assert "orientation" in lines[0] and "five-bar.yaml" in lines[0]
