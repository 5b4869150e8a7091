# abdallah_humanoid_transport with Table II's object gains (K_o = diag(200 I3, 5 I3), B_o =
# diag(30 I3, 3 I3)): 20-60x softer than the matched K_o of abdallah_humanoid_transport.
# Integrated at 0.25 ms: with Table II's soft rotation the 1 ms explicit step is not converged
# (orientation error 0.0002 rad at 1 ms, 0.005 at 0.5 ms, 0.0074 at 0.25 ms, 0.0097 rad with
# runge_kutta2 at 0.1 ms; diagrams/README.md "Humanoid transport"). Without the trajectory
# feedforward the bar lags the path by 20 mm (B_o/K_o * v with the apparent inertia M_o + m).
description: "Abdallah full-pose object impedance on the humanoid transport with Table II's gains"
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
    # the paper's internal-force law: no relative-velocity damping (internal_shear_damping,
    # internal_torque_damping = 0), so its relative rotation rings at zeta = 0.011; the
    # README's 'Tuning' shows `drake-coop tune` finding those two gains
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
  max_step: 0.00025                   # 0.25 ms: see the header
