"""Rendering a report in a format, and writing every output file whole or not at all.

Every file preloadcli writes (a report, a margin map, forces, figures, a batch summary, a
template spec, the schemas) goes through :func:`atomic_path`: a temporary file beside the target,
renamed onto it when complete. Before any work, a command checks each of its outputs with
:func:`check_output`: not a folder or a device, in a folder that exists, a name the file system
takes, and not one of the run's inputs (the spec, its CSV file, a ``--preloads`` report) or
another of its outputs.

A temporary file is named ``.NAME.preload-PID.XXXXXXXX.tmp`` (``PID`` the writing process). A
run killed while writing (SIGKILL) leaves its temporary file behind; the next write into the same
folder removes every such file whose process is no longer alive. (A process on another machine
writing into a shared folder cannot be seen: its temporary file would be taken for a stale one.)
"""

from __future__ import annotations

import errno
import json
import math
import os
import re
import secrets
import signal
import stat
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, BinaryIO

import pydantic_core
from pydantic import BaseModel

from preloadcli.errors import UsageError
from preloadcli.reports.models import Report
from preloadcli.spec.text import shorten
from preloadcli.vocabulary import ReportFormat

__all__ = [
    "TEMPORARY_PATTERN",
    "atomic_path",
    "check_output",
    "open_atomic",
    "remove_stale_temporaries",
    "render",
    "to_json",
    "write_atomic",
]

# --- JSON ----------------------------------------------------------------------------------------


def to_json(report: BaseModel) -> str:
    """A report model as JSON: its fields in order, deterministic (no timestamps), strict (no
    NaN or infinity).

    Objects and lists of text are indented, one member per line; an array of numbers (any
    nesting: a pose, a list of poses, a margin map's column) is written on one line, so that a
    report's size and writing time grow with the numbers it holds, not with their lines.
    Numbers are written by pydantic's serializer (shortest round-trip digits, ``1e-5``); strings
    as ASCII with escapes, so that no control character reaches a terminal that shows the file.
    """
    parts: list[str] = []
    _encode(report.model_dump(mode="json"), "", parts)
    parts.append("\n")
    return "".join(parts)


def _encode(value: Any, indent: str, parts: list[str]) -> None:
    """Append ``value`` as JSON to ``parts``, containers indented by two spaces per level
    below ``indent``."""
    if isinstance(value, dict):
        if not value:
            parts.append("{}")
            return
        inner = indent + "  "
        parts.append("{\n")
        for index, (key, member) in enumerate(value.items()):
            parts.append(f",\n{inner}" if index else inner)
            parts.append(json.dumps(key) + ": ")
            _encode(member, inner, parts)
        parts.append(f"\n{indent}}}")
        return
    if isinstance(value, list):
        if not value:
            parts.append("[]")
            return
        numbers = _numbers(value)
        if numbers is not None:
            parts.append(numbers)
            return
        inner = indent + "  "
        parts.append("[\n")
        for index, member in enumerate(value):
            parts.append(f",\n{inner}" if index else inner)
            _encode(member, inner, parts)
        parts.append(f"\n{indent}]")
        return
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"a report holds {value}: not valid in strict JSON")
    if isinstance(value, int | float) and not isinstance(value, bool):
        parts.append(pydantic_core.to_json(value).decode())
    else:
        parts.append(json.dumps(value))


def _numbers(value: list[Any]) -> str | None:
    """A list that holds only numbers, booleans and nulls (nested lists of them too) on one
    line; None for any other list."""
    text = pydantic_core.to_json(value, inf_nan_mode="constants")
    if b'"' in text or b"{" in text:
        return None
    if b"NaN" in text or b"Infinity" in text:
        raise ValueError("a report holds NaN or infinity: not valid in strict JSON")
    return text.decode()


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


# --- where outputs may go ------------------------------------------------------------------------

TEMPORARY_PATTERN = re.compile(r"^\..*\.preload-(?P<pid>[0-9]{1,10})\.[A-Za-z0-9_]{8}\.tmp$")
"""The name of a temporary file of :func:`atomic_path`, with the writing process's id."""
_RANDOM_AND_SUFFIX = 8 + len(".tmp")


def _folder_of(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def _name_limit(folder: Path) -> int:
    """Longest file name the folder's file system takes [bytes]."""
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return 255


def _problem(error: OSError) -> str:
    if error.errno == errno.ENAMETOOLONG:
        return "the name is too long for the file system"
    if error.errno == errno.ELOOP:
        return "a loop of symbolic links"
    if error.errno == errno.ENOTDIR:
        return "a part of the path is a file, not a folder"
    return f"cannot write there ({error.strerror or error})"


def _same_file(first: Path, second: Path) -> bool:
    """Whether two paths name one file: equal once resolved, or the same file (a hard link)."""
    try:
        if first.resolve() == second.resolve():
            return True
        return first.exists() and second.exists() and os.path.samefile(first, second)
    except (OSError, RuntimeError, ValueError):
        return False


def check_output(
    path: str | Path,
    option: str = "--output",
    *,
    inputs: Sequence[tuple[str, str | Path]] = (),
    outputs: Sequence[tuple[str, str | Path | None]] = (),
    created: Sequence[str | Path] = (),
) -> Path:
    """Check that an output file can be written, before any work is done.

    Parameters
    ----------
    path : str or Path
        The file to write.
    option : str
        What named it, for the message (``"--output"``, ``"--map"``, ``"FILE"``).
    inputs : sequence of (str, path)
        The run's input files, each with what it is (``("the spec", "s.yaml")``): the output
        must not be one of them, compared once resolved (links, ``..``) and by identity (a hard
        link).
    outputs : sequence of (str, path or None)
        The run's other outputs, each with its option: two outputs must not be one file.
    created : sequence of path
        Folders the run creates before it writes (``--plot DIR``): the output may be in one.

    Returns
    -------
    Path
        The file to write: ``path``, or the file it links to.

    Raises
    ------
    SpecError
        The path is a folder, a device, FIFO or socket, in a folder that does not exist, has a
        name too long for the file system or a NUL character, cannot be written, or is one of
        the inputs or another output (exit code 2).
    """
    given = Path(path)
    shown = shorten(str(path))
    try:
        target = Path(os.path.realpath(given))
        status = os.stat(target)
    except FileNotFoundError:
        status = None
    except ValueError:
        raise UsageError(f"{option} {shown}: a file name cannot contain NUL") from None
    except OSError as error:
        raise UsageError(f"{option} {shown}: {_problem(error)}") from None
    if status is not None and stat.S_ISDIR(status.st_mode):
        raise UsageError(f"{option} {shown}: is a folder, not a file")
    if status is not None and not stat.S_ISREG(status.st_mode):
        raise UsageError(
            f"{option} {shown}: exists and is not a regular file (a device, FIFO or socket); "
            "name a regular file, or leave out the option and redirect standard output"
        )
    folder = _folder_of(target)
    if not folder.is_dir():
        if not any(folder == Path(os.path.realpath(place)) for place in created):
            where = shorten(str(_folder_of(given)))
            raise UsageError(f"{option} {shown}: folder {where} does not exist")
    elif not os.access(folder, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {shown}: cannot write in its folder (permission denied)")
    if len(os.fsencode(target.name)) > _name_limit(folder):
        raise UsageError(f"{option} {shown}: the name is too long for the file system")
    for what, source in inputs:
        if _same_file(given, Path(source)):
            raise UsageError(
                f"{option} {shown}: is {what} ({shorten(str(source))}); writing there would "
                "overwrite it: name another file"
            )
    for other, place in outputs:
        if place is not None and _same_file(given, Path(place)):
            raise UsageError(f"{option} {shown}: is also {other}: give each output its own file")
    return target


# --- writing whole or not at all -----------------------------------------------------------------


def _alive(pid: int) -> bool:
    """Whether a process with this id runs (on this machine)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except (OverflowError, OSError):
        return False
    return True


def remove_stale_temporaries(folder: str | Path) -> list[Path]:
    """Remove the temporary files of :func:`atomic_path` in ``folder`` whose writing process is
    no longer alive (a run killed while writing); returns what was removed."""
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        match = TEMPORARY_PATTERN.match(entry.name)
        if match is None or _alive(int(match["pid"])):
            continue
        with suppress(OSError):
            if entry.is_file(follow_symlinks=False):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
    return removed


def _temporary_prefix(name: str, limit: int) -> str:
    """``.NAME.preload-PID.``, NAME cut so that the whole temporary name fits ``limit`` bytes."""
    tail = f".preload-{os.getpid()}."
    room = limit - 1 - len(tail) - _RANDOM_AND_SUFFIX
    while name and len(os.fsencode(name)) > room:
        name = name[: -max(1, (len(os.fsencode(name)) - room) // 4)]
    return f".{name}{tail}"


@contextmanager
def atomic_path(path: str | Path, option: str = "--output") -> Iterator[Path]:
    """A temporary file beside ``path`` to write; renamed onto ``path`` when the block succeeds.

    An interrupted or failed block leaves either the old file or the complete new one, never a
    partial file, and no temporary file. The path is checked first (:func:`check_output`); a
    link to a file is followed (the file it names is replaced, the link kept). The new file has
    the old one's permissions, or the default ones (``0o666`` less the umask). Stale temporary
    files of killed runs in the folder are removed first (:func:`remove_stale_temporaries`).

    Parameters
    ----------
    path : str or Path
        The file to write.
    option : str
        What named the file, for the error message (``"--output"``).

    Raises
    ------
    SpecError
        The path cannot be written (see :func:`check_output`), or writing fails (the disk is
        full); the message names ``option`` and the problem.
    """
    target = check_output(path, option)
    shown = shorten(str(path))
    folder = _folder_of(target)
    remove_stale_temporaries(folder)
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        mode = 0o666 & ~_umask()
    prefix = _temporary_prefix(target.name, _name_limit(folder))
    temporary: Path | None = None
    try:
        # Ctrl-C is held back while the file is created (and raised on release, inside this
        # try), and its name is known before it exists: a signal that reaches another thread
        # (the mask is per thread) and interrupts this one right after the creation still
        # finds the name to remove
        with _signals_deferred():
            for _ in range(100):
                temporary = folder / f"{prefix}{secrets.token_hex(4)}.tmp"
                if _created(temporary, option, shown):
                    break
                temporary = None  # the name was taken (by a file that is not this run's)
            else:
                raise UsageError(f"{option} {shown}: cannot create a temporary file beside it")
        assert temporary is not None
        yield temporary
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except OSError as error:
        if temporary is not None:
            temporary.unlink(missing_ok=True)
        raise UsageError(f"{option} {shown}: cannot write ({error.strerror or error})") from None
    except BaseException:
        if temporary is not None:
            temporary.unlink(missing_ok=True)
        raise


def _created(path: Path, option: str, shown: str) -> bool:
    """Create ``path`` empty (mode 0o600) if no file has its name; False if one has."""
    try:
        handle = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        return False
    except OSError as error:
        raise UsageError(f"{option} {shown}: {_problem(error)}") from None
    os.close(handle)
    return True


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM held back (delivered when the block ends) where the platform can."""
    deferred = {signal.SIGINT, signal.SIGTERM}
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, deferred)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@contextmanager
def open_atomic(path: str | Path, option: str = "--output") -> Iterator[BinaryIO]:
    """A binary stream onto a temporary file beside ``path``, flushed to disk and renamed onto
    ``path`` when the block succeeds (see :func:`atomic_path`).

    Raises
    ------
    SpecError
        The path cannot be written, or writing fails.
    """
    with atomic_path(path, option) as temporary:
        handle = os.open(temporary, os.O_WRONLY | os.O_TRUNC)
        with os.fdopen(handle, "wb") as stream:
            yield stream
            stream.flush()
            os.fsync(stream.fileno())


def write_atomic(
    path: str | Path, content: str | bytes | Iterable[bytes], option: str = "--output"
) -> None:
    """Write ``content`` to ``path`` whole or not at all (see :func:`atomic_path`).

    Parameters
    ----------
    path : str or Path
        The file to write.
    content : str, bytes or iterable of bytes
        Text (written as UTF-8), bytes, or chunks of bytes written as they come (a large table
        is never held whole).
    option : str
        What named the file, for the error message.

    Raises
    ------
    SpecError
        The path cannot be written, or writing fails.
    """
    with open_atomic(path, option) as stream:
        if isinstance(content, str):
            stream.write(content.encode("utf-8"))
        elif isinstance(content, bytes):
            stream.write(content)
        else:
            for chunk in content:
                stream.write(chunk)


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current
