"""The batch report rendered: a summary table and JUnit XML.

Both read the :class:`~preloadcli.reports.models.BatchReport` that ``--json`` writes, so the
table, the JSON and the JUnit file say the same: one entry per spec, sorted by path, with its
verdict (``pass``, ``fail``, ``error``), exit code, message, preloads, minimum margin and time.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from preloadcli.reports.models import BatchEntry, BatchReport
from preloadcli.spec.text import terminal_safe
from preloadcli.vocabulary import BatchFailure, Verdict

__all__ = ["render_junit", "render_summary", "totals_line"]

_HEADERS = ("spec", "verdict", "scope", "preloads [N m]", "min margin", "time [s]")


#: The JUnit failure and error types of a batch's failures (the entry's ``failure``).
_JUNIT_TYPES = {BatchFailure.invalid_spec: "invalid spec"}


def _preloads_text(entry: BatchEntry) -> str:
    if entry.preloads is None:
        return "-"
    return ", ".join(f"{value:.4f}" for value in entry.preloads)


def _margin_text(entry: BatchEntry) -> str:
    """The margin with its unit (N, or N m for revolute actuators)."""
    return "-" if entry.min_margin is None else f"{entry.min_margin:.4f} {entry.effort_unit}"


def _row(report: BatchReport, entry: BatchEntry) -> tuple[str, str, str, str, str, str]:
    return (
        terminal_safe(entry.path),
        entry.verdict.value,
        entry.verdict_scope or "-",
        _preloads_text(entry),
        _margin_text(entry),
        f"{report.run.spec_seconds.get(entry.path, 0.0):.2f}",
    )


def totals_line(report: BatchReport) -> str:
    """``4 specs: 2 pass, 1 fail, 1 error in 1.23 s``."""
    totals = report.totals
    return (
        f"{totals.specs} spec{'s' if totals.specs != 1 else ''}: {totals.passed} pass, "
        f"{totals.failed} fail, {totals.error} error in {report.run.seconds:.2f} s"
    )


def render_summary(report: BatchReport, *, rich: bool = False, width: int | None = None) -> str:
    """The summary table: spec, verdict, what it covers (certified or sampled), preloads,
    minimum margin and time, then the totals.

    Parameters
    ----------
    report : BatchReport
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

        table = Table(title="preload batch", caption=totals_line(report))
        for header in _HEADERS:
            numeric = header.startswith(("min margin", "time"))
            table.add_column(
                escape(header),
                justify="right" if numeric else "left",
                overflow="fold",  # a narrow terminal wraps a long path, never cuts it
                no_wrap=header != "spec",
            )
        colours = {Verdict.passed: "green", Verdict.failed: "red", Verdict.error: "magenta"}
        for entry in report.specs:
            cells = [escape(cell) for cell in _row(report, entry)]
            cells[1] = f"[{colours[entry.verdict]}]{entry.verdict}[/]"
            table.add_row(*cells)
        buffer = io.StringIO()
        Console(file=buffer, width=width, force_terminal=True, highlight=False).print(table)
        return buffer.getvalue()
    rows = [_HEADERS] + [_row(report, entry) for entry in report.specs]
    widths = [max(len(row[i]) for row in rows) for i in range(len(_HEADERS))]
    lines = []
    for row in rows:
        cells = [
            cell.rjust(widths[i]) if i >= 4 else cell.ljust(widths[i]) for i, cell in enumerate(row)
        ]
        lines.append("  ".join(cells).rstrip())
    lines.append(totals_line(report))
    return "\n".join(lines) + "\n"


# Characters XML 1.0 cannot hold, even escaped.
_NOT_XML = re.compile("[^\u0009\u000a\u000d\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _xml_text(text: str) -> str:
    return _NOT_XML.sub("\ufffd", text)


def render_junit(report: BatchReport) -> str:
    """JUnit XML: one ``<testcase>`` per spec, ``<failure>`` for a design that fails (type
    ``backlash``, ``design`` for a limit missed, or ``infeasible`` when no design was found),
    ``<error>`` for an invalid spec or a crash (``invalid spec``, ``internal``), and every
    spec's time.

    The test case's ``classname`` is ``preload.solve`` or ``preload.check`` (``preload`` when the
    spec could not be read) and its ``name`` the spec's path; ``<system-out>`` holds the
    preloads and the minimum margin. A sampled verdict (``--no-certify``) says so in its
    failure message and its output, as the message does.
    """
    totals = report.totals
    counts = {
        "tests": str(totals.specs),
        "failures": str(totals.failed),
        "errors": str(totals.error),
        "skipped": "0",
        "time": f"{report.run.seconds:.3f}",
    }
    suites = ET.Element("testsuites", {"name": "preload batch", **counts})
    suite = ET.SubElement(suites, "testsuite", {"name": "preload batch", **counts})
    for entry in report.specs:
        case = ET.SubElement(
            suite,
            "testcase",
            {
                "classname": "preload" if entry.mode is None else f"preload.{entry.mode}",
                "name": _xml_text(entry.path),
                "time": f"{report.run.spec_seconds.get(entry.path, 0.0):.3f}",
            },
        )
        first_line = entry.message.splitlines()[0] if entry.message else ""
        if entry.verdict is not Verdict.passed:
            failure = entry.failure or (  # a report written before it said why
                BatchFailure.design if entry.verdict is Verdict.failed else BatchFailure.internal
            )
            kind = _JUNIT_TYPES.get(failure, str(failure))
            tag = "failure" if entry.verdict is Verdict.failed else "error"
            element = ET.SubElement(case, tag, {"message": _xml_text(first_line), "type": kind})
            element.text = _xml_text(entry.message)
        if entry.preloads is not None:
            out = ET.SubElement(case, "system-out")
            out.text = (
                f"{entry.message}; preloads [N m]: {_preloads_text(entry)}; "
                f"min margin: {_margin_text(entry)}"
            )
    ET.indent(suites)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(suites, "unicode") + "\n"
