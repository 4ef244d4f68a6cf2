"""The statics (force ellipses and conditioning, Figs. 5-6) and the stiffness (Figs. 10-11)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from preloadcli.reports.plots import canvas
from preloadcli.reports.plots.canvas import (
    FloatArray,
    architecture_of,
    closed_path,
    ellipse_indices,
    ellipse_points,
    ellipse_spacing,
    new_figure,
    task_axis,
)
from preloadcli.vocabulary import PlotFormat

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from preloadcli.analysis.studies import MapStatics, StaticsResult, StiffnessResult


def force_ellipses_figure(
    folder: str | Path,
    result: StaticsResult,
    *,
    stem: str = "force-ellipses",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path:
    """Force ellipses of ``J^T`` and ``J^T J_psi_q^T`` along the task (Fig. 5).

    Left: the projected force ellipses (Eqs. 16-18, see :mod:`preloadcli.core.ellipses`) of
    ``ELLIPSES_ALONG_PATH`` poses spread along the task, drawn about a common centre in their
    own SI units (force per unit actuator force, and per unit spring torque) and coloured by
    the position along the task. Right: their semi-axes and the angles of their major axes along
    the task (the axes do not coincide: Fig. 5(c)); an angle is left out where the ellipse is a
    circle (semi-axes within 0.1 %) and its axes are undefined.

    Returns
    -------
    Path
        The written file.
    """
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    spec = result.spec
    poses = result.poses
    along, label = task_axis(poses, spec, result.task_kind)
    figure = new_figure("Force ellipses along the task (Fig. 5)", result.name)
    mosaic = figure.subplot_mosaic(
        [["actuators", "springs", "sizes"], ["actuators", "springs", "angles"]],
        width_ratios=[1.0, 1.0, 1.25],
    )
    indices = ellipse_indices(poses.shape[0], closed_path(spec))
    norm = Normalize(float(along.min()), float(along.max()))
    colours = ScalarMappable(norm=norm, cmap="viridis")
    families = (
        _EllipseFamily("J^T", result.actuators, "C0", architecture_of(spec).per_effort),
        _EllipseFamily("J^T J_psi_q^T", result.springs, "C3", "N/(N m)"),
    )
    for family, key in zip(families, ("actuators", "springs"), strict=True):
        ax = mosaic[key]
        for index in indices:
            x, y = ellipse_points(
                np.zeros(2),
                family.statics.ellipses.planar_semi_axes[index],
                float(family.statics.ellipses.planar_angles[index, 0]),
                1.0,
            )
            ax.plot(x, y, color=colours.cmap(norm(float(along[index]))), linewidth=1.2)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"f_x [{family.unit}]")
        ax.set_ylabel(f"f_y [{family.unit}]")
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.set_title(f"{family.name}", fontsize=10)
    figure.colorbar(
        colours,
        ax=[mosaic["actuators"], mosaic["springs"]],
        location="bottom",
        shrink=0.8,
        label=label,
    )
    _draw_semi_axes_and_angles(mosaic["sizes"], mosaic["angles"], families, along, label)
    return canvas.save(figure, folder, stem, fmt)


@dataclass(frozen=True)
class _EllipseFamily:
    """The force ellipses of one map along the task: its name, statics, line colour and the
    unit of its ellipses (force per unit effort)."""

    name: str
    statics: MapStatics
    color: str
    unit: str


def _draw_semi_axes_and_angles(
    sizes: Axes,
    angles: Axes,
    families: tuple[_EllipseFamily, ...],
    along: FloatArray,
    label: str,
) -> None:
    """Each family's major and minor semi-axes along the task (log scale, SI) and the angle of
    its major axis [deg], left out where the ellipse is a circle (semi-axes within 0.1 %)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    for family in families:
        name, color, unit = family.name, family.color, family.unit
        semi = family.statics.ellipses.planar_semi_axes
        sizes.plot(along, semi[:, 0], color=color, linewidth=1.6, label=f"{name} major [{unit}]")
        sizes.plot(
            along,
            semi[:, 1],
            color=color,
            linestyle="--",
            linewidth=1.6,
            label=f"{name} minor [{unit}]",
        )
        angle = np.rad2deg(family.statics.ellipses.planar_angles[:, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            round_ = (semi[:, 0] - semi[:, 1]) <= 1e-3 * semi[:, 0]
        angles.plot(
            along,
            np.where(round_, np.nan, angle),
            color=color,
            linewidth=1.6,
            label=f"{name} major axis",
        )
    sizes.set_yscale("log")
    sizes.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    sizes.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    sizes.yaxis.set_minor_formatter(NullFormatter())
    sizes.set_ylabel("semi-axis (SI)")
    sizes.set_title("semi-axes", fontsize=10)
    sizes.legend(fontsize=7, loc="center right")
    angles.set_ylabel("major axis angle [deg]")
    angles.set_xlabel(label)
    angles.set_ylim(-95, 95)
    angles.set_yticks([-90, -45, 0, 45, 90])
    angles.legend(fontsize=8, loc="best")
    for panel in (sizes, angles):
        panel.grid(True, linewidth=0.4, alpha=0.5)
        panel.set_xlim(float(along[0]), float(along[-1]))


def conditioning_figure(
    folder: str | Path,
    result: StaticsResult,
    *,
    stem: str = "conditioning",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path:
    """Manipulability ratio and inverse condition numbers along the task (Fig. 6).

    Returns
    -------
    Path
        The written file.
    """
    along, label = task_axis(result.poses, result.spec, result.task_kind)
    figure = new_figure(
        "Manipulability ratio and inverse condition numbers along the task (Fig. 6)",
        result.name,
    )
    ratio_ax, condition_ax = figure.subplots(2, 1, sharex=True)
    ratio_ax.plot(along, result.manipulability_ratio, color="C3", linewidth=1.8)
    ratio_ax.set_ylabel(f"ratio [{architecture_of(result.spec).manipulability_unit}]")
    ratio_ax.set_title(
        "(a) manipulability of J^T J_psi_q^T over that of J^T (= |det J_psi_q|)",
        fontsize=10,
        loc="left",
    )
    condition_ax.plot(
        along, result.actuators.inverse_condition_number, color="C0", linewidth=1.8, label="J^T"
    )
    condition_ax.plot(
        along,
        result.springs.inverse_condition_number,
        color="C3",
        linestyle="--",
        linewidth=1.8,
        label="J^T J_psi_q^T",
    )
    condition_ax.set_ylabel("1 / condition number [-]")
    condition_ax.set_xlabel(label)
    condition_ax.set_title("(b) inverse condition numbers (SI)", fontsize=10, loc="left")
    condition_ax.set_ylim(bottom=0.0)
    condition_ax.legend(fontsize=9, loc="best")
    for ax in (ratio_ax, condition_ax):
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.set_xlim(float(along[0]), float(along[-1]))
    return canvas.save(figure, folder, stem, fmt)


def _translational_ellipses(stiffness: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Semi-axes ``(N, 2)`` [N/m] and major-axis angles ``(N,)`` [rad] of ``{K_xy d : |d| = 1}``.

    ``K_xy`` is the translational 2 x 2 block of each stiffness matrix (the force per unit
    displacement with the platform's orientation held).
    """
    block = stiffness[:, :2, :2]
    u, sigma, _ = np.linalg.svd(block)
    return sigma, np.arctan2(u[:, 1, 0], u[:, 0, 0])


def stiffness_ellipses_figure(
    folder: str | Path,
    result: StiffnessResult,
    *,
    stem: str = "stiffness-ellipses",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path:
    """Translational stiffness ellipses with and without flexures along the task (Fig. 10).

    The ellipse at a pose is ``{K_xy d : |d| = 1}`` of the translational block of ``K_flex``
    (Eq. 37) and of ``J^T K_P J``, both drawn at one scale (in the legend); the right panel
    gives their semi-axes along the task.

    Returns
    -------
    Path
        The written file.
    """
    spec = result.spec
    poses = result.poses
    along, label = task_axis(poses, spec, result.task_kind)
    with_semi, with_angle = _translational_ellipses(result.k_flex)
    without_semi, without_angle = _translational_ellipses(result.k_without)
    ratio = float(np.mean(result.actuator_stiffness) / np.mean(result.spring_stiffness))
    figure = new_figure(
        f"Translational stiffness with and without flexures (Fig. 10), K_P / K_S = {ratio:g} (SI)",
        result.name,
    )
    ax, sizes = figure.subplots(1, 2)
    indices = ellipse_indices(poses.shape[0], closed_path(spec))
    centres = poses[indices, :2] * 1e3
    spacing = ellipse_spacing(centres)
    largest = float(np.nanmax(np.concatenate([with_semi[:, 0], without_semi[:, 0]])))
    scale = 0.45 * spacing / largest if largest > 0 else 1.0
    ax.plot(poses[:, 0] * 1e3, poses[:, 1] * 1e3, color="0.6", linewidth=1.0, label="task path")
    families = (
        ("with flexures (K_flex)", with_semi, with_angle, "C3", "-"),
        ("without (J^T K_P J)", without_semi, without_angle, "C0", "--"),
    )
    for name, semi, angle, color, style in families:
        for n, index in enumerate(indices):
            x, y = ellipse_points(centres[n], semi[index], float(angle[index]), scale)
            ax.plot(
                x, y, color=color, linestyle=style, linewidth=1.2, label=name if n == 0 else None
            )
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.grid(True, linewidth=0.4, alpha=0.5)
    ax.set_title(f"ellipses at task poses, 1 mm = {1 / scale:.4g} N/m", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=9)
    for name, semi, _, color, style in families:
        sizes.plot(
            along, semi[:, 0], color=color, linestyle=style, linewidth=1.8, label=f"{name}, major"
        )
        sizes.plot(
            along, semi[:, 1], color=color, linestyle=style, linewidth=1.0, label=f"{name}, minor"
        )
    sizes.set_xlabel(label)
    sizes.set_ylabel("semi-axis [N/m]")
    sizes.set_ylim(bottom=0.0)
    sizes.set_xlim(float(along[0]), float(along[-1]))
    sizes.grid(True, linewidth=0.4, alpha=0.5)
    sizes.set_title("semi-axes along the task", fontsize=10)
    sizes.legend(fontsize=8, loc="lower right")
    return canvas.save(figure, folder, stem, fmt)


def stiffness_indices_figure(
    folder: str | Path,
    result: StiffnessResult,
    *,
    stem: str = "stiffness-indices",
    fmt: PlotFormat | str = PlotFormat.png,
) -> Path:
    """SPI 1-4 of Table 1 along the task (Fig. 11), one panel each.

    Returns
    -------
    Path
        The written file.
    """
    along, label = task_axis(result.poses, result.spec, result.task_kind)
    figure = new_figure("Stiffness performance indices along the task (Fig. 11)", result.name)
    axes = figure.subplots(2, 2, sharex=True).ravel()
    names = (
        "SPI 1: Frobenius norm",
        "SPI 2: stiffness manipulability",
        "SPI 3: ellipsoid volume (= SPI 2)",
        "SPI 4: isotropy",
    )
    assert result.indices is not None  # drawn only where the robot has SPIs (an orientation)
    values = result.indices.as_array()
    for k, (ax, name) in enumerate(zip(axes, names, strict=True)):
        ax.plot(along, values[:, k], color=f"C{k}", linewidth=1.8)
        ax.set_title(name, fontsize=10, loc="left")
        ax.set_ylabel(f"SPI {k + 1} [-]")
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.set_xlim(float(along[0]), float(along[-1]))
        ax.ticklabel_format(axis="y", useOffset=False)
    for ax in axes[2:]:
        ax.set_xlabel(label)
    return canvas.save(figure, folder, stem, fmt)
