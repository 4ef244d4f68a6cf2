"""The five-bar (2-RRR): two actuated revolute joints on the base (geared motors, hence
backlash), a proximal link each, a passive elbow each, and two distal links that meet at the end
effector ``P``, a point (2 DOF, no orientation).

Each half is a 3-RRR leg whose platform joint is the end effector itself (``C_i = P``, no anchor),
so its inverse kinematics and gradients are the 3-RRR's (:mod:`preloadcli.core.architectures.rrr`):
``q_i`` the absolute angle of ``A_i -> B_i``, ``dq_i/dP = w_i / (v_i x w_i)`` with
``v_i = B_i - A_i`` and ``w_i = P - B_i``, and the working mode ``m_i`` the side of
``A_i -> P`` the elbow lies on.

Springs (angles counterclockwise):

- ``elbow`` (two springs, one per elbow): ``psi_i = angle(w_i) - angle(v_i)``, as the 3-RRR's
  elbow spring;
- ``distal`` (one spring, at the end effector, between the two distal links):
  ``psi = angle(B_2 - P) - angle(B_1 - P)``, the difference of the two legs' distal-link angles
  (the 3-RRR's platform-spring angle with ``theta = 0``): its spring map is ``S = [-1, +1]``.

With no orientation the pose is ``x = [x, y]`` [m], ``J = dq/dx`` and ``J_psi = dpsi/dx`` are
``2 x 2`` and ``s x 2`` (``s`` the number of springs), and a wrench is a force ``[fx, fy]`` [N]
applied at ``P`` (a moment has nothing to act on).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

from preloadcli.core.architecture import (
    BASE_TOLERANCE,
    Leg,
    LegField,
    LegFunction,
)
from preloadcli.core.architectures.rrr import Rrr, RrrLeg, elbow_spring_leg, platform_spring_leg


@dataclass(frozen=True)
class FiveBarLeg(RrrLeg):
    """One half of a five-bar: a 3-RRR leg whose platform joint is the end effector (its anchor
    stays 0).

    Attributes
    ----------
    base_x, base_y : float
        The actuated joint ``A_i`` [m].
    proximal, distal : float
        Link lengths ``L1 = |B_i - A_i|`` and ``L2 = |P - B_i|`` [m].
    working_mode : int
        +1: the elbow to the left of ``A_i -> P``; -1: to the right.
    """

    def __post_init__(self) -> None:
        if not (isinstance(self.anchor_x, float | int) and isinstance(self.anchor_y, float | int)):
            return  # an evaluator's numbers (intervals, duals) are never given to the anchor
        if self.anchor_x != 0 or self.anchor_y != 0:
            raise ValueError(
                "a five-bar's halves meet at the end effector: no anchor (give the fields by "
                f"name: base_x, base_y, proximal, distal, working_mode), got anchor "
                f"({self.anchor_x}, {self.anchor_y})"
            )


class FiveBar(Rrr):
    """The five-bar (2-RRR) architecture (module docstring)."""

    name: ClassVar[str] = "2-RRR"
    leg_functions: ClassVar[Mapping[str, LegFunction]] = {
        "elbow": elbow_spring_leg,
        "distal": platform_spring_leg,
    }
    spring_locations: ClassVar[tuple[str, ...]] = tuple(leg_functions)
    spring_maps: ClassVar[Mapping[str, tuple[tuple[int, ...], ...]]] = {"distal": ((-1, 1),)}
    pose_names: ClassVar[tuple[str, ...]] = ("x", "y")
    wrench_names: ClassVar[tuple[str, ...]] = ("fx", "fy")
    dynamics: ClassVar[bool] = False  # its point's and links' motion is not modelled yet
    leg_type: ClassVar[type[Leg]] = FiveBarLeg
    leg_fields: ClassVar[tuple[LegField, ...]] = (
        LegField("base", "point", "The actuated revolute joint A [m].", tolerance=BASE_TOLERANCE),
        LegField(
            "proximal",
            "length",
            "Length of the proximal link A -> B [m].",
            tolerance="Each half's proximal link length [m].",
        ),
        LegField(
            "distal",
            "length",
            "Length of the distal link B -> P (P the end effector) [m].",
            tolerance="Each half's distal link length [m].",
        ),
        LegField(
            "working_mode",
            "sign",
            "+1 when the elbow B lies to the left of the directed line A -> P, -1 to the right.",
            default=1,
        ),
    )
    leg_doc: ClassVar[str] = (
        "One half of a five-bar: an actuated revolute joint, a proximal link, an elbow, a distal "
        "link to the end effector."
    )
    robot_doc: ClassVar[str] = (
        "A five-bar (2-RRR) robot: two halves, each driven at its base revolute joint, whose "
        "distal links meet at the end effector (a point, 2 DOF)."
    )
    model_name: ClassVar[str] = "FiveBar"
    reach_words: ClassVar[tuple[str, str]] = ("the end effector", "its base joint")


#: The five-bar architecture.
FIVE_BAR = FiveBar()
