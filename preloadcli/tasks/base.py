"""The poses of a task (:class:`TaskPoses`) and the checks every kind of task shares."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from preloadcli.vocabulary import TaskKind

from ..spec.models import (
    Disk,
    Polygon,
    Rectangle,
)

FloatArray = npt.NDArray[np.float64]


Region = Disk | Rectangle | Polygon


DEFAULT_MAX_POSES = 10_000_000
"""Default pose budget, as ``analysis.max_poses``."""


GRID_TOLERANCE = 1e-12
"""Relative tolerance by which grid points on a region's boundary count as inside."""


@dataclass(frozen=True, eq=False)
class TaskPoses:
    """The poses of a task.

    Attributes
    ----------
    poses : ndarray, shape (N, 3)
        Platform poses ``[x, y, theta]`` [m, m, rad] in the base frame, read-only; ``(N, 2)``
        ``[x, y]`` [m] as the analysis gives them to a robot without orientation.
    kind : TaskKind
        Whether the poses follow a path (in order) or sample a workspace.
    closed : bool
        Whether the path returns to its first pose after the last one (the first pose is not
        repeated at the end).
    description : str
        One line for reports.
    grid_xy : ndarray, shape (M, 2), optional
        For a workspace: the grid positions [m]; ``poses`` is every position at
        ``orientations[0]``, then every position at ``orientations[1]``, and so on
        (``poses[k * M + i] == [*grid_xy[i], orientations[k]]``).
    orientations : ndarray, shape (K,), optional
        For a workspace: the orientations [rad].
    times : ndarray, shape (N,), optional
        For a timed CSV path (a ``t`` column): the instant of each pose [s], increasing.
    with_tail : ndarray, shape (N + T, 3), optional
        For a workspace asked for its boundary too: ``poses`` followed by the boundary's
        (in one array, of which ``poses`` is the first part), read-only.
    """

    poses: FloatArray
    kind: TaskKind
    closed: bool
    description: str
    grid_xy: FloatArray | None = None
    orientations: FloatArray | None = None
    times: FloatArray | None = None
    with_tail: FloatArray | None = None

    def __post_init__(self) -> None:
        poses = _read_only(self.poses)
        if poses.ndim != 2 or poses.shape[1] not in (2, 3):
            raise ValueError(f"poses must have shape (N, 3) or (N, 2), got {poses.shape}")
        object.__setattr__(self, "poses", poses)
        if self.grid_xy is not None:
            object.__setattr__(self, "grid_xy", _read_only(self.grid_xy))
        if self.orientations is not None:
            object.__setattr__(self, "orientations", _read_only(self.orientations))
        if self.times is not None:
            object.__setattr__(self, "times", _read_only(self.times))
        if self.with_tail is not None:
            object.__setattr__(self, "with_tail", _read_only(self.with_tail))

    def __len__(self) -> int:
        return int(self.poses.shape[0])


def _read_only(array: npt.ArrayLike) -> FloatArray:
    view = np.asarray(array, dtype=np.float64).view()
    view.setflags(write=False)
    return view


def as_point(value: npt.ArrayLike, name: str) -> FloatArray:
    """``value`` as a point ``(x, y)`` [m]; ``name`` for the error."""
    point = np.asarray(value, dtype=np.float64)
    if point.shape != (2,):
        raise ValueError(f"{name} must be a point (x, y), got shape {point.shape}")
    return point


def direction_sign(direction: str) -> float:
    """+1 for ``"ccw"``, -1 for ``"cw"``."""
    if direction not in ("ccw", "cw"):
        raise ValueError(f'direction must be "ccw" or "cw", got {direction!r}')
    return 1.0 if direction == "ccw" else -1.0


def check_samples(samples: int, least: int) -> None:
    """Refuse a number of samples that is not an integer >= ``least``."""
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < least:
        raise ValueError(f"samples must be an integer >= {least}, got {samples!r}")


def with_orientation(xy: FloatArray, orientation: float) -> FloatArray:
    """Poses ``(N, 3)`` at the positions ``xy`` [m], all at ``orientation`` [rad]."""
    poses = np.empty((xy.shape[0], 3))
    poses[:, :2] = xy
    poses[:, 2] = orientation
    return poses
