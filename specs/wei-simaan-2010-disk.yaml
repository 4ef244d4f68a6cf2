# Wei & Simaan (2010), Sec. 6.2.2: workspace-based preload determination, the 10 mm disk.
# The paper scans the boundary circle (Sec. 4.2) and states the preloads at its start, so the
# springs are mounted at [10 mm, 0, 0] (home_pose); the preloads equal Table 2 / Table 3's last row.
schema_version: 1
name: "Wei & Simaan 2010, Sec. 6.2.2: 10 mm disk"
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
  cases:
    - [0 N, 0 N, 1.73 N*m]
task:
  workspace:
    disk: {center: [0 mm, 0 mm], radius: 10 mm}
    resolution: 0.5 mm
    orientation: 0 deg
    boundary_samples: 360
  home_pose: [10 mm, 0 mm, 0 deg]
method: paper
