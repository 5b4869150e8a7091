"""Tutorial: your own robot, as a world file and a scenario file.

A world is a YAML file: Drake model directives for the robots (any URDF or SDFormat a package
provides; here Universal Robots UR5 arms from example-robot-data, ``pip install
drake_coop[robots]``), then which joints form each arm and which frame grasps, the object, and
which arm frame holds which object frame. Nothing in drake_coop knows these arms by name: the
controllers read the arms, joints, frames and limits from the world's structure.

This tutorial writes a world of its own (two UR5s 1.0 m apart holding a 0.6 m, 3 kg bar), a
scenario that carries the bar along Szewczyk's square path with the distributed controller
(one impedance controller per arm), runs it with ``drake_coop.runner.run`` (what ``drake-coop
run`` does) and checks the scenario's own ``criteria:``.

Run:  python docs/tutorials/your_own_robot.py [--duration 8] [--out out/tutorial_own_robot]
"""

import argparse
import json
import pathlib

WORLD = """\
description: "two UR5s 1.0 m apart holding a 0.6 m, 3 kg bar"
directives:
- add_model:
    name: a
    file: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
    default_joint_positions: {shoulder_lift_joint: [-1.0], elbow_joint: [1.6],
                              wrist_1_joint: [-2.2], wrist_2_joint: [-1.57]}
- add_weld: {parent: world, child: a::base_link, X_PC: {translation: [0.0, 0.5, 0.0]}}
- add_model:
    name: b
    file: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
    default_joint_positions: {shoulder_lift_joint: [-1.0], elbow_joint: [1.6],
                              wrist_1_joint: [-2.2], wrist_2_joint: [-1.57]}
- add_weld: {parent: world, child: b::base_link, X_PC: {translation: [0.0, -0.5, 0.0]}}
arms:                       # joints: the instance's 1-DOF joints in tree order (6 here)
- {name: a, frame: tool0}   # the frame that grasps
- {name: b, frame: tool0}
object:
  shape: box
  size: [0.1, 0.6, 0.1]     # [m], the bar along y
  mass: 3.0                 # [kg]
  position: [0.45, 0.0, 0.3]
  frames:                   # where the hands hold it: z down onto its top face
  - {name: a_grasp, translation: [0.0, 0.27, 0.05], rpy_deg: [180.0, 0.0, 0.0]}
  - {name: b_grasp, translation: [0.0, -0.27, 0.05], rpy_deg: [180.0, 0.0, 0.0]}
contacts:
- {arm: a, object_frame: a_grasp, kind: hand}
- {arm: b, object_frame: b_grasp, kind: hand}
"""

SCENARIO = """\
description: "the distributed impedance carries a 3 kg bar with two UR5s"
world:
  file: two_ur5.yaml        # relative to this scenario file
  grasp: {model: bushing, translational_stiffness: 2.0e+4, translational_damping: 150.0,
          rotational_stiffness: 500.0, rotational_damping: 0.8}
initial:
  contact_preload: 20.0     # [N] the arms start squeezing the bar (and carrying its weight)
controller:
  type: distributed_impedance_3d
  distributed_impedance_3d:
    hand:                   # both hands; 'hands: {a: {...}}' overrides one
      x: {mass: 10.0, stiffness: 4000.0, damping: 400.0}
      y: {mass: 10.0, stiffness: 4000.0, damping: 400.0}
      z: {mass: 10.0, stiffness: 4000.0, damping: 400.0}
      rx: {mass: 0.1, stiffness: 50.0, damping: 5.0}
      ry: {mass: 0.1, stiffness: 50.0, damping: 5.0}
      rz: {mass: 0.1, stiffness: 50.0, damping: 5.0}
      null_damping: 5.0
      null_stiffness: 20.0
    hands:
      a:                    # the squeeze axis is world y = each hand frame's y: a's force loop
        y: {mass: 10.0, stiffness: 4000.0, damping: 400.0, force_gain: 2.0e-3}
    internal_force: 10.0    # [N] each hand's push: f12 = 20 N
    compensate_contact_deflection: true
    control_period: 0.001
task: {kind: transport, side: 0.06, segment_duration: 1.5, angle_deg: 10.0, pause: 0.5}
simulation: {duration: 8.0, integrator: semi_explicit_euler, max_step: 0.001}
criteria:                   # checked after the run, in metrics.json
  object_position_error_max_m: {at_most: 1.0e-3}
  object_orientation_error_max_rad: {at_most: 0.03}
  internal_force_error_max_N: {at_most: 1.0}
"""


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--out", default="out/tutorial_own_robot")
    args = parser.parse_args(argv)
    from drake_coop.runner import run
    from drake_coop.scenario import load_scenario

    out = pathlib.Path(args.out)
    files = out / "files"
    files.mkdir(parents=True, exist_ok=True)
    (files / "two_ur5.yaml").write_text(WORLD)
    (files / "carry.yaml").write_text(SCENARIO)
    # the same as: drake-coop show files/carry.yaml; drake-coop run files/carry.yaml
    scenario = load_scenario(str(files / "carry.yaml"))
    metrics = run(scenario, out / "run", duration=args.duration, meshcat=False, progress=False)
    summary = {
        "status": metrics["status"],
        "criteria": {k: (v["value"], v["passed"]) for k, v in metrics["criteria"].items()},
    }
    print(json.dumps(summary, indent=2))
    return summary


if __name__ == "__main__":
    main()
