# Wear, weather and sensor faults on the keypoints route (issue 22):
#   tunnel-cosim simulate scenarios/keypoints.ssp --scenario scenarios/faults.yaml
# libcosim's scenario format (time, model, variable, action, value) with our ramp and
# duration; tests/cli_scenario.rs reads every affected variable before and after.
description: wear, weather and sensor faults on the keypoints route
defaults: {model: robot, action: override}
events:
  # The left drive loses 30 % of its gain.
  - {time: 20, variable: drive_gain_left, value: 0.7}
  # A wet section: both tracks' slip doubled for 40 s.
  - {time: 40, variable: slip_scale_left, value: 2, duration: 40}
  - {time: 40, variable: slip_scale_right, value: 2, duration: 40}
  # A payload: the motor time constant goes from 0.1 to 0.3 s over 10 s.
  - {time: 60, variable: motor_time_constant, action: ramp, value: 0.3, duration: 10}
  # The heading sensor: a 1° bias step, then stuck for 2 s, then losing a fifth of its
  # samples for 10 s.
  - {time: 90, model: sensors, variable: fault_signal, value: theta}
  - {time: 90, model: sensors, variable: fault_bias, value: 0.0174533}
  - {time: 120, model: sensors, variable: fault_stuck, value: true, duration: 2}
  - {time: 150, model: sensors, variable: fault_dropout, value: 0.2, duration: 10}
