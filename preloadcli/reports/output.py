"""Rendering a report in a format, and writing files whole or not at all."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pydantic import BaseModel

from preloadcli.errors import SpecError
from preloadcli.reports.models import Report
from preloadcli.vocabulary import ReportFormat

__all__ = ["atomic_path", "render", "to_json", "write_atomic"]


def to_json(report: BaseModel) -> str:
    """A report model as JSON: its fields in order, deterministic (no timestamps), strict (no
    NaN or infinity)."""
    return json.dumps(report.model_dump(mode="json"), indent=2, allow_nan=False) + "\n"


def render(
    report: Report, report_format: ReportFormat, *, width: int | None = 120, color: bool = False
) -> str:
    """A report as JSON, Markdown or rich text tables (``width=None``: the terminal's)."""
    if report_format is ReportFormat.json:
        return to_json(report)
    from preloadcli.reports.markdown import render_markdown, render_rich

    if report_format is ReportFormat.markdown:
        return render_markdown(report)
    return render_rich(report, width=width, color=color)


@contextmanager
def atomic_path(path: str | Path, option: str = "--output") -> Iterator[Path]:
    """A temporary file beside ``path`` to write; renamed to ``path`` when the block succeeds.

    An interrupted or failed block leaves either the old file or the complete new one, never a
    partial file, and no temporary file.

    Parameters
    ----------
    path : str or Path
        The file to write.
    option : str
        What named the file, for the error message (``"--output"``).

    Raises
    ------
    SpecError
        The folder does not exist or cannot be written.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise SpecError(f"{option} {path}: folder {folder} does not exist")
    try:
        handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as error:
        raise SpecError(f"{option} {path}: cannot write there ({error.strerror})") from error
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def write_atomic(path: str | Path, text: str, option: str = "--output") -> None:
    """Write ``text`` to ``path`` whole or not at all (see :func:`atomic_path`).

    Raises
    ------
    SpecError
        The folder does not exist or cannot be written.
    """
    with atomic_path(path, option) as temporary:
        handle = os.open(temporary, os.O_WRONLY | os.O_TRUNC)
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current
