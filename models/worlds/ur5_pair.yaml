# Two Universal Robots UR5 (example-robot-data's ur5_robot.urdf, `pip install drake_coop[robots]`)
# side by side, bases welded 0.8 m apart on the y axis, holding the box bar of panda_pair.yaml
# with bushing hand grasps (tool0 pointing down onto the bar). Six joints per arm: holding an
# object rigidly with both hands, a full-pose task leaves no closed-chain joint null space
# (12 joints - 12 hand constraints; drake-coop reports it and refuses joint tasks). Effort
# limits: the URDF's transmissions and <limit effort> (150 N*m shoulder and elbow, 28 N*m wrist,
# UR's data sheet values).
description: "two UR5s 0.8 m apart holding a 0.4 m, 2 kg box bar (bushing hands)"
directives:
- add_model:
    name: left
    file: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
    default_joint_positions:
      shoulder_pan_joint: [0.0]
      shoulder_lift_joint: [-1.0]
      elbow_joint: [1.6]
      wrist_1_joint: [-2.2]
      wrist_2_joint: [-1.57]
      wrist_3_joint: [0.0]
- add_weld:
    parent: world
    child: left::base_link
    X_PC: {translation: [0.0, 0.4, 0.0]}
- add_model:
    name: right
    file: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
    default_joint_positions:
      shoulder_pan_joint: [0.0]
      shoulder_lift_joint: [-1.0]
      elbow_joint: [1.6]
      wrist_1_joint: [-2.2]
      wrist_2_joint: [-1.57]
      wrist_3_joint: [0.0]
- add_weld:
    parent: world
    child: right::base_link
    X_PC: {translation: [0.0, -0.4, 0.0]}
arms:
- {name: left, frame: tool0}
- {name: right, frame: tool0}
object:
  name: box
  shape: box
  size: [0.1, 0.4, 0.1]       # [m]
  mass: 2.0                   # [kg]
  position: [0.45, 0.0, 0.3]  # [m]
  frames:
  - {name: left_grasp, translation: [0.0, 0.17, 0.05], rpy_deg: [180.0, 0.0, 0.0]}
  - {name: right_grasp, translation: [0.0, -0.17, 0.05], rpy_deg: [180.0, 0.0, 0.0]}
contacts:
- {arm: left, object_frame: left_grasp, kind: hand}
- {arm: right, object_frame: right_grasp, kind: hand}
