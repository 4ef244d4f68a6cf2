"""Design a 3-RRR robot's platform springs from Python: solve, certify, and try tolerances.

The robot is given as a mapping (the same keys as a YAML spec): three legs, each an actuated
revolute joint at the base (a geared motor whose gear has backlash), a proximal and a distal
link, and a torsional spring at the platform joint. Efforts of revolute actuators are torques,
so epsilon is in N m.

Run:  python examples/design_3rrr.py
"""

import preloadcli

LEGS = [  # base joint A, platform joint (platform frame), link lengths, elbow to the left
    {"base": ["0 mm", "150 mm"], "anchor": ["0 mm", "40 mm"], "proximal": "80 mm",
     "distal": "80 mm", "working_mode": 1},
    {"base": ["-129.9 mm", "-75 mm"], "anchor": ["-34.64 mm", "-20 mm"], "proximal": "80 mm",
     "distal": "80 mm", "working_mode": 1},
    {"base": ["129.9 mm", "-75 mm"], "anchor": ["34.64 mm", "-20 mm"], "proximal": "80 mm",
     "distal": "80 mm", "working_mode": 1},
]  # fmt: skip

SPEC = {
    "schema_version": 1,
    "name": "3-RRR designed from Python",
    "robot": {"architecture": "3-RRR", "legs": LEGS},
    "springs": {"stiffness": "0.5 N*m/rad", "location": "platform"},
    "actuators": {"epsilon": "0.02 N*m"},
    "wrench": {"force_bound": "2 N", "moment_bound": "0.1 N*m"},
    "task": {"path": {"circle": {"radius": "15 mm"}, "samples": 120}},
}


def main() -> None:
    spec = preloadcli.load_spec(SPEC)
    design = preloadcli.solve(spec)  # certified over the continuous circle
    print(f"{design.architecture}: preloads {[round(t, 6) for t in design.preloads]} N m")
    print(
        f"certificate: {design.certificate.status}, lower bounds "
        f"{[round(b, 5) for b in design.certificate.lower_bound]} {design.effort_unit}"
    )
    price = design.certification_price
    print(f"certification costs {price.extra_energy:.3g} J over the sampled optimum")

    toleranced = dict(SPEC, tolerances={"springs": {"stiffness": "5 %"}})
    check = preloadcli.check(
        preloadcli.load_spec(toleranced),
        design.preloads,
        home_pose=design.home_pose,
        tolerance_samples=200,
    )
    samples = check.tolerance_samples
    print(
        f"with +-5 % spring rates: {samples.failing} of {samples.robots} manufactured robots "
        f"can have backlash (worst margin {samples.worst_margin:.4g} {check.effort_unit})"
    )


if __name__ == "__main__":
    main()
