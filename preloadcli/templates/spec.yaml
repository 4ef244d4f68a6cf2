# A preloadcli spec (schema_version 1), written by `preload init`. As written, with its optional
# blocks commented out, it solves (certified, in a few seconds):
#   preload solve THIS_FILE
# It describes the robot of Wei & Simaan 2010, Sec. 6.2.1 on a 10 mm circle; change it to yours.
# The commented blocks show each key's syntax with example values, not a tested design: with the
# tolerances block uncommented the certified solve proves the design for every manufactured robot
# within those tolerances, which takes far longer (it had not finished after 15 minutes on a busy
# 2-core machine) and may need a larger analysis.certify budget, or --no-certify (sampled).
#
# Quantities are plain numbers in SI units (m, rad, N, N m, N m/rad, N/m) or strings with a unit:
#   lengths     m, cm, mm, um                  "50 mm"
#   angles      rad, mrad, deg                 "10 deg"   (a plain number is in radians)
#   forces      N, mN, kN                      "1 N"
#   moments     N*m (or Nm), N*mm, ...         "1 N*m"
#   stiffness   N*m/rad (torsional), N/m, N/mm (linear)
#   dynamics    kg, g (mass); kg*m^2 (inertia); s, ms; m/s, m/s^2, m/s^3; rad/s, rad/s^2
# Unknown keys are errors. Keys marked "optional" may be left out; the default is given.
# Editors can validate this file against the JSON Schema printed by `preload schema`.

schema_version: 1                 # required; the only allowed value is 1
name: "My 3-PRR robot"            # optional free text, copied into reports (default "")

robot:                            # the robot: the paper's symmetric 3-PRR by its shorthand here
  # architecture: 3-PRR           # optional: 3-PRR (default), 3-RRR or 3-RPR
  base_radius: 100 mm             # > 0, length: circumradius of the equilateral base triangle
  platform_radius: 30 mm          # > 0, length, < base_radius / 2: circumradius of the platform
  leg_length: 50 mm               # > 0, length: slider joint to platform joint
  working_mode: [-1, -1, -1]      # optional: inverse-kinematics branch per leg, each -1 or 1
  # stroke: [-80 mm, 80 mm]       # optional: slider travel limits [min, max], lengths, min < max
  # platform:                     # optional mass properties (docs/dynamics.md; massless if absent)
  #   mass: 0.2 kg                # >= 0, mass
  #   inertia: 4.5e-5 kg*m^2      # >= 0, about the centre of mass (or a 3x3 matrix, pos. def.)
  #   center: [0 mm, 0 mm]        # optional: centre of mass in the platform frame (default 0)
  # links: [{mass: 0.02 kg, inertia: 4e-6 kg*m^2, center: [25 mm, 0 mm]}]  # optional: each
  #                               # leg's moving links base to platform (3-PRR: leg; 3-RRR:
  #                               # proximal, distal; 3-RPR: cylinder, piston), in link frames
  # Instead of the shorthand, any layout: three legs, bases in the base frame, anchors (the
  # platform joints) in the platform frame.
  # legs:                         # 3-PRR: a slider line through base along direction
  #   - {base: [-43.3 mm, 25 mm], direction: -120 deg, anchor: [-25.98 mm, 15 mm],
  #      length: 50 mm, working_mode: -1, stroke: [-80 mm, 80 mm]}   # working_mode, stroke opt.
  #   - ...                       # three legs in all
  # 3-RRR (architecture: 3-RRR): base = the actuated joint A, proximal/distal link lengths,
  #   working_mode +1 when the elbow is left of A -> anchor (default +1):
  #   - {base: [0 mm, 100 mm], anchor: [0 mm, 30 mm], proximal: 60 mm, distal: 60 mm}
  # 3-RPR (architecture: 3-RPR): base = the passive pivot A; q = |anchor - A|, stroke optional:
  #   - {base: [0 mm, 100 mm], anchor: [0 mm, 30 mm], stroke: [40 mm, 120 mm]}

springs:                          # the torsional springs (flexures) at the passive joints
  stiffness: 1 N*m/rad            # > 0, torsional stiffness: one value, or [k1, k2, k3]
  # location: platform            # optional: platform (default), elbow (3-RRR), base (3-RPR)
  # kind: ideal                   # optional: ideal (default, a rate only), helical_torsion, leaf
  #                               # or notch: a real part whose rate replaces stiffness (docs/springs.md)
  # material: music_wire          # a real part's material: music_wire, chrome_silicon,
  #                               # stainless_302, en10270_1_sm, en10270_3_1_4310_ns,
  #                               # aluminium_7075_t6, titanium_6al4v, or its values:
  #   E: 200 GPa                  # Young's modulus
  #   G: 80 GPa                   # optional shear modulus (recorded)
  #   yield_strength: 1500 MPa    # the static strength (or tensile_strength: one is needed)
  #   tensile_strength: 1800 MPa  # Goodman's line
  #   fatigue_strength: 600 MPa   # fully reversed endurance limit (Goodman's line)
  #   density: 7850               # optional, kg/m^3: the part's mass
  # part: {wire: 2.2 mm, coil_diameter: 16 mm, body_turns: 5.5, legs: 50 mm, arbor: 10 mm}
  #                               # helical_torsion; leaf {length, thickness, width};
  #                               # notch {radius, thickness, width}
  # size:                         # or, for `preload solve`: choose the part (no part, no stiffness)
  #   dimensions: {coil_diameter: [5 mm, 20 mm], body_turns: [2, 10], legs: 30 mm}  # value or range
  #   steps: {coil_diameter: 1 mm, body_turns: 0.5}  # catalogue steps (default: 8 per range)
  #   series: {wire: [0.8 mm, 1.0 mm, 1.2 mm]}       # catalogue values instead of a range
  #   objective: material         # material (least mass, default) or stiffness (stiffest)
  #   max_solves: 60              # integer >= 1: most candidates solved, best first

actuators:                        # the actuators (sliders, lead screws; motors for a 3-RRR)
  epsilon: 1 N                    # >= 0, force (a moment for a 3-RRR): backlash-free while
  #                               # every actuator effort > -epsilon
  # stiffness: 2000 N/m           # optional, > 0, linear stiffness (N m/rad for a 3-RRR)
  #                               # (needed by `preload stiffness`)
  # moving_mass: 0.1 kg           # optional, >= 0, one or three: carriage mass (3-PRR), rotor
  #                               # inertia kg*m^2 (3-RRR), reflected drive mass (3-RPR)

wrench:                           # the external wrenches [fx, fy, mz] the environment may apply;
  #                               # exactly one of reference, norm_bound, force_bound (with
  #                               # moment_bound), box and ellipsoid; method paper takes only
  #                               # reference or norm_bound, and no offset
  reference: [1 N, 1 N, 1 N*m]    # [force, force, moment]: the bound is this wrench's norm
  # norm_bound: 1.7320508         # >= 0, a bound on the Euclidean norm of [fx, fy, mz] in SI
  #                               # (N and N m mixed, as in the paper)
  # force_bound: 1 N              # >= 0, force: a bound on ||(fx, fy)||; needs moment_bound
  # moment_bound: 1 N*m           # >= 0, moment: a bound on |mz|; goes with force_bound
  # box: [1 N, 1 N, 1 N*m]        # half-widths >= 0: |fx| <= bx, |fy| <= by, |mz| <= bm
  # ellipsoid: [1 N, 1 N, 1 N*m]  # semi-axes >= 0: (fx/a)^2 + (fy/b)^2 + (mz/c)^2 <= 1
  # offset: [0 N, -2 N, 0 N*m]    # optional (default [0, 0, 0]): a constant wrench added to every
  #                               # admissible one (payload, gravity, process force)
  cases:                          # optional (default none): particular wrenches to evaluate too
    - [0 N, 0 N, 1.73 N*m]        # [force, force, moment]

task:                             # exactly one of path and workspace
  path:                           # exactly one of circle, segment, polyline, spiral and csv
    circle:                       # a full circle, traversed once from start_angle
      center: [0 mm, 0 mm]        # optional, [x, y] lengths (default [0, 0])
      radius: 10 mm               # > 0, length
      start_angle: 0 deg          # optional, angle of the first pose about the centre (default 0)
      direction: ccw              # optional: ccw (default) or cw
    # segment: {start: [0 mm, 0 mm], end: [10 mm, 0 mm]}    # two distinct points, both included
    # polyline:
    #   waypoints: [[0 mm, 0 mm], [10 mm, 0 mm], [10 mm, 10 mm]]  # >= 2 points, neighbours differ
    #   closed: false             # optional: true returns to the first waypoint (default false)
    # spiral:                     # Archimedean, from the edge to the centre (paper Sec. 7.2.2)
    #   center: [0 mm, 0 mm]      # optional, where it ends (default [0, 0])
    #   radius: 10 mm             # > 0, where it starts
    #   turns: 3                  # > 0, number of turns
    #   start_angle: 0 deg        # optional (default 0)
    #   direction: ccw            # optional: ccw (default) or cw
    # csv: poses.csv              # a file in this one's folder, with a header such as
    #                             # x [mm], y [mm], theta [deg] (then no orientation, samples)
    # allow_outside: false        # optional, with csv: true allows a file outside this folder
    orientation: 0 deg            # optional, angle: platform orientation along the path (default 0)
    samples: 360                  # optional, integer >= 2: poses along the path (default 360)
    # timing:                     # optional time law along a circle or segment (dynamics)
    #   profile: trapezoidal      # trapezoidal (default), s_curve or constant
    #   duration: 1 s             # > 0, time: the time of the path; or instead
    #   speed: 0.1 m/s            # > 0, speed: the cruise speed
    #   acceleration: 0.5 m/s^2   # > 0, acceleration limit (trapezoidal, s_curve)
    #   jerk: 50 m/s^3            # > 0, jerk limit (s_curve)
  # workspace:                    # instead of path: a region of positions on a square grid
  #   disk: {center: [0 mm, 0 mm], radius: 10 mm}           # exactly one of disk, rectangle and
  #   # rectangle: {min: [-5 mm, -5 mm], max: [5 mm, 5 mm]} #   polygon; rectangle: min < max
  #   # polygon: {vertices: [[0 mm, 0 mm], [10 mm, 0 mm], [0 mm, 10 mm]]}
  #   #                           # >= 3 vertices in order, the first not repeated at the end
  #   resolution: 0.5 mm          # > 0, length: grid spacing
  #   orientation: 0 deg          # optional, an angle (default 0), or a range:
  #   # orientation: {min: -5 deg, max: 5 deg, samples: 11}
  #   #                           # min <= max; samples >= 1, and 1 exactly when min == max
  #   boundary_samples: 360       # optional, integer >= 2: poses along the boundary (default 360)
  # motion:                      # optional bounds on any motion in the task (dynamics)
  #   max_speed: 0.1 m/s          # >= 0 (default 0), speed of the platform's reference point
  #   max_acceleration: 1 m/s^2   # >= 0 (default 0)
  #   max_angular_speed: 1 rad/s  # >= 0 (default 0)
  #   max_angular_acceleration: 10 rad/s^2   # >= 0 (default 0)
  # home_pose: [10 mm, 0 mm, 0 deg]   # optional [x, y, theta]: where the springs are mounted and
  #                                   # the preloads stated; default a path's first pose, a
  #                                   # workspace's centre at its middle orientation

method: robust                    # optional: robust (default; the exact minimum preload, a convex
#                                 # program over every pose and actuator) or paper (the paper's
#                                 # algorithm, Sec. 4, Eq. 31)
# objective: energy               # optional, for method robust: energy (default; the springs'
#                                 # elastic energy at the home pose, the paper's F), max_torque
#                                 # (the largest preload) or sum (the sum of the preloads)

# limits:                         # optional design limits beyond epsilon
#   margin: 0 N                   # >= 0, force (default 0): every actuator force must stay
#                                 # >= -epsilon + margin
#   max_spring_torque: 2 N*m      # optional, moment, one value or three: the largest torque each
#                                 # spring may take anywhere on the task
#   min_spring_torque: 0 N*m      # optional, moment, one value or three, below max_spring_torque:
#                                 # the smallest (e.g. 0: a spring never reverses)
#   max_spring_travel: 90 deg     # optional, angle >= 0, one value or three: the largest range a
#                                 # spring's angle may sweep over the task
#   max_assembly_angle: 360 deg   # optional, angle >= 0, one value or three: the largest wind-up
#                                 # of a spring when mounted (|preload| / stiffness); without it
#                                 # a spring wound more than a turn is warned of
#   stress_safety: 1.2            # > 0 (default 1): a real spring part's strength over its
#                                 # largest stress anywhere on the task
#   fatigue_safety: 1.5           # optional, > 0: a real part's Goodman factor over the task
#                                 # (default 1 where the material has fatigue data)

# analysis:                       # optional numerical settings
#   psi_mode: exact               # exact (default) or integrated (diagnostic forward Euler, paths)
#   integration_steps: 24         # integer >= 2 (default 24): Euler steps for psi_mode integrated
#   condition_limit: 1.0e6        # number > 1 (default 1e6): poses whose condition number of J
#                                 # exceeds it are treated as singular (an error naming the pose)
#   max_poses: 10000000           # integer >= 1 (default 1e7): most task poses analysed
#   tolerance_samples: 100        # integer >= 0 (default 100): manufactured robots drawn within
#                                 # the tolerances by a sampled verdict (--no-certify); 0: none
#   certify:                      # budgets of the certifier (every command's default verdict)
#     max_boxes: 2000000          # integer >= 1: most boxes of the branch and bound
#     time_limit: 600             # seconds > 0, for the whole certification (refine + proof)
#     max_memory: 2GiB            # most memory it holds ("300MB", "2GiB"): then undecided
#     min_width: 1.0e-9           # smallest box, as a fraction of a task parameter's range
#     precision: 0.01             # tighten the certified lower bound to this [N; N m for
#                                 # revolute actuators] (0: verdict only)

# tolerances:                     # optional manufacturing tolerances, +- half-widths, each leg and
#                                 # spring independently; the certified verdict holds for all
#   robot:                        # of them (shorthand keys for the paper's robot; base, anchor,
#     base_radius: 0.1 mm         # length, direction, proximal, distal for legs of each kind)
#     platform_radius: 0.05 mm    # each platform joint radially
#     leg_length: 0.05 mm         # each leg
#     # base: 0.1 mm              # each coordinate of each base point (legs)
#     # anchor: 0.05 mm           # each coordinate of each platform joint (legs)
#     # length: 0.05 mm           # 3-PRR legs; proximal, distal: 3-RRR links
#     # direction: 0.1 deg        # 3-PRR slider lines
#     # proximal: 0.05 mm         # 3-RRR proximal links
#     # distal: 0.05 mm           # 3-RRR distal links
#   springs:
#     stiffness: 10 %             # each spring's rate, relative (or 0.1)
#     assembly_angle: 0.5 deg     # each spring's assembly (wind-up) angle

# design:                         # optional: a design for `preload check` (and `preload batch`)
#   preloads: [0.6148 N*m, 0.8137 N*m, 0.9965 N*m]  # moments: spring torques at the home pose
#   # assembly_angles: [35 deg, 47 deg, 57 deg]     # or, instead: wind-up of each spring from
#   #                                               # its free angle at the home pose, angles
#   home_pose: [10 mm, 0 mm, 0 deg]  # optional [x, y, theta]: where the preloads are stated

# gravity: [0, -9.81 m/s^2]       # optional: gravity in the robot's plane, base frame, [gx, gy]
#                                 # accelerations (a vertical robot); loads the bodies' masses

# sweep:                          # optional: a design-space sweep for `preload sweep` (solve,
#                                 # check and the studies leave it aside)
#   vary:                         # dotted keys of this spec and their values; the designs are
#                                 # every combination, the last key varying fastest
#     robot.leg_length: 40 mm..70 mm:7     # START..STOP:N, N evenly spaced, both ends included
#     springs.stiffness: [0.5 N*m/rad, 1 N*m/rad, 2 N*m/rad]   # or a list (or "v1,v2,v3")
#     # robot.legs.0.length, springs.stiffness.0, actuators.epsilon, wrench.norm_bound, ...
#   objective: energy             # optional: what ranks the designs: energy, max_torque, sum
#                                 # (least first), margin, spi1-spi4 (largest first); default
#                                 # the spec's objective
