"""Writing reports: whole or not at all."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from preloadcli.errors import SpecError


def to_json(document: dict[str, Any]) -> str:
    """The document as JSON: deterministic (sorted as built, no timestamps), strict (no NaN)."""
    return json.dumps(document, indent=2, allow_nan=False) + "\n"


def write_atomic(path: Path, text: str, option: str = "--output") -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename.

    An interrupted or failed run leaves either the old file or the complete new one, never a
    partial report.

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
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as error:
        raise SpecError(f"{option} {path}: cannot write there ({error.strerror})") from error
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def _umask() -> int:
    current = os.umask(0)
    os.umask(current)
    return current
