"""How messages show what a user gave: values of a spec and cells of a file, short and on one line.

A message quotes at most :data:`MAX_QUOTED` characters of a value or of a file's content (the
offending cell), with control characters escaped, so that no message reproduces a file or breaks
a terminal line.
"""

from __future__ import annotations

import math
import re

__all__ = [
    "MAX_NAME",
    "MAX_QUOTED",
    "count_text",
    "describe",
    "dotted",
    "printable",
    "quote",
    "shorten",
    "terminal_safe",
]

MAX_QUOTED = 40
"""Most characters of a value or of a file's content that a message quotes."""
MAX_NAME = 200
"""Most characters of a file name (from a spec) that a message shows."""


def printable(text: str) -> str:
    r"""``text`` with control characters escaped (``\r``), so that a message stays on its line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode() for c in text)


#: Characters a terminal acts on rather than shows: C0 controls but newline and tab, DEL, C1
#: controls (U+0080-U+009F: 0x9B alone starts an escape sequence on some terminals), and the
#: bidirectional formatting characters that reorder what is shown (U+061C, U+200E-F,
#: U+202A-E, U+2066-9).
_TERMINAL_ACTIVE = re.compile(
    "[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069]"
)


def terminal_safe(text: str) -> str:
    r"""``text`` with every character a terminal would act on (an escape sequence's ESC, a
    carriage return, a bidirectional override) escaped as ``\x1b``, ``\r``, ``\u202e``;
    newlines, tabs and every printable character (any script, emoji) kept.

    For what reaches a terminal from a spec or a file: report text and Markdown, messages.

    Examples
    --------
    >>> print(terminal_safe("robot \x1b[31mred\x1b[0m"))
    robot \x1b[31mred\x1b[0m
    """
    return _TERMINAL_ACTIVE.sub(lambda match: match[0].encode("unicode_escape").decode(), text)


def quote(text: str, limit: int = MAX_QUOTED) -> str:
    """``text`` in double quotes, control characters escaped, cut to ``limit`` characters."""
    shown = printable(text)
    return f'"{shown}"' if len(shown) <= limit else f'"{shown[: limit - 3]}..."'


def shorten(name: str, limit: int = MAX_NAME) -> str:
    """A file name for a message: control characters escaped, its middle cut beyond ``limit``."""
    shown = printable(name)
    if len(shown) <= limit:
        return shown
    half = (limit - 3) // 2
    return f"{shown[:half]}...{shown[-half:]}"


def dotted(keys: tuple[str | int, ...]) -> str:
    """A location in a document as messages name it: ``wrench.cases[1][2]``, control
    characters escaped."""
    text = ""
    for key in keys:
        text += f"[{key}]" if isinstance(key, int) else (f".{key}" if text else str(key))
    return printable(text)


def count_text(count: float) -> str:
    """A count for a message: its digits below 1e15, else ``1e+30`` (or ``more than 1e308``,
    also for an integer too large for a float)."""
    if isinstance(count, int) and count < 10**15:
        return str(count)
    try:
        number = float(count)
    except OverflowError:
        return "more than 1e308"
    if not math.isfinite(number):
        return "more than 1e308"
    return f"{number:.3g}" if number >= 1e15 else str(round(number))


def describe(value: object) -> str:
    """A value as a message shows it: ``null``, ``true``, ``"text"``, ``a mapping``, ``[1, 2]``.

    Strings are quoted (see :func:`quote`); other values are cut to :data:`MAX_QUOTED` characters.
    """
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return quote(value)
    if isinstance(value, dict):
        return "a mapping"
    try:
        text = printable(repr(value))
    except ValueError:  # an integer beyond Python's digit limit for str()
        return "an integer of more than 4300 digits"
    return text if len(text) <= MAX_QUOTED else text[: MAX_QUOTED - 3] + "..."
