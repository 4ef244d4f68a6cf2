"""The typed reports: their JSON Schemas are checked in and up to date, have teeth, document
every field, and docs/interface.md's field tables are generated from them.

That every JSON report the tests make validates against its schema is checked for every test by
the autouse fixture ``_every_json_report_validates`` of tests/conftest.py.
"""

from __future__ import annotations

import copy
import json
import re
from typing import Any

import jsonschema
import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.reports.models import (
    CheckReport,
    SolveReport,
    StaticsReport,
    StiffnessReport,
    SweepReport,
)
from preloadcli.reports.schema import field_tables, report_schema, schema_file, update_docs
from preloadcli.vocabulary import ReportKind
from tests.conftest import ROOT, SPECS

PATH_SPEC = SPECS / "wei-simaan-2010-path.yaml"
DISK_SPEC = SPECS / "wei-simaan-2010-disk.yaml"
REGENERATE = "regenerate: python -m preloadcli.reports.schema"
runner = CliRunner()


@pytest.mark.parametrize("kind", list(ReportKind), ids=str)
def test_checked_in_report_schema_is_up_to_date(kind: ReportKind) -> None:
    result = runner.invoke(app, ["schema", "--report", kind.value])
    assert result.exit_code == 0, result.stderr
    checked_in = json.loads((ROOT / schema_file(kind)).read_text(encoding="utf-8"))
    assert json.loads(result.stdout) == checked_in, f"{schema_file(kind)} is stale; {REGENERATE}"
    jsonschema.Draft202012Validator.check_schema(checked_in)
    assert checked_in["title"] == f"preloadcli {kind} report"


def test_docs_field_tables_are_generated_from_the_models() -> None:
    text = (ROOT / "docs" / "interface.md").read_text(encoding="utf-8")
    assert update_docs(text) == text, f"docs/interface.md is stale; {REGENERATE}"


def test_every_report_field_is_documented() -> None:
    """Every row of the generated tables (every field of every report, nested ones included)
    has a meaning, and the verdict field says what decides it."""
    rows = [line for line in field_tables().splitlines() if line.startswith("| `")]
    assert len(rows) > 200
    for row in rows:
        field, kind, meaning = (cell.strip() for cell in row.strip("|").split(" | ", 2))
        assert kind and meaning, f"{field} is not documented"
    passed = [row for row in rows if row.startswith("| `passed` | boolean")]
    assert passed and all("limits.ok" in row and "exit 1" in row for row in passed)


def test_the_docs_links_resolve() -> None:
    """Every relative link of docs/interface.md and the README names a file that exists."""
    for document in (ROOT / "docs" / "interface.md", ROOT / "README.md"):
        text = document.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text):
            if "://" not in target:
                assert (document.parent / target).exists(), f"{document.name}: {target}"


def _solve_json(*args: str) -> dict[str, Any]:
    result = runner.invoke(app, ["solve", str(PATH_SPEC), *args, "--format", "json"])
    assert result.exit_code == 0, result.stderr
    document: dict[str, Any] = json.loads(result.stdout)
    return document


def test_a_report_that_breaks_the_contract_fails_its_schema() -> None:
    """Not a vacuous schema: a missing field, an unknown field, a wrong type, a wrong shape or a
    value outside its vocabulary each fail validation."""
    schema = report_schema(ReportKind.solve)
    validator = jsonschema.Draft202012Validator(schema)
    good = _solve_json("--method", "robust")
    validator.validate(good)
    missing = {key: value for key, value in good.items() if key != "passed"}
    unknown = {**good, "pased": True}
    wrong_type = {**good, "preloads": ["0.6", 0.8, 1.0]}
    wrong_shape = {**good, "worst_pose": [[*pose, 0.0] for pose in good["worst_pose"]]}
    wrong_word = {**good, "method": "gradient"}
    nested = copy.deepcopy(good)
    nested["robust"]["active_constraints"][0]["kind"] = "stroke"
    for bad in (missing, unknown, wrong_type, wrong_shape, wrong_word, nested):
        assert not validator.is_valid(bad)


def _number_arrays(node: Any, here: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """The paths of a document's non-empty arrays of numbers (at any depth)."""
    found = []
    if isinstance(node, dict):
        for key, child in node.items():
            found += _number_arrays(child, (*here, key))
    elif isinstance(node, list):
        if node and all(isinstance(v, int | float) and not isinstance(v, bool) for v in node):
            found.append(here)
        for index, child in enumerate(node):
            found += _number_arrays(child, (*here, index))
    return found


@pytest.mark.parametrize("command", ["solve", "stiffness"])
def test_the_fixtures_validators_judge_as_jsonschema_does(
    command: str, report_validators: dict[str, Any], tmp_path: Any
) -> None:
    """The suite's validators (a short way through arrays of numbers, tests/conftest.py) give
    jsonschema's own errors, path and message, on a report and on an array of numbers of every
    third of its fields (the stiffness study's on 12 poses) with an item made a string, a
    boolean, null or an object."""
    spec = tmp_path / "spec.yaml"
    source = PATH_SPEC if command == "solve" else SPECS / "wei-simaan-2010-stiffness.yaml"
    spec.write_text(source.read_text(encoding="utf-8").replace("samples: 360", "samples: 12"))
    options = ["--no-certify"] if command == "solve" else []
    out = runner.invoke(app, [command, str(spec), "--format", "json", *options])
    assert out.exit_code == 0, out.stderr
    good = json.loads(out.stdout)
    ours = report_validators[command]
    plain = jsonschema.Draft202012Validator(report_schema(ReportKind(command)))

    def errors(validator: Any, document: Any) -> list[tuple[str, str]]:
        found = validator.iter_errors(document)
        return sorted((error.json_path, error.message) for error in found)

    assert errors(ours, good) == errors(plain, good) == []
    fields = {
        tuple(key for key in path if isinstance(key, str)): path for path in _number_arrays(good)
    }
    assert len(fields) >= 5, fields
    paths = list(fields.values())[::3]  # an array of every third field (the field's last)
    rejected = 0
    for path in paths:
        for value in ("1", True, None, {}):
            bad = copy.deepcopy(good)
            target = bad
            for key in path:
                target = target[key]
            target[-1] = value
            expected = errors(plain, bad)
            assert errors(ours, bad) == expected, (path, value)
            rejected += bool(expected)
    # strings, booleans and objects are no numbers (an array of ``items: {}`` takes anything)
    assert rejected >= 2 * len(paths), (rejected, paths)


def test_json_reports_read_back_into_their_models() -> None:
    """A JSON report is its model's dump: it validates back into an equal model."""
    document = _solve_json("--method", "robust")
    report = SolveReport.model_validate(document)
    assert report.model_dump(mode="json") == document
    checked = runner.invoke(
        app, ["check", str(DISK_SPEC), "--preloads", "0.6048,0.8102,0.9913", "-f", "json"]
    )
    check = CheckReport.model_validate_json(checked.stdout)
    assert check.boundary_check is not None and check.boundary_check.assumption_holds
    assert check.margin_map is not None and len(check.margin_map.margin) == check.task.grid_poses


@pytest.mark.parametrize(
    ("model", "args"),
    [
        (CheckReport, ["check", str(PATH_SPEC), "-p", "0.6048,0.8102,0.9913", "--max-boxes", "3"]),
        (SolveReport, ["solve", str(PATH_SPEC), "--method", "robust", "--no-certify"]),
        (StaticsReport, ["statics", str(SPECS / "wei-simaan-2010-singularity.yaml")]),
        (StiffnessReport, ["stiffness", str(SPECS / "wei-simaan-2010-stiffness.yaml")]),
        (
            SweepReport,
            ["sweep", str(PATH_SPEC), "--vary", "springs.stiffness=1,2 N*m/rad", "--no-certify"],
        ),
    ],
    ids=["check-undecided", "solve-robust", "statics", "stiffness", "sweep"],
)
def test_a_report_read_back_by_its_field_names_is_unchanged(model: Any, args: list[str]) -> None:
    """A report is validated from its analysis result (attributes, aliases, unit and wording
    conversions: the undecided box's advice, the budget to raise, the robust method's absent
    paper note, non-finite numbers); validated again from its own JSON, by the field names, every
    value stays as written."""
    result = runner.invoke(app, [*args, "-f", "json"] + (["-j", "1"] if "sweep" in args else []))
    assert result.exit_code in (0, 1), result.stderr
    document = json.loads(result.stdout)
    if model is CheckReport:  # the case of the wording conversions
        assert document["certificate"]["status"] == "undecided"
        assert document["certificate"]["raise_budget"].startswith("analysis.certify.max_boxes")
        assert document["certificate"]["worst_box"]["advice"]
    assert model.model_validate(document).model_dump(mode="json") == document


def test_an_infeasible_solve_report_validates_as_the_solve_schema(tmp_path: Any) -> None:
    text = PATH_SPEC.read_text(encoding="utf-8").replace(
        "method: paper", "method: robust\nlimits:\n  max_spring_torque: 0.05 N*m"
    )
    spec = tmp_path / "infeasible.yaml"
    spec.write_text(text, encoding="utf-8")
    result = runner.invoke(app, ["solve", str(spec), "--format", "json"])
    assert result.exit_code == 1
    document = json.loads(result.stdout)
    jsonschema.Draft202012Validator(report_schema("solve")).validate(document)
    assert document["feasible"] is False and "max_spring_torque" in document["message"]


def test_reports_say_which_robot_and_the_unit_of_its_efforts() -> None:
    """A 3-RRR's actuators are motors: its efforts, epsilon and margins are in N m, and every
    rendering says so; the paper's 3-PRR's are forces in N."""
    rrr = SPECS / "3rrr.yaml"
    document = json.loads(runner.invoke(app, ["solve", str(rrr), "-f", "json"]).stdout)
    assert (document["architecture"], document["effort_unit"]) == ("3-RRR", "N m")
    assert document["spec"]["actuators"]["epsilon"] == document["epsilon"] == 0.02
    text = runner.invoke(app, ["solve", str(rrr), "-f", "markdown"]).stdout
    assert "| min torque [N m] |" in text and "-epsilon = -0.02 N m" in text
    assert "[N]" not in text.split("## Backlash margin")[1]
    paper = _solve_json()
    assert (paper["architecture"], paper["effort_unit"]) == ("3-PRR", "N")
    batch = runner.invoke(app, ["batch", str(rrr), str(PATH_SPEC), "-j", "1"]).stdout
    assert " N m " in batch.splitlines()[1] and batch.splitlines()[2].split()[-2] == "N"
