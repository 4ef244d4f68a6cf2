"""``preload check``: a given design verified over a path or a whole workspace."""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from preloadcli import tasks
from preloadcli.analysis.certification import (
    CertificationResult,
    ToleranceSample,
    certify_design,
    sample_tolerances,
)
from preloadcli.analysis.evaluation import (
    Evaluation,
    LimitsCheck,
    check_limits,
    evaluate_design_fast,
)

#: Relative tolerance [-] below -epsilon that still counts as "at the threshold" when deciding
#: ``backlash_free``: forces are compared as ``tau_p >= -epsilon - TOLERANCE * max(1, epsilon)``.
from preloadcli.analysis.model import (
    FORCE_TOLERANCE,
    PoseModel,
    build_model,
    check_crossings,
    describe_pose,
    home_spring_angles,
    task_stream_with_boundary,
    task_with_boundary,
    wrench_set_of,
)
from preloadcli.analysis.motion import has_motion
from preloadcli.analysis.results import GridMargins, MountedDesign, TaskSummary
from preloadcli.analysis.verdict import tolerance_robots
from preloadcli.core.certifier_problem import Budget
from preloadcli.core.grid_poses import PoseSource
from preloadcli.core.robot import (
    FloatArray,
)
from preloadcli.core.statics import (
    spring_torques,
)
from preloadcli.core.wrench import WrenchSet
from preloadcli.errors import FileError, OptionError, SpecError
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.spec.files import MAX_REPORT_BYTES, read_input
from preloadcli.spec.text import count_text, describe
from preloadcli.vocabulary import NoteSeverity, TaskKind


@dataclass(frozen=True)
class DesignPreloads:
    """A design to check: spring torques at a home pose, and where they came from.

    Whatever the source (the ``--preloads`` text, a report, the spec's design, the Python API),
    the values are validated here, once: three finite torques within
    :data:`~preloadcli.spec.units.MAX_MAGNITUDE` [N m] (beyond that a unit mistake, and the
    statics would overflow), and a home pose of finite lengths and an angle within it.

    Attributes
    ----------
    preloads : ndarray, shape (3,)
        Spring torques at the home pose [N m].
    home_pose : ndarray, shape (3,) or None
        Where they are stated, if the source says (a report, ``design.home_pose``).
    source : str
        ``"the preloads given"`` (the command line says ``"the --preloads option"``),
        ``"report FILE"`` or ``"spec design"``.
    report_spec : dict or None
        The spec (as understood, SI) of the report the preloads come from, if any.

    Raises
    ------
    SpecError
        On construction, if a preload or the home pose is out of range; the message names the
        source and the value.
    """

    preloads: FloatArray
    home_pose: FloatArray | None
    source: str
    report_spec: dict[str, Any] | None = None
    counts: tuple[int, int] = (3, 3)
    """How many preloads and pose entries the source states: 3 and 3, or (a report of a robot
    without orientation) its springs' and 2."""

    def __post_init__(self) -> None:
        springs, pose = self.counts
        torques = tuple((f"preload {i + 1}", "moment") for i in range(springs))
        object.__setattr__(self, "preloads", _quantities(self.preloads, torques, self.source))
        if self.home_pose is not None:
            home = _quantities(self.home_pose, _POSE[:pose], f"{self.source}: home_pose")
            object.__setattr__(self, "home_pose", home)

    def fit(self, spec: Spec) -> None:
        """Raise SpecError naming the source unless it states a preload per spring of the
        spec and a pose of its robot's (a report of another robot)."""
        from preloadcli.spec.models import shape_of

        shape = shape_of(spec)
        if len(self.preloads) != shape.springs:
            raise SpecError(
                f"{self.source}: {len(self.preloads)} preload{'s' * (len(self.preloads) > 1)}, "
                f"the spec's {shape.name} has {shape.springs} spring"
                f"{'s' * (shape.springs > 1)} at {spec.springs.location}"
            )
        if self.home_pose is not None and len(self.home_pose) != shape.pose:
            raise SpecError(
                f"{self.source}: home_pose has {len(self.home_pose)} entries, a {shape.name}'s "
                f"pose {shape.pose}"
            )


#: Tasks of at most this many poses keep their per-pose forces unless told otherwise
#: (:func:`check`'s ``per_pose``): a JSON report's margin map holds up to as many grid poses
#: (``preloadcli.reports.convert.MARGIN_MAP_JSON_LIMIT``), and they cost about 100 MB.
PER_POSE_LIMIT = 1_000_000

_POSE = (("x", "length"), ("y", "length"), ("theta", "angle"))


def _quantities(values: object, names: tuple[tuple[str, str], ...], source: str) -> FloatArray:
    """``values`` as an array of SI quantities of the given dimensions, each in range."""
    from preloadcli.spec.units import parse_quantity

    try:
        array = np.array(values, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        array = np.array([])
    if array.shape != (len(names),):
        raise SpecError(f"{source}: expected {len(names)} numbers, got {describe(values)}")
    for value, (name, dimension) in zip(array, names, strict=True):
        try:
            parse_quantity(float(value), dimension)
        except ValueError as error:
            raise SpecError(f"{source}: {name}: {error}") from None
    return array


def preloads_from_text(text: str, springs: int = 3) -> DesignPreloads:
    """Three spring torques from ``"T1,T2,T3"`` (N m, or strings with units such as ``0.6 N*m``).

    Raises
    ------
    SpecError
        Not three valid torques; the message names ``--preloads``.
    """
    from preloadcli.spec.units import parse_quantity

    parts = [part.strip() for part in text.split(",")]
    if len(parts) != springs or not all(parts):
        names = ",".join(f"T{i + 1}" for i in range(springs))
        raise OptionError(
            "preloads",
            text,
            "give three spring torques T1,T2,T3 in N m (e.g. 0.6048,0.8102,0.9913 or "
            "'0.6 N*m,0.8 N*m,1 N*m') or a solve report .json"
            if springs == 3
            else f"give {springs} spring torque{'s' * (springs > 1)} {names} in N m (one per "
            "spring of the spec) or a solve report .json",
        )
    values = []
    for index, part in enumerate(parts):
        try:
            number: object = float(part)
        except ValueError:
            number = part
        try:
            values.append(parse_quantity(number, "moment"))
        except ValueError as error:
            raise OptionError("preloads", text, f"torque {index + 1} ({part!r}): {error}") from None
    return DesignPreloads(np.array(values), None, "the preloads given", counts=(springs, 3))


def preloads_from_report(path: Path) -> DesignPreloads:
    """Preloads and their home pose from a ``preload solve`` (or ``check``) JSON report.

    The report must be a regular file of at most
    :data:`~preloadcli.spec.files.MAX_REPORT_BYTES` (16 MiB).
    """
    import json

    try:
        raw = read_input(path, MAX_REPORT_BYTES, "a report")
    except FileError as error:  # the command line names its option
        raise OptionError("preloads", path, error.problem) from None
    try:
        document = json.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise OptionError("preloads", path, "not a JSON report (not UTF-8 text)") from None
    except json.JSONDecodeError as error:
        raise OptionError("preloads", path, f"not a JSON report ({error})") from None
    except ValueError:  # an integer beyond Python's digit limit
        raise OptionError(
            "preloads",
            path,
            f"not a JSON report (an integer of more than {sys.get_int_max_str_digits()} digits)",
        ) from None
    except RecursionError:
        raise OptionError("preloads", path, "not a JSON report (nested too deeply)") from None
    preloads = document.get("preloads") if isinstance(document, dict) else None
    home = document.get("home_pose") if isinstance(document, dict) else None
    report_spec = document.get("spec") if isinstance(document, dict) else None
    counts = _counts_of(report_spec)
    if not _is_vector(preloads, counts[0]) or not (home is None or _is_vector(home, counts[1])):
        raise OptionError(
            "preloads",
            path,
            "expected a preloadcli report with 'preloads' (three numbers) and 'home_pose' "
            "([x, y, theta])",
        )
    source = f"report {path}"
    try:
        return DesignPreloads(
            np.asarray(preloads, dtype=np.float64),
            None if home is None else np.asarray(home, dtype=np.float64),
            source,
            report_spec if isinstance(report_spec, dict) else None,
            counts,
        )
    except SpecError as error:  # out of range: about the option's file, not the spec
        raise OptionError("preloads", path, str(error).removeprefix(f"{source}: ")) from None
    except OverflowError:  # a JSON integer too large for a float
        raise OptionError(
            "preloads", path, "a number of its preloads or home pose is beyond a float's range"
        ) from None


def _counts_of(report_spec: object) -> tuple[int, int]:
    """The preloads and pose entries a report states: its spec's robot's springs and pose
    (3 and 3 for a 3-DOF robot, or where the report has no spec)."""
    from preloadcli.spec.models import shape_of

    shape = shape_of(report_spec)
    return (3, 3) if shape.oriented else (shape.springs, shape.pose)


def _is_vector(value: object, count: int = 3) -> bool:
    """``count`` JSON numbers (their range is DesignPreloads' to check)."""
    return (
        isinstance(value, list)
        and len(value) == count
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    )


def preloads_from_spec(spec: Spec) -> DesignPreloads:
    """The spec's ``design`` section: preloads, or assembly angles times the spring rates."""
    design = spec.design
    if design is None:
        raise SpecError(
            "design: missing; give the preloads to check, or a design section with preloads or "
            "assembly_angles"
        )
    if design.preloads is not None:
        preloads = np.asarray(design.preloads, dtype=np.float64)
    else:
        assert design.assembly_angles is not None
        preloads = np.asarray(spec.springs.stiffness) * np.asarray(design.assembly_angles)
    home = None if design.home_pose is None else np.asarray(design.home_pose, dtype=np.float64)
    from preloadcli.spec.models import shape_of

    shape = shape_of(spec)
    return DesignPreloads(preloads, home, "spec design", counts=(shape.springs, shape.pose))


@dataclass(frozen=True)
class BoundaryComparison:
    """The paper's Sec. 4.2 assumption tested: does the boundary hold the worst pose?

    Attributes
    ----------
    boundary_min_force : ndarray, shape (3,)
        Per actuator, the minimum worst-case force over the boundary alone [N].
    area_min_force : ndarray, shape (3,)
        The same over the whole area (grid and boundary) [N].
    boundary_finds_worst : ndarray of bool, shape (3,)
        True where the boundary's minimum equals the area's (within 1e-9 N relative).
    """

    boundary_min_force: FloatArray
    area_min_force: FloatArray
    boundary_finds_worst: np.ndarray

    @property
    def assumption_holds(self) -> bool:
        """The boundary holds the worst pose of every actuator."""
        return bool(np.all(self.boundary_finds_worst))


@dataclass(frozen=True)
class MonteCarloResult:
    """An independent check of the closed-form worst case by sampling admissible wrenches.

    Attributes
    ----------
    samples : int
        Wrenches sampled at every evaluated pose.
    seed : int
        Seed of the generator.
    lowest_force : ndarray, shape (3,)
        Per actuator, the lowest force found over all poses and samples [N].
    lowest_pose : ndarray, shape (3, 3)
        Where it was found.
    lowest_wrench : ndarray, shape (3, 3)
        The sampled wrench that gave it.
    largest_gap : float
        Largest ``sampled minimum - closed-form minimum`` over poses and actuators [N] (>= 0
        when sound; it shrinks as the sample count grows).
    sound : bool
        No sampled force fell below the closed-form worst case (beyond 1e-9 N relative).
    """

    samples: int
    seed: int
    lowest_force: FloatArray
    lowest_pose: FloatArray
    lowest_wrench: FloatArray
    largest_gap: float
    sound: bool


@dataclass(frozen=True)
class CheckResult(MountedDesign):
    """The outcome of ``preload check``.

    Attributes
    ----------
    name : str
        The spec's name.
    task_kind : TaskKind
        A path or a workspace.
    home_pose, psi_home : ndarray, shape (3,)
        Where the springs are mounted [m, m, rad] and their angles there [rad].
    home_pose_source : str
        Where that pose comes from: ``design.home_pose``, the home pose of the preloads' source
        (``"the home pose of report FILE"``), ``task.home_pose`` or the task's start.
    preloads, assembly_angles, stiffness : ndarray, shape (3,)
        [N m], [rad], [N m/rad].
    preload_source : str
        Where the preloads came from.
    evaluation : Evaluation
        Margins over every evaluated pose (for a workspace: grid and boundary).
    boundary : BoundaryComparison or None
        For a workspace, the Sec. 4.2 comparison.
    grid_size : int
        For a workspace, the number of grid poses (the first ``grid_size`` evaluated poses).
    monte_carlo : MonteCarloResult or None
        With ``--monte-carlo N``.
    spec : Spec
        The spec as understood.
    limits : LimitsCheck
        The spec's design limits at this design.
    notes : tuple of str
        What the reader should know.
    certification : CertificationResult or None
        With ``certify``: the certificate over the continuous task and the tolerances.
    tolerance_sample : ToleranceSample or None
        With ``tolerance_samples``: manufactured robots checked at the sampled poses.
    note_severities : tuple of NoteSeverity
        What each of ``notes`` is, in the same order: information or a warning.
    """

    name: str
    task_kind: TaskKind
    home_pose: FloatArray
    home_pose_source: str
    psi_home: FloatArray
    preloads: FloatArray
    assembly_angles: FloatArray
    stiffness: FloatArray
    preload_source: str
    evaluation: Evaluation
    boundary: BoundaryComparison | None
    grid_size: int
    monte_carlo: MonteCarloResult | None
    spec: Spec
    limits: LimitsCheck
    notes: tuple[str, ...] = field(default=())
    certification: CertificationResult | None = None
    tolerance_sample: ToleranceSample | None = None
    note_severities: tuple[NoteSeverity, ...] = ()

    @property
    def warnings(self) -> tuple[str, ...]:
        """The notes that are warnings (the command line repeats them on standard error)."""
        pairs = zip(self.notes, self.note_severities, strict=True)
        return tuple(note for note, severity in pairs if severity is NoteSeverity.warning)

    @property
    def task(self) -> TaskSummary:
        """What the task is."""
        return TaskSummary(self.task_kind, self.evaluated_poses, self.grid_size)

    @property
    def grid_margins(self) -> GridMargins:
        """A workspace's grid poses, their efforts, margins and limiting actuators (ValueError
        where the check kept no per-pose forces: ``check(..., per_pose=False)``)."""
        evaluation = self.evaluation
        forces = evaluation.kept_forces[: self.grid_size]
        return GridMargins(
            poses=evaluation.poses[: self.grid_size],
            forces=forces,
            margin=forces.min(axis=1) + evaluation.epsilon,
            limiting_actuator=np.argmin(forces, axis=1) + 1,
        )


def sample_wrench_surface(
    wrench_set: WrenchSet, count: int, rng: np.random.Generator
) -> FloatArray:
    """``count`` wrenches on the boundary of the admissible set, ``(count, 3)``, offset added.

    A linear function is least on a convex set's boundary, so sampling the boundary is the
    sharpest sampling test; every sample is admissible. The samplers (each kind's
    ``boundary``, :mod:`preloadcli.core.wrench`) are written from each set's definition,
    independently of its support function.
    """
    return wrench_set.boundary(count, rng)


def monte_carlo_check(
    model: PoseModel,
    tau_s: FloatArray,
    wrench_set: WrenchSet,
    closed_form: FloatArray,
    samples: int,
    seed: int,
    chunk: int = 1_000_000,
    motion_load: FloatArray | None = None,
) -> MonteCarloResult:
    """Sample admissible wrenches at every pose and solve Eq. 20 directly for the forces.

    Independent of the closed form: the forces come from ``J^T (tau_p + J_psi_q^T tau_s) = -w'``
    solved pose by pose (batched), not from the support function. ``closed_form`` is the
    closed-form worst-case force per pose, ``(N, 3)``. ``motion_load`` (a robot with mass,
    ``(N, 3)``) is the motion's share of the worst efforts, subtracted from every sampled one
    (the wrenches are sampled, the motion is not).
    """
    from preloadcli.core.statics import actuator_forces

    rng = np.random.default_rng(seed)
    n, dof = model.poses.shape  # a pose's entries: one per actuator and per wrench component
    lowest = np.full(dof, np.inf)
    lowest_pose = np.zeros((dof, dof))
    lowest_wrench = np.zeros((dof, dof))
    largest_gap = -np.inf
    per_block = max(1, chunk // max(samples, 1))
    for start in range(0, n, per_block):  # chunks of poses bound the memory
        stop = min(n, start + per_block)
        m = stop - start
        wrenches = sample_wrench_surface(wrench_set, m * samples, rng).reshape(m, samples, dof)
        forces = actuator_forces(
            np.repeat(model.j[start:stop], samples, axis=0),
            np.repeat(model.j_psi_q[start:stop], samples, axis=0),
            np.repeat(tau_s[start:stop], samples, axis=0),
            wrenches.reshape(-1, dof),
        ).reshape(m, samples, dof)
        if motion_load is not None:
            forces = forces - motion_load[start:stop, None, :]
        block_min = forces.min(axis=1)  # (m, dof)
        largest_gap = max(largest_gap, float(np.max(block_min - closed_form[start:stop])))
        flat = forces.reshape(-1, dof)
        where = np.argmin(flat, axis=0)
        for i in range(dof):  # each actuator
            if flat[where[i], i] < lowest[i]:
                lowest[i] = flat[where[i], i]
                lowest_pose[i] = model.poses[start + where[i] // samples]
                lowest_wrench[i] = wrenches.reshape(-1, dof)[where[i]]
    tolerance = FORCE_TOLERANCE * max(1.0, float(np.max(np.abs(closed_form))))
    sound = bool(np.all(lowest >= closed_form.min(axis=0) - tolerance))
    return MonteCarloResult(
        samples=samples,
        seed=seed,
        lowest_force=lowest,
        lowest_pose=lowest_pose,
        lowest_wrench=lowest_wrench,
        largest_gap=largest_gap,
        sound=sound,
    )


def check(
    loaded: LoadedSpec,
    design: DesignPreloads | None = None,
    *,
    monte_carlo: int = 0,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
    certify: bool = False,
    tolerance_samples: int | None = None,
    budget: Budget | None = None,
    per_pose: bool | None = None,
) -> CheckResult:
    """Verify a design over the whole task: closed-form worst case, cases, margins.

    Parameters
    ----------
    loaded : LoadedSpec
        The spec.
    design : DesignPreloads, optional
        The preloads to check; default: the spec's ``design`` section.
    monte_carlo : int
        Wrenches to sample at every pose for the independent check (0: none).
    seed : int
        Seed of the Monte Carlo generator (and of the tolerance samples).
    progress : callable, optional
        ``progress(done, total)`` poses evaluated, for a progress display.
    certify : bool
        Also prove the verdict over the continuous task and every robot within the spec's
        tolerances (:mod:`preloadcli.analysis.certification`).
    tolerance_samples : int, optional
        Also check this many manufactured robots drawn within the tolerances (seeded); default
        (:func:`~preloadcli.analysis.verdict.tolerance_robots`): ``analysis.tolerance_samples``
        for a sampled verdict of a spec with tolerances, else none. Any of them in backlash
        fails the design.
    budget : Budget, optional
        The certifier's budgets (default: ``analysis.certify``).
    per_pose : bool, optional
        Keep the forces at every pose (margin map, forces table, figures; always with
        ``monte_carlo``); default: for a task of at most :data:`PER_POSE_LIMIT` poses.

    Notes
    -----
    Home pose: ``design.home_pose`` if given, else the home pose the preloads' source states (a
    solve report), else ``task.home_pose``, else the task's start (a path's first pose, a
    workspace's centre); the result says which (``home_pose_source``), and a note warns where
    a report's home pose is not the one this spec would take. A workspace is evaluated over
    its whole area (grid at the stated resolution, at every orientation sample) and its
    boundary; the boundary's minimum is compared with the area's (the paper's Sec. 4.2
    assumption).
    """
    spec = loaded.spec
    if monte_carlo < 0:
        raise OptionError("monte_carlo", monte_carlo, "must be >= 0")
    chosen = design if design is not None else preloads_from_spec(spec)
    chosen.fit(spec)
    checked = _evaluate_over_task(loaded, chosen, progress, True if monte_carlo > 0 else per_pose)
    mc = None
    if monte_carlo > 0:
        mc = _sampled_wrenches(spec, checked, chosen.preloads, monte_carlo, seed)
    robots = tolerance_robots(spec, certify=certify, requested=tolerance_samples)
    if robots < 0:
        raise SpecError(f"tolerance samples {robots}: must be >= 0")
    certification = None
    if certify:
        evaluation = checked.evaluation
        worst = int(np.argmin(evaluation.min_actuator_force))
        certification = certify_design(
            loaded,
            chosen.preloads,
            checked.home.pose,
            budget=budget,
            worst_pose=evaluation.worst_pose[worst],
            torque_range=(evaluation.spring_torque_min, evaluation.spring_torque_max),
        )
    sampled_tolerances = None
    if robots:
        sampled_tolerances = sample_tolerances(
            loaded, chosen.preloads, checked.home.pose, robots, seed
        )
    return _check_result(spec, chosen, checked, mc, certification, sampled_tolerances)


@dataclass(frozen=True, eq=False)
class _CheckedTask:
    """A design evaluated over its task by the closed form (the first step of a check).

    ``poses`` are the task's (a workspace's ``grid_size`` grid poses, then its boundary's),
    ``home`` where the springs are mounted, ``boundary`` a workspace's Sec. 4.2 comparison,
    ``notes`` and ``severities`` the check's notes so far.
    """

    task: tasks.TaskPoses | tasks.WorkspaceStream
    poses: PoseSource
    grid_size: int
    home: _MountedHome
    psi_home: FloatArray
    evaluation: Evaluation
    boundary: BoundaryComparison | None
    notes: tuple[str, ...]
    severities: tuple[NoteSeverity, ...]


def _evaluate_over_task(
    loaded: LoadedSpec,
    chosen: DesignPreloads,
    progress: Callable[[int, int], None] | None,
    per_pose: bool | None = None,
) -> _CheckedTask:
    """The design's home pose, its closed-form evaluation over every pose of the task (the
    poses and crossings validated), a workspace's boundary comparison, and the notes; the
    per-pose forces kept as :func:`check`'s ``per_pose`` says. Where they are not (and the
    spec has no mass), a workspace's grid is never made whole: the kernel makes it chunk by
    chunk (:class:`~preloadcli.tasks.WorkspaceStream`)."""
    spec = loaded.spec
    task, poses, grid_size = task_stream_with_boundary(loaded, "check")
    keep = len(task) <= PER_POSE_LIMIT if per_pose is None else per_pose
    if isinstance(task, tasks.WorkspaceStream) and (keep or has_motion(spec)):
        task, poses, grid_size = task_with_boundary(loaded, "check", task.materialised())
    own_home = tasks.home_pose(spec.task, task.poses)  # the task's own, without a design
    mounted = _mounted_home(spec, chosen, own_home)
    home = mounted.pose
    psi_home = home_spring_angles(spec, home)
    notes, severities = _check_notes(spec, chosen, mounted, grid_size, len(poses) - grid_size)
    boundary = None
    evaluation = evaluate_design_fast(
        spec,
        poses,
        home,
        psi_home,
        chosen.preloads,
        ordered=task.kind == TaskKind.path,
        times=task.times,
        progress=progress,
        per_pose=keep,
        split=grid_size if task.kind == TaskKind.workspace else None,
    )
    signs = evaluation.det_sign if evaluation.det_sign is not None else evaluation.det
    if signs is not None:  # None: det J has one sign at every pose (evaluate_design_fast)
        check_crossings(spec, task, poses, grid_size, signs)
    if task.kind == TaskKind.workspace:
        boundary = _boundary_comparison(evaluation, grid_size)
    return _CheckedTask(
        task, poses, grid_size, mounted, psi_home, evaluation, boundary, notes, severities
    )


def _check_result(
    spec: Spec,
    chosen: DesignPreloads,
    checked: _CheckedTask,
    mc: MonteCarloResult | None,
    certification: CertificationResult | None,
    sampled_tolerances: ToleranceSample | None,
) -> CheckResult:
    """The result of a check from its steps: the closed-form evaluation over the task, the
    Monte Carlo check, the certification and the sampled tolerances (each None if not run)."""
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    evaluation = checked.evaluation
    home = checked.home.pose
    task = checked.task
    return CheckResult(
        name=spec.name,
        task_kind=task.kind,
        home_pose=home,
        home_pose_source=checked.home.source,
        psi_home=checked.psi_home,
        preloads=chosen.preloads,
        assembly_angles=chosen.preloads / stiffness,
        stiffness=stiffness,
        preload_source=chosen.source,
        evaluation=evaluation,
        boundary=checked.boundary,
        grid_size=checked.grid_size,
        monte_carlo=mc,
        spec=spec,
        limits=check_limits(
            spec,
            evaluation,
            preloads=chosen.preloads,
            home_pose=home,
            ordered=task.kind == TaskKind.path,
        ),
        notes=checked.notes,
        certification=certification,
        tolerance_sample=sampled_tolerances,
        note_severities=checked.severities,
    )


@dataclass(frozen=True, eq=False)
class _MountedHome:
    """Where a checked design's springs are mounted: the pose [m, m, rad], where it comes from
    (the result's ``home_pose_source``), and a warning where it is a report's home pose that is
    not the one this spec would take ("" otherwise)."""

    pose: FloatArray
    source: str
    warning: str = ""


def _mounted_home(spec: Spec, chosen: DesignPreloads, own_home: FloatArray) -> _MountedHome:
    """The home pose of a checked design: ``design.home_pose``, else the one its preloads'
    source states (a solve report), else the task's own ``own_home``."""
    if spec.design is not None and spec.design.home_pose is not None:
        return _MountedHome(np.asarray(spec.design.home_pose, dtype=np.float64), "design.home_pose")
    if chosen.home_pose is not None:
        home = chosen.home_pose
        warning = ""
        if not np.allclose(home, own_home, rtol=0, atol=1e-12):
            warning = (
                f"Warning: the springs are mounted at the home pose of {chosen.source}, "
                f"{describe_pose(home)}, where its preloads are stated, not at this spec's "
                f"home pose ({tasks.home_pose_source(spec.task)}, {describe_pose(own_home)}); "
                "preloads given as numbers are mounted at this spec's."
            )
        return _MountedHome(home, f"the home pose of {chosen.source}", warning)
    return _MountedHome(own_home, tasks.home_pose_source(spec.task))


def _check_notes(
    spec: Spec,
    chosen: DesignPreloads,
    mounted: _MountedHome,
    grid_size: int,
    boundary_poses: int,
) -> tuple[tuple[str, ...], tuple[NoteSeverity, ...]]:
    """A check's notes and their severities: the home pose's warning, a report's robot or
    springs that differ from the spec's, and a workspace's grid and boundary poses."""
    notes: list[str] = []
    severities: list[NoteSeverity] = []
    if mounted.warning:
        severities.append(NoteSeverity.warning)
        notes.append(mounted.warning)
    if chosen.report_spec is not None:
        ours = spec.model_dump(mode="json")
        differ = [key for key in ("robot", "springs") if chosen.report_spec.get(key) != ours[key]]
        if differ:
            severities.append(NoteSeverity.warning)
            notes.append(
                f"Warning: the {' and '.join(differ)} of {chosen.source} differ from this "
                "spec's; its preloads are checked on this spec's robot and springs."
            )
    if grid_size:
        assert spec.task.workspace is not None
        severities.append(NoteSeverity.information)
        notes.append(
            f"Workspace: {grid_size} grid poses at {spec.task.workspace.resolution * 1e3:g} mm "
            f"and {boundary_poses} boundary poses evaluated."
        )
    return tuple(notes), tuple(severities)


def _boundary_comparison(evaluation: Evaluation, grid_size: int) -> BoundaryComparison:
    """The paper's Sec. 4.2 assumption at a workspace's evaluation (its grid's ``grid_size``
    poses first, then its boundary's): the boundary's least forces against the whole area's."""
    boundary_min = evaluation.split_min_force
    if boundary_min is None:  # an evaluation with mass: from its forces
        assert evaluation.forces is not None
        boundary_min = evaluation.forces[grid_size:].min(axis=0)
    area_min = evaluation.min_actuator_force
    tolerance = FORCE_TOLERANCE * np.maximum(1.0, np.abs(area_min))
    return BoundaryComparison(
        boundary_min_force=boundary_min,
        area_min_force=area_min,
        boundary_finds_worst=boundary_min <= area_min + tolerance,
    )


def _sampled_wrenches(
    spec: Spec, checked: _CheckedTask, preloads: FloatArray, monte_carlo: int, seed: int
) -> MonteCarloResult:
    """The Monte Carlo check of a design's closed-form worst case (:func:`monte_carlo_check`):
    ``monte_carlo`` wrenches at each of the task's poses, within the pose budget.

    Raises
    ------
    OptionError
        The samples at every pose exceed ``analysis.max_poses``.
    """
    poses, psi_home, evaluation = checked.poses, checked.psi_home, checked.evaluation
    solves = monte_carlo * len(poses)
    if solves > spec.analysis.max_poses:
        raise OptionError(
            "monte_carlo",
            monte_carlo if monte_carlo < 10**15 else count_text(monte_carlo),
            f"{count_text(monte_carlo)} wrenches at each of {len(poses)} poses is "
            f"{count_text(solves)} statics solves, beyond the pose budget of "
            f"{spec.analysis.max_poses} (analysis.max_poses); raise analysis.max_poses or "
            "sample fewer wrenches",
        )
    ordered = checked.task.kind == TaskKind.path
    array = np.asarray(poses)  # (kept with Monte Carlo: never a stream)
    model = build_model(spec, array, psi_home, ordered=ordered, springs_needed=False)
    stiffness = np.asarray(spec.springs.stiffness, dtype=np.float64)
    tau_s = spring_torques(stiffness, preloads, model.psi, psi_home)
    load = None if evaluation.motion is None else evaluation.motion.total
    return monte_carlo_check(
        model,
        tau_s,
        wrench_set_of(spec),
        evaluation.kept_forces,
        monte_carlo,
        seed,
        motion_load=load,
    )
