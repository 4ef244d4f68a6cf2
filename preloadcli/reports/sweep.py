"""The sweep and synthesis reports rendered: tables (text, Markdown), CSV and Parquet.

Every rendering reads the report model that the JSON report serialises
(:class:`~preloadcli.reports.models.SweepReport`,
:class:`~preloadcli.reports.models.SynthesisReport`), so the table, the JSON and the CSV say the
same. The tables list the designs best first (the report's ``ranking``), the varied values in
the units they were given in; CSV and Parquet keep the JSON's factorial order and SI units, one
column per field (``preload_1`` ... for triples).
Parquet needs pyarrow (``pip install 'preloadcli[parquet]'``); without it, it is refused
before the sweep runs.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from preloadcli.errors import SpecError
from preloadcli.reports.models import DesignRow, SweepReport, SynthesisReport
from preloadcli.spec.parameters import display_factor
from preloadcli.spec.text import printable

__all__ = [
    "PARQUET_HINT",
    "best_spec_yaml",
    "render_sweep",
    "render_synthesis",
    "require_pyarrow",
    "sweep_columns",
    "sweep_csv",
    "write_parquet",
]

#: How to install the Parquet writer; said by every error about it.
PARQUET_HINT = "pip install 'preloadcli[parquet]'"


#: Table headers of the objectives without a column of their own.
_OBJECTIVE_COLUMNS = {
    "max_torque": "max preload [N m]",
    "sum": "preload sum [N m]",
    "spi1": "SPI 1 min",
    "spi2": "SPI 2 min",
    "spi3": "SPI 3 min",
    "spi4": "SPI 4 min",
}


def _cell(text: str, markdown: bool) -> str:
    shown = printable(text)
    return shown.replace("|", "\\|") if markdown else shown


def _number(value: float | None, digits: str = ".4g") -> str:
    return "-" if value is None else format(value, digits)


def _value_text(value: Any, unit: str) -> str:
    """A varied value in the unit it was given in (SI numbers as they are)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    if not unit:
        return format(value, ".6g")
    return format(value / display_factor(unit), ".6g")


def _verdict(row: DesignRow, scope: str) -> str:
    """``pass`` or ``fail: why``, ``(sampled)`` after it for a sampled verdict (--no-certify)."""
    label = " (sampled)" if scope == "sampled" and row.preloads is not None else ""
    if row.passed:
        return f"pass{label}"
    return f"fail{label}: {row.failure.value}" if row.failure is not None else f"fail{label}"


def _table(header: list[str], rows: list[list[str]], markdown: bool) -> str:
    if markdown:
        lines = ["| " + " | ".join(_cell(c, True) for c in header) + " |"]
        lines.append("|" + "|".join("---" for _ in header) + "|")
        lines += ["| " + " | ".join(_cell(c, True) for c in row) + " |" for row in rows]
        return "\n".join(lines)
    cells = [[_cell(c, False) for c in row] for row in [header, *rows]]
    widths = [max(len(row[i]) for row in cells) for i in range(len(header))]
    return "\n".join(
        "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in cells
    )


def _design_columns(rows: Sequence[DesignRow]) -> tuple[list[str], bool]:
    spi = any(row.spi_min is not None for row in rows)
    unit = next((row.effort_unit for row in rows if row.effort_unit), "N")
    header = [
        "verdict",
        "energy [J]",
        "preloads [N m]",
        "max spring torque [N m]",
        "max travel [deg]",
        f"min margin [{unit}]",
    ]
    if spi:
        header += ["SPI 1-4 min"]
    return header, spi


def _design_cells(row: DesignRow, spi: bool, scope: str) -> list[str]:
    preloads = "-" if row.preloads is None else ", ".join(f"{v:.4f}" for v in row.preloads)
    cells = [
        _verdict(row, scope),
        _number(row.energy),
        preloads,
        _number(row.max_spring_torque),
        _number(row.max_spring_travel_deg, ".3g"),
        _number(row.min_margin),
    ]
    if spi:
        cells.append("-" if row.spi_min is None else ", ".join(f"{v:.3g}" for v in row.spi_min))
    return cells


def _figure_lines(figures: list[str] | None, markdown: bool) -> list[str]:
    if not figures:
        return []
    if not markdown:
        return ["Figures: " + ", ".join(printable(path) for path in figures), ""]
    from preloadcli.reports.captions import figure_caption

    lines = ["## Figures", ""]
    for path in figures:
        lines += [f"![{figure_caption(path)}]({printable(path)})", ""]
    return lines


def render_sweep(report: SweepReport, *, markdown: bool = False) -> str:
    """The sweep as a table, best design first, and its totals and notes."""
    name = printable(report.name or "unnamed spec")
    totals = report.totals
    keys = [(p.key, p.unit) for p in report.parameters]
    header = ["rank", *(f"{key} [{unit}]" if unit else key for key, unit in keys)]
    extra = report.objective.value not in ("energy", "margin")  # else a column of its own
    if extra:
        header.append(_OBJECTIVE_COLUMNS.get(report.objective.value, report.objective.value))
    design_header, spi = _design_columns(report.rows)
    header += design_header
    by_index = {row.index: row for row in report.rows}
    rows = []
    for rank, index in enumerate(report.ranking, start=1):
        row = by_index[index]
        values = [_value_text(row.values[key], unit) for key, unit in keys]
        objective = [_number(row.objective)] if extra else []
        rows.append(
            [str(rank), *values, *objective, *_design_cells(row, spi, report.verdict_scope)]
        )
    direction = "largest" if report.objective.maximised else "least"
    failures = ", ".join(f"{count} {why}" for why, count in totals.failures.items())
    summary = (
        (
            f"{totals.finished} of {totals.designs} designs"
            if not report.complete
            else f"{totals.designs} designs"
        )
        + f": {totals.passed} pass, {totals.failed} fail"
        + (f" ({failures})" if failures else "")
    )
    best = by_index[report.best] if report.best is not None else None
    if best is None:
        headline = "No design passes."
    else:
        chosen = ", ".join(
            f"{key} = {_value_text(best.values[key], unit)}{' ' + unit if unit else ''}"
            for key, unit in keys
        )
        headline = f"Best by {report.objective} ({direction} first): {chosen}."
    scope = "verdicts at the sampled poses" if report.verdict_scope == "sampled" else "certified"
    lines = [f"# preload sweep: {name}", ""] if markdown else [f"preload sweep: {name}"]
    lines += [
        f"{summary}; {report.method} method, {scope}; ranked by {report.objective}.",
        headline,
        "",
        _table(header, rows, markdown),
        "",
    ]
    failed = [by_index[i] for i in report.ranking if not by_index[i].passed]
    if failed:
        lines += ["## Why designs fail", ""] if markdown else ["Why designs fail:"]
        for row in failed:
            shown = ", ".join(_value_text(row.values[key], unit) for key, unit in keys)
            lines.append(f"- design {row.index} ({shown}): {printable(row.message)}")
        lines.append("")
    lines += _figure_lines(report.figures, markdown)
    if markdown:
        lines += ["## Notes", ""]
    lines += [f"{'- ' if markdown else 'Note: '}{printable(note)}" for note in report.notes]
    return "\n".join(lines) + "\n"


def sweep_columns(report: SweepReport) -> tuple[list[str], list[list[Any]]]:
    """The rows as flat columns in factorial order, SI units (for CSV and Parquet)."""
    keys = [p.key for p in report.parameters]
    names = ["index", *keys, "passed", "failure", "objective", "energy", "max_torque"]
    names += ["preload_sum", "preload_1", "preload_2", "preload_3"]
    names += ["assembly_angle_1_deg", "assembly_angle_2_deg", "assembly_angle_3_deg"]
    names += ["home_x", "home_y", "home_theta", "max_spring_torque", "max_spring_travel_deg"]
    names += ["min_margin", "spi1_min", "spi2_min", "spi3_min", "spi4_min", "certified"]
    names += ["message"]

    def three(values: Sequence[float] | None, count: int = 3) -> list[Any]:
        """``count`` cells: fewer springs' values and empty ones after them."""
        given = [] if values is None else list(values)
        return given + [None] * (count - len(given))

    table: list[list[Any]] = []
    for row in report.rows:
        values = [row.values[key] for key in keys]
        table.append(
            [row.index, *values, row.passed]
            + [None if row.failure is None else row.failure.value, row.objective, row.energy]
            + [row.max_torque, row.preload_sum, *three(row.preloads)]
            + [*three(row.assembly_angles_deg), *three(row.home_pose)]
            + [row.max_spring_torque, row.max_spring_travel_deg, row.min_margin]
            + [*three(row.spi_min, 4), row.certified, row.message]
        )
    return names, table


def _csv_value(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if isinstance(value, list | dict):
        import json

        return json.dumps(value)
    return value


def sweep_csv(report: SweepReport) -> str:
    """The rows as CSV: a header of field names (SI units), then one line per design."""
    names, table = sweep_columns(report)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(names)
    for row in table:
        writer.writerow([_csv_value(value) for value in row])
    return buffer.getvalue()


def require_pyarrow() -> None:
    """Raise SpecError with the install hint unless pyarrow can be imported."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        raise SpecError(
            f"Parquet output needs pyarrow, which is not installed; install it with "
            f"{PARQUET_HINT}, or write CSV or JSON"
        ) from None


def write_parquet(report: SweepReport, path: Path) -> None:
    """Write the rows as a Parquet file (see :func:`sweep_columns`), whole or not at all."""
    require_pyarrow()
    import json

    import pyarrow as pa
    import pyarrow.parquet as pq

    from preloadcli.reports.output import atomic_path

    names, table = sweep_columns(report)
    columns: dict[str, list[Any]] = {name: [] for name in names}
    for row in table:
        for name, value in zip(names, row, strict=True):
            plain = isinstance(value, str | bool | int | float) or value is None
            columns[name].append(value if plain else json.dumps(value))
    with atomic_path(path) as temporary:
        pq.write_table(pa.table(columns), temporary)


def render_synthesis(report: SynthesisReport, *, markdown: bool = False) -> str:
    """The synthesis: the best design, its values, and the history."""
    name = printable(report.name or "unnamed spec")
    best = report.best
    units = {free.key: free.unit for free in report.free}
    values = ", ".join(
        f"{key} = {_value_text(value, units[key])}{' ' + units[key] if units[key] else ''}"
        for key, value in best.values.items()
    )
    direction = "maximised" if report.objective.maximised else "minimised"
    lines = [f"# preload synthesize: {name}", ""] if markdown else [f"preload synthesize: {name}"]
    reason = f"{_verdict(best, report.verdict_scope)}: {printable(best.message)}"
    verdict = "passes" if best.passed else f"does not pass ({reason})"
    if best.passed and report.verdict_scope == "sampled":
        verdict += " at the sampled poses (--no-certify)"
    lines += [
        f"Best design ({report.objective} {direction}, {report.method} method, "
        f"{report.evaluations} designs evaluated): {values}; {report.objective} = "
        f"{_number(best.objective, '.6g')}; it {verdict}.",
        "",
    ]
    header, spi = _design_columns([best])
    lines += [_table(header, [_design_cells(best, spi, report.verdict_scope)], markdown), ""]
    bounds = ", ".join(
        f"{free.key} in [{_value_text(free.low, free.unit)}, {_value_text(free.high, free.unit)}]"
        f"{' ' + free.unit if free.unit else ''}"
        for free in report.free
    )
    lines += [
        f"Search: {report.optimiser}; seed {report.seed}, {report.population} designs per "
        f"generation, at most {report.generations} generations; {bounds}. "
        f"{'Converged' if report.converged else 'Stopped'}: {printable(report.message)}",
        "",
    ]
    keys = list(units)
    history_header = ["generation", "evaluations", "passing", "best score"]
    history_header += [f"{key} [{units[key]}]" if units[key] else key for key in keys]
    history_rows = [
        [
            str(g.generation),
            str(g.evaluations),
            str(g.passing),
            format(g.best_score, ".6g"),
            *(_value_text(g.best_values[key], units[key]) for key in keys),
        ]
        for g in report.history
    ]
    lines += ["## Convergence", ""] if markdown else ["Convergence:"]
    lines += [_table(history_header, history_rows, markdown), ""]
    lines += _figure_lines(report.figures, markdown)
    if markdown:
        lines += ["## Notes", ""]
    lines += [f"{'- ' if markdown else 'Note: '}{printable(note)}" for note in report.notes]
    return "\n".join(lines) + "\n"


def best_spec_yaml(report: SynthesisReport, source: str | None = None) -> str:
    """The best design of a synthesis as a spec file, with a header saying where it came from;
    ``preload solve`` of it reproduces the design.

    Parameters
    ----------
    report : SynthesisReport
        The synthesis.
    source : str, optional
        The text of the spec file the synthesis started from. Where given, the best spec is that
        text with the free values (and the method and objective the search used, where they
        differ) replaced in place, in the unit their bounds were given in, each marked with a
        comment ``# synthesize: was OLD``; the layout, the comments and the units of the rest
        are kept. Without it, or where a value is not written in it (a default, one value of
        several written as one) or the edited text would not reproduce the design exactly: the
        spec as understood, every quantity a bare SI number.
    """
    import yaml

    spec = report.best.spec
    if spec is None:
        raise SpecError("the best design has no valid spec")
    values = ", ".join(f"{key} = {value!r}" for key, value in report.best.values.items())
    again = "" if report.verdict_scope == "certified" else " --no-certify"
    header = [
        f"# The best design of preload synthesize ({report.objective}, {report.method} method, "
        f"seed {report.seed}):",
        f"#   {values} (SI)",
        f"#   {report.objective} = {_number(report.best.objective, '.10g')}; "
        f"{'passes' if report.best.passed else 'does not pass'}",
        f"# Solve it again: preload solve THIS_FILE{again}",
    ]
    edited = None if source is None else _edited_spec(report, source)
    if edited is not None:
        header.append("# The spec as written, the changed values marked '# synthesize: was ...'.")
        return "\n".join(printable(line) for line in header) + "\n" + edited
    header.append("# Every quantity is a number in SI units (m, rad, N, N m, N m/rad).")
    body = yaml.safe_dump(
        spec.model_dump(mode="json", exclude_none=True), sort_keys=False, allow_unicode=True
    )
    return "\n".join(printable(line) for line in header) + "\n" + body


def _quantity_text(value: Any, unit: str) -> str:
    """``value`` [SI] in ``unit``, with the fewest digits that read back as exactly ``value``
    (as the spec reads a quantity: the number times the unit's factor); else the SI number."""
    if not unit or not isinstance(value, float):
        return repr(value)
    factor = display_factor(unit)
    for digits in range(6, 18):
        number = format(value / factor, f".{digits}g")
        if float(number) * factor == value:
            return f"{number} {unit}"
    return repr(value)


def _yaml_nodes(root: Any, path: Sequence[str | int]) -> list[Any]:
    """The YAML nodes (of :func:`yaml.compose`) at a dotted key's path; ``*`` is every item."""
    import yaml

    nodes = [root]
    for segment in path:
        found = []
        for node in nodes:
            if isinstance(node, yaml.MappingNode):
                found += [v for k, v in node.value if getattr(k, "value", None) == segment]
            elif isinstance(node, yaml.SequenceNode):
                if segment == "*":
                    found += list(node.value)
                elif isinstance(segment, int) and 0 <= segment < len(node.value):
                    found.append(node.value[segment])
        nodes = found
    return nodes


def _edited_spec(report: SynthesisReport, source: str) -> str | None:
    """The source text with the best design's values written in, or None where that cannot be
    done faithfully (see :func:`best_spec_yaml`)."""
    import yaml

    from preloadcli.spec import spec_from_dict
    from preloadcli.spec.parameters import parse_key

    best = report.best.spec
    assert best is not None
    try:
        root = yaml.compose(source)
    except yaml.YAMLError:
        return None
    if not isinstance(root, yaml.MappingNode):
        return None
    edits: list[tuple[int, int, str]] = []  # (start, end, new text) in the source
    for free in report.free:
        nodes = _yaml_nodes(root, parse_key(free.key))
        if not nodes or not all(
            isinstance(node, yaml.ScalarNode | yaml.SequenceNode) for node in nodes
        ):
            return None
        text = _quantity_text(report.best.values[free.key], free.unit)
        edits += [(node.start_mark.index, node.end_mark.index, text) for node in nodes]
    appended = []
    for name in ("method", "objective"):
        value = getattr(best, name)
        if value == getattr(report.spec, name):
            continue
        nodes = _yaml_nodes(root, (name,))
        if nodes:
            edits += [(node.start_mark.index, node.end_mark.index, value.value) for node in nodes]
        else:
            appended.append(f"{name}: {value.value}  # synthesize: the search's {name}")
    if len({start for start, _, _ in edits}) != len(edits):
        return None
    text = source
    for start, end, new in sorted(edits, reverse=True):  # from the end: positions stay valid
        old = text[start:end]
        text = text[:start] + new + text[end:]
        after = start + len(new)
        line_end = text.find("\n", after)
        line_end = len(text) if line_end < 0 else line_end
        note = f"synthesize: was {' '.join(old.split())}"
        comment = text.find("#", after, line_end)
        if comment >= 0:  # the line's comment, kept after the mark
            rest = text[comment + 1 :].lstrip(" ")
            text = text[:comment] + f"# {note}; " + rest
        else:
            text = text[:line_end] + f"  # {note}" + text[line_end:]
    if appended:
        text = text.rstrip("\n") + "\n" + "\n".join(appended) + "\n"
    try:
        again = spec_from_dict(yaml.safe_load(text)).spec
    except (SpecError, yaml.YAMLError):
        return None
    if again.model_dump(mode="json") != best.model_dump(mode="json"):
        return None  # not the design to the last bit: the SI dump is
    return text
