"""The Typer application, its error handling and its messages on standard error.

Every command's body runs through :func:`run`, which turns the errors of preloadcli into a
message and an exit code (:mod:`preloadcli.cli` lists them). The analysis names the parameters
of its functions in its messages (``monte_carlo``); this shell names its options instead
(``--monte-carlo``), see :data:`OPTION_NAMES`.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer

from preloadcli import __version__
from preloadcli.commands import INTERRUPTED
from preloadcli.errors import (
    InfeasibleError,
    OptionError,
    OutsideFolderError,
    SolverError,
    SpecError,
    UsageError,
)

__all__ = [
    "OPTION_NAMES",
    "TRACEBACK_VARIABLE",
    "app",
    "internal_error",
    "message",
    "run",
]

app = typer.Typer(
    name="preload",
    help=(
        "Design and verify preloaded torsional springs that keep a planar parallel robot "
        "backlash-free (Wei & Simaan 2010), proven over the continuous task or labelled as "
        "sampled. Specs are YAML; `preload init` writes one (the paper's 3-PRR), `preload "
        "schema` prints their JSON Schema, whose robot.architecture lists every robot."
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

#: Set to show the traceback of an internal error (for a bug report).
TRACEBACK_VARIABLE = "PRELOADCLI_TRACEBACK"


def message(text: str) -> None:
    """A human-oriented message on standard error; what a terminal would act on (an escape
    sequence from a spec's name or a file's) is escaped."""
    from preloadcli.spec.text import terminal_safe

    typer.echo(terminal_safe(text), err=True)


def run(action: Callable[[], int], spec: Path | None = None) -> None:
    """Run a command body and turn its errors into a message and an exit code.

    A message about the task (a pose, the method) is prefixed with the spec file's name, as the
    spec loader's messages are; a message about an option names the option. Any other exception
    is a bug: one line ``internal error: ...`` and exit 3, never a traceback (set
    ``PRELOADCLI_TRACEBACK=1`` to see it).
    """
    try:
        from preloadcli.commands import check_environment

        check_environment()
        code = action()
    except OptionError as error:
        option = OPTION_NAMES.get(error.parameter)
        text = _about(spec, error) if option is None else f"{option} {error.value_text}: "
        message(f"error: {text}{'' if option is None else error.problem}")
        raise typer.Exit(2) from None
    except SpecError as error:
        hint = " (or give --allow-outside)" if isinstance(error, OutsideFolderError) else ""
        message(f"error: {_about(spec, error)}{hint}")
        raise typer.Exit(2) from None
    except InfeasibleError as error:
        message(f"infeasible: {_about(spec, error)}")
        raise typer.Exit(1) from None
    except SolverError as error:
        message(f"solver failure: {_about(spec, error)}")
        raise typer.Exit(3) from None
    except BrokenPipeError:
        _closed_output()
        raise typer.Exit(2) from None
    except KeyboardInterrupt:
        message("interrupted")
        raise typer.Exit(INTERRUPTED) from None
    except Exception as error:  # a bug: one line, exit 3
        internal_error(error)
        raise typer.Exit(3) from None
    raise typer.Exit(code)


def internal_error(error: BaseException) -> None:
    """``internal error: Kind: message`` on one line (and the traceback if asked for)."""
    from preloadcli.spec.text import printable

    text = printable(str(error))
    if len(text) > 300:
        text = text[:297] + "..."
    if os.environ.get(TRACEBACK_VARIABLE):
        import traceback

        traceback.print_exception(error, file=sys.stderr)
    message(
        f"internal error: {type(error).__name__}{': ' if text else ''}{text} (a bug: please "
        f"report it; {TRACEBACK_VARIABLE}=1 shows where)"
    )


def _closed_output() -> None:
    """Standard output was closed by its reader (``preload ... | head``): say so once and
    send what is left to nowhere, so that Python's exit does not fail on it."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    message("error: standard output was closed before the report was written whole")


def _about(spec: Path | None, error: Exception) -> str:
    """The error's message, prefixed with the spec file's name unless it names the spec (its
    subject) or options (a :class:`UsageError`) itself."""
    from preloadcli.spec.loading import source_name

    text = str(error)
    named = isinstance(error, UsageError) or (
        isinstance(error, SpecError) and spec is not None and error.subject == source_name(spec)
    )
    if spec is None or named:
        return text
    return f"{source_name(spec)}: {text}"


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
