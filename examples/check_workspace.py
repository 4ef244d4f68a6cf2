"""Check the Table 2 preloads over the whole 10 mm disk through the Python API.

Run:  python examples/check_workspace.py
"""

from pathlib import Path

import preloadcli

SPEC = Path(__file__).resolve().parent.parent / "specs" / "wei-simaan-2010-disk.yaml"
TABLE_2 = [0.6048, 0.8102, 0.9913]  # Wei & Simaan 2010, Table 2 [N m]


def main() -> None:
    report = preloadcli.check(preloadcli.load_spec(SPEC), TABLE_2, monte_carlo=50)
    print(f"{report.task.grid_poses} grid poses; passed: {report.passed}")
    print("minimum actuator forces [N]:", [round(f, 4) for f in report.min_actuator_force])
    print("largest admissible wrench norm:", round(report.max_wrench_norm or 0.0, 4))
    assert report.boundary_check is not None and report.monte_carlo is not None
    print("boundary holds the worst pose:", list(report.boundary_check.boundary_finds_worst))
    print("Monte Carlo never below the closed form:", report.monte_carlo.sound)


if __name__ == "__main__":
    main()
