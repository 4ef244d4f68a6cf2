"""The task: a path (circle, segment, polyline, spiral, timed) or a workspace (disk, rectangle,
polygon, times orientations), and its motion bounds."""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    BeforeValidator,
    Discriminator,
    Field,
    StrictInt,
    Tag,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from preloadcli.core.polygon import even_odd_area

from .fields import (
    MAX_COUNT,
    OMITTED_WHEN_NONE,
    Direction,
    Number,
    Point,
    Pose,
    SpecModel,
    current_shape,
    exactly_one,
)
from .robots import ROBOT_FORMS
from .units import (
    Angle,
    PositiveLength,
    quantity_json_schema,
    quantity_validator,
)


class Circle(SpecModel):
    """A full circle, traversed once from ``start_angle``."""

    center: Point = (0.0, 0.0)
    """Centre [m]."""
    radius: PositiveLength
    """Radius [m]."""
    start_angle: Angle = 0.0
    """Polar angle of the first pose about the centre, from the base x axis [rad]."""
    direction: Direction = "ccw"
    """Counter-clockwise (ccw) or clockwise (cw)."""


class Segment(SpecModel):
    """A straight segment from ``start`` to ``end``, both included."""

    start: Point
    """First point [m]."""
    end: Point
    """Last point [m]."""

    @model_validator(mode="after")
    def _distinct(self) -> Segment:
        if self.start == self.end:
            raise ValueError("start and end must differ")
        return self


def _consecutive_distinct(points: tuple[tuple[float, float], ...]) -> None:
    for i in range(len(points) - 1):
        if points[i] == points[i + 1]:
            raise ValueError(f"consecutive points [{i}] and [{i + 1}] coincide")


class Polyline(SpecModel):
    """Straight segments through waypoints, sampled evenly by arc length."""

    waypoints: Annotated[tuple[Point, ...], Field(min_length=2)]
    """At least two points [m]; consecutive points distinct; each is a sample of the path."""
    closed: bool = False
    """Whether the path returns from the last waypoint to the first."""

    @field_validator("waypoints")
    @classmethod
    def _distinct(cls, value: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
        _consecutive_distinct(value)
        return value

    @model_validator(mode="after")
    def _not_repeated(self) -> Polyline:
        if self.closed and self.waypoints[0] == self.waypoints[-1]:
            raise ValueError(
                "a closed polyline must not repeat its first waypoint at the end "
                "(closed: true joins the last waypoint to the first)"
            )
        return self


class Spiral(SpecModel):
    """An Archimedean spiral from the edge to the centre (Sec. 7.2.2 of the paper)."""

    center: Point = (0.0, 0.0)
    """Centre, where the spiral ends [m]."""
    radius: PositiveLength
    """Outer radius, where the spiral starts [m]."""
    turns: Annotated[Number, Field(gt=0)]
    """Number of turns from the edge to the centre."""
    start_angle: Angle = 0.0
    """Polar angle of the first (outermost) pose [rad]."""
    direction: Direction = "ccw"
    """Counter-clockwise (ccw) or clockwise (cw)."""


class Timing(SpecModel):
    """A time law along the path (docs/dynamics.md): rest to rest (``trapezoidal``,
    ``s_curve``) or at one speed (``constant``), given its duration or its speed."""

    profile: Literal["trapezoidal", "s_curve", "constant"] = "trapezoidal"
    """``trapezoidal`` (acceleration limited), ``s_curve`` (acceleration and jerk limited) or
    ``constant`` (one speed throughout: a periodic motion round a closed path)."""
    duration: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("time", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("time", minimum=0.0)),
        ]
        | None
    ) = None
    """The time to travel the path [s]; or give speed."""
    speed: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("speed", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("speed", minimum=0.0)),
        ]
        | None
    ) = None
    """The cruise speed of the platform's reference point [m/s]; or give duration."""
    acceleration: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("acceleration", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("acceleration", minimum=0.0)),
        ]
        | None
    ) = None
    """The acceleration limit along the path [m/s^2] (trapezoidal, s_curve)."""
    jerk: (
        Annotated[
            float,
            BeforeValidator(quantity_validator("jerk", minimum=0.0)),
            WithJsonSchema(quantity_json_schema("jerk", minimum=0.0)),
        ]
        | None
    ) = None
    """The jerk limit along the path [m/s^3] (s_curve)."""

    @model_validator(mode="after")
    def _complete(self) -> Timing:
        if (self.duration is None) == (self.speed is None):
            raise ValueError("give exactly one of task.path.timing.duration or speed")
        needs = {
            "trapezoidal": ("acceleration",),
            "s_curve": ("acceleration", "jerk"),
            "constant": (),
        }[self.profile]
        for name in ("acceleration", "jerk"):
            given = getattr(self, name) is not None
            if name in needs and not given:
                raise ValueError(f"task.path.timing.{name} is needed by profile {self.profile}")
            if name not in needs and given:
                raise ValueError(
                    f"task.path.timing.{name} does not apply to profile {self.profile}"
                )
        return self


def no_orientation(value: Any) -> Any:
    """An orientation as given, refused for a robot without one (the spec's :data:`SHAPE`):
    one other than 0 (as a spec the reports serialise states it)."""
    shape = current_shape()
    if not shape.oriented and (not isinstance(value, float | int) or value != 0.0):
        raise ValueError(
            f"a {shape.name}'s end effector is a point: it has no orientation (leave "
            "orientation out)"
        )
    return value


class Path(SpecModel):
    """A path of the platform centre at a constant orientation: exactly one kind of path."""

    circle: Circle | None = None
    segment: Segment | None = None
    polyline: Polyline | None = None
    spiral: Spiral | None = None
    csv: str | None = None
    """A CSV file of poses, relative to the spec file's folder (the current folder for a spec on
    standard input), with a header such as ``x [mm], y [mm], theta [deg]``, and optionally a
    ``t [s]`` column: the instant of each pose, increasing (a timed path, followed as the cubic
    spline through the rows in time; docs/dynamics.md). It must be inside that folder, once
    symbolic links and ``..`` are resolved, unless allow_outside is true."""
    allow_outside: bool = False
    """With csv: allow a file outside the spec's folder. Off by default, so that a spec from
    elsewhere cannot make preloadcli read (and quote) any file on the machine."""
    orientation: Angle = 0.0
    """Platform orientation along the path [rad] (not used with csv)."""
    samples: Annotated[StrictInt, Field(ge=2, le=MAX_COUNT)] = 360
    """Number of poses along the path (not with csv: its rows are the samples)."""
    timing: Timing | None = OMITTED_WHEN_NONE
    """Optional time law along the path (a circle or a segment): the motion's inertial loads
    are then part of the check (docs/dynamics.md)."""

    _KINDS: ClassVar[tuple[str, ...]] = ("circle", "segment", "polyline", "spiral", "csv")

    @field_validator("orientation")
    @classmethod
    def _no_orientation(cls, value: float) -> float:
        return no_orientation(value)

    @model_validator(mode="after")
    def _one_kind(self) -> Path:
        kind = exactly_one(self, self._KINDS, "task.path.")
        if kind == "csv":
            given = {"samples", "orientation"} & self.model_fields_set
            if given:
                raise ValueError(
                    f"{' and '.join(sorted(given))} must not be given with csv "
                    "(the file's rows are the poses)"
                )
        elif self.allow_outside:
            raise ValueError("allow_outside applies to a csv path only")
        if self.timing is not None and kind not in ("circle", "segment"):
            raise ValueError(
                f"task.path.timing applies to a circle or a segment, not a {kind} path"
                + (" (a csv path is timed by a t column)" if kind == "csv" else "")
            )
        return self

    @property
    def kind(self) -> str:
        """Which kind of path is given: circle, segment, polyline, spiral or csv."""
        return exactly_one(self, self._KINDS, "task.path.")


class Disk(SpecModel):
    """A disk of positions."""

    center: Point = (0.0, 0.0)
    """Centre [m]."""
    radius: PositiveLength
    """Radius [m]."""


class Rectangle(SpecModel):
    """An axis-aligned rectangle of positions."""

    min: Point
    """Lower-left corner [m]."""
    max: Point
    """Upper-right corner [m]."""

    @model_validator(mode="after")
    def _ordered(self) -> Rectangle:
        for axis, name in enumerate("xy"):
            if not self.min[axis] < self.max[axis]:
                raise ValueError(
                    f"min must be < max on each axis, got {name}: "
                    f"{self.min[axis]:g} m >= {self.max[axis]:g} m"
                )
        return self


def polygon_signed_area(vertices: tuple[tuple[float, float], ...]) -> float:
    """Signed area of a polygon by the shoelace formula [m^2], > 0 counter-clockwise."""
    area = 0.0
    n = len(vertices)
    for i in range(n):
        x0, y0 = vertices[i]
        x1, y1 = vertices[(i + 1) % n]
        area += x0 * y1 - x1 * y0
    return 0.5 * area


def polygon_area(vertices: tuple[tuple[float, float], ...]) -> float:
    """Area of a polygon's even-odd region [m^2]: its shoelace area's magnitude when it is
    simple, and each lobe counted once when it is self-intersecting (a bow-tie's two)."""
    return even_odd_area(vertices)


class Polygon(SpecModel):
    """A simple polygon of positions (self-intersecting ones are read by the even-odd rule)."""

    vertices: Annotated[tuple[Point, ...], Field(min_length=3)]
    """At least three vertices [m], in order along the boundary, not repeating the first."""

    @field_validator("vertices")
    @classmethod
    def _non_degenerate(
        cls, value: tuple[tuple[float, float], ...]
    ) -> tuple[tuple[float, float], ...]:
        _consecutive_distinct(value)
        if value[0] == value[-1]:
            raise ValueError("the last vertex must not repeat the first (the polygon is closed)")
        xs = [p[0] for p in value]
        ys = [p[1] for p in value]
        scale = (max(xs) - min(xs)) ** 2 + (max(ys) - min(ys)) ** 2
        if not polygon_area(value) > 1e-12 * scale:
            raise ValueError("the polygon has zero area (are the vertices collinear?)")
        return value


class OrientationRange(SpecModel):
    """Evenly spaced platform orientations, both ends included."""

    min: Angle
    """Smallest orientation [rad]."""
    max: Angle
    """Largest orientation [rad]."""
    samples: Annotated[StrictInt, Field(ge=1, le=MAX_COUNT)]
    """Number of orientations; 1 exactly when min == max."""

    @model_validator(mode="after")
    def _ordered(self) -> OrientationRange:
        if not self.min <= self.max:
            raise ValueError(f"min must be <= max, got {self.min:g} rad > {self.max:g} rad")
        if (self.samples == 1) != (self.min == self.max):
            raise ValueError("samples must be 1 exactly when min == max")
        return self


def _orientation_kind(value: Any) -> str:
    return "range" if isinstance(value, dict | OrientationRange) else "angle"


TAGGED_UNIONS: dict[str, frozenset[str]] = {
    "robot": frozenset(ROBOT_FORMS),
    "orientation": frozenset({"angle", "range"}),
}
"""Fields whose type is a tagged union, and the union's Tag names: pydantic names the tag after
the field in an error's location (``orientation.range.max``), though the document has no such
key. A new tagged union adds its field and tags here."""


OrientationSpec = Annotated[
    Annotated[Angle, Tag("angle")] | Annotated[OrientationRange, Tag("range")],
    Discriminator(_orientation_kind),
]
"""One orientation [rad], or a range of them."""


class Workspace(SpecModel):
    """A region of positions, sampled on a square grid, times one or more orientations."""

    disk: Disk | None = None
    rectangle: Rectangle | None = None
    polygon: Polygon | None = None
    resolution: PositiveLength
    """Grid spacing [m]."""
    orientation: OrientationSpec = 0.0
    """Platform orientation [rad], or {min, max, samples}."""
    boundary_samples: Annotated[StrictInt, Field(ge=2, le=MAX_COUNT)] = 360
    """Number of poses along the region's boundary (for plots and boundary scans)."""

    _KINDS: ClassVar[tuple[str, ...]] = ("disk", "rectangle", "polygon")

    @field_validator("orientation")
    @classmethod
    def _no_orientation(cls, value: Any) -> Any:
        return no_orientation(value)

    @model_validator(mode="after")
    def _one_kind(self) -> Workspace:
        exactly_one(self, self._KINDS, "task.workspace.")
        return self

    @property
    def region(self) -> Disk | Rectangle | Polygon:
        """The region that is given."""
        region = getattr(self, exactly_one(self, self._KINDS, "task.workspace."))
        assert isinstance(region, Disk | Rectangle | Polygon)
        return region


def _motion_bound(dimension: str) -> Any:
    return Annotated[
        float,
        BeforeValidator(quantity_validator(dimension, minimum=0.0, exclusive=False)),
        WithJsonSchema(quantity_json_schema(dimension, minimum=0.0, exclusive=False)),
    ]


class Motion(SpecModel):
    """Bounds on the platform's motion anywhere in the task (docs/dynamics.md)."""

    max_speed: _motion_bound("speed") = 0.0  # type: ignore[valid-type]
    """Bound on the speed of the platform's reference point [m/s]."""
    max_acceleration: _motion_bound("acceleration") = 0.0  # type: ignore[valid-type]
    """Bound on its acceleration [m/s^2]."""
    max_angular_speed: _motion_bound("angular_speed") = 0.0  # type: ignore[valid-type]
    """Bound on the platform's angular speed [rad/s]."""
    max_angular_acceleration: _motion_bound(  # type: ignore[valid-type]
        "angular_acceleration"
    ) = 0.0
    """Bound on its angular acceleration [rad/s^2]."""


class Task(SpecModel):
    """What the robot must do: a path or a workspace, exactly one."""

    path: Path | None = None
    workspace: Workspace | None = None
    home_pose: Pose | None = None
    """Pose where the springs are mounted and the preloads stated [m, m, rad]; default: a
    path's first pose, a workspace's centre at its middle orientation."""
    motion: Motion | None = OMITTED_WHEN_NONE
    """Optional bounds on the platform's motion: every motion within them is admissible, and
    its inertial loads are part of the check (docs/dynamics.md)."""

    _KINDS: ClassVar[tuple[str, ...]] = ("path", "workspace")

    @model_validator(mode="after")
    def _one_kind(self) -> Task:
        exactly_one(self, self._KINDS, "task.")
        if self.motion is not None and self.path is not None and self.path.timing is not None:
            raise ValueError("give task.motion or task.path.timing, not both")
        return self
