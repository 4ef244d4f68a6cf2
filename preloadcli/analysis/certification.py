"""Certified verdicts and designs: from a spec to the certifier of :mod:`preloadcli.core.certifier`.

A sampled verdict holds at the sampled poses; a certified one is proven over the continuous task
(every pose of a path between its samples, a workspace's whole area and orientation range) and
every robot within the spec's manufacturing tolerances. This module builds the certifier's
problem from a spec, runs it for a design (``check --certify``), designs certified preloads
(``solve``), samples manufactured robots (``check --tolerance-samples``), and names the
tolerance a design's worst margin is most sensitive to.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from preloadcli import continuum, tasks
from preloadcli.analysis.model import (
    build_model,
    describe_pose,
    home_spring_angles,
    robot_of,
    strokes_of,
    task_poses_of,
    torque_limits_of,
    wrench_set_of,
)
from preloadcli.analysis.motion import certified_motion, motion_efforts
from preloadcli.analysis.springs import certified_limits, is_real
from preloadcli.core import numeric
from preloadcli.core.architecture import Robot, planar_poses
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.core.certifier_problem import Budget, Problem, Progress, Tolerances
from preloadcli.core.dual import variables
from preloadcli.core.effort import aligned_legs, angle_changes, effort_terms, model_at
from preloadcli.core.kernel import check_kernel
from preloadcli.core.robot import FloatArray, kinematics, wrap_angle
from preloadcli.core.statics import wrench_rows
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.vocabulary import CertificateStatus, TaskKind

if TYPE_CHECKING:  # the certifier and the certified design: imported by the functions that run
    # them (and by __getattr__), so that a check that certifies nothing does not import them
    from preloadcli.core.certifier import Certificate, Counterexample, UndecidedBox
    from preloadcli.solvers.certified import CertifiedDesign

#: The certifier's names this module offers, by the module that defines them.
_CERTIFIER_NAMES = {
    "Certificate": "preloadcli.core.certifier",
    "Counterexample": "preloadcli.core.certifier",
    "UndecidedBox": "preloadcli.core.certifier",
    "certify": "preloadcli.core.certifier",
    "CertifiedDesign": "preloadcli.solvers.certified",
    "certified_design": "preloadcli.solvers.certified",
}


def __getattr__(name: str) -> object:
    """The certifier's types and functions (as the layers above read them), imported when
    first asked for."""
    if name not in _CERTIFIER_NAMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(_CERTIFIER_NAMES[name]), name)
    globals()[name] = value
    return value


__all__ = [
    "CertificationResult",
    "CounterexampleCause",
    "ManufacturedDimension",
    "ToleranceSample",
    "budget_of",
    "certification_problem",
    "certify_design",
    "counterexample_cause",
    "design_certified",
    "sample_tolerances",
    "tolerances_of",
]


def tolerances_of(spec: Spec) -> Tolerances:
    """The spec's ``tolerances`` as the certifier's normalised parameters (each leg and each
    spring independently; names for the reports)."""
    robot_tol = spec.tolerances.robot
    springs_tol = spec.tolerances.springs
    expanded = spec.robot.expanded()
    geometry: list[tuple[int, tuple[tuple[str, float], ...]]] = []
    names: list[str] = []
    architecture = ARCHITECTURES[spec.robot.architecture]
    shorthand = architecture.shorthand if spec.robot.legs is None else None
    legs = tuple(leg.to_core() for leg in expanded.legs)
    shifts = {}  # the shorthand's own tolerances, per name the shifts of every leg
    if shorthand is not None:
        for field in shorthand.tolerances:
            width = float(getattr(robot_tol, field.name, None) or 0.0)
            if width:
                shifts[field.name] = shorthand.tolerance_shifts(field.name, width, legs)
    for leg_index in range(len(legs)):
        label = f"leg {leg_index + 1}"
        for name, by_leg in shifts.items():
            geometry.append((leg_index, by_leg[leg_index]))
            names.append(f"robot.{name} ({label})")
        for field in architecture.tolerance_fields():
            width = float(getattr(robot_tol, field.name, None) or 0.0)
            for name in field.core_fields if width else ():  # -w is the same interval as w
                geometry.append((leg_index, ((name, width),)))
                coordinate = f" {name[-1]}" if field.dimension == "point" else ""
                names.append(f"robot.legs.{field.name}{coordinate} ({label})")
    springs = architecture.spring_count(spec.springs.location)
    stiffness = (springs_tol.stiffness or 0.0,) * springs
    angle = (springs_tol.assembly_angle or 0.0,) * springs
    names += [f"springs.stiffness (spring {k + 1})" for k in range(springs) if stiffness[k]]
    names += [f"springs.assembly_angle (spring {k + 1})" for k in range(springs) if angle[k]]
    return Tolerances(tuple(geometry), stiffness, angle, tuple(names))


def budget_of(
    spec: Spec,
    *,
    max_boxes: int | None = None,
    time_limit: float | None = None,
    max_memory: float | None = None,
    progress: Callable[[Progress | None], None] | None = None,
) -> Budget:
    """The certifier's budgets: ``analysis.certify``, overridden by the given values.

    The time limit is one for the whole command: the budget's deadline is set now, and every
    stage given this budget (a certified design's refinement, then its proof) shares it.
    """
    settings = spec.analysis.certify
    return Budget(
        max_boxes=max_boxes if max_boxes is not None else settings.max_boxes,
        min_width=settings.min_width,
        time_limit=time_limit if time_limit is not None else settings.time_limit,
        precision=settings.precision,
        max_memory=max_memory if max_memory is not None else settings.max_memory,
        progress=progress,
    ).started_now()


@dataclass(frozen=True)
class _Setup:
    problem: Problem
    references: list[FloatArray] | None
    task: tasks.TaskPoses


def certification_problem(
    loaded: LoadedSpec,
    home_pose: FloatArray,
    *,
    preloads: FloatArray | None = None,
    torque_range: tuple[FloatArray, FloatArray] | None = None,
) -> _Setup:
    """The certifier's problem for the spec's task with springs mounted at ``home_pose``.

    Real spring parts (``springs.kind``): their limits enter as spring torque limits
    (:func:`preloadcli.analysis.springs.certified_limits`; the winding directions from
    ``preloads``, the fatigue interval from the sampled ``torque_range``).
    """
    spec = loaded.spec
    task = task_poses_of(loaded, "check")
    robot = robot_of(spec)
    limits = spec.limits
    home_pose = np.asarray(home_pose, dtype=np.float64)
    problem = Problem(
        robot=robot,
        tolerances=tolerances_of(spec),
        home_pose=planar_poses(home_pose),
        stiffness=np.asarray(spec.springs.stiffness, dtype=np.float64),
        wrench_set=wrench_set_of(spec),
        cases=np.asarray(spec.wrench.cases, dtype=np.float64).reshape(-1, robot.dof),
        threshold=-spec.actuators.epsilon + limits.margin,
        pieces=continuum.continuum(spec.task, task),
        ordered=task.kind == TaskKind.path,
        torque_limits=torque_limits_of(spec)  # max_spring_torque: a magnitude
        if preloads is None or not is_real(spec)
        else certified_limits(spec, np.asarray(preloads, dtype=np.float64), torque_range),
        strokes=strokes_of(spec),
        motion=certified_motion(spec),
    )
    references = None
    if task.kind == TaskKind.path:
        psi_home = home_spring_angles(spec, home_pose)
        model = build_model(spec, task.poses, psi_home, ordered=True, springs_needed=False)
        at_samples = _leg_references(robot, task.poses, home_pose, model.psi - psi_home)
        references = [at_samples[continuum.piece_starts(pieces, task)] for pieces in problem.pieces]
    return _Setup(problem, references, task)


def _leg_references(
    robot: Robot, poses: FloatArray, home_pose: FloatArray, changes: FloatArray
) -> FloatArray:
    """The certifier's branch references along a sampled path: per leg, the ``arctan2`` term
    of its spring vector's angle change from the home pose, unwrapped along the path
    (``changes``: the springs' sampled angle changes, continuous along it).

    One spring per leg: ``changes + k theta_turned``. Springs between legs (a spring map): the
    legs' own terms, unwrapped, each spring's last leg moved by the multiple of 2 pi that makes
    their combination the sampled spring's change (the kernel's convention).
    """
    arch = robot.architecture
    rows = arch.spring_maps.get(robot.spring_location)
    if rows is None:
        turned = poses[:, 2:3] - float(home_pose[2]) if arch.oriented else 0.0
        return np.asarray(changes + robot.turns * turned, dtype=np.float64)
    kin, home = kinematics(robot, poses), kinematics(robot, home_pose[None])
    angles = np.arctan2(kin.spring[..., 1], kin.spring[..., 0])
    start = np.arctan2(home.spring[0, :, 1], home.spring[0, :, 0])
    legs = np.unwrap(wrap_angle(angles - start), axis=0)
    return aligned_legs(legs, rows, changes)


@dataclass(frozen=True)
class CertificationResult:
    """A design's certificate, with what explains it.

    Attributes
    ----------
    certificate : Certificate
        The certifier's outcome (status, bounds, boxes, counterexample, ...).
    tolerance_names : tuple of str
        The toleranced parameters, in the order of a counterexample's ``deltas``.
    sensitive_to : str
        The tolerance the worst margin is most sensitive to ("" without tolerances).
    sensitivity : float
        How much the worst effort changes across that tolerance's half-width [N or N m].
    sensitivities : tuple of (str, float)
        Every tolerance with the margin it costs across its half-width at the worst pose
        [N or N m] (the derivative of the worst effort times one half-width), largest first.
    cause : CounterexampleCause or None
        With a counterexample: where it lies against the samples and which manufactured
        dimensions it needs.
    """

    certificate: Certificate
    tolerance_names: tuple[str, ...]
    sensitive_to: str
    sensitivity: float
    sensitivities: tuple[tuple[str, float], ...] = ()
    cause: CounterexampleCause | None = None
    threshold: float = 0.0
    """The least effort proven, ``-epsilon + limits.margin`` [N or N m]."""

    @property
    def certified(self) -> bool:
        """Proven over the continuous task and every robot within tolerance."""
        return self.certificate.status == CertificateStatus.certified

    @property
    def counterexample(self) -> FoundCounterexample | None:
        """The certifier's counterexample with its tolerances named and its cause."""
        found = self.certificate.counterexample
        if found is None:
            return None
        return FoundCounterexample(found, self.tolerance_names, self.cause)

    @property
    def undecided_boxes(self) -> int:
        """How many boxes stayed unproven."""
        c = self.certificate
        return int(max(c.undecided_count, c.undecided.shape[0]))

    @property
    def raise_budget(self) -> str | None:
        """Undecided: the budget that ran out (``max_boxes``, ``time_limit``, ``min_width`` or
        ``max_memory``), unless raising it may not help (stalled); None otherwise."""
        c = self.certificate
        if c.status != CertificateStatus.undecided or c.stalled or c.exhausted not in BUDGETS:
            return None
        return c.exhausted

    @property
    def worst_box(self) -> WorstBox | None:
        """The unproven box of the lowest bound, and what would decide it."""
        box = self.certificate.worst_box
        return None if box is None else WorstBox(box, self)


#: The certifier's budgets that can run out, by the name of their ``analysis.certify`` field.
BUDGETS = ("max_boxes", "time_limit", "min_width", "max_memory")


@dataclass(frozen=True)
class FoundCounterexample:
    """A counterexample of the certifier, its manufactured robot named.

    Attributes
    ----------
    found : Counterexample
        The certifier's: pose, actuator, effort, wrench, case, kind and the limit it leaves.
    tolerance_names : tuple of str
        The toleranced parameters, in the order of its ``deltas``.
    cause : CounterexampleCause or None
        Where it lies against the samples and which manufactured dimensions it needs.
    """

    found: Counterexample
    tolerance_names: tuple[str, ...]
    cause: CounterexampleCause | None

    @property
    def tolerances(self) -> dict[str, float]:
        """Each toleranced parameter's offset as a fraction of its half-width."""
        return {
            name: float(v) for name, v in zip(self.tolerance_names, self.found.deltas, strict=True)
        }

    @property
    def limit(self) -> float | None:
        """The spring torque or stroke limit it leaves (SI); None for backlash."""
        return None if self.found.kind == "effort" else float(self.found.limit)

    @property
    def where(self) -> str:
        """Where it lies against the samples and for which robot, in words ("" unknown)."""
        return "" if self.cause is None else self.cause.text

    @property
    def at_sample(self) -> int | None:
        """The task sample it is at (1-based), None between samples."""
        if self.cause is None or self.cause.at_sample is None:
            return None
        return self.cause.at_sample + 1

    @property
    def manufactured(self) -> tuple[ManufacturedDimension, ...]:
        """The manufactured robot's dimensions that differ from nominal."""
        return () if self.cause is None else self.cause.manufactured


@dataclass(frozen=True)
class BoxAdvice:
    """What would decide an unproven box (the reports word it).

    Attributes
    ----------
    interrupted : bool
        The run was interrupted.
    unevaluated : bool
        The budget ran out before the box was evaluated.
    thin_margin : tuple of (float, float) or None
        The design has almost no margin there: its least effort and the threshold.
    tighter : str or None
        The tolerance that causes most of the enclosure's width.
    stalled : bool
        The lowest bound did not move over the last half of the run.
    budget : str or None
        The budget that ran out (one of :data:`BUDGETS`), else None.
    """

    interrupted: bool
    unevaluated: bool
    thin_margin: tuple[float, float] | None
    tighter: str | None
    stalled: bool
    budget: str | None


@dataclass(frozen=True)
class WorstBox:
    """The unproven box of the lowest certified bound of a certification."""

    box: UndecidedBox
    certification: CertificationResult

    @property
    def pose_min(self) -> FloatArray:
        """The low corner of its poses' range [m, m, rad]."""
        return self.box.pose_range[:, 0]

    @property
    def pose_max(self) -> FloatArray:
        """The high corner of its poses' range [m, m, rad]."""
        return self.box.pose_range[:, 1]

    @property
    def tolerances(self) -> dict[str, tuple[float, float]]:
        """Each toleranced parameter's range over it, as fractions of its half-width."""
        names = self.certification.tolerance_names
        return {
            name: (float(lo), float(hi))
            for name, (lo, hi) in zip(names, self.box.deltas, strict=True)
        }

    @property
    def widest(self) -> str | None:
        """The parameter causing most of the enclosure's width: "task" or a tolerance."""
        box, names = self.box, self.certification.tolerance_names
        d = box.task_dimensions
        if box.widest >= d and box.widest - d < len(names):
            return names[box.widest - d]
        return "task" if 0 <= box.widest < d else None

    @property
    def advice(self) -> BoxAdvice:
        """What would decide it."""
        box, c = self.box, self.certification.certificate
        threshold = self.certification.threshold
        thin = np.isfinite(box.sampled) and box.sampled - threshold < 0.01 * max(
            1.0, abs(threshold)
        )
        widest = self.widest
        return BoxAdvice(
            interrupted=c.exhausted == "interrupted",
            unevaluated=not np.isfinite(box.bound),
            thin_margin=(float(box.sampled), threshold) if thin else None,
            tighter=widest if widest is not None and widest != "task" else None,
            stalled=bool(c.stalled),
            budget=c.exhausted if c.exhausted in BUDGETS else None,
        )


def certify_design(
    loaded: LoadedSpec,
    preloads: FloatArray,
    home_pose: FloatArray,
    *,
    budget: Budget | None = None,
    worst_pose: FloatArray | None = None,
    progress: Callable[[int], None] | None = None,
    cover: CertifiedDesign | None = None,
    torque_range: tuple[FloatArray, FloatArray] | None = None,
) -> CertificationResult:
    """Certify a design (preloads [N m] mounted at ``home_pose``) over the continuous task.

    ``worst_pose`` (the sampled check's worst pose) is where the sensitivity to each tolerance
    is measured. ``cover``: the certified design this design comes from, whose final boxes the
    proof starts from (most are proven at once); ``torque_range`` (the sampled spring torque
    range [N m]) makes real spring parts' fatigue limit part of the certificate.
    """
    spec = loaded.spec
    setup = certification_problem(loaded, home_pose, preloads=preloads, torque_range=torque_range)
    problem = setup.problem
    assembly = np.asarray(preloads, dtype=np.float64) / problem.stiffness
    from preloadcli.core.certifier import certify

    result = certify(
        problem,
        assembly,
        budget or budget_of(spec),
        setup.references,
        progress=progress,
        cover=None if cover is None or not cover.cover else cover.cover,
    )
    name, size = "", 0.0
    table: tuple[tuple[str, float], ...] = ()
    if problem.tolerances.count and worst_pose is not None:
        table = tuple(tolerance_costs(problem, assembly, worst_pose))
        name, size = table[0]
    cause = None
    if result.counterexample is not None:
        cause = counterexample_cause(problem, setup.task, result.counterexample)
    threshold = -spec.actuators.epsilon + spec.limits.margin
    return CertificationResult(
        result, problem.tolerances.names, name, size, table, cause, threshold=threshold
    )


#: Leg fields that are angles [rad] (reported in deg); every other leg field is a length [m].
_ANGLE_FIELDS = frozenset(
    field.name
    for architecture in ARCHITECTURES.values()
    for field in architecture.leg_fields
    if field.dimension == "angle"
)
#: Most manufactured dimensions a counterexample's sentence names (the report lists them all).
_NAMED_DIMENSIONS = 6
#: A counterexample this close to a sample [m, rad] is at that sample.
_AT_SAMPLE = 1e-9


@dataclass(frozen=True)
class ManufacturedDimension:
    """One dimension of a manufactured robot that differs from the nominal one.

    Attributes
    ----------
    name : str
        Which, with legs and springs numbered from 1 (``leg 2 length``, ``spring 1 stiffness``).
    nominal, manufactured : float
        Its value [m, rad, N m/rad; an assembly angle's error: 0 and the error, rad].
    text : str
        In the user's units: ``leg 2 length 50.050 mm (+0.050 mm)``, ``spring 1 stiffness
        0.9 N m/rad (-10 %)``, ``spring 3 assembly angle +0.500 deg``.
    """

    name: str
    nominal: float
    manufactured: float
    text: str


@dataclass(frozen=True)
class CounterexampleCause:
    """What a counterexample needs: where it lies against the samples, which robot.

    Attributes
    ----------
    at_sample : int or None
        The task sample it is at (0-based), or None when it lies between samples.
    between : tuple of int or None
        For a path, the two consecutive samples it lies between (0-based); None otherwise.
    nearest : int
        The nearest sample (0-based).
    manufactured : tuple of ManufacturedDimension
        The manufactured dimensions that differ from the nominal robot (empty: nominal).
    corner : bool
        Every toleranced parameter that differs is at an end of its range (a tolerance corner).
    text : str
        One sentence: "at task sample 37 of 441, for the manufactured robot (a tolerance corner)
        leg 1 length 50.050 mm (+0.050 mm), ..." or "between path samples 12 and 13 of 360, for
        the nominal robot".
    """

    at_sample: int | None
    between: tuple[int, int] | None
    nearest: int
    manufactured: tuple[ManufacturedDimension, ...]
    corner: bool
    text: str


def _manufactured(problem: Problem, deltas: FloatArray) -> list[ManufacturedDimension]:
    """The dimensions of the robot at normalised tolerances ``deltas`` that differ from nominal."""
    tolerances = problem.tolerances
    robot, factors, errors = tolerances.apply(problem.robot, tuple(float(d) for d in deltas))
    found = []
    for index, (nominal_leg, leg) in enumerate(zip(problem.robot.legs, robot.legs, strict=True)):
        for name, value in vars(nominal_leg).items():
            if name == "working_mode" or not isinstance(value, float | np.floating):
                continue
            built = float(getattr(leg, name))
            if built == float(value):
                continue
            label = f"leg {index + 1} {name.replace('_', ' ')}"
            if name in _ANGLE_FIELDS:
                text = (
                    f"{label} {np.rad2deg(built):.3f} deg "
                    f"({np.rad2deg(built - float(value)):+.3f} deg)"
                )
            else:
                text = f"{label} {built * 1e3:.3f} mm ({(built - float(value)) * 1e3:+.3f} mm)"
            found.append(ManufacturedDimension(label, float(value), built, text))
    for k in range(len(factors)):
        factor = float(factors[k])
        if factor != 1.0:
            rate = float(problem.stiffness[k])
            label = f"spring {k + 1} stiffness"
            text = f"{label} {rate * factor:.4g} N m/rad ({100 * (factor - 1):+.2f} %)"
            found.append(ManufacturedDimension(label, rate, rate * factor, text))
    for k in range(len(errors)):
        error = float(errors[k])
        if error != 0.0:
            label = f"spring {k + 1} assembly angle"
            found.append(
                ManufacturedDimension(label, 0.0, error, f"{label} {np.rad2deg(error):+.3f} deg")
            )
    return found


def counterexample_cause(
    problem: Problem, task: tasks.TaskPoses, counterexample: Counterexample
) -> CounterexampleCause:
    """Where a counterexample lies against the task's samples and which robot it needs.

    A counterexample at a sample of the task (a sampled check passed there) is one of a
    manufactured robot within the tolerances, never the nominal one; one between samples may be
    either. The manufactured robot is the certifier's normalised parameters turned into the
    dimensions that differ from nominal (:meth:`Tolerances.apply`).
    """
    poses = np.asarray(task.poses, dtype=np.float64)
    pose = np.asarray(counterexample.pose, dtype=np.float64)
    offsets = np.abs(poses - pose[None, :])
    distance = np.max(offsets, axis=1)
    nearest = int(np.argmin(distance))
    count = poses.shape[0]
    at_sample = nearest if float(distance[nearest]) <= _AT_SAMPLE else None
    between = None
    label = "path sample" if task.kind == TaskKind.path else "task sample"
    if at_sample is not None:
        where = f"at {label} {at_sample + 1} of {count} ({describe_pose(poses[at_sample])})"
    elif task.kind == TaskKind.path and count > 1:
        before = (nearest - 1) % count if task.closed else max(nearest - 1, 0)
        after = (nearest + 1) % count if task.closed else min(nearest + 1, count - 1)
        other = before if distance[before] <= distance[after] and before != nearest else after
        first, second = sorted((nearest, other))
        if task.closed and {first, second} == {0, count - 1}:
            first, second = count - 1, 0
        between = (first, second)
        where = f"between path samples {first + 1} and {second + 1} of {count}"
    else:
        gap = float(np.linalg.norm(poses[nearest, :2] - pose[:2])) * 1e3
        where = (
            f"between the task's samples (the nearest sample is {describe_pose(poses[nearest])}, "
            f"{gap:.3g} mm away)"
        )
    deltas = np.asarray(counterexample.deltas, dtype=np.float64)
    manufactured = _manufactured(problem, deltas) if deltas.size else []
    moved = deltas[deltas != 0.0]
    corner = bool(moved.size) and bool(np.all(np.abs(moved) == 1.0))
    if manufactured:
        kind = "a tolerance corner" if corner else "within the tolerances"
        named = ", ".join(m.text for m in manufactured[:_NAMED_DIMENSIONS])
        more = len(manufactured) - _NAMED_DIMENSIONS
        if more > 0:
            named += f" and {more} more (the report's counterexample.manufactured lists them)"
        robot = f"the manufactured robot ({kind}) {named}"
    else:
        robot = "the nominal robot"
    return CounterexampleCause(
        at_sample, between, nearest, tuple(manufactured), corner, f"{where}, for {robot}"
    )


def most_sensitive(problem: Problem, assembly: FloatArray, pose: FloatArray) -> tuple[str, float]:
    """The tolerance whose half-width moves the least worst-case effort at ``pose`` most."""
    return tolerance_costs(problem, assembly, pose)[0]


def tolerance_costs(
    problem: Problem, assembly: FloatArray, pose: FloatArray
) -> list[tuple[str, float]]:
    """Each tolerance with how much margin its half-width costs at ``pose``, largest first.

    Forward-mode derivatives (dual numbers over floats) of the least actuator's worst effort
    with respect to the normalised tolerances at the nominal robot, times one half-width
    [N or N m].
    """
    count = problem.tolerances.count
    deltas = variables([np.zeros(1)] * count)
    robot, factors, errors = problem.tolerances.apply(problem.robot, deltas)
    home = problem.home_pose
    x, y, theta = (np.array([float(v)]) for v in planar_poses(np.asarray(pose, dtype=np.float64)))
    with np.errstate(all="ignore"):
        model = model_at(numeric, robot, x, y, theta)
        start = model_at(numeric, robot, float(home[0]), float(home[1]), float(home[2]))
        dpsi = angle_changes(
            numeric, model.states, start.states, theta - float(home[2]), None, model.spring_rows
        )
        springs, actuators = problem.robot.spring_count, problem.robot.dof
        rates = tuple(float(problem.stiffness[k]) * factors[k] for k in range(springs))
        terms = effort_terms(
            numeric,
            model,
            dpsi,
            rates,
            errors,
            problem.wrench_set,
            problem.cases,
        )
    efforts = [
        terms.offsets[i]
        - sum(terms.coefficients[i][k] * float(assembly[k]) for k in range(springs))
        for i in range(actuators)
    ]
    values = np.array([float(np.asarray(getattr(e, "value", e)).ravel()[0]) for e in efforts])
    worst = int(np.argmin(values))
    gradient = np.asarray(getattr(efforts[worst], "grad", np.zeros((1, count)))).reshape(-1)
    order = np.argsort(-np.abs(gradient), kind="stable")
    return [(problem.tolerances.names[j], float(abs(gradient[j]))) for j in order]


@dataclass(frozen=True)
class ToleranceSample:
    """Manufactured robots drawn within the tolerances and checked at the sampled poses.

    Attributes
    ----------
    robots : int
        How many.
    seed : int
        Of the generator.
    failing : int
        How many can have backlash somewhere on the sampled task.
    worst_margin : float
        The least margin above ``-epsilon + margin`` over all of them [N or N m].
    worst_deltas : ndarray
        The normalised tolerances of the worst robot.
    """

    robots: int
    seed: int
    failing: int
    worst_margin: float
    worst_deltas: FloatArray
    names: tuple[str, ...] = ()
    """The toleranced parameters, in the order of ``worst_deltas``."""

    @property
    def worst_tolerances(self) -> dict[str, float]:
        """The worst robot: each toleranced parameter's offset as a fraction of its
        half-width."""
        return {name: float(v) for name, v in zip(self.names, self.worst_deltas, strict=True)}


def sample_tolerances(
    loaded: LoadedSpec, preloads: FloatArray, home_pose: FloatArray, count: int, seed: int = 0
) -> ToleranceSample:
    """Check ``count`` manufactured robots (tolerances drawn uniformly, seeded) at the sampled
    poses of the task, each through the fused kernel (and, for a robot with mass, its own
    motion's load): a quick estimate beside the proof."""
    spec = loaded.spec
    setup = certification_problem(loaded, home_pose)
    problem = setup.problem
    tolerances = problem.tolerances
    poses = np.asarray(setup.task.poses)
    rng = np.random.default_rng(seed)
    assembly = np.asarray(preloads, dtype=np.float64) / problem.stiffness
    deltas = rng.uniform(-1.0, 1.0, (count, tolerances.count))
    margins = np.empty(count)
    for n in range(count):  # one kernel call (all poses at once) per manufactured robot
        robot, factors, errors = tolerances.apply(problem.robot, tuple(deltas[n]))
        robot = dataclasses.replace(
            robot, legs=tuple(leg.replace(**_floats(leg)) for leg in robot.legs)
        )
        rates = problem.stiffness * np.asarray(factors, dtype=np.float64)
        actual = rates * (assembly + np.asarray(errors, dtype=np.float64))
        psi_home = kinematics(robot, home_pose[None]).psi[0]
        out = check_kernel(
            robot,
            poses,
            home_pose,
            psi_home,
            rates,
            actual,
            problem.wrench_set,
            problem.cases,
            threshold=-problem.threshold,
            ordered=problem.ordered,
        )
        worst_force, case_forces = out.worst_force, out.case_forces
        assert worst_force is not None and case_forces is not None  # per_pose (default)
        if problem.motion is not None:  # the motion's load of this robot (docs/dynamics.md)
            rows = wrench_rows(kinematics(robot, poses).j)
            motion = motion_efforts(spec, robot, poses, rows, times=setup.task.times)
            assert motion is not None
            worst_force = worst_force - motion.total
            case_forces = case_forces - motion.total[None]
        lowest = float(np.min(worst_force))
        if problem.cases.size:
            lowest = min(lowest, float(np.min(case_forces)))
        margins[n] = lowest - problem.threshold
    worst = int(np.argmin(margins)) if count else 0
    slack = 1e-9 * max(1.0, spec.actuators.epsilon)
    return ToleranceSample(
        robots=count,
        seed=seed,
        failing=int(np.count_nonzero(margins < -slack)),
        worst_margin=float(margins[worst]) if count else float("nan"),
        worst_deltas=deltas[worst] if count else np.zeros(0),
        names=tolerances.names,
    )


def _floats(leg: object) -> dict[str, float]:
    """A leg's numeric parameters as plain floats (the kernel's fast path)."""
    return {
        name: float(value)
        for name, value in vars(leg).items()
        if isinstance(value, float | np.floating | np.ndarray) and name != "working_mode"
    }


def design_certified(
    loaded: LoadedSpec,
    start: FloatArray,
    home_pose: FloatArray,
    objective: str,
    *,
    budget: Budget | None = None,
    rounding: float = 0.0,
) -> CertifiedDesign:
    """Preloads whose constraints hold over the continuous task and the tolerances, refined
    from the sampled optimum ``start`` [N m], minimising ``objective``
    (:func:`~preloadcli.solvers.certified.certified_design`).
    """
    from preloadcli.solvers.certified import certified_design

    setup = certification_problem(loaded, home_pose, preloads=start)
    return certified_design(
        setup.problem,
        start,
        objective,
        budget or budget_of(loaded.spec),
        setup.references,
        rounding=rounding,
    )
