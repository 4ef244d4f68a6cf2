"""``preload solve`` and ``preload check``: design a spec's preloads, or verify a design."""

from __future__ import annotations

from typing import TYPE_CHECKING

from preloadcli.cli import render
from preloadcli.cli.app import app, run
from preloadcli.cli.options import (
    AllowOutsideOption,
    CheckCertifyOption,
    CheckSeedOption,
    ForcesOption,
    FormatOption,
    MapOption,
    MaxBoxesOption,
    MaxMemoryOption,
    MethodOption,
    MonteCarloOption,
    OutputOption,
    PlotFormatOption,
    PlotOption,
    PreloadsOption,
    PsiOption,
    SolveCertifyOption,
    SolveObjectiveOption,
    SpecArgument,
    StepsOption,
    TimeLimitOption,
    ToleranceSamplesOption,
)
from preloadcli.errors import SpecError, UsageError
from preloadcli.vocabulary import PlotFormat, PsiMode

if TYPE_CHECKING:
    from pathlib import Path

    from preloadcli.analysis import DesignPreloads
    from preloadcli.spec import LoadedSpec


@app.command(short_help="Required spring preloads, assembly angles and backlash margin.")
def solve(
    spec: SpecArgument,
    output: OutputOption = None,
    report_format: FormatOption = None,
    method: MethodOption = None,
    objective: SolveObjectiveOption = None,
    psi: PsiOption = None,
    steps: StepsOption = None,
    certify: SolveCertifyOption = True,
    max_boxes: MaxBoxesOption = None,
    time_limit: TimeLimitOption = None,
    max_memory: MaxMemoryOption = None,
    plot: PlotOption = None,
    plot_format: PlotFormatOption = PlotFormat.png,
    allow_outside: AllowOutsideOption = False,
) -> None:
    """Required spring preloads (Sec. 4, Eq. 31), assembly angles and the backlash margin.

    The design is certified over the continuous task (every pose between the samples, a
    workspace's whole area and orientation range) and every robot within the spec's
    tolerances, unless --no-certify. With --plot DIR also the robot, the actuator forces along
    the task (Figs. 7-9) and, for a workspace, its margin map and (a disk) the preload against
    circle radius (Table 3). Exit 0 when the solved design passes (certified, or with
    --no-certify backlash-free at the sampled poses, and within the spec's limits), 1 when it
    does not or no design was found (no preload meets the sampled constraints, or none is
    certified near the sampled optimum: the report says which), 2 on bad input, 3 on a
    solver failure.
    """

    def body() -> int:
        from preloadcli import commands

        loaded = render.load(spec, allow_outside, "solve")
        if steps is not None and psi is not PsiMode.integrated:
            raise UsageError("--steps: applies to --psi integrated only")
        render.prepare(spec, loaded, [("--output", output)], plot, (output, report_format))
        options = commands.SolveOptions(method, objective, psi, steps, certify)
        try:
            with render.long_evaluation(loaded, "solving over", counted=False):
                budget = render.budget(loaded, max_boxes, time_limit, max_memory)
                solved = commands.run_solve(loaded, options, budget=budget)
        except commands.InfeasibleSolve as error:
            render.emit(error.report, output, report_format)
            raise
        sweep = None if plot is None else render.radius_sweep(loaded, options)
        report = render.with_figures(
            solved.report, plot, output, lambda d, bar: solved.figures(d, plot_format, bar, sweep)
        )
        render.emit(report, output, report_format)
        render.solve_messages(report, solved)
        return solved.exit_code

    run(body, spec)


@app.command(short_help="Verify a design over a path or a workspace, certified by default.")
def check(
    spec: SpecArgument,
    preloads: PreloadsOption = None,
    output: OutputOption = None,
    report_format: FormatOption = None,
    margin_map: MapOption = None,
    forces_file: ForcesOption = None,
    monte_carlo: MonteCarloOption = 0,
    seed: CheckSeedOption = 0,
    certify: CheckCertifyOption = True,
    tolerance_samples: ToleranceSamplesOption = None,
    max_boxes: MaxBoxesOption = None,
    time_limit: TimeLimitOption = None,
    max_memory: MaxMemoryOption = None,
    plot: PlotOption = None,
    plot_format: PlotFormatOption = PlotFormat.png,
    allow_outside: AllowOutsideOption = False,
) -> None:
    """Verify a design: backlash-free over the whole task under every admissible wrench?

    Preloads come from --preloads, else from the spec's design section. The verdict is
    certified over the continuous task and every robot within the spec's tolerances, unless
    --no-certify: then it holds at the sampled poses (a workspace's grid and boundary) and on
    the sampled manufactured robots, and every format says so. With --plot DIR also the robot,
    the actuator forces along the path (or the workspace boundary), a workspace's margin map
    and the certifier's boxes. Exit 0 when the design passes: certified (or, with
    --no-certify, backlash-free at the samples), within the spec's limits, and no evaluation
    (a wrench case, a --monte-carlo wrench, a --tolerance-samples robot) found it failing; 1
    when it does not (the report says which actuator, where and under which wrench, or which
    limit) or the certificate is undecided, 2 on bad input.
    """

    def body() -> int:
        from preloadcli import commands

        loaded = render.load(spec, allow_outside, "check")
        outputs = [("--output", output), ("--map", margin_map), ("--forces", forces_file)]
        read = _check_inputs(loaded, preloads, margin_map, forces_file)
        render.prepare(spec, loaded, outputs, plot, (output, report_format), read)
        design = _design(loaded, preloads)
        kept = True if margin_map or forces_file or plot else None  # outputs of every pose
        with render.long_evaluation(loaded, "checking", counted=True) as bar:
            checked = commands.run_check(
                loaded,
                design,
                commands.CheckOptions(monte_carlo, seed, certify, tolerance_samples, kept),
                budget=render.budget(loaded, max_boxes, time_limit, max_memory),
                progress=None if bar is None else bar.update,
            )
        render.side_tables(checked, margin_map, forces_file)
        report = render.with_figures(
            checked.report, plot, output, lambda d, bar: checked.figures(d, plot_format, bar)
        )
        render.emit(report, output, report_format)
        return render.check_outcome(report, checked)

    run(body, spec)


def _check_inputs(
    loaded: LoadedSpec, preloads: str | None, margin_map: Path | None, forces: Path | None
) -> list[tuple[str, Path]]:
    """The check's options that apply to the spec (--map needs a workspace, --forces a path;
    SpecError naming the option), and the file that --preloads names, if any."""
    from preloadcli import commands

    report_file = commands.preloads_report(preloads)
    workspace = loaded.spec.task.workspace
    if margin_map is not None and workspace is None:
        raise UsageError("--map: a margin map needs a task.workspace")
    if forces is not None and workspace is not None:
        raise UsageError(
            "--forces: per-pose forces are written for a path; a workspace's margins at "
            "every grid pose are its margin map (--map FILE)"
        )
    return [] if report_file is None else [("the --preloads report", report_file)]


def _design(loaded: LoadedSpec, preloads: str | None) -> DesignPreloads | None:
    """The design that --preloads gives (a solve report's, or torques), None for the spec's
    design section; SpecError where there is neither."""
    from preloadcli import commands

    if preloads is None and loaded.spec.design is None:
        raise SpecError(
            "design: missing; give --preloads T1,T2,T3 (or a solve report .json) or a "
            "design section with preloads or assembly_angles"
        )
    from preloadcli.spec.models import shape_of

    springs = shape_of(loaded.spec).springs  # the robot's springs
    return commands.design_preloads(preloads, "the --preloads option", springs)
