"""``preload sweep``: each design equals its own ``solve``; factorial order, ranking, formats;
the spec's ``sweep`` section; failed designs say why; bad keys and values are exit 2."""

from __future__ import annotations

import csv
import io
import json
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.reports.convert import sweep_report
from preloadcli.runs.executors import Execution
from preloadcli.runs.sweep import run_sweep
from preloadcli.spec import load_spec
from preloadcli.spec.parameters import parse_values
from tests.conftest import SPECS

runner = CliRunner()
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
STIFFNESS_SPEC = SPECS / "wei-simaan-2010-stiffness.yaml"


def _invoke(arguments: list[str], code: int = 0) -> Any:
    result = runner.invoke(app, arguments)
    assert result.exit_code == code, result.stderr
    assert "Traceback" not in result.stderr
    return result


@pytest.fixture(scope="module")
def swept() -> dict[str, Any]:
    """The paper's robot, robust method, leg length x spring rate (one leg too short to reach
    the circle), in this process: the JSON report."""
    result = _invoke(
        ["sweep", str(PATH_SPEC), "--method", "robust", "--jobs", "1", "--format", "json"]
        + ["--vary", "robot.leg_length=25mm,45mm,70mm", "--vary", "springs.stiffness=1,2.5"]
        + ["--no-certify"]
    )
    return dict(json.loads(result.stdout))


def _design_file(folder: Path, values: dict[str, float]) -> Path:
    """The paper's spec with the design's values written in (SI numbers, as the JSON has)."""
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["robot"]["leg_length"] = values["robot.leg_length"]
    data["springs"]["stiffness"] = values["springs.stiffness"]
    path = folder / f"design-{values['robot.leg_length']}-{values['springs.stiffness']}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_each_design_equals_its_own_solve(swept: dict[str, Any], tmp_path: Path) -> None:
    """Every row against ``preload solve --method robust --no-certify`` of the spec with the
    row's values: the same preloads, angles, energy, margin and verdict, or the same failure."""
    assert len(swept["rows"]) == 6
    for row in swept["rows"]:
        path = _design_file(tmp_path, row["values"])
        result = runner.invoke(
            app, ["solve", str(path), "--method", "robust", "--no-certify", "--format", "json"]
        )
        if row["failure"] == "unreachable":
            assert result.exit_code == 2
            assert row["message"] in result.stderr  # the same message, naming pose and leg
            continue
        assert result.exit_code == 0, result.stderr
        solved = json.loads(result.stdout)
        assert row["preloads"] == solved["preloads"]
        assert row["assembly_angles_deg"] == solved["assembly_angles_deg"]
        assert row["home_pose"] == solved["home_pose"]
        assert row["energy"] == solved["energy"]
        assert row["min_margin"] == solved["min_margin_with_cases"]
        assert row["passed"] == solved["passed"] is True
        torques = solved["limits"]["spring_torque_min"] + solved["limits"]["spring_torque_max"]
        assert row["max_spring_torque"] == max(abs(t) for t in torques)
        assert row["max_torque"] == max(abs(t) for t in solved["preloads"])
        assert row["objective"] == row["energy"]


def test_rows_are_in_factorial_order_and_ranked_by_the_objective(swept: dict[str, Any]) -> None:
    rows = swept["rows"]
    assert [row["index"] for row in rows] == list(range(6))
    assert [tuple(row["values"].values()) for row in rows] == [
        (0.025, 1.0),
        (0.025, 2.5),
        (0.045, 1.0),
        (0.045, 2.5),
        (0.07, 1.0),
        (0.07, 2.5),
    ]  # SI, the last key fastest
    assert [p["unit"] for p in swept["parameters"]] == ["mm", ""]
    passing = [row for row in rows if row["passed"]]
    energies = [row["energy"] for row in sorted(passing, key=lambda r: r["energy"])]
    ranked = [rows[index] for index in swept["ranking"]]
    assert [row["energy"] for row in ranked[:4]] == energies  # passing designs, least first
    assert [row["index"] for row in ranked[4:]] == [0, 1]  # then the failures, in order
    assert swept["best"] == ranked[0]["index"]
    assert swept["totals"] == {
        "designs": 6,
        "finished": 6,
        "passed": 4,
        "failed": 2,
        "failures": {"unreachable": 2},
    }
    assert rows[0]["preloads"] is None and "leg 1 cannot reach it" in rows[0]["message"]
    assert swept["verdict_scope"] == "sampled" and swept["complete"] is True


def test_text_markdown_and_csv_say_the_same(swept: dict[str, Any], tmp_path: Path) -> None:
    arguments = ["sweep", str(PATH_SPEC), "--method", "robust", "--jobs", "1", "--no-certify"]
    arguments += ["--vary", "robot.leg_length=25mm,45mm,70mm", "--vary", "springs.stiffness=1,2.5"]
    text = _invoke(arguments).stdout
    table = text.splitlines()
    header = next(i for i, line in enumerate(table) if line.startswith("rank"))
    lines = [line.split() for line in table[header + 1 : header + 7]]
    best = swept["rows"][swept["best"]]
    assert lines[0][:3] == ["1", "70", "2.5"] and best["values"]["robot.leg_length"] == 0.07
    assert f"{best['energy']:.4g}" in lines[0]
    assert "6 designs: 4 pass, 2 fail (2 unreachable)" in text
    assert "Why designs fail:" in text and "leg 1 cannot reach it" in text
    _invoke([*arguments, "-o", str(tmp_path / "sweep.md")])
    markdown = (tmp_path / "sweep.md").read_text()
    assert (
        markdown.startswith("# preload sweep: ") and "| rank | robot.leg_length [mm] |" in markdown
    )
    _invoke([*arguments, "-o", str(tmp_path / "sweep.csv")])
    table = list(csv.DictReader(io.StringIO((tmp_path / "sweep.csv").read_text())))
    assert [float(row["robot.leg_length"]) for row in table] == [
        row["values"]["robot.leg_length"] for row in swept["rows"]
    ]
    assert [row["energy"] for row in table] == [
        "" if row["energy"] is None else repr(row["energy"]) for row in swept["rows"]
    ]
    assert [row["failure"] for row in table][:2] == ["unreachable"] * 2


def test_parquet_has_the_csv_columns(swept: dict[str, Any], tmp_path: Path) -> None:
    parquet = pytest.importorskip("pyarrow.parquet")
    target = tmp_path / "sweep.parquet"
    _invoke(
        ["sweep", str(PATH_SPEC), "--method", "robust", "--jobs", "1", "-o", str(target)]
        + ["--vary", "robot.leg_length=25mm,45mm,70mm", "--vary", "springs.stiffness=1,2.5"]
        + ["--no-certify"]
    )
    table = parquet.read_table(target).to_pylist()
    assert [row["energy"] for row in table] == [row["energy"] for row in swept["rows"]]
    assert [row["preload_3"] for row in table][2:] == [r["preloads"][2] for r in swept["rows"][2:]]


def test_parquet_without_pyarrow_says_how_to_install_it(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    result = runner.invoke(
        app,
        ["sweep", str(PATH_SPEC), "--vary", "springs.stiffness=1,2", "-o", str(tmp_path / "x.pq")],
    )
    assert result.exit_code == 2
    assert "needs pyarrow" in result.stderr and "pip install 'preloadcli[parquet]'" in result.stderr
    assert not (tmp_path / "x.pq").exists()


def test_the_spec_sweep_section_and_what_solve_says_of_it(tmp_path: Path) -> None:
    """Without --vary the section is swept (its objective ranks); solve and check leave it aside
    and say so; a bad key in it is a spec error for every command."""
    spec = tmp_path / "swept.yaml"
    section = (
        "sweep:\n  vary:\n    springs.stiffness: [1 N*m/rad, 2 N*m/rad]\n"
        "    actuators.epsilon: 0.5 N..1 N:2\n  objective: max_torque\n"
    )
    spec.write_text(PATH_SPEC.read_text() + section)
    report = json.loads(
        _invoke(["sweep", str(spec), "--jobs", "1", "--no-certify", "-f", "json"]).stdout
    )
    assert [p["key"] for p in report["parameters"]] == ["springs.stiffness", "actuators.epsilon"]
    assert [tuple(r["values"].values()) for r in report["rows"]] == [
        (1.0, 0.5),
        (1.0, 1.0),
        (2.0, 0.5),
        (2.0, 1.0),
    ]
    assert report["objective"] == "max_torque"
    torques = [report["rows"][i]["max_torque"] for i in report["ranking"]]
    assert torques == sorted(torques)
    solved = _invoke(["solve", str(spec), "--no-certify", "--format", "json"])
    assert "note: the spec's sweep section is for preload sweep; solve uses" in solved.stderr
    plain = _invoke(["solve", str(PATH_SPEC), "--no-certify", "--format", "json"])
    assert json.loads(solved.stdout)["preloads"] == json.loads(plain.stdout)["preloads"]
    spec.write_text(PATH_SPEC.read_text() + section.replace("actuators.epsilon", "actuators.eps"))
    for command in (["solve"], ["sweep"]):
        result = _invoke([*command, str(spec)], code=2)
        assert "sweep: vary: actuators.eps: unknown key 'eps' in actuators" in result.stderr
        assert "did you mean actuators.epsilon?" in result.stderr


def test_stiffness_indices_are_the_stiffness_study_minima(tmp_path: Path) -> None:
    """With actuators.stiffness: each row's least SPI 1-4 over the task is that of
    ``preload stiffness`` of the design; the figures are drawn (objective, Pareto front)."""
    figures = tmp_path / "figures"
    result = _invoke(
        ["sweep", str(STIFFNESS_SPEC), "--jobs", "1", "--objective", "spi4", "-f", "json"]
        + ["--no-certify"]
        + ["--vary", "springs.stiffness=2,8", "--plot", str(figures)]
    )
    report = json.loads(result.stdout)
    assert sorted(report["figures"]) == sorted(
        (figures / name).as_posix() for name in ("sweep-objective.png", "sweep-pareto.png")
    )
    for row in report["rows"]:
        data = yaml.safe_load(STIFFNESS_SPEC.read_text())
        data["springs"]["stiffness"] = row["values"]["springs.stiffness"]
        path = tmp_path / f"k-{row['index']}.yaml"
        path.write_text(yaml.safe_dump(data))
        study = json.loads(_invoke(["stiffness", str(path), "--format", "json"]).stdout)
        assert row["spi_min"] == [min(study["spi"][f"spi{k}"]) for k in (1, 2, 3, 4)]
        assert row["objective"] == row["spi_min"][3]
    ranked = [report["rows"][i]["spi_min"][3] for i in report["ranking"]]
    assert ranked == sorted(ranked, reverse=True)  # largest first


def test_invalid_and_infeasible_designs_are_rows_with_their_reason() -> None:
    result = _invoke(
        ["sweep", str(PATH_SPEC), "--method", "robust", "--jobs", "1", "-f", "json"]
        + ["--vary", "robot.platform_radius=30mm,60mm", "--vary", "limits.max_spring_torque=2,0.5"]
        + ["--no-certify"]
    )
    rows = json.loads(result.stdout)["rows"]
    assert [row["failure"] for row in rows] == [None, "infeasible", "invalid", "invalid"]
    assert "robot.platform_radius: must be < robot.base_radius / 2" in rows[2]["message"]


def test_no_design_passes_is_exit_1() -> None:
    result = _invoke(["sweep", str(PATH_SPEC), "--vary", "robot.leg_length=10mm,20mm"], code=1)
    assert "No design passes." in result.stdout


@pytest.mark.parametrize(
    ("vary", "message"),
    [
        ("robot.leg_lenght=40mm..70mm:3", "--vary robot.leg_lenght: unknown key 'leg_lenght'"),
        ("robot.leg_length=1 N,2 N", "--vary robot.leg_length: expected a length"),
        ("springs.stiffness=1..2 mm:3", "--vary springs.stiffness: expected a torsional"),
        ("robot.leg_length=40mm..70mm", "needs a count: START..STOP:N"),
        ("robot.leg_length", "must be KEY=VALUES"),
        ("robot=1", "--vary robot: is a section of the spec"),
        ("robot.legs.0.length=50mm", "--vary robot.legs.0.length: unknown key 'legs' in robot"),
        ("springs.stiffness.3=1", "springs.stiffness is a list of 3"),
        ("task.path.samples=90..360:5", "does not give integers"),
    ],
)
def test_bad_keys_and_values_are_exit_2_naming_them(vary: str, message: str) -> None:
    result = _invoke(["sweep", str(PATH_SPEC), "--vary", vary], code=2)
    assert message in result.stderr and len(result.stderr.splitlines()) == 1, result.stderr


def test_keys_reach_legs_springs_and_exclusive_kinds() -> None:
    """Per-leg and per-spring keys of a spec with legs; a wrench kind replaces the spec's."""
    loaded = load_spec(SPECS / "asymmetric-3prr.yaml")
    values = parse_values(loaded.spec, "robot.legs[1].length", "40, 50 mm")
    assert values.key.text == "robot.legs.1.length" and values.values == (0.04, 0.05)
    assert parse_values(loaded.spec, "springs.stiffness.0", [1, 2]).values == (1.0, 2.0)
    paper = load_spec(PATH_SPEC)
    bound = parse_values(paper.spec, "wrench.norm_bound", "0..2:3")
    assert bound.values == (0.0, 1.0, 2.0)
    assert ("wrench", "reference") in bound.key.clears


def test_certified_designs_say_so() -> None:
    result = _invoke(
        ["sweep", str(PATH_SPEC), "--vary", "springs.stiffness=1,2", "--certify", "--jobs", "1"]
        + ["--format", "json"]
    )
    report = json.loads(result.stdout)
    assert report["verdict_scope"] == "certified"
    assert [row["certified"] for row in report["rows"]] == [True, True]
    assert all(row["passed"] for row in report["rows"])


def test_an_interrupted_sweep_keeps_what_finished() -> None:
    """Ctrl-C as the second design finishes: the two finished designs, in order, and the
    report says the sweep is not complete."""
    finished: list[int] = []

    def interrupt(index: int, outcome: Any) -> None:
        finished.append(index)
        if len(finished) == 2:
            raise KeyboardInterrupt

    result = run_sweep(
        load_spec(PATH_SPEC),
        {"springs.stiffness": "1..2:4"},
        execution=Execution(jobs=1),
        progress=interrupt,
        certify=False,
    )
    report = sweep_report(result)
    assert not report.complete and report.totals.finished == 2 and report.totals.designs == 4
    assert [row.index for row in report.rows] == [0, 1]
    assert "Interrupted: 2 of 4 designs had finished" in " ".join(report.notes)


def test_nothing_to_vary_is_exit_2() -> None:
    result = _invoke(["sweep", str(PATH_SPEC)], code=2)
    assert result.stderr.startswith("error: --vary: nothing to vary")


def _csv_path_spec(folder: Path) -> Path:
    """The paper's robot on a figure-eight path of 24 poses read from a CSV file."""
    import math

    rows = [
        f"{10 * math.sin(2 * math.pi * i / 24):.6f}, {5 * math.sin(4 * math.pi * i / 24):.6f}, 0"
        for i in range(24)
    ]
    (folder / "eight.csv").write_text("x [mm], y [mm], theta [deg]\n" + "\n".join(rows) + "\n")
    data = yaml.safe_load(PATH_SPEC.read_text())
    data["task"] = {"path": {"csv": "eight.csv"}}
    spec = folder / "eight.yaml"
    spec.write_text(yaml.safe_dump(data))
    return spec


def test_designs_of_a_csv_path_are_valid_specs(tmp_path: Path) -> None:
    """Issue 23, item 1: each design was the spec rebuilt with the defaults filled in, and a CSV
    path refuses an orientation and a sample count, so every design was invalid."""
    spec = _csv_path_spec(tmp_path)
    result = _invoke(
        ["sweep", str(spec), "--jobs", "1", "--format", "json"]
        + ["--vary", "robot.leg_length=50mm,60mm"]
    )
    designs = json.loads(result.stdout)["rows"]
    assert [design["passed"] for design in designs] == [True, True]
    alone = _invoke(["solve", str(spec), "--no-certify", "--format", "json"])
    solved = json.loads(alone.stdout)["preloads"]
    assert any(design["preloads"] == solved for design in designs)  # the 50 mm legs of the spec


def test_a_star_varies_one_key_of_every_leg(tmp_path: Path) -> None:
    """Issue 23, item 23: ``robot.legs.*.proximal`` was refused; it sets the proximal link of
    the three legs at once, and each design is the solve of the spec with the three written in."""
    spec = SPECS / "3rrr.yaml"
    result = _invoke(
        ["sweep", str(spec), "--jobs", "1", "--format", "json", "--method", "robust"]
        + ["--no-certify", "--vary", "robot.legs.*.proximal=75mm,85mm"]
    )
    document = json.loads(result.stdout)
    assert document["parameters"][0]["key"] == "robot.legs.*.proximal"
    for row in document["rows"]:
        data = yaml.safe_load(spec.read_text())
        for leg in data["robot"]["legs"]:
            leg["proximal"] = row["values"]["robot.legs.*.proximal"]
        data["method"] = "robust"
        design = tmp_path / "design.yaml"
        design.write_text(yaml.safe_dump(data))
        alone = json.loads(_invoke(["solve", str(design), "--no-certify", "-f", "json"]).stdout)
        assert row["preloads"] == alone["preloads"]
    unknown = _invoke(["sweep", str(spec), "--vary", "robot.legs.*.proximl=75mm"], code=2)
    assert "robot.legs.*.proximl: unknown key 'proximl'" in unknown.stderr
    assert "did you mean robot.legs.*.proximal?" in unknown.stderr
    bracket = parse_values(load_spec(spec).spec, "robot.legs[*].proximal", "75 mm")
    assert bracket.key.path == ("robot", "legs", "*", "proximal") and bracket.values == (0.075,)
