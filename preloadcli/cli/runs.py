"""``preload batch``, ``preload sweep`` and ``preload synthesize``: many specs or designs."""

from __future__ import annotations

import sys
import time
from typing import Any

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
from preloadcli.errors import SpecError
from preloadcli.runs.executors import DEFAULT_RETRIES, DEFAULT_TIMEOUT
from preloadcli.vocabulary import BatchMode, DesignFailure, PlotFormat, TableFormat, Verdict

#: The outcomes of a design that are no verdict but a failed run (the sweep exits 3).
RUN_FAILURES = (DesignFailure.error, DesignFailure.solver_failure, DesignFailure.timeout)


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
        from preloadcli.reports.batch import render_junit, render_summary
        from preloadcli.reports.output import to_json, write_atomic
        from preloadcli.reports.progress import BatchProgress

        execution = execution_of(jobs, scheduler, timeout, retries)
        specs = commands.spec_files(paths)
        if json_file is not None or junit_file is not None:
            outputs = [("--json", json_file), ("--junit", junit_file)]
            render.check_outputs(outputs, commands.batch_input_files(specs))
        with BatchProgress(len(specs), sys.stderr, terminal=sys.stderr.isatty()) as progress:
            report = commands.run_batch(
                specs, mode, execution=execution, certify=certify, progress=progress.advance
            )
        sys.stdout.write(render_summary(report, rich=sys.stdout.isatty()))
        for entry in report.specs:
            if entry.verdict is not Verdict.passed:
                for line in entry.message.splitlines():
                    message(f"{entry.path}: {entry.verdict}: {line}")
        for option, target, writer in (
            ("--json", json_file, to_json),
            ("--junit", junit_file, render_junit),
        ):
            if target is not None:
                write_atomic(target, writer(report), option)
                message(f"wrote {target}")
        if not report.complete:
            ran = len(report.specs) + len(report.not_run)
            message(f"interrupted: {len(report.specs)} of {ran} specs had finished")
            return 130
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
        from preloadcli.reports.sweep import require_pyarrow

        chosen = table_format_of(output, table_format)
        if chosen is TableFormat.parquet:
            require_pyarrow()
            if output is None:
                raise SpecError("--format parquet: needs -o FILE (Parquet is binary)")
        execution = execution_of(jobs, scheduler, timeout, retries)
        loaded = render.load(spec, allow_outside, "sweep")
        render.prepare(spec, loaded, [("--output", output)], plot, None)
        if vary is None and loaded.spec.sweep is None:
            raise SpecError(
                "--vary: nothing to vary; give --vary KEY=VALUES (e.g. --vary "
                "robot.leg_length=40mm..70mm:7) or a sweep section in the spec"
            )
        given = None if vary is None else pairs(vary, "--vary", "robot.leg_length=40mm..70mm:7")
        plan = named("--vary", lambda: commands.sweep_plan(loaded, given))
        start = time.perf_counter()
        with render.counted(f"preload sweep {plan.designs} designs", plan.designs) as bar:
            done = [0]

            def advance(index: int, outcome: Any) -> None:
                done[0] += 1
                bar.update(done[0], plan.designs)

            report = commands.run_sweep(
                loaded,
                plan,
                objective=objective,
                method=method,
                certify=certify,
                execution=execution,
                progress=advance,
            )
        render.run_summary("designs", len(report.rows), time.perf_counter() - start, execution)
        shown = render.with_figures(report, plot, output, _sweep_figures(report, plot_format))
        render.write_sweep(shown, chosen, output)
        if not shown.complete:
            message(f"interrupted: {shown.totals.finished} of {shown.totals.designs} designs")
            return 130
        errors = sorted(set(RUN_FAILURES) & set(shown.totals.failures))
        if errors:
            message(f"designs ended in {', '.join(errors)}: see their rows")
            return 3
        return 0 if shown.best is not None else 1

    run(body, spec)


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
        start = time.perf_counter()
        budget = population * (generations + 1)
        with render.counted(f"preload synthesize (at most {budget} designs)", budget) as bar:
            report = commands.run_synthesis(
                loaded,
                parameters,
                objective=objective,
                method=method,
                certify=certify,
                seed=seed,
                generations=generations,
                population=population,
                execution=execution,
                progress=bar.update,
            )
        render.run_summary("designs", report.evaluations, time.perf_counter() - start, execution)
        shown = render.with_figures(report, plot, output, _synthesis_figures(report, plot_format))
        render.write_synthesis(shown, chosen, output, commands.source_text(loaded))
        if not shown.complete:
            message(f"interrupted after {shown.evaluations} designs: the best so far")
            return 130
        if not shown.best.passed:
            message("no design that passes was found within the bounds and the budget")
        return 0 if shown.best.passed else 1

    run(body, spec)
