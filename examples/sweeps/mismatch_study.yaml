# The paper's experiment on robots that are not the controller's model (docs/controller.md,
# "Tracking the reference"): ETG with tracking, 12 s, on five plants.  The four plant fields
# form one zipped group, so there are five runs, one per case.
#   etg-drake sweep examples/sweeps/mismatch_study.yaml --out out/mismatch
# The paper's loop without tracking (the arm cases diverge): set
# base.controller.tracking.enabled to false.  TG: base.generator: tg.
base:
  generator: etg
  duration: 12.0
  controller:
    tracking: {enabled: true}
axes:
  - field: plant.tip_payload_mass
    group: case
    labels: [nominal, payload, x1.2, x0.8, friction2]
    values: [0.0, 0.5, 0.0, 0.0, 0.0]
  - field: plant.arm_mass_scale
    group: case
    values: [1.0, 1.0, 1.2, 0.8, 1.0]
  - field: plant.platform_mass_scale
    group: case
    values: [1.0, 1.0, 1.2, 0.8, 1.0]
  - field: plant.friction_scale
    group: case
    values: [1.0, 1.0, 1.0, 1.0, 2.0]
