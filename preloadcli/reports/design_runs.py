"""The reports of the runs over many designs, a sweep and a synthesis, from their results.

As :mod:`preloadcli.reports.convert` does for one spec: the report is its result's dump
(:func:`~preloadcli.reports.models.report_of`), each design's row its outcome with the values
of its free keys and its objective; the ranking, the best design and the totals are the
result's (:class:`~preloadcli.runs.sweep.SweepResult`). Here are only the notes, in words.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from preloadcli.reports.models import SweepReport, SynthesisReport, With, report_of
from preloadcli.vocabulary import DesignObjective, Method

if TYPE_CHECKING:
    from preloadcli.runs.sweep import SweepResult
    from preloadcli.runs.synthesis import SynthesisResult

__all__ = ["sweep_report", "synthesis_report"]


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
        With(design.outcome, {"index": design.index, "objective": objective, "values": values})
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
    best = With(
        result.best,
        {
            "values": dict(zip(keys, result.best_values, strict=True)),
            "objective": objective_value(result.best, result.objective),
            "score": result.best_score,
            "spec": result.best_spec,
        },
    )
    history = [
        With(g, {"best_values": dict(zip(keys, g.best_values, strict=True))})
        for g in result.history
    ]
    return report_of(SynthesisReport, result, best=best, history=history, notes=notes)
