# Szewczyk Sec. 5: b and k_F of the F_y1 force loop in the transport task, against the sufficient
# condition of Eq. (25), b (b + 1/k_F) = m k. One equilibrium for the nominal gains (the swept
# gains do not move it), Newton-refined and linearized per point (continuous controllers).
description: "stability of the transport task's F_y1 loop over its damping b and force gain k_F"
scenario: szewczyk_transport
compute: [stability]
stability: {shared_equilibrium: true}
parameters:
  controller.distributed_impedance.arm1.y.damping: {log_space: [5.0, 3000.0], num: 10}
  controller.distributed_impedance.arm1.y.force_gain: {log_space: [1.0e-3, 1.0], num: 10}
plot:
  x: controller.distributed_impedance.arm1.y.damping
  y: controller.distributed_impedance.arm1.y.force_gain
  boundary: eq25_transport_F_y1
  labels:
    controller.distributed_impedance.arm1.y.damping: "b of F_y¹ [N·s/m]"
    controller.distributed_impedance.arm1.y.force_gain: "k_F of F_y¹ [m/(s·N)]"
