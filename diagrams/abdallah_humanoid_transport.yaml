# Abdallah's full-pose object impedance on the humanoid transport task of
# szewczyk_humanoid_transport: the same world, grasp model, integrator, 1 kHz sampling, initial
# state (grasps preloaded with f12 = 20 N and the bar's weight) and desired object trajectory
# (Szewczyk Sec. 5.3's square path with +-20 deg swings in the bar's horizontal plane).
# Object stiffness matched to the distributed controller's object-level stiffness (two hands of
# 4000 N/m in series with the 2e4 N/m grasps: 6.7e3 N/m; about the axes across the bar
# 2 * 3.3e3 * 0.2^2 + 2 * 45 = 360 N*m/rad, about the bar's axis 2 * 45 = 90 N*m/rad), damping
# near critical for the apparent inertia M_o + m (3 kg, 1 kg*m^2); M_o as Table II. Table II's
# own gains (40x softer) are abdallah_humanoid_transport_table2. Eq. (1) is an impedance about a
# fixed pose; the desired wrench carries F*_ff = -((M_o + Lambda_o) yddot_d + B_o ydot_d), which
# makes it an impedance about the moving reference (an extension; without it the bar lags the
# path by about B_o/K_o * v). See README "Centralized or distributed?".
description: "Abdallah full-pose object impedance on the humanoid transport (stiffness matched to the distributed one)"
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
    object_damping: [270, 270, 270, 35, 35, 20]     # B_o ~ 2 sqrt(K_o (M_o + Lambda_o))
    object_stiffness: [6000, 6000, 6000, 300, 300, 100]  # K_o: x, y, z; rx (bar axis), ry, rz
    joint_inertia: M
    joint_damping: 20.0                             # B_j = 20 I
    joint_stiffness: {}                             # no joint references: the self-motion is damped
    joint_reference_deg: {}
    internal_force_kp: 0.2
    internal_force_components: all
    internal_torque_kp: 0.2
    # an extension (not in the paper): relative-velocity damping of the hands' shear and
    # relative rotation, the modes the force P law leaves at the grasp's own damping (zeta 0.011
    # for the relative rotation); 0 = the paper's law. diagrams/README.md "Damping the internal motion"
    internal_shear_damping: 20.0     # k_V [1/s]
    internal_torque_damping: 10.0    # k_Omega [1/s]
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

# Szewczyk Sec. 5.3 (Fig. 12a): "linear and angular errors less than 1 mm and 0.03 radian" and
# the internal force within 1 N; checked after every run (metrics.json "criteria") and kept by
# `drake-coop tune`.
criteria:
  object_position_error_max_m: {at_most: 1.0e-3}
  object_orientation_error_max_rad: {at_most: 0.03}
  internal_force_error_max_N: {at_most: 1.0}
