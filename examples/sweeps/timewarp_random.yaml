# Issue 14's random suite: random point-to-point tasks (a target 0.8-2.8 m away in any direction at
# 0.3 m height, any initial heading, the paper's arm pose, 15 s) on the elastic arm with the
# experiment's controller (tracking on, the scenario's default), the paper's ETG and etg_timewarp
# on the same tasks (draws outermost, so each task's two runs are next to each other).
#   nice -n 10 etg-drake sweep examples/sweeps/timewarp_random.yaml --workers 2 --out out/timewarp_random
#   python benchmarks/random_suite.py --sweep out/timewarp_random     # the tables of docs/controller.md
base:
  duration: 15.0
axes:
  - field: generator
    values: [etg, etg_timewarp]
random:
  n: 30
  seed: 0
  tasks:
    radius_min: 0.8
    radius_max: 2.8
    z_min: 0.3
    z_max: 0.3
    heading_min: -3.141592653589793
    heading_max: 3.141592653589793
