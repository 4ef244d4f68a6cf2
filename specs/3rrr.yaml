schema_version: 1
name: "3-RRR with springs at the platform joints, geared motors (an example layout)"
robot:
  architecture: 3-RRR
  legs:
    - {base: [0 mm, 150 mm], anchor: [0 mm, 40 mm], proximal: 80 mm, distal: 80 mm, working_mode: 1}
    - {base: [-129.9 mm, -75 mm], anchor: [-34.64 mm, -20 mm], proximal: 80 mm, distal: 80 mm, working_mode: 1}
    - {base: [129.9 mm, -75 mm], anchor: [34.64 mm, -20 mm], proximal: 80 mm, distal: 80 mm, working_mode: 1}
springs:
  stiffness: 0.5 N*m/rad
  location: platform
actuators:
  epsilon: 0.02 N*m
wrench:
  force_bound: 2 N
  moment_bound: 0.1 N*m
task:
  path:
    circle: {center: [0 mm, 0 mm], radius: 15 mm}
    orientation: 0 deg
    samples: 360
