"""What the command line runs: each ``preload`` command parses its options, calls one of these
functions and renders what it returns (a script calls :mod:`preloadcli.api` instead).

They sit beside :mod:`preloadcli.api`, on the same layer: each returns the command's report
together with the analysis result that its figures and per-pose side tables are drawn from,
and the exit code of its verdict; they name no option of the command line. Input files are
told apart here (a preloads text naming a report or giving torques), and so are the files a
run reads (so that no output overwrites one).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from preloadcli.errors import InfeasibleError, SpecError
from preloadcli.vocabulary import (
    BatchMode,
    DesignFailure,
    DesignObjective,
    FailureReason,
    Method,
    Objective,
    PlotFormat,
    PsiMode,
    VertexMap,
)

if TYPE_CHECKING:
    from preloadcli.analysis import CheckResult, DesignPreloads, SolveResult
    from preloadcli.analysis.studies import StaticsResult, StiffnessResult
    from preloadcli.analysis.sweep import RadiusSweep
    from preloadcli.core.certifier import Budget
    from preloadcli.reports.models import (
        BatchReport,
        CheckReport,
        InfeasibleSolveReport,
        SolveReport,
        StaticsReport,
        StiffnessReport,
        SweepReport,
        SynthesisReport,
    )
    from preloadcli.reports.tables import NumericTable
    from preloadcli.runs.executors import Execution
    from preloadcli.runs.synthesis import FreeParameter
    from preloadcli.spec import LoadedSpec
    from preloadcli.spec.parameters import Values

#: A progress callback: ``progress(done, total)``.
Progress = Callable[[int, int], None]

#: The exit code of a run that Ctrl-C ended (the shell's for SIGINT).
INTERRUPTED = 130


class InfeasibleSolve(InfeasibleError):
    """No design was found (as :class:`InfeasibleError`), with the report that says so.

    Parameters
    ----------
    message : str
        Why no design was found (the conflict, or the certified design's limit).
    report : InfeasibleSolveReport
        The report of ``preload solve`` that says so, for scripts and CI.
    """

    def __init__(self, message: str, report: InfeasibleSolveReport) -> None:
        super().__init__(message)
        self.report = report


@dataclass(frozen=True)
class SolveRun:
    """A solve as ``preload solve`` runs it: the report and the result it was made from."""

    report: SolveReport
    result: SolveResult

    @property
    def exit_code(self) -> int:
        """0 when the solved design passes, 1 when it does not, 130 when Ctrl-C ended its
        certification."""
        return _exit_code(self.result, self.report.passed)

    def figures(
        self, folder: Path, fmt: PlotFormat, progress: Progress, sweep: RadiusSweep | None
    ) -> list[Path]:
        """Draw the report's figures into ``folder`` (matplotlib); the files written."""
        from preloadcli.reports import plots

        return plots.solve_figures(self.result, folder, sweep=sweep, fmt=fmt, progress=progress)


@dataclass(frozen=True)
class CheckRun:
    """A check as ``preload check`` runs it: the report and the result it was made from."""

    report: CheckReport
    result: CheckResult

    @property
    def exit_code(self) -> int:
        """0 when the design passes, 1 when it does not, 130 when Ctrl-C ended its
        certification."""
        return _exit_code(self.result, self.report.passed)

    @property
    def monte_carlo_sound(self) -> bool:
        """No Monte Carlo wrench found a force below the closed-form worst case (which would
        be a bug); True without ``monte_carlo``."""
        return self.report.monte_carlo is None or self.report.monte_carlo.sound

    @property
    def warnings(self) -> tuple[str, ...]:
        """The report's notes that are warnings."""
        return self.result.warnings

    def reasons_besides(self, kind: FailureReason) -> list[str]:
        """The reasons the design does not pass, but those of ``kind``."""
        verdict = self.result.verdict
        pairs = zip(verdict.reasons, verdict.reason_kinds, strict=True)
        return [reason for reason, reason_kind in pairs if reason_kind is not kind]

    def margin_map(self) -> NumericTable:
        """A workspace's margin and forces at every grid pose, a table for CSV or .npz."""
        from preloadcli.reports.convert import margin_map_table

        return margin_map_table(self.result)

    def path_forces(self) -> NumericTable:
        """A path's actuator forces and spring torques at every pose, a table."""
        from preloadcli.analysis.forces import path_forces
        from preloadcli.reports.convert import path_forces_table

        return path_forces_table(path_forces(self.result))

    def figures(self, folder: Path, fmt: PlotFormat, progress: Progress) -> list[Path]:
        """Draw the report's figures into ``folder`` (matplotlib); the files written."""
        from preloadcli.reports import plots

        return plots.check_figures(self.result, folder, fmt=fmt, progress=progress)


@dataclass(frozen=True)
class StaticsRun:
    """A statics study as ``preload statics`` runs it."""

    report: StaticsReport
    result: StaticsResult

    @property
    def near_singularity(self) -> tuple[int, int, float, int] | None:
        """Near a singularity: (poses near one, task poses, worst cond(J^T), its 1-based pose),
        or None where no task pose comes near one."""
        near = self.result.near_singular
        if not near.any():
            return None
        condition = self.result.actuators.condition_number
        worst = int(condition.argmax())
        return int(near.sum()), len(near), float(condition[worst]), worst + 1

    def figures(self, folder: Path, fmt: PlotFormat, progress: Progress) -> list[Path]:
        """Draw the report's figures into ``folder`` (matplotlib); the files written."""
        from preloadcli.reports import plots

        return plots.statics_figures(self.result, folder, fmt=fmt, progress=progress)


@dataclass(frozen=True)
class StiffnessRun:
    """A stiffness study as ``preload stiffness`` runs it."""

    report: StiffnessReport
    result: StiffnessResult

    def figures(self, folder: Path, fmt: PlotFormat, progress: Progress) -> list[Path]:
        """Draw the report's figures into ``folder`` (matplotlib); the files written."""
        from preloadcli.reports import plots

        return plots.stiffness_figures(self.result, folder, fmt=fmt, progress=progress)


def _exit_code(result: SolveResult | CheckResult, passed: bool) -> int:
    """The exit code of a verdict: 130 where Ctrl-C interrupted the certifier."""
    certification = result.certification
    if certification is not None and certification.certificate.exhausted == "interrupted":
        return INTERRUPTED
    return 0 if passed else 1


def input_files(spec: Path, loaded: LoadedSpec) -> list[tuple[str, Path]]:
    """The files a run of ``spec`` reads, each with what it is: the spec (unless standard
    input) and the CSV file of its path."""
    from preloadcli.spec.files import STDIN

    found = [] if str(spec) == STDIN else [("the spec", spec)]
    path = loaded.spec.task.path
    if path is not None and path.csv is not None:
        found.append(("the spec's task.path.csv file", loaded.base_dir / path.csv))
    return found


def batch_input_files(specs: Sequence[Path]) -> list[tuple[str, Path]]:
    """The files a batch reads: its specs and the CSV files of those that load (one that does
    not is an error outcome of its own, later)."""
    from preloadcli.spec import load_spec as load_file

    found = [("a spec of the batch", path) for path in specs]
    for path in specs:
        try:
            loaded = load_file(path, allow_outside=True)
        except SpecError:
            continue
        found += [
            (f"the task.path.csv file of {path}", file) for _, file in input_files(path, loaded)[1:]
        ]
    return found


def certifier_budget(
    loaded: LoadedSpec,
    *,
    max_boxes: int | None,
    time_limit: float | None,
    max_memory: float | None,
    progress_of: Callable[[str], Callable[[Any], None]],
) -> Budget:
    """The certifier's budget of a command (``analysis.certify`` overridden by the given
    values; its deadline starts now), reporting to ``progress_of(effort unit)``."""
    from preloadcli.analysis.certification import budget_of
    from preloadcli.analysis.model import robot_of

    unit = robot_of(loaded.spec).architecture.effort_unit
    return budget_of(
        loaded.spec,
        max_boxes=max_boxes,
        time_limit=time_limit,
        max_memory=max_memory,
        progress=progress_of(unit),
    )


@dataclass(frozen=True)
class SolveOptions:
    """How a spec's preloads are solved (as :func:`~preloadcli.solve`; None: the spec's).

    Attributes
    ----------
    method : Method or None
        The robust minimum or the paper's algorithm.
    objective : Objective or None
        What the robust method minimises.
    psi_mode : PsiMode or None
        The paper method's spring angles: exact or integrated (Eq. 9).
    steps : int or None
        Euler steps of the integrated spring angles.
    certify : bool
        Certify the design over the continuous task and the tolerances.
    """

    method: Method | None = None
    objective: Objective | None = None
    psi_mode: PsiMode | None = None
    steps: int | None = None
    certify: bool = True


def run_solve(loaded: LoadedSpec, options: SolveOptions, *, budget: Budget) -> SolveRun:
    """:func:`~preloadcli.solve` within a certifier budget; :class:`InfeasibleSolve` (with
    its report) where no design was found."""
    from preloadcli import analysis
    from preloadcli.reports.convert import infeasible_report, solve_report

    try:
        result = analysis.solve(
            loaded,
            method=options.method,
            objective=options.objective,
            psi_mode=options.psi_mode,
            steps=options.steps,
            certify=options.certify,
            budget=budget,
        )
    except InfeasibleError as error:  # a report that says so, for scripts and CI
        raise InfeasibleSolve(str(error), infeasible_report(loaded.spec, str(error))) from None
    return SolveRun(solve_report(result), result)


def radius_sweep(
    loaded: LoadedSpec, options: SolveOptions, progress: Progress
) -> RadiusSweep | None:
    """For a disk workspace, the preload against radius (Table 3), per orientation; else None."""
    from preloadcli.analysis.sweep import radius_sweep as sweep_radii

    workspace = loaded.spec.task.workspace
    if workspace is None or workspace.disk is None:
        return None
    return sweep_radii(
        loaded,
        method=options.method,
        objective=options.objective,
        certify=options.certify,
        progress=progress,
    )


def preloads_report(text: str | None) -> Path | None:
    """The solve report that a preloads text names (a ``.json`` name or an existing file), or
    None where the text gives the torques themselves (or is None)."""
    if text is None or not (text.strip().lower().endswith(".json") or Path(text).exists()):
        return None
    return Path(text)


def design_preloads(text: str | None, source: str, springs: int = 3) -> DesignPreloads | None:
    """The design a preloads text gives: a solve report's preloads and home pose
    (:func:`preloads_report`), or ``springs`` torques ``"T1,T2,T3"`` (units allowed) that
    ``source`` names; None for no text (the spec's design section)."""
    import dataclasses

    from preloadcli import analysis

    if text is None:
        return None
    report = preloads_report(text)
    if report is not None:
        return analysis.preloads_from_report(report)
    return dataclasses.replace(analysis.preloads_from_text(text, springs), source=source)


@dataclass(frozen=True)
class CheckOptions:
    """How a design is checked, beside its closed-form worst case (as :func:`~preloadcli.check`).

    Attributes
    ----------
    monte_carlo : int
        Admissible wrenches sampled at every pose and solved directly (0: none).
    seed : int
        Seed of those wrenches and of the manufactured robots.
    certify : bool
        Prove the verdict over the continuous task and the tolerances.
    tolerance_samples : int or None
        Manufactured robots drawn within the tolerances; None: the spec's default.
    per_pose : bool or None
        Keep the forces at every pose (for a margin map, a forces table, figures); None: as
        :func:`preloadcli.analysis.check` decides (a task of at most ``PER_POSE_LIMIT`` poses).
    """

    monte_carlo: int = 0
    seed: int = 0
    certify: bool = True
    tolerance_samples: int | None = None
    per_pose: bool | None = None


def run_check(
    loaded: LoadedSpec,
    design: DesignPreloads | None,
    options: CheckOptions,
    *,
    budget: Budget,
    progress: Progress | None,
) -> CheckRun:
    """:func:`~preloadcli.check` of a design (None: the spec's) within a certifier budget."""
    from preloadcli import analysis
    from preloadcli.reports.convert import check_report

    result = analysis.check(
        loaded,
        design,
        monte_carlo=options.monte_carlo,
        seed=options.seed,
        progress=progress,
        certify=options.certify,
        tolerance_samples=options.tolerance_samples,
        budget=budget,
        per_pose=options.per_pose,
    )
    return CheckRun(check_report(result), result)


def run_statics(
    loaded: LoadedSpec,
    *,
    condition_threshold: float,
    locate_singularity: bool,
    resolution: float | None,
    orientation: float | None,
) -> StaticsRun:
    """:func:`~preloadcli.statics`, with the result its figures are drawn from."""
    from preloadcli.analysis.studies import statics_study
    from preloadcli.reports.convert import statics_report

    result = statics_study(
        loaded,
        condition_threshold=condition_threshold,
        locate_singularity=locate_singularity,
        singularity_resolution=resolution,
        singularity_orientation=orientation,
    )
    return StaticsRun(statics_report(result), result)


def run_stiffness(loaded: LoadedSpec, *, vertex_map: VertexMap | None) -> StiffnessRun:
    """:func:`~preloadcli.stiffness`, with the result its figures are drawn from."""
    from preloadcli.analysis.studies import stiffness_study
    from preloadcli.reports.convert import stiffness_report

    result = stiffness_study(loaded, vertex_map=vertex_map)
    return StiffnessRun(stiffness_report(result), result)


def run_batch(
    specs: Sequence[Path],
    mode: BatchMode,
    *,
    execution: Execution,
    certify: bool,
    progress: Callable[[Any], None],
) -> BatchReport:
    """:func:`~preloadcli.batch` of discovered spec files, each outcome to ``progress``."""
    from preloadcli.reports.convert import batch_report
    from preloadcli.runs.batch import run_batch as run_specs

    return batch_report(
        run_specs(specs, mode, progress=progress, execution=execution, certify=certify)
    )


def sweep_plan(loaded: LoadedSpec, vary: Sequence[tuple[str, str]] | None) -> SweepPlan:
    """The varied keys and values of a sweep (``vary``, else the spec's sweep section) and
    how many designs their full factorial holds."""
    from preloadcli.runs.sweep import sweep_parameters

    parameters = sweep_parameters(loaded, vary)
    return SweepPlan(parameters, math.prod(len(parameter.values) for parameter in parameters))


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep will run: its varied keys with their values, and the number of designs."""

    parameters: tuple[Values, ...]
    designs: int


@dataclass(frozen=True)
class DesignOptions:
    """How each design of a sweep or a synthesis is solved and ranked (None: the spec's).

    Attributes
    ----------
    objective : DesignObjective or None
        What ranks the designs (and what the robust method minimises, where it can).
    method : Method or None
        How each design is solved.
    certify : bool
        Certify each design over the continuous task and the tolerances.
    """

    objective: DesignObjective | None = None
    method: Method | None = None
    certify: bool = True


def run_sweep(
    loaded: LoadedSpec,
    plan: SweepPlan,
    options: DesignOptions,
    *,
    execution: Execution,
    progress: Callable[[int, Any], None],
) -> SweepReport:
    """:func:`~preloadcli.sweep` of a plan, reporting each finished design to ``progress``."""
    from preloadcli.reports.convert import sweep_report
    from preloadcli.runs.sweep import run_sweep as run_designs

    result = run_designs(
        loaded,
        plan.parameters,
        objective=options.objective,
        method=options.method,
        certify=options.certify,
        execution=execution,
        progress=progress,
    )
    return sweep_report(result)


def run_failures(report: SweepReport) -> list[DesignFailure]:
    """The outcomes of a sweep's designs that are no verdict but a failed run: an internal
    error, a solver failure or a timeout (the command exits 3)."""
    failed = (DesignFailure.error, DesignFailure.solver_failure, DesignFailure.timeout)
    return sorted(set(failed) & set(report.totals.failures))


def free_parameters(
    loaded: LoadedSpec, free: Sequence[tuple[str, str]]
) -> tuple[FreeParameter, ...]:
    """The free keys of a synthesis and their bounds (SpecError naming a bad key or bound)."""
    from preloadcli.runs.synthesis import free_parameters as parameters_of

    return parameters_of(loaded, free)


@dataclass(frozen=True)
class SearchBudget:
    """The seed and the budget of a synthesis's differential evolution.

    Attributes
    ----------
    seed : int
        Seed of the search.
    generations : int
        Most generations after the initial population.
    population : int
        Designs per generation.
    """

    seed: int
    generations: int
    population: int

    @property
    def designs(self) -> int:
        """The most designs the search evaluates."""
        return self.population * (self.generations + 1)


def run_synthesis(
    loaded: LoadedSpec,
    parameters: tuple[FreeParameter, ...],
    options: DesignOptions,
    search: SearchBudget,
    *,
    execution: Execution,
    progress: Callable[[int, int], None],
) -> SynthesisReport:
    """:func:`~preloadcli.synthesize` over the given free parameters, reporting to
    ``progress``."""
    from preloadcli.reports.convert import synthesis_report
    from preloadcli.runs.synthesis import synthesize

    result = synthesize(
        loaded,
        parameters,
        objective=options.objective,
        method=options.method,
        certify=options.certify,
        seed=search.seed,
        generations=search.generations,
        population=search.population,
        execution=execution,
        progress=progress,
    )
    return synthesis_report(result)


def source_text(loaded: LoadedSpec) -> str | None:
    """The text of the spec file (None for standard input or an unreadable file)."""
    try:
        return Path(loaded.path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def spec_files(paths: Sequence[str | os.PathLike[str]]) -> tuple[Path, ...]:
    """The spec files of a batch: files, folders (their ``*.yaml`` and ``*.yml``, recursively)
    and glob patterns, sorted and without repeats."""
    from preloadcli.runs.batch import discover_specs

    return discover_specs([os.fspath(path) for path in paths])


def check_environment() -> None:
    """The environment variables the analysis reads, checked before a command runs
    (:func:`preloadcli.analysis.environment.check_environment`; UsageError if one is bad)."""
    from preloadcli.analysis.environment import check_environment as check

    check()
