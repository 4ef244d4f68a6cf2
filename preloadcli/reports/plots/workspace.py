"""The workspace margin map, the certificate's boxes and the preload against radius (Table 3)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from preloadcli.analysis import Evaluation
from preloadcli.analysis.certification import Certificate, CertificationResult
from preloadcli.reports.plots import canvas
from preloadcli.reports.plots.canvas import (
    ACTUATOR_STYLES,
    FloatArray,
    boundary_poses,
    effort_unit_of,
    new_figure,
)
from preloadcli.spec import OrientationRange, Spec
from preloadcli.vocabulary import PlotFormat

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from preloadcli.analysis.sweep import RadiusSweep


def margin_map_figure(
    folder: str | Path,
    evaluation: Evaluation,
    spec: Spec,
    grid_size: int,
    *,
    stem: str = "margin-map",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path:
    """The backlash margin over a workspace's grid and the actuator that limits it.

    The margin at a position is the smallest worst-case actuator force plus ``epsilon`` [N]
    (negative: backlash possible), the minimum over the orientation samples; the right panel
    says which actuator attains it. The worst pose of the whole evaluation (grid and boundary)
    is marked on both.

    Parameters
    ----------
    folder : str or Path
        Where to write.
    evaluation : Evaluation
        The margins of the design over the grid, then the boundary.
    spec : Spec
        The spec (name, workspace resolution and outline).
    grid_size : int
        The number of grid poses (the first ``grid_size`` evaluated poses).
    stem, fmt : str
        File name without suffix, and ``"png"`` or ``"svg"``.

    Returns
    -------
    Path
        The written file.
    """
    workspace = spec.task.workspace
    assert workspace is not None
    images = _grid_images(evaluation, grid_size, workspace.resolution * 1e3)
    orientation = workspace.orientation
    over = (
        f", minimum over {orientation.samples} orientations"
        if isinstance(orientation, OrientationRange)
        else ""
    )
    figure = new_figure(f"Backlash margin over the workspace{over}", spec.name)
    left, right = figure.subplots(1, 2)
    unit = effort_unit_of(spec)
    crosses = _draw_margin(figure, left, images, unit)
    _draw_limiting_actuator(right, images)
    worst = _worst_pose(evaluation)
    outline = boundary_poses(spec)[0][:, :2] * 1e3
    outline = np.vstack([outline, outline[:1]])
    for ax in (left, right):
        ax.plot(outline[:, 0], outline[:, 1], color="0.3", linewidth=1.0)
        ax.plot(
            worst.xy[0],
            worst.xy[1],
            marker="*",
            markersize=16,
            color="gold",
            markeredgecolor="k",
            linestyle="none",
        )
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_aspect("equal")
    left.set_title("margin: smallest actuator force + epsilon", fontsize=10)
    right.set_title("limiting actuator (smallest force)", fontsize=10)
    handles = _margin_legend(len(evaluation.min_actuator_force), crosses, worst, unit)
    figure.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=9)
    return canvas.save(figure, folder, stem, fmt)


@dataclass(frozen=True)
class _GridImages:
    """A workspace grid's margins as images of its cells (rows in y, columns in x).

    Attributes
    ----------
    margin : ndarray, shape (rows, columns)
        At each position the least margin over its orientation samples [N or N m]; NaN where
        the grid has no position.
    actuator : ndarray, shape (rows, columns)
        The index (0, 1, 2) of the actuator that attains it; NaN where there is no position.
    low : ndarray, shape (2,)
        The centre of the first cell [mm].
    step : float
        The grid's resolution [mm].
    """

    margin: FloatArray
    actuator: FloatArray
    low: FloatArray
    step: float

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """The images' outer edges [mm]: left, right, bottom, top."""
        rows, columns = self.margin.shape
        return (
            self.low[0] - self.step / 2,
            self.low[0] + (columns - 0.5) * self.step,
            self.low[1] - self.step / 2,
            self.low[1] + (rows - 0.5) * self.step,
        )


def _grid_images(evaluation: Evaluation, grid_size: int, step: float) -> _GridImages:
    """The margins of the first ``grid_size`` evaluated poses (the grid) on cells of ``step``
    [mm]; where orientations share a position, the smallest margin."""
    grid = evaluation.poses[:grid_size, :2] * 1e3
    forces = evaluation.kept_forces[:grid_size]
    margin = forces.min(axis=1) + evaluation.epsilon
    limiting = np.argmin(forces, axis=1)
    low = grid.min(axis=0)
    cells = np.rint((grid - low) / step).astype(int)
    shape = (int(cells[:, 1].max()) + 1, int(cells[:, 0].max()) + 1)
    margin_image = np.full(shape, np.nan)
    actuator_image = np.full(shape, np.nan)
    order = np.argsort(-margin, kind="stable")  # the smallest margin is written last and wins
    margin_image[cells[order, 1], cells[order, 0]] = margin[order]
    actuator_image[cells[order, 1], cells[order, 0]] = limiting[order]
    return _GridImages(margin_image, actuator_image, low, step)


def _draw_margin(figure: Figure, ax: Axes, images: _GridImages, unit: str) -> bool:
    """The margin image with its colour bar; where the margin changes sign, a diverging map
    centred on 0 and the zero contour (on the bar too). Whether it changes sign."""
    from matplotlib.colors import TwoSlopeNorm

    low_margin, high_margin = float(np.nanmin(images.margin)), float(np.nanmax(images.margin))
    crosses = low_margin < 0.0 < high_margin
    norm = TwoSlopeNorm(0.0, low_margin, high_margin) if crosses else None
    image = ax.imshow(
        images.margin,
        origin="lower",
        extent=images.extent,
        cmap="RdBu" if crosses else "viridis",
        norm=norm,
        interpolation="nearest",
    )
    bar_axes = ax.inset_axes((1.04, 0.0, 0.05, 1.0))
    bar = figure.colorbar(image, cax=bar_axes)
    bar.set_label(f"margin above -epsilon [{unit}]")
    if crosses:
        rows, columns = images.margin.shape
        xs = images.low[0] + np.arange(columns) * images.step
        ys = images.low[1] + np.arange(rows) * images.step
        ax.contour(xs, ys, images.margin, levels=[0.0], colors="k", linewidths=1.5)
        bar.ax.axhline(0.0, color="k", linewidth=1.5)
    return crosses


def _draw_limiting_actuator(ax: Axes, images: _GridImages) -> None:
    """The image of which actuator limits the margin, in the actuators' colours."""
    from matplotlib.colors import BoundaryNorm, ListedColormap

    colours = ListedColormap([color for _, color in ACTUATOR_STYLES])
    ax.imshow(
        images.actuator,
        origin="lower",
        extent=images.extent,
        cmap=colours,
        norm=BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3),
        interpolation="nearest",
    )


@dataclass(frozen=True)
class _WorstPose:
    """The worst pose of an evaluation: its actuator (0-based), its position [mm], its
    orientation as text (``", 1.0 deg"``; empty for a robot without one) and its margin."""

    actuator: int
    xy: FloatArray
    angle: str
    margin: float


def _worst_pose(evaluation: Evaluation) -> _WorstPose:
    """The pose of the whole evaluation (grid and boundary) with the smallest actuator force."""
    actuator = int(np.argmin(evaluation.min_actuator_force))
    pose = evaluation.worst_pose[actuator]
    # the orientation, where the robot has one
    angle = "".join(f", {np.rad2deg(t):.1f} deg" for t in pose[2:])
    margin = float(evaluation.min_actuator_force[actuator] + evaluation.epsilon)
    return _WorstPose(actuator, pose[:2] * 1e3, angle, margin)


def _margin_legend(actuators: int, crosses: bool, worst: _WorstPose, unit: str) -> list[Any]:
    """The margin map's legend: the actuators' colours, the zero contour (where drawn) and
    the worst pose."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = [
        Patch(color=color, label=f"actuator {i + 1}")
        for i, (_, color) in enumerate(ACTUATOR_STYLES[:actuators])
    ]
    if crosses:
        handles.append(Line2D([], [], color="k", linewidth=1.5, label="margin 0: backlash onset"))
    handles.append(
        Line2D(
            [],
            [],
            marker="*",
            markersize=14,
            color="gold",
            markeredgecolor="k",
            linestyle="none",
            label=f"worst pose: actuator {worst.actuator + 1}, margin {worst.margin:.3g} {unit} at "
            f"({worst.xy[0]:.2f} mm, {worst.xy[1]:.2f} mm{worst.angle})",
        )
    )
    return handles


def certificate_figure(
    folder: str | Path,
    certification: CertificationResult,
    spec: Spec,
    *,
    stem: str = "certificate",
    fmt: PlotFormat | str = PlotFormat.png,
    task_minimum: FloatArray | None = None,
    task_samples: int = 0,
) -> Path:
    """The certifier's boxes over the task, and each actuator's certified lower bound.

    Left: the boxes of task parameters the branch and bound proved (green; their pose ranges
    in x and y, at most 20 000 drawn), those it could not decide (orange), a counterexample
    (red star) and a singularity (black cross); the undecided boxes are outlined and their
    centres marked, so that a path's thin boxes show. The title counts the boxes evaluated and
    the proven and undecided ones at the end (the legend counts the same). Right: per
    actuator, the certified lower bound of its minimum effort beside the least effort the
    certifier evaluated at its boxes' points and, given ``task_minimum``, the least at the
    task's samples (the report's tables), and the threshold.

    Parameters
    ----------
    folder : str or Path
        Where to write.
    certification : CertificationResult
        The certificate (from ``check --certify`` or the certified solve).
    spec : Spec
        The spec (name, epsilon, margin).
    stem, fmt : str
        File name without suffix, and ``"png"`` or ``"svg"``.
    task_minimum : ndarray, shape (3,), optional
        Per actuator, the least effort at the task's samples [N or N m].
    task_samples : int
        How many task samples that minimum is over.

    Returns
    -------
    Path
        The written file.
    """
    certificate = certification.certificate
    figure = new_figure(spec.name, "certificate")
    boxes_ax, bounds_ax = figure.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1.0]})
    _draw_certificate_boxes(boxes_ax, certificate)
    _draw_certified_bounds(bounds_ax, certificate, spec, task_minimum, task_samples)
    return canvas.save(figure, folder, stem, fmt)


def _draw_certificate_boxes(ax: Axes, certificate: Certificate) -> None:
    """The proven and undecided boxes' x and y ranges [mm], the counterexample and the
    singularity the certifier found, with the counts in the title and the legend."""
    for ranges, colour, label in (
        (certificate.proven_boxes, "tab:green", "proven"),
        (certificate.undecided, "tab:orange", "undecided"),
    ):
        if len(ranges) == 0:
            if label == "undecided":
                ax.plot([], [], color=colour, marker="s", linestyle="none", label="undecided (0)")
            continue
        _draw_boxes(ax, np.asarray(ranges, dtype=np.float64), colour, label)
    if certificate.counterexample is not None:
        x, y = certificate.counterexample.pose[:2] * 1e3
        ax.plot(
            x,
            y,
            marker="*",
            markersize=14,
            color="tab:red",
            linestyle="none",
            label=f"counterexample (actuator {certificate.counterexample.actuator})",
        )
    if certificate.singular is not None:
        x, y = certificate.singular[:2] * 1e3
        ax.plot(
            x,
            y,
            marker="x",
            markersize=12,
            color="black",
            linestyle="none",
            label="det J may vanish",
        )
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(
        f"{certificate.status}: {certificate.boxes} boxes evaluated; drawn (x and y ranges):\n"
        f"the {len(certificate.proven_boxes)} proven and {len(certificate.undecided)} "
        "undecided boxes at the end",
        fontsize=10,
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)


def _draw_boxes(ax: Axes, ranges: FloatArray, colour: str, label: str) -> None:
    """Boxes of pose ranges ``(n, 3, 2)`` as rectangles in x and y [mm] (at least 1 nm wide),
    in one collection; undecided boxes stronger, on top and each marked at its centre."""
    from matplotlib.collections import PolyCollection

    box = ranges[:, :2] * 1e3  # (n, x|y, lo|hi) [mm]
    (x0, x1), (y0, y1) = box[:, 0].T, box[:, 1].T
    x1, y1 = np.maximum(x1, x0 + 1e-6), np.maximum(y1, y0 + 1e-6)
    corners = np.stack(
        [np.stack([x0, y0], -1), np.stack([x1, y0], -1), np.stack([x1, y1], -1)]
        + [np.stack([x0, y1], -1)],
        axis=1,
    )  # one collection of all boxes: a patch per box takes seconds for 1e4 boxes
    undecided = label == "undecided"
    ax.add_collection(
        PolyCollection(
            list(corners),
            facecolors=colour,
            edgecolors=colour,
            alpha=0.8 if undecided else 0.35,
            linewidths=1.5 if undecided else 0.3,
            zorder=3 if undecided else 1,
            label=f"{label} ({len(ranges)})",
        )
    )
    if undecided:  # a path's boxes are thin: mark each by its centre too, on top
        ax.plot(
            0.5 * (x0 + x1),
            0.5 * (y0 + y1),
            marker="s",
            markersize=5,
            markerfacecolor="none",
            markeredgecolor="tab:orange",
            linestyle="none",
            zorder=4,
        )


def _draw_certified_bounds(
    ax: Axes,
    certificate: Certificate,
    spec: Spec,
    task_minimum: FloatArray | None,
    task_samples: int,
) -> None:
    """Per actuator, the certified lower bound of its minimum effort, the least the certifier
    evaluated, the least at the task's samples (given) and the threshold, in the effort unit."""
    unit = effort_unit_of(spec)
    threshold = -spec.actuators.epsilon + spec.limits.margin
    count = len(certificate.lower_bound)  # one per actuator
    actuators = np.arange(1, count + 1)
    lower = np.where(np.isfinite(certificate.lower_bound), certificate.lower_bound, np.nan)
    for i in range(count):
        ax.plot([actuators[i]] * 2, [lower[i], certificate.sampled_min[i]], color="0.5")
    ax.plot(
        actuators,
        lower,
        marker="^",
        markersize=9,
        linestyle="none",
        color="tab:green",
        label="certified lower bound",
    )
    ax.plot(
        actuators,
        certificate.sampled_min,
        marker="o",
        markersize=7,
        linestyle="none",
        color="0.3",
        label="least evaluated by the certifier (its boxes' points)",
    )
    if task_minimum is not None:
        ax.plot(
            actuators,
            task_minimum,
            marker="s",
            markersize=9,
            markerfacecolor="none",
            markeredgecolor="tab:blue",
            linestyle="none",
            label=f"least at the {task_samples} task samples (the report's tables)",
        )
    ax.axhline(
        threshold,
        color="tab:red",
        linestyle="--",
        linewidth=1.2,
        label=f"threshold {threshold:g} {unit}",
    )
    gaps = np.asarray(certificate.sampled_min, dtype=np.float64) - lower
    if np.any(np.isfinite(gaps)):
        title = f"bound within {float(np.nanmax(gaps)):.3g} {unit} of the certifier's points"
    else:  # the budget ran out before any actuator had both a bound and an evaluated point
        title = "no certified bound yet (the budget ran out first)"
    ax.set_title(title, fontsize=10)
    ax.set_xlim(0.5, 3.5)
    ax.set_xticks(actuators, [f"actuator {i}" for i in actuators])
    ax.set_ylabel(f"minimum effort over the task [{unit}]")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1, fontsize=8)


def preload_sweep_figure(
    folder: str | Path,
    sweep: RadiusSweep,
    *,
    stem: str = "preload-vs-radius",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path:
    """Required spring preloads against the radius of concentric circles (Table 3).

    One orientation: one curve per spring. An orientation range: one panel per spring, one
    curve per swept orientation (coloured by it).

    Parameters
    ----------
    folder : str or Path
        Where to write.
    sweep : RadiusSweep
        From :func:`preloadcli.analysis.sweep.radius_sweep`.
    stem, fmt : str
        File name without suffix, and ``"png"`` or ``"svg"``.

    Returns
    -------
    Path
        The written file.
    """
    figure = new_figure(
        f"Required preload against circle radius (Table 3), method {sweep.method}", sweep.name
    )
    cx, cy = (1e3 * c for c in sweep.center)
    about = f"circles about ({cx:g} mm, {cy:g} mm)"
    if sweep.orientations.size == 1:
        ax = _sweep_at_one_orientation(figure, sweep, about)
    else:
        ax = _sweep_by_orientation(figure, sweep, about)  # the failures go on its first panel
    if sweep.failures:
        ax.text(
            0.02,
            0.02,
            "no solution: " + "; ".join(f.split(":")[0] for f in sweep.failures),
            transform=ax.transAxes,
            fontsize=9,
            color="C3",
        )
    return canvas.save(figure, folder, stem, fmt)


def _sweep_at_one_orientation(figure: Figure, sweep: RadiusSweep, about: str) -> Axes:
    """One panel: each spring's preload [N m] against the radius [mm], in the actuators'
    styles, the legend below; the panel."""
    radii = sweep.radii * 1e3
    thetas = np.rad2deg(sweep.orientations)
    springs = sweep.preloads.shape[-1]  # one per spring
    ax = figure.subplots()
    for i, (style, color) in enumerate(ACTUATOR_STYLES[:springs]):
        ax.plot(
            radii,
            sweep.preloads[0, :, i],
            linestyle=style,
            color=color,
            marker="o",
            linewidth=1.8,
            label=f"spring {i + 1}",
        )
    ax.set_ylabel("preload at the circle's start [N m]")
    ax.set_xlabel("circle radius [mm]")
    ax.set_xticks(radii)
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.set_title(
        about
        + (f" at {thetas[0]:g} deg" if sweep.oriented else "")
        + ", each solved as a path, springs mounted at its start",
        fontsize=10,
        loc="left",
    )
    figure.legend(loc="outside lower center", ncols=3, fontsize=9)
    return ax


def _sweep_by_orientation(figure: Figure, sweep: RadiusSweep, about: str) -> Axes:
    """One panel per spring, one curve per swept orientation coloured by it [deg] (a colour
    bar), the preload [N m] against the radius [mm]; the first panel."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    radii = sweep.radii * 1e3
    thetas = np.rad2deg(sweep.orientations)
    springs = sweep.preloads.shape[-1]  # one per spring
    norm = Normalize(float(thetas.min()), float(thetas.max()))
    colours = ScalarMappable(norm=norm, cmap="viridis")
    panels = figure.subplots(1, springs, sharey=True, squeeze=False)[0]
    for i, ax in enumerate(panels):
        for k, theta in enumerate(thetas):
            ax.plot(
                radii,
                sweep.preloads[k, :, i],
                color=colours.cmap(norm(float(theta))),
                marker="o",
                markersize=4,
                linewidth=1.4,
            )
        ax.set_title(f"spring {i + 1}", fontsize=10, loc="left")
        ax.set_xlabel("circle radius [mm]")
        ax.set_xticks(radii)
        ax.grid(True, linewidth=0.4, alpha=0.5)
    panels[0].set_ylabel("preload at the circle's start [N m]")
    swept = (
        f"{thetas.size} orientations"
        if thetas.size == sweep.orientation_samples
        else f"{thetas.size} of the {sweep.orientation_samples} orientation samples"
    )
    figure.colorbar(
        colours,
        ax=list(panels),
        location="right",
        shrink=0.9,
        label=f"orientation [deg] ({swept}, one curve each)",
    )
    figure.supxlabel(
        f"{about}, one sweep per orientation, each circle "
        "solved as a path at that orientation, springs mounted at its start",
        fontsize=9,
    )
    return panels[0]
