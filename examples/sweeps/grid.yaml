# A grid: both generators on the paper's task, the safety margin ε_τ of Eq. (19) from 0.05 to 0.3
# and the wheel torque limit ±τ_max at two values: 2 × 6 × 2 = 24 runs (product of the axes).
#   etg-drake sweep examples/sweeps/grid.yaml --out out/grid --workers 2
base:
  duration: 12.0
combine: product
axes:
  - field: generator
    values: [tg, etg]
  - field: controller.eps_tau
    grid: {start: 0.05, stop: 0.3, num: 6}
  - field: controller.tau_max      # the limits move together: one zipped group
    group: limit
    labels: ["0.2", "0.3"]
    values: [[0.2, 0.2], [0.3, 0.3]]
  - field: controller.tau_min
    group: limit
    values: [[-0.2, -0.2], [-0.3, -0.3]]
