"""Abdallah et al. Sec. VII-B (Figs. 3–5) composed by hand in Python, without a scenario file.

Builds the two-arm humanoid holding the bar with spring-damper grasps, wires the object
impedance controller (position-only task, Table II gains), drives its desired-pose port from a
trajectory source (hold the start pose, then lift the bar 3 cm), visualizes in Meshcat and plots
the joint angles, the object pose and the interaction force.

Run:  python examples/abdallah_fig3_5_position_only.py --duration 3 --out out/example
"""

import argparse
import pathlib

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_coop import plots, viz
from drake_coop.plant import add_abdallah_world, add_arm_state_selector
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)

LIFT = 0.03  # [m] how far the desired object position rises
LIFT_START, LIFT_END = 1.5, 2.5  # [s]


def build(meshcat=None):
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)  # Table I robot, q4 = q11 = 90 deg, bushing grasps
    sensor = add_grasp_force_sensor(builder, world)
    arm_state = add_arm_state_selector(builder, world)
    config = ObjectImpedanceConfig.abdallah_sec_vii_b()  # Table II, q1 -> 30 deg, q9 -> -10 deg
    ctrl = add_object_impedance_controller(
        builder,
        world,
        arm_state_port=arm_state.get_output_port(),
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
    )
    # Desired object pose (position [m], xyz Euler [rad]): hold, then lift by LIFT.
    ctx = world.plant.CreateDefaultContext()
    X_WO = world.plant.EvalBodyPoseInWorld(ctx, world.object_body)
    x0 = np.r_[X_WO.translation(), RollPitchYaw(X_WO.rotation()).vector()]
    x1 = x0 + np.r_[0.0, 0.0, LIFT, 0.0, 0.0, 0.0]
    traj = PiecewisePolynomial.FirstOrderHold(
        [0.0, LIFT_START, LIFT_END], np.column_stack([x0, x0, x1])
    )
    desired = builder.AddSystem(TrajectorySource(traj))
    builder.Connect(desired.get_output_port(), ctrl.desired_object_pose)
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(np.zeros(6))).get_output_port(), ctrl.desired_wrench
    )
    q0 = world.plant.GetPositions(ctx)[world.arm_position_indices]
    q_ref = config.joint_reference([j.name() for j in world.arm_joints], q0)
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(q_ref)).get_output_port(), ctrl.joint_reference
    )
    builder.Connect(
        builder.AddSystem(ConstantVectorSource([20.0])).get_output_port(),
        ctrl.desired_interaction_forces,
    )  # f*_12 [N]
    logs = {
        "state": LogVectorOutput(world.plant.get_state_output_port(), builder, 0.01),
        "f12": LogVectorOutput(
            ctrl.internal_force.get_output_port_interaction_forces(), builder, 0.01
        ),
        "pose": LogVectorOutput(
            ctrl.estimator.get_output_port_estimated_object_pose(), builder, 0.01
        ),
    }
    if meshcat is not None:
        viz.set_scene(meshcat, world)
        viz.add_visualizer(builder, world.scene_graph, meshcat, 30.0)
    return builder.Build(), world, logs, traj


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--out", default="out/example_abdallah", help="folder for the plots")
    parser.add_argument("--no-meshcat", action="store_true")
    args = parser.parse_args(argv)
    meshcat = None if args.no_meshcat else viz.start_meshcat()
    diagram, world, logs, traj = build(meshcat)
    simulator = Simulator(diagram)
    from pydrake.systems.analysis import ResetIntegratorFromFlags

    ResetIntegratorFromFlags(simulator, "radau3", 0.01)
    simulator.get_mutable_integrator().set_target_accuracy(1e-4)
    if meshcat is not None:
        meshcat.StartRecording()
    simulator.AdvanceTo(args.duration)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = simulator.get_context()
    t = logs["state"].FindLog(ctx).sample_times()
    q_deg = np.rad2deg(logs["state"].FindLog(ctx).data()[world.arm_position_indices].T)
    pose = logs["pose"].FindLog(ctx).data().T
    euler = np.array([np.rad2deg(RollPitchYaw(p[3:].reshape(3, 3)).vector()) for p in pose])
    names = [j.name() for j in world.arm_joints]
    plots.joint_angles(
        out / "joint_angles.png", t, q_deg, names=names, bold=(0, 8), references={0: 30.0, 8: -10.0}
    )
    desired = np.array([traj.value(ti).ravel()[:3] for ti in t])
    plots.object_pose(out / "object_pose.png", t, pose[:, :3], euler, desired_position=desired)
    plots.interaction_force(
        out / "interaction_force.png",
        logs["f12"].FindLog(ctx).sample_times(),
        logs["f12"].FindLog(ctx).data()[0],
        reference=20.0,
    )
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
        (out / "replay.html").write_text(meshcat.StaticHtml())
    final = {
        "q1_deg": q_deg[-1, 0],
        "q9_deg": q_deg[-1, 8],
        "object_z_m": pose[-1, 2],
        "f12_N": logs["f12"].FindLog(ctx).data()[0, -1],
    }
    print(", ".join(f"{k} = {v:.4g}" for k, v in final.items()))
    print(f"plots in {out}/")
    return final


if __name__ == "__main__":
    main()
