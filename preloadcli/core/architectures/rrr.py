"""The 3-RRR: an actuated revolute joint on the base (a geared motor), a proximal link, a
passive elbow, a distal link to a passive revolute joint on the platform.

Leg i: the actuated joint ``A_i``, the elbow ``B_i = A_i + L1 (cos q_i, sin q_i)``, the platform
joint ``C_i`` with ``|C_i - B_i| = L2``; ``q_i`` is the absolute angle of ``A_i -> B_i`` from the
base x axis. With ``d = C_i - A_i``, ``D = |d|`` and ``cos g = (L1^2 + D^2 - L2^2) / (2 L1 D)``
(law of cosines), the elbow is ``d`` turned by ``m_i g``, scaled to ``L1``:

    B_i - A_i = L1 (cos g d/D + m_i sin g (z x d)/D)

where the working mode ``m_i`` is +1 when ``B_i`` lies to the left of the directed line
``A_i -> C_i`` and -1 to the right. With ``v = B_i - A_i`` and ``w = C_i - B_i``,
differentiating ``|C_i - B_i(q_i)|^2 = L2^2`` gives ``w . (dC - (z x v) dq) = 0``:

    dq_i/dC_i = w / (v x w)

and ``d angle(w) = (w x dw) / L2^2`` with ``dw = dC - (z x v) dq``:

    d angle(w)/dC_i = ((-w_y, w_x) - (w . v) dq/dC_i) / L2^2

Springs (angles counterclockwise): ``platform``: ``psi_i = angle(B_i - C_i) - theta``;
``elbow``: ``psi_i = angle(C_i - B_i) - angle(B_i - A_i)``. ``v x w`` vanishes where the two
links are aligned (the leg's own singularity at the edge of its reach).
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
class RrrLeg(Leg):
    """A 3-RRR leg.

    Attributes
    ----------
    base_x, base_y : float
        The actuated joint ``A_i`` [m].
    proximal, distal : float
        Link lengths ``L1 = |B_i - A_i|`` and ``L2 = |C_i - B_i|`` [m].
    working_mode : int
        +1: the elbow to the left of ``A_i -> C_i``; -1: to the right.
    """

    proximal: Number = 1.0
    distal: Number = 1.0
    working_mode: int = 1


def _elbow(
    xp: Any,
    cx: Number,
    cy: Number,
    base_x: Number,
    base_y: Number,
    proximal: Number,
    distal: Number,
    working_mode: Number,
) -> tuple[Number, ...]:
    """``d``, ``v = B - A`` and the reach ``1 - cos^2 g``."""
    l1, l2 = proximal, distal
    dx = cx - base_x
    dy = cy - base_y
    dd = dx * dx + dy * dy  # D^2
    dist = xp.sqrt(dd)
    cos_g = (l1 * l1 + dd - l2 * l2) / (2.0 * l1 * dist)  # law of cosines
    reach = 1.0 - cos_g * cos_g
    sin_g = working_mode * xp.sqrt(reach)
    scale = l1 / dist
    vx = scale * (cos_g * dx - sin_g * dy)  # d turned by m g, length L1
    vy = scale * (cos_g * dy + sin_g * dx)
    return dx, dy, vx, vy, reach


def _links(
    xp: Any,
    cx: Number,
    cy: Number,
    base_x: Number,
    base_y: Number,
    proximal: Number,
    distal: Number,
    working_mode: Number,
) -> tuple[Number, ...]:
    """Inverse kinematics of one leg and its gradients (module docstring): ``q``, ``v``,
    ``w``, ``v x w``, ``v . w``, ``dq/dC``, ``d angle(w)/dC`` and the reach."""
    dx, dy, vx, vy, reach = _elbow(xp, cx, cy, base_x, base_y, proximal, distal, working_mode)
    wx = dx - vx  # w = C - B
    wy = dy - vy
    t = vx * wy - vy * wx  # v x w
    dq_x = wx / t
    dq_y = wy / t
    inv_l2 = 1.0 / (distal * distal)
    dot = wx * vx + wy * vy
    dw_x = (-wy - dot * dq_x) * inv_l2  # d angle(w) / dC
    dw_y = (wx - dot * dq_y) * inv_l2
    q = xp.arctan2(vy, vx)
    return q, wx, wy, t, dot, dq_x, dq_y, dw_x, dw_y, reach


def platform_spring_leg(
    xp: Any,
    cx: Number,
    cy: Number,
    base_x: Number,
    base_y: Number,
    proximal: Number,
    distal: Number,
    working_mode: Number,
) -> tuple[Number, ...]:
    """The leg with its spring at the platform, ``psi = angle(B - C) - theta``."""
    q, wx, wy, t, _, dq_x, dq_y, dw_x, dw_y, reach = _links(
        xp, cx, cy, base_x, base_y, proximal, distal, working_mode
    )
    return q, dq_x, dq_y, -wx, -wy, dw_x, dw_y, 1, reach, t


def elbow_spring_leg(
    xp: Any,
    cx: Number,
    cy: Number,
    base_x: Number,
    base_y: Number,
    proximal: Number,
    distal: Number,
    working_mode: Number,
) -> tuple[Number, ...]:
    """The leg with its spring at the elbow, ``psi = angle(w) - angle(v)``: the angle of
    ``(v . w, v x w)``."""
    q, _, _, t, dot, dq_x, dq_y, dw_x, dw_y, reach = _links(
        xp, cx, cy, base_x, base_y, proximal, distal, working_mode
    )
    return q, dq_x, dq_y, dot, t, dw_x - dq_x, dw_y - dq_y, 0, reach, t


class Rrr(Architecture):
    """The 3-RRR architecture (module docstring)."""

    name: ClassVar[str] = "3-RRR"
    actuator = "revolute"
    actuator_name: ClassVar[str] = "motor"
    parameters: ClassVar[tuple[str, ...]] = (
        "base_x",
        "base_y",
        "proximal",
        "distal",
        "working_mode",
    )
    leg_functions: ClassVar[Mapping[str, LegFunction]] = {
        "platform": platform_spring_leg,
        "elbow": elbow_spring_leg,
    }
    spring_locations: ClassVar[tuple[str, ...]] = tuple(leg_functions)
    leg_type: ClassVar[type[Leg]] = RrrLeg
    leg_fields: ClassVar[tuple[LegField, ...]] = (
        LegField("base", "point", "The actuated revolute joint A [m].", tolerance=BASE_TOLERANCE),
        ANCHOR,
        LegField(
            "proximal",
            "length",
            "Length of the proximal link A -> B [m].",
            tolerance="Each leg's proximal link length [m].",
        ),
        LegField(
            "distal",
            "length",
            "Length of the distal link B -> C [m].",
            tolerance="Each leg's distal link length [m].",
        ),
        LegField(
            "working_mode",
            "sign",
            "+1 when the elbow B lies to the left of the directed line A -> C, -1 to the right.",
            default=1,
        ),
    )
    leg_doc: ClassVar[str] = (
        "A 3-RRR leg: an actuated revolute joint, a proximal link, an elbow, a distal link."
    )
    robot_doc: ClassVar[str] = "A 3-RRR robot: three legs, each driven at its base revolute joint."
    model_name: ClassVar[str] = "Rrr"
    link_names: ClassVar[tuple[str, ...]] = ("proximal", "distal")

    def reach(self, leg: Any, stroke: tuple[float, float] | None) -> float:
        """The two links' lengths together [m]."""
        return float(leg.proximal) + float(leg.distal)

    def link_frames(
        self, xp: Any, cx: Number, cy: Number, leg: Any
    ) -> tuple[Number, tuple[Frame, ...]]:
        """``q`` (the proximal link's angle), the proximal link A -> B, the distal B -> C."""
        state = platform_spring_leg(
            xp, cx, cy, leg.base_x, leg.base_y, leg.proximal, leg.distal, leg.working_mode
        )
        q, wx, wy = state[0], -state[3], -state[4]  # the spring vector is B - C = -w
        bx, by = cx - wx, cy - wy  # w = C - B
        return q, ((leg.base_x + 0.0 * cx, leg.base_y + 0.0 * cy, q), (bx, by, xp.arctan2(wy, wx)))

    #: How :meth:`reach_detail` names the joint the distal link reaches, and the base joint.
    reach_words: ClassVar[tuple[str, str]] = ("its platform joint", "the base joint")

    def reach_detail(self, leg: Any, joint: FloatArray) -> str:
        """The reached joint's distance from the base joint against the links' reach."""
        distance = float(np.hypot(joint[0] - leg.base_x, joint[1] - leg.base_y))
        low, high = abs(leg.proximal - leg.distal), leg.proximal + leg.distal
        reached, base = self.reach_words
        return (
            f"{reached} is {distance * 1e3:.3f} mm from {base}; the links "
            f"reach {low * 1e3:.3f} to {high * 1e3:.3f} mm"
        )

    def leg_points(self, cx: FloatArray, cy: FloatArray, leg: Any) -> FloatArray:
        """``A_i``, ``B_i`` and ``C_i``, ``(N, 3, 2)``."""
        _, _, vx, vy, _ = _elbow(np, cx, cy, *self.leg_parameters(leg))
        a = np.broadcast_to(np.array([leg.base_x, leg.base_y], dtype=np.float64), cx.shape + (2,))
        b = a + np.stack([vx, vy], -1)
        return np.stack([a, b, np.stack([cx, cy], -1)], axis=-2)


#: The 3-RRR architecture.
RRR = Rrr()
