"""``preload statics`` and ``preload stiffness``: the studies of a robot along its task."""

from __future__ import annotations

from preloadcli.cli import render
from preloadcli.cli.app import app, message, run
from preloadcli.cli.options import (
    AllowOutsideOption,
    FormatOption,
    LocateSingularityOption,
    OrientationOption,
    OutputOption,
    PlotFormatOption,
    PlotOption,
    ResolutionOption,
    SpecArgument,
    VertexMapOption,
    WarnConditionOption,
    quantity,
)
from preloadcli.errors import UsageError
from preloadcli.vocabulary import PlotFormat


@app.command(short_help="Force ellipses, conditioning and singularity along the task.")
def statics(
    spec: SpecArgument,
    output: OutputOption = None,
    report_format: FormatOption = None,
    warn_condition: WarnConditionOption = 1e3,
    locate_singularity: LocateSingularityOption = False,
    resolution: ResolutionOption = None,
    orientation: OrientationOption = None,
    plot: PlotOption = None,
    plot_format: PlotFormatOption = PlotFormat.png,
    allow_outside: AllowOutsideOption = False,
) -> None:
    """Statics with springs (Secs. 3, 6.1): force ellipses of J^T and of J^T J_psi_q^T (Eqs.
    16-18), their manipulability ratio and inverse condition numbers (Fig. 6), and the distance
    to singularity (smallest singular value and condition number of J^T) at every task pose.

    Everything is in SI units, as the paper's Fig. 6 (the moment row of J^T is in m). With
    --plot DIR also the robot, the force ellipses (Fig. 5) and the conditioning (Fig. 6).
    Exit 0 on success (a warning on stderr where the task comes near a singularity), 2 on bad input.
    """

    def body() -> int:
        from preloadcli import commands

        if not locate_singularity and (resolution is not None or orientation is not None):
            raise UsageError("--resolution and --orientation: apply to --locate-singularity only")
        step = quantity(resolution, "length", "--resolution")
        theta = quantity(orientation, "angle", "--orientation")
        loaded = render.load(spec, allow_outside, "statics")
        render.prepare(spec, loaded, [("--output", output)], plot, (output, report_format))
        study = commands.run_statics(
            loaded,
            condition_threshold=warn_condition,
            locate_singularity=locate_singularity,
            resolution=step,
            orientation=theta,
        )
        report = render.with_figures(
            study.report, plot, output, lambda d, bar: study.figures(d, plot_format, bar)
        )
        render.emit(report, output, report_format)
        near = study.near_singularity
        if near is not None:
            count, poses, condition, pose = near
            message(
                f"warning: {count} of {poses} task poses come near a singularity "
                f"(cond(J^T) >= {warn_condition:g}); worst cond(J^T) = {condition:.4g} at task "
                f"pose {pose}"
            )
        return 0

    run(body, spec)


@app.command(short_help="Stiffness with and without flexures, SPI 1-4 along the task.")
def stiffness(
    spec: SpecArgument,
    output: OutputOption = None,
    report_format: FormatOption = None,
    vertex_map: VertexMapOption = None,
    plot: PlotOption = None,
    plot_format: PlotFormatOption = PlotFormat.png,
    allow_outside: AllowOutsideOption = False,
) -> None:
    """Stiffness (Secs. 5, 6.3): K_flex with flexures (Eq. 37), J^T K_P J without, the
    homogeneous stiffness K~ of Eqs. 40-42 and SPI 1-4 of Table 1 at every task pose.

    Needs actuators.stiffness (K_P) in the spec. With --plot DIR also the robot, the stiffness
    ellipses (Fig. 10) and SPI 1-4 (Fig. 11). Exit 0 on success, 2 on bad input.
    """

    def body() -> int:
        from preloadcli import commands

        loaded = render.load(spec, allow_outside, "stiffness")
        render.prepare(spec, loaded, [("--output", output)], plot, (output, report_format))
        study = commands.run_stiffness(loaded, vertex_map=vertex_map)
        report = render.with_figures(
            study.report, plot, output, lambda d, bar: study.figures(d, plot_format, bar)
        )
        render.emit(report, output, report_format)
        return 0

    run(body, spec)
