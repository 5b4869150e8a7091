# Abdallah's full-pose object impedance on two 6-joint UR5s (models/worlds/ur5_pair.yaml): the
# 12 joints are all taken by the two hand grasps' 12 closed-chain constraints, so the secondary
# joint task has no null space (drake-coop reports closed_chain_null_space_dimension 0 and
# refuses joint_stiffness here); the primary object impedance holds the bar against a 2 N push
# in x at t = 1 s (expected displacement f / K_o = 2 / 2000 = 1 mm).
description: "Abdallah full pose on two UR5s (6 joints each: no closed-chain null space), a 2 N push"
world:
  file: package://drake_coop/worlds/ur5_pair.yaml
  grasp:
    model: bushing
    translational_stiffness: 2.0e+4   # [N/m]
    translational_damping: 150.0      # [N*s/m]
    rotational_stiffness: 500.0       # [N*m/rad]
    rotational_damping: 0.8           # [N*m*s/rad]
initial:
  contact_preload: 20.0               # [N]
controller:
  type: object_impedance
  object_impedance:
    task: pose
    projector: dynamic
    include_contact_torque: true
    annihilator: explicit
    object_inertia: [1, 1, 1, 1, 1, 1]
    object_damping: [180, 180, 180, 20, 20, 20]
    object_stiffness: [2000, 2000, 2000, 100, 100, 100]
    joint_inertia: M
    joint_damping: 5.0
    joint_stiffness: {}               # none: no null space to act in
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
    interaction_force_reference: 20.0
    control_period: 0.001
disturbance:
  enabled: true
  start_time: 1.0
  wrench: [2.0, 0.0, 0.0, 0.0, 0.0, 0.0]
simulation:
  duration: 2.5
  integrator: semi_explicit_euler
  accuracy: 1.0e-4
  max_step: 0.001
