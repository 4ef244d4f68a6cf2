"""Inverse dynamics of a planar 3-DOF parallel robot: the actuator efforts of a motion.

Beyond the paper (which is quasi-static). The robot's bodies are the platform, each leg's
moving links, and each actuator's moving part on the load side of its backlash. Every body's
position and angle is a function of the pose ``x = (x, y, theta)``, written once per
architecture from its leg functions (its ``link_frames``); evaluated on second-order jets
(:mod:`preloadcli.core.jets`) of a motion ``x(t)``, they give every body's velocity and
acceleration, and evaluated on unit directions, its Jacobian ``d(centre, angle)/dx``.

By virtual work (d'Alembert), with all efforts acting on the robot as in the statics
(``design/conventions.md``: ``w' + J^T tau_a + J_psi^T tau_s = 0``),

    w' + w_m + J^T tau_a + J_psi^T tau_s = 0,
    w_m = sum_bodies [ Jc^T m (g - a_c) - Jphi^T I phi'' ] + J^T (-m_a q'' + m_a g . u)

where ``a_c`` is a body's centre acceleration, ``phi''`` its angular acceleration, ``I`` its
inertia about its centre, ``m_a`` an actuator's moving mass (inertia of its coordinate) and
``u`` the direction a prismatic actuator's carriage slides in (the 3-PRR; gravity does no work
on a rotor or on the 3-RPR's reflected drive inertia). So the motion enters the actuators as one
more wrench on the platform, ``tau_a = -J^-T (w' + w_m + J_psi^T tau_s)``, and its effort is
``-r_i . w_m`` with ``r_i`` the rows of ``J^-T``.

The actuators' moving masses per architecture: 3-PRR a carriage [kg] at the slider joint
(kinetic energy ``m q'^2 / 2``, its weight along the slider); 3-RRR a rotor [kg m^2] about the
actuated joint; 3-RPR the drive's inertia reflected on the leg's length [kg] (the piston's own
mass is the ``piston`` link's).

Link frames (each link's ``centre`` is given in its frame): 3-PRR ``leg``: origin at the slider
joint S, x axis towards the platform joint C; 3-RRR ``proximal``: origin A, x towards the elbow
B; ``distal``: origin B, x towards C; 3-RPR ``cylinder``: origin A, x towards C; ``piston``:
origin C, x towards A. The platform's frame is the pose's (origin the platform's reference
point, the task's ``(x, y)``; x axis at ``theta``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from preloadcli.core import intervals, jets, numeric
from preloadcli.core.architecture import FloatArray, Frame, Robot, platform_joints
from preloadcli.core.intervals import Interval
from preloadcli.core.timing import TimeLaw

__all__ = [
    "Body",
    "MassModel",
    "Motion",
    "MotionBounds",
    "bound_load_parts",
    "energies",
    "inertia_matrices",
    "inertia_parts",
    "motion_bound_load",
    "motion_wrench",
    "worst_loads",
    "wrench_parts",
]


@dataclass(frozen=True)
class Body:
    """A rigid body's mass properties in its own frame.

    Attributes
    ----------
    mass : float
        [kg], >= 0.
    inertia : float
        Moment of inertia about its centre of mass, about the plane's normal [kg m^2], >= 0.
    center_x, center_y : float
        Its centre of mass in its frame [m].
    """

    mass: float = 0.0
    inertia: float = 0.0
    center_x: float = 0.0
    center_y: float = 0.0

    @property
    def massless(self) -> bool:
        """True when the body carries neither mass nor inertia."""
        return self.mass == 0.0 and self.inertia == 0.0


@dataclass(frozen=True)
class MassModel:
    """The mass properties of a robot and the gravity it moves in.

    Attributes
    ----------
    platform : Body
        The platform (its frame the pose's).
    links : tuple of tuple of Body
        Per leg, its links in the order of the architecture's ``link_names``.
    actuators : ndarray, shape (3,)
        Each actuator's moving mass: [kg] for a prismatic actuator, [kg m^2] for a revolute one.
    gravity : ndarray, shape (2,)
        Gravity's acceleration in the base frame [m/s^2].
    """

    platform: Body = Body()
    links: tuple[tuple[Body, ...], tuple[Body, ...], tuple[Body, ...]] = ((), (), ())
    actuators: FloatArray = field(default_factory=lambda: np.zeros(3))
    gravity: FloatArray = field(default_factory=lambda: np.zeros(2))

    @property
    def massless(self) -> bool:
        """True when nothing moves with mass (then the motion loads no actuator)."""
        return (
            self.platform.massless
            and all(body.massless for leg in self.links for body in leg)
            and not np.any(self.actuators)
        )

    @property
    def has_gravity(self) -> bool:
        """True when gravity is non-zero."""
        return bool(np.any(self.gravity))


@dataclass(frozen=True)
class _BodyMotion:
    """A body's centre (jets of x and y), angle (jet) and mass properties."""

    cx: jets.Jet
    cy: jets.Jet
    angle: jets.Jet
    body: Body


def _centre(frame: Frame, body: Body) -> tuple[Any, Any]:
    """The body's centre of mass in the base frame: ``origin + R(angle) centre``."""
    ox, oy, angle = frame
    if body.center_x == 0.0 and body.center_y == 0.0:
        return ox, oy
    c, s = jets.cos(angle), jets.sin(angle)
    return ox + c * body.center_x - s * body.center_y, oy + s * body.center_x + c * body.center_y


def _as_jet(value: Any) -> jets.Jet:
    return value if isinstance(value, jets.Jet) else jets.constant(value)


def _motions(
    robot: Robot, mass: MassModel, x: jets.Jet, y: jets.Jet, theta: jets.Jet
) -> tuple[list[_BodyMotion], list[jets.Jet | None]]:
    """Every body with mass: its motion; each actuator with a moving mass: its coordinate's
    (None for the others), on jets of the pose (any numbers of :mod:`preloadcli.core.numeric`
    in the jets' fields). A leg none of whose parts has mass is not evaluated."""
    arch = robot.architecture
    motions = []
    if not mass.platform.massless:
        px, py = _centre((x, y, theta), mass.platform)
        motions.append(_BodyMotion(_as_jet(px), _as_jet(py), _as_jet(theta), mass.platform))
    coordinates: list[jets.Jet | None] = [None, None, None]
    heavy = [
        float(mass.actuators[i]) != 0.0 or any(not body.massless for body in mass.links[i])
        for i in range(len(robot.legs))
    ]
    if not any(heavy):
        return motions, coordinates
    platform = platform_joints(jets, robot, x, y, theta)
    for i, leg in enumerate(robot.legs):
        if not heavy[i]:
            continue
        q, frames = arch.link_frames(jets, platform.cx[i], platform.cy[i], leg)
        if float(mass.actuators[i]) != 0.0:
            coordinates[i] = _as_jet(q)
        for frame, body in zip(frames, mass.links[i], strict=False):
            if body.massless:
                continue
            bx, by = _centre(frame, body)
            motions.append(_BodyMotion(_as_jet(bx), _as_jet(by), _as_jet(frame[2]), body))
    return motions, coordinates


#: Three numbers of any evaluator (a pose, a velocity, a wrench).
Vector = tuple[Any, Any, Any]

_UNITS: tuple[Vector, Vector, Vector] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_ZERO: Vector = (0.0, 0.0, 0.0)


def _along(
    robot: Robot, mass: MassModel, pose: Vector, first: Vector, second: Vector | None
) -> tuple[list[_BodyMotion], list[jets.Jet | None]]:
    """The bodies' motions when the pose moves with velocity ``first`` and acceleration
    ``second`` (None: first-order jets, the directional derivatives only)."""
    seconds = (None, None, None) if second is None else second
    x, y, theta = (jets.Jet(p, f, a) for p, f, a in zip(pose, first, seconds, strict=True))
    return _motions(robot, mass, x, y, theta)


def wrench_parts(
    robot: Robot, mass: MassModel, pose: Vector, motions: Sequence[tuple[Vector, Vector]]
) -> tuple[Vector, list[Vector]]:
    """The motion wrench ``w_m`` of the module docstring split in its gravity part and, per
    motion, its inertial part, in numbers of any evaluator (floats, Intervals, Duals).

    Each body's Jacobian columns are the first derivatives of its centre and angle along the
    unit directions of the pose (three evaluations on jets); each motion ``(xd, xdd)`` gives
    every body's acceleration (one more). By virtual work, component ``k``:

        gravity_k  = sum_b m_b g . dc_b/dx_k + sum_i m_a,i (g . u_i) dq_i/dx_k
        inertial_k = -sum_b (m_b a_b . dc_b/dx_k + I_b phi''_b dphi_b/dx_k)
                     - sum_i m_a,i q''_i dq_i/dx_k

    Parameters
    ----------
    robot : Robot
        The robot.
    mass : MassModel
        Its mass properties and gravity.
    pose : tuple of 3 numbers
        ``(x, y, theta)`` [m, m, rad].
    motions : sequence of (velocity, acceleration)
        Each a pair of 3-tuples ``(xd, xdd)`` [m/s, rad/s; m/s^2, rad/s^2].

    Returns
    -------
    gravity : tuple of 3 numbers
        [N, N, N m].
    inertial : list of tuple of 3 numbers
        Per motion, ``-M xdd - h(xd)`` [N, N, N m].
    """
    columns = [_along(robot, mass, pose, unit, None) for unit in _UNITS]  # first order
    g0, g1 = (float(v) for v in mass.gravity)
    arch = robot.architecture
    actuators = [float(v) for v in mass.actuators]
    gravity: list[Any] = [0.0, 0.0, 0.0]
    for b, weighed in enumerate(columns[0][0]):
        heft = weighed.body.mass
        if heft == 0.0 or not (g0 or g1):
            continue
        for k in range(3):
            moved = columns[k][0][b]
            gravity[k] = gravity[k] + heft * (g0 * moved.cx.first + g1 * moved.cy.first)
    for i, leg in enumerate(robot.legs):
        axis = arch.actuator_axis(leg)
        if actuators[i] == 0.0 or axis is None or not (g0 or g1):
            continue
        weight = actuators[i] * (g0 * axis[0] + g1 * axis[1])  # m_a g . u
        for k in range(3):
            gravity[k] = gravity[k] + weight * _coordinate(columns[k][1], i).first
    inertial = []
    for velocity, acceleration in motions:
        bodies, coordinates = _accelerations(robot, mass, pose, velocity, acceleration, columns)
        w: list[Any] = [0.0, 0.0, 0.0]
        for b, (ax, ay, alpha) in enumerate(bodies):
            body = columns[0][0][b].body
            for k in range(3):
                column = columns[k][0][b]
                if body.mass != 0.0:
                    w[k] = w[k] - body.mass * (ax * column.cx.first + ay * column.cy.first)
                if body.inertia != 0.0:
                    w[k] = w[k] - body.inertia * (alpha * column.angle.first)
        for i in range(len(robot.legs)):
            if actuators[i] == 0.0:
                continue
            for k in range(3):
                column_q = _coordinate(columns[k][1], i).first
                w[k] = w[k] - actuators[i] * (coordinates[i] * column_q)
        inertial.append((w[0], w[1], w[2]))
    return (gravity[0], gravity[1], gravity[2]), inertial


def _accelerations(
    robot: Robot,
    mass: MassModel,
    pose: Vector,
    velocity: Vector,
    acceleration: Vector,
    columns: list[tuple[list[_BodyMotion], list[jets.Jet | None]]],
) -> tuple[list[tuple[Any, Any, Any]], list[Any]]:
    """Each body's centre and angular acceleration, and each actuator's ``q''`` (0 where it has
    no moving mass), under the motion ``(velocity, acceleration)``. At rest (``velocity`` the
    zero vector) they are linear in the acceleration, ``J xdd``, from the Jacobian columns
    already evaluated; otherwise one evaluation on jets."""
    if velocity is _ZERO:
        nonzero = [
            k
            for k in range(3)
            if not (isinstance(acceleration[k], float) and acceleration[k] == 0.0)
        ]

        def combined(parts: list[Any]) -> Any:
            total: Any = 0.0
            for k in nonzero:
                total = total + acceleration[k] * parts[k]
            return total

        bodies = [
            (
                combined([c[0][b].cx.first for c in columns]),
                combined([c[0][b].cy.first for c in columns]),
                combined([c[0][b].angle.first for c in columns]),
            )
            for b in range(len(columns[0][0]))
        ]
        coordinates = [
            combined([_coordinate(c[1], i).first for c in columns])
            if columns[0][1][i] is not None
            else 0.0
            for i in range(len(robot.legs))
        ]
        return bodies, coordinates
    moving, qs = _along(robot, mass, pose, velocity, acceleration)
    return (
        [(m.cx.second, m.cy.second, m.angle.second) for m in moving],
        [0.0 if q is None else q.second for q in qs],
    )


def _coordinate(coordinates: list[jets.Jet | None], i: int) -> jets.Jet:
    """Actuator ``i``'s coordinate (evaluated: its moving mass is not 0)."""
    q = coordinates[i]
    assert q is not None
    return q


def _columns(values: Sequence[Any], n: int) -> FloatArray:
    """Numbers of the float evaluator as an ``(n, len(values))`` array."""
    return np.stack([np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)) for v in values], -1)


def _split(array: FloatArray) -> Vector:
    return array[..., 0], array[..., 1], array[..., 2]


def motion_wrench(
    robot: Robot,
    mass: MassModel,
    poses: FloatArray,
    velocities: FloatArray,
    accelerations: FloatArray,
) -> FloatArray:
    """The motion's generalised force on the pose coordinates, ``w_m`` (module docstring).

    The inertial (d'Alembert) and gravity forces of every body, by virtual work with each body's
    Jacobian (:func:`wrench_parts`), as a wrench on the platform's pose coordinates: the
    actuators' efforts of the motion are ``-J^-T w_m`` (the statics'
    ``tau_a = -J^-T (w' + w_m + J_psi^T tau_s)``).

    Parameters
    ----------
    robot : Robot
        The robot.
    mass : MassModel
        Its mass properties and gravity.
    poses, velocities, accelerations : ndarray, shape (N, 3)
        ``x``, ``dx/dt`` and ``d2x/dt2`` [m, rad; /s; /s^2].

    Returns
    -------
    ndarray, shape (N, 3)
        ``w_m`` [N, N, N m].
    """
    poses = np.asarray(poses, dtype=np.float64)
    n = poses.shape[0]
    motion = (_split(np.asarray(velocities, np.float64)), _split(np.asarray(accelerations)))
    gravity, (inertial,) = wrench_parts(robot, mass, _split(poses), [motion])
    return _columns(gravity, n) + _columns(inertial, n)


@dataclass(frozen=True)
class Energies:
    """Kinetic and gravitational potential energy along a motion, each ``(N,)`` [J]."""

    kinetic: FloatArray
    potential: FloatArray


def energies(robot: Robot, mass: MassModel, poses: FloatArray, velocities: FloatArray) -> Energies:
    """Kinetic energy ``sum m |v_c|^2 / 2 + I phi'^2 / 2 + m_a q'^2 / 2`` and the potential of
    gravity ``-sum m g . c - m_a g . u q`` [J] (for the energy balance)."""
    poses = np.asarray(poses, dtype=np.float64)
    zeros = np.zeros_like(poses)
    motions, coordinates = _along(
        robot, mass, _split(poses), _split(np.asarray(velocities, np.float64)), _split(zeros)
    )
    g = np.asarray(mass.gravity, dtype=np.float64)
    kinetic = np.zeros(poses.shape[0])
    potential = np.zeros(poses.shape[0])
    for m in motions:
        kinetic += 0.5 * m.body.mass * (m.cx.first**2 + m.cy.first**2)
        kinetic += 0.5 * m.body.inertia * m.angle.first**2
        potential -= m.body.mass * (g[0] * m.cx.value + g[1] * m.cy.value)
    arch = robot.architecture
    for i, q in enumerate(coordinates):
        if q is None:
            continue
        kinetic += 0.5 * mass.actuators[i] * q.first**2
        axis = arch.actuator_axis(robot.legs[i])
        if axis is not None:
            potential -= mass.actuators[i] * (g[0] * axis[0] + g[1] * axis[1]) * q.value
    return Energies(kinetic, potential)


@dataclass(frozen=True)
class InertiaMatrices:
    """The motion's generalised force split by its dependence on the motion,
    ``w_m = gravity - M xdd - h(xd)`` with ``h_k(xd) = xd^T H_k xd``.

    Attributes
    ----------
    gravity : ndarray, shape (N, 3)
        The gravity wrench [N, N, N m].
    mass : ndarray, shape (N, 3, 3)
        The mass matrix ``M`` in pose coordinates [kg, kg m, kg m^2].
    velocity : ndarray, shape (N, 3, 3, 3)
        ``H_k`` (index ``[n, k, a, b]``), symmetric in ``a, b``.
    """

    gravity: FloatArray
    mass: FloatArray
    velocity: FloatArray


def _polarised_motions() -> list[tuple[Vector, Vector]]:
    """Unit accelerations (``M``'s columns), unit velocities (``H_aa``) and sums of two unit
    velocities (``H_aa + H_bb + 2 H_ab``, polarisation)."""
    pairs = [(a, b) for a in range(3) for b in range(a + 1, 3)]
    summed = [tuple(u + v for u, v in zip(_UNITS[a], _UNITS[b], strict=True)) for a, b in pairs]
    return (
        [(_ZERO, unit) for unit in _UNITS]
        + [(unit, _ZERO) for unit in _UNITS]
        + [(velocity, _ZERO) for velocity in summed]
    )


def inertia_parts(
    robot: Robot, mass: MassModel, pose: Vector
) -> tuple[Vector, list[list[Any]], list[list[list[Any]]]]:
    """The gravity wrench, ``M[k][a]`` and ``H_k[a][b]`` of :class:`InertiaMatrices` in numbers
    of any evaluator (``w_m`` is linear in ``xdd`` and quadratic in ``xd``: unit accelerations
    give ``M``'s columns, polarisation gives ``H``)."""
    gravity, w = wrench_parts(robot, mass, pose, _polarised_motions())
    matrix = [[-w[a][k] for a in range(3)] for k in range(3)]  # M e_a = -inertial(0, e_a)
    diagonal = [[-w[3 + a][k] for k in range(3)] for a in range(3)]  # h(e_a) = H_aa
    velocity: list[list[list[Any]]] = [[[0.0] * 3 for _ in range(3)] for _ in range(3)]
    pairs = [(a, b) for a in range(3) for b in range(a + 1, 3)]
    for k in range(3):
        for a in range(3):
            velocity[k][a][a] = diagonal[a][k]
        for p, (a, b) in enumerate(pairs):  # h(e_a + e_b) = H_aa + H_bb + 2 H_ab
            cross = 0.5 * (-w[6 + p][k] - diagonal[a][k] - diagonal[b][k])
            velocity[k][a][b] = velocity[k][b][a] = cross
    return gravity, matrix, velocity


def inertia_matrices(robot: Robot, mass: MassModel, poses: FloatArray) -> InertiaMatrices:
    """``M``, ``H_k`` and the gravity wrench at poses (:func:`inertia_parts`)."""
    poses = np.asarray(poses, dtype=np.float64)
    n = poses.shape[0]
    gravity, matrix, velocity = inertia_parts(robot, mass, _split(poses))
    return InertiaMatrices(
        _columns(gravity, n),
        np.stack([_columns(row, n) for row in matrix], axis=1),
        np.stack([np.stack([_columns(r, n) for r in rows], 1) for rows in velocity], 1),
    )


@dataclass(frozen=True)
class MotionBounds:
    """Bounds on the platform's motion anywhere in a workspace.

    Attributes
    ----------
    speed : float
        ``||(xd, yd)|| <= speed`` [m/s].
    acceleration : float
        ``||(xdd, ydd)|| <= acceleration`` [m/s^2].
    angular_speed : float
        ``|thetad| <= angular_speed`` [rad/s].
    angular_acceleration : float
        ``|thetadd| <= angular_acceleration`` [rad/s^2].
    """

    speed: float = 0.0
    acceleration: float = 0.0
    angular_speed: float = 0.0
    angular_acceleration: float = 0.0


@dataclass(frozen=True)
class MotionLoad:
    """The motion's worst load on each actuator over motion bounds, split for scaling.

    ``max over the motion set of r_i . w_m`` is bounded by
    ``static + acceleration_part + velocity_part`` (each ``(N, 3)``), so the worst effort of an
    actuator is ``-c_i - h_W(r_i) - (static + acceleration_part + velocity_part)``. Scaling the
    acceleration bounds by ``s`` scales ``acceleration_part`` by ``s``; the speed bounds by
    ``s`` scale ``velocity_part`` by ``s^2``.
    """

    static: FloatArray
    acceleration: FloatArray
    velocity: FloatArray

    @property
    def total(self) -> FloatArray:
        """The bound at the given motion bounds [N or N m]."""
        return self.static + self.acceleration + self.velocity


def bound_load_parts(
    robot: Robot, mass: MassModel, pose: Vector, rows: Sequence[Vector], bounds: MotionBounds
) -> list[tuple[Any, Any, Any]]:
    """:func:`motion_bound_load` per actuator, ``(static, acceleration, velocity)``, in numbers
    of any evaluator (``rows[i]`` the row ``r_i`` of ``J^-T``). The largest eigenvalue of the
    symmetric 2 x 2 ``A`` is ``(A_00 + A_11)/2 + hypot((A_00 - A_11)/2, A_01)``."""
    gravity, matrix, velocity = inertia_parts(robot, mass, pose)
    out = []
    for r in rows:
        static = _dot(r, gravity)
        mr = [sum(matrix[k][a] * r[k] for k in range(3)) for a in range(3)]  # (M^T r)_a
        acceleration = bounds.acceleration * numeric.hypot(mr[0], mr[1]) + (
            bounds.angular_acceleration * numeric.absolute(mr[2])
        )
        h = [[-sum(r[k] * velocity[k][a][b] for k in range(3)) for b in range(3)] for a in range(3)]
        top = 0.5 * (h[0][0] + h[1][1]) + numeric.hypot(0.5 * (h[0][0] - h[1][1]), h[0][1])
        speed = (
            bounds.speed**2 * numeric.maximum(top, 0.0)
            + 2.0 * bounds.speed * bounds.angular_speed * numeric.hypot(h[0][2], h[1][2])
            + bounds.angular_speed**2 * numeric.maximum(h[2][2], 0.0)
        )
        out.append((static, acceleration, speed))
    return out


def motion_bound_load(
    robot: Robot,
    mass: MassModel,
    poses: FloatArray,
    rows: FloatArray,
    bounds: MotionBounds,
) -> MotionLoad:
    """The worst of ``r_i . w_m`` over every motion within the bounds, per pose and actuator
    (actuator i's effort is ``-c_i - r_i . w' - r_i . w_m``, so this is the motion's share of
    its worst case).

    With ``w_m = gravity - M xdd - h(xd)``, ``r . w_m = r . gravity - (M^T r) . xdd -
    xd^T H_r xd``, ``H_r = sum_k r_k H_k``. The acceleration term's maximum over the bounds is
    exact (the support of a disk times an interval, a symmetric set): ``acceleration
    ||(M^T r)_xy|| + angular_acceleration |(M^T r)_theta|``. The velocity term is bounded from
    above (not exact: each part at its own worst): with ``-H_r = [[A, b], [b^T, c]]``,
    ``speed^2 max(lambda_max(A), 0) + 2 speed angular_speed ||b|| + angular_speed^2 max(c, 0)``.
    Velocities and accelerations are independent within the bounds. Written once
    (:func:`bound_load_parts`) for the sampled check and the certifier.

    Parameters
    ----------
    rows : ndarray, shape (N, 3, 3)
        Rows ``r_i`` of ``J^-T`` [1/m or 1, ...].
    """
    poses = np.asarray(poses, dtype=np.float64)
    n = poses.shape[0]
    rows = np.asarray(rows, dtype=np.float64)
    parts = bound_load_parts(
        robot, mass, _split(poses), [_split(rows[:, i]) for i in range(3)], bounds
    )
    static, acceleration, speed = (_columns([p[j] for p in parts], n) for j in range(3))
    return MotionLoad(static, acceleration, speed)


@dataclass(frozen=True)
class Motion:
    """A robot's mass and how it moves over a task: what the certifier encloses of the motion.

    Attributes
    ----------
    mass : MassModel
        The mass properties and gravity.
    law : TimeLaw or None
        A timed path's time law; the distance along the path is ``s = u length`` for the
        path's one piece (a circle or a segment) and its parameter ``u`` in [0, 1].
    length : float
        The timed path's length [m].
    bounds : MotionBounds or None
        A workspace's motion bounds. With neither, the weight alone, unless the path's pieces
        are timed themselves (a CSV path with a ``t`` column: ``cubic`` pieces, each over its
        duration; the certifier reads that from the pieces).
    """

    mass: MassModel
    law: TimeLaw | None = None
    length: float = 0.0
    bounds: MotionBounds | None = None

    def factors(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """A timed path's ``(v^2, a)`` at path parameters ``u`` (floats) [m^2/s^2, m/s^2]."""
        assert self.law is not None
        _, speed, acceleration = self.law.at(self.law.time_at(np.asarray(u) * self.length))
        return speed * speed, acceleration

    def factor_ranges(self, low: FloatArray, high: FloatArray) -> tuple[Interval, Interval]:
        """Enclosures of ``(v^2, a)`` while ``u`` runs over ``[low, high]``
        (:meth:`TimeLaw.ranges <preloadcli.core.timing.TimeLaw.ranges>`)."""
        assert self.law is not None
        v_lo, v_hi, a_lo, a_hi = self.law.ranges(low * self.length, high * self.length)
        speed = Interval(np.maximum(v_lo, 0.0), np.maximum(v_hi, 0.0))
        return intervals.square(speed), Interval(a_lo, a_hi)


def worst_loads(
    motion: Motion,
    robot: Robot,
    pose: Vector,
    rows: Sequence[Vector],
    path: tuple[Vector, Vector] | None = None,
    factors: tuple[Any, Any] | None = None,
) -> list[Any]:
    """Each actuator's worst motion load ``r_i . w_m`` (its effort is lowered by it), in numbers
    of any evaluator, as :mod:`preloadcli.analysis.motion` computes it at samples:

    - timed path: ``r . gravity + max(0, a r . w(0, T) + v^2 r . w(T, K))`` with ``T`` and ``K``
      the path's ``dx/ds`` and ``d2x/ds2`` (``path``) and ``factors = (v^2, a)`` of the time
      law there (the maximum with 0: the law run ``k`` times faster, ``k`` in [0, 1], scales
      the inertial part by ``k^2``); with ``factors`` None, ``path`` is the motion itself,
      ``(xd, xdd)``: ``r . gravity + max(0, r . w(xd, xdd))`` (a timed CSV path);
    - motion bounds: :func:`bound_load_parts`, ``static + acceleration + velocity``;
    - neither: the weight, ``r . gravity``.

    Where ``factors`` are Intervals (the ranges over a box), the result encloses the load at
    every point of the box whatever the speed and the acceleration within those ranges.
    """
    if motion.bounds is not None:
        parts = bound_load_parts(robot, motion.mass, pose, rows, motion.bounds)
        return [static + acceleration + speed for static, acceleration, speed in parts]
    if path is None:
        gravity, _ = wrench_parts(robot, motion.mass, pose, ())
        return [_dot(r, gravity) for r in rows]
    if factors is None:
        gravity, (inertial,) = wrench_parts(robot, motion.mass, pose, [path])
        return [_dot(r, gravity) + numeric.maximum(_dot(r, inertial), 0.0) for r in rows]
    tangent, curvature = path
    gravity, (along, turning) = wrench_parts(
        robot, motion.mass, pose, [(_ZERO, tangent), (tangent, curvature)]
    )
    squared, acceleration = factors
    out = []
    for r in rows:
        scaled = _dot(r, along) * acceleration + _dot(r, turning) * squared
        out.append(_dot(r, gravity) + numeric.maximum(scaled, 0.0))
    return out


def _dot(r: Vector, w: Vector) -> Any:
    """``r . w`` of two 3-vectors of any evaluator's numbers."""
    return r[0] * w[0] + r[1] * w[1] + r[2] * w[2]
