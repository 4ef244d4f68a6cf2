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

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from preloadcli.core.architecture import Architecture, FloatArray, Leg, LegState, Number


@dataclass(frozen=True)
class RprLeg(Leg):
    """A 3-RPR leg.

    Attributes
    ----------
    base_x, base_y : float
        The base pivot ``A_i`` [m].
    """


class Rpr(Architecture):
    """The 3-RPR architecture (module docstring)."""

    name: ClassVar[str] = "3-RPR"
    actuator = "prismatic"
    actuator_name: ClassVar[str] = "leg actuator"
    spring_locations: ClassVar[tuple[str, ...]] = ("platform", "base")

    def leg(self, xp: Any, cx: Number, cy: Number, leg: Any, location: str) -> LegState:
        """The leg's length, direction and gradients (module docstring)."""
        dx = cx - leg.base_x
        dy = cy - leg.base_y
        squared = dx * dx + dy * dy
        q = xp.sqrt(squared)
        dq_x = dx / q
        dq_y = dy / q
        dpsi_x = -dy / squared
        dpsi_y = dx / squared
        if location == "base":
            return LegState(q, dq_x, dq_y, dx, dy, dpsi_x, dpsi_y, 0, squared, q)
        return LegState(q, dq_x, dq_y, -dx, -dy, dpsi_x, dpsi_y, 1, squared, q)

    def leg_points(self, cx: FloatArray, cy: FloatArray, leg: Any) -> FloatArray:
        """``A_i`` and ``C_i``, ``(N, 2, 2)``."""
        a = np.broadcast_to(np.array([leg.base_x, leg.base_y], dtype=np.float64), cx.shape + (2,))
        return np.stack([a, np.stack([cx, cy], -1)], axis=-2)


#: The 3-RPR architecture.
RPR = Rpr()
