"""Tutorial: compose a cooperative controller in Python, without a scenario file.

Two Franka Pandas (the shipped world file ``panda_pair.yaml``: Drake model directives plus the
arms, the object and the contacts) hold a box bar with spring-damper hand grasps. We wire
Szewczyk's distributed impedance in 3-D by hand, as any Drake diagram is wired: one 6-D
impedance controller per arm, each reading only its own arm's state and its own hand's wrench,
and the shared reference planner; then lift the bar 2 cm in one second and check that it
follows within 1 mm and that the squeeze stays within 1 N of f12 = 2 eta.

Run:  python docs/tutorials/compose_in_python.py [--duration 2.5] [--out out/tutorial_compose]
"""

import argparse
import json
import pathlib

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_coop.math.trajectories import PiecewiseQuintic
from drake_coop.plant.directives_world import add_directives_world
from drake_coop.plant.grasp_models import GraspConfig
from drake_coop.plant.world_description import load_world_file
from drake_coop.scenario import load_scenario
from drake_coop.systems.distributed_impedance_3d import add_distributed_impedance_3d
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.trajectory_source import QuinticTrajectorySource

LIFT_M = 0.02  # how far the bar is lifted [m]
LIFT_START_S, LIFT_END_S = 0.5, 1.5  # [s]
ETA_N = 10.0  # each hand's push toward the other [N]: f12 = 2 eta


def build():
    """The diagram, the world handles and the loggers."""
    builder = DiagramBuilder()
    # 1. The world: a file of Drake model directives, with the grasp model chosen here.
    #    grasp_preload: the arms start where the bushings carry the bar's weight and squeeze.
    grasp = GraspConfig(
        model="bushing",
        translational_stiffness=2.0e4,  # [N/m]
        translational_damping=150.0,  # [N*s/m]
        rotational_stiffness=500.0,  # [N*m/rad]
        rotational_damping=0.8,  # [N*m*s/rad]
    )
    world = add_directives_world(
        builder,
        load_world_file("package://drake_coop/worlds/panda_pair.yaml"),
        grasp=grasp,
        grasp_preload=2.0 * ETA_N,
    )
    # 2. The grasp-force sensor: each hand's wrench on the object, world frame (12 entries).
    sensor = add_grasp_force_sensor(builder, world)
    # 3. The controller's gains, a validated dataclass (here the shipped scenario's block).
    config = load_scenario("panda_distributed_transport").controller.config
    config.internal_force = ETA_N
    # 4. The desired object motion: (pose, velocity, acceleration) = 18 entries, a quintic
    #    from the start pose up by LIFT_M.
    X0 = world.plant.EvalBodyPoseInWorld(world.plant.CreateDefaultContext(), world.object_body)
    pose0 = np.r_[X0.translation(), RollPitchYaw(X0.rotation()).vector()]
    lifted = pose0 + np.r_[0.0, 0.0, LIFT_M, 0.0, 0.0, 0.0]
    path = PiecewiseQuintic(
        np.array([0.0, LIFT_START_S, LIFT_END_S]), np.vstack([pose0, pose0, lifted])
    )
    q0, qd0, qdd0 = path.value(0.0)
    ctrl = add_distributed_impedance_3d(
        builder,
        world,
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
        initial_object_state=np.concatenate([q0, qd0, qdd0]),
    )
    desired = builder.AddSystem(QuinticTrajectorySource(path))
    builder.Connect(desired.get_output_port_value(), ctrl.desired_object_state)
    eta = builder.AddSystem(ConstantVectorSource([ETA_N]))
    builder.Connect(eta.get_output_port(), ctrl.desired_internal_force)
    no_wrench = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(no_wrench.get_output_port(), ctrl.desired_external_force)
    logs = {
        "state": LogVectorOutput(world.plant.get_state_output_port(), builder, 0.005),
        "forces": LogVectorOutput(sensor.get_output_port_grasp_forces(), builder, 0.005),
    }
    return builder.Build(), world, logs, path


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=2.5)
    parser.add_argument("--out", default="out/tutorial_compose")
    args = parser.parse_args(argv)
    diagram, world, logs, path = build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_maximum_step_size(1e-3)
    simulator.AdvanceTo(args.duration)
    ctx = simulator.get_context()
    # The object's position from the plant's state log, against the desired path.
    plant_ctx = world.plant.CreateDefaultContext()
    state = logs["state"].FindLog(ctx)
    errors, heights = [], []
    for t, x in zip(state.sample_times(), state.data().T):
        world.plant.SetPositionsAndVelocities(plant_ctx, x)
        p = world.plant.EvalBodyPoseInWorld(plant_ctx, world.object_body).translation()
        errors.append(float(np.linalg.norm(p - path.value(t)[0][:3])))
        heights.append(float(p[2]))
    # The squeeze f12 = (f1 - f2) . u12 (Abdallah Eq. 15): the hands' forces on the object
    # along the unit vector from hand 1 to hand 2; each hand pushes with eta.
    forces = logs["forces"].FindLog(ctx).data().T
    X = [c.robot_frame.CalcPoseInWorld(plant_ctx).translation() for c in world.contacts]
    axis = (X[1] - X[0]) / np.linalg.norm(X[1] - X[0])
    f12 = (forces[:, 0:3] - forces[:, 6:9]) @ axis
    summary = {
        "object_position_error_max_m": max(errors),
        "object_lift_m": heights[-1] - heights[0],
        "squeeze_final_N": float(f12[-1]),
        "squeeze_reference_N": 2.0 * ETA_N,
    }
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))
    return summary


if __name__ == "__main__":
    main()
