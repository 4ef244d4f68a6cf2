"""Shared fixtures: the paper's robot and random reachable robots (every architecture) and poses."""

from __future__ import annotations

import os
import signal
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import typer.testing

from preloadcli.core.architecture import Robot
from preloadcli.core.architectures import (
    ARCHITECTURES,
    FIVE_BAR,
    PRR,
    RPR,
    RRR,
    PrrLeg,
    RprLeg,
    RrrLeg,
)
from preloadcli.core.architectures.prr import symmetric_robot
from preloadcli.core.robot import Kinematics, kinematics
from tests.architectures import five_bar as five_bar_fixtures

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"

#: Text tables are rendered at the CLI's width off a terminal (``cli.render._columns``: $COLUMNS,
#: else 120). Pinned, so that a report's wrapping does not depend on the runner: in
#: pytest-xdist's workers (no terminal) $COLUMNS was 80 on this machine.
os.environ["COLUMNS"] = "120"


def _ctrl_c_as_a_terminal_sends_it() -> None:
    """SIGINT handled (KeyboardInterrupt) and not blocked in this process, and at its default
    in the processes the tests start, whatever the runner left it as.

    A background job of a non-interactive shell (``pytest ... &``, as scripts and agents run a
    long suite) starts with SIGINT ignored, and an ignored signal stays ignored across fork and
    exec; so does a blocked one. Python then installs no KeyboardInterrupt handler, here or in
    a ``preload`` child, and every Ctrl-C test saw its SIGINT discarded: a spec read from
    standard input ran on to the end of its input ("the spec is empty", exit 2, not 130), a
    large CSV was read and certified (exit 0). A handler, unlike SIG_IGN, is reset to the
    default at exec, where Python installs its own."""
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if hasattr(signal, "pthread_sigmask"):  # not on Windows
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


_ctrl_c_as_a_terminal_sends_it()


def _command_once(build: Any) -> Any:
    """Typer's ``CliRunner.invoke`` builds the Click command of the app again at every call (25
    ms under load, most of an in-process ``--version``; the suite invokes the CLI thousands of
    times). Built once per app and process instead, as the ``preload`` entry point builds it."""
    built: dict[int, tuple[Any, Any]] = {}

    def command(app: Any) -> Any:
        known = built.get(id(app))
        if known is None or known[0] is not app:
            known = built[id(app)] = (app, build(app))
        return known[1]

    return command


typer.testing._get_command = _command_once(typer.testing._get_command)

#: Sec. 6.2 of the paper: base radius 100 mm, platform radius 30 mm, leg 50 mm.
PAPER_ROBOT = symmetric_robot(base_radius=0.1, platform_radius=0.03, leg_length=0.05)


def circle_poses(radius: float, samples: int = 360) -> np.ndarray:
    """The paper's circle: centred at the origin, from (radius, 0), counter-clockwise [m]."""
    angles = 2 * np.pi * np.arange(samples) / samples
    return np.stack([radius * np.cos(angles), radius * np.sin(angles), 0 * angles], axis=-1)


@dataclass(frozen=True)
class RandomPrr:
    """A random symmetric 3-PRR: its shorthand dimensions and its model."""

    base_radius: float
    platform_radius: float
    leg_length: float
    working_mode: tuple[int, int, int]
    robot: Robot


def random_robot_and_poses(rng: np.random.Generator, count: int) -> tuple[RandomPrr, np.ndarray]:
    """A random symmetric 3-PRR (random working modes) and ``count`` poses every leg reaches."""
    while True:
        base = rng.uniform(0.08, 0.3)
        platform = rng.uniform(0.1, 0.4) * base
        gap = base / 2 - platform  # platform joint to slider line at the centre pose
        leg = gap * rng.uniform(1.3, 3.0)
        modes = tuple(int(s) for s in rng.choice([-1, 1], size=3))
        robot = symmetric_robot(base, platform, leg, modes)  # type: ignore[arg-type]
        spread = 0.3 * gap
        poses = np.column_stack(
            [
                rng.uniform(-spread, spread, 4 * count),
                rng.uniform(-spread, spread, 4 * count),
                rng.uniform(-0.3, 0.3, 4 * count),
            ]
        )
        ok = np.all(kinematics(robot, poses).reach > 0.05 * leg**2, axis=-1)
        if np.count_nonzero(ok) >= count:
            return RandomPrr(base, platform, leg, modes, robot), poses[ok][:count]  # type: ignore[arg-type]


def _random_anchors(rng: np.random.Generator, radius: float) -> np.ndarray:
    """Three platform joints roughly 120 deg apart at a random radius, ``(3, 2)``."""
    angles = np.deg2rad(90.0 + 120.0 * np.arange(3)) + rng.uniform(-0.3, 0.3, 3)
    radii = radius * rng.uniform(0.7, 1.3, 3)
    return np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=-1)


#: The random robots of the architectures with a fixture module (tests/architectures).
RANDOM_ROBOTS = {"2-RRR": five_bar_fixtures.random_robot}

#: Every architecture of the core (the specs' and the five-bar, which specs do not take yet).
CORE_ARCHITECTURES = {**ARCHITECTURES, FIVE_BAR.name: FIVE_BAR}

#: Every architecture and spring location, as ``(name, location)``.
SPRING_PLACES = [
    (name, location)
    for name, architecture in CORE_ARCHITECTURES.items()
    for location in architecture.spring_locations
]


def random_general_robot(
    rng: np.random.Generator, architecture: str, count: int, location: str = "platform"
) -> tuple[Robot, np.ndarray]:
    """A random asymmetric robot of any architecture (random working modes, spring location
    given) and ``count`` poses near its centre where every leg reaches with margin and ``J`` is
    well conditioned (an architecture with a fixture module of its own in tests/architectures
    draws from it)."""
    if architecture in RANDOM_ROBOTS:
        return RANDOM_ROBOTS[architecture](rng, count, location)
    while True:
        size = rng.uniform(0.08, 0.3)
        anchors = _random_anchors(rng, 0.3 * size)
        angles = np.deg2rad(90.0 + 120.0 * np.arange(3)) + rng.uniform(-0.4, 0.4, 3)
        bases = (
            size
            * rng.uniform(0.8, 1.2, (3, 1))
            * np.stack([np.cos(angles), np.sin(angles)], axis=-1)
        )
        legs: list[object] = []
        for i in range(3):
            (bx, by), (ax, ay) = bases[i], anchors[i]
            distance = float(np.hypot(bx - ax, by - ay))  # base to joint at the centre pose
            mode = int(rng.choice([-1, 1]))
            if architecture == "3-PRR":
                # slider roughly tangential, leg a bit longer than the gap
                direction = float(angles[i] + np.pi / 2 + rng.uniform(-0.4, 0.4))
                u = np.array([np.cos(direction), np.sin(direction)])
                normal = abs(float(u[0] * (ay - by) - u[1] * (ax - bx)))
                length = normal * rng.uniform(1.2, 2.5)
                legs.append(PrrLeg(bx, by, ax, ay, direction, length, mode))
            elif architecture == "3-RRR":
                proximal = distance * rng.uniform(0.5, 0.8)
                distal = distance * rng.uniform(0.5, 0.8)
                legs.append(RrrLeg(bx, by, ax, ay, proximal, distal, mode))
            else:
                legs.append(RprLeg(bx, by, ax, ay))
        arch = {"3-PRR": PRR, "3-RRR": RRR, "3-RPR": RPR}[architecture]
        robot = Robot(arch, tuple(legs), location)  # type: ignore[arg-type]
        spread = 0.1 * size
        poses = np.column_stack(
            [
                rng.uniform(-spread, spread, 8 * count),
                rng.uniform(-spread, spread, 8 * count),
                rng.uniform(-0.2, 0.2, 8 * count),
            ]
        )
        kin = kinematics(robot, poses)
        scale = np.max(np.abs(kin.reach), axis=0, keepdims=True)
        ok = np.all(kin.reach > 0.05 * scale, axis=-1) & np.all(np.isfinite(kin.j), axis=(-1, -2))
        cond = np.linalg.cond(np.where(ok[:, None, None], kin.j, np.eye(3)))
        ok &= cond < 1e3 / size
        if np.count_nonzero(ok) >= count:
            return robot, poses[ok][:count]


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20101)


def random_spec_base(rng: np.random.Generator) -> tuple[dict[str, object], np.ndarray, float]:
    """The robot, springs and actuators of a random spec (SI numbers), a reachable pose of it,
    and the gap ``base_radius / 2 - platform_radius`` that sizes a task around that pose."""
    geometry, poses = random_robot_and_poses(rng, 1)
    gap = geometry.base_radius / 2 - geometry.platform_radius
    base: dict[str, object] = {
        "schema_version": 1,
        "robot": {
            "base_radius": geometry.base_radius,
            "platform_radius": geometry.platform_radius,
            "leg_length": geometry.leg_length,
            "working_mode": list(geometry.working_mode),
        },
        "springs": {"stiffness": rng.uniform(0.2, 3.0, 3).tolist()},
        "actuators": {"epsilon": float(rng.uniform(0, 2))},
    }
    return base, poses[0], gap


def spring_joints(kin: Kinematics) -> np.ndarray:
    """``J_psi_q = J_psi J^-1`` (Eq. 9) of a kinematics evaluation, ``(N, 3, 3)``."""
    return kin.j_psi @ np.linalg.inv(kin.j)


@pytest.fixture(scope="session")
def report_validators() -> dict[str, Any]:
    """A JSON Schema validator per report kind, from the checked-in ``specs/report-*.json``.
    Each schema's own validity (``check_schema``, 5 s of every session when done here) is
    tested once, by ``test_checked_in_report_schema_is_up_to_date``."""
    import json

    import jsonschema

    validators = {}
    for path in SPECS.glob("report-*.schema.json"):
        schema = json.loads(path.read_text(encoding="utf-8"))
        cls = jsonschema.validators.validator_for(schema, default=jsonschema.Draft202012Validator)
        cls = jsonschema.validators.extend(cls, {"items": _items_of_types(cls)})
        validators[path.name.removeprefix("report-").removesuffix(".schema.json")] = cls(schema)
    return validators


def _item_types(schema: Any) -> tuple[str, ...] | None:
    """The types an array's item may have where its schema states nothing but types
    (``{"type": T}`` or an ``anyOf`` of those, descriptions aside); else None."""
    if not isinstance(schema, dict):
        return None
    if set(schema) <= {"type", "description"} and isinstance(schema.get("type"), str):
        return (schema["type"],)
    if set(schema) <= {"anyOf", "description"} and isinstance(schema.get("anyOf"), list):
        parts = [_item_types(part) for part in schema["anyOf"]]
        if parts and all(part is not None for part in parts):
            return tuple(kind for part in parts if part is not None for kind in part)
    return None


def _items_of_types(cls: Any) -> Any:
    """The ``items`` keyword of ``cls`` with a short way for the reports' long arrays of numbers:
    where the item schema states only types and no ``prefixItems`` precede, every item of one
    of those types (``cls``'s own type checker) is valid, as ``descend`` into each would find;
    otherwise, or if an item is of another type, ``cls``'s own keyword runs and gives its errors.
    jsonschema's ``descend`` per item took 5.6 s of a stiffness report (10^4 numbers)."""
    items = cls.VALIDATORS["items"]

    def items_of_types(validator: Any, schema_items: Any, instance: Any, schema: Any) -> Any:
        types = None if "prefixItems" in schema else _item_types(schema_items)
        if (
            types is not None
            and validator.is_type(instance, "array")
            and all(any(validator.is_type(item, kind) for kind in types) for item in instance)
        ):
            return
        yield from items(validator, schema_items, instance, schema)

    return items_of_types


@pytest.fixture(autouse=True)
def _every_json_report_validates(
    monkeypatch: pytest.MonkeyPatch, report_validators: dict[str, Any]
) -> None:
    """Every JSON report a test makes (``to_json``, which the command line writes with)
    validates against its checked-in schema."""
    import json

    from preloadcli.reports import output

    render = output.to_json

    def validated(report: Any) -> str:
        text = render(report)
        document = json.loads(text)
        report_validators[document["command"]].validate(document)
        return text

    monkeypatch.setattr(output, "to_json", validated)
