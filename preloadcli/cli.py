"""The ``preload`` command line: load, analyse, render, map errors to exit codes.

Exit codes: 0 success (for checks: the design passes); 1 the design fails its check (backlash
possible, or a design limit not met) or no preload exists; 2 bad input (unreadable file,
invalid spec, bad option); 3 an internal error (never a verdict). The verdict is
:func:`preloadcli.analysis.judge`'s, the same as the report's ``passed``. Reports go to standard
output (or ``-o FILE``, written atomically); messages go to standard error.

The analysis names the parameters of its functions in its messages (``monte_carlo``); this
shell names its options instead (``--monte-carlo``), see :data:`OPTION_NAMES`.

Heavy modules (scipy, the analysis) are imported inside the commands so that ``--help`` and
option errors stay fast.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TypeVar, cast

import typer

from preloadcli import __version__
from preloadcli.errors import (
    InfeasibleError,
    OptionError,
    OutsideFolderError,
    SolverError,
    SpecError,
)
from preloadcli.runs.executors import DEFAULT_RETRIES, DEFAULT_TIMEOUT
from preloadcli.vocabulary import (
    BatchMode,
    DesignObjective,
    Method,
    Objective,
    PlotFormat,
    PsiMode,
    ReportFormat,
    ReportKind,
    TableFormat,
    VertexMap,
)

if TYPE_CHECKING:
    from pydantic import BaseModel

    from preloadcli.reports.models import Report

ReportType = TypeVar("ReportType", bound="BaseModel")

app = typer.Typer(
    name="preload",
    help=(
        "Design and verify preloaded torsional springs that keep a planar parallel robot "
        "(3-PRR, 3-RRR, 3-RPR) backlash-free (Wei & Simaan 2010), proven over the continuous "
        "task or labelled as sampled. Specs are YAML; `preload init` writes one, `preload "
        "schema` prints their JSON Schema."
    ),
    add_completion=False,
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

#: The command-line option of each analysis parameter an :class:`OptionError` can name.
OPTION_NAMES = {
    "preloads": "--preloads",
    "monte_carlo": "--monte-carlo",
    "seed": "--seed",
    "method": "--method",
    "objective": "--objective",
    "steps": "--steps",
    "vertex_map": "--vertex-map",
    "mode": "--mode",
    "jobs": "--jobs",
    "fmt": "--plot-format",
    "scheduler": "--scheduler",
    "timeout": "--timeout",
    "retries": "--retries",
    "vary": "--vary",
    "free": "--free",
    "generations": "--generations",
    "population": "--population",
    "max_memory": "--max-memory",
}


def _message(text: str) -> None:
    """A human-oriented message on standard error; what a terminal would act on (an escape
    sequence from a spec's name or a file's) is escaped."""
    from preloadcli.spec.text import terminal_safe

    typer.echo(terminal_safe(text), err=True)


def _run(action: Callable[[], int], spec: Path | None = None) -> None:
    """Run a command body and turn its errors into a message and an exit code.

    A message about the task (a pose, the method) is prefixed with the spec file's name, as the
    spec loader's messages are; a message about an option names the option. Any other exception
    is a bug: one line ``internal error: ...`` and exit 3, never a traceback (set
    ``PRELOADCLI_TRACEBACK=1`` to see it).
    """
    try:
        code = action()
    except OptionError as error:
        option = OPTION_NAMES.get(error.parameter)
        text = _about(spec, error) if option is None else f"{option} {error.value_text}: "
        _message(f"error: {text}{'' if option is None else error.problem}")
        raise typer.Exit(2) from None
    except SpecError as error:
        hint = " (or give --allow-outside)" if isinstance(error, OutsideFolderError) else ""
        _message(f"error: {_about(spec, error)}{hint}")
        raise typer.Exit(2) from None
    except InfeasibleError as error:
        _message(f"infeasible: {_about(spec, error)}")
        raise typer.Exit(1) from None
    except SolverError as error:
        _message(f"solver failure: {_about(spec, error)}")
        raise typer.Exit(3) from None
    except BrokenPipeError:
        _closed_output()
        raise typer.Exit(2) from None
    except KeyboardInterrupt:
        _message("interrupted")
        raise typer.Exit(130) from None
    except Exception as error:  # a bug: one line, exit 3
        _internal_error(error)
        raise typer.Exit(3) from None
    raise typer.Exit(code)


#: Set to show the traceback of an internal error (for a bug report).
TRACEBACK_VARIABLE = "PRELOADCLI_TRACEBACK"


def _internal_error(error: BaseException) -> None:
    """``internal error: Kind: message`` on one line (and the traceback if asked for)."""
    from preloadcli.spec.text import printable

    text = printable(str(error))
    if len(text) > 300:
        text = text[:297] + "..."
    if os.environ.get(TRACEBACK_VARIABLE):
        import traceback

        traceback.print_exception(error, file=sys.stderr)
    _message(
        f"internal error: {type(error).__name__}{': ' if text else ''}{text} (a bug: please "
        f"report it; {TRACEBACK_VARIABLE}=1 shows where)"
    )


def _closed_output() -> None:
    """Standard output was closed by its reader (``preload ... | head``): say so once and
    send what is left to nowhere, so that Python's exit does not fail on it."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    _message("error: standard output was closed before the report was written whole")


def _about(spec: Path | None, error: Exception) -> str:
    from preloadcli.spec.loading import source_name

    text = str(error)
    if spec is None or text.startswith(source_name(spec)) or text.startswith("--"):
        return text
    return f"{source_name(spec)}: {text}"


def _load(spec: Path, allow_outside: bool, command: str = "") -> Any:
    """Load the spec (SpecError on bad input) and print its warnings on stderr; a command other
    than sweep says that it leaves the spec's sweep section aside."""
    from preloadcli.spec import load_spec

    loaded = load_spec(spec, allow_outside=allow_outside)
    for warning in loaded.warnings:
        _message(f"warning: {warning}")
    if command and command != "sweep" and loaded.spec.sweep is not None:
        _message(
            f"note: the spec's sweep section is for preload sweep; {command} uses the spec as "
            "written"
        )
    return loaded


def _inputs(spec: Path, loaded: Any) -> list[tuple[str, Path]]:
    """The files a run reads, each with what it is: the spec (unless standard input) and the
    CSV file of its path."""
    from preloadcli.spec.files import STDIN

    found = [] if str(spec) == STDIN else [("the spec", spec)]
    path = loaded.spec.task.path
    if path is not None and path.csv is not None:
        found.append(("the spec's task.path.csv file", loaded.base_dir / path.csv))
    return found


def _batch_inputs(specs: Sequence[Path]) -> list[tuple[str, Path]]:
    """The files a batch reads: its specs and the CSV files of those that load (one that does
    not is an error outcome of its own, later)."""
    from preloadcli.spec import load_spec

    found = [("a spec of the batch", path) for path in specs]
    for path in specs:
        try:
            loaded = load_spec(path, allow_outside=True)
        except SpecError:
            continue
        found += [
            (f"the task.path.csv file of {path}", file) for _, file in _inputs(path, loaded)[1:]
        ]
    return found


def _check_outputs(
    files: list[tuple[str, Path | None]],
    inputs: list[tuple[str, Path]],
    folder: tuple[str, Path | None] = ("--plot", None),
) -> None:
    """Before any work: each output file can be written, and is no input, no other output and
    not the figures' folder (SpecError, exit 2)."""
    from preloadcli.reports.output import check_output

    created = [] if folder[1] is None else [folder[1]]  # --plot DIR is made before writing
    for index, (option, path) in enumerate(files):
        if path is not None:
            others = files[:index] + files[index + 1 :] + [folder]
            check_output(path, option, inputs=inputs, outputs=others, created=created)


def _choose_format(output: Path | None, chosen: ReportFormat | None) -> ReportFormat:
    if chosen is not None:
        return chosen
    suffix = "" if output is None else output.suffix.lower()
    if suffix == ".json":
        return ReportFormat.json
    if suffix in (".md", ".markdown"):
        return ReportFormat.markdown
    if suffix in ("", ".txt", ".text"):
        return ReportFormat.text
    raise SpecError(
        f"--output {output}: cannot tell the format from {suffix!r}; name the file .json, .md or "
        f".txt, or give --format {'|'.join(ReportFormat)}"
    )


def _columns() -> int:
    """Width of text tables off a terminal: $COLUMNS if set, else 120."""
    try:
        return max(60, int(os.environ.get("COLUMNS", "120")))
    except ValueError:
        return 120


def _emit(report: Report, output: Path | None, chosen: ReportFormat | None) -> None:
    """Render the report and write it to ``output`` (atomically) or standard output."""
    from preloadcli.reports.output import render, write_atomic

    terminal = output is None and sys.stdout.isatty()
    text = render(
        report,
        _choose_format(output, chosen),
        width=None if terminal else _columns(),
        color=terminal,
    )
    if output is None:
        sys.stdout.write(text)
    else:
        write_atomic(output, text)
        _message(f"wrote {output}")


def _write_table(path: Path, table: Any, option: str) -> None:
    """A per-pose side output: NumPy arrays for a .npz name, else CSV (atomically)."""
    from preloadcli.reports.output import open_atomic, write_atomic
    from preloadcli.reports.tables import csv_chunks, write_npz

    if path.suffix.lower() == ".npz":
        with open_atomic(path, option) as stream:
            write_npz(stream, table.arrays)
    else:
        write_atomic(path, csv_chunks(table), option)
    _message(f"wrote {path}")


SpecArgument = Annotated[
    Path,
    typer.Argument(
        help="The YAML spec file; - reads it from standard input.",
        show_default=False,
        metavar="SPEC",
    ),
]
AllowOutsideOption = Annotated[
    bool,
    typer.Option(
        "--allow-outside",
        help="Allow task.path.csv outside the spec's folder (as task.path.allow_outside: true).",
    ),
]
OutputOption = Annotated[
    Path | None,
    typer.Option(
        "--output",
        "-o",
        metavar="FILE",
        help="Write the report to FILE (atomically) instead of stdout.",
    ),
]


def _report_format(value: str) -> ReportFormat:
    """The --format word: text, markdown (or md) or json, any case."""
    try:
        return ReportFormat(value)
    except ValueError:
        raise typer.BadParameter(f"{value!r}: must be text, markdown (or md) or json") from None


FormatOption = Annotated[
    ReportFormat | None,
    typer.Option(
        "--format",
        "-f",
        parser=_report_format,
        metavar="text|markdown|md|json",
        help="Report format; default: from the -o suffix (.json, .md), else text tables.",
    ),
]
PlotOption = Annotated[
    Path | None,
    typer.Option(
        "--plot",
        metavar="DIR",
        help="Also draw the report's figures into DIR (created if missing); the Markdown and "
        "JSON reports list them. Needs matplotlib: pip install 'preloadcli[plot]'.",
    ),
]
PlotFormatOption = Annotated[
    PlotFormat,
    typer.Option("--plot-format", help="File format of the --plot figures.", case_sensitive=False),
]


def _plot_start(folder: Path | None) -> None:
    """Before any work: fail (exit 2) if --plot is given without matplotlib; create DIR."""
    if folder is None:
        return
    from preloadcli.reports.plots import plot_folder, require_matplotlib

    require_matplotlib()
    plot_folder(folder)


Progress = Callable[[int, int], None]


def _with_figures(
    report: ReportType,
    folder: Path | None,
    output: Path | None,
    draw: Callable[[Any, Path, Progress], list[Path]],
) -> ReportType:
    """With --plot DIR: ``draw(plots, DIR, progress)`` the figures (a progress bar on stderr)
    and list them in the report, relative to the report's folder when -o is given."""
    if folder is None:
        return report
    from preloadcli.reports import plots

    paths: list[Path] = _progress("drawing figures", lambda bar: draw(plots, folder, bar))
    for path in paths:
        _message(f"wrote {path}")
    if output is None:
        links = [path.as_posix() for path in paths]
    else:
        where = output.parent if str(output.parent) else Path(".")
        links = [Path(os.path.relpath(path, where)).as_posix() for path in paths]
    return cast(ReportType, report.model_copy(update={"figures": links}))


def _long_evaluation(loaded: Any, description: str, *, counted: bool) -> Any:
    """A progress bar on stderr for a task of many poses (silent off a terminal), else nothing.

    ``counted``: the evaluation reports its progress (``bar.update``), and the description ends
    in the exact count it reports; else the bar pulses beside the estimated count ("about").
    """
    from contextlib import nullcontext

    from preloadcli.reports.progress import LONG_EVALUATION_POSES, ProgressBar, estimated_poses

    estimate = estimated_poses(loaded.spec)
    if estimate <= LONG_EVALUATION_POSES:
        return nullcontext()
    terminal = sys.stderr.isatty()
    if counted:
        return ProgressBar(description, sys.stderr, terminal=terminal, counting="poses")
    return ProgressBar(f"{description} about {estimate:,} poses", sys.stderr, terminal=terminal)


def _progress(description: str, work: Callable[[Progress], Any]) -> Any:
    """Run ``work(progress)`` with a progress bar on stderr (silent off a terminal)."""
    from preloadcli.reports.progress import ProgressBar

    with ProgressBar(description, sys.stderr, terminal=sys.stderr.isatty()) as bar:
        return work(bar.update)


def _radius_sweep(
    loaded: Any, method: Method | None, objective: Objective | None, certify: bool
) -> Any:
    """For a disk workspace, the preload against radius (Table 3), per orientation."""
    from preloadcli.analysis.sweep import radius_sweep

    workspace = loaded.spec.task.workspace
    if workspace is None or workspace.disk is None:
        return None
    sweep = _progress(
        "preload against radius",
        lambda progress: radius_sweep(
            loaded, method=method, objective=objective, certify=certify, progress=progress
        ),
    )
    for failure in sweep.failures:
        _message(f"preload against radius: no solution for the circle of {failure}")
    return sweep


MaxBoxesOption = Annotated[
    int | None,
    typer.Option(
        "--max-boxes",
        min=1,
        metavar="N",
        help="Certifier budget: most boxes to evaluate (default analysis.certify.max_boxes).",
    ),
]
TimeLimitOption = Annotated[
    float | None,
    typer.Option(
        "--time-limit",
        min=0.001,
        metavar="S",
        help="Certifier budget: most seconds for the whole certification, refinement and "
        "proof together (default analysis.certify.time_limit).",
    ),
]
MaxMemoryOption = Annotated[
    str | None,
    typer.Option(
        "--max-memory",
        metavar="SIZE",
        help='Certifier budget: most memory it may hold, such as "300MB" or "2GiB" (default '
        "analysis.certify.max_memory); reaching it ends the proof undecided.",
    ),
]


def _budget(
    loaded: Any, max_boxes: int | None, time_limit: float | None, max_memory: str | None = None
) -> Any:
    """The certifier's budget of a command (its deadline starts now), with a progress line on
    standard error when that is a terminal."""
    from preloadcli.analysis.certification import budget_of
    from preloadcli.reports.progress import CertifierProgress
    from preloadcli.spec.units import parse_bytes

    memory = None
    if max_memory is not None:
        try:
            memory = parse_bytes(max_memory)
        except ValueError as error:
            raise OptionError("max_memory", max_memory, str(error)) from None
    from preloadcli.analysis.model import robot_of

    unit = robot_of(loaded.spec).architecture.effort_unit
    progress = CertifierProgress(sys.stderr, terminal=sys.stderr.isatty(), unit=unit)
    return budget_of(
        loaded.spec,
        max_boxes=max_boxes,
        time_limit=time_limit,
        max_memory=memory,
        progress=progress,
    )


def _interrupted(result: Any) -> bool:
    """Whether the certifier was interrupted (Ctrl-C): the command then exits 130."""
    certification = getattr(result, "certification", None)
    return certification is not None and certification.certificate.exhausted == "interrupted"


def _certificate_messages(report: Any, result: Any) -> None:
    """The certifier's run on stderr (a report holds no timings), and one line for a
    certificate that is not a proof."""
    certificate = report.certificate
    if certificate is None:
        return
    run = result.certification.certificate
    rate = run.boxes / run.seconds if run.seconds > 0 else 0.0
    share = run.enclosure_seconds / run.seconds if run.seconds > 0 else 0.0
    design = getattr(result, "certified_design", None)
    found = "" if design is None else f"certified design in {design.seconds:.2f} s; "
    _message(
        f"certifier: {found}{run.boxes} boxes in {run.seconds:.2f} s ({rate:.3g} boxes/s, "
        f"{100 * share:.0f} % in interval enclosures): {certificate.status}"
    )
    if certificate.status == "certified":
        return
    unit = report.effort_unit
    if certificate.status == "backlash" and certificate.counterexample.kind != "effort":
        from preloadcli.reports.markdown import limit_text

        x = certificate.counterexample
        _message(
            f"a limit is exceeded: the certifier found {limit_text(x, unit)} at "
            f"{_pose_words(x.pose)}: {x.where}"
        )
        return
    if certificate.status == "backlash":
        x = certificate.counterexample
        _message(
            f"backlash: the certifier found actuator {x.actuator} at {x.force:.6g} {unit} at "
            f"{_pose_words(x.pose)} (below {-report.epsilon + report.limits.margin:g} {unit}): "
            f"{x.where}"
        )
        return
    why = ", ".join(certificate.reasons) or "unproven boxes"
    budget = f"; raise {certificate.raise_budget}" if certificate.raise_budget else ""
    _message(
        f"undecided: {certificate.undecided_boxes} boxes could be proven neither way ({why})"
        f"{budget}; {100 * certificate.proven_share:.1f} % of the task-and-tolerance volume is "
        "proven; the design is not certified"
    )
    if certificate.worst_box is not None:
        _message(f"what would decide the worst undecided box: {certificate.worst_box.advice}")


def _pose_words(pose: Any) -> str:
    x, y, theta = pose
    import math

    return f"({x * 1e3:.3f} mm, {y * 1e3:.3f} mm, {math.degrees(theta):.3f} deg)"


@app.command(short_help="Required spring preloads, assembly angles and backlash margin.")
def solve(
    spec: SpecArgument,
    output: OutputOption = None,
    report_format: FormatOption = None,
    method: Annotated[
        Method | None,
        typer.Option(
            "--method",
            help="robust: the exact minimum preload over every pose and actuator; paper: the "
            "paper's algorithm (Sec. 4, Eq. 31). Overrides the spec's method (which defaults "
            "to robust).",
        ),
    ] = None,
    objective: Annotated[
        Objective | None,
        typer.Option(
            "--objective",
            help="What the robust method minimises: the springs' elastic energy at the home "
            "pose, the largest preload, or their sum. Default: the spec's objective.",
        ),
    ] = None,
    psi: Annotated[
        PsiMode | None,
        typer.Option(
            "--psi",
            help="Spring angles along the path: exact kinematics (default) or the diagnostic "
            "forward-Euler integration of Eq. 9 that reproduces the paper's published numbers.",
        ),
    ] = None,
    steps: Annotated[
        int | None,
        typer.Option(
            "--steps", min=2, metavar="N", help="Euler steps along the path for --psi integrated."
        ),
    ] = None,
    certify: Annotated[
        bool,
        typer.Option(
            "--certify/--no-certify",
            help="Certify the design over the continuous task and the spec's tolerances "
            "(default): the robust method refines its sampled optimum until it is proven; "
            "--no-certify keeps the sampled optimum, whose verdict holds at the sampled poses "
            "only.",
        ),
    ] = True,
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
    does not or no preload exists, 2 on bad input, 3 on a solver failure.
    """

    def body() -> int:
        from preloadcli.analysis import solve as solve_spec
        from preloadcli.reports.convert import infeasible_report, solve_report

        loaded = _load(spec, allow_outside, "solve")
        if steps is not None and psi is not PsiMode.integrated:
            raise SpecError("--steps: applies to --psi integrated only")
        _check_outputs([("--output", output)], _inputs(spec, loaded), ("--plot", plot))
        _choose_format(output, report_format)
        _plot_start(plot)
        try:
            with _long_evaluation(loaded, "solving over", counted=False):
                result = solve_spec(
                    loaded,
                    method=method,
                    objective=objective,
                    psi_mode=psi,
                    steps=steps,
                    certify=certify,
                    budget=_budget(loaded, max_boxes, time_limit, max_memory),
                )
        except InfeasibleError as error:  # a report that says so, for scripts and CI
            _emit(infeasible_report(loaded.spec, str(error)), output, report_format)
            raise
        sweep = None if plot is None else _radius_sweep(loaded, method, objective, certify)
        report = _with_figures(
            solve_report(result),
            plot,
            output,
            lambda plots, folder, progress: plots.solve_figures(
                result, folder, sweep=sweep, fmt=plot_format, progress=progress
            ),
        )
        _emit(report, output, report_format)
        _certificate_messages(report, result)
        for warning in report.limits.warnings:
            _message(f"warning: {warning}")
        for reason in report.reasons:
            _message(f"the solved design does not pass: {reason}")
        if not report.backlash_free and report.method is Method.paper:
            _message(
                "the paper's method is a heuristic and falls short here: --method robust "
                "computes the exact minimum"
            )
        if _interrupted(result):
            return 130
        return 0 if report.passed else 1

    _run(body, spec)


@app.command(short_help="Verify a design over a path or a workspace, certified by default.")
def check(
    spec: SpecArgument,
    preloads: Annotated[
        str | None,
        typer.Option(
            "--preloads",
            "-p",
            metavar="T1,T2,T3|REPORT.json",
            help="Spring torques at the home pose in N m (units allowed: '0.6 N*m,...'), or a "
            "solve report whose preloads and home pose are used. Default: the spec's design.",
        ),
    ] = None,
    output: OutputOption = None,
    report_format: FormatOption = None,
    margin_map: Annotated[
        Path | None,
        typer.Option(
            "--map",
            metavar="FILE",
            help="Write a workspace's margin map (the margin and forces at every grid pose) to "
            "FILE: CSV, or NumPy arrays for a .npz name (numpy.load reads them).",
        ),
    ] = None,
    forces_file: Annotated[
        Path | None,
        typer.Option(
            "--forces",
            metavar="FILE",
            help="Write a path's actuator forces (worst admissible wrench and each case) and "
            "spring torques at every pose to FILE: CSV, or NumPy arrays for a .npz name.",
        ),
    ] = None,
    monte_carlo: Annotated[
        int,
        typer.Option(
            "--monte-carlo",
            min=0,
            metavar="N",
            help="Also sample N admissible wrenches at every pose and solve Eq. 20 directly: an "
            "independent check of the closed-form worst case.",
        ),
    ] = 0,
    seed: Annotated[
        int, typer.Option("--seed", help="Seed of --monte-carlo and --tolerance-samples.")
    ] = 0,
    certify: Annotated[
        bool,
        typer.Option(
            "--certify/--no-certify",
            help="Prove the verdict over the continuous task (every pose between the samples, "
            "a workspace's whole area and orientation range) and every robot within the spec's "
            "tolerances, by interval branch and bound (default): certified (exit 0), backlash "
            "with a counterexample (1) or undecided (1). --no-certify gives the sampled "
            "verdict: at the sampled poses, and on analysis.tolerance_samples manufactured "
            "robots of a spec with tolerances.",
        ),
    ] = True,
    tolerance_samples: Annotated[
        int | None,
        typer.Option(
            "--tolerance-samples",
            min=0,
            metavar="N",
            help="Check N manufactured robots drawn within the spec's tolerances (seeded) at "
            "the sampled poses; any in backlash fails the design. Default: "
            "analysis.tolerance_samples with --no-certify on a spec with tolerances, else none "
            "(the certificate covers them); 0: the nominal robot only.",
        ),
    ] = None,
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
        import dataclasses

        from preloadcli import analysis
        from preloadcli.reports.convert import check_report, margin_map_table, path_forces_table

        loaded = _load(spec, allow_outside, "check")
        report_file = None
        if preloads is not None and (
            preloads.strip().lower().endswith(".json") or Path(preloads).exists()
        ):
            report_file = Path(preloads)
        if margin_map is not None and loaded.spec.task.workspace is None:
            raise SpecError("--map: a margin map needs a task.workspace")
        if forces_file is not None and loaded.spec.task.workspace is not None:
            raise SpecError(
                "--forces: per-pose forces are written for a path; a workspace's margins at "
                "every grid pose are its margin map (--map FILE)"
            )
        inputs = _inputs(spec, loaded)
        if report_file is not None:
            inputs.append(("the --preloads report", report_file))
        _check_outputs(
            [("--output", output), ("--map", margin_map), ("--forces", forces_file)],
            inputs,
            ("--plot", plot),
        )
        _choose_format(output, report_format)
        _plot_start(plot)
        design = None
        if preloads is not None:
            if report_file is not None:
                design = analysis.preloads_from_report(report_file)
            else:
                design = dataclasses.replace(
                    analysis.preloads_from_text(preloads), source="the --preloads option"
                )
        elif loaded.spec.design is None:
            raise SpecError(
                "design: missing; give --preloads T1,T2,T3 (or a solve report .json) or a "
                "design section with preloads or assembly_angles"
            )
        with _long_evaluation(loaded, "checking", counted=True) as bar:
            result = analysis.check(
                loaded,
                design,
                monte_carlo=monte_carlo,
                seed=seed,
                progress=None if bar is None else bar.update,
                certify=certify,
                tolerance_samples=tolerance_samples,
                budget=_budget(loaded, max_boxes, time_limit, max_memory),
            )
        if margin_map is not None:
            _write_table(margin_map, margin_map_table(result), "--map")
        if forces_file is not None:
            from preloadcli.analysis.forces import path_forces

            _write_table(forces_file, path_forces_table(path_forces(result)), "--forces")
        for note in result.notes:
            if note.startswith("Warning:"):
                _message(note)
        report = _with_figures(
            check_report(result),
            plot,
            output,
            lambda plots, folder, progress: plots.check_figures(
                result, folder, fmt=plot_format, progress=progress
            ),
        )
        _emit(report, output, report_format)
        if report.monte_carlo is not None and not report.monte_carlo.sound:
            _message("internal error: Monte Carlo found a force below the closed-form worst case")
            return 3
        _certificate_messages(report, result)
        for warning in report.limits.warnings:
            _message(f"warning: {warning}")
        unit = report.effort_unit
        for event in report.backlash:
            _message(
                f"backlash possible: actuator {event.actuator} reaches {event.force:.4f} {unit} "
                f"(below -{report.epsilon:g} {unit}) under {event.under}"
            )
        for reason in report.reasons:
            if not reason.startswith("backlash possible"):  # said per actuator above
                _message(f"the design does not pass: {reason}")
        if _interrupted(result):
            return 130
        return 0 if report.passed else 1

    _run(body, spec)


def _quantity_option(text: str | None, dimension: str, option: str) -> float | None:
    """An option value with a unit ("0.5 mm", "-20 deg") in SI; SpecError naming the option."""
    if text is None:
        return None
    from preloadcli.spec import parse_quantity

    try:
        return parse_quantity(text.strip(), dimension)
    except ValueError as error:
        raise SpecError(f"{option} {text!r}: {error}") from None


@app.command(short_help="Force ellipses, conditioning and singularity along the task.")
def statics(
    spec: SpecArgument,
    output: OutputOption = None,
    report_format: FormatOption = None,
    warn_condition: Annotated[
        float,
        typer.Option(
            "--warn-condition",
            metavar="C",
            help="Warn on stderr at task poses where the condition number of J^T (SI units) "
            "reaches C. In SI the best attainable value is about 1/platform_radius.",
        ),
    ] = 1e3,
    locate_singularity: Annotated[
        bool,
        typer.Option(
            "--locate-singularity",
            help="Also scan the robot's whole reachable workspace (a grid over the base "
            "triangle, every leg reaching) at one orientation for the pose where the smallest "
            "singular value of J^T is least, and report it: a start for a path towards a "
            "singularity.",
        ),
    ] = False,
    resolution: Annotated[
        str | None,
        typer.Option(
            "--resolution",
            metavar="LENGTH",
            help="Grid spacing of --locate-singularity, with a unit ('0.5 mm'); "
            "default base_radius / 400.",
        ),
    ] = None,
    orientation: Annotated[
        str | None,
        typer.Option(
            "--orientation",
            metavar="ANGLE",
            help="Platform orientation of --locate-singularity, with a unit ('-20 deg'); "
            "default the task's home pose orientation.",
        ),
    ] = None,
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
        from preloadcli.analysis.studies import statics_study
        from preloadcli.reports.convert import statics_report

        if not locate_singularity and (resolution is not None or orientation is not None):
            raise SpecError("--resolution and --orientation: apply to --locate-singularity only")
        step = _quantity_option(resolution, "length", "--resolution")
        theta = _quantity_option(orientation, "angle", "--orientation")
        loaded = _load(spec, allow_outside, "statics")
        _check_outputs([("--output", output)], _inputs(spec, loaded), ("--plot", plot))
        _choose_format(output, report_format)
        _plot_start(plot)
        result = statics_study(
            loaded,
            condition_threshold=warn_condition,
            locate_singularity=locate_singularity,
            singularity_resolution=step,
            singularity_orientation=theta,
        )
        report = _with_figures(
            statics_report(result),
            plot,
            output,
            lambda plots, folder, progress: plots.statics_figures(
                result, folder, fmt=plot_format, progress=progress
            ),
        )
        _emit(report, output, report_format)
        near = result.near_singular
        if near.any():
            worst = int(result.actuators.condition_number.argmax())
            _message(
                f"warning: {int(near.sum())} of {len(near)} task poses come near a singularity "
                f"(cond(J^T) >= {warn_condition:g}); worst cond(J^T) = "
                f"{result.actuators.condition_number[worst]:.4g} at task pose {worst + 1}"
            )
        return 0

    _run(body, spec)


@app.command(short_help="Stiffness with and without flexures, SPI 1-4 along the task.")
def stiffness(
    spec: SpecArgument,
    output: OutputOption = None,
    report_format: FormatOption = None,
    vertex_map: Annotated[
        VertexMap | None,
        typer.Option(
            "--vertex-map",
            help="Vertex-velocity transformation of the homogeneous stiffness: the paper's Eqs. "
            "40-41 (undefined at two orientations) or the least-squares one (defined "
            "everywhere). SPI 2 and 3 do not depend on it. Default: the paper's where it is "
            "defined at every task pose, else the least-squares one (a note says so).",
        ),
    ] = None,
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
        from preloadcli.analysis.studies import stiffness_study
        from preloadcli.reports.convert import stiffness_report

        loaded = _load(spec, allow_outside, "stiffness")
        _check_outputs([("--output", output)], _inputs(spec, loaded), ("--plot", plot))
        _choose_format(output, report_format)
        _plot_start(plot)
        result = stiffness_study(loaded, vertex_map=vertex_map)
        report = _with_figures(
            stiffness_report(result),
            plot,
            output,
            lambda plots, folder, progress: plots.stiffness_figures(
                result, folder, fmt=plot_format, progress=progress
            ),
        )
        _emit(report, output, report_format)
        return 0

    _run(body, spec)


JobsOption = Annotated[
    int | None,
    typer.Option(
        "--jobs",
        "-j",
        min=1,
        metavar="N",
        help="Local worker processes (started by forkserver, or spawn); default the core count; "
        "1 runs in this process.",
    ),
]
SchedulerOption = Annotated[
    str | None,
    typer.Option(
        "--scheduler",
        metavar="ADDRESS",
        help="Run on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786) instead "
        "of local workers; results stream back as they finish. Needs the dask extra: pip "
        "install 'preloadcli[dask]'.",
    ),
]
TimeoutOption = Annotated[
    float,
    typer.Option(
        "--timeout",
        min=0.001,
        metavar="S",
        help="Most seconds one task (a spec, a design) may run; past it the task is recorded as "
        "an error (timeout) and the others go on.",
    ),
]
RetriesOption = Annotated[
    int,
    typer.Option(
        "--retries",
        min=0,
        metavar="N",
        help="Run a task whose worker died (or that crashed) again up to N times before "
        "recording it as an error.",
    ),
]


def _execution(jobs: int | None, scheduler: str | None, timeout: float, retries: int) -> Any:
    """Where the tasks run: SpecError for --jobs with --scheduler; OptionError from the rest."""
    from preloadcli.runs.executors import Execution

    if scheduler is not None and jobs is not None:
        raise SpecError("--jobs: applies to local workers, not with --scheduler")
    return Execution(jobs=jobs, scheduler=scheduler, timeout=timeout, retries=retries)


@app.command(short_help="Solve or check many specs in parallel; summary, JSON, JUnit for CI.")
def batch(
    paths: Annotated[
        list[str],
        typer.Argument(
            metavar="PATH...",
            show_default=False,
            help="Spec files, folders (their *.yaml and *.yml, recursively) and glob patterns.",
        ),
    ],
    mode: Annotated[
        BatchMode,
        typer.Option(
            "--mode",
            help="auto: check where a spec has a design section, else solve.",
            case_sensitive=False,
        ),
    ] = BatchMode.auto,
    certify: Annotated[
        bool,
        typer.Option(
            "--certify/--no-certify",
            help="Certify each spec's design over the continuous task and the spec's tolerances, "
            "as solve and check do (default); --no-certify gives each the sampled verdict: at "
            "the sampled poses, and on analysis.tolerance_samples manufactured robots of a spec "
            "with tolerances (labelled sampled in the table, JSON and JUnit).",
        ),
    ] = True,
    jobs: JobsOption = None,
    scheduler: SchedulerOption = None,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    retries: RetriesOption = DEFAULT_RETRIES,
    json_file: Annotated[
        Path | None, typer.Option("--json", metavar="FILE", help="Write a JSON summary to FILE.")
    ] = None,
    junit_file: Annotated[
        Path | None,
        typer.Option(
            "--junit", metavar="FILE", help="Write JUnit XML (one test per spec) to FILE."
        ),
    ] = None,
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
        from preloadcli.reports.batch import render_junit, render_summary
        from preloadcli.reports.convert import batch_report
        from preloadcli.reports.output import to_json, write_atomic
        from preloadcli.reports.progress import BatchProgress
        from preloadcli.runs.batch import discover_specs, run_batch

        execution = _execution(jobs, scheduler, timeout, retries)
        specs = discover_specs(paths)
        if json_file is not None or junit_file is not None:
            _check_outputs([("--json", json_file), ("--junit", junit_file)], _batch_inputs(specs))
        with BatchProgress(len(specs), sys.stderr, terminal=sys.stderr.isatty()) as progress:
            result = run_batch(
                specs, mode, progress=progress.advance, execution=execution, certify=certify
            )
        report = batch_report(result)
        sys.stdout.write(render_summary(report, rich=sys.stdout.isatty()))
        for entry in report.specs:
            if entry.verdict != "pass":
                for line in entry.message.splitlines():
                    _message(f"{entry.path}: {entry.verdict}: {line}")
        for option, target, render in (
            ("--json", json_file, to_json),
            ("--junit", junit_file, render_junit),
        ):
            if target is not None:
                write_atomic(target, render(report), option)
                _message(f"wrote {target}")
        if not report.complete:
            _message(
                f"interrupted: {len(report.specs)} of {len(report.specs) + len(report.not_run)} "
                "specs had finished"
            )
            return 130
        return report.totals.exit_code

    _run(body)


def _pairs(texts: list[str], option: str, example: str) -> list[tuple[str, str]]:
    """``KEY=VALUES`` options as (key, values) pairs; SpecError naming the option."""
    pairs = []
    for text in texts:
        key, equals, values = text.partition("=")
        if not equals or not key.strip() or not values.strip():
            raise SpecError(f"{option} {text!r}: must be KEY=VALUES, e.g. {option} {example}")
        pairs.append((key.strip(), values.strip()))
    return pairs


def _named(option: str, action: Callable[[], Any]) -> Any:
    """``action()``, its SpecError (about a key or a value) prefixed with the option."""
    try:
        return action()
    except OptionError:
        raise
    except SpecError as error:
        raise SpecError(f"{option} {error}") from None


def _table_format(output: Path | None, chosen: TableFormat | None) -> TableFormat:
    if chosen is not None:
        return chosen
    suffix = "" if output is None else output.suffix.lower()
    formats = {
        ".json": TableFormat.json,
        ".md": TableFormat.markdown,
        ".markdown": TableFormat.markdown,
        ".csv": TableFormat.csv,
        ".parquet": TableFormat.parquet,
        ".pq": TableFormat.parquet,
        "": TableFormat.text,
        ".txt": TableFormat.text,
        ".text": TableFormat.text,
    }
    if suffix not in formats:
        raise SpecError(
            f"--output {output}: cannot tell the format from {suffix!r}; name the file .json, "
            f".md, .txt, .csv or .parquet, or give --format {'|'.join(TableFormat)}"
        )
    return formats[suffix]


def _run_summary(what: str, count: int, seconds: float, execution: Any) -> None:
    """How long a run took, on stderr (the reports hold no timings)."""
    rate = count / seconds if seconds > 0 else 0.0
    _message(f"{count} {what} in {seconds:.2f} s ({rate:.3g}/s) on {execution.description}")


ObjectiveOption = Annotated[
    DesignObjective | None,
    typer.Option(
        "--objective",
        help="energy, max_torque or sum: least first (the robust method minimises the same); "
        "margin or spi1-spi4 (the least over the task): largest first. Default: the sweep "
        "section's, else the spec's objective.",
    ),
]
DesignMethodOption = Annotated[
    Method | None,
    typer.Option("--method", help="How each design is solved; default the spec's method."),
]
DesignCertifyOption = Annotated[
    bool,
    typer.Option(
        "--certify/--no-certify",
        help="Certify each design over the continuous task and the tolerances, as solve does "
        "(default); --no-certify: each design is the sampled optimum, its verdict at the "
        "sampled poses (and manufactured robots of a spec with tolerances), labelled sampled.",
    ),
]


@app.command(short_help="Solve and check every design of a full factorial of spec values.")
def sweep(
    spec: SpecArgument,
    vary: Annotated[
        list[str] | None,
        typer.Option(
            "--vary",
            metavar="KEY=VALUES",
            help="A dotted spec key and its values: START..STOP:N (N evenly spaced, units "
            "allowed: robot.leg_length=40mm..70mm:7, springs.stiffness=0.5..2N*m/rad:4) or "
            "v1,v2,v3; repeat for more keys (the last varies fastest). Default: the spec's "
            "sweep section (not used when --vary is given).",
        ),
    ] = None,
    objective: ObjectiveOption = None,
    method: DesignMethodOption = None,
    certify: DesignCertifyOption = True,
    jobs: JobsOption = None,
    scheduler: SchedulerOption = None,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    retries: RetriesOption = DEFAULT_RETRIES,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Write the report to FILE (atomically); the format follows the suffix: .json, "
            ".md, .txt, .csv, .parquet (needs pyarrow).",
        ),
    ] = None,
    table_format: Annotated[
        TableFormat | None,
        typer.Option(
            "--format",
            "-f",
            help="Report format; default from the -o suffix, else a text table.",
            case_sensitive=False,
        ),
    ] = None,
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
        import time

        from preloadcli.reports.convert import sweep_report
        from preloadcli.reports.progress import ProgressBar
        from preloadcli.reports.sweep import require_pyarrow
        from preloadcli.runs.sweep import run_sweep, sweep_parameters

        chosen = _table_format(output, table_format)
        if chosen is TableFormat.parquet:
            require_pyarrow()
            if output is None:
                raise SpecError("--format parquet: needs -o FILE (Parquet is binary)")
        execution = _execution(jobs, scheduler, timeout, retries)
        loaded = _load(spec, allow_outside, "sweep")
        _check_outputs([("--output", output)], _inputs(spec, loaded), ("--plot", plot))
        _plot_start(plot)
        if vary is None and loaded.spec.sweep is None:
            raise SpecError(
                "--vary: nothing to vary; give --vary KEY=VALUES (e.g. --vary "
                "robot.leg_length=40mm..70mm:7) or a sweep section in the spec"
            )
        given = None if vary is None else _pairs(vary, "--vary", "robot.leg_length=40mm..70mm:7")
        parameters = _named("--vary", lambda: sweep_parameters(loaded, given))
        total = 1
        for parameter in parameters:
            total *= len(parameter.values)
        start = time.perf_counter()
        with ProgressBar(
            f"preload sweep {total} designs", sys.stderr, terminal=sys.stderr.isatty(), total=total
        ) as bar:
            done = [0]

            def advance(index: int, outcome: Any) -> None:
                done[0] += 1
                bar.update(done[0], total)

            result = run_sweep(
                loaded,
                parameters,
                objective=objective,
                method=method,
                certify=certify,
                execution=execution,
                progress=advance,
            )
        _run_summary("designs", len(result.designs), time.perf_counter() - start, execution)
        report = result_report = sweep_report(result)
        report = _with_figures(
            report,
            plot,
            output,
            lambda plots, folder, progress: plots.sweep_figures(
                result_report, folder, fmt=plot_format, progress=progress
            ),
        )
        _write_sweep(report, chosen, output)
        if not report.complete:
            _message(f"interrupted: {report.totals.finished} of {report.totals.designs} designs")
            return 130
        errors = {"error", "solver_failure", "timeout"} & set(report.totals.failures)
        if errors:
            _message(f"designs ended in {', '.join(sorted(errors))}: see their rows")
            return 3
        return 0 if report.best is not None else 1

    _run(body, spec)


def _write_sweep(report: Any, chosen: TableFormat, output: Path | None) -> None:
    from preloadcli.reports.output import to_json, write_atomic
    from preloadcli.reports.sweep import render_sweep, sweep_csv, write_parquet

    if chosen is TableFormat.parquet:
        assert output is not None
        write_parquet(report, output)
        _message(f"wrote {output}")
        return
    text = {
        TableFormat.json: lambda: to_json(report),
        TableFormat.csv: lambda: sweep_csv(report),
        TableFormat.markdown: lambda: render_sweep(report, markdown=True),
        TableFormat.text: lambda: render_sweep(report),
    }[chosen]()
    if output is None:
        sys.stdout.write(text)
    else:
        write_atomic(output, text)
        _message(f"wrote {output}")


@app.command(short_help="Search free spec values for the best design (differential evolution).")
def synthesize(
    spec: SpecArgument,
    free: Annotated[
        list[str],
        typer.Option(
            "--free",
            metavar="KEY=LO..HI",
            help="A dotted spec key and its bounds, units allowed "
            "(robot.leg_length=40mm..70mm); repeat for more keys.",
        ),
    ],
    objective: ObjectiveOption = None,
    method: DesignMethodOption = None,
    certify: DesignCertifyOption = True,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of the search.")] = 0,
    generations: Annotated[
        int,
        typer.Option("--generations", min=1, metavar="N", help="Most generations after the first."),
    ] = 20,
    population: Annotated[
        int,
        typer.Option("--population", min=5, metavar="N", help="Designs per generation."),
    ] = 15,
    jobs: JobsOption = None,
    scheduler: SchedulerOption = None,
    timeout: TimeoutOption = DEFAULT_TIMEOUT,
    retries: RetriesOption = DEFAULT_RETRIES,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Write the report to FILE (.json, .md, .txt); a .yaml or .yml FILE gets the "
            "best design as a full spec instead (preload solve FILE reproduces it).",
        ),
    ] = None,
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
        import time

        from preloadcli.reports.convert import synthesis_report
        from preloadcli.reports.progress import ProgressBar
        from preloadcli.runs.synthesis import free_parameters
        from preloadcli.runs.synthesis import synthesize as search

        writes_spec = output is not None and output.suffix.lower() in (".yaml", ".yml")
        chosen = None if writes_spec else _choose_format(output, report_format)
        execution = _execution(jobs, scheduler, timeout, retries)
        loaded = _load(spec, allow_outside, "synthesize")
        _check_outputs([("--output", output)], _inputs(spec, loaded), ("--plot", plot))
        _plot_start(plot)
        pairs = _pairs(free, "--free", "robot.leg_length=40mm..70mm")
        parameters = _named("--free", lambda: free_parameters(loaded, pairs))
        start = time.perf_counter()
        budget = population * (generations + 1)
        with ProgressBar(
            f"preload synthesize (at most {budget} designs)",
            sys.stderr,
            terminal=sys.stderr.isatty(),
            total=budget,
        ) as bar:
            result = search(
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
        _run_summary("designs", result.evaluations, time.perf_counter() - start, execution)
        report = result_report = synthesis_report(result)
        report = _with_figures(
            report,
            plot,
            output,
            lambda plots, folder, progress: plots.synthesis_figures(
                result_report, folder, fmt=plot_format, progress=progress
            ),
        )
        _write_synthesis(report, chosen, output, _source_text(loaded))
        if not report.complete:
            _message(f"interrupted after {report.evaluations} designs: the best so far")
            return 130
        if not report.best.passed:
            _message("no design that passes was found within the bounds and the budget")
        return 0 if report.best.passed else 1

    _run(body, spec)


def _source_text(loaded: Any) -> str | None:
    """The text of the spec file (None for standard input or an unreadable file)."""
    try:
        return Path(loaded.path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def _write_synthesis(
    report: Any, chosen: ReportFormat | None, output: Path | None, source: str | None
) -> None:
    from preloadcli.reports.output import to_json, write_atomic
    from preloadcli.reports.sweep import best_spec_yaml, render_synthesis

    if chosen is None:  # a .yaml file: the best design's spec
        assert output is not None
        if report.best.spec is None:
            raise SpecError(f"--output {output}: the best design has no valid spec to write")
        text = best_spec_yaml(report, source)
    elif chosen is ReportFormat.json:
        text = to_json(report)
    else:
        text = render_synthesis(report, markdown=chosen is ReportFormat.markdown)
    if output is None:
        sys.stdout.write(text)
    else:
        write_atomic(output, text)
        _message(f"wrote {output}")


@app.command(name="init", short_help="Write a commented template spec that solves as written.")
def init_spec(
    file: Annotated[
        Path | None,
        typer.Argument(
            metavar="[FILE]", show_default=False, help="Where to write; default stdout."
        ),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite FILE if it exists.")] = False,
) -> None:
    """Write a template spec, every key explained with its units and allowed values in comments.

    It loads and solves as written (the paper's Sec. 6.2.1 robot on a 10 mm circle). Exit 0, or
    2 when FILE exists (unless --force) or cannot be written.
    """

    def body() -> int:
        from importlib.resources import files

        from preloadcli.reports.output import write_atomic

        text = files("preloadcli.templates").joinpath("spec.yaml").read_text(encoding="utf-8")
        if file is None:
            sys.stdout.write(text)
            return 0
        if (file.exists() or file.is_symlink()) and not force:
            raise SpecError(f"FILE {file}: exists already; give --force to overwrite it")
        _check_outputs([("FILE", file)], [])
        write_atomic(file, text, "FILE")
        _message(f"wrote {file}; run: preload solve {file}")
        return 0

    _run(body)


@app.command()
def schema(
    report: Annotated[
        ReportKind | None,
        typer.Option(
            "--report",
            help="Print the JSON Schema of this command's JSON report instead of the spec's.",
        ),
    ] = None,
) -> None:
    """Print the JSON Schema of a spec (for editor validation), or of a report (--report)."""

    def body() -> int:
        import json

        from preloadcli.reports.schema import report_schema, spec_schema

        document = spec_schema() if report is None else report_schema(report)
        sys.stdout.write(json.dumps(document, indent=2) + "\n")
        return 0

    _run(body)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"preloadcli {__version__}")
        raise typer.Exit(0)


@app.callback()
def main_options(
    version: Annotated[
        bool,
        typer.Option(
            "--version", "-V", callback=_version, is_eager=True, help="Print the version."
        ),
    ] = False,
) -> None:
    """Design and verify preloaded torsional springs for backlash-free 3-PRR robots."""


def main() -> None:
    """Console-script entry point: any exception the commands did not turn into an exit code
    is an internal error (exit 3, one line)."""
    try:
        app()
    except Exception as error:
        _internal_error(error)
        sys.exit(3)
