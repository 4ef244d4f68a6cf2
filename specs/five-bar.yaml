schema_version: 1
name: "Five-bar (2-RRR) with springs at the elbows, both elbows out, geared motors (an example layout)"
robot:
  architecture: 2-RRR
  legs:
    - {base: [-50 mm, 0 mm], proximal: 80 mm, distal: 110 mm, working_mode: 1}
    - {base: [50 mm, 0 mm], proximal: 80 mm, distal: 110 mm, working_mode: -1}
springs:
  stiffness: 0.5 N*m/rad
  location: elbow
actuators:
  epsilon: 0.02 N*m
  stiffness: 50 N*m/rad
wrench:
  force_bound: 2 N
task:
  path:
    circle: {center: [0 mm, 130 mm], radius: 15 mm}
    samples: 360
