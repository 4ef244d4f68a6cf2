"""``preload sweep``: the full factorial of some values of a spec, each design solved and checked.

The keys and their values come from ``--vary`` (or the API's ``vary``), else from the spec's
``sweep`` section (:mod:`preloadcli.spec.parameters` reads them); the designs are every
combination, the last key varying fastest, and each is solved and checked by
:func:`preloadcli.analysis.designs.evaluate_design` through the executors of
:mod:`preloadcli.runs.executors` (this process, local workers or a Dask cluster). The result
lists the designs in that factorial order, whatever ran them; a report sorts them by the
objective.

This module renders nothing: :func:`preloadcli.reports.design_runs.sweep_report` turns a
:class:`SweepResult` into the report model, :mod:`preloadcli.reports.sweep` renders it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from preloadcli.analysis.designs import (
    DesignOutcome,
    DesignSettings,
    evaluate_design,
    objective_value,
    solver_objective,
)
from preloadcli.errors import OptionError, SpecError
from preloadcli.runs.executors import Execution, Interrupted, TaskFailure, run_tasks
from preloadcli.spec import LoadedSpec, Spec, spec_to_si_dict
from preloadcli.spec.parameters import Key, Values, parse_values
from preloadcli.vocabulary import DesignFailure, DesignObjective, Method, VerdictScope

__all__ = [
    "MAX_DESIGNS",
    "SweepDesign",
    "SweepResult",
    "design_settings",
    "failed_outcome",
    "run_sweep",
]

#: Most designs of one sweep.
MAX_DESIGNS = 1_000_000


@dataclass(frozen=True)
class SweepDesign:
    """One design of a sweep.

    Attributes
    ----------
    index : int
        Its place in the factorial order (0-based, the last key fastest).
    values : tuple
        Its value of each key, in the order of the sweep's parameters (SI).
    outcome : DesignOutcome
        What became of it.
    """

    index: int
    values: tuple[Any, ...]
    outcome: DesignOutcome


@dataclass(frozen=True)
class SweepResult:
    """The designs of a sweep.

    Attributes
    ----------
    name : str
        The spec's name.
    spec : Spec
        The spec as understood (the designs are it with the values set).
    parameters : tuple of Values
        The varied keys and their values, in factorial order (the last fastest).
    objective : DesignObjective
        What ranks the designs.
    method : Method
        How each design was solved.
    certify : bool
        Whether each design was certified (else: the sampled optimum).
    designs : tuple of SweepDesign
        In factorial order; only the finished ones when the sweep was interrupted.
    total : int
        Designs in the factorial.
    complete : bool
        False when the sweep was interrupted (Ctrl-C) before every design finished.
    """

    name: str
    spec: Spec
    parameters: tuple[Values, ...]
    objective: DesignObjective
    method: Method
    certify: bool
    designs: tuple[SweepDesign, ...]
    total: int
    complete: bool = True

    @property
    def verdict_scope(self) -> VerdictScope:
        """What every design's verdict covers: certified or sampled."""
        return VerdictScope.certified if self.certify else VerdictScope.sampled

    @property
    def objectives(self) -> tuple[float | None, ...]:
        """Each design's value of the objective (None without one), in factorial order."""
        return tuple(objective_value(d.outcome, self.objective) for d in self.designs)

    @property
    def ranking(self) -> list[int]:
        """The designs' indices, best first: those that pass by their objective, then the
        others, in factorial order."""
        sign = -1.0 if self.objective.maximised else 1.0

        def key(item: tuple[SweepDesign, float | None]) -> tuple[int, float, int]:
            design, value = item
            if design.outcome.passed and value is not None:
                return (0, sign * value, design.index)
            return (1, 0.0, design.index)

        ranked = sorted(zip(self.designs, self.objectives, strict=True), key=key)
        return [design.index for design, _ in ranked]

    @property
    def best(self) -> int | None:
        """The index of the best design that passes (with a value of the objective); None
        when none does."""
        ranking = self.ranking
        if not ranking:
            return None
        by_index = dict(zip((d.index for d in self.designs), self.objectives, strict=True))
        first = next(d for d in self.designs if d.index == ranking[0])
        return ranking[0] if first.outcome.passed and by_index[ranking[0]] is not None else None

    @property
    def totals(self) -> SweepTotals:
        """How many designs had each outcome."""
        failures: dict[str, int] = {}
        for design in self.designs:
            failure = design.outcome.failure
            if failure is not None:
                failures[failure.value] = failures.get(failure.value, 0) + 1
        passed = sum(1 for design in self.designs if design.outcome.passed)
        return SweepTotals(
            designs=self.total,
            finished=len(self.designs),
            passed=passed,
            failed=len(self.designs) - passed,
            failures=dict(sorted(failures.items())),
        )


@dataclass(frozen=True)
class SweepTotals:
    """How many designs of a sweep had each outcome (``failures``: per failure reason)."""

    designs: int
    finished: int
    passed: int
    failed: int
    failures: dict[str, int]


def design_settings(
    loaded: LoadedSpec,
    *,
    method: Method | str | None,
    objective: DesignObjective,
    certify: bool,
) -> tuple[DesignSettings, Method]:
    """How the designs of a sweep or a synthesis are solved, and the method that is used."""
    chosen = loaded.spec.method if method is None else Method.parse(method, "method")
    settings = DesignSettings(
        data=spec_to_si_dict(loaded.spec),
        base_dir=str(loaded.base_dir),
        source=str(loaded.path),
        method=chosen,
        objective=solver_objective(objective) if chosen is Method.robust else None,
        certify=certify,
    )
    return settings, chosen


def failed_outcome(failure: TaskFailure) -> DesignOutcome:
    """The outcome of a design whose task gave no result (timed out, lost, raised)."""
    kind = DesignFailure.timeout if failure.kind == "timeout" else DesignFailure.error
    prefix = "" if failure.kind == "timeout" else "internal error: "
    attempts = f" (after {failure.attempts} attempts)" if failure.attempts > 1 else ""
    return DesignOutcome(passed=False, failure=kind, message=f"{prefix}{failure.message}{attempts}")


def default_objective(spec: Spec, objective: DesignObjective | str | None) -> DesignObjective:
    """The ranking objective: the given one, else the sweep section's, else the spec's."""
    if objective is not None:
        return DesignObjective.parse(objective, "objective")
    if spec.sweep is not None and spec.sweep.objective is not None:
        return spec.sweep.objective
    return DesignObjective(spec.objective.value)


Vary = Mapping[str, Any] | Sequence[tuple[str, Any] | Values]
"""Per dotted key, its values (texts, lists, or values already read)."""


def sweep_parameters(loaded: LoadedSpec, vary: Vary | None) -> tuple[Values, ...]:
    """The varied keys and their values: ``vary``, else the spec's ``sweep`` section."""
    if vary is None:
        if loaded.spec.sweep is None:
            raise OptionError(
                "vary", None, "nothing to vary: give the keys and values, or a sweep section"
            )
        pairs: list[Any] = list(loaded.spec.sweep.vary.items())
    else:
        pairs = list(vary.items()) if isinstance(vary, Mapping) else list(vary)
    if not pairs:
        raise OptionError("vary", [], "nothing to vary: give at least one key and its values")
    parameters = tuple(
        pair if isinstance(pair, Values) else parse_values(loaded.spec, pair[0], pair[1])
        for pair in pairs
    )
    seen: dict[str, Key] = {}
    for parameter in parameters:
        if parameter.key.text in seen:
            raise SpecError(f"{parameter.key.text}: varied twice; give each key once")
        seen[parameter.key.text] = parameter.key
    return parameters


def run_sweep(
    loaded: LoadedSpec,
    vary: Vary | None = None,
    *,
    objective: DesignObjective | str | None = None,
    method: Method | str | None = None,
    certify: bool = True,
    execution: Execution | None = None,
    progress: Callable[[int, DesignOutcome], None] | None = None,
) -> SweepResult:
    """Solve and check every design of the factorial.

    Parameters
    ----------
    loaded : LoadedSpec
        The spec the designs vary.
    vary : mapping or sequence of (key, values), optional
        Per dotted key, its values: ``"START..STOP:N"``, ``"v1,v2,v3"``, one value or a list
        (:func:`~preloadcli.spec.parameters.parse_values`); default the spec's ``sweep.vary``.
        The designs are every combination, the last key varying fastest.
    objective : DesignObjective or str, optional
        What ranks the designs; default ``sweep.objective``, else the spec's objective. An
        energy, max_torque or sum objective is also what the robust method minimises.
    method : Method or str, optional
        Overrides the spec's method.
    certify : bool
        Certify every design (the default, as ``solve``); False: the sampled optimum,
        verdicts at the sampled poses (and manufactured robots of a spec with tolerances).
    execution : Execution, optional
        Where the designs run (default: local worker processes, one per core).
    progress : callable, optional
        ``progress(index, outcome)`` as each design finishes.

    Returns
    -------
    SweepResult
        In factorial order. Interrupted (Ctrl-C): the finished designs, ``complete=False``.

    Raises
    ------
    SpecError
        An unknown key, a value that does not fit its key, a key given twice, nothing to vary,
        or more than :data:`MAX_DESIGNS` designs. A design that is invalid, unreachable or
        infeasible is not raised: it is a row.
    """
    chosen_objective = default_objective(loaded.spec, objective)
    parameters = sweep_parameters(loaded, vary)
    total = math.prod(len(parameter.values) for parameter in parameters)
    if total > MAX_DESIGNS:
        raise SpecError(
            f"the sweep has {total} designs, more than {MAX_DESIGNS}; vary fewer values"
        )
    settings, chosen_method = design_settings(
        loaded, method=method, objective=chosen_objective, certify=certify
    )
    combinations = list(itertools.product(*(parameter.values for parameter in parameters)))
    items = [
        tuple(
            (parameter.key, value) for parameter, value in zip(parameters, combination, strict=True)
        )
        for combination in combinations
    ]
    results, complete = _run_designs(settings, items, execution, progress)
    return SweepResult(
        name=loaded.spec.name,
        spec=loaded.spec,
        parameters=parameters,
        objective=chosen_objective,
        method=chosen_method,
        certify=certify,
        designs=_sweep_designs(results, combinations),
        total=total,
        complete=complete,
    )


def _run_designs(
    settings: DesignSettings,
    items: Sequence[tuple[tuple[Key, Any], ...]],
    execution: Execution | None,
    progress: Callable[[int, DesignOutcome], None] | None,
) -> tuple[list[Any], bool]:
    """Every design's solve and check through the executors, and whether all of them ran.

    Returns the results in the order of ``items`` (an outcome or a :class:`TaskFailure`; None
    for a design not run before an interrupt) and False after an interrupt (Ctrl-C).
    ``progress(index, outcome)`` as each design finishes, a failed task as its outcome.
    """

    def arrived(index: int, result: DesignOutcome | TaskFailure) -> None:
        if progress is not None:
            progress(index, failed_outcome(result) if isinstance(result, TaskFailure) else result)

    try:
        results: list[Any] = run_tasks(
            evaluate_design, settings, items, execution, progress=arrived
        )
    except Interrupted as interrupted:
        return interrupted.results, False
    return results, True


def _sweep_designs(
    results: Sequence[DesignOutcome | TaskFailure | None], combinations: Sequence[tuple[Any, ...]]
) -> tuple[SweepDesign, ...]:
    """The designs that ran, in factorial order, each with its values (a failed task as its
    outcome)."""
    return tuple(
        SweepDesign(
            index=index,
            values=combinations[index],
            outcome=failed_outcome(result) if isinstance(result, TaskFailure) else result,
        )
        for index, result in enumerate(results)
        if result is not None
    )
