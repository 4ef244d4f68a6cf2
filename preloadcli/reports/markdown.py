"""Human-readable reports from the report document: Markdown, and rich tables for a terminal.

Both render the same document as the JSON report, converted to the units designers read
(mm, deg, N, N m).
"""

from __future__ import annotations

import math
from typing import Any

Table = tuple[list[str], list[list[str]]]


def pose_text(pose: list[float]) -> str:
    """``[x, y, theta]`` in SI as ``(10.000 mm, 0.000 mm, 0.00 deg)``."""
    x, y, theta = pose
    return f"({x * 1e3:.3f} mm, {y * 1e3:.3f} mm, {math.degrees(theta):.2f} deg)"


def wrench_text(wrench: list[float]) -> str:
    """``[fx, fy, mz]`` as ``[0.000, 0.000, 1.730]`` (the header says [N, N, N m])."""
    return "[" + ", ".join(f"{value:.3f}" for value in wrench) + "]"


def _number(value: float | None, digits: int = 4, none: str = "none") -> str:
    return none if value is None else f"{value:.{digits}f}"


def _verdict(free: bool) -> str:
    return "backlash-free" if free else "BACKLASH POSSIBLE"


def summary_lines(document: dict[str, Any]) -> list[str]:
    """Headline lines: the verdict and what limits the design."""
    epsilon = document["epsilon"]
    lines = [
        f"Verdict: {_verdict(document['backlash_free'])} over {document['evaluated_poses']} poses "
        f"(every actuator force must stay above -epsilon = {-epsilon:g} N under every admissible "
        "wrench and every listed case)."
    ]
    if document["failing_actuators"]:
        failing = ", ".join(str(i) for i in document["failing_actuators"])
        lines.append(f"Actuators that can fall into backlash: {failing}.")
    bound = document["max_wrench_norm"]
    scale = document["max_wrench_scale"]
    wrench = document["spec"]["wrench"]
    is_ball = wrench.get("norm_bound") is not None or wrench.get("reference") is not None
    if is_ball and bound is not None:
        lines.append(
            f"Largest admissible wrench norm: {bound:.4f} (spec: {_spec_bound(wrench):.4f}, "
            "mixed N / N m)."
        )
    elif scale is not None:
        lines.append(f"Largest admissible scale of the wrench set: {scale:.4f} x the spec's.")
    else:
        lines.append("Largest admissible wrench set: none (backlash even with no wrench).")
    return lines


def backlash_lines(document: dict[str, Any]) -> list[str]:
    """Where backlash can occur: actuator, pose, wrench, force."""
    return [
        f"Actuator {event['actuator']}: {event['force']:.4f} N at {pose_text(event['pose'])} under "
        f"{event['under']} {wrench_text(event['wrench'])} [N, N, N m]"
        for event in document.get("backlash", [])
    ]


def robust_lines(document: dict[str, Any]) -> list[str]:
    """The robust optimum: energy, active constraints, and the paper's method beside it."""
    robust = document.get("robust")
    if robust is None:
        return []
    lines = [
        f"Elastic energy at the home pose: {robust['energy']:.6g} J; largest preload "
        f"{robust['max_torque']:.4f} N m."
    ]
    active = []
    for c in robust["active_constraints"]:
        if c["kind"] == "backlash":
            active.append(f"actuator {c['actuator']} at {pose_text(c['pose'])}")
        else:
            active.append(f"spring {c['spring']} {c['side']} torque limit")
    if active:
        lines.append(f"Binding constraints ({robust['active_count']}): " + "; ".join(active) + ".")
    paper = robust.get("paper_method")
    if paper is not None:
        fraction = paper["energy_saving_fraction"]
        saving = "" if fraction is None else f" ({100 * fraction:.1f} %)"
        lines.append(
            "The paper's method (Eq. 31) for the same spec: preloads "
            + ", ".join(f"{t:.4f}" for t in paper["preloads"])
            + f" N m, energy {paper['energy']:.6g} J; the robust design saves "
            f"{paper['energy_saving']:.6g} J{saving} of energy and "
            f"{paper['max_torque_saving']:.4f} N m of largest preload."
        )
    elif robust.get("paper_note"):
        lines.append(f"No comparison with the paper's method: {robust['paper_note']}.")
    return lines


def limit_lines(document: dict[str, Any]) -> list[str]:
    """The design limits: margin achieved against required, spring torque range."""
    limits = document["limits"]
    margin = document["min_margin"]
    shown = 0.0 if abs(margin) < 1e-9 * max(1.0, document["epsilon"]) else margin
    lines = [
        f"Minimum margin above -epsilon: {shown:.6g} N (required "
        f"{limits['margin']:g} N: {'met' if limits['meets_margin'] else 'NOT MET'})."
    ]
    if document.get("robust") is not None and abs(shown - limits["margin"]) < 1e-6:
        lines.append(
            "The robust design sits exactly at the required margin: build it with the preloads "
            "as printed (6 decimals); rounding them can give backlash. Give limits.margin for "
            "a margin of safety."
        )
    spec_limits = document["spec"].get("limits") or {}
    if (
        spec_limits.get("max_spring_torque") is not None
        or spec_limits.get("min_spring_torque") is not None
    ):
        lines.append(
            "Spring torques over the task: "
            + ", ".join(
                f"{i + 1}: {low:.4f} to {high:.4f} N m"
                for i, (low, high) in enumerate(
                    zip(limits["spring_torque_min"], limits["spring_torque_max"], strict=True)
                )
            )
            + f" ({'within' if limits['meets_torque_limits'] else 'OUTSIDE'} the limits)."
        )
    return lines


def extra_lines(document: dict[str, Any]) -> list[str]:
    """The workspace boundary comparison and the Monte Carlo check, when present."""
    lines = []
    boundary = document.get("boundary_check")
    if boundary is not None:
        found = ", ".join(
            f"{i + 1}: {'yes' if ok else 'no'}"
            for i, ok in enumerate(boundary["boundary_finds_worst"])
        )
        lines.append(
            "Paper's Sec. 4.2 assumption (the boundary holds the worst pose), per actuator: "
            f"{found}. Boundary minimum "
            + ", ".join(f"{f:.4f}" for f in boundary["boundary_min_actuator_force"])
            + " N; whole area "
            + ", ".join(f"{f:.4f}" for f in boundary["area_min_actuator_force"])
            + " N."
        )
    mc = document.get("monte_carlo")
    if mc is not None:
        lines.append(
            f"Monte Carlo ({mc['samples_per_pose']} wrenches per pose, seed {mc['seed']}): lowest "
            "forces "
            + ", ".join(f"{f:.4f}" for f in mc["lowest_actuator_force"])
            + f" N; {'never below' if mc['sound'] else 'BELOW'} the closed-form worst case."
        )
    return lines


def _spec_bound(wrench: dict[str, Any]) -> float:
    if wrench.get("norm_bound") is not None:
        return float(wrench["norm_bound"])
    return math.sqrt(sum(float(v) ** 2 for v in wrench["reference"]))


def design_table(document: dict[str, Any]) -> Table:
    """Per spring: preload, assembly angle and the two terms of Eq. 31."""
    header = ["spring", "preload [N m]", "assembly angle [deg]", "stiffness [N m/rad]"]
    requirement = document.get("requirement")
    if requirement is not None:
        header += ["max requirement [N m]", "spring travel [deg]"]
    rows = []
    for i in range(3):
        row = [
            str(i + 1),
            f"{document['preloads'][i]:.6f}",  # enough digits to build the design as solved
            f"{document['assembly_angles_deg'][i]:.4f}",
            f"{document['spring_stiffness'][i]:.4g}",
        ]
        if requirement is not None:
            row += [
                f"{requirement['max_required_torque'][i]:.4f}",
                f"{requirement['spring_travel_deg'][i]:.3f}",
            ]
        rows.append(row)
    return header, rows


def margin_table(document: dict[str, Any]) -> Table:
    """Per actuator: minimum force under the worst admissible wrench, and where."""
    header = ["actuator", "min force [N]", "worst pose", "worst wrench [N, N, N m]", "status"]
    rows = []
    epsilon = document["epsilon"]
    for i in range(3):
        force = document["min_actuator_force"][i]
        rows.append(
            [
                str(i + 1),
                f"{force:.4f}",
                pose_text(document["worst_pose"][i]),
                wrench_text(document["worst_wrench"][i]),
                "ok" if (i + 1) not in document["failing_actuators"] else f"below -{epsilon:g} N",
            ]
        )
    return header, rows


def case_table(document: dict[str, Any]) -> Table:
    """Per wrench case: minimum force of each actuator and the largest scale factor."""
    header = [
        "wrench [N, N, N m]",
        "min force 1 [N]",
        "min force 2 [N]",
        "min force 3 [N]",
        "max scale",
        "verdict",
    ]
    rows = []
    for case in document["cases"]:
        scale = "unbounded" if case["max_scale_unbounded"] else _number(case["max_scale"])
        rows.append(
            [wrench_text(case["wrench"])]
            + [f"{f:.4f}" for f in case["min_actuator_force"]]
            + [scale, _verdict(case["backlash_free"])]
        )
    return header, rows


def figure_lines(document: dict[str, Any]) -> list[str]:
    """A "## Figures" section linking the report's ``figures`` (none: no lines)."""
    figures = document.get("figures") or []
    if not figures:
        return []
    from preloadcli.reports.plots import figure_caption

    lines = ["", "## Figures"]
    for path in figures:
        lines += ["", f"![{figure_caption(path)}]({path})"]
    return lines


def _markdown_table(table: Table) -> str:
    header, rows = table
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def _title(document: dict[str, Any]) -> str:
    name = document.get("name") or "unnamed spec"
    return f"preload {document['command']}: {name}"


def _method_line(document: dict[str, Any]) -> str:
    if document["command"] == "check":
        return f"Preloads from: {document['preload_source']}."
    if document["command"] != "solve":
        return ""
    robust = document.get("robust")
    if robust is not None:
        return (
            f"Method: robust, the exact minimum of {robust['objective']} over "
            f"{robust['constraints']} (pose, actuator) constraints ({robust['solver']})."
        )
    mode = document["psi_mode"]
    if mode == "integrated":
        mode = f"integrated psi ({document['integration_steps']} Euler steps, diagnostic)"
    else:
        mode = "exact kinematics"
    return (
        f"Method: {document['method']} (Sec. 4, Eq. 31), {mode}; "
        f"{document['requirement']['scanned_poses']} poses scanned."
    )


def render_markdown(document: dict[str, Any]) -> str:
    """The report as a Markdown document."""
    if document.get("feasible") is False:
        return f"# {_title(document)}\n\nInfeasible: {document['message']}\n"
    parts = [f"# {_title(document)}", ""]
    parts.append(f"Home pose (springs mounted): {pose_text(document['home_pose'])}.")
    method = _method_line(document)
    if method:
        parts.append(method)
    parts += ["", "## Design", "", _markdown_table(design_table(document)), ""]
    robust = robust_lines(document)
    if robust:
        parts += ["## Robust optimum", ""] + [f"- {line}" for line in robust] + [""]
    parts += ["## Backlash margin", ""]
    parts += summary_lines(document) + limit_lines(document)
    parts += ["", "Under the worst admissible wrench:", "", _markdown_table(margin_table(document))]
    if document["cases"]:
        parts += ["", "## Wrench cases", "", _markdown_table(case_table(document))]
    events = backlash_lines(document)
    if events:
        parts += ["", "## Where backlash can occur", ""] + [f"- {line}" for line in events]
    extra = extra_lines(document)
    if extra:
        parts += ["", "## Checks", ""] + [f"- {line}" for line in extra]
    parts += figure_lines(document)
    if document.get("notes"):
        parts += ["", "## Notes", ""] + [f"- {note}" for note in document["notes"]]
    parts += ["", f"preloadcli {document['version']}", ""]
    return "\n".join(parts)


def render_rich(document: dict[str, Any], width: int | None = 120, color: bool = False) -> str:
    """The report as rich tables, for a terminal (or plain text without colour).

    ``width=None`` takes the terminal's width.
    """
    if document.get("feasible") is False:
        return f"{_title(document)}\nInfeasible: {document['message']}\n"
    import io

    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table as RichTable

    buffer = io.StringIO()
    console = Console(
        file=buffer, width=width, force_terminal=color, no_color=not color, highlight=False
    )
    console.print(f"[bold]{escape(_title(document))}[/bold]")
    console.print(escape(f"Home pose (springs mounted): {pose_text(document['home_pose'])}"))
    method = _method_line(document)
    if method:
        console.print(escape(method))

    def show(table: Table, title: str) -> None:
        header, rows = table
        rich_table = RichTable(title=title, title_justify="left")
        for column in header:
            rich_table.add_column(escape(column))
        for row in rows:
            rich_table.add_row(*(escape(cell) for cell in row))
        console.print(rich_table)

    show(design_table(document), "Design")
    show(margin_table(document), "Backlash margin (worst admissible wrench)")
    if document["cases"]:
        show(case_table(document), "Wrench cases")
    lines = robust_lines(document) + summary_lines(document) + limit_lines(document)
    for line in lines + backlash_lines(document) + extra_lines(document):
        console.print(escape(line))
    for note in document.get("notes", []):
        console.print(escape(f"Note: {note}"))
    return buffer.getvalue()
