# Monte Carlo: Abdallah's position-only task (Sec. VII-B) when the plant's bar is 20 % lighter or
# heavier than the controller's model (Table I's 2 kg, Eq. 18) and the controller's grasp points
# are off by up to 5 mm per axis (the grasp offsets of its closed-chain model, Sec. IV).
description: "Abdallah position-only: bar mass +-20 % and grasp points +-5 mm unknown to the controller"
scenario: abdallah_position_only
compute: [metrics]
overrides:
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
