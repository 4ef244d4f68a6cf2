"""The reports of ``statics`` and ``stiffness``."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict

from preloadcli.reports.models.common import (
    ARRAYS,
    Matrix3,
    Matrix6,
    Pose,
    Real,
    Real2,
    Real3,
    ReportHeader,
    ReportModel,
    ReportTrailer,
    Vector3,
    read,
)
from preloadcli.vocabulary import TaskKind, VertexMap

# --- statics and stiffness -----------------------------------------------------------------------


class StudyTask(ReportModel):
    """What the task is."""

    kind: TaskKind
    """path or workspace."""
    poses: int
    """Its poses (the length of every per-pose array)."""


class SummaryEntry(ReportModel):
    """The minimum and maximum of one per-pose quantity over the task, and where they occur."""

    label: str
    """What the quantity is."""
    unit: str
    """Its unit ("-" for none, "SI" for mixed SI units)."""
    min: float | None
    """Its minimum over the task (non-finite values ignored); null when none is finite."""
    min_pose: Pose | None
    """The pose of the minimum."""
    max: float | None
    """Its maximum over the task; null when none is finite."""
    max_pose: Pose | None
    """The pose of the maximum."""


class StaticsMap(ReportModel):
    """Force ellipses and conditioning of one statics map at every task pose (Eqs. 16-18)."""

    unit: str
    """The map and its units."""
    singular_values: Annotated[list[Real3], ARRAYS] = read("ellipses", "singular_values")
    """Per pose, the map's singular values, largest first (SI)."""
    axes: Annotated[list[Matrix3], ARRAYS] = read("ellipses", "axes")
    """Per pose, the wrench-ellipsoid axes (left singular vectors, one row each)."""
    force_ellipse_semi_axes: Annotated[list[Real2], ARRAYS] = read("ellipses", "planar_semi_axes")
    """Per pose, the force ellipse's semi-axes (major, minor), projected on (fx, fy)."""
    force_ellipse_angles_deg: Annotated[list[Real2], ARRAYS]
    """Per pose, the angles of those axes from the base x axis [deg]."""
    manipulability: Annotated[list[Real], ARRAYS]
    """Per pose, sqrt(det(A A^T)) (SI)."""
    inverse_condition_number: Annotated[list[Real], ARRAYS]
    """Per pose, sigma_min / sigma_max (SI)."""
    condition_number: Annotated[list[Real], ARRAYS]
    """Per pose, sigma_max / sigma_min (SI); null where singular."""
    smallest_singular_value: Annotated[list[Real], ARRAYS]
    """Per pose, sigma_min (SI; 0 at a singularity)."""


class NearSingularity(ReportModel):
    """The task poses near a singularity of J^T."""

    condition_threshold: float
    """The threshold on cond(J^T) (SI), --warn-condition."""
    count: int
    """How many task poses reach it."""
    indices: list[int]
    """Their indices in poses (0-based)."""


class SingularityReport(ReportModel):
    """The direct (parallel) singularities of J over a grid of reachable poses
    (--locate-singularity)."""

    pose: Pose
    """With found: the singular pose (det J = 0 on a grid edge where it changes sign) nearest to
    the reference pose; else the grid pose of the least sigma_min(J^T)."""
    found: bool
    """A direct singularity (det J changing sign between neighbouring reachable grid poses)
    lies within the scanned set."""
    crossings: int
    """Grid edges across which det J changes sign."""
    smallest_singular_value: float
    """sigma_min(J^T) there (SI; 0 at a parallel singularity)."""
    condition_number: Real
    """cond(J^T) there (SI); null where sigma_min is 0."""
    scanned_poses: int
    """Grid poses every leg reaches (with J finite, inside the stroke if one is given)."""
    grid_poses: int
    """Grid poses in the region before that filter."""
    resolution: float
    """Grid spacing [m]."""
    orientation: float
    """Platform orientation of the scan [rad]."""
    region: str
    """What was scanned."""


class StudyReport(ReportHeader):
    """The fields a ``statics`` and a ``stiffness`` report share."""

    task: StudyTask
    """What the task is."""
    home_pose: Pose
    """The task's home pose."""


class _StaticsHead(StudyReport):
    command: Literal["statics"]
    """The command that made the report."""
    poses: Annotated[list[Pose], ARRAYS]
    """The task's poses."""
    actuator_map: StaticsMap
    """J^T: actuator efforts [effort_unit] to the wrench [N, N, N m] (Eq. 15)."""
    spring_map: StaticsMap
    """J^T J_psi_q^T: spring torques [N m] to the wrench (the b^T b term of Eq. 18)."""
    manipulability_ratio: Annotated[list[Real], ARRAYS]
    """Per pose, the manipulability of J^T J_psi_q^T over that of J^T (Fig. 6(a)), |det J_psi_q|
    [1/m^3 for prismatic actuators, 1 for revolute ones]."""
    near_singularity: NearSingularity
    """The task poses near a singularity of J^T."""
    summary: list[SummaryEntry]
    """Minimum and maximum of each scalar series over the task, and where."""
    nearest_singularity: SingularityReport | None = read("singularity")
    """The workspace scan of --locate-singularity; null without it."""


class StaticsReport(ReportTrailer, _StaticsHead):
    """The report of ``preload statics``: force ellipses, conditioning and singularity along the
    task (Secs. 3, 6.1; Figs. 5-6)."""

    model_config = ConfigDict(title="preloadcli statics report")


class SpiReport(ReportModel):
    """The stiffness performance indices of Table 1 at every task pose."""

    spi1: Annotated[list[Real], ARRAYS]
    """SPI 1, the Frobenius-norm ratio [-]."""
    spi2: Annotated[list[Real], ARRAYS]
    """SPI 2, the stiffness-manipulability ratio [-]."""
    spi3: Annotated[list[Real], ARRAYS]
    """SPI 3, the ellipsoid-volume ratio [-] (equal to SPI 2)."""
    spi4: Annotated[list[Real], ARRAYS]
    """SPI 4, the isotropy ratio [-]."""


class _StiffnessHead(StudyReport):
    command: Literal["stiffness"]
    """The command that made the report."""
    actuator_stiffness: Vector3
    """K_P of each actuator [N/m; N m/rad for revolute actuators, a 3-RRR]."""
    spring_stiffness: Vector3
    """K_S of each spring [N m/rad]."""
    vertex_map: VertexMap | None
    """The vertex-velocity transformation of K~: paper (Eqs. 40-41) or least_squares; null for
    a robot without orientation (a point end effector: no vertices, no K~)."""
    poses: Annotated[list[Pose], ARRAYS]
    """The task's poses."""
    k_flex: Annotated[list[Matrix3], ARRAYS]
    """Per pose, the stiffness with flexures, Eq. 37 [N/m, N/m, N; N, N, N m]."""
    k_without: Annotated[list[Matrix3], ARRAYS]
    """Per pose, the stiffness without flexures, J^T K_P J."""
    k_tilde_with: Annotated[list[Matrix6], ARRAYS] | None
    """Per pose, the homogeneous stiffness with flexures, dw = K~ dm (Eq. 42); null without
    orientation."""
    k_tilde_without: Annotated[list[Matrix6], ARRAYS] | None
    """Per pose, the homogeneous stiffness without flexures; null without orientation."""
    spi: SpiReport | None = read("indices")
    """SPI 1-4 of Table 1 at every pose; null without orientation (they are of K~)."""
    positive_definite: bool = read("positive_definite_everywhere")
    """K_flex is symmetric positive definite at every pose."""
    summary: list[SummaryEntry]
    """Minimum and maximum of each scalar series over the task, and where."""


class StiffnessReport(ReportTrailer, _StiffnessHead):
    """The report of ``preload stiffness``: stiffness with and without flexures and SPI 1-4 along
    the task (Secs. 5, 6.3; Figs. 10-11)."""

    model_config = ConfigDict(title="preloadcli stiffness report")
