"""Benchmark: a whole `preload check` of a big disk grid, start to end (issue 24, item 1).

Run:  python benchmarks/whole_check.py                    # 1e7 poses, markdown, --no-certify
      python benchmarks/whole_check.py --poses 3100000 --format json
      python benchmarks/whole_check.py --certify          # the default (certified) check too
      python benchmarks/whole_check.py --preload /work/main/.venv/bin/preload   # another tree
      python benchmarks/whole_check.py --stages           # the in-process breakdown by stage

The spec is the paper robot of specs/wei-simaan-2010-disk.yaml (its 10 mm disk at the
resolution that gives about ``--poses`` grid poses, 360 boundary samples) with two wrench
cases, checked at Table 2's preloads. It is written to a temporary folder and checked by the
real command in a fresh process: wall seconds and peak resident memory (``ru_maxrss`` of the
child, as ``/usr/bin/time -v`` reports it), best of ``--repeat`` runs.

``--stages``: the same check in this process under cProfile (the seconds of each stage: spec,
grid, kernel, crossing test, summaries, report; imports measured apart in a fresh
interpreter) and under tracemalloc (each stage's peak of numpy and Python allocations). The
grid is streamed: its stage makes only the runs of columns per row and the boundary, and the
kernel's threads make the poses chunk by chunk (numpy's ``GridPoses.fill`` or the compiled
``fill_poses``; timed apart, summed over the threads, inside the kernel's seconds).
"""

from __future__ import annotations

import argparse
import cProfile
import math
import os
import pstats
import resource
import subprocess
import sys
import tempfile
import threading
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parent.parent
PRELOADS = "0.6048,0.8102,0.9913"  # Table 2 [N m]
RADIUS = 0.01  # the disk's [m]


def whole_spec(poses: int) -> dict[str, Any]:
    """The disk spec of the paper (specs/wei-simaan-2010-disk.yaml) at about ``poses`` grid
    poses, with two wrench cases, and a pose budget that allows them."""
    spec = yaml.safe_load((ROOT / "specs" / "wei-simaan-2010-disk.yaml").read_text())
    workspace = spec["task"]["workspace"]
    workspace["resolution"] = f"{RADIUS * math.sqrt(math.pi / poses) * 1e3!r} mm"
    spec["wrench"]["cases"] = [["0 N", "0 N", "1.73 N*m"], ["1 N", "-1 N", "0.5 N*m"]]
    spec["analysis"] = {"max_poses": 3 * poses + 100_000}  # poses x cases must fit
    spec["name"] = f"whole check, {poses:.2g} poses"
    return spec


def written_spec(folder: Path, poses: int) -> Path:
    """The spec of :func:`whole_spec` as a YAML file in ``folder``."""
    path = folder / "whole.yaml"
    path.write_text(yaml.safe_dump(whole_spec(poses), sort_keys=False))
    return path


def command(preload: str, spec: Path, report_format: str, certify: bool, output: Path) -> list[str]:
    """The `preload check` command line."""
    return [
        preload, "check", str(spec), "--preloads", PRELOADS, "--format", report_format,
        "--output", str(output), *([] if certify else ["--no-certify"]),
    ]  # fmt: skip


def run_once(arguments: list[str]) -> tuple[float, float, float, int]:
    """Wall seconds, CPU seconds (user and system), peak resident MB and exit code of one run
    in a fresh process (a wrapper's RUSAGE_CHILDREN: ``ru_maxrss`` is what ``/usr/bin/time
    -v`` reports as the maximum resident set size)."""
    wrapper = (
        "import resource, subprocess, sys, time; start = time.perf_counter(); "
        "code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode; "
        "wall = time.perf_counter() - start; "
        "use = resource.getrusage(resource.RUSAGE_CHILDREN); "
        "print(wall, use.ru_utime + use.ru_stime, use.ru_maxrss / 1024, code, file=sys.stderr)"
    )
    done = subprocess.run(
        [sys.executable, "-c", wrapper, *arguments], capture_output=True, text=True, check=False
    )
    wall, cpu, peak, code = done.stderr.strip().splitlines()[-1].split()
    return float(wall), float(cpu), float(peak), int(code)


def measure_command(args: argparse.Namespace, certify: bool) -> None:
    """Print the best wall time and its peak memory of the whole command."""
    with tempfile.TemporaryDirectory() as folder:
        spec = written_spec(Path(folder), args.poses)
        output = Path(folder) / f"report.{'md' if args.format == 'markdown' else args.format}"
        arguments = command(args.preload, spec, args.format, certify, output)
        runs = [run_once(arguments) for _ in range(args.repeat)]
        wall, cpu, peak, code = min(runs)
        print(
            f"whole check {args.poses:.3g} poses, --format {args.format}"
            f"{'' if certify else ' --no-certify'}: wall {wall:.3f} s "
            f"({args.poses / wall:.3e} poses/s), CPU {cpu:.3f} s, peak {peak:.0f} MB, exit {code}"
            f" (runs, wall / CPU / peak: "
            f"{', '.join(f'{w:.2f} s / {c:.2f} s / {p:.0f} MB' for w, c, p, _ in runs)}; "
            f"load average {os.getloadavg()[0]:.1f})"
        )
        print(f"  command: {' '.join(arguments)}")


#: The stages of a check and the functions whose cumulative time is each (module, name).
STAGES = (
    ("spec (load and validate)", "preloadcli/spec/loading.py", "load_spec"),
    ("grid runs and boundary poses", "preloadcli/analysis/model.py", "task_stream_with_boundary"),
    ("kernel (check_kernel)", "preloadcli/core/kernel.py", "check_kernel"),
    ("crossing test (check_crossings)", "preloadcli/analysis/model.py", "check_crossings"),
    ("summaries (_summarise)", "preloadcli/analysis/evaluation.py", "_summarise"),
    ("boundary comparison", "preloadcli/analysis/verification.py", "_boundary_comparison"),
    ("limits (check_limits)", "preloadcli/analysis/evaluation.py", "check_limits"),
    ("report model and writing (emit)", "preloadcli/cli/render.py", "emit"),
    ("whole command (in process)", "preloadcli/cli/design.py", "body"),
)


def in_process(arguments: list[str]) -> None:
    """Run the command line in this process (its exit code ignored)."""
    from preloadcli.cli import main

    saved = sys.argv
    sys.argv = ["preload", *arguments[1:]]
    try:
        main()
    except SystemExit:
        pass
    finally:
        sys.argv = saved


#: The grid's poses made inside the kernel (its threads, which cProfile does not see).
MADE = "  of which grid poses made (threads)"


def stage_times(arguments: list[str]) -> dict[str, float]:
    """Cumulative seconds of each of :data:`STAGES` under cProfile, and the seconds the
    kernel's threads spend making the grid's poses (summed over threads: the grid is made chunk
    by chunk inside the kernel stage, by ``GridPoses.fill`` for the numpy kernel and by the
    compiled ``fill_poses`` before each call of the compiled body)."""
    from preloadcli.core import compiled_runs
    from preloadcli.core.grid_poses import GridPoses

    made = [0.0]
    lock = threading.Lock()

    def timed(function: Callable[..., Any]) -> Callable[..., Any]:
        def run(*args: Any) -> Any:
            begin = time.perf_counter()
            try:
                return function(*args)
            finally:
                with lock:
                    made[0] += time.perf_counter() - begin

        return run

    fill, rows_of = GridPoses.fill, compiled_runs._pose_rows
    profile = cProfile.Profile()
    GridPoses.fill = timed(fill)  # type: ignore[method-assign]
    compiled_runs._pose_rows = lambda poses: (  # type: ignore[assignment]
        timed(rows_of(poses)) if isinstance(poses, GridPoses) else rows_of(poses)
    )
    try:
        profile.runcall(in_process, arguments)
    finally:
        GridPoses.fill = fill  # type: ignore[method-assign]
        compiled_runs._pose_rows = rows_of
    stats = pstats.Stats(profile).stats  # type: ignore[attr-defined]
    seconds = {MADE: made[0]}
    for label, path, name in STAGES:
        seconds[label] = sum(
            row[3]
            for (file, _, function), row in stats.items()
            if function == name and file.endswith(path)
        )
    return seconds


def stage_peaks(arguments: list[str]) -> dict[str, float]:
    """Each stage's peak of traced allocations above what was held on entry [MB]
    (tracemalloc; the stages wrapped where their callers look them up)."""
    from preloadcli.analysis import evaluation, model, verification
    from preloadcli.core import kernel

    peaks: dict[str, float] = {}
    wrapped = [
        (verification, "task_stream_with_boundary", "grid runs and boundary poses"),
        (evaluation, "check_kernel", "kernel (check_kernel)"),
        (verification, "check_crossings", "crossing test (check_crossings)"),
        (evaluation, "_summarise", "summaries (_summarise)"),
        (verification, "_boundary_comparison", "boundary comparison"),
    ]
    del model, kernel
    saved = []
    for module, name, label in wrapped:
        original = getattr(module, name)
        saved.append((module, name, original))
        setattr(module, name, _traced(original, label, peaks))
    tracemalloc.start()
    try:
        in_process(arguments)
        peaks["whole command (in process)"] = tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()
        for module, name, original in saved:
            setattr(module, name, original)
    return peaks


def _traced(function: Callable[..., Any], label: str, peaks: dict[str, float]) -> Any:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        before = tracemalloc.get_traced_memory()[0]
        tracemalloc.reset_peak()
        try:
            return function(*args, **kwargs)
        finally:
            peaks[label] = (tracemalloc.get_traced_memory()[1] - before) / 2**20

    return wrapper


def import_seconds(arguments: list[str]) -> dict[str, float]:
    """Seconds of the command's imports in a fresh interpreter (``python -X importtime``):
    all of them, and those of numba and matplotlib."""
    python = str(Path(arguments[0]).with_name("python"))
    done = subprocess.run(
        [python, "-X", "importtime", "-m", "preloadcli", *arguments[1:]],
        capture_output=True,
        text=True,
        check=False,
    )
    seconds = {"all": 0.0, "numba": 0.0, "matplotlib": 0.0}
    for text in done.stderr.splitlines():
        if not text.startswith("import time:") or "|" not in text:
            continue
        _, cumulative, name = text.removeprefix("import time:").split("|")
        if not cumulative.strip().isdigit() or name.startswith("  "):
            continue  # the header, or a nested import (counted in its parent)
        top = name.strip().split(".")[0]
        seconds["all"] += int(cumulative) * 1e-6
        if top in seconds:
            seconds[top] += int(cumulative) * 1e-6
    return seconds


def measure_stages(args: argparse.Namespace, certify: bool) -> None:
    """Print the in-process breakdown by stage."""
    with tempfile.TemporaryDirectory() as folder:
        spec = written_spec(Path(folder), args.poses)
        output = Path(folder) / "report.out"
        arguments = command("preload", spec, args.format, certify, output)
        in_process(arguments)  # warm: imports, numba's cache
        seconds = stage_times(arguments)
        peaks = stage_peaks(arguments)
        imports = import_seconds(command(args.preload, spec, args.format, certify, output))
    print(f"stages of the check ({args.poses:.3g} poses, --format {args.format}):")
    print(
        f"  {'imports (fresh process)':<34}{imports['all']:>8.3f} s (numba "
        f"{imports['numba']:.3f} s, matplotlib {imports['matplotlib']:.3f} s)"
    )
    for label in [label for label, _, _ in STAGES[:3]] + [MADE] + [s[0] for s in STAGES[3:]]:
        peak = peaks.get(label)
        extra = "" if peak is None else f"{peak:>9.0f} MB traced peak"
        print(f"  {label:<34}{seconds[label]:>8.3f} s{extra}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"  (this process's peak {peak:.0f} MB)")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--poses", type=int, default=10_000_000)
    parser.add_argument("--format", default="markdown", choices=["markdown", "json", "text"])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--certify", action="store_true", help="also the default, certified check")
    parser.add_argument("--stages", action="store_true", help="the in-process breakdown")
    parser.add_argument(
        "--preload",
        default=str(Path(sys.executable).with_name("preload")),
        help="the preload executable to measure (default: this interpreter's)",
    )
    args = parser.parse_args()
    os.environ.setdefault("PYTHONHASHSEED", "0")
    measure_command(args, certify=False)
    if args.certify:
        measure_command(args, certify=True)
    if args.stages:
        measure_stages(args, certify=False)


if __name__ == "__main__":
    main()
