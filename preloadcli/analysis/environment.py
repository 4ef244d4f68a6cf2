"""The environment variables an analysis reads, checked before a command runs."""

from __future__ import annotations

from preloadcli.core import compiled, compiled_intervals, intervals
from preloadcli.errors import UsageError


def check_environment() -> None:
    """Refuse an interval implementation that cannot be served (``PRELOADCLI_INTERVALS``) or
    an unknown choice of the fused tapes (``PRELOADCLI_FUSED``).

    Raises
    ------
    UsageError
        ``PRELOADCLI_INTERVALS`` is not one of its values, or asks for the compiled interval
        operations where numba is not installed; ``PRELOADCLI_FUSED`` is not one of its values.
    """
    try:
        compiled_intervals.fused_setting()
        setting = intervals.implementation_setting()
    except ValueError as error:
        raise UsageError(f"environment variable {error}") from None
    if setting == "compiled" and not compiled.available():
        raise UsageError(
            f"environment variable {intervals.IMPLEMENTATION_VARIABLE}=compiled: needs numba "
            "(pip install 'preloadcli[fast]'), or set it to auto or numpy"
        )
