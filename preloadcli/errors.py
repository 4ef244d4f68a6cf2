"""Exceptions of preloadcli, built on the built-ins so callers can catch either."""


class PreloadError(Exception):
    """Base class of every error preloadcli raises on purpose."""


class SpecError(PreloadError, ValueError):
    """The spec, a file it names, or a command-line option is invalid (exit code 2).

    The message names the field (``robot.leg_length``) or the task pose, and what is allowed.
    """


class TaskError(SpecError):
    """A task pose the robot cannot serve: unreachable, out of stroke or singular (exit code 2)."""


class InfeasibleError(PreloadError):
    """No preload makes the task backlash-free, or it violates a design limit (exit code 1)."""
