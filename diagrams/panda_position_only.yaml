# Abdallah's position-only object impedance (Sec. VII-B's task) on two Franka Pandas: the world
# is a file (models/worlds/panda_pair.yaml: Drake model directives + arms, object, contacts).
# The box bar holds its position while two joint tasks in the closed-chain null space move the
# arms: left panda_joint1 by +15 deg and right panda_joint1 by -15 deg (the 14 joints, two hand
# grasps and a position-only task leave 14 - (12 + 3 - 6) = 5 null-space directions). The
# controller's model is the same directives without the object. See README "Your own robot".
description: "Abdallah position-only object impedance on two Franka Pandas (example-robot-data)"
world:
  file: package://drake_coop/worlds/panda_pair.yaml
  grasp:
    model: bushing
    translational_stiffness: 2.0e+4   # [N/m] as the humanoid scenarios
    translational_damping: 150.0      # [N*s/m]
    rotational_stiffness: 500.0       # [N*m/rad]
    rotational_damping: 0.8           # [N*m*s/rad]
controller:
  type: object_impedance
  object_impedance:
    task: position
    projector: dynamic
    include_contact_torque: true
    annihilator: explicit
    object_inertia: [1, 1, 1, 1, 1, 1]
    object_damping: [30, 30, 30, 3, 3, 3]
    object_stiffness: [200, 200, 200, 5, 5, 5]
    joint_inertia: M
    joint_damping: 5.0                # B_j [N*m*s/rad] on all 14 joints
    joint_stiffness: {left/panda_joint1: 100.0, right/panda_joint1: 100.0}
    joint_reference_deg: {left/panda_joint1: -4.66, right/panda_joint1: 4.66}
    internal_force_kp: 0.2
    internal_force_components: all
    internal_torque_kp: 0.2
    # an extension (not in the paper): relative-velocity damping of the hands' shear and
    # relative rotation, the modes the force P law leaves at the grasp's own damping (zeta 0.011
    # for the relative rotation); 0 = the paper's law. diagrams/README.md "Damping the internal motion"
    internal_shear_damping: 20.0     # k_V [1/s]
    internal_torque_damping: 10.0    # k_Omega [1/s]
    internal_force_ki: 0.0
    interaction_force_reference: 20.0 # f*_12 [N]
    # an extension (not in the paper, whose f*_12 is a step from zero): f*_12 rises along a
    # critically damped 2nd-order prefilter; 0 = the step. Peak 20.05 N instead of 28.36 N
    # (42 % overshoot), settling into +-0.5 N unchanged (0.11 s); diagrams/README.md "Squeeze response"
    interaction_force_prefilter_s: 0.02   # [s] time constant tau
    control_period: 0.001
simulation:
  duration: 3.0
  integrator: semi_explicit_euler
  accuracy: 1.0e-4
  max_step: 0.001
