# Monte Carlo: Szewczyk's transport (Sec. 5) with the box's mass drawn around its 0.5 kg (the
# planner keeps 0.5 kg in Eq. 13) and the internal force reference eta drawn in [8, 16] N (the
# established grasp's preload follows eta). The plant steps at 0.5 ms, not the scenario's 1 ms:
# with 1 ms steps, 2 of 32 draws (0.400 and 0.418 kg) were stopped by the run guard for a
# fingertip pulling (contact tension 7.1 and 1.9 N at 0.19 and 0.68 s); the same 0.40 kg run
# completes at 0.5 ms and 0.2 ms with the nominal errors, so that was the explicit step of the
# stiff point contacts on a lighter box, not the controller.
description: "Szewczyk transport: box mass ~ N(0.5, 0.05) kg unknown to the planner, eta in [8, 16] N"
scenario: szewczyk_transport
compute: [metrics]
overrides:
  simulation.max_step: 0.0005
  controller.distributed_impedance.object_mass: 0.5
  initial.contact_preload: null
samples: 32
seed: 5
random:
  world.object_mass: {normal: [0.5, 0.05], low: 0.3}
  controller.distributed_impedance.internal_force: {uniform: [8.0, 16.0]}
