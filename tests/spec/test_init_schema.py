"""``preload init`` (the template spec) and ``preload schema`` (the checked-in JSON Schema)."""

from __future__ import annotations

import json
import re
from importlib.resources import files
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.spec import load_spec
from preloadcli.spec.loading import _SpecLoader
from tests.conftest import SPECS

runner = CliRunner()

SCHEMA_FILE = SPECS / "spec.schema.json"
REGENERATE = "regenerate it: python -m preloadcli schema > specs/spec.schema.json"


def _template() -> str:
    return files("preloadcli.templates").joinpath("spec.yaml").read_text(encoding="utf-8")


def _raw(text: str) -> Any:
    """The YAML as ``load_spec`` reads it (same loader), before validation."""
    return yaml.load(text, Loader=_SpecLoader)  # a SafeLoader subclass


@pytest.fixture(scope="module")
def schema() -> dict[str, Any]:
    return json.loads(SCHEMA_FILE.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def validator(schema: dict[str, Any]) -> jsonschema.protocols.Validator:
    """A validator of the schema's own draft (2020-12), after checking the schema itself."""
    cls = jsonschema.validators.validator_for(schema, default=jsonschema.Draft202012Validator)
    cls.check_schema(schema)  # raises SchemaError if the file is not a valid JSON Schema
    return cls(schema)


def test_checked_in_schema_is_up_to_date(schema: dict[str, Any]) -> None:
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    assert json.loads(result.stdout) == schema, f"specs/spec.schema.json is stale; {REGENERATE}"


def test_schema_is_a_valid_json_schema(validator: jsonschema.protocols.Validator) -> None:
    assert validator.schema["title"] == "preloadcli spec"


@pytest.mark.parametrize("spec", sorted(SPECS.glob("*.yaml")), ids=lambda p: p.name)
def test_every_bundled_spec_validates_against_the_schema(
    spec: Path, validator: jsonschema.protocols.Validator
) -> None:
    validator.validate(_raw(spec.read_text(encoding="utf-8")))
    load_spec(spec)  # and the models accept it


def test_schema_rejects_what_the_models_reject(validator: jsonschema.protocols.Validator) -> None:
    """Not a vacuous schema: an unknown key, a missing section and a negative length fail."""
    good = _raw((SPECS / "wei-simaan-2010-path.yaml").read_text(encoding="utf-8"))
    unknown = {**good, "robot": {**good["robot"], "leg_lenght": "50 mm"}}
    missing = {key: value for key, value in good.items() if key != "springs"}
    negative = {**good, "robot": {**good["robot"], "leg_length": -0.05}}
    for bad in (unknown, missing, negative):
        assert not validator.is_valid(bad)


def test_init_prints_the_template_that_solves(tmp_path: Path) -> None:
    printed = runner.invoke(app, ["init"])
    assert printed.exit_code == 0
    assert printed.stdout == _template()
    target = tmp_path / "robot.yaml"
    written = runner.invoke(app, ["init", str(target)])
    assert written.exit_code == 0 and "wrote" in written.stderr
    assert target.read_text(encoding="utf-8") == _template()
    solved = runner.invoke(app, ["solve", str(target), "--format", "json"])
    assert solved.exit_code == 0, solved.stderr
    assert json.loads(solved.stdout)["backlash_free"] is True


def test_init_refuses_to_overwrite_unless_forced(tmp_path: Path) -> None:
    target = tmp_path / "robot.yaml"
    target.write_text("mine\n")
    refused = runner.invoke(app, ["init", str(target)])
    assert refused.exit_code == 2
    assert "exists" in refused.stderr and "--force" in refused.stderr
    assert target.read_text() == "mine\n"
    forced = runner.invoke(app, ["init", str(target), "--force"])
    assert forced.exit_code == 0
    assert target.read_text(encoding="utf-8") == _template()


def test_init_into_a_missing_folder_is_bad_input(tmp_path: Path) -> None:
    result = runner.invoke(app, ["init", str(tmp_path / "no" / "robot.yaml")])
    assert result.exit_code == 2 and "does not exist" in result.stderr


def test_template_validates_against_the_schema(validator: jsonschema.protocols.Validator) -> None:
    validator.validate(_raw(_template()))


def _property_names(node: Any) -> set[str]:
    """Every key a spec can have: the property names anywhere in the schema."""
    names: set[str] = set()
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "properties" and isinstance(value, dict):
                names |= set(value)
            names |= _property_names(value)
    elif isinstance(node, list):
        for item in node:
            names |= _property_names(item)
    return names


def test_template_documents_every_key_with_a_comment(schema: dict[str, Any]) -> None:
    """Each key of the schema appears in the template (set or commented out), on a line that
    carries a comment; a key added to the models must be added to the template too."""
    lines = _template().splitlines()
    for name in sorted(_property_names(schema)):
        pattern = re.compile(rf"(^|[\s{{,#]){re.escape(name)}:")
        hits = [line for line in lines if pattern.search(line)]
        assert hits, f"the template (preloadcli/templates/spec.yaml) does not mention {name!r}"
        assert any("#" in line for line in hits), f"{name!r} has no comment in the template"


def test_init_help() -> None:
    result = runner.invoke(app, ["init", "--help"])
    assert result.exit_code == 0
    assert "--force" in result.stdout and "FILE" in result.stdout
