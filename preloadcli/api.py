"""The Python API: the functions a script or a notebook needs, each returning a typed report.

Every function returns the report model that the command's JSON report serialises
(:mod:`preloadcli.reports.models`), so that ``preloadcli.solve(spec).preloads`` is what
``preload solve SPEC --format json | jq .preloads`` prints, and ``report.model_dump(mode="json")``
is that JSON. Import them from the package: ``import preloadcli``.

Errors: :class:`~preloadcli.errors.SpecError` for bad input (a spec field, a task pose or an
argument, named in the message; :class:`~preloadcli.errors.OptionError` for an argument) and
:class:`~preloadcli.errors.InfeasibleError` when no design is found (no preload meets the
sampled constraints, or none is certified near the sampled optimum: the message says which).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from preloadcli.errors import OptionError
from preloadcli.vocabulary import (
    BatchMode,
    DesignObjective,
    Method,
    Objective,
    PsiMode,
    VertexMap,
)

if TYPE_CHECKING:
    from preloadcli.reports.models import (
        BatchReport,
        CheckReport,
        SolveReport,
        StaticsReport,
        StiffnessReport,
        SweepReport,
        SynthesisReport,
    )
    from preloadcli.runs.executors import Execution
    from preloadcli.spec import LoadedSpec

__all__ = [
    "batch",
    "certify",
    "check",
    "load_spec",
    "solve",
    "statics",
    "stiffness",
    "sweep",
    "synthesize",
]


def load_spec(source: str | os.PathLike[str] | Mapping[str, Any]) -> LoadedSpec:
    """Read and validate a spec: a YAML file, or the same data as a Python mapping.

    Parameters
    ----------
    source : str, path or mapping
        A spec file (files it names, ``task.path.csv``, are relative to its folder), or a
        mapping with the keys of a spec file (relative files are then relative to the current
        folder). Quantities may carry units (``"50 mm"``) as in YAML.

    Returns
    -------
    LoadedSpec
        ``.spec`` is the validated spec in SI units.

    Raises
    ------
    SpecError
        The file cannot be read, or the spec does not validate (one line per problem, naming
        the dotted field).

    Examples
    --------
    >>> import preloadcli
    >>> loaded = preloadcli.load_spec("specs/wei-simaan-2010-path.yaml")
    >>> loaded.spec.robot.leg_length  # 50 mm, in m
    0.05
    >>> data = {
    ...     "schema_version": 1,
    ...     "robot": {"base_radius": "100 mm", "platform_radius": "30 mm", "leg_length": "50 mm"},
    ...     "springs": {"stiffness": "1 N*m/rad"},
    ...     "actuators": {"epsilon": "1 N"},
    ...     "wrench": {"reference": ["1 N", "1 N", "1 N*m"]},
    ...     "task": {"path": {"circle": {"radius": "10 mm"}}},
    ... }
    >>> preloadcli.load_spec(data).spec.wrench.bound  # the reference wrench's norm
    1.7320508075688772
    """
    from preloadcli.spec import load_spec as load_file
    from preloadcli.spec import spec_from_dict

    if isinstance(source, Mapping):
        return spec_from_dict(dict(source))
    return load_file(Path(source))


def solve(
    spec: LoadedSpec,
    *,
    method: Method | str | None = None,
    objective: Objective | str | None = None,
    psi_mode: PsiMode | str | None = None,
    steps: int | None = None,
    certify: bool = True,
) -> SolveReport:
    """The required spring preloads, assembly angles and the margins of that design.

    Parameters
    ----------
    spec : LoadedSpec
        From :func:`load_spec`.
    method : {"robust", "paper"}, optional
        The exact robust minimum, or the paper's algorithm (Sec. 4, Eq. 31); default the
        spec's ``method``.
    objective : {"energy", "max_torque", "sum"}, optional
        What the robust method minimises; default the spec's ``objective``.
    psi_mode : {"exact", "integrated"}, optional
        The paper method's spring angles: exact kinematics or the diagnostic Euler integration
        of Eq. 9; default ``analysis.psi_mode``.
    steps : int, optional
        Euler steps of ``psi_mode="integrated"``; default ``analysis.integration_steps``.
    certify : bool
        Certify the design over the continuous task and the spec's tolerances (the robust
        method refines its sampled optimum until it is certified; the paper method's design is
        certified as it is). False: the sampled optimum, verdict at the sampled poses only
        (``solve --no-certify``).

    Returns
    -------
    SolveReport
        The report of ``preload solve``; ``passed`` is its verdict (exit 0).

    Raises
    ------
    SpecError
        Bad input, or an option that does not apply to the method.
    InfeasibleError
        No preload meets every constraint (the message names the conflict).

    Examples
    --------
    >>> import preloadcli
    >>> report = preloadcli.solve(preloadcli.load_spec("specs/wei-simaan-2010-path.yaml"))
    >>> [round(torque, 4) for torque in report.preloads]  # Table 2: 0.6048, 0.8102, 0.9913
    [0.6148, 0.8137, 0.9965]
    >>> print(report.method, report.passed)
    paper True
    >>> robust = preloadcli.solve(preloadcli.load_spec("specs/wei-simaan-2010-path.yaml"),
    ...                           method="robust")
    >>> round(robust.energy, 3) < round(report.energy, 3)
    True
    >>> robust.certificate.status, robust.verdict_scope
    ('certified', 'certified')
    """
    from preloadcli import analysis
    from preloadcli.reports.convert import solve_report

    result = analysis.solve(
        spec, method=method, objective=objective, psi_mode=psi_mode, steps=steps, certify=certify
    )
    return solve_report(result)


def _triple(value: object, parameter: str, what: str, count: int = 3) -> Any:
    """``count`` (one per spring) finite numbers as an array; OptionError
    naming ``parameter`` otherwise."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        array = np.zeros(0)
    if array.shape != (count,) or not np.all(np.isfinite(array)):
        raise OptionError(parameter, value, f"must be {what}")
    return array


def _given_design(
    spec: LoadedSpec, preloads: Sequence[float], home_pose: Sequence[float] | None
) -> Any:
    """The preloads (and home pose) given to :func:`check`: three torques and ``[x, y, theta]``,
    or a robot without orientation's one per spring (fewer than three) and ``[x, y]``."""
    from preloadcli import analysis
    from preloadcli.spec.models import shape_of

    shape = shape_of(spec.spec)
    if shape.oriented:
        return analysis.DesignPreloads(
            _triple(preloads, "preloads", "three spring torques [N m]"),
            None if home_pose is None else _triple(home_pose, "home_pose", "[x, y, theta]"),
            "the preloads given",
        )
    springs = shape.springs
    return analysis.DesignPreloads(
        _triple(preloads, "preloads", f"{springs} spring torque(s) [N m]", springs),
        None if home_pose is None else _triple(home_pose, "home_pose", "[x, y]", 2),
        "the preloads given",
        counts=(springs, 2),
    )


def check(
    spec: LoadedSpec,
    preloads: Sequence[float] | None = None,
    *,
    home_pose: Sequence[float] | None = None,
    monte_carlo: int = 0,
    seed: int = 0,
    certify: bool = True,
    tolerance_samples: int | None = None,
) -> CheckReport:
    """Verify a design over the whole task: closed-form worst case, cases, limits.

    Parameters
    ----------
    spec : LoadedSpec
        From :func:`load_spec`.
    preloads : sequence of three floats, optional
        Spring torques at the home pose [N m]; default the spec's ``design`` section.
    home_pose : sequence of three floats, optional
        Where those preloads are stated, ``[x, y, theta]`` [m, m, rad] (a solve report's
        ``home_pose``); default ``design.home_pose``, ``task.home_pose`` or the task's start.
    monte_carlo : int
        Also sample this many admissible wrenches at every pose and solve Eq. 20 directly, an
        independent check of the closed form (0: none).
    seed : int
        Seed of that sampling (and of the tolerance samples).
    certify : bool
        Prove the verdict over the continuous task and every robot within the spec's
        tolerances (the default, as ``preload check``; see :func:`certify`); False: the
        sampled verdict (``check --no-certify``).
    tolerance_samples : int, optional
        Also check this many manufactured robots drawn within the tolerances; default
        ``analysis.tolerance_samples`` for a sampled verdict of a spec with tolerances, else
        none. Any of them in backlash fails the design.

    Returns
    -------
    CheckReport
        The report of ``preload check``; ``passed`` is its verdict (exit 0).

    Raises
    ------
    SpecError
        Bad input: no preloads and no design section, or a pose the robot cannot serve.

    Examples
    --------
    >>> import preloadcli
    >>> spec = preloadcli.load_spec("specs/wei-simaan-2010-path.yaml")
    >>> report = preloadcli.check(spec, [0.6048, 0.8102, 0.9913])  # Table 2
    >>> report.passed, report.failing_actuators
    (True, [])
    >>> weak = preloadcli.check(spec, [0.5611, 0.5992, 0.6367])  # the 2 mm circle's (Fig. 9)
    >>> weak.passed, weak.failing_actuators
    (False, [1, 2])
    """
    from preloadcli import analysis
    from preloadcli.reports.convert import check_report

    design = None
    if preloads is not None:
        design = _given_design(spec, preloads, home_pose)
    elif home_pose is not None:
        raise OptionError("home_pose", home_pose, "applies to given preloads only")
    result = analysis.check(
        spec,
        design,
        monte_carlo=monte_carlo,
        seed=seed,
        certify=certify,
        tolerance_samples=tolerance_samples,
    )
    return check_report(result)


def certify(
    spec: LoadedSpec,
    preloads: Sequence[float] | None = None,
    *,
    home_pose: Sequence[float] | None = None,
) -> CheckReport:
    """Prove a design backlash-free over the continuous task and every robot within tolerance.

    ``check(spec, preloads, certify=True)``: the sampled check, then the certifier's branch
    and bound over boxes of the task's parameters (and the tolerances) with rigorous interval
    enclosures of each actuator's worst-case effort. The report's ``certificate.status`` is
    ``certified``, ``backlash`` (with a counterexample) or ``undecided``; ``passed`` requires
    ``certified``.

    Parameters
    ----------
    spec : LoadedSpec
        From :func:`load_spec`.
    preloads, home_pose : optional
        As for :func:`check`.

    Returns
    -------
    CheckReport
        With ``certificate`` set.

    Examples
    --------
    >>> import preloadcli
    >>> spec = preloadcli.load_spec("specs/wei-simaan-2010-path.yaml")
    >>> report = preloadcli.certify(spec, [0.6048, 0.8102, 0.9913])  # Table 2
    >>> report.certificate.status, report.passed
    ('certified', True)
    >>> bounds = zip(report.certificate.lower_bound, report.min_actuator_force)
    >>> all(low < sampled for low, sampled in bounds)
    True
    >>> sampled = preloadcli.solve(spec, method="robust", certify=False)  # on -epsilon at samples
    >>> preloadcli.certify(spec, sampled.preloads, home_pose=sampled.home_pose).certificate.status
    'backlash'
    """
    return check(spec, preloads, home_pose=home_pose, certify=True)


def statics(
    spec: LoadedSpec,
    *,
    condition_threshold: float = 1e3,
    locate_singularity: bool = False,
    resolution: float | None = None,
    orientation: float | None = None,
) -> StaticsReport:
    """Force ellipses, conditioning and the distance to singularity along the task (Sec. 6.1).

    Parameters
    ----------
    spec : LoadedSpec
        From :func:`load_spec`.
    condition_threshold : float
        Task poses where cond(J^T) (SI) reaches this are near a singularity; > 1.
    locate_singularity : bool
        Also scan the robot's whole reachable workspace for the pose of least sigma_min(J^T).
    resolution : float, optional
        Grid spacing of that scan [m]; default ``base_radius / 400``.
    orientation : float, optional
        Platform orientation of that scan [rad]; default the home pose's.

    Returns
    -------
    StaticsReport
        The report of ``preload statics``: per-pose arrays and their summary.

    Examples
    --------
    >>> import preloadcli
    >>> report = preloadcli.statics(preloadcli.load_spec("specs/wei-simaan-2010-singularity.yaml"))
    >>> report.task.poses, report.near_singularity.count
    (101, 0)
    >>> ratio = report.manipulability_ratio  # Fig. 6(a): "in the order of 10^3"
    >>> 1e3 < min(ratio) and max(ratio) < 1e4
    True
    """
    from preloadcli.analysis.studies import statics_study
    from preloadcli.reports.convert import statics_report

    result = statics_study(
        spec,
        condition_threshold=condition_threshold,
        locate_singularity=locate_singularity,
        singularity_resolution=resolution,
        singularity_orientation=orientation,
    )
    return statics_report(result)


def stiffness(spec: LoadedSpec, *, vertex_map: VertexMap | str | None = None) -> StiffnessReport:
    """Stiffness with and without flexures and SPI 1-4 along the task (Secs. 5, 6.3).

    Parameters
    ----------
    spec : LoadedSpec
        From :func:`load_spec`; ``actuators.stiffness`` (K_P) is required.
    vertex_map : {"paper", "least_squares"}, optional
        The vertex-velocity transformation of the homogeneous stiffness (Eqs. 40-42). Default:
        the paper's where it is defined at every task pose, else the least-squares one (a note
        says so).

    Returns
    -------
    StiffnessReport
        The report of ``preload stiffness``: per-pose matrices, SPI 1-4 and their summary.

    Examples
    --------
    >>> import preloadcli
    >>> report = preloadcli.stiffness(preloadcli.load_spec("specs/wei-simaan-2010-stiffness.yaml"))
    >>> report.positive_definite, len(report.spi.spi1)
    (True, 360)
    >>> min(report.spi.spi1) > 0  # Fig. 11: stiffer with flexures at every pose
    True
    """
    from preloadcli.analysis.studies import stiffness_study
    from preloadcli.reports.convert import stiffness_report

    chosen = None if vertex_map is None else VertexMap.parse(vertex_map, "vertex_map")
    return stiffness_report(stiffness_study(spec, vertex_map=chosen))


def _execution(
    jobs: int | None, scheduler: str | None, timeout: float | None, retries: int | None
) -> Execution:
    from preloadcli.runs.executors import DEFAULT_RETRIES, DEFAULT_TIMEOUT, Execution

    if jobs is not None and scheduler is not None:
        raise OptionError("jobs", jobs, "applies to local workers, not with a scheduler")
    return Execution(
        jobs=jobs,
        scheduler=scheduler,
        timeout=DEFAULT_TIMEOUT if timeout is None else timeout,
        retries=DEFAULT_RETRIES if retries is None else retries,
    )


def batch(
    paths: Sequence[str | os.PathLike[str]],
    *,
    mode: BatchMode | str = BatchMode.auto,
    jobs: int | None = None,
    scheduler: str | None = None,
    timeout: float | None = None,
    retries: int | None = None,
    certify: bool = True,
) -> BatchReport:
    """Solve (or check) every spec of files, folders and glob patterns, as ``preload batch``.

    Parameters
    ----------
    paths : sequence of str or path
        Spec files, folders (their ``*.yaml`` and ``*.yml``, recursively) and glob patterns.
    mode : {"auto", "solve", "check"}
        ``auto``: ``check`` where a spec has a ``design`` section, else ``solve``.
    jobs : int, optional
        Local worker processes; default the core count; 1 runs in this process.
    scheduler : str, optional
        The address of a Dask scheduler to run the specs on instead (the ``dask`` extra).
    timeout : float, optional
        Most seconds one spec may run (default one hour); past it, it is an error outcome.
    retries : int, optional
        Runs again of a spec whose worker died (default 2).
    certify : bool
        Certify each spec's design over the continuous task and its tolerances (default, as
        ``solve`` and ``check``); False: the sampled verdict (``batch --no-certify``).

    Returns
    -------
    BatchReport
        The JSON summary of ``preload batch``: one entry per spec, sorted by path.

    Examples
    --------
    >>> import preloadcli
    >>> report = preloadcli.batch(["specs/wei-simaan-2010-path.yaml"], jobs=1)
    >>> [(entry.verdict.value, entry.exit_code) for entry in report.specs]
    [('pass', 0)]
    """
    from preloadcli.reports.convert import batch_report
    from preloadcli.runs.batch import run_batch

    execution = _execution(jobs, scheduler, timeout, retries)
    return batch_report(
        run_batch([Path(p) for p in paths], mode, execution=execution, certify=certify)
    )


def sweep(
    spec: LoadedSpec,
    vary: Mapping[str, Any] | Sequence[tuple[str, Any]] | None = None,
    *,
    objective: DesignObjective | str | None = None,
    method: Method | str | None = None,
    certify: bool = True,
    jobs: int | None = None,
    scheduler: str | None = None,
    timeout: float | None = None,
    retries: int | None = None,
) -> SweepReport:
    """Solve and check every design of the full factorial of some spec values (``preload sweep``).

    Parameters
    ----------
    spec : LoadedSpec
        From :func:`load_spec`.
    vary : mapping of str to values, optional
        Per dotted key (``"robot.leg_length"``, ``"springs.stiffness"``,
        ``"robot.legs.0.length"``), its values: ``"START..STOP:N"`` (units allowed,
        ``"40 mm..70 mm:7"``), ``"v1,v2,v3"`` or a list; the last key varies fastest. Default
        the spec's ``sweep.vary``.
    objective : {"energy", "max_torque", "sum", "margin", "spi1", ..., "spi4"}, optional
        What ranks the designs (``ranking``, ``best``); default ``sweep.objective``, else the
        spec's objective. energy, max_torque and sum are also what the robust method minimises.
    method : {"robust", "paper"}, optional
        Overrides the spec's method.
    certify : bool
        Certify each design (the default, as ``solve``); False: the sampled optimum, verdicts
        at the sampled poses (``sweep --no-certify``).
    jobs, scheduler, timeout, retries : optional
        Where the designs run, as for :func:`batch`.

    Returns
    -------
    SweepReport
        One row per design in factorial order, their ranking and the best.

    Raises
    ------
    SpecError
        An unknown key or a value of the wrong dimension (naming the key), nothing to vary.

    Examples
    --------
    >>> import preloadcli
    >>> spec = preloadcli.load_spec("specs/wei-simaan-2010-path.yaml")
    >>> report = preloadcli.sweep(spec, {"springs.stiffness": "1,2 N*m/rad"}, jobs=1)
    >>> [(row.values["springs.stiffness"], round(row.energy, 4)) for row in report.rows]
    [(1.0, 1.0166), (2.0, 0.8762)]
    >>> report.best, report.totals.passed
    (1, 2)
    """
    from preloadcli.reports.convert import sweep_report
    from preloadcli.runs.sweep import run_sweep

    result = run_sweep(
        spec,
        vary,
        objective=objective,
        method=method,
        certify=certify,
        execution=_execution(jobs, scheduler, timeout, retries),
    )
    return sweep_report(result)


def synthesize(
    spec: LoadedSpec,
    free: Mapping[str, str] | Sequence[tuple[str, str]],
    *,
    objective: DesignObjective | str | None = None,
    method: Method | str | None = None,
    certify: bool = True,
    seed: int = 0,
    generations: int = 20,
    population: int = 15,
    jobs: int | None = None,
    scheduler: str | None = None,
    timeout: float | None = None,
    retries: int | None = None,
) -> SynthesisReport:
    """Search free spec values for the best design that passes (``preload synthesize``).

    Parameters
    ----------
    spec : LoadedSpec
        From :func:`load_spec`.
    free : mapping of str to str
        Per dotted key, its bounds ``"LO..HI"`` (units allowed, ``"40 mm..70 mm"``).
    objective : {"energy", "max_torque", "sum", "margin", "spi1", ..., "spi4"}, optional
        What is optimised: energy, max_torque, sum minimised; margin and the least SPI over
        the task maximised. Default the spec's objective.
    method : {"robust", "paper"}, optional
        Overrides the spec's method.
    certify : bool
        Certify each design (the default, as ``solve``): only a certified design passes;
        False: the sampled verdict (``synthesize --no-certify``).
    seed, generations, population : int
        The seed and the budget of scipy's differential evolution (``generations`` after the
        initial population, of ``population`` designs each).
    jobs, scheduler, timeout, retries : optional
        Where each generation's designs run, as for :func:`batch`.

    Returns
    -------
    SynthesisReport
        The best design (``best.spec`` a spec that :func:`solve` reproduces) and the history.

    Examples
    --------
    >>> import preloadcli
    >>> spec = preloadcli.load_spec("specs/wei-simaan-2010-path.yaml")
    >>> report = preloadcli.synthesize(spec, {"springs.stiffness": "1..4 N*m/rad"},
    ...                                generations=5, population=6, jobs=1, certify=False)
    >>> report.best.passed, 1.8 < report.best.values["springs.stiffness"] < 2.6
    (True, True)
    >>> again = preloadcli.solve(preloadcli.load_spec(report.best.spec.model_dump()),
    ...                          certify=False)
    >>> again.preloads == report.best.preloads
    True
    """
    from preloadcli.reports.convert import synthesis_report
    from preloadcli.runs.synthesis import synthesize as search

    result = search(
        spec,
        free,
        objective=objective,
        method=method,
        certify=certify,
        seed=seed,
        generations=generations,
        population=population,
        execution=_execution(jobs, scheduler, timeout, retries),
    )
    return synthesis_report(result)
