# The time-warp random suite (docs/timewarp.md): etg_timewarp on random point-to-point tasks (a target 0.8-2.8 m away in
# any direction at 0.3 m height, any initial heading, the paper's arm pose, 15 s) on the elastic arm
# with the experiment's controller (the tracking loop, the scenario's default).
# examples/sweeps/timewarp_random_etg.yaml is the paper's ETG on the same tasks (same draw, seed 0).
#   nice -n 10 etg-drake sweep examples/sweeps/timewarp_random.yaml --workers 2 --out out/tw_random
#   nice -n 10 etg-drake sweep examples/sweeps/timewarp_random_etg.yaml --workers 2 --out out/tw_random_etg
#   python benchmarks/random_suite.py --sweep out/tw_random out/tw_random_etg   # docs/timewarp.md's tables
base:
  generator: etg_timewarp
  duration: 15.0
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
