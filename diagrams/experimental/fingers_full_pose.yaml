# OPEN PROBLEM (issue 13), not a shipped scenario: it reproduces the full-pose finger task that
# does not work yet. The sphere is lifted to within 2.2 mm of the 2 cm target, and then its roll
# grows about 3.6x per 0.1 s from t = 2.0 s (the lift alone does this too). With the yaw alone,
# the run completes but the orientation error reaches 110 deg. The orientation estimate is not
# the cause: the integrated estimate follows the true rotation to 0.05 deg (README, finger
# grasps). A suspect is the fingertips rolling on the sphere. Abdallah's point-contact model
# assumes the contact points are fixed on both bodies.
# Run: drake-coop run diagrams/experimental/fingers_full_pose.yaml
# Three fingers carry a 0.1 kg sphere by friction along a pose trajectory: Abdallah's full-pose
# object impedance (the six object DOFs are the primary task; the three closed-chain DOFs left
# are the pairwise squeeze of Sec. V at f*_ij = 10 N). Lifted 2 cm and turned 10 deg about z on a
# rest-to-rest quintic from 0.5 s to 2.0 s.
description: "Fingers, full pose: a 2 cm / 10 deg pose trajectory held by friction"
world:
  model_set: fingers
  object: sphere
  contact:
    friction: 0.8            # Coulomb mu, fingertip rubber on the object
    stiffness: 1.0e+4        # [N/m] the pair's point-contact stiffness
    relaxation_time: 0.005   # [s] SAP dissipation, damping k*tau = 50 N*s/m
    time_step: 0.001         # [s] the discrete SAP plant
controller:
  type: finger_impedance
  finger_impedance:
    task: pose
    object_inertia: [1, 1, 1, 1, 1, 1]
    object_damping: [30, 30, 30, 3, 3, 3]
    object_stiffness: [200, 200, 200, 5, 5, 5]
    joint_inertia: diagonal          # M_j = I: the fingers' M is ~1e-4 kg*m^2 (README)
    joint_inertia_diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]
    joint_damping: 20.0
    pose_trajectory: [0.0, 0.0, 0.02, 0.0, 0.0, 10.0]   # lift 2 cm and turn 10 deg about z
    pose_trajectory_start_s: 0.5
    pose_trajectory_duration_s: 1.5
    internal_force_kp: 1.0           # k_P [m/(s^2 N)]: the contacts are 1e4 N/m, not 1e5
    interaction_force_reference: 10.0
    control_period: 0.001
simulation:
  duration: 3.0
  integrator: semi_explicit_euler    # (unused: the plant is discrete)
  max_step: 0.001
