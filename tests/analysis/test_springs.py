"""Real spring parts (``springs.kind``) on whole designs: check, certify, solve, bad input."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from tests.conftest import SPECS

runner = CliRunner()
EXPERIMENT = SPECS / "wei-simaan-2010-experiment-torsion-spring.yaml"
PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
MUSIC_WIRE = {
    "kind": "helical_torsion",
    "material": "music_wire",
    "part": {"wire": "2.2 mm", "coil_diameter": "16 mm", "body_turns": 4.0, "legs": "50 mm"},
}


def _run(*args: str, input_text: str | None = None) -> tuple[int, dict[str, Any] | None, str]:
    result = runner.invoke(app, [*args, "--format", "json"], input=input_text)
    document = json.loads(result.stdout) if result.stdout.strip() else None
    return result.exit_code, document, result.stderr


def _write(tmp_path: Path, document: dict[str, Any]) -> str:
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(document))
    return str(path)


def test_experiment_with_a_torsion_spring_is_certified_with_its_part_limits() -> None:
    """Sec. 7's robot and measured preloads on a music-wire spring of about 0.755 N m/rad: the
    part's stress (1.2), Goodman (1.2), direction and arbor limits hold, certified."""
    code, report, _ = _run("check", str(EXPERIMENT), "--certify")
    assert code == 0
    assert report is not None
    springs = report["limits"]["springs"]
    assert springs["rate"] == pytest.approx(0.755, rel=0.01)
    assert springs["ok"] and report["certificate"]["status"] == "certified"
    kinds = {item["limit"] for item in springs["limits"]}
    assert kinds == {"stress", "fatigue", "direction", "coil_clearance"}
    stress = next(item for item in springs["limits"] if item["limit"] == "stress")
    # the static factor is the strength over the largest stress, as reported
    assert np.allclose(
        np.array(stress["value"]) * springs["max_stress"], springs["yield_strength"], rtol=1e-9
    )


def test_a_stress_failure_names_the_limit_and_the_pose(tmp_path: Path) -> None:
    document = yaml.safe_load(EXPERIMENT.read_text())
    document["limits"]["stress_safety"] = 1.4
    code, report, stderr = _run("check", _write(tmp_path, document))
    assert code == 1
    assert "static safety" in stderr and "limits.stress_safety 1.4" in stderr and " at (" in stderr
    assert report is not None
    stress = next(i for i in report["limits"]["springs"]["limits"] if i["limit"] == "stress")
    assert stress["met"][0] is False and stress["counterexample"][0] is not None


@pytest.mark.parametrize(
    "springs",
    [
        MUSIC_WIRE,
        {
            "kind": "leaf",
            "material": "aluminium_7075_t6",
            "part": {"length": "60 mm", "thickness": "1 mm", "width": "10 mm"},
        },
        {
            "kind": "notch",
            "material": "titanium_6al4v",
            "part": {"radius": "2 mm", "thickness": "1 mm", "width": "10 mm"},
        },
    ],
    ids=["helical_torsion", "leaf", "notch"],
)
def test_a_multi_turn_design_fails_a_real_spring(tmp_path: Path, springs: dict[str, Any]) -> None:
    """``moment_bound: 50 N*m`` on the paper robot (robust method) winds the springs by turns
    (about 2.8 as an ideal 1 N m/rad spring): with a real part of any kind no preload keeps its
    static limits (exit 1, infeasible), and the message names the part's limit and how the
    optimum without it fails its stress limit."""
    document = yaml.safe_load(PATH_SPEC.read_text())
    document["wrench"] = {"force_bound": "1.4142 N", "moment_bound": "50 N*m"}
    document["method"] = "robust"
    document["springs"] = springs
    code, report, stderr = _run("solve", _write(tmp_path, document), "--no-certify")
    assert code == 1
    assert report is not None and report["feasible"] is False
    assert "spring 1 part's static torque limit (stress at limits.stress_safety 1" in stderr
    assert "static safety" in stderr and "below limits.stress_safety 1" in stderr


def test_a_part_gives_the_same_preloads_as_its_rate_as_an_ideal_spring(tmp_path: Path) -> None:
    document = yaml.safe_load(PATH_SPEC.read_text())
    document["springs"] = MUSIC_WIRE
    code, real, _ = _run("solve", _write(tmp_path, document), "--no-certify")
    assert real is not None and code in (0, 1)
    rate = real["limits"]["springs"]["rate"]
    document["springs"] = {"stiffness": rate}
    code, ideal, _ = _run("solve", _write(tmp_path, document), "--no-certify")
    assert ideal is not None
    assert ideal["preloads"] == pytest.approx(real["preloads"], rel=1e-12)
    assert ideal["limits"].get("springs") is None


@pytest.mark.parametrize(
    ("springs", "words"),
    [
        (
            {
                "kind": "leaf",
                "material": {"E": "70 GPa"},
                "part": {"length": "20 mm", "thickness": "0.3 mm", "width": "5 mm"},
            },
            ["springs: material", "yield_strength or tensile_strength"],
        ),
        (
            {
                "kind": "leaf",
                "material": "aluminium_7075_t6",
                "part": {"length": "2 mm", "thickness": "0.3 mm", "width": "5 mm"},
            },
            ["part.length", "L/t"],
        ),
        (
            {
                "kind": "notch",
                "material": "titanium_6al4v",
                "part": {"radius": "1 mm", "thickness": "3 mm", "width": "5 mm"},
            },
            ["part.thickness", "t/R"],
        ),
        (
            {
                "kind": "helical_torsion",
                "material": "music_wire",
                "part": {"wire": "8 mm", "coil_diameter": "60 mm", "body_turns": 4},
            },
            ["part.wire", "0.1..6.5 mm"],
        ),
        (
            {
                "kind": "helical_torsion",
                "material": "en10270_3_1_4310_ns",
                "part": {"wire": "12 mm", "coil_diameter": "100 mm", "body_turns": 4},
            },
            ["part.wire", "0..10 mm", "strength table"],
        ),
        (
            {
                "kind": "helical_torsion",
                "material": "music_wir",
                "part": {"wire": "1 mm", "coil_diameter": "10 mm", "body_turns": 4},
            },
            ["material", "music_wire"],
        ),
        (
            {
                "kind": "leaf",
                "material": "aluminium_7075_t6",
                "part": {"length": "20 mm", "thickness": "0.3 mm", "widht": "5 mm"},
            },
            ["part.widht"],
        ),
        ({"kind": "leaf", "material": "aluminium_7075_t6"}, ["give material and part"]),
        (
            {"stiffness": 1.0, "material": "music_wire"},
            ["material: only for a real spring"],
        ),
    ],
)
def test_bad_spring_parts_exit_2_naming_the_field(
    tmp_path: Path, springs: dict[str, Any], words: list[str]
) -> None:
    document = yaml.safe_load(PATH_SPEC.read_text())
    document["springs"] = springs
    code, _, stderr = _run("check", _write(tmp_path, document), "--preloads", "1,1,1")
    assert code == 2, stderr
    assert "Traceback" not in stderr
    for word in words:
        assert word in stderr


def test_fatigue_factor_needs_fatigue_data(tmp_path: Path) -> None:
    document = yaml.safe_load(PATH_SPEC.read_text())
    document["springs"] = {
        "kind": "leaf",
        "material": {"E": "70 GPa", "yield_strength": "400 MPa"},
        "part": {"length": "20 mm", "thickness": "0.3 mm", "width": "5 mm"},
    }
    document["limits"] = {"fatigue_safety": 1.5}
    code, _, stderr = _run("check", _write(tmp_path, document), "--preloads", "1,1,1")
    assert code == 2
    assert "limits: fatigue_safety" in stderr and "fatigue_strength" in stderr


SIZED = SPECS / "wei-simaan-2010-path-torsion-spring.yaml"
LEAF = SPECS / "3rrr-leaf-flexure.yaml"


def test_sized_music_wire_spring_on_the_paper_circle() -> None:
    """The Sec. 6.2.1 circle with a music-wire spring sized by the tool: the part passes every
    limit (certified), its dimensions are from the series and steps, and the same rate as an
    ideal spring gives the same preloads."""
    code, report, _ = _run("solve", str(SIZED))
    assert code == 0 and report is not None
    springs = report["limits"]["springs"]
    assert springs["ok"] and report["certificate"]["status"] == "certified"
    size = yaml.safe_load(SIZED.read_text())["springs"]["size"]
    series = [float(v.split()[0]) * 1e-3 for v in size["series"]["wire"]]
    assert min(abs(springs["dimensions"]["wire"] - d) for d in series) < 1e-12
    turns = springs["dimensions"]["body_turns"]
    assert (turns - 2) / 0.5 == pytest.approx(round((turns - 2) / 0.5))
    factors = {item["limit"]: min(item["value"]) for item in springs["limits"]}
    assert factors["stress"] >= 1.2 and factors["fatigue"] >= 1.0
    ideal = yaml.safe_load(SIZED.read_text())
    ideal["springs"] = {"stiffness": springs["rate"]}
    code, plain, _ = _run("solve", "-", "--no-certify", input_text=yaml.safe_dump(ideal))
    assert plain is not None
    assert plain["preloads"] == pytest.approx(report["preloads"], rel=1e-9)


def test_sizing_for_stiffness_chooses_a_stiffer_part_than_for_material(tmp_path: Path) -> None:
    document = yaml.safe_load(SIZED.read_text())
    code, least, _ = _run("solve", str(SIZED), "--no-certify")
    document["springs"]["size"]["objective"] = "stiffness"
    code, stiffest, _ = _run("solve", _write(tmp_path, document), "--no-certify")
    assert code == 0 and least is not None and stiffest is not None
    assert stiffest["limits"]["springs"]["rate"] > least["limits"]["springs"]["rate"]
    assert stiffest["limits"]["springs"]["mass"] > least["limits"]["springs"]["mass"]


def test_leaf_flexure_3rrr_is_sized_and_certified() -> None:
    code, report, _ = _run("solve", str(LEAF))
    assert code == 0 and report is not None
    springs = report["limits"]["springs"]
    assert springs["kind"] == "leaf" and springs["ok"]
    assert report["certificate"]["status"] == "certified"
    assert springs["dimensions"]["length"] / springs["dimensions"]["thickness"] >= 10


def test_a_wire_outside_the_materials_fit_in_a_series_is_bad_input(tmp_path: Path) -> None:
    document = yaml.safe_load(SIZED.read_text())
    document["springs"]["size"]["series"]["wire"].insert(0, "0.05 mm")
    code, _, stderr = _run("solve", _write(tmp_path, document))
    assert code == 2 and "springs.size.series.wire[0]" in stderr


def test_springs_to_size_are_refused_by_check() -> None:
    code, _, stderr = _run("check", str(SIZED), "--preloads", "1,1,1")
    assert code == 2 and "springs.size: only `preload solve`" in stderr


def test_springs_figure_is_drawn_for_a_real_part_only(tmp_path: Path) -> None:
    code, report, _ = _run("check", str(EXPERIMENT), "--plot", str(tmp_path / "real"))
    assert code == 0 and (tmp_path / "real" / "check-springs.png").stat().st_size > 0
    ideal = yaml.safe_load(EXPERIMENT.read_text())
    ideal["springs"] = {"stiffness": 0.755}
    ideal.pop("limits")
    code, _, _ = _run("check", _write(tmp_path, ideal), "--plot", str(tmp_path / "ideal"))
    assert code == 0 and not (tmp_path / "ideal" / "check-springs.png").exists()


# --- a part per spring (springs.part / springs.material lists of three) ---------------------

_COIL = {"wire": "2.2 mm", "coil_diameter": "16 mm", "legs": "50 mm", "arbor": "10 mm"}
PER_SPRING_PARTS = [{**_COIL, "body_turns": turns} for turns in (5.5, 5.0, 6.0)]
PER_SPRING_MATERIALS = ["music_wire", "music_wire", "en10270_1_sm"]


def _per_spring_spec() -> dict[str, Any]:
    document = yaml.safe_load(EXPERIMENT.read_text())
    document["springs"]["part"] = PER_SPRING_PARTS
    document["springs"]["material"] = PER_SPRING_MATERIALS
    return document


def test_a_part_per_spring_is_checked_and_certified_spring_by_spring(tmp_path: Path) -> None:
    """Sec. 7's robot and measured preloads with three different torsion springs (5.5, 5 and
    6 turns; the third of EN 10270-1 SM): certified, each spring's rate its stiffness, and each
    spring's limits the same as when that spring's part serves all three (a spring's torque
    range depends only on its own rate and preload)."""
    code, report, stderr = _run("check", _write(tmp_path, _per_spring_spec()))
    assert code == 0, stderr
    assert report is not None and report["certificate"]["status"] == "certified"
    springs = report["limits"]["springs"]
    assert springs["per_spring"] is True
    rates = [part["rate"] for part in springs["parts"]]
    assert len(set(rates)) == 3
    assert report["spring_stiffness"] == pytest.approx(rates, rel=1e-12)
    assert [part["material"] for part in springs["parts"]] == PER_SPRING_MATERIALS
    for j in range(3):
        alone = yaml.safe_load(EXPERIMENT.read_text())
        alone["springs"]["part"] = PER_SPRING_PARTS[j]
        alone["springs"]["material"] = PER_SPRING_MATERIALS[j]
        (tmp_path / "alone").mkdir(exist_ok=True)
        code, single, _ = _run("check", _write(tmp_path / "alone", alone), "--no-certify")
        assert single is not None
        one = single["limits"]["springs"]
        assert one["rate"] == pytest.approx(rates[j], rel=1e-12)
        for mine, theirs in zip(springs["limits"], one["limits"], strict=True):
            assert mine["limit"] == theirs["limit"]
            assert mine["value"][j] == pytest.approx(theirs["value"][j], rel=1e-9)
        assert springs["max_stress"][j] == pytest.approx(one["max_stress"][j], rel=1e-9)


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"part": PER_SPRING_PARTS[:2]}, ["springs: part", "exactly 3", "list of 2"]),
        ({"material": ["music_wire"] * 4}, ["springs: material", "exactly 3", "list of 4"]),
        (
            {"part": [PER_SPRING_PARTS[0], {**_COIL, "wire": "7 mm", "coil_diameter": "60 mm",
                                            "body_turns": 5}, PER_SPRING_PARTS[2]]},
            ["springs: part[1].wire", "0.1..6.5 mm"],
        ),
        ({"material": ["music_wire", "music_wir", "music_wire"]}, ["material[1]", "unknown"]),
    ],
)  # fmt: skip
def test_bad_per_spring_parts_exit_2_naming_the_field(
    tmp_path: Path, change: dict[str, Any], words: list[str]
) -> None:
    document = _per_spring_spec()
    document["springs"].update(change)
    code, _, stderr = _run("check", _write(tmp_path, document))
    assert code == 2, stderr
    assert "Traceback" not in stderr and len(stderr.strip().splitlines()) == 1
    for word in words:
        assert word in stderr


def test_a_sized_part_takes_one_material(tmp_path: Path) -> None:
    document = yaml.safe_load(SIZED.read_text())
    document["springs"]["material"] = ["music_wire"] * 3
    code, _, stderr = _run("solve", _write(tmp_path, document))
    assert code == 2 and "springs: material: a sized part has one material" in stderr


# --- the robust solve within the part's static limits ------------------------------------------

_WEAK_FIRST = [
    {"coil_diameter": "16 mm", "body_turns": 4.0, "legs": "30 mm", "wire": wire}
    for wire in ("2.0 mm", "2.2 mm", "2.2 mm")
]


def _weak_first_spec(stress_safety: float) -> dict[str, Any]:
    document = yaml.safe_load(PATH_SPEC.read_text())
    document["method"] = "robust"
    document["springs"] = {"kind": "helical_torsion", "material": "music_wire", "part": _WEAK_FIRST}
    document["limits"] = {"stress_safety": stress_safety}
    return document


def test_the_sampled_robust_solve_keeps_the_parts_stress_limit(tmp_path: Path) -> None:
    """The paper circle, robust method, a weaker first spring (2 mm wire, the others 2.2 mm) and
    limits.stress_safety 1.6: the energy optimum of the same rates as ideal springs loads spring
    1 to a static safety below 1.6; the sampled solve (--no-certify) keeps the part's static
    limits as torque bounds and passes, its preloads those of ideal springs bounded by
    limits.max_spring_torque = S_y/(1.6 s) and min_spring_torque = 0 (the winding direction)."""
    code, real, stderr = _run("solve", _write(tmp_path, _weak_first_spec(1.6)), "--no-certify")
    assert code == 0, stderr
    assert real is not None
    springs = real["limits"]["springs"]
    stress = next(item for item in springs["limits"] if item["limit"] == "stress")
    assert all(stress["met"]) and min(stress["value"]) >= 1.6 * (1 - 1e-9)
    assert any("left the spring part's static limits" in note for note in real["notes"])
    rates = [part["rate"] for part in springs["parts"]]
    strengths = [part["yield_strength"] for part in springs["parts"]]
    # stress per torque of each part: K_i 32/(pi d^3) (Shigley Eqs. 10-43, 10-44), here
    per_torque = []
    for part in springs["parts"]:
        d, c = (
            part["dimensions"]["wire"],
            part["dimensions"]["coil_diameter"] / part["dimensions"]["wire"],
        )
        per_torque.append((4 * c * c - c - 1) / (4 * c * (c - 1)) * 32 / (np.pi * d**3))
    ideal = _weak_first_spec(1.6)
    ideal["springs"] = {"stiffness": rates}
    ideal.pop("limits")
    (tmp_path / "ideal").mkdir()
    code, free, _ = _run("solve", _write(tmp_path / "ideal", ideal), "--no-certify")
    assert code == 0 and free is not None
    largest = np.maximum(
        np.abs(free["limits"]["spring_torque_min"]), np.abs(free["limits"]["spring_torque_max"])
    )
    unconstrained = np.array(strengths) / (np.array(per_torque) * largest)
    assert unconstrained[0] < 1.6  # the energy optimum breaks spring 1's stress limit
    bounded = dict(ideal)
    bounded["limits"] = {
        "max_spring_torque": [s / (1.6 * k) for s, k in zip(strengths, per_torque, strict=True)],
        "min_spring_torque": 0.0,
    }
    (tmp_path / "bounded").mkdir()
    code, limited, _ = _run("solve", _write(tmp_path / "bounded", bounded), "--no-certify")
    assert code == 0 and limited is not None
    assert real["preloads"] == pytest.approx(limited["preloads"], abs=1e-9)  # the same LP
    assert real["robust"]["energy"] > free["robust"]["energy"]


# --- bad input of issue 25: one line naming the field, exit 2 ------------------------------------

_LEAF_PART = {"length": "20 mm", "thickness": "0.3 mm", "width": "5 mm"}


@pytest.mark.parametrize(
    ("springs", "limits", "words"),
    [
        (
            {"kind": "helical_torsion", "material": "music_wire",
             "part": {"wire": "2.2 mm", "coil_diameter": "5 mm", "body_turns": 5}},
            None, ["springs: part.coil_diameter", "spring index", "3..20"],
        ),
        (
            {"kind": "helical_torsion", "material": "music_wire",
             "part": {"wire": "2.2 mm", "coil_diameter": "16 mm", "body_turns": 5,
                      "arbor": "14 mm"}},
            None, ["springs: part.arbor", "inside diameter 13.8 mm"],
        ),
        (
            {"kind": "leaf", "material": "aluminium_7075_t6",
             "part": {"length": "20 mm", "thickness": "0.5 mm", "width": "0.3 mm"}},
            None, ["springs: part.width"],
        ),
        (
            {"kind": "notch", "material": "titanium_6al4v",
             "part": {"radius": "5 mm", "thickness": "0.05 mm", "width": "5 mm"}},
            None, ["springs: part.thickness", "0.02..2"],
        ),
        (
            {"kind": "leaf", "part": _LEAF_PART,
             "material": ["aluminium_7075_t6", "aluminium_7075_t6", {"E": "70 GPa"}]},
            None, ["springs: material[2]", "yield_strength or tensile_strength"],
        ),
        (
            {"kind": "leaf", "material": ["aluminium_7075_t6", "aluminium_7075_t6",
                                          {"E": "70 GPa", "yield_strength": "400 MPa"}],
             "part": _LEAF_PART},
            {"fatigue_safety": 1.5}, ["limits: fatigue_safety", "of spring 3", "fatigue_strength"],
        ),
        (
            {"kind": "leaf", "material": {"E": "70 furlongs", "yield_strength": "400 MPa"},
             "part": _LEAF_PART},
            None, ["springs: material.E", "furlongs"],
        ),
    ],
    ids=["helical_index", "arbor", "leaf_width", "notch_ratio", "material_without_strength",
         "fatigue_without_data", "material_unit"],
)  # fmt: skip
def test_parts_out_of_their_formulas_exit_2_in_one_line(
    tmp_path: Path, springs: dict[str, Any], limits: dict[str, Any] | None, words: list[str]
) -> None:
    document = yaml.safe_load(PATH_SPEC.read_text())
    document["springs"] = springs
    if limits is not None:
        document["limits"] = limits
    code, _, stderr = _run("check", _write(tmp_path, document), "--preloads", "1,1,1")
    assert code == 2, stderr
    assert len(stderr.strip().splitlines()) == 1 and "Traceback" not in stderr
    for word in words:
        assert word in stderr


@pytest.mark.parametrize(
    ("where", "value", "words"),
    [
        (("series", "wire", 1), "abc mm", ["springs: size.series.wire[1]", "a length"]),
        (("series", "wire", None), [], ["springs: size.series.wire", "at least one value"]),
        (("steps", "coil_diameter", None), "0 mm", ["springs: size.steps.coil_diameter", "> 0"]),
        (("dimensions", "wirre", None), "1 mm", ["springs: size: wirre is not a dimension"]),
        (("dimensions", "coil_diameter", None), ["20 mm", "5 mm"],
         ["springs: size.dimensions.coil_diameter", "min 20 mm is above max 5 mm"]),
        (("dimensions", "coil_diameter", None), ["1 mm", "1.2 mm"],
         ["springs.size: none of the", "candidate parts is within the formulas' validity"]),
    ],
    ids=["series_value", "series_empty", "step_zero", "unknown_dimension", "min_above_max",
         "no_valid_candidate"],
)  # fmt: skip
def test_bad_sizes_exit_2_in_one_line(
    tmp_path: Path, where: tuple[str, str, int | None], value: Any, words: list[str]
) -> None:
    document = yaml.safe_load(SIZED.read_text())
    table, name, index = where
    if index is None:
        document["springs"]["size"][table][name] = value
    else:
        document["springs"]["size"][table][name][index] = value
    code, _, stderr = _run("solve", _write(tmp_path, document), "--no-certify")
    assert code == 2, stderr
    assert len(stderr.strip().splitlines()) == 1 and "Traceback" not in stderr
    for word in words:
        assert word in stderr


def test_a_sized_solve_samples_the_tolerances_it_is_asked_for() -> None:
    """A spec whose spring part is sized forwards tolerance_samples and seed to its solve (they
    were dropped: no sample came back)."""
    from preloadcli.analysis.design import solve
    from preloadcli.spec import load_spec

    loaded = load_spec(SPECS / "wei-simaan-2010-path-torsion-spring.yaml")
    assert loaded.spec.springs.size is not None
    result = solve(loaded, certify=False, tolerance_samples=4, seed=1)
    assert result.tolerance_sample is not None and result.tolerance_sample.robots == 4
