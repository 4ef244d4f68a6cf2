"""The side outputs of ``check``: a workspace's margin map (``--map FILE``) and a path's
per-pose efforts (``--forces FILE``), as tables for CSV or NPZ (:mod:`preloadcli.reports.output`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from preloadcli.reports.tables import NumericTable

if TYPE_CHECKING:
    from preloadcli.analysis import CheckResult
    from preloadcli.analysis.forces import PathForces

__all__ = ["margin_map_table", "path_forces_table"]


def margin_map_table(result: CheckResult) -> NumericTable:
    """A workspace's margin map as a side output (``check --map FILE``): one row per grid pose.

    CSV columns: the pose in mm and deg, each actuator's worst-case effort and the margin
    (their least plus epsilon) in the effort unit. NPZ arrays, in SI: ``x``, ``y``, ``theta``
    [m, m, rad], ``forces`` (n, 3) and ``margin`` [effort_unit], ``limiting_actuator``
    (1-based) and ``effort_unit`` (a string).
    """
    margins = result.grid_margins
    grid, forces, margin = margins.poses, margins.forces, margins.margin
    unit = result.effort_unit
    oriented = grid.shape[1] == 3  # a robot without orientation: no theta column
    angle = [np.rad2deg(grid[:, 2])] if oriented else []
    return NumericTable(
        header=(
            "x [mm]",
            "y [mm]",
            *(("theta [deg]",) if oriented else ()),
            *(f"force_{i + 1} [{unit}]" for i in range(forces.shape[1])),
            f"margin [{unit}]",
        ),
        rows=np.column_stack([grid[:, 0] * 1e3, grid[:, 1] * 1e3, *angle, forces, margin]),
        arrays={
            "x": grid[:, 0],
            "y": grid[:, 1],
            **({"theta": grid[:, 2]} if oriented else {}),
            "forces": forces,
            "margin": margin,
            "limiting_actuator": margins.limiting_actuator.astype(np.int8),
            "effort_unit": np.array(unit),
        },
    )


def path_forces_table(forces: PathForces) -> NumericTable:
    """A path's per-pose forces and spring torques as a side output (``check --forces FILE``).

    CSV columns: the pose in mm and deg, each actuator's effort under the worst admissible
    wrench, under each wrench case K (``case_K force_i``), then each spring's torque [N m].
    NPZ arrays, in SI: ``poses`` (n, 3) [m, m, rad], ``forces`` (n, 3), ``case_wrenches``
    (c, 3) [N, N, N m], ``case_forces`` (c, n, 3) [effort_unit], ``spring_torques`` (n, 3)
    [N m] and ``effort_unit``.
    """
    unit = forces.effort_unit
    poses = forces.poses
    oriented = poses.shape[1] == 3  # a robot without orientation: no theta column
    actuators = range(1, forces.forces.shape[1] + 1)
    header = ["x [mm]", "y [mm]", *(["theta [deg]"] if oriented else [])]
    header += [f"force_{i} [{unit}]" for i in actuators]
    for case in range(forces.case_forces.shape[0]):
        header += [f"case_{case + 1} force_{i} [{unit}]" for i in actuators]
    header += [f"spring_torque_{i + 1} [N m]" for i in range(forces.spring_torques.shape[1])]
    angle = [np.rad2deg(poses[:, 2])] if oriented else []
    columns = [poses[:, 0] * 1e3, poses[:, 1] * 1e3, *angle, forces.forces]
    columns += list(forces.case_forces)
    columns.append(forces.spring_torques)
    return NumericTable(
        header=tuple(header),
        rows=np.column_stack(columns),
        arrays={
            "poses": poses,
            "forces": forces.forces,
            "case_wrenches": forces.case_wrenches,
            "case_forces": forces.case_forces,
            "spring_torques": forces.spring_torques,
            "effort_unit": np.array(unit),
        },
    )
