# True object impedance (Abdallah Eq. 1 / Eq. 23): with the secondary stiffness off (K_j = 0),
# a 5 N step force along x on the object, applied at t = 0.5 s, must move the object by
# F / K_o = 5 / 200 = 25 mm in the selected (position) DOFs, whatever the secondary task does.
description: "Abdallah Eq. (1): a 5 N step on the object moves it by F/K_o = 25 mm (position-only, K_j = 0)"
world:
  model_set: abdallah
  object: bar
  grasp:
    model: bushing                    # the fast default grasp of abdallah_position_only.yaml
    translational_stiffness: 2.0e+4   # [N/m]
    translational_damping: 150.0      # [N*s/m]
    rotational_stiffness: 500.0       # [N*m/rad]
    rotational_damping: 0.8           # [N*m*s/rad]
controller:
  type: object_impedance
  object_impedance:
    task: position
    projector: dynamic
    include_contact_torque: true
    object_inertia: [1, 1, 1, 1, 1, 1]
    object_damping: [30, 30, 30, 3, 3, 3]
    object_stiffness: [200, 200, 200, 5, 5, 5]
    joint_inertia: M
    joint_damping: 20.0
    joint_stiffness: {}
    joint_reference_deg: {}
    internal_force_kp: 0.2
    internal_force_components: all   # Eq. (15) along u12, the same P law on shear and twist (README)
    internal_torque_kp: 0.2          # k_R [rad/(s^2 N m)] of the relative-rotation part
    # an extension (not in the paper): relative-velocity damping of the hands' shear and
    # relative rotation, the modes the force P law leaves at the grasp's own damping (zeta 0.011
    # for the relative rotation); 0 = the paper's law. diagrams/README.md "Damping the internal motion"
    internal_shear_damping: 20.0     # k_V [1/s]
    internal_torque_damping: 10.0    # k_Omega [1/s]
    interaction_force_reference: 20.0
    control_period: 0.001            # [s] 1 kHz
disturbance:
  enabled: true
  start_time: 0.5
  wrench: [5.0, 0.0, 0.0, 0.0, 0.0, 0.0]   # [N, N*m] in world axes at the object's origin
simulation:
  duration: 3.0
  # as abdallah_position_only.yaml: 1 ms symplectic Euler between the 1 kHz ticks
  integrator: semi_explicit_euler
  accuracy: 1.0e-4                    # (ignored by the fixed-step scheme)
  max_step: 0.001
