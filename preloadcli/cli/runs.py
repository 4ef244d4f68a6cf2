"""``preload batch``, ``preload sweep`` and ``preload synthesize``: many specs or designs."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from preloadcli.cli import render
from preloadcli.cli.app import app, message, run
from preloadcli.cli.options import (
    AllowOutsideOption,
    BatchCertifyOption,
    DesignCertifyOption,
    DesignMethodOption,
    FormatOption,
    FreeOption,
    GenerationsOption,
    JobsOption,
    JsonOption,
    JunitOption,
    ModeOption,
    ObjectiveOption,
    PathsArgument,
    PlotFormatOption,
    PlotOption,
    PopulationOption,
    RetriesOption,
    SchedulerOption,
    SearchSeedOption,
    SpecArgument,
    SynthesisOutputOption,
    TableFormatOption,
    TableOutputOption,
    TimeoutOption,
    VaryOption,
    execution_of,
    named,
    pairs,
    report_format_of,
    table_format_of,
)
from preloadcli.commands import INTERRUPTED
from preloadcli.errors import UsageError
from preloadcli.runs import DEFAULT_RETRIES, DEFAULT_TIMEOUT
from preloadcli.vocabulary import BatchMode, PlotFormat, TableFormat

if TYPE_CHECKING:
    from preloadcli.commands import SweepPlan
    from preloadcli.spec import LoadedSpec


@app.command(short_help="Solve or check many specs in parallel; summary, JSON, JUnit for CI.")
def batch(
    paths: PathsArgument,
    mode: ModeOption = BatchMode.auto,
    certify: BatchCertifyOption = True,
    jobs: JobsOption = None,
    scheduler: SchedulerOption = None,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    retries: RetriesOption = DEFAULT_RETRIES,
    json_file: JsonOption = None,
    junit_file: JunitOption = None,
) -> None:
    """Run solve (or check) on every spec and print a summary table; every spec is run, whatever
    happens to the others. Progress goes to stderr, the table to stdout.

    A spec passes as solve or check would pass it (exit 0 there): certified over the continuous
    task and its tolerances, or with --no-certify by the sampled verdict, which also draws a
    spec's manufactured robots within its tolerances; one that runs past --timeout or whose
    worker dies is an error. Exit 0 when every spec passes, 1 when any design fails,
    2 when any spec is invalid (3 on an internal error or a timeout), after reporting all;
    Ctrl-C stops the workers, writes the table, JSON and JUnit of the specs that finished and
    exits 130.
    """

    def body() -> int:
        from preloadcli import commands

        execution = execution_of(jobs, scheduler, timeout, retries)
        specs = commands.spec_files(paths)
        if json_file is not None or junit_file is not None:
            outputs = [("--json", json_file), ("--junit", junit_file)]
            render.check_outputs(outputs, commands.batch_input_files(specs))
        with render.batch_progress(len(specs)) as advance:
            report = commands.run_batch(
                specs, mode, execution=execution, certify=certify, progress=advance
            )
        render.batch_outputs(report, json_file, junit_file)
        if not report.complete:
            ran = len(report.specs) + len(report.not_run)
            message(f"interrupted: {len(report.specs)} of {ran} specs had finished")
            return INTERRUPTED
        return report.totals.exit_code

    run(body)


@app.command(short_help="Solve and check every design of a full factorial of spec values.")
def sweep(
    spec: SpecArgument,
    vary: VaryOption = None,
    objective: ObjectiveOption = None,
    method: DesignMethodOption = None,
    certify: DesignCertifyOption = True,
    jobs: JobsOption = None,
    scheduler: SchedulerOption = None,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    retries: RetriesOption = DEFAULT_RETRIES,
    output: TableOutputOption = None,
    table_format: TableFormatOption = None,
    plot: PlotOption = None,
    plot_format: PlotFormatOption = PlotFormat.png,
    allow_outside: AllowOutsideOption = False,
) -> None:
    """Solve and check every design of the full factorial of the varied spec values.

    One row per design: its values, preloads, assembly angles, energy, largest spring torque
    and travel, least margin, least SPI 1-4 (with actuators.stiffness), verdict and why it
    fails (invalid, unreachable, singular, infeasible, backlash, ...). The table is sorted by
    --objective (best first); JSON, CSV and Parquet keep the factorial order (the last key
    fastest) and SI units. With --plot DIR also the objective over the first varied keys and,
    with stiffness indices, the Pareto front of energy against stiffness. Exit 0 when a design
    passes, 1 when none does, 2 on bad input (an unknown key, a value of the wrong dimension),
    3 when a design ended in an internal error, a solver failure or a timeout; Ctrl-C writes
    the designs that finished and exits 130.
    """

    def body() -> int:
        from preloadcli import commands

        chosen = _sweep_format(output, table_format)
        execution = execution_of(jobs, scheduler, timeout, retries)
        loaded = render.load(spec, allow_outside, "sweep")
        render.prepare(spec, loaded, [("--output", output)], plot, None)
        plan = _sweep_plan(loaded, vary)
        options = commands.DesignOptions(objective, method, certify)
        start = time.perf_counter()
        with render.designs_progress(f"preload sweep {plan.designs} designs", plan.designs) as bar:
            report = commands.run_sweep(loaded, plan, options, execution=execution, progress=bar)
        render.run_summary("designs", len(report.rows), time.perf_counter() - start, execution)
        shown = render.with_figures(report, plot, output, _sweep_figures(report, plot_format))
        render.write_sweep(shown, chosen, output)
        if not shown.complete:
            message(f"interrupted: {shown.totals.finished} of {shown.totals.designs} designs")
            return INTERRUPTED
        failures = commands.run_failures(shown)
        if failures:
            message(f"designs ended in {', '.join(failures)}: see their rows")
            return 3
        return 0 if shown.best is not None else 1

    run(body, spec)


def _sweep_format(output: Path | None, chosen: TableFormat | None) -> TableFormat:
    """The table format of a sweep (--format, else from -o FILE); Parquet needs pyarrow and
    -o FILE."""
    fmt = table_format_of(output, chosen)
    if fmt is TableFormat.parquet:
        from preloadcli.reports.sweep import require_pyarrow

        require_pyarrow()
        if output is None:
            raise UsageError("--format parquet: needs -o FILE (Parquet is binary)")
    return fmt


def _sweep_plan(loaded: LoadedSpec, vary: list[str] | None) -> SweepPlan:
    """The sweep's plan from --vary KEY=VALUES (else the spec's sweep section)."""
    from preloadcli import commands

    if vary is None and loaded.spec.sweep is None:
        raise UsageError(
            "--vary: nothing to vary; give --vary KEY=VALUES (e.g. --vary "
            "robot.leg_length=40mm..70mm:7) or a sweep section in the spec"
        )
    given = None if vary is None else pairs(vary, "--vary", "robot.leg_length=40mm..70mm:7")
    return named("--vary", lambda: commands.sweep_plan(loaded, given))


def _sweep_figures(report: Any, fmt: PlotFormat) -> Any:
    """What draws a sweep's figures: ``draw(folder, progress)``."""

    def draw(folder: Any, progress: Any) -> Any:
        from preloadcli.reports import plots

        return plots.sweep_figures(report, folder, fmt=fmt, progress=progress)

    return draw


def _synthesis_figures(report: Any, fmt: PlotFormat) -> Any:
    """What draws a synthesis's figures: ``draw(folder, progress)``."""

    def draw(folder: Any, progress: Any) -> Any:
        from preloadcli.reports import plots

        return plots.synthesis_figures(report, folder, fmt=fmt, progress=progress)

    return draw


@app.command(short_help="Search free spec values for the best design (differential evolution).")
def synthesize(
    spec: SpecArgument,
    free: FreeOption,
    objective: ObjectiveOption = None,
    method: DesignMethodOption = None,
    certify: DesignCertifyOption = True,
    seed: SearchSeedOption = 0,
    generations: GenerationsOption = 20,
    population: PopulationOption = 15,
    jobs: JobsOption = None,
    scheduler: SchedulerOption = None,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    retries: RetriesOption = DEFAULT_RETRIES,
    output: SynthesisOutputOption = None,
    report_format: FormatOption = None,
    plot: PlotOption = None,
    plot_format: PlotFormatOption = PlotFormat.png,
    allow_outside: AllowOutsideOption = False,
) -> None:
    """Search the free spec values (continuous, within their bounds) for the best design that
    passes: certified over the continuous task and the tolerances (with --no-certify: backlash-free
    at the sampled poses), within the limits, reachable and away from singularities.

    The search is scipy's differential evolution (seeded; --generations and --population its
    budget), each design evaluated by the inner solve; a design that does not pass scores a
    penalty above every design that does. The report gives the best design (also as a full
    spec: its values set, the method and objective used written in) and the history. Exit 0
    when the best design passes, 1 when none passes, 2 on bad input; Ctrl-C reports the best
    design found so far and exits 130.
    """

    def body() -> int:
        from preloadcli import commands

        writes_spec = output is not None and output.suffix.lower() in (".yaml", ".yml")
        chosen = None if writes_spec else report_format_of(output, report_format)
        execution = execution_of(jobs, scheduler, timeout, retries)
        loaded = render.load(spec, allow_outside, "synthesize")
        render.prepare(spec, loaded, [("--output", output)], plot, None)
        given = pairs(free, "--free", "robot.leg_length=40mm..70mm")
        parameters = named("--free", lambda: commands.free_parameters(loaded, given))
        options = commands.DesignOptions(objective, method, certify)
        search = commands.SearchBudget(seed, generations, population)
        start = time.perf_counter()
        description = f"preload synthesize (at most {search.designs} designs)"
        with render.counted(description, search.designs) as bar:
            report = commands.run_synthesis(
                loaded, parameters, options, search, execution=execution, progress=bar.update
            )
        render.run_summary("designs", report.evaluations, time.perf_counter() - start, execution)
        shown = render.with_figures(report, plot, output, _synthesis_figures(report, plot_format))
        render.write_synthesis(shown, chosen, output, commands.source_text(loaded))
        return render.synthesis_outcome(shown)

    run(body, spec)
