# Abdallah, Wampler, Platt Sec. VII-B: two-hand grasp, position-only object impedance (Table II
# gains), step joint references q1 = 30 deg and q9 = -10 deg through K_j (only K_j11 = K_j99 =
# 600), interaction force f*_12 = 20 N starting from zero squeeze. The object must hold its
# position while rotating to satisfy the joint task (Figs. 3-5). See diagrams/README.md.
description: "Abdallah Sec. VII-B: position-only object impedance, q1 -> 30 deg, q9 -> -10 deg, f12 -> 20 N"
world:
  model_set: abdallah
  object: bar
  grasp:
    # The paper gives no grasp stiffness; a compliant palm grasp, soft enough for explicit 1 ms
    # steps with the light hands (see diagrams/README.md, "Fast default"): static sag
    # m g / (2 k) = 0.49 mm, a 20 N squeeze deflects each grasp 1 mm along the bar.
    model: bushing
    translational_stiffness: 2.0e+4   # [N/m]
    translational_damping: 150.0      # [N*s/m] the internal-force loop's only damping
    rotational_stiffness: 500.0       # [N*m/rad]
    rotational_damping: 0.8           # [N*m*s/rad] 1.5 diverges with 1 ms explicit steps
controller:
  type: object_impedance
  object_impedance:
    task: position
    projector: dynamic               # inertia-weighted null space (see README); "orthogonal" = Eq. 21
    include_contact_torque: true     # tau_f in the secondary law, Eq. (22) as printed
    annihilator: explicit            # Sec. IV-B closed form
    object_inertia: [1, 1, 1, 1, 1, 1]              # M_o = I6
    object_damping: [30, 30, 30, 3, 3, 3]           # B_o = diag(30 I3, 3 I3)
    object_stiffness: [200, 200, 200, 5, 5, 5]      # K_o = diag(200 I3, 5 I3)
    joint_inertia: M                                # M_j = M
    joint_damping: 20.0                             # B_j = 20 I (all 14 joints)
    joint_stiffness: {q1: 600.0, q9: 600.0}         # K_j11 = K_j99 = 600
    joint_reference_deg: {q1: 30.0, q9: -10.0}
    internal_force_kp: 0.2
    internal_force_components: all   # Eq. (15) along u12, the same P law on shear and twist (README)
    internal_torque_kp: 0.2          # k_R [rad/(s^2 N m)] of the relative-rotation part
    # an extension (not in the paper): relative-velocity damping of the hands' shear and
    # relative rotation, the modes the force P law leaves at the grasp's own damping (zeta 0.011
    # for the relative rotation); 0 = the paper's law. diagrams/README.md "Damping the internal motion"
    internal_shear_damping: 20.0     # k_V [1/s]
    internal_torque_damping: 10.0    # k_Omega [1/s]
    internal_force_ki: 0.0
    interaction_force_reference: 20.0               # f*_12 [N]
    # an extension (not in the paper, whose f*_12 is a step from zero): f*_12 rises along a
    # critically damped 2nd-order prefilter; 0 = the step. Peak 20.05 N instead of 28.36 N
    # (42 % overshoot), settling into +-0.5 N unchanged (0.11 s); diagrams/README.md "Squeeze response"
    interaction_force_prefilter_s: 0.02   # [s] time constant tau
    control_period: 0.001            # [s] 1 kHz, the compiled one-system tick
simulation:
  duration: 3.0
  # Fixed 1 ms symplectic-Euler steps of the plant (C++) between the 1 kHz controller ticks,
  # one plant evaluation per step. Converged: against 0.1 ms steps the object position error
  # max differs by 0.02 mm, the f12 peak by 0.3 N (1.2 %), settle time by 2 ms, the joint
  # angles by 0.04 deg (diagrams/README.md).
  integrator: semi_explicit_euler
  accuracy: 1.0e-4                    # (ignored by the fixed-step scheme)
  max_step: 0.001

# The published outcome (Sec. VII-B, Figs. 3-5), checked after every run (metrics.json
# "criteria") and kept by `drake-coop tune`: the stiffened joints within 0.5 deg, the object
# held within 1 mm, f12 = 20 +- 1 N; and the squeeze response (diagrams/README.md "Squeeze
# response"): overshoot <= 10 %, settled into +-0.5 N within 0.2 s.
criteria:
  commanded_joint_errors_final_deg.q1: {at_least: -0.5, at_most: 0.5}
  commanded_joint_errors_final_deg.q9: {at_least: -0.5, at_most: 0.5}
  object_position_error_final_m: {at_most: 1.0e-3}
  interaction_force_final_N: {at_least: 19.0, at_most: 21.0}
  interaction_force_overshoot_N: {at_most: 2.0}
  interaction_force_settle_time_s: {at_most: 0.2}
