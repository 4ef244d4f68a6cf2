"""Tests of the spec models and loading (preloadcli.spec)."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import pytest
from pydantic import ValidationError

from preloadcli.errors import SpecError
from preloadcli.spec import (
    OrientationRange,
    Spec,
    load_spec,
    spec_from_dict,
    spec_to_si_dict,
)
from preloadcli.spec.loading import MAX_ALIASES, MAX_DEPTH
from tests.conftest import ROOT

# The example spec of docs/interface.md without its commented-out alternatives
# (test_yaml_and_dict_agree loads both).
EXAMPLE_YAML = """\
schema_version: 1
name: Wei & Simaan 2010, Sec. 6.2.1        # free text, copied into reports
robot:
  base_radius: 100 mm          # circumradius of the equilateral base triangle
  platform_radius: 30 mm       # circumradius of the equilateral platform triangle
  leg_length: 50 mm
  working_mode: [-1, -1, -1]   # inverse-kinematics branch per leg (conventions.md)
  stroke: [-80 mm, 80 mm]      # optional: slider travel limits
springs:
  stiffness: 1 N*m/rad         # one value or one per spring
actuators:
  epsilon: 1 N                 # backlash-free while every actuator force > -epsilon
  stiffness: 2000 N/m          # optional: for the stiffness analysis
wrench:                        # the admissible external wrench set (applied by the environment)
  norm_bound: 1.7320508        # ||[fx, fy, mz]|| <= bound; the paper's m is bound**2
  # or: reference: [1 N, 1 N, 1 N*m]   (bound = its Euclidean norm, as in the paper)
  cases:                       # optional: particular wrenches to evaluate as well
    - [1 N, 1 N, 1 N*m]
    - [0 N, 0 N, 1.73 N*m]
task:
  path:
    circle: {center: [0 mm, 0 mm], radius: 10 mm, start_angle: 0 deg, direction: ccw}
    orientation: 0 deg
    samples: 360
method: paper                  # the paper's algorithm (Sec. 4); the default is robust
design:                        # optional, for `preload check`
  preloads: [0.6048, 0.8102, 0.9913]   # spring torques at the home pose [N m]
"""

# The same spec as a Python mapping.
EXAMPLE: dict[str, Any] = {
    "schema_version": 1,
    "name": "Wei & Simaan 2010, Sec. 6.2.1",
    "robot": {
        "base_radius": "100 mm",
        "platform_radius": "30 mm",
        "leg_length": "50 mm",
        "working_mode": [-1, -1, -1],
        "stroke": ["-80 mm", "80 mm"],
    },
    "springs": {"stiffness": "1 N*m/rad"},
    "actuators": {"epsilon": "1 N", "stiffness": "2000 N/m"},
    "wrench": {
        "norm_bound": 1.7320508,
        "cases": [["1 N", "1 N", "1 N*m"], ["0 N", "0 N", "1.73 N*m"]],
    },
    "task": {
        "path": {
            "circle": {
                "center": ["0 mm", "0 mm"],
                "radius": "10 mm",
                "start_angle": "0 deg",
                "direction": "ccw",
            },
            "orientation": "0 deg",
            "samples": 360,
        }
    },
    "method": "paper",
    "design": {"preloads": [0.6048, 0.8102, 0.9913]},
}


def _write(tmp_path: Path, text: str, name: str = "spec.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _error(data: dict[str, Any]) -> str:
    """The SpecError message of validating ``data``."""
    with pytest.raises(SpecError) as info:
        spec_from_dict(data, source="x.yaml")
    return str(info.value)


def _with(path: str, value: Any) -> dict[str, Any]:
    """EXAMPLE with the dotted key set to value (value None deletes it)."""
    data = copy.deepcopy(EXAMPLE)
    *parents, last = path.split(".")
    node = data
    for key in parents:
        node = node[key]
    if value is None:
        del node[last]
    else:
        node[last] = value
    return data


# --- the valid example ------------------------------------------------------------------------


def test_example_yaml_loads_in_si(tmp_path: Path) -> None:
    loaded = load_spec(_write(tmp_path, EXAMPLE_YAML))
    spec = loaded.spec
    assert loaded.base_dir == tmp_path
    assert loaded.path == tmp_path / "spec.yaml"
    assert spec.robot.base_radius == pytest.approx(0.1)
    assert spec.robot.platform_radius == pytest.approx(0.03)
    assert spec.robot.leg_length == pytest.approx(0.05)
    assert spec.robot.working_mode == (-1, -1, -1)
    assert spec.robot.stroke == pytest.approx((-0.08, 0.08))
    assert spec.springs.stiffness == (1.0, 1.0, 1.0)
    assert spec.actuators.epsilon == 1.0
    assert spec.actuators.stiffness == (2000.0, 2000.0, 2000.0)
    assert spec.wrench.bound == pytest.approx(math.sqrt(3), rel=1e-7)
    assert spec.wrench.cases == ((1.0, 1.0, 1.0), (0.0, 0.0, 1.73))
    assert spec.task.path is not None and spec.task.path.circle is not None
    assert spec.task.path.circle.radius == pytest.approx(0.01)
    assert spec.task.path.circle.start_angle == 0.0
    assert spec.task.path.samples == 360
    assert spec.design is not None and spec.design.preloads == (0.6048, 0.8102, 0.9913)
    assert spec.analysis.max_poses == 10_000_000


def _docs_example() -> str:
    """The YAML block of docs/interface.md's "Spec" section."""
    text = (ROOT / "docs" / "interface.md").read_text(encoding="utf-8")
    section = text[text.index("## Spec (YAML)") :]
    return section[section.index("```yaml\n") + len("```yaml\n") : section.index("```\n", 8)]


def test_yaml_and_dict_agree(tmp_path: Path) -> None:
    """The YAML example (as in the docs, units and comments) and the same spec as a mapping
    validate to the same spec, field by field."""
    from_yaml = load_spec(_write(tmp_path, EXAMPLE_YAML)).spec
    from_docs = load_spec(_write(tmp_path, _docs_example(), "docs.yaml")).spec
    from_dict = spec_from_dict(EXAMPLE).spec
    assert from_yaml == from_dict
    assert from_docs == from_dict
    assert spec_to_si_dict(from_yaml) == spec_to_si_dict(from_dict)
    assert from_dict.name == "Wei & Simaan 2010, Sec. 6.2.1"
    # not vacuous: one changed value in the mapping makes them differ
    other = spec_from_dict({**EXAMPLE, "springs": {"stiffness": "2 N*m/rad"}}).spec
    assert other != from_yaml


def test_spec_to_si_dict_is_plain_json(tmp_path: Path) -> None:
    data = spec_to_si_dict(load_spec(_write(tmp_path, EXAMPLE_YAML)).spec)
    assert json.loads(json.dumps(data)) == data
    assert data["task"]["path"]["circle"]["center"] == [0.0, 0.0]
    assert data["springs"]["stiffness"] == [1.0, 1.0, 1.0]
    assert Spec.model_validate(data) == spec_from_dict(EXAMPLE).spec  # SI round trip


def test_spec_is_frozen() -> None:
    spec = spec_from_dict(EXAMPLE).spec
    with pytest.raises(ValidationError):
        spec.robot.leg_length = 1.0  # type: ignore[misc]


def test_json_schema_documents_both_forms() -> None:
    schema = Spec.model_json_schema()
    text = json.dumps(schema)
    leg = schema["$defs"]["PrrRobot"]["properties"]["leg_length"]
    assert {form["type"] for form in leg["anyOf"]} == {"number", "string"}
    assert "e.g. 50 mm" in text
    assert schema["additionalProperties"] is False


def test_reference_wrench_bound_is_its_norm() -> None:
    wrench = {"reference": ["1 N", "1 N", "1 N*m"]}
    spec = spec_from_dict(_with("wrench", wrench)).spec
    assert spec.wrench.bound == pytest.approx(math.sqrt(3))


def test_per_leg_stiffness() -> None:
    spec = spec_from_dict(_with("springs.stiffness", ["1 N*m/rad", 2, "3000 N*mm/rad"])).spec
    assert spec.springs.stiffness == (1.0, 2.0, 3.0)
    assert "must have exactly 3 items, got 2" in _error(_with("springs.stiffness", [1, 2]))
    assert "springs.stiffness[1]: must be > 0" in _error(_with("springs.stiffness", [1, -2, 3]))
    assert "springs.stiffness: must be > 0" in _error(_with("springs.stiffness", 0))


def test_yaml_reads_exponent_numbers_as_numbers(tmp_path: Path) -> None:
    text = EXAMPLE_YAML.replace("norm_bound: 1.7320508", "norm_bound: 1e-3")
    assert load_spec(_write(tmp_path, text)).spec.wrench.norm_bound == 1e-3


def test_workspace_task() -> None:
    workspace = {
        "disk": {"radius": "10 mm"},
        "resolution": "0.5 mm",
        "orientation": {"min": "-5 deg", "max": "5 deg", "samples": 11},
    }
    task = spec_from_dict(_with("task", {"workspace": workspace})).spec.task
    assert task.workspace is not None
    assert isinstance(task.workspace.orientation, OrientationRange)
    assert task.workspace.orientation.max == pytest.approx(math.radians(5))
    workspace["orientation"] = "2 deg"
    task = spec_from_dict(_with("task", {"workspace": workspace})).spec.task
    assert task.workspace is not None and task.workspace.orientation == pytest.approx(
        math.radians(2)
    )


# --- messages -----------------------------------------------------------------------------------


def test_unknown_key_names_dotted_key_and_suggests(tmp_path: Path) -> None:
    text = EXAMPLE_YAML.replace("leg_length: 50 mm", "leg_lenght: 50 mm")
    path = _write(tmp_path, text)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    message = str(info.value)
    assert (
        f"{path}: robot.leg_lenght: unknown key (allowed: architecture, base_radius, "
        "platform_radius, leg_length, working_mode, stroke, platform, links); did you mean "
        "leg_length? (line 6)"
    ) in message.splitlines()
    # The missing leg_length is the misspelt key: one message, not two.
    assert len(message.splitlines()) == 1


def test_unknown_top_level_key() -> None:
    message = _error(_with("robots", {"base_radius": 1}))
    assert message.startswith("x.yaml: robots: unknown key (allowed: schema_version, name,")
    assert "did you mean robot?" in message


def test_missing_field() -> None:
    assert _error(_with("robot.leg_length", None)) == "x.yaml: robot.leg_length: missing (required)"


def test_negative_length() -> None:
    message = _error(_with("robot.leg_length", "-50 mm"))
    assert message == "x.yaml: robot.leg_length: must be > 0, got -0.05 m"


def test_bad_unit() -> None:
    message = _error(_with("robot.base_radius", "100 mmm"))
    assert message.startswith('x.yaml: robot.base_radius: unknown unit "mmm"')
    assert "Value error" not in message


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (0, "task.path.samples: must be >= 2, got 0"),
        (2.5, "task.path.samples: must be an integer, got 2.5"),
        (True, "task.path.samples: must be an integer, got true"),
        ("360", 'task.path.samples: must be an integer, got "360"'),
    ],
)
def test_bad_samples(value: object, expected: str) -> None:
    assert _error(_with("task.path.samples", value)) == f"x.yaml: {expected}"


def test_list_indices_in_location() -> None:
    data = _with("wrench.cases", [["1 N", "1 N", "1 N*m"], ["0 N", "0 N", "1.73 N"]])
    assert _error(data).startswith("x.yaml: wrench.cases[1][2]: expected a moment")


def test_one_line_per_error() -> None:
    data = _with("robot.leg_length", -1)
    data["robot"]["base_radius"] = "1 deg"
    data["task"]["path"]["samples"] = 1
    lines = _error(data).splitlines()
    assert [line.split(":")[1].strip() for line in lines] == [
        "robot.base_radius",
        "robot.leg_length",
        "task.path.samples",
    ]
    assert all(line.startswith("x.yaml: ") for line in lines)


def test_union_member_names_are_not_in_locations() -> None:
    workspace = {
        "disk": {"radius": "10 mm"},
        "resolution": "1 mm",
        "orientation": {"min": "-5 deg", "max": "5 dg", "samples": 11, "sample": 3},
    }
    lines = _error(_with("task", {"workspace": workspace})).splitlines()
    assert lines[0].startswith('x.yaml: task.workspace.orientation.max: unknown unit "dg"')
    assert lines[1].startswith(
        "x.yaml: task.workspace.orientation.sample: unknown key (allowed: min, max, samples)"
    )


def test_a_key_named_like_a_union_tag_keeps_its_location() -> None:
    """pydantic puts the tag of the orientation union ("range") in its locations; only that tag
    is dropped, not a key of the same name that the user wrote."""
    workspace = {
        "disk": {"radius": "10 mm"},
        "resolution": "1 mm",
        "orientation": {"min": "-5 deg", "max": "5 deg", "samples": 11, "range": 3},
    }
    assert _error(_with("task", {"workspace": workspace})).startswith(
        "x.yaml: task.workspace.orientation.range: unknown key (allowed: min, max, samples)"
    )


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        ("task.path", {"polyline": {"waypoints": [[0, 0], [1]]}},
         "waypoints[1]: must have exactly 2 items, got 1"),
        ("task.home_pose", [0, 0, 0, 0], "task.home_pose: must have exactly 3 items, got 4"),
        ("wrench.offset", "1 N", 'wrench.offset: must be a list of 3 items, got "1 N"'),
        ("design.preloads", 1, "design.preloads: must be a list of 3 items, got 1"),
        ("springs.stiffness", [], "must have exactly 3 items, got 0 (or give one value)"),
    ],
)  # fmt: skip
def test_lists_of_the_wrong_length_say_the_length(path: str, value: object, expected: str) -> None:
    assert expected in _error(_with(path, value))


def test_a_misspelt_key_and_another_error_in_the_same_section_are_both_reported() -> None:
    data = _with("robot.leg_length", None)
    data["robot"]["leg_lenght"] = "50 mm"
    data["robot"]["base_radius"] = "-1 mm"
    lines = _error(data).splitlines()
    assert lines == [
        "x.yaml: robot.base_radius: must be > 0, got -0.001 m",
        "x.yaml: robot.leg_lenght: unknown key (allowed: architecture, base_radius, "
        "platform_radius, leg_length, working_mode, stroke, platform, links); did you mean "
        "leg_length?",
    ]


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        ("schema_version", 2, "schema_version: must be 1, got 2"),
        ("schema_version", True, "schema_version: must be an integer, got True"),
        ("robot.working_mode", [-1, 0, 1], "robot.working_mode[1]: must be -1 or 1, got 0"),
        ("robot.working_mode", [True, 1, 1], "robot.working_mode[0]: must be an integer"),
        ("robot.working_mode", [1, 1], "robot.working_mode: must have exactly 3 items, got 2"),
        ("robot.stroke", ["80 mm", "-80 mm"], "robot.stroke: must be [min, max] with min < max"),
        ("robot", 5, "robot: must be a mapping, got 5"),
        ("robot.stroke", "80 mm", 'robot.stroke: must be a list of 2 items, got "80 mm"'),
        ("task.path.circle.direction", "up", "task.path.circle.direction: must be 'ccw' or 'cw'"),
        ("method", "gradient", "method: must be 'paper' or 'robust', got \"gradient\""),
        ("wrench.norm_bound", -1, "wrench.norm_bound: must be >= 0"),
        ("wrench.norm_bound", "1 N", 'wrench.norm_bound: must be a number, got "1 N"'),
        ("wrench.norm_bound", math.nan, "wrench.norm_bound: must be finite"),
        ("actuators.epsilon", math.inf, "actuators.epsilon: expected a force"),
        ("analysis", {"condition_limit": 1}, "analysis.condition_limit: must be > 1"),
        ("analysis", {"max_poses": 0}, "analysis.max_poses: must be >= 1"),
    ],
)
def test_field_errors(path: str, value: object, expected: str) -> None:
    assert _error(_with(path, value)).startswith(f"x.yaml: {expected}")


def test_platform_must_fit_base() -> None:
    message = _error(_with("robot.platform_radius", "50 mm"))
    assert message.startswith("x.yaml: robot.platform_radius: must be < robot.base_radius / 2")
    spec_from_dict(_with("robot.platform_radius", "49.9 mm"))  # fits


# --- exactly one of ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("path", "value", "expected"),
    [
        (
            "wrench",
            {"norm_bound": 1, "reference": [1, 1, 1]},
            "wrench: give exactly one of wrench.norm_bound, wrench.reference, "
            "wrench.force_bound, wrench.box or wrench.ellipsoid, "
            "got wrench.norm_bound and wrench.reference",
        ),
        (
            "wrench",
            {"cases": []},
            "wrench: give exactly one of wrench.norm_bound, wrench.reference, "
            "wrench.force_bound, wrench.box or wrench.ellipsoid, got none",
        ),
        ("task", {}, "task: give exactly one of task.path or task.workspace, got none"),
        (
            "task",
            {
                "path": {"segment": {"start": [0, 0], "end": [0.01, 0]}},
                "workspace": {"disk": {"radius": 0.01}, "resolution": 0.001},
            },
            "task: give exactly one of task.path or task.workspace, got task.path and "
            "task.workspace",
        ),
        (
            "task.path",
            {"circle": {"radius": 0.01}, "spiral": {"radius": 0.01, "turns": 2}},
            "task.path: give exactly one of task.path.circle, task.path.segment, "
            "task.path.polyline, task.path.spiral or task.path.csv, got task.path.circle and "
            "task.path.spiral",
        ),
        (
            "task",
            {"workspace": {"resolution": 0.001}},
            "task.workspace: give exactly one of task.workspace.disk, task.workspace.rectangle "
            "or task.workspace.polygon, got none",
        ),
        (
            "design",
            {},
            "design: give exactly one of design.preloads or design.assembly_angles, got none",
        ),
        (
            "design",
            {"preloads": [1, 1, 1], "assembly_angles": ["1 deg", "1 deg", "1 deg"]},
            "design: give exactly one of design.preloads or design.assembly_angles, got "
            "design.preloads and design.assembly_angles",
        ),
    ],
)
def test_exactly_one_of(path: str, value: object, expected: str) -> None:
    assert _error(_with(path, value)) == f"x.yaml: {expected}"


def test_csv_path_takes_no_samples() -> None:
    message = _error(_with("task.path", {"csv": "poses.csv", "samples": 10}))
    assert message.startswith("x.yaml: task.path: samples must not be given with csv")
    spec_from_dict(_with("task.path", {"csv": "poses.csv"}))


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        ("segment", {"start": [0, 0], "end": [0, 0]}, "start and end must differ"),
        ("polyline", {"waypoints": [[0, 0]]}, "must have at least 2 items, got 1"),
        ("polyline", {"waypoints": [[0, 0], [1, 1], [1, 1]]}, r"\[1\] and \[2\] coincide"),
        (
            "polyline",
            {"waypoints": [[0, 0], [1, 1], [0, 0]], "closed": True},
            "must not repeat its first waypoint",
        ),
        ("spiral", {"radius": 0.01, "turns": 0}, "task.path.spiral.turns: must be > 0"),
    ],
)
def test_path_geometry_errors(path: str, value: object, match: str) -> None:
    with pytest.raises(SpecError, match=match):
        spec_from_dict(_with("task.path", {path: value}))


@pytest.mark.parametrize(
    ("region", "match"),
    [
        ({"rectangle": {"min": [0, 0], "max": [1, 0]}}, "min must be < max on each axis"),
        ({"polygon": {"vertices": [[0, 0], [1, 1], [2, 2]]}}, "zero area"),
        ({"polygon": {"vertices": [[0, 0], [1, 0]]}}, "at least 3 items"),
        ({"disk": {"radius": 0}}, "task.workspace.disk.radius: must be > 0"),
        (
            {"disk": {"radius": 1}, "orientation": {"min": 0, "max": 1, "samples": 1}},
            "samples must be 1 exactly when min == max",
        ),
        (
            {"disk": {"radius": 1}, "orientation": {"min": 1, "max": 0, "samples": 3}},
            "min must be <= max",
        ),
    ],
)
def test_workspace_errors(region: dict[str, Any], match: str) -> None:
    workspace = {"resolution": 0.001, **region}
    with pytest.raises(SpecError, match=match):
        spec_from_dict(_with("task", {"workspace": workspace}))


# --- YAML ----------------------------------------------------------------------------------------


def test_duplicate_key_names_key_and_line(tmp_path: Path) -> None:
    text = EXAMPLE_YAML.replace("  leg_length: 50 mm\n", "  leg_length: 50 mm\n  base_radius: 1\n")
    path = _write(tmp_path, text)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    assert str(info.value) == (
        f'{path}: line 7, column 3: duplicate key "base_radius" (first given on line 4)'
    )


def test_malformed_yaml_gives_line(tmp_path: Path) -> None:
    path = _write(tmp_path, "schema_version: 1\nrobot: [1, 2\nname: x\n")
    with pytest.raises(SpecError) as info:
        load_spec(path)
    assert str(info.value).startswith(f"{path}: line 3, column 5: invalid YAML:")


@pytest.mark.parametrize(
    "tagged",
    [
        "!!python/object:pathlib.PurePosixPath {}",
        '!!python/object/apply:pathlib.PurePosixPath ["a"]',
        "!!python/name:os.getcwd",
    ],
)
def test_python_tags_are_refused(tmp_path: Path, tagged: str) -> None:
    path = _write(tmp_path, f"schema_version: 1\nname: {tagged}\n")
    with pytest.raises(SpecError, match="line 2.*tags such as !!python/object are not allowed"):
        load_spec(path)


def test_too_many_aliases_are_refused(tmp_path: Path) -> None:
    aliases = ", ".join(["*a"] * (MAX_ALIASES + 1))
    path = _write(tmp_path, f"x: &a 1\ny: [{aliases}]\n")
    with pytest.raises(SpecError, match=f"more than {MAX_ALIASES} YAML aliases"):
        load_spec(path)


def test_billion_laughs_is_refused(tmp_path: Path) -> None:
    # 81 aliases (under the alias limit) that expand to 9**9 items.
    lines = ['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for level in "bcdefghi":
        previous = chr(ord(level) - 1)
        lines.append(f"{level}: &{level} [{', '.join([f'*{previous}'] * 9)}]")
    path = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(SpecError, match="expands to more than"):
        load_spec(path)


def test_deep_nesting_is_refused(tmp_path: Path) -> None:
    depth = MAX_DEPTH + 1
    path = _write(tmp_path, "x: " + "[" * depth + "]" * depth + "\n")
    with pytest.raises(SpecError, match=f"nested deeper than {MAX_DEPTH} levels"):
        load_spec(path)


def test_recursive_alias_is_refused(tmp_path: Path) -> None:
    path = _write(tmp_path, "x: &a [1, *a]\n")
    with pytest.raises(SpecError, match="recursive YAML alias"):
        load_spec(path)


def test_few_aliases_are_fine(tmp_path: Path) -> None:
    text = EXAMPLE_YAML.replace("    - [1 N, 1 N, 1 N*m]", "    - &w [1 N, 1 N, 1 N*m]\n    - *w")
    assert len(load_spec(_write(tmp_path, text)).spec.wrench.cases) == 3


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="nope.yaml: no such file"):
        load_spec(tmp_path / "nope.yaml")


def test_folder_is_not_a_spec(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match="is a folder"):
        load_spec(tmp_path)


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    path.write_bytes(b"schema_version: 1\nname: caf\xe9\n")
    with pytest.raises(SpecError, match=r"spec.yaml: line 2: not UTF-8 text \(byte 0xe9\)"):
        load_spec(path)


def test_large_file_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "spec.yaml"
    with path.open("wb") as file:
        file.truncate(10 * 1024 * 1024 + 1)
    with pytest.raises(SpecError, match="larger than the limit"):
        load_spec(path)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "the spec is empty"),
        ("# only a comment\n", "the spec is empty"),
        ("- 1\n- 2\n", "must be a mapping of keys, got \\[1, 2\\]"),
        ("just text\n", 'must be a mapping of keys, got "just text"'),
    ],
)
def test_document_must_be_a_mapping(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(SpecError, match=match):
        load_spec(_write(tmp_path, text))


def test_spec_error_is_a_value_error(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        load_spec(tmp_path / "nope.yaml")


@pytest.mark.parametrize("tagged", ["!!timestamp 2010-01-01 - [0]", "!!float abc", "!!int 1.5"])
def test_a_value_that_does_not_fit_its_tag_is_one_line(tmp_path: Path, tagged: str) -> None:
    """pyyaml's constructors raise AttributeError or ValueError on these (found by the fuzz
    suite); they are a one-line error with the position."""
    with pytest.raises(SpecError, match=r"^.*spec.yaml: line 2, column 7: the value does not fit"):
        load_spec(_write(tmp_path, f"schema_version: 1\nname: {tagged}\n"))
