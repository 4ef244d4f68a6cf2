"""What ``preload solve`` finds: the design, its requirement, the robust method's details."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from preloadcli.analysis.certification import (
    CertificationResult,
    ToleranceSample,
)
from preloadcli.analysis.evaluation import (
    Evaluation,
    LimitsCheck,
)
from preloadcli.analysis.results import (
    CertificationPrice,
    MountedDesign,
    PaperComparison,
    TaskSummary,
)
from preloadcli.core.preload import KKTRequirement, PaperPreload
from preloadcli.core.robot import (
    FloatArray,
)
from preloadcli.solvers.robust import (
    energy,
)
from preloadcli.spec import Spec
from preloadcli.vocabulary import TaskKind

if TYPE_CHECKING:
    from preloadcli.solvers.certified import CertifiedDesign


@dataclass(frozen=True)
class Requirement:
    """The paper's per-pose requirement along the scanned path, and where Eq. 31 took its maxima.

    Attributes
    ----------
    poses : ndarray, shape (M, 3)
        The scanned poses (the path, or a workspace's boundary).
    kkt : KKTRequirement
        Per-pose ``dzeta`` and the selected stationary wrench.
    eq31 : PaperPreload
        The maxima and the preloads of Eq. 31.
    psi : ndarray, shape (M, 3)
        Spring angles along the scan [rad].
    """

    poses: FloatArray
    kkt: KKTRequirement
    eq31: PaperPreload
    psi: FloatArray
    stiffness: FloatArray
    """``K_S`` [N m/rad]."""
    home_pose: FloatArray
    """The home pose [m, m, rad]."""
    psi_home: FloatArray
    """The spring angles there [rad]."""

    @property
    def scanned_poses(self) -> int:
        """Poses scanned."""
        return int(self.poses.shape[0])

    @property
    def max_required_torque(self) -> FloatArray:
        """Per spring, the largest torque the stationary points require, ``K_S`` times the
        first term of Eq. 31 [N m]."""
        return self.stiffness * self.eq31.max_requirement

    @property
    def max_required_torque_pose(self) -> FloatArray:
        """Per spring, the scanned pose of that maximum."""
        return self.poses[self.eq31.max_requirement_index]

    @property
    def max_required_torque_wrench(self) -> FloatArray:
        """Per spring, the stationary wrench selected there [N, N, N m]."""
        return self.kkt.wrench[self.eq31.max_requirement_index, :]

    @property
    def spring_travel_deg(self) -> FloatArray:
        """Per spring, the travel of Eq. 31's second term [deg]."""
        return np.rad2deg(self.eq31.travel)

    @property
    def max_spring_angle_pose(self) -> FloatArray:
        """Per spring, the pose of that largest travel (the scan, then the home pose)."""
        return np.vstack([self.poses, self.home_pose[None]])[self.eq31.travel_index]

    @property
    def spring_angles_home_deg(self) -> FloatArray:
        """The spring angles at the home pose [deg]."""
        return np.rad2deg(self.psi_home)


@dataclass(frozen=True)
class SolveResult(MountedDesign):
    """The outcome of ``preload solve``.

    Attributes
    ----------
    name : str
        The spec's name.
    method : str
        ``"paper"``.
    psi_mode : str
        ``"exact"`` or ``"integrated"`` (the diagnostic; ``integration_steps`` Euler steps).
    integration_steps : int or None
        Euler steps in integrated mode.
    task_kind : TaskKind
        A path or a workspace.
    home_pose : ndarray, shape (3,)
        Where the springs are mounted [m, m, rad].
    home_pose_source : str
        Where that pose comes from (:func:`preloadcli.tasks.home_pose_source`):
        ``task.home_pose`` or the task's start.
    psi_home : ndarray, shape (3,)
        Spring angles there [rad].
    preloads : ndarray, shape (3,)
        Spring torques at the home pose [N m].
    assembly_angles : ndarray, shape (3,)
        Wind-up of each spring from its free angle at the home pose [rad].
    stiffness : ndarray, shape (3,)
        ``K_S,i`` [N m/rad].
    requirement : Requirement or None
        How the paper's method found the preloads (None for the robust method).
    robust : RobustDetails or None
        The robust method's optimum, active constraints and the paper's method beside it.
    certification : CertificationResult or None
        The design's certificate over the continuous task and the tolerances (None with
        ``certify=False``).
    sampled_preloads : ndarray, shape (3,) or None
        Robust method, certified: the sampled optimum the certified design was refined from
        [N m] (its price: :attr:`certification_price`).
    certified_design : CertifiedDesign or None
        Robust method, certified: how the certified design was found.
    nominal_preloads : ndarray, shape (3,) or None
        Robust method, certified, with tolerances: the certified design of the nominal robot
        (no tolerances) [N m], the reference of :attr:`tolerance_price`; None without
        tolerances, or when it could not be found within the budget.
    tolerance_sample : ToleranceSample or None
        Manufactured robots drawn within the tolerances and checked at the sampled poses (a
        sampled verdict of a spec with tolerances, or ``tolerance_samples``); None otherwise.
    limits : LimitsCheck
        The design limits (margin, spring torques) at the solved design.
    evaluation : Evaluation
        The margins of the mounted design over the task.
    spec : Spec
        The spec as understood.
    notes : tuple of str
        Interpretations the reader should know about.
    """

    name: str
    method: str
    psi_mode: str
    integration_steps: int | None
    task_kind: TaskKind
    home_pose: FloatArray
    home_pose_source: str
    psi_home: FloatArray
    preloads: FloatArray
    assembly_angles: FloatArray
    stiffness: FloatArray
    requirement: Requirement | None
    evaluation: Evaluation
    spec: Spec
    limits: LimitsCheck
    robust: RobustDetails | None = None
    notes: tuple[str, ...] = field(default=())
    certification: CertificationResult | None = None
    sampled_preloads: FloatArray | None = None
    certified_design: CertifiedDesign | None = None
    tolerance_sample: ToleranceSample | None = None
    nominal_preloads: FloatArray | None = None

    @property
    def tolerance_price(self) -> tuple[float, float] | None:
        """What the tolerances cost over the nominal robot's certified design: extra elastic
        energy [J] and extra largest preload [N m] (None without :attr:`nominal_preloads`)."""
        if self.nominal_preloads is None:
            return None

        return (
            energy(self.preloads, self.stiffness) - energy(self.nominal_preloads, self.stiffness),
            float(np.max(np.abs(self.preloads)) - np.max(np.abs(self.nominal_preloads))),
        )

    @property
    def certification_price(self) -> CertificationPrice | None:
        """What the certified robust design costs over the sampled optimum it was refined from
        (and, with tolerances, over the nominal robot's certified design); None without a
        certified robust design."""
        design, sampled = self.certified_design, self.sampled_preloads
        if design is None or sampled is None:
            return None

        nominal, tolerance = self.nominal_preloads, self.tolerance_price
        return CertificationPrice(
            nominal_certified_preloads=nominal,
            nominal_certified_energy=None if nominal is None else energy(nominal, self.stiffness),
            tolerance_extra_energy=None if tolerance is None else tolerance[0],
            tolerance_extra_largest_preload=None if tolerance is None else tolerance[1],
            sampled_preloads=sampled,
            sampled_energy=energy(sampled, self.stiffness),
            extra_energy=energy(self.preloads, self.stiffness) - energy(sampled, self.stiffness),
            extra_largest_preload=float(np.max(np.abs(self.preloads)) - np.max(np.abs(sampled))),
            iterations=design.iterations,
            boxes=design.boxes,
        )

    @property
    def feasible(self) -> bool:
        """A preload was found (an infeasible task raises :class:`InfeasibleError`)."""
        return True

    @property
    def task(self) -> TaskSummary:
        """What the task is."""
        return TaskSummary(self.task_kind, self.evaluated_poses)


@dataclass(frozen=True)
class ActiveConstraint:
    """A constraint that binds at the robust optimum.

    Attributes
    ----------
    kind : str
        ``"backlash"`` (an actuator at ``-epsilon + margin``) or ``"spring limit"``.
    actuator : int
        Actuator or spring, 1-based.
    pose : ndarray, shape (3,) or None
        The pose of a backlash constraint.
    detail : str
        ``"upper"`` / ``"lower"`` for a spring limit, "" otherwise.
    """

    kind: str
    actuator: int
    pose: FloatArray | None
    detail: str = ""

    @property
    def spring(self) -> int:
        """A spring limit's spring, 1-based (the ``actuator`` field)."""
        return self.actuator

    @property
    def side(self) -> str | None:
        """A spring limit's side, ``upper`` or ``lower``; None for a backlash constraint."""
        return self.detail or None


@dataclass(frozen=True)
class RobustDetails:
    """What the robust method adds to a solve report.

    Attributes
    ----------
    objective : str
        ``energy``, ``max_torque`` or ``sum``.
    solver : str
        Solver and status.
    energy : float
        Elastic energy of the springs at the home pose [J] (the paper's F).
    active : tuple of ActiveConstraint
        The binding constraints (most binding first, at most 12).
    active_count : int
        How many constraint rows bind in all.
    constraints : int
        (pose, actuator) constraints of the problem.
    paper_preloads : ndarray or None
        The paper method's preloads for the same spec [N m] (None where it does not apply).
    paper_energy : float or None
        Their energy [J].
    paper_note : str
        Why there is no paper comparison, if there is none.
    guard : float
        The printing guard at the binding constraints [N or N m, the actuators' effort unit]:
        the solve aimed this far inside the margin, so that the preloads rounded as printed
        still meet it (0 without the guard).
    """

    objective: str
    solver: str
    energy: float
    active: tuple[ActiveConstraint, ...]
    active_count: int
    constraints: int
    paper_preloads: FloatArray | None
    paper_energy: float | None
    paper_note: str = ""
    guard: float = 0.0
    preloads: FloatArray | None = None
    """The optimum's preloads [N m] (the certified design's, once refined)."""

    @property
    def max_torque(self) -> float:
        """The optimum's largest preload magnitude [N m]."""
        assert self.preloads is not None
        return float(np.max(np.abs(self.preloads)))

    @property
    def paper_method(self) -> PaperComparison | None:
        """The paper's method on the same spec beside this optimum; None where it does not
        apply (see ``paper_note``)."""
        if self.paper_preloads is None or self.paper_energy is None:
            return None
        return PaperComparison(self.paper_preloads, self.paper_energy, self.energy, self.max_torque)
