"""Warnings on specs that validate but look like unit slips: ``leg_length: 70`` is 70 m.

Bare numbers in a spec are SI (metres, radians), so a length meant in millimetres but written
without its unit is a thousand times too large, and still a valid spec. These checks compare
the spec's lengths with each other and flag what is implausible; they are warnings, not errors
(a spec may mean it):

- a length of the robot more than :data:`PROPORTION` times every other length of the robot, or
  less than every other one divided by it;
- a length of the task (a radius, a segment, the extent of waypoints or of a region, the home
  pose's distance from the origin) more than :data:`TASK_PROPORTION` times the robot's largest
  length: no pose of such a task can be reached;
- a workspace resolution not smaller than its region (the grid has a single position);
- a bare number of :data:`BARE_LENGTH` or more for a length; for an angle, a bare number beyond
  half a turn (pi), or a whole number of radians other than 0 (``orientation: 5`` is 286.5 deg:
  radians are rarely written as whole numbers, degrees often are).

Each warning on a value given as a bare number says that bare numbers are SI and how to write
the value with a unit. The robot's lengths are gathered by one function,
:func:`robot_lengths`, the place to extend when the robot gets new keys.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from preloadcli.core.architectures import ARCHITECTURES

from .models import Disk, Polygon, Rectangle, Spec, Workspace
from .text import dotted

__all__ = [
    "BARE_LENGTH",
    "PROPORTION",
    "TASK_PROPORTION",
    "Quantity",
    "plausibility_warnings",
    "robot_angles",
    "robot_lengths",
    "task_angles",
    "task_lengths",
]

PROPORTION = 100.0
"""A robot length this many times larger (or smaller) than every other one is implausible."""
TASK_PROPORTION = 10.0
"""A task length this many times the robot's largest length is implausible (and unreachable)."""
BARE_LENGTH = 10.0
"""A length of this many metres or more, written as a bare number, is implausible [m]."""

Keys = tuple[str | int, ...]


@dataclass(frozen=True)
class Quantity:
    """A length [m] or angle [rad] of a spec, and where the document gives it.

    Attributes
    ----------
    keys : tuple of str and int
        The location in the document (``("robot", "leg_length")``); for a length derived
        from several values (a segment's length), the section that holds them.
    value : float
        In SI.
    """

    keys: Keys
    value: float

    @property
    def field(self) -> str:
        """The dotted field name, ``robot.stroke`` or ``task.home_pose[2]``."""
        return dotted(self.keys)


def robot_lengths(spec: Spec) -> list[Quantity]:
    """Every length of the robot: the one place that knows the robot's length keys.

    Parameters
    ----------
    spec : Spec
        A validated spec.

    Returns
    -------
    list of Quantity
        A robot by its shorthand: its lengths (the paper's 3-PRR: base and platform radii, leg
        length) and the stroke's farther end.
        A robot by legs, for each leg (its architecture's ``leg_fields``): the distance of each
        of its points from its frame's origin (the base point's from the base origin, the
        anchor's from the platform's reference point), its lengths and its stroke's farther end
        [m]. Zero lengths (a point at the origin) are left out.
    """
    robot = spec.robot
    lengths: list[Quantity] = []
    strokes: list[tuple[Keys, Any]] = []
    shorthand = ARCHITECTURES[robot.architecture].shorthand
    if shorthand is not None and robot.legs is None:
        lengths += [
            Quantity(("robot", field.name), float(getattr(robot, field.name)))
            for field in shorthand.fields
            if field.dimension == "length"
        ]
        strokes += [
            (("robot", field.name), getattr(robot, field.name))
            for field in shorthand.fields
            if field.dimension.endswith("_range")
        ]
    else:
        fields = ARCHITECTURES[robot.architecture].leg_fields
        for index, leg in enumerate(robot.legs or ()):
            here: Keys = ("robot", "legs", index)
            for field in fields:
                value = getattr(leg, field.name)
                if field.dimension == "point":
                    lengths.append(Quantity((*here, field.name), math.hypot(*value)))
                elif field.dimension == "length":
                    lengths.append(Quantity((*here, field.name), float(value)))
                elif field.dimension.endswith("_range"):
                    strokes.append(((*here, field.name), value))
    for keys, stroke in strokes:
        if stroke is not None:
            lengths.append(Quantity(keys, max(abs(stroke[0]), abs(stroke[1]))))
    return [length for length in lengths if length.value > 0]


def robot_angles(spec: Spec) -> list[Quantity]:
    """The angles of the robot's legs (a 3-PRR's slider directions) [rad]."""
    robot = spec.robot
    if robot.legs is None:  # a shorthand: its angles are the architecture's own
        return []
    fields = ARCHITECTURES[robot.architecture].leg_fields
    return [
        Quantity(("robot", "legs", index, field.name), float(getattr(leg, field.name)))
        for index, leg in enumerate(robot.legs)
        for field in fields
        if field.dimension == "angle"
    ]


def _extent(points: Any) -> float:
    """The diagonal of the bounding box of ``(x, y)`` points [m]."""
    xs = [float(p[0]) for p in points]
    ys = [float(p[1]) for p in points]
    return math.hypot(max(xs) - min(xs), max(ys) - min(ys))


def _region_lengths(workspace: Workspace) -> list[Quantity]:
    region = workspace.region
    here: Keys = ("task", "workspace")
    if isinstance(region, Disk):
        return [
            Quantity((*here, "disk", "radius"), region.radius),
            Quantity((*here, "disk", "center"), math.hypot(*region.center)),
        ]
    if isinstance(region, Rectangle):
        return [Quantity((*here, "rectangle"), _extent((region.min, region.max)))]
    assert isinstance(region, Polygon)
    return [Quantity((*here, "polygon", "vertices"), _extent(region.vertices))]


def task_lengths(spec: Spec) -> list[Quantity]:
    """The sizes of the task: radii, a segment's length, the extent of waypoints or a region, a
    centre's and the home pose's distance from the origin [m] (a CSV path is not read here)."""
    task = spec.task
    lengths: list[Quantity] = []
    if task.workspace is not None:
        lengths += _region_lengths(task.workspace)
    elif task.path is not None:
        path = task.path
        here: Keys = ("task", "path")
        if path.circle is not None:
            lengths.append(Quantity((*here, "circle", "radius"), path.circle.radius))
            lengths.append(Quantity((*here, "circle", "center"), math.hypot(*path.circle.center)))
        if path.segment is not None:
            lengths.append(
                Quantity((*here, "segment"), _extent((path.segment.start, path.segment.end)))
            )
        if path.polyline is not None:
            lengths.append(
                Quantity((*here, "polyline", "waypoints"), _extent(path.polyline.waypoints))
            )
        if path.spiral is not None:
            lengths.append(Quantity((*here, "spiral", "radius"), path.spiral.radius))
            lengths.append(Quantity((*here, "spiral", "center"), math.hypot(*path.spiral.center)))
    if task.home_pose is not None:
        lengths.append(Quantity(("task", "home_pose"), math.hypot(*task.home_pose[:2])))
    return [length for length in lengths if length.value > 0]


def task_angles(spec: Spec) -> list[Quantity]:
    """The angles of the task and the design, each where the document gives it [rad]."""
    task = spec.task
    angles: list[Quantity] = []
    if task.path is not None:
        path = task.path
        angles.append(Quantity(("task", "path", "orientation"), path.orientation))
        for kind in ("circle", "spiral"):
            shape = getattr(path, kind)
            if shape is not None:
                angles.append(Quantity(("task", "path", kind, "start_angle"), shape.start_angle))
    if task.workspace is not None:
        orientation = task.workspace.orientation
        here: Keys = ("task", "workspace", "orientation")
        if isinstance(orientation, float):
            angles.append(Quantity(here, orientation))
        else:
            angles += [
                Quantity((*here, "min"), orientation.min),
                Quantity((*here, "max"), orientation.max),
            ]
    if task.home_pose is not None and len(task.home_pose) > 2:  # [x, y]: no orientation
        angles.append(Quantity(("task", "home_pose", 2), task.home_pose[2]))
    design = spec.design
    if design is not None:
        if design.assembly_angles is not None:
            angles += [
                Quantity(("design", "assembly_angles", i), angle)
                for i, angle in enumerate(design.assembly_angles)
            ]
        if design.home_pose is not None and len(design.home_pose) > 2:
            angles.append(Quantity(("design", "home_pose", 2), design.home_pose[2]))
    return angles


def _given(data: Any, keys: Keys) -> Any:
    """What the document gives at ``keys`` (None if it does not: a default)."""
    node = data
    for key in keys:
        if isinstance(node, Mapping) and key in node:
            node = node[key]
        elif isinstance(node, list | tuple) and isinstance(key, int) and 0 <= key < len(node):
            node = node[key]
        else:
            return None
    return node


def _bare(node: Any) -> bool:
    """Whether a value, or any value inside it, is a number without a unit."""
    if isinstance(node, bool):
        return False
    if isinstance(node, int | float):
        return True
    if isinstance(node, Mapping):
        return any(_bare(value) for value in node.values())
    if isinstance(node, list | tuple):
        return any(_bare(value) for value in node)
    return False


_SI = {"length": ("metres", "millimetres", "mm"), "angle": ("radians", "degrees", "deg")}


def _si_hint(node: Any, dimension: str) -> str:
    """``; bare numbers are SI (metres): for millimetres write "70 mm"`` if ``node`` is a bare
    number (or holds one), else nothing."""
    if not _bare(node):
        return ""
    si, other, unit = _SI[dimension]
    if isinstance(node, int | float):
        return f'; bare numbers are SI ({si}): for {other} write "{node:g} {unit}"'
    return f"; bare numbers are SI ({si}): for {other} give each value with its unit ({unit})"


def _length_warnings(spec: Spec, data: Any) -> dict[Keys, str]:
    found: dict[Keys, str] = {}
    robot = robot_lengths(spec)
    for length in robot:
        others = [other for other in robot if other is not length]
        if not others:
            continue
        largest = max(others, key=lambda other: other.value)
        smallest = min(others, key=lambda other: other.value)
        if length.value > PROPORTION * largest.value:
            ratio = f"{length.value / largest.value:.3g} times"
            found[length.keys] = (
                f"{length.value:.3g} m is {ratio} {largest.field} ({largest.value:.3g} m), the "
                "largest other length of the robot"
            )
        elif length.value * PROPORTION < smallest.value:
            ratio = f"1/{smallest.value / length.value:.3g} of"
            found[length.keys] = (
                f"{length.value:.3g} m is {ratio} {smallest.field} ({smallest.value:.3g} m), "
                "the smallest other length of the robot"
            )
    size = max(robot, key=lambda length: length.value)
    for length in task_lengths(spec):
        if length.value > TASK_PROPORTION * size.value:
            found.setdefault(
                length.keys,
                f"{length.value:.3g} m is {length.value / size.value:.3g} times the robot's "
                f"largest length ({size.field}, {size.value:.3g} m): out of its reach",
            )
    workspace = spec.task.workspace
    if workspace is not None:
        across = _across(workspace)
        if workspace.resolution >= across:
            found[("task", "workspace", "resolution")] = (
                f"{workspace.resolution:.3g} m is not smaller than the region "
                f"({across:.3g} m across): its grid has at most four positions"
            )
    for length in robot + task_lengths(spec):
        given = _given(data, length.keys)
        if (
            length.keys not in found
            and isinstance(given, int | float)
            and not isinstance(given, bool)
            and abs(given) >= BARE_LENGTH
        ):
            found[length.keys] = f"{given:g} m is implausibly large for this robot"
    return found


def _across(workspace: Workspace) -> float:
    """The larger side of the region's bounding box [m]."""
    region = workspace.region
    if isinstance(region, Disk):
        return 2.0 * region.radius
    points = [region.min, region.max] if isinstance(region, Rectangle) else region.vertices
    return max(max(p[axis] for p in points) - min(p[axis] for p in points) for axis in range(2))


def plausibility_warnings(spec: Spec, data: Any, source: str) -> tuple[str, ...]:
    """Warnings on implausible proportions and bare numbers, one line each.

    Parameters
    ----------
    spec : Spec
        The validated spec.
    data : mapping
        The document as given (to tell bare numbers from quantities with a unit).
    source : str
        The spec's name, which starts each line.

    Returns
    -------
    tuple of str
        ``source: field: message``, in the order of the checks; empty for a plausible spec.
    """
    lines = []
    for keys, message in _length_warnings(spec, data).items():
        hint = _si_hint(_given(data, keys), "length")
        lines.append(f"{source}: {dotted(keys)}: {message}{hint}")
    for angle in robot_angles(spec) + task_angles(spec):
        given = _given(data, angle.keys)
        if not _bare(given):
            continue
        whole = isinstance(given, int | float) and given != 0 and float(given).is_integer()
        if abs(angle.value) > 2 * math.pi:
            turns = abs(angle.value) / (2 * math.pi)
            size = f"{turns:.3g} turns"
        elif abs(angle.value) > math.pi or whole:
            size = f"{math.degrees(angle.value):.4g} deg"
        else:
            continue
        lines.append(
            f"{source}: {angle.field}: {angle.value:g} rad is {size}{_si_hint(given, 'angle')}"
        )
    return tuple(lines)
