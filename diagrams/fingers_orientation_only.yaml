# Three fingers hold a 0.1 kg sphere's orientation by friction (Abdallah case C: orientation-only
# object impedance) while a joint task swings every finger's abduction by 5 deg: the sphere's
# position is the closed-chain null space the joint task moves.
description: "Fingers, case C: sphere orientation held while the joint task moves its position"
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
    task: orientation
    object_inertia: [1, 1, 1, 1, 1, 1]
    # orientation gains stiffer than Table II's 5 / 3: with those, drake-coop analyze finds a
    # growing mode of the object's roll and pitch, lambda = +9.4 1/s, and a simulation confirms
    # it (a perturbation along it grew x20.7 in 0.32 s; predicted x20.1). With 400 / 40
    # (zeta = 1 with M_o = I) every non-neutral mode decays.
    object_damping: [30, 30, 30, 40, 40, 40]
    object_stiffness: [200, 200, 200, 400, 400, 400]
    joint_inertia: diagonal          # M_j = I: the fingers' M is ~1e-4 kg*m^2 (README)
    joint_inertia_diagonal: [1, 1, 1, 1, 1, 1, 1, 1, 1]
    joint_damping: 20.0
    joint_stiffness: {q1: 100.0, q4: 100.0, q7: 100.0}
    joint_reference_deg: {q1: 5.0, q4: 5.0, q7: 5.0}
    internal_force_kp: 1.0           # k_P [m/(s^2 N)]: the contacts are 1e4 N/m, not 1e5
    interaction_force_reference: 10.0
    control_period: 0.001
simulation:
  duration: 2.0
  integrator: semi_explicit_euler    # (unused: the plant is discrete)
  max_step: 0.001
visualization:
  force_arrow_scale: 0.003   # [m/N] (fingertip forces of 2-6 N)
