# Szewczyk's distributed impedance in 3-D on the humanoid: b and k_F of the right hand's squeeze
# (hand-frame x) force loop, against the sufficient condition of Eq. (25), b (b + 1/k_F) = m k
# (m = 10 kg, k = 4000 N/m). One equilibrium for the nominal gains (the swept gains do not move
# it), Newton-refined and linearized per point (continuous controllers, the whole 3-D loop).
description: "stability of the humanoid transport's right-hand squeeze loop over its damping b and force gain k_F"
scenario: szewczyk_humanoid_transport
compute: [stability]
stability: {shared_equilibrium: true}
parameters:
  controller.distributed_impedance_3d.hands.right.x.damping: {log_space: [2.0, 1000.0], num: 8}
  controller.distributed_impedance_3d.hands.right.x.force_gain: {log_space: [1.0e-3, 1.0], num: 8}
plot:
  x: controller.distributed_impedance_3d.hands.right.x.damping
  y: controller.distributed_impedance_3d.hands.right.x.force_gain
  boundary: eq25_humanoid_right_x
  labels:
    controller.distributed_impedance_3d.hands.right.x.damping: "b of the right hand's x [N·s/m]"
    controller.distributed_impedance_3d.hands.right.x.force_gain: "k_F of the right hand's x [m/(s·N)]"
