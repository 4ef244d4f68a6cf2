"""Runs of many analyses: ``batch`` over spec files (and, later, design sweeps), above the
analysis layer and below the command line."""
