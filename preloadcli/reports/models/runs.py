"""The reports of the runs over many specs or designs: ``batch``, ``sweep``, ``synthesize``."""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field, JsonValue

from preloadcli.reports.models.common import (
    Pose,
    ReportModel,
    Vector3,
    absent_when_none,
    read,
)
from preloadcli.spec import Spec
from preloadcli.vocabulary import (
    BatchFailure,
    BatchMode,
    DesignFailure,
    DesignObjective,
    Method,
    Verdict,
)

# --- batch ---------------------------------------------------------------------------------------


class BatchEntry(ReportModel):
    """What happened to one spec of a batch."""

    path: str
    """The spec file, as found."""
    name: str
    """The spec's name ("" when it could not be read)."""
    mode: Literal["solve", "check"] | None
    """What was run; null when the spec could not be read far enough to choose."""
    verdict: Verdict
    """pass (the design passes, as solve or check would say: exit 0), fail (it does not, or no
    design was found: exit 1) or error (invalid spec: exit 2; a crash: exit 3)."""
    exit_code: int
    """What solve or check would have exited with: 0, 1, 2 or 3."""
    message: str
    """Why it failed or errored, one line per problem; for a pass, a short description."""
    preloads: Vector3 | None
    """The solved or checked preloads [N m]; null on error or when infeasible."""
    min_margin: float | None
    """The report's min_margin_with_cases [effort_unit]: negative where backlash is possible;
    null on error or when infeasible."""
    effort_unit: Literal["N", "N m"] | None
    """The unit of min_margin: N for prismatic actuators, N m for revolute ones; null when the
    spec could not be read."""
    verdict_scope: Literal["sampled", "certified"] | None
    """What the pass or fail covers: certified (the default: over the continuous task and the
    spec's tolerances) or sampled (--no-certify: at the sampled poses, and on the spec's
    analysis.tolerance_samples manufactured robots where it has tolerances); null on error or
    when infeasible."""
    failure: BatchFailure | None = None
    """Why it did not pass: backlash (an effort can fall below -epsilon), design (it fails
    otherwise: a margin, a limit, no certificate), infeasible, invalid_spec, internal or
    timeout; null for a pass."""


class BatchTotals(ReportModel):
    """How many specs had each verdict."""

    specs: int
    """Specs in the batch."""
    passed: int = Field(alias="pass")
    """Specs that pass."""
    failed: int = Field(alias="fail")
    """Specs that fail."""
    error: int
    """Specs that are invalid or crashed."""
    exit_code: int
    """The batch's exit code: the largest of the specs' (0 all pass)."""


class BatchRun(ReportModel):
    """Run metadata: wall times, the only part of the report that depends on the machine and
    on --jobs."""

    seconds: float
    """Wall time of the whole batch [s]."""
    spec_seconds: dict[str, float]
    """Per spec path, the time to load and analyse it in its worker [s]."""


class BatchReport(ReportModel):
    """The JSON summary of ``preload batch`` (--json): one entry per spec, sorted by path."""

    model_config = ConfigDict(title="preloadcli batch report")

    schema_version: Literal[1]
    """Version of the report format; 1."""
    command: Literal["batch"]
    """The command that made the report."""
    version: str
    """The preloadcli version that made the report."""
    mode: BatchMode
    """The requested mode: auto, solve or check."""
    verdict_scope: Literal["sampled", "certified"]
    """certified: each spec's design certified over the continuous task and its tolerances (the
    default); sampled (--no-certify): each verdict at the sampled poses and manufactured
    robots."""
    specs: list[BatchEntry] = read("outcomes")
    """One entry per spec, sorted by path."""
    totals: BatchTotals
    """How many specs had each verdict."""
    run: BatchRun
    """Wall times, kept apart: the rest of the report is the same for the same specs on any
    machine and for any --jobs."""
    complete: bool
    """false when the batch was interrupted (Ctrl-C, exit 130): specs lists the specs that had
    finished, not_run the others."""
    not_run: list[str]
    """The specs that had not finished when the batch was interrupted (empty otherwise)."""


# --- sweep and synthesis ------------------------------------------------------------------------


class DesignRow(ReportModel):
    """One design of a sweep or a synthesis: solved (the spec's method) and checked."""

    passed: bool
    """The verdict solve would give the design (exit 0): backlash-free and within the limits,
    certified over the continuous task and the tolerances (the default), or with --no-certify
    at the sampled poses and on the sampled manufactured robots of a spec with tolerances."""
    failure: DesignFailure | None
    """Why it does not pass: backlash, limits, tolerances (a sampled manufactured robot fails,
    --no-certify) or not_certified (its check fails), infeasible (no design: no
    preload meets the sampled constraints, or none is certified near the sampled optimum; the
    message says which), unreachable, out_of_stroke, singular or task (a task pose
    the robot cannot serve), invalid (the spec with these values does not validate), or
    solver_failure, timeout, error (the run failed); null when it passes."""
    message: str
    """The verdict's summary, or what made the design fail (one line)."""
    preloads: Vector3 | None
    """Spring torques at the home pose [N m]; null without a design."""
    assembly_angles_deg: Vector3 | None
    """How far each spring is wound from its free angle at the home pose [deg]."""
    home_pose: Pose | None
    """Where the springs are mounted and the preloads stated."""
    energy: float | None
    """Elastic energy of the springs at the home pose [J] (the paper's F, Eq. 23)."""
    max_torque: float | None = read("max_preload")
    """The largest preload magnitude [N m]."""
    preload_sum: float | None
    """The sum of the preloads [N m]."""
    max_spring_torque: float | None
    """The largest spring torque magnitude anywhere on the task [N m]."""
    max_spring_travel_deg: float | None
    """The largest travel of a spring's angle over the task [deg]."""
    min_margin: float | None
    """The least actuator effort over the task (worst admissible wrench and every case) plus
    epsilon [effort_unit]: negative where backlash is possible."""
    spi_min: tuple[float, float, float, float] | None
    """The least SPI 1, 2, 3 and 4 of Table 1 over the task (the stiffness study, with
    actuators.stiffness); null without actuator stiffness."""
    certified: bool | None
    """Whether the design is certified over the continuous task (the default); null for a
    sampled verdict (--no-certify)."""
    effort_unit: Literal["N", "N m"] | None
    """The unit of min_margin; null without a design."""
    notes: list[str]
    """What the reader should know about this design (a stiffness study that failed)."""


class SweepParameter(ReportModel):
    """One varied key of a sweep."""

    key: str = read("key", "text")
    """The dotted key of the spec (robot.leg_length, springs.stiffness, robot.legs.0.length)."""
    values: list[JsonValue]
    """Its values in the factorial, in SI (m, rad, N, N m, N m/rad)."""
    unit: str
    """The unit they were given in, which the tables use ("" where they were SI numbers)."""


class SweepRow(DesignRow):
    """One design of a sweep."""

    index: int
    """Its place in the factorial order (0-based; the last key varies fastest)."""
    values: dict[str, JsonValue]
    """Per varied key, the design's value (SI)."""
    objective: float | None
    """The design's value of the report's objective (energy [J], max_torque and sum [N m],
    margin [effort_unit], spi1-spi4 [-]); null without a design."""


class SweepTotals(ReportModel):
    """How many designs had each outcome."""

    designs: int
    """Designs in the factorial."""
    finished: int
    """Designs that finished (all, unless the sweep was interrupted)."""
    passed: int
    """Designs that pass."""
    failed: int
    """Finished designs that do not pass (failure says why)."""
    failures: dict[str, int]
    """Per failure reason, how many designs."""


class SweepReport(ReportModel):
    """The report of ``preload sweep``: every design of a full factorial, solved and checked."""

    model_config = ConfigDict(title="preloadcli sweep report")

    schema_version: Literal[1]
    """Version of the report format; 1."""
    version: str
    """The preloadcli version that made the report."""
    command: Literal["sweep"]
    """The command that made the report."""
    name: str
    """The spec's name."""
    method: Method
    """How each design was solved: robust or paper."""
    objective: DesignObjective
    """What ranks the designs: energy, max_torque or sum (least first; the robust method
    minimises the same), margin or spi1-spi4 (largest first)."""
    verdict_scope: Literal["sampled", "certified"]
    """certified (the default): each design is certified over the continuous task and the
    tolerances; sampled (--no-certify): each design is the sampled optimum and its verdict
    holds at the sampled poses (and sampled manufactured robots of a spec with tolerances)."""
    parameters: list[SweepParameter]
    """The varied keys and their values, in factorial order (the last fastest)."""
    complete: bool
    """false when the sweep was interrupted (Ctrl-C, exit 130): rows holds the designs that had
    finished."""
    rows: list[SweepRow]
    """One per design, in factorial order (the last key fastest)."""
    ranking: list[int]
    """The rows' index fields, best first: designs that pass by their objective, then those
    that fail, in factorial order."""
    best: int | None
    """The index of the best design that passes; null when none does."""
    totals: SweepTotals
    """How many designs had each outcome."""
    notes: list[str]
    """Interpretations the reader should know about."""
    spec: Spec
    """The spec as understood, in SI units: each design is it with the values of its row."""
    figures: list[str] | None = Field(default=None, exclude_if=absent_when_none)
    """With --plot: the figure files, relative to the report's folder (with -o); absent
    without --plot."""


class SynthesisFree(ReportModel):
    """One free key of a synthesis and its bounds."""

    key: str = read("key", "text")
    """The dotted key of the spec."""
    low: float
    """Its lower bound (SI)."""
    high: float
    """Its upper bound (SI)."""
    unit: str
    """The unit the bounds were given in ("" where SI numbers)."""


class SynthesisBest(DesignRow):
    """The best design a synthesis found."""

    values: dict[str, float]
    """Per free key, its value (SI)."""
    objective: float | None
    """Its value of the objective; null without a design."""
    score: float
    """What the search minimised: the objective (negated for margin and spi1-spi4) when the
    design passes, else the penalty."""
    spec: Spec | None
    """The design as a full spec (the free values set, the method and the robust objective
    used written in): solve reproduces it (solve --no-certify for a sampled synthesis)."""


class SynthesisGeneration(ReportModel):
    """The search after one generation."""

    generation: int
    """0 for the initial population, then 1, 2, ..."""
    evaluations: int
    """Designs evaluated so far."""
    passing: int
    """Designs of this generation that pass."""
    best_score: float
    """The best score so far (the penalty while no design passes)."""
    best_values: dict[str, float]
    """The free values of the best design so far (SI)."""


class SynthesisReport(ReportModel):
    """The report of ``preload synthesize``: the best design over the free values, and the
    search's history."""

    model_config = ConfigDict(title="preloadcli synthesize report")

    schema_version: Literal[1]
    """Version of the report format; 1."""
    version: str
    """The preloadcli version that made the report."""
    command: Literal["synthesize"]
    """The command that made the report."""
    name: str
    """The spec's name."""
    method: Method
    """How each design was solved: robust or paper."""
    objective: DesignObjective
    """What was optimised: energy, max_torque or sum (minimised), margin or spi1-spi4 (the
    least over the task, maximised)."""
    verdict_scope: Literal["sampled", "certified"]
    """certified (the default): a design passes only when certified over the continuous task
    and the tolerances; sampled (--no-certify): each design's verdict holds at the sampled poses
    (and sampled manufactured robots of a spec with tolerances)."""
    optimiser: str
    """The search: scipy's differential evolution and its settings."""
    seed: int
    """The search's seed (--seed)."""
    generations: int
    """Most generations after the initial population (--generations)."""
    population: int
    """Designs per generation (--population)."""
    penalty: float
    """The score of a design that does not pass (invalid, unreachable, singular, infeasible,
    failing its check, a solver failure or timeout): above every passing design's."""
    free: list[SynthesisFree]
    """The free keys and their bounds."""
    best: SynthesisBest
    """The best design found."""
    history: list[SynthesisGeneration]
    """The search after each generation (its convergence)."""
    evaluations: int
    """Designs evaluated in all."""
    converged: bool
    """The search stopped on its tolerance before the budget ran out."""
    message: str
    """The optimiser's message."""
    complete: bool
    """false when the search was interrupted (Ctrl-C, exit 130): best is the best design found
    until then."""
    notes: list[str]
    """Interpretations the reader should know about."""
    spec: Spec
    """The spec as understood, in SI units."""
    figures: list[str] | None = Field(default=None, exclude_if=absent_when_none)
    """With --plot: the figure files, relative to the report's folder (with -o); absent
    without --plot."""
