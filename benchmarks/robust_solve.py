"""Benchmark: the robust solve over a disk workspace, beside a check of the same spec (issue 16).

Run:  python benchmarks/robust_solve.py [--poses 100000] [--repeat 3]
      python benchmarks/robust_solve.py --poses 1000000      # the issue's target size

Prints, measured side by side in one run (best of ``--repeat``):

- the sampled ``solve`` (``certify=False``, as benchmarks/run.py's row) with method robust (task
  poses, constraint sample, solver, the fast check of the design at every pose, the
  paper-method comparison from the boundary) and ``check`` of the same spec with a fixed design
  (task poses, the fast check kernel), and their ratio (target: at most 2.5 at 1e6 poses);
- the sampled ``solve`` with method paper on the same spec.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from preloadcli.analysis import DesignPreloads, check, solve
from preloadcli.spec import spec_from_dict

#: Table 2 of the paper [N m]: a design to check.
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])


def workspace_spec(poses: int) -> dict[str, object]:
    """The Sec. 6.2 robot over a 10 mm disk, its grid spacing chosen for about ``poses``."""
    radius = 0.01
    resolution = radius * math.sqrt(math.pi / poses)
    return {
        "schema_version": 1,
        "name": f"benchmark robust {poses}",
        "robot": {"base_radius": 0.1, "platform_radius": 0.03, "leg_length": 0.05},
        "springs": {"stiffness": 1.0},
        "actuators": {"epsilon": 1.0},
        "wrench": {"norm_bound": 3**0.5},
        "task": {
            "workspace": {"disk": {"radius": radius}, "resolution": resolution},
            "home_pose": [radius, 0, 0],
        },
        "method": "robust",
        "analysis": {"max_poses": 20 * poses + 10_000},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--poses", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    loaded = spec_from_dict(workspace_spec(args.poses))
    design = DesignPreloads(TABLE_2, np.array([0.01, 0.0, 0.0]), "Table 2")
    solve(spec_from_dict(workspace_spec(1000)), certify=False)  # warm-up: imports, caches
    times = {"robust": math.inf, "check": math.inf, "paper": math.inf}
    for _ in range(args.repeat):  # interleaved, so that both see the same machine
        start = time.perf_counter()
        robust = solve(loaded, certify=False)
        times["robust"] = min(times["robust"], time.perf_counter() - start)
        start = time.perf_counter()
        checked = check(loaded, design)
        times["check"] = min(times["check"], time.perf_counter() - start)
    for _ in range(args.repeat):
        start = time.perf_counter()
        paper = solve(loaded, method="paper", certify=False)
        times["paper"] = min(times["paper"], time.perf_counter() - start)
    n = robust.evaluation.poses.shape[0]
    assert robust.robust is not None
    print(f"{'what':<14}{'poses':>10}{'seconds':>10}{'poses/s':>12}  result")
    for label, result in (("robust solve", robust), ("check", checked), ("paper solve", paper)):
        seconds = times[label.split()[0]]
        print(
            f"{label:<14}{n:>10}{seconds:>10.3f}{n / seconds:>12.3e}  preloads "
            f"{np.round(result.preloads, 4)} N m, passed={result.passed}"
        )
    sample = next((note for note in robust.notes if note.startswith("The solver saw")), "")
    print(f"robust solve / check: {times['robust'] / times['check']:.2f} (target <= 2.5). {sample}")


if __name__ == "__main__":
    main()
