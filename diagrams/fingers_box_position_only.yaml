# Three fingers hold a 0.1 kg box by friction (mu 0.8): finger 1 on its +x face, fingers 2 and 3
# on the -x face 50 mm apart. Abdallah case D: the position is held while the joint task on
# finger 1 (q1 -> 10 deg) turns the box in the closed-chain null space. The squeeze pattern is
# f*_12 = f*_13 = 10 N and f*_23 = 0 (fingers 2 and 3 share a face: their f_23 would be a shear).
description: "Fingers, case D on a box: position held by friction while the joint task turns it"
world:
  model_set: fingers
  object: box
  contact:
    friction: 0.8            # Coulomb mu, fingertip rubber on the object
    stiffness: 1.0e+4        # [N/m] the pair's point-contact stiffness
    relaxation_time: 0.005   # [s] SAP dissipation, damping k*tau = 50 N*s/m
    time_step: 0.001         # [s] the discrete SAP plant
controller:
  type: finger_impedance
  finger_impedance:
    task: position
    object_inertia: [1, 1, 1, 1, 1, 1]
    object_damping: [30, 30, 30, 3, 3, 3]
    object_stiffness: [200, 200, 200, 5, 5, 5]
    joint_inertia: diagonal          # M_j = I: the fingers' M is ~1e-4 kg*m^2 (README)
    joint_inertia_diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]
    joint_damping: 20.0
    joint_stiffness: {q1: 100.0}
    joint_reference_deg: {q1: 10.0}
    internal_force_kp: 1.0           # k_P [m/(s^2 N)]: the contacts are 1e4 N/m, not 1e5
    interaction_force_reference: 10.0
    control_period: 0.001
simulation:
  duration: 2.0
  integrator: semi_explicit_euler    # (unused: the plant is discrete)
  max_step: 0.001
visualization:
  force_arrow_scale: 0.003   # [m/N] (fingertip forces of 2-6 N)
