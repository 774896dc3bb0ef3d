# Monte-Carlo: random point-to-point tasks (a target 0.8-2.8 m away at 0.3 m height, any
# initial heading) on robots whose arm and platform masses and wheel friction are off the
# model's by up to ±20% and ×0.5-2, ETG with tracking.  n draws; the same seed gives the same runs.
#   etg-drake sweep examples/sweeps/random.yaml --out out/monte-carlo
#   etg-drake sweep examples/sweeps/random.yaml --random 200 --seed 3 --out out/mc200   # N and seed from the command
base:
  generator: etg
  duration: 15.0
  controller:
    tracking: {enabled: true}
random:
  n: 20
  seed: 0
  tasks:
    radius_min: 0.8
    radius_max: 2.8
    z_min: 0.3
    z_max: 0.3
    heading_min: -3.141592653589793
    heading_max: 3.141592653589793
  uniform:
    - {field: plant.arm_mass_scale, low: 0.8, high: 1.2}
    - {field: plant.platform_mass_scale, low: 0.8, high: 1.2}
    - {field: plant.friction_scale, low: 0.5, high: 2.0}
