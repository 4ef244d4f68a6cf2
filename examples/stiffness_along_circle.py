"""Stiffness of the Sec. 6.3 robot with and without flexures along the 10 mm circle (Fig. 11),
and the statics of the Sec. 6.1 path (Fig. 6), through the Python API.

Run:  python examples/stiffness_along_circle.py
"""

from pathlib import Path

import numpy as np

from preloadcli.analysis.studies import statics_study, stiffness_study
from preloadcli.spec import load_spec

SPECS = Path(__file__).resolve().parent.parent / "specs"


def main() -> None:
    stiffness = stiffness_study(load_spec(SPECS / "wei-simaan-2010-stiffness.yaml"))
    indices = stiffness.indices.as_array()
    print(f"Sec. 6.3, {len(stiffness.poses)} poses, K_P 2000 N/m, K_S 5 N m/rad:")
    for k, name in enumerate(("Frobenius norm", "manipulability", "ellipsoid volume", "isotropy")):
        print(f"  SPI {k + 1} ({name}): {indices[:, k].min():.4f} .. {indices[:, k].max():.4f}")
    first = stiffness.k_flex[0]
    print("  K_flex at the first pose [N/m, N; N, N m]:")
    print(np.array2string(first, precision=1, suppress_small=True))

    statics = statics_study(load_spec(SPECS / "wei-simaan-2010-singularity.yaml"))
    ratio = statics.manipulability_ratio
    print(f"Sec. 6.1, {len(statics.poses)} poses from A (20 mm) to B (-5 mm):")
    print(f"  manipulability ratio J^T J_psi_q^T : J^T: {ratio.min():.0f} .. {ratio.max():.0f}")
    for label, part in (("J^T", statics.actuators), ("J^T J_psi_q^T", statics.springs)):
        inverse = part.inverse_condition_number
        print(f"  1/cond({label}): {inverse[0]:.4f} at A, {inverse[-1]:.4f} at B")


if __name__ == "__main__":
    main()
