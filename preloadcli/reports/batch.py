"""Batch results to a summary table, a JSON summary, JUnit XML and a progress display.

The JSON and JUnit files say the same as the table: one entry per spec, sorted by path, with
its verdict (``pass``, ``fail``, ``error``), exit code, message, preloads, minimum margin and
time. Apart from the times they do not depend on how many worker processes ran the batch.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from types import TracebackType
from typing import Any, TextIO

from preloadcli import __version__
from preloadcli.runs.batch import BatchResult, SpecOutcome

__all__ = [
    "BatchProgress",
    "batch_document",
    "batch_json",
    "render_summary",
    "render_junit",
]

_HEADERS = ("spec", "verdict", "preloads [N m]", "min margin [N]", "time [s]")


def _preloads_text(outcome: SpecOutcome) -> str:
    if outcome.preloads is None:
        return "-"
    return ", ".join(f"{value:.4f}" for value in outcome.preloads)


def _margin_text(outcome: SpecOutcome) -> str:
    return "-" if outcome.min_margin is None else f"{outcome.min_margin:.4f}"


def _row(outcome: SpecOutcome) -> tuple[str, str, str, str, str]:
    return (
        outcome.path,
        outcome.verdict,
        _preloads_text(outcome),
        _margin_text(outcome),
        f"{outcome.seconds:.2f}",
    )


def totals_line(result: BatchResult) -> str:
    """``4 specs: 2 pass, 1 fail, 1 error in 1.23 s``."""
    count = len(result.outcomes)
    return (
        f"{count} spec{'s' if count != 1 else ''}: {result.count('pass')} pass, "
        f"{result.count('fail')} fail, {result.count('error')} error in {result.seconds:.2f} s"
    )


def render_summary(result: BatchResult, *, rich: bool = False, width: int | None = None) -> str:
    """The summary table: spec, verdict, preloads, minimum margin and time, then the totals.

    Parameters
    ----------
    result : BatchResult
        The batch.
    rich : bool
        A rich table with colours (for a terminal); else plain aligned columns.
    width : int, optional
        Width of the rich table; default the terminal's.
    """
    if rich:
        import io

        from rich.console import Console
        from rich.markup import escape
        from rich.table import Table

        table = Table(title="preload batch", caption=totals_line(result))
        for header in _HEADERS:
            numeric = header.startswith(("min margin", "time"))
            table.add_column(
                escape(header),
                justify="right" if numeric else "left",
                overflow="fold",  # a narrow terminal wraps a long path, never cuts it
                no_wrap=header != "spec",
            )
        colours = {"pass": "green", "fail": "red", "error": "magenta"}
        for outcome in result.outcomes:
            cells = [escape(cell) for cell in _row(outcome)]
            cells[1] = f"[{colours[outcome.verdict]}]{outcome.verdict}[/]"
            table.add_row(*cells)
        buffer = io.StringIO()
        Console(file=buffer, width=width, force_terminal=True, highlight=False).print(table)
        return buffer.getvalue()
    rows = [_HEADERS] + [_row(outcome) for outcome in result.outcomes]
    widths = [max(len(row[i]) for row in rows) for i in range(len(_HEADERS))]
    lines = []
    for row in rows:
        cells = [
            cell.rjust(widths[i]) if i >= 3 else cell.ljust(widths[i]) for i, cell in enumerate(row)
        ]
        lines.append("  ".join(cells).rstrip())
    lines.append(totals_line(result))
    return "\n".join(lines) + "\n"


def batch_document(result: BatchResult) -> dict[str, Any]:
    """The JSON summary: one entry per spec, sorted by path, and the totals.

    Fields per spec: ``path``, ``name``, ``mode`` (``solve``, ``check`` or null when the spec
    could not be read), ``verdict``, ``exit_code``, ``message``, ``preloads`` [N m] (null on
    error) and ``min_margin`` [N] (smallest actuator force plus epsilon; null on error).
    The run metadata (wall times) is kept apart in ``run``, so the rest of the document is the
    same for the same specs whatever the machine or ``--jobs``.
    """
    return {
        "command": "batch",
        "version": __version__,
        "mode": result.mode,
        "specs": [
            {
                "path": outcome.path,
                "name": outcome.name,
                "mode": outcome.mode,
                "verdict": outcome.verdict,
                "exit_code": outcome.exit_code,
                "message": outcome.message,
                "preloads": None if outcome.preloads is None else list(outcome.preloads),
                "min_margin": outcome.min_margin,
            }
            for outcome in result.outcomes
        ],
        "totals": {
            "specs": len(result.outcomes),
            "pass": result.count("pass"),
            "fail": result.count("fail"),
            "error": result.count("error"),
            "exit_code": result.exit_code,
        },
        "run": {
            "seconds": round(result.seconds, 6),
            "spec_seconds": {o.path: round(o.seconds, 6) for o in result.outcomes},
        },
    }


def batch_json(result: BatchResult) -> str:
    """:func:`batch_document` as JSON text."""
    from preloadcli.reports.output import to_json

    return to_json(batch_document(result))


# Characters XML 1.0 cannot hold, even escaped.
_NOT_XML = re.compile("[^\u0009\u000a\u000d\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _xml_text(text: str) -> str:
    return _NOT_XML.sub("\ufffd", text)


def render_junit(result: BatchResult) -> str:
    """JUnit XML: one ``<testcase>`` per spec, ``<failure>`` for a design that fails,
    ``<error>`` for an invalid spec or a crash, and every spec's time.

    The test case's ``classname`` is ``preload.solve`` or ``preload.check`` (``preload`` when the
    spec could not be read) and its ``name`` the spec's path; ``<system-out>`` holds the
    preloads and the minimum margin.
    """
    counts = {
        "tests": str(len(result.outcomes)),
        "failures": str(result.count("fail")),
        "errors": str(result.count("error")),
        "skipped": "0",
        "time": f"{result.seconds:.3f}",
    }
    suites = ET.Element("testsuites", {"name": "preload batch", **counts})
    suite = ET.SubElement(suites, "testsuite", {"name": "preload batch", **counts})
    for outcome in result.outcomes:
        case = ET.SubElement(
            suite,
            "testcase",
            {
                "classname": "preload" if outcome.mode is None else f"preload.{outcome.mode}",
                "name": _xml_text(outcome.path),
                "time": f"{outcome.seconds:.3f}",
            },
        )
        first_line = outcome.message.splitlines()[0] if outcome.message else ""
        if outcome.verdict == "fail":
            failure = ET.SubElement(
                case, "failure", {"message": _xml_text(first_line), "type": "backlash"}
            )
            failure.text = _xml_text(outcome.message)
        elif outcome.verdict == "error":
            kind = "internal" if outcome.message.startswith("internal error") else "invalid spec"
            error = ET.SubElement(case, "error", {"message": _xml_text(first_line), "type": kind})
            error.text = _xml_text(outcome.message)
        if outcome.preloads is not None:
            out = ET.SubElement(case, "system-out")
            out.text = (
                f"{outcome.message}; preloads [N m]: {_preloads_text(outcome)}; "
                f"min margin [N]: {_margin_text(outcome)}"
            )
    ET.indent(suites)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(suites, "unicode") + "\n"


class BatchProgress:
    """Progress of a batch on a stream: a rich progress bar on a terminal, else plain lines.

    Plain lines look like ``[3/10] specs/x.yaml: pass``, in the order the specs finish. Use as a
    context manager and pass :meth:`advance` to :func:`preloadcli.runs.batch.run_batch`.

    Parameters
    ----------
    total : int
        Specs in the batch.
    stream : TextIO
        Where to write (standard error).
    terminal : bool
        Draw a rich progress bar (stream is a TTY) instead of plain lines.
    """

    def __init__(self, total: int, stream: TextIO, *, terminal: bool) -> None:
        self.total = total
        self.done = 0
        self.stream = stream
        self.terminal = terminal
        self._progress: Any = None
        self._task: Any = None

    def __enter__(self) -> BatchProgress:
        if self.terminal:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

            self._progress = Progress(
                TextColumn("preload batch"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.description}"),
                console=Console(file=self.stream),
                transient=True,
            )
            self._progress.start()
            self._task = self._progress.add_task("", total=self.total)
        return self

    def advance(self, outcome: SpecOutcome) -> None:
        """One more spec has finished."""
        self.done += 1
        if self._progress is not None:
            from rich.markup import escape

            self._progress.update(
                self._task, advance=1, description=escape(f"{outcome.path}: {outcome.verdict}")
            )
        else:
            self.stream.write(f"[{self.done}/{self.total}] {outcome.path}: {outcome.verdict}\n")
            self.stream.flush()

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._progress is not None:
            self._progress.stop()
