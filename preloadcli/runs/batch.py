"""Batch runs: ``solve`` or ``check`` every spec of a set of files, folders and globs.

For CI: every spec is run, whatever happens to the others, and the outcome of each is one
:class:`SpecOutcome` (verdict ``pass``, ``fail`` or ``error``). Specs run where an
:class:`~preloadcli.runs.executors.Execution` says (:func:`~preloadcli.runs.executors.run_tasks`:
this process for ``jobs=1``, else local worker processes, or a Dask cluster), each within a
time limit: a spec that runs past it, or whose worker dies (after the retries), is an error
outcome and the others are kept. Results are sorted by path, so that apart from the timings
they do not depend on the executor, on ``jobs`` or on the order in which the workers finish.
Interrupted (Ctrl-C), a batch returns what had finished.

This module renders nothing: :func:`preloadcli.reports.convert.batch_report` turns a
:class:`BatchResult` into the report model that the JSON summary serialises and
:mod:`preloadcli.reports.batch` renders as the summary table and JUnit XML.
"""

from __future__ import annotations

import glob
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from preloadcli.errors import InfeasibleError, SolverError, SpecError
from preloadcli.runs.executors import Execution, Interrupted, TaskFailure, run_tasks
from preloadcli.vocabulary import (
    BatchFailure,
    BatchMode,
    CertificateStatus,
    FailureReason,
    Verdict,
    VerdictScope,
)

if TYPE_CHECKING:
    from preloadcli import analysis
    from preloadcli.spec import LoadedSpec

__all__ = [
    "SPEC_SUFFIXES",
    "BatchResult",
    "SpecOutcome",
    "discover_specs",
    "run_batch",
    "run_spec",
]

SPEC_SUFFIXES = (".yaml", ".yml")
"""File suffixes taken as specs inside folders and glob matches."""

#: Exit code of a spec whose run raised an unexpected exception (a bug, not bad input).
INTERNAL_ERROR = 3

_EXIT_CODES: dict[Verdict, int] = {Verdict.passed: 0, Verdict.failed: 1, Verdict.error: 2}


@dataclass(frozen=True)
class SpecOutcome:
    """What happened to one spec.

    Attributes
    ----------
    path : str
        The spec file, as found (relative to the working folder when it was given so).
    mode : BatchMode or None
        What was run, ``solve`` or ``check``; None when the spec could not be read far enough to
        choose (``auto``).
    verdict : Verdict
        ``pass``, ``fail`` or ``error`` (:class:`~preloadcli.vocabulary.Verdict`); ``pass`` and
        ``fail`` are the verdict of :func:`~preloadcli.analysis.judge`, as ``solve`` or ``check``
        would give it.
    exit_code : int
        What ``preload solve`` / ``preload check`` would have returned: 0 pass, 1 fail, 2 invalid
        spec, 3 internal error.
    message : str
        Why it failed or errored (the command's message, one line per problem); for a pass, a
        short description.
    name : str
        The spec's ``name`` ("" when it could not be read).
    preloads : tuple of float or None
        Spring torques at the home pose [N m]: solved (``solve``) or checked (``check``).
    min_margin : float or None
        The smallest actuator effort over the task, under the worst admissible wrench and under
        every listed case, plus ``epsilon`` [``effort_unit``]: negative where backlash is
        possible (the verdict's ``min_margin_with_cases``).
    effort_unit : str or None
        ``"N"`` for prismatic actuators, ``"N m"`` for revolute ones; None when the spec could
        not be read.
    seconds : float
        Time to load and analyse this spec [s] (in its worker).
    verdict_scope : VerdictScope or None
        What a pass or fail covers: ``certified`` (the continuous task and the tolerances) or
        ``sampled`` (``--no-certify``: the sampled poses and manufactured robots); None for an
        error, or no design (infeasible).
    failure : BatchFailure or None
        Why it did not pass (:class:`~preloadcli.vocabulary.BatchFailure`); None for a pass.
    """

    path: str
    mode: BatchMode | None
    verdict: Verdict
    exit_code: int
    message: str
    name: str = ""
    preloads: tuple[float, ...] | None = None
    min_margin: float | None = None
    effort_unit: str | None = None
    seconds: float = 0.0
    verdict_scope: VerdictScope | None = None
    failure: BatchFailure | None = None


@dataclass(frozen=True)
class BatchResult:
    """The outcome of a batch.

    Attributes
    ----------
    mode : BatchMode
        The requested mode.
    certify : bool
        Whether each spec was certified (the default) or given the sampled verdict.
    outcomes : tuple of SpecOutcome
        One per spec, sorted by path.
    seconds : float
        Wall time of the whole batch [s].
    complete : bool
        False when the batch was interrupted (Ctrl-C): ``outcomes`` holds the specs that had
        finished.
    not_run : tuple of str
        The specs that had not finished then.
    """

    mode: BatchMode
    outcomes: tuple[SpecOutcome, ...]
    seconds: float
    certify: bool = True
    complete: bool = True
    not_run: tuple[str, ...] = ()

    def count(self, verdict: Verdict) -> int:
        """How many specs have this verdict."""
        return sum(1 for outcome in self.outcomes if outcome.verdict == verdict)

    @property
    def exit_code(self) -> int:
        """0 all pass, 1 any design fails, 2 any spec invalid, 3 any internal error."""
        return max((outcome.exit_code for outcome in self.outcomes), default=0)

    @property
    def verdict_scope(self) -> VerdictScope:
        """What every verdict covers: certified or sampled."""
        return VerdictScope.certified if self.certify else VerdictScope.sampled

    @property
    def totals(self) -> BatchTotals:
        """How many specs had each verdict."""
        return BatchTotals(
            specs=len(self.outcomes),
            passed=self.count(Verdict.passed),
            failed=self.count(Verdict.failed),
            error=self.count(Verdict.error),
            exit_code=self.exit_code,
        )

    @property
    def run(self) -> BatchRun:
        """The wall times (to the microsecond), the only part that depends on the machine."""
        return BatchRun(
            seconds=round(self.seconds, 6),
            spec_seconds={o.path: round(o.seconds, 6) for o in self.outcomes},
        )


@dataclass(frozen=True)
class BatchTotals:
    """How many specs of a batch had each verdict, and the batch's exit code."""

    specs: int
    passed: int
    failed: int
    error: int
    exit_code: int


@dataclass(frozen=True)
class BatchRun:
    """Wall times of a batch [s]: the whole, and per spec path."""

    seconds: float
    spec_seconds: dict[str, float]


def _is_spec_file(path: Path) -> bool:
    return path.is_file() and path.suffix.lower() in SPEC_SUFFIXES


def _in_folder(folder: Path) -> list[Path]:
    """Spec files under ``folder``, recursively, skipping hidden files and folders."""
    found = []
    for candidate in folder.rglob("*"):
        relative = candidate.relative_to(folder).parts
        if any(part.startswith(".") for part in relative):
            continue  # .git, .venv, editor back-ups
        if _is_spec_file(candidate):
            found.append(candidate)
    return found


def discover_specs(paths: Iterable[str | Path]) -> tuple[Path, ...]:
    """The spec files named by files, folders and glob patterns, sorted and without repeats.

    Parameters
    ----------
    paths : iterable of str or Path
        A file is taken as it is, whatever its suffix, and so is a name without glob characters
        that does not exist (its outcome is then an error). A folder contributes its ``*.yaml``
        and ``*.yml`` files, recursively, not hidden ones (and so not ``spec.schema.json``). A
        glob pattern (``**`` recurses) contributes its matching files with those suffixes and
        its matching folders (as above).

    Returns
    -------
    tuple of Path
        Sorted by their text; a file named twice (also through another spelling of its path) is
        taken once.

    Raises
    ------
    SpecError
        A glob pattern matches nothing, or no spec is found at all.
    """
    found: list[Path] = []
    for given in paths:
        path = Path(given)
        if path.is_file():
            found.append(path)
        elif path.is_dir():
            found.extend(_in_folder(path))
        elif not glob.has_magic(str(given)):
            found.append(path)  # missing or unreadable: an error outcome of its own
        else:
            matches = sorted(glob.glob(str(given), recursive=True))
            if not matches:
                raise SpecError(f"{given}: no file or folder matches this pattern")
            for match in map(Path, matches):
                if match.is_dir():
                    found.extend(_in_folder(match))
                elif _is_spec_file(match):
                    found.append(match)
    unique: dict[Path, Path] = {}
    for path in sorted(found, key=lambda p: p.as_posix()):
        unique.setdefault(path.resolve(), path)
    if not unique:
        raise SpecError(
            f"no spec files ({', '.join('*' + s for s in SPEC_SUFFIXES)}) in "
            + ", ".join(str(p) for p in paths)
        )
    return tuple(sorted(unique.values(), key=lambda p: p.as_posix()))


def _without_prefix(message: str, path: str) -> str:
    """Drop the ``PATH: `` that spec-loading messages start each line with."""
    prefix = f"{path}: "
    return "\n".join(
        line[len(prefix) :] if line.startswith(prefix) else line for line in message.splitlines()
    )


def run_spec(path: str, mode: BatchMode, certify: bool = True) -> SpecOutcome:
    """Load and ``solve`` or ``check`` one spec, catching every error into the outcome.

    Parameters
    ----------
    path : str
        The spec file.
    mode : BatchMode
        ``auto``: ``check`` where the spec has a ``design`` section, else ``solve``. ``check``
        takes the preloads from the spec's ``design`` (an error without one).
    certify : bool
        Certify the design over the continuous task and the spec's tolerances (the default of
        ``solve`` and ``check``); False: the sampled verdict, at the sampled poses and on
        ``analysis.tolerance_samples`` manufactured robots of a spec with tolerances.

    Returns
    -------
    SpecOutcome
        Never raises for a bad spec, an infeasible task or a crash: they are outcomes. The
        verdict is :func:`~preloadcli.analysis.judge`'s, as ``solve`` or ``check`` gives it.
    """
    from preloadcli import analysis
    from preloadcli.spec import load_spec

    start = time.perf_counter()
    chosen: BatchMode | None = None if mode is BatchMode.auto else BatchMode(mode)
    name = ""

    def outcome(
        verdict: Verdict, message: str, failure: BatchFailure, code: int | None = None
    ) -> SpecOutcome:
        return SpecOutcome(
            path=path,
            mode=chosen,
            verdict=verdict,
            exit_code=_EXIT_CODES[verdict] if code is None else code,
            message=message,
            name=name,
            seconds=time.perf_counter() - start,
            failure=failure,
        )

    try:
        loaded = load_spec(Path(path))
        name = loaded.spec.name
        if chosen is None:
            chosen = BatchMode.check if loaded.spec.design is not None else BatchMode.solve
        elif chosen is BatchMode.check and loaded.spec.design is None:
            return outcome(
                Verdict.error,
                "design: missing; --mode check checks the design section of each spec: add "
                "one (preloads or assembly_angles), or give --mode auto (check where there is a "
                "design, else solve) or --mode solve",
                BatchFailure.invalid_spec,
            )
        result: analysis.SolveResult | analysis.CheckResult
        if chosen is BatchMode.check:
            result = analysis.check(loaded, certify=certify)
        else:
            result = analysis.solve(loaded, certify=certify)
    except InfeasibleError as error:
        return outcome(Verdict.failed, f"infeasible: {error}", BatchFailure.infeasible)
    except SolverError as error:  # not a verdict
        message = f"solver failure: {error}"
        return outcome(Verdict.error, message, BatchFailure.internal, INTERNAL_ERROR)
    except SpecError as error:
        return outcome(Verdict.error, _without_prefix(str(error), path), BatchFailure.invalid_spec)
    except Exception as error:  # a bug: reported as such, and the batch goes on
        message = f"internal error: {type(error).__name__}: {error}"
        return outcome(Verdict.error, message, BatchFailure.internal, INTERNAL_ERROR)
    return _judged(path, chosen, name, loaded, result, time.perf_counter() - start)


def _judged(
    path: str,
    mode: BatchMode,
    name: str,
    loaded: LoadedSpec,
    result: analysis.SolveResult | analysis.CheckResult,
    seconds: float,
) -> SpecOutcome:
    """The outcome of a spec that gave a result: its verdict, as ``solve`` or ``check`` says
    it, with what the verdict covers."""
    from preloadcli import analysis

    unit = analysis.robot_of(loaded.spec).architecture.effort_unit
    verdict = result.verdict  # the certificate and sampled robots count, as in solve and check
    scope = result.verdict_scope
    message = verdict.summary
    if scope is VerdictScope.sampled:  # what the pass or fail covers, as solve and check say it
        covered = f"at {len(result.evaluation.poses)} sampled poses"
        if result.tolerance_sample is not None:
            covered += f" and {result.tolerance_sample.robots} sampled manufactured robots"
        message += f" {covered}" if verdict.passed else f" (sampled verdict {covered})"
    elif verdict.passed:
        message += ", certified over the continuous task"
    elif result.certification is not None:  # a batch has no certificate to see: its outcome
        message += f" (certificate: {result.certification.certificate.status})"
    return SpecOutcome(
        path=path,
        mode=mode,
        verdict=Verdict.passed if verdict.passed else Verdict.failed,
        exit_code=verdict.exit_code,
        message=message,
        name=name,
        preloads=tuple(float(v) for v in result.preloads),  # one per spring
        min_margin=verdict.min_margin_with_cases,
        effort_unit=unit,
        seconds=seconds,
        verdict_scope=scope,
        failure=None if verdict.passed else _failure_of(result, loaded.spec.limits.margin),
    )


#: The reasons that say an effort can fall below -epsilon.
_BACKLASH = frozenset({FailureReason.backlash, FailureReason.monte_carlo})


def _failure_of(result: analysis.SolveResult | analysis.CheckResult, margin: float) -> BatchFailure:
    """Backlash where a reason says an effort can fall below ``-epsilon`` (manufactured robots
    too, unless they only fall short of a positive margin) or the certifier found it; else a
    design that fails otherwise."""
    kinds = set(result.verdict.reason_kinds)
    certificate = result.certification.certificate if result.certification else None
    if (
        kinds & _BACKLASH
        or (FailureReason.tolerances in kinds and margin <= 0)
        or (certificate is not None and certificate.status is CertificateStatus.backlash)
    ):
        return BatchFailure.backlash
    return BatchFailure.design


def _run_spec_task(shared: tuple[BatchMode, bool], path: str) -> SpecOutcome:
    """One spec in a worker (the executors' ``function(shared, item)``): shared is the mode
    and whether to certify."""
    mode, certify = shared
    return run_spec(path, mode, certify)


def _no_result(path: str, mode: BatchMode, failure: TaskFailure) -> SpecOutcome:
    """The outcome of a spec that gave no result: timed out, or its worker died (or it raised
    outside the analysis) on every attempt."""
    timed_out = failure.kind == "timeout"
    message = f"{'' if timed_out else 'internal error: '}{failure.message}"
    if failure.attempts > 1:
        message += f" (after {failure.attempts} attempts)"
    return SpecOutcome(
        path=path,
        mode=None if mode is BatchMode.auto else mode,
        verdict=Verdict.error,
        exit_code=INTERNAL_ERROR,
        message=message,
        seconds=failure.seconds,
        failure=BatchFailure.timeout if timed_out else BatchFailure.internal,
    )


def run_batch(
    paths: Sequence[str | Path],
    mode: BatchMode | str = BatchMode.auto,
    jobs: int | None = None,
    *,
    progress: Callable[[SpecOutcome], None] | None = None,
    execution: Execution | None = None,
    certify: bool = True,
) -> BatchResult:
    """Run every spec named by ``paths`` and collect the outcomes.

    Parameters
    ----------
    paths : sequence of str or Path
        Files, folders and glob patterns (see :func:`discover_specs`).
    mode : BatchMode or str
        ``auto``, ``solve`` or ``check``; see :func:`run_spec`.
    jobs : int, optional
        Worker processes; default ``os.cpu_count()``, at most one per spec. 1 runs every spec in
        this process, one after the other. Overrides ``execution.jobs``.
    progress : callable, optional
        Called with each outcome as it arrives (in the order the workers finish).
    execution : Execution, optional
        Where and how the specs run: local workers or a Dask scheduler, the time limit of one
        spec, the retries (default: local workers, :data:`~preloadcli.runs.executors.
        DEFAULT_TIMEOUT`).
    certify : bool
        Certify every spec over the continuous task and its tolerances (default); False: the
        sampled verdict (see :func:`run_spec`).

    Returns
    -------
    BatchResult
        Outcomes sorted by path, whatever ran them; interrupted (Ctrl-C): the finished ones,
        ``complete=False``.

    Raises
    ------
    OptionError
        ``jobs < 1``, an unknown mode, or a scheduler that cannot be used.
    SpecError
        ``paths`` name no spec (see :func:`discover_specs`). A bad spec is not raised: it is
        an outcome.
    """
    import dataclasses

    chosen = BatchMode.parse(mode, "mode")
    execution = execution or Execution()
    if jobs is not None:
        execution = dataclasses.replace(execution, jobs=jobs)
    start = time.perf_counter()
    specs = [p.as_posix() for p in discover_specs(paths)]

    def outcome_of(index: int, result: SpecOutcome | TaskFailure | None) -> SpecOutcome:
        if isinstance(result, TaskFailure):
            return _no_result(specs[index], chosen, result)
        assert result is not None
        return result

    def arrived(index: int, result: SpecOutcome | TaskFailure) -> None:
        if progress is not None:
            progress(outcome_of(index, result))

    complete = True
    try:
        results: list[SpecOutcome | TaskFailure | None] = list(
            run_tasks(_run_spec_task, (chosen, certify), specs, execution, progress=arrived)
        )
    except Interrupted as interrupted:
        results, complete = interrupted.results, False
    outcomes = [outcome_of(i, result) for i, result in enumerate(results) if result is not None]
    return BatchResult(
        mode=chosen,
        outcomes=tuple(sorted(outcomes, key=lambda o: o.path)),
        seconds=time.perf_counter() - start,
        certify=certify,
        complete=complete,
        not_run=tuple(spec for spec, result in zip(specs, results, strict=True) if result is None),
    )
