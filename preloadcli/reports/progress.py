"""Progress on standard error: a rich bar on a terminal; off a terminal silent (long
evaluations) or plain lines (a batch).

The core and the analysis know nothing of it: they take an optional ``progress(done, total)``
callable (for example :func:`preloadcli.analysis.sweep.radius_sweep`), and the command line passes
:meth:`ProgressBar.update`; :func:`preloadcli.runs.batch.run_batch` takes a callable of each
spec's outcome, and the command line passes :meth:`BatchProgress.advance`.
"""

from __future__ import annotations

import math
from types import TracebackType
from typing import TYPE_CHECKING, Any, Self, TextIO

from preloadcli.spec import Disk, OrientationRange, Polygon, Rectangle, Spec
from preloadcli.spec.models import polygon_area
from preloadcli.spec.text import terminal_safe

if TYPE_CHECKING:
    from preloadcli.runs.batch import SpecOutcome

__all__ = [
    "LONG_EVALUATION_POSES",
    "BatchProgress",
    "CertifierProgress",
    "ProgressBar",
    "estimated_poses",
]

#: A task with more poses than this is a "long evaluation" that gets a progress bar.
LONG_EVALUATION_POSES = 200_000


def estimated_poses(spec: Spec) -> int:
    """The number of poses a spec's task will have, estimated without building them.

    A path: its samples (a CSV path: 0, unknown). A workspace: the region's area over the
    squared resolution, times the orientation samples, plus the boundary.
    """
    task = spec.task
    if task.workspace is None:
        path = task.path
        return 0 if path is None or path.csv is not None else path.samples
    workspace = task.workspace
    region = workspace.region
    if isinstance(region, Disk):
        area = math.pi * region.radius**2
    elif isinstance(region, Rectangle):
        area = (region.max[0] - region.min[0]) * (region.max[1] - region.min[1])
    elif isinstance(region, Polygon):
        area = polygon_area(region.vertices)
    else:  # pragma: no cover - the spec admits only the three regions
        area = 0.0
    orientation = workspace.orientation
    count = orientation.samples if isinstance(orientation, OrientationRange) else 1
    return round(area / workspace.resolution**2 + workspace.boundary_samples) * count


class ProgressBar:
    """A rich progress bar on a stream, drawn only when the stream is a terminal.

    Use as a context manager; pass :meth:`update` wherever a ``progress(done, total)`` callable
    is taken. A ``total`` of None shows an indeterminate (pulsing) bar with the elapsed time.

    Parameters
    ----------
    description : str
        What is being done ("preload against radius").
    stream : TextIO
        Where to draw (standard error).
    terminal : bool
        Draw at all (``stream.isatty()``); when False every method does nothing.
    total : int, optional
        Steps in all, if known.
    counting : str, optional
        What the steps are ("poses"): the description then ends in the total the work
        reports (``checking 3,142,001 poses``), so that it says the count the bar counts to.
    """

    def __init__(
        self,
        description: str,
        stream: TextIO,
        *,
        terminal: bool,
        total: int | None = None,
        counting: str | None = None,
    ) -> None:
        self.description = description
        self.stream = stream
        self.terminal = terminal
        self.total = total
        self.counting = counting
        self._progress: Any = None
        self._task: Any = None

    def __enter__(self) -> Self:
        if self.terminal:
            from rich.console import Console
            from rich.markup import escape
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
            )

            self._progress = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=Console(file=self.stream),
                transient=True,
            )
            self._progress.start()
            self._task = self._progress.add_task(escape(self.description), total=self.total)
        return self

    def update(self, done: int, total: int | None, description: str | None = None) -> None:
        """``done`` of ``total`` steps are finished (``total`` None: not known)."""
        if self._progress is None:
            return
        from rich.markup import escape

        fields: dict[str, Any] = {"completed": done, "total": total}
        if description is None and self.counting is not None and total is not None:
            description = self.label(total)
        if description is not None:
            fields["description"] = escape(description)
        self._progress.update(self._task, **fields)

    def label(self, total: int | None) -> str:
        """The description for a total: ``checking 3,142,001 poses`` (with ``counting``)."""
        if self.counting is None or total is None:
            return self.description
        return f"{self.description} {total:,} {self.counting}"

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None


class BatchProgress(ProgressBar):
    """Progress of a batch: a :class:`ProgressBar` on a terminal, else plain lines.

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
        super().__init__("preload batch", stream, terminal=terminal, total=total)
        self.done = 0

    def advance(self, outcome: SpecOutcome) -> None:
        """One more spec has finished."""
        self.done += 1
        line = terminal_safe(f"{outcome.path}: {outcome.verdict}")
        if self.terminal:
            self.update(self.done, self.total, f"preload batch {line}")
        else:
            self.stream.write(f"[{self.done}/{self.total}] {line}\n")
            self.stream.flush()


class CertifierProgress:
    """One line on a terminal while the certifier runs, rewritten in place: boxes proven, the
    share of the task-and-tolerance volume proven, the lowest bound so far and the time left
    of the budget; nothing off a terminal (standard output is never touched).

    Pass it as the certifier's ``progress`` (it takes a
    :class:`~preloadcli.core.certifier_problem.Progress`, or None when a stage ends: the line is
    erased).

    Parameters
    ----------
    stream : TextIO
        Where to draw (standard error).
    terminal : bool
        Whether ``stream`` is a terminal; False: draw nothing.
    unit : str
        Of the efforts' bound (N or N m).
    """

    def __init__(self, stream: TextIO, *, terminal: bool, unit: str = "N") -> None:
        self.stream = stream
        self.terminal = terminal
        self.unit = unit
        self.shown = False

    def line(self, progress: Any) -> str:
        """The text of one progress line."""
        left = max(0.0, float(progress.seconds_left))
        time_left = "" if not math.isfinite(left) else f", {left:.0f} s left"
        if progress.stage == "design":
            return f"certifying: refining the certified design, {progress.boxes} boxes{time_left}"
        bound = progress.lowest_bound
        lowest = "not yet known" if not math.isfinite(bound) else f"{bound:.6g} {self.unit}"
        return (
            f"certifying: {progress.proven} boxes proven of {progress.boxes} evaluated, "
            f"{100 * progress.proven_share:.1f} % of the task-and-tolerance volume, lowest "
            f"bound {lowest}{time_left}"
        )

    def __call__(self, progress: Any) -> None:
        """Show ``progress`` (None: the work ended)."""
        if not self.terminal:
            return
        if progress is None:
            if self.shown:
                self.stream.write("\r\x1b[K")
                self.stream.flush()
                self.shown = False
            return
        self.stream.write("\r" + terminal_safe(self.line(progress))[:199] + "\x1b[K")
        self.stream.flush()
        self.shown = True
