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

from preloadcli.core.certifier import RowSolver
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
    InfeasibleProblem
        No preload meets the rows within the bounds (with its phase-1 certificate).
    RuntimeError
        Every solver failed.
    """
    k = np.asarray(stiffness, dtype=np.float64)

    def solve(a: FloatArray, b: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
        problem = RobustProblem(
            a=a,
            b=b,
            pose_index=np.arange(len(b)),
            actuator=np.zeros(len(b), dtype=np.int64),
            lower=np.asarray(lower, dtype=np.float64),
            upper=np.asarray(upper, dtype=np.float64),
            stiffness=k,
        )
        try:
            return solve_problem(problem, objective).preloads
        except RuntimeError as error:
            return _fallback(problem, objective, error)

    return solve


def _fallback(problem: RobustProblem, objective: str, error: Exception) -> FloatArray:
    """HiGHS for a feasible point, then SLSQP on the objective; kept only if feasible."""
    from scipy.optimize import linprog, minimize

    bounds = list(zip(problem.lower, problem.upper, strict=True))
    start = linprog(np.zeros(3), A_ub=problem.a, b_ub=problem.b, bounds=bounds, method="highs")
    if start.status == 2:
        raise InfeasibleProblem(phase_one(problem))
    if start.status != 0:
        raise RuntimeError(f"{error}; HiGHS: {start.message}") from None
    result = minimize(
        lambda t: objective_value(t, objective, problem.stiffness),
        start.x,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "ineq", "fun": lambda t: problem.b - problem.a @ t}],
        options={"ftol": 1e-15, "maxiter": 500},
    )
    for candidate in (result.x, start.x):
        if np.max(problem.a @ candidate - problem.b) <= FEASIBILITY and np.all(
            (candidate >= problem.lower - FEASIBILITY) & (candidate <= problem.upper + FEASIBILITY)
        ):
            return np.asarray(candidate, dtype=np.float64)
    raise RuntimeError(f"{error}; the fallback found no feasible point") from None
