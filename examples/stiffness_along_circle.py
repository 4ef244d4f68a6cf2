"""Stiffness of the Sec. 6.3 robot with and without flexures along the 10 mm circle (Fig. 11),
and the statics of the Sec. 6.1 path (Fig. 6), through the Python API.

Run:  python examples/stiffness_along_circle.py
"""

from pathlib import Path

import preloadcli

SPECS = Path(__file__).resolve().parent.parent / "specs"


def main() -> None:
    stiffness = preloadcli.stiffness(preloadcli.load_spec(SPECS / "wei-simaan-2010-stiffness.yaml"))
    print(f"Sec. 6.3, {stiffness.task.poses} poses, K_P 2000 N/m, K_S 5 N m/rad:")
    indices = (stiffness.spi.spi1, stiffness.spi.spi2, stiffness.spi.spi3, stiffness.spi.spi4)
    names = ("Frobenius norm", "manipulability", "ellipsoid volume", "isotropy")
    for k, (name, values) in enumerate(zip(names, indices, strict=True)):
        finite = [v for v in values if v is not None]
        print(f"  SPI {k + 1} ({name}): {min(finite):.4f} .. {max(finite):.4f}")
    print("  K_flex at the first pose [N/m, N; N, N m]:")
    for row in stiffness.k_flex[0]:
        print("   ", "  ".join(f"{value:10.1f}" for value in row if value is not None))

    statics = preloadcli.statics(preloadcli.load_spec(SPECS / "wei-simaan-2010-singularity.yaml"))
    ratio = [v for v in statics.manipulability_ratio if v is not None]
    print(f"Sec. 6.1, {statics.task.poses} poses from A (20 mm) to B (-5 mm):")
    print(f"  manipulability ratio J^T J_psi_q^T : J^T: {min(ratio):.0f} .. {max(ratio):.0f}")
    for label, part in (("J^T", statics.actuator_map), ("J^T J_psi_q^T", statics.spring_map)):
        inverse = part.inverse_condition_number
        print(f"  1/cond({label}): {inverse[0]:.4f} at A, {inverse[-1]:.4f} at B")


if __name__ == "__main__":
    main()
