"""Szewczyk's distributed impedance in 3-D composed by hand in Python, without a scenario file.

Builds the two-arm humanoid holding the bar with preloaded bushing grasps, wires one 6-D
impedance controller per arm (each with a model of its own arm, its own joints and its own
hand's wrench) and the shared SE(3) reference planner, and drives the planner with a
fifth-order lift of the bar (3 cm up and 10° of yaw between 0.5 s and 2 s) and a squeeze of
10 N per hand (f12 = 20 N). Prints the final errors and plots the object pose.

Run:  python examples/distributed_humanoid_lift.py --duration 3 --out out/example_distributed
"""

import argparse
import pathlib

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_coop import plots
from drake_coop.math.trajectories import PiecewiseQuintic
from drake_coop.plant import add_abdallah_world
from drake_coop.plant.grasp_models import GraspConfig
from drake_coop.systems.distributed_impedance_3d import (
    DistributedImpedance3dConfig,
    HandGainsConfig,
    add_distributed_impedance_3d,
)
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.trajectory_source import QuinticTrajectorySource

LIFT = 0.03  # [m]
YAW_DEG = 10.0
START, END = 0.5, 2.0  # [s]
ETA = 10.0  # [N] each hand's push: f12 = 2 ETA


def build():
    builder = DiagramBuilder()
    grasp = GraspConfig(
        translational_stiffness=2e4,
        translational_damping=150.0,
        rotational_stiffness=500.0,
        rotational_damping=0.8,
    )
    # the grasps start carrying the bar's weight and the squeeze (no start transient)
    world = add_abdallah_world(builder, grasp=grasp, grasp_preload=2.0 * ETA)
    sensor = add_grasp_force_sensor(builder, world)
    config = DistributedImpedance3dConfig(internal_force=ETA, control_period=0.001)
    config.hands["right"] = HandGainsConfig()  # the right arm's own gains (the left: `hand`)
    config.hands["right"].x.force_gain = 2e-3  # the squeeze axis of the right hand
    ctx = world.plant.CreateDefaultContext()
    X_WO = world.plant.EvalBodyPoseInWorld(ctx, world.object_body)
    x0 = np.r_[X_WO.translation(), RollPitchYaw(X_WO.rotation()).vector()]
    x1 = x0 + np.r_[0.0, 0.0, LIFT, 0.0, 0.0, np.radians(YAW_DEG)]
    path = PiecewiseQuintic([0.0, START, END], [x0, x0, x1])
    ctrl = add_distributed_impedance_3d(
        builder,
        world,
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
        initial_object_state=np.r_[x0, np.zeros(12)],
    )
    desired = builder.AddSystem(QuinticTrajectorySource(path))  # (pose, rates, accelerations)
    builder.Connect(desired.get_output_port_value(), ctrl.desired_object_state)
    builder.Connect(
        builder.AddSystem(ConstantVectorSource([ETA])).get_output_port(),
        ctrl.desired_internal_force,
    )
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(np.zeros(6))).get_output_port(),
        ctrl.desired_external_force,
    )
    logs = {
        "state": LogVectorOutput(world.plant.get_state_output_port(), builder, 0.01),
        "wrenches": LogVectorOutput(sensor.get_output_port_grasp_forces(), builder, 0.01),
    }
    return builder.Build(), world, logs, path


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
    parser.add_argument("--out", default="out/example_distributed", help="folder for the plot")
    args = parser.parse_args(argv)
    diagram, world, logs, path = build()
    simulator = Simulator(diagram)
    # the scenarios' scheme: fixed 1 ms symplectic Euler steps of the plant between the ticks
    from pydrake.systems.analysis import ResetIntegratorFromFlags

    ResetIntegratorFromFlags(simulator, "semi_explicit_euler", 0.001)
    simulator.get_mutable_integrator().set_fixed_step_mode(True)
    simulator.AdvanceTo(args.duration)
    ctx = simulator.get_context()
    plant = world.plant
    log = logs["state"].FindLog(ctx)
    t = log.sample_times()
    plant_ctx = plant.CreateDefaultContext()
    p, rpy = [], []
    for x in log.data().T:
        plant.SetPositionsAndVelocities(plant_ctx, x)
        X = plant.EvalBodyPoseInWorld(plant_ctx, world.object_body)
        p.append(X.translation())
        rpy.append(RollPitchYaw(X.rotation()).vector())
    p, rpy = np.array(p), np.array(rpy)
    desired = np.array([path.value(ti)[0] for ti in t])
    F = logs["wrenches"].FindLog(ctx).data()[:, -1].reshape(2, 6)
    pts = [c.object_frame.CalcPoseInWorld(plant_ctx).translation() for c in world.contacts]
    u = (pts[1] - pts[0]) / np.linalg.norm(pts[1] - pts[0])
    final = {
        "position_error_max_m": float(np.linalg.norm(p - desired[:, :3], axis=1).max()),
        "yaw_error_final_deg": float(np.degrees(rpy[-1, 2] - desired[-1, 5])),
        "f12_N": float((F[0, :3] - F[1, :3]) @ u),
    }
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plots.object_pose(
        out / "object_pose.png", t, p, np.degrees(rpy), desired_position=desired[:, :3]
    )
    print(", ".join(f"{k} = {v:.4g}" for k, v in final.items()))
    print(f"plot in {out}/")
    return final


if __name__ == "__main__":
    main()
