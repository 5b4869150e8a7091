# Szewczyk, Plumet, Bidaud Sec. 6: the r = 0.05 m cylinder, held by two point contacts with an
# internal force of 12 N, is brought against a frictionless vertical wall and pressed with a
# desired contact force stepping between 0.5 N and 7.5 N. Table II gains; force loops on the y
# (normal) components of both contacts; contact frames aligned with the desired contact forces.
description: "Szewczyk Sec. 6: cylinder pressed against a frictionless wall, contact force 0.5-7.5 N, eta = 12 N"
world:
  model_set: planar_cell
  object: cylinder
  grasp:
    model: bushing
    translational_stiffness: 1.0e+5   # [N/m] k_c of the point contacts
    translational_damping: 100.0      # [N*s/m]
initial:
  object_pose: [0.14, 0.0, 0.0]       # [m, m, rad]: 1 cm from the wall
  contact_preload: 12.0               # [N]
  elbows: [-1.0, 1.0]                 # elbows away from the wall
controller:
  type: distributed_impedance
  distributed_impedance:
    arm1:
      x: {mass: 45.0, stiffness: 5800.0, damping: 630.0, force_gain: 0.0}
      y: {mass: 45.0, stiffness: 5800.0, damping: 630.0, force_gain: 7.0e-3}
    arm2:
      x: {mass: 50.0, stiffness: 5400.0, damping: 85.0, force_gain: 0.0}
      y: {mass: 50.0, stiffness: 5400.0, damping: 85.0, force_gain: 6.0e-3}
    frame_mode: force
    internal_force: 12.0
    compensate_contact_deflection: true
    free_object_directions: 1         # see check_force_selection: the wall leaves y/theta coupled
    control_period: 0.005
task:
  kind: contact
  approach_gap: 0.01                  # [m]
  approach_duration: 1.0              # [s]
  wall_forces: [0.5, 7.5, 3.0, 7.5, 0.5]   # [N] hold levels
  ramp_duration: 0.5                  # [s]
  hold_duration: 1.0                  # [s]
  wall_stiffness: 1.0e+6              # [N/m]
  wall_dissipation: 1.0               # [s/m] Hunt-Crossley
  pause: 0.3
simulation:
  duration: 10.0
  # Fixed 1 ms symplectic-Euler steps of the plant (C++) between the 5 ms samples: one plant
  # evaluation per step. Converged: the hold errors agree with runge_kutta2 at 1 ms and with
  # this scheme at 0.5 ms to 0.002 N (wall force 0.142 / 0.140 / 0.141 N, internal force
  # 0.0245 / 0.0249 / 0.0247 N); real-time factor 5.8 vs 4.9 with runge_kutta2.
  integrator: semi_explicit_euler
  accuracy: 1.0e-4                    # (ignored by the fixed-step scheme)
  max_step: 0.001
