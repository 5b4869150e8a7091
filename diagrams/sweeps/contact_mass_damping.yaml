# Szewczyk Sec. 6: the target mass of arm 2 (its F_y2 loop violates Eq. 25 as printed) against
# the contact damping ratio zeta_c = c / (2 sqrt(k_c m_object)) of the point contacts (k_c =
# 1e5 N/m, 0.5 kg: c = 2 zeta sqrt(5e4)). The sampled loop's period map at the nominal run's
# periodic steady state, the plant integrated 5x finer, and with the scenario's own step.
description: "period-map stability of the contact task over arm 2's target mass and the contact damping"
scenario: szewczyk_contact
compute: [stability]
stability: {sampled: true, expected_zeros: 1}
parameters:
  controller.distributed_impedance.arm2.x.mass:
    {lin_space: [20.0, 80.0], num: 9, also: [controller.distributed_impedance.arm2.y.mass]}
  world.grasp.translational_damping: {log_space: [4.472135955, 178.8854382], num: 9}
plot:
  x: controller.distributed_impedance.arm2.x.mass
  y: world.grasp.translational_damping
  boundary: eq25_contact_F_y2
  labels:
    controller.distributed_impedance.arm2.x.mass: "target mass m of arm 2, x and y [kg]"
    world.grasp.translational_damping: "contact damping c [N·s/m] (ζ_c 0.01 … 0.4)"
