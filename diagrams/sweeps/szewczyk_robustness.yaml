# Monte Carlo: Szewczyk's transport (Sec. 5) with the box's mass drawn around its 0.5 kg (the
# planner keeps 0.5 kg in Eq. 13) and the internal force reference eta drawn in [8, 16] N (the
# established grasp's preload follows eta).
description: "Szewczyk transport: box mass ~ N(0.5, 0.05) kg unknown to the planner, eta in [8, 16] N"
scenario: szewczyk_transport
compute: [metrics]
overrides:
  controller.distributed_impedance.object_mass: 0.5
  initial.contact_preload: null
samples: 32
seed: 5
random:
  world.object_mass: {normal: [0.5, 0.05], low: 0.3}
  controller.distributed_impedance.internal_force: {uniform: [8.0, 16.0]}
