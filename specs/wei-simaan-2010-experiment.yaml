# Wei & Simaan (2010), Sec. 7: the experimental robot and its 10 mm circle (Sec. 7.2.1).
# Given by the paper: leg 100 mm, platform side 100 mm (circumradius 100/sqrt(3) = 57.735 mm),
# actuator travel 140 mm, spring rate 0.755 N m/rad, epsilon 1 N (measured friction), a 2 N force
# along x, and the mounted preloads 0.94, 0.97, 0.96 N m (Table 4 and Sec. 7.2).
# ASSUMED (the paper does not give them): base circumradius 250 mm (every leg then reaches the
# whole path with about 40 mm of slider travel, well inside the 140 mm stroke, whose position on
# each side is not given, so no stroke limit is set); the path starts at the base centre, where the
# EE was assembled; orientation 0.
schema_version: 1
name: "Wei & Simaan 2010, Sec. 7: experimental robot, 10 mm circle (base radius assumed)"
robot:
  base_radius: 250 mm          # assumed
  platform_radius: 57.735 mm   # side 100 mm
  leg_length: 100 mm
  working_mode: [-1, -1, -1]
springs:
  stiffness: 0.755 N*m/rad
actuators:
  epsilon: 1 N
wrench:
  norm_bound: 2                # the 2 N force of Sec. 7.2.1
  cases:
    - [2 N, 0 N, 0 N*m]
task:
  path:
    # "the circular path centered at [-10 mm, 0, 0] away from the starting point"
    circle: {center: [-10 mm, 0 mm], radius: 10 mm, start_angle: 0 deg, direction: ccw}
    orientation: 0 deg
    samples: 360
method: paper
design:
  preloads: [0.94 N*m, 0.97 N*m, 0.96 N*m]   # Sec. 7.2: as measured on the assembled robot
