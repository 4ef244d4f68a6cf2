"""Check the Table 2 preloads over the whole 10 mm disk through the Python API.

Run:  python examples/check_workspace.py
"""

from pathlib import Path

import numpy as np

from preloadcli.analysis import check, preloads_from_text
from preloadcli.spec import load_spec

SPEC = Path(__file__).resolve().parent.parent / "specs" / "wei-simaan-2010-disk.yaml"


def main() -> None:
    result = check(load_spec(SPEC), preloads_from_text("0.6048,0.8102,0.9913"), monte_carlo=50)
    evaluation = result.evaluation
    print(f"{result.grid_size} grid poses; backlash-free: {evaluation.backlash_free}")
    print("minimum actuator forces [N]:", np.round(evaluation.min_actuator_force, 4))
    print("largest admissible wrench norm:", round(float(evaluation.max_wrench_norm or 0), 4))
    assert result.boundary is not None and result.monte_carlo is not None
    print("boundary holds the worst pose:", result.boundary.boundary_finds_worst.tolist())
    print("Monte Carlo never below the closed form:", result.monte_carlo.sound)


if __name__ == "__main__":
    main()
