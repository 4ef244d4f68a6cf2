"""The ``preload`` command line: parse the options, call :mod:`preloadcli.api`, render.

Exit codes: 0 success (for checks: the design passes); 1 the design fails its check (backlash
possible, or a design limit not met) or no design is found (none meets the sampled constraints,
or none is certified within the certified design's trust limit); 2 bad input (unreadable file,
invalid spec, bad option); 3 an internal error (never a verdict). The verdict is
:func:`preloadcli.analysis.judge`'s, the same as the report's ``passed``. Reports go to standard
output (or ``-o FILE``, written atomically); messages go to standard error.

The modules: :mod:`~preloadcli.cli.app` (the application, its error handling and messages),
:mod:`~preloadcli.cli.options` (the options, declared once), :mod:`~preloadcli.cli.render`
(reports, figures, side tables, progress and messages), and the commands:
:mod:`~preloadcli.cli.design` (solve, check), :mod:`~preloadcli.cli.studies` (statics,
stiffness), :mod:`~preloadcli.cli.runs` (batch, sweep, synthesize) and
:mod:`~preloadcli.cli.setup` (init, schema), registered in that order. Heavy modules (scipy,
the analysis) are imported inside the commands so that ``--help`` and option errors stay fast.
"""

from __future__ import annotations

import sys

from preloadcli.cli.app import OPTION_NAMES, TRACEBACK_VARIABLE, app, internal_error

# isort: split
# The command modules, in the order of ``preload --help``: importing one registers its commands.
from preloadcli.cli import design  # isort: split

from preloadcli.cli import studies  # isort: split

from preloadcli.cli import runs  # isort: split

from preloadcli.cli import setup

__all__ = ["OPTION_NAMES", "TRACEBACK_VARIABLE", "app", "main"]

_COMMANDS = (design, studies, runs, setup)  # imported for the commands they register


def main() -> None:
    """Console-script entry point: any exception the commands did not turn into an exit code
    is an internal error (exit 3, one line)."""
    try:
        app()
    except Exception as error:
        internal_error(error)
        sys.exit(3)
