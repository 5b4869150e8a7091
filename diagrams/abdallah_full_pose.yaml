# Abdallah Sec. VII-B with FULL-POSE object impedance (the comparison of the text: "using full-pose
# control, the joints would only have been able to reach q1 = 1 deg, q9 = -6 deg"); otherwise as
# abdallah_position_only.yaml (Table II gains, the same step references and squeeze). The object
# pose is held entirely, so the joints can only use the arms' self-motion. See diagrams/README.md.
description: "Abdallah Sec. VII-B with full-pose control: the object stays fixed, joints move only by self-motion"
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
    task: pose
    projector: dynamic               # inertia-weighted null space (see README); "orthogonal" = Eq. 21
    include_contact_torque: true     # tau_f in the secondary law, Eq. (22) as printed
    annihilator: explicit            # E = I (full pose)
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
