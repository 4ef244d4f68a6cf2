"""The exact robust minimum preload: a small convex program over every (pose, actuator) pair.

For mounted preload torques ``T`` (spring torques at the home pose), the spring torques along the
task are ``tau_s(n) = T - K_S dpsi(n)`` with ``dpsi = psi - psi_home`` (Eq. 21), and the worst
actuator force over a convex wrench set ``W`` is, in closed form (conventions.md, last section),

    min_{w in W} tau_p,i(n) = -(J_psi_q^T tau_s)_i - h_W(r_i),   r_i = row i of J^-T (Eq. 20).

It is affine in ``T``, so "backlash-free with margin at every pose" is one linear inequality per
(pose, actuator),

    sum_k J_psi_q[n, k, i] T_k <= epsilon - margin - h_W(r_i(n)) + (J_psi_q^T K_S dpsi)_i(n),

and spring torque limits ``t_min <= tau_s,k(n) <= t_max`` are bounds on ``T_k``. The set of
safe preloads is a polyhedron; the objective picks one point of it:

- ``energy``: ``sum_k T_k^2 / (2 K_S,k)``, the springs' elastic energy at the home pose (the
  paper's F, Eq. 23), a QP solved by OSQP with solution polishing;
- ``max_torque``: the smallest largest ``|T_k|``; ``sum``: the smallest ``sum_k T_k``; LPs solved
  by HiGHS (scipy), which returns a vertex exactly.

Unlike the paper's heuristic (Eq. 31 adds the worst requirement and the worst travel taken at
different poses) this is the exact minimum for the chosen objective and the sampled task.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli.core.robot import FloatArray
from preloadcli.vocabulary import Objective

#: Feasibility each solution must meet before it is returned [N]: below the 1e-9 N relative
#: tolerance with which ``check`` compares forces to ``-epsilon``.
FEASIBILITY = 1e-10
#: A constraint counts as active within this slack [N] (relative to 1 + |b|).
ACTIVE = 1e-7


@dataclass(frozen=True)
class RobustProblem:
    """``A T <= b`` and ``lower <= T <= upper``, with the origin of every row.

    Attributes
    ----------
    a : ndarray, shape (M, 3)
        Constraint rows [-] (``J_psi_q[n, :, i]`` per pose n and actuator i).
    b : ndarray, shape (M,)
        Right-hand sides [N].
    pose_index, actuator : ndarray of int, shape (M,)
        The pose and actuator (0-based) of every row.
    lower, upper : ndarray, shape (3,)
        Bounds on the mounted torques from the spring limits [N m] (+-inf where none).
    stiffness : ndarray, shape (3,)
        ``K_S,k`` [N m/rad].
    """

    a: FloatArray
    b: FloatArray
    pose_index: np.ndarray
    actuator: np.ndarray
    lower: FloatArray
    upper: FloatArray
    stiffness: FloatArray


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
) -> RobustProblem:
    """The linear constraints of backlash-free operation with margin over every pose.

    Parameters
    ----------
    j_psi_q : ndarray, shape (N, 3, 3)
        ``J_psi_q`` (Eq. 9) at every pose [1/m].
    psi : ndarray, shape (N, 3)
        Spring angles [rad], continuous with ``psi_home``.
    psi_home : ndarray, shape (3,)
        Spring angles at the home pose [rad].
    stiffness : ndarray, shape (3,)
        ``K_S,k`` [N m/rad].
    support : ndarray, shape (N, 3)
        ``h_W(r_i)`` at every pose, offset included [N].
    epsilon, margin : float
        Threshold and extra margin [N]: forces must stay >= ``-epsilon + margin``.
    max_torque, min_torque : ndarray, shape (3,), optional
        Spring torque limits over the whole task [N m].
    """
    k = np.asarray(stiffness, dtype=np.float64)
    n = j_psi_q.shape[0]
    spring_travel = k * (psi - psi_home)  # K_S dpsi (N, 3)
    travel_share = np.einsum("nki,nk->ni", j_psi_q, spring_travel)  # (J_psi_q^T K_S dpsi)_i
    a = np.swapaxes(j_psi_q, -1, -2).reshape(n * 3, 3)  # row (n, i) = J_psi_q[n, :, i]
    b = (epsilon - margin - support + travel_share).reshape(n * 3)
    lower = np.full(3, -np.inf)
    upper = np.full(3, np.inf)
    if max_torque is not None:  # T_k - K dpsi_k(n) <= t_max for every n
        upper = np.asarray(max_torque, dtype=np.float64) + spring_travel.min(axis=0)
    if min_torque is not None:  # T_k - K dpsi_k(n) >= t_min for every n
        lower = np.asarray(min_torque, dtype=np.float64) + spring_travel.max(axis=0)
    return RobustProblem(
        a=a,
        b=b,
        pose_index=np.repeat(np.arange(n), 3),
        actuator=np.tile(np.arange(3), n),
        lower=lower,
        upper=upper,
        stiffness=k,
    )


@dataclass(frozen=True)
class RobustSolution:
    """An optimal design.

    Attributes
    ----------
    preloads : ndarray, shape (3,)
        Mounted spring torques at the home pose [N m].
    objective : str
        What was minimised.
    objective_value : float
        Its value [J for energy, N m otherwise].
    solver : str
        ``"osqp"`` or ``"highs"`` and its final status.
    active : ndarray of int
        Indices of the constraint rows that bind at the solution, most binding first.
    active_bounds : list of tuple
        ``(spring, "upper" | "lower")`` of the torque limits that bind (0-based spring).
    max_violation : float
        ``max(A T - b)`` [N] (<= FEASIBILITY).
    """

    preloads: FloatArray
    objective: str
    objective_value: float
    solver: str
    active: np.ndarray
    active_bounds: list[tuple[int, str]]
    max_violation: float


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
    """No preload meets every constraint; carries the :class:`Conflict`."""

    def __init__(self, conflict: Conflict) -> None:
        super().__init__(f"infeasible by {conflict.shortfall:.6g} N")
        self.conflict = conflict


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


def _reduce(problem: RobustProblem) -> np.ndarray:
    """Rows that can bind: per actuator, drop exact duplicates of direction and keep the
    tightest right-hand side (a cheap, exact pre-solve; the solution is the same)."""
    scale = np.maximum(np.linalg.norm(problem.a, axis=-1), 1e-300)
    direction = np.round(problem.a / scale[:, None], 12)
    rhs = problem.b / scale
    order = np.lexsort((rhs, direction[:, 2], direction[:, 1], direction[:, 0]))
    keys = direction[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = np.any(keys[1:] != keys[:-1], axis=-1)
    return np.sort(order[first])


def solve_problem(
    problem: RobustProblem, objective: Objective | str = Objective.energy
) -> RobustSolution:
    """The optimal preloads for ``objective``; raises :class:`InfeasibleProblem` with a conflict.

    Raises
    ------
    InfeasibleProblem
        The constraints and bounds have no common point.
    UnboundedProblem
        An LP objective without a minimum.
    RuntimeError
        A solver failed for another reason (its status is in the message).
    """
    if np.any(problem.lower > problem.upper):
        spring = int(np.argmax(problem.lower > problem.upper))
        raise InfeasibleProblem(
            Conflict(
                float(problem.lower[spring] - problem.upper[spring]),
                np.zeros(0, dtype=np.int64),
                [(spring, "lower"), (spring, "upper")],
            )
        )
    rows = _reduce(problem)
    a, b = problem.a[rows], problem.b[rows]
    tightened = b.copy()
    for _ in range(3):  # re-solve with tighter sides if a solver returns a slightly infeasible x
        if objective == Objective.energy:
            preloads, status = _solve_energy_generated(a, tightened, problem)
        else:
            preloads, status = _solve_lp(a, tightened, problem, objective)
        if status == "infeasible":
            raise InfeasibleProblem(phase_one(problem))
        violation = float(np.max(problem.a @ preloads - problem.b, initial=-np.inf))
        bound_violation = float(
            np.max(np.concatenate([problem.lower - preloads, preloads - problem.upper]))
        )
        if violation <= FEASIBILITY and bound_violation <= FEASIBILITY:
            break
        tightened = tightened - (max(violation, 0.0) + FEASIBILITY)
    else:
        raise RuntimeError(f"{status}: the solution violates a constraint by {violation:.3g} N")
    slack = problem.b - problem.a @ preloads
    active = np.flatnonzero(slack <= ACTIVE * (1.0 + np.abs(problem.b)))
    active = active[np.argsort(slack[active])]
    active_bounds = [(k, "upper") for k in range(3) if preloads[k] >= problem.upper[k] - ACTIVE]
    active_bounds += [(k, "lower") for k in range(3) if preloads[k] <= problem.lower[k] + ACTIVE]
    return RobustSolution(
        preloads=preloads,
        objective=objective,
        objective_value=objective_value(preloads, objective, problem.stiffness),
        solver=status,
        active=active,
        active_bounds=active_bounds,
        max_violation=violation,
    )


#: Rows added per round of constraint generation.
_ROWS_PER_ROUND = 24


def _solve_energy_generated(
    a: FloatArray, b: FloatArray, problem: RobustProblem
) -> tuple[FloatArray, str]:
    """The energy QP by constraint generation: exact, and fast for many poses.

    Only a handful of the (pose, actuator) rows bind at the optimum. Starting from the
    unconstrained optimum (the origin clipped to the bounds), solve the QP over a working set of
    rows, add the most violated rows of the full set, and repeat until none is violated. Each
    working-set problem is a relaxation of the full one, so its optimum, once feasible for
    every row, is the full problem's optimum.
    """
    working = np.zeros(len(b), dtype=bool)
    preloads = np.clip(np.zeros(3), problem.lower, problem.upper)
    status = "unconstrained optimum"
    for _ in range(200):  # rounds; each adds rows, so this ends
        violation = a @ preloads - b
        candidates = np.flatnonzero((violation > FEASIBILITY) & ~working)
        if candidates.size == 0:
            return preloads, f"{status}, {int(working.sum())} of {len(b)} rows in the QP"
        worst = candidates[np.argsort(-violation[candidates])[:_ROWS_PER_ROUND]]
        working[worst] = True
        preloads, status = _solve_energy(a[working], b[working], problem)
        if status == "infeasible":
            return preloads, status
    raise RuntimeError("constraint generation did not converge in 200 rounds")


def _solve_energy(a: FloatArray, b: FloatArray, problem: RobustProblem) -> tuple[FloatArray, str]:
    """min sum T^2 / (2 K) s.t. a T <= b, lower <= T <= upper, by OSQP with polishing."""
    import osqp
    from scipy import sparse

    p = sparse.diags(1.0 / problem.stiffness, format="csc")
    constraints = sparse.vstack([sparse.csc_matrix(a), sparse.eye(3, format="csc")], format="csc")
    lower = np.concatenate([np.full(len(b), -np.inf), problem.lower])
    upper = np.concatenate([b, problem.upper])
    model = osqp.OSQP()
    model.setup(
        p,
        np.zeros(3),
        constraints,
        lower,
        upper,
        verbose=False,
        polishing=True,
        eps_abs=1e-10,
        eps_rel=1e-10,
        max_iter=200_000,
        polish_refine_iter=10,
    )
    result = model.solve(raise_error=False)  # statuses are checked below
    status = str(result.info.status)
    if status in ("primal infeasible", "primal infeasible inaccurate"):
        return np.full(3, np.nan), "infeasible"
    if status not in ("solved", "solved inaccurate"):
        raise RuntimeError(f"OSQP: {status}")
    polished = "polished" if result.info.status_polish == 1 else "not polished"
    return np.asarray(result.x, dtype=np.float64), f"osqp: {status}, {polished}"


def _solve_lp(
    a: FloatArray, b: FloatArray, problem: RobustProblem, objective: str
) -> tuple[FloatArray, str]:
    """The LP objectives by HiGHS: ``sum`` (min 1.T) or ``max_torque`` (min t, |T_k| <= t)."""
    from scipy.optimize import linprog

    bounds = [
        (_finite(lo), _finite(hi)) for lo, hi in zip(problem.lower, problem.upper, strict=True)
    ]
    if objective == Objective.sum:
        cost = np.ones(3)
        a_ub, b_ub = a, b
    elif objective == Objective.max_torque:
        cost = np.array([0.0, 0.0, 0.0, 1.0])
        eye = np.eye(3)
        a_ub = np.vstack(
            [
                np.hstack([a, np.zeros((len(a), 1))]),
                np.hstack([eye, -np.ones((3, 1))]),
                np.hstack([-eye, -np.ones((3, 1))]),
            ]
        )
        b_ub = np.concatenate([b, np.zeros(6)])
        bounds = bounds + [(0.0, None)]
    else:
        raise ValueError(f"unknown objective {objective!r}")
    result = linprog(
        cost,
        A_ub=a_ub,
        b_ub=b_ub,
        bounds=bounds,
        method="highs",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )
    if result.status == 2:
        return np.full(3, np.nan), "infeasible"
    if result.status == 3:
        raise UnboundedProblem(
            f"objective {objective}: unbounded below for this task; bound the springs with "
            "limits.min_spring_torque (or max_spring_torque), or use objective energy"
        )
    if result.status != 0:
        raise RuntimeError(f"HiGHS: {result.message}")
    return np.asarray(result.x[:3], dtype=np.float64), f"highs: {result.message}"


def _finite(value: float) -> float | None:
    return None if not np.isfinite(value) else float(value)


def phase_one(problem: RobustProblem) -> Conflict:
    """The smallest uniform violation ``s`` with ``A T - s <= b`` (bounds relaxed by ``s``).

    At its optimum ``s* > 0`` the constraints with positive dual multipliers form an
    infeasible subsystem: those poses and actuators (and torque limits) conflict.
    """
    from scipy.optimize import linprog

    m = len(problem.b)
    finite_upper = np.isfinite(problem.upper)
    finite_lower = np.isfinite(problem.lower)
    eye = np.eye(3)
    blocks = [np.hstack([problem.a, -np.ones((m, 1))])]
    rhs = [problem.b]
    bound_rows: list[tuple[int, str]] = []
    for k in range(3):
        if finite_upper[k]:
            blocks.append(np.hstack([eye[k : k + 1], -np.ones((1, 1))]))
            rhs.append(problem.upper[k : k + 1])
            bound_rows.append((k, "upper"))
        if finite_lower[k]:
            blocks.append(np.hstack([-eye[k : k + 1], -np.ones((1, 1))]))
            rhs.append(-problem.lower[k : k + 1])
            bound_rows.append((k, "lower"))
    result = linprog(
        np.array([0.0, 0.0, 0.0, 1.0]),
        A_ub=np.vstack(blocks),
        b_ub=np.concatenate(rhs),
        bounds=[(None, None)] * 3 + [(0.0, None)],
        method="highs",
    )
    if result.status != 0:
        raise RuntimeError(f"HiGHS phase 1: {result.message}")
    duals = -np.asarray(result.ineqlin.marginals)  # >= 0 for binding <= rows
    tolerance = 1e-9 * max(1.0, float(np.max(duals, initial=0.0)))
    binding = np.flatnonzero(duals > tolerance)
    rows = binding[binding < m]
    rows = rows[np.argsort(-duals[rows])]
    bounds = [bound_rows[i - m] for i in binding if i >= m]
    return Conflict(shortfall=float(result.x[3]), rows=rows, bounds=bounds)
