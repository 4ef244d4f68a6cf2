"""The robot model interface: one definition per architecture, several evaluators.

A planar 3-DOF parallel robot is three legs between the base and the platform. Each leg ends at
a platform joint ``C_i = p + R(theta) a_i`` (``a_i`` its anchor in the platform frame). What
differs between architectures (3-PRR, 3-RRR, 3-RPR, ...) is only how a leg reaches its platform
joint: its actuated coordinate ``q_i``, the angle ``psi_i`` of its spring, and their gradients
with respect to ``C_i``. An architecture writes that once, as a function of its leg parameters
and ``C_i``, in the array-API style: it takes ``xp`` (the namespace of its numbers) and uses
only arithmetic and ``xp.sqrt``, ``xp.sin``, ``xp.cos``, ``xp.arctan2``. The same body then
runs

- on numpy arrays, batched over poses (``xp = numpy``): the fast check kernel and the
  reference functions of :mod:`preloadcli.core.robot`;
- on intervals and dual numbers (``xp = preloadcli.core.numeric``): the certifier's rigorous
  enclosures, and exact derivatives for tests.

From the legs this module builds the pose Jacobians (``design/conventions.md``, "General planar
robots"): with ``dC_i/dx = [[1, 0, -(R a_i)_y], [0, 1, (R a_i)_x]]``,

    row i of J     = dq_i/dC_i  . dC_i/dx                          (J = dq/dx; Eqs. 3-6)
    row i of J_psi = dpsi_i/dC_i . dC_i/dx - k_i [0, 0, 1]         (J_psi = dpsi/dx; Eq. 9)

where ``k_i`` is 1 for a spring whose angle is measured from the platform (``psi`` = the
direction of the leg's last link minus ``theta``) and 0 otherwise. Statics, the worst case, both
preload methods and the certifier are written once on top of these (all efforts act on the
robot: ``w' + J^T tau_a + J_psi^T tau_s = 0``).

A spring's angle is carried as a 2-vector ``s_i`` with ``psi_i = angle(s_i) - k_i theta``, so
that evaluators can take angles relative to a reference direction without a branch cut.
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: A number of the evaluators: a float, a float ndarray, or an interval / dual number.
Number = Any

ActuatorKind = Literal["prismatic", "revolute"]

#: A link's frame: origin x, y and the angle of its x axis (numbers of any evaluator).
Frame = tuple[Any, Any, Any]

#: A leg function ``f(xp, cx, cy, *parameters)`` -> the fields of :class:`LegState`.
LegFunction = Callable[..., tuple[Any, ...]]


@dataclass(frozen=True)
class LegState:
    """One leg's kinematic state at a batch of poses (each field one number per pose).

    Attributes
    ----------
    q : number
        Actuated joint coordinate [m for a prismatic actuator, rad for a revolute one].
    dq_x, dq_y : number
        ``dq/dC``: gradient of ``q`` with respect to the platform joint ``C`` [1 or 1/m].
    spring_x, spring_y : number
        A vector ``s`` whose angle, minus ``turns * theta``, is the spring angle ``psi``.
    dpsi_x, dpsi_y : number
        ``d angle(s) / dC`` [1/m].
    turns : int
        ``k``: 1 when ``psi`` is measured from the platform (then ``dpsi/dtheta`` has an extra
        ``-1``), 0 when it is measured from the base or from another link.
    reach : number
        >= 0 exactly where the leg reaches ``C`` (the discriminant of its inverse kinematics).
    transmission : number
        The leg's transmission term: ``J``'s row is finite where it is non-zero and its sign is
        fixed within a working mode; it vanishes at the leg's own (inverse) singularity.
    """

    q: Number
    dq_x: Number
    dq_y: Number
    spring_x: Number
    spring_y: Number
    dpsi_x: Number
    dpsi_y: Number
    turns: int
    reach: Number
    transmission: Number


@dataclass(frozen=True)
class Leg:
    """Parameters of one leg shared by every architecture (fields may be numbers of any
    evaluator, e.g. intervals for manufacturing tolerances).

    Attributes
    ----------
    base_x, base_y : float
        The leg's base point in the base frame [m] (its meaning is the architecture's).
    anchor_x, anchor_y : float
        The platform joint ``a_i`` in the platform frame [m] (0 for a robot whose legs meet at a
        point, the end effector).
    """

    base_x: Number
    base_y: Number
    anchor_x: Number = 0.0
    anchor_y: Number = 0.0

    def replace(self, **changes: Number) -> Leg:
        """A copy with some parameters replaced (e.g. by intervals)."""
        return dataclasses.replace(self, **changes)


#: How a spec states a dimension of a leg: a point ``[x, y]`` [m], a length > 0 [m], an angle
#: [rad], a sign (-1 or +1), or an optional ``[min, max]`` range of the actuated coordinate: of
#: a slider's position (any sign) or of a leg's length (> 0) [m].
LegDimension = Literal["point", "length", "angle", "sign", "position_range", "length_range"]


@dataclass(frozen=True)
class LegField:
    """One dimension of a leg as a spec states it: the registry's entry from which the spec's
    leg model, its tolerances and the plausibility checks are derived.

    Attributes
    ----------
    name : str
        Its key under ``robot.legs[i]`` (and under ``tolerances.robot`` if it has a tolerance).
    dimension : LegDimension
        What it is (:data:`LegDimension`); a point sets the core leg's ``<name>_x`` and
        ``<name>_y``, a range sets nothing of the core leg (it is a limit, not a dimension).
    doc : str
        What it means, with its unit (the spec's schema and documentation show it).
    default : int or float or None
        Its value when a spec leaves it out; None: required (a range: optional, no limit).
    tolerance : str
        What a tolerance of it means, with its unit; "" when it cannot be toleranced.
    """

    name: str
    dimension: LegDimension
    doc: str
    default: int | float | None = None
    tolerance: str = ""

    @property
    def core_fields(self) -> tuple[str, ...]:
        """The fields of the core leg it sets (:class:`Leg` and the architecture's subclass)."""
        if self.dimension == "point":
            return (f"{self.name}_x", f"{self.name}_y")
        if self.dimension.endswith("_range"):
            return ()
        return (self.name,)


#: The platform joint, which every leg has.
ANCHOR = LegField(
    "anchor",
    "point",
    "The platform joint in the platform frame [m] (relative to the platform's reference point, "
    "whose pose the task gives).",
    tolerance="Each coordinate of each platform joint (platform frame) [m].",
)

#: What a tolerance of a leg's base point means, whatever the point is.
BASE_TOLERANCE = "Each coordinate of each leg's base point [m]."


class Shorthand(ABC):
    """A robot of an architecture given by a few robot-level dimensions instead of by legs (the
    paper's symmetric 3-PRR by its base and platform radii and leg length).

    The spec's model of it reads :attr:`fields`; it expands to legs by :meth:`legs`, and its
    tolerances (:attr:`tolerances`) move the legs' own fields by :meth:`tolerance_shifts`.
    """

    #: Its dimensions as a spec states them (lengths; the per-leg working modes and stroke of
    #: the architecture's legs are given once for all legs).
    fields: ClassVar[tuple[LegField, ...]]
    #: The tolerances it allows beside its legs' own, each on one of its dimensions.
    tolerances: ClassVar[tuple[LegField, ...]]
    #: What a spec's ``robot`` given by it is, in one sentence.
    doc: ClassVar[str]
    #: What :meth:`base_outline` is, in words (a workspace scan names its region so).
    outline_words: ClassVar[str]

    @abstractmethod
    def legs(self, values: Mapping[str, Any]) -> tuple[Leg, Leg, Leg]:
        """The three legs of the robot with these values of :attr:`fields` (SI) and
        ``working_mode``."""

    @abstractmethod
    def check(self, values: Mapping[str, Any]) -> tuple[str, str] | None:
        """``(field, message)`` where the values cannot make a robot, else None."""

    @abstractmethod
    def tolerance_shifts(
        self, name: str, width: float, legs: tuple[Leg, Leg, Leg]
    ) -> tuple[tuple[tuple[str, float], ...], ...]:
        """Per leg, how tolerance ``name`` of half-width ``width`` moves its fields: pairs
        ``(core field, shift at the tolerance's full width)``."""

    @abstractmethod
    def base_outline(self, values: Mapping[str, Any]) -> FloatArray:
        """The base's outline ``(K, 2)`` [m] (for drawing, and the region a scan covers)."""


class Architecture(ABC):
    """What an architecture defines: its leg kinematics, once, for every evaluator.

    Subclasses set the class attributes (their leg functions among them) and implement
    :meth:`leg_points`; everything else (poses to Jacobians, statics, the worst case, both
    preload methods, the certifier, the compiled kernel) is generic.
    """

    #: Its name in specs and reports, e.g. ``"3-PRR"``.
    name: ClassVar[str]
    #: ``"prismatic"`` (efforts in N, epsilon in N) or ``"revolute"`` (N m).
    actuator: ClassVar[ActuatorKind]
    #: What an actuated joint is called in messages and legends ("slider", "motor", ...).
    actuator_name: ClassVar[str]
    #: The passive joints that can carry the springs; the first is the default.
    spring_locations: ClassVar[tuple[str, ...]]

    #: The names of the leg's parameters its leg functions take, in order (fields of its leg
    #: type, e.g. ``("base_x", "base_y", "direction", "length", "working_mode")``).
    parameters: ClassVar[tuple[str, ...]]
    #: Per spring location, the module-level pure function of the leg's kinematics
    #: ``f(xp, cx, cy, *parameters)`` returning :class:`LegState`'s fields in order. Being
    #: functions of numbers only (no objects), they are also what the compiled check kernel
    #: compiles (:mod:`preloadcli.core.compiled`).
    leg_functions: ClassVar[Mapping[str, LegFunction]]

    #: The type of its legs' parameters (a :class:`Leg` subclass).
    leg_type: ClassVar[type[Leg]]
    #: A leg's dimensions as a spec states them, in order, the base point first and the
    #: :data:`ANCHOR` among them: the spec's leg model, the tolerances it allows and the
    #: plausibility checks are derived from these.
    leg_fields: ClassVar[tuple[LegField, ...]]
    #: What a leg is, in one sentence (the spec schema's description of the leg).
    leg_doc: ClassVar[str]
    #: What the robot is, in one sentence (the spec schema's description of the robot).
    robot_doc: ClassVar[str]
    #: The name of its spec models (``<model_name>Leg``, ``<model_name>Robot``), e.g. ``"Rrr"``.
    model_name: ClassVar[str]
    #: The leg's moving links, base to platform: what ``robot.legs[i].links`` lists, in order.
    link_names: ClassVar[tuple[str, ...]]
    #: A shorthand a spec may give the robot by instead of by legs (None: none).
    shorthand: ClassVar[Shorthand | None] = None
    #: The order of the leg fields that have a tolerance, where it is not theirs in
    #: :attr:`leg_fields` (the order of the certifier's tolerance parameters, of the sampled
    #: robots' draws and of ``tolerances.robot``'s keys).
    tolerance_order: ClassVar[tuple[str, ...] | None] = None
    #: The pose coordinates a task gives, in order: ``("x", "y", "theta")`` for a platform that
    #: turns, ``("x", "y")`` for a point end effector (the legs meet at it; no orientation).
    pose_names: ClassVar[tuple[str, ...]] = ("x", "y", "theta")
    #: The components of a wrench on it, in order (a force and a moment, or a force only).
    wrench_names: ClassVar[tuple[str, ...]] = ("fx", "fy", "mz")
    #: Per spring location, how the legs' spring angles combine into the springs' angles: rows
    #: of -1, 0, +1 (one row per spring, one column per leg), ``psi = S psi_legs``. A location
    #: not listed has one spring per leg (``S = I``).
    spring_maps: ClassVar[Mapping[str, tuple[tuple[int, ...], ...]]] = {}
    #: Whether its dynamics (masses, gravity, timed paths, motion bounds: ``core/dynamics.py``)
    #: are modelled; a spec that gives them for a robot without is refused, naming the field.
    dynamics: ClassVar[bool] = True

    @property
    def dof(self) -> int:
        """Its degrees of freedom: the pose coordinates, the actuators, the legs (one
        actuated joint per leg) and the wrench components, each this many."""
        return len(self.pose_names)

    @property
    def oriented(self) -> bool:
        """Whether its pose has an orientation ``theta`` (a platform that turns)."""
        return "theta" in self.pose_names

    def spring_map(self, location: str) -> FloatArray:
        """``S`` of :attr:`spring_maps` at ``location``, ``(springs, legs)``."""
        rows = self.spring_maps.get(location)
        return np.eye(self.dof) if rows is None else np.array(rows, dtype=np.float64)

    def spring_count(self, location: str) -> int:
        """The number of springs at ``location``."""
        return len(self.spring_maps.get(location, ())) or self.dof

    @property
    def range_field(self) -> str | None:
        """The leg field that limits the actuated coordinate (a stroke), if the leg has one."""
        return next((f.name for f in self.leg_fields if f.dimension.endswith("_range")), None)

    def tolerance_fields(self) -> tuple[LegField, ...]:
        """The leg fields that have a tolerance, in :attr:`tolerance_order`."""
        fields = {field.name: field for field in self.leg_fields if field.tolerance}
        order = self.tolerance_order or tuple(fields)
        return tuple(fields[name] for name in order)

    def leg(self, xp: Any, cx: Number, cy: Number, leg: Any, location: str) -> LegState:
        """The leg's state when its platform joint is at ``(cx, cy)`` [m] (base frame).

        ``xp`` is the namespace of the numbers (numpy, or the interval/dual namespace). Where
        the leg cannot reach ``C``, ``reach`` is negative and (with numpy) the rest is NaN.
        """
        return LegState(*self.leg_functions[location](xp, cx, cy, *self.leg_parameters(leg)))

    def leg_parameters(self, leg: Any) -> tuple[Number, ...]:
        """A leg's :attr:`parameters`, in order."""
        return tuple(getattr(leg, name) for name in self.parameters)

    @abstractmethod
    def leg_points(self, cx: FloatArray, cy: FloatArray, leg: Any) -> FloatArray:
        """Points of the leg's links for drawing, base to platform, shape ``(N, P, 2)`` [m]."""

    def reach_detail(self, leg: Any, joint: FloatArray) -> str:
        """Why a leg cannot reach the platform joint ``joint`` [m], in words ("" if nothing to
        add)."""
        return ""

    def reach(self, leg: Any, stroke: tuple[float, float] | None) -> float:
        """How far the leg can hold its platform joint from its base point, at most [m]: an
        estimate that bounds the region the workspace studies scan (``stroke`` the range of the
        actuated coordinate, if the spec limits it)."""
        return 0.0 if stroke is None else max(abs(stroke[0]), abs(stroke[1]))

    def actuator_point(self, points: FloatArray) -> FloatArray:
        """Where a drawing marks the leg's actuator, given :meth:`leg_points` at one pose
        ``(P, 2)`` [m]: by default the actuated joint, the first point."""
        return points[0]

    def rail(self, leg: Any, stroke: tuple[float, float] | None, q: float) -> FloatArray | None:
        """The guide an actuator moves along, as a segment ``(2, 2)`` [m] for drawing (``q`` its
        coordinate at the drawn pose); None when it has none."""
        return None

    def link_frames(
        self, xp: Any, cx: Number, cy: Number, leg: Any
    ) -> tuple[Number, tuple[Frame, ...]]:
        """``q`` and the frames ``(x, y, angle)`` of the leg's moving links (in the order of
        :attr:`link_names`) when its platform joint is at ``C`` (docs/dynamics.md)."""
        raise NotImplementedError(f"{self.name}: no link frames")

    def actuator_axis(self, leg: Any) -> tuple[float, float] | None:
        """The direction a prismatic actuator's moving mass slides in, when gravity does work
        on it; None (the default) otherwise."""
        return None

    @property
    def stiffness_unit(self) -> str:
        """The unit of an actuator's stiffness: ``"N/m"`` or ``"N m/rad"``."""
        return "N/m" if self.actuator == "prismatic" else "N m/rad"

    @property
    def mass_unit(self) -> str:
        """The unit of an actuator's moving mass: ``"kg"`` (a carriage, or a drive's inertia
        reflected on a length) or ``"kg m^2"`` (a rotor)."""
        return "kg" if self.actuator == "prismatic" else "kg m^2"

    @property
    def effort_unit(self) -> str:
        """The unit of an actuator effort: ``"N"`` or ``"N m"``."""
        return "N" if self.actuator == "prismatic" else "N m"

    @property
    def effort_noun(self) -> str:
        """What an actuator effort is: ``"force"`` or ``"torque"``."""
        return "force" if self.actuator == "prismatic" else "torque"

    @property
    def per_effort(self) -> str:
        """The unit of a force per actuator effort (``J^T``'s force rows): ``"N/N"`` or
        ``"N/(N m)"``."""
        return "N/N" if self.actuator == "prismatic" else "N/(N m)"

    @property
    def manipulability_unit(self) -> str:
        """The unit of ``|det J_psi_q|`` (``J_psi_q = dpsi/dq``, rad per actuated coordinate):
        ``"1/m^3"``, or ``"1"`` for revolute actuators."""
        return "1/m^3" if self.actuator == "prismatic" else "1"

    @property
    def coordinate_unit(self) -> str:
        """The unit of an actuated coordinate ``q``: ``"m"`` or ``"rad"``."""
        return "m" if self.actuator == "prismatic" else "rad"


@dataclass(frozen=True)
class Robot:
    """A planar parallel robot: an architecture, one leg per degree of freedom and where the
    springs sit.

    Attributes
    ----------
    architecture : Architecture
        The architecture (e.g. :data:`preloadcli.core.architectures.PRR`).
    legs : tuple of Leg
        The legs' parameters (the architecture's leg type), ``architecture.dof`` of them.
    spring_location : str
        One of ``architecture.spring_locations``.
    """

    architecture: Architecture
    legs: tuple[Any, ...]
    spring_location: str = "platform"

    def __post_init__(self) -> None:
        dof = self.architecture.dof
        if len(self.legs) != dof:
            raise ValueError(
                f"a {self.architecture.name} robot has {dof} legs, got {len(self.legs)}"
            )
        if self.spring_location not in self.architecture.spring_locations:
            raise ValueError(
                f"a {self.architecture.name} has springs at "
                f"{' or '.join(self.architecture.spring_locations)}, not {self.spring_location}"
            )

    @property
    def dof(self) -> int:
        """Its degrees of freedom (:attr:`Architecture.dof`)."""
        return self.architecture.dof

    @property
    def spring_count(self) -> int:
        """The number of its springs."""
        return self.architecture.spring_count(self.spring_location)

    @property
    def spring_map(self) -> FloatArray:
        """``S``, the springs' angles from the legs' (:attr:`Architecture.spring_maps`)."""
        return self.architecture.spring_map(self.spring_location)

    @property
    def turns(self) -> FloatArray:
        """``k_i`` per leg: 1 where its spring's angle is measured from the platform, else 0
        (a robot without orientation has none to measure from: 0)."""
        platform = self.spring_location == "platform" and self.architecture.oriented
        return np.full(self.dof, 1.0 if platform else 0.0)

    def with_legs(self, legs: tuple[Any, ...]) -> Robot:
        """The same robot with other leg parameters (e.g. toleranced ones)."""
        return dataclasses.replace(self, legs=tuple(legs))

    def anchors(self) -> FloatArray:
        """The platform joints ``a_i`` in the platform frame, ``(legs, 2)`` [m]."""
        return np.array([[float(leg.anchor_x), float(leg.anchor_y)] for leg in self.legs])

    def size(self) -> float:
        """A length that sizes the robot: the largest distance between its legs' points [m]."""
        anchors = [list(a) for a in self.anchors()] if self.architecture.oriented else []
        points = np.array([[float(leg.base_x), float(leg.base_y)] for leg in self.legs] + anchors)
        return float(np.max(np.linalg.norm(points[:, None] - points[None], axis=-1)))


@dataclass(frozen=True)
class Platform:
    """The platform joints at a batch of poses (per leg: ``C_i`` and ``R(theta) a_i``)."""

    cx: tuple[Number, ...]
    cy: tuple[Number, ...]
    pm_x: tuple[Number, ...]
    pm_y: tuple[Number, ...]


def platform_joint(
    cos_t: Number, sin_t: Number, x: Number, y: Number, anchor_x: Number, anchor_y: Number
) -> tuple[Number, Number, Number, Number]:
    """``C = p + R(theta) a`` and ``PM = R(theta) a`` of one leg: ``(cx, cy, pm_x, pm_y)``."""
    px = cos_t * anchor_x - sin_t * anchor_y  # R(theta) a_i
    py = sin_t * anchor_x + cos_t * anchor_y
    return x + px, y + py, px, py


def platform_joints(xp: Any, robot: Robot, x: Number, y: Number, theta: Number) -> Platform:
    """``C_i = p + R(theta) a_i`` for the legs (``PM_i = R(theta) a_i``; a robot without
    orientation is given ``theta = 0``)."""
    cos_t, sin_t = xp.cos(theta), xp.sin(theta)
    joints = [platform_joint(cos_t, sin_t, x, y, leg.anchor_x, leg.anchor_y) for leg in robot.legs]
    cx, cy, pm_x, pm_y = (tuple(column) for column in zip(*joints, strict=True))
    return Platform(cx, cy, pm_x, pm_y)


def pose_coordinates(poses: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray | float]:
    """``x``, ``y`` and ``theta`` of poses ``(N, dof)`` (``theta = 0`` where the pose has no
    orientation)."""
    theta = poses[:, 2] if poses.shape[-1] > 2 else 0.0
    return poses[:, 0], poses[:, 1], theta


def planar_poses(poses: FloatArray) -> FloatArray:
    """Poses ``(..., dof)`` as ``[x, y, theta]`` ``(..., 3)``, ``theta = 0`` where a pose has no
    orientation (the certifier's poses)."""
    if poses.shape[-1] == 3:
        return poses
    return np.concatenate([poses, np.zeros((*poses.shape[:-1], 1))], axis=-1)


def leg_states(xp: Any, robot: Robot, platform: Platform) -> tuple[LegState, ...]:
    """The legs' states at the platform joints."""
    arch = robot.architecture
    return tuple(
        arch.leg(xp, platform.cx[i], platform.cy[i], robot.legs[i], robot.spring_location)
        for i in range(robot.dof)
    )


@dataclass(frozen=True)
class JacobianRows:
    """Rows of ``J`` and ``J_psi``, each row one number per pose coordinate (``d/dx, d/dy,
    d/dtheta``, or ``d/dx, d/dy`` without orientation).

    ``j[i][c]`` is ``J_{ic}`` (a row per leg); ``j_psi[k][c]`` is ``(J_psi)_{kc}`` (a row per
    spring).
    """

    j: tuple[tuple[Number, ...], ...]
    j_psi: tuple[tuple[Number, ...], ...]


def jacobian_row(
    dq_x: Number,
    dq_y: Number,
    dpsi_x: Number,
    dpsi_y: Number,
    turns: int,
    pm_x: Number,
    pm_y: Number,
) -> tuple[Number, Number, Number, Number, Number, Number]:
    """Row i of ``J`` then row i of ``J_psi`` (six numbers) from leg i's gradients."""
    turn = dpsi_y * pm_x - dpsi_x * pm_y - turns
    return dq_x, dq_y, dq_y * pm_x - dq_x * pm_y, dpsi_x, dpsi_y, turn


def combine_springs(spring_rows: tuple[tuple[int, ...], ...] | None, per_leg: Any) -> Any:
    """The springs' values ``S v`` from the legs' values ``v`` (a sequence, one entry per leg:
    numbers, or tuples of numbers combined entry by entry); ``S`` given by its rows of -1, 0,
    +1 (:attr:`Architecture.spring_maps`), None for ``S = I`` (the values unchanged).

    Only additions and subtractions: any evaluator, exact where the values are.
    """
    if spring_rows is None:
        return tuple(per_leg)

    def one(row: tuple[int, ...], values: Any) -> Any:
        total: Any = None
        for sign, value in zip(row, values, strict=True):
            if sign == 0:
                continue
            if total is None:
                total = value if sign > 0 else -value
            else:
                total = total + value if sign > 0 else total - value
        return total

    if isinstance(per_leg[0], tuple):
        columns = tuple(zip(*per_leg, strict=True))
        return tuple(tuple(one(row, column) for column in columns) for row in spring_rows)
    return tuple(one(row, per_leg) for row in spring_rows)


def jacobian_rows(
    states: tuple[LegState, ...],
    platform: Platform,
    dof: int = 3,
    spring_rows: tuple[tuple[int, ...], ...] | None = None,
) -> JacobianRows:
    """``J = dq/dx`` and ``J_psi = dpsi/dx`` from the legs' gradients (module docstring).

    ``dC_i/dx = [[1, 0, -PM_y], [0, 1, PM_x]]``; row i of ``J`` is ``dq_i/dC_i`` times it
    (Eqs. 3-6 for the 3-PRR), row i of ``J_psi`` is ``dpsi_i/dC_i`` times it, minus ``k_i`` in
    the ``theta`` column (Eq. 9 with ``J_psi = J_psi_q J``). Without orientation (``dof`` 2)
    the ``theta`` column is left out; the springs' rows are the legs' combined by
    ``spring_rows`` (:func:`combine_springs`).
    """
    rows = [
        jacobian_row(
            state.dq_x,
            state.dq_y,
            state.dpsi_x,
            state.dpsi_y,
            state.turns,
            platform.pm_x[i],
            platform.pm_y[i],
        )
        for i, state in enumerate(states)
    ]
    j_psi = combine_springs(spring_rows, tuple(row[3 : 3 + dof] for row in rows))
    return JacobianRows(tuple(row[:dof] for row in rows), j_psi)


@dataclass(frozen=True)
class ActuatorMaps:
    """The two maps of the statics in actuator space, per actuator i (each a number per pose).

    ``tau_a = -J^-T w' - J^-T J_psi^T tau_s``; ``rows[i]`` is row i of ``J^-T`` (a number per
    wrench component) and ``springs[i]`` is row i of ``J^-T J_psi^T`` (a number per spring),
    so that actuator i's effort is ``-rows[i] . w' - springs[i] . tau_s``. ``det`` is ``det J``.
    """

    rows: tuple[tuple[Number, ...], ...]
    springs: tuple[tuple[Number, ...], ...]
    det: Number


def inverse_transpose(*entries: Number) -> tuple[Number, ...]:
    """``J^-T`` (row-major) and ``det J`` of a 2 x 2 or 3 x 3 ``J`` given row-major (four or
    nine numbers), by the adjugate (exact algebra, any evaluator): :func:`inverse_transpose2`
    or :func:`inverse_transpose3`."""
    if len(entries) == 4:
        return inverse_transpose2(*entries)
    return inverse_transpose3(*entries)


def inverse_transpose2(a: Number, b: Number, c: Number, d: Number) -> tuple[Number, ...]:
    """``J^-T`` (four numbers, row-major) and ``det J`` of ``J = [[a, b], [c, d]]`` by the
    adjugate: ``(J^-T)_{i m} = C_{i m} / det J`` with cofactors ``C = [[d, -c], [-b, a]]``."""
    det = a * d - b * c
    inv_det = 1.0 / det
    return d * inv_det, -c * inv_det, -b * inv_det, a * inv_det, det


def inverse_transpose3(
    a: Number,
    b: Number,
    c: Number,
    d: Number,
    e: Number,
    f: Number,
    g: Number,
    h: Number,
    m: Number,
) -> tuple[Number, ...]:
    """``J^-T`` (nine numbers, row-major) and ``det J`` of ``J = [[a, b, c], [d, e, f], [g, h,
    m]]`` by the adjugate (exact algebra, any evaluator).

    ``(J^-T)_{i m} = (J^-1)_{m i} = C_{i m} / det J`` with ``C`` the cofactor matrix of ``J``.
    """
    c00, c01, c02 = e * m - f * h, f * g - d * m, d * h - e * g  # cofactors C_{r s} of J
    c10, c11, c12 = c * h - b * m, a * m - c * g, b * g - a * h
    c20, c21, c22 = b * f - c * e, c * d - a * f, a * e - b * d
    det = a * c00 + b * c01 + c * c02
    inv_det = 1.0 / det
    # J^-1 = adj(J) / det with adj(J)_{m i} = C_{i m}, so (J^-T)_{i m} = C_{i m} / det.
    return (
        c00 * inv_det,
        c01 * inv_det,
        c02 * inv_det,
        c10 * inv_det,
        c11 * inv_det,
        c12 * inv_det,
        c20 * inv_det,
        c21 * inv_det,
        c22 * inv_det,
        det,
    )


def dot(a: tuple[Number, ...], b: tuple[Number, ...]) -> Number:
    """``a . b`` of two vectors of numbers, summed left to right (numba compiles it too)."""
    if len(a) != len(b):
        raise ValueError("dot of vectors of different lengths")
    if len(a) == 3:  # written out: numba indexes the tuple statically
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    total = a[0] * b[0]
    for k in range(1, len(a)):
        total = total + a[k] * b[k]
    return total


def actuator_maps(rows: JacobianRows) -> ActuatorMaps:
    """``J^-T`` (:func:`inverse_transpose`) and ``J^-T J_psi^T``, any evaluator.

    Row i of ``J^-T J_psi^T`` is ``sum_m (J^-T)_{i m} (J_psi^T)_{m k}`` over the springs' rows
    ``k``.
    """
    n = len(rows.j)
    *entries, det = inverse_transpose(*(entry for row in rows.j for entry in row))
    inv_t = tuple(tuple(entries[n * i : n * i + n]) for i in range(n))
    springs = tuple(tuple(dot(inv_t[i], spring) for spring in rows.j_psi) for i in range(n))
    return ActuatorMaps(rows=inv_t, springs=springs, det=det)


def dot3(a0: Number, a1: Number, a2: Number, b0: Number, b1: Number, b2: Number) -> Number:
    """``a . b`` of two 3-vectors, in this order of operations (:func:`dot`'s, for the compiled
    kernel, which takes numbers, not tuples)."""
    return a0 * b0 + a1 * b1 + a2 * b2
