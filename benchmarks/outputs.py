"""Benchmark: output cliffs (issue 16, item 2), before and after, measured side by side in one run.

Run:  python benchmarks/outputs.py                       # 3e6-row margin map, 0.95e6-pose report
      python benchmarks/outputs.py --rows 300000 --grid 100000 --repeat 1     # quicker

Prints, best of ``--repeat``:

1. ``check --map FILE``: the margin map of a real check of a disk workspace of about ``--rows``
   grid poses, written to a file by the previous writer (``numpy.savetxt``, ``%.9g``) and by
   the vectorised CSV writer (``% .8e``, :mod:`preloadcli.reports.tables`), and as ``.npz``;
   rows per second, seconds and file sizes, and the speed-up (target: at least 5).
2. The JSON report of checks of ``--grid``/100, ``--grid``/10 and ``--grid`` grid poses (just
   under the JSON margin map's limit of 1e6 at the default): the previous ``json.dumps(...,
   indent=2)`` beside the compact arrays of :func:`preloadcli.reports.output.to_json`, and the
   Markdown report of the same check; bytes and microseconds per grid pose (constant when the
   cost grows smoothly with the task).
"""

from __future__ import annotations

import argparse
import io
import json
import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from robust_solve import workspace_spec

from preloadcli.analysis import CheckResult, DesignPreloads, check
from preloadcli.reports.convert import check_report, margin_map_table
from preloadcli.reports.markdown import render_markdown
from preloadcli.reports.output import open_atomic, to_json, write_atomic
from preloadcli.reports.tables import csv_chunks, write_npz
from preloadcli.spec import spec_from_dict

#: Table 2 of the paper [N m]: the design checked.
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])


def disk_check(poses: int) -> CheckResult:
    """A check of the Sec. 6.2 robot's Table 2 design over a 10 mm disk of about ``poses``
    grid poses (the spec of ``robust_solve.py``), its per-pose forces kept (as ``--map``
    keeps them) whatever its size."""
    design = DesignPreloads(TABLE_2, np.array([0.01, 0.0, 0.0]), "Table 2")
    return check(spec_from_dict(workspace_spec(poses)), design, per_pose=True)


def best(work: Callable[[], object], repeat: int) -> float:
    """The least wall time of ``repeat`` runs of ``work`` [s]."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def savetxt_map(result: CheckResult, path: Path) -> None:
    """The previous ``--map`` writer: the same table through ``numpy.savetxt`` (``%.9g``)."""
    table = margin_map_table(result)
    buffer = io.StringIO()
    np.savetxt(buffer, table.rows, delimiter=",", fmt="%.9g")
    write_atomic(path, ",".join(table.header) + "\n" + buffer.getvalue(), "--map")


def vectorised_map(result: CheckResult, path: Path) -> None:
    write_atomic(path, csv_chunks(margin_map_table(result)), "--map")


def npz_map(result: CheckResult, path: Path) -> None:
    with open_atomic(path, "--map") as stream:
        write_npz(stream, margin_map_table(result).arrays)


def previous_json(result: CheckResult) -> str:
    """The previous JSON writer: every number on its own indented line."""
    report = check_report(result)
    return json.dumps(report.model_dump(mode="json"), indent=2, allow_nan=False) + "\n"


def compact_json(result: CheckResult) -> str:
    return to_json(check_report(result))


def markdown(result: CheckResult) -> str:
    return render_markdown(check_report(result))


def map_table(rows: int, repeat: int, folder: Path) -> None:
    result = disk_check(rows)
    count = result.grid_size
    print(f"--map of a check of {count:,} grid poses (best of {repeat}):")
    print(f"{'writer':<34}{'seconds':>9}{'rows/s':>12}{'MB':>9}")
    seconds = {}
    for label, writer, name in (
        ("np.savetxt %.9g CSV (before)", savetxt_map, "before.csv"),
        ("vectorised % .8e CSV (after)", vectorised_map, "after.csv"),
        ("NPZ arrays (after)", npz_map, "after.npz"),
    ):
        path = folder / name
        seconds[name] = best(lambda: writer(result, path), repeat)  # noqa: B023
        size = path.stat().st_size / 1e6
        print(f"{label:<34}{seconds[name]:>9.3f}{count / seconds[name]:>12.3e}{size:>9.1f}")
        if name != "after.npz":
            path.unlink()
    print(f"speed-up of the CSV writer: {seconds['before.csv'] / seconds['after.csv']:.1f} x")


def report_table(grid: int, repeat: int) -> None:
    print(f"\nJSON and Markdown reports of checks (best of {repeat}):")
    print(
        f"{'grid poses':>11}{'check s':>9}{'before s':>10}{'after s':>9}{'md s':>8}"
        f"{'before MB':>11}{'after MB':>10}{'before B/pose':>15}{'after B/pose':>14}"
        f"{'before us/pose':>16}{'after us/pose':>15}"
    )
    for poses in (grid // 100, grid // 10, grid):
        start = time.perf_counter()
        result = disk_check(poses)
        checked = time.perf_counter() - start
        n = result.grid_size
        before_text, after_text = previous_json(result), compact_json(result)
        assert json.loads(before_text) == json.loads(after_text)  # the same document
        before = best(lambda: previous_json(result), repeat)  # noqa: B023
        after = best(lambda: compact_json(result), repeat)  # noqa: B023
        md = best(lambda: markdown(result), repeat)  # noqa: B023
        sizes = len(before_text.encode()), len(after_text.encode())
        print(
            f"{n:>11,}{checked:>9.3f}{before:>10.3f}{after:>9.3f}{md:>8.3f}"
            f"{sizes[0] / 1e6:>11.1f}{sizes[1] / 1e6:>10.1f}{sizes[0] / n:>15.1f}"
            f"{sizes[1] / n:>14.1f}{before / n * 1e6:>16.2f}{after / n * 1e6:>15.2f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=3_000_000, help="margin map rows")
    parser.add_argument("--grid", type=int, default=950_000, help="largest JSON report grid")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument(
        "--quick", action="store_true", help="a smoke run: 20000 rows and grid poses, once"
    )
    args = parser.parse_args()
    if args.quick:
        args.rows, args.grid, args.repeat = 20_000, 20_000, 1
    print(f"machine: {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as folder:
        map_table(args.rows, args.repeat, Path(folder))
    report_table(args.grid, args.repeat)


if __name__ == "__main__":
    main()
