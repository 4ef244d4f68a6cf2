# Wei & Simaan (2010), Sec. 6.2.1: path-based preload determination (Table 2).
# Run:  preload solve specs/wei-simaan-2010-path.yaml
schema_version: 1
name: "Wei & Simaan 2010, Sec. 6.2.1: 10 mm circle (Table 2)"
robot:
  base_radius: 100 mm          # circumradius of the equilateral base triangle
  platform_radius: 30 mm       # circumradius of the equilateral platform triangle
  leg_length: 50 mm
  working_mode: [-1, -1, -1]   # the paper's inverse-kinematics branch
springs:
  stiffness: 1 N*m/rad         # Sec. 6.2.1, assumption 5
actuators:
  epsilon: 1 N                 # backlash-free while every actuator force > -1 N (assumption 4)
wrench:
  reference: [1 N, 1 N, 1 N*m] # assumption 3: m = 3, bound sqrt(3)
  cases:
    - [1 N, 1 N, 1 N*m]
    - [0 N, 0 N, 1.73 N*m]     # Fig. 8(a); its max_scale gives the boundary moment of Fig. 8(b)
task:
  path:
    circle: {center: [0 mm, 0 mm], radius: 10 mm, start_angle: 0 deg, direction: ccw}
    orientation: 0 deg
    samples: 360
method: paper
