"""Reports of ``preload statics`` and ``preload stiffness``: JSON documents and their renderings.

The document is a plain JSON-able dict with the per-pose arrays (SI units; angles of ellipse
axes in degrees, as the names say) and a ``summary``: for each scalar series its minimum and
maximum over the task and the poses where they occur. Markdown and the rich text tables show the
summary only; JSON has everything.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from preloadcli import __version__
from preloadcli.analysis.studies import (
    MapStatics,
    SingularityResult,
    StaticsResult,
    StiffnessResult,
)
from preloadcli.core.ellipses import ForceEllipses
from preloadcli.reports.markdown import Table, figure_lines, pose_text

REPORT_SCHEMA_VERSION = 1


def _floats(values: Any) -> Any:
    """Arrays to nested lists of floats; inf and NaN become None (JSON has neither)."""
    array = np.asarray(values, dtype=np.float64)
    if np.all(np.isfinite(array)):
        return array.tolist()
    cells = array.astype(object)
    cells[~np.isfinite(array)] = None
    return cells.tolist()


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _summary(label: str, unit: str, values: Any, poses: Any) -> dict[str, Any]:
    """Min and max of a per-pose series and where they occur (NaN ignored)."""
    series = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(series)
    entry: dict[str, Any] = {"label": label, "unit": unit}
    if not np.any(finite):
        entry.update(min=None, min_pose=None, max=None, max_pose=None)
        return entry
    low = int(np.argmin(np.where(finite, series, np.inf)))
    high = int(np.argmax(np.where(finite, series, -np.inf)))
    entry.update(
        min=float(series[low]),
        min_pose=_floats(poses[low]),
        max=float(series[high]),
        max_pose=_floats(poses[high]),
    )
    return entry


def _header(command: str, name: str, kind: str, home_pose: Any, count: int) -> dict[str, Any]:
    return {
        "schema_version": REPORT_SCHEMA_VERSION,
        "version": __version__,
        "command": command,
        "name": name,
        "task": {"kind": kind, "poses": count},
        "home_pose": _floats(home_pose),
    }


def _ellipses(ellipses: ForceEllipses) -> dict[str, Any]:
    return {
        "singular_values": _floats(ellipses.singular_values),
        "axes": _floats(ellipses.axes),
        "force_ellipse_semi_axes": _floats(ellipses.planar_semi_axes),
        "force_ellipse_angles_deg": _floats(np.rad2deg(ellipses.planar_angles)),
    }


def _map(statics: MapStatics, unit: str) -> dict[str, Any]:
    return {
        "unit": unit,
        **_ellipses(statics.ellipses),
        "manipulability": _floats(statics.manipulability),
        "inverse_condition_number": _floats(statics.inverse_condition_number),
        "condition_number": _floats(statics.condition_number),
        "smallest_singular_value": _floats(statics.smallest_singular_value),
    }


def singularity_fields(singularity: SingularityResult) -> dict[str, Any]:
    """The workspace scan of ``statics --locate-singularity``."""
    return {
        "pose": _floats(singularity.pose),
        "smallest_singular_value": float(singularity.smallest_singular_value),
        "condition_number": _number(singularity.condition_number),
        "scanned_poses": singularity.scanned_poses,
        "grid_poses": singularity.grid_poses,
        "resolution": singularity.resolution,
        "orientation": singularity.orientation,
        "region": singularity.region,
    }


def statics_document(result: StaticsResult) -> dict[str, Any]:
    """The ``preload statics`` report as a JSON-able dict."""
    poses = result.poses
    count = int(poses.shape[0])
    document = _header("statics", result.name, result.task_kind, result.home_pose, count)
    jt, spring = result.actuators, result.springs
    near = np.flatnonzero(result.near_singular)
    document.update(
        {
            "poses": _floats(poses),
            "actuator_map": _map(jt, "J^T: actuator forces [N] to [N, N, N m]"),
            "spring_map": _map(spring, "J^T J_psi_q^T: spring torques [N m] to [N, N, N m]"),
            "manipulability_ratio": _floats(result.manipulability_ratio),
            "near_singularity": {
                "condition_threshold": result.condition_threshold,
                "count": int(near.size),
                "indices": near.tolist(),
            },
            "summary": [
                _summary(
                    "manipulability ratio J^T J_psi_q^T : J^T",
                    "1/m^3",
                    result.manipulability_ratio,
                    poses,
                ),
                _summary("inverse condition J^T", "-", jt.inverse_condition_number, poses),
                _summary(
                    "inverse condition J^T J_psi_q^T", "-", spring.inverse_condition_number, poses
                ),
                _summary("smallest singular value J^T", "SI", jt.smallest_singular_value, poses),
                _summary(
                    "smallest singular value J^T J_psi_q^T",
                    "SI",
                    spring.smallest_singular_value,
                    poses,
                ),
                _summary("condition number J^T", "-", jt.condition_number, poses),
                _summary(
                    "force ellipse major semi-axis J^T",
                    "N/N",
                    jt.ellipses.planar_semi_axes[:, 0],
                    poses,
                ),
                _summary(
                    "force ellipse minor semi-axis J^T",
                    "N/N",
                    jt.ellipses.planar_semi_axes[:, 1],
                    poses,
                ),
                _summary(
                    "force ellipse major semi-axis J^T J_psi_q^T",
                    "N/(N m)",
                    spring.ellipses.planar_semi_axes[:, 0],
                    poses,
                ),
                _summary(
                    "force ellipse minor semi-axis J^T J_psi_q^T",
                    "N/(N m)",
                    spring.ellipses.planar_semi_axes[:, 1],
                    poses,
                ),
            ],
            "nearest_singularity": (
                None if result.singularity is None else singularity_fields(result.singularity)
            ),
            "notes": list(result.notes),
            "spec": result.spec.model_dump(mode="json"),
        }
    )
    return document


def stiffness_document(result: StiffnessResult) -> dict[str, Any]:
    """The ``preload stiffness`` report as a JSON-able dict."""
    poses = result.poses
    count = int(poses.shape[0])
    document = _header("stiffness", result.name, result.task_kind, result.home_pose, count)
    indices = result.indices
    document.update(
        {
            "actuator_stiffness": _floats(result.actuator_stiffness),
            "spring_stiffness": _floats(result.spring_stiffness),
            "vertex_map": result.vertex_map,
            "poses": _floats(poses),
            "k_flex": _floats(result.k_flex),
            "k_without": _floats(result.k_without),
            "k_tilde_with": _floats(result.k_tilde_with),
            "k_tilde_without": _floats(result.k_tilde_without),
            "spi": {
                "spi1": _floats(indices.spi1),
                "spi2": _floats(indices.spi2),
                "spi3": _floats(indices.spi3),
                "spi4": _floats(indices.spi4),
            },
            "positive_definite": bool(np.all(result.positive_definite)),
            "summary": [
                _summary("SPI 1 (Frobenius norm)", "-", indices.spi1, poses),
                _summary("SPI 2 (stiffness manipulability)", "-", indices.spi2, poses),
                _summary("SPI 3 (ellipsoid volume)", "-", indices.spi3, poses),
                _summary("SPI 4 (isotropy)", "-", indices.spi4, poses),
                _summary(
                    "K_flex translational stiffness k_xx", "N/m", result.k_flex[:, 0, 0], poses
                ),
                _summary(
                    "K_flex translational stiffness k_yy", "N/m", result.k_flex[:, 1, 1], poses
                ),
                _summary(
                    "K_flex rotational stiffness k_tt", "N m/rad", result.k_flex[:, 2, 2], poses
                ),
                _summary(
                    "J^T K_P J translational stiffness k_xx",
                    "N/m",
                    result.k_without[:, 0, 0],
                    poses,
                ),
                _summary(
                    "J^T K_P J translational stiffness k_yy",
                    "N/m",
                    result.k_without[:, 1, 1],
                    poses,
                ),
                _summary(
                    "J^T K_P J rotational stiffness k_tt",
                    "N m/rad",
                    result.k_without[:, 2, 2],
                    poses,
                ),
            ],
            "notes": list(result.notes),
            "spec": result.spec.model_dump(mode="json"),
        }
    )
    return document


# --- rendering ---------------------------------------------------------------------------------


def _value(value: float | None) -> str:
    return "-" if value is None else f"{value:.5g}"


def summary_table(document: dict[str, Any]) -> Table:
    """Per quantity: minimum and maximum over the task, and where."""
    header = ["quantity", "unit", "min", "at pose", "max", "at pose"]
    rows = []
    for entry in document["summary"]:
        rows.append(
            [
                entry["label"],
                entry["unit"],
                _value(entry["min"]),
                "-" if entry["min_pose"] is None else pose_text(entry["min_pose"]),
                _value(entry["max"]),
                "-" if entry["max_pose"] is None else pose_text(entry["max_pose"]),
            ]
        )
    return header, rows


def headline_lines(document: dict[str, Any]) -> list[str]:
    """What the reader should see first: the task, warnings, the singularity scan, SPD."""
    task = document["task"]
    lines = [
        f"Task: {task['kind']} of {task['poses']} poses; home pose "
        f"{pose_text(document['home_pose'])}."
    ]
    if document["command"] == "statics":
        near = document["near_singularity"]
        if near["count"]:
            first = document["poses"][near["indices"][0]]
            lines.append(
                f"Near a singularity: {near['count']} of {task['poses']} poses have "
                f"cond(J^T) >= {near['condition_threshold']:g} (first at {pose_text(first)})."
            )
        else:
            lines.append(
                f"No task pose comes near a singularity (cond(J^T) < "
                f"{near['condition_threshold']:g} everywhere, SI units)."
            )
        found = document.get("nearest_singularity")
        if found is not None:
            cond = found["condition_number"]
            lines.append(
                f"Nearest singularity over {found['region']} at "
                f"{math.degrees(found['orientation']):g} deg ({found['scanned_poses']} reachable "
                f"grid poses, {found['resolution'] * 1e3:g} mm spacing): least sigma_min(J^T) = "
                f"{found['smallest_singular_value']:.5g} at {pose_text(found['pose'])}, "
                f"cond(J^T) = {'inf' if cond is None else f'{cond:.4g}'}."
            )
    else:
        lines.append(
            f"K_P = {_stiffness_text(document['actuator_stiffness'])} N/m, K_S = "
            f"{_stiffness_text(document['spring_stiffness'])} N m/rad; vertex map: "
            f"{document['vertex_map']}."
        )
        definite = "at every pose" if document["positive_definite"] else "NOT at every pose"
        lines.append(f"K_flex symmetric positive definite {definite}.")
    return lines


def _stiffness_text(values: list[float]) -> str:
    if len(set(values)) == 1:
        return f"{values[0]:g}"
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def _markdown_table(table: Table) -> str:
    header, rows = table
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _title(document: dict[str, Any]) -> str:
    name = document.get("name") or "unnamed spec"
    return f"preload {document['command']}: {name}"


def render_study_markdown(document: dict[str, Any]) -> str:
    """A statics or stiffness report as a Markdown document (the summary; JSON has the arrays)."""
    parts = [f"# {_title(document)}", ""]
    parts += headline_lines(document)
    parts += ["", "## Summary along the task", "", _markdown_table(summary_table(document))]
    parts += figure_lines(document)
    if document.get("notes"):
        parts += ["", "## Notes", ""] + [f"- {note}" for note in document["notes"]]
    parts += ["", f"preloadcli {document['version']}", ""]
    return "\n".join(parts)


def render_study_rich(
    document: dict[str, Any], width: int | None = 120, color: bool = False
) -> str:
    """A statics or stiffness report as rich tables, for a terminal (``width=None``: its width)."""
    import io

    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table as RichTable

    buffer = io.StringIO()
    console = Console(
        file=buffer, width=width, force_terminal=color, no_color=not color, highlight=False
    )
    console.print(f"[bold]{escape(_title(document))}[/bold]")
    for line in headline_lines(document):
        console.print(escape(line))
    header, rows = summary_table(document)
    table = RichTable(title="Summary along the task", title_justify="left")
    for column in header:
        table.add_column(escape(column))
    for row in rows:
        table.add_row(*(escape(cell) for cell in row))
    console.print(table)
    for note in document.get("notes", []):
        console.print(escape(f"Note: {note}"))
    return buffer.getvalue()
