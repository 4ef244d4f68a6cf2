"""Warnings on specs that validate but look like unit slips (issue 15): implausible proportions
and bare numbers, which are SI."""

from __future__ import annotations

import copy
from typing import Any

import pytest
from typer.testing import CliRunner

from preloadcli.cli import app
from preloadcli.spec import load_spec, spec_from_dict
from preloadcli.spec.plausibility import robot_lengths
from tests.conftest import ROOT, SPECS
from tests.spec.test_spec import EXAMPLE

runner = CliRunner()


def _warnings(change: dict[str, Any]) -> tuple[str, ...]:
    """The warnings of the example spec, without its stroke, with values set
    (``{"robot.leg_length": 70}``)."""
    data = copy.deepcopy(EXAMPLE)
    del data["robot"]["stroke"]
    for dotted, value in change.items():
        *parents, last = dotted.split(".")
        node = data
        for key in parents:
            node = node[key]
        node[last] = value
    return spec_from_dict(data, source="x.yaml").warnings


@pytest.mark.parametrize(
    "path", [*sorted(SPECS.glob("*.yaml")), ROOT / "preloadcli" / "templates" / "spec.yaml"]
)
def test_the_bundled_specs_are_plausible(path: Any) -> None:
    assert load_spec(path).warnings == ()


def test_a_leg_of_70_on_a_150_mm_base_is_a_unit_slip() -> None:
    """The issue's example: 70 m (a bare number) on a 150 mm base solved with exit 0."""
    warnings = _warnings({"robot.base_radius": "150 mm", "robot.leg_length": 70})
    assert warnings == (
        "x.yaml: robot.leg_length: 70 m is 467 times robot.base_radius (0.15 m), the largest "
        'other length of the robot; bare numbers are SI (metres): for millimetres write "70 mm"',
    )


def test_a_proportion_given_with_its_unit_warns_without_the_bare_number_hint() -> None:
    (warning,) = _warnings({"robot.leg_length": "70 m"})
    assert warning.startswith("x.yaml: robot.leg_length: 70 m is 700 times robot.base_radius")
    assert "bare numbers" not in warning


def test_a_tiny_robot_length_is_flagged_too() -> None:
    (warning,) = _warnings({"robot.platform_radius": "0.1 mm"})
    assert warning == (
        "x.yaml: robot.platform_radius: 0.0001 m is 1/500 of robot.leg_length (0.05 m), the "
        "smallest other length of the robot"
    )


def test_a_bare_robot_in_metres_is_flagged_field_by_field() -> None:
    warnings = _warnings(
        {"robot.base_radius": 100, "robot.platform_radius": 30, "robot.leg_length": 50}
    )
    assert [w.split(":")[1].strip() for w in warnings] == [
        "robot.base_radius",
        "robot.platform_radius",
        "robot.leg_length",
    ]
    assert all("m is implausibly large for this robot; bare numbers are SI" in w for w in warnings)


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        ({"task.path.circle": {"radius": 10}},
         "task.path.circle.radius: 10 m is 100 times the robot's largest length "
         "(robot.base_radius, 0.1 m): out of its reach; bare numbers are SI (metres)"),
        ({"task.path.circle": {"radius": "10 mm", "start_angle": 90}},
         "task.path.circle.start_angle: 90 rad is 14.3 turns; bare numbers are SI (radians): "
         'for degrees write "90 deg"'),
        ({"task": {"workspace": {"disk": {"radius": "10 mm"}, "resolution": 0.05}}},
         "task.workspace.resolution: 0.05 m is not smaller than the region (0.02 m across): "
         "its grid has at most four positions; bare numbers are SI (metres)"),
        ({"design": {"assembly_angles": [10, 0.5, 0.5]}},
         "design.assembly_angles[0]: 10 rad is 1.59 turns"),
        # issue 23, item 12: less than a turn, but a bare whole number or beyond half a turn
        ({"task.path.orientation": 5},
         'task.path.orientation: 5 rad is 286.5 deg; bare numbers are SI (radians): for '
         'degrees write "5 deg"'),
        ({"task.path.orientation": 1},
         "task.path.orientation: 1 rad is 57.3 deg; bare numbers are SI (radians)"),
        ({"task.path.circle": {"radius": "10 mm", "start_angle": 3.5}},
         "task.path.circle.start_angle: 3.5 rad is 200.5 deg"),
        ({"robot.stroke": [-80, 80]},
         "robot.stroke: 80 m is 800 times robot.base_radius (0.1 m), the largest other "
         "length of the robot; bare numbers are SI (metres): for millimetres give each value "
         "with its unit (mm)"),
    ],
)  # fmt: skip
def test_task_and_design_slips(change: dict[str, Any], expected: str) -> None:
    assert any(warning.startswith(f"x.yaml: {expected}") for warning in _warnings(change)), (
        _warnings(change)
    )


@pytest.mark.parametrize("value", [0, 0.5, -1.5708, "5 deg", "-170 deg"])
def test_plausible_angles_do_not_warn(value: Any) -> None:
    """A bare fraction of radians within half a turn (or zero), or any angle with its unit."""
    assert [w for w in _warnings({"task.path.orientation": value}) if "orientation" in w] == []


def test_robot_lengths_gathers_every_length_of_the_robot() -> None:
    spec = spec_from_dict(EXAMPLE).spec
    assert {length.field: length.value for length in robot_lengths(spec)} == pytest.approx(
        {
            "robot.base_radius": 0.1,
            "robot.platform_radius": 0.03,
            "robot.leg_length": 0.05,
            "robot.stroke": 0.08,
        }
    )


def test_the_command_line_prints_warnings_and_keeps_its_exit_code(tmp_path: Any) -> None:
    text = (SPECS / "wei-simaan-2010-path.yaml").read_text(encoding="utf-8")
    spec = tmp_path / "spec.yaml"
    spec.write_text(text.replace("orientation: 0 deg", "orientation: 30"), encoding="utf-8")
    result = runner.invoke(app, ["statics", str(spec)])
    assert result.stderr.splitlines()[0] == (
        f"warning: {spec}: task.path.orientation: 30 rad is 4.77 turns; bare numbers are SI "
        '(radians): for degrees write "30 deg"'
    )
    assert result.exit_code in (0, 2)  # a warning is not an error


def _legs_robot(name: str) -> dict[str, Any]:
    import yaml

    return yaml.safe_load((SPECS / name).read_text(encoding="utf-8"))


@pytest.mark.parametrize(
    ("name", "key", "value", "expected"),
    [
        ("3rrr.yaml", "proximal", 80,
         "robot.legs[1].proximal: 80 m is 533 times robot.legs[0].base (0.15 m)"),
        ("3rpr.yaml", "anchor", [0.01, 50],
         "robot.legs[1].anchor: 50 m is 192 times robot.legs[0].stroke (0.26 m)"),
        ("asymmetric-3prr.yaml", "direction", 125,
         "robot.legs[1].direction: 125 rad is 19.9 turns; bare numbers are SI (radians)"),
    ],
)  # fmt: skip
def test_robots_by_legs(name: str, key: str, value: Any, expected: str) -> None:
    """Every leg's points and links are lengths of the robot (robot_lengths), its slider
    direction an angle."""
    data = _legs_robot(name)
    assert spec_from_dict(data, source="x.yaml").warnings == ()
    data["robot"]["legs"][1][key] = value
    warnings = spec_from_dict(data, source="x.yaml").warnings
    assert any(warning.startswith(f"x.yaml: {expected}") for warning in warnings), warnings


def test_robot_lengths_of_a_robot_by_legs() -> None:
    spec = spec_from_dict(_legs_robot("3rrr.yaml")).spec
    fields = [length.field for length in robot_lengths(spec)]
    assert fields[:4] == [
        "robot.legs[0].base",
        "robot.legs[0].anchor",
        "robot.legs[0].proximal",
        "robot.legs[0].distal",
    ]
    assert len(fields) == 12
