"""Benchmark: the robust solve over a workspace of about 1e5 poses (issue 4).

Run:  python benchmarks/robust_solve.py [--poses 100000]

Prints the wall time of `solve` with method robust (model evaluation, constraint assembly,
OSQP, and the verification of the design) and of the paper's method on the same spec.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from preloadcli.analysis import solve
from preloadcli.spec import spec_from_dict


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
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--poses", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    loaded = spec_from_dict(workspace_spec(args.poses))
    for method in ("robust", "paper"):
        best = np.inf
        for _ in range(args.repeat):
            start = time.perf_counter()
            result = solve(loaded, method=method)
            best = min(best, time.perf_counter() - start)
        n = result.evaluation.poses.shape[0]
        print(
            f"{method:>6}: {n} poses, {best:.3f} s, preloads {np.round(result.preloads, 4)} "
            f"N m, backlash_free={result.evaluation.backlash_free}"
        )


if __name__ == "__main__":
    main()
