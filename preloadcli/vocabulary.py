"""The words of preloadcli: every closed set of choices, each defined once.

The spec models, the command line, the analysis, the solvers and the reports all use these
enumerations, so that a new method, objective or format is added in one place and every layer
(the spec's JSON Schema, ``--help``, the error messages, the report schemas) follows. Each is a
:class:`enum.StrEnum`: a member *is* its string (``Method.paper == "paper"``), so plain strings
are accepted wherever a member is expected.

This module is a leaf: it imports nothing of preloadcli but its errors.
"""

from __future__ import annotations

from collections.abc import Sequence
from enum import StrEnum
from typing import Self

from preloadcli.errors import OptionError

__all__ = [
    "BatchMode",
    "CertificateStatus",
    "Choice",
    "DesignFailure",
    "DesignObjective",
    "FailureReason",
    "Method",
    "NoteSeverity",
    "Objective",
    "PlotFormat",
    "PsiMode",
    "ReportFormat",
    "ReportKind",
    "SpringKind",
    "SpringLimit",
    "TableFormat",
    "TaskKind",
    "Verdict",
    "VerdictScope",
    "VertexMap",
    "WrenchKind",
    "either",
]


def either(words: Sequence[str]) -> str:
    """Words in prose, as a message lists choices: ``"a, b or c"``."""
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + f" or {words[-1]}"


class Choice(StrEnum):
    """Base of every vocabulary: a closed set of words with one way to read and list them."""

    @classmethod
    def parse(cls, value: str, parameter: str) -> Self:
        """The member named ``value``.

        Parameters
        ----------
        value : str
            The word (a member is accepted as it is).
        parameter : str
            The name of what ``value`` was given for, for the error message (``"method"``).

        Raises
        ------
        OptionError
            ``value`` is not one of the words; the message lists them.

        Examples
        --------
        >>> Method.parse("paper", "method")
        <Method.paper: 'paper'>
        >>> Method.parse("gradient", "method")
        Traceback (most recent call last):
        ...
        preloadcli.errors.OptionError: method 'gradient': must be paper or robust
        """
        try:
            return cls(value)
        except ValueError:
            raise OptionError(parameter, value, f"must be {cls.choices()}") from None

    @classmethod
    def choices(cls) -> str:
        """The words in prose: ``"a, b or c"``."""
        return either([member.value for member in cls])


class Method(Choice):
    """The preload design method of ``solve``: the paper's algorithm (Sec. 4, Eq. 31) or the
    exact robust minimum (a convex program over every pose and actuator)."""

    paper = "paper"
    robust = "robust"


class Objective(Choice):
    """What the robust method minimises: the springs' elastic energy at the home pose (the
    paper's F, Eq. 23), the largest preload, or the sum of the preloads."""

    energy = "energy"
    max_torque = "max_torque"
    sum = "sum"


class PsiMode(Choice):
    """How the spring angles along a path are found: exact kinematics, or the diagnostic
    forward-Euler integration of Eq. 9 that reproduces the paper's published numbers."""

    exact = "exact"
    integrated = "integrated"


class VertexMap(Choice):
    """The vertex-velocity transformation of the homogeneous stiffness (Eqs. 40-42): the
    paper's as printed, or the least-squares one (defined at every orientation)."""

    paper = "paper"
    least_squares = "least_squares"


class BatchMode(Choice):
    """What ``batch`` runs on each spec; ``auto``: ``check`` where the spec has a ``design``
    section, else ``solve``."""

    auto = "auto"
    solve = "solve"
    check = "check"


class Verdict(Choice):
    """The outcome of one spec of a batch: ``pass`` (the design passes), ``fail`` (it does not,
    or no design was found), ``error`` (the spec is invalid or the run crashed)."""

    passed = "pass"
    failed = "fail"
    error = "error"


class VerdictScope(Choice):
    """What a verdict covers: ``certified`` (a certificate over the continuous task and every
    robot within the spec's tolerances was computed: every command's default) or ``sampled``
    (``--no-certify``: the sampled poses, and the manufactured robots drawn within the
    tolerances; nothing is proven between them)."""

    sampled = "sampled"
    certified = "certified"


class DesignObjective(Choice):
    """What ranks the designs of a sweep and what synthesis optimises: the springs' elastic
    energy at the home pose, the largest preload or the sum of the preloads (least first; the
    robust method then minimises the same), the least margin over the task, or the least of a
    stiffness performance index of Table 1 over the task (largest first)."""

    energy = "energy"
    max_torque = "max_torque"
    sum = "sum"
    margin = "margin"
    spi1 = "spi1"
    spi2 = "spi2"
    spi3 = "spi3"
    spi4 = "spi4"

    @property
    def maximised(self) -> bool:
        """Larger is better (the margin and the stiffness indices)."""
        return self in (
            DesignObjective.margin,
            DesignObjective.spi1,
            DesignObjective.spi2,
            DesignObjective.spi3,
            DesignObjective.spi4,
        )


class DesignFailure(Choice):
    """Why a design of a sweep or a synthesis does not pass: its check fails (backlash, a
    design limit, a manufactured robot drawn within the tolerances, no certificate), it has no
    preload (infeasible), its task is not served
    (unreachable, out of stroke, singular), the spec with its values is invalid, or the run
    failed (a solver failure, a timeout, an internal error or a lost worker)."""

    backlash = "backlash"
    limits = "limits"
    tolerances = "tolerances"
    not_certified = "not_certified"
    infeasible = "infeasible"
    unreachable = "unreachable"
    out_of_stroke = "out_of_stroke"
    singular = "singular"
    task = "task"
    invalid = "invalid"
    solver_failure = "solver_failure"
    timeout = "timeout"
    error = "error"


class TableFormat(Choice):
    """How the rows of a sweep are written: text or Markdown tables, JSON, CSV or Parquet."""

    text = "text"
    markdown = "markdown"
    json = "json"
    csv = "csv"
    parquet = "parquet"


class TaskKind(Choice):
    """What a task is: a path (poses in order) or a workspace (a grid of poses)."""

    path = "path"
    workspace = "workspace"


class ReportKind(Choice):
    """The commands whose reports have a JSON Schema (``preload schema --report KIND``)."""

    solve = "solve"
    check = "check"
    statics = "statics"
    stiffness = "stiffness"
    batch = "batch"
    sweep = "sweep"
    synthesize = "synthesize"


class ReportFormat(Choice):
    """How a report is rendered: rich text tables, Markdown or JSON. Any case is accepted, and
    ``md`` for ``markdown``."""

    text = "text"
    markdown = "markdown"
    json = "json"

    @classmethod
    def _missing_(cls, value: object) -> ReportFormat | None:
        if not isinstance(value, str):
            return None
        word = value.strip().lower()
        word = {"md": "markdown"}.get(word, word)
        return next((member for member in cls if member.value == word), None)


class PlotFormat(Choice):
    """The file format of the figures."""

    png = "png"
    svg = "svg"


class SpringKind(Choice):
    """What each spring is: an ideal linear spring (a rate only), a helical torsion spring of
    round wire, a leaf (blade) flexure or a right circular notch hinge
    (:mod:`preloadcli.core.springs`)."""

    ideal = "ideal"
    helical_torsion = "helical_torsion"
    leaf = "leaf"
    notch = "notch"


class SpringLimit(Choice):
    """The limits a real spring part is checked against over the task
    (:func:`preloadcli.core.springs.part_limits`)."""

    stress = "stress"
    fatigue = "fatigue"
    direction = "direction"
    coil_clearance = "coil_clearance"


class WrenchKind(Choice):
    """The kind of a centred admissible wrench set (:mod:`preloadcli.core.wrench`): the
    paper's norm ball, a force disk times a moment interval, a box, an ellipsoid."""

    norm_bound = "norm_bound"
    force_moment = "force_moment"
    box = "box"
    ellipsoid = "ellipsoid"


class FailureReason(Choice):
    """Why a mounted design does not pass, one word per reason of its verdict: backlash under
    the closed-form worst case or a case (said per actuator as well), backlash found by
    Monte Carlo wrenches, a margin short of ``limits.margin``, a spring torque, travel or
    assembly angle beyond its limit, a spring part beyond its limits, manufactured robots
    within the tolerances failing, or no certificate over the continuous task."""

    backlash = "backlash"
    monte_carlo = "monte_carlo"
    margin = "margin"
    spring_torque = "spring_torque"
    spring_travel = "spring_travel"
    assembly_angle = "assembly_angle"
    spring_part = "spring_part"
    tolerances = "tolerances"
    not_certified = "not_certified"


class BatchFailure(Choice):
    """Why a spec of a batch did not pass, as CI reads it (the JUnit type): backlash possible
    (an effort can fall below ``-epsilon``: at a sample, under a sampled wrench, on a
    manufactured robot, or where the certifier found it), the design fails otherwise (a
    margin, a limit, no certificate), no design was found (no preload meets the sampled
    constraints, or none is certified near the sampled optimum), the spec is invalid, the run
    crashed, or it timed out."""

    backlash = "backlash"
    design = "design"
    infeasible = "infeasible"
    invalid_spec = "invalid_spec"
    internal = "internal"
    timeout = "timeout"


class NoteSeverity(Choice):
    """What a note of a result is to its reader: information, or a warning to act on (the
    command line repeats a warning on standard error)."""

    information = "information"
    warning = "warning"


class CertificateStatus(Choice):
    """What the certifier proved of a design over the continuous task (and the tolerances):
    every effort above the threshold, a backlash found (a counterexample), or neither within
    its budget."""

    certified = "certified"
    backlash = "backlash"
    undecided = "undecided"
