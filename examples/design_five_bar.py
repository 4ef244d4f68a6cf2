"""Design a five-bar's (2-RRR) springs from Python: solve, certify, sample, design for tolerances.

The five-bar is the most common cheap planar parallel robot: two geared motors at the base,
each turning a proximal link; the two distal links meet at the end effector, a point (two
degrees of freedom, no orientation). The gears have backlash; torsional springs at the elbows
keep each motor's torque above -epsilon for every force of at most 2 N the end effector may
take along the task. The wrench set holds forces only (a point takes no moment), and efforts
of revolute motors are torques, so epsilon is in N m.

Run:  python examples/design_five_bar.py
"""

import preloadcli

LEGS = [  # base joint, link lengths; the two elbows point outwards
    {"base": ["-50 mm", "0 mm"], "proximal": "80 mm", "distal": "110 mm", "working_mode": 1},
    {"base": ["50 mm", "0 mm"], "proximal": "80 mm", "distal": "110 mm", "working_mode": -1},
]

SPEC = {
    "schema_version": 1,
    "name": "five-bar designed from Python",
    "robot": {"architecture": "2-RRR", "legs": LEGS},
    "springs": {"stiffness": "0.5 N*m/rad", "location": "elbow"},
    "actuators": {"epsilon": "0.02 N*m"},
    "wrench": {"force_bound": "2 N"},
    "task": {"path": {"circle": {"center": ["0 mm", "130 mm"], "radius": "15 mm"},
                      "samples": 120}},
}  # fmt: skip


def main() -> None:
    spec = preloadcli.load_spec(SPEC)
    design = preloadcli.solve(spec)  # certified over the continuous circle
    print(f"{design.architecture}: preloads {[round(t, 6) for t in design.preloads]} N m")
    print(
        f"certificate: {design.certificate.status}, lower bounds "
        f"{[round(b, 5) for b in design.certificate.lower_bound]} {design.effort_unit}"
    )

    # Random forces within the bound never give a torque below the closed form's minimum.
    sampled = preloadcli.check(spec, design.preloads, home_pose=design.home_pose, monte_carlo=2000)
    lowest = sampled.monte_carlo.lowest_actuator_force
    print(
        f"2000 random forces per pose: lowest torques {[round(t, 5) for t in lowest]} N m, "
        f"closed form {[round(t, 5) for t in sampled.min_actuator_force]} N m"
    )

    toleranced = preloadcli.load_spec(
        dict(SPEC, tolerances={"robot": {"proximal": "0.05 mm", "distal": "0.05 mm"}})
    )
    check = preloadcli.check(
        toleranced,
        design.preloads,
        home_pose=design.home_pose,
        certify=False,
        tolerance_samples=100,
    )
    samples = check.tolerance_samples
    print(
        f"with +-0.05 mm on the links: {samples.failing} of {samples.robots} manufactured robots "
        f"can have backlash (worst margin {samples.worst_margin:.4g} {check.effort_unit})"
    )

    # A design certified for every robot within the tolerances, over the continuous circle.
    robust = preloadcli.solve(toleranced)
    print(
        f"tolerance-aware: preloads {[round(t, 6) for t in robust.preloads]} N m, "
        f"{robust.certificate.status}, lower bounds "
        f"{[round(b, 5) for b in robust.certificate.lower_bound]} N m"
    )


if __name__ == "__main__":
    main()
