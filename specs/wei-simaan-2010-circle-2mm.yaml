# Wei & Simaan (2010), Sec. 6.2.2 / Table 3: the 2 mm circle of the same robot.
# Its preloads are those the paper then checks on the 10 mm circle (Fig. 9).
schema_version: 1
name: "Wei & Simaan 2010, Table 3: 2 mm circle"
robot:
  base_radius: 100 mm
  platform_radius: 30 mm
  leg_length: 50 mm
  working_mode: [-1, -1, -1]
springs:
  stiffness: 1 N*m/rad
actuators:
  epsilon: 1 N
wrench:
  reference: [1 N, 1 N, 1 N*m]
task:
  path:
    circle: {center: [0 mm, 0 mm], radius: 2 mm, start_angle: 0 deg, direction: ccw}
    orientation: 0 deg
    samples: 360
method: paper
