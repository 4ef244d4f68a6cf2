"""What the commands show: reports on standard output or in a file, figures, side tables,
progress bars and the messages on standard error.

Reports go to standard output (or ``-o FILE``, written atomically); messages go to standard
error. Nothing here computes: it renders what :mod:`preloadcli.api` returned.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, cast

from preloadcli.cli.app import message
from preloadcli.cli.options import report_format_of
from preloadcli.commands import INTERRUPTED
from preloadcli.errors import UsageError
from preloadcli.vocabulary import (
    CertificateStatus,
    FailureReason,
    Method,
    ReportFormat,
    TableFormat,
    Verdict,
)

if TYPE_CHECKING:
    from pydantic import BaseModel

    from preloadcli.analysis.sweep import RadiusSweep
    from preloadcli.commands import CheckRun, SolveOptions, SolveRun
    from preloadcli.reports.models import (
        BatchReport,
        CheckReport,
        Report,
        SolveReport,
        SynthesisReport,
    )
    from preloadcli.spec import LoadedSpec

ReportType = TypeVar("ReportType", bound="BaseModel")
Progress = Callable[[int, int], None]


def load(spec: Path, allow_outside: bool, command: str = "") -> LoadedSpec:
    """Load the spec (SpecError on bad input) and print its warnings on stderr; a command other
    than sweep says that it leaves the spec's sweep section aside."""
    from preloadcli.spec import load_spec

    loaded = load_spec(spec, allow_outside=allow_outside)
    for warning in loaded.warnings:
        message(f"warning: {warning}")
    if command and command != "sweep" and loaded.spec.sweep is not None:
        message(
            f"note: the spec's sweep section is for preload sweep; {command} uses the spec as "
            "written"
        )
    return loaded


def check_outputs(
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


def prepare(
    spec: Path,
    loaded: LoadedSpec,
    outputs: list[tuple[str, Path | None]],
    plot: Path | None,
    output_format: tuple[Path | None, ReportFormat | None] | None,
    inputs: list[tuple[str, Path]] | None = None,
) -> None:
    """Before any work on a spec: the outputs can be written and overwrite no file the run
    reads (:func:`check_outputs`), the report's format is known (``output_format``: -o FILE
    and --format), and with --plot matplotlib is there and DIR is made (:func:`plot_start`)."""
    from preloadcli import commands

    read = commands.input_files(spec, loaded) + (inputs or [])
    check_outputs(outputs, read, ("--plot", plot))
    if output_format is not None:
        report_format_of(*output_format)
    plot_start(plot)


def plot_start(folder: Path | None) -> None:
    """Before any work: fail (exit 2) if --plot is given without matplotlib; create DIR."""
    if folder is None:
        return
    from preloadcli.reports.plots import plot_folder, require_matplotlib

    require_matplotlib()
    plot_folder(folder)


def _columns() -> int:
    """Width of text tables off a terminal: $COLUMNS if set, else 120."""
    try:
        return max(60, int(os.environ.get("COLUMNS", "120")))
    except ValueError:
        return 120


def write_text(text: str, output: Path | None) -> None:
    """``text`` to standard output, or to ``output`` atomically (saying so)."""
    from preloadcli.reports.output import write_atomic

    if output is None:
        sys.stdout.write(text)
    else:
        write_atomic(output, text)
        message(f"wrote {output}")


def emit(report: Report, output: Path | None, chosen: ReportFormat | None) -> None:
    """Render the report and write it to ``output`` (atomically) or standard output."""
    from preloadcli.reports.output import render

    terminal = output is None and sys.stdout.isatty()
    text = render(
        report,
        report_format_of(output, chosen),
        width=None if terminal else _columns(),
        color=terminal,
    )
    write_text(text, output)


def write_table(path: Path, table: Any, option: str) -> None:
    """A per-pose side output: NumPy arrays for a .npz name, else CSV (atomically)."""
    from preloadcli.reports.output import open_atomic, write_atomic
    from preloadcli.reports.tables import csv_chunks, write_npz

    if path.suffix.lower() == ".npz":
        with open_atomic(path, option) as stream:
            write_npz(stream, table.arrays)
    else:
        write_atomic(path, csv_chunks(table), option)
    message(f"wrote {path}")


def with_figures(
    report: ReportType,
    folder: Path | None,
    output: Path | None,
    draw: Callable[[Path, Progress], list[Path]],
) -> ReportType:
    """With --plot DIR: ``draw(DIR, progress)`` the figures (a progress bar on stderr) and list
    them in the report, relative to the report's folder when -o is given."""
    if folder is None:
        return report
    paths: list[Path] = progress("drawing figures", lambda bar: draw(folder, bar))
    for path in paths:
        message(f"wrote {path}")
    if output is None:
        links = [path.as_posix() for path in paths]
    else:
        where = output.parent if str(output.parent) else Path(".")
        links = [Path(os.path.relpath(path, where)).as_posix() for path in paths]
    return cast(ReportType, report.model_copy(update={"figures": links}))


def long_evaluation(loaded: LoadedSpec, description: str, *, counted: bool) -> Any:
    """A progress bar on stderr for a task of many poses (silent off a terminal), else nothing.

    ``counted``: the evaluation reports its progress (``bar.update``), and the description ends
    in the exact count it reports; else the bar pulses beside the estimated count ("about").
    """
    from preloadcli.reports.progress import LONG_EVALUATION_POSES, ProgressBar, estimated_poses

    estimate = estimated_poses(loaded.spec)
    if estimate <= LONG_EVALUATION_POSES:
        return nullcontext()
    terminal = sys.stderr.isatty()
    if counted:
        return ProgressBar(description, sys.stderr, terminal=terminal, counting="poses")
    return ProgressBar(f"{description} about {estimate:,} poses", sys.stderr, terminal=terminal)


def progress(description: str, work: Callable[[Progress], Any]) -> Any:
    """Run ``work(progress)`` with a progress bar on stderr (silent off a terminal)."""
    from preloadcli.reports.progress import ProgressBar

    with ProgressBar(description, sys.stderr, terminal=sys.stderr.isatty()) as bar:
        return work(bar.update)


@contextmanager
def counted(description: str, total: int) -> Iterator[Any]:
    """A progress bar of ``total`` steps on stderr (silent off a terminal)."""
    from preloadcli.reports.progress import ProgressBar

    with ProgressBar(description, sys.stderr, terminal=sys.stderr.isatty(), total=total) as bar:
        yield bar


@contextmanager
def designs_progress(description: str, total: int) -> Iterator[Callable[[int, Any], None]]:
    """A progress bar of ``total`` designs on stderr; yields ``advance(index, outcome)``,
    called as each design finishes (in any order)."""
    with counted(description, total) as bar:
        done = [0]

        def advance(index: int, outcome: Any) -> None:
            done[0] += 1
            bar.update(done[0], total)

        yield advance


@contextmanager
def batch_progress(specs: int) -> Iterator[Callable[[Any], None]]:
    """A batch's progress on stderr, one line per finished spec; yields ``advance(outcome)``."""
    from preloadcli.reports.progress import BatchProgress

    with BatchProgress(specs, sys.stderr, terminal=sys.stderr.isatty()) as bar:
        yield bar.advance


def batch_outputs(report: BatchReport, json_file: Path | None, junit_file: Path | None) -> None:
    """A batch's summary table on stdout, what went wrong with each spec on stderr, and its
    JSON and JUnit files."""
    from preloadcli.reports.batch import render_junit, render_summary
    from preloadcli.reports.output import to_json, write_atomic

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


def certifier_progress(unit: str) -> Any:
    """The certifier's progress line on standard error when that is a terminal."""
    from preloadcli.reports.progress import CertifierProgress

    return CertifierProgress(sys.stderr, terminal=sys.stderr.isatty(), unit=unit)


def budget(
    loaded: LoadedSpec, max_boxes: int | None, time_limit: float | None, max_memory: str | None
) -> Any:
    """The certifier's budget of a command (its deadline starts now), with its progress line."""
    from preloadcli import commands
    from preloadcli.cli.options import memory_bytes

    return commands.certifier_budget(
        loaded,
        max_boxes=max_boxes,
        time_limit=time_limit,
        max_memory=memory_bytes(max_memory),
        progress_of=certifier_progress,
    )


def radius_sweep(loaded: LoadedSpec, options: SolveOptions) -> RadiusSweep | None:
    """For a disk workspace, the preload against radius (Table 3) with a progress bar, and a
    line for each circle without a solution."""
    from preloadcli import commands

    sweep = progress(
        "preload against radius", lambda bar: commands.radius_sweep(loaded, options, bar)
    )
    for failure in [] if sweep is None else sweep.failures:
        message(f"preload against radius: no solution for the circle of {failure}")
    return sweep


def certificate_messages(report: Any, result: Any) -> None:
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
    message(
        f"certifier: {found}{run.boxes} boxes in {run.seconds:.2f} s ({rate:.3g} boxes/s, "
        f"{100 * share:.0f} % in interval enclosures): {certificate.status}"
    )
    if certificate.status == CertificateStatus.certified:
        return
    unit = report.effort_unit
    x = certificate.counterexample
    if certificate.status == CertificateStatus.backlash and x.kind != "effort":
        from preloadcli.reports.markdown import limit_text

        message(
            f"a limit is exceeded: the certifier found {limit_text(x, unit)} at "
            f"{_pose_words(x.pose)}: {x.where}"
        )
        return
    if certificate.status == CertificateStatus.backlash:
        message(
            f"backlash: the certifier found actuator {x.actuator} at {x.force:.6g} {unit} at "
            f"{_pose_words(x.pose)} (below {-report.epsilon + report.limits.margin:g} {unit}): "
            f"{x.where}"
        )
        return
    from preloadcli.reports.captions import undecided_text

    message(f"undecided: {undecided_text(certificate)}; the design is not certified")
    if certificate.worst_box is not None:
        message(f"what would decide the worst undecided box: {certificate.worst_box.advice}")


def _pose_words(pose: Any) -> str:
    from preloadcli.reports.design_tables import pose_text

    return pose_text(pose, degree_decimals=3)


def solve_messages(report: SolveReport, solved: SolveRun) -> None:
    """After a solve's report, on stderr: the certifier's run, the limits' warnings and why
    the solved design does not pass."""
    certificate_messages(report, solved.result)
    for warning in report.limits.warnings:
        message(f"warning: {warning}")
    for reason in report.reasons:
        message(f"the solved design does not pass: {reason}")
    if not report.backlash_free and report.method is Method.paper:
        message(
            "the paper's method is a heuristic and falls short here: --method robust "
            "computes the exact minimum"
        )


def check_outcome(report: CheckReport, checked: CheckRun) -> int:
    """A check's exit code, after its messages (:func:`check_messages`); 3 (a bug) when a
    Monte Carlo wrench gave a force below the closed-form worst case."""
    if not checked.monte_carlo_sound:
        message("internal error: Monte Carlo found a force below the closed-form worst case")
        return 3
    check_messages(report, checked)
    return checked.exit_code


def check_messages(report: CheckReport, checked: CheckRun) -> None:
    """After a check's report, on stderr: the certifier's run, the limits' warnings, each
    actuator that can have backlash, and the other reasons why the design does not pass."""
    certificate_messages(report, checked.result)
    for warning in report.limits.warnings:
        message(f"warning: {warning}")
    unit = report.effort_unit
    for event in report.backlash:
        message(
            f"backlash possible: actuator {event.actuator} reaches {event.force:.4f} {unit} "
            f"(below -{report.epsilon:g} {unit}) under {event.under}"
        )
    for reason in checked.reasons_besides(FailureReason.backlash):  # said per actuator above
        message(f"the design does not pass: {reason}")


def side_tables(checked: CheckRun, margin_map: Path | None, forces: Path | None) -> None:
    """A check's per-pose side outputs (--map, --forces) and then its warnings, on stderr."""
    if margin_map is not None:
        write_table(margin_map, checked.margin_map(), "--map")
    if forces is not None:
        write_table(forces, checked.path_forces(), "--forces")
    for warning in checked.warnings:
        message(warning)


def synthesis_outcome(report: SynthesisReport) -> int:
    """A synthesis's exit code, with its message on stderr: interrupted (the best so far), no
    design that passes (1), or one that does (0)."""
    if not report.complete:
        message(f"interrupted after {report.evaluations} designs: the best so far")
        return INTERRUPTED
    if not report.best.passed:
        message("no design that passes was found within the bounds and the budget")
    return 0 if report.best.passed else 1


def run_summary(what: str, count: int, seconds: float, execution: Any) -> None:
    """How long a run took, on stderr (the reports hold no timings)."""
    rate = count / seconds if seconds > 0 else 0.0
    message(f"{count} {what} in {seconds:.2f} s ({rate:.3g}/s) on {execution.description}")


def write_sweep(report: Any, chosen: TableFormat, output: Path | None) -> None:
    """A sweep's report in the chosen table format, to ``output`` or standard output."""
    from preloadcli.reports.output import to_json
    from preloadcli.reports.sweep import render_sweep, sweep_csv, write_parquet

    if chosen is TableFormat.parquet:
        assert output is not None
        write_parquet(report, output)
        message(f"wrote {output}")
        return
    text = {
        TableFormat.json: lambda: to_json(report),
        TableFormat.csv: lambda: sweep_csv(report),
        TableFormat.markdown: lambda: render_sweep(report, markdown=True),
        TableFormat.text: lambda: render_sweep(report),
    }[chosen]()
    write_text(text, output)


def write_synthesis(
    report: Any, chosen: ReportFormat | None, output: Path | None, source: str | None
) -> None:
    """A synthesis's report, or (``chosen`` None: a .yaml FILE) its best design's spec."""
    from preloadcli.reports.output import to_json
    from preloadcli.reports.sweep import best_spec_yaml, render_synthesis

    if chosen is None:  # a .yaml file: the best design's spec
        assert output is not None
        if report.best.spec is None:
            raise UsageError(f"--output {output}: the best design has no valid spec to write")
        text = best_spec_yaml(report, source)
    elif chosen is ReportFormat.json:
        text = to_json(report)
    else:
        text = render_synthesis(report, markdown=chosen is ReportFormat.markdown)
    write_text(text, output)
