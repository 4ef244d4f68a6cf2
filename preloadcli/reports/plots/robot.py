"""The robot at its home pose with its task (the workspace or path it covers)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from preloadcli.analysis.drawing import RobotDrawing, robot_drawing
from preloadcli.reports.plots import canvas
from preloadcli.reports.plots.canvas import (
    ACTUATOR_STYLES,
    GRID_POINTS_DRAWN,
    SPRING_MARKER,
    SPRING_PLACES,
    FloatArray,
    boundary_poses,
    new_figure,
)
from preloadcli.spec import Spec
from preloadcli.vocabulary import PlotFormat, TaskKind

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def _draw_robot(ax: Axes, spec: Spec, pose: FloatArray, *, labels: bool) -> None:
    """Base, actuated joints, legs, springs and platform at ``pose``, in mm (any architecture)."""
    drawing = robot_drawing(spec, pose)
    _draw_frame(ax, drawing)
    _draw_legs(ax, drawing, labels=labels)
    _draw_springs(ax, drawing)


def _draw_frame(ax: Axes, drawing: RobotDrawing) -> None:
    """The actuators' rails (where they have them), the base outline and the platform, in mm."""
    from matplotlib.patches import Polygon as PolygonPatch

    if drawing.rails is not None:
        for i, rail in enumerate(drawing.rails * 1e3):
            ax.plot(
                rail[:, 0],
                rail[:, 1],
                color="0.55",
                linewidth=3.0,
                label="rails" if i == 0 else None,
            )
    ax.add_patch(
        PolygonPatch(
            drawing.base_outline * 1e3,
            closed=True,
            fill=False,
            edgecolor="0.7",
            linewidth=1.5 if drawing.rails is not None else 3.0,
            label="base",
        )
    )
    ax.add_patch(
        PolygonPatch(
            drawing.platform * 1e3,
            closed=True,
            facecolor="0.8",
            alpha=0.6,
            edgecolor="0.2",
            linewidth=1.5,
            label="platform",
        )
    )


def _draw_legs(ax: Axes, drawing: RobotDrawing, *, labels: bool) -> None:
    """Each leg's links and elbows, its actuated joint in the actuator's colour and its
    platform joint, in mm; with ``labels`` each actuator's number beside it, outward."""
    actuators = drawing.actuators * 1e3
    joints = drawing.platform * 1e3
    centre = drawing.base_outline.mean(axis=0) * 1e3
    for i in range(len(drawing.legs)):
        _, color = ACTUATOR_STYLES[i]
        leg = drawing.legs[i] * 1e3
        ax.plot(leg[:, 0], leg[:, 1], color="0.2", linewidth=2.0, label="legs" if i == 0 else None)
        for elbow in leg[1:-1]:
            ax.plot(elbow[0], elbow[1], marker="o", markersize=4, color="0.2")
        ax.plot(
            actuators[i, 0],
            actuators[i, 1],
            marker="s",
            markersize=10,
            color=color,
            linestyle="none",
            label=f"actuator {i + 1} ({drawing.actuator_name})",
        )
        ax.plot(joints[i, 0], joints[i, 1], marker="o", markersize=5, color="0.2")
        if labels:
            outward = actuators[i] - centre
            outward = outward / max(float(np.linalg.norm(outward)), 1e-12)
            offset = outward * 0.06 * drawing.size * 1e3
            ax.update_datalim((actuators[i] + 1.6 * offset)[None, :])
            ax.annotate(
                str(i + 1),
                xy=tuple(actuators[i]),
                xytext=tuple(actuators[i] + offset),
                ha="center",
                va="center",
                fontsize=11,
                fontweight="bold",
                color=color,
            )


def _draw_springs(ax: Axes, drawing: RobotDrawing) -> None:
    """A coil marker at each spring's joint (``springs.location``) in its actuator's colour."""
    springs = drawing.springs * 1e3
    where = SPRING_PLACES[drawing.spring_location]
    for i in range(len(springs)):
        _, color = ACTUATOR_STYLES[i]
        ax.plot(
            springs[i, 0],
            springs[i, 1],
            marker=SPRING_MARKER,
            markersize=16,
            markeredgewidth=1.2,
            color=color,
            markeredgecolor=color,
            linestyle="none",
            label=f"springs ({where})" if i == 0 else None,
        )


def _draw_task(
    ax: Axes, spec: Spec, poses: FloatArray, kind: str, home: FloatArray, *, grid: bool
) -> None:
    """The path (with its start and direction) or the workspace outline (and grid), in mm."""
    if kind == TaskKind.workspace:
        for index, boundary in enumerate(boundary_poses(spec)[:1]):
            closed = np.vstack([boundary[:, :2], boundary[:1, :2]]) * 1e3
            ax.plot(
                closed[:, 0],
                closed[:, 1],
                color="C3",
                linewidth=1.8,
                label="workspace boundary" if index == 0 else None,
            )
        xy = np.unique(poses[:, :2], axis=0) * 1e3
        if not grid:
            pass
        elif xy.shape[0] <= GRID_POINTS_DRAWN:
            ax.plot(
                xy[:, 0],
                xy[:, 1],
                linestyle="none",
                marker=".",
                markersize=1.5,
                color="C3",
                alpha=0.4,
                label=f"grid ({xy.shape[0]} positions)",
            )
        else:
            low, high = xy.min(axis=0), xy.max(axis=0)
            corners = np.array(
                [low, [high[0], low[1]], high, [low[0], high[1]], low], dtype=np.float64
            )
            ax.plot(
                corners[:, 0],
                corners[:, 1],
                color="C3",
                linestyle=":",
                linewidth=1.2,
                label=f"grid extent ({xy.shape[0]} positions)",
            )
    else:
        xy = poses[:, :2] * 1e3
        ax.plot(xy[:, 0], xy[:, 1], color="C3", linewidth=1.8, label="task path")
        ax.plot(
            xy[0, 0],
            xy[0, 1],
            marker="o",
            color="C3",
            markersize=6,
            linestyle="none",
            label="path start (arrow: direction)",
        )
        if xy.shape[0] > 2:
            k = max(1, xy.shape[0] // 4)
            ax.annotate(
                "",
                xy=tuple(xy[k]),
                xytext=tuple(xy[k - 1]),
                arrowprops={"arrowstyle": "-|>", "color": "C3", "linewidth": 1.5},
            )
    ax.plot(
        home[0] * 1e3,
        home[1] * 1e3,
        marker="x",
        markersize=9,
        markeredgewidth=2,
        color="k",
        linestyle="none",
        label="home pose (springs mounted)",
    )


def robot_figure(
    folder: str | Path,
    spec: Spec,
    home_pose: FloatArray,
    poses: FloatArray,
    kind: str,
    *,
    stem: str = "robot",
    fmt: PlotFormat | str = PlotFormat.png,
    assembly_angles: FloatArray | None = None,
    preloads: FloatArray | None = None,
) -> Path:
    """The robot at its home (mounting) pose with the task, whole and zoomed on the task.

    The springs are marked at their joints (``springs.location``); given the design, the legend
    gives each spring's assembly angle and preload.

    Parameters
    ----------
    folder : str or Path
        Where to write (created if missing).
    spec : Spec
        The robot and the task.
    home_pose : ndarray, shape (3,)
        Where the springs are mounted [m, m, rad].
    poses : ndarray, shape (N, 3)
        The task's poses: a path in order, or a workspace's grid.
    kind : TaskKind
        What ``poses`` are.
    stem, fmt : str
        File name without suffix, and ``"png"`` or ``"svg"``.
    assembly_angles, preloads : ndarray, shape (3,), optional
        The design: each spring's assembly angle [rad] and preload [N m] at the home pose.

    Returns
    -------
    Path
        The written file.
    """
    home = np.asarray(home_pose, dtype=np.float64)
    design = None
    if assembly_angles is not None and preloads is not None:
        design = (np.asarray(assembly_angles), np.asarray(preloads))
    figure = new_figure("The robot at the home (mounting) pose", spec.name)
    whole, zoom = figure.subplots(1, 2, width_ratios=[1.25, 1.0])
    _draw_robot(whole, spec, home, labels=True)
    _draw_task(whole, spec, poses, kind, home, grid=False)
    _title_whole(whole, spec, design)
    _draw_robot(zoom, spec, home, labels=False)
    _draw_task(zoom, spec, poses, kind, home, grid=True)
    angle = "".join(f", {np.rad2deg(theta):.1f} deg" for theta in home[2:])
    zoom.set_title(
        f"around the task\nhome pose ({home[0] * 1e3:.2f} mm, {home[1] * 1e3:.2f} mm{angle})",
        fontsize=10,
    )
    _zoom_on_task(zoom, spec, home, poses)
    whole.set_aspect("equal", adjustable="datalim")
    zoom.set_aspect("equal", adjustable="box")
    for ax in (whole, zoom):
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.grid(True, linewidth=0.4, alpha=0.5)
    whole.autoscale_view()
    handles, labels = zoom.get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncols=5, fontsize=9)
    return canvas.save(figure, folder, stem, fmt)


def _title_whole(ax: Axes, spec: Spec, design: tuple[FloatArray, FloatArray] | None) -> None:
    """The whole robot's panel title; given the design (assembly angles [rad], preloads
    [N m]), each spring's assembly angle [deg] and preload."""
    if design is None:
        ax.set_title("whole robot")
        return
    angles = ", ".join(f"{np.rad2deg(v):.2f}" for v in design[0])
    torques = ", ".join(f"{v:.4g}" for v in design[1])
    numbers = ", ".join(str(k + 1) for k in range(len(design[1])))
    ax.set_title(
        f"whole robot; springs {numbers} {SPRING_PLACES[spec.springs.location]}:\n"
        f"assembly angles {angles} deg, preloads {torques} N m",
        fontsize=10,
    )


def _zoom_on_task(ax: Axes, spec: Spec, home: FloatArray, poses: FloatArray) -> None:
    """Square limits [mm] around the task and the home pose, 1.4 times their extent (at least
    the platform's size) wide."""
    task_xy = np.vstack([poses[:, :2], home[None, :2]]) * 1e3
    low, high = task_xy.min(axis=0), task_xy.max(axis=0)
    platform = robot_drawing(spec, home).platform
    platform_size = float(np.max(np.linalg.norm(platform - platform.mean(axis=0), axis=-1)))
    span = max(float(np.max(high - low)), platform_size * 1e3)
    middle = 0.5 * (low + high)
    half = 0.5 * span * 1.4
    ax.set_xlim(middle[0] - half, middle[0] + half)
    ax.set_ylim(middle[1] - half, middle[1] + half)
