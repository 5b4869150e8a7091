# Monte Carlo: Abdallah's position-only task (Sec. VII-B) when the plant's bar is 20 % lighter or
# heavier than the controller's model (Table I's 2 kg, Eq. 18) and the controller's grasp points
# are off by up to 5 mm per axis (the grasp offsets of its closed-chain model, Sec. IV).
# The plant steps at 0.5 ms, not the scenario's 1 ms. The grasps damp the bar's rotation through
# the 0.2 m lever arms: c = 2 (150 N·s/m)(0.2 m)² + 2 (0.8 N·m·s/rad) = 13.6 N·m·s/rad against
# I = 0.008 kg·m², h c / I = 1.7 at 1 ms for the 2 kg bar, near symplectic Euler's limit of 2.
# A lighter bar (I scales with m) crosses it: at 1 ms every bar below about 1.9 kg was stopped
# by the run guard (contact force > 500 N within 0.02-1.1 s); at 0.5 ms all complete.
description: "Abdallah position-only: bar mass +-20 % and grasp points +-5 mm unknown to the controller"
scenario: abdallah_position_only
compute: [metrics]
overrides:
  simulation.max_step: 0.0005
  controller.object_impedance.object_mass: 2.0
  controller.object_impedance.grasp_offset_errors: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
samples: 32
seed: 11
random:
  world.object_mass: {uniform: [1.6, 2.4]}
  controller.object_impedance.grasp_offset_errors[0]: {uniform: [-0.005, 0.005]}
  controller.object_impedance.grasp_offset_errors[1]: {uniform: [-0.005, 0.005]}
  controller.object_impedance.grasp_offset_errors[2]: {uniform: [-0.005, 0.005]}
  controller.object_impedance.grasp_offset_errors[3]: {uniform: [-0.005, 0.005]}
  controller.object_impedance.grasp_offset_errors[4]: {uniform: [-0.005, 0.005]}
  controller.object_impedance.grasp_offset_errors[5]: {uniform: [-0.005, 0.005]}
