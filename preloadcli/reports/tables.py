"""Per-pose side outputs: numeric tables as CSV (a vectorised writer) or as NumPy NPZ archives.

A JSON report summarises a task; the per-pose data of a large task (a workspace's margin map,
the forces along a path) goes to these side outputs, written whole or not at all through
:func:`preloadcli.reports.output.write_atomic`.

CSV: a header line, then one line per row, each number in C's ``% .8e`` format (nine
significant digits, fixed width: `` 1.23456789e+01``, ``-5.00000000e-03``), separated by commas.
The numbers are formatted by numpy for a block of rows at a time (:func:`format_rows`), which is
about ten times faster than ``numpy.savetxt``'s per-row formatting; the result is the same text
as Python's ``"% .8e" % value`` for every number.

NPZ: :func:`write_npz`, an uncompressed ``numpy.savez`` archive (one ``.npy`` member per array)
with fixed timestamps, so that the same arrays give the same bytes; read it with
``numpy.load(path)``.
"""

from __future__ import annotations

import functools
import zipfile
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import BinaryIO, NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ["BLOCK_ROWS", "NumericTable", "csv_chunks", "format_rows", "write_npz"]

BLOCK_ROWS = 2048
"""Rows formatted at a time: small enough for the temporaries to stay in the processor's
cache, large enough that numpy's per-call cost vanishes."""


@dataclass(frozen=True)
class NumericTable:
    """A per-pose side output: named columns of numbers, and the same as named arrays.

    Attributes
    ----------
    header : tuple of str
        The CSV column names, with their units (``"x [mm]"``).
    rows : ndarray, shape (n, len(header))
        The CSV rows, in the header's units.
    arrays : dict of str to ndarray
        The NPZ members: the same data in SI units, one named array per quantity (see the
        converter that made the table).
    """

    header: tuple[str, ...]
    rows: np.ndarray
    arrays: dict[str, np.ndarray]


_WIDTH = 16
"""Bytes per number: ``% .8e`` (15 characters for a decimal exponent below 100) and a comma."""
_TIE = 1e-6
"""A scaled mantissa this close to a half is formatted by Python, which rounds exactly."""


def _digit_table(width: int) -> np.ndarray:
    """The ASCII digits of 0 .. 10**width - 1, zero-padded, packed little-endian in uint32."""
    text = "".join(f"{i:0{width}d}" for i in range(10**width)).encode("ascii")
    chars = np.frombuffer(text, dtype=np.uint8).reshape(-1, width).astype(np.uint32)
    packed = np.zeros(10**width, dtype=np.uint32)
    for j in range(width):
        packed |= chars[:, j] << np.uint32(8 * j)
    return packed


class _Tables(NamedTuple):
    """The lookup tables of :func:`format_rows`."""

    four: np.ndarray
    """The four digits 0000 .. 9999."""
    lead: np.ndarray
    """Word 0 of a number by its two leading digits 0..99: the lead digit, the point, the
    second digit (the sign goes in the low byte)."""
    tail: np.ndarray
    """Word 2 by the last three digits 0..999, with the "e"."""
    exponent: np.ndarray
    """Word 3 by the decimal exponent -99..99 (index + 99): its sign and two digits (the
    separator goes in the high byte)."""
    decimal: np.ndarray
    """floor(log10(2**(b - 1))) by binary exponent b = -1100 .. 1100 (index b + 1100): the
    decimal exponent of a number in [2**(b - 1), 2**b), or one less."""
    power: np.ndarray
    """10**k for k = -110 .. 110 (index k + 110)."""
    scale: np.ndarray
    """The scale 10**(8 - k) of exponent k (index k + 110)."""


@functools.cache
def _tables() -> _Tables:
    """The lookup tables, built at the first table written (about 10 ms: not at import)."""
    two = _digit_table(2)
    power = np.array([10.0**k for k in range(-110, 111)])
    return _Tables(
        four=_digit_table(4),
        lead=((two & 0xFF) << 8) | np.uint32(46 << 16) | ((two >> 8) << 24),
        tail=_digit_table(3) | np.uint32(101 << 24),
        exponent=np.array(
            [(45 if k < 0 else 43) | (int(two[abs(k)]) << 8) for k in range(-99, 100)],
            dtype=np.uint32,
        ),
        decimal=np.floor((np.arange(-1100, 1101) - 1) * np.log10(2.0)).astype(np.intp),
        power=power,
        scale=power[::-1] * 1e8,
    )


@functools.lru_cache(maxsize=8)
def _separators(rows: int, columns: int) -> np.ndarray:
    """The high byte of each number's last word: a comma, or a newline after a row's last."""
    separators = np.full((rows, columns), 44 << 24, dtype=np.uint32)
    separators[:, -1] = 10 << 24
    separators.flags.writeable = False
    return separators.ravel()


def _python_rows(block: np.ndarray) -> bytes:
    """The reference formatting, for blocks with non-finite values or exponents beyond 97."""
    lines = [",".join(f"{value: .8e}" for value in row) for row in block.tolist()]
    return ("\n".join(lines) + "\n").encode("ascii")


def format_rows(block: npt.ArrayLike) -> bytes:
    """Rows of numbers as CSV lines, each number as ``"% .8e" % value``.

    Parameters
    ----------
    block : array_like, shape (n, c)
        The rows.

    Returns
    -------
    bytes
        ``n`` lines of ``c`` comma-separated numbers, each line ending in a newline.

    Notes
    -----
    For finite numbers with a decimal exponent within +-97 the text is built by numpy: the
    decimal exponent from the binary one (``frexp``) and a table of powers of ten, the
    nine-digit mantissa ``rint(|v| * 10**(8 - e))`` (corrected where it falls outside
    [1e8, 1e9), near a power of ten), and the characters from lookup tables, packed four to a
    32-bit word: `` d.d`` (sign, lead digit, point, second digit), ``dddd``, ``ddde`` and
    ``+dd,``. Scaling rounds twice at most (about 2e-7 in the mantissa); a number whose scaled
    mantissa lies within 1e-6 of a half (about two in a million) is formatted by Python, so
    that every digit is the correctly rounded one. Other blocks (NaN, infinities, 3-digit
    exponents) are formatted by Python throughout.
    """
    values = np.asarray(block, dtype=np.float64)
    rows, columns = values.shape
    flat = values.ravel()
    safe = np.abs(flat)
    zero = safe == 0
    safe[zero] = 1.0  # a harmless exponent, cleared below
    if not np.all(np.isfinite(safe)):
        return _python_rows(values)
    tables = _tables()
    _, binary = np.frexp(safe)  # safe in [2**(binary - 1), 2**binary)
    exponent = tables.decimal[binary + 1100]  # floor(log10(safe)) or one less
    if exponent.min() < -98 or exponent.max() > 96:  # subnormal or a 3-digit exponent
        return _python_rows(values)
    exponent += safe >= tables.power[exponent + 111]
    scaled = safe * tables.scale[exponent + 110]
    mantissa = np.rint(scaled)
    for wrong, step in ((mantissa < 1e8, -1), (mantissa >= 1e9, 1)):
        if wrong.any():  # a power of ten rounded, or 999999999.5 rounded up
            exponent[wrong] += step
            scaled[wrong] = safe[wrong] * tables.scale[exponent[wrong] + 110]
            mantissa[wrong] = np.rint(scaled[wrong])
    near_tie = np.abs(scaled - mantissa) > 0.5 - _TIE
    mantissa[zero] = 0.0
    exponent[zero] = 0
    top = np.floor(mantissa / 1e7)  # the two leading digits (exact: a quotient of integers)
    rest = mantissa - top * 1e7
    middle = np.floor(rest / 1e3)
    words = np.empty((flat.size, 4), dtype="<u4")
    sign = np.signbit(flat) * np.uint32(13) + np.uint32(32)
    words[:, 0] = tables.lead[top.astype(np.intp)] | sign
    words[:, 1] = tables.four[middle.astype(np.intp)]
    words[:, 2] = tables.tail[(rest - middle * 1e3).astype(np.intp)]
    words[:, 3] = tables.exponent[exponent + 99] | _separators(rows, columns)
    if near_tie.any():
        chars = words.view(np.uint8).reshape(flat.size, _WIDTH)
        for index in np.flatnonzero(near_tie):
            chars[index, :15] = np.frombuffer(f"{flat[index]: .8e}".encode("ascii"), np.uint8)
    return words.tobytes()


def csv_chunks(table: NumericTable) -> Iterator[bytes]:
    """A numeric table as CSV, chunk by chunk (for :func:`~.output.write_atomic`).

    Yields
    ------
    bytes
        The header line, then the rows, :data:`BLOCK_ROWS` at a time (see :func:`format_rows`).
    """
    rows = np.asarray(table.rows, dtype=np.float64)
    if rows.ndim != 2 or rows.shape[1] != len(table.header):
        raise ValueError(f"a table of {len(table.header)} columns, got shape {rows.shape}")
    yield (",".join(table.header) + "\n").encode("utf-8")
    for start in range(0, rows.shape[0], BLOCK_ROWS):
        yield format_rows(rows[start : start + BLOCK_ROWS])


def write_npz(stream: BinaryIO, arrays: Mapping[str, npt.ArrayLike]) -> None:
    """Arrays as an uncompressed NPZ archive (what ``numpy.savez`` writes) into a binary
    stream, byte for byte the same for the same arrays (fixed member timestamps);
    ``numpy.load`` reads it.

    Parameters
    ----------
    stream : binary file
        Where to write (for an output file, :func:`~.output.open_atomic`'s stream).
    arrays : mapping of str to array_like
        Member names (without ``.npy``) and their arrays; no object arrays.
    """
    with zipfile.ZipFile(stream, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as archive:
        for name, array in arrays.items():
            member = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with archive.open(member, "w", force_zip64=True) as part:
                np.lib.format.write_array(part, np.asarray(array), allow_pickle=False)
