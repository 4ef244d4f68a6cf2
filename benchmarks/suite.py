"""Benchmark: the whole test suite, as CI runs it (issue 24, item 3).

Run:  python benchmarks/suite.py                 # python -m pytest, as .ci/run does
      python benchmarks/suite.py -- -n0          # one process (pytest-xdist off)
      python benchmarks/suite.py -- tests/core   # any pytest arguments after --

Runs ``python -m pytest -q`` (the project's options: ``-n auto``, deselecting ``slow``) in a
fresh process and prints its wall and CPU seconds (user + system of pytest and its workers),
the peak resident memory of its largest process, its failed tests, the counts of its summary
line (passed, skipped, ...) and the machine's load before and after (the suite's time is only
comparable on an idle machine).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The summary line's counts, e.g. "2011 passed, 1 skipped, 2 deselected, 1 xfailed in 884.69s".
COUNT = re.compile(r"(\d+) (passed|failed|skipped|deselected|xfailed|xpassed|errors?|warnings?)")


#: A line of pytest's ``--durations`` report, e.g. "12.31s call     tests/e2e/test_x.py::test_y".
DURATION = re.compile(r"^\s*([0-9.]+)s (setup|call|teardown)\s+(\S+?)::")


def durations(lines: list[str]) -> dict[str, float]:
    """Seconds per test file (setup, call and teardown summed over its tests; phases of 0.05 s
    or more, as pytest reports them), slowest first."""
    files: dict[str, float] = {}
    for text in lines:
        found = DURATION.match(text)
        if found:
            files[found[3]] = files.get(found[3], 0.0) + float(found[1])
    return dict(sorted(files.items(), key=lambda item: -item[1]))


def slowest(figures: dict[str, object], count: int = 8) -> str:
    """What the suite's time is made of: the summed seconds of its tests, those of its test
    folders, and its slowest files with their share of the sum."""
    files: dict[str, float] = figures["durations"]  # type: ignore[assignment]
    total = sum(files.values())
    folders: dict[str, float] = {}
    for name, seconds in files.items():
        folder = str(Path(name).parent)
        folders[folder] = folders.get(folder, 0.0) + seconds
    top = sorted(folders.items(), key=lambda item: -item[1])
    return (
        f"tests' summed seconds {total:.0f} (summed over the workers); by folder: "
        + ", ".join(f"{name} {seconds:.0f} s" for name, seconds in top)
        + "; slowest files: "
        + ", ".join(
            f"{Path(name).name} {seconds:.0f} s ({100 * seconds / total:.0f}%)"
            for name, seconds in list(files.items())[:count]
        )
    )


def run_suite(arguments: list[str]) -> dict[str, object]:
    """Run pytest once; its figures (wall and CPU seconds, peak MB, counts, exit code)."""
    load_before = os.getloadavg()[0]
    start = time.perf_counter()
    with tempfile.TemporaryFile("w+") as output:
        child = subprocess.Popen(
            [
                *(sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"),
                *("--durations=0", "--durations-min=0.05", *arguments),
            ],
            stdout=output,
            stderr=subprocess.STDOUT,
            cwd=ROOT,
        )
        # this child's usage alone (and its workers'), not every child this process waited for
        _, status, usage = os.wait4(child.pid, 0)
        wall = time.perf_counter() - start
        output.seek(0)
        lines = output.read().strip().splitlines()
    summary = lines[-1] if lines else ""
    counts = {kind: int(n) for n, kind in COUNT.findall(summary)}
    return {
        "exit": os.waitstatus_to_exitcode(status),
        "seconds": wall,
        "cpu_seconds": usage.ru_utime + usage.ru_stime,
        "peak_mb": usage.ru_maxrss / 1024,  # KiB on Linux
        "counts": counts,
        "summary": summary,
        "failures": [text for text in lines if text.startswith(("FAILED ", "ERROR "))],
        "durations": durations(lines),
        "load_before": load_before,
        "load_after": os.getloadavg()[0],
    }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("pytest_args", nargs="*", help="after --: passed to pytest")
    args = parser.parse_args()
    figures = run_suite(args.pytest_args)
    print(f"whole test suite: {figures['seconds']:.1f} s wall, {figures['cpu_seconds']:.1f} s CPU, "
          f"peak {figures['peak_mb']:.0f} MB, exit {figures['exit']}")  # fmt: skip
    for text in figures["failures"]:
        print(text)
    print(f"summary: {figures['summary']}")
    if figures["durations"]:
        print(slowest(figures))
    print(
        f"machine: {os.cpu_count()} cores, load average {figures['load_before']:.2f} before, "
        f"{figures['load_after']:.2f} after"
    )


if __name__ == "__main__":
    main()
