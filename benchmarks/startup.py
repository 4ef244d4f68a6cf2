"""Benchmark: ``preload solve SPEC`` start to end, and where its time goes (issue 24).

Run:  python benchmarks/startup.py                      # the paper's path, 5 runs
      python benchmarks/startup.py --runs 3 --spec specs/wei-simaan-2010-disk.yaml -o x.json

Prints, over ``--runs`` fresh processes each (best and median; wall and CPU, user + system,
seconds: the machine is shared and wall time is noisy):

1. the whole command, ``preload solve SPEC`` (a text report on a pipe, or ``-o FILE``), beside
   a bare interpreter (``python -c pass``), the floor of every command;
2. the command's stages (benchmarks/solve_stages.py, one fresh interpreter a run): the
   libraries (numpy, pydantic, typer, yaml), the command line, the spec's models, loading the
   spec, the report models, the analysis's modules, the solve, the certifier and the report;
   the median of each, and its share of the stages' CPU time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from solve_stages import STAGES

ROOT = Path(__file__).resolve().parent.parent
PATH_SPEC = ROOT / "specs" / "wei-simaan-2010-path.yaml"


def environment() -> dict[str, str]:
    """This environment with the repository first on the import path."""
    paths = [str(ROOT), *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(paths)}


def process(command: list[str]) -> tuple[float, float, float]:
    """One run of ``command``: its wall and CPU (user + system) seconds and its peak MB; its
    output goes nowhere (not a terminal, as on a pipe)."""
    start = time.perf_counter()
    child = subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=ROOT,
        env=environment(),
    )
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode:
        raise RuntimeError(f"{' '.join(command)}: exit {child.returncode}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024  # KiB on Linux


def preload_command() -> list[str]:
    """The installed ``preload`` script next to this interpreter, else ``python -m``."""
    script = Path(sys.executable).parent / "preload"
    return [str(script)] if script.exists() else [sys.executable, "-m", "preloadcli"]


@dataclass(frozen=True)
class Startup:
    """The figures of :func:`measure` [s]: best and median of the runs."""

    command: list[str]
    runs: int
    wall: tuple[float, float]
    cpu: tuple[float, float]
    peak_mb: float
    python_wall: tuple[float, float]
    python_cpu: tuple[float, float]
    stages: dict[str, tuple[float, float]]
    """Each stage's median wall and CPU seconds."""

    def lines(self) -> list[str]:
        """The figures as text: the command, the bare interpreter, then a table of the stages
        (median wall and CPU seconds, the share of the stages' CPU time)."""
        cpu = sum(seconds for _, seconds in self.stages.values())
        found = [
            f"command: {' '.join(self.command)}",
            f"whole command, {self.runs} runs: wall best {self.wall[0]:.3f} s, median "
            f"{self.wall[1]:.3f} s; CPU best {self.cpu[0]:.3f} s, median {self.cpu[1]:.3f} s; "
            f"peak {self.peak_mb:.0f} MB",
            f"python -c pass: wall best {self.python_wall[0]:.3f} s, CPU best "
            f"{self.python_cpu[0]:.3f} s",
            f"{'stage (median)':<20}{'wall s':>8}{'CPU s':>8}{'CPU share':>11}",
        ]
        found += [
            f"{name:<20}{wall:>8.3f}{seconds:>8.3f}{100 * seconds / cpu:>10.0f}%"
            for name, (wall, seconds) in self.stages.items()
        ]
        wall = sum(seconds for seconds, _ in self.stages.values())
        found.append(f"{'stages, sum':<20}{wall:>8.3f}{cpu:>8.3f}")
        return found


def measure(spec: Path, output: Path | None, runs: int) -> Startup:
    """The whole command, a bare interpreter and the stages, ``runs`` fresh processes each."""
    written = [] if output is None else [str(output)]
    command = [*preload_command(), "solve", str(spec), *(["-o", *written] if written else [])]
    whole = [process(command) for _ in range(runs)]
    bare = [process([sys.executable, "-c", "pass"]) for _ in range(runs)]
    staged = []
    for _ in range(runs):
        done = subprocess.run(
            [sys.executable, str(Path(__file__).with_name("solve_stages.py")), str(spec)] + written,
            capture_output=True,
            text=True,
            check=True,
            cwd=ROOT,
            env=environment(),
        )
        staged.append(json.loads(done.stdout.strip().splitlines()[-1]))

    def summary(rows: list[tuple[float, float, float]], index: int) -> tuple[float, float]:
        values = [row[index] for row in rows]
        return min(values), statistics.median(values)

    return Startup(
        command=command,
        runs=runs,
        wall=summary(whole, 0),
        cpu=summary(whole, 1),
        peak_mb=max(row[2] for row in whole),
        python_wall=summary(bare, 0),
        python_cpu=summary(bare, 1),
        stages={
            name: (
                statistics.median(run[name][0] for run in staged),
                statistics.median(run[name][1] for run in staged),
            )
            for name in STAGES
        },
    )


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--spec", type=Path, default=PATH_SPEC)
    parser.add_argument("-o", "--output", type=Path, help="the report's file (default: a pipe)")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    for text in measure(args.spec, args.output, args.runs).lines():
        print(text)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
