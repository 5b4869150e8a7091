# Abdallah Eq. (22): the translational object damping B_o against the stiffness K_o (the angular
# gains at Table II's 3 and 5). The continuous analysis variant at one nominal equilibrium,
# Newton-refined per point; the 3 unstiffened null-space directions are the expected zeros.
description: "stability of Abdallah's object impedance over the translational B_o and K_o"
scenario: abdallah_object_impedance_step
compute: [stability]
stability: {shared_equilibrium: true, expected_zeros: 3}
overrides:
  disturbance.enabled: false
parameters:
  controller.object_impedance.object_damping[0]:
    log_space: [1.0, 300.0]
    num: 8
    also:
      - controller.object_impedance.object_damping[1]
      - controller.object_impedance.object_damping[2]
  controller.object_impedance.object_stiffness[0]:
    log_space: [10.0, 3000.0]
    num: 8
    also:
      - controller.object_impedance.object_stiffness[1]
      - controller.object_impedance.object_stiffness[2]
plot:
  x: controller.object_impedance.object_damping[0]
  y: controller.object_impedance.object_stiffness[0]
  labels:
    controller.object_impedance.object_damping[0]: "B_o translational [N·s/m]"
    controller.object_impedance.object_stiffness[0]: "K_o translational [N/m]"
