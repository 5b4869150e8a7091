"""Median time of one evaluation of Abdallah's whole controller stack, next to Drake's C++
InverseDynamicsController on the same arm model, timed in the same run (ratio printed).

"Whole stack": grasp force sensor, arm kinematics (M, c, J, J̇q̇ of both hands), estimator,
internal-force PI, joint impedance and object impedance + closed-chain inverse dynamics, i.e.
everything a sampled controller tick evaluates. Each sample writes the plant state (which
invalidates every cache) and evaluates the actuation output.

Run:  python benchmarks/bench_controller.py
"""

import statistics
import time

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_coop.plant import add_abdallah_world, add_arm_state_selector, make_arms_plant
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)

REPEATS, CALLS = 7, 300


def _median_us(fn):
    for _ in range(50):
        fn()
    samples = []
    for _ in range(REPEATS):
        t0 = time.perf_counter_ns()
        for _ in range(CALLS):
            fn()
        samples.append((time.perf_counter_ns() - t0) / CALLS / 1e3)
    return statistics.median(samples)


def ours():
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    selector = add_arm_state_selector(builder, world)
    config = ObjectImpedanceConfig.abdallah_sec_vii_b()
    ctrl = add_object_impedance_controller(
        builder,
        world,
        arm_state_port=selector.get_output_port(),
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
    )
    ctx0 = world.plant.CreateDefaultContext()
    X = world.plant.EvalBodyPoseInWorld(ctx0, world.object_body)
    q0 = world.plant.GetPositions(ctx0)[world.arm_position_indices]
    for port, value in (
        (ctrl.desired_object_pose, np.r_[X.translation(), RollPitchYaw(X.rotation()).vector()]),
        (ctrl.desired_wrench, np.zeros(6)),
        (ctrl.joint_reference, config.joint_reference([j.name() for j in world.arm_joints], q0)),
        (ctrl.desired_interaction_forces, [20.0]),
    ):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(), port)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant_ctx = world.plant.GetMyMutableContextFromRoot(ctx)
    x = world.plant.GetPositionsAndVelocities(plant_ctx) + 1e-3
    out = ctrl.inverse_dynamics.get_output_port_actuation()
    sub = ctrl.inverse_dynamics.GetMyContextFromRoot(ctx)

    def tick():
        world.plant.SetPositionsAndVelocities(plant_ctx, x)
        return out.Eval(sub)

    return tick


def drake_idc():
    plant, _ = make_arms_plant("abdallah")
    n = plant.num_velocities()
    idc = InverseDynamicsController(
        plant,
        kp=np.full(n, 100.0),
        ki=np.zeros(n),
        kd=np.full(n, 20.0),
        has_reference_acceleration=True,
    )
    ctx = idc.CreateDefaultContext()
    x = np.r_[np.deg2rad([0, 0, 0, 90, 0, 0, 0] * 2), np.zeros(n)] + 1e-3
    idc.get_input_port_desired_state().FixValue(ctx, x)
    idc.get_input_port_desired_acceleration().FixValue(ctx, np.zeros(n))
    state_port, out = idc.get_input_port_estimated_state(), idc.get_output_port_control()

    def tick():
        state_port.FixValue(ctx, x)
        return out.Eval(ctx)

    return tick


def main():
    t_ours = _median_us(ours())
    t_drake = _median_us(drake_idc())
    print(f"median over {REPEATS} x {CALLS} evaluations [µs]:")
    print(f"  drake_coop object impedance stack (Python)   {t_ours:8.1f}")
    print(f"  Drake InverseDynamicsController (C++)        {t_drake:8.1f}")
    print(f"  ratio ours / Drake IDC                        {t_ours / t_drake:8.2f}")
    goal = 60.0
    print(
        f"goal (stack <= {goal:.0f} µs on this machine class): "
        f"{'met' if t_ours <= goal else 'MISSED'}"
    )
    return t_ours, t_drake


if __name__ == "__main__":
    main()
