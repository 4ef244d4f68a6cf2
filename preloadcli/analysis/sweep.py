"""Required preload against circle radius: the paper's Table 3 for a disk workspace (Sec. 6.2.2).

The paper traces concentric circles of radius 2, 4, ..., 10 mm inside its 10 mm disk workspace
and lists the preloads each needs (Table 3); the preloads grow with the radius, and the largest
circle's equal those of the whole workspace (Sec. 4.2). :func:`radius_sweep` repeats that for any
disk workspace with the spec's method::

    from preloadcli.spec import load_spec
    from preloadcli.analysis.sweep import radius_sweep

    sweep = radius_sweep(load_spec("specs/wei-simaan-2010-disk.yaml"))
    sweep.radii, sweep.preloads[0]       # [m], [N m] per circle and spring

Each circle is solved as its own path task (centre and orientation of the disk, starting at
angle 0, counter-clockwise, ``boundary_samples`` poses, springs mounted at its start), exactly
as the paper's Table 3 rows; with ``method: paper`` the last row reproduces Table 2. A disk with
an orientation range gets one sweep per orientation (at most ``MAX_ORIENTATIONS`` of its
samples, the range's ends among them): a path has one orientation, and the paper's Table 3 is
at one.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from preloadcli import tasks
from preloadcli.analysis import solve
from preloadcli.core.robot import FloatArray
from preloadcli.errors import InfeasibleError, SpecError
from preloadcli.spec import Circle, LoadedSpec, OrientationRange, Task
from preloadcli.spec import Path as PathModel
from preloadcli.spec.models import shape_of

#: Radius step of the sweep [m]: 2 mm, the paper's Table 3.
RADIUS_STEP = 2e-3
#: Most orientations of a range swept (each is a sweep of its own: a solve per circle).
MAX_ORIENTATIONS = 5


@dataclass(frozen=True)
class RadiusSweep:
    """Preloads required by concentric circles of a disk workspace (Table 3).

    Attributes
    ----------
    name : str
        The spec's name.
    method : str
        ``"paper"`` or ``"robust"``.
    center : tuple of float
        The disk's centre [m].
    orientations : ndarray, shape (M,)
        Platform orientations [rad], one sweep each: the disk's one orientation, or up to
        ``MAX_ORIENTATIONS`` samples of its range (its ends among them).
    radii : ndarray, shape (K,)
        Circle radii, ascending [m].
    preloads : ndarray, shape (M, K, 3)
        Spring torques at each circle's start [N m], per orientation and circle; NaN where the
        circle has no solution.
    failures : tuple of str
        Why a circle has no solution ("4 mm: ..."; with a range "4 mm at 5 deg: ..."), one
        entry per failed circle.
    orientation_samples : int
        How many orientation samples the disk has (``M`` of them are swept).
    """

    name: str
    method: str
    center: tuple[float, float]
    orientations: FloatArray
    radii: FloatArray
    preloads: FloatArray
    failures: tuple[str, ...] = field(default=())
    orientation_samples: int = 1
    oriented: bool = True
    """Whether the robot has an orientation (a point end effector has none: its circles have no
    angle)."""


def sweep_radii(radius: float, step: float = RADIUS_STEP) -> FloatArray:
    """Radii ``step, 2 step, ...`` up to ``radius`` [m], ``radius`` itself always last.

    A disk no larger than ``step`` gets five equal steps instead.
    """
    if not radius > 0:
        raise ValueError(f"radius must be > 0 m, got {radius!r}")
    if radius <= step:
        return np.asarray(radius * np.arange(1, 6) / 5.0, dtype=np.float64)
    count = math.floor(radius / step * (1.0 + 1e-9))
    radii = step * np.arange(1, count + 1)
    if radius - radii[-1] > 1e-9 * radius:
        radii = np.append(radii, radius)
    radii[-1] = radius
    return np.asarray(radii, dtype=np.float64)


def _swept_orientations(every: FloatArray) -> FloatArray:
    """The orientations a sweep covers of a disk's samples ``every`` [rad]: at most
    :data:`MAX_ORIENTATIONS` of them, evenly picked, the first and last among them."""
    picked = np.unique(np.round(np.linspace(0, every.size - 1, min(every.size, MAX_ORIENTATIONS))))
    return every[picked.astype(int)]


def _circle_task(loaded: LoadedSpec, radius: float, theta: float) -> LoadedSpec:
    """The spec with one circle of the sweep as its task: a path about the disk's centre of
    ``radius`` [m] at orientation ``theta`` [rad], from angle 0 with the disk's boundary samples."""
    workspace = loaded.spec.task.workspace
    assert workspace is not None and workspace.disk is not None
    path = PathModel(
        circle=Circle(center=workspace.disk.center, radius=radius, start_angle=0.0),
        orientation=theta,
        samples=workspace.boundary_samples,
    )
    circle = loaded.spec.model_copy(update={"task": Task(path=path)})
    return dataclasses.replace(loaded, spec=circle)


def radius_sweep(
    loaded: LoadedSpec,
    *,
    method: str | None = None,
    objective: str | None = None,
    radii: FloatArray | None = None,
    certify: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> RadiusSweep:
    """Solve concentric circles of a disk workspace with the spec's (or the given) method.

    Parameters
    ----------
    loaded : LoadedSpec
        A spec whose task is a disk workspace (at one orientation or over a range).
    method : {"robust", "paper"}, optional
        Overrides the spec's method.
    objective : {"energy", "max_torque", "sum"}, optional
        Overrides the spec's objective (robust method).
    radii : ndarray, optional
        Circle radii [m]; default :func:`sweep_radii` of the disk (2 mm steps).
    certify : bool
        Solve each circle certified (as ``solve`` does by default), or sampled only.
    progress : callable, optional
        Called as ``progress(done, total)`` after each circle.

    Returns
    -------
    RadiusSweep
        The preloads of each circle at each orientation. A circle with no solution
        (infeasible, or a pose the robot cannot serve) gets NaN preloads and a line in
        ``failures``.

    Raises
    ------
    SpecError
        The task is not a disk workspace.
    """
    spec = loaded.spec
    workspace = spec.task.workspace
    if workspace is None or workspace.disk is None:
        raise SpecError("preload against radius: needs a task.workspace.disk")
    disk = workspace.disk
    every = tasks.workspace_orientations(workspace)
    orientations = _swept_orientations(every)
    ranged = isinstance(workspace.orientation, OrientationRange)
    chosen = np.asarray(sweep_radii(disk.radius) if radii is None else radii, dtype=np.float64)
    springs = shape_of(spec).springs  # three, or fewer without orientation
    preloads = np.full((orientations.size, chosen.size, springs), np.nan)
    failures = []
    total = orientations.size * chosen.size
    for turn, theta in enumerate(orientations):
        for index, radius in enumerate(chosen):
            try:
                result = solve(
                    _circle_task(loaded, float(radius), float(theta)),
                    method=method,
                    objective=objective,
                    certify=certify,
                )
                preloads[turn, index] = result.preloads
            except (SpecError, InfeasibleError) as error:
                at = f" at {np.rad2deg(theta):g} deg" if ranged else ""
                failures.append(f"{radius * 1e3:g} mm{at}: {error}")
            if progress is not None:
                progress(turn * chosen.size + index + 1, total)
    return RadiusSweep(
        name=spec.name,
        method=method or spec.method,
        center=(float(disk.center[0]), float(disk.center[1])),
        orientations=orientations,
        radii=chosen,
        preloads=preloads,
        failures=tuple(failures),
        orientation_samples=int(every.size),
        oriented=shape_of(spec).oriented,
    )
