"""Benchmark: the certifier on the issue 12 cases (issue 16, item 4).

Run:  python benchmarks/certifier.py                 # all three cases
      python benchmarks/certifier.py --cases circle   # one

Cases (targets of issue 12 on this 2-core machine):

- ``circle``: the Table 2 design on the bundled 10 mm circle (``specs/wei-simaan-2010-path.yaml``),
  target 2 s;
- ``disk``: the sampled robust design on the 10 mm disk at one orientation
  (``specs/wei-simaan-2010-disk.yaml`` with ``method: robust``), target 30 s;
- ``disk-5deg``: the same disk over a +-5 deg orientation range (11 samples), target 3 min.

For each: the certification of that design (``certify_design``: boxes, seconds, boxes/s, the
share of the time spent in the interval enclosures) and the certified solve of the spec
(``solve`` with certification: sampled optimum, then certified refinement).
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from preloadcli.analysis import solve
from preloadcli.analysis.certification import certify_design
from preloadcli.spec import spec_from_dict

ROOT = Path(__file__).resolve().parent.parent
#: Table 2 of the paper [N m].
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])
CASES = ("circle", "disk", "disk-5deg")
TARGETS = {"circle": 2.0, "disk": 30.0, "disk-5deg": 180.0}


def case_spec(case: str) -> dict[str, Any]:
    """The spec of a case, from the bundled specs."""
    name = "wei-simaan-2010-path.yaml" if case == "circle" else "wei-simaan-2010-disk.yaml"
    data = yaml.safe_load((ROOT / "specs" / name).read_text())
    if case != "circle":
        data["method"] = "robust"
    if case == "disk-5deg":
        data = copy.deepcopy(data)
        data["task"]["workspace"]["orientation"] = {"min": "-5 deg", "max": "5 deg", "samples": 11}
        data["task"]["home_pose"] = ["10 mm", "0 mm", "0 deg"]
    return data


def measure(case: str) -> dict[str, float]:
    """Certify the case's design, then run its certified solve: figures of both."""
    loaded = spec_from_dict(case_spec(case), base_dir=ROOT / "specs")
    if case == "circle":
        preloads = TABLE_2
        home = np.array([0.01, 0.0, 0.0])
    else:
        sampled = solve(loaded, certify=False)
        preloads = np.asarray(sampled.preloads, dtype=np.float64)
        home = np.asarray(sampled.home_pose, dtype=np.float64)
    start = time.perf_counter()
    result = certify_design(loaded, preloads, home)
    wall = time.perf_counter() - start
    certificate = result.certificate
    start = time.perf_counter()
    solved = solve(loaded, certify=True)
    solve_seconds = time.perf_counter() - start
    solved_certificate = None if solved.certification is None else solved.certification.certificate
    return {
        "status": certificate.status,  # type: ignore[dict-item]
        "boxes": certificate.boxes,
        "seconds": wall,
        "certifier_seconds": certificate.seconds,
        "enclosure_seconds": certificate.enclosure_seconds,
        "solve_seconds": solve_seconds,
        "solve_status": "" if solved_certificate is None else solved_certificate.status,  # type: ignore[dict-item]
        "solve_boxes": 0 if solved_certificate is None else solved_certificate.boxes,
    }


def row(case: str, figures: dict[str, Any]) -> str:
    """One line of the table."""
    rate = figures["boxes"] / figures["certifier_seconds"] if figures["certifier_seconds"] else 0
    share = figures["enclosure_seconds"] / figures["certifier_seconds"]
    return (
        f"{case:<10}{figures['status']:>11}{figures['boxes']:>9}{figures['seconds']:>9.2f}"
        f"{TARGETS[case]:>8.0f}{rate:>10.0f}{100 * share:>8.0f}%"
        f"{figures['solve_seconds']:>9.2f}{figures['solve_status']:>11}{figures['solve_boxes']:>9}"
    )


HEADER = (
    f"{'case':<10}{'status':>11}{'boxes':>9}{'seconds':>9}{'target':>8}{'boxes/s':>10}"
    f"{'interval':>9}{'solve s':>9}{'solve':>11}{'boxes':>9}"
)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--cases", nargs="+", choices=CASES, default=list(CASES))
    parser.add_argument("--json", action="store_true", help="one JSON line per case")
    args = parser.parse_args()
    if not args.json:
        print(HEADER)
    for case in args.cases:
        figures = measure(case)
        print(json.dumps({"case": case, **figures}) if args.json else row(case, figures))


if __name__ == "__main__":
    main()
