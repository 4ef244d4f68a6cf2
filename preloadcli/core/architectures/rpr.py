"""The 3-RPR: a passive revolute joint on the base, an actuated prismatic leg (a lead screw),
a passive revolute joint on the platform.

Leg i: the base pivot ``A_i`` and the platform joint ``C_i``; the actuated coordinate is the
leg's length ``q_i = |C_i - A_i|``, so with ``d = C_i - A_i``

    dq_i/dC_i = d / q_i,      d angle(d)/dC_i = (-d_y, d_x) / q_i^2

Springs (angles counterclockwise): ``platform``: ``psi_i = angle(A_i - C_i) - theta``;
``base``: ``psi_i = angle(C_i - A_i)``. Every ``C_i`` other than ``A_i`` is reachable (stroke
limits apart), and a leg has no singularity of its own.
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
    Number,
)


@dataclass(frozen=True)
class RprLeg(Leg):
    """A 3-RPR leg.

    Attributes
    ----------
    base_x, base_y : float
        The base pivot ``A_i`` [m].
    """


def _leg_vector(xp: Any, cx: Number, cy: Number, base_x: Number, base_y: Number) -> tuple:
    """``d = C - A``, ``|d|^2``, ``q = |d|``, ``dq/dC`` and ``d angle(d)/dC``."""
    dx = cx - base_x
    dy = cy - base_y
    squared = dx * dx + dy * dy
    q = xp.sqrt(squared)
    return dx, dy, squared, q, dx / q, dy / q, -dy / squared, dx / squared


def platform_spring_leg(
    xp: Any, cx: Number, cy: Number, base_x: Number, base_y: Number
) -> tuple[Number, ...]:
    """The leg with its spring at the platform, ``psi = angle(A - C) - theta``."""
    dx, dy, squared, q, dq_x, dq_y, dpsi_x, dpsi_y = _leg_vector(xp, cx, cy, base_x, base_y)
    return q, dq_x, dq_y, -dx, -dy, dpsi_x, dpsi_y, 1, squared, q


def base_spring_leg(
    xp: Any, cx: Number, cy: Number, base_x: Number, base_y: Number
) -> tuple[Number, ...]:
    """The leg with its spring at the base, ``psi = angle(C - A)``."""
    dx, dy, squared, q, dq_x, dq_y, dpsi_x, dpsi_y = _leg_vector(xp, cx, cy, base_x, base_y)
    return q, dq_x, dq_y, dx, dy, dpsi_x, dpsi_y, 0, squared, q


class Rpr(Architecture):
    """The 3-RPR architecture (module docstring)."""

    name: ClassVar[str] = "3-RPR"
    actuator = "prismatic"
    actuator_name: ClassVar[str] = "leg actuator"
    parameters: ClassVar[tuple[str, ...]] = ("base_x", "base_y")
    leg_functions: ClassVar[Mapping[str, LegFunction]] = {
        "platform": platform_spring_leg,
        "base": base_spring_leg,
    }
    spring_locations: ClassVar[tuple[str, ...]] = tuple(leg_functions)
    leg_type = RprLeg
    leg_fields: ClassVar[tuple[LegField, ...]] = (
        LegField("base", "point", "The passive base pivot A [m].", tolerance=BASE_TOLERANCE),
        ANCHOR,
        LegField(
            "stroke",
            "length_range",
            "Optional limits [min, max] of the leg length q = |C - A| [m].",
        ),
    )
    leg_doc: ClassVar[str] = (
        "A 3-RPR leg: a passive base pivot, an actuated prismatic leg, a platform joint."
    )
    robot_doc: ClassVar[str] = (
        "A 3-RPR robot: three legs, each a prismatic actuator between two pivots."
    )
    model_name: ClassVar[str] = "Rpr"
    link_names: ClassVar[tuple[str, ...]] = ("cylinder", "piston")

    def actuator_point(self, points: FloatArray) -> FloatArray:
        """The middle of the prismatic leg."""
        return points.mean(axis=0)

    def link_frames(
        self, xp: Any, cx: Number, cy: Number, leg: Any
    ) -> tuple[Number, tuple[Frame, ...]]:
        """``q`` (the leg's length), the cylinder at A and the piston at C."""
        state = platform_spring_leg(xp, cx, cy, leg.base_x, leg.base_y)
        q, ax, ay = state[0], state[3], state[4]  # A - C
        towards_c = xp.arctan2(-ay, -ax)
        return q, (
            (leg.base_x + 0.0 * cx, leg.base_y + 0.0 * cy, towards_c),
            (cx, cy, xp.arctan2(ay, ax)),
        )

    def leg_points(self, cx: FloatArray, cy: FloatArray, leg: Any) -> FloatArray:
        """``A_i`` and ``C_i``, ``(N, 2, 2)``."""
        a = np.broadcast_to(np.array([leg.base_x, leg.base_y], dtype=np.float64), cx.shape + (2,))
        return np.stack([a, np.stack([cx, cy], -1)], axis=-2)


#: The 3-RPR architecture.
RPR = Rpr()
