"""Paths read from a CSV file of poses (columns x, y, theta and an optional t, with units)."""

from __future__ import annotations

import csv
import io
import re
from array import array
from pathlib import Path

import numpy as np

from preloadcli.vocabulary import TaskKind

from ..errors import OutsideFolderError, SpecError
from ..spec.files import MAX_CSV_BYTES, open_input
from ..spec.text import MAX_NAME, printable, quote, shorten
from ..spec.units import MAX_MAGNITUDE, unit_factor
from .base import FloatArray, TaskPoses

_CSV_HEADER = re.compile(r"\s*([A-Za-z_]\w*)\s*(?:\[([^\]]*)\]|\(([^)]*)\))\s*")


_CSV_COLUMNS = {"x": "length", "y": "length", "theta": "angle"}


#: Optional columns of a CSV path: ``t``, the instant of each pose (a timed path).
_CSV_OPTIONAL = {"t": "time"}


_CSV_DIMENSIONS = {**_CSV_COLUMNS, **_CSV_OPTIONAL}


def csv_file(base_dir: str | Path, name: str, allow_outside: bool = False) -> Path:
    """The file that ``task.path.csv`` names: ``name`` relative to ``base_dir``, which it must
    stay inside unless ``allow_outside``.

    Parameters
    ----------
    base_dir : str or Path
        The spec's folder (the current folder for a spec on standard input).
    name : str
        The ``task.path.csv`` value: a relative path, or an absolute one.
    allow_outside : bool
        ``task.path.allow_outside`` (or the command line's ``--allow-outside``).

    Returns
    -------
    Path
        ``base_dir / name``.

    Raises
    ------
    OutsideFolderError
        If, once symbolic links and ``..`` are resolved, the file is not inside ``base_dir``
        (an absolute path elsewhere, ``../``, a link out), unless ``allow_outside``. A spec from
        elsewhere could otherwise make preloadcli read any file on the machine and quote it.
    SpecError
        If the path cannot be resolved (a loop of symbolic links).
    """
    folder = Path(base_dir)
    path = folder / name
    if allow_outside:
        return path
    given = quote(name, MAX_NAME)
    try:
        resolved, inside = path.resolve(), folder.resolve()
    except (OSError, RuntimeError) as error:  # RuntimeError: a loop of symbolic links
        raise SpecError(f"task.path.csv {given}: cannot resolve it: {error}") from None
    except ValueError:  # a NUL character
        raise SpecError(f"task.path.csv {given}: a file name cannot contain NUL") from None
    if not resolved.is_relative_to(inside):
        raise OutsideFolderError(
            f"task.path.csv {given}: the file is outside the spec's folder "
            f"{shorten(str(inside))} (it is {shorten(str(resolved))}); move it into that "
            "folder or set task.path.allow_outside: true"
        )
    return path


def csv_path(
    file: str | Path,
    max_poses: int | None = None,
    budget_source: str = "analysis.max_poses",
    oriented: bool = True,
) -> TaskPoses:
    """Poses read from a CSV file whose header names each column and its unit.

    The header is ``x [mm], y [mm], theta [deg]`` or ``x (mm), ...``: the columns x, y and theta
    (any order, names case-insensitive), each with a unit of its dimension (see
    :mod:`preloadcli.spec.units`), and optionally ``t [s]``, the instant of each pose (a timed
    path, docs/dynamics.md; t must increase). Blank lines are skipped. The rows are the poses,
    in order.
    The file must be a regular file of at most :data:`~preloadcli.spec.files.MAX_CSV_BYTES`
    (256 MiB); it is read as a stream, about 24 bytes of memory per pose.

    Parameters
    ----------
    file : str or Path
        The CSV file.
    max_poses : int, optional
        Pose budget: reading stops with an error past this many rows; None for none.
    budget_source : str
        Where the budget comes from, for the message.
    oriented : bool
        Whether the robot's end effector has an orientation: without one (a point) the theta
        column is optional (every row 0 where given; without it the poses' theta is 0).

    Returns
    -------
    TaskPoses
        One pose per row [m, m, rad], ``kind=TaskKind.path``, ``closed=False``.

    Raises
    ------
    SpecError
        If the file is missing, not a regular file, too large or cannot be read, a column is
        missing, unknown, repeated or has no or a bad unit, a row has the wrong number of cells,
        a cell is longer than the csv module's field limit or not a finite number within
        1e12 in SI (the message names the line and the column and quotes at most 40 characters
        of the cell), there are more rows than ``max_poses``, or fewer than two.
    """
    path = Path(file)
    name = shorten(str(path))
    try:
        with io.TextIOWrapper(
            open_input(path, MAX_CSV_BYTES, "a CSV file of poses", name),
            encoding="utf-8-sig",
            newline="",
        ) as stream:
            poses, times = _read_csv(name, stream, max_poses, budget_source, oriented)
    except UnicodeDecodeError:
        raise SpecError(f"{name}: not UTF-8 text (task.path.csv)") from None
    except OSError as error:
        raise SpecError(f"{name}: cannot read (task.path.csv): {error.strerror}") from None
    timed = "" if times is None else f", timed over {times[-1] - times[0]:g} s"
    return TaskPoses(
        poses=poses,
        kind=TaskKind.path,
        closed=False,
        description=f"path of {poses.shape[0]} poses from {shorten(path.name)}{timed}",
        times=times,
    )


def _csv_header(
    name: str, header: list[str], line: int, oriented: bool
) -> tuple[list[int], FloatArray, bool]:
    """The column of x, y, theta (theta optional for a robot that is not ``oriented``; and t,
    when given) in the file, the SI factor of each file column, and whether theta is given."""
    expected = "x, y and theta" if oriented else "x and y (and theta, every row 0)"
    example = "x [mm], y [mm], theta [deg]" if oriented else "x [mm], y [mm]"
    order: dict[str, int] = {}
    factors = np.empty(len(header))
    for j, cell in enumerate(header):
        where = f"{name}: line {line}, column {j + 1} {quote(cell.strip())}"
        match = _CSV_HEADER.fullmatch(cell)
        if match is None:
            raise SpecError(f"{where}: expected a column name and a unit, e.g. x [mm]")
        column, unit = match.group(1).lower(), (match.group(2) or match.group(3) or "").strip()
        if column not in _CSV_DIMENSIONS:
            raise SpecError(
                f"{where}: unknown column {quote(column)}; expected {expected} "
                "(and t, for a timed path)"
            )
        if column in order:
            raise SpecError(f"{where}: column {column} is given twice")
        if not unit:
            raise SpecError(f"{where}: missing unit, e.g. {column} [mm]")
        try:
            factors[j] = unit_factor(unit, _CSV_DIMENSIONS[column])
        except ValueError as error:
            raise SpecError(f"{where}: {error}") from None
        order[column] = j
    required = [column for column in _CSV_COLUMNS if oriented or column != "theta"]
    missing = [column for column in required if column not in order]
    if missing:
        raise SpecError(
            f"{name}: line {line}: missing column {', '.join(missing)}; the header must "
            f"name {expected} with units, e.g. {example}"
        )
    columns = [order[column] for column in _CSV_DIMENSIONS if column in order]
    return columns, factors, "theta" in order


def _read_csv(
    name: str, stream: io.TextIOWrapper, max_poses: int | None, budget_source: str, oriented: bool
) -> tuple[FloatArray, FloatArray | None]:
    """The poses of a CSV stream [m, m, rad] (theta 0 unless ``oriented``) and, with a ``t``
    column, their instants [s] (increasing); ``name`` names the file in messages."""
    reader = csv.reader(stream)
    try:
        header = next((row for row in reader if any(cell.strip() for cell in row)), None)
        if header is None:
            raise SpecError(f"{name}: empty; expected a header such as x [mm], y [mm], theta [deg]")
        header_line = reader.line_num
        columns, factors, has_theta = _csv_header(name, header, header_line, oriented)
        width = len(header)
        values = array("d")
        lines = array("q")
        rows = 0
        for row in reader:
            if len(row) == width:
                try:
                    values.extend(map(float, row))
                    lines.append(reader.line_num)
                    rows += 1
                except ValueError:
                    del values[width * rows :]
                    if any(cell.strip() for cell in row):
                        _raise_bad_cell(name, row, reader.line_num, header)
            elif any(cell.strip() for cell in row):
                raise SpecError(
                    f"{name}: line {reader.line_num}: expected {len(header)} cells, got {len(row)}"
                )
            if max_poses is not None and rows > max_poses:
                raise SpecError(
                    f"task: {name} has more than {max_poses} rows of poses, beyond the pose "
                    f"budget of {max_poses} ({budget_source}); raise analysis.max_poses or use "
                    "a shorter task.path.csv"
                )
    except csv.Error as error:  # a cell over the csv module's field limit, a NUL byte...
        raise SpecError(f"{name}: line {reader.line_num}: {error}") from None
    if rows < 2:
        raise SpecError(f"{name}: needs at least 2 rows of poses, got {rows}")
    raw = np.frombuffer(values, dtype=np.float64).reshape(rows, width)
    _check_cells(name, raw, factors, header, lines)
    table = (raw * factors)[:, columns]
    if not has_theta:  # a point's poses, given as x and y: theta 0
        table = np.insert(table, 2, 0.0, axis=1)
    if table.shape[1] == 3:
        return table, None
    times = table[:, 3]
    step = np.diff(times)
    if not np.all(step > 0):
        k = int(np.argmin(step > 0))
        raise SpecError(
            f"{name}: line {lines[k + 1]}, column {printable(header[columns[-1]].strip())}: t "
            f"must increase from row to row, got {times[k + 1]:g} s after {times[k]:g} s"
        )
    return table[:, :3], times


def _check_cells(
    name: str, raw: FloatArray, factors: FloatArray, header: list[str], lines: array[int]
) -> None:
    """Refuse a cell that is not finite, or beyond MAX_MAGNITUDE in SI, naming its line."""
    bad = ~np.isfinite(raw) | ~(np.abs(raw * factors) <= MAX_MAGNITUDE)
    if not bad.any():
        return
    k, j = (int(v) for v in np.argwhere(bad)[0])
    problem = (
        "must be a finite number"
        if not np.isfinite(raw[k, j])
        else f"magnitude beyond {MAX_MAGNITUDE:g} in SI units"
    )
    raise SpecError(
        f"{name}: line {lines[k]}, column {printable(header[j].strip())}: {problem}, "
        f"got {raw[k, j]:g}"
    )


def _raise_bad_cell(name: str, row: list[str], line: int, header: list[str]) -> None:
    """Raise SpecError naming the first cell of ``row`` that is not a number."""
    for j, cell in enumerate(row):
        try:
            float(cell)
        except ValueError:
            raise SpecError(
                f"{name}: line {line}, column {printable(header[j].strip())}: "
                f"must be a number, got {quote(cell.strip())}"
            ) from None
    raise SpecError(f"{name}: line {line}: a cell is not a number")  # not reached
