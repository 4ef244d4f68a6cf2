"""Benchmark: the paper method's per-pose stationary points, vectorised against the previous code.

Run:  python benchmarks/paper_method.py [--poses 100000] [--repeat 3]

Prints, measured side by side in this run (best of ``--repeat``):

- ``kkt_requirements`` on ``--poses`` random poses over the 10 mm disk (the Sec. 6.2 robot) and
  on the scans of the bundled disk and circle specs, for the vectorised implementation and for
  the one it replaced (tests/core/preload_reference.py: companion matrices, LAPACK per pose),
  with the largest difference of the selected requirements;
- ``solve --method paper`` of the bundled circle spec (Table 2) at 360 samples and at
  ``--poses`` samples, and of the bundled disk spec, whole (model, Eq. 31 and the margins).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import random_poses  # noqa: E402

from preloadcli.analysis import build_model, home_spring_angles, solve  # noqa: E402
from preloadcli.analysis.model import workspace_edge  # noqa: E402
from preloadcli.core.preload import kkt_requirements  # noqa: E402
from preloadcli.spec import load_spec, spec_from_dict  # noqa: E402
from tests.core.preload_reference import reference_kkt_requirements  # noqa: E402

SPECS = ROOT / "specs"


def best(action: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """Best wall time of ``action`` over ``repeat`` runs, and its last result."""
    seconds, result = math.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = action()
        seconds = min(seconds, time.perf_counter() - start)
    return seconds, result


def bundled(name: str, samples: int | None = None) -> Any:
    """A bundled spec, its path resampled at ``samples`` poses if given."""
    loaded = load_spec(SPECS / name)
    if samples is None:
        return loaded
    data = loaded.spec.model_dump(mode="json")
    data["task"]["path"]["samples"] = samples
    data["analysis"]["max_poses"] = 20 * samples + 10_000
    return spec_from_dict(data)


def scan_of(name: str, samples: int | None = None) -> tuple[np.ndarray, np.ndarray, Any]:
    """J, J_psi_q and the spec of a bundled spec's paper scan (its path, or its boundary)."""
    loaded = bundled(name, samples)
    spec = loaded.spec
    if spec.task.path is not None:
        poses = solve(loaded, method="paper").requirement.poses
        home = poses[0]
    else:
        assert spec.task.workspace is not None and spec.task.home_pose is not None
        poses = workspace_edge(spec.task.workspace)
        home = np.asarray(spec.task.home_pose)
    model = build_model(spec, poses, home_spring_angles(spec, home), ordered=False)
    return model.j, model.j_psi_q, loaded


def compare(label: str, j: np.ndarray, j_psi_q: np.ndarray, spec: Any, repeat: int) -> None:
    """Both implementations of kkt_requirements on the same Jacobians."""
    stiffness = np.asarray(spec.springs.stiffness)
    arguments = (j, j_psi_q, stiffness, spec.actuators.epsilon, spec.wrench.bound)
    new_s, new = best(lambda: kkt_requirements(*arguments), repeat)
    old_s, old = best(lambda: reference_kkt_requirements(*arguments), max(1, repeat // 3))
    n = j.shape[0]
    print(
        f"{label:<34}{n:>9}{n / new_s:>12.3e}{n / old_s:>12.3e}{old_s / new_s:>8.1f}"
        f"{np.max(np.abs(new.dzeta - old.dzeta)):>11.1e}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--poses", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    print(
        f"{'kkt_requirements':<34}{'poses':>9}{'new /s':>12}{'old /s':>12}{'ratio':>8}"
        f"{'max diff':>11}"
    )
    path = load_spec(SPECS / "wei-simaan-2010-path.yaml")
    sample = random_poses(args.poses)
    home = np.array([0.01, 0.0, 0.0])
    model = build_model(path.spec, sample, home_spring_angles(path.spec, home), ordered=False)
    compare("random poses, 10 mm disk", model.j, model.j_psi_q, path.spec, args.repeat)
    for name, samples in (
        ("wei-simaan-2010-path.yaml", None),
        ("wei-simaan-2010-disk.yaml", None),
        ("wei-simaan-2010-path.yaml", args.poses),
    ):
        j, j_psi_q, loaded = scan_of(name, samples)
        label = name.removeprefix("wei-simaan-2010-").removesuffix(".yaml")
        compare(f"{label} spec scan", j, j_psi_q, loaded.spec, args.repeat)

    print(f"\n{'solve --method paper':<34}{'poses':>9}{'seconds':>12}{'poses/s':>12}")
    for name, samples in (
        ("wei-simaan-2010-path.yaml", None),
        ("wei-simaan-2010-disk.yaml", None),
        ("wei-simaan-2010-path.yaml", args.poses),
    ):
        loaded = bundled(name, samples)
        solve(loaded, method="paper")  # warm-up
        seconds, result = best(lambda loaded=loaded: solve(loaded, method="paper"), args.repeat)
        scanned = result.requirement.poses.shape[0]
        label = name.removeprefix("wei-simaan-2010-").removesuffix(".yaml")
        print(f"{label + ' spec':<34}{scanned:>9}{seconds:>12.4f}{scanned / seconds:>12.3e}")


if __name__ == "__main__":
    main()
