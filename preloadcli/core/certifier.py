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

This module is the search (:func:`certify`) and its outcome (:class:`Certificate`). What it is
given, a :class:`~preloadcli.core.certifier_problem.Problem` and a
:class:`~preloadcli.core.certifier_problem.Budget`, is :mod:`preloadcli.core.certifier_problem`'s;
the boxes (made, halved, mapped onto poses) :mod:`preloadcli.core.boxes`'; what a box is judged
by, enclosed or at points, :mod:`preloadcli.core.box_quantities`'; a certified design's rows and
the proof a cover of them gives, :mod:`preloadcli.core.design_rows`'; the tuning constants
:mod:`preloadcli.core.certifier_settings`'. The certified design itself (an optimisation on the
rows) is :mod:`preloadcli.solvers.certified`'s.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from preloadcli.core.box_quantities import enclose, evaluate_points, library_bytes, split_shares
from preloadcli.core.boxes import (
    Boxes,
    box_poses,
    det_crossing,
    halve,
    initial_boxes,
    join_boxes,
    pose_ranges,
    with_references,
)
from preloadcli.core.certifier_problem import (
    Budget,
    Problem,
    Progress,
    batch_size,
    resident_bytes,
    torque_bounds,
)
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.design_rows import Cover
from preloadcli.core.effort import model_at
from preloadcli.core.enclosure import CentredForm
from preloadcli.core.intervals import Interval, stack
from preloadcli.core.robot import FloatArray
from preloadcli.vocabulary import CertificateStatus


@dataclass(frozen=True)
class UndecidedBox:
    """The worst box a run left undecided: where it is and what would decide it.

    Attributes
    ----------
    pose_range : ndarray, shape (3, 2)
        Its poses' range (x, y, theta; lo, hi) [m, m, rad].
    deltas : ndarray, shape (t, 2)
        Its normalised tolerance ranges (within [-1, 1]).
    bound : float
        The certified lower bound of the least effort over it [N or N m] (``-inf``: never
        evaluated).
    actuator : int
        1-based, the actuator of that bound.
    sampled : float
        The least effort by ordinary evaluation at its centre [N or N m].
    widest : int
        The parameter (task parameters first, then the tolerances) whose share of the
        enclosure's width is largest there: what splitting (a larger budget) or a tighter
        tolerance would narrow; -1 when unknown.
    task_dimensions : int
        How many of the parameters are the task's.
    """

    pose_range: FloatArray
    deltas: FloatArray
    bound: float
    actuator: int
    sampled: float
    widest: int
    task_dimensions: int


@dataclass(frozen=True)
class Counterexample:
    """A real pose (of a real robot within tolerance) where an effort falls below threshold,
    or where a spring torque or an actuator's stroke leaves its limits.

    Attributes
    ----------
    pose : ndarray, shape (n,)
        The robot's pose [m, m, rad] (``[x, y]`` [m] without orientation).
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
    kind : str
        ``effort`` (backlash), ``spring_torque`` (``actuator`` is then the spring, ``force``
        its torque [N m]) or ``stroke`` (``force`` the actuator's coordinate [m or rad]).
    limit : float
        For a limit: the one it leaves (NaN for backlash).
    """

    pose: FloatArray
    actuator: int
    force: float
    wrench: FloatArray
    case: int | None
    deltas: FloatArray
    kind: str = "effort"
    limit: float = float("nan")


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
    proven_share : float
        Share of the task-and-tolerance volume proven (1 when certified).
    undecided_count : int
        Boxes left unproven (``undecided`` keeps at most 10 000 of them).
    worst_box : UndecidedBox or None
        With status undecided: the unproven box of the lowest bound.
    stalled : bool
        With status undecided: the lowest bound over the unproven boxes did not move over
        the last half of the run (a larger budget of the same kind may not help; a guess, not
        a proof).
    """

    status: CertificateStatus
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
    proven_share: float = 0.0
    undecided_count: int = 0
    worst_box: UndecidedBox | None = None
    stalled: bool = False


def certify(
    problem: Problem,
    assembly: FloatArray,
    budget: Budget | None = None,
    path_references: list[FloatArray] | None = None,
    progress: Callable[[int], None] | None = None,
    cover: list[Cover] | None = None,
) -> Certificate:
    """Prove (or refute) that every effort stays >= ``problem.threshold`` (module docstring).

    The boxes still to evaluate are kept depth first (the children of the last batch are
    evaluated next), so that the frontier holds about one batch per level of splitting, not
    every box ever made; its bytes and the process's memory are checked after every batch
    against ``budget.max_memory``. A budget spent, or Ctrl-C, ends the run undecided with the
    boxes it did not prove.

    Parameters
    ----------
    problem : Problem
        What is certified.
    assembly : ndarray, shape (3,)
        The design's assembly angles ``zeta0`` [rad] (preload / nominal rate).
    budget : Budget, optional
        When to give up (default: :class:`Budget`'s defaults).
    path_references : list of ndarray, optional
        For a path: per piece group, the unwrapped ``arctan2`` terms at each piece's start
        ``(P, 3)`` (from the sampled evaluation), so that the certified branch is the sampled
        one.
    progress : callable, optional
        ``progress(boxes evaluated so far)`` after each batch (``budget.progress`` is given a
        :class:`Progress`).
    cover : list of Cover, optional
        Boxes covering the task and the tolerances to start from, with their rows (a
        certified design's final boxes,
        :attr:`~preloadcli.solvers.certified.CertifiedDesign.cover`): a box whose rows hold
        for the design is proven by them (:meth:`Cover.proven_by_rows`) without another
        evaluation; default: the task's initial grid with the tolerances whole.
    """
    budget = Budget() if budget is None else budget
    run = _Run(problem, np.asarray(assembly, dtype=np.float64), budget)
    if cover is not None:
        queue = [run.start_from(part) for part in cover if len(part.boxes)]
    else:
        queue = [
            with_references(problem, initial_boxes(problem, group), path_references)
            for group in range(len(problem.pieces))
        ]
    queue, later = _apart(queue)
    batch = batch_size(problem, budget)
    current: Boxes | None = None
    try:
        if budget.interrupted:
            run.exhausted = "interrupted"
        while (queue or later) and run.outcome is None and not run.exhausted:
            source = queue if queue else later  # the verdict first, the tightening after it
            current = source.pop()
            size = min(batch, max(1, budget.max_boxes - run.evaluated))  # never past max_boxes
            if len(current) > size:  # evaluate one batch, keep the rest for later
                source.append(current.take(np.arange(len(current)) >= size))
                current = current.take(np.arange(len(current)) < size)
            if run.out_of_budget(queue + later):
                break
            children = run.step(current)
            current = None
            if children is not None and len(children):
                verdict, tightening = _apart([children])
                queue += verdict
                later += tightening
            run.tick(queue + later)
            if progress is not None:
                progress(run.evaluated)
    except KeyboardInterrupt:
        run.exhausted = "interrupted"
    if current is not None:
        queue.append(current)
    if budget.progress is not None:
        budget.progress(None)
    return run.certificate([rest for rest in queue + later if len(rest)])


def _apart(parts: list[Boxes]) -> tuple[list[Boxes], list[Boxes]]:
    """``parts`` as the boxes the verdict needs and those inside proven ones (evaluated only
    to tighten the bound, after every box of the verdict)."""
    verdict = [boxes.take(~boxes.inside_proven) for boxes in parts]
    tightening = [boxes.take(boxes.inside_proven) for boxes in parts]
    return [b for b in verdict if len(b)], [b for b in tightening if len(b)]


class _Run:
    """The state of one branch and bound."""

    def __init__(self, problem: Problem, assembly: FloatArray, budget: Budget) -> None:
        self.problem = problem
        self.assembly = assembly
        self.budget = budget
        self.started = time.perf_counter()
        self.end = budget.end(self.started)
        self.baseline = resident_bytes()
        self.library = library_bytes()  # what the compiled interval layer loads is not the run's
        self.enclosure_time = 0.0
        self.evaluated = 0
        self.tightening = 0  # of the evaluated boxes, those inside proven ones
        self.tightening_queued = 0  # boxes inside proven ones made and not yet evaluated
        self.by_rows = 0  # boxes of a cover its rows proved (the design stage evaluated them)
        self.lower = np.full(problem.robot.dof, np.inf)  # per actuator
        self.sampled = np.full(problem.robot.dof, np.inf)
        self.undecided: list[FloatArray] = []
        self.undecided_count = 0
        self.stuck: list[Boxes] = []  # the lowest-bound stuck boxes (for the worst box)
        self.proven: list[FloatArray] = []
        self.proven_count = 0
        self.proven_share = 0.0
        self.pieces_total = sum(len(p.table) for p in problem.pieces)
        self.history: list[tuple[float, float]] = []  # (seconds, lowest unproven bound)
        self.reasons: set[str] = set()
        self.exhausted = ""
        self.singular: FloatArray | None = None
        self.unreachable: FloatArray | None = None
        self.counterexample: Counterexample | None = None
        self.outcome: str | None = None  # set when a counterexample or a bad pose ends the run
        self.slack = SETTINGS.counterexample_slack * max(1.0, abs(problem.threshold))
        self.last_report = 0.0

    def start_from(self, cover: Cover) -> Boxes:
        """The boxes of ``cover`` still to evaluate: those its rows do not prove, and the
        lowest-bound ones they do (marked proven: evaluated only to tighten the bound)."""
        by_rows = cover.proven_by_rows(self.problem, self.assembly)
        boxes = cover.boxes
        if by_rows is None:
            return boxes
        proven, bound = by_rows
        lowest = bound.min(axis=-1)
        order = np.argsort(np.where(proven, lowest, np.inf))
        self.by_rows += int(np.count_nonzero(proven))
        tighten = np.zeros(len(boxes), dtype=bool)
        count = min(
            int(np.count_nonzero(proven)),
            batch_size(self.problem, self.budget),
            self._tightening_left(),
        )
        tighten[order[:count]] = True
        tighten &= proven
        self.tightening_queued += int(np.count_nonzero(tighten))
        done = proven & ~tighten
        self.proven_count += int(np.count_nonzero(proven))
        self.proven_share += float(np.sum(self._volume(boxes.take(proven))))
        if np.any(done):
            self.lower = np.minimum(self.lower, bound[done].min(axis=0))
            self.proven.append(pose_ranges(self.problem, boxes.take(done)))
        rest = boxes.take(~done)
        rest.bound = np.where(proven[~done, None], bound[~done], rest.bound)
        rest.proven = proven[~done]
        return rest

    def out_of_budget(self, queue: list[Boxes]) -> bool:
        budget = self.budget
        if self.evaluated >= budget.max_boxes:
            self.exhausted = "max_boxes"
        elif time.perf_counter() > self.end:
            self.exhausted = "time_limit"
        elif self._memory(queue) > budget.max_memory:
            self.exhausted = "max_memory"
        return bool(self.exhausted) and self.exhausted != "min_width"

    def _memory(self, queue: list[Boxes]) -> float:
        """What the run holds: its frontier's bytes plus a batch's working memory, or the
        process's growth since the run started (less what loading the compiled interval layer
        added: :func:`~preloadcli.core.box_quantities.library_bytes`), whichever is larger
        [bytes]."""
        frontier = sum(boxes.nbytes for boxes in queue)
        frontier += 4 * sum(len(b) for b in self.stuck) * (self.problem.tolerances.count + 8)
        grown = 0
        if self.baseline:
            grown = resident_bytes() - self.baseline - (library_bytes() - self.library)
        return max(frontier + self.budget.max_memory * SETTINGS.batch_memory, float(grown))

    def _volume(self, boxes: Boxes) -> FloatArray:
        """Each box's share of the task-and-tolerance volume (a piece's unit box is 1, a
        tolerance's box 2 wide; every piece weighs the same)."""
        t = self.problem.tolerances.count
        return np.prod(boxes.hi - boxes.lo, axis=-1) / (2.0**t * self.pieces_total)

    def tick(self, queue: list[Boxes]) -> None:
        """Record the lowest unproven bound and report progress (at most 10 times a second)."""
        now = time.perf_counter()
        bounds = [b.bound[~b.inside_proven].min() for b in queue if np.any(~b.inside_proven)]
        bounds += [float(b.bound.min()) for b in self.stuck]
        lowest = float(min(bounds)) if bounds else float(np.min(self.lower))
        self.history.append((now - self.started, lowest))
        due = now - self.last_report >= SETTINGS.progress_interval
        if self.budget.progress is not None and due:
            self.last_report = now
            self.budget.progress(
                Progress(
                    "proof",
                    self.evaluated,
                    self.proven_count,
                    self.proven_share,
                    min(lowest, float(np.min(self.lower))),
                    self.end - now,
                )
            )

    def stalled(self) -> bool:
        """The lowest unproven bound did not close 1 % of its gap to the threshold over the
        last half of the run (or the run was too short to tell: False)."""
        if len(self.history) < SETTINGS.stall_history:
            return False
        elapsed = self.history[-1][0]
        half = next(b for s, b in self.history if s >= elapsed / 2.0)
        last = self.history[-1][1]
        gap_half = self.problem.threshold - half
        gap_last = self.problem.threshold - last
        if not np.isfinite(gap_half):
            return not np.isfinite(gap_last)
        return bool(gap_last > SETTINGS.stall_gap * gap_half)

    def step(self, boxes: Boxes) -> Boxes | None:
        """Evaluate a batch; return the boxes to evaluate next (its children)."""
        problem = self.problem
        d = problem.pieces[boxes.group].dimensions
        count = len(boxes)
        assembly = np.broadcast_to(self.assembly, (count, problem.robot.spring_count))
        tick = time.perf_counter()
        form, layout = enclose(problem, boxes, assembly)
        self.enclosure_time += time.perf_counter() - tick
        self.evaluated += count
        inside = int(np.count_nonzero(boxes.inside_proven))
        self.tightening += inside
        self.tightening_queued -= inside

        def part(name: str) -> Interval:
            return stack(list(form.enclosure[layout[name]]), axis=-1)

        worst = part("worst")
        actuators = problem.robot.dof
        cases = part("cases").lo.reshape(count, -1, actuators) if problem.cases.size else None
        effort_lo = worst.lo if cases is None else np.minimum(worst.lo, cases.min(axis=1))
        reach, det = part("reach"), part("det")
        ok_reach = np.all(reach.lo > 0.0, axis=-1)
        ok_det = (det.lo[:, 0] > 0.0) | (det.hi[:, 0] < 0.0)
        ok_effort = np.all(effort_lo >= problem.threshold, axis=-1)
        ok_limits = _within_limits(problem, part("torque"), part("q"))
        good = ok_reach & ok_det
        bound = np.where(good[:, None], np.maximum(effort_lo, boxes.bound), boxes.bound)
        proven = (good & ok_effort & ok_limits) | boxes.inside_proven
        newly = proven & ~boxes.inside_proven  # counted once, when proven
        self.proven_count += int(np.count_nonzero(newly))
        self.proven_share += float(np.sum(self._volume(boxes)[newly]))
        if self._refuted(boxes, form, layout, bound):
            return None

        # tighten the reported bound near the minimum; split whatever is not proven
        loose = proven & np.any(bound < (self.sampled - self.budget.precision), axis=-1)
        loose &= self.budget.precision > 0
        loose = self._within_share(loose, bound)
        split = ~proven | loose
        tiny = np.all((boxes.hi - boxes.lo)[:, :d] <= self.budget.min_width, axis=-1)
        finished = (proven & ~loose) | (split & tiny)
        if np.any(finished):
            self.lower = np.minimum(self.lower, bound[finished].min(axis=0))
        done = proven & ~loose
        if np.any(done):
            if sum(len(p) for p in self.proven) < SETTINGS.kept_proven:
                self.proven.append(pose_ranges(problem, boxes.take(done)))
        stuck = split & tiny & ~proven
        if np.any(stuck):
            self.exhausted = self.exhausted or "min_width"
            self._keep_stuck(boxes.take(stuck), bound[stuck])
            self.reasons.update(_why(ok_reach, ok_det, ok_effort, ok_limits, stuck))
            if self.singular is None and np.any(stuck & ~ok_det):
                crossing = det_crossing(problem, boxes.take(stuck & ~ok_det))
                self.singular = None if crossing is None else _robot_pose(problem, crossing)
        split &= ~tiny
        if not np.any(split):
            return None
        parents = boxes.take(split)
        parents.bound = bound[split]
        parents.proven = proven[split]
        return _split(problem, parents, form, layout, d, split)

    def _refuted(
        self, boxes: Boxes, form: CentredForm, layout: dict[str, slice], bound: FloatArray
    ) -> bool:
        """Evaluate the batch at its points (:meth:`_points`): whether one of them ends the run,
        a pose some leg cannot reach, or a counterexample (an effort below the threshold, a
        spring torque or a stroke beyond its limit); the sampled minima are updated."""
        problem = self.problem
        count = len(boxes)
        points, values = self._points(boxes, form, layout, problem.pieces[boxes.group].dimensions)
        efforts = values["worst"]
        if problem.cases.size:
            efforts = np.minimum(
                efforts, values["cases"].reshape(count, -1, problem.robot.dof).min(axis=1)
            )
        reachable = np.all(values["reach"] > 0.0, axis=-1) & np.isfinite(values["det"][:, 0])
        self.sampled = np.minimum(
            self.sampled, np.where(reachable[:, None], efforts, np.inf).min(axis=0)
        )
        if not np.all(reachable):
            self.unreachable = _robot_pose(
                problem, box_poses(problem, boxes, points)[int(np.argmin(reachable))]
            )
            self.outcome = "unreachable"
            return True
        below = efforts < problem.threshold - self.slack
        if np.any(below):
            box, actuator = (int(v) for v in np.argwhere(below)[0])
            self.counterexample = _counterexample(problem, boxes, points, box, actuator, values)
        else:
            self.counterexample = _limit_violation(problem, boxes, points, values, self.slack)
        if self.counterexample is None:
            return False
        self.lower = np.minimum(self.lower, bound.min(axis=0))
        self.outcome = "backlash"
        return True

    def _keep_stuck(self, boxes: Boxes, bound: FloatArray) -> None:
        """Count boxes that cannot be split further; keep their pose ranges (up to
        ``SETTINGS.kept_undecided``) and the lowest-bound ones (for the worst box)."""
        self.undecided_count += len(boxes)
        room = SETTINGS.kept_undecided - sum(len(u) for u in self.undecided)
        if room > 0:
            self.undecided.append(
                pose_ranges(self.problem, boxes.take(np.arange(len(boxes)) < room))
            )
        boxes.bound = bound
        kept = SETTINGS.kept_stuck
        self.stuck.append(boxes.take(np.argsort(bound.min(axis=-1))[:kept]))
        if len(self.stuck) > SETTINGS.stuck_lists:  # keep the lowest of all
            joined = join_boxes(self.stuck)
            self.stuck = [joined.take(np.argsort(joined.bound.min(axis=-1))[:kept])]

    def _tightening_left(self) -> int:
        """How many more boxes the tightening of the bound may make: counted, never timed, so
        that the report does not depend on the machine's speed. Its boxes (evaluated or queued)
        stay within ``SETTINGS.tighten_share`` of the verdict's (those evaluated outside proven
        ones and those a cover's rows proved), or of ``SETTINGS.tighten_floor``."""
        if self.evaluated >= self.budget.tighten_boxes:
            return 0
        verdict = self.evaluated - self.tightening + self.by_rows
        share = SETTINGS.tighten_share * max(verdict, SETTINGS.tighten_floor)
        return max(0, int(share) - self.tightening - self.tightening_queued)

    def _within_share(self, loose: np.ndarray, bound: FloatArray) -> np.ndarray:
        """The ``loose`` boxes whose halves the tightening's share has room for, the lowest
        bounds first; their children are counted as queued."""
        room = self._tightening_left() // 2  # each split makes two boxes
        if np.count_nonzero(loose) > room:
            order = np.argsort(np.where(loose, bound.min(axis=-1), np.inf), kind="stable")
            loose = loose & np.isin(np.arange(len(loose)), order[:room])
        self.tightening_queued += 2 * int(np.count_nonzero(loose))
        return loose

    def _points(
        self, boxes: Boxes, form: CentredForm, layout: dict[str, slice], d: int
    ) -> tuple[FloatArray, dict[str, FloatArray]]:
        """Ordinary evaluation at each box's centre, or at the corner of its tolerance box that
        its gradient points to where that is lower (a likelier counterexample)."""
        problem = self.problem
        count = len(boxes)
        assembly = np.broadcast_to(self.assembly, (count, problem.robot.spring_count))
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

    def certificate(self, pending: list[Boxes]) -> Certificate:
        """The verdict and bounds; ``pending`` boxes were never evaluated (a budget ran out)."""
        lower = self.lower.copy()
        for rest in pending:  # boxes never evaluated: their parents' bounds hold for them
            lower = np.minimum(lower, rest.bound.min(axis=0))
        unproven: list[Boxes] = []
        if self.outcome is None:
            for rest in pending:
                part = rest.take(~rest.inside_proven)
                if len(part):
                    unproven.append(part)
                    self._keep_stuck(part, part.bound)
                    self.reasons.add("interrupted" if self.exhausted == "interrupted" else "budget")
        if self.counterexample is not None:
            status = CertificateStatus.backlash
        elif self.undecided_count or self.unreachable is not None:
            status = CertificateStatus.undecided
        else:
            status = CertificateStatus.certified
        worst = self._worst_box() if status is CertificateStatus.undecided else None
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
            exhausted=self.exhausted if status is CertificateStatus.undecided else "",
            singular=self.singular,
            unreachable=self.unreachable,
            proven_boxes=np.concatenate(self.proven) if self.proven else np.zeros((0, 3, 2)),
            proven_share=1.0
            if status is CertificateStatus.certified
            else min(self.proven_share, 1.0),
            undecided_count=self.undecided_count,
            worst_box=worst,
            stalled=status is CertificateStatus.undecided and self.stalled(),
        )

    def _worst_box(self) -> UndecidedBox | None:
        """The kept unproven box of the lowest bound, explained by one evaluation of it."""
        if not self.stuck:
            return None
        candidates = [b for b in self.stuck if len(b)]
        if not candidates:
            return None
        by_group: dict[int, Boxes] = {}
        for boxes in candidates:
            by_group[boxes.group] = (
                join_boxes([by_group[boxes.group], boxes]) if boxes.group in by_group else boxes
            )
        best: tuple[float, Boxes, int] | None = None
        for boxes in by_group.values():
            lows = boxes.bound.min(axis=-1)
            index = int(np.argmin(lows))
            if best is None or lows[index] < best[0]:
                best = (float(lows[index]), boxes, index)
        assert best is not None
        bound, boxes, index = best
        one = boxes.take(np.arange(len(boxes)) == index)
        d = self.problem.pieces[one.group].dimensions
        assembly = self.assembly[None]
        with np.errstate(all="ignore"):
            form, layout = enclose(self.problem, one, assembly)
            centre = 0.5 * (one.lo + one.hi)
            values = evaluate_points(self.problem, one.group, one.piece, centre, one.near, assembly)
        radius = 0.5 * (one.hi - one.lo)
        share = split_shares(form, layout, radius, d)[0]
        efforts = values["worst"][0]
        return UndecidedBox(
            pose_range=pose_ranges(self.problem, one)[0],
            deltas=np.stack([one.lo[0, d:], one.hi[0, d:]], axis=-1),
            bound=bound,
            actuator=int(np.argmin(one.bound[0])) + 1,
            sampled=float(np.min(efforts)) if np.all(np.isfinite(efforts)) else float("nan"),
            widest=int(np.argmax(share)) if np.any(share > 0) else -1,
            task_dimensions=d,
        )


def _within_limits(problem: Problem, torque: Interval, q: Interval) -> np.ndarray:
    ok = np.ones(torque.shape[0], dtype=bool)
    low, high = torque_bounds(problem)
    if low is not None:
        ok &= np.all(torque.lo >= low, axis=-1)
    if high is not None:
        ok &= np.all(torque.hi <= high, axis=-1)
    for leg, stroke in enumerate(problem.strokes):
        if stroke is not None:
            ok &= (q.lo[:, leg] >= stroke[0]) & (q.hi[:, leg] <= stroke[1])
    return ok


def _limit_violation(
    problem: Problem,
    boxes: Boxes,
    points: FloatArray,
    values: dict[str, FloatArray],
    slack: float,
) -> Counterexample | None:
    """A point whose ordinary spring torque or actuator coordinate leaves its limit (a real
    pose of a real robot), as a counterexample; None when every point is within them."""
    d = problem.pieces[boxes.group].dimensions
    found: list[tuple[int, int, str, float, float]] = []  # (box, index, kind, value, limit)
    low, high = torque_bounds(problem)
    torque = values["torque"]
    for k in range(problem.robot.spring_count):
        for limit, outside in (
            (None if low is None else float(low[k]), lambda v, lim: v < lim - slack),
            (None if high is None else float(high[k]), lambda v, lim: v > lim + slack),
        ):
            if limit is None:
                continue
            hits = np.flatnonzero(outside(torque[:, k], limit))
            if hits.size:
                found.append((int(hits[0]), k, "spring_torque", float(torque[hits[0], k]), limit))
    q = values["q"]
    for leg, stroke in enumerate(problem.strokes):
        if stroke is None:
            continue
        for limit, outside in (
            (float(stroke[0]), lambda v, lim: v < lim - SETTINGS.stroke_slack),
            (float(stroke[1]), lambda v, lim: v > lim + SETTINGS.stroke_slack),
        ):
            hits = np.flatnonzero(outside(q[:, leg], limit))
            if hits.size:
                found.append((int(hits[0]), leg, "stroke", float(q[hits[0], leg]), limit))
    if not found:
        return None
    box, index, kind, value, limit = found[0]
    pose = box_poses(problem, boxes, points)[box]
    return Counterexample(
        _robot_pose(problem, pose),
        index + 1,
        value,
        np.zeros(problem.wrench_set.dimension),
        None,
        points[box, d:].copy(),
        kind,
        limit,
    )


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
    boxes: Boxes,
    form: CentredForm,
    layout: dict[str, slice],
    d: int,
    rows: np.ndarray,
) -> Boxes:
    """Each box halved along the parameter with the largest share of its enclosures' widths
    (``rows`` selects the boxes' entries of ``form``; see :func:`split_shares`)."""
    radius = 0.5 * (boxes.hi - boxes.lo)
    return halve(problem, boxes, split_shares(form, layout, radius, d, rows), d)


def _counterexample(
    problem: Problem,
    boxes: Boxes,
    points: FloatArray,
    box: int,
    actuator: int,
    values: dict[str, FloatArray],
) -> Counterexample:
    """The real pose, robot and wrench of a point whose ordinary effort is below threshold."""
    d = problem.pieces[boxes.group].dimensions
    pose = box_poses(problem, boxes, points)[box]
    force = float(values["worst"][box, actuator])
    case = None
    if problem.cases.size:
        per_case = values["cases"][box].reshape(-1, problem.robot.dof)[:, actuator]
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
        _robot_pose(problem, pose),
        actuator + 1,
        force,
        np.asarray(wrench, dtype=np.float64),
        case,
        deltas,
    )


def _robot_pose(problem: Problem, pose: FloatArray) -> FloatArray:
    """A pose ``[x, y, theta]`` of the certifier's as the robot's (``[x, y]`` without
    orientation, whose ``theta`` is 0)."""
    return pose[: problem.robot.dof]
