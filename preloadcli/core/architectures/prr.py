"""The 3-PRR: an actuated slider on a line of the base, a passive revolute joint on the slider,
a leg of fixed length to a passive revolute joint on the platform (the paper's robot).

Leg i (``design/conventions.md``; Fig. 3 of the paper is not in its text): the slider line
passes through ``b_i`` along the unit vector ``u_i`` (angle ``beta_i``); the slider joint is
``S_i = b_i + q_i u_i``; the leg ``S_i - C_i`` has length ``l_i`` (Eq. 8). With ``d = C_i - b_i``
and ``n_i = z x u_i``, the inverse kinematics is

    q_i = d . u_i + s_i sqrt(l_i^2 - (d . n_i)^2)                         (Eq. 8 solved for q)

with ``s_i`` the working mode (the paper's robot: -1 on every leg). Differentiating
``|b_i + q_i u_i - C_i|^2 = l_i^2`` gives ``(S_i - C_i) . (u_i dq_i - dC_i) = 0``, so

    dq_i/dC_i = (S_i - C_i) / ((S_i - C_i) . u_i)                         (B^-1 A, Eqs. 3-6)

The spring at the platform joint measures ``psi_i = angle(S_i - C_i) - theta`` (the paper's
relative angle of Eq. 8 up to the constant ``(i - 1) 120 deg``), and with ``s = S_i - C_i``,
``d angle(s) = (s x ds) / l^2``, ``ds = u dq - dC``:

    d angle(s)/dC_i = ((s x u) dq/dC_i + (s_y, -s_x)) / l_i^2             (Eq. 9, leg-normal form)

Deviation from the paper, declared: Eqs. 10-12 write ``J_psi_q`` with the x-components of the
leg equation only and divide by ``sin(phi_i)``, which is zero when a leg is horizontal; the form
here is defined at every pose where the leg is not perpendicular to its slider and equals
Eqs. 9-12 wherever those are defined (:func:`spring_jacobian_eqs_9_to_12`, tested).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from preloadcli.core.architecture import (
    ANCHOR,
    BASE_TOLERANCE,
    Architecture,
    FloatArray,
    Frame,
    Leg,
    LegField,
    LegFunction,
    LegState,
    Number,
    Robot,
    Shorthand,
)


@dataclass(frozen=True)
class PrrLeg(Leg):
    """A 3-PRR leg.

    Attributes
    ----------
    base_x, base_y : float
        A point ``b_i`` of the slider line, the origin of ``q_i`` [m].
    direction : float
        Angle ``beta_i`` of the slider direction ``u_i`` from the base x axis [rad].
    length : float
        Leg length ``l_i`` from the slider joint to the platform joint [m].
    working_mode : int
        ``s_i`` in {-1, +1}: the branch of the inverse kinematics.
    """

    direction: Number = 0.0
    length: Number = 1.0
    working_mode: int = -1


def _spring_gradient(
    sx: Number, sy: Number, ux: Number, uy: Number, t: Number, length: Number
) -> tuple[Number, Number, Number, Number]:
    """``dq/dC`` and ``d angle(s)/dC`` for leg vector ``s = S - C`` and ``t = s . u``."""
    dq_x = sx / t  # dq/dC = s / (s . u)
    dq_y = sy / t
    cross = sx * uy - sy * ux  # (s x u)_z
    inv_l2 = 1.0 / (length * length)
    return dq_x, dq_y, (cross * dq_x + sy) * inv_l2, (cross * dq_y - sx) * inv_l2


def slider_leg(
    xp: Any,
    cx: Number,
    cy: Number,
    base_x: Number,
    base_y: Number,
    direction: Number,
    length: Number,
    working_mode: Number,
) -> tuple[Number, ...]:
    """Inverse kinematics of one leg and its gradients (module docstring), as
    :class:`~preloadcli.core.architecture.LegState`'s fields."""
    ux, uy = xp.cos(direction), xp.sin(direction)
    dx = cx - base_x  # d = C - b
    dy = cy - base_y
    along = dx * ux + dy * uy  # d . u
    normal = dy * ux - dx * uy  # d . n, n = z x u = (-u_y, u_x)
    reach = length * length - normal * normal
    root = xp.sqrt(reach)
    q = along + working_mode * root  # Eq. 8 solved for q
    sx = q * ux - dx  # s = S - C = q u - d
    sy = q * uy - dy
    t = working_mode * root  # s . u = q - d . u
    dq_x, dq_y, dpsi_x, dpsi_y = _spring_gradient(sx, sy, ux, uy, t, length)
    return q, dq_x, dq_y, sx, sy, dpsi_x, dpsi_y, 1, reach, t


class Prr(Architecture):
    """The 3-PRR architecture (module docstring)."""

    name: ClassVar[str] = "3-PRR"
    actuator = "prismatic"
    actuator_name: ClassVar[str] = "slider"
    parameters: ClassVar[tuple[str, ...]] = (
        "base_x",
        "base_y",
        "direction",
        "length",
        "working_mode",
    )
    leg_functions: ClassVar[Mapping[str, LegFunction]] = {"platform": slider_leg}
    spring_locations: ClassVar[tuple[str, ...]] = tuple(leg_functions)
    leg_type = PrrLeg
    leg_fields: ClassVar[tuple[LegField, ...]] = (
        LegField(
            "base",
            "point",
            "A point of the slider line, the origin of the slider position q [m].",
            tolerance=BASE_TOLERANCE,
        ),
        ANCHOR,
        LegField(
            "direction",
            "angle",
            "Direction of the slider line from the base x axis; q grows along it [rad].",
            tolerance="Each slider line's direction [rad].",
        ),
        LegField(
            "length",
            "length",
            "Leg length, from the slider joint to the platform joint [m].",
            tolerance="Each leg's length, slider joint to platform joint [m].",
        ),
        LegField(
            "working_mode",
            "sign",
            "Inverse-kinematics branch (design/conventions.md; the paper's robot: -1).",
            default=-1,
        ),
        LegField("stroke", "position_range", "Optional slider travel limits [min, max] of q [m]."),
    )
    leg_doc: ClassVar[str] = (
        "A 3-PRR leg: a slider on a line of the base, a leg of fixed length to the platform."
    )
    robot_doc: ClassVar[str] = "A general 3-PRR: three legs, each a slider on its own line."
    model_name: ClassVar[str] = "Prr"
    link_names: ClassVar[tuple[str, ...]] = ("leg",)
    #: The order the tolerances had before the registry (the certifier's parameters, the
    #: sampled robots' draws): the leg's length before its slider's direction.
    tolerance_order: ClassVar[tuple[str, ...] | None] = ("base", "anchor", "length", "direction")
    # shorthand: set below, once PaperShorthand is defined

    def reach(self, leg: Any, stroke: tuple[float, float] | None) -> float:
        """The leg's length plus the stroke's farther end [m]."""
        return float(leg.length) + super().reach(leg, stroke)

    def rail(self, leg: Any, stroke: tuple[float, float] | None, q: float) -> FloatArray | None:
        """The slider's stroke on its line (without a stroke: +-(|q| + the leg's length))."""
        u = np.array([np.cos(leg.direction), np.sin(leg.direction)])
        if stroke is None:
            half = abs(q) + float(leg.length)
            stroke = (-half, half)
        base = np.array([float(leg.base_x), float(leg.base_y)])
        return np.array([base + stroke[0] * u, base + stroke[1] * u])

    def link_frames(
        self, xp: Any, cx: Number, cy: Number, leg: Any
    ) -> tuple[Number, tuple[Frame, ...]]:
        """``q`` and the leg S -> C (its frame at S, x towards C)."""
        state = slider_leg(
            xp, cx, cy, leg.base_x, leg.base_y, leg.direction, leg.length, leg.working_mode
        )
        q, sx, sy = state[0], state[3], state[4]  # s = S - C
        return q, ((cx + sx, cy + sy, xp.arctan2(-sy, -sx)),)

    def actuator_axis(self, leg: Any) -> tuple[float, float] | None:
        """The slider's direction: its carriage's weight acts along it."""
        return float(np.cos(leg.direction)), float(np.sin(leg.direction))

    def leg_from_angle(self, xp: Any, cx: Number, cy: Number, leg: Any, phi: Number) -> LegState:
        """The leg's state with its direction given (``phi = angle(S - C)``) instead of solved.

        For the integrated-psi diagnostic (``design/conventions.md``, "How close"): the slider
        position is the projection of ``S = C + l (cos phi, sin phi)`` on the slider line, so
        the loop need not close exactly.
        """
        ux, uy = xp.cos(leg.direction), xp.sin(leg.direction)
        sx = leg.length * xp.cos(phi)
        sy = leg.length * xp.sin(phi)
        q = (cx + sx - leg.base_x) * ux + (cy + sy - leg.base_y) * uy
        t = sx * ux + sy * uy
        dq_x, dq_y, dpsi_x, dpsi_y = _spring_gradient(sx, sy, ux, uy, t, leg.length)
        normal = (cy - leg.base_y) * ux - (cx - leg.base_x) * uy
        reach = leg.length * leg.length - normal * normal
        return LegState(q, dq_x, dq_y, sx, sy, dpsi_x, dpsi_y, 1, reach, t)

    def reach_detail(self, leg: Any, joint: FloatArray) -> str:
        """The platform joint's distance from the slider line against the leg's length."""
        normal = (joint[1] - leg.base_y) * np.cos(leg.direction) - (joint[0] - leg.base_x) * np.sin(
            leg.direction
        )
        return (
            f"its platform joint is {abs(normal) * 1e3:.3f} mm from the slider line; the leg is "
            f"{leg.length * 1e3:.3f} mm long"
        )

    def leg_points(self, cx: FloatArray, cy: FloatArray, leg: Any) -> FloatArray:
        """The slider joint ``S_i`` and the platform joint ``C_i``, ``(N, 2, 2)``."""
        state = self.leg(np, cx, cy, leg, "platform")
        return np.stack(
            [np.stack([cx + state.spring_x, cy + state.spring_y], -1), np.stack([cx, cy], -1)],
            axis=-2,
        )


#: The 3-PRR architecture.
PRR = Prr()


def spring_jacobian_eqs_9_to_12(
    j: FloatArray, phi: FloatArray, theta: FloatArray, platform_radius: float, length: float
) -> FloatArray:
    """``J_psi_q`` exactly as printed for the paper's symmetric robot, Eqs. 9-12.

    ``J_psi_q = J_psi_q1^-1 (J_psi_q2 - J_psi_q3 J^-1)``, kept as a second method for the
    tests. ``phi`` ``(N, 3)`` are the leg angles ``angle(S_i - M_i)``, ``theta`` ``(N,)``. It
    divides by ``sin(phi_i)`` (Eq. 10) and is undefined where a leg is horizontal. Slider
    directions beta = -120, 0, +120 deg and joint angles alpha = 150, 270, 30 deg (Eq. 12).
    """
    beta = np.deg2rad([-120.0, 0.0, 120.0])
    alpha = np.deg2rad([150.0, 270.0, 30.0])
    j1 = -length * np.sin(phi)  # Eq. 10 (diagonal)
    j2 = np.cos(beta)  # Eq. 11 (diagonal)
    j3 = np.zeros_like(j)
    j3[:, :, 0] = 1.0
    j3[:, :, 2] = -(platform_radius * np.sin(theta[:, None] + alpha) + length * np.sin(phi))
    j3_jinv = np.swapaxes(np.linalg.solve(np.swapaxes(j, -1, -2), np.swapaxes(j3, -1, -2)), -1, -2)
    idx = np.arange(3)
    inner = -j3_jinv
    inner[:, idx, idx] += j2
    return inner / j1[..., None]  # Eq. 9


#: Angular positions of the platform joints M_1..M_3 in the platform frame [deg] (Eq. 12).
SYMMETRIC_JOINT_ANGLES = (150.0, 270.0, 30.0)


def symmetric_legs(
    base_radius: float,
    platform_radius: float,
    leg_length: float,
    working_mode: tuple[int, int, int] = (-1, -1, -1),
) -> tuple[PrrLeg, PrrLeg, PrrLeg]:
    """The paper's symmetric 3-PRR (equilateral base and platform, equal legs) as three legs.

    ``design/conventions.md``: base vertices ``V_k = R_b (cos(90 + 120 k), sin(90 + 120 k))``
    [deg]; leg i slides on the side ``V_{i-1} -> V_i`` (beta = -120, 0, +120 deg), ``q_i``
    measured from the side's midpoint; platform joints at ``r (cos alpha_i, sin alpha_i)``,
    alpha = 150, 270, 30 deg.
    """
    angles = np.deg2rad(90.0 + 120.0 * np.arange(3))
    vertices = base_radius * np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    ends = np.roll(vertices, -1, axis=0)  # V_i for leg i = 1, 2, 3 (start V_{i-1})
    mids = 0.5 * (vertices + ends)
    sides = ends - vertices
    joints = np.deg2rad(SYMMETRIC_JOINT_ANGLES)
    return tuple(  # type: ignore[return-value]
        PrrLeg(
            base_x=float(mids[i, 0]),
            base_y=float(mids[i, 1]),
            anchor_x=float(platform_radius * np.cos(joints[i])),
            anchor_y=float(platform_radius * np.sin(joints[i])),
            direction=float(np.arctan2(sides[i, 1], sides[i, 0])),
            length=float(leg_length),
            working_mode=int(working_mode[i]),
        )
        for i in range(3)
    )


def symmetric_robot(
    base_radius: float,
    platform_radius: float,
    leg_length: float,
    working_mode: tuple[int, int, int] = (-1, -1, -1),
) -> Robot:
    """The paper's symmetric 3-PRR (:func:`symmetric_legs`) with springs at the platform."""
    return Robot(PRR, symmetric_legs(base_radius, platform_radius, leg_length, working_mode))


class PaperShorthand(Shorthand):
    """The paper's symmetric 3-PRR by its radii and leg length (:func:`symmetric_legs`)."""

    fields: ClassVar[tuple[LegField, ...]] = (
        LegField("base_radius", "length", "Circumradius of the equilateral base triangle [m]."),
        LegField(
            "platform_radius",
            "length",
            "Circumradius of the equilateral platform triangle [m]; less than half base_radius.",
        ),
        LegField(
            "leg_length",
            "length",
            "Length of each leg, from the slider joint to the platform joint [m].",
        ),
        LegField(
            "stroke", "position_range", "Optional slider travel limits [min, max] of every leg [m]."
        ),
    )
    tolerances: ClassVar[tuple[LegField, ...]] = (
        LegField(
            "base_radius",
            "length",
            "",
            tolerance="Shorthand: each slider line moves along its normal by up to half this "
            "(the base triangle's inradius is half its circumradius) [m].",
        ),
        LegField(
            "platform_radius",
            "length",
            "",
            tolerance="Shorthand: each platform joint moves radially by up to this [m].",
        ),
        LegField("leg_length", "length", "", tolerance="Shorthand: each leg's length [m]."),
    )
    doc: ClassVar[str] = (
        "The paper's symmetric 3-PRR, by its shorthand (equilateral base and platform, equal "
        "legs); it expands to three legs (design/conventions.md)."
    )
    outline_words: ClassVar[str] = "the base triangle (the whole reachable workspace)"

    def legs(self, values: Mapping[str, Any]) -> tuple[PrrLeg, PrrLeg, PrrLeg]:
        """:func:`symmetric_legs` of the values."""
        return symmetric_legs(
            values["base_radius"],
            values["platform_radius"],
            values["leg_length"],
            values["working_mode"],
        )

    def check(self, values: Mapping[str, Any]) -> tuple[str, str] | None:
        """The platform must fit the base: ``platform_radius < base_radius / 2``."""
        base, platform = values.get("base_radius"), values.get("platform_radius")
        if base is not None and platform is not None and not platform < base / 2.0:
            return "platform_radius", (
                f"must be < robot.base_radius / 2 = {base / 2.0:g} m "
                f"(the base triangle's inradius) for the platform to fit the base, "
                f"got {platform:g} m"
            )
        return None

    def tolerance_shifts(
        self, name: str, width: float, legs: tuple[Leg, Leg, Leg]
    ) -> tuple[tuple[tuple[str, float], ...], ...]:
        """``base_radius``: each slider line along its outward normal by half the width (the
        inradius is half the circumradius); ``platform_radius``: each platform joint
        radially; ``leg_length``: each leg's length."""
        shifts: list[tuple[tuple[str, float], ...]] = []
        for leg in legs:
            if name == "base_radius":
                normal = np.array([leg.base_x, leg.base_y])  # the side midpoint: outward normal
                normal = normal / np.linalg.norm(normal)
                half = 0.5 * width  # the inradius is half the circumradius
                shifts.append((("base_x", normal[0] * half), ("base_y", normal[1] * half)))
            elif name == "platform_radius":
                radial = np.array([leg.anchor_x, leg.anchor_y])
                radial = width * radial / np.linalg.norm(radial)
                shifts.append((("anchor_x", radial[0]), ("anchor_y", radial[1])))
            elif name == "leg_length":
                shifts.append((("length", width),))
            else:
                raise ValueError(f"the 3-PRR shorthand has no tolerance {name!r}")
        return tuple(shifts)

    def base_outline(self, values: Mapping[str, Any]) -> FloatArray:
        """The base triangle ``V_k = R_b (cos(90 + 120 k), sin(90 + 120 k))`` [deg]."""
        angles = np.deg2rad(90.0 + 120.0 * np.arange(3))
        return float(values["base_radius"]) * np.stack([np.cos(angles), np.sin(angles)], axis=-1)


Prr.shorthand = PaperShorthand()
