schema_version: 1
name: "3-RPR with springs at the base pivots, lead-screw legs (an example layout)"
robot:
  architecture: 3-RPR
  legs:
    - {base: [0 mm, 200 mm], anchor: [-43.3 mm, 25 mm], stroke: [100 mm, 260 mm]}
    - {base: [-173.2 mm, -100 mm], anchor: [0 mm, -50 mm], stroke: [100 mm, 260 mm]}
    - {base: [173.2 mm, -100 mm], anchor: [43.3 mm, 25 mm], stroke: [100 mm, 260 mm]}
springs:
  stiffness: 20 N*m/rad
  location: base
actuators:
  epsilon: 1 N
wrench:
  reference: [1 N, 1 N, 0.1 N*m]
task:
  workspace:
    disk: {center: [0 mm, 0 mm], radius: 20 mm}
    resolution: 1 mm
    orientation: 0 deg
