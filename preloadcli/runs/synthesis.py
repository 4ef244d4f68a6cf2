"""``preload synthesize``: the best design over continuous, bounded free values of a spec.

The search is scipy's :func:`~scipy.optimize.differential_evolution` (``best1bin``, deferred
updating, no final polish: the objective of a design is piecewise smooth at best), seeded,
over the free keys within their bounds, with a budget of ``generations`` generations of
``population`` designs (the first drawn by Latin hypercube sampling). Each generation's designs
are evaluated by the inner solve (:func:`preloadcli.analysis.designs.evaluate_design`) through
the executors of :mod:`preloadcli.runs.executors`, so that a generation runs on local workers or
a Dask cluster; the search is the same whatever runs it.

The score of a design is its objective (energy [J], largest or summed preload [N m]; the margin
and the stiffness indices negated, as they are maximised) when it passes: solved,
backlash-free, within the limits and, unless ``certify=False``, certified. A design that does not
pass (invalid, unreachable, out of stroke, singular, infeasible, failing its check, a solver
failure, a timeout) scores :data:`PENALTY` instead, above every passing design's score: the
search only ranks failing designs below passing ones and does not prefer one failure to
another.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from preloadcli.analysis.designs import (
    DesignOutcome,
    DesignSettings,
    evaluate_design,
    objective_value,
)
from preloadcli.errors import OptionError, SpecError
from preloadcli.runs.executors import Execution, Executor, Interrupted, TaskFailure
from preloadcli.runs.sweep import default_objective, design_settings, failed_outcome
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.spec.parameters import Key, assign, parse_bounds
from preloadcli.vocabulary import DesignObjective, Method, VerdictScope

__all__ = [
    "OPTIMISER",
    "PENALTY",
    "FreeParameter",
    "Generation",
    "SynthesisResult",
    "synthesize",
]

#: The score of a design that does not pass: above any passing design's objective.
PENALTY = 1e6
#: Relative spread of the population's scores at which the search stops before its budget
#: (scipy's 1e-2 stops on the flat bottom of an energy too soon).
TOLERANCE = 1e-6
#: The search, in words (the report's ``optimiser``).
OPTIMISER = (
    "scipy.optimize.differential_evolution: strategy best1bin, deferred updating, mutation "
    f"(0.5, 1), recombination 0.7, tol {TOLERANCE:g}, no polish; the initial population by Latin "
    "hypercube sampling"
)
#: Default budget: generations after the first, and designs per generation.
DEFAULT_GENERATIONS = 20
DEFAULT_POPULATION = 15


@dataclass(frozen=True)
class FreeParameter:
    """A free key of a synthesis and its bounds.

    Attributes
    ----------
    key : Key
        What is searched.
    low, high : float
        Its bounds, in SI.
    unit : str
        The unit the bounds were written in ("" when bare).
    """

    key: Key
    low: float
    high: float
    unit: str = ""


@dataclass(frozen=True)
class Generation:
    """The search after one generation.

    Attributes
    ----------
    generation : int
        0 for the initial population, then 1, 2, ...
    evaluations : int
        Designs evaluated so far.
    passing : int
        Designs of this generation that pass.
    best_score : float
        The best score so far (the objective of the best passing design, negated for a
        maximised one; :data:`PENALTY` while none passes).
    best_values : tuple of float
        The free values of the best design so far (SI).
    """

    generation: int
    evaluations: int
    passing: int
    best_score: float
    best_values: tuple[float, ...]


@dataclass(frozen=True)
class SynthesisResult:
    """The outcome of a synthesis.

    Attributes
    ----------
    name : str
        The spec's name.
    spec : Spec
        The spec as understood.
    free : tuple of FreeParameter
        The free keys and their bounds.
    objective : DesignObjective
        What was optimised.
    method : Method
        How each design was solved.
    certify : bool
        Whether each design was certified.
    seed, generations, population : int
        The search's seed and budget.
    best_values : tuple of float
        The best design's free values (SI).
    best : DesignOutcome
        The best design, solved and checked.
    best_score : float
        Its score.
    best_spec : Spec or None
        The best design as a spec (the method and the robust objective used written in), so
        that ``solve`` reproduces it; None if it does not validate.
    history : tuple of Generation
        The search after each generation.
    evaluations : int
        Designs evaluated.
    converged : bool
        The search stopped on its tolerance before the budget ran out.
    message : str
        The optimiser's message.
    complete : bool
        False when the search was interrupted (Ctrl-C): the best design found until then.
    """

    name: str
    spec: Spec
    free: tuple[FreeParameter, ...]
    objective: DesignObjective
    method: Method
    certify: bool
    seed: int
    generations: int
    population: int
    best_values: tuple[float, ...]
    best: DesignOutcome
    best_score: float
    best_spec: Spec | None
    history: tuple[Generation, ...]
    evaluations: int
    converged: bool
    message: str
    complete: bool = True

    @property
    def verdict_scope(self) -> VerdictScope:
        """What every design's verdict covers: certified or sampled."""
        return VerdictScope.certified if self.certify else VerdictScope.sampled

    @property
    def optimiser(self) -> str:
        """The search and its settings."""
        return OPTIMISER

    @property
    def penalty(self) -> float:
        """The score of a design that does not pass."""
        return PENALTY


def score(outcome: DesignOutcome, objective: DesignObjective) -> float:
    """A design's score: its objective if it passes (negated when maximised), else PENALTY."""
    value = objective_value(outcome, objective)
    if not outcome.passed or value is None:
        return PENALTY
    return -value if objective.maximised else value


def _evaluate_point(shared: tuple[Any, tuple[Key, ...]], point: tuple[float, ...]) -> Any:
    """One design of a generation (in a worker): the spec with the free keys at ``point``."""
    settings, keys = shared
    return evaluate_design(settings, tuple(zip(keys, point, strict=True)))


@dataclass
class _Search:
    """The state of a search, kept by the map that evaluates each generation."""

    shared: tuple[Any, tuple[Key, ...]]
    objective: DesignObjective
    executor: Executor
    progress: Callable[[int, int], None] | None
    budget: int
    outcomes: dict[tuple[float, ...], DesignOutcome] = field(default_factory=dict)
    history: list[Generation] = field(default_factory=list)
    best: tuple[float, tuple[float, ...]] | None = None
    evaluations: int = 0

    def map(self, function: Any, points: Any) -> list[float]:
        """The optimiser's map over a generation (``function`` is :meth:`single`, which this
        computes for every point through the executor)."""
        return self.evaluate([tuple(float(v) for v in point) for point in points])

    def single(self, point: Any) -> float:
        """The score of one design."""
        return self.evaluate([tuple(float(v) for v in point)])[0]

    def evaluate(self, points: list[tuple[float, ...]]) -> list[float]:
        """Evaluate one generation; record it; return the scores."""

        def arrived(index: int, result: Any) -> None:
            self.evaluations += 1
            if self.progress is not None:
                self.progress(min(self.evaluations, self.budget), self.budget)

        try:
            results = self.executor.map(_evaluate_point, self.shared, points, progress=arrived)
        except Interrupted as interrupted:
            for point, result in zip(points, interrupted.results, strict=True):
                if result is not None:
                    self._record(point, result)
            raise
        scores = [
            self._record(point, result) for point, result in zip(points, results, strict=True)
        ]
        passing = sum(1 for value in scores if value < PENALTY)
        assert self.best is not None
        self.history.append(
            Generation(
                generation=len(self.history),
                evaluations=self.evaluations,
                passing=passing,
                best_score=self.best[0],
                best_values=self.best[1],
            )
        )
        return scores

    def _record(self, point: tuple[float, ...], result: Any) -> float:
        outcome = failed_outcome(result) if isinstance(result, TaskFailure) else result
        self.outcomes[point] = outcome
        value = score(outcome, self.objective)
        if self.best is None or value < self.best[0]:
            self.best = (value, point)
        return value


Free = Mapping[str, str] | Sequence[tuple[str, str] | FreeParameter]
"""Per dotted key, its bounds ``"LO..HI"`` (or free parameters already read)."""


def free_parameters(loaded: LoadedSpec, free: Free) -> tuple[FreeParameter, ...]:
    """The free keys and their bounds ``LO..HI`` (SI), each key once."""
    pairs: list[Any] = list(free.items()) if isinstance(free, Mapping) else list(free)
    if not pairs:
        raise OptionError("free", [], "nothing to search: give at least one key and its bounds")
    parameters: list[FreeParameter] = []
    for pair in pairs:
        if isinstance(pair, FreeParameter):
            parameter = pair
        else:
            key, low, high, unit = parse_bounds(loaded.spec, pair[0], pair[1])
            parameter = FreeParameter(key, low, high, unit)
        if any(known.key.text == parameter.key.text for known in parameters):
            raise SpecError(f"{parameter.key.text}: free twice; give each key once")
        parameters.append(parameter)
    return tuple(parameters)


def _optimiser_rng(seed: int) -> dict[str, Any]:
    """The seed argument of differential_evolution: ``rng`` (scipy >= 1.15) or ``seed``."""
    from scipy.optimize import differential_evolution

    name = "rng" if "rng" in inspect.signature(differential_evolution).parameters else "seed"
    return {name: np.random.default_rng(seed)}


def synthesize(
    loaded: LoadedSpec,
    free: Free,
    *,
    objective: DesignObjective | str | None = None,
    method: Method | str | None = None,
    certify: bool = True,
    seed: int = 0,
    generations: int = DEFAULT_GENERATIONS,
    population: int = DEFAULT_POPULATION,
    execution: Execution | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SynthesisResult:
    """Search the free values for the best design that passes.

    Parameters
    ----------
    loaded : LoadedSpec
        The spec whose values are freed.
    free : mapping or sequence of (key, bounds)
        Per dotted key, its bounds ``"LO..HI"`` (units allowed, ``"40 mm..70 mm"``).
    objective : DesignObjective or str, optional
        What is optimised: energy, max_torque or sum (minimised; the robust method then
        minimises the same), margin or spi1-spi4 (the least over the task, maximised); default
        the spec's objective.
    method : Method or str, optional
        Overrides the spec's method.
    certify : bool
        Certify every design (the default, as ``solve``): a design passes only when
        certified; False: the sampled verdict.
    seed : int
        Seed of the search.
    generations : int
        Generations after the initial population (>= 1).
    population : int
        Designs per generation (>= 5).
    execution : Execution, optional
        Where each generation's designs run.
    progress : callable, optional
        ``progress(done, total)`` as designs finish (total: the budget).

    Returns
    -------
    SynthesisResult
        The best design (a spec that ``solve`` reproduces) and the history.

    Raises
    ------
    SpecError
        An unknown key, bounds that do not fit it, a bad budget, or a stiffness objective
        without ``actuators.stiffness``.
    """
    plan = _plan(
        loaded,
        free,
        objective=objective,
        method=method,
        certify=certify,
        seed=seed,
        generations=generations,
        population=population,
    )
    return _synthesis_result(plan, _evolve(plan, execution, progress))


@dataclass(frozen=True, eq=False)
class _Plan:
    """What a synthesis searches: the spec's free keys, the objective, the method and
    settings each design is solved with, the seed and the budget (checked)."""

    loaded: LoadedSpec
    parameters: tuple[FreeParameter, ...]
    objective: DesignObjective
    method: Method
    certify: bool
    settings: DesignSettings
    seed: int
    generations: int
    population: int

    @property
    def keys(self) -> tuple[Key, ...]:
        """The free keys, in the order of the search's coordinates."""
        return tuple(parameter.key for parameter in self.parameters)

    @property
    def budget(self) -> int:
        """Designs the search evaluates at most: the first population and one per generation."""
        return self.population * (self.generations + 1)


def _plan(
    loaded: LoadedSpec,
    free: Free,
    *,
    objective: DesignObjective | str | None,
    method: Method | str | None,
    certify: bool,
    seed: int,
    generations: int,
    population: int,
) -> _Plan:
    """The search :func:`synthesize` was asked for, its options checked.

    Raises
    ------
    SpecError
        An unknown key, bounds that do not fit it, a bad budget or seed, or a stiffness
        objective without ``actuators.stiffness`` (that is not freed).
    """
    chosen = default_objective(loaded.spec, objective)
    parameters = free_parameters(loaded, free)
    if isinstance(generations, bool) or not isinstance(generations, int) or generations < 1:
        raise OptionError("generations", generations, "must be an integer >= 1")
    if isinstance(population, bool) or not isinstance(population, int) or population < 5:
        raise OptionError("population", population, "must be an integer >= 5")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise OptionError("seed", seed, "must be an integer >= 0")
    stiffness_freed = any(p.key.path[:2] == ("actuators", "stiffness") for p in parameters)
    if chosen.value.startswith("spi") and loaded.spec.actuators.stiffness is None:
        if not stiffness_freed:
            raise SpecError(
                f"objective {chosen}: needs actuators.stiffness (K_P) for the stiffness indices"
            )
    settings, chosen_method = design_settings(
        loaded, method=method, objective=chosen, certify=certify
    )
    return _Plan(
        loaded, parameters, chosen, chosen_method, certify, settings, seed, generations, population
    )


@dataclass(frozen=True, eq=False)
class _Evolution:
    """A finished (or interrupted) search: its state, whether it ran to its end, whether it
    converged, and the optimiser's message."""

    search: _Search
    complete: bool
    converged: bool
    message: str


def _evolve(
    plan: _Plan, execution: Execution | None, progress: Callable[[int, int], None] | None
) -> _Evolution:
    """The differential evolution over the free keys' bounds from a Latin hypercube population,
    each generation's designs evaluated through the executor; an interrupt (Ctrl-C) ends it."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    parameters, population, seed = plan.parameters, plan.population, plan.seed
    low = np.array([p.low for p in parameters])
    high = np.array([p.high for p in parameters])
    sampler = qmc.LatinHypercube(d=len(parameters), **_qmc_rng(seed))
    initial = qmc.scale(sampler.random(population), low, high)

    complete, converged, message = True, False, ""
    executor = Executor(execution)
    search = _Search((plan.settings, plan.keys), plan.objective, executor, progress, plan.budget)
    with executor:
        try:
            found = differential_evolution(
                search.single,
                list(zip(low, high, strict=True)),
                strategy="best1bin",
                maxiter=plan.generations,
                tol=TOLERANCE,
                mutation=(0.5, 1),
                recombination=0.7,
                init=initial,
                polish=False,
                updating="deferred",
                workers=search.map,
                **_optimiser_rng(seed),
            )
            converged = bool(found.success)
            message = str(found.message)
        except Interrupted:
            complete, message = False, "interrupted"
    return _Evolution(search, complete, converged, message)


def _synthesis_result(plan: _Plan, run: _Evolution) -> SynthesisResult:
    """The result of a search: its best design (a search whose every design failed does not
    converge, whatever the optimiser says).

    Raises
    ------
    Interrupted
        The search was interrupted before any design was evaluated.
    """
    search = run.search
    converged, message = run.converged, run.message
    if search.best is None:
        raise Interrupted([])
    best_score, best_values = search.best
    best = search.outcomes[best_values]
    if not best.passed:
        # Every design scored the penalty: the population is flat, and scipy's "terminated
        # successfully" says only that, not that the search found anything.
        converged = False
        message = (
            f"no design evaluated passes (each scored the penalty {PENALTY:g}; the optimiser: "
            f"{message or 'stopped'})"
        )
    loaded = plan.loaded
    return SynthesisResult(
        name=loaded.spec.name,
        spec=loaded.spec,
        free=plan.parameters,
        objective=plan.objective,
        method=plan.method,
        certify=plan.certify,
        seed=plan.seed,
        generations=plan.generations,
        population=plan.population,
        best_values=best_values,
        best=best,
        best_score=best_score,
        best_spec=best_spec(plan.settings, plan.keys, best_values),
        history=tuple(search.history),
        evaluations=search.evaluations,
        converged=converged,
        message=message,
        complete=run.complete,
    )


def _qmc_rng(seed: int) -> dict[str, Any]:
    """The seed argument of scipy.stats.qmc samplers: ``rng`` (scipy >= 1.15) or ``seed``."""
    from scipy.stats import qmc

    name = "rng" if "rng" in inspect.signature(qmc.LatinHypercube).parameters else "seed"
    return {name: np.random.default_rng(seed)}


def best_spec(settings: Any, keys: Sequence[Key], values: Sequence[float]) -> Spec | None:
    """The design as a spec that ``solve`` reproduces: the values set, and the method and
    robust objective the search used written in."""
    from pydantic import ValidationError

    data = assign(settings.data, tuple(zip(keys, values, strict=True)))
    if settings.method is not None:
        data["method"] = settings.method.value
    if settings.objective is not None:
        data["objective"] = settings.objective.value
    try:
        return Spec.model_validate(data)
    except ValidationError:
        return None
