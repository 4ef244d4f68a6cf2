"""Figures of a design (the paper's Figs. 5-11) as PNG or SVG files, with matplotlib.

matplotlib is the optional ``plot`` extra (``pip install 'preloadcli[plot]'``); it is imported
inside the functions, on the non-interactive Agg backend, so importing this module costs nothing
and needs no display. Every figure function takes a result object, draws one figure, writes it
into a folder atomically (a temporary file in that folder, then a rename) and returns the path::

    from preloadcli.analysis import solve
    from preloadcli.reports.plots import solve_figures
    from preloadcli.spec import load_spec

    paths = solve_figures(solve(load_spec("specs/wei-simaan-2010-path.yaml")), "out")

Every figure is ``FIGURE_SIZE`` at ``DPI`` (1000 x 600 pixels as PNG), titled with what it
shows and the spec's name; lengths are drawn in mm, angles in deg, forces in N and torques in
N m. Actuators 1, 2 and 3 are drawn solid, dotted and dashed, as in the paper's Figs. 7-9.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from preloadcli.analysis import CheckResult, Evaluation, SolveResult
from preloadcli.analysis.certification import CertificationResult
from preloadcli.analysis.drawing import robot_drawing
from preloadcli.errors import SpecError
from preloadcli.reports.output import atomic_path
from preloadcli.spec import OrientationRange, Spec
from preloadcli.vocabulary import PlotFormat

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from preloadcli.analysis.studies import StaticsResult, StiffnessResult
    from preloadcli.analysis.sweep import RadiusSweep
    from preloadcli.reports.models import SweepReport, SweepRow, SynthesisReport

#: Size of every figure [in] and its resolution [dots per inch]: PNGs are 1000 x 600 pixels.
FIGURE_SIZE = (10.0, 6.0)
DPI = 100
FloatArray = npt.NDArray[np.float64]
#: How to install the plotting dependency; said by every error about it.
INSTALL_HINT = "pip install 'preloadcli[plot]'"

#: Line styles and colours of actuators (and springs) 1, 2, 3: solid, dotted, dashed as the paper.
ACTUATOR_STYLES: tuple[tuple[Literal["-", ":", "--"], str], ...] = (
    ("-", "C0"),
    (":", "C1"),
    ("--", "C2"),
)
#: Ellipses drawn along a path (Figs. 5 and 10).
ELLIPSES_ALONG_PATH = 12
#: Where the springs of each ``springs.location`` are, in a legend.
SPRING_PLACES = {
    "platform": "at the platform joints",
    "elbow": "at the elbows",
    "base": "at the base pivots",
}
#: The marker of a spring (a coil: a spiral drawn by mathtext).
SPRING_MARKER = r"$\circlearrowleft$"
#: Largest grid drawn point by point in the robot figure; a finer grid is shown by its extent.
GRID_POINTS_DRAWN = 2500


def require_matplotlib() -> None:
    """Raise SpecError with the install hint unless matplotlib can be imported.

    Raises
    ------
    SpecError
        matplotlib is not installed (the ``plot`` extra).
    """
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise SpecError(
            f"--plot: needs matplotlib, which is not installed; install it with {INSTALL_HINT}"
        ) from None


def plot_folder(folder: str | Path) -> Path:
    """The folder figures go to, created (with its parents) if missing.

    Raises
    ------
    SpecError
        It exists and is not a folder, or it cannot be created.
    """
    path = Path(folder)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise SpecError(f"--plot {folder}: exists and is not a folder") from None
    except OSError as error:
        raise SpecError(f"--plot {folder}: cannot create it ({error.strerror})") from None
    return path


# --- drawing helpers ---------------------------------------------------------------------------


def _new_figure(subject: str, name: str) -> Figure:
    """A figure of the fixed size with a two-line title: what it shows, then the spec's name."""
    require_matplotlib()
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figure = Figure(figsize=FIGURE_SIZE, dpi=DPI, layout="constrained")
    figure.suptitle(f"{subject}\n{name or 'unnamed spec'}", fontsize=12)
    return figure


def _save(figure: Figure, folder: str | Path, stem: str, fmt: str) -> Path:
    """Write ``figure`` to ``folder/stem.fmt`` whole or not at all."""
    chosen = PlotFormat.parse(fmt, "fmt")
    target = plot_folder(folder) / f"{stem}.{chosen}"
    metadata: dict[str, Any] = {"Date": None} if chosen is PlotFormat.svg else {}
    import matplotlib

    try:
        with (
            atomic_path(target, "--plot") as temporary,
            matplotlib.rc_context({"svg.hashsalt": "preloadcli"}),
        ):
            figure.savefig(temporary, format=chosen.value, dpi=DPI, metadata=metadata)
    except OSError as error:
        raise SpecError(f"--plot {folder}: cannot write {target.name} ({error.strerror})") from None
    return target


def _along(poses: FloatArray, center: Sequence[float] | None) -> tuple[FloatArray, str]:
    """A parameter along a sequence of poses and its axis label.

    Around a circle (``center`` given): the angle swept from the first pose [deg]; otherwise the
    distance travelled [mm] (the pose number if the positions do not move).
    """
    if center is not None:
        angle = np.unwrap(np.arctan2(poses[:, 1] - center[1], poses[:, 0] - center[0]))
        swept = np.rad2deg(np.abs(angle - angle[0]))
        return swept, "angle along the circle [deg]"
    steps = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=-1) * 1e3
    if steps.size == 0 or not np.any(steps > 0):
        return np.arange(poses.shape[0], dtype=np.float64) + 1, "task pose"
    return np.concatenate([[0.0], np.cumsum(steps)]), "distance along the path [mm]"


def _task_axis(poses: FloatArray, spec: Spec, kind: str) -> tuple[FloatArray, str]:
    """The parameter along a study's task: :func:`_along` a path, the pose number on a grid."""
    if kind == "workspace":
        return np.arange(poses.shape[0], dtype=np.float64) + 1, "grid pose"
    return _along(poses, _path_center(spec))


def _vector_text(values: npt.ArrayLike) -> str:
    fx, fy, mz = (float(v) for v in np.asarray(values, dtype=np.float64))
    return f"[{fx:g} N, {fy:g} N, {mz:g} N m]"


def wrench_set_text(spec: Spec) -> str:
    """The admissible wrench set in words, in N and N m (``||w|| <= 1.732``)."""
    wrench = spec.wrench
    kind = wrench.kind
    if kind == "norm_bound":
        text = f"||w|| <= {wrench.bound:.4g} (N, N m mixed)"
    elif kind == "force_bound":
        text = f"|f| <= {wrench.force_bound:g} N, |m| <= {wrench.moment_bound:g} N m"
    elif kind == "box":
        assert wrench.box is not None
        text = "box of half-widths " + _vector_text(wrench.box)
    else:
        assert wrench.ellipsoid is not None
        text = "ellipsoid of semi-axes " + _vector_text(wrench.ellipsoid)
    if any(float(v) != 0.0 for v in wrench.offset):
        text += " about " + _vector_text(wrench.offset)
    return text


def _path_center(spec: Spec) -> tuple[float, float] | None:
    """The centre of a circular path (or of a disk workspace's boundary), else None."""
    task = spec.task
    if task.path is not None and task.path.circle is not None:
        return task.path.circle.center
    if task.workspace is not None and task.workspace.disk is not None:
        return task.workspace.disk.center
    return None


def _closed_path(spec: Spec) -> bool:
    path = spec.task.path
    if path is None:
        return True
    return path.circle is not None or (path.polyline is not None and path.polyline.closed)


def _boundary_poses(spec: Spec) -> list[FloatArray]:
    """A workspace's boundary, one closed path per orientation sample (as the analysis uses)."""
    from preloadcli import tasks

    workspace = spec.task.workspace
    assert workspace is not None
    return [
        tasks.workspace_boundary(workspace.region, workspace.boundary_samples, float(theta)).poses
        for theta in tasks.workspace_orientations(workspace)
    ]


def _grid_size(spec: Spec, evaluation: Evaluation) -> int:
    """How many of a workspace evaluation's poses are grid poses (the boundary follows them)."""
    return int(evaluation.poses.shape[0]) - sum(len(b) for b in _boundary_poses(spec))


def _ellipse(
    center: FloatArray, semi_axes: FloatArray, angle: float, scale: float
) -> tuple[FloatArray, FloatArray]:
    """Outline of an ellipse with the given semi-axes and major-axis angle [rad], scaled."""
    t = np.linspace(0.0, 2 * np.pi, 73)
    a, b = semi_axes[0] * scale, semi_axes[1] * scale
    c, s = np.cos(angle), np.sin(angle)
    x = a * np.cos(t) * c - b * np.sin(t) * s
    y = a * np.cos(t) * s + b * np.sin(t) * c
    return center[0] + x, center[1] + y


def _ellipse_indices(count: int, closed: bool) -> np.ndarray:
    """Poses at which to draw ellipses: ``ELLIPSES_ALONG_PATH`` spread evenly along the task."""
    drawn = min(ELLIPSES_ALONG_PATH, count)
    if closed:
        return np.unique(np.floor(np.arange(drawn) * count / drawn).astype(int))
    return np.unique(np.round(np.linspace(0, count - 1, drawn)).astype(int))


def _ellipse_spacing(positions_mm: FloatArray) -> float:
    """Typical distance between neighbouring drawn ellipse centres [mm] (1 mm if they coincide)."""
    if positions_mm.shape[0] < 2:
        return 1.0
    gaps = np.linalg.norm(np.diff(positions_mm, axis=0), axis=-1)
    gap = float(np.median(gaps))
    return gap if gap > 0 else 1.0


def _actuator_legend_handles(label: str = "actuator") -> list[Any]:
    from matplotlib.lines import Line2D

    return [
        Line2D([], [], linestyle=style, color=color, linewidth=1.8, label=f"{label} {i + 1}")
        for i, (style, color) in enumerate(ACTUATOR_STYLES)
    ]


# --- the robot ---------------------------------------------------------------------------------


def _draw_robot(ax: Axes, spec: Spec, pose: FloatArray, *, labels: bool) -> None:
    """Base, actuated joints, legs, springs and platform at ``pose``, in mm (any architecture)."""
    from matplotlib.patches import Polygon as PolygonPatch

    drawing = robot_drawing(spec, pose)
    actuators = drawing.actuators * 1e3
    joints = drawing.platform * 1e3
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
            joints,
            closed=True,
            facecolor="0.8",
            alpha=0.6,
            edgecolor="0.2",
            linewidth=1.5,
            label="platform",
        )
    )
    centre = drawing.base_outline.mean(axis=0) * 1e3
    for i in range(3):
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
    springs = drawing.springs * 1e3
    where = SPRING_PLACES[drawing.spring_location]
    for i in range(3):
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
    if kind == "workspace":
        for index, boundary in enumerate(_boundary_poses(spec)[:1]):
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
    kind : {"path", "workspace"}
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
    figure = _new_figure("The robot at the home (mounting) pose", spec.name)
    whole, zoom = figure.subplots(1, 2, width_ratios=[1.25, 1.0])
    _draw_robot(whole, spec, home, labels=True)
    _draw_task(whole, spec, poses, kind, home, grid=False)
    if design is None:
        whole.set_title("whole robot")
    else:
        angles = ", ".join(f"{np.rad2deg(v):.2f}" for v in design[0])
        torques = ", ".join(f"{v:.4g}" for v in design[1])
        whole.set_title(
            f"whole robot; springs 1, 2, 3 {SPRING_PLACES[spec.springs.location]}:\n"
            f"assembly angles {angles} deg, preloads {torques} N m",
            fontsize=10,
        )
    _draw_robot(zoom, spec, home, labels=False)
    _draw_task(zoom, spec, poses, kind, home, grid=True)
    theta = np.rad2deg(home[2])
    zoom.set_title(
        f"around the task\nhome pose ({home[0] * 1e3:.2f} mm, {home[1] * 1e3:.2f} mm, "
        f"{theta:.1f} deg)",
        fontsize=10,
    )
    task_xy = np.vstack([poses[:, :2], home[None, :2]]) * 1e3
    low, high = task_xy.min(axis=0), task_xy.max(axis=0)
    platform = robot_drawing(spec, home).platform
    platform_size = float(np.max(np.linalg.norm(platform - platform.mean(axis=0), axis=-1)))
    span = max(float(np.max(high - low)), platform_size * 1e3)
    middle = 0.5 * (low + high)
    half = 0.5 * span * 1.4
    zoom.set_xlim(middle[0] - half, middle[0] + half)
    zoom.set_ylim(middle[1] - half, middle[1] + half)
    whole.set_aspect("equal", adjustable="datalim")
    zoom.set_aspect("equal", adjustable="box")
    for ax in (whole, zoom):
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.grid(True, linewidth=0.4, alpha=0.5)
    whole.autoscale_view()
    handles, labels = zoom.get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncols=5, fontsize=9)
    return _save(figure, folder, stem, fmt)


# --- actuator forces along the task (Figs. 7-9) ------------------------------------------------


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
    center = _path_center(spec)
    along, label = _along(poses, center)
    if on_boundary:
        label = label.replace("along the path", "along the boundary")
    series = [
        (
            f"worst admissible wrench at each pose: {wrench_set_text(spec)}",
            evaluation.forces[start:],
        )
    ]
    cases = evaluation.cases[:8]
    for k, case in enumerate(cases):
        series.append((f"case {k + 1}: {_vector_text(case.wrench)}", case.forces[start:]))
    where = "the workspace boundary" if on_boundary else "the path"
    unit = _effort_unit(spec)
    noun = "torque" if unit == "N m" else "force"
    nominal = ""
    if spec.tolerances.model_dump(exclude_defaults=True):
        nominal = " (the nominal robot: the tolerances are not drawn)"
    figure = _new_figure(f"Actuator {noun}s along {where}{nominal}", spec.name)
    threshold = -epsilon + spec.limits.margin
    loops = _boundary_poses(spec) if on_boundary else []
    if len(loops) > 1:
        axes = _forces_by_orientation(figure, spec, loops, series, center, epsilon, threshold)
    else:
        axes = _forces_along(figure, along, label, series, epsilon, threshold)
    for ax in axes:
        ax.set_ylabel(f"{noun} [{unit}]")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = _actuator_legend_handles() + [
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
    if len(loops) > 1:
        handles = handles[3:]  # the colours are orientations there, not actuators
        handles.append(Line2D([], [], linestyle="none", label=series[0][0]))
    columns = 2 if len(loops) > 1 else 3
    figure.legend(handles=handles, loc="outside lower center", ncols=columns, fontsize=9)
    return _save(figure, folder, stem, fmt)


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
        for i, (style, color) in enumerate(ACTUATOR_STYLES):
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
        for i in range(3):
            ax = grid[row, i]
            for k, loop in enumerate(loops):
                along, label = _along(loop, center)
                values = forces[edges[k] : edges[k + 1], i]
                ax.plot(along, values, color=colours.cmap(norm(thetas[k])), linewidth=1.1)
            low = int(np.argmin(forces[:, i]))
            loop_index = int(np.searchsorted(edges, low, side="right") - 1)
            along, label = _along(loops[loop_index], center)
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
    along, label = _along(poses, _path_center(spec))
    where = "the workspace boundary" if spec.task.workspace is not None else "the path"
    figure = _new_figure(f"Spring torques and stresses along {where}", spec.name)
    top, bottom = figure.subplots(2, 1, sharex=True)
    for i, (style, color) in enumerate(ACTUATOR_STYLES):
        top.plot(along, profile.torques[:, i], linestyle=style, color=color, linewidth=1.6)
        bottom.plot(
            along, profile.stresses[:, i] / 1e6, linestyle=style, color=color, linewidth=1.6
        )
    # the torque at the allowable stress, on its side; one line per spring where parts differ
    distinct = len(set(np.round(profile.allowable, 3))) > 1
    for i, (style, _) in enumerate(ACTUATOR_STYLES if distinct else ACTUATOR_STYLES[:1]):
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

    handles = _actuator_legend_handles("spring") + [
        Line2D(
            [],
            [],
            color="C3",
            label=f"allowable: strength / stress_safety {spec.limits.stress_safety:g}",
        )
    ]
    figure.legend(handles=handles, loc="outside lower center", ncols=5, fontsize=9)
    return _save(figure, folder, stem, fmt)


# --- the efforts' parts along a path (a robot with mass) --------------------------------------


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
    wrench = evaluation.forces - springs + motion.total  # forces = -c - h_W - total
    load = motion.fixed + motion.scaled  # the motion of the time law (scale 1)
    worst = springs + wrench - load
    if motion.times is not None:
        order = np.argsort(motion.times, kind="stable")
        along, label = motion.times[order], "time [s]"
    else:
        order = np.arange(len(evaluation.poses))
        along, label = _along(evaluation.poses, _path_center(spec))
    epsilon = evaluation.epsilon
    figure = _new_figure("Actuator efforts along the path and their parts", spec.name)
    axes = np.atleast_1d(figure.subplots(3, 1, sharex=True, squeeze=False)).ravel()
    parts = (
        ("worst effort", worst, "k", "-"),
        ("springs'", springs, "C0", "--"),
        ("worst wrench's", wrench, "C1", ":"),
        ("motion's" if motion.kind != "weight" else "weight's", -load, "C2", "-."),
    )
    unit = _effort_unit(spec)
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
    return _save(figure, folder, stem, fmt)


# --- workspace margin map ----------------------------------------------------------------------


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
    from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    workspace = spec.task.workspace
    assert workspace is not None
    step = workspace.resolution * 1e3
    grid = evaluation.poses[:grid_size, :2] * 1e3
    forces = evaluation.forces[:grid_size]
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
    extent = (
        low[0] - step / 2,
        low[0] + (shape[1] - 0.5) * step,
        low[1] - step / 2,
        low[1] + (shape[0] - 0.5) * step,
    )
    orientation = workspace.orientation
    over = (
        f", minimum over {orientation.samples} orientations"
        if isinstance(orientation, OrientationRange)
        else ""
    )
    figure = _new_figure(f"Backlash margin over the workspace{over}", spec.name)
    left, right = figure.subplots(1, 2)
    low_margin, high_margin = float(np.nanmin(margin_image)), float(np.nanmax(margin_image))
    crosses = low_margin < 0.0 < high_margin
    norm = TwoSlopeNorm(0.0, low_margin, high_margin) if crosses else None
    image = left.imshow(
        margin_image,
        origin="lower",
        extent=extent,
        cmap="RdBu" if crosses else "viridis",
        norm=norm,
        interpolation="nearest",
    )
    bar_axes = left.inset_axes((1.04, 0.0, 0.05, 1.0))
    bar = figure.colorbar(image, cax=bar_axes)
    bar.set_label(f"margin above -epsilon [{_effort_unit(spec)}]")
    if crosses:
        xs = low[0] + np.arange(shape[1]) * step
        ys = low[1] + np.arange(shape[0]) * step
        left.contour(xs, ys, margin_image, levels=[0.0], colors="k", linewidths=1.5)
        bar.ax.axhline(0.0, color="k", linewidth=1.5)
    colours = ListedColormap([color for _, color in ACTUATOR_STYLES])
    right.imshow(
        actuator_image,
        origin="lower",
        extent=extent,
        cmap=colours,
        norm=BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3),
        interpolation="nearest",
    )
    worst_actuator = int(np.argmin(evaluation.min_actuator_force))
    worst = evaluation.worst_pose[worst_actuator] * np.array([1e3, 1e3, 1.0])
    worst_margin = float(evaluation.min_actuator_force[worst_actuator] + evaluation.epsilon)
    outline = _boundary_poses(spec)[0][:, :2] * 1e3
    outline = np.vstack([outline, outline[:1]])
    for ax in (left, right):
        ax.plot(outline[:, 0], outline[:, 1], color="0.3", linewidth=1.0)
        ax.plot(
            worst[0],
            worst[1],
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
    handles: list[Any] = [
        Patch(color=color, label=f"actuator {i + 1}")
        for i, (_, color) in enumerate(ACTUATOR_STYLES)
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
            label=f"worst pose: actuator {worst_actuator + 1}, margin {worst_margin:.3g} N at "
            f"({worst[0]:.2f} mm, {worst[1]:.2f} mm, {np.rad2deg(worst[2]):.1f} deg)",
        )
    )
    figure.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=9)
    return _save(figure, folder, stem, fmt)


# --- preload against radius (Table 3) ----------------------------------------------------------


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
    from matplotlib.collections import PolyCollection

    certificate = certification.certificate
    figure = _new_figure(spec.name, "certificate")
    boxes_ax, bounds_ax = figure.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1.0]})
    for ranges, colour, label in (
        (certificate.proven_boxes, "tab:green", "proven"),
        (certificate.undecided, "tab:orange", "undecided"),
    ):
        if len(ranges) == 0:
            if label == "undecided":
                boxes_ax.plot(
                    [], [], color=colour, marker="s", linestyle="none", label="undecided (0)"
                )
            continue
        box = np.asarray(ranges, dtype=np.float64)[:, :2] * 1e3  # (n, x|y, lo|hi) [mm]
        (x0, x1), (y0, y1) = box[:, 0].T, box[:, 1].T
        x1, y1 = np.maximum(x1, x0 + 1e-6), np.maximum(y1, y0 + 1e-6)
        corners = np.stack(
            [np.stack([x0, y0], -1), np.stack([x1, y0], -1), np.stack([x1, y1], -1)]
            + [np.stack([x0, y1], -1)],
            axis=1,
        )  # one collection of all boxes: a patch per box takes seconds for 1e4 boxes
        undecided = label == "undecided"
        boxes_ax.add_collection(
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
            boxes_ax.plot(
                0.5 * (x0 + x1),
                0.5 * (y0 + y1),
                marker="s",
                markersize=5,
                markerfacecolor="none",
                markeredgecolor="tab:orange",
                linestyle="none",
                zorder=4,
            )
    if certificate.counterexample is not None:
        x, y = certificate.counterexample.pose[:2] * 1e3
        boxes_ax.plot(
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
        boxes_ax.plot(
            x,
            y,
            marker="x",
            markersize=12,
            color="black",
            linestyle="none",
            label="det J may vanish",
        )
    boxes_ax.autoscale_view()
    boxes_ax.set_aspect("equal", adjustable="datalim")
    boxes_ax.set_xlabel("x [mm]")
    boxes_ax.set_ylabel("y [mm]")
    boxes_ax.set_title(
        f"{certificate.status}: {certificate.boxes} boxes evaluated; drawn (x and y ranges):\n"
        f"the {len(certificate.proven_boxes)} proven and {len(certificate.undecided)} "
        "undecided boxes at the end",
        fontsize=10,
    )
    boxes_ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=8)
    unit = _effort_unit(spec)
    threshold = -spec.actuators.epsilon + spec.limits.margin
    actuators = np.arange(1, 4)
    lower = np.where(np.isfinite(certificate.lower_bound), certificate.lower_bound, np.nan)
    for i in range(3):
        bounds_ax.plot([actuators[i]] * 2, [lower[i], certificate.sampled_min[i]], color="0.5")
    bounds_ax.plot(
        actuators,
        lower,
        marker="^",
        markersize=9,
        linestyle="none",
        color="tab:green",
        label="certified lower bound",
    )
    bounds_ax.plot(
        actuators,
        certificate.sampled_min,
        marker="o",
        markersize=7,
        linestyle="none",
        color="0.3",
        label="least evaluated by the certifier (its boxes' points)",
    )
    if task_minimum is not None:
        bounds_ax.plot(
            actuators,
            task_minimum,
            marker="s",
            markersize=9,
            markerfacecolor="none",
            markeredgecolor="tab:blue",
            linestyle="none",
            label=f"least at the {task_samples} task samples (the report's tables)",
        )
    bounds_ax.axhline(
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
    bounds_ax.set_title(title, fontsize=10)
    bounds_ax.set_xlim(0.5, 3.5)
    bounds_ax.set_xticks(actuators, [f"actuator {i}" for i in actuators])
    bounds_ax.set_ylabel(f"minimum effort over the task [{unit}]")
    bounds_ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1, fontsize=8)
    return _save(figure, folder, stem, fmt)


def _architecture(spec: Spec) -> Any:
    """The robot's architecture (the units of its efforts and its Jacobians)."""
    from preloadcli.analysis import robot_of

    return robot_of(spec).architecture


def _effort_unit(spec: Spec) -> str:
    """The unit of the robot's actuator efforts, ``"N"`` or ``"N m"``."""
    return str(_architecture(spec).effort_unit)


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
    figure = _new_figure(
        f"Required preload against circle radius (Table 3), method {sweep.method}", sweep.name
    )
    radii = sweep.radii * 1e3
    cx, cy = (1e3 * c for c in sweep.center)
    thetas = np.rad2deg(sweep.orientations)
    if thetas.size == 1:
        ax = figure.subplots()
        for i, (style, color) in enumerate(ACTUATOR_STYLES):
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
            f"circles about ({cx:g} mm, {cy:g} mm) at {thetas[0]:g} deg, "
            "each solved as a path, springs mounted at its start",
            fontsize=10,
            loc="left",
        )
        figure.legend(loc="outside lower center", ncols=3, fontsize=9)
    else:
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        norm = Normalize(float(thetas.min()), float(thetas.max()))
        colours = ScalarMappable(norm=norm, cmap="viridis")
        panels = figure.subplots(1, 3, sharey=True)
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
            f"circles about ({cx:g} mm, {cy:g} mm), one sweep per orientation, each circle "
            "solved as a path at that orientation, springs mounted at its start",
            fontsize=9,
        )
        ax = panels[0]  # the failures are written on the first panel
    if sweep.failures:
        ax.text(
            0.02,
            0.02,
            "no solution: " + "; ".join(f.split(":")[0] for f in sweep.failures),
            transform=ax.transAxes,
            fontsize=9,
            color="C3",
        )
    return _save(figure, folder, stem, fmt)


# --- statics (Figs. 5-6) -----------------------------------------------------------------------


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
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    spec = result.spec
    poses = result.poses
    along, label = _task_axis(poses, spec, result.task_kind)
    figure = _new_figure("Force ellipses along the task (Fig. 5)", result.name)
    mosaic = figure.subplot_mosaic(
        [["actuators", "springs", "sizes"], ["actuators", "springs", "angles"]],
        width_ratios=[1.0, 1.0, 1.25],
    )
    indices = _ellipse_indices(poses.shape[0], _closed_path(spec))
    norm = Normalize(float(along.min()), float(along.max()))
    colours = ScalarMappable(norm=norm, cmap="viridis")
    families = (
        ("J^T", result.actuators, "C0", _architecture(spec).per_effort, "actuators"),
        ("J^T J_psi_q^T", result.springs, "C3", "N/(N m)", "springs"),
    )
    origin = np.zeros(2)
    for name, statics, _, unit, key in families:
        ax = mosaic[key]
        semi = statics.ellipses.planar_semi_axes
        for index in indices:
            x, y = _ellipse(
                origin, semi[index], float(statics.ellipses.planar_angles[index, 0]), 1.0
            )
            ax.plot(x, y, color=colours.cmap(norm(float(along[index]))), linewidth=1.2)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"f_x [{unit}]")
        ax.set_ylabel(f"f_y [{unit}]")
        ax.grid(True, linewidth=0.4, alpha=0.5)
        ax.set_title(f"{name}", fontsize=10)
    figure.colorbar(
        colours,
        ax=[mosaic["actuators"], mosaic["springs"]],
        location="bottom",
        shrink=0.8,
        label=label,
    )
    sizes = mosaic["sizes"]
    angles = mosaic["angles"]
    for name, statics, color, unit, _ in families:
        semi = statics.ellipses.planar_semi_axes
        sizes.plot(along, semi[:, 0], color=color, linewidth=1.6, label=f"{name} major [{unit}]")
        sizes.plot(
            along,
            semi[:, 1],
            color=color,
            linestyle="--",
            linewidth=1.6,
            label=f"{name} minor [{unit}]",
        )
        angle = np.rad2deg(statics.ellipses.planar_angles[:, 0])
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
    return _save(figure, folder, stem, fmt)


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
    along, label = _task_axis(result.poses, result.spec, result.task_kind)
    figure = _new_figure(
        "Manipulability ratio and inverse condition numbers along the task (Fig. 6)",
        result.name,
    )
    ratio_ax, condition_ax = figure.subplots(2, 1, sharex=True)
    ratio_ax.plot(along, result.manipulability_ratio, color="C3", linewidth=1.8)
    ratio_ax.set_ylabel(f"ratio [{_architecture(result.spec).manipulability_unit}]")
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
    return _save(figure, folder, stem, fmt)


# --- stiffness (Figs. 10-11) -------------------------------------------------------------------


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
    along, label = _task_axis(poses, spec, result.task_kind)
    with_semi, with_angle = _translational_ellipses(result.k_flex)
    without_semi, without_angle = _translational_ellipses(result.k_without)
    ratio = float(np.mean(result.actuator_stiffness) / np.mean(result.spring_stiffness))
    figure = _new_figure(
        f"Translational stiffness with and without flexures (Fig. 10), K_P / K_S = {ratio:g} (SI)",
        result.name,
    )
    ax, sizes = figure.subplots(1, 2)
    indices = _ellipse_indices(poses.shape[0], _closed_path(spec))
    centres = poses[indices, :2] * 1e3
    spacing = _ellipse_spacing(centres)
    largest = float(np.nanmax(np.concatenate([with_semi[:, 0], without_semi[:, 0]])))
    scale = 0.45 * spacing / largest if largest > 0 else 1.0
    ax.plot(poses[:, 0] * 1e3, poses[:, 1] * 1e3, color="0.6", linewidth=1.0, label="task path")
    families = (
        ("with flexures (K_flex)", with_semi, with_angle, "C3", "-"),
        ("without (J^T K_P J)", without_semi, without_angle, "C0", "--"),
    )
    for name, semi, angle, color, style in families:
        for n, index in enumerate(indices):
            x, y = _ellipse(centres[n], semi[index], float(angle[index]), scale)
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
    return _save(figure, folder, stem, fmt)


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
    along, label = _task_axis(result.poses, result.spec, result.task_kind)
    figure = _new_figure("Stiffness performance indices along the task (Fig. 11)", result.name)
    axes = figure.subplots(2, 2, sharex=True).ravel()
    names = (
        "SPI 1: Frobenius norm",
        "SPI 2: stiffness manipulability",
        "SPI 3: ellipsoid volume (= SPI 2)",
        "SPI 4: isotropy",
    )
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
    return _save(figure, folder, stem, fmt)


# --- the figures of each command ---------------------------------------------------------------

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
    grid = result.grid_size if result.task_kind == "workspace" else None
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
    workspace = spec.task.workspace is not None
    angles, preloads = (None, None) if design is None else design
    if workspace and grid_size is None:
        grid_size = _grid_size(spec, evaluation)
    grid = 0 if grid_size is None else grid_size
    task = evaluation.poses[:grid] if workspace else evaluation.poses
    kind = "workspace" if workspace else "path"
    forces = "boundary-forces" if workspace else "forces"
    drawers: list[Callable[[], Path | None]] = [
        lambda: robot_figure(
            folder,
            spec,
            home_pose,
            task,
            kind,
            stem=f"{command}-robot",
            fmt=fmt,
            assembly_angles=angles,
            preloads=preloads,
        ),
        lambda: force_profile_figure(
            folder, evaluation, spec, start=grid, stem=f"{command}-{forces}", fmt=fmt
        ),
    ]
    if spec.springs.kind != "ideal" and preloads is not None:
        mounted = preloads
        drawers.append(
            lambda: spring_stress_figure(
                folder,
                spec,
                evaluation.poses[grid:],
                home_pose,
                mounted,
                stem=f"{command}-springs",
                fmt=fmt,
            )
        )
    if evaluation.motion is not None and not workspace:
        drawers.append(
            lambda: effort_parts_figure(
                folder, evaluation, spec, stem=f"{command}-efforts", fmt=fmt
            )
        )
    if workspace:
        drawers.append(
            lambda: margin_map_figure(
                folder, evaluation, spec, grid, stem=f"{command}-margin-map", fmt=fmt
            )
        )
    if sweep is not None:
        chosen = sweep
        drawers.append(
            lambda: preload_sweep_figure(
                folder, chosen, stem=f"{command}-preload-vs-radius", fmt=fmt
            )
        )
    if certification is not None:
        certified = certification
        drawers.append(
            lambda: certificate_figure(
                folder,
                certified,
                spec,
                stem=f"{command}-certificate",
                fmt=fmt,
                task_minimum=_task_minimum(evaluation),
                task_samples=int(evaluation.poses.shape[0]),
            )
        )
    return _draw_all(drawers, progress)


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
    """The figures of a ``stiffness`` report: robot, stiffness ellipses (Fig. 10), SPI (Fig. 11).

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
        lambda: stiffness_indices_figure(folder, result, stem="stiffness-indices", fmt=fmt),
    ]
    return _draw_all(drawers, progress)


# --- sweep and synthesis -----------------------------------------------------------------------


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
    figure = _new_figure(f"{report.objective} over the sweep, method {report.method}", report.name)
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
    return _save(figure, folder, stem, fmt)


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
    figure = _new_figure(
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
    return _save(figure, folder, stem, fmt)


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
    figure = _new_figure(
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
    path = _save(figure, folder, "synthesize-convergence", fmt)
    if progress is not None:
        progress(1, 1)
    return [path]
