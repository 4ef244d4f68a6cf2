# Wei & Simaan (2010), Sec. 6.1: statics along the paper's path (Figs. 4-6).
# The paper gives the geometry and the path; springs, epsilon and the wrench bound are not given
# for this section and are taken from Sec. 6.2 (1 N m/rad, 1 N, sqrt(3)).
# The paper calls it a path approaching a singularity. It does not give the working modes; with
# the paper robot's (every leg -1, design/conventions.md) this robot has no direct singularity at
# 0 deg anywhere in its reachable workspace (`preload statics ... --locate-singularity` scans it:
# det J keeps its sign) and J^T is best conditioned near the path's end. Mixed working modes
# (e.g. [-1, -1, 1]) do put direct singularities within 10 mm of the path.
schema_version: 1
name: "Wei & Simaan 2010, Sec. 6.1: the paper's statics path (20 mm to -5 mm)"
robot:
  base_radius: 200 mm
  platform_radius: 30 mm
  leg_length: 90 mm
  working_mode: [-1, -1, -1]
springs:
  stiffness: 1 N*m/rad
actuators:
  epsilon: 1 N
wrench:
  reference: [1 N, 1 N, 1 N*m]
task:
  path:
    segment: {start: [20 mm, 0 mm], end: [-5 mm, 0 mm]}
    orientation: 0 deg
    samples: 101
method: paper
