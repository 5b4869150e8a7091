# fingers_low_squeeze with the interaction-force references derived from the friction cones: the
# smallest f_ij that keeps every contact 0.3 N inside its cone (mu = 0.3) for the wrench the
# contacts carry, sqrt(3) (m g / 3 + 0.3) / mu = 3.62 N at rest. It never slips.
description: "Fingers: friction-derived squeeze on the slippery sphere, no slip"
world:
  model_set: fingers
  object: sphere
  contact:
    friction: 0.3            # Coulomb mu: a slippery object
    stiffness: 1.0e+4        # [N/m] the pair's point-contact stiffness
    relaxation_time: 0.005   # [s] SAP dissipation, damping k*tau = 50 N*s/m
    time_step: 0.001         # [s] the discrete SAP plant
initial:
  contact_preload: 3.0   # [N] the grasp starts holding; the reference then lowers the squeeze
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
    internal_force_kp: 1.0           # k_P [m/(s^2 N)]: the contacts are 1e4 N/m, not 1e5
    interaction_force_reference: 3.0   # the starting value of the friction-derived reference
    squeeze_source: friction
    friction_margin: 0.3               # [N] every contact kept 0.3 N inside its cone
    control_period: 0.001
simulation:
  duration: 2.0
  integrator: semi_explicit_euler    # (unused: the plant is discrete)
  max_step: 0.001
visualization:
  force_arrow_scale: 0.003   # [m/N] (fingertip forces of 2-6 N)
