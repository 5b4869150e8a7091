# Three fingers carry a 0.1 kg sphere by friction along a pose trajectory: Abdallah's full-pose
# object impedance (the six object DOFs are the primary task; the three closed-chain DOFs left
# are the pairwise squeeze of Sec. V at f*_ij = 10 N). The sphere is lifted 2 cm and turned
# 10 deg about z on a rest-to-rest quintic from 0.5 s to 3.5 s.
# Eq. (1) is an impedance about a fixed y* (no desired velocity), so tracking lags by about
# (B_o/K_o) v. The gains are stiffer than Table II for that reason: 63/1000 s on the position
# and 40/400 s on the orientation (zeta = 1 with M_o = I), which lags 0.8 mm and 0.6 deg at the
# trajectory's peak speed. With Table II's 3 / 5 on the orientation the sphere's roll diverged
# once lifted; with damping 3 and stiffness 400 the orientation error is 5 deg.
description: "Fingers, full pose: the sphere lifted 2 cm and turned 10 deg, held by friction"
world:
  model_set: fingers
  object: sphere
  contact:
    friction: 0.8
    stiffness: 1.0e+4
    relaxation_time: 0.005
    time_step: 0.001
controller:
  type: finger_impedance
  finger_impedance:
    task: pose
    object_inertia: [1, 1, 1, 1, 1, 1]
    object_damping: [63, 63, 63, 40, 40, 40]
    object_stiffness: [1000, 1000, 1000, 400, 400, 400]
    joint_inertia: diagonal
    joint_inertia_diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]
    joint_damping: 20.0
    internal_force_kp: 1.0
    interaction_force_reference: 10.0
    pose_trajectory: [0.0, 0.0, 0.02, 0.0, 0.0, 10.0]   # lift 2 cm and turn 10 deg about z
    pose_trajectory_start_s: 0.5
    pose_trajectory_duration_s: 3.0
    control_period: 0.001
simulation:
  duration: 4.5
  integrator: semi_explicit_euler    # (unused: the plant is discrete)
  max_step: 0.001
visualization:
  force_arrow_scale: 0.003   # [m/N] (fingertip forces of 2-6 N)
