"""The certified design: preloads whose rows hold over boxes covering the continuous task.

A sampled design meets its constraints at the task's samples; :func:`certified_design` refines
it until rigorous linear rows (:func:`~preloadcli.core.design_rows.design_rows`), each holding
over a whole box of the task and the tolerances and over a trust region of assembly angles, are
met by the design: a trust-region loop of LP/QP solves (:func:`row_solver`, the robust method's
program of :mod:`preloadcli.solvers.robust`) that splits the boxes whose rows bind. Its final
boxes (:attr:`CertifiedDesign.cover`) start the proof
(:func:`~preloadcli.core.certifier.certify`). Its tuning is
:data:`~preloadcli.core.certifier_settings.SETTINGS`'s.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from preloadcli.core.boxes import Boxes, halve, initial_boxes, join_boxes, with_references
from preloadcli.core.certifier_problem import Budget, Problem, Progress, batch_size
from preloadcli.core.certifier_settings import SETTINGS
from preloadcli.core.design_rows import Cover, DesignRows, design_rows
from preloadcli.core.robot import FloatArray
from preloadcli.errors import SolverError
from preloadcli.solvers.robust import (
    FEASIBILITY,
    InfeasibleProblem,
    RobustProblem,
    SolverFailure,
    objective_value,
    phase_one,
    solve_problem,
)

#: Solves ``min objective(T) s.t. a T <= b, lower <= T <= upper``; raises
#: :class:`InfeasibleRows` when no ``T`` meets them.
RowSolver = Callable[[FloatArray, FloatArray, FloatArray, FloatArray], FloatArray]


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
    exhausted : str
        The budget that ended the refinement early (``max_boxes``, ``time_limit``,
        ``max_memory``, ``interrupted``), or "".
    cover : list of Cover
        The final boxes (covering the task and the tolerances) with their rows, to start the
        proof from (:func:`~preloadcli.core.certifier.certify`'s ``cover``).
    """

    preloads: FloatArray
    complete: bool
    iterations: int
    boxes: int
    rows: int
    active_loss: float
    seconds: float
    exhausted: str = ""
    cover: list[Cover] = field(default_factory=list, compare=False, repr=False)


class InfeasibleRows(Exception):
    """No preload meets a round's rows within its trust region."""


class _OutOfTime(Exception):
    """A certified design's round ran past its deadline."""


class _DesignGroup:
    """The boxes of one piece kind in a certified design, with the rows each box gave and the
    trust region those rows hold for (rows are recomputed only for boxes whose region does not
    contain the current one)."""

    def __init__(self, problem: Problem, boxes: Boxes) -> None:
        self.problem = problem
        self.d = problem.pieces[boxes.group].dimensions
        self.boxes = boxes
        count = len(boxes)
        springs = problem.robot.spring_count
        self.low = np.full((count, springs), np.inf)  # the region each box's rows hold for
        self.high = np.full((count, springs), -np.inf)
        self.usable = np.zeros(count, dtype=bool)
        self.shares = np.zeros_like(boxes.lo)
        self.rows = DesignRows(
            np.zeros((0, springs)),
            np.zeros(0),
            np.zeros(0, np.int64),
            np.zeros(0, np.int64),
            np.zeros(0),
            np.zeros(0),
        )

    @property
    def nbytes(self) -> int:
        """Bytes of its boxes and rows."""
        rows = self.rows
        arrays = (rows.a, rows.b, rows.box, rows.actuator, rows.loss, rows.excess)
        own = (self.low, self.high, self.usable, self.shares)
        return self.boxes.nbytes + sum(a.nbytes for a in arrays + own)

    def update(
        self, reference: FloatArray, rho: FloatArray, batch: int, end: float = math.inf
    ) -> None:
        """Rows of every box valid over ``[reference - rho, reference + rho]`` (computed
        ``batch`` boxes at a time).

        Raises
        ------
        _OutOfTime
            ``time.perf_counter()`` passed ``end`` before every batch was done (the group is
            left as it was).
        """
        low, high = reference - rho, reference + rho
        stale = np.any((self.low > low) | (self.high < high), axis=-1)
        if not np.any(stale):
            return
        index = np.flatnonzero(stale)
        parts = []
        for start in range(0, len(index), batch):
            if time.perf_counter() > end:
                raise _OutOfTime()
            chunk = self.boxes.take(index[start : start + batch])
            parts.append(design_rows(self.problem, chunk, reference, rho))
        offsets = np.cumsum([0] + [len(part[1]) for part in parts])
        rows = DesignRows(
            *(
                np.concatenate(
                    [
                        getattr(part[0], name) + (offsets[n] if name == "box" else 0)
                        for n, part in enumerate(parts)
                    ]
                )
                for name in ("a", "b", "box", "actuator", "loss", "excess")
            )
        )
        usable = np.concatenate([part[1] for part in parts])
        shares = np.concatenate([part[2] for part in parts])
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
        halves = halve(self.problem, self.boxes.take(mask), self.shares[mask], self.d)
        fresh = len(halves)
        self.boxes = join_boxes([self.boxes.take(keep), halves])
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
    objective: str,
    budget: Budget | None = None,
    path_references: list[FloatArray] | None = None,
    rounding: float = 0.0,
) -> CertifiedDesign:
    """A design whose constraints hold over boxes covering the continuous task, refined where
    it is tight.

    Starting from ``start`` (the sampled optimum) and a trust region around it, each round
    builds the rows of :func:`~preloadcli.core.design_rows.design_rows` over the current boxes,
    solves for the preloads minimising ``objective`` (:func:`row_solver`), splits the boxes
    whose rows bind (their loss is what keeps the design from the continuum's optimum), and
    moves the trust region to the new design (shrinking it once the design stops moving; a
    box's rows are rebuilt only when the new region leaves the one they hold for). It ends when
    the binding rows give away less than ``budget.precision / SETTINGS.refined_loss`` and the
    design moved less than ``SETTINGS.design_tolerance`` (relative), or after
    ``SETTINGS.max_iterations``, or once the boxes exceed ``budget.max_boxes`` or
    ``SETTINGS.design_memory`` of ``budget.max_memory``, or the rounds have taken
    ``budget.time_limit`` or ``SETTINGS.design_time`` of what was left of the command's
    deadline (the proof gets the rest), or on Ctrl-C (then the design is the last round's, and
    only its verification can certify it; ``exhausted`` says which). A round whose rows have no
    solution grows the trust region and halves every box (until the region exceeds
    ``max_trust (|zeta_0| + max_trust_floor)`` of :data:`SETTINGS`, ``zeta_0`` the start's
    assembly angles: then no design is found). A design on the region's edge recentres it and
    grows it, but not beyond that limit: over a wider region the rows are looser, and a design
    on the edge of each wider region would run away from the start (a random robot of the
    campaign, seed 46, went from 4.5 to 3785 N m before). The final boxes are returned
    (``cover``) for the proof.

    Parameters
    ----------
    problem : Problem
        What is certified.
    start : ndarray, shape (3,)
        The sampled optimum's preloads [N m].
    objective : str
        What the design minimises (``energy``, ``max_torque``, ``sum``).
    budget : Budget, optional
        When to give up (default: :class:`~preloadcli.core.certifier_problem.Budget`'s).
    path_references : list of ndarray, optional
        For a path: the sampled branch references (:func:`~preloadcli.core.certifier.certify`).
    rounding : float
        [N m]: the design may be rounded by up to this per preload (to print it), so every row
        is tightened by ``rounding ||a_r||_1`` and the trust region by ``rounding``: the
        rounded design meets every row too.

    Raises
    ------
    SolverError
        A box cannot give rows (a leg may not reach or ``J`` may be singular there) even at
        the smallest width: the task is not certifiable as given.
    InfeasibleRows
        No design within ``SETTINGS.max_trust`` of the start meets the rows.
    """
    refinement = _Refinement(
        problem, start, objective, Budget() if budget is None else budget, path_references
    )
    return refinement.run(rounding)


class _Refinement:
    """The state of one certified design's rounds (:func:`certified_design`)."""

    def __init__(
        self,
        problem: Problem,
        start: FloatArray,
        objective: str,
        budget: Budget,
        path_references: list[FloatArray] | None,
    ) -> None:
        self.problem = problem
        self.budget = budget
        self.solve = row_solver(objective, problem.stiffness)
        self.started = time.perf_counter()
        self.end = min(
            budget.end(self.started),
            self.started + SETTINGS.design_time * (budget.deadline - self.started),
        )
        self.batch = batch_size(problem, budget, design=True)
        self.start = np.asarray(start, dtype=np.float64)
        self.reference = self.start / problem.stiffness
        # how wide the trust region may grow [rad]: the rows of a region this wide are
        # already loose, and a wider one's would only push a design on its edge further out
        self.limit = SETTINGS.max_trust * (np.abs(self.reference) + SETTINGS.max_trust_floor)
        self.rho = np.maximum(SETTINGS.trust_start * np.abs(self.reference), SETTINGS.trust_min)
        self.groups = [
            _DesignGroup(
                problem, with_references(problem, initial_boxes(problem, g), path_references)
            )
            for g in range(len(problem.pieces))
        ]
        self.preloads = self.start
        self.active_loss = np.inf
        self.rows_count = 0
        self.complete = False
        self.iteration = 0
        self.exhausted = "interrupted" if budget.interrupted else ""
        self.last_round = self.started
        self.small = 0  # rounds in a row that moved the design by less than design_gain
        self.last_complete: FloatArray | None = None  # the last design every box gave rows for

    def run(self, rounding: float) -> CertifiedDesign:
        """The rounds until the design is refined or a budget ends them."""
        try:
            while self.iteration < SETTINGS.max_iterations and not self.exhausted:
                self.iteration += 1
                if self._round(rounding):
                    break
        except KeyboardInterrupt:
            self.exhausted = "interrupted"
        except _OutOfTime:  # the last round's design stands; its proof says the rest
            self.exhausted = "time_limit"
        if self.budget.progress is not None:
            self.budget.progress(None)
        preloads = self.preloads
        if not self.complete:  # some boxes never gave rows: a design ignoring them is no better
            preloads = self.start if self.last_complete is None else self.last_complete
        return CertifiedDesign(
            preloads=preloads,
            complete=self.complete,
            iterations=self.iteration,
            boxes=self._boxes(),
            rows=self.rows_count,
            active_loss=self.active_loss,
            seconds=time.perf_counter() - self.started,
            exhausted=self.exhausted,
            cover=[Cover(g.boxes, g.rows, g.low, g.high, g.usable) for g in self.groups],
        )

    def _round(self, rounding: float) -> bool:
        """One round of rows, solve, trust region and splits; True when the refinement ends."""
        min_width = self.budget.min_width
        usable = self._update()
        a = np.concatenate([group.rows.a for group in self.groups])
        b = np.concatenate([group.rows.b for group in self.groups])
        b = b - rounding * np.sum(np.abs(a), axis=-1)  # rows met after rounding too
        b = b - SETTINGS.row_margin * (1.0 + np.abs(b))  # and strictly, not within tolerance
        excess = np.concatenate([group.rows.excess for group in self.groups])
        self.rows_count = len(b)
        if self.rows_count == 0:  # no box gave rows yet (too wide to enclose): split them all,
            # and keep the design (solving without rows would only shrink it to the region)
            for group in self.groups:
                group.split(~group.usable & ~group.tiny(min_width))
            if time.perf_counter() > self.end:
                self.exhausted = "time_limit"
            return False
        stiffness = self.problem.stiffness
        lower = stiffness * (self.reference - self.rho) + rounding
        upper = stiffness * (self.reference + self.rho) - rounding
        try:
            preloads = self.solve(a, b, lower, upper)
        except InfeasibleRows:
            # the boxes are too coarse (their rows too conservative) or the region too
            # small: grow the trust region and halve every box
            if np.any(self.rho > self.limit):
                raise
            self.rho = SETTINGS.trust_growth * self.rho
            for group in self.groups:
                group.split(~group.tiny(min_width))
            return False
        self.preloads, self.complete = preloads, usable
        if usable:
            self.last_complete = preloads
        slack = b - a @ preloads
        active = slack <= SETTINGS.active_tolerance * (1.0 + np.abs(b))
        self.active_loss = float(np.max(excess[active], initial=0.0))
        at_bound, moved = self._move(preloads, lower, upper)
        refined = self.active_loss < self.budget.precision / SETTINGS.refined_loss
        if not at_bound and moved < SETTINGS.design_tolerance and refined and self.complete:
            return True  # every box of the task constrains the design
        if self._last_round(at_bound, moved):
            return True
        self._split_binding(slack, excess, b)
        return False

    def _update(self) -> bool:
        """Rows of every group for the current trust region; whether every box gave rows.

        Raises
        ------
        SolverError
            A box gives no rows at the smallest width.
        """
        for group in self.groups:
            group.update(self.reference, self.rho, self.batch, self.end)
            if np.any(~group.usable & group.tiny(self.budget.min_width)):
                raise SolverError("a box of the task cannot be certified at the smallest width")
        return all(bool(np.all(group.usable)) for group in self.groups)

    def _move(
        self, preloads: FloatArray, lower: FloatArray, upper: FloatArray
    ) -> tuple[bool, float]:
        """Move the trust region to the new design: recentred and grown when the design is on
        its edge, else shrunk around it. Whether it was on the edge, and how far it moved
        (relative)."""
        z = preloads / self.problem.stiffness
        edge = SETTINGS.edge_absolute * (1.0 + np.abs(preloads))
        edge = edge + SETTINGS.edge_region * (upper - lower)
        at_bound = bool(np.any((preloads <= lower + edge) | (preloads >= upper - edge)))
        change = np.abs(z - self.reference)
        moved = float(np.max(change / (np.abs(self.reference) + SETTINGS.moved_offset)))
        if at_bound:  # recentre on the new design, with a larger region (up to the limit)
            self.reference = z
            grown = self.rho * SETTINGS.trust_growth  # not beyond the limit (nor shrunk to it)
            self.rho = np.minimum(grown, np.maximum(self.rho, self.limit))
            return at_bound, moved
        # shrink, within the old region where it can (untouched boxes' rows hold)
        floor = SETTINGS.trust_floor * (np.abs(z) + SETTINGS.trust_floor_offset)
        smaller = np.maximum(self.rho * SETTINGS.trust_shrink, floor)
        inside = np.minimum(smaller, self.rho - change)
        self.rho = inside if np.all(inside >= smaller * SETTINGS.trust_inside) else smaller
        self.reference = z
        return at_bound, moved

    def _last_round(self, at_bound: bool, moved: float) -> bool:
        """Whether this round ends the refinement: it gained little twice in a row, or a budget
        would run out in the next round (which takes about twice this one: it has up to twice
        the boxes). Then it ends here, before the split, so that every box keeps rows the
        design meets (its proof is then at once)."""
        now = time.perf_counter()
        round_seconds, self.last_round = now - self.last_round, now
        self.small = self.small + 1 if moved < SETTINGS.design_gain else 0
        if not self.complete or at_bound:
            return False
        if self.small >= SETTINGS.gain_rounds:  # refined enough
            return True
        growth = SETTINGS.round_growth
        if growth * self._boxes() > self.budget.max_boxes:
            self.exhausted = "max_boxes"
        elif growth * self._nbytes() > self.budget.max_memory * SETTINGS.design_memory:
            self.exhausted = "max_memory"
        elif now + SETTINGS.round_seconds * round_seconds > self.end:
            self.exhausted = "time_limit"
        return bool(self.exhausted)

    def _split_binding(self, slack: FloatArray, excess: FloatArray, b: FloatArray) -> None:
        """Split the boxes whose rows bind (or nearly), and every box that gave no rows (only
        where the overestimation matters: a box giving away less than
        ``precision / SETTINGS.refined_loss`` is fine as it is)."""
        budget = self.budget
        near = slack <= np.maximum(excess, SETTINGS.near_floor) + SETTINGS.active_tolerance * (
            1.0 + np.abs(b)
        )
        near &= excess >= budget.precision / SETTINGS.refined_loss
        offset = 0
        for group in self.groups:
            mine = np.zeros(len(group.boxes), dtype=bool)
            count = len(group.rows.b)
            mine[group.rows.box[near[offset : offset + count]]] = True
            offset += count
            group.split((mine | ~group.usable) & ~group.tiny(budget.min_width))
        boxes = self._boxes()
        if budget.progress is not None:
            left = self.end - time.perf_counter()
            budget.progress(Progress("design", boxes, 0, 0.0, -np.inf, left))
        if boxes > budget.max_boxes:
            self.exhausted = "max_boxes"
        elif self._nbytes() > budget.max_memory * SETTINGS.design_memory:
            self.exhausted = "max_memory"
        elif time.perf_counter() > self.end:
            self.exhausted = "time_limit"  # the design as it stands; its proof says the rest

    def _boxes(self) -> int:
        return sum(len(group.boxes) for group in self.groups)

    def _nbytes(self) -> int:
        return sum(group.nbytes for group in self.groups)


def row_solver(objective: str, stiffness: FloatArray) -> RowSolver:
    """``solve(a, b, lower, upper) -> T`` minimising ``objective`` (energy, max_torque, sum).

    Each round of the certified design is a small convex program in the three preloads: rows
    ``a T <= b`` that hold over whole boxes, and a trust region ``lower <= T <= upper``. It is
    the robust method's program (:mod:`preloadcli.solvers.robust`), so it is solved the same
    way; should its retry chain fail on it (a trust region can make the energy
    QP badly scaled), HiGHS finds a feasible point and SLSQP polishes the objective from there,
    and the result is kept only if it meets every row.

    Raises
    ------
    InfeasibleRows
        No preload meets the rows within the bounds.
    SolverError
        The fallback found no feasible point.
    """
    k = np.asarray(stiffness, dtype=np.float64)

    # The energy sum T_k^2 / (2 K_k) is solved in y = T / sqrt(K), where it is sum y_k^2 / 2:
    # springs whose rates differ by orders of magnitude would otherwise give OSQP a badly
    # scaled problem. The LPs are solved as they are (HiGHS scales them itself).
    scale = np.sqrt(k) if objective == "energy" else np.ones(k.size)

    def solve(a: FloatArray, b: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
        problem = RobustProblem(
            a=a * scale,
            b=b,
            pose_index=np.arange(len(b)),
            actuator=np.zeros(len(b), dtype=np.int64),
            lower=np.asarray(lower, dtype=np.float64) / scale,
            upper=np.asarray(upper, dtype=np.float64) / scale,
            stiffness=k / scale**2,
        )
        try:
            try:
                return scale * solve_problem(problem, objective).preloads
            except (RuntimeError, SolverFailure) as error:  # the retry chain's own failure too
                return scale * _fallback(problem, objective, error)
        except InfeasibleProblem:
            raise InfeasibleRows() from None

    return solve


def _fallback(problem: RobustProblem, objective: str, error: Exception) -> FloatArray:
    """HiGHS for a feasible point, then SLSQP on the objective; kept only if feasible."""
    from scipy.optimize import linprog, minimize

    bounds = list(zip(problem.lower, problem.upper, strict=True))
    inset = SETTINGS.fallback_inset * FEASIBILITY
    inner = problem.b - inset * (1.0 + np.abs(problem.b))  # strictly inside
    start = linprog(
        np.zeros(problem.springs), A_ub=problem.a, b_ub=inner, bounds=bounds, method="highs"
    )
    if start.status == 2:
        raise InfeasibleProblem(phase_one(problem))
    if start.status != 0:
        raise SolverError(f"{error}; HiGHS: {start.message}") from None
    result = minimize(
        lambda t: objective_value(t, objective, problem.stiffness),
        start.x,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "ineq", "fun": lambda t: inner - problem.a @ t}],
        options={"ftol": SETTINGS.polish_ftol, "maxiter": SETTINGS.polish_iterations},
    )
    for candidate in (result.x, start.x):
        if np.max(problem.a @ candidate - problem.b) <= FEASIBILITY and np.all(
            (candidate >= problem.lower - FEASIBILITY) & (candidate <= problem.upper + FEASIBILITY)
        ):
            return np.asarray(candidate, dtype=np.float64)
    raise SolverError(f"{error}; the fallback found no feasible point") from None
