# The time-warp random suite on a seed not used for tuning: the paper's ETG and etg_timewarp on 30
# random point-to-point tasks drawn with seed 1 (the defaults of etg_timewarp, lookahead_torque_fraction
# among them, were chosen on the seed-0 suite of timewarp_random.yaml); same distribution, 15 s, the
# elastic arm with the experiment's controller.
#   nice -n 10 etg-drake sweep examples/sweeps/timewarp_random_validation.yaml --workers 2 --out out/tw_validation
#   python benchmarks/random_suite.py --sweep out/tw_validation --seed 1   # the table of docs/timewarp.md
base:
  duration: 15.0
axes:
  - field: generator
    values: [etg, etg_timewarp]
random:
  n: 30
  seed: 1
  tasks:
    radius_min: 0.8
    radius_max: 2.8
    z_min: 0.3
    z_max: 0.3
    heading_min: -3.141592653589793
    heading_max: 3.141592653589793
