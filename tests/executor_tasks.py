"""Tasks for the executor tests, importable by worker processes (a module, not a test file).

Each task is ``task(folder, item)``: ``folder`` is a scratch folder shared by the workers (for
markers that survive a worker's death), ``item`` says what to do.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def task(folder: str, item: tuple[str, int]) -> tuple[str, int]:
    """``("double", n)``: 2 n; ``("sleep", s)``: sleep s seconds; ``("raise", n)``: raise
    every time; ``("raise-once", n)``: raise on the first attempt only; ``("die-once", n)``:
    kill its own worker on the first attempt; ``("die", n)``: kill it every time."""
    kind, value = item
    marker = Path(folder) / f"{kind}-{value}"
    if kind == "double":
        return ("double", 2 * value)
    if kind == "sleep":
        time.sleep(value)
        return ("slept", value)
    if kind == "raise":
        raise ValueError(f"task {value} always fails")
    if kind == "raise-once" and not marker.exists():
        marker.touch()
        raise RuntimeError(f"task {value} fails once")
    if kind == "die" or (kind == "die-once" and not marker.exists()):
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return (kind, value)
