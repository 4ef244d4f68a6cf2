"""From analysis results to report models: a report is its result's dump.

:func:`report_of` validates a report model from a result's attributes (see
:mod:`preloadcli.reports.models`: each field reads the attribute of its name, or the one its
alias names), adding the fields every report starts with (``schema_version``, ``version``,
``command``). The functions below are that call for each command; they add only what a result
cannot know: the notes and limits of a JSON report, the keys of a sweep's or a synthesis'
values. Nothing here computes: derived values are the results' properties, the verdict is
:func:`preloadcli.analysis.judge`'s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypeVar, get_args

from preloadcli import __version__
from preloadcli.analysis import CheckResult, SolveResult, robot_of
from preloadcli.reports.models import (
    REPORT_SCHEMA_VERSION,
    BatchReport,
    CheckReport,
    InfeasibleSolveReport,
    ReportModel,
    SolveReport,
    StaticsReport,
    StiffnessReport,
    SweepReport,
    SynthesisReport,
)
from preloadcli.spec import Spec
from preloadcli.vocabulary import DesignObjective, Method

if TYPE_CHECKING:
    from preloadcli.analysis.studies import StaticsResult, StiffnessResult
    from preloadcli.runs.batch import BatchResult
    from preloadcli.runs.sweep import SweepResult
    from preloadcli.runs.synthesis import SynthesisResult

__all__ = [
    "MARGIN_MAP_JSON_LIMIT",
    "batch_report",
    "check_report",
    "infeasible_report",
    "report_of",
    "solve_report",
    "statics_report",
    "stiffness_report",
    "sweep_report",
    "synthesis_report",
]

#: Largest workspace grid whose margin map goes into a JSON report (beyond it: --map CSV).
MARGIN_MAP_JSON_LIMIT = 1_000_000

Model = TypeVar("Model", bound=ReportModel)


class _With:
    """An object's attributes, some of them added or replaced."""

    def __init__(self, base: object, extra: dict[str, Any]) -> None:
        self._base = base
        self._extra = extra

    def __getattr__(self, name: str) -> Any:
        extra = self.__dict__["_extra"]
        return extra[name] if name in extra else getattr(self.__dict__["_base"], name)


def report_of(model: type[Model], result: object, **fields: Any) -> Model:
    """The report ``model`` of ``result``: its attributes, the report's format, version and
    command (where the model has them) and ``fields`` (which replace attributes)."""
    command = model.model_fields.get("command")
    stamp = {"schema_version": REPORT_SCHEMA_VERSION, "version": __version__}
    if command is not None:
        stamp["command"] = get_args(command.annotation)[0]
    return model.model_validate(_With(result, {**stamp, **fields}))


def solve_report(result: SolveResult) -> SolveReport:
    """The ``solve`` report of a solved design."""
    return report_of(SolveReport, result)


def infeasible_report(spec: Spec, message: str) -> InfeasibleSolveReport:
    """The ``solve`` report when no preload meets the constraints (exit 1)."""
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
            "a JSON report; write it as CSV with --map FILE"
        )
    grid = None if result.boundary is None or large else result.grid_margins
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


def _method_notes(method: Method, certify: bool, objective: DesignObjective) -> list[str]:
    scope = (
        "certified over the continuous task and the spec's tolerances"
        if certify
        else "not certified, its verdict holds at the sampled poses (--certify certifies each "
        "design)"
    )
    notes = [
        f"Each design is the spec with its values, solved by the {method} method: {scope}. Its "
        "check is the solve's evaluation of the design at every pose of the task, as check "
        "computes it."
    ]
    if method is Method.robust and not objective.maximised:
        notes.append(f"The robust method minimises {objective} for each design.")
    return notes


def sweep_report(result: SweepResult) -> SweepReport:
    """The report of a sweep: its rows in factorial order, their ranking and totals."""
    keys = [parameter.key.text for parameter in result.parameters]
    rows = [
        _With(design.outcome, {"index": design.index, "objective": objective, "values": values})
        for design, objective, values in zip(
            result.designs,
            result.objectives,
            (dict(zip(keys, design.values, strict=True)) for design in result.designs),
            strict=True,
        )
    ]
    notes = _method_notes(result.method, result.certify, result.objective)
    if not result.complete:
        notes.append(
            f"Interrupted: {len(rows)} of {result.total} designs had finished; the others are "
            "not listed."
        )
    return report_of(SweepReport, result, rows=rows, notes=notes)


def synthesis_report(result: SynthesisResult) -> SynthesisReport:
    """The report of a synthesis: the best design (as a spec too) and the history."""
    from preloadcli.analysis.designs import objective_value

    keys = [parameter.key.text for parameter in result.free]
    notes = _method_notes(result.method, result.certify, result.objective)
    notes.append(
        f"A design that does not pass scores {result.penalty:g}, above every passing design, "
        "whatever made it fail (invalid, unreachable, singular, infeasible, failing its check, "
        "a solver failure or a timeout)."
    )
    if result.best_spec is not None:
        again = "" if result.certify else " --no-certify"
        notes.append(f"best.spec is the best design as a spec; preload solve{again} reproduces it.")
    if not result.best.passed:
        notes.append("No design that passes was found within the bounds and the budget.")
    if not result.complete:
        notes.append(f"Interrupted after {result.evaluations} designs: the best found until then.")
    best = _With(
        result.best,
        {
            "values": dict(zip(keys, result.best_values, strict=True)),
            "objective": objective_value(result.best, result.objective),
            "score": result.best_score,
            "spec": result.best_spec,
        },
    )
    history = [
        _With(g, {"best_values": dict(zip(keys, g.best_values, strict=True))})
        for g in result.history
    ]
    return report_of(SynthesisReport, result, best=best, history=history, notes=notes)
