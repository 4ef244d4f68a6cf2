"""What the results of solve, check and the studies share: the values their reports show, and
the parts a solve's report adds (the price of certification, the paper method beside the robust).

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

__all__ = [
    "CertificationPrice",
    "MountedDesign",
    "OfSpec",
    "PaperComparison",
    "SeriesSummary",
    "TaskSummary",
    "summarise",
]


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
        """The robot's architecture: one of ``ARCHITECTURES``."""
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


@dataclass(frozen=True)
class CertificationPrice:
    """What a certified robust design costs over the sampled optimum it was refined from.

    Attributes
    ----------
    nominal_certified_preloads : ndarray, shape (3,) or None
        With tolerances: the nominal robot's certified design [N m].
    nominal_certified_energy : float or None
        Its elastic energy [J].
    tolerance_extra_energy, tolerance_extra_largest_preload : float or None
        The price of the tolerances: extra energy [J] and extra largest preload [N m].
    sampled_preloads : ndarray, shape (3,)
        The sampled optimum's preloads [N m].
    sampled_energy : float
        Its elastic energy [J].
    extra_energy, extra_largest_preload : float
        The price of certification: extra energy [J], extra largest preload [N m].
    iterations, boxes : int
        Rounds of solving and refining the box constraints; boxes of the final constraints.
    """

    nominal_certified_preloads: FloatArray | None
    nominal_certified_energy: float | None
    tolerance_extra_energy: float | None
    tolerance_extra_largest_preload: float | None
    sampled_preloads: FloatArray
    sampled_energy: float
    extra_energy: float
    extra_largest_preload: float
    iterations: int
    boxes: int


@dataclass(frozen=True)
class PaperComparison:
    """The paper's method (Eq. 31) on a spec, beside the robust optimum.

    Attributes
    ----------
    preloads : ndarray, shape (3,)
        The paper method's preloads [N m].
    energy : float
        Their elastic energy at the home pose [J].
    robust_energy, robust_max_torque : float
        The robust optimum's energy [J] and largest preload [N m].
    """

    preloads: FloatArray
    energy: float
    robust_energy: float
    robust_max_torque: float

    @property
    def max_torque(self) -> float:
        """The paper design's largest preload magnitude [N m]."""
        return float(np.max(np.abs(self.preloads)))

    @property
    def energy_saving(self) -> float:
        """How much less energy the robust design needs [J]."""
        return self.energy - self.robust_energy

    @property
    def energy_saving_fraction(self) -> float | None:
        """``energy_saving`` over the paper method's energy; None when that energy is 0."""
        return self.energy_saving / self.energy if self.energy > 0 else None

    @property
    def max_torque_saving(self) -> float:
        """How much smaller the robust design's largest preload is [N m]."""
        return self.max_torque - self.robust_max_torque


@dataclass(frozen=True)
class GridMargins:
    """The margin at every grid pose of a workspace.

    Attributes
    ----------
    poses : ndarray, shape (n, 3)
        The grid poses [m, m, rad].
    forces : ndarray, shape (n, 3)
        Each actuator's worst-case effort there [N or N m].
    margin : ndarray, shape (n,)
        Their least plus epsilon.
    limiting_actuator : ndarray of int, shape (n,)
        The actuator of that least effort (1-based).
    """

    poses: FloatArray
    forces: FloatArray
    margin: FloatArray
    limiting_actuator: np.ndarray

    @property
    def x(self) -> FloatArray:
        """Grid pose x [m]."""
        return self.poses[:, 0]

    @property
    def y(self) -> FloatArray:
        """Grid pose y [m]."""
        return self.poses[:, 1]

    @property
    def theta(self) -> FloatArray | None:
        """Grid pose orientation [rad]; None for a robot without orientation."""
        return self.poses[:, 2] if self.poses.shape[1] > 2 else None
