# The experiment of Section 5.2: q0 and p_f of the paper, Table 1's parameters.
# Every key is optional; left out, it takes the value shown here (or the documented default).
#   etg-drake simulate examples/paper_scenario.yaml --generator tg
q0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.39269908169872414, 0.39269908169872414, 0.0]
target: [2.0, 1.0, 0.3]
generator: etg        # tg: Eq. (12), Fig. 1;  etg: Eq. (17) with the virtual control, Fig. 2
duration: 12.0        # s
tolerance_m: 0.0037   # task-time tolerance (docs/paper-notes.md, item 11)
robot:
  r: 0.05             # Table 1 prints 0.005; see docs/paper-notes.md, item 1
controller:
  tau_min: [-0.2, -0.2]
  tau_max: [0.2, 0.2]
  eps_tau: 0.1
  rho_min: 0.01
  rho_max: 10.0
  u_initial: largest_feasible
  # The joint-level tracking loop (not in the paper) holds the elastic arm at the target; the paper's
  # own loop is `tracking: {enabled: false}` (docs/plant.md, "Which loop holds the elastic arm").
  tracking: {enabled: true, arm_frequency_hz: 1.0}
plant:
  rigid_arm: false
