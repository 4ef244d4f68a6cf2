"""The benchmark suite (issue 8): one entry point, one table.

Run:  python benchmarks/run.py                      # N = 1e3, 1e4, 1e5, 1e6
      python benchmarks/run.py --big 10000000        # and a whole 1e7-pose workspace check
      python benchmarks/run.py --sizes 1000 --quick  # tiny, as the tests run it

For each of the check kernel (random poses over the 10 mm disk), the paper solve (the 10 mm
circle sampled at N poses) and the robust solve (a disk workspace of about N grid poses) at
each N it prints the wall
time, poses per second, the poses per second of the per-pose reference implementation in
benchmarks/reference.py (measured in the same run, on min(N, --reference-poses) poses: a
per-pose loop's rate does not depend on N) and the ratio, and the peak resident memory of a
fresh process that did only that measurement. Then the start-up time of `preload --help` and
of `preload solve` on the bundled paper spec (best of several runs).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))

PAPER = {"base_radius": 0.1, "platform_radius": 0.03, "leg_length": 0.05}
PRELOADS = np.array([0.6048, 0.8102, 0.9913])  # Table 2 [N m]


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
        "analysis": {"max_poses": 200 * poses + 10_000},
    }


def circle_spec(poses: int) -> dict[str, object]:
    """The Sec. 6.2.1 robot and 10 mm circle sampled at ``poses`` poses (paper method)."""
    return {
        "schema_version": 1,
        "robot": PAPER,
        "springs": {"stiffness": 1.0},
        "actuators": {"epsilon": 1.0},
        "wrench": {"norm_bound": 3**0.5, "cases": [[0, 0, 1.73]]},
        "task": {"path": {"circle": {"radius": 0.01}, "samples": poses}},
        "method": "paper",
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


def measure(what: str, poses: int, reference_poses: int) -> dict[str, float]:
    """One measurement, in this (fresh) process: seconds, reference rate, peak memory."""
    import reference

    from preloadcli import analysis
    from preloadcli.spec import spec_from_dict

    geometry = (PAPER["base_radius"], PAPER["platform_radius"], PAPER["leg_length"])
    reference_rate = math.nan
    if what == "check":
        loaded = spec_from_dict(disk_spec(1000, "robust"))
        spec = loaded.spec
        sample = random_poses(poses)
        home = np.array([0.01, 0.0, 0.0])
        psi_home = analysis.home_spring_angles(spec, home)
        analysis.evaluate_design_fast(
            spec, sample[:1000], home, psi_home, PRELOADS, ordered=False
        )  # warm-up
        seconds = math.inf
        for _ in range(3):  # best of three: the first run also pays for first-touch page faults
            start = time.perf_counter()
            analysis.evaluate_design_fast(spec, sample, home, psi_home, PRELOADS, ordered=False)
            seconds = min(seconds, time.perf_counter() - start)
        few = sample[:reference_poses]
        start = time.perf_counter()
        reference.check_poses(few, geometry, psi_home, np.ones(3), PRELOADS, 3**0.5)
        reference_rate = len(few) / (time.perf_counter() - start)
        count = poses
    elif what == "workspace":  # a whole check of a large workspace, grid generation included
        loaded = spec_from_dict(disk_spec(poses, "robust"))
        design = analysis.DesignPreloads(PRELOADS, np.array([0.01, 0.0, 0.0]), "Table 2")
        start = time.perf_counter()
        result = analysis.check(loaded, design)
        seconds = time.perf_counter() - start
        count = int(result.evaluation.poses.shape[0])
    else:
        build = circle_spec if what == "paper" else lambda n: disk_spec(n, "robust")
        loaded = spec_from_dict(build(poses))
        analysis.solve(spec_from_dict(build(1000)))  # warm-up (imports, caches)
        start = time.perf_counter()
        result = analysis.solve(loaded)
        seconds = time.perf_counter() - start
        count = int(result.evaluation.poses.shape[0])
        if what == "paper":
            few = random_poses(reference_poses)
            start = time.perf_counter()
            reference.paper_requirements(few, geometry, np.ones(3), 1.0, 3**0.5)
            reference_rate = len(few) / (time.perf_counter() - start)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB -> MiB on Linux
    return {"seconds": seconds, "poses": count, "reference_rate": reference_rate, "peak_mb": peak}


def child(what: str, poses: int, reference_poses: int) -> dict[str, float]:
    """Run :func:`measure` in a fresh interpreter so that its peak memory is its own."""
    done = subprocess.run(
        [sys.executable, __file__, "--child", what, str(poses), str(reference_poses)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def startup(command: list[str], repeat: int) -> float:
    """Best wall time of a command [s]."""
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(
            command,
            capture_output=True,
            check=True,
            cwd=ROOT,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
        )
        best = min(best, time.perf_counter() - start)
    return best


def preload_command() -> list[str]:
    """The installed ``preload`` script next to this interpreter, else ``python -m``."""
    script = Path(sys.executable).parent / "preload"
    return [str(script)] if script.exists() else [sys.executable, "-m", "preloadcli"]


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10_000, 100_000, 1_000_000])
    parser.add_argument("--reference-poses", type=int, default=3000)
    parser.add_argument("--quick", action="store_true", help="one start-up run each")
    parser.add_argument(
        "--big",
        type=int,
        default=0,
        metavar="N",
        help="also a whole check of a workspace of about N poses (e.g. 1e7)",
    )
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        what, poses, reference_poses = args.child
        print(json.dumps(measure(what, int(poses), int(reference_poses))))
        return

    print(
        f"{'what':<14}{'N':>10}{'seconds':>10}{'poses/s':>12}{'reference/s':>13}"
        f"{'ratio':>9}{'peak MB':>9}"
    )
    for what in ("check", "paper", "robust"):
        for size in args.sizes:
            row = child(what, size, min(size, args.reference_poses))
            rate = row["poses"] / row["seconds"]
            reference_rate = row["reference_rate"]
            ratio = rate / reference_rate if reference_rate == reference_rate else math.nan
            label = {"check": "check kernel", "paper": "paper solve", "robust": "robust solve"}[
                what
            ]
            print(
                f"{label:<14}{row['poses']:>10}{row['seconds']:>10.3f}{rate:>12.3e}"
                f"{reference_rate:>13.3e}{ratio:>9.0f}{row['peak_mb']:>9.0f}"
            )
    if args.big:
        row = child("workspace", args.big, 0)
        print(
            f"{'whole check':<14}{row['poses']:>10}{row['seconds']:>10.3f}"
            f"{row['poses'] / row['seconds']:>12.3e}{'':>13}{'':>9}{row['peak_mb']:>9.0f}"
        )
    repeat = 1 if args.quick else 5
    command = preload_command()
    spec = str(ROOT / "specs" / "wei-simaan-2010-path.yaml")
    print(
        f"start-up: preload --help {startup([*command, '--help'], repeat):.3f} s; "
        f"preload solve {Path(spec).name} {startup([*command, 'solve', spec], repeat):.3f} s "
        f"(best of {repeat}, {' '.join(Path(c).name for c in command)})"
    )


if __name__ == "__main__":
    main()
