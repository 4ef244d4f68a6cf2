"""The figures of each command: which figures a solve, check, statics, stiffness, sweep or
synthesis draws."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from preloadcli.analysis import CheckResult, Evaluation, SolveResult
from preloadcli.analysis.certification import CertificationResult
from preloadcli.reports.plots import canvas
from preloadcli.reports.plots.canvas import FloatArray, grid_point_count, new_figure
from preloadcli.reports.plots.efforts import (
    effort_parts_figure,
    force_profile_figure,
    spring_stress_figure,
)
from preloadcli.reports.plots.robot import robot_figure
from preloadcli.reports.plots.studies import (
    conditioning_figure,
    force_ellipses_figure,
    stiffness_ellipses_figure,
    stiffness_indices_figure,
)
from preloadcli.reports.plots.workspace import (
    certificate_figure,
    margin_map_figure,
    preload_sweep_figure,
)
from preloadcli.spec import Spec
from preloadcli.vocabulary import PlotFormat, SpringKind, TaskKind

if TYPE_CHECKING:
    from preloadcli.analysis.studies import StaticsResult, StiffnessResult
    from preloadcli.analysis.sweep import RadiusSweep
    from preloadcli.reports.models import SweepReport, SweepRow, SynthesisReport


Progress = Callable[[int, int], None]


def _draw_all(
    drawers: Sequence[Callable[[], Path | None]], progress: Progress | None
) -> list[Path]:
    """Run the figure functions in order, reporting ``progress(done, total)`` after each; the
    files written (a drawer returns None for a figure its data does not have)."""
    paths = []
    for index, draw in enumerate(drawers):
        path = draw()
        if path is not None:
            paths.append(path)
        if progress is not None:
            progress(index + 1, len(drawers))
    return paths


def solve_figures(
    result: SolveResult,
    folder: str | Path,
    *,
    sweep: RadiusSweep | None = None,
    fmt: PlotFormat | str = PlotFormat.png,
    progress: Progress | None = None,
) -> list[Path]:
    """The figures of a ``solve`` report.

    The robot, the actuator forces along the path (a workspace: along its boundary), and for a
    workspace its margin map and, given ``sweep``, the preload against circle radius.

    Parameters
    ----------
    result : SolveResult
        The solved design.
    folder : str or Path
        Where to write (created if missing); files are named ``solve-<figure>.<fmt>``.
    sweep : RadiusSweep, optional
        From :func:`preloadcli.analysis.sweep.radius_sweep`, for the Table 3 figure.
    fmt : {"png", "svg"}
        File format.
    progress : callable, optional
        Called as ``progress(done, total)`` after each figure.

    Returns
    -------
    list of Path
        The written files, in report order.
    """
    return _design_figures(
        result.evaluation,
        result.spec,
        result.home_pose,
        folder,
        "solve",
        None,
        sweep,
        fmt,
        progress,
        result.certification,
        (result.assembly_angles, result.preloads),
    )


def check_figures(
    result: CheckResult,
    folder: str | Path,
    *,
    fmt: PlotFormat | str = PlotFormat.png,
    progress: Progress | None = None,
) -> list[Path]:
    """The figures of a ``check`` report: robot, forces, and for a workspace the margin map.

    Parameters and return as :func:`solve_figures` (files ``check-<figure>.<fmt>``).
    """
    grid = result.grid_size if result.task_kind == TaskKind.workspace else None
    return _design_figures(
        result.evaluation,
        result.spec,
        result.home_pose,
        folder,
        "check",
        grid,
        None,
        fmt,
        progress,
        result.certification,
        (result.assembly_angles, result.preloads),
    )


@dataclass(frozen=True)
class _DesignPlot:
    """What the figures of a solve or check are drawn from, and where they go.

    Attributes
    ----------
    evaluation : Evaluation
        The design's margins over the task (a workspace: its grid, then its boundary).
    spec : Spec
        The spec.
    home_pose : ndarray, shape (3,)
        Where the springs are mounted [m, m, rad].
    folder : str or Path
        Where the figures are written.
    command : str
        ``"solve"`` or ``"check"``: the first word of every file name.
    fmt : str
        ``"png"`` or ``"svg"``.
    grid : int
        The number of a workspace's grid poses (the first evaluated poses); 0 for a path.
    workspace : bool
        Whether the task is a workspace.
    """

    evaluation: Evaluation
    spec: Spec
    home_pose: FloatArray
    folder: str | Path
    command: str
    fmt: str
    grid: int
    workspace: bool

    def stem(self, figure: str) -> str:
        """The file name of ``figure`` without its suffix: ``<command>-<figure>``."""
        return f"{self.command}-{figure}"


def _design_figures(
    evaluation: Evaluation,
    spec: Spec,
    home_pose: FloatArray,
    folder: str | Path,
    command: str,
    grid_size: int | None,
    sweep: RadiusSweep | None,
    fmt: str,
    progress: Progress | None,
    certification: CertificationResult | None = None,
    design: tuple[FloatArray, FloatArray] | None = None,
) -> list[Path]:
    """The figures of a solve or check (``command``), in report order.

    The robot, the actuator forces, the springs' stresses (real parts), the efforts' parts (a
    path with mass), a workspace's margin map, the preload against radius (``sweep``) and the
    certificate; ``grid_size`` is the number of a workspace's grid poses (None: counted from
    the spec), ``design`` the assembly angles [rad] and preloads [N m] the robot figure gives.
    """
    workspace = spec.task.workspace is not None
    if workspace and grid_size is None:
        grid_size = grid_point_count(spec, evaluation)
    plot = _DesignPlot(
        evaluation,
        spec,
        home_pose,
        folder,
        command,
        fmt,
        0 if grid_size is None else grid_size,
        workspace,
    )
    drawers = _design_drawers(plot, design)
    if sweep is not None:
        chosen = sweep
        drawers.append(
            lambda: preload_sweep_figure(
                folder, chosen, stem=plot.stem("preload-vs-radius"), fmt=fmt
            )
        )
    if certification is not None:
        certified = certification
        drawers.append(
            lambda: certificate_figure(
                folder,
                certified,
                spec,
                stem=plot.stem("certificate"),
                fmt=fmt,
                task_minimum=_task_minimum(evaluation),
                task_samples=int(evaluation.poses.shape[0]),
            )
        )
    return _draw_all(drawers, progress)


def _design_drawers(
    plot: _DesignPlot, design: tuple[FloatArray, FloatArray] | None
) -> list[Callable[[], Path | None]]:
    """The figures of the design over its task: the robot, the actuator forces, the springs'
    stresses (real parts, given the design), the efforts' parts (a path with mass) and a
    workspace's margin map."""
    evaluation, spec = plot.evaluation, plot.spec
    angles, preloads = (None, None) if design is None else design
    task = np.asarray(evaluation.poses[: plot.grid] if plot.workspace else evaluation.poses)
    kind = TaskKind.workspace if plot.workspace else TaskKind.path
    forces = "boundary-forces" if plot.workspace else "forces"
    drawers: list[Callable[[], Path | None]] = [
        lambda: robot_figure(
            plot.folder,
            spec,
            plot.home_pose,
            task,
            kind,
            stem=plot.stem("robot"),
            fmt=plot.fmt,
            assembly_angles=angles,
            preloads=preloads,
        ),
        lambda: force_profile_figure(
            plot.folder,
            evaluation,
            spec,
            start=plot.grid,
            stem=plot.stem(forces),
            fmt=plot.fmt,
        ),
    ]
    if spec.springs.kind != SpringKind.ideal and preloads is not None:
        mounted = preloads
        drawers.append(
            lambda: spring_stress_figure(
                plot.folder,
                spec,
                evaluation.poses[plot.grid :],
                plot.home_pose,
                mounted,
                stem=plot.stem("springs"),
                fmt=plot.fmt,
            )
        )
    if evaluation.motion is not None and not plot.workspace:
        drawers.append(
            lambda: effort_parts_figure(
                plot.folder, evaluation, spec, stem=plot.stem("efforts"), fmt=plot.fmt
            )
        )
    if plot.workspace:
        drawers.append(
            lambda: margin_map_figure(
                plot.folder,
                evaluation,
                spec,
                plot.grid,
                stem=plot.stem("margin-map"),
                fmt=plot.fmt,
            )
        )
    return drawers


def _task_minimum(evaluation: Evaluation) -> FloatArray:
    """Per actuator, the least effort at the task's samples under the admissible set and every
    listed case (the report's margin tables)."""
    minima = [evaluation.min_actuator_force] + [case.min_force for case in evaluation.cases]
    return np.asarray(np.min(minima, axis=0), dtype=np.float64)


def statics_figures(
    result: StaticsResult,
    folder: str | Path,
    *,
    fmt: PlotFormat | str = PlotFormat.png,
    progress: Progress | None = None,
) -> list[Path]:
    """The figures of a ``statics`` report: robot, force ellipses (Fig. 5), conditioning (Fig. 6).

    Parameters and return as :func:`solve_figures` (files ``statics-<figure>.<fmt>``).
    """
    drawers: list[Callable[[], Path]] = [
        lambda: robot_figure(
            folder,
            result.spec,
            result.home_pose,
            result.poses,
            result.task_kind,
            stem="statics-robot",
            fmt=fmt,
        ),
        lambda: force_ellipses_figure(folder, result, stem="statics-force-ellipses", fmt=fmt),
        lambda: conditioning_figure(folder, result, stem="statics-conditioning", fmt=fmt),
    ]
    return _draw_all(drawers, progress)


def stiffness_figures(
    result: StiffnessResult,
    folder: str | Path,
    *,
    fmt: PlotFormat | str = PlotFormat.png,
    progress: Progress | None = None,
) -> list[Path]:
    """The figures of a ``stiffness`` report: robot, stiffness ellipses (Fig. 10), SPI (Fig. 11;
    not for a robot without orientation, which has none).

    Parameters and return as :func:`solve_figures` (files ``stiffness-<figure>.<fmt>``).
    """
    drawers: list[Callable[[], Path]] = [
        lambda: robot_figure(
            folder,
            result.spec,
            result.home_pose,
            result.poses,
            result.task_kind,
            stem="stiffness-robot",
            fmt=fmt,
        ),
        lambda: stiffness_ellipses_figure(folder, result, stem="stiffness-ellipses", fmt=fmt),
    ]
    if result.indices is not None:  # a robot without orientation has no SPIs (no K~)
        drawers.append(
            lambda: stiffness_indices_figure(folder, result, stem="stiffness-indices", fmt=fmt)
        )
    return _draw_all(drawers, progress)


def _numeric(values: Sequence[object]) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def _objective_label(report: SweepReport | SynthesisReport) -> str:
    units = {"energy": "J", "max_torque": "N m", "sum": "N m", "margin": "N"}
    unit = units.get(report.objective.value, "-")
    return f"{report.objective} [{unit}]"


def sweep_objective_figure(
    folder: str | Path,
    report: SweepReport,
    *,
    stem: str = "sweep-objective",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path | None:
    """The objective of the designs that pass over the first numeric varied key, one line per
    value of the second (the best over any further keys); None without a numeric key.

    Parameters
    ----------
    folder : str or Path
        Where to write.
    report : SweepReport
        The sweep.
    stem, fmt : str
        File name without suffix, and ``"png"`` or ``"svg"``.
    """
    from preloadcli.spec.parameters import display_factor

    numeric = [p for p in report.parameters if _numeric(p.values)]
    if not numeric:
        return None
    first, second = numeric[0], (numeric[1] if len(numeric) > 1 else None)
    sign = -1.0 if report.objective.maximised else 1.0
    best: dict[tuple[object, object], float] = {}
    for row in report.rows:
        if not row.passed or row.objective is None:
            continue
        at = (row.values[first.key], None if second is None else row.values[second.key])
        if at not in best or sign * row.objective < sign * best[at]:
            best[at] = row.objective
    figure = new_figure(f"{report.objective} over the sweep, method {report.method}", report.name)
    ax = figure.subplots()
    scale = display_factor(first.unit)
    groups = [None] if second is None else list(dict.fromkeys(second.values))
    for number, group in enumerate(groups):
        xs = [float(v) / scale for v in first.values if (v, group) in best]  # type: ignore[arg-type]
        ys = [best[(v, group)] for v in first.values if (v, group) in best]
        if second is None:
            label = "designs that pass"
        else:
            shown = float(group) / display_factor(second.unit)  # type: ignore[arg-type]
            label = f"{second.key} = {shown:g} {second.unit}".rstrip()
        ax.plot(xs, ys, marker="o", linewidth=1.6, color=f"C{number % 10}", label=label)
    ax.set_xlabel(f"{first.key} [{first.unit or 'SI'}]")
    ax.set_ylabel(_objective_label(report))
    ax.grid(True, linewidth=0.4, alpha=0.5)
    others = [p.key for p in report.parameters if p not in (first, second)]
    note = f"; the best over {', '.join(others)}" if others else ""
    ax.set_title(
        f"{report.totals.passed} of {report.totals.designs} designs pass{note}",
        loc="left",
        fontsize=10,
    )
    ax.legend(fontsize=9)
    return canvas.save(figure, folder, stem, fmt)


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats in both: lower x and higher y (sorted by x)."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], -points[i][1]))
    front, highest = [], -np.inf
    for i in order:
        if points[i][1] > highest:
            front.append(i)
            highest = points[i][1]
    return front


def sweep_pareto_figure(
    folder: str | Path,
    report: SweepReport,
    *,
    stem: str = "sweep-pareto",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path | None:
    """Energy against the least stiffness index (the objective's SPI, else SPI 2) of every
    passing design, the Pareto front (less energy, more stiffness) joined; None without
    stiffness indices."""
    index = int(report.objective.value[-1]) - 1 if report.objective.value.startswith("spi") else 1
    rows: list[SweepRow] = [
        r for r in report.rows if r.passed and r.energy is not None and r.spi_min is not None
    ]
    if not rows:
        return None
    points = [(float(r.energy), float(r.spi_min[index])) for r in rows]  # type: ignore[arg-type, index]
    front = pareto_front(points)
    figure = new_figure(
        f"Spring energy against stiffness (SPI {index + 1}), method {report.method}", report.name
    )
    ax = figure.subplots()
    ax.scatter(
        [p[0] for p in points], [p[1] for p in points], s=18, color="0.6", label="designs that pass"
    )
    ax.plot(
        [points[i][0] for i in front],
        [points[i][1] for i in front],
        marker="o",
        color="C3",
        linewidth=1.6,
        label=f"Pareto front ({len(front)} designs)",
    )
    ax.set_xlabel("elastic energy at the home pose [J]")
    ax.set_ylabel(f"least SPI {index + 1} over the task [-]")
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.legend(fontsize=9)
    return canvas.save(figure, folder, stem, fmt)


def sweep_figures(
    report: SweepReport,
    folder: str | Path,
    *,
    fmt: PlotFormat | str = PlotFormat.png,
    progress: Progress | None = None,
) -> list[Path]:
    """The figures of a sweep: the objective over the varied values, and (with stiffness
    indices) the Pareto front of energy against stiffness; files ``sweep-<figure>.<fmt>``."""
    return _draw_all(
        [
            lambda: sweep_objective_figure(folder, report, fmt=fmt),
            lambda: sweep_pareto_figure(folder, report, fmt=fmt),
        ],
        progress,
    )


def synthesis_figures(
    report: SynthesisReport,
    folder: str | Path,
    *,
    fmt: PlotFormat | str = PlotFormat.png,
    progress: Progress | None = None,
) -> list[Path]:
    """The figure of a synthesis: its best score after each generation (its convergence);
    file ``synthesize-convergence.<fmt>``."""
    figure = new_figure(
        f"Synthesis convergence: {report.objective}, method {report.method}", report.name
    )
    ax = figure.subplots()
    passing = [g for g in report.history if g.best_score < report.penalty]
    sign = -1.0 if report.objective.maximised else 1.0
    ax.plot(
        [g.generation for g in passing],
        [sign * g.best_score for g in passing],
        marker="o",
        linewidth=1.6,
        label="best design that passes",
    )
    ax.set_xlabel("generation")
    ax.set_ylabel(_objective_label(report))
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.set_title(
        f"differential evolution, seed {report.seed}, {report.population} designs per "
        f"generation, {report.evaluations} evaluated",
        loc="left",
        fontsize=10,
    )
    ax.legend(fontsize=9)
    path = canvas.save(figure, folder, "synthesize-convergence", fmt)
    if progress is not None:
        progress(1, 1)
    return [path]
