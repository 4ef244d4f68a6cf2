"""Statics, singularity and stiffness studies along a spec's task (Secs. 3, 5, 6.1, 6.3).

What ``preload statics`` and ``preload stiffness`` compute, for the public API's
:func:`preloadcli.api.statics` and :func:`preloadcli.api.stiffness` (which return these results
as reports)::

    import preloadcli

    statics = preloadcli.statics(preloadcli.load_spec("specs/wei-simaan-2010-singularity.yaml"))
    statics.manipulability_ratio        # Fig. 6(a), per pose
    stiffness = preloadcli.stiffness(preloadcli.load_spec("specs/wei-simaan-2010-stiffness.yaml"))
    stiffness.spi.spi1                  # Table 1 / Fig. 11, per pose

Everything is in SI units (m, rad, N, N m); per-pose arrays lead with the pose axis.
Errors: :class:`~preloadcli.errors.SpecError` (and its :class:`~preloadcli.errors.TaskError`)
for bad input, naming the field or the task pose.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from preloadcli import tasks
from preloadcli.analysis import (
    PoseModel,
    build_model,
    home_spring_angles,
    task_poses_of,
)
from preloadcli.analysis.results import OfSpec, SeriesSummary, TaskSummary, summarise
from preloadcli.analysis.singularity import SingularityResult, nearest_singularity
from preloadcli.analysis.vertex_maps import vertex_transformation
from preloadcli.core.architecture import Architecture
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.core.ellipses import (
    ForceEllipses,
    force_ellipses,
    inverse_condition_number,
    manipulability,
)
from preloadcli.core.robot import FloatArray
from preloadcli.core.stiffness import (
    StiffnessIndices,
    homogeneous_stiffness,
    stiffness_indices,
    stiffness_with_flexures,
    stiffness_without_flexures,
)
from preloadcli.errors import OptionError, SpecError
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.vocabulary import TaskKind, VertexMap

#: Default threshold of ``preload statics``' warning: poses where the condition number of
#: ``J^T`` (SI units) reaches this are "near a singularity". In SI the best attainable value is
#: about ``1 / platform_radius`` (33 for r = 30 mm) because the moment row is in metres, so 1e3
#: is some 30 times worse than the best pose of such a robot.
NEAR_SINGULAR_CONDITION = 1e3


def _task_model(loaded: LoadedSpec, command: str) -> tuple[tasks.TaskPoses, FloatArray, PoseModel]:
    """The task's poses, its home pose and the kinematics along it (J need not be invertible
    for J_psi_q's sake: only ``J`` is checked against ``analysis.condition_limit``)."""
    spec = loaded.spec
    task_poses = task_poses_of(loaded, command)  # within the command's pose budget
    home_pose = tasks.home_pose(spec.task, task_poses.poses)
    psi_home = home_spring_angles(spec, home_pose)
    model = build_model(
        spec,
        np.asarray(task_poses.poses),
        psi_home,
        ordered=task_poses.kind == TaskKind.path,
        springs_needed=False,
    )
    return task_poses, home_pose, model


# --- statics -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class MapStatics:
    """Force ellipses and conditioning of one statics map along the task.

    Attributes
    ----------
    ellipses : ForceEllipses
        Wrench ellipsoid (singular values, axes) and projected force ellipse (semi-axes,
        axis angles) at each pose.
    manipulability : ndarray, shape (N,)
        ``sqrt(det(A A^T))`` (SI).
    inverse_condition_number : ndarray, shape (N,)
        ``sigma_min / sigma_max`` (SI).
    """

    ellipses: ForceEllipses
    manipulability: FloatArray
    inverse_condition_number: FloatArray
    unit: str = ""
    """The map and its units, in words."""

    @property
    def force_ellipse_angles_deg(self) -> FloatArray:
        """Per pose, the angles of the force ellipse's axes from the base x axis [deg]."""
        return np.rad2deg(self.ellipses.planar_angles)

    @property
    def smallest_singular_value(self) -> FloatArray:
        """``sigma_min`` at each pose, shape ``(N,)`` (SI)."""
        return self.ellipses.singular_values[:, -1]

    @property
    def condition_number(self) -> FloatArray:
        """``sigma_max / sigma_min`` at each pose, shape ``(N,)``; inf where singular."""
        sigma = self.ellipses.singular_values
        with np.errstate(divide="ignore"):
            return sigma[:, 0] / sigma[:, -1]


def _map_statics(maps: FloatArray) -> MapStatics:
    return MapStatics(
        ellipses=force_ellipses(maps),
        manipulability=manipulability(maps),
        inverse_condition_number=inverse_condition_number(maps),
    )


@dataclass(frozen=True)
class StaticsResult(OfSpec):
    """The outcome of ``preload statics``: Eqs. 14-18 and Fig. 6 along the task.

    Attributes
    ----------
    name : str
        The spec's name.
    task_kind : TaskKind
        A path or a workspace.
    home_pose : ndarray, shape (3,)
        The task's home pose [m, m, rad].
    poses : ndarray, shape (N, 3)
        The task's poses.
    actuators : MapStatics
        ``J^T``, actuator forces [N] to wrench [N, N, N m] (Eq. 15; the ``a^T a`` term of
        Eq. 18).
    springs : MapStatics
        ``J^T J_psi_q^T``, spring torques [N m] to wrench (the ``b^T b`` term of Eq. 18).
    manipulability_ratio : ndarray, shape (N,)
        Manipulability of ``J^T J_psi_q^T`` over that of ``J^T`` (Fig. 6(a)); equals
        ``|det J_psi_q|`` [rad^3/m^3].
    condition_threshold : float
        Poses where the condition number of ``J^T`` reaches this are near a singularity.
    near_singular : ndarray of bool, shape (N,)
        Those poses.
    singularity : SingularityResult or None
        The workspace scan of :func:`nearest_singularity`, when asked for.
    spec : Spec
        The spec as understood.
    notes : tuple of str
        Interpretations the reader should know about.
    """

    name: str
    task_kind: TaskKind
    home_pose: FloatArray
    poses: FloatArray
    actuators: MapStatics
    springs: MapStatics
    manipulability_ratio: FloatArray
    condition_threshold: float
    near_singular: np.ndarray
    singularity: SingularityResult | None
    spec: Spec
    notes: tuple[str, ...] = field(default=())

    @property
    def task(self) -> TaskSummary:
        """What the task is."""
        return TaskSummary(self.task_kind, int(self.poses.shape[0]))

    @property
    def _wrench_units(self) -> str:
        """The units of the wrench: ``[N, N, N m]``, or ``[N, N]`` (a force) without
        orientation."""
        return "[N, N, N m]" if self.poses.shape[-1] == 3 else "[N, N]"

    @property
    def actuator_map(self) -> MapStatics:
        """``J^T``, with its units."""
        unit = f"J^T: actuator efforts [{self.effort_unit}] to {self._wrench_units}"
        return dataclasses.replace(self.actuators, unit=unit)

    @property
    def spring_map(self) -> MapStatics:
        """``J^T J_psi_q^T``, with its units."""
        unit = f"J^T J_psi_q^T: spring torques [N m] to {self._wrench_units}"
        return dataclasses.replace(self.springs, unit=unit)

    @property
    def near_singularity(self) -> NearSingularity:
        """The task poses near a singularity of ``J^T``."""
        near = np.flatnonzero(self.near_singular)
        return NearSingularity(self.condition_threshold, int(near.size), near.tolist())

    @property
    def summary(self) -> tuple[SeriesSummary, ...]:
        """Minimum and maximum of each scalar series over the task, and where."""
        jt, spring = self.actuators, self.springs
        architecture = ARCHITECTURES[self.spec.robot.architecture]
        per_effort = architecture.per_effort
        series = [
            (
                "manipulability ratio J^T J_psi_q^T : J^T",
                architecture.manipulability_unit,
                self.manipulability_ratio,
            ),
            ("inverse condition J^T", "-", jt.inverse_condition_number),
            ("inverse condition J^T J_psi_q^T", "-", spring.inverse_condition_number),
            ("smallest singular value J^T", "SI", jt.smallest_singular_value),
            ("smallest singular value J^T J_psi_q^T", "SI", spring.smallest_singular_value),
            ("condition number J^T", "-", jt.condition_number),
            ("force ellipse major semi-axis J^T", per_effort, jt.ellipses.planar_semi_axes[:, 0]),
            ("force ellipse minor semi-axis J^T", per_effort, jt.ellipses.planar_semi_axes[:, 1]),
            (
                "force ellipse major semi-axis J^T J_psi_q^T",
                "N/(N m)",
                spring.ellipses.planar_semi_axes[:, 0],
            ),
            (
                "force ellipse minor semi-axis J^T J_psi_q^T",
                "N/(N m)",
                spring.ellipses.planar_semi_axes[:, 1],
            ),
        ]
        return tuple(summarise(label, unit, values, self.poses) for label, unit, values in series)


@dataclass(frozen=True)
class NearSingularity:
    """The task poses near a singularity of ``J^T``.

    Attributes
    ----------
    condition_threshold : float
        The threshold on ``cond(J^T)`` (SI).
    count : int
        How many task poses reach it.
    indices : list of int
        Their indices in the task's poses (0-based).
    """

    condition_threshold: float
    count: int
    indices: list[int]


def statics_notes(architecture: Architecture) -> tuple[str, ...]:
    """What the statics study's quantities mean, in the units of ``architecture``'s efforts."""
    noun, unit = architecture.effort_noun, architecture.effort_unit
    return (
        f"Force ellipses: the image of the unit ball of actuator {noun}s [{unit}] under J^T "
        "(Eq. 16) and of spring torques [N m] under J^T J_psi_q^T (the b^T b term of Eq. 18), "
        "projected on the force plane (fx, fy); axis angles from the base x axis.",
        (
            "Conditioning in SI units as in Fig. 6 (the moment row of J^T is in m): singular "
            "values, condition numbers and the manipulability ratio (= |det J_psi_q| in "
            f"{architecture.manipulability_unit}) depend on that choice; their zeros do not."
            if architecture.oriented
            else "Conditioning in SI units: singular values and the force ellipses' semi-axes "
            "[N per N m] depend on the unit of length; condition numbers and the manipulability "
            f"ratio (= |det J_psi_q| in {architecture.manipulability_unit}) do not."
        ),
        "Springs enter the statics only through J_psi_q: the ellipses do not depend on the spring "
        "stiffness or the preloads.",
    )


def statics_study(
    loaded: LoadedSpec,
    *,
    condition_threshold: float = NEAR_SINGULAR_CONDITION,
    locate_singularity: bool = False,
    singularity_resolution: float | None = None,
    singularity_orientation: float | None = None,
) -> StaticsResult:
    """Force ellipses, manipulability ratio and conditioning along the task (Secs. 3, 6.1).

    Parameters
    ----------
    loaded : LoadedSpec
        The spec and its folder.
    condition_threshold : float
        Poses where ``cond(J^T)`` (SI) reaches this are flagged ``near_singular``; > 1.
    locate_singularity : bool
        Also scan the whole reachable workspace with :func:`nearest_singularity`.
    singularity_resolution : float, optional
        Its grid spacing [m]; default ``base_radius / 400``.
    singularity_orientation : float, optional
        Its platform orientation [rad]; default the task's home pose orientation.

    Notes
    -----
    Units: every quantity is in SI, as the paper's Fig. 6. ``J^T`` maps actuator efforts [N or N m]
    to ``[f_x, f_y, m_z]`` [N, N, N m] and ``J^T J_psi_q^T`` maps spring torques [N m] to the same
    wrench; neither is rescaled by a characteristic length, so singular values and condition numbers
    mix N with N m (and m with rad). The spring stiffness, preloads and wrench set of the spec do
    not enter: springs act on the statics only through ``J_psi_q``. Poses where ``J`` is (nearly)
    singular beyond ``analysis.condition_limit`` are errors, as for ``solve``.
    """
    if not condition_threshold > 1.0:
        raise SpecError(f"condition threshold {condition_threshold:g}: must be > 1")
    spec = loaded.spec
    task_poses, home_pose, model = _task_model(loaded, "statics")
    jt = np.swapaxes(model.j, -1, -2)
    spring_map = jt @ np.swapaxes(model.j_psi_q, -1, -2)  # J^T J_psi_q^T of Eq. 14
    actuators = _map_statics(jt)
    springs = _map_statics(spring_map)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = springs.manipulability / actuators.manipulability  # Fig. 6(a)
    singularity = None
    if locate_singularity:
        theta = float(home_pose[2]) if home_pose.size > 2 else 0.0  # none: a point
        theta = theta if singularity_orientation is None else singularity_orientation
        singularity = nearest_singularity(spec, None, singularity_resolution, theta, near=home_pose)
    return StaticsResult(
        name=spec.name,
        task_kind=task_poses.kind,
        home_pose=home_pose,
        poses=model.poses,
        actuators=actuators,
        springs=springs,
        manipulability_ratio=ratio,
        condition_threshold=float(condition_threshold),
        near_singular=~(actuators.condition_number < condition_threshold),
        singularity=singularity,
        spec=spec,
        notes=statics_notes(ARCHITECTURES[spec.robot.architecture]),
    )


# --- stiffness ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class StiffnessResult(OfSpec):
    """The outcome of ``preload stiffness``: Eqs. 37-42 and Table 1 along the task.

    Attributes
    ----------
    name : str
        The spec's name.
    task_kind : TaskKind
        A path or a workspace.
    home_pose : ndarray, shape (3,)
        The task's home pose [m, m, rad].
    poses : ndarray, shape (N, 3)
        The task's poses.
    actuator_stiffness : ndarray, shape (3,)
        ``K_P`` [N/m].
    spring_stiffness : ndarray, shape (3,)
        ``K_S`` [N m/rad].
    vertex_map : str or None
        ``"paper"`` (Eqs. 40-41 as printed) or ``"least_squares"``; None for a robot without
        orientation (no vertices: no ``K~``, no SPIs).
    k_flex : ndarray, shape (N, 3, 3)
        Stiffness with flexures (Eq. 37) [N/m, N/m, N; ...; N, N, N m]; ``(N, 2, 2)`` [N/m],
        the translational stiffness, for a robot without orientation.
    k_without : ndarray, shape (N, 3, 3)
        Stiffness without flexures ``J^T K_P J``.
    k_tilde_with, k_tilde_without : ndarray, shape (N, 3, 6), or None
        Homogeneous stiffnesses ``dw = K~ dm`` (Eq. 42); None without orientation.
    indices : StiffnessIndices or None
        SPI 1-4 of Table 1 (on ``K~``); None without orientation.
    positive_definite : ndarray of bool, shape (N,)
        ``K_flex`` symmetric positive definite (a Cholesky factorisation exists).
    spec : Spec
        The spec as understood.
    notes : tuple of str
        Interpretations the reader should know about.
    """

    name: str
    task_kind: TaskKind
    home_pose: FloatArray
    poses: FloatArray
    actuator_stiffness: FloatArray
    spring_stiffness: FloatArray
    vertex_map: str | None
    k_flex: FloatArray
    k_without: FloatArray
    k_tilde_with: FloatArray | None
    k_tilde_without: FloatArray | None
    indices: StiffnessIndices | None
    positive_definite: np.ndarray
    spec: Spec
    notes: tuple[str, ...] = field(default=())

    @property
    def task(self) -> TaskSummary:
        """What the task is."""
        return TaskSummary(self.task_kind, int(self.poses.shape[0]))

    @property
    def positive_definite_everywhere(self) -> bool:
        """``K_flex`` is symmetric positive definite at every pose."""
        return bool(np.all(self.positive_definite))

    @property
    def summary(self) -> tuple[SeriesSummary, ...]:
        """Minimum and maximum of each scalar series over the task, and where."""
        indices, k_flex, k_without = self.indices, self.k_flex, self.k_without
        series = []
        if indices is not None:
            series += [
                ("SPI 1 (Frobenius norm)", "-", indices.spi1),
                ("SPI 2 (stiffness manipulability)", "-", indices.spi2),
                ("SPI 3 (ellipsoid volume)", "-", indices.spi3),
                ("SPI 4 (isotropy)", "-", indices.spi4),
            ]
        oriented = k_flex.shape[-1] == 3
        for name, matrix in (("K_flex", k_flex), ("J^T K_P J", k_without)):
            series += [
                (f"{name} translational stiffness k_xx", "N/m", matrix[:, 0, 0]),
                (f"{name} translational stiffness k_yy", "N/m", matrix[:, 1, 1]),
            ]
            if oriented:
                series.append((f"{name} rotational stiffness k_tt", "N m/rad", matrix[:, 2, 2]))
        return tuple(summarise(label, unit, values, self.poses) for label, unit, values in series)


STIFFNESS_NOTES = (
    "K_flex = J^T K_P J + J^T J_psi_q^T K_S J_psi_q J (Eq. 37) neglects the second-order terms "
    "(dJ^T/dx) tau of Eq. 33, as the paper does; it is exact where actuator efforts and spring "
    "torques vanish, so it does not depend on the preloads.",
    "SPI 1 uses the Frobenius norm. SPI 3's ellipsoid is {K~ dm : ||dm|| <= 1}, volume "
    "4/3 pi sigma_1 sigma_2 sigma_3 of K~; so defined it equals SPI 2 identically.",
    "Units: SPI 2 and 3 do not depend on the unit of length; SPI 1 and 4 do (they weigh the "
    "moment row of K~ against its force rows) and are given in SI, as the paper computes them; "
    "in mm the sign of SPI 4 can change.",
)


def _positive_definite(matrices: FloatArray) -> np.ndarray:
    """Symmetric (to rounding) and with a positive smallest eigenvalue of its symmetric part."""
    symmetric_part = 0.5 * (matrices + np.swapaxes(matrices, -1, -2))
    scale = np.max(np.abs(matrices), axis=(-1, -2))
    asymmetry = np.max(np.abs(matrices - np.swapaxes(matrices, -1, -2)), axis=(-1, -2))
    smallest = np.linalg.eigvalsh(symmetric_part)[..., 0]
    return (asymmetry <= 1e-12 * scale) & (smallest > 0.0)


def _stiffness_options(loaded: LoadedSpec, vertex_map: VertexMap | str | None) -> VertexMap | None:
    """The vertex map a stiffness study was asked for (None: its default), once the spec gives
    ``K_P`` and the robot has a platform's three vertices for it.

    Raises
    ------
    SpecError
        ``actuators.stiffness`` is missing.
    OptionError
        A vertex map is asked for a robot whose end effector is a point.
    """
    spec = loaded.spec
    if spec.actuators.stiffness is None:
        unit = ARCHITECTURES[spec.robot.architecture].stiffness_unit
        example = {"N/m": "2000 N/m", "N m/rad": "50 N*m/rad"}[unit]
        raise SpecError(
            f"{loaded.path}: actuators.stiffness: required by the stiffness study (K_P of "
            f"Eq. 37 [{unit}]), e.g. `stiffness: {example}` under `actuators`",
            subject=str(loaded.path),  # the message names the spec itself
        )
    chosen = None if vertex_map is None else VertexMap.parse(vertex_map, "vertex_map")
    architecture = ARCHITECTURES[spec.robot.architecture]
    if not architecture.oriented and chosen is not None:
        raise OptionError(
            "vertex_map",
            chosen.value,
            f"a {architecture.name}'s end effector is a point: K~ and SPI 1-4 (Eqs. 40-42) "
            "need the three vertices of a platform",
        )
    return chosen


def stiffness_study(
    loaded: LoadedSpec, *, vertex_map: VertexMap | str | None = None
) -> StiffnessResult:
    """Stiffness with and without flexures and SPI 1-4 along the task (Secs. 5, 6.3).

    Parameters
    ----------
    loaded : LoadedSpec
        The spec; ``actuators.stiffness`` (``K_P``) is required.
    vertex_map : {"paper", "least_squares"}, optional
        The vertex-velocity transformation of ``K~``: Eqs. 40-41 as printed (undefined at two
        orientations, see :func:`~preloadcli.core.stiffness.twist_from_vertices_paper`), or the
        least-squares left inverse, defined everywhere. SPI 2 and 3 do not depend on the choice.
        Default: the paper's where it is defined at every task pose, else the least-squares one,
        with a note that says why.

    Raises
    ------
    SpecError
        ``actuators.stiffness`` is missing, or a pose is unreachable or singular
        (:class:`~preloadcli.errors.TaskError`), or ``vertex_map="paper"`` is asked for and the
        printed transformation is undefined at a task pose.

    Notes
    -----
    Units: ``K`` has the mixed units of Eq. 39; ``K~`` maps joint displacements [m] to
    ``[f_x, f_y, m_z]`` [N, N, N m]. The indices are ratios of the same measure of the robot with
    and without flexures, so they are dimensionless, but SPI 1 and SPI 4 still weigh the moment
    row in N against the force rows in N/m (SI), as the paper does.
    """
    spec = loaded.spec
    chosen = _stiffness_options(loaded, vertex_map)
    architecture = ARCHITECTURES[spec.robot.architecture]
    kp = np.asarray(spec.actuators.stiffness, dtype=np.float64)
    ks = np.asarray(spec.springs.stiffness, dtype=np.float64)
    task_poses, home_pose, model = _task_model(loaded, "stiffness")
    k_flex = stiffness_with_flexures(model.j, model.j_psi_q, kp, ks)
    k_without = stiffness_without_flexures(model.j, kp)
    vertex_map = None
    k_tilde_with = k_tilde_without = indices = None
    notes: tuple[str, ...] = (
        STIFFNESS_NOTES[0],
        f"A {architecture.name}'s end effector is a point: K_flex and J^T K_P J are its 2 x 2 "
        "translational stiffness [N/m]; K~ and SPI 1-4 (Eqs. 40-42, on the three vertices of a "
        "platform) do not apply and are left out (null).",
    )
    if architecture.oriented:
        vertex_map, transformation, map_notes = vertex_transformation(model, chosen)
        k_tilde_with = homogeneous_stiffness(k_flex, transformation)
        k_tilde_without = homogeneous_stiffness(k_without, transformation)
        indices = stiffness_indices(k_tilde_with, k_tilde_without)
        notes = map_notes[:-1] + STIFFNESS_NOTES + map_notes[-1:]
    return StiffnessResult(
        name=spec.name,
        task_kind=task_poses.kind,
        home_pose=home_pose,
        poses=model.poses,
        actuator_stiffness=kp,
        spring_stiffness=ks,
        vertex_map=vertex_map,
        k_flex=k_flex,
        k_without=k_without,
        k_tilde_with=k_tilde_with,
        k_tilde_without=k_tilde_without,
        indices=indices,
        positive_definite=_positive_definite(k_flex),
        spec=spec,
        notes=notes,
    )
