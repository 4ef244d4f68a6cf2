schema_version: 1
name: "Asymmetric 3-PRR (an example layout)"
robot:
  legs:
    - {base: [-60 mm, 40 mm], direction: -110 deg, anchor: [-28 mm, 14 mm], length: 55 mm, working_mode: -1}
    - {base: [0 mm, -55 mm], direction: 0 deg, anchor: [2 mm, -32 mm], length: 45 mm, working_mode: -1}
    - {base: [55 mm, 30 mm], direction: 125 deg, anchor: [25 mm, 16 mm], length: 60 mm, working_mode: -1}
springs:
  stiffness: [1 N*m/rad, 0.8 N*m/rad, 1.2 N*m/rad]
actuators:
  epsilon: 1 N
wrench:
  norm_bound: 1.7320508
task:
  path:
    polyline:
      waypoints: [[-8 mm, -5 mm], [8 mm, -5 mm], [8 mm, 6 mm], [-8 mm, 6 mm]]
      closed: true
    orientation: 0 deg
    samples: 400
