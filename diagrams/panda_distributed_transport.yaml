# Szewczyk's distributed impedance in 3-D on two Franka Pandas (models/worlds/panda_pair.yaml):
# one 6-D impedance controller per arm, each with a model of its own arm only (the other arm
# welded at its start angles), and the shared SE(3) planner, on the same path as
# panda_full_pose_transport (8 cm square, +-15 deg). The hands point down onto the bar, so the
# squeeze axis (world y) is each hand frame's y axis: the left hand's y carries the force loop.
description: "Szewczyk distributed impedance in 3-D on two Pandas: transport square 8 cm, +-15 deg"
world:
  file: package://drake_coop/worlds/panda_pair.yaml
  grasp:
    model: bushing
    translational_stiffness: 2.0e+4   # [N/m]
    translational_damping: 150.0      # [N*s/m]
    rotational_stiffness: 500.0       # [N*m/rad]
    rotational_damping: 0.8           # [N*m*s/rad]
initial:
  contact_preload: 20.0               # [N] f12 at t = 0
controller:
  type: distributed_impedance_3d
  distributed_impedance_3d:
    hand:                             # both hands (the humanoid's gains)
      x: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
      y: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
      z: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 0.0}
      rx: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
      ry: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
      rz: {mass: 0.1, stiffness: 50.0, damping: 5.0, force_gain: 0.0}
      null_damping: 5.0
      null_stiffness: 20.0
    hands:
      left:
        y: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 2.0e-3}  # squeeze axis
    internal_force: 10.0              # [N] eta per hand: f12 = 20 N
    compensate_contact_deflection: true
    control_period: 0.001
task:
  kind: transport
  side: 0.08
  segment_duration: 1.5
  angle_deg: 15.0
  pause: 0.5
simulation:
  duration: 8.0
  integrator: semi_explicit_euler
  accuracy: 1.0e-4
  max_step: 0.001
