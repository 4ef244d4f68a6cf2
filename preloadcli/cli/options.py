"""The options of the commands, declared once (``Annotated`` aliases), and the parsing of the
option values that Typer does not parse itself (``KEY=VALUES`` pairs, quantities with units,
the report format of an output file's name)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer

from preloadcli.errors import OptionError, SpecError, UsageError
from preloadcli.vocabulary import (
    BatchMode,
    DesignObjective,
    Method,
    Objective,
    PlotFormat,
    PsiMode,
    ReportFormat,
    ReportKind,
    TableFormat,
    VertexMap,
)

Value = TypeVar("Value")

SpecArgument = Annotated[
    Path,
    typer.Argument(
        help="The YAML spec file; - reads it from standard input.",
        show_default=False,
        metavar="SPEC",
    ),
]
AllowOutsideOption = Annotated[
    bool,
    typer.Option(
        "--allow-outside",
        help="Allow task.path.csv outside the spec's folder (as task.path.allow_outside: true).",
    ),
]
OutputOption = Annotated[
    Path | None,
    typer.Option(
        "--output",
        "-o",
        metavar="FILE",
        help="Write the report to FILE (atomically) instead of stdout.",
    ),
]


def _report_format(value: str) -> ReportFormat:
    """The --format word: text, markdown (or md) or json, any case."""
    try:
        return ReportFormat(value)
    except ValueError:
        raise typer.BadParameter(f"{value!r}: must be text, markdown (or md) or json") from None


FormatOption = Annotated[
    ReportFormat | None,
    typer.Option(
        "--format",
        "-f",
        parser=_report_format,
        metavar="text|markdown|md|json",
        help="Report format; default: from the -o suffix (.json, .md), else text tables.",
    ),
]
PlotOption = Annotated[
    Path | None,
    typer.Option(
        "--plot",
        metavar="DIR",
        help="Also draw the report's figures into DIR (created if missing); the Markdown and "
        "JSON reports list them. Needs matplotlib: pip install 'preloadcli[plot]'.",
    ),
]
PlotFormatOption = Annotated[
    PlotFormat,
    typer.Option("--plot-format", help="File format of the --plot figures.", case_sensitive=False),
]
MaxBoxesOption = Annotated[
    int | None,
    typer.Option(
        "--max-boxes",
        min=1,
        metavar="N",
        help="Certifier budget: most boxes to evaluate (default analysis.certify.max_boxes).",
    ),
]
TimeLimitOption = Annotated[
    float | None,
    typer.Option(
        "--time-limit",
        min=0.001,
        metavar="S",
        help="Certifier budget: most seconds for the whole certification, refinement and "
        "proof together (default analysis.certify.time_limit).",
    ),
]
MaxMemoryOption = Annotated[
    str | None,
    typer.Option(
        "--max-memory",
        metavar="SIZE",
        help='Certifier budget: most memory it may hold, such as "300MB" or "2GiB" (default '
        "analysis.certify.max_memory); reaching it ends the proof undecided.",
    ),
]

# solve
MethodOption = Annotated[
    Method | None,
    typer.Option(
        "--method",
        help="robust: the exact minimum preload over every pose and actuator; paper: the "
        "paper's algorithm (Sec. 4, Eq. 31). Overrides the spec's method (which defaults "
        "to robust).",
    ),
]
SolveObjectiveOption = Annotated[
    Objective | None,
    typer.Option(
        "--objective",
        help="What the robust method minimises: the springs' elastic energy at the home "
        "pose, the largest preload, or their sum. Default: the spec's objective.",
    ),
]
PsiOption = Annotated[
    PsiMode | None,
    typer.Option(
        "--psi",
        help="Spring angles along the path: exact kinematics (default) or the diagnostic "
        "forward-Euler integration of Eq. 9 that reproduces the paper's published numbers.",
    ),
]
StepsOption = Annotated[
    int | None,
    typer.Option(
        "--steps", min=2, metavar="N", help="Euler steps along the path for --psi integrated."
    ),
]
SolveCertifyOption = Annotated[
    bool,
    typer.Option(
        "--certify/--no-certify",
        help="Certify the design over the continuous task and the spec's tolerances "
        "(default): the robust method refines its sampled optimum until it is proven; "
        "--no-certify keeps the sampled optimum, whose verdict holds at the sampled poses "
        "only.",
    ),
]

# check
PreloadsOption = Annotated[
    str | None,
    typer.Option(
        "--preloads",
        "-p",
        metavar="T1,T2,T3|REPORT.json",
        help="Spring torques at the home pose in N m (units allowed: '0.6 N*m,...'), or a "
        "solve report whose preloads and home pose are used. Default: the spec's design.",
    ),
]
MapOption = Annotated[
    Path | None,
    typer.Option(
        "--map",
        metavar="FILE",
        help="Write a workspace's margin map (the margin and forces at every grid pose) to "
        "FILE: CSV, or NumPy arrays for a .npz name (numpy.load reads them).",
    ),
]
ForcesOption = Annotated[
    Path | None,
    typer.Option(
        "--forces",
        metavar="FILE",
        help="Write a path's actuator forces (worst admissible wrench and each case) and "
        "spring torques at every pose to FILE: CSV, or NumPy arrays for a .npz name.",
    ),
]
MonteCarloOption = Annotated[
    int,
    typer.Option(
        "--monte-carlo",
        min=0,
        metavar="N",
        help="Also sample N admissible wrenches at every pose and solve Eq. 20 directly: an "
        "independent check of the closed-form worst case.",
    ),
]
CheckSeedOption = Annotated[
    int, typer.Option("--seed", help="Seed of --monte-carlo and --tolerance-samples.")
]
CheckCertifyOption = Annotated[
    bool,
    typer.Option(
        "--certify/--no-certify",
        help="Prove the verdict over the continuous task (every pose between the samples, "
        "a workspace's whole area and orientation range) and every robot within the spec's "
        "tolerances, by interval branch and bound (default): certified (exit 0), backlash "
        "with a counterexample (1) or undecided (1). --no-certify gives the sampled "
        "verdict: at the sampled poses, and on analysis.tolerance_samples manufactured "
        "robots of a spec with tolerances.",
    ),
]
ToleranceSamplesOption = Annotated[
    int | None,
    typer.Option(
        "--tolerance-samples",
        min=0,
        metavar="N",
        help="Check N manufactured robots drawn within the spec's tolerances (seeded) at "
        "the sampled poses; any in backlash fails the design. Default: "
        "analysis.tolerance_samples with --no-certify on a spec with tolerances, else none "
        "(the certificate covers them); 0: the nominal robot only.",
    ),
]

# statics and stiffness
WarnConditionOption = Annotated[
    float,
    typer.Option(
        "--warn-condition",
        metavar="C",
        help="Warn on stderr at task poses where the condition number of J^T (SI units) "
        "reaches C. In SI the best attainable value is about 1/platform_radius.",
    ),
]
LocateSingularityOption = Annotated[
    bool,
    typer.Option(
        "--locate-singularity",
        help="Also scan the robot's whole reachable workspace (a grid over the base "
        "triangle, every leg reaching) at one orientation for the pose where the smallest "
        "singular value of J^T is least, and report it: a start for a path towards a "
        "singularity.",
    ),
]
ResolutionOption = Annotated[
    str | None,
    typer.Option(
        "--resolution",
        metavar="LENGTH",
        help="Grid spacing of --locate-singularity, with a unit ('0.5 mm'); "
        "default base_radius / 400.",
    ),
]
OrientationOption = Annotated[
    str | None,
    typer.Option(
        "--orientation",
        metavar="ANGLE",
        help="Platform orientation of --locate-singularity, with a unit ('-20 deg'); "
        "default the task's home pose orientation.",
    ),
]
VertexMapOption = Annotated[
    VertexMap | None,
    typer.Option(
        "--vertex-map",
        help="Vertex-velocity transformation of the homogeneous stiffness: the paper's Eqs. "
        "40-41 (undefined at two orientations) or the least-squares one (defined "
        "everywhere). SPI 2 and 3 do not depend on it. Default: the paper's where it is "
        "defined at every task pose, else the least-squares one (a note says so).",
    ),
]

# batch, sweep and synthesize
PathsArgument = Annotated[
    list[str],
    typer.Argument(
        metavar="PATH...",
        show_default=False,
        help="Spec files, folders (their *.yaml and *.yml, recursively) and glob patterns.",
    ),
]
ModeOption = Annotated[
    BatchMode,
    typer.Option(
        "--mode",
        help="auto: check where a spec has a design section, else solve.",
        case_sensitive=False,
    ),
]
BatchCertifyOption = Annotated[
    bool,
    typer.Option(
        "--certify/--no-certify",
        help="Certify each spec's design over the continuous task and the spec's tolerances, "
        "as solve and check do (default); --no-certify gives each the sampled verdict: at "
        "the sampled poses, and on analysis.tolerance_samples manufactured robots of a spec "
        "with tolerances (labelled sampled in the table, JSON and JUnit).",
    ),
]
JsonOption = Annotated[
    Path | None, typer.Option("--json", metavar="FILE", help="Write a JSON summary to FILE.")
]
JunitOption = Annotated[
    Path | None,
    typer.Option("--junit", metavar="FILE", help="Write JUnit XML (one test per spec) to FILE."),
]
JobsOption = Annotated[
    int | None,
    typer.Option(
        "--jobs",
        "-j",
        min=1,
        metavar="N",
        help="Local worker processes (started by forkserver, or spawn); default the core count; "
        "1 runs in this process.",
    ),
]
SchedulerOption = Annotated[
    str | None,
    typer.Option(
        "--scheduler",
        metavar="ADDRESS",
        help="Run on the Dask cluster whose scheduler is at ADDRESS (tcp://host:8786) instead "
        "of local workers; results stream back as they finish. Needs the dask extra: pip "
        "install 'preloadcli[dask]'.",
    ),
]
TimeoutOption = Annotated[
    float,
    typer.Option(
        "--timeout",
        min=0.001,
        metavar="S",
        help="Most seconds one task (a spec, a design) may run; past it the task is recorded as "
        "an error (timeout) and the others go on.",
    ),
]
RetriesOption = Annotated[
    int,
    typer.Option(
        "--retries",
        min=0,
        metavar="N",
        help="Run a task whose worker died (or that crashed) again up to N times before "
        "recording it as an error.",
    ),
]
ObjectiveOption = Annotated[
    DesignObjective | None,
    typer.Option(
        "--objective",
        help="energy, max_torque or sum: least first (the robust method minimises the same); "
        "margin or spi1-spi4 (the least over the task): largest first. Default: the sweep "
        "section's, else the spec's objective.",
    ),
]
DesignMethodOption = Annotated[
    Method | None,
    typer.Option("--method", help="How each design is solved; default the spec's method."),
]
DesignCertifyOption = Annotated[
    bool,
    typer.Option(
        "--certify/--no-certify",
        help="Certify each design over the continuous task and the tolerances, as solve does "
        "(default); --no-certify: each design is the sampled optimum, its verdict at the "
        "sampled poses (and manufactured robots of a spec with tolerances), labelled sampled.",
    ),
]
VaryOption = Annotated[
    list[str] | None,
    typer.Option(
        "--vary",
        metavar="KEY=VALUES",
        help="A dotted spec key and its values: START..STOP:N (N evenly spaced, units "
        "allowed: robot.leg_length=40mm..70mm:7, springs.stiffness=0.5..2N*m/rad:4) or "
        "v1,v2,v3; repeat for more keys (the last varies fastest). Default: the spec's "
        "sweep section (not used when --vary is given).",
    ),
]
TableOutputOption = Annotated[
    Path | None,
    typer.Option(
        "--output",
        "-o",
        metavar="FILE",
        help="Write the report to FILE (atomically); the format follows the suffix: .json, "
        ".md, .txt, .csv, .parquet (needs pyarrow).",
    ),
]
TableFormatOption = Annotated[
    TableFormat | None,
    typer.Option(
        "--format",
        "-f",
        help="Report format; default from the -o suffix, else a text table.",
        case_sensitive=False,
    ),
]
FreeOption = Annotated[
    list[str],
    typer.Option(
        "--free",
        metavar="KEY=LO..HI",
        help="A dotted spec key and its bounds, units allowed "
        "(robot.leg_length=40mm..70mm); repeat for more keys.",
    ),
]
SearchSeedOption = Annotated[int, typer.Option("--seed", min=0, help="Seed of the search.")]
GenerationsOption = Annotated[
    int,
    typer.Option("--generations", min=1, metavar="N", help="Most generations after the first."),
]
PopulationOption = Annotated[
    int, typer.Option("--population", min=5, metavar="N", help="Designs per generation.")
]
SynthesisOutputOption = Annotated[
    Path | None,
    typer.Option(
        "--output",
        "-o",
        metavar="FILE",
        help="Write the report to FILE (.json, .md, .txt); a .yaml or .yml FILE gets the "
        "best design as a full spec instead (preload solve FILE reproduces it).",
    ),
]

# init and schema
InitFileArgument = Annotated[
    Path | None,
    typer.Argument(metavar="[FILE]", show_default=False, help="Where to write; default stdout."),
]
ForceOption = Annotated[bool, typer.Option("--force", help="Overwrite FILE if it exists.")]
SchemaReportOption = Annotated[
    ReportKind | None,
    typer.Option(
        "--report",
        help="Print the JSON Schema of this command's JSON report instead of the spec's.",
    ),
]


def report_format_of(output: Path | None, chosen: ReportFormat | None) -> ReportFormat:
    """The format of a report: ``--format``, else from the suffix of ``-o FILE`` (.json, .md),
    else text; SpecError for a suffix that names none."""
    if chosen is not None:
        return chosen
    suffix = "" if output is None else output.suffix.lower()
    if suffix == ".json":
        return ReportFormat.json
    if suffix in (".md", ".markdown"):
        return ReportFormat.markdown
    if suffix in ("", ".txt", ".text"):
        return ReportFormat.text
    raise UsageError(
        f"--output {output}: cannot tell the format from {suffix!r}; name the file .json, .md or "
        f".txt, or give --format {'|'.join(ReportFormat)}"
    )


#: The table format of each suffix of a sweep's ``-o FILE``.
TABLE_SUFFIXES = {
    ".json": TableFormat.json,
    ".md": TableFormat.markdown,
    ".markdown": TableFormat.markdown,
    ".csv": TableFormat.csv,
    ".parquet": TableFormat.parquet,
    ".pq": TableFormat.parquet,
    "": TableFormat.text,
    ".txt": TableFormat.text,
    ".text": TableFormat.text,
}


def table_format_of(output: Path | None, chosen: TableFormat | None) -> TableFormat:
    """The format of a sweep's table: ``--format``, else from the suffix of ``-o FILE``."""
    if chosen is not None:
        return chosen
    suffix = "" if output is None else output.suffix.lower()
    if suffix not in TABLE_SUFFIXES:
        raise UsageError(
            f"--output {output}: cannot tell the format from {suffix!r}; name the file .json, "
            f".md, .txt, .csv or .parquet, or give --format {'|'.join(TableFormat)}"
        )
    return TABLE_SUFFIXES[suffix]


def quantity(text: str | None, dimension: str, option: str) -> float | None:
    """An option value with a unit ("0.5 mm", "-20 deg") in SI; SpecError naming the option."""
    if text is None:
        return None
    from preloadcli.spec import parse_quantity

    try:
        return parse_quantity(text.strip(), dimension)
    except ValueError as error:
        raise UsageError(f"{option} {text!r}: {error}") from None


def pairs(texts: list[str], option: str, example: str) -> list[tuple[str, str]]:
    """``KEY=VALUES`` options as (key, values) pairs; SpecError naming the option."""
    found = []
    for text in texts:
        key, equals, values = text.partition("=")
        if not equals or not key.strip() or not values.strip():
            raise UsageError(f"{option} {text!r}: must be KEY=VALUES, e.g. {option} {example}")
        found.append((key.strip(), values.strip()))
    return found


def named(option: str, action: Callable[[], Value]) -> Value:
    """``action()``, its SpecError (about a key or a value) prefixed with the option."""
    try:
        return action()
    except OptionError:
        raise
    except SpecError as error:
        raise UsageError(f"{option} {error}") from None


def memory_bytes(text: str | None) -> float | None:
    """``--max-memory SIZE`` in bytes ("300MB", "2GiB"); OptionError naming it."""
    if text is None:
        return None
    from preloadcli.spec.units import parse_bytes

    try:
        return parse_bytes(text)
    except ValueError as error:
        raise OptionError("max_memory", text, str(error)) from None


def execution_of(jobs: int | None, scheduler: str | None, timeout: float, retries: int) -> Any:
    """Where the tasks run: SpecError for --jobs with --scheduler; OptionError from the rest."""
    from preloadcli.runs.executors import Execution

    if scheduler is not None and jobs is not None:
        raise UsageError("--jobs: applies to local workers, not with --scheduler")
    return Execution(jobs=jobs, scheduler=scheduler, timeout=timeout, retries=retries)
