# Abdallah, Wampler, Platt Sec. VII-A: the Table I two-arm humanoid (torso welded to the world:
# origin between the shoulders, x right, y forward, z up) holding the bar with two hands.
# The shorthand `world: {model_set: abdallah}` loads this file. Start pose Sec. VII-B: upper
# arms hanging, lower arms forward (q4 = q11 = 90 deg); the bar starts at the right hand's grasp.
description: "Abdallah Table I two-arm humanoid, the bar held by two hands (bushing grasps)"
directives:
- add_model:
    name: dual_arm_humanoid
    file: package://drake_coop/dual_arm_humanoid/dual_arm_humanoid.urdf
    default_joint_positions:
      q4: [1.5707963267948966]     # 90 deg
      q11: [1.5707963267948966]    # 90 deg
- add_weld:
    parent: world
    child: dual_arm_humanoid::torso
arms:
- name: right                       # q1..q7 (the papers' contact 1)
  model_instance: dual_arm_humanoid
  joints: [q1, q2, q3, q4, q5, q6, q7]
  frame: right_grasp
- name: left                        # q8..q14 (contact 2)
  model_instance: dual_arm_humanoid
  joints: [q8, q9, q10, q11, q12, q13, q14]
  frame: left_grasp
object:
  name: bar
  file: package://drake_coop/bar_object/bar_object.sdf   # 0.4 m, 2 kg, grasp frames at +-0.2 m
  body: bar
contacts:
- {arm: right, object_frame: right_grasp, kind: hand}
- {arm: left, object_frame: left_grasp, kind: hand}
