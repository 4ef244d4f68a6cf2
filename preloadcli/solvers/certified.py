"""The solver of the certified design's rows (:func:`preloadcli.core.certifier.certified_design`).

Each round of the certified design is a small convex program in the three preloads: rows
``a T <= b`` that hold over whole boxes, and a trust region ``lower <= T <= upper``. It is the
robust method's program (:mod:`preloadcli.solvers.robust`), so it is solved the same way; should
OSQP fail on it (a trust region can make the energy QP badly scaled), HiGHS finds a feasible
point and SLSQP polishes the objective from there, and the result is kept only if it meets every
row.
"""

from __future__ import annotations

import numpy as np

from preloadcli.core.certifier import InfeasibleRows, RowSolver
from preloadcli.core.robot import FloatArray
from preloadcli.solvers.robust import (
    FEASIBILITY,
    InfeasibleProblem,
    RobustProblem,
    objective_value,
    phase_one,
    solve_problem,
)


def row_solver(objective: str, stiffness: FloatArray) -> RowSolver:
    """``solve(a, b, lower, upper) -> T`` minimising ``objective`` (energy, max_torque, sum).

    Raises
    ------
    InfeasibleRows
        No preload meets the rows within the bounds.
    RuntimeError
        Every solver failed.
    """
    k = np.asarray(stiffness, dtype=np.float64)

    # The energy sum T_k^2 / (2 K_k) is solved in y = T / sqrt(K), where it is sum y_k^2 / 2:
    # springs whose rates differ by orders of magnitude would otherwise give OSQP a badly
    # scaled problem. The LPs are solved as they are (HiGHS scales them itself).
    scale = np.sqrt(k) if objective == "energy" else np.ones(3)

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
            except RuntimeError as error:
                return scale * _fallback(problem, objective, error)
        except InfeasibleProblem:
            raise InfeasibleRows() from None

    return solve


def _fallback(problem: RobustProblem, objective: str, error: Exception) -> FloatArray:
    """HiGHS for a feasible point, then SLSQP on the objective; kept only if feasible."""
    from scipy.optimize import linprog, minimize

    bounds = list(zip(problem.lower, problem.upper, strict=True))
    inner = problem.b - 10 * FEASIBILITY * (1.0 + np.abs(problem.b))  # strictly inside
    start = linprog(np.zeros(3), A_ub=problem.a, b_ub=inner, bounds=bounds, method="highs")
    if start.status == 2:
        raise InfeasibleProblem(phase_one(problem))
    if start.status != 0:
        raise RuntimeError(f"{error}; HiGHS: {start.message}") from None
    result = minimize(
        lambda t: objective_value(t, objective, problem.stiffness),
        start.x,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "ineq", "fun": lambda t: inner - problem.a @ t}],
        options={"ftol": 1e-15, "maxiter": 500},
    )
    for candidate in (result.x, start.x):
        if np.max(problem.a @ candidate - problem.b) <= FEASIBILITY and np.all(
            (candidate >= problem.lower - FEASIBILITY) & (candidate <= problem.upper + FEASIBILITY)
        ):
            return np.asarray(candidate, dtype=np.float64)
    raise RuntimeError(f"{error}; the fallback found no feasible point") from None
