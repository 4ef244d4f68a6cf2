"""Solve the paper's Sec. 6.2.1 design through the Python API and print Table 2 beside it.

Run:  python examples/solve_paper_path.py
"""

from pathlib import Path

import preloadcli

SPEC = Path(__file__).resolve().parent.parent / "specs" / "wei-simaan-2010-path.yaml"
TABLE_2 = [0.6048, 0.8102, 0.9913]  # Wei & Simaan 2010, Table 2 [N m]


def main() -> None:
    spec = preloadcli.load_spec(SPEC)
    for mode, steps in (("exact", None), ("integrated", 24)):
        report = preloadcli.solve(spec, method="paper", psi_mode=mode, steps=steps)
        print(
            f"{mode:>10}: preloads {[round(t, 4) for t in report.preloads]} N m "
            f"(Table 2: {TABLE_2}), assembly angles "
            f"{[round(a, 2) for a in report.assembly_angles_deg]} deg"
        )
    report = preloadcli.solve(spec, method="paper")
    print(
        "minimum actuator forces under the worst admissible wrench:",
        [round(f, 4) for f in report.min_actuator_force],
        "N",
    )
    print("largest admissible wrench norm:", round(report.max_wrench_norm or 0.0, 4))
    print("backlash-free:", report.backlash_free, "- passes:", report.passed)
    robust = preloadcli.solve(spec, method="robust")
    print(
        f"the robust minimum: {[round(t, 4) for t in robust.preloads]} N m, "
        f"energy {robust.energy:.4f} J against {report.energy:.4f} J"
    )


if __name__ == "__main__":
    main()
