# Szewczyk, Plumet, Bidaud Sec. 5: two planar arms transport the 15 x 5 x 3 cm, 0.5 kg box
# through point contacts along a horizontal square (fifth-order segments) with +-20 deg
# orientation swings, internal force 12 N. Table I gains (m = 45 / 50 in the paper's 30-60 and
# 40-60 ranges); only the y (normal) component of arm 1 is force-controlled (k_F = 7e-3 m/(s N)).
description: "Szewczyk Sec. 5: distributed impedance transport of the box along a square, eta = 12 N"
world:
  model_set: planar_cell
  object: box
  grasp:
    model: bushing
    translational_stiffness: 1.0e+5   # [N/m] k_c of the point contacts: eta / k_c = 0.12 mm deflection
    translational_damping: 100.0      # [N*s/m]
initial:
  object_pose: [0.0, 0.0, 0.0]        # [m, m, rad]
  contact_preload: 12.0               # [N] the grasp is established before the path starts
controller:
  type: distributed_impedance
  distributed_impedance:
    arm1:
      x: {mass: 45.0, stiffness: 18900.0, damping: 1260.0, force_gain: 0.0}
      y: {mass: 45.0, stiffness: 6200.0, damping: 1930.0, force_gain: 7.0e-3}
    arm2:
      x: {mass: 50.0, stiffness: 5400.0, damping: 85.0, force_gain: 0.0}
      y: {mass: 50.0, stiffness: 6100.0, damping: 170.0, force_gain: 0.0}
    frame_mode: object
    internal_force: 12.0
    compensate_contact_deflection: true
    control_period: 0.005             # [s] the paper's 5 ms
task:
  kind: transport
  side: 0.10                          # [m]
  segment_duration: 1.5               # [s]
  angle_deg: 20.0
  pause: 0.5                          # [s] stops at the start, middle and end
simulation:
  duration: 8.0
  # Fixed 1 ms symplectic-Euler steps of the plant (C++) between the 5 ms samples, one plant
  # evaluation per step. Converged: against runge_kutta2 at 0.1 ms the position error max is
  # 0.082 / 0.087 mm, orientation 0.57 / 0.61 mrad, internal-force error 0.038 / 0.041 N.
  integrator: semi_explicit_euler
  accuracy: 1.0e-4                    # (ignored by the fixed-step scheme)
  max_step: 0.001

# Szewczyk Sec. 5.3 (Fig. 12a): "linear and angular errors less than 1 mm and 0.03 radian" and
# the internal force within 1 N; checked after every run (metrics.json "criteria") and kept by
# `drake-coop tune`.
criteria:
  object_position_error_max_m: {at_most: 1.0e-3}
  object_orientation_error_max_rad: {at_most: 0.03}
  internal_force_error_max_N: {at_most: 1.0}
