"""From analysis results to report models: a report is its result's dump.

:func:`~preloadcli.reports.models.report_of` validates a report model from a result's
attributes (each field reads the attribute of its name, or the one its alias names), adding
the fields every report starts with (``schema_version``, ``version``, ``command``). The
functions below are that call for each command (those of a sweep and a synthesis, in
:mod:`preloadcli.reports.design_runs`, and check's side-output tables, in
:mod:`preloadcli.reports.side_outputs`, are imported here too); they add only what a result
cannot know, the notes and limits of a JSON report. Nothing here computes: derived values are the
results' properties, the verdict is :func:`preloadcli.analysis.judge`'s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from preloadcli.analysis import CheckResult, SolveResult, robot_of
from preloadcli.analysis.verification import PER_POSE_LIMIT
from preloadcli.reports.design_runs import sweep_report, synthesis_report
from preloadcli.reports.models import (
    BatchReport,
    CheckReport,
    InfeasibleSolveReport,
    SolveReport,
    StaticsReport,
    StiffnessReport,
    report_of,
)
from preloadcli.reports.side_outputs import margin_map_table, path_forces_table
from preloadcli.spec import Spec

if TYPE_CHECKING:
    from preloadcli.analysis.studies import StaticsResult, StiffnessResult
    from preloadcli.runs.batch import BatchResult

__all__ = [
    "MARGIN_MAP_JSON_LIMIT",
    "batch_report",
    "check_report",
    "infeasible_report",
    "margin_map_table",
    "path_forces_table",
    "solve_report",
    "statics_report",
    "stiffness_report",
    "sweep_report",
    "synthesis_report",
]

#: Largest workspace grid whose margin map goes into a JSON report (beyond it: --map CSV); a
#: check keeps the per-pose forces of as many poses (``analysis.verification.PER_POSE_LIMIT``).
MARGIN_MAP_JSON_LIMIT = PER_POSE_LIMIT


def solve_report(result: SolveResult) -> SolveReport:
    """The ``solve`` report of a solved design."""
    return report_of(SolveReport, result)


def infeasible_report(spec: Spec, message: str) -> InfeasibleSolveReport:
    """The ``solve`` report when no design was found (exit 1; ``message`` says why)."""
    architecture = robot_of(spec).architecture
    return report_of(
        InfeasibleSolveReport,
        spec,
        architecture=architecture.name,
        effort_unit=architecture.effort_unit,
        feasible=False,
        passed=False,
        backlash_free=False,
        message=message,
        spec=spec,
    )


def check_report(result: CheckResult) -> CheckReport:
    """The ``check`` report of a design verified over its task."""
    notes = []
    large = result.boundary is not None and result.grid_size > MARGIN_MAP_JSON_LIMIT
    if large:
        notes.append(
            f"margin_map: {result.grid_size} grid poses exceed {MARGIN_MAP_JSON_LIMIT} for "
            "a JSON report (the CSV that --map FILE writes holds every pose)"
        )
    kept = result.evaluation.forces is not None
    if result.boundary is not None and not large and not kept:
        notes.append(
            "margin_map: the check kept no per-pose forces (check(..., per_pose=False); "
            "the CSV that --map FILE writes holds every pose)"
        )
    grid = None if result.boundary is None or large or not kept else result.grid_margins
    return report_of(CheckReport, result, margin_map=grid, notes=notes + list(result.notes))


def statics_report(result: StaticsResult) -> StaticsReport:
    """The ``statics`` report: the per-pose arrays and their summary."""
    return report_of(StaticsReport, result)


def stiffness_report(result: StiffnessResult) -> StiffnessReport:
    """The ``stiffness`` report: the per-pose stiffness matrices, SPI 1-4 and their summary."""
    return report_of(StiffnessReport, result)


def batch_report(result: BatchResult) -> BatchReport:
    """The JSON summary of a batch: one entry per spec, sorted by path, and the totals.

    The run metadata (wall times) is kept apart in ``run``, so that the rest of the report is
    the same for the same specs whatever the machine or the number of worker processes.
    """
    return report_of(BatchReport, result)
