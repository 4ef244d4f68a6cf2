"""Actuator efforts along the task (the paper's Figs. 7-9), the springs' stress and torque
against their allowables, and the efforts' parts along a path (a robot with mass)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from preloadcli.analysis import Evaluation
from preloadcli.reports.plots import canvas
from preloadcli.reports.plots.canvas import (
    ACTUATOR_STYLES,
    FloatArray,
    actuator_legend_handles,
    along_task,
    boundary_poses,
    effort_unit_of,
    new_figure,
    path_center,
    vector_text,
    wrench_set_text,
)
from preloadcli.spec import Spec
from preloadcli.vocabulary import PlotFormat

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def force_profile_figure(
    folder: str | Path,
    evaluation: Evaluation,
    spec: Spec,
    *,
    start: int = 0,
    stem: str = "forces",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path:
    """Actuator forces along the path under the worst admissible wrench and each case.

    One panel for the worst admissible wrench at every pose (the closed-form minimum of Eq. 20
    over the wrench set) and one per ``wrench.cases`` entry; the band below ``-epsilon``, where
    backlash sets in, is shaded (the paper's Figs. 7-9), and with ``limits.margin`` the band
    below ``-epsilon + margin`` the design must clear too. Each actuator's minimum is marked.
    A workspace boundary at several orientations gets one panel per actuator and wrench, one
    curve per orientation (coloured by it), each along its own boundary. Efforts are in the
    architecture's unit (N, or N m for a 3-RRR); with tolerances, the nominal robot is drawn
    and the title says so.

    Parameters
    ----------
    folder : str or Path
        Where to write.
    evaluation : Evaluation
        The margins of the design.
    spec : Spec
        The spec (name, task).
    start : int
        First pose drawn: 0 for a path; a workspace's grid size, so that its boundary (the
        poses after the grid) is drawn as a path.
    stem, fmt : str
        File name without suffix, and ``"png"`` or ``"svg"``.

    Returns
    -------
    Path
        The written file.
    """
    poses = evaluation.poses[start:]
    epsilon = evaluation.epsilon
    on_boundary = spec.task.workspace is not None
    center = path_center(spec)
    along, label = along_task(poses, center)
    if on_boundary:
        label = label.replace("along the path", "along the boundary")
    series = _force_series(evaluation, spec, start)
    where = "the workspace boundary" if on_boundary else "the path"
    unit = effort_unit_of(spec)
    noun = "torque" if unit == "N m" else "force"
    nominal = ""
    if spec.tolerances.model_dump(exclude_defaults=True):
        nominal = " (the nominal robot: the tolerances are not drawn)"
    figure = new_figure(f"Actuator {noun}s along {where}{nominal}", spec.name)
    threshold = -epsilon + spec.limits.margin
    loops = boundary_poses(spec) if on_boundary else []
    if len(loops) > 1:
        axes = _forces_by_orientation(figure, spec, loops, series, center, epsilon, threshold)
    else:
        axes = _forces_along(figure, along, label, series, epsilon, threshold)
    for ax in axes:
        ax.set_ylabel(f"{noun} [{unit}]")
    handles = _force_legend(series, noun, unit, epsilon, threshold, len(loops) > 1)
    columns = 2 if len(loops) > 1 else 3
    figure.legend(handles=handles, loc="outside lower center", ncols=columns, fontsize=9)
    return canvas.save(figure, folder, stem, fmt)


def _force_series(evaluation: Evaluation, spec: Spec, start: int) -> list[tuple[str, FloatArray]]:
    """The efforts drawn, from pose ``start`` on, each with its panel's title: under the worst
    admissible wrench at each pose, then under each listed case (the first eight)."""
    series = [
        (
            f"worst admissible wrench at each pose: {wrench_set_text(spec)}",
            evaluation.kept_forces[start:],
        )
    ]
    cases = evaluation.cases[:8]
    for k, case in enumerate(cases):
        series.append((f"case {k + 1}: {vector_text(case.wrench)}", case.kept_forces[start:]))
    return series


def _force_legend(
    series: list[tuple[str, FloatArray]],
    noun: str,
    unit: str,
    epsilon: float,
    threshold: float,
    by_orientation: bool,
) -> list[Any]:
    """The legend of the efforts: the actuators' styles, the backlash band, the required
    margin's band (where there is a margin) and the minima's marker; drawn by orientation, the
    bands and the marker only and the worst wrench's set (the colours are orientations)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = actuator_legend_handles(count=series[0][1].shape[1]) + [
        Patch(
            color="C3",
            alpha=0.15,
            label=f"backlash onset ({noun} < -epsilon = {-epsilon:g} {unit})",
        ),
    ]
    if threshold > -epsilon:
        handles.append(
            Patch(
                color="C1",
                alpha=0.2,
                label=f"inside the required margin (< -epsilon + margin = {threshold:g} {unit})",
            )
        )
    handles.append(Line2D([], [], marker="v", color="0.3", linestyle="none", label="minimum"))
    if by_orientation:
        handles = handles[3:]  # the colours are orientations there, not actuators
        handles.append(Line2D([], [], linestyle="none", label=series[0][0]))
    return handles


def _threshold_bands(ax: Axes, values: FloatArray, epsilon: float, threshold: float) -> None:
    """The y range of ``values`` with the bands below ``-epsilon`` (backlash) and below the
    required ``threshold = -epsilon + margin`` shaded, each at its line."""
    finite = values[np.isfinite(values)]
    top = max(float(finite.max()) if finite.size else 0.0, threshold)
    bottom = min(float(finite.min()) if finite.size else 0.0, -epsilon)
    pad = 0.08 * (top - bottom if top > bottom else max(abs(top), 1e-6))
    low = bottom - 1.5 * pad
    ax.set_ylim(low, top + pad)
    ax.axhspan(low, -epsilon, color="C3", alpha=0.15, linewidth=0)
    ax.axhline(-epsilon, color="C3", linewidth=1.0)
    if threshold > -epsilon:
        ax.axhspan(-epsilon, threshold, color="C1", alpha=0.2, linewidth=0)
        ax.axhline(threshold, color="C1", linewidth=1.0, linestyle="--")


def _forces_along(
    figure: Figure,
    along: FloatArray,
    label: str,
    series: list[tuple[str, FloatArray]],
    epsilon: float,
    threshold: float,
) -> list[Axes]:
    """One panel per wrench (the worst admissible one, each case), the three actuators in it."""
    columns = 1 if len(series) <= 3 else 2
    rows = -(-len(series) // columns)
    axes = np.atleast_1d(figure.subplots(rows, columns, sharex=True, squeeze=False)).ravel()
    for ax, (title, forces) in zip(axes, series, strict=False):
        for i, (style, color) in enumerate(ACTUATOR_STYLES[: forces.shape[1]]):
            ax.plot(along, forces[:, i], linestyle=style, color=color, linewidth=1.6)
            low = int(np.argmin(forces[:, i]))
            ax.plot(along[low], forces[low, i], marker="v", color=color, markersize=6)
        _threshold_bands(ax, forces, epsilon, threshold)
        ax.set_title(title, fontsize=10, loc="left")
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.set_xlim(float(along[0]), float(along[-1]))
    for ax in axes[len(series) :]:
        ax.set_visible(False)
    for ax in axes[max(0, len(series) - columns) : len(series)]:
        ax.set_xlabel(label)
    return list(axes[: len(series)])


def _forces_by_orientation(
    figure: Figure,
    spec: Spec,
    loops: list[FloatArray],
    series: list[tuple[str, FloatArray]],
    center: Sequence[float] | None,
    epsilon: float,
    threshold: float,
) -> list[Axes]:
    """A workspace boundary at several orientations: one panel per actuator (columns) and
    wrench (rows), one curve per orientation coloured by it, each along its own boundary."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    thetas = np.rad2deg([float(loop[0, 2]) for loop in loops])
    norm = Normalize(float(thetas.min()), float(thetas.max()))
    colours = ScalarMappable(norm=norm, cmap="viridis")
    edges = np.concatenate([[0], np.cumsum([len(loop) for loop in loops])])
    grid = figure.subplots(len(series), 3, sharex=True, squeeze=False)
    label = ""
    for row, (title, forces) in enumerate(series):
        for i in range(forces.shape[1]):
            ax = grid[row, i]
            for k, loop in enumerate(loops):
                along, label = along_task(loop, center)
                values = forces[edges[k] : edges[k + 1], i]
                ax.plot(along, values, color=colours.cmap(norm(thetas[k])), linewidth=1.1)
            low = int(np.argmin(forces[:, i]))
            loop_index = int(np.searchsorted(edges, low, side="right") - 1)
            along, label = along_task(loops[loop_index], center)
            ax.plot(
                along[low - edges[loop_index]],
                forces[low, i],
                marker="v",
                color=ACTUATOR_STYLES[i][1],
                markersize=7,
            )
            _threshold_bands(ax, forces[:, i], epsilon, threshold)
            ax.grid(True, linewidth=0.4, alpha=0.5)
            ax.set_xlim(float(along[0]), float(along[-1]))
            short = title.split(" at each pose")[0]  # "worst admissible wrench", "case 1: [...]"
            ax.set_title(f"actuator {i + 1}, {short}", fontsize=9, loc="left")
    for ax in grid[-1]:
        ax.set_xlabel(label.replace("along the path", "along the boundary"))
    figure.colorbar(
        colours,
        ax=grid.ravel().tolist(),
        location="right",
        shrink=0.9,
        label=f"orientation [deg] ({len(loops)} samples, each its own boundary curve)",
    )
    return [grid[row, 0] for row in range(len(series))]


def spring_stress_figure(
    folder: str | Path,
    spec: Spec,
    poses: FloatArray,
    home_pose: FloatArray,
    preloads: FloatArray,
    *,
    stem: str = "springs",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path | None:
    """Torque and largest stress of each spring part along the path (a workspace: along its
    boundary) against the allowable stress (strength over ``limits.stress_safety``); None for
    ideal springs.

    Parameters
    ----------
    folder : str or Path
        Where to write.
    spec : Spec
        The spec (its spring part).
    poses : ndarray, shape (N, 3)
        The path, or the workspace's boundary [m, m, rad].
    home_pose, preloads : ndarray, shape (3,)
        Where the springs are mounted and their torques there [N m].
    stem, fmt : str
        File name without suffix, and ``"png"`` or ``"svg"``.
    """
    from preloadcli.analysis.springs import spring_profile

    profile = spring_profile(spec, poses, home_pose, preloads, ordered=spec.task.path is not None)
    if profile is None:
        return None
    along, label = along_task(poses, path_center(spec))
    where = "the workspace boundary" if spec.task.workspace is not None else "the path"
    figure = new_figure(f"Spring torques and stresses along {where}", spec.name)
    top, bottom = figure.subplots(2, 1, sharex=True)
    springs = profile.torques.shape[1]
    for i, (style, color) in enumerate(ACTUATOR_STYLES[:springs]):
        top.plot(along, profile.torques[:, i], linestyle=style, color=color, linewidth=1.6)
        bottom.plot(
            along, profile.stresses[:, i] / 1e6, linestyle=style, color=color, linewidth=1.6
        )
    # the torque at the allowable stress, on its side; one line per spring where parts differ
    distinct = len(set(np.round(profile.allowable, 3))) > 1
    for i, (style, _) in enumerate(ACTUATOR_STYLES[:springs] if distinct else ACTUATOR_STYLES[:1]):
        line = {"color": "C3", "linewidth": 1.0, "linestyle": style if distinct else "-"}
        if float(profile.torques.max()) > 0:
            top.axhline(profile.torque_limit[i], **line)
        if float(profile.torques.min()) < 0:
            top.axhline(-profile.torque_limit[i], **line)
        bottom.axhline(profile.allowable[i] / 1e6, **line)
    top.set_ylabel("torque [N m]")
    bottom.set_ylabel("largest stress [MPa]")
    bottom.set_ylim(
        0, 1.08 * max(float(profile.allowable.max()), float(profile.stresses.max())) / 1e6
    )
    bottom.set_xlabel(label)
    for ax in (top, bottom):
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.set_xlim(float(along[0]), float(along[-1]))
    from matplotlib.lines import Line2D

    handles = actuator_legend_handles("spring", springs) + [
        Line2D(
            [],
            [],
            color="C3",
            label=f"allowable: strength / stress_safety {spec.limits.stress_safety:g}",
        )
    ]
    figure.legend(handles=handles, loc="outside lower center", ncols=5, fontsize=9)
    return canvas.save(figure, folder, stem, fmt)


def effort_parts_figure(
    folder: str | Path,
    evaluation: Evaluation,
    spec: Spec,
    *,
    stem: str = "efforts",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path | None:
    """Each actuator's worst effort along the path and its three parts (docs/dynamics.md):
    the springs' ``-c``, the worst admissible wrench's ``-h_W(r)`` and the motion's (at the
    time law; the verdict also covers slower runs), against time on a timed path (else along
    the path). None without mass (or on a workspace).

    Parameters and return as :func:`force_profile_figure`.
    """
    motion = evaluation.motion
    share = evaluation.spring_share
    if motion is None or share is None or spec.task.path is None:
        return None
    springs = -share
    wrench = evaluation.kept_forces - springs + motion.total  # forces = -c - h_W - total
    load = motion.fixed + motion.scaled  # the motion of the time law (scale 1)
    worst = springs + wrench - load
    if motion.times is not None:
        order = np.argsort(motion.times, kind="stable")
        along, label = motion.times[order], "time [s]"
    else:
        order = np.arange(len(evaluation.poses))
        along, label = along_task(np.asarray(evaluation.poses), path_center(spec))
    epsilon = evaluation.epsilon
    figure = new_figure("Actuator efforts along the path and their parts", spec.name)
    axes = np.atleast_1d(figure.subplots(3, 1, sharex=True, squeeze=False)).ravel()
    parts = (
        ("worst effort", worst, "k", "-"),
        ("springs'", springs, "C0", "--"),
        ("worst wrench's", wrench, "C1", ":"),
        ("motion's" if motion.kind != "weight" else "weight's", -load, "C2", "-."),
    )
    unit = effort_unit_of(spec)
    for i, ax in enumerate(axes):
        for name, values, color, style in parts:
            ax.plot(
                along, values[order, i], color=color, linestyle=style, linewidth=1.4, label=name
            )
        ax.axhline(-epsilon, color="C3", linewidth=1.0)
        ax.set_title(f"actuator {i + 1}", fontsize=10, loc="left")
        ax.set_ylabel(f"effort [{unit}]")
        ax.grid(True, linewidth=0.4, alpha=0.5)
    axes[-1].set_xlabel(label)
    handles, labels = axes[0].get_legend_handles_labels()
    from matplotlib.lines import Line2D

    handles.append(Line2D([], [], color="C3", linewidth=1.0))
    labels.append(f"-epsilon = {-epsilon:g}")
    figure.legend(handles, labels, loc="outside lower center", ncols=5, fontsize=9)
    return canvas.save(figure, folder, stem, fmt)
