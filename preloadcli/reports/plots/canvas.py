"""What every figure shares: its size, styles and legend, the optional matplotlib import, the
folder and the atomic write, and the task axes and ellipses the figures draw along."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import numpy.typing as npt

from preloadcli.analysis import Evaluation
from preloadcli.errors import UsageError
from preloadcli.reports.output import atomic_path
from preloadcli.spec import Spec
from preloadcli.vocabulary import PlotFormat, TaskKind

if TYPE_CHECKING:
    from matplotlib.figure import Figure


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
    "distal": "between the distal links",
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
        raise UsageError(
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
        raise UsageError(f"--plot {folder}: exists and is not a folder") from None
    except OSError as error:
        raise UsageError(f"--plot {folder}: cannot create it ({error.strerror})") from None
    return path


def new_figure(subject: str, name: str) -> Figure:
    """A figure of the fixed size with a two-line title: what it shows, then the spec's name."""
    require_matplotlib()
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figure = Figure(figsize=FIGURE_SIZE, dpi=DPI, layout="constrained")
    figure.suptitle(f"{subject}\n{name or 'unnamed spec'}", fontsize=12)
    return figure


def save(figure: Figure, folder: str | Path, stem: str, fmt: str) -> Path:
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
        raise UsageError(
            f"--plot {folder}: cannot write {target.name} ({error.strerror})"
        ) from None
    return target


def along_task(poses: FloatArray, center: Sequence[float] | None) -> tuple[FloatArray, str]:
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


def task_axis(poses: FloatArray, spec: Spec, kind: str) -> tuple[FloatArray, str]:
    """The parameter along a study's task: :func:`along_task` a path, the pose number on a grid."""
    if kind == TaskKind.workspace:
        return np.arange(poses.shape[0], dtype=np.float64) + 1, "grid pose"
    return along_task(poses, path_center(spec))


def vector_text(values: npt.ArrayLike) -> str:
    """A wrench as text: ``[fx N, fy N, mz N m]``."""
    fx, fy, mz = (float(v) for v in np.asarray(values, dtype=np.float64))
    return f"[{fx:g} N, {fy:g} N, {mz:g} N m]"


def wrench_set_text(spec: Spec) -> str:
    """The admissible wrench set in words, in N and N m (``||w|| <= 1.732``)."""
    wrench = spec.wrench
    kind = wrench.kind
    if kind == "norm_bound":
        text = f"||w|| <= {wrench.bound:.4g} (N, N m mixed)"
    elif kind == "force_bound" and wrench.moment_bound is None:  # a force only
        text = f"|f| <= {wrench.force_bound:g} N"
    elif kind == "force_bound":
        text = f"|f| <= {wrench.force_bound:g} N, |m| <= {wrench.moment_bound:g} N m"
    elif kind == "box":
        assert wrench.box is not None
        text = "box of half-widths " + vector_text(wrench.box)
    else:
        assert wrench.ellipsoid is not None
        text = "ellipsoid of semi-axes " + vector_text(wrench.ellipsoid)
    if any(float(v) != 0.0 for v in wrench.offset):
        text += " about " + vector_text(wrench.offset)
    return text


def path_center(spec: Spec) -> tuple[float, float] | None:
    """The centre of a circular path (or of a disk workspace's boundary), else None."""
    task = spec.task
    if task.path is not None and task.path.circle is not None:
        return task.path.circle.center
    if task.workspace is not None and task.workspace.disk is not None:
        return task.workspace.disk.center
    return None


def closed_path(spec: Spec) -> bool:
    """Whether the spec's task closes on itself (a workspace, a full circle, a closed polyline)."""
    path = spec.task.path
    if path is None:
        return True
    return path.circle is not None or (path.polyline is not None and path.polyline.closed)


def boundary_poses(spec: Spec) -> list[FloatArray]:
    """A workspace's boundary, one closed path per orientation sample (as the analysis uses)."""
    from preloadcli import tasks

    workspace = spec.task.workspace
    assert workspace is not None
    return [
        tasks.workspace_boundary(workspace.region, workspace.boundary_samples, float(theta)).poses
        for theta in tasks.workspace_orientations(workspace)
    ]


def grid_point_count(spec: Spec, evaluation: Evaluation) -> int:
    """How many of a workspace evaluation's poses are grid poses (the boundary follows them)."""
    return int(evaluation.poses.shape[0]) - sum(len(b) for b in boundary_poses(spec))


def ellipse_points(
    center: FloatArray, semi_axes: FloatArray, angle: float, scale: float
) -> tuple[FloatArray, FloatArray]:
    """Outline of an ellipse with the given semi-axes and major-axis angle [rad], scaled."""
    t = np.linspace(0.0, 2 * np.pi, 73)
    a, b = semi_axes[0] * scale, semi_axes[1] * scale
    c, s = np.cos(angle), np.sin(angle)
    x = a * np.cos(t) * c - b * np.sin(t) * s
    y = a * np.cos(t) * s + b * np.sin(t) * c
    return center[0] + x, center[1] + y


def ellipse_indices(count: int, closed: bool) -> np.ndarray:
    """Poses at which to draw ellipses: ``ELLIPSES_ALONG_PATH`` spread evenly along the task."""
    drawn = min(ELLIPSES_ALONG_PATH, count)
    if closed:
        return np.unique(np.floor(np.arange(drawn) * count / drawn).astype(int))
    return np.unique(np.round(np.linspace(0, count - 1, drawn)).astype(int))


def ellipse_spacing(positions_mm: FloatArray) -> float:
    """Typical distance between neighbouring drawn ellipse centres [mm] (1 mm if they coincide)."""
    if positions_mm.shape[0] < 2:
        return 1.0
    gaps = np.linalg.norm(np.diff(positions_mm, axis=0), axis=-1)
    gap = float(np.median(gaps))
    return gap if gap > 0 else 1.0


def actuator_legend_handles(label: str = "actuator", count: int = 3) -> list[Any]:
    """Legend entries for actuators (or springs) 1 to ``count`` in their line styles."""
    from matplotlib.lines import Line2D

    return [
        Line2D([], [], linestyle=style, color=color, linewidth=1.8, label=f"{label} {i + 1}")
        for i, (style, color) in enumerate(ACTUATOR_STYLES[:count])
    ]


def architecture_of(spec: Spec) -> Any:
    """The robot's architecture (the units of its efforts and its Jacobians)."""
    from preloadcli.analysis import robot_of

    return robot_of(spec).architecture


def effort_unit_of(spec: Spec) -> str:
    """The unit of the robot's actuator efforts, ``"N"`` or ``"N m"``."""
    return str(architecture_of(spec).effort_unit)
