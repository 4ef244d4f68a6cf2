"""The exact robust minimum preload: a small convex program over every (pose, actuator) pair.

For mounted preload torques ``T`` (spring torques at the home pose), the spring torques along the
task are ``tau_s(n) = T - K_S dpsi(n)`` with ``dpsi = psi - psi_home`` (Eq. 21), and the worst
actuator force over a convex wrench set ``W`` is, in closed form (conventions.md, last section),

    min_{w in W} tau_p,i(n) = -(J_psi_q^T tau_s)_i - h_W(r_i),   r_i = row i of J^-T (Eq. 20).

It is affine in ``T``, so "backlash-free with margin at every pose" is one linear inequality per
(pose, actuator),

    sum_k J_psi_q[n, k, i] T_k <= epsilon - margin - h_W(r_i(n)) + (J_psi_q^T K_S dpsi)_i(n),

(with the particular wrenches ``w_c`` of ``wrench.cases`` the side is also at most
``epsilon - r_i . w_c + (J_psi_q^T K_S dpsi)_i``: ``check`` holds every case to ``-epsilon``),

and spring torque limits ``t_min <= tau_s,k(n) <= t_max`` are bounds on ``T_k``. The set of
safe preloads is a polyhedron; the objective picks one point of it:

- ``energy``: ``sum_k T_k^2 / (2 K_S,k)``, the springs' elastic energy at the home pose (the
  paper's F, Eq. 23), a strictly convex QP;
- ``max_torque``: the smallest largest ``|T_k|``; ``sum``: the smallest ``sum_k T_k``; LPs solved
  by HiGHS (scipy), which returns a vertex exactly.

Unlike the paper's heuristic (Eq. 31 adds the worst requirement and the worst travel taken at
different poses) this is the exact minimum for the chosen objective and the sampled task.

How it is solved, and what the answer guarantees:

- constraint generation: only a handful of the rows bind, so the solvers see a working set of
  rows; the most violated rows of the whole problem are added until none is violated. Each
  working-set problem is a relaxation of the whole one, so its optimum, once feasible for every
  row, is the whole problem's optimum;
- a retry chain per working set (:data:`ENERGY_CHAIN`, :data:`LP_CHAIN`): the energy QP by OSQP
  (polishing, then tighter tolerances and more iterations, warm-started), then as least-distance
  programming by scipy's exact active-set NNLS (Lawson and Hanson, Ch. 23); every energy
  solution returned is the exact NNLS minimiser over the rows that bind, checked feasible for all
  rows. The LPs by HiGHS: its default, the dual simplex, then the interior point method. A
  solver's "infeasible" is a verdict only when a phase-1 LP proves it (:func:`phase_one`, a
  shortfall above :data:`PROOF`); otherwise the chain goes on, and when no attempt gives a
  checked solution, :class:`SolverFailure` says so (never a verdict);
- printing (:data:`PRELOAD_DECIMALS`): ``build_problem(rounding=...)`` tightens every row by
  ``rounding * ||a_r||_1`` and the torque bounds by ``rounding``, the most a change of each
  preload by ``rounding`` can move the constraint; the design rounded to the printed decimals
  then still meets every constraint of the untightened problem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from preloadcli.core.robot import FloatArray
from preloadcli.vocabulary import Objective

#: Feasibility each solution must meet before it is returned [N]: below the 1e-9 N relative
#: tolerance with which ``check`` compares forces to ``-epsilon``.
FEASIBILITY = 1e-10
#: A constraint counts as active within this slack [N] (relative to 1 + |b|).
ACTIVE = 1e-7
#: A phase-1 shortfall [N] above this proves infeasibility; below it, "infeasible" is not a
#: verdict (it is within the check's comparison tolerance of a feasible point).
PROOF = 1e-9
#: Decimals of the preloads [N m] in the reports (reports/markdown.py prints them so); the robust
#: design is rounded to them, and its guard makes the rounded design meet every constraint.
PRELOAD_DECIMALS = 6
#: The most rounding to :data:`PRELOAD_DECIMALS` moves a preload [N m].
PRINT_ROUNDING = 0.5 * 10.0**-PRELOAD_DECIMALS
#: The most a spring built as printed deviates from the design [N m]: the preload's rounding,
#: plus the printed assembly angle's (:func:`angle_decimals`) when it is built from the angle.
#: The robust solve's guard and the certified design's rows allow this much.
BUILD_ROUNDING = 2.0 * PRINT_ROUNDING


def angle_decimals(stiffness: float) -> int:
    """Decimals of an assembly angle [deg] printed for a spring of ``stiffness`` [N m/rad]: as
    many as keep the preload of a spring built from the printed angle within
    :data:`PRINT_ROUNDING` of the printed preload (at least 4)."""
    per_degree = abs(float(stiffness)) * math.pi / 180.0  # N m per degree
    needed = math.log10(max(per_degree * 0.5 / PRINT_ROUNDING, 1.0))
    return max(4, math.ceil(needed - 1e-12))


@dataclass(frozen=True)
class RobustProblem:
    """``A T <= b`` and ``lower <= T <= upper``, with the origin of every row.

    Attributes
    ----------
    a : ndarray, shape (M, s)
        Constraint rows [-] (``J_psi_q[n, :, i]`` per pose n and actuator i; ``s`` springs).
    b : ndarray, shape (M,)
        Right-hand sides [N], the guard for rounding subtracted.
    pose_index, actuator : ndarray of int, shape (M,)
        The pose and actuator (0-based) of every row.
    lower, upper : ndarray, shape (s,)
        Bounds on the mounted torques from the spring limits [N m] (+-inf where none), the
        guard for rounding applied.
    stiffness : ndarray, shape (s,)
        ``K_S,k`` [N m/rad].
    guard : ndarray, shape (M,)
        What was subtracted from each row's right-hand side [N] (``rounding * ||a_r||_1``).
    """

    a: FloatArray
    b: FloatArray
    pose_index: np.ndarray
    actuator: np.ndarray
    lower: FloatArray
    upper: FloatArray
    stiffness: FloatArray
    guard: FloatArray = field(default_factory=lambda: np.zeros(0))

    @property
    def springs(self) -> int:
        """The number of springs (the design's variables)."""
        return int(np.size(self.stiffness))


def build_problem(
    j_psi_q: FloatArray,
    psi: FloatArray,
    psi_home: FloatArray,
    stiffness: FloatArray,
    support: FloatArray,
    epsilon: float,
    margin: float = 0.0,
    max_torque: FloatArray | None = None,
    min_torque: FloatArray | None = None,
    *,
    case_load: FloatArray | None = None,
    rounding: float = 0.0,
    travel_range: tuple[FloatArray, FloatArray] | None = None,
) -> RobustProblem:
    """The linear constraints of backlash-free operation with margin over every pose.

    Parameters
    ----------
    j_psi_q : ndarray, shape (N, s, n)
        ``J_psi_q`` (Eq. 9) at every pose [1/m] (``s`` springs, ``n`` actuators; 3 and 3 on
        the paper's robot).
    psi : ndarray, shape (N, s)
        Spring angles [rad], continuous with ``psi_home``.
    psi_home : ndarray, shape (s,)
        Spring angles at the home pose [rad].
    stiffness : ndarray, shape (s,)
        ``K_S,k`` [N m/rad].
    support : ndarray, shape (N, n)
        ``h_W(r_i)`` at every pose, offset included [N].
    epsilon, margin : float
        Threshold and extra margin [N]: forces must stay >= ``-epsilon + margin``.
    max_torque, min_torque : ndarray, shape (s,), optional
        Spring torque limits over the whole task [N m].
    case_load : ndarray, shape (N, n), optional
        ``max_c r_i . w_c`` over the spec's particular wrenches ``w_c`` [N]: under each of them
        every force must also stay >= ``-epsilon`` (as ``check`` requires; no margin).
    rounding : float
        A change of every preload the design must tolerate [N m] (the printing's rounding):
        each row is tightened by ``rounding * ||a_r||_1``, each torque bound by ``rounding``.
    travel_range : tuple of ndarray, optional
        ``(min_n K dpsi_n, max_n K dpsi_n)`` over the whole task [N m], for the torque bounds,
        when these poses are only part of it.
    """
    k = np.asarray(stiffness, dtype=np.float64)
    n, springs, actuators = j_psi_q.shape
    spring_travel = k * (psi - psi_home)  # K_S dpsi (N, s)
    travel_share = np.einsum("nki,nk->ni", j_psi_q, spring_travel)  # (J_psi_q^T K_S dpsi)_i
    a = np.swapaxes(j_psi_q, -1, -2).reshape(n * actuators, springs)  # row (n, i): J_psi_q[n, :, i]
    guard = rounding * np.sum(np.abs(a), axis=1)
    side = epsilon - margin - support + travel_share
    if case_load is not None:  # the same row, a tighter side where a case loads it more
        side = np.minimum(side, epsilon - case_load + travel_share)
    b = side.reshape(n * actuators) - guard
    if travel_range is None:
        travel_range = (spring_travel.min(axis=0), spring_travel.max(axis=0))
    lower = np.full(springs, -np.inf)
    upper = np.full(springs, np.inf)
    if max_torque is not None:  # T_k - K dpsi_k(n) <= t_max for every n
        upper = np.asarray(max_torque, dtype=np.float64) + travel_range[0] - rounding
    if min_torque is not None:  # T_k - K dpsi_k(n) >= t_min for every n
        lower = np.asarray(min_torque, dtype=np.float64) + travel_range[1] + rounding
    return RobustProblem(
        a=a,
        b=b,
        pose_index=np.repeat(np.arange(n), actuators),
        actuator=np.tile(np.arange(actuators), n),
        lower=lower,
        upper=upper,
        stiffness=k,
        guard=guard,
    )


def stack_problems(problems: list[RobustProblem]) -> RobustProblem:
    """The rows of several problems over parts of one task (``pose_index`` already referring to
    the task's poses), with the tightest of their torque bounds."""
    first = problems[0]
    return replace(
        first,
        a=np.concatenate([p.a for p in problems]),
        b=np.concatenate([p.b for p in problems]),
        pose_index=np.concatenate([p.pose_index for p in problems]),
        actuator=np.concatenate([p.actuator for p in problems]),
        lower=np.max([p.lower for p in problems], axis=0),
        upper=np.min([p.upper for p in problems], axis=0),
        guard=np.concatenate([p.guard for p in problems]),
    )


@dataclass(frozen=True)
class RobustSolution:
    """An optimal design.

    Attributes
    ----------
    preloads : ndarray, shape (s,)
        Mounted spring torques at the home pose [N m].
    objective : str
        What was minimised.
    objective_value : float
        Its value [J for energy, N m otherwise].
    solver : str
        The attempt of the retry chain that gave it, and its status.
    active : ndarray of int
        Indices of the constraint rows that bind at the solution, most binding first.
    active_bounds : list of tuple
        ``(spring, "upper" | "lower")`` of the torque limits that bind (0-based spring).
    max_violation : float
        ``max(A T - b)`` [N] (<= FEASIBILITY).
    attempts : tuple of str
        Every attempt of the retry chains and its outcome, in order.
    """

    preloads: FloatArray
    objective: str
    objective_value: float
    solver: str
    active: np.ndarray
    active_bounds: list[tuple[int, str]]
    max_violation: float
    attempts: tuple[str, ...] = ()


@dataclass(frozen=True)
class Conflict:
    """Why no preload is feasible: the phase-1 certificate.

    Attributes
    ----------
    shortfall : float
        The least amount [N] by which some constraint must be violated (> 0).
    rows : ndarray of int
        Constraint rows with a positive dual multiplier in phase 1: together they cannot be met.
    bounds : list of tuple
        Spring torque limits ``(spring, "upper" | "lower")`` in the conflict.
    """

    shortfall: float
    rows: np.ndarray
    bounds: list[tuple[int, str]]


class UnboundedProblem(Exception):
    """The objective has no minimum on the feasible set (an LP without enough bounds)."""


class InfeasibleProblem(Exception):
    """No preload meets every constraint (proven by phase 1); carries the :class:`Conflict`."""

    def __init__(self, conflict: Conflict) -> None:
        super().__init__(f"infeasible by {conflict.shortfall:.6g} N")
        self.conflict = conflict


class SolverFailure(Exception):
    """No attempt of the retry chain gave a solution that passed its checks (not a verdict)."""

    def __init__(self, attempts: list[str]) -> None:
        super().__init__("; ".join(attempts))
        self.attempts = tuple(attempts)


@dataclass(frozen=True)
class Attempt:
    """One solver configuration of a retry chain.

    Attributes
    ----------
    method : str
        ``"osqp"``, ``"least-distance"`` (scipy's NNLS) or a scipy ``linprog`` HiGHS method
        (``"highs"``, ``"highs-ds"``, ``"highs-ipm"``).
    settings : tuple of (str, value) pairs
        Solver settings (OSQP's, or HiGHS options).
    """

    method: str
    settings: tuple[tuple[str, float | bool], ...] = ()


#: The energy QP's retry chain, in order.
ENERGY_CHAIN: tuple[Attempt, ...] = (
    Attempt("osqp", (("eps_abs", 1e-9), ("eps_rel", 1e-9), ("max_iter", 20_000))),
    Attempt(
        "osqp",
        (("eps_abs", 1e-11), ("eps_rel", 1e-11), ("max_iter", 500_000), ("polish_refine_iter", 50)),
    ),
    Attempt("least-distance"),
)
#: The LPs' retry chain, in order.
LP_CHAIN: tuple[Attempt, ...] = (
    Attempt(
        "highs", (("primal_feasibility_tolerance", 1e-10), ("dual_feasibility_tolerance", 1e-10))
    ),
    Attempt("highs-ds", (("primal_feasibility_tolerance", 1e-10), ("presolve", False))),
    Attempt(
        "highs-ipm",
        (("primal_feasibility_tolerance", 1e-10), ("dual_feasibility_tolerance", 1e-10)),
    ),
)


def energy(preloads: FloatArray, stiffness: FloatArray) -> float:
    """Elastic energy of the springs at the home pose, ``sum T_k^2 / (2 K_S,k)`` [J] (Eq. 23)."""
    t = np.asarray(preloads, dtype=np.float64)
    return float(np.sum(t * t / (2.0 * np.asarray(stiffness, dtype=np.float64))))


def objective_value(preloads: FloatArray, objective: str, stiffness: FloatArray) -> float:
    """The objective at a design."""
    if objective == Objective.energy:
        return energy(preloads, stiffness)
    if objective == Objective.max_torque:
        return float(np.max(np.abs(preloads)))
    if objective == Objective.sum:
        return float(np.sum(preloads))
    raise ValueError(f"unknown objective {objective!r}")


#: Rows added per round of constraint generation.
_ROWS_PER_ROUND = 24
#: Rounds of constraint generation at most (each adds rows, so the loop ends).
_ROUNDS = 400
#: LP working sets start with at most this many rows, spread over the problem.
_LP_START = 3000


def solve_problem(
    problem: RobustProblem, objective: Objective | str = Objective.energy
) -> RobustSolution:
    """The optimal preloads for ``objective``, by constraint generation and the retry chains.

    Raises
    ------
    InfeasibleProblem
        The constraints and bounds have no common point (phase 1 proves it).
    UnboundedProblem
        An LP objective without a minimum.
    SolverFailure
        No attempt of the retry chain gave a checked solution (the attempts are listed).
    """
    if objective not in tuple(Objective):
        raise ValueError(f"unknown objective {objective!r}")
    objective = Objective(objective)
    if np.any(problem.lower > problem.upper):
        spring = int(np.argmax(problem.lower > problem.upper))
        raise InfeasibleProblem(
            Conflict(
                float(problem.lower[spring] - problem.upper[spring]),
                np.zeros(0, dtype=np.int64),
                [(spring, "lower"), (spring, "upper")],
            )
        )
    rows = len(problem.b)
    working = np.zeros(rows, dtype=bool)
    preloads = np.clip(np.zeros(problem.springs), problem.lower, problem.upper)
    status = "the unconstrained optimum"
    attempts: list[str] = []
    if objective != Objective.energy:  # an LP needs enough rows to be bounded: a spread of them
        working[np.unique(np.linspace(0, rows - 1, min(rows, _LP_START)).astype(np.int64))] = True
        preloads, status = _solve_rows(problem, working, objective, None, attempts)
    for _ in range(_ROUNDS):
        excess = problem.a @ preloads - problem.b
        candidates = np.flatnonzero((excess > FEASIBILITY) & ~working)
        if candidates.size == 0:
            break
        worst = candidates[np.argsort(-excess[candidates])[:_ROWS_PER_ROUND]]
        working[worst] = True
        preloads, status = _solve_rows(problem, working, objective, preloads, attempts)
    else:
        raise SolverFailure(
            attempts + [f"constraint generation did not converge in {_ROUNDS} rounds"]
        )
    violation = float(np.max(problem.a @ preloads - problem.b, initial=-np.inf))
    slack = problem.b - problem.a @ preloads
    active = np.flatnonzero(slack <= ACTIVE * (1.0 + np.abs(problem.b)))
    active = active[np.argsort(slack[active])]
    springs = range(problem.springs)
    active_bounds = [(k, "upper") for k in springs if preloads[k] >= problem.upper[k] - ACTIVE]
    active_bounds += [(k, "lower") for k in springs if preloads[k] <= problem.lower[k] + ACTIVE]
    return RobustSolution(
        preloads=preloads,
        objective=objective,
        objective_value=objective_value(preloads, objective, problem.stiffness),
        solver=f"{status}, {int(working.sum())} of {rows} rows in the last solve",
        active=active,
        active_bounds=active_bounds,
        max_violation=violation,
        attempts=tuple(attempts),
    )


def _solve_rows(
    problem: RobustProblem,
    working: np.ndarray,
    objective: str,
    start: FloatArray | None,
    attempts: list[str],
) -> tuple[FloatArray, str]:
    """The working set's optimum through the retry chain; an LP unbounded on a working set is
    solved once more on every row before it is called unbounded."""
    try:
        try:
            return _retry(
                problem.a[working], problem.b[working], problem, objective, start, attempts
            )
        except UnboundedProblem:
            if np.all(working):
                raise
            working[:] = True
            attempts.append("unbounded on the working set: every row")
            return _retry(problem.a, problem.b, problem, objective, start, attempts)
    except InfeasibleProblem as error:  # its rows refer to the working set: to the problem's
        conflict = error.conflict
        rows = np.flatnonzero(working)[conflict.rows]
        raise InfeasibleProblem(replace(conflict, rows=rows)) from None


def _retry(
    a: FloatArray,
    b: FloatArray,
    problem: RobustProblem,
    objective: str,
    start: FloatArray | None,
    attempts: list[str],
) -> tuple[FloatArray, str]:
    """Run the objective's retry chain on rows ``a T <= b`` (and the problem's bounds)."""
    chain = ENERGY_CHAIN if objective == Objective.energy else LP_CHAIN
    claimed_infeasible = False
    for attempt in chain:
        try:
            preloads, status = _run_attempt(a, b, problem, objective, attempt, start)
        except SolverFailure as failure:  # the attempt failed: the next one, warm-started
            attempts.append(f"{attempt.method}: {failure}")
            continue
        if preloads is None:
            claimed_infeasible = True
            attempts.append(f"{attempt.method}: {status}")
            conflict = phase_one(replace(problem, a=a, b=b))
            if conflict.shortfall > PROOF:
                raise InfeasibleProblem(conflict)
            attempts.append(
                f"phase 1 finds a point within {conflict.shortfall:.3g} N of feasible: not proven"
            )
            continue
        checked, violation = _feasible(a, b, problem, preloads)
        if not checked:  # a slightly infeasible point: once more with tighter sides
            tight = b - (violation + FEASIBILITY)
            try:
                retried, _ = _run_attempt(a, tight, problem, objective, attempt, preloads)
            except SolverFailure as failure:
                attempts.append(f"{attempt.method}: {failure}")
                start = preloads
                continue
            if retried is not None:
                checked, violation = _feasible(a, b, problem, retried)
                preloads, status = retried, f"{status}, sides tightened by {violation:.2g} N"
        attempts.append(f"{attempt.method}: {status}" + ("" if checked else ", infeasible point"))
        if checked:
            return preloads, f"{attempt.method}: {status}"
        start = preloads
    if claimed_infeasible:
        attempts.append("infeasibility not proven")
    raise SolverFailure(attempts)


def _run_attempt(
    a: FloatArray,
    b: FloatArray,
    problem: RobustProblem,
    objective: str,
    attempt: Attempt,
    start: FloatArray | None,
) -> tuple[FloatArray | None, str]:
    """One attempt of a chain on rows ``a T <= b``: its point (None where it claims there is
    none) and status; an energy point is replaced by the exact minimiser over its binding rows
    where that one is feasible (:func:`_polish`).

    Raises
    ------
    SolverFailure
        The solver stopped without an answer.
    """
    if attempt.method == "osqp":
        preloads, status = _osqp(a, b, problem, attempt, start)
    elif attempt.method == "least-distance":
        preloads, status = _least_distance(a, b, problem)
    else:
        preloads, status = _highs(a, b, problem, objective, attempt)
    if preloads is not None and objective == Objective.energy:
        preloads, status = _polish(a, b, problem, preloads, status)
    return preloads, status


def _feasible(
    a: FloatArray, b: FloatArray, problem: RobustProblem, preloads: FloatArray
) -> tuple[bool, float]:
    """Whether a point meets the rows and bounds within FEASIBILITY, and its worst violation."""
    if not np.all(np.isfinite(preloads)):
        return False, np.inf
    violation = float(np.max(a @ preloads - b, initial=-np.inf))
    bound = float(np.max(np.concatenate([problem.lower - preloads, preloads - problem.upper])))
    return max(violation, bound) <= FEASIBILITY, max(violation, 0.0)


def _osqp(
    a: FloatArray,
    b: FloatArray,
    problem: RobustProblem,
    attempt: Attempt,
    start: FloatArray | None,
) -> tuple[FloatArray | None, str]:
    """min sum T^2 / (2 K) s.t. a T <= b, lower <= T <= upper, by OSQP with polishing.

    Returns ``(None, status)`` for a claimed infeasibility; raises :class:`SolverFailure` when
    OSQP stops without a solution (an iteration limit, a numerical failure).
    """
    import osqp
    from scipy import sparse

    p = sparse.diags(1.0 / problem.stiffness, format="csc")
    springs = problem.springs
    constraints = sparse.vstack(
        [sparse.csc_matrix(a), sparse.eye(springs, format="csc")], format="csc"
    )
    lower = np.concatenate([np.full(len(b), -np.inf), problem.lower])
    upper = np.concatenate([b, problem.upper])
    settings: dict[str, float | bool] = {"verbose": False, "polishing": True}
    settings.update(dict(attempt.settings))
    model = osqp.OSQP()
    model.setup(p, np.zeros(springs), constraints, lower, upper, **settings)
    if start is not None and np.all(np.isfinite(start)):
        model.warm_start(x=np.asarray(start, dtype=np.float64))
    result = model.solve(raise_error=False)  # statuses are checked below
    status = str(result.info.status)
    if status in ("primal infeasible", "primal infeasible inaccurate"):
        return None, f"osqp: {status}"
    if status not in ("solved", "solved inaccurate"):
        raise SolverFailure([f"OSQP stopped: {status} after {result.info.iter} iterations"])
    polished = "polished" if result.info.status_polish == 1 else "not polished"
    return np.asarray(result.x, dtype=np.float64), f"{status}, {polished}"


def _constraint_rows(
    a: FloatArray, b: FloatArray, problem: RobustProblem
) -> tuple[FloatArray, FloatArray]:
    """Rows and bounds as one system ``C T <= d`` (finite bounds only)."""
    eye = np.eye(problem.springs)
    upper, lower = np.isfinite(problem.upper), np.isfinite(problem.lower)
    c = np.vstack([a, eye[upper], -eye[lower]])
    d = np.concatenate([b, problem.upper[upper], -problem.lower[lower]])
    return c, d


def _least_distance(
    a: FloatArray, b: FloatArray, problem: RobustProblem
) -> tuple[FloatArray | None, str]:
    """The energy QP as least-distance programming, solved exactly by NNLS.

    With ``T = D z``, ``D = diag(sqrt(K))``, the energy is ``||z||^2 / 2`` and the rows are
    ``G z >= h`` with ``G = -C D``, ``h = -d``. Lawson and Hanson (Ch. 23): the NNLS solution
    ``u >= 0`` of ``min ||E u - f||``, ``E = [G^T; h^T]``, ``f = (0, ..., 0, 1)``, gives the
    residual ``r = E u - f`` and ``z = -r[:s] / r[s]`` (``s`` springs); ``r = 0`` means no
    feasible point. Rows are scaled to unit norm first (the solution does not change).
    """
    from scipy.optimize import nnls

    c, d = _constraint_rows(a, b, problem)
    s = problem.springs
    if c.shape[0] == 0:
        return np.zeros(s), "least-distance: no rows"
    root = np.sqrt(problem.stiffness)
    g = -c * root
    h = -d
    norm = np.linalg.norm(g, axis=1)
    norm = np.where(norm > 0.0, norm, 1.0)
    g, h = g / norm[:, None], h / norm
    e = np.vstack([g.T, h[None]])
    f = np.zeros(s + 1)
    f[s] = 1.0
    try:
        u, _ = nnls(e, f, maxiter=50 * e.shape[1])
    except RuntimeError as error:  # its iteration limit
        raise SolverFailure([f"NNLS: {error}"]) from None
    r = e @ u - f
    if not r[s] < -1e-12:  # f lies in the cone of E's columns: no feasible point
        return None, "least-distance: no feasible point (NNLS residual 0)"
    z = -r[:s] / r[s]
    # The same point as the least-norm solution of the binding rows G_A z = h_A (their
    # multipliers u_A > 0), by least squares with one step of refinement: accurate to rounding
    # where nearly parallel rows make the NNLS residual's division lose digits.
    binding = u > 0.0
    if np.any(binding):
        rows, sides = g[binding], h[binding]
        refined = np.linalg.lstsq(rows, sides, rcond=None)[0]
        refined += np.linalg.lstsq(rows, sides - rows @ refined, rcond=None)[0]
        if np.min(g @ refined - h) >= np.min(g @ z - h):
            z = refined
    return root * z, "least-distance (NNLS, exact active set)"


def _polish(
    a: FloatArray, b: FloatArray, problem: RobustProblem, preloads: FloatArray, status: str
) -> tuple[FloatArray, str]:
    """The exact minimiser over the rows (and bounds) that bind at ``preloads``, by NNLS.

    A relaxation of the working set: where its minimiser meets every row, it is the working
    set's minimiser too, exact up to rounding; otherwise ``preloads`` stays as it is.
    """
    c, d = _constraint_rows(a, b, problem)
    slack = d - c @ preloads
    near = slack <= 1e-6 * (1.0 + np.abs(d))
    count = len(b)
    rows_near = near[:count]
    sub = replace(
        problem,
        lower=np.where(
            problem.lower >= preloads - 1e-6 * (1 + np.abs(preloads)), problem.lower, -np.inf
        ),
        upper=np.where(
            problem.upper <= preloads + 1e-6 * (1 + np.abs(preloads)), problem.upper, np.inf
        ),
    )
    try:
        exact, _ = _least_distance(a[rows_near], b[rows_near], sub)
    except SolverFailure:
        return preloads, status
    if exact is None:
        return preloads, status
    if _feasible(a, b, problem, exact)[0]:
        return exact, f"{status}, exact on its {int(rows_near.sum())} binding rows"
    return preloads, status


def _highs(
    a: FloatArray, b: FloatArray, problem: RobustProblem, objective: str, attempt: Attempt
) -> tuple[FloatArray | None, str]:
    """The LP objectives by HiGHS: ``sum`` (min 1.T) or ``max_torque`` (min t, |T_k| <= t)."""
    from scipy.optimize import linprog

    bounds = [
        (_finite(lo), _finite(hi)) for lo, hi in zip(problem.lower, problem.upper, strict=True)
    ]
    s = problem.springs
    if objective == Objective.sum:
        cost = np.ones(s)
        a_ub, b_ub = a, b
    else:
        cost = np.append(np.zeros(s), 1.0)
        eye = np.eye(s)
        a_ub = np.vstack(
            [
                np.hstack([a, np.zeros((len(a), 1))]),
                np.hstack([eye, -np.ones((s, 1))]),
                np.hstack([-eye, -np.ones((s, 1))]),
            ]
        )
        b_ub = np.concatenate([b, np.zeros(2 * s)])
        bounds = bounds + [(0.0, None)]
    options = {key: value for key, value in attempt.settings}
    result = linprog(
        cost, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method=attempt.method, options=options
    )
    if result.status == 2:
        return None, f"HiGHS: {result.message}"
    if result.status == 3:
        raise UnboundedProblem(
            f"objective {objective}: unbounded below for this task; bound the springs with "
            "limits.min_spring_torque (or max_spring_torque), or use objective energy"
        )
    if result.status != 0:
        raise SolverFailure([f"HiGHS ({attempt.method}) stopped: {result.message}"])
    return np.asarray(result.x[:s], dtype=np.float64), str(result.message)


def _finite(value: float) -> float | None:
    return None if not np.isfinite(value) else float(value)


def phase_one(problem: RobustProblem) -> Conflict:
    """The smallest uniform violation ``s`` with ``A T - s <= b`` (bounds relaxed by ``s``).

    At its optimum ``s* > 0`` the constraints with positive dual multipliers form an
    infeasible subsystem: those poses and actuators (and torque limits) conflict.

    Raises
    ------
    SolverFailure
        HiGHS did not solve this (always feasible, bounded) LP.
    """
    from scipy.optimize import linprog

    m = len(problem.b)
    finite_upper = np.isfinite(problem.upper)
    finite_lower = np.isfinite(problem.lower)
    s = problem.springs
    eye = np.eye(s)
    blocks = [np.hstack([problem.a, -np.ones((m, 1))])]
    rhs = [problem.b]
    bound_rows: list[tuple[int, str]] = []
    for k in range(s):
        if finite_upper[k]:
            blocks.append(np.hstack([eye[k : k + 1], -np.ones((1, 1))]))
            rhs.append(problem.upper[k : k + 1])
            bound_rows.append((k, "upper"))
        if finite_lower[k]:
            blocks.append(np.hstack([-eye[k : k + 1], -np.ones((1, 1))]))
            rhs.append(-problem.lower[k : k + 1])
            bound_rows.append((k, "lower"))
    result = linprog(
        np.append(np.zeros(s), 1.0),
        A_ub=np.vstack(blocks),
        b_ub=np.concatenate(rhs),
        bounds=[(None, None)] * s + [(0.0, None)],
        method="highs",
    )
    if result.status != 0:
        raise SolverFailure([f"HiGHS phase 1: {result.message}"])
    duals = -np.asarray(result.ineqlin.marginals)  # >= 0 for binding <= rows
    tolerance = 1e-9 * max(1.0, float(np.max(duals, initial=0.0)))
    binding = np.flatnonzero(duals > tolerance)
    rows = binding[binding < m]
    rows = rows[np.argsort(-duals[rows])]
    bounds = [bound_rows[i - m] for i in binding if i >= m]
    return Conflict(shortfall=float(result.x[s]), rows=rows, bounds=bounds)
