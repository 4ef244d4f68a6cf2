"""The ``preload`` command line: load, analyse, render, map errors to exit codes.

Exit codes: 0 success (for checks: backlash-free); 1 the design fails its check or no preload
exists; 2 bad input (unreadable file, invalid spec, bad option). Reports go to standard output
(or ``-o FILE``, written atomically); messages go to standard error.

Heavy modules (scipy, the analysis) are imported inside the commands so that ``--help`` and
option errors stay fast.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer

from preloadcli import __version__
from preloadcli.errors import InfeasibleError, SpecError

app = typer.Typer(
    name="preload",
    help=(
        "Design and verify preloaded torsional springs that keep a 3-PRR planar parallel robot "
        "backlash-free (Wei & Simaan 2010). Specs are YAML; see `preload schema`."
    ),
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


class ReportFormat(StrEnum):
    """How a report is rendered."""

    text = "text"
    markdown = "markdown"
    json = "json"


class PsiMode(StrEnum):
    """How the spring angles along a path are obtained."""

    exact = "exact"
    integrated = "integrated"


def _message(text: str) -> None:
    """A human-oriented message on standard error."""
    typer.echo(text, err=True)


def _run(action: Callable[[], int]) -> None:
    """Run a command body and turn preloadcli's errors into a message and an exit code."""
    try:
        code = action()
    except SpecError as error:
        _message(f"error: {error}")
        raise typer.Exit(2) from None
    except InfeasibleError as error:
        _message(f"infeasible: {error}")
        raise typer.Exit(1) from None
    raise typer.Exit(code)


def _choose_format(output: Path | None, chosen: ReportFormat | None) -> ReportFormat:
    if chosen is not None:
        return chosen
    if output is not None and output.suffix.lower() == ".json":
        return ReportFormat.json
    if output is not None and output.suffix.lower() in (".md", ".markdown"):
        return ReportFormat.markdown
    return ReportFormat.text


def _emit(document: dict[str, Any], output: Path | None, chosen: ReportFormat | None) -> None:
    """Render the report and write it to ``output`` (atomically) or standard output."""
    from preloadcli.reports.markdown import render_markdown, render_rich
    from preloadcli.reports.output import to_json, write_atomic

    report_format = _choose_format(output, chosen)
    if report_format is ReportFormat.json:
        text = to_json(document)
    elif report_format is ReportFormat.markdown:
        text = render_markdown(document)
    else:
        terminal = output is None and sys.stdout.isatty()
        text = render_rich(document, width=None if terminal else 120, color=terminal)
    if output is None:
        sys.stdout.write(text)
    else:
        write_atomic(output, text)
        _message(f"wrote {output}")


SpecArgument = Annotated[
    Path, typer.Argument(help="The YAML spec file.", show_default=False, metavar="SPEC")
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
FormatOption = Annotated[
    ReportFormat | None,
    typer.Option(
        "--format",
        "-f",
        help="Report format; default: from the -o suffix (.json, .md), else text tables.",
        case_sensitive=False,
    ),
]


@app.command(short_help="Required spring preloads, assembly angles and backlash margin.")
def solve(
    spec: SpecArgument,
    output: OutputOption = None,
    report_format: FormatOption = None,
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
) -> None:
    """Required spring preloads (Sec. 4, Eq. 31), assembly angles and the backlash margin.

    Exit 0 when the design is backlash-free over the task, 1 when it is not, 2 on bad input.
    """

    def body() -> int:
        from preloadcli.analysis import solve as solve_spec
        from preloadcli.reports.document import solve_document
        from preloadcli.spec import load_spec

        result = solve_spec(load_spec(spec), psi_mode=psi.value if psi else None, steps=steps)
        _emit(solve_document(result), output, report_format)
        if not result.evaluation.backlash_free:
            failing = ", ".join(str(i) for i in result.evaluation.failing_actuators)
            _message(f"the solved design is not backlash-free: actuator(s) {failing}")
            return 1
        return 0

    _run(body)


@app.command()
def schema() -> None:
    """Print the JSON Schema of a spec (for editor validation)."""

    def body() -> int:
        import json

        from preloadcli.spec import Spec

        sys.stdout.write(json.dumps(Spec.model_json_schema(), indent=2) + "\n")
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
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """Design and verify preloaded torsional springs for backlash-free 3-PRR robots."""


def main() -> None:
    """Console-script entry point."""
    app()
