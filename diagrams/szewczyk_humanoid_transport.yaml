# Szewczyk's distributed impedance in 3-D on Abdallah's Table I humanoid: one 6-D impedance
# controller per 7-DOF arm (each with a model of its own arm only, reading only its own arm's
# state and its own hand's wrench) and the shared SE(3) reference planner. The task is Szewczyk
# Sec. 5.3's square path (10 cm sides, fifth-order segments of 1.5 s, +-20 deg swings, stops at
# the start, middle and end) in the bar's horizontal plane, with the same squeeze as
# abdallah_humanoid_transport: f12 = 20 N (eta = 10 N per hand). Same world, grasp model,
# integrator and 1 kHz sampling as abdallah_humanoid_transport. See README "Centralized or
# distributed?".
description: "Szewczyk distributed impedance in 3-D on the humanoid: square path, +-20 deg, f12 = 20 N"
world:
  model_set: abdallah
  object: bar
  grasp:
    model: bushing
    translational_stiffness: 2.0e+4   # [N/m] (as the Abdallah scenarios)
    translational_damping: 150.0      # [N*s/m]
    rotational_stiffness: 500.0       # [N*m/rad]
    rotational_damping: 0.8           # [N*m*s/rad]
initial:
  contact_preload: 20.0               # [N] f12 at t = 0 (the grasps also carry the bar's weight)
controller:
  type: distributed_impedance_3d
  distributed_impedance_3d:
    hands:
      right:
        x: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 2.0e-3}  # squeeze axis
        y: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
        z: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
        rx: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
        ry: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
        rz: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
        null_damping: 5.0
        null_stiffness: 20.0
      left:
        x: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
        y: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
        z: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
        rx: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
        ry: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
        rz: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
        null_damping: 5.0
        null_stiffness: 20.0
    internal_force: 10.0              # [N] eta per hand: f12 = 20 N
    compensate_contact_deflection: true
    control_period: 0.001             # [s] 1 kHz
task:
  kind: transport
  side: 0.10                          # [m]
  segment_duration: 1.5               # [s]
  angle_deg: 20.0
  pause: 0.5                          # [s]
simulation:
  duration: 8.0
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
