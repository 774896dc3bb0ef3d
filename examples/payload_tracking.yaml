# The paper's experiment on a robot that is not the model: a 0.5 kg payload at the tip.
# The paper's loop (controller.tracking.enabled: false) lets such an arm sag until it diverges
# (at 0.31 s); with tracking, the generator runs on its own reference model and a joint-space
# PID makes the robot follow it (docs/controller.md, "Tracking the reference").
#   etg-drake simulate examples/payload_tracking.yaml --out out/payload
generator: etg
duration: 10.0
controller:
  tracking:
    enabled: true
    wheel_frequency_hz: 1.0
    arm_frequency_hz: 3.0
    damping_ratio: 0.7
    wheel_integral_time_s: 0.0
    arm_integral_time_s: 0.5
    velocity_filter_s: 0.01
plant:
  tip_payload_mass: 0.5
