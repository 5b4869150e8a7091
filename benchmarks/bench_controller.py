"""Median time of one controller tick, next to Drake's C++ InverseDynamicsController on the same
arm model, timed in the same run (the ratio is what to quote: this machine class is noisy).

* Abdallah: ``add_object_impedance_controller`` with ``ObjectImpedanceConfig.abdallah_sec_vii_b()``
  sampled at 1 kHz, in a float diagram, as the guide shows — the compiled one-system tick
  (arm model, estimator, internal-force loop, joint impedance, object impedance + closed-chain
  inverse dynamics). Timed through Drake's public dispatch, ``EvalUniquePeriodicDiscreteUpdate``
  (a new input value each call, so nothing is read from the cache; the IDC gets a new state
  input too): the system alone, and in the closed-loop diagram from a new plant state, with the
  arm state selector and the grasp force sensor it reads (issue 21's tick).
  The continuous controller (``control_period = 0``) in the same diagram, from a new plant
  state, its actuation evaluated: the composable systems (the default, the AutoDiffXd path)
  and the one compiled continuous-time system (``fast=True``).
* Szewczyk: one arm's ArmImpedanceController tick (its own 2-joint arm model and law) against
  the IDC on that one-arm plant; and in 3-D, one humanoid arm's HandImpedanceController tick
  (its own 7-joint arm model, the 6-D law with a force loop and the null-space posture,
  compiled) against the IDC on that arm's plant, its state refreshed every call (no cache).

Run:  python benchmarks/bench_controller.py
"""

import statistics
import time

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_coop.plant import add_abdallah_world, add_arm_state_selector, make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.distributed_impedance import (
    ArmImpedanceController,
    DistributedImpedanceConfig,
)
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)

REPEATS, CALLS = 15, 200
#: The goals of the fast-path issue: median tick at most this many IDC ticks.
RATIO_REQUIRED, RATIO_GOAL = 3.5, 2.5


def _interleaved_us(fns: dict) -> dict:
    """{name: [µs per call of each block]}: every callable timed in turn, block by block
    (``REPEATS`` blocks of ``CALLS`` calls each), so that each block of one is next to a block
    of the others in time (this VM's speed drifts by 2x between seconds)."""
    for fn in fns.values():
        for _ in range(100):
            fn()
    samples: dict = {name: [] for name in fns}
    for _ in range(REPEATS):
        for name, fn in fns.items():
            t0 = time.perf_counter_ns()
            for _ in range(CALLS):
                fn()
            samples[name].append((time.perf_counter_ns() - t0) / CALLS / 1e3)
    return samples


def _ratio(samples, name, reference) -> float:
    """The median over blocks of ``name``'s block time over the reference's adjacent block."""
    return statistics.median(a / b for a, b in zip(samples[name], samples[reference]))


def _abdallah_diagram(period, fast=None):
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    selector = add_arm_state_selector(builder, world)
    config = ObjectImpedanceConfig.abdallah_sec_vii_b(control_period=period)
    ctrl = add_object_impedance_controller(
        builder,
        world,
        arm_state_port=selector.get_output_port(),
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
        fast=fast,
    )
    ctx0 = world.plant.CreateDefaultContext()
    X = world.plant.EvalBodyPoseInWorld(ctx0, world.object_body)
    q0 = world.plant.GetPositions(ctx0)[world.arm_position_indices]
    refs = (
        (ctrl.desired_object_pose, np.r_[X.translation(), RollPitchYaw(X.rotation()).vector()]),
        (ctrl.desired_wrench, np.zeros(6)),
        (ctrl.joint_reference, config.joint_reference([j.name() for j in world.arm_joints], q0)),
        (ctrl.desired_interaction_forces, [20.0]),
    )
    for port, value in refs:
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(), port)
    diagram = builder.Build()
    return diagram, world, ctrl, refs


def abdallah_fast_tick_alone():
    """The one-system tick's periodic update with its inputs fixed."""
    _, world, ctrl, refs = _abdallah_diagram(0.001)
    tick = ctrl.tick
    ctx = tick.CreateDefaultContext()
    plant_ctx = world.plant.CreateDefaultContext()
    x = world.plant.GetPositionsAndVelocities(plant_ctx)
    n = world.num_arm_dofs
    nq = world.plant.num_positions()
    arm = np.r_[x[world.arm_position_indices], x[nq + world.arm_velocity_indices]] + 1e-3
    tick.get_input_port_arm_state().FixValue(ctx, arm)
    tick.get_input_port_grasp_forces().FixValue(
        ctx, np.r_[0.0, 10.0, 0, 0, 0, 0, 0, -10.0, 0, 0, 0, 0]
    )
    for port, value in refs:
        port.FixValue(ctx, np.asarray(value, float))
    assert n == 14
    port = tick.get_input_port_arm_state()

    def step():
        port.FixValue(ctx, arm)  # a new input value: the update is computed, not cached
        return tick.EvalUniquePeriodicDiscreteUpdate(ctx)

    return step


def abdallah_fast_tick_in_loop():
    """The same update in the closed-loop diagram through Drake's public dispatch: a new plant
    state, then the diagram's periodic discrete update (the arm state selector and the grasp
    force sensor evaluated from that state, then the tick: what one simulated tick costs)."""
    diagram, world, ctrl, _ = _abdallah_diagram(0.001)
    ctx = diagram.CreateDefaultContext()
    plant_ctx = world.plant.GetMyMutableContextFromRoot(ctx)
    x = world.plant.GetPositionsAndVelocities(plant_ctx) + 1e-3

    def step():
        world.plant.SetPositionsAndVelocities(plant_ctx, x)
        return diagram.EvalUniquePeriodicDiscreteUpdate(ctx)

    return step


def abdallah_composable(fast=None):
    """The continuous controller in the closed-loop diagram from a new plant state, its
    actuation output evaluated (the arm state selector and the grasp force sensor with it): the
    composable systems (the default, AutoDiffXd-capable), or with ``fast=True`` the one
    compiled continuous-time system."""
    diagram, world, ctrl, _ = _abdallah_diagram(0.0, fast)
    ctx = diagram.CreateDefaultContext()
    plant_ctx = world.plant.GetMyMutableContextFromRoot(ctx)
    x = world.plant.GetPositionsAndVelocities(plant_ctx) + 1e-3
    out = ctrl.actuation
    sub = out.get_system().GetMyContextFromRoot(ctx)

    def tick():
        world.plant.SetPositionsAndVelocities(plant_ctx, x)
        return out.Eval(sub)

    return tick


def drake_idc(plant, x):
    n = plant.num_velocities()
    idc = InverseDynamicsController(
        plant,
        kp=np.full(n, 100.0),
        ki=np.zeros(n),
        kd=np.full(n, 20.0),
        has_reference_acceleration=True,
    )
    ctx = idc.CreateDefaultContext()
    idc.get_input_port_desired_state().FixValue(ctx, x)
    idc.get_input_port_desired_acceleration().FixValue(ctx, np.zeros(n))
    state_port, out = idc.get_input_port_estimated_state(), idc.get_output_port_control()

    def tick():
        state_port.FixValue(ctx, x)
        return out.Eval(ctx)

    return tick


def szewczyk_arm_tick():
    arms = make_arms_model_plant("planar_cell", arm="arm1")
    law = DistributedImpedanceConfig().gains("arm1").law()
    dut = ArmImpedanceController(ArmModel.from_arms_plant(arms), law, 0.005)
    ctx = dut.CreateDefaultContext()
    dut.get_input_port_arm_state().FixValue(ctx, [0.6, -1.2, 0.1, 0.2])
    dut.get_input_port_contact_force().FixValue(ctx, [0.0, 12.0, 0.0])
    dut.get_input_port_reference().FixValue(ctx, [0.0, -0.1, 0, 0, 0, 0, 0.0])
    dut.get_input_port_desired_contact_force().FixValue(ctx, [0.0, 12.0])
    port, x = dut.get_input_port_arm_state(), np.array([0.6, -1.2, 0.1, 0.2])

    def tick():
        port.FixValue(ctx, x)  # a new input value: the law is evaluated, not read from the cache
        return dut.EvalUniquePeriodicDiscreteUpdate(ctx)

    return tick, arms.plant


def szewczyk_hand_tick():
    from drake_coop.systems.distributed_impedance_3d import (
        DistributedImpedance3dConfig,
        HandImpedanceController,
    )

    arms = make_arms_model_plant("abdallah", arm="right")
    q0 = np.deg2rad([0, 0, 0, 90, 0, 0, 0])
    cfg = DistributedImpedance3dConfig()
    cfg.hand.x.force_gain = 2e-3
    dut = HandImpedanceController(ArmModel.from_arms_plant(arms), cfg.hand.law(q0), 0.001)
    ctx = dut.CreateDefaultContext()
    x = np.r_[q0, np.zeros(7)] + 1e-3
    ref = np.r_[0.2, 0.5, -0.4, np.eye(3).reshape(9), np.zeros(12)]
    dut.get_input_port_hand_wrench().FixValue(ctx, [-10.0, 0.0, 9.81, 0.0, 0.0, 0.0])
    dut.get_input_port_reference().FixValue(ctx, ref)
    dut.get_input_port_desired_contact_wrench().FixValue(ctx, [-10.0, 0, 9.81, 0, 0, 0])
    port = dut.get_input_port_arm_state()

    def tick():
        port.FixValue(ctx, x)  # a new input value: the law is evaluated, not read from the cache
        return dut.EvalUniquePeriodicDiscreteUpdate(ctx)

    return tick, arms.plant, x


def main():
    humanoid = make_arms_model_plant("abdallah").plant
    x_h = np.r_[np.deg2rad([0, 0, 0, 90, 0, 0, 0] * 2), np.zeros(14)] + 1e-3
    arm_tick, arm_plant = szewczyk_arm_tick()
    hand_tick, hand_plant, x_hand = szewczyk_hand_tick()
    samples = _interleaved_us(
        {
            "alone": abdallah_fast_tick_alone(),
            "loop": abdallah_fast_tick_in_loop(),
            "composable": abdallah_composable(),
            "continuous": abdallah_composable(fast=True),
            "idc": drake_idc(humanoid, x_h),
            "arm": arm_tick,
            "idc_arm": drake_idc(arm_plant, np.array([0.6, -1.2, 0.1, 0.2])),
            "hand": hand_tick,
            "idc_hand": drake_idc(hand_plant, x_hand),
        }
    )
    t = {name: statistics.median(v) for name, v in samples.items()}
    ratio = _ratio(samples, "alone", "idc")
    print(f"median over {REPEATS} interleaved blocks of {CALLS} evaluations [µs]; ratios are")
    print("medians of per-block ratios (each block next to its reference's):")
    print(f"  Abdallah one-system tick, inputs fixed (compiled)     {t['alone']:8.1f}")
    print(f"  Abdallah tick + grasp force sensor in the diagram     {t['loop']:8.1f}")
    print(f"  Abdallah composable systems (AutoDiffXd path)         {t['composable']:8.1f}")
    print(f"  Abdallah continuous, compiled (fast=True), in diagram {t['continuous']:8.1f}")
    print(f"  Drake InverseDynamicsController, 14 joints (C++)      {t['idc']:8.1f}")
    print(
        f"  ratio one-system tick / IDC                           {ratio:8.2f}"
        f"   (required <= {RATIO_REQUIRED}, goal <= {RATIO_GOAL}: "
        f"{'goal met' if ratio <= RATIO_GOAL else 'met' if ratio <= RATIO_REQUIRED else 'MISSED'})"
    )
    print(
        f"  ratio tick + sensor in the diagram / IDC              "
        f"{_ratio(samples, 'loop', 'idc'):8.2f}   (issue 21: <= 2.5, goal 1.5)"
    )
    print(
        f"  ratio composable / one-system tick                    "
        f"{_ratio(samples, 'composable', 'alone'):8.2f}"
    )
    print(
        f"  ratio continuous compiled in the diagram / IDC        "
        f"{_ratio(samples, 'continuous', 'idc'):8.2f}   (issue 21: <= 5, goal 3)"
    )
    print(f"  Szewczyk arm tick (2 joints, compiled)                {t['arm']:8.1f}")
    print(f"  Drake InverseDynamicsController, that arm (C++)       {t['idc_arm']:8.1f}")
    print(
        f"  ratio arm tick / IDC                                  "
        f"{_ratio(samples, 'arm', 'idc_arm'):8.2f}"
    )
    print(f"  Szewczyk 3-D hand tick (7 joints, compiled)           {t['hand']:8.1f}")
    print(f"  Drake InverseDynamicsController, that arm (C++)       {t['idc_hand']:8.1f}")
    print(
        f"  ratio hand tick / IDC                                 "
        f"{_ratio(samples, 'hand', 'idc_hand'):8.2f}"
    )
    return t["alone"], t["idc"]


if __name__ == "__main__":
    main()
