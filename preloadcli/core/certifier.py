"""Certified backlash margins: branch and bound over boxes of the task and the tolerances.

A sampled check sees the task at its samples; this module proves, over every pose of the
continuous task (:mod:`preloadcli.continuum`) and every robot within its manufacturing
tolerances, that each actuator's worst-case effort (:mod:`preloadcli.core.effort`) stays at or
above a threshold. Each box of parameters ``(u, delta)`` (the task's unit-box parameters and the
normalised tolerances ``delta in [-1, 1]``) is enclosed rigorously by the centred (mean-value)
form of :mod:`preloadcli.core.enclosure` over outward-rounded intervals. A box is

- **proven** when, over the whole box, every leg reaches (its reach term > 0), ``det J`` keeps
  one sign (no singularity), every actuator's effort and every listed case's is >= the
  threshold, and the spring torques and actuator strokes stay within their limits;
- a **counterexample** when an ordinary floating-point evaluation at a point of it (its centre,
  and the corner of the tolerance box its gradient points to) is below the threshold: a real
  pose of a real robot in backlash;
- otherwise **split** in two along the parameter whose share of the enclosure's width
  (``|gradient| x half-width``) is largest, until it is proven, a counterexample is found, or a
  budget is spent (smallest box, number of boxes, time): then the verdict is **undecided**.

Besides the verdict, the certified lower bound of each actuator's minimum effort is tightened to
within ``precision`` of the least sampled value, so that it can be reported beside it.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from preloadcli import continuum
from preloadcli.core import numeric
from preloadcli.core.architecture import ActuatorMaps, Robot
from preloadcli.core.dual import Dual, narrowed, widened
from preloadcli.core.effort import angle_changes, effort_terms, model_at
from preloadcli.core.enclosure import CentredForm, centred_form
from preloadcli.core.intervals import Interval, stack
from preloadcli.core.robot import FloatArray, wrap_angle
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
        Relative half-width per spring: ``K'_k = K_k (1 + delta_j * stiffness[k])``.
    assembly_angle : tuple of float
        Half-width per spring [rad]: the assembly angle is ``zeta0_k + delta_j * angle[k]``.
    names : tuple of str
        How reports name each parameter, in order (geometry, stiffness, assembly angles).
    """

    geometry: tuple[tuple[int, tuple[tuple[str, float], ...]], ...] = ()
    stiffness: tuple[float, float, float] = (0.0, 0.0, 0.0)
    assembly_angle: tuple[float, float, float] = (0.0, 0.0, 0.0)
    names: tuple[str, ...] = ()

    @property
    def count(self) -> int:
        """Number of toleranced parameters (each its own dimension of a box)."""
        springs = sum(1 for v in self.stiffness if v) + sum(1 for v in self.assembly_angle if v)
        return len(self.geometry) + springs

    def apply(
        self, robot: Robot, deltas: tuple[Any, ...]
    ) -> tuple[Robot, tuple[Any, Any, Any], tuple[Any, Any, Any]]:
        """The manufactured robot, spring-rate factors and assembly-angle errors at ``deltas``."""
        legs = list(robot.legs)
        position = 0
        for leg, fields in self.geometry:
            delta = deltas[position]
            changes = {name: getattr(legs[leg], name) + delta * weight for name, weight in fields}
            legs[leg] = legs[leg].replace(**changes)
            position += 1
        factors: list[Any] = [1.0, 1.0, 1.0]
        for k, width in enumerate(self.stiffness):
            if width:
                factors[k] = 1.0 + deltas[position] * width
                position += 1
        angles: list[Any] = [0.0, 0.0, 0.0]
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
        Where the springs are mounted [m, m, rad].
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
        ``(min, max)`` spring torques over the task [N m], or None.
    strokes : tuple of (tuple of float or None)
        Per actuator, limits of its coordinate ``q``.
    """

    robot: Robot
    tolerances: Tolerances
    home_pose: FloatArray
    stiffness: FloatArray
    wrench_set: WrenchSet
    cases: FloatArray
    threshold: float
    pieces: list[continuum.Pieces]
    ordered: bool
    torque_limits: tuple[FloatArray | None, FloatArray | None] = (None, None)
    strokes: tuple[tuple[float, float] | None, ...] = (None, None, None)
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
    batch : int
        Boxes evaluated per vectorised call.
    tighten_boxes, tighten_seconds : int, float
        How many of the boxes (and seconds) may go to tightening the bound to ``precision``
        once a box is proven: the verdict never waits for it.
    """

    max_boxes: int = 2_000_000
    min_width: float = 1e-9
    time_limit: float = 600.0
    precision: float = 0.01
    batch: int = 4096
    tighten_boxes: int = 100_000
    tighten_seconds: float = 5.0


@dataclass(frozen=True)
class Counterexample:
    """A real pose (of a real robot within tolerance) where an effort falls below threshold.

    Attributes
    ----------
    pose : ndarray, shape (3,)
        [m, m, rad].
    actuator : int
        1-based.
    force : float
        Its effort there by ordinary floating point [N or N m].
    wrench : ndarray, shape (3,)
        The admissible wrench (or listed case) that gives it [N, N, N m].
    case : int or None
        The listed case (0-based), or None for the admissible set.
    deltas : ndarray
        The normalised tolerance parameters of that robot.
    """

    pose: FloatArray
    actuator: int
    force: float
    wrench: FloatArray
    case: int | None
    deltas: FloatArray


@dataclass(frozen=True)
class Certificate:
    """The outcome of :func:`certify`.

    Attributes
    ----------
    status : str
        ``certified``, ``backlash`` (a counterexample) or ``undecided``.
    lower_bound : ndarray, shape (3,)
        Per actuator, a certified lower bound of its minimum worst-case effort over the
        continuous task (and the listed cases, and the tolerances) [N or N m]; ``-inf`` where
        part of the task was never evaluated (the run stopped at a counterexample or a budget).
    sampled_min : ndarray, shape (3,)
        Per actuator, the least effort found by ordinary evaluation at the boxes' points.
    boxes : int
        Boxes evaluated.
    seconds : float
        Time taken.
    enclosure_seconds : float
        Of which evaluating enclosures.
    counterexample : Counterexample or None
        With status ``backlash``.
    undecided : ndarray, shape (U, 3, 2)
        With status ``undecided``: the unproven boxes' pose ranges (x, y, theta lo/hi).
    reasons : tuple of str
        Why boxes stayed unproven (``effort``, ``reach``, ``singular``, ``limits``).
    exhausted : str
        The budget that ran out (``max_boxes``, ``min_width``, ``time_limit``) or "".
    singular : ndarray, shape (3,) or None
        A pose where ``det J`` changes sign between two points of one box (a singularity of
        the continuous task), if one was seen.
    unreachable : ndarray, shape (3,) or None
        A pose of the task some leg cannot reach, if one was seen.
    proven_boxes : ndarray, shape (P, 3, 2)
        The proven boxes' pose ranges (for plots; at most 20 000 kept).
    """

    status: str
    lower_bound: FloatArray
    sampled_min: FloatArray
    boxes: int
    seconds: float
    enclosure_seconds: float
    counterexample: Counterexample | None
    undecided: FloatArray
    reasons: tuple[str, ...]
    exhausted: str
    singular: FloatArray | None = None
    unreachable: FloatArray | None = None
    proven_boxes: FloatArray = field(default_factory=lambda: np.zeros((0, 3, 2)))


# --- the boxes -------------------------------------------------------------------------------


@dataclass
class _Boxes:
    """A batch of boxes of one piece kind: unit-box parameters, tolerances, branch references,
    and the lower bounds of their parents (valid for them until they are evaluated)."""

    group: int  # index into problem.pieces
    piece: np.ndarray  # (B,) row of the group's table
    lo: FloatArray  # (B, d + t)
    hi: FloatArray  # (B, d + t)
    near: FloatArray  # (B, 3) branch reference of each spring's arctan2 term
    bound: FloatArray  # (B, 3) a lower bound of each actuator's effort over the box
    proven: np.ndarray | None = None  # (B,) inside a box already proven (split to tighten)

    def __len__(self) -> int:
        return int(self.piece.shape[0])

    @property
    def inside_proven(self) -> np.ndarray:
        return np.zeros(len(self), dtype=bool) if self.proven is None else self.proven

    def take(self, mask: np.ndarray) -> _Boxes:
        return _Boxes(
            self.group,
            self.piece[mask],
            self.lo[mask],
            self.hi[mask],
            self.near[mask],
            self.bound[mask],
            self.inside_proven[mask],
        )


def _initial_boxes(problem: Problem, group: int) -> _Boxes:
    """Each piece cut into its initial grid (a path's piece is one box), tolerances whole."""
    pieces = problem.pieces[group]
    d = pieces.dimensions
    t = problem.tolerances.count
    splits = pieces.splits[:d] if len(pieces.splits) >= d else pieces.splits + (1,)
    axes = [np.linspace(0.0, 1.0, n + 1) for n in splits]
    grids = np.meshgrid(*[np.arange(n) for n in splits], indexing="ij")
    cells = np.stack([g.ravel() for g in grids], axis=-1)  # (M, d)
    count = len(pieces.table) * len(cells)
    piece = np.repeat(np.arange(len(pieces.table)), len(cells))
    cells = np.tile(cells, (len(pieces.table), 1))
    lo = np.empty((count, d + t))
    hi = np.empty((count, d + t))
    for j in range(d):
        lo[:, j] = axes[j][cells[:, j]]
        hi[:, j] = axes[j][cells[:, j] + 1]
    lo[:, d:] = -1.0
    hi[:, d:] = 1.0
    return _Boxes(group, piece, lo, hi, np.zeros((count, 3)), np.full((count, 3), -np.inf))


# --- evaluation ------------------------------------------------------------------------------


def _quantities(
    xp: Any,
    problem: Problem,
    pieces: continuum.Pieces,
    rows: FloatArray,
    near: FloatArray | None,
    assembly: FloatArray,
    params: tuple[Any, ...],
    design: bool = False,
) -> dict[str, list[Any]]:
    """Everything a box is judged by, at parameters ``params`` (task, then tolerances).

    Keys: ``worst`` (3), ``cases`` (3 C) and ``torque`` (3) at the assembly angles ``zeta0``
    [rad]; ``det`` (1), ``reach`` (3), ``q`` (3); with ``design`` also the affine terms in
    ``zeta0`` (:class:`~preloadcli.core.effort.EffortTerms`): ``offsets`` (3),
    ``case_offsets`` (3 C), ``torque_offsets`` (3), ``coefficients`` (9, ``[i * 3 + k]``) and
    ``torque_rates`` (3).
    """
    d = pieces.dimensions
    directions = params[0].directions if isinstance(params[0], Dual) else 0
    springs_only = not problem.tolerances.geometry
    task = params[:d]
    if springs_only and directions > d:  # the kinematics depend on the task's parameters only
        task = tuple(narrowed(p, d) for p in task)
    x, y, theta = continuum.pose(xp, pieces, rows, task)
    robot, factors, angle_errors = problem.tolerances.apply(problem.robot, params[d:])
    home = problem.home_pose
    model = model_at(xp, robot, x, y, theta)
    start = _home_model(xp, problem, robot, rigorous=not isinstance(x, np.ndarray | float))
    dpsi = angle_changes(xp, model.states, start.states, theta - float(home[2]), near)
    if springs_only and directions > d:
        model, dpsi = _widened(model, directions), tuple(widened(v, directions) for v in dpsi)
    rates = tuple(float(problem.stiffness[k]) * factors[k] for k in range(3))
    terms = effort_terms(
        xp,
        model,
        dpsi,
        rates,
        angle_errors,
        problem.wrench_set,
        problem.cases,
    )
    out: dict[str, list[Any]] = {
        "det": [model.maps.det],
        "reach": [state.reach for state in model.states],
        "q": [state.q for state in model.states],
    }
    if assembly is not None:
        z = [assembly[..., k] for k in range(3)]
        push = [sum(terms.coefficients[i][k] * z[k] for k in range(3)) for i in range(3)]
        out["worst"] = [terms.offsets[i] - push[i] for i in range(3)]
        out["cases"] = [case[i] - push[i] for case in terms.case_offsets for i in range(3)]
        out["torque"] = [terms.rates[k] * z[k] + terms.torque_offsets[k] for k in range(3)]
    if design:
        out["offsets"] = list(terms.offsets)
        out["case_offsets"] = [case[i] for case in terms.case_offsets for i in range(3)]
        out["torque_offsets"] = list(terms.torque_offsets)
        out["coefficients"] = [terms.coefficients[i][k] for i in range(3) for k in range(3)]
        out["torque_rates"] = list(terms.rates)
    return out


def _widened(model: Any, directions: int) -> Any:
    """The kinematics' numbers padded with zero derivatives up to ``directions``."""
    maps = model.maps
    states = tuple(
        dataclasses.replace(
            state,
            **{
                name: widened(getattr(state, name), directions)
                for name in ("q", "reach", "spring_x", "spring_y")
            },
        )
        for state in model.states
    )
    wider = ActuatorMaps(
        rows=tuple(tuple(widened(v, directions) for v in row) for row in maps.rows),
        springs=tuple(tuple(widened(v, directions) for v in row) for row in maps.springs),
        det=widened(maps.det, directions),
    )
    return dataclasses.replace(model, states=states, maps=wider)


def _home_model(xp: Any, problem: Problem, robot: Robot, rigorous: bool) -> Any:
    """The robot at the home pose: once per problem for the nominal geometry (as thin intervals
    where the evaluation is rigorous), per call where the geometry is toleranced."""
    home = problem.home_pose
    if problem.tolerances.geometry:  # the home pose's kinematics depend on the tolerances
        return model_at(xp, robot, float(home[0]), float(home[1]), float(home[2]))
    key = "interval" if rigorous else "float"
    cache = problem.cache
    if key not in cache:
        pose: tuple[Any, ...] = (
            tuple(Interval.point(np.asarray(float(v))) for v in home)
            if rigorous
            else tuple(float(v) for v in home)
        )
        cache[key] = model_at(xp, robot, *pose)
    return cache[key]


_ORDER = (
    "worst",
    "cases",
    "det",
    "reach",
    "torque",
    "q",
    "offsets",
    "case_offsets",
    "torque_offsets",
    "coefficients",
    "torque_rates",
)


def _flatten(values: dict[str, list[Any]]) -> tuple[list[Any], dict[str, slice]]:
    flat: list[Any] = []
    layout: dict[str, slice] = {}
    for key in _ORDER:
        if key in values:
            layout[key] = slice(len(flat), len(flat) + len(values[key]))
            flat.extend(values[key])
    return flat, layout


def enclose(
    problem: Problem, boxes: _Boxes, assembly: FloatArray, design: bool = False
) -> tuple[CentredForm, dict[str, slice]]:
    """Centred-form enclosures of the box quantities (:func:`_quantities`) over ``boxes``."""
    pieces = problem.pieces[boxes.group]
    rows = pieces.table[boxes.piece]
    layout: dict[str, slice] = {}

    def function(xp: Any, *params: Any) -> list[Any]:
        values = _quantities(xp, problem, pieces, rows, boxes.near, assembly, params, design)
        flat, where = _flatten(values)
        layout.update(where)
        shape = (len(boxes),)
        return [
            value if np.shape(_value_of(value)) == shape else value + np.zeros(shape)
            for value in flat
        ]

    box = [Interval(boxes.lo[:, j], boxes.hi[:, j]) for j in range(boxes.lo.shape[1])]
    form = centred_form(function, box)
    return form, layout


def _value_of(value: Any) -> Any:
    inner = getattr(value, "value", value)
    return getattr(inner, "lo", inner)


def evaluate_points(
    problem: Problem,
    group: int,
    piece: np.ndarray,
    points: FloatArray,
    near: FloatArray | None,
    assembly: FloatArray,
) -> dict[str, FloatArray]:
    """The box quantities by ordinary floating point at points ``(B, d + t)``."""
    pieces = problem.pieces[group]
    rows = pieces.table[piece]
    params = tuple(points[:, j] for j in range(points.shape[1]))
    with np.errstate(all="ignore"):
        values = _quantities(numeric, problem, pieces, rows, near, assembly, params)
    count = points.shape[0]
    return {
        key: np.stack(
            [np.broadcast_to(np.asarray(v, dtype=np.float64), (count,)) for v in vals], -1
        )
        if vals
        else np.zeros((count, 0))
        for key, vals in values.items()
    }


def branch_references(
    problem: Problem,
    group: int,
    piece: np.ndarray,
    points: FloatArray,
    previous: FloatArray | None,
    previous_points: FloatArray | None,
) -> FloatArray:
    """Reference values (branches) of each spring's ``arctan2`` term at points ``(B, d + t)``.

    Workspace: the term at the point, with its spring angle change taken within pi of the home
    pose's (the sampled check's convention). Path: continued from the references
    ``previous`` at ``previous_points`` (the parent box's centre, or the path's sampled, unwrapped
    angles), by the change between the two points wrapped to (-pi, pi].
    """
    pieces = problem.pieces[group]
    rows = pieces.table[piece]
    d = pieces.dimensions
    home = problem.home_pose

    def term(at: FloatArray) -> tuple[FloatArray, FloatArray]:
        params = tuple(at[:, j] for j in range(d))
        x, y, theta = continuum.pose(np, pieces, rows, params)
        with np.errstate(all="ignore"):
            model = model_at(np, problem.robot, x, y, theta)
            start = model_at(np, problem.robot, float(home[0]), float(home[1]), float(home[2]))
            turns = angle_changes(np, model.states, start.states, 0.0)
        return np.stack([np.broadcast_to(t, x.shape) for t in turns], -1), np.broadcast_to(
            theta - float(home[2]), x.shape
        )

    angles, turned = term(points)
    k = problem.robot.turns
    if previous is None or previous_points is None:
        # within pi of home: dpsi = angle - k turned wrapped to (-pi, pi]
        return wrap_angle(angles - k * turned[:, None]) + k * turned[:, None]
    before, _ = term(previous_points)
    return previous + wrap_angle(angles - before)


# --- branch and bound ------------------------------------------------------------------------


def certify(
    problem: Problem,
    assembly: FloatArray,
    budget: Budget = Budget(),
    path_references: list[FloatArray] | None = None,
    progress: Callable[[int], None] | None = None,
) -> Certificate:
    """Prove (or refute) that every effort stays >= ``problem.threshold`` (module docstring).

    Parameters
    ----------
    problem : Problem
        What is certified.
    assembly : ndarray, shape (3,)
        The design's assembly angles ``zeta0`` [rad] (preload / nominal rate).
    budget : Budget
        When to give up.
    path_references : list of ndarray, optional
        For a path: per piece group, the unwrapped ``arctan2`` terms at each piece's start
        ``(P, 3)`` (from the sampled evaluation), so that the certified branch is the sampled
        one.
    progress : callable, optional
        ``progress(boxes evaluated so far)`` after each batch.
    """
    run = _Run(problem, np.asarray(assembly, dtype=np.float64), budget)
    queue = [
        _with_references(problem, _initial_boxes(problem, group), path_references)
        for group in range(len(problem.pieces))
    ]
    while queue and run.outcome is None:
        boxes = queue.pop()
        if len(boxes) > budget.batch:  # evaluate one batch, keep the rest for later
            queue.append(boxes.take(np.arange(len(boxes)) >= budget.batch))
            boxes = boxes.take(np.arange(len(boxes)) < budget.batch)
        if run.out_of_budget():
            queue.append(boxes)
            break
        children = run.step(boxes)
        if children is not None and len(children):
            queue.append(children)
        if progress is not None:
            progress(run.evaluated)
    return run.certificate([rest for rest in queue if len(rest)])


class _Run:
    """The state of one branch and bound."""

    def __init__(self, problem: Problem, assembly: FloatArray, budget: Budget) -> None:
        self.problem = problem
        self.assembly = assembly
        self.budget = budget
        self.started = time.perf_counter()
        self.enclosure_time = 0.0
        self.evaluated = 0
        self.lower = np.full(3, np.inf)
        self.sampled = np.full(3, np.inf)
        self.undecided: list[FloatArray] = []
        self.proven: list[FloatArray] = []
        self.reasons: set[str] = set()
        self.exhausted = ""
        self.singular: FloatArray | None = None
        self.unreachable: FloatArray | None = None
        self.counterexample: Counterexample | None = None
        self.outcome: str | None = None  # set when a counterexample or a bad pose ends the run
        self.slack = 1e-9 * max(1.0, abs(problem.threshold))

    def out_of_budget(self) -> bool:
        if self.evaluated >= self.budget.max_boxes:
            self.exhausted = "max_boxes"
        elif time.perf_counter() - self.started > self.budget.time_limit:
            self.exhausted = "time_limit"
        return bool(self.exhausted) and self.exhausted != "min_width"

    def step(self, boxes: _Boxes) -> _Boxes | None:
        """Evaluate a batch; return the boxes to evaluate next (its children)."""
        problem = self.problem
        d = problem.pieces[boxes.group].dimensions
        count = len(boxes)
        assembly = np.broadcast_to(self.assembly, (count, 3))
        tick = time.perf_counter()
        form, layout = enclose(problem, boxes, assembly)
        self.enclosure_time += time.perf_counter() - tick
        self.evaluated += count

        def part(name: str) -> Interval:
            return stack(list(form.enclosure[layout[name]]), axis=-1)

        worst = part("worst")
        cases = part("cases").lo.reshape(count, -1, 3) if problem.cases.size else None
        effort_lo = worst.lo if cases is None else np.minimum(worst.lo, cases.min(axis=1))
        reach, det = part("reach"), part("det")
        ok_reach = np.all(reach.lo > 0.0, axis=-1)
        ok_det = (det.lo[:, 0] > 0.0) | (det.hi[:, 0] < 0.0)
        ok_effort = np.all(effort_lo >= problem.threshold, axis=-1)
        ok_limits = _within_limits(problem, part("torque"), part("q"))
        good = ok_reach & ok_det
        bound = np.where(good[:, None], np.maximum(effort_lo, boxes.bound), boxes.bound)
        proven = (good & ok_effort & ok_limits) | boxes.inside_proven

        points, values = self._points(boxes, form, layout, d)
        efforts = values["worst"]
        if problem.cases.size:
            efforts = np.minimum(efforts, values["cases"].reshape(count, -1, 3).min(axis=1))
        reachable = np.all(values["reach"] > 0.0, axis=-1) & np.isfinite(values["det"][:, 0])
        self.sampled = np.minimum(
            self.sampled, np.where(reachable[:, None], efforts, np.inf).min(axis=0)
        )
        if not np.all(reachable):
            self.unreachable = _poses(problem, boxes, points)[int(np.argmin(reachable))]
            self.outcome = "unreachable"
            return None
        below = efforts < problem.threshold - self.slack
        if np.any(below):
            box, actuator = (int(v) for v in np.argwhere(below)[0])
            self.counterexample = _counterexample(problem, boxes, points, box, actuator, values)
            self.lower = np.minimum(self.lower, bound.min(axis=0))
            self.outcome = "backlash"
            return None

        # tighten the reported bound near the minimum; split whatever is not proven
        loose = proven & np.any(bound < (self.sampled - self.budget.precision), axis=-1)
        loose &= (self.budget.precision > 0) & self._may_tighten()
        split = ~proven | loose
        tiny = np.all((boxes.hi - boxes.lo)[:, :d] <= self.budget.min_width, axis=-1)
        finished = (proven & ~loose) | (split & tiny)
        if np.any(finished):
            self.lower = np.minimum(self.lower, bound[finished].min(axis=0))
        if np.any(proven & ~loose) and sum(len(p) for p in self.proven) < 20_000:
            self.proven.append(_pose_ranges(problem, boxes.take(proven & ~loose)))
        stuck = split & tiny & ~proven
        if np.any(stuck):
            self.exhausted = self.exhausted or "min_width"
            self.undecided.append(_pose_ranges(problem, boxes.take(stuck)))
            self.reasons.update(_why(ok_reach, ok_det, ok_effort, ok_limits, stuck))
            if self.singular is None and np.any(stuck & ~ok_det):
                self.singular = _crossing(problem, boxes.take(stuck & ~ok_det))
        split &= ~tiny
        if not np.any(split):
            return None
        parents = boxes.take(split)
        parents.bound = bound[split]
        parents.proven = proven[split]
        return _split(problem, parents, form.gradient, layout, d, split)

    def _may_tighten(self) -> bool:
        """Whether the tightening of the bound may still take boxes and time."""
        budget = self.budget
        elapsed = time.perf_counter() - self.started
        return self.evaluated < budget.tighten_boxes and elapsed < budget.tighten_seconds

    def _points(
        self, boxes: _Boxes, form: CentredForm, layout: dict[str, slice], d: int
    ) -> tuple[FloatArray, dict[str, FloatArray]]:
        """Ordinary evaluation at each box's centre, or at the corner of its tolerance box that
        its gradient points to where that is lower (a likelier counterexample)."""
        problem = self.problem
        count = len(boxes)
        assembly = np.broadcast_to(self.assembly, (count, 3))
        points = 0.5 * (boxes.lo + boxes.hi)
        values = evaluate_points(problem, boxes.group, boxes.piece, points, boxes.near, assembly)
        if not problem.tolerances.count:
            return points, values
        gradients = np.stack([g.mid for g in form.gradient[layout["worst"]]], axis=1)
        lowest = np.argmin(values["worst"], axis=-1)
        direction = gradients[np.arange(count), lowest, d:]
        corner = points.copy()
        corner[:, d:] = np.where(direction > 0, boxes.lo[:, d:], boxes.hi[:, d:])
        at_corner = evaluate_points(problem, boxes.group, boxes.piece, corner, boxes.near, assembly)
        better = at_corner["worst"].min(axis=-1) < values["worst"].min(axis=-1)
        for key in values:
            values[key] = np.where(better[:, None], at_corner[key], values[key])
        return np.where(better[:, None], corner, points), values

    def certificate(self, pending: list[_Boxes]) -> Certificate:
        """The verdict and bounds; ``pending`` boxes were never evaluated (a budget ran out)."""
        lower = self.lower.copy()
        for rest in pending:  # boxes never evaluated: their parents' bounds hold for them
            lower = np.minimum(lower, rest.bound.min(axis=0))
        if self.outcome is None:
            for rest in pending:
                unproven = rest.take(~rest.inside_proven)
                if len(unproven):
                    self.undecided.append(_pose_ranges(self.problem, unproven))
                    self.reasons.add("budget")
        if self.counterexample is not None:
            status = "backlash"
        elif self.undecided or self.unreachable is not None:
            status = "undecided"
        else:
            status = "certified"
        return Certificate(
            status=status,
            lower_bound=lower,
            sampled_min=self.sampled,
            boxes=self.evaluated,
            seconds=time.perf_counter() - self.started,
            enclosure_seconds=self.enclosure_time,
            counterexample=self.counterexample,
            undecided=np.concatenate(self.undecided) if self.undecided else np.zeros((0, 3, 2)),
            reasons=tuple(sorted(self.reasons)),
            exhausted=self.exhausted if status == "undecided" else "",
            singular=self.singular,
            unreachable=self.unreachable,
            proven_boxes=np.concatenate(self.proven) if self.proven else np.zeros((0, 3, 2)),
        )


def _with_references(
    problem: Problem, boxes: _Boxes, path_references: list[FloatArray] | None
) -> _Boxes:
    """Initial boxes with the branch references of their centres.

    A path's boxes tile each piece in order from its start, so the references are the sampled
    branch at the piece's start continued through the boxes' starts and centres (each step's
    change wrapped to (-pi, pi]: the boxes are small enough that a spring turns by less).
    """
    d = problem.pieces[boxes.group].dimensions
    centres = 0.5 * (boxes.lo + boxes.hi)
    if not problem.ordered:
        boxes.near = branch_references(problem, boxes.group, boxes.piece, centres, None, None)
        return boxes
    assert path_references is not None
    pieces = len(problem.pieces[boxes.group].table)
    per_piece = len(boxes) // pieces  # _initial_boxes: piece-major, in order along the piece
    points = np.empty((2 * len(boxes), centres.shape[1]))
    points[0::2] = centres
    points[0::2, :d] = boxes.lo[:, :d]
    points[1::2] = centres
    sequence = np.repeat(boxes.piece, 2)
    starts = path_references[boxes.group][sequence]
    zero = np.zeros_like(points)
    zero[:, d:] = points[:, d:]
    # the arctan2 term along each piece, from its start, unwrapped
    at_start = branch_references(problem, boxes.group, sequence, zero, starts, zero)
    along = branch_references(problem, boxes.group, sequence, points, at_start, zero) - at_start
    along = along.reshape(pieces, 2 * per_piece, 3)
    steps = np.diff(along, axis=1, prepend=0.0)
    unwrapped = np.cumsum((steps + np.pi) % (2 * np.pi) - np.pi, axis=1).reshape(-1, 3)
    boxes.near = (starts + unwrapped)[1::2]
    return boxes


def _within_limits(problem: Problem, torque: Interval, q: Interval) -> np.ndarray:
    ok = np.ones(torque.shape[0], dtype=bool)
    low, high = problem.torque_limits
    if low is not None:
        ok &= np.all(torque.lo >= low, axis=-1)
    if high is not None:
        ok &= np.all(torque.hi <= high, axis=-1)
    for leg, stroke in enumerate(problem.strokes):
        if stroke is not None:
            ok &= (q.lo[:, leg] >= stroke[0]) & (q.hi[:, leg] <= stroke[1])
    return ok


def _why(*masks: np.ndarray) -> set[str]:
    ok_reach, ok_det, ok_effort, ok_limits, unproven = masks
    names = set()
    if np.any(unproven & ~ok_reach):
        names.add("reach")
    if np.any(unproven & ~ok_det):
        names.add("singular")
    if np.any(unproven & ok_reach & ok_det & ~ok_effort):
        names.add("effort")
    if np.any(unproven & ~ok_limits):
        names.add("limits")
    return names


def _split(
    problem: Problem,
    boxes: _Boxes,
    gradients: tuple[Interval, ...],
    layout: dict[str, slice],
    d: int,
    rows: np.ndarray,
) -> _Boxes:
    """Each box halved along the parameter with the largest share of its enclosures' widths
    (``rows`` selects the boxes' entries of ``gradients``; see :func:`_shares`)."""
    picked = CentredForm(
        enclosure=(),
        mean_value=(),
        centre=(),
        gradient=tuple(g[rows] for g in gradients),
        natural=(),
    )
    radius = 0.5 * (boxes.hi - boxes.lo)
    return _halve(problem, boxes, _shares(picked, layout, radius, d), d)


def _halve(problem: Problem, boxes: _Boxes, share: FloatArray, d: int) -> _Boxes:
    """Each box halved along the parameter of its largest ``share``."""
    share = share.copy()
    share[:, :d] += 1e-12  # ties: split the task before the tolerances
    axis = np.argmax(share, axis=-1)
    index = np.arange(len(boxes))
    middle = 0.5 * (boxes.lo[index, axis] + boxes.hi[index, axis])
    left_hi = boxes.hi.copy()
    left_hi[index, axis] = middle
    right_lo = boxes.lo.copy()
    right_lo[index, axis] = middle
    parent = 0.5 * (boxes.lo + boxes.hi)
    children = _Boxes(
        boxes.group,
        np.concatenate([boxes.piece, boxes.piece]),
        np.concatenate([boxes.lo, right_lo]),
        np.concatenate([left_hi, boxes.hi]),
        np.zeros((2 * len(boxes), 3)),
        np.concatenate([boxes.bound, boxes.bound]),
        np.concatenate([boxes.inside_proven, boxes.inside_proven]),
    )
    centres = 0.5 * (children.lo + children.hi)
    previous = np.concatenate([boxes.near, boxes.near]) if problem.ordered else None
    children.near = branch_references(
        problem,
        boxes.group,
        children.piece,
        centres,
        previous,
        np.concatenate([parent, parent]) if problem.ordered else None,
    )
    return children


def _poses(problem: Problem, boxes: _Boxes, points: FloatArray) -> FloatArray:
    """The poses ``(B, 3)`` of one point per box (its task parameters)."""
    pieces = problem.pieces[boxes.group]
    d = pieces.dimensions
    rows = pieces.table[boxes.piece]
    x, y, theta = continuum.pose(np, pieces, rows, tuple(points[:, j] for j in range(d)))
    return np.stack([np.broadcast_to(v, (len(points),)) for v in (x, y, theta)], -1)


def _pose_ranges(problem: Problem, boxes: _Boxes) -> FloatArray:
    """Each box's pose range ``(B, 3, 2)`` (x, y, theta; by its corners and centre)."""
    pieces = problem.pieces[boxes.group]
    d = pieces.dimensions
    rows = pieces.table[boxes.piece]
    corners = []
    for bits in range(2**d):
        at = tuple(np.where((bits >> j) & 1, boxes.hi[:, j], boxes.lo[:, j]) for j in range(d))
        corners.append(continuum.pose(np, pieces, rows, at))
    centre = tuple(0.5 * (boxes.lo[:, j] + boxes.hi[:, j]) for j in range(d))
    corners.append(continuum.pose(np, pieces, rows, centre))
    values = np.stack(
        [np.stack([np.broadcast_to(v, (len(boxes),)) for v in c], -1) for c in corners], -1
    )  # (B, 3, corners)
    return np.stack([values.min(axis=-1), values.max(axis=-1)], axis=-1)


def _crossing(problem: Problem, boxes: _Boxes) -> FloatArray | None:
    """A pose where ``det J`` changes sign between two corners of one of the boxes."""
    pieces = problem.pieces[boxes.group]
    d = pieces.dimensions
    rows = pieces.table[boxes.piece]
    signs = []
    for bits in range(2**d):
        at = tuple(np.where((bits >> j) & 1, boxes.hi[:, j], boxes.lo[:, j]) for j in range(d))
        x, y, theta = continuum.pose(np, pieces, rows, at)
        with np.errstate(all="ignore"):
            model = model_at(np, problem.robot, x, y, theta)
        signs.append(np.sign(np.broadcast_to(model.maps.det, (len(boxes),))))
    signs_array = np.stack(signs, -1)
    crossed = np.any(signs_array > 0, axis=-1) & np.any(signs_array < 0, axis=-1)
    if not np.any(crossed):
        return None
    index = int(np.argmax(crossed))
    centre = 0.5 * (boxes.lo[index : index + 1] + boxes.hi[index : index + 1])
    x, y, theta = continuum.pose(
        np, pieces, rows[index : index + 1], tuple(centre[:, j] for j in range(d))
    )
    return np.array([float(np.asarray(v).ravel()[0]) for v in (x, y, theta)])


def _counterexample(
    problem: Problem,
    boxes: _Boxes,
    points: FloatArray,
    box: int,
    actuator: int,
    values: dict[str, FloatArray],
) -> Counterexample:
    """The real pose, robot and wrench of a point whose ordinary effort is below threshold."""
    d = problem.pieces[boxes.group].dimensions
    pose = _poses(problem, boxes, points)[box]
    force = float(values["worst"][box, actuator])
    case = None
    if problem.cases.size:
        per_case = values["cases"][box].reshape(-1, 3)[:, actuator]
        if per_case.min() < force:
            case = int(np.argmin(per_case))
            force = float(per_case[case])
    deltas = points[box, d:]
    robot, _, _ = problem.tolerances.apply(problem.robot, tuple(deltas))
    with np.errstate(all="ignore"):
        model = model_at(np, robot, pose[0], pose[1], pose[2])
    row = np.array([float(np.asarray(v)) for v in model.maps.rows[actuator]])
    wrench = problem.cases[case] if case is not None else problem.wrench_set.maximiser(row)
    return Counterexample(
        pose, actuator + 1, force, np.asarray(wrench, dtype=np.float64), case, deltas
    )


# --- certified design -------------------------------------------------------------------------


@dataclass(frozen=True)
class DesignRows:
    """Linear constraints ``a T <= b`` on the preloads ``T = K zeta0`` that hold over whole
    boxes, for every ``zeta0`` within ``rho`` of ``zeta0_ref`` (a trust region).

    Attributes
    ----------
    a : ndarray, shape (M, 3)
        Rows [-].
    b : ndarray, shape (M,)
        Right-hand sides [N or N m].
    box : ndarray of int, shape (M,)
        The box of each row (index into the batch).
    actuator : ndarray of int, shape (M,)
        The actuator (0-2) of each row, or the spring (3-5: upper torque limit, 6-8: lower).
    loss : ndarray, shape (M,)
        What the row gives away to hold over its whole box [N or N m]: its right side is the
        centre's value less this.
    excess : ndarray, shape (M,)
        Of that, what is overestimation (the rest is the effort's true variation over the box):
        what splitting the box can win back.
    """

    a: FloatArray
    b: FloatArray
    box: np.ndarray
    actuator: np.ndarray
    loss: FloatArray
    excess: FloatArray


def design_rows(
    problem: Problem, boxes: _Boxes, reference: FloatArray, rho: FloatArray
) -> tuple[DesignRows, np.ndarray, FloatArray]:
    """Rigorous linear constraints of a design over each box (and whether the box is usable).

    For actuator ``i`` over a box with centre ``c`` and half-widths ``r_j``, by the mean-value
    theorem, with ``f_i(u; z) = -A_i(u) . z + B_i(u)``
    (:class:`~preloadcli.core.effort.EffortTerms`) and ``|z - z_ref| <= rho``:

        f_i(u; z) >= -mid(A_i(c)) . z - rad(A_i(c)) . (|z_ref| + rho) + lo(B_i(c))
                     - sum_j r_j (mag(d_j f_i(X; z_ref)) + mag(d_j A_i(X)) . rho)

    where ``d_j f_i(X; z_ref)`` encloses the derivative at the reference design over the box
    (tight: it keeps the cancellation between the springs' and the wrench's variation) and
    ``d_j A_i(X)`` the derivative of the coefficients. Requiring the right side to be
    ``>= threshold`` is one linear row in ``T = K z`` per (box, actuator, case). Spring torque
    limits give rows the same way. A box where a leg may not reach, ``det J`` may vanish or
    an enclosure is unbounded (a box too large for the mean-value form) gives no rows at all:
    it must be split before a design is accepted.
    """
    count = len(boxes)
    assembly = np.broadcast_to(reference, (count, 3))
    form, layout = enclose(problem, boxes, assembly, design=True)
    stiffness = problem.stiffness
    radius = 0.5 * (boxes.hi - boxes.lo)  # (B, D)

    def centre(name: str) -> list[Interval]:
        return list(form.centre[layout[name]])

    def spread(name: str) -> list[FloatArray]:  # sum_j r_j mag(gradient_j) per output
        return [np.sum(g.mag * radius, axis=-1) for g in form.gradient[layout[name]]]

    def excess(name: str) -> list[FloatArray]:  # what of that spread is overestimation
        return [np.sum(_overestimate(g) * radius, axis=-1) for g in form.gradient[layout[name]]]

    reach = stack(list(form.enclosure[layout["reach"]]), axis=-1)
    det = form.enclosure[layout["det"]][0]
    usable = np.all(reach.lo > 0.0, axis=-1) & ((det.lo > 0.0) | (det.hi < 0.0))
    coefficients = centre("coefficients")  # [i * 3 + k]
    grad_coefficients = form.gradient[layout["coefficients"]]
    magnitude = np.stack(
        [np.sum(g.mag * radius, axis=-1) for g in grad_coefficients], axis=-1
    ).reshape(count, 3, 3)  # sum_j r_j mag(d_j A_ik)
    z_abs = np.abs(reference) + rho
    rows_a, rows_b, which_box, which, losses, excesses = [], [], [], [], [], []

    def add(offset: Interval, derivative: FloatArray, over: FloatArray, i: int) -> None:
        a_mid = np.stack([coefficients[i * 3 + k].mid for k in range(3)], -1)  # (B, 3)
        a_rad = np.stack([coefficients[i * 3 + k].rad for k in range(3)], -1)
        given = np.sum(a_rad * z_abs, axis=-1) + magnitude[:, i, :] @ rho
        rows_a.append(a_mid / stiffness)
        rows_b.append(offset.lo - problem.threshold - given - derivative)
        which_box.append(np.arange(count))
        which.append(np.full(count, i))
        losses.append(given + derivative)
        excesses.append(given + over)

    worst_spread, worst_excess = spread("worst"), excess("worst")
    offsets = centre("offsets")
    for i in range(3):
        add(offsets[i], worst_spread[i], worst_excess[i], i)
    if problem.cases.size:
        case_offsets = centre("case_offsets")
        case_spread, case_excess = spread("cases"), excess("cases")
        for c in range(len(problem.cases)):
            for i in range(3):
                j = c * 3 + i
                add(case_offsets[j], case_spread[j], case_excess[j], i)
    low, high = problem.torque_limits
    if low is not None or high is not None:
        rates = centre("torque_rates")
        torque_offsets = centre("torque_offsets")
        torque_spread, torque_excess = spread("torque"), excess("torque")
        rate_grad = [np.sum(g.mag * radius, axis=-1) for g in form.gradient[layout["torque_rates"]]]
        for k in range(3):
            unit = np.zeros((count, 3))
            unit[:, k] = rates[k].mid / stiffness[k]
            given = rates[k].rad * z_abs[k] + rate_grad[k] * rho[k]
            loss = given + torque_spread[k]
            if high is not None:  # tau_k <= high_k
                rows_a.append(unit)
                rows_b.append(high[k] - torque_offsets[k].hi - loss)
                which_box.append(np.arange(count))
                which.append(np.full(count, 3 + k))
                losses.append(loss)
                excesses.append(given + torque_excess[k])
            if low is not None:  # tau_k >= low_k
                rows_a.append(-unit)
                rows_b.append(torque_offsets[k].lo - low[k] - loss)
                which_box.append(np.arange(count))
                which.append(np.full(count, 6 + k))
                losses.append(loss)
                excesses.append(given + torque_excess[k])
    a = np.concatenate(rows_a)
    b = np.concatenate(rows_b)
    box = np.concatenate(which_box)
    actuator = np.concatenate(which)
    loss = np.concatenate(losses)
    over = np.concatenate(excesses)
    finite = np.isfinite(b) & np.all(np.isfinite(a), axis=-1)
    usable &= np.bincount(box[~finite], minlength=count) == 0  # a box must give every row
    keep = usable[box]
    b = b - 1e-12 * (1.0 + np.abs(b))  # the rounding of the row's own arithmetic
    rows = DesignRows(a[keep], b[keep], box[keep], actuator[keep], loss[keep], over[keep])
    return rows, usable, _shares(form, layout, radius, 0)


def _overestimate(gradient: Interval) -> FloatArray:
    """How much ``mag`` of a derivative enclosure exceeds the derivative at the box's centre
    could be: ``mag - |mid|`` (the part of a mean-value form's spread that splitting removes;
    the rest is the function's true variation). Unbounded: infinite."""
    with np.errstate(invalid="ignore"):
        over = gradient.mag - np.abs(gradient.mid)
    return np.where(np.isfinite(over), np.maximum(over, 0.0), np.inf)


def _shares(
    form: CentredForm, layout: dict[str, slice], radius: FloatArray, task: int
) -> FloatArray:
    """Per box and parameter, the largest share of an enclosure's width it causes: the whole
    spread ``|gradient| r`` for the first ``task`` parameters (splitting them also closes in on
    where a function is least), the overestimation alone (:func:`_overestimate`) for the others
    (splitting a parameter a function depends on linearly gains nothing)."""
    share = np.zeros_like(radius)
    for name in ("worst", "cases", "det", "reach"):
        for gradient in form.gradient[layout[name]] if name in layout else ():
            magnitude = np.where(np.isfinite(gradient.mag), gradient.mag, 1e300)
            over = np.minimum(_overestimate(gradient), 1e300)
            weight = np.concatenate([magnitude[:, :task], over[:, task:]], axis=-1)
            widths = weight * radius
            scale = np.maximum(np.max(widths, axis=-1, keepdims=True), 1e-300)
            share = np.maximum(share, widths / scale)
    return np.where(radius > 0, share, -1.0)


@dataclass(frozen=True)
class CertifiedDesign:
    """The outcome of :func:`certified_design`.

    Attributes
    ----------
    preloads : ndarray, shape (3,)
        Preloads ``T = K zeta0`` [N m] that meet the rows of every box covering the task.
    complete : bool
        Every box gave rows in the round that found ``preloads`` (else the design is not
        proven by its rows, only by a certificate).
    iterations : int
        Rounds of solve and refine.
    boxes : int
        Boxes of the final constraints.
    rows : int
        Constraint rows of the final problem.
    active_loss : float
        The largest overestimation among the binding rows at the end [N or N m]: what the
        design still gives away to its boxes beyond the efforts' true variation over them.
    seconds : float
        Time taken.
    """

    preloads: FloatArray
    complete: bool
    iterations: int
    boxes: int
    rows: int
    active_loss: float
    seconds: float


#: Solves ``min objective(T) s.t. a T <= b, lower <= T <= upper`` (the solvers layer's);
#: raises :class:`InfeasibleRows` when no ``T`` meets them.
RowSolver = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]


class InfeasibleRows(Exception):
    """No preload meets a round's rows within its trust region."""


#: How far the trust region may grow, as a multiple of the sampled design's assembly angles
#: (plus one radian), before a certified design is given up.
MAX_TRUST = 4.0


class _DesignGroup:
    """The boxes of one piece kind in a certified design, with the rows each box gave and the
    trust region those rows hold for (rows are recomputed only for boxes whose region does not
    contain the current one)."""

    def __init__(self, problem: Problem, boxes: _Boxes) -> None:
        self.problem = problem
        self.d = problem.pieces[boxes.group].dimensions
        self.boxes = boxes
        count = len(boxes)
        self.low = np.full((count, 3), np.inf)  # the region each box's rows hold for
        self.high = np.full((count, 3), -np.inf)
        self.usable = np.zeros(count, dtype=bool)
        self.shares = np.zeros_like(boxes.lo)
        self.rows = DesignRows(
            np.zeros((0, 3)),
            np.zeros(0),
            np.zeros(0, np.int64),
            np.zeros(0, np.int64),
            np.zeros(0),
            np.zeros(0),
        )

    def update(self, reference: FloatArray, rho: FloatArray) -> None:
        """Rows of every box valid over ``[reference - rho, reference + rho]``."""
        low, high = reference - rho, reference + rho
        stale = np.any((self.low > low) | (self.high < high), axis=-1)
        if not np.any(stale):
            return
        index = np.flatnonzero(stale)
        rows, usable, shares = design_rows(self.problem, self.boxes.take(stale), reference, rho)
        old = self.rows
        keep = ~stale[old.box]
        self.rows = DesignRows(
            np.concatenate([old.a[keep], rows.a]),
            np.concatenate([old.b[keep], rows.b]),
            np.concatenate([old.box[keep], index[rows.box]]),
            np.concatenate([old.actuator[keep], rows.actuator]),
            np.concatenate([old.loss[keep], rows.loss]),
            np.concatenate([old.excess[keep], rows.excess]),
        )
        self.usable[index] = usable
        self.shares[index] = shares
        self.low[index] = low
        self.high[index] = high

    def split(self, mask: np.ndarray) -> None:
        """Halve the boxes of ``mask`` (their rows are dropped; the children have none yet)."""
        if not np.any(mask):
            return
        keep = ~mask
        renumber = np.cumsum(keep) - 1
        rows = self.rows
        kept_rows = keep[rows.box]
        halves = _halve(self.problem, self.boxes.take(mask), self.shares[mask], self.d)
        fresh = len(halves)
        self.boxes = _join([self.boxes.take(keep), halves])
        self.rows = DesignRows(
            rows.a[kept_rows],
            rows.b[kept_rows],
            renumber[rows.box[kept_rows]],
            rows.actuator[kept_rows],
            rows.loss[kept_rows],
            rows.excess[kept_rows],
        )

        def grow(values: np.ndarray, fill: float | bool) -> np.ndarray:
            extra = np.full((fresh,) + values.shape[1:], fill, dtype=values.dtype)
            return np.concatenate([values[keep], extra])

        self.low = grow(self.low, np.inf)
        self.high = grow(self.high, -np.inf)
        self.usable = grow(self.usable, False)
        self.shares = np.concatenate([self.shares[keep], np.zeros((fresh, self.shares.shape[1]))])

    def tiny(self, min_width: float) -> np.ndarray:
        return np.all((self.boxes.hi - self.boxes.lo)[:, : self.d] <= min_width, axis=-1)


def certified_design(
    problem: Problem,
    start: FloatArray,
    solve: RowSolver,
    budget: Budget = Budget(),
    path_references: list[FloatArray] | None = None,
    max_iterations: int = 40,
    tolerance: float = 1e-6,
    rounding: float = 0.0,
) -> CertifiedDesign:
    """A design whose constraints hold over boxes covering the continuous task, refined where
    it is tight.

    Starting from ``start`` (the sampled optimum) and a trust region around it, each round
    builds the rows of :func:`design_rows` over the current boxes, solves for the preloads,
    splits the boxes whose rows bind (their loss is what keeps the design from the continuum's
    optimum), and moves the trust region to the new design (shrinking it once the design stops
    moving; a box's rows are rebuilt only when the new region leaves the one they hold for).
    It ends when the binding rows give away less than ``budget.precision / 10`` and the design
    moved less than ``tolerance`` (relative), or after ``max_iterations``, or once the boxes
    exceed ``budget.max_boxes`` or the rounds ``budget.time_limit`` (then the design is the last
    round's, and only its verification can certify it). A round whose rows
    have no solution grows the trust region and halves every box.

    ``rounding`` [N m]: the design may be rounded by up to this per preload (to print it), so
    every row is tightened by ``rounding ||a_r||_1`` and the trust region by ``rounding``: the
    rounded design meets every row too.

    Raises
    ------
    RuntimeError
        A box cannot give rows (a leg may not reach or ``J`` may be singular there) even at
        the smallest width: the task is not certifiable as given.
    InfeasibleRows
        No design within :data:`MAX_TRUST` of the start meets the rows.
    """
    started = time.perf_counter()
    stiffness = problem.stiffness
    reference = np.asarray(start, dtype=np.float64) / stiffness
    start_z = reference.copy()
    rho = np.maximum(0.05 * np.abs(reference), 1e-3)
    groups = [
        _DesignGroup(
            problem, _with_references(problem, _initial_boxes(problem, g), path_references)
        )
        for g in range(len(problem.pieces))
    ]
    preloads = np.asarray(start, dtype=np.float64)
    active_loss = np.inf
    rows_count = 0
    complete = False
    iteration = 0
    while iteration < max_iterations:
        iteration += 1
        for group in groups:
            group.update(reference, rho)
            if np.any(~group.usable & group.tiny(budget.min_width)):
                raise RuntimeError("a box of the task cannot be certified at the smallest width")
        usable_now = all(bool(np.all(group.usable)) for group in groups)
        a = np.concatenate([group.rows.a for group in groups])
        b = np.concatenate([group.rows.b for group in groups])
        b = b - rounding * np.sum(np.abs(a), axis=-1)  # rows met after rounding too
        excess = np.concatenate([group.rows.excess for group in groups])
        rows_count = len(b)
        lower = stiffness * (reference - rho) + rounding
        upper = stiffness * (reference + rho) - rounding
        try:
            preloads = solve(a, b, lower, upper)
        except InfeasibleRows:
            # the boxes are too coarse (their rows too conservative) or the region too small:
            # grow the trust region and halve every box
            if np.any(rho > MAX_TRUST * (np.abs(start_z) + 1.0)):
                raise
            rho = 2.0 * rho
            for group in groups:
                group.split(~group.tiny(budget.min_width))
            continue
        complete = usable_now
        z = preloads / stiffness
        slack = b - a @ preloads
        active = slack <= 1e-7 * (1.0 + np.abs(b))
        active_loss = float(np.max(excess[active], initial=0.0))
        edge = 1e-9 * (1.0 + np.abs(preloads)) + 1e-6 * (upper - lower)
        at_bound = bool(np.any((preloads <= lower + edge) | (preloads >= upper - edge)))
        moved = float(np.max(np.abs(z - reference) / (np.abs(reference) + 1e-3)))
        if at_bound:  # recentre on the new design, with a larger region
            reference, rho = z, rho * 2.0
        else:  # shrink, within the old region where it can (the untouched boxes' rows hold)
            smaller = np.maximum(rho / 2.0, 1e-4 * (np.abs(z) + 1e-2))
            inside = np.minimum(smaller, rho - np.abs(z - reference))
            rho = inside if np.all(inside >= smaller / 4.0) else smaller
            reference = z
        if not at_bound and moved < tolerance and active_loss < budget.precision / 10:
            if complete:  # every box of the task constrains the design
                break
        # split the boxes whose rows bind (or nearly), and every box that gave no rows
        # (only where the overestimation matters: a box giving away less than a tenth of the
        # precision is fine as it is)
        near = slack <= np.maximum(excess, 1e-12) + 1e-7 * (1.0 + np.abs(b))
        near &= excess >= budget.precision / 10
        offset = 0
        for group in groups:
            mine = np.zeros(len(group.boxes), dtype=bool)
            count = len(group.rows.b)
            mine[group.rows.box[near[offset : offset + count]]] = True
            offset += count
            group.split((mine | ~group.usable) & ~group.tiny(budget.min_width))
        if sum(len(group.boxes) for group in groups) > budget.max_boxes:
            break
        if time.perf_counter() - started > budget.time_limit:
            break  # the design as it stands; its verification says whether it is certified
    return CertifiedDesign(
        preloads=preloads,
        complete=complete,
        iterations=iteration,
        boxes=sum(len(group.boxes) for group in groups),
        rows=rows_count,
        active_loss=active_loss,
        seconds=time.perf_counter() - started,
    )


def _join(parts: list[_Boxes]) -> _Boxes:
    parts = [p for p in parts if len(p)] or parts[:1]
    return _Boxes(
        parts[0].group,
        np.concatenate([p.piece for p in parts]),
        np.concatenate([p.lo for p in parts]),
        np.concatenate([p.hi for p in parts]),
        np.concatenate([p.near for p in parts]),
        np.concatenate([p.bound for p in parts]),
        np.concatenate([p.inside_proven for p in parts]),
    )
