"""Exceptions of preloadcli, built on the built-ins so callers can catch either."""

from __future__ import annotations


class PreloadError(Exception):
    """Base class of every error preloadcli raises on purpose."""


class SpecError(PreloadError, ValueError):
    """The spec, a file it names, or a command-line option is invalid (exit code 2).

    The message names the field (``robot.leg_length``) or the task pose, and what is allowed.

    Parameters
    ----------
    message : str
        The message.
    subject : str, optional
        The file the message begins with, when it names one itself (the spec loader's
        messages begin with the spec's name): a command line prefixes the others with the
        spec's name.
    """

    def __init__(self, message: str = "", subject: str | None = None) -> None:
        self.subject = subject
        super().__init__(message)

    def __reduce__(self) -> tuple[type[SpecError], tuple[object, ...]]:
        return type(self), (str(self), self.subject)


class UsageError(SpecError):
    """Command-line options that do not go together or cannot be served (exit code 2).

    The message begins with the options (``--map: a margin map needs a task.workspace``), so a
    command line does not prefix it with the spec's name.
    """


class OptionError(SpecError):
    """A value given to a function is invalid (exit code 2); at the command line, an option.

    The message names the Python parameter (``monte_carlo -1: must be >= 0``); the command line
    names its option instead (``--monte-carlo -1: must be >= 0``), so that the analysis speaks
    no command-line words.

    Parameters
    ----------
    parameter : str
        The parameter's name, as the function spells it (``"monte_carlo"``).
    value : object
        What was given.
    problem : str
        What is wrong with it and what is allowed (``"must be >= 0"``).
    """

    def __init__(self, parameter: str, value: object, problem: str) -> None:
        self.parameter = parameter
        self.value = value
        self.problem = problem
        super().__init__(f"{parameter} {self.value_text}: {problem}")

    @property
    def value_text(self) -> str:
        """The value as the message shows it: a string quoted, anything else as printed."""
        return repr(self.value) if isinstance(self.value, str) else str(self.value)

    def __reduce__(self) -> tuple[type[OptionError], tuple[str, object, str]]:
        return type(self), (self.parameter, self.value, self.problem)


class FileError(SpecError):
    """An input file cannot be read as one: missing, not a regular file, too large (exit code 2).

    Parameters
    ----------
    name : str
        How the message names the file.
    problem : str
        What is wrong (``"is a named pipe (FIFO), not a regular file"``).
    """

    def __init__(self, name: str, problem: str) -> None:
        self.name = name
        self.problem = problem
        super().__init__(f"{name}: {problem}", subject=name)

    def __reduce__(self) -> tuple[type[FileError], tuple[str, str]]:
        return type(self), (self.name, self.problem)


class OutsideFolderError(SpecError):
    """A file a spec names (``task.path.csv``) is outside the spec's folder (exit code 2).

    The message says how the spec allows it (``task.path.allow_outside: true``); a command line
    may add its own option.
    """


class TaskError(SpecError):
    """A task pose the robot cannot serve: unreachable, out of stroke or singular (exit code 2).

    Parameters
    ----------
    message : str
        Names the pose and what is wrong there.
    reason : str
        Why, in one word: ``unreachable`` (a leg cannot reach the pose), ``out_of_stroke`` (an
        actuator leaves its stroke), ``singular`` (the robot is singular or nearly so there, or
        the task crosses a singularity), or ``task`` (the method has no answer at that pose).
    """

    def __init__(self, message: str, reason: str = "task") -> None:
        self.reason = reason
        super().__init__(message)

    def __reduce__(self) -> tuple[type[TaskError], tuple[str, str]]:
        return type(self), (str(self), self.reason)


class InfeasibleError(PreloadError):
    """No preload makes the task backlash-free, or it violates a design limit (exit code 1)."""


class SolverError(PreloadError):
    """A numerical solver failed to give a checked answer (exit code 3): never a verdict.

    Distinct from :class:`InfeasibleError`, a proven infeasibility. The message lists what was
    tried.
    """
