# Two Franka Emika Pandas (example-robot-data's panda.urdf, `pip install drake_coop[robots]`)
# side by side, bases welded 0.7 m apart on the y axis and both facing +x, holding a box bar
# with bushing hand grasps at its ends. The hands point down onto the bar (a bushing grasp
# transmits force and torque whatever the hand's orientation). The fingers are welded open
# (no arm owns them). Effort limits: the URDF's <limit effort> (87 N*m joints 1-4, 12 N*m
# joints 5-7, as in Franka's data sheet), added as actuators because the URDF has no
# transmissions.
description: "two Franka Pandas 0.7 m apart holding a 0.4 m, 2 kg box bar (bushing hands)"
directives:
- add_model:
    name: left
    file: package://example-robot-data/robots/panda_description/urdf/panda.urdf
    default_joint_positions:   # near Franka's "ready" pose; the start pose is solved from here
      panda_joint1: [-0.3]
      panda_joint2: [0.2]
      panda_joint3: [0.0]
      panda_joint4: [-2.0]
      panda_joint5: [0.0]
      panda_joint6: [2.2]
      panda_joint7: [0.785]
      panda_finger_joint1: [0.03]
      panda_finger_joint2: [0.03]
- add_weld:
    parent: world
    child: left::panda_link0
    X_PC: {translation: [0.0, 0.35, 0.0]}
- add_model:
    name: right
    file: package://example-robot-data/robots/panda_description/urdf/panda.urdf
    default_joint_positions:
      panda_joint1: [0.3]
      panda_joint2: [0.2]
      panda_joint3: [0.0]
      panda_joint4: [-2.0]
      panda_joint5: [0.0]
      panda_joint6: [2.2]
      panda_joint7: [0.785]
      panda_finger_joint1: [0.03]
      panda_finger_joint2: [0.03]
- add_weld:
    parent: world
    child: right::panda_link0
    X_PC: {translation: [0.0, -0.35, 0.0]}
arms:
- name: left
  joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  frame: panda_hand_tcp
  driver: panda              # over LCM: lcmt_panda_status / lcmt_panda_command (torque mode)
- name: right
  joints: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
  frame: panda_hand_tcp
  driver: panda
object:
  name: box
  shape: box
  size: [0.1, 0.4, 0.1]       # [m] the bar lies along y
  mass: 2.0                   # [kg] (as the humanoid's bar)
  position: [0.5, 0.0, 0.3]   # [m] in front of the bases
  frames:                     # the hands' tool frames (z down onto the bar's top face, near its ends)
  - {name: left_grasp, translation: [0.0, 0.17, 0.05], rpy_deg: [180.0, 0.0, 0.0]}
  - {name: right_grasp, translation: [0.0, -0.17, 0.05], rpy_deg: [180.0, 0.0, 0.0]}
contacts:
- {arm: left, object_frame: left_grasp, kind: hand}
- {arm: right, object_frame: right_grasp, kind: hand}
