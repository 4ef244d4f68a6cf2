"""What the results of solve, check and the studies share: the values their reports show.

The reports (:mod:`preloadcli.reports.models`) read a result's attributes by their field names;
the values that are derived (a unit in degrees, an energy, a count) are the properties here, so
that a report is the result's dump and no converter repeats its fields.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from preloadcli.analysis.verdict import Judged

if TYPE_CHECKING:
    from preloadcli.core.robot import FloatArray
    from preloadcli.spec import Spec

__all__ = ["MountedDesign", "OfSpec", "SeriesSummary", "TaskSummary", "summarise"]


@dataclass(frozen=True)
class TaskSummary:
    """What a task is.

    Attributes
    ----------
    kind : str
        ``path`` or ``workspace``.
    poses : int
        Its evaluated poses.
    grid_poses : int
        A workspace's grid poses (the first ``grid_poses`` evaluated poses); 0 for a path.
    """

    kind: str
    poses: int
    grid_poses: int = 0


@dataclass(frozen=True)
class SeriesSummary:
    """The minimum and maximum of one per-pose series and where they occur.

    Attributes
    ----------
    label, unit : str
        What the series is and its unit.
    min, max : float or None
        Its extremes over the finite values; None when none is finite.
    min_pose, max_pose : ndarray, shape (3,) or None
        Where they occur.
    """

    label: str
    unit: str
    min: float | None
    min_pose: FloatArray | None
    max: float | None
    max_pose: FloatArray | None


def summarise(label: str, unit: str, values: FloatArray, poses: FloatArray) -> SeriesSummary:
    """Min and max of a per-pose series and where they occur (non-finite values ignored)."""
    series = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(series)
    if not np.any(finite):
        return SeriesSummary(label, unit, None, None, None, None)
    low = int(np.argmin(np.where(finite, series, np.inf)))
    high = int(np.argmax(np.where(finite, series, -np.inf)))
    return SeriesSummary(
        label, unit, float(series[low]), poses[low], float(series[high]), poses[high]
    )


class OfSpec:
    """A result of one spec: its robot's architecture and the unit of its actuator efforts."""

    spec: Spec

    @property
    def architecture(self) -> str:
        """The robot's architecture: 3-PRR, 3-RRR or 3-RPR."""
        from preloadcli.analysis.model import robot_of

        return robot_of(self.spec).architecture.name

    @property
    def effort_unit(self) -> str:
        """The unit of an actuator effort: N (prismatic actuators) or N m (revolute ones)."""
        from preloadcli.analysis.model import robot_of

        return robot_of(self.spec).architecture.effort_unit


class MountedDesign(OfSpec, Judged):
    """A mounted design and its verdict (a base of solve's and check's results): the derived
    values both reports show."""

    task_kind: str
    psi_home: FloatArray
    preloads: FloatArray
    assembly_angles: FloatArray
    stiffness: FloatArray

    @property
    def assembly_angles_deg(self) -> FloatArray:
        """How far each spring is wound from its free angle at the home pose [deg]."""
        return np.rad2deg(self.assembly_angles)

    @property
    def spring_angles_home_deg(self) -> FloatArray:
        """The spring angles psi at the home pose [deg]."""
        return np.rad2deg(self.psi_home)

    @property
    def energy(self) -> float:
        """Elastic energy of the springs at the home pose [J] (the paper's F, Eq. 23)."""
        from preloadcli.solvers.robust import energy

        return energy(self.preloads, self.stiffness)

    @property
    def evaluated_poses(self) -> int:
        """How many poses the margins were evaluated at."""
        return int(self.evaluation.poses.shape[0])

    @property
    def most_sensitive_tolerance(self) -> str | None:
        """The tolerance the worst margin is most sensitive to; None without tolerances."""
        c = self.certification
        return c.sensitive_to if c is not None and c.sensitive_to else None

    @property
    def tolerance_effect(self) -> float | None:
        """How much the worst effort changes across that tolerance's half-width."""
        c = self.certification
        return c.sensitivity if c is not None and c.sensitive_to else None

    @property
    def tolerance_sensitivity(self) -> dict[str, float]:
        """Every toleranced parameter and the margin its half-width costs, largest first."""
        return {} if self.certification is None else dict(self.certification.sensitivities)
