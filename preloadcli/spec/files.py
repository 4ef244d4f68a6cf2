"""Reading the files a run is given (specs, CSV files of poses, JSON reports): regular files only,
their size checked before they are read.

A FIFO, a device (``/dev/zero``), a socket or a folder is refused at once, whatever its name says:
reading one would hang or never end. The size limits are one constant per kind of file, checked
against the file's size before reading and enforced again while reading (a file that grows, or a
``/proc`` file that reports size 0). ``-`` as a spec is standard input, read to the same limit.
"""

from __future__ import annotations

import io
import os
import stat
import sys
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from ..errors import FileError

__all__ = [
    "MAX_CSV_BYTES",
    "MAX_REPORT_BYTES",
    "MAX_SPEC_BYTES",
    "STDIN",
    "open_input",
    "read_input",
]

MAX_SPEC_BYTES = 1024 * 1024
"""Largest spec read [bytes]: 1 MiB. A hand-written spec has a few kB; the YAML parser takes
about 4 s and 90 MB of memory per MB (long paths belong in a CSV file)."""
MAX_CSV_BYTES = 256 * 1024 * 1024
"""Largest CSV file of poses read [bytes]: 256 MiB, about the default pose budget
(``analysis.max_poses``, 1e7) at 25 bytes a row."""
MAX_REPORT_BYTES = 16 * 1024 * 1024
"""Largest JSON report read for its preloads [bytes]: 16 MiB (a report holds its spec)."""
STDIN = "-"
"""The spec name that means standard input."""

_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _megabytes(size: int) -> str:
    return f"{size / 1e6:.1f} MB" if size >= 100_000 else f"{size} bytes"


def _too_large(label: str, size: int | None, limit: int, noun: str) -> FileError:
    actual = "larger" if size is None else f"{_megabytes(size)}, larger"
    return FileError(label, f"{actual} than the limit of {_megabytes(limit)} for {noun}")


def _not_regular(label: str, mode: int) -> FileError | None:
    for test, kind in _KINDS:
        if test(mode):
            return FileError(label, f"is {kind}, not a regular file")
    if not stat.S_ISREG(mode):
        return FileError(label, "not a regular file")
    return None


class _Bounded(io.RawIOBase):
    """A stream read within a byte budget; reading past it raises FileError."""

    def __init__(
        self,
        read: Callable[[int], bytes],
        close: Callable[[], None],
        limit: int,
        label: str,
        noun: str,
    ) -> None:
        super().__init__()
        self._read = read
        self._close = close
        self._left = limit
        self._limit = limit
        self._label = label
        self._noun = noun

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: memoryview) -> int:  # type: ignore[override]
        data = self._read(min(len(buffer), self._left + 1))
        if len(data) > self._left:
            raise _too_large(self._label, None, self._limit, self._noun)
        self._left -= len(data)
        buffer[: len(data)] = data
        return len(data)

    def close(self) -> None:
        if not self.closed:
            self._close()
        super().close()


def open_input(path: str | Path, limit: int, noun: str, label: str | None = None) -> BinaryIO:
    """Open an input file for reading in binary, if it is a regular file within ``limit`` bytes.

    Parameters
    ----------
    path : str or Path
        The file; ``-`` is standard input (any kind of stream: it is what the user asked for).
    limit : int
        Largest size allowed [bytes], checked before reading and again while reading.
    noun : str
        What the file is, for the message ("a spec").
    label : str, optional
        How messages name the file; default ``str(path)``.

    Returns
    -------
    BinaryIO
        A buffered binary stream; reading more than ``limit`` bytes from it raises FileError.

    Raises
    ------
    FileError
        If the file is missing, not a regular file (a folder, FIFO, device or socket), larger than
        ``limit``, or cannot be opened.
    """
    name = str(path)
    label = name if label is None else label
    if name == STDIN:
        stdin = getattr(sys.stdin, "buffer", None)
        if stdin is None:
            raise FileError(label, "standard input cannot be read")
        return io.BufferedReader(_Bounded(stdin.read, lambda: None, limit, label, noun))
    try:
        mode = os.stat(name).st_mode  # before opening: opening a FIFO would wait for a writer
        refusal = _not_regular(label, mode)
        fd = -1 if refusal else os.open(name, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        raise FileError(label, "no such file") from None
    except OSError as error:
        raise FileError(label, f"cannot read: {error.strerror or error}") from None
    except ValueError:  # a NUL character in the name
        raise FileError(label, "a file name cannot contain NUL") from None
    if refusal is not None:
        raise refusal
    try:
        status = os.fstat(fd)  # the file opened, which may have been swapped since os.stat
        refusal = _not_regular(label, status.st_mode)
        if refusal is not None:
            raise refusal
        if status.st_size > limit:
            raise _too_large(label, status.st_size, limit, noun)
    except BaseException:
        os.close(fd)
        raise
    return io.BufferedReader(
        _Bounded(lambda size: os.read(fd, size), lambda: os.close(fd), limit, label, noun)
    )


def read_input(path: str | Path, limit: int, noun: str, label: str | None = None) -> bytes:
    """The bytes of an input file (see :func:`open_input` for the parameters and refusals).

    Raises
    ------
    FileError
        As :func:`open_input`, or if reading fails.
    """
    label = str(path) if label is None else label
    with open_input(path, limit, noun, label) as stream:
        try:
            return stream.read()
        except OSError as error:
            raise FileError(label, f"cannot read: {error.strerror or error}") from None
