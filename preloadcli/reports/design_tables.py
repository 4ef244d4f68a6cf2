"""The tables and lines of a solve or check report (design, springs, parts, margins, cases, home
pose), and the number and pose formats every rendering shares.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from preloadcli.reports.models import (
    CheckReport,
    Report,
    SolveReport,
    SpringLimitReport,
    StaticsReport,
    StiffnessReport,
)
from preloadcli.solvers.robust import PRELOAD_DECIMALS, angle_decimals
from preloadcli.spec.text import printable

Table = tuple[list[str], list[list[str]]]
"""A table: its header and its rows, cells as text."""


StudyReport = StaticsReport | StiffnessReport


def pose_text(pose: Sequence[float], degree_decimals: int = 2) -> str:
    """``[x, y, theta]`` in SI as ``(10.000 mm, 0.000 mm, 0.00 deg)``; ``[x, y]`` (a robot
    without orientation) as ``(10.000 mm, 0.000 mm)``."""
    x, y, *theta = pose
    angle = "".join(f", {math.degrees(t):.{degree_decimals}f} deg" for t in theta)
    return f"({x * 1e3:.3f} mm, {y * 1e3:.3f} mm{angle})"


def wrench_text(wrench: Sequence[float]) -> str:
    """``[fx, fy, mz]`` as ``[0.000, 0.000, 1.730]`` (the header says [N, N, N m]; a force
    ``[fx, fy]`` [N, N] for a robot without orientation)."""
    return "[" + ", ".join(f"{value:.3f}" for value in wrench) + "]"


def wrench_units(report: SolveReport | CheckReport) -> str:
    """The units of a wrench's entries: ``[N, N, N m]``, or ``[N, N]`` for a force (a robot
    without orientation, its pose ``[x, y]``)."""
    return "[N, N, N m]" if len(report.home_pose) == 3 else "[N, N]"


def markdown_table(table: Table) -> str:
    """A table as Markdown (a header row, a rule, one row per line)."""
    header, rows = table
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def number_text(value: float | None, digits: int = 4, none: str = "none") -> str:
    """``value`` with ``digits`` decimals (``none`` for None)."""
    return none if value is None else f"{value:.{digits}f}"


def free_text(free: bool) -> str:
    """A verdict in words: backlash-free or BACKLASH POSSIBLE."""
    return "backlash-free" if free else "BACKLASH POSSIBLE"


def effort_words(report: SolveReport | CheckReport) -> tuple[str, str]:
    """What an actuator effort is called and its unit: ("force", "N") or ("torque", "N m")."""
    return ("force", "N") if report.effort_unit == "N" else ("torque", "N m")


def report_title(report: Report) -> str:
    """``preload solve: NAME`` on one line (a newline in the name escaped)."""
    return f"preload {report.command}: {printable(report.name) or 'unnamed spec'}"


#: A spring torque this close to zero [N m] is not counted as a change of sign.
_SIGN_TOLERANCE = 1e-9


def changes_sign(low: float, high: float) -> bool:
    """Whether a spring's torque range crosses zero (beyond rounding)."""
    return low < -_SIGN_TOLERANCE and high > _SIGN_TOLERANCE


def design_table(report: SolveReport | CheckReport) -> Table:
    """Per spring: preload, assembly angle, stiffness and (the paper's method) the two terms
    of Eq. 31."""
    header = ["spring", "preload [N m]", "assembly angle [deg]", "stiffness [N m/rad]"]
    requirement = report.requirement if isinstance(report, SolveReport) else None
    if requirement is not None:
        header += ["max requirement [N m]", "Eq. 31 travel [deg]"]
    rows = []
    for i in range(len(report.preloads)):
        row = [
            str(i + 1),
            # the robust solve rounds its design to these digits (and guards the margin for it)
            f"{report.preloads[i]:.{PRELOAD_DECIMALS}f}",
            # enough digits that a spring built from the angle keeps its printed preload
            f"{report.assembly_angles_deg[i]:.{angle_decimals(report.spring_stiffness[i])}f}",
            f"{report.spring_stiffness[i]:.4g}",
        ]
        if requirement is not None:
            row += [
                f"{requirement.max_required_torque[i]:.4f}",
                f"{requirement.spring_travel_deg[i]:.3f}",
            ]
        rows.append(row)
    return header, rows


def spring_table(report: SolveReport | CheckReport) -> Table:
    """Per spring: its torque range and its angle's travel over the task, and whether the
    torque changes sign."""
    limits = report.limits
    header = ["spring", "torque over the task [N m]", "travel over the task [deg]"]
    rows = []
    for i in range(len(limits.spring_torque_min)):
        low, high = limits.spring_torque_min[i], limits.spring_torque_max[i]
        sign = " (changes sign)" if changes_sign(low, high) else ""
        rows.append(
            [str(i + 1), f"{low:.4f} to {high:.4f}{sign}", f"{limits.spring_travel_deg[i]:.3f}"]
        )
    return header, rows


def part_line(report: SolveReport | CheckReport) -> str | None:
    """The spring part as a part list line, one per spring where each has its own (None for
    ideal springs)."""
    springs = report.limits.springs
    if springs is None:
        return None
    if not springs.per_spring or not springs.parts:
        return _part_text("Spring part", springs.kind, springs, " each")
    return "\n".join(
        "- " + _part_text(f"Spring {i + 1} part", springs.kind, part, "")
        for i, part in enumerate(springs.parts)
    )


def _part_text(title: str, kind: str, part: Any, each: str) -> str:
    dims = ", ".join(
        f"{key} {value:g}" if key == "body_turns" else f"{key} {value * 1e3:.4g} mm"
        for key, value in part.dimensions.items()
    )
    mass = "" if part.mass is None else f", {part.mass * 1e3:.4g} g{each}"
    pivot = (
        ""
        if part.pivot_shift is None
        else f"; the tip leaves a pin at the blade's middle by {part.pivot_shift * 1e6:.3g} um"
    )
    endurance = "" if part.endurance is None else f", endurance {part.endurance / 1e6:.4g} MPa"
    return (
        f"{title}: {kind} of {part.material} ({dims}); rate {part.rate:.6g} N m/rad; "
        f"strength {part.yield_strength / 1e6:.4g} MPa{endurance}; factor {part.factor:.4g}"
        f"{mass}{pivot}."
    )


def part_table(report: SolveReport | CheckReport) -> Table | None:
    """Per spring: the part's preload, wind-up, largest stress and each limit (None for ideal
    springs)."""
    part = report.limits.springs
    if part is None:
        return None
    names = {
        "stress": "static safety",
        "fatigue": "fatigue safety (Goodman)",
        "direction": "least torque as wound [N m]",
        "coil_clearance": "arbor clearance [mm]",
    }
    header = [
        "spring",
        "preload [N m]",
        "assembly angle [deg]",
        "largest wind-up [turns]",
        "largest stress [MPa]",
    ]
    header += [f"{names[item.limit]} (need {_required(item)})" for item in part.limits]
    rows = []
    for i in range(len(part.preloads)):
        row = [
            str(i + 1),
            f"{part.preloads[i]:.4f}",
            f"{part.assembly_angles_deg[i]:.2f}",
            f"{part.max_turns[i]:.3f}",
            f"{part.max_stress[i] / 1e6:.1f}",
        ]
        for item in part.limits:
            value = item.value[i] * (1e3 if item.limit == "coil_clearance" else 1.0)
            row.append(f"{value:.3g}" + ("" if item.met[i] else " FAILS"))
        rows.append(row)
    return header, rows


def _required(item: SpringLimitReport) -> str:
    if item.limit in ("stress", "fatigue"):
        return f">= {item.required:g}"
    return ">= 0"


def margin_table(report: SolveReport | CheckReport) -> Table:
    """Per actuator: minimum force under the worst admissible wrench, and where."""
    effort, unit = effort_words(report)
    header = [
        "actuator",
        f"min {effort} [{unit}]",
        "worst pose",
        f"worst wrench {wrench_units(report)}",
        "status",
    ]
    rows = []
    for i in range(len(report.min_actuator_force)):
        failing = (i + 1) in report.failing_actuators
        rows.append(
            [
                str(i + 1),
                f"{report.min_actuator_force[i]:.4f}",
                pose_text(report.worst_pose[i]),
                wrench_text(report.worst_wrench[i]),
                f"below -{report.epsilon:g} {unit}" if failing else "ok",
            ]
        )
    return header, rows


def case_table(report: SolveReport | CheckReport) -> Table:
    """Per wrench case: minimum force of each actuator and the largest scale factor."""
    effort, unit = effort_words(report)
    header = [f"wrench {wrench_units(report)}"]
    header += [f"min {effort} {i + 1} [{unit}]" for i in range(len(report.min_actuator_force))]
    header += ["max scale", "verdict"]
    rows = []
    for case in report.cases:
        scale = "unbounded" if case.max_scale_unbounded else number_text(case.max_scale)
        rows.append(
            [wrench_text(case.wrench)]
            + [f"{f:.4f}" for f in case.min_actuator_force]
            + [scale, free_text(case.backlash_free)]
        )
    return header, rows


def home_line(report: SolveReport | CheckReport) -> str:
    """Where the springs are mounted, and where that pose comes from."""
    return (
        f"Home pose (springs mounted, preloads stated there): {pose_text(report.home_pose)}, "
        f"{report.home_pose_source}"
    )


def spring_angle_line(report: SolveReport | CheckReport) -> str:
    """The angles of the springs' joints at the home pose, where they are mounted."""
    angles = ", ".join(f"{angle:.3f}" for angle in report.spring_angles_home_deg)
    return f"Spring joint angles psi at the home pose: {angles} deg."


def method_line(report: SolveReport | CheckReport) -> str:
    """Where the preloads came from: the method that solved them, or the check's source."""
    if isinstance(report, CheckReport):
        return f"Preloads from: {report.preload_source}."
    robust = report.robust
    if robust is not None:
        return (
            f"Method: robust, the exact minimum of {robust.objective} over "
            f"{robust.constraints} (pose, actuator) constraints ({robust.solver})."
        )
    if report.psi_mode == "integrated":
        mode = f"integrated psi ({report.integration_steps} Euler steps, diagnostic)"
    else:
        mode = "exact kinematics"
    assert report.requirement is not None  # the paper's method always scans the task
    return (
        f"Method: {report.method} (Sec. 4, Eq. 31), {mode}; "
        f"{report.requirement.scanned_poses} poses scanned."
    )
