"""The tuning of the certifier and of the certified design, each constant with its reason.

The user's budgets (boxes, width, seconds, memory, precision) are a
:class:`~preloadcli.core.certifier_problem.Budget`; what is here is how the branch and bound
(:mod:`preloadcli.core.certifier`) and the certified design
(:mod:`preloadcli.solvers.certified`) spend them. None of it changes what is proven: a box is
proven by its enclosures alone, and a counterexample is a real pose of a real robot.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CertifierSettings:
    """The certifier's and the certified design's tuning constants (:data:`SETTINGS`).

    Attributes
    ----------
    work_bytes : float
        Working memory of a centred form per box, output and derivative direction [bytes]:
        measured about 150 on the path and 3-RRR cases with tolerances; twice that for safety.
    batch : int
        Most boxes per vectorised enclosure (fewer when ``max_memory`` needs it): enough to
        amortise numpy's per-call overhead, and the depth-first frontier holds about one batch
        per level of splitting.
    min_batch : int
        Fewest boxes per vectorised enclosure, however small the memory cap (below it the
        per-call overhead dominates).
    batch_memory : float
        Share of ``max_memory`` one batch's working arrays may take (the frontier, the rows and
        the process's own growth share the rest).
    kept_undecided : int
        Most undecided boxes a certificate keeps (their count is kept whole): enough to draw
        them, small enough for a report.
    kept_proven : int
        Proven boxes a run keeps for plots (kept while fewer than this are held).
    kept_stuck, stuck_lists : int
        The lowest-bound unsplittable boxes kept per batch for the worst box, and how many such
        lists are held before they are joined down to the lowest ``kept_stuck`` of all.
    counterexample_slack : float
        An ordinary evaluation is a counterexample only below ``threshold - slack``, with
        ``slack`` this times ``max(1, |threshold|)``: a design solved exactly onto the threshold
        is not refuted by its own rounding.
    stroke_slack : float
        The same for an actuator's stroke [m or rad].
    progress_interval : float
        Least seconds between two progress reports (a terminal line is not redrawn faster).
    stall_history : int
        Fewest recorded batches before a run can be called stalled (too short to tell).
    stall_gap : float
        A run is stalled when the lowest unproven bound's gap to the threshold did not shrink
        below this share of its value half-way through the run (it closed less than 1 %).
    tighten_share, tighten_floor : float, int
        The boxes evaluated only to tighten a proven bound to ``precision`` (after every box
        the verdict needs) are at most this share of the boxes the verdict took, or of
        ``tighten_floor`` boxes if that is more: a count, not seconds, so that a run's report is
        the same on every machine and with either interval layer. A quarter: at most a quarter
        more time; 1000 boxes at least: a proof that is certain at once still tightens its bound
        (one in the tests needs 322 boxes to come within 0.01 N m of the dense minimum).
    task_first : float
        Added to the task parameters' split shares: on a tie the task is split before the
        tolerances (splitting the task also closes in on where a function is least).
    row_rounding : float
        A design row's right side is lowered by this times ``1 + |b|``: the rounding of the
        row's own arithmetic (its soundness margin).
    design_time : float
        Share of what is left of the command's deadline the certified design's refinement may
        take: its proof gets the rest.
    max_iterations : int
        Most rounds of solve and refine of a certified design.
    design_tolerance : float
        A certified design has converged when it moved by less than this (relative) in a round.
    trust_start : float
        The first trust region's half-width, relative to the sampled design's assembly angles.
    trust_min : float
        The first trust region's least half-width [rad] (an assembly angle of zero still gets
        a region).
    max_trust : float
        How far the trust region may grow, as a multiple of the sampled design's assembly
        angles plus ``max_trust_floor`` (``max_trust (|zeta_0| + max_trust_floor)``), before a
        certified design is given up; a design on the region's edge grows it no wider than
        that.
    max_trust_floor : float
        Added to the sampled assembly angles' magnitudes in ``max_trust`` [rad].
    trust_growth : float
        Factor the trust region grows by when its rows have no solution, or the design sits on
        its edge (then it is also recentred on the design).
    trust_shrink : float
        Factor the trust region shrinks by once the design stops at an interior point.
    trust_floor, trust_floor_offset : float
        The region never shrinks below ``trust_floor * (|zeta0| + trust_floor_offset)`` [rad].
    trust_inside : float
        A shrunk region is kept inside the old one (whose untouched boxes' rows still hold)
        unless that leaves less than this share of the shrunk half-width.
    moved_offset : float
        [rad] added to the assembly angles' magnitudes when the design's relative move is
        measured (an angle near zero is not divided by zero).
    active_tolerance : float
        A row binds when its slack is within this times ``1 + |b|`` (the LP solvers' precision).
    edge_absolute, edge_region : float
        The design is on the trust region's edge within ``edge_absolute (1 + |T|)`` plus
        ``edge_region`` times the region's width [N m].
    refined_loss : float
        A row giving away less than ``precision / refined_loss`` is refined enough: its box is
        not split, and the refinement may stop.
    gain_rounds : int
        The refinement ends after this many rounds in a row that each moved the design by less
        than ``design_gain``: each round doubles the boxes it splits for less gain.
    design_gain : float
        A round moving the design by less than this (relative) counts as gaining little.
    round_growth : float
        The next round takes up to this many times the boxes and memory of this one (it splits
        them): a budget it would exceed ends the refinement before the split.
    round_seconds : float
        The next round takes about this many times this round's seconds (twice the boxes, and
        their rows).
    design_memory : float
        Share of ``max_memory`` the certified design's boxes and rows may hold (its proof needs
        the rest).
    near_floor : float
        Least overestimation a row is credited with when deciding whether it nearly binds.
    row_margin : float
        Every row of a certified design's program is tightened by this times ``1 + |b|`` [N or
        N m] before it is solved: the row solvers meet rows only within their feasibility
        tolerance (``solvers.robust.FEASIBILITY``, 1e-10), and a design that misses a row by
        1e-15 leaves that row's box to be evaluated again by the proof. So tightened, the design
        meets every row of its cover strictly, and the cover proves it without another
        evaluation (where the design also lies inside the region its rows hold for, which the
        solvers meet within the same tolerance: a design on the region's edge when a budget
        ends the refinement may still leave boxes to the proof).
    fallback_inset : float
        The row solver's fallback aims this many times the feasibility tolerance inside every
        row, so that its point still meets them after SLSQP's polish.
    compile_after : float
        Seconds of interval enclosures in a process after which the interval layer's compiled
        operations are loaded: about what loading them costs (numba's import, its cached
        kernels and their ufunc loops, which numba builds anew: about 0.9 s on the idle
        2-core machine), so that a run never pays more than twice its best (rent until the
        rent reaches the price); they then run the enclosures about 3 times faster, with
        bit-identical results.
    fused_after : int
        Boxes of a problem enclosed on the interval layer before its box quantities are traced
        into a compiled tape (:mod:`preloadcli.core.tape`; ``PRELOADCLI_FUSED=auto``): the trace
        costs about 0.3 s on the idle 2-core machine, what the tape saves on a few thousand
        boxes, so a short run (the paper's circle, 600 boxes) does not pay for it.
    polish_ftol, polish_iterations : float, int
        SLSQP's tolerance and iteration cap in the fallback's polish (a 3-variable problem:
        both are cheap).
    """

    work_bytes: float = 300.0
    batch: int = 4096
    min_batch: int = 16
    batch_memory: float = 0.25
    kept_undecided: int = 10_000
    kept_proven: int = 20_000
    kept_stuck: int = 16
    stuck_lists: int = 64
    counterexample_slack: float = 1e-9
    stroke_slack: float = 1e-12
    progress_interval: float = 0.1
    stall_history: int = 4
    stall_gap: float = 0.99
    tighten_share: float = 0.25
    tighten_floor: int = 4000
    task_first: float = 1e-12
    row_rounding: float = 1e-12
    design_time: float = 0.5
    max_iterations: int = 40
    design_tolerance: float = 1e-6
    trust_start: float = 0.05
    trust_min: float = 1e-3
    max_trust: float = 4.0
    max_trust_floor: float = 1.0
    trust_growth: float = 2.0
    trust_shrink: float = 0.5
    trust_floor: float = 1e-4
    trust_floor_offset: float = 1e-2
    trust_inside: float = 0.25
    moved_offset: float = 1e-3
    active_tolerance: float = 1e-7
    edge_absolute: float = 1e-9
    edge_region: float = 1e-6
    refined_loss: float = 10.0
    gain_rounds: int = 2
    design_gain: float = 0.01
    round_growth: float = 2.0
    round_seconds: float = 2.5
    design_memory: float = 0.5
    near_floor: float = 1e-12
    row_margin: float = 1e-9
    fallback_inset: float = 10.0
    polish_ftol: float = 1e-15
    polish_iterations: int = 500
    compile_after: float = 1.0
    fused_after: int = 2000


#: The settings every certification runs with.
SETTINGS = CertifierSettings()
