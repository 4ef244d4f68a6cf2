"""What the certifier is given: the problem (robot, tolerances, task, limits) and its budgets.

:mod:`preloadcli.core.certifier` proves a :class:`Problem` within a :class:`Budget`; its
progress is reported as :class:`Progress`. How it spends the budget is tuned by
:data:`~preloadcli.core.certifier_settings.SETTINGS`.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from preloadcli.core.architecture import Robot
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.dynamics import Motion
from preloadcli.core.pieces import Pieces
from preloadcli.core.robot import FloatArray
from preloadcli.core.wrench import WrenchSet


@dataclass(frozen=True)
class Tolerances:
    """Manufacturing tolerances as normalised parameters ``delta_j in [-1, 1]``.

    Attributes
    ----------
    geometry : tuple of (int, tuple of (str, float))
        ``(leg, ((field, weight), ...))``: parameter j moves the fields of leg ``leg``
        (0-based) to ``nominal + delta_j * weight`` [m or rad] (one field, or a direction in
        the plane such as a radial shift of a base point).
    stiffness : tuple of float
        Relative half-width per spring: ``K'_k = K_k (1 + delta_j * stiffness[k])`` (one entry
        per spring: the default is three).
    assembly_angle : tuple of float
        Half-width per spring [rad]: the assembly angle is ``zeta0_k + delta_j * angle[k]``.
    names : tuple of str
        How reports name each parameter, in order (geometry, stiffness, assembly angles).
    """

    geometry: tuple[tuple[int, tuple[tuple[str, float], ...]], ...] = ()
    stiffness: tuple[float, ...] = (0.0, 0.0, 0.0)
    assembly_angle: tuple[float, ...] = (0.0, 0.0, 0.0)
    names: tuple[str, ...] = ()

    @property
    def count(self) -> int:
        """Number of toleranced parameters (each its own dimension of a box)."""
        springs = sum(1 for v in self.stiffness if v) + sum(1 for v in self.assembly_angle if v)
        return len(self.geometry) + springs

    def apply(
        self, robot: Robot, deltas: tuple[Any, ...]
    ) -> tuple[Robot, tuple[Any, ...], tuple[Any, ...]]:
        """The manufactured robot, spring-rate factors and assembly-angle errors at ``deltas``."""
        legs = list(robot.legs)
        position = 0
        for leg, fields in self.geometry:
            delta = deltas[position]
            changes = {name: getattr(legs[leg], name) + delta * weight for name, weight in fields}
            legs[leg] = legs[leg].replace(**changes)
            position += 1
        factors: list[Any] = [1.0] * len(self.stiffness)
        for k, width in enumerate(self.stiffness):
            if width:
                factors[k] = 1.0 + deltas[position] * width
                position += 1
        angles: list[Any] = [0.0] * len(self.assembly_angle)
        for k, width in enumerate(self.assembly_angle):
            if width:
                angles[k] = deltas[position] * width
                position += 1
        robot_out = robot.with_legs(tuple(legs))
        return robot_out, tuple(factors), tuple(angles)


@dataclass(frozen=True)
class Problem:
    """What is certified: a robot, its springs, the wrenches, the task, the limits.

    Attributes
    ----------
    robot : Robot
        The nominal robot.
    tolerances : Tolerances
        Its manufacturing tolerances (none by default).
    home_pose : ndarray, shape (3,)
        Where the springs are mounted [m, m, rad] (``theta`` 0 for a robot without
        orientation: the certifier's poses are always ``[x, y, theta]``).
    stiffness : ndarray, shape (3,)
        Nominal spring rates ``K_k`` [N m/rad].
    wrench_set : WrenchSet
        The admissible wrenches.
    cases : ndarray, shape (C, 3)
        Particular wrenches, certified too.
    threshold : float
        Every effort must stay >= this (``-epsilon + margin``) [N or N m].
    pieces : list of Pieces
        The task (:func:`preloadcli.continuum.continuum`).
    ordered : bool
        A path (spring angles continuous along it) or a workspace (each within pi of home).
    torque_limits : tuple of (ndarray or None)
        Signed ``(min, max)`` spring torques over the task [N m], or None.
    strokes : tuple of (tuple of float or None)
        Per actuator, limits of its coordinate ``q``.
    motion : Motion or None
        The robot's mass and motion (:class:`~preloadcli.core.dynamics.Motion`): its worst load
        lowers every effort (None: massless, the paper's quasi-static robot).
    """

    robot: Robot
    tolerances: Tolerances
    home_pose: FloatArray
    stiffness: FloatArray
    wrench_set: WrenchSet
    cases: FloatArray
    threshold: float
    pieces: list[Pieces]
    ordered: bool
    torque_limits: tuple[FloatArray | None, FloatArray | None] = (None, None)
    strokes: tuple[tuple[float, float] | None, ...] = (None, None, None)
    motion: Motion | None = None
    cache: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)


@dataclass(frozen=True)
class Budget:
    """When the branch and bound gives up (the verdict is then undecided).

    Attributes
    ----------
    max_boxes : int
        Boxes evaluated in all.
    min_width : float
        Smallest width of a box along a task parameter (its unit box is 1 wide) or a
        tolerance (its box is 2 wide).
    time_limit : float
        Seconds.
    precision : float
        Tighten the certified lower bound of each actuator's minimum to within this of the
        least sampled value [N or N m] (0: prove the verdict only).
    tighten_boxes : int
        No box is split only to tighten the bound to ``precision`` once this many boxes were
        evaluated (the verdict never waits for it; the share of the boxes tightening may take
        is :attr:`~preloadcli.core.certifier_settings.CertifierSettings.tighten_share`).
    max_memory : float
        Most bytes the certifier holds beyond what the process held when it started (its
        frontier of boxes and its working arrays): the batches are sized from it, and reaching
        it ends the run undecided (``exhausted`` ``max_memory``). How the budget is spent is
        tuned by :data:`~preloadcli.core.certifier_settings.SETTINGS` (batches, tightening,
        the certified design's rounds).
    deadline : float
        ``time.perf_counter()`` by which the whole command ends (every stage, refinement and
        proof together; :meth:`started_now`); infinite: each stage has ``time_limit``.
    progress : callable, optional
        Called with a :class:`Progress` after each batch, and with None when a stage ends.
    interrupted : bool
        The user interrupted the command (Ctrl-C): a proof ends at once, undecided
        (``exhausted`` ``interrupted``).
    """

    max_boxes: int = 2_000_000
    min_width: float = 1e-9
    time_limit: float = 600.0
    precision: float = 0.01
    tighten_boxes: int = 100_000
    max_memory: float = 2.0 * 2**30
    deadline: float = math.inf
    progress: Callable[[Progress | None], None] | None = field(
        default=None, compare=False, repr=False
    )
    interrupted: bool = False

    def end(self, started: float) -> float:
        """When a stage started at ``started`` (``time.perf_counter()``) must stop: after
        ``time_limit`` or at the whole command's ``deadline``, whichever comes first."""
        return min(started + self.time_limit, self.deadline)

    def started_now(self) -> Budget:
        """The budget with its ``deadline`` set ``time_limit`` seconds from now (once: a budget
        whose deadline is set keeps it, so that every stage of a command shares one limit)."""
        if math.isfinite(self.deadline):
            return self
        return dataclasses.replace(self, deadline=time.perf_counter() + self.time_limit)

    def seconds_left(self) -> float:
        """Seconds left before the deadline (infinite when none is set)."""
        return self.deadline - time.perf_counter()


@dataclass(frozen=True)
class Progress:
    """Where a stage of the certifier stands (for a progress line).

    Attributes
    ----------
    stage : str
        ``design`` (the certified design's refinement) or ``proof``.
    boxes : int
        Boxes evaluated in this stage.
    proven : int
        Boxes proven.
    proven_share : float
        Share of the task-and-tolerance volume proven, in [0, 1].
    lowest_bound : float
        The lowest certified lower bound so far of any actuator's effort over what is not
        yet proven (``-inf``: part of it not yet evaluated) [N or N m].
    seconds_left : float
        Of the whole command's time limit.
    """

    stage: str
    boxes: int
    proven: int
    proven_share: float
    lowest_bound: float
    seconds_left: float


def resident_bytes() -> int:
    """The process's resident memory now [bytes] (``/proc/self/statm``; 0 where unknown)."""
    try:
        with open("/proc/self/statm", encoding="ascii") as statm:
            return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def batch_size(problem: Problem, budget: Budget, design: bool = False) -> int:
    """Boxes per vectorised enclosure so that its working arrays take at most
    ``SETTINGS.batch_memory`` of ``budget.max_memory`` (at least ``SETTINGS.min_batch``, at
    most ``SETTINGS.batch``)."""
    cases = int(problem.cases.size // 3)
    outputs = 16 + 3 * cases + ((18 + 3 * cases) if design else 0)
    dims = max(p.dimensions for p in problem.pieces) + problem.tolerances.count
    per_box = SETTINGS.work_bytes * outputs * (dims + 2)
    share = budget.max_memory * SETTINGS.batch_memory
    return int(max(SETTINGS.min_batch, min(SETTINGS.batch, share / per_box)))


def torque_bounds(problem: Problem) -> tuple[FloatArray | None, FloatArray | None]:
    """The spring torques' signed bounds ``(low, high)`` [N m], ``low <= tau <= high``.

    The spec's ``limits.max_spring_torque`` is a magnitude; it is turned into these signed
    bounds where the spec is read (:func:`preloadcli.analysis.model.torque_limits_of`), and a
    real spring part's interval is intersected with them there."""
    low, high = problem.torque_limits
    return low, high
