"""Human-readable reports: Markdown, and rich tables for a terminal.

Both render the report models of :mod:`preloadcli.reports.models`, the same objects the JSON
report serialises, in the units designers read (mm, deg, N, N m). A ``solve`` or ``check``
report shows the design, its margins and its verdict; a ``statics`` or ``stiffness`` report
shows the summary of its per-pose series (JSON has the arrays).

The tables and lines of a design and the number formats they share are in
:mod:`preloadcli.reports.design_tables`.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence

from preloadcli.reports.captions import undecided_text
from preloadcli.reports.design_tables import (
    StudyReport,
    Table,
    case_table,
    changes_sign,
    design_table,
    effort_words,
    free_text,
    home_line,
    margin_table,
    markdown_table,
    method_line,
    part_line,
    part_table,
    pose_text,
    report_title,
    spring_angle_line,
    spring_table,
    wrench_text,
    wrench_units,
)
from preloadcli.reports.models import (
    CheckReport,
    Counterexample,
    InfeasibleSolveReport,
    Report,
    RobustReport,
    SolveReport,
    StaticsReport,
    StiffnessReport,
)
from preloadcli.solvers.robust import PRELOAD_DECIMALS
from preloadcli.spec.text import terminal_safe
from preloadcli.vocabulary import CertificateStatus

__all__ = [
    "Table",
    "markdown_table",
    "pose_text",
    "render_markdown",
    "render_rich",
    "wrench_text",
]


def summary_lines(report: SolveReport | CheckReport) -> list[str]:
    """Headline lines: the verdict (what it covers), and what limits the design."""
    effort, unit = effort_words(report)
    rule = (
        f"every actuator {effort} must stay above -epsilon = {-report.epsilon:g} {unit} under "
        "every admissible wrench and every listed case"
    )
    if report.certificate is None:
        toleranced = bool(report.spec.tolerances.model_dump(exclude_defaults=True))
        robot = ""
        if report.tolerance_samples is not None:
            robot = " of the nominal robot (the manufactured robots: see Checks)"
        elif toleranced:
            robot = " of the nominal robot (not of the spec's tolerances)"
        lines = [
            f"Sampled verdict (--no-certify): {free_text(report.backlash_free)} at "
            f"{report.evaluated_poses} sampled poses{robot} ({rule}); nothing is proven "
            "between the samples (the default verdict proves it over the continuous task)."
        ]
    else:
        lines = certificate_lines(report) + [
            f"At the {report.evaluated_poses} sampled poses: {free_text(report.backlash_free)} "
            f"({rule})."
        ]
    if report.failing_actuators:
        failing = ", ".join(str(i) for i in report.failing_actuators)
        lines.append(f"Actuators that can fall into backlash: {failing}.")
    if report.backlash_free and not report.passed:
        lines.append("Does not pass: " + "; ".join(report.reasons) + ".")
    wrench = report.spec.wrench
    is_ball = wrench.norm_bound is not None or wrench.reference is not None
    if is_ball and report.max_wrench_norm is not None:
        lines.append(
            f"Largest admissible wrench norm at the sampled poses: {report.max_wrench_norm:.4f} "
            f"(spec: {wrench.bound:.4f}, mixed N / N m)."
        )
    elif report.max_wrench_scale is not None:
        lines.append(
            "Largest admissible scale of the wrench set at the sampled poses: "
            f"{report.max_wrench_scale:.4f} x the spec's."
        )
    else:
        lines.append("Largest admissible wrench set: none (backlash even with no wrench).")
    return lines + motion_lines(report)


def motion_lines(report: SolveReport | CheckReport) -> list[str]:
    """The loads of a robot with mass, in words (docs/dynamics.md)."""
    motion = report.motion
    if motion is None:
        return []
    effort, unit = effort_words(report)
    shares = ", ".join(f"{v:.4f}" for v in motion.motion_effort)
    if not motion.scales_exist:
        scale = "none"
    else:
        high = "unbounded" if motion.max_scale is None else f"{motion.max_scale:.4f}"
        scale = f"from {motion.min_scale:.4f} to {high}"
    if motion.kind == "timed":
        times = ", ".join(f"{t:.4f}" for t in motion.worst_time or ())
        fastest = (
            f" (the path in {motion.duration / motion.max_scale:.4g} s at the largest)"
            if motion.scales_exist and motion.max_scale and motion.duration
            else ""
        )
        return [
            f"Motion: the path timed over {motion.duration:.4g} s; each actuator's smallest "
            f"{effort} at t = {times} s, the motion's share of it {shares} {unit}.",
            f"Backlash-free time scales (speed-ups of the time law) at the sampled poses: "
            f"{scale}{fastest}.",
        ]
    if motion.kind == "bounds":
        return [
            f"Motion bounds (task.motion): the worst motion's share of each actuator's smallest "
            f"{effort}: {shares} {unit}.",
            f"Backlash-free scales of the acceleration bounds at the sampled poses: {scale}.",
        ]
    return [f"Weight: its share of each actuator's smallest {effort}: {shares} {unit}."]


def certificate_lines(report: SolveReport | CheckReport) -> list[str]:
    """The certificate's verdict over the continuous task, in words."""
    certificate = report.certificate
    if certificate is None:
        return []
    effort, unit = effort_words(report)
    within = " and every robot within the tolerances" if certificate.tolerances else ""
    run = f"{certificate.boxes} boxes"
    if certificate.status == CertificateStatus.certified:
        bounds = ", ".join("unknown" if b is None else f"{b:.7g}" for b in certificate.lower_bound)
        least = ", ".join("unknown" if v is None else f"{v:.4f}" for v in certificate.sampled_min)
        lines = [
            f"Verdict: certified backlash-free over the continuous task{within} ({run}). "
            f"Certified lower bound of each actuator's minimum {effort}: {bounds} {unit} (the "
            f"least the certifier evaluated at its own boxes' points: {least} {unit}; the margin "
            f"tables give the minima at the task's {report.evaluated_poses} sampled poses)."
        ]
    elif certificate.status == CertificateStatus.backlash:
        x = certificate.counterexample
        assert x is not None
        under = "the worst admissible wrench" if x.case is None else f"wrench case {x.case + 1}"
        where = f" ({x.where})" if x.where else ""
        if x.kind == "effort":
            lines = [
                f"Verdict: BACKLASH, found by the certifier ({run}): actuator {x.actuator} "
                f"reaches {x.force:.6g} {unit} at {pose_text(x.pose)}{where} under {under} "
                f"{wrench_text(x.wrench)} {wrench_units(report)}."
            ]
        else:
            lines = [
                f"Verdict: LIMIT EXCEEDED, found by the certifier ({run}): {limit_text(x, unit)} "
                f"at {pose_text(x.pose)}{where}."
            ]
    else:
        lines = [
            f"Verdict: UNDECIDED, not proven backlash-free over the continuous task ({run}): "
            f"{undecided_text(certificate)}."
        ]
        box = certificate.worst_box
        if box is not None:
            bound = "never evaluated" if box.bound is None else f"{box.bound:.6g} {unit}"
            ranges = "".join(
                f", {name} {lo:+.2f} to {hi:+.2f}"
                for name, (lo, hi) in box.tolerances.items()
                if (lo, hi) != (-1.0, 1.0)
            )
            lines.append(
                f"Worst undecided box: poses {pose_text(box.pose_min)} to "
                f"{pose_text(box.pose_max)}{ranges} (other tolerances whole); its bound of "
                f"actuator {box.actuator}: {bound}. What would decide it: {box.advice}."
            )
    if certificate.singularity is not None:
        lines.append(f"det J may vanish near {pose_text(certificate.singularity)}.")
    if report.most_sensitive_tolerance is not None and report.tolerance_effect is not None:
        lines.append(
            f"The worst margin is most sensitive to {report.most_sensitive_tolerance}: "
            f"{report.tolerance_effect:.4g} {unit} across its half-width."
        )
    if len(report.tolerance_sensitivity) > 1:
        costs = "; ".join(
            f"{name} {value:.4g}" for name, value in list(report.tolerance_sensitivity.items())[:8]
        )
        lines.append(
            f"Margin each tolerance costs across its half-width at the worst pose [{unit}], "
            f"largest first: {costs}."
        )
    return lines


def limit_text(x: Counterexample, effort_unit: str = "N") -> str:
    """A limit counterexample in words: which limit, the value reached and the limit (a
    stroke in mm for a prismatic actuator, whose effort is in N, else in deg)."""
    limit = float("nan") if x.limit is None else x.limit
    if x.kind == "spring_torque":
        return (
            f"spring {x.actuator} reaches a torque of {x.force:.6g} N m, beyond its limit "
            f"{limit:.6g} N m (limits.max_spring_torque is a magnitude)"
        )
    scale, unit = (1e3, "mm") if effort_unit == "N" else (180.0 / math.pi, "deg")
    return (
        f"actuator {x.actuator}'s coordinate reaches {x.force * scale:.6g} {unit}, beyond its "
        f"stroke limit {limit * scale:.6g} {unit}"
    )


def backlash_lines(report: SolveReport | CheckReport) -> list[str]:
    """Where backlash can occur: actuator, pose, wrench, force."""
    _, unit = effort_words(report)
    return [
        f"Actuator {event.actuator}: {event.force:.4f} {unit} at {pose_text(event.pose)} under "
        f"{event.under} {wrench_text(event.wrench)} {wrench_units(report)}"
        for event in report.backlash
    ]


def robust_lines(report: SolveReport | CheckReport) -> list[str]:
    """The robust optimum: energy, active constraints, and the paper's method beside it."""
    robust = report.robust if isinstance(report, SolveReport) else None
    if robust is None:
        return []
    lines = [
        f"Elastic energy at the home pose: {robust.energy:.6g} J; largest preload "
        f"{robust.max_torque:.4f} N m."
    ]
    binding = binding_lines(robust)
    if binding and isinstance(report, SolveReport) and report.certification_price is not None:
        binding[0] = "Of the sampled optimum (the certified design refines it): " + binding[0]
    lines += binding
    paper = robust.paper_method
    if paper is not None:
        fraction = paper.energy_saving_fraction
        saving = "" if fraction is None else f" ({100 * fraction:.1f} %)"
        lines.append(
            "The paper's method (Eq. 31) for the same spec: preloads "
            + ", ".join(f"{t:.4f}" for t in paper.preloads)
            + f" N m, energy {paper.energy:.6g} J; the robust design saves "
            f"{paper.energy_saving:.6g} J{saving} of energy and "
            f"{paper.max_torque_saving:.4f} N m of largest preload."
        )
    elif robust.paper_note:
        lines.append(f"No comparison with the paper's method: {robust.paper_note}.")
    price = report.certification_price if isinstance(report, SolveReport) else None
    if price is not None:
        fraction = price.extra_energy / price.sampled_energy if price.sampled_energy else 0.0
        lines.append(
            "Price of certification: the sampled optimum is "
            + ", ".join(f"{t:.6f}" for t in price.sampled_preloads)
            + f" N m ({price.sampled_energy:.6g} J); the certified design needs "
            f"{price.extra_energy:.3g} J ({100 * fraction:.3g} %) more energy and "
            f"{price.extra_largest_preload:.3g} N m more largest preload ({price.boxes} boxes, "
            f"{price.iterations} rounds)."
        )
    if price is not None and price.nominal_certified_preloads is not None:
        assert price.nominal_certified_energy is not None
        assert price.tolerance_extra_energy is not None
        assert price.tolerance_extra_largest_preload is not None
        base = price.nominal_certified_energy
        fraction = price.tolerance_extra_energy / base if base else 0.0
        lines.append(
            "Price of the tolerances: the nominal robot's certified design is "
            + ", ".join(f"{t:.6f}" for t in price.nominal_certified_preloads)
            + f" N m ({base:.6g} J); the tolerances cost {price.tolerance_extra_energy:.3g} J "
            f"({100 * fraction:.3g} %) more energy and "
            f"{price.tolerance_extra_largest_preload:.3g} N m more largest preload."
        )
    return lines


def binding_lines(robust: RobustReport) -> list[str]:
    """The binding constraints of the robust optimum: every backlash row listed, or how many
    of them are (the report keeps the most binding), and the binding spring limits."""
    shown = [c for c in robust.active_constraints if c.kind == "backlash"]
    rows = "; ".join(f"actuator {c.actuator} at {pose_text(c.pose)}" for c in shown if c.pose)
    count = robust.active_count
    lines = []
    if count and len(shown) < count:
        lines.append(
            f"Binding constraints: {count} (pose, actuator) rows, the {len(shown)} most binding "
            f"listed: {rows}."
        )
    elif count:
        lines.append(f"Binding constraints ({count} (pose, actuator) rows): {rows}.")
    limits = [
        f"spring {c.spring} {c.side} torque limit"
        for c in robust.active_constraints
        if c.kind == "spring limit"
    ]
    if limits:
        lines.append("Binding spring limits: " + "; ".join(limits) + ".")
    return lines


def limit_lines(report: SolveReport | CheckReport) -> list[str]:
    """The design limits: margin achieved against required, spring torque range."""
    limits = report.limits
    margin = report.min_margin
    _, unit = effort_words(report)
    shown = 0.0 if abs(margin) < 1e-9 * max(1.0, report.epsilon) else margin
    met = "met" if limits.meets_margin else "NOT MET"
    lines = [
        f"Minimum margin above -epsilon at the {report.evaluated_poses} sampled poses: "
        f"{shown:.6g} {unit} (required {limits.margin:g} {unit}: {met} there)."
    ]
    certificate = report.certificate
    bounds = [] if certificate is None else [b for b in certificate.lower_bound if b is not None]
    if (
        certificate is not None
        and certificate.status == CertificateStatus.certified
        and len(bounds) == 3
    ):
        certified = min(bounds) + report.epsilon
        sampled = [v for v in certificate.sampled_min if v is not None]
        text = (
            "Margin over the continuous task (certified lower bound): at least "
            f"{certified:.6g} {unit}"
        )
        if sampled and min(sampled) + report.epsilon - certified > 0.01 * abs(shown):
            within = " and every robot within the tolerances" if certificate.tolerances else ""
            text += (
                f"; at the certifier's own evaluation points it is "
                f"{min(sampled) + report.epsilon:.6g} {unit}. The gap is what the proof could "
                "not tighten within its budget (the "
                f"enclosures' overestimation over their boxes{within}), not a lack of margin: "
                f"the design's true margin lies between the two"
            )
        lines.append(text + ".")
    robust = isinstance(report, SolveReport) and report.robust is not None
    if robust and report.certificate is None and abs(shown - limits.margin) < 1e-6:
        lines.append(
            "The robust design sits exactly at the required margin: build it with the preloads "
            f"as printed ({PRELOAD_DECIMALS} decimals); rounding them can give backlash. Give "
            "limits.margin for a margin of safety."
        )
    spec_limits = report.spec.limits
    ranges = list(zip(limits.spring_torque_min, limits.spring_torque_max, strict=True))
    if spec_limits.max_spring_torque is not None or spec_limits.min_spring_torque is not None:
        counterexample = None if report.certificate is None else report.certificate.counterexample
        refuted = counterexample is not None and counterexample.kind == "spring_torque"
        lines.append(
            f"Spring torques at the {report.evaluated_poses} sampled poses: "
            + ", ".join(
                f"{i + 1}: {low:.4f} to {high:.4f} N m" for i, (low, high) in enumerate(ranges)
            )
            + f" ({'within' if limits.meets_torque_limits else 'OUTSIDE'} the limits there"
            + (
                "; the certifier found one outside them between the samples, see the verdict)."
                if refuted
                else ")."
            )
        )
    for i, (low, high) in enumerate(ranges):
        if changes_sign(low, high):
            lines.append(
                f"Spring {i + 1}'s torque changes sign over the task ({low:.4f} to {high:.4f} "
                "N m): it passes its free angle and pushes the other way there."
            )
    return lines


def extra_lines(report: SolveReport | CheckReport) -> list[str]:
    """The manufactured robots, the workspace boundary comparison and the Monte Carlo check,
    when present."""
    _, unit = effort_words(report)
    lines = []
    samples = report.tolerance_samples
    if samples is not None:
        lines.append(
            f"Tolerance samples ({samples.robots} manufactured robots, seed {samples.seed}): "
            f"{samples.failing} can have backlash at the sampled poses; worst margin "
            f"{samples.worst_margin:.6g} {unit}" + (": FAIL." if samples.failing else ".")
        )
    if not isinstance(report, CheckReport):
        return lines
    boundary = report.boundary_check
    if boundary is not None:
        found = ", ".join(
            f"{i + 1}: {'yes' if ok else 'no'}"
            for i, ok in enumerate(boundary.boundary_finds_worst)
        )
        lines.append(
            "Paper's Sec. 4.2 assumption (the boundary holds the worst pose), per actuator: "
            f"{found}. Boundary minimum "
            + ", ".join(f"{f:.4f}" for f in boundary.boundary_min_actuator_force)
            + f" {unit}; whole area "
            + ", ".join(f"{f:.4f}" for f in boundary.area_min_actuator_force)
            + f" {unit}."
        )
    mc = report.monte_carlo
    if mc is not None:
        lines.append(
            f"Monte Carlo ({mc.samples_per_pose} wrenches per pose, seed {mc.seed}): lowest "
            "forces "
            + ", ".join(f"{f:.4f}" for f in mc.lowest_actuator_force)
            + f" {unit}; {'never below' if mc.sound else 'BELOW'} the closed-form worst case."
        )
    return lines


def _value(value: float | None) -> str:
    return "-" if value is None else f"{value:.5g}"


def summary_table(report: StudyReport) -> Table:
    """Per quantity: minimum and maximum over the task, and where."""
    header = ["quantity", "unit", "min", "at pose", "max", "at pose"]
    rows = [
        [
            entry.label,
            entry.unit,
            _value(entry.min),
            "-" if entry.min_pose is None else pose_text(entry.min_pose),
            _value(entry.max),
            "-" if entry.max_pose is None else pose_text(entry.max_pose),
        ]
        for entry in report.summary
    ]
    return header, rows


def _stiffness_text(values: Sequence[float]) -> str:
    if len(set(values)) == 1:
        return f"{values[0]:g}"
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def headline_lines(report: StudyReport) -> list[str]:
    """What the reader should see first: the task, warnings, the singularity scan, SPD."""
    task = report.task
    lines = [f"Task: {task.kind} of {task.poses} poses; home pose {pose_text(report.home_pose)}."]
    if isinstance(report, StaticsReport):
        near = report.near_singularity
        if near.count:
            first = report.poses[near.indices[0]]
            lines.append(
                f"Near a singularity: {near.count} of {task.poses} poses have "
                f"cond(J^T) >= {near.condition_threshold:g} (first at {pose_text(first)})."
            )
        else:
            lines.append(
                f"No task pose comes near a singularity (cond(J^T) < "
                f"{near.condition_threshold:g} everywhere, SI units)."
            )
        found = report.nearest_singularity
        if found is not None:
            cond = found.condition_number
            scan = (
                f"over {found.region} at {math.degrees(found.orientation):g} deg "
                f"({found.scanned_poses} reachable grid poses, {found.resolution * 1e3:g} mm "
                "spacing)"
            )
            where = (
                f"sigma_min(J^T) = {found.smallest_singular_value:.5g} at "
                f"{pose_text(found.pose)}, cond(J^T) = {'inf' if cond is None else f'{cond:.4g}'}"
            )
            if found.found:
                lines.append(
                    f"Nearest singularity {scan}: det J changes sign across {found.crossings} "
                    f"grid edges; the nearest singular pose has {where}."
                )
            else:
                lines.append(
                    f"No direct singularity {scan}: det J keeps its sign; the least {where}."
                )
    else:
        from preloadcli.analysis import robot_of

        stiffness_unit = robot_of(report.spec).architecture.stiffness_unit
        vertices = "" if report.vertex_map is None else f"; vertex map: {report.vertex_map}"
        lines.append(
            f"K_P = {_stiffness_text(report.actuator_stiffness)} {stiffness_unit}, K_S = "
            f"{_stiffness_text(report.spring_stiffness)} N m/rad{vertices}."
        )
        definite = "at every pose" if report.positive_definite else "NOT at every pose"
        lines.append(f"K_flex symmetric positive definite {definite}.")
    return lines


def _figure_lines(report: SolveReport | CheckReport | StudyReport) -> list[str]:
    """A "## Figures" section linking the report's ``figures`` (none: no lines)."""
    if not report.figures:
        return []
    from preloadcli.reports.captions import figure_caption

    lines = ["", "## Figures"]
    for path in report.figures:
        lines += ["", f"![{figure_caption(path)}]({path})"]
    return lines


def _bullets(title: str, lines: list[str]) -> list[str]:
    return ["", f"## {title}", ""] + [f"- {line}" for line in lines] if lines else []


def render_markdown(report: Report) -> str:
    """The report as a Markdown document; what a terminal would act on (an escape sequence in
    the spec's name) is escaped (:func:`~preloadcli.spec.text.terminal_safe`)."""
    return terminal_safe(_markdown(report))


def verdict_heading(report: SolveReport | CheckReport | InfeasibleSolveReport) -> str:
    """The verdict in one line: PASS or FAIL (or INFEASIBLE), what it covers and why."""
    if isinstance(report, InfeasibleSolveReport):
        return "Verdict: INFEASIBLE, no design was found (why below)"
    if report.verdict_scope == "certified":
        scope = "certified over the continuous task"
    else:
        scope = f"at {report.evaluated_poses} sampled poses"
        if report.tolerance_samples is not None:
            scope += f" and {report.tolerance_samples.robots} sampled manufactured robots"
    if report.passed:
        return f"Verdict: PASS, backlash-free {scope} and within the limits"
    if report.certificate is not None:  # the certifier's outcome, not a claim of certification
        status = report.certificate.status
        return f"Verdict: FAIL, certificate {status}: " + "; ".join(report.reasons)
    return f"Verdict: FAIL {scope}: " + "; ".join(report.reasons)


def _markdown(report: Report) -> str:
    if isinstance(report, InfeasibleSolveReport):
        heading = verdict_heading(report)
        return f"# {report_title(report)}\n\n## {heading}\n\n{report.message}\n"
    parts = [f"# {report_title(report)}", ""]
    if not isinstance(report, StaticsReport | StiffnessReport):
        parts += [f"## {verdict_heading(report)}", ""]
    if isinstance(report, StaticsReport | StiffnessReport):
        parts += headline_lines(report)
        parts += ["", "## Summary along the task", "", markdown_table(summary_table(report))]
    else:
        parts.append(home_line(report) + ".")
        parts.append(spring_angle_line(report))
        parts.append(method_line(report))
        parts += ["", "## Design", "", markdown_table(design_table(report)), ""]
        parts += ["## Springs over the task", "", markdown_table(spring_table(report)), ""]
        parts_table, line = part_table(report), part_line(report)
        if parts_table is not None and line is not None:
            parts += ["## Springs", "", line, "", markdown_table(parts_table), ""]
        robust = robust_lines(report)
        if robust:
            parts += ["## Robust optimum", ""] + [f"- {line}" for line in robust] + [""]
        parts += ["## Backlash margin", ""]
        parts += summary_lines(report) + limit_lines(report)
        parts += [
            "",
            "Under the worst admissible wrench:",
            "",
            markdown_table(margin_table(report)),
        ]
        if report.cases:
            parts += ["", "## Wrench cases", "", markdown_table(case_table(report))]
        parts += _bullets("Where backlash can occur", backlash_lines(report))
        parts += _bullets("Checks", extra_lines(report))
    parts += _figure_lines(report)
    parts += _bullets("Notes", report.notes)
    parts += ["", f"preloadcli {report.version}", ""]
    return "\n".join(parts)


def render_rich(report: Report, width: int | None = 120, color: bool = False) -> str:
    """The report as rich tables, for a terminal (or plain text without colour).

    ``width=None`` takes the terminal's width. What a terminal would act on (an escape sequence
    in the spec's name) is escaped in every piece of text before rich adds its own colours.
    """
    if isinstance(report, InfeasibleSolveReport):
        return terminal_safe(f"{report_title(report)}\nInfeasible: {report.message}\n")
    from rich.console import Console
    from rich.markup import escape as rich_escape
    from rich.table import Table as RichTable

    def escape(text: str) -> str:
        return rich_escape(terminal_safe(text))

    buffer = io.StringIO()
    console = Console(
        file=buffer, width=width, force_terminal=color, no_color=not color, highlight=False
    )

    def show(table: Table, title: str) -> None:
        header, rows = table
        rich_table = RichTable(title=title, title_justify="left")
        for column in header:
            rich_table.add_column(escape(column))
        for row in rows:
            rich_table.add_row(*(escape(cell) for cell in row))
        console.print(rich_table)

    console.print(f"[bold]{escape(report_title(report))}[/bold]")
    if not isinstance(report, StaticsReport | StiffnessReport):
        console.print(f"[bold]{escape(verdict_heading(report))}[/bold]")
    if isinstance(report, StaticsReport | StiffnessReport):
        for line in headline_lines(report):
            console.print(escape(line))
        show(summary_table(report), "Summary along the task")
    else:
        console.print(escape(home_line(report)))
        console.print(escape(spring_angle_line(report)))
        console.print(escape(method_line(report)))
        show(design_table(report), "Design")
        show(spring_table(report), "Springs over the task")
        parts_table, part_text = part_table(report), part_line(report)
        if parts_table is not None and part_text is not None:
            show(parts_table, "Springs")
            console.print(escape(part_text))
        show(margin_table(report), "Backlash margin (worst admissible wrench)")
        if report.cases:
            show(case_table(report), "Wrench cases")
        lines = robust_lines(report) + summary_lines(report) + limit_lines(report)
        for line in lines + backlash_lines(report) + extra_lines(report):
            console.print(escape(line))
    for note in report.notes:
        console.print(escape(f"Note: {note}"))
    return buffer.getvalue()
