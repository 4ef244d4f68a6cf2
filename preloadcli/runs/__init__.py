"""Runs of many analyses, above the analysis layer and below the command line: ``batch`` over
spec files, ``sweep`` over a factorial of designs, ``synthesis`` over free values, all through
the executors of :mod:`preloadcli.runs.executors`."""
