# Abdallah's full-pose object impedance on the humanoid transport task of
# szewczyk_humanoid_transport: the same world, grasp model, integrator, 1 kHz sampling, initial
# state (grasps preloaded with f12 = 20 N and the bar's weight) and desired object trajectory
# (Szewczyk Sec. 5.3's square path with +-20 deg swings in the bar's horizontal plane). Table II
# gains. Eq. (1) is an impedance about a fixed pose; here the desired wrench carries the
# feedforward F*_ff = -(M_o yddot_d + B_o ydot_d), which makes it an impedance about the moving
# reference (an extension, README "Centralized or distributed?"; without it the bar lags the
# path by B_o/K_o * v = 19 mm). See README "Centralized or distributed?".
description: "Abdallah full-pose object impedance on the humanoid transport: square path, +-20 deg, f12 = 20 N"
world:
  model_set: abdallah
  object: bar
  grasp:
    model: bushing
    translational_stiffness: 2.0e+4   # [N/m]
    translational_damping: 150.0      # [N*s/m]
    rotational_stiffness: 500.0       # [N*m/rad]
    rotational_damping: 0.8           # [N*m*s/rad]
initial:
  contact_preload: 20.0               # [N] f12 at t = 0 (the grasps also carry the bar's weight)
controller:
  type: object_impedance
  object_impedance:
    task: pose
    projector: dynamic
    include_contact_torque: true
    annihilator: explicit
    object_inertia: [1, 1, 1, 1, 1, 1]              # M_o = I6 (Table II)
    object_damping: [30, 30, 30, 3, 3, 3]           # B_o (Table II)
    object_stiffness: [200, 200, 200, 5, 5, 5]      # K_o (Table II)
    joint_inertia: M
    joint_damping: 20.0                             # B_j = 20 I
    joint_stiffness: {}                             # no joint references: the self-motion is damped
    joint_reference_deg: {}
    internal_force_kp: 0.2
    internal_force_components: all
    internal_torque_kp: 0.2
    internal_force_ki: 0.0
    interaction_force_reference: 20.0               # f*_12 [N]
    control_period: 0.001
    follow_task: true
    trajectory_feedforward: true
task:
  kind: transport
  side: 0.10                          # [m]
  segment_duration: 1.5               # [s]
  angle_deg: 20.0
  pause: 0.5                          # [s]
simulation:
  duration: 8.0
  integrator: semi_explicit_euler
  accuracy: 1.0e-4
  max_step: 0.001
