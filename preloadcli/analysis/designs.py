"""One design of a sweep or a synthesis: the spec with some values set, solved and checked.

:func:`evaluate_design` puts the values into the spec (:func:`preloadcli.spec.parameters.assign`),
validates it, solves it with the spec's method (:func:`preloadcli.analysis.solve`, sampled unless
certification is asked for), and keeps what a table of designs shows: the preloads, assembly
angles, energy, the largest spring torque and travel over the task, the least margin, the
least stiffness performance indices over the task (when ``actuators.stiffness`` is given) and
the verdict of :func:`~preloadcli.analysis.judge`. The check is the solve's own evaluation of
the solved (printed) design at every pose of the task, exactly what ``check`` computes for it.

A design that cannot be solved is an outcome too, with the reason
(:class:`~preloadcli.vocabulary.DesignFailure`): invalid (the spec with these values does not
validate), unreachable, out of stroke or singular (a task pose the robot cannot serve),
infeasible (no design was found), or a solver failure. Anything else (a bug) is
raised, for the executor to retry and record.

Everything here is SI and plain Python numbers, so that an outcome pickles small and compares
exactly across processes and machines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from preloadcli.errors import InfeasibleError, SolverError, SpecError, TaskError
from preloadcli.spec import LoadedSpec, Spec
from preloadcli.spec.parameters import Key, assign
from preloadcli.vocabulary import DesignFailure, DesignObjective, Method, Objective

__all__ = [
    "DesignOutcome",
    "DesignSettings",
    "evaluate_design",
    "objective_value",
    "solver_objective",
]


@dataclass(frozen=True)
class DesignSettings:
    """What every design of a run shares.

    Attributes
    ----------
    data : dict
        The spec as understood, in SI (:func:`~preloadcli.spec.spec_to_si_dict`).
    base_dir : str
        The folder its relative file names (``task.path.csv``) refer to.
    source : str
        How messages name the spec.
    method : Method or None
        Overrides the spec's method.
    objective : Objective or None
        Overrides the spec's objective (robust method).
    certify : bool
        Certify each design (the default, as ``solve``); False: the sampled optimum.
    """

    data: Mapping[str, Any]
    base_dir: str
    source: str
    method: Method | None = None
    objective: Objective | None = None
    certify: bool = True


@dataclass(frozen=True)
class DesignOutcome:
    """What became of one design.

    Attributes
    ----------
    passed : bool
        The verdict of ``solve`` for the design (exit 0): backlash-free and within the limits
        (certified, where asked for).
    failure : DesignFailure or None
        Why it does not pass; None when it does.
    message : str
        The verdict's summary, or why the design failed (one line).
    preloads, assembly_angles, home_pose : tuple of float or None
        The solved design [N m], [rad], [m, m, rad]; None without one.
    energy : float or None
        Elastic energy of the springs at the home pose [J].
    max_preload : float or None
        The largest preload magnitude [N m].
    preload_sum : float or None
        The sum of the preloads [N m].
    max_spring_torque : float or None
        The largest spring torque magnitude anywhere on the task [N m].
    max_spring_travel : float or None
        The largest travel of a spring's angle over the task [rad].
    min_margin : float or None
        The least actuator effort over the task, under the worst admissible wrench and every
        case, plus epsilon [N, or N m for revolute actuators].
    spi_min : tuple of float or None
        The least SPI 1-4 over the task (``actuators.stiffness`` given); None otherwise.
    certified : bool or None
        The certificate's outcome where one was asked for.
    effort_unit : str or None
        The unit of ``min_margin``.
    notes : tuple of str
        What the reader should know (a stiffness study that could not be done).
    """

    passed: bool
    failure: DesignFailure | None
    message: str
    preloads: tuple[float, ...] | None = None
    assembly_angles: tuple[float, ...] | None = None
    home_pose: tuple[float, ...] | None = None
    energy: float | None = None
    max_preload: float | None = None
    preload_sum: float | None = None
    max_spring_torque: float | None = None
    max_spring_travel: float | None = None
    min_margin: float | None = None
    spi_min: tuple[float, float, float, float] | None = None
    certified: bool | None = None
    effort_unit: str | None = None
    notes: tuple[str, ...] = field(default=())

    @property
    def assembly_angles_deg(self) -> tuple[float, ...] | None:
        """:attr:`assembly_angles` in degrees."""
        if self.assembly_angles is None:
            return None
        return tuple(math.degrees(angle) for angle in self.assembly_angles)

    @property
    def max_spring_travel_deg(self) -> float | None:
        """:attr:`max_spring_travel` in degrees."""
        return None if self.max_spring_travel is None else math.degrees(self.max_spring_travel)


def solver_objective(objective: DesignObjective | None) -> Objective | None:
    """The robust method's objective for a ranking objective: the same where it is one of the
    solver's (energy, max_torque, sum), else None (the spec's)."""
    if objective is None or objective.maximised:
        return None
    return Objective(objective.value)


def _triple(values: Any) -> tuple[float, ...]:
    """One float per spring or pose coordinate (three, or fewer for a robot of two degrees of
    freedom)."""
    return tuple(float(v) for v in values)


def _failed(failure: DesignFailure, message: str) -> DesignOutcome:
    return DesignOutcome(passed=False, failure=failure, message=" ".join(message.split()))


def _design_spec(settings: DesignSettings, assignments: Sequence[tuple[Key, Any]]) -> LoadedSpec:
    """The design's spec; SpecError (one line per problem) when it does not validate."""
    from preloadcli.spec.loading import format_validation_error

    data = assign(settings.data, assignments)
    try:
        spec = Spec.model_validate(data)
    except ValidationError as error:
        message = format_validation_error(error, "")
        lines = (line.removeprefix(": ") for line in message.splitlines())
        raise SpecError("; ".join(lines)) from None
    return LoadedSpec(spec=spec, path=Path(settings.source), base_dir=Path(settings.base_dir))


def _least_indices(loaded: LoadedSpec) -> tuple[tuple[float, float, float, float] | None, str]:
    """The least SPI 1-4 over the task, or None and why not."""
    from preloadcli.analysis.studies import stiffness_study

    if loaded.spec.actuators.stiffness is None:
        return None, ""
    try:
        spi = stiffness_study(loaded).indices
    except SpecError as error:
        return None, f"SPI not computed: {error}"
    if spi is None:
        return None, "SPI not computed: a robot without orientation has none (no K~)"
    indices = spi.as_array()
    least = []
    for column in indices.T:
        finite = column[np.isfinite(column)]
        least.append(float(finite.min()) if finite.size else math.nan)
    if not all(math.isfinite(value) for value in least):
        return None, "SPI not computed: no pose has finite indices"
    return (least[0], least[1], least[2], least[3]), ""


def evaluate_design(
    settings: DesignSettings, assignments: Sequence[tuple[Key, Any]]
) -> DesignOutcome:
    """Solve and check the spec with the keys set to the values.

    Parameters
    ----------
    settings : DesignSettings
        The spec and how to solve it.
    assignments : sequence of (Key, value)
        The values in SI, for :func:`~preloadcli.spec.parameters.assign`.

    Returns
    -------
    DesignOutcome
        Also for a design that cannot be solved (its ``failure`` says why).

    Raises
    ------
    Exception
        Only an unexpected error (a bug), for the executor to retry and record.
    """
    from preloadcli import analysis

    try:
        loaded = _design_spec(settings, assignments)
    except SpecError as error:
        return _failed(DesignFailure.invalid, str(error))
    try:
        result = analysis.solve(
            loaded, method=settings.method, objective=settings.objective, certify=settings.certify
        )
    except TaskError as error:
        return _failed(DesignFailure.parse(error.reason, "reason"), str(error))
    except SpecError as error:
        return _failed(DesignFailure.invalid, str(error))
    except InfeasibleError as error:
        return _failed(DesignFailure.infeasible, str(error))
    except SolverError as error:
        return _failed(DesignFailure.solver_failure, str(error))
    unit = analysis.robot_of(loaded.spec).architecture.effort_unit
    certified = None if result.certification is None else result.certification.certified
    verdict = result.verdict
    failure = None
    if not verdict.passed:
        if not verdict.backlash_free:
            failure = DesignFailure.backlash
        elif not verdict.limits_met:
            failure = DesignFailure.limits
        elif verdict.tolerance_robots_failing:
            failure = DesignFailure.tolerances
        else:
            failure = DesignFailure.not_certified
    evaluation = result.evaluation
    torques = np.concatenate([evaluation.spring_torque_min, evaluation.spring_torque_max])
    travel = (evaluation.spring_torque_max - evaluation.spring_torque_min) / result.stiffness
    spi, note = _least_indices(loaded)
    return DesignOutcome(
        passed=verdict.passed,
        failure=failure,
        message=verdict.summary,
        preloads=_triple(result.preloads),
        assembly_angles=_triple(result.assembly_angles),
        home_pose=_triple(result.home_pose),
        energy=float(analysis.energy(result.preloads, result.stiffness)),
        max_preload=float(np.max(np.abs(result.preloads))),
        preload_sum=float(np.sum(result.preloads)),
        max_spring_torque=float(np.max(np.abs(torques))),
        max_spring_travel=float(np.max(travel)),
        min_margin=float(verdict.min_margin_with_cases),
        spi_min=spi,
        certified=certified,
        effort_unit=unit,
        notes=(note,) if note else (),
    )


def objective_value(outcome: DesignOutcome, objective: DesignObjective) -> float | None:
    """The design's value of an objective (None where it has none: no design, no SPI).

    Energy [J], max_torque and sum [N m], margin [N or N m], spi1-spi4 (the least over the task).
    """
    if objective is DesignObjective.energy:
        return outcome.energy
    if objective is DesignObjective.max_torque:
        return outcome.max_preload
    if objective is DesignObjective.sum:
        return outcome.preload_sum
    if objective is DesignObjective.margin:
        return outcome.min_margin
    if outcome.spi_min is None:
        return None
    return outcome.spi_min[int(objective.value[-1]) - 1]
