"""Issue 22 item 8: a spec of the five-bar (2-RRR): its fields sized by the robot (a value per
leg, per spring at its location; a pose [x, y]; a force [fx, fy]) and what it refuses, while a
3-DOF spec's messages stay as they were (same text, same field)."""

from __future__ import annotations

from typing import Any

import pytest
import yaml

from preloadcli.errors import SpecError
from preloadcli.spec import Springs, spec_from_dict
from tests.conftest import SPECS


def _five_bar(**changes: Any) -> dict[str, Any]:
    data = yaml.safe_load((SPECS / "five-bar.yaml").read_text(encoding="utf-8"))
    for dotted, value in changes.items():
        *path, key = dotted.split("__")
        node = data
        for part in path:
            node = node.setdefault(part, {})
        node[key] = value
    return data


def _message(data: dict[str, Any]) -> str:
    with pytest.raises(SpecError) as caught:
        spec_from_dict(data, source="x.yaml")
    return str(caught.value)


def test_one_value_is_one_per_elbow_spring_and_per_motor() -> None:
    """One stiffness for both elbow springs, one actuator stiffness for both motors; the
    wrench's offset a zero force [fx, fy]."""
    spec = spec_from_dict(_five_bar()).spec
    assert spec.springs.stiffness == (0.5, 0.5)
    assert spec.actuators.stiffness == (50.0, 50.0)
    assert spec.wrench.offset == (0.0, 0.0) and spec.wrench.moment_bound is None


def test_a_distal_spring_is_one_spring() -> None:
    """``location: distal``: one spring between the distal links, its limits one value."""
    data = _five_bar(springs__location="distal", limits__max_spring_torque="2 N*m")
    spec = spec_from_dict(data).spec
    assert spec.springs.stiffness == (0.5,)
    assert spec.limits.max_spring_torque == (2.0,)
    data = _five_bar(springs__location="distal", springs__stiffness=["0.5 N*m/rad"] * 2)
    assert "springs.stiffness: must have exactly 1 items, got 2" in _message(data)


def test_per_spring_and_per_leg_lists_of_two() -> None:
    data = _five_bar(
        springs__stiffness=["0.4 N*m/rad", "0.6 N*m/rad"],
        actuators__stiffness=["40 N*m/rad", "60 N*m/rad"],
        design__preloads=["0.6 N*m", "0.7 N*m"],
        design__home_pose=["0 mm", "130 mm"],
    )
    spec = spec_from_dict(data).spec
    assert spec.springs.stiffness == (0.4, 0.6)
    assert spec.actuators.stiffness == pytest.approx((40.0, 60.0))
    assert spec.design is not None and spec.design.home_pose == pytest.approx((0.0, 0.13))
    data = _five_bar(actuators__stiffness=["50 N*m/rad"] * 3)
    assert "actuators.stiffness: must have exactly 2 items, got 3 (or give one value)" in (
        _message(data)
    )


def test_a_force_only_wrench_set() -> None:
    """force_bound alone bounds the force; a box, an ellipsoid, an offset and the cases are
    forces [fx, fy] [N]; a moment and a third entry are refused at their field."""
    spec = spec_from_dict(_five_bar()).spec
    assert spec.wrench.kind == "force_bound" and spec.wrench.force_bound == 2.0
    data = _five_bar(wrench={"box": ["1 N", "2 N"], "offset": ["0 N", "-1 N"]})
    data["wrench"]["cases"] = [["1 N", "0 N"]]
    spec = spec_from_dict(data).spec
    assert spec.wrench.box == (1.0, 2.0) and spec.wrench.cases == ((1.0, 0.0),)
    assert "wrench.moment_bound: a 2-RRR's end effector is a point" in _message(
        _five_bar(wrench__moment_bound="0.1 N*m")
    )
    data = _five_bar(wrench={"force_bound": "2 N", "cases": [["1 N", "0 N", "0 N*m"]]})
    assert "wrench.cases[0]: must have exactly 2 items, got 3" in _message(data)


def test_a_workspace_without_orientation() -> None:
    """A workspace's positions at no orientation; an orientation range is refused."""
    workspace = {"disk": {"center": ["0 mm", "130 mm"], "radius": "10 mm"}, "resolution": "2 mm"}
    spec = spec_from_dict(_five_bar(task={"workspace": workspace})).spec
    assert spec.task.workspace is not None
    ranged = dict(workspace, orientation={"min": "-5 deg", "max": "5 deg", "samples": 3})
    message = _message(_five_bar(task={"workspace": ranged}))
    assert "task.workspace.orientation: a 2-RRR's end effector is a point" in message


def test_three_dof_messages_are_unchanged() -> None:
    """The same 3-DOF specs say what they said before the five-bar: a force_bound without its
    moment_bound, two stiffnesses for three springs, a two-entry home pose."""
    data = yaml.safe_load((SPECS / "3rrr.yaml").read_text(encoding="utf-8"))
    del data["wrench"]["moment_bound"]
    assert _message(data) == (
        "x.yaml: wrench: wrench.force_bound and wrench.moment_bound go together"
    )
    data = yaml.safe_load((SPECS / "3rrr.yaml").read_text(encoding="utf-8"))
    data["springs"]["stiffness"] = [0.5, 0.5]
    assert _message(data) == (
        "x.yaml: springs.stiffness: must have exactly 3 items, got 2 (or give one value)"
    )
    data = yaml.safe_load((SPECS / "3rrr.yaml").read_text(encoding="utf-8"))
    data["task"]["home_pose"] = [0.0, 0.0]
    assert _message(data) == "x.yaml: task.home_pose: must have exactly 3 items, got 2"


def test_springs_on_their_own_are_three() -> None:
    """A section validated outside a spec (no robot) keeps the 3-DOF sizes."""
    assert Springs.model_validate({"stiffness": 0.5}).stiffness == (0.5, 0.5, 0.5)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"robot__platform": {"mass": "0.05 kg"}}, "robot: platform"),
        ({"actuators__moving_mass": "1e-5 kg*m^2"}, "actuators: moving_mass"),
        ({"gravity": ["0 m/s^2", "-9.81 m/s^2"]}, "gravity: the gravity"),
        (
            {"task__path__timing": {"profile": "constant", "duration": "1 s"}},
            "task: path.timing",
        ),
        ({"task__motion": {"max_speed": "0.1 m/s"}}, "task: motion"),
    ],
)
def test_dynamics_keys_are_refused_naming_them(changes: dict[str, Any], field: str) -> None:
    """Its dynamics are not modelled (the registry's ``dynamics``): every key that would load
    the motors by masses or motion is refused, naming it, instead of an internal error."""
    message = _message(_five_bar(**changes))
    assert f"x.yaml: {field}: a 2-RRR's dynamics" in message and "\n" not in message, message


def test_a_three_dof_robot_keeps_its_dynamics() -> None:
    spec = spec_from_dict(
        yaml.safe_load((SPECS / "wei-simaan-2010-dynamics.yaml").read_text(encoding="utf-8"))
    ).spec
    assert spec.robot.platform is not None and spec.task.path.timing is not None
