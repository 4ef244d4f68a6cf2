# Wei & Simaan (2010), Sec. 6.3: stiffness with and without preloaded flexures (Figs. 10-11).
# Run:  preload stiffness specs/wei-simaan-2010-stiffness.yaml
# The robot of Sec. 6.2 traces the same 10 mm circle at a fixed orientation; K_P and K_S are those
# of Sec. 6.3 (K_P / K_S = 400). epsilon and the wrench bound are not used by the stiffness study
# and are those of Sec. 6.2.1, so that the spec also solves.
schema_version: 1
name: "Wei & Simaan 2010, Sec. 6.3: stiffness along the 10 mm circle"
robot:
  base_radius: 100 mm          # Sec. 6.2.1, assumption 1
  platform_radius: 30 mm
  leg_length: 50 mm
  working_mode: [-1, -1, -1]
springs:
  stiffness: 5 N*m/rad         # K_S, Sec. 6.3
actuators:
  epsilon: 1 N
  stiffness: 2000 N/m          # K_P, Sec. 6.3
wrench:
  reference: [1 N, 1 N, 1 N*m]
task:
  path:
    circle: {center: [0 mm, 0 mm], radius: 10 mm, start_angle: 0 deg, direction: ccw}
    orientation: 0 deg         # "The EE maintains its orientation while tracing the path."
    samples: 360
method: paper
