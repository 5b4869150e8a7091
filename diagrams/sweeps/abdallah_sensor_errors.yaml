# Force-sensor errors on Abdallah's position-only task: a bias (from 0.5 s) and white noise on
# the right hand's f_x, the consistency monitor off so that the run shows their effect on the
# closed loop (README "Failure behaviour" gives the detection side).
description: "Abdallah position-only: right-hand f_x bias 0..2 N and noise sigma 0..1 N"
scenario: abdallah_position_only
compute: [metrics]
overrides:
  safety.consistency_monitor: false
  faults:
    - {kind: bias, index: 0, value: 0.0, start_s: 0.5}
    - {kind: noise, index: 0, sigma: 1.0e-9, seed: 3}
parameters:
  faults[0].value: {values: [0.0, 0.5, 1.0, 2.0]}
  faults[1].sigma: {values: [1.0e-9, 0.5, 1.0]}
