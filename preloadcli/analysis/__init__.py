"""From a spec to results: poses, the model along them, the preload design and its margins.

An internal layer below the public API, :mod:`preloadcli.api` (``import preloadcli``), whose
functions return the typed reports of :mod:`preloadcli.reports.models`; each report is
validated from one of the results here (their attributes and properties carry the report's
field names), which keep the per-pose numpy arrays. Scripts use the API: these names may change
between versions.

Everything here is in SI units; the spec layer has already converted the user's units.
Errors: :class:`~preloadcli.errors.SpecError` (and its :class:`~preloadcli.errors.TaskError`) for
bad input, naming the field or the task pose.

The package: :mod:`~preloadcli.analysis.model` (poses, Jacobians, validation),
:mod:`~preloadcli.analysis.evaluation` (margins of a mounted design),
:mod:`~preloadcli.analysis.design` and :mod:`~preloadcli.analysis.verification` (the commands),
:mod:`~preloadcli.analysis.verdict` (pass or fail, the one rule) and
:mod:`~preloadcli.analysis.drawing` (the robot at a pose, for figures).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from preloadcli.analysis.design import solve
    from preloadcli.analysis.evaluation import (
        CaseResult,
        Evaluation,
        LimitsCheck,
        check_limits,
        evaluate_design,
        evaluate_design_fast,
    )
    from preloadcli.analysis.model import (
        FORCE_TOLERANCE,
        POSE_COST,
        PoseModel,
        build_model,
        describe_pose,
        home_spring_angles,
        pose_budget,
        robot_of,
        strokes_of,
        task_poses_of,
        wrench_set_of,
    )
    from preloadcli.analysis.paper_design import solve_paper
    from preloadcli.analysis.robust_design import solve_robust
    from preloadcli.analysis.solve_results import (
        ActiveConstraint,
        Requirement,
        RobustDetails,
        SolveResult,
    )
    from preloadcli.analysis.verdict import DesignVerdict, judge
    from preloadcli.analysis.verification import (
        BoundaryComparison,
        CheckResult,
        DesignPreloads,
        MonteCarloResult,
        check,
        monte_carlo_check,
        preloads_from_report,
        preloads_from_spec,
        preloads_from_text,
        sample_wrench_surface,
    )
    from preloadcli.solvers.robust import energy

__all__ = [
    "ActiveConstraint",
    "BoundaryComparison",
    "CaseResult",
    "CheckResult",
    "DesignPreloads",
    "DesignVerdict",
    "Evaluation",
    "FORCE_TOLERANCE",
    "LimitsCheck",
    "MonteCarloResult",
    "POSE_COST",
    "PoseModel",
    "Requirement",
    "RobustDetails",
    "SolveResult",
    "build_model",
    "check",
    "check_limits",
    "describe_pose",
    "energy",
    "evaluate_design",
    "evaluate_design_fast",
    "home_spring_angles",
    "judge",
    "monte_carlo_check",
    "pose_budget",
    "robot_of",
    "strokes_of",
    "preloads_from_report",
    "preloads_from_spec",
    "preloads_from_text",
    "sample_wrench_surface",
    "solve",
    "solve_paper",
    "solve_robust",
    "task_poses_of",
    "wrench_set_of",
]

#: The module of each name of :data:`__all__`: imported when first asked for, so that a
#: command imports only the analysis it runs (``check --no-certify`` not the certifier).
_LAZY = {
    "solve": "preloadcli.analysis.design",
    "CaseResult": "preloadcli.analysis.evaluation",
    "Evaluation": "preloadcli.analysis.evaluation",
    "LimitsCheck": "preloadcli.analysis.evaluation",
    "check_limits": "preloadcli.analysis.evaluation",
    "evaluate_design": "preloadcli.analysis.evaluation",
    "evaluate_design_fast": "preloadcli.analysis.evaluation",
    "FORCE_TOLERANCE": "preloadcli.analysis.model",
    "POSE_COST": "preloadcli.analysis.model",
    "PoseModel": "preloadcli.analysis.model",
    "build_model": "preloadcli.analysis.model",
    "describe_pose": "preloadcli.analysis.model",
    "home_spring_angles": "preloadcli.analysis.model",
    "pose_budget": "preloadcli.analysis.model",
    "robot_of": "preloadcli.analysis.model",
    "strokes_of": "preloadcli.analysis.model",
    "task_poses_of": "preloadcli.analysis.model",
    "wrench_set_of": "preloadcli.analysis.model",
    "solve_paper": "preloadcli.analysis.paper_design",
    "solve_robust": "preloadcli.analysis.robust_design",
    "ActiveConstraint": "preloadcli.analysis.solve_results",
    "Requirement": "preloadcli.analysis.solve_results",
    "RobustDetails": "preloadcli.analysis.solve_results",
    "SolveResult": "preloadcli.analysis.solve_results",
    "DesignVerdict": "preloadcli.analysis.verdict",
    "judge": "preloadcli.analysis.verdict",
    "BoundaryComparison": "preloadcli.analysis.verification",
    "CheckResult": "preloadcli.analysis.verification",
    "DesignPreloads": "preloadcli.analysis.verification",
    "MonteCarloResult": "preloadcli.analysis.verification",
    "check": "preloadcli.analysis.verification",
    "monte_carlo_check": "preloadcli.analysis.verification",
    "preloads_from_report": "preloadcli.analysis.verification",
    "preloads_from_spec": "preloadcli.analysis.verification",
    "preloads_from_text": "preloadcli.analysis.verification",
    "sample_wrench_surface": "preloadcli.analysis.verification",
    "energy": "preloadcli.solvers.robust",
}


def __getattr__(name: str) -> Any:
    """A name of :data:`__all__`, imported from its module when first asked for."""
    if name not in _LAZY:
        raise AttributeError(f"module 'preloadcli.analysis' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names (:data:`__all__`)."""
    return sorted(__all__)
