"""The benchmark suite (issues 8 and 16): one entry point, one table.

Run:  python benchmarks/run.py                          # the whole table (about 20 minutes)
      python benchmarks/run.py --rows certifier startup  # some groups of rows only
      python benchmarks/run.py --quick --sizes 2000 --robust-poses 2000 --grid-poses 2000 \\
          --certify circle                              # tiny, as the tests run it

The groups (``--rows``): ``kernels``, ``commands`` (the whole ``preload check``), ``solves``,
``certifier``, ``startup``, ``suite``. Where a row misses its target, the lines under it say
what its time is made of (the stages of the check, the certifier's set-up, branch and bound,
enclosures and tapes, the start-up's stages, the suite's slowest files).

Every figure of issue 16, each beside its baseline measured in the same run, each row in a
fresh interpreter so that its peak resident memory is its own:

- the check kernel (``check_kernel`` on a disk grid at one orientation), numpy and the compiled
  (numba) kernel at each ``--sizes``; the numpy kernel's baseline is the per-pose reference
  (benchmarks/reference.py), the compiled kernel's is the numpy kernel at the same size;
- the compiled kernel's start-up in a fresh process (numba's import and its on-disk cache) and
  its first compilation (an empty cache), and the break-even that start-up gives
  (``preloadcli.core.compiled_kernel.BREAK_EVEN`` is the rule used);
- a whole ``check`` (spec to result, grid included, the kernel chosen automatically) at the
  largest size;
- the whole ``preload check`` command in a fresh process (benchmarks/whole_check.py: the disk
  spec with two cases, ``--no-certify``): Markdown at the largest size, JSON at
  ``--grid-poses``; wall seconds, CPU seconds and the command's peak MB (issue 24);
- the sampled robust solve (``certify=False``) beside ``check`` of the same spec (target: at
  most 2.5 times);
- the paper method's per-pose stationary points (``kkt_requirements``) beside the implementation
  they replaced (tests/core/preload_reference.py); target 3e5 poses/s;
- output writing (benchmarks/outputs.py, when there);
- grid generation: memory per pose, beside the bounding-box mesh it replaced;
- the certifier on the issue 12 cases (benchmarks/certifier.py): boxes/s, the share of time in
  interval enclosures, against the targets; and the certified solve of each;
- the certified solve under manufacturing tolerances (issue 21: benchmarks/certifier.py
  ``--tolerances``): seconds, peak MB of the command's own process, boxes, boxes/s, against
  the targets; the energy of the certified design beside the corner-LP lower bound;
- start-up time of ``preload --help`` (best of several runs) and ``preload solve`` of the
  paper's path start to end: best wall and CPU seconds beside a bare interpreter, and the share
  of each stage (libraries, spec and report models, the solve, the certifier, the report;
  benchmarks/startup.py);
- last, the whole test suite as CI runs it (benchmarks/suite.py; ``--no-suite`` skips it):
  seconds, CPU seconds, the count of passed tests.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

PAPER = {"base_radius": 0.1, "platform_radius": 0.03, "leg_length": 0.05}
PRELOADS = np.array([0.6048, 0.8102, 0.9913])  # Table 2 [N m]
HOME = np.array([0.01, 0.0, 0.0])


def disk_spec(poses: int, method: str) -> dict[str, object]:
    """The Sec. 6.2 robot over a 10 mm disk whose grid has about ``poses`` points."""
    radius = 0.01
    return {
        "schema_version": 1,
        "robot": PAPER,
        "springs": {"stiffness": 1.0},
        "actuators": {"epsilon": 1.0},
        "wrench": {"norm_bound": 3**0.5, "cases": [[0, 0, 1.73]]},
        "task": {
            "workspace": {
                "disk": {"radius": radius},
                "resolution": radius * math.sqrt(math.pi / poses),
                "boundary_samples": 360,
            },
            "home_pose": [radius, 0, 0],
        },
        "method": method,
        "analysis": {"max_poses": 20 * poses + 10_000},
    }


def random_poses(count: int, seed: int = 0) -> np.ndarray:
    """Poses spread over the 10 mm disk with small rotations [m, m, rad]."""
    rng = np.random.default_rng(seed)
    radius = 0.01 * np.sqrt(rng.uniform(0, 1, count))
    angle = rng.uniform(0, 2 * np.pi, count)
    return np.column_stack(
        [radius * np.cos(angle), radius * np.sin(angle), rng.uniform(-0.05, 0.05, count)]
    )


def best(action: Any, repeat: int) -> float:
    """Best wall time of ``action()`` over ``repeat`` runs [s]."""
    seconds = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        action()
        seconds = min(seconds, time.perf_counter() - start)
    return seconds


def kernel_inputs(poses: int) -> tuple[Any, ...]:
    """The arguments of ``check_kernel`` for the Sec. 6.2 robot on a disk grid of about
    ``poses`` poses (Table 2 springs, the ball and the case of the disk spec)."""
    from preloadcli import analysis
    from preloadcli.core.kernel import check_kernel
    from preloadcli.spec import spec_from_dict
    from preloadcli.tasks import task_poses

    spec = spec_from_dict(disk_spec(poses, "robust")).spec
    assert spec.task.workspace is not None
    grid = task_poses(spec.task, ROOT, max_poses=None).poses
    psi_home = analysis.home_spring_angles(spec, HOME)
    arguments = (
        analysis.robot_of(spec),
        grid,
        HOME,
        psi_home,
        np.ones(3),
        PRELOADS,
        analysis.wrench_set_of(spec),
        np.array([[0.0, 0.0, 1.73]]),
    )
    return check_kernel, arguments, psi_home


def measure(what: str, size: int, repeat: int) -> dict[str, Any]:
    """One measurement, in this (fresh) process."""
    out: dict[str, Any] = {}
    if what in ("kernel-numpy", "kernel-numba"):
        check_kernel, arguments, _ = kernel_inputs(size)
        backend = what.removeprefix("kernel-")
        options = {"threshold": 1.0 + 1e-9, "ordered": False, "backend": backend}
        small = (*arguments[:1], arguments[1][:1000], *arguments[2:])
        start = time.perf_counter()
        check_kernel(*small, **options)  # warm-up: numba's import and cache, page faults
        out["first_call"] = time.perf_counter() - start
        out["seconds"] = best(lambda: check_kernel(*arguments, **options), repeat)
        out["count"] = int(arguments[1].shape[0])
    elif what == "kernel-reference":
        import reference

        _, arguments, psi_home = kernel_inputs(max(size, 1000))
        few = arguments[1][:size]
        geometry = (PAPER["base_radius"], PAPER["platform_radius"], PAPER["leg_length"])
        out["seconds"] = best(
            lambda: reference.check_poses(few, geometry, psi_home, np.ones(3), PRELOADS, 3**0.5),
            1,
        )
        out["count"] = size
    elif what == "numba-start":  # import numba, load (or, with an empty cache, compile)
        start = time.perf_counter()
        import numba  # noqa: F401

        out["import"] = time.perf_counter() - start
        check_kernel, arguments, _ = kernel_inputs(2000)
        start = time.perf_counter()
        check_kernel(*arguments, threshold=1.0, ordered=False, backend="numba")
        out["seconds"] = out["import"] + time.perf_counter() - start
        out["count"] = 0
    elif what == "whole-check":
        from preloadcli import analysis
        from preloadcli.spec import spec_from_dict

        loaded = spec_from_dict(disk_spec(size, "robust"))
        design = analysis.DesignPreloads(PRELOADS, HOME, "Table 2")
        start = time.perf_counter()
        result = analysis.check(loaded, design)
        out["seconds"] = time.perf_counter() - start
        out["count"] = int(result.evaluation.poses.shape[0])
    elif what == "robust":  # the sampled robust solve and check of the same spec, interleaved
        from preloadcli import analysis
        from preloadcli.spec import spec_from_dict

        loaded = spec_from_dict(disk_spec(size, "robust"))
        design = analysis.DesignPreloads(PRELOADS, HOME, "Table 2")
        analysis.solve(spec_from_dict(disk_spec(1000, "robust")), certify=False)  # warm-up
        solve_s, check_s = math.inf, math.inf
        result = None
        for _ in range(repeat):
            start = time.perf_counter()
            result = analysis.solve(loaded, certify=False)
            solve_s = min(solve_s, time.perf_counter() - start)
            check_s = min(check_s, best(lambda: analysis.check(loaded, design), 1))
        assert result is not None
        out.update(seconds=solve_s, baseline_seconds=check_s)
        out["count"] = int(result.evaluation.poses.shape[0])
    elif what == "paper":  # the paper method's stationary points, new and replaced
        sys.path.insert(0, str(ROOT))
        from preloadcli.analysis import build_model, home_spring_angles
        from preloadcli.core.preload import kkt_requirements
        from preloadcli.spec import load_spec
        from tests.core.preload_reference import reference_kkt_requirements

        spec = load_spec(ROOT / "specs" / "wei-simaan-2010-path.yaml").spec
        model = build_model(spec, random_poses(size), home_spring_angles(spec, HOME), ordered=False)
        arguments = (
            model.j,
            model.j_psi_q,
            np.asarray(spec.springs.stiffness),
            spec.actuators.epsilon,
            spec.wrench.bound,
        )
        out["seconds"] = best(lambda: kkt_requirements(*arguments), repeat)
        few = tuple(a[: max(1, size // 10)] if isinstance(a, np.ndarray) else a for a in arguments)
        few = (few[0], few[1], arguments[2], arguments[3], arguments[4])
        out["baseline_seconds"] = best(lambda: reference_kkt_requirements(*few), 1) * (
            size / few[0].shape[0]
        )
        out["count"] = size
    elif what in ("grid", "grid-mesh"):
        import reference

        from preloadcli.spec import Disk
        from preloadcli.tasks import workspace_grid

        resolution = 0.01 * math.sqrt(math.pi / size)
        disk = Disk(center=(0.0, 0.0), radius=0.01)
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        start = time.perf_counter()
        if what == "grid":
            count = len(workspace_grid(disk, resolution, [0.0]))
        else:
            count = reference.mesh_grid_poses(0.01, resolution).shape[0]
        out["seconds"] = time.perf_counter() - start
        grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
        out["count"] = count
        out["bytes_per_pose"] = grown * 1024 / count
    elif what.startswith("certify-"):
        import certifier

        case, layer = what.removeprefix("certify-").split(":")  # e.g. certify-circle:fused
        figures = certifier.measure(case, layer)
        out.update(figures)
        out["count"] = figures["boxes"]
    else:
        raise ValueError(f"unknown measurement {what!r}")
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    return out


def child(what: str, size: int, repeat: int, env: dict[str, str] | None = None) -> dict[str, Any]:
    """Run :func:`measure` in a fresh interpreter so that its peak memory is its own."""
    done = subprocess.run(
        [sys.executable, __file__, "--child", what, str(size), str(repeat)],
        capture_output=True,
        text=True,
        check=False,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
    )
    if done.returncode:
        raise RuntimeError(f"{what} {size} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def startup(command: list[str], repeat: int) -> float:
    """Best wall time of a command [s]."""
    best_seconds = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(
            command,
            capture_output=True,
            check=True,
            cwd=ROOT,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
        )
        best_seconds = min(best_seconds, time.perf_counter() - start)
    return best_seconds


def check_stages(poses: int, report_format: str) -> list[str]:
    """The stages of the whole check in one process (``benchmarks/whole_check.py --stages``:
    cProfile's seconds of each stage, tracemalloc's peaks, the imports in a fresh process)."""
    done = subprocess.run(
        [
            sys.executable,
            str(Path(__file__).resolve().parent / "whole_check.py"),
            *("--poses", str(poses), "--format", report_format, "--repeat", "1", "--stages"),
        ],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    lines = done.stdout.splitlines()
    first = next(k for k, text in enumerate(lines) if text.startswith("stages of the check"))
    return [text.strip() for text in lines[first:]]


#: The groups of rows (``--rows``), in the table's order.
ROWS = ("kernels", "commands", "solves", "certifier", "startup", "suite")
COLUMNS = (
    f"{'figure':<30}{'N':>10}{'seconds':>9}{'value':>12} {'unit':<8}{'baseline (same run)':<30}"
    f"{'value':>11}{'ratio':>8} {'target':<12}{'peak MB':>8}"
)


def line(
    figure: str,
    count: object = "",
    seconds: float | None = None,
    value: float | None = None,
    unit: str = "",
    baseline: str = "",
    baseline_value: float | None = None,
    ratio: float | None = None,
    target: str = "",
    peak: float | None = None,
) -> str:
    """One row of the table (blank where a column does not apply)."""

    def number(v: float | None, width: int, form: str) -> str:
        return f"{'':>{width}}" if v is None else f"{v:>{width}{form}}"

    return (
        f"{figure:<30}{count!s:>10}{number(seconds, 9, '.3f')}{number(value, 12, '.3e')} "
        f"{unit:<8}{baseline:<30}{number(baseline_value, 11, '.3e')}{number(ratio, 8, '.2f')} "
        f"{target:<12}{number(peak, 8, '.0f')}"
    )


def kernel_rows(args: argparse.Namespace, repeat: int) -> None:
    """The check kernels (numpy, compiled) beside the per-pose reference, numba's start-up
    and its break-even, a whole ``check`` in process."""
    from preloadcli.core import compiled
    from preloadcli.core.compiled_kernel import BREAK_EVEN

    fast = compiled.available()
    reference = child("kernel-reference", args.reference_poses, 1)
    reference_rate = reference["count"] / reference["seconds"]
    numpy_rates: dict[int, float] = {}
    numba_rates: dict[int, float] = {}
    for size in args.sizes:
        row = child("kernel-numpy", size, repeat)
        rate = numpy_rates[size] = row["count"] / row["seconds"]
        print(
            line(
                "check kernel, numpy",
                row["count"],
                row["seconds"],
                rate,
                "poses/s",
                "per-pose reference",
                reference_rate,
                rate / reference_rate,
                "",
                row["peak_mb"],
            )
        )
    for size in args.sizes if fast else []:
        row = child("kernel-numba", size, repeat)
        rate = numba_rates[size] = row["count"] / row["seconds"]
        print(
            line(
                "check kernel, numba",
                row["count"],
                row["seconds"],
                rate,
                "poses/s",
                "numpy kernel",
                numpy_rates[size],
                rate / numpy_rates[size],
                ">= 2e7/s" if size >= 10_000_000 else "",
                row["peak_mb"],
            )
        )
    if fast:
        compile_seconds = None
        if not args.quick:  # an empty cache: the first use compiles (tens of seconds)
            with tempfile.TemporaryDirectory() as empty:
                compile_row = child("numba-start", 0, 1, {"NUMBA_CACHE_DIR": empty})
            compile_seconds = compile_row["seconds"]
        start_row = child("numba-start", 0, 1)
        load = start_row["seconds"]
        largest = max(args.sizes)
        saved = 1 / numpy_rates[largest] - 1 / numba_rates[largest]  # seconds per pose
        print(
            line(
                "numba start-up (cache)",
                "",
                load,
                None,
                "",
                "first compilation [s]",
                compile_seconds,
                None,
                "",
                start_row["peak_mb"],
            )
        )
        print(
            line(
                "break-even of the start-up",
                "",
                None,
                load / saved if saved > 0 else math.inf,
                "poses",
                f"the rule: BREAK_EVEN = {BREAK_EVEN:.0e}",
            )
        )
    else:
        print(line("check kernel, numba", baseline="not installed (pip install '.[fast]')"))
    row = child("whole-check", max(args.sizes), 1)
    print(
        line(
            "whole check, auto kernel",
            row["count"],
            row["seconds"],
            row["count"] / row["seconds"],
            "poses/s",
            "",
            None,
            None,
            "",
            row["peak_mb"],
        )
    )


def command_rows(args: argparse.Namespace, repeat: int) -> None:
    """The whole ``preload check`` command in a fresh process, and its stages."""
    import whole_check

    for poses, report_format, target in (
        (max(args.sizes), "markdown", "<= 1.0 s"),
        (args.grid_poses, "json", "<= 0.6 s"),
    ):  # the whole command, start to end (benchmarks/whole_check.py; --no-certify)
        with tempfile.TemporaryDirectory() as folder:
            spec = whole_check.written_spec(Path(folder), poses)
            preload = str(Path(sys.executable).with_name("preload"))
            output = Path(folder) / "report"
            command = whole_check.command(preload, spec, report_format, False, output)
            runs = [whole_check.run_once(command) for _ in range(repeat)]
            codes = {code for *_, code in runs}
            if not codes <= {0, 1}:  # 0 backlash-free, 1 fails its check; else not a figure
                raise RuntimeError(f"{' '.join(command)}: exit codes {sorted(codes)}")
            wall, cpu, peak, _ = min(runs)
        print(
            line(
                f"preload check, {report_format}",
                poses,
                wall,
                poses / wall,
                "poses/s",
                "CPU seconds (same run)",
                cpu,
                None,
                target,
                peak,
            )
        )
        for text in check_stages(poses, report_format):  # what bounds it: each stage's share
            print(f"  {text}")


def solve_rows(args: argparse.Namespace, repeat: int) -> None:
    """The sampled robust solve, the paper method, output writing, the grid."""
    row = child("robust", args.robust_poses, repeat)
    print(
        line(
            "robust solve, sampled",
            row["count"],
            row["seconds"],
            row["count"] / row["seconds"],
            "poses/s",
            "check, same spec [s]",
            row["baseline_seconds"],
            row["seconds"] / row["baseline_seconds"],
            "<= 2.5",
            row["peak_mb"],
        )
    )
    row = child("paper", args.paper_poses, repeat)
    print(
        line(
            "paper method (stationary pts)",
            row["count"],
            row["seconds"],
            row["count"] / row["seconds"],
            "poses/s",
            "companion matrices (before)",
            row["count"] / row["baseline_seconds"],
            row["baseline_seconds"] / row["seconds"],
            ">= 3e5/s",
            row["peak_mb"],
        )
    )
    outputs = Path(__file__).resolve().parent / "outputs.py"
    if outputs.exists():
        done = subprocess.run(
            [sys.executable, str(outputs), *(["--quick"] if args.quick else [])],
            capture_output=True,
            text=True,
            check=True,
            cwd=ROOT,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
        )
        for text in done.stdout.strip().splitlines():
            print(f"  output writing: {text}")
    else:
        print(line("output writing", baseline="benchmarks/outputs.py (item 2)"))
    row = child("grid", args.grid_poses, 1)
    mesh = child("grid-mesh", args.grid_poses, 1)
    print(
        line(
            "grid generation",
            row["count"],
            row["seconds"],
            row["bytes_per_pose"],
            "B/pose",
            "bounding-box mesh [B/pose]",
            mesh["bytes_per_pose"],
            row["bytes_per_pose"] / mesh["bytes_per_pose"],
            "",
            row["peak_mb"],
        )
    )


def certifier_rows(args: argparse.Namespace, repeat: int) -> None:
    """The certifier on the issue 12 cases (three interval layers) and under tolerances."""
    import certifier

    # issue 24's targets: the circle's certification in 0.02 s, the disk over +-5 deg at
    # 2.5e5 boxes/s and its certified solve in 5 s (issue 12's 2 s, 30 s and 3 min beside)
    rates = {"disk-5deg": ">= 2.5e5/s"}
    solve_targets = {"disk-5deg": "<= 5 s"}
    for case in args.certify:
        # the numpy interval layer (the baseline), the compiled operations one by one and the
        # fused tapes, each forced from the start in a fresh process (its own peak memory)
        layers = {layer: child(f"certify-{case}:{layer}", 0, 1) for layer in certifier.LAYERS}
        base = layers["numpy"]
        base_rate = base["boxes"] / base["certifier_seconds"]
        for layer, figures in layers.items():
            rate = figures["boxes"] / figures["certifier_seconds"]
            share = figures["enclosure_seconds"] / figures["certifier_seconds"]
            target = "<= 0.02 s" if case == "circle" else rates.get(case, "")
            print(
                line(
                    f"certify {case} ({figures['status']}) {layer}",
                    figures["boxes"],
                    figures["seconds"],
                    rate,
                    "boxes/s",
                    f"numpy layer; {100 * share:.0f}% intervals",
                    base_rate,
                    rate / base_rate,
                    f"{target} ({certifier.TARGETS[case]:.0f} s)",
                    figures["peak_mb"],
                )
            )
            print(f"  {layer}: {certifier.bound_line(figures)}")
        for layer, figures in layers.items():
            print(
                line(
                    f"certified solve {case} {layer}",
                    figures["solve_boxes"],
                    figures["solve_seconds"],
                    None,
                    "",
                    f"{figures['solve_status']}; numpy layer [s]",
                    base["solve_seconds"],
                    base["solve_seconds"] / figures["solve_seconds"],
                    solve_targets.get(case, ""),
                    figures["peak_mb"],
                )
            )

    for case in args.tolerances:
        row = certifier.measure_tolerances(case)
        rate = row["boxes"] / row["seconds"] if row["seconds"] else 0.0
        what = "check --certify, 10 s, 300MB" if case == "capped" else "certified solve"
        baseline = ""
        if "corner_energy" in row:
            baseline = f"energy {row['energy']:.4g} J, corner LP {row['corner_energy']:.4g} J"
        print(
            line(
                f"{what} {case} ({row['status']})",
                row["boxes"],
                row["seconds"],
                rate,
                "boxes/s",
                baseline,
                None,
                row.get("over_corner_bound"),
                f"{certifier.TOLERANCE_TARGETS[case]:.0f} s, 1 GiB",
                row["peak_mb"],
            )
        )


def startup_rows(args: argparse.Namespace, repeat: int) -> None:
    """``preload --help`` and ``preload solve`` of the paper's path, start to end."""
    import startup as solve_startup

    runs = 1 if args.quick else 5
    help_seconds = startup([*solve_startup.preload_command(), "--help"], runs)
    print(line("start-up: preload --help", "", help_seconds, baseline=f"best of {runs}"))
    figures = solve_startup.measure(solve_startup.PATH_SPEC, None, runs)
    print(
        line(
            "start-up: preload solve path",
            "",
            figures.wall[0],
            figures.cpu[0],
            "CPU s",
            f"python -c pass, best of {runs} [s]",
            figures.python_wall[0],
            figures.wall[0] / figures.python_wall[0],
            "<= 0.35 s",
            figures.peak_mb,
        )
    )
    for text in figures.lines()[1:]:  # medians and the stages (benchmarks/startup.py)
        print(f"  solve start-up: {text}")


def suite_rows(args: argparse.Namespace, repeat: int) -> None:
    """The whole test suite, as CI runs it (benchmarks/suite.py)."""
    import suite

    done = suite.run_suite([])
    counts = done["counts"]
    print(
        line(
            "whole test suite",
            counts.get("passed", 0),
            done["seconds"],
            done["cpu_seconds"],
            "CPU s",
            f"{counts.get('failed', 0)} failed, exit {done['exit']}, load "
            f"{done['load_before']:.1f}",
            None,
            None,
            "<= 120 s",
            done["peak_mb"],
        )
    )
    for text in done["failures"]:  # type: ignore[attr-defined]
        print(f"  suite: {text}")
    print(f"  suite: {suite.slowest(done)}")


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--sizes", type=int, nargs="+", default=[1_000_000, 10_000_000])
    parser.add_argument("--reference-poses", type=int, default=2000)
    parser.add_argument("--robust-poses", type=int, default=1_000_000)
    parser.add_argument("--paper-poses", type=int, default=100_000)
    parser.add_argument("--grid-poses", type=int, default=3_100_000)
    parser.add_argument(
        "--certify",
        nargs="*",
        default=["circle", "disk", "disk-5deg"],
        help="certifier cases (benchmarks/certifier.py); none to skip",
    )
    parser.add_argument(
        "--tolerances",
        nargs="*",
        default=["circle-tol", "3rrr-tol", "init-tol", "capped"],
        help="certified solves under tolerances (benchmarks/certifier.py); none to skip",
    )
    parser.add_argument(
        "--quick", action="store_true", help="one run of each, no first-compilation figure"
    )
    parser.add_argument(
        "--no-suite", action="store_true", help="skip the last row, the whole test suite"
    )
    parser.add_argument(
        "--rows",
        nargs="+",
        choices=ROWS,
        default=list(ROWS),
        help="the groups of rows to measure, in this order (default: all)",
    )
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        what, size, repeat = args.child
        print(json.dumps(measure(what, int(size), int(repeat))))
        return
    from preloadcli.core import compiled

    repeat = 1 if args.quick else 3
    print(COLUMNS)
    groups = {
        "kernels": kernel_rows,
        "commands": command_rows,
        "solves": solve_rows,
        "certifier": certifier_rows,
        "startup": startup_rows,
        "suite": suite_rows,
    }
    for name in args.rows:
        if name == "suite" and args.no_suite:
            continue
        groups[name](args, repeat)
    print(
        f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end; "
        f"numba {'installed' if compiled.available() else 'not installed'}"
    )


if __name__ == "__main__":
    main()
