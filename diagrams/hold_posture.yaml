# Holds the initial grasp of Abdallah Sec. VII-B (q4 = q11 = 90 deg, object at (0, 0.5, -0.4) m)
# with the joint-space baseline controller: gravity and grasp-force compensation + joint PD.
description: "Abdallah's two-arm humanoid holds the bar still (joint PD + gravity compensation)"
world:
  model_set: abdallah
  object: bar
  grasp:
    model: bushing
    translational_stiffness: 1.0e5   # [N/m]
    translational_damping: 400.0     # [N*s/m]
    rotational_stiffness: 500.0      # [N*m/rad]
    rotational_damping: 5.0          # [N*m*s/rad]
controller:
  type: joint_pd
  joint_pd:
    kp: 400.0    # [N*m/rad]
    kd: 40.0     # [N*m*s/rad]
simulation:
  duration: 2.0
  integrator: radau3
  accuracy: 1.0e-4
  max_step: 0.02
