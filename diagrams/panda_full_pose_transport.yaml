# Abdallah's full-pose object impedance on a moving reference, on two Franka Pandas
# (models/worlds/panda_pair.yaml): the humanoid transport path (Szewczyk Sec. 5.3's square with
# yaw swings, in the bar's horizontal plane) scaled to the Pandas' workspace: 8 cm sides,
# +-15 deg. Gains as abdallah_humanoid_transport (object stiffness matched to the distributed
# controller's), with the trajectory feedforward. The full-pose task leaves 14 - 12 = 2
# closed-chain null-space directions (the two arms' self-motions), damped by B_j.
description: "Abdallah full-pose object impedance on two Pandas: transport square 8 cm, +-15 deg"
world:
  file: package://drake_coop/worlds/panda_pair.yaml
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
    object_inertia: [1, 1, 1, 1, 1, 1]
    object_damping: [270, 270, 270, 35, 35, 20]
    object_stiffness: [6000, 6000, 6000, 300, 300, 100]
    joint_inertia: M
    joint_damping: 5.0
    joint_stiffness: {}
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
    interaction_force_reference: 20.0 # f*_12 [N]
    control_period: 0.001
    follow_task: true
    trajectory_feedforward: true
task:
  kind: transport
  side: 0.08                          # [m]
  segment_duration: 1.5               # [s]
  angle_deg: 15.0
  pause: 0.5                          # [s]
simulation:
  duration: 8.0
  integrator: semi_explicit_euler
  accuracy: 1.0e-4
  max_step: 0.001
