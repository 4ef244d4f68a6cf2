"""The direct (parallel) singularities of ``J`` over a grid of positions (Sec. 3).

The statics study (:func:`~preloadcli.analysis.studies.statics_study`) can scan the robot's
reachable workspace, or a given region, at one orientation for the grid edges where ``det J``
changes sign, each refined by bisection (:func:`nearest_singularity`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from preloadcli import tasks
from preloadcli.analysis import pose_budget, robot_of, strokes_of
from preloadcli.core.architectures import ARCHITECTURES
from preloadcli.core.ellipses import singular_values
from preloadcli.core.robot import FloatArray, Kinematics, kinematics
from preloadcli.errors import SpecError
from preloadcli.spec import Disk, Polygon, Rectangle, Spec

Region = Disk | Rectangle | Polygon
"""A region of positions to scan."""


@dataclass(frozen=True)
class SingularityResult:
    """The direct (parallel) singularities of ``J`` found over a grid of reachable poses.

    Attributes
    ----------
    pose : ndarray, shape (3,)
        With ``found``: the singular pose (``det J = 0``, interpolated on a grid edge where
        ``det J`` changes sign) nearest to the reference pose; else the grid pose with the least
        ``sigma_min(J^T)`` [m, m, rad].
    found : bool
        Whether a true singularity (``det J`` changing sign between two neighbouring grid poses
        that every leg reaches) lies within the scanned set.
    crossings : int
        Grid edges across which ``det J`` changes sign.
    smallest_singular_value : float
        ``sigma_min(J^T)`` at ``pose`` (SI; 0 at a parallel singularity).
    condition_number : float
        ``sigma_max / sigma_min`` of ``J^T`` there (SI).
    scanned_poses : int
        Grid poses every leg reaches (with ``J`` finite, inside the stroke if one is given).
    grid_poses : int
        Grid poses in the region before that filter.
    resolution : float
        Grid spacing [m].
    orientation : float
        Platform orientation of the scan [rad].
    region : str
        What was scanned.
    """

    pose: FloatArray
    found: bool
    crossings: int
    smallest_singular_value: float
    condition_number: float
    scanned_poses: int
    grid_poses: int
    resolution: float
    orientation: float
    region: str


def _default_scan_region(spec: Spec) -> tuple[Region, str]:
    """Every position the platform's reference point can take, as a region to scan.

    A robot given by its shorthand: the outline of its base (the paper's 3-PRR: its base
    triangle). Otherwise a disk about the legs' base
    points that holds every pose each leg can reach: centred on their mean, of radius the
    farthest base point plus the longest anchor plus the longest reach of a leg.
    """
    robot = spec.robot
    shorthand = ARCHITECTURES[robot.architecture].shorthand
    if shorthand is not None and robot.legs is None:
        vertices = shorthand.base_outline(dict(robot))
        return (
            Polygon(vertices=tuple((float(x), float(y)) for x, y in vertices)),
            shorthand.outline_words,
        )
    legs = spec.robot.expanded().legs
    bases = np.array([leg.base for leg in legs])
    centre = bases.mean(axis=0)
    architecture = ARCHITECTURES[robot.architecture]
    limit = architecture.range_field  # the stroke, where the leg has one
    reach = max(
        architecture.reach(leg.to_core(), getattr(leg, limit) if limit else None) for leg in legs
    )
    radius = float(
        np.max(np.linalg.norm(bases - centre, axis=-1))
        + max(float(np.hypot(*getattr(leg, "anchor", (0.0, 0.0)))) for leg in legs)
        + reach
    )
    return (
        Disk(center=(float(centre[0]), float(centre[1])), radius=radius),
        f"a disk of radius {radius * 1e3:g} mm about the legs' base points",
    )


def _scan_poses(spec: Spec, points: FloatArray, orientation: float) -> FloatArray:
    """Poses at positions ``points`` ``(K, 2)`` [m] and ``orientation`` [rad]; the positions
    themselves for a robot without orientation."""
    if not ARCHITECTURES[spec.robot.architecture].oriented:
        return points
    return np.column_stack([points, np.full(len(points), orientation)])


def _bisect_det(
    spec: Spec, starts: FloatArray, ends: FloatArray, orientation: float, steps: int = 40
) -> FloatArray:
    """Where ``det J`` vanishes on each segment ``starts -> ends`` (its sign differs at the two
    ends), by bisection on the sign, all segments at once; ``(K, 2)`` [m]."""
    robot = robot_of(spec)

    def sign(points: FloatArray) -> FloatArray:
        j = kinematics(robot, _scan_poses(spec, points, orientation)).j
        finite = np.all(np.isfinite(j), axis=(-1, -2))
        det = np.linalg.det(np.where(finite[:, None, None], j, np.eye(j.shape[-1])))
        return np.where(finite, np.sign(det), np.nan)  # NaN: a leg does not reach

    low, high = starts.copy(), ends.copy()
    low_sign = sign(low)
    for _ in range(steps):  # halves the bracket each time: 2^-40 of a grid step
        middle = 0.5 * (low + high)
        same = sign(middle) == low_sign
        low = np.where(same[:, None], middle, low)
        high = np.where(same[:, None], high, middle)
    # a bracket that closed on a leg's reach (an unreachable middle) is no singularity
    crossed = sign(high) == -low_sign
    return 0.5 * (low + high)[crossed]


@dataclass(frozen=True, eq=False)
class _ScanGrid:
    """The singularity scan's grid: ``nx`` by ``ny`` positions ``low + step * (i, j)`` [m]
    covering the region's bounding box ``[low, high]`` [m]."""

    low: FloatArray
    high: FloatArray
    step: float
    nx: int
    ny: int

    def points(self) -> FloatArray:
        """The grid's positions ``(nx * ny, 2)`` [m], ``j`` (along y) varying fastest."""
        low, step = self.low, self.step
        gx, gy = np.meshgrid(
            low[0] + step * np.arange(self.nx), low[1] + step * np.arange(self.ny), indexing="ij"
        )
        return np.column_stack([gx.ravel(), gy.ravel()])

    def centre(self) -> FloatArray:
        """The centre of the region's bounding box [m]."""
        return 0.5 * (np.asarray(self.low) + np.asarray(self.high))


def _scan_grid(spec: Spec, region: Region, resolution: float | None) -> _ScanGrid:
    """The grid a singularity scan covers a region with (default spacing: 1/400 of its size).

    Raises
    ------
    SpecError
        A spacing not > 0, or more grid points than the pose budget.
    """
    if isinstance(region, Disk):
        low = np.asarray(region.center) - region.radius
        high = np.asarray(region.center) + region.radius
    elif isinstance(region, Rectangle):
        low, high = np.asarray(region.min), np.asarray(region.max)
    else:
        vertices = np.asarray(region.vertices)
        low, high = vertices.min(axis=0), vertices.max(axis=0)
    step = resolution if resolution is not None else float(np.max(high - low)) / 400.0
    if not step > 0:
        raise SpecError(f"singularity scan resolution: must be > 0 m, got {step:g} m")
    budget, source = pose_budget(spec, "solve")
    nx = int(np.floor((high[0] - low[0]) / step)) + 1
    ny = int(np.floor((high[1] - low[1]) / step)) + 1
    if not nx * ny <= budget:
        raise SpecError(
            f"singularity scan: {nx * ny:,} grid points exceed the pose budget {budget:,} "
            f"({source}); coarsen the resolution"
        )
    return _ScanGrid(low, high, step, nx, ny)


def _sign_changes(grid: _ScanGrid, scan: _Scanned) -> tuple[FloatArray, FloatArray]:
    """The grid edges across which ``det J`` changes sign between two valid poses: their start
    and end positions ``(E, 2)`` [m], the edges along x first, then along y."""
    ok = scan.ok
    det = np.where(ok, np.linalg.det(np.where(ok[:, None, None], scan.kin.j, 0.0)), np.nan)
    det = det.reshape(grid.nx, grid.ny)
    good = ok.reshape(grid.nx, grid.ny)
    low, step = grid.low, grid.step
    starts, ends = [], []
    for axis in (0, 1):  # grid edges along x, then along y
        a = [slice(None), slice(None)]
        b = [slice(None), slice(None)]
        a[axis], b[axis] = slice(None, -1), slice(1, None)
        d0, d1 = det[tuple(a)], det[tuple(b)]
        i, j = np.nonzero(good[tuple(a)] & good[tuple(b)] & (np.sign(d0) != np.sign(d1)))
        start = np.column_stack([low[0] + step * i, low[1] + step * j])
        starts.append(start)
        ends.append(start + step * np.eye(2)[axis])
    return np.concatenate(starts), np.concatenate(ends)


@dataclass(frozen=True, eq=False)
class _Scanned:
    """The poses of a scan's grid, their kinematics, which of them lie in the region
    (``inside``) and which are valid (``ok``: inside, every leg reaching them with a finite
    ``J`` and within its stroke where one is given)."""

    poses: FloatArray
    kin: Kinematics
    inside: np.ndarray
    ok: np.ndarray


def _scanned(spec: Spec, region: Region, grid: _ScanGrid, orientation: float) -> _Scanned:
    """The grid's poses at ``orientation`` [rad], their kinematics and validity."""
    points = grid.points()
    inside = tasks.points_in_region(region, points)
    poses = _scan_poses(spec, points, orientation)
    kin = kinematics(robot_of(spec), poses)
    ok = inside & np.all(kin.reach > 0.0, axis=-1) & np.all(np.isfinite(kin.j), axis=(-1, -2))
    for leg, stroke in enumerate(strokes_of(spec)):
        if stroke is not None:
            ok &= (kin.q[:, leg] >= stroke[0]) & (kin.q[:, leg] <= stroke[1])
    return _Scanned(poses, kin, inside, ok)


def _reported_pose(
    spec: Spec,
    singular_points: FloatArray,
    reference: FloatArray,
    orientation: float,
    scan: _Scanned,
) -> tuple[FloatArray, FloatArray]:
    """The pose a scan reports and the singular values of ``J^T`` there (largest first).

    The singular position nearest to the position ``reference`` [m]; where none was found, the
    valid grid pose of the least ``sigma_min(J^T)``.
    """
    if singular_points.shape[0]:
        closest = singular_points[np.argmin(np.linalg.norm(singular_points - reference, axis=-1))]
        pose = _scan_poses(spec, closest[None], orientation)[0]
        sigma = singular_values(np.swapaxes(kinematics(robot_of(spec), pose[None]).j, -1, -2))[0]
        return pose, sigma
    sigma_all = singular_values(np.swapaxes(scan.kin.j[scan.ok], -1, -2))
    index = int(np.argmin(sigma_all[:, -1]))
    return scan.poses[scan.ok][index], sigma_all[index]


def nearest_singularity(
    spec: Spec,
    region: Region | None = None,
    resolution: float | None = None,
    orientation: float = 0.0,
    near: FloatArray | None = None,
) -> SingularityResult:
    """Scan a grid of positions for the direct singularities of ``J`` (``det J = 0``).

    Parameters
    ----------
    spec : Spec
        The robot (strokes and ``analysis.max_poses`` are honoured).
    region : Disk, Rectangle or Polygon, optional
        Positions to scan; default: every position the platform can take
        (:func:`_default_scan_region`), so that the scan covers the whole reachable workspace
        at ``orientation``.
    resolution : float, optional
        Grid spacing [m]; default 1/400 of the region's size.
    orientation : float
        Platform orientation [rad].
    near : ndarray, shape (2,) or (3,), optional
        Of several singular poses, report the one nearest to this position (default: the
        region's centre).

    Returns
    -------
    SingularityResult
        A true singularity where ``det J`` changes sign between neighbouring grid poses that
        every leg reaches with a finite ``J``; otherwise (``found`` False) the reachable grid
        pose with the least ``sigma_min(J^T)``, which is then not a singularity of the scanned
        set (it lies at the edge of the reachable set, or nowhere in particular).

    Raises
    ------
    SpecError
        No grid pose is reachable, or the grid exceeds the pose budget.

    Notes
    -----
    ``det J`` vanishes exactly at the direct (parallel, type II) singularities, where ``J^T``
    loses rank and the actuators cannot balance some wrench. A leg's own (serial) singularity,
    at the edge of its reach, makes ``J`` infinite instead: its transmission term vanishes and
    ``sigma_min(J^T)`` can be small there without any singularity, which is why the sign of
    ``det J`` and not the size of ``sigma_min`` decides. The singular pose is located to the
    grid's resolution, then refined along that grid edge by bisection on the sign of ``det J``.
    """
    if region is None:
        region, what = _default_scan_region(spec)
    else:
        what = type(region).__name__.lower()
    grid = _scan_grid(spec, region, resolution)
    scan = _scanned(spec, region, grid, orientation)
    if not np.any(scan.ok):
        raise SpecError(
            f"singularity scan of {what} at {np.rad2deg(orientation):g} deg: no grid pose is "
            f"reachable at {grid.step * 1e3:g} mm spacing"
        )
    starts, ends = _sign_changes(grid, scan)
    singular_points = _bisect_det(spec, starts, ends, orientation)
    reference = np.asarray(near, dtype=np.float64)[:2] if near is not None else grid.centre()
    pose, sigma = _reported_pose(spec, singular_points, reference, orientation, scan)
    least = float(sigma[-1])
    return SingularityResult(
        pose=pose,
        found=bool(singular_points.shape[0]),
        crossings=int(singular_points.shape[0]),
        smallest_singular_value=least,
        condition_number=float(sigma[0] / least) if least > 0 else float("inf"),
        scanned_poses=int(np.count_nonzero(scan.ok)),
        grid_poses=int(np.count_nonzero(scan.inside)),
        resolution=float(grid.step),
        orientation=float(orientation),
        region=what,
    )
