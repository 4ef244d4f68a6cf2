"""Solve the paper's Sec. 6.2.1 design through the Python API and print Table 2 beside it.

Run:  python examples/solve_paper_path.py
"""

from pathlib import Path

import numpy as np

from preloadcli.analysis import solve
from preloadcli.spec import load_spec

SPEC = Path(__file__).resolve().parent.parent / "specs" / "wei-simaan-2010-path.yaml"
TABLE_2 = np.array([0.6048, 0.8102, 0.9913])  # Wei & Simaan 2010, Table 2 [N m]


def main() -> None:
    loaded = load_spec(SPEC)
    for mode, steps in (("exact", None), ("integrated", 24)):
        result = solve(loaded, psi_mode=mode, steps=steps)
        print(
            f"{mode:>10}: preloads {np.round(result.preloads, 4)} N m "
            f"(Table 2: {TABLE_2}), assembly angles "
            f"{np.round(np.rad2deg(result.assembly_angles), 2)} deg"
        )
    evaluation = solve(loaded).evaluation
    print(
        "minimum actuator forces under the worst admissible wrench:",
        np.round(evaluation.min_actuator_force, 4),
        "N",
    )
    print("largest admissible wrench norm:", round(float(evaluation.max_wrench_norm or 0), 4))
    print("backlash-free:", evaluation.backlash_free)


if __name__ == "__main__":
    main()
