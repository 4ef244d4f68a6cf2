"""Runs of many analyses, above the analysis layer and below the command line: ``batch`` over
spec files, ``sweep`` over a factorial of designs, ``synthesis`` over free values, all through
the executors of :mod:`preloadcli.runs.executors`. Their defaults are here, so that the command
line declares its options without importing the executors."""

#: Default time limit of one task [s]: generous, a certified workspace can take minutes.
DEFAULT_TIMEOUT = 3600.0
#: Default retries of a task that raised or whose worker died.
DEFAULT_RETRIES = 2
