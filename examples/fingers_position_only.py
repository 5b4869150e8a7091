"""Three fingers hold a sphere by friction: Abdallah's position-only object impedance (case D)
while a joint task on finger 1's abduction rotates the sphere (the finger analogue of Sec.
VII-B). Prints the position error, the rotation, the interaction forces and the friction-cone
margins.

Run:  python examples/fingers_position_only.py [--duration 2.0]
"""

import argparse
import time

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, VectorLogSink

from drake_coop.controllers.finger_impedance import FingerImpedanceConfig
from drake_coop.plant import add_arm_state_selector
from drake_coop.plant.fingers_world import FingerContactConfig, add_fingers_world
from drake_coop.systems.contact_sensor import add_finger_contact_sensor
from drake_coop.systems.finger_impedance import add_finger_impedance_controller

#: The finger scenario's gains (docs/guide/fingers.md): Table II's object impedance on the
#: position, joint impedance with M_j = I (the fingers' M is ~1e-4 kg·m²), K_j on q1 only.
CONFIG = dict(
    task="position",
    joint_inertia="diagonal",
    joint_inertia_diagonal=[1.0] * 9,
    joint_damping=20.0,
    joint_stiffness={"q1": 100.0},
    joint_reference_deg={"q1": 10.0},
    internal_force_kp=1.0,
    interaction_force_reference=10.0,
    control_period=1e-3,
)


def _angle_deg(R) -> float:
    return float(np.rad2deg(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))))


def build_and_run(duration=2.0, config=CONFIG, mu=0.8, squeeze=10.0):
    builder = DiagramBuilder()
    world = add_fingers_world(
        builder, object="sphere", contact=FingerContactConfig(friction=mu), squeeze=squeeze
    )
    sensor = add_finger_contact_sensor(builder, world)
    arm_state = add_arm_state_selector(builder, world)
    cfg = FingerImpedanceConfig(**config)
    ctrl = add_finger_impedance_controller(
        builder, world, arm_state_port=arm_state.get_output_port(), sensor=sensor, config=cfg
    )
    plant = world.plant
    ctx0 = plant.CreateDefaultContext()
    q0 = plant.GetPositions(ctx0)[world.arm_position_indices]
    names = [j.name() for j in world.arm_joints]
    for port, value in (
        (ctrl.get_input_port_desired_object_pose(), np.zeros(6)),
        (ctrl.get_input_port_desired_wrench(), np.zeros(6)),
        (ctrl.get_input_port_joint_reference(), cfg.joint_reference(names, q0)),
        (ctrl.get_input_port_desired_interaction_forces(), [cfg.interaction_force_reference] * 3),
    ):
        builder.Connect(
            builder.AddSystem(ConstantVectorSource(np.asarray(value, float))).get_output_port(),
            port,
        )
    logs = {}
    for name, port in (
        ("state", sensor.get_output_port_contact_state()),
        ("fij", ctrl.get_output_port_interaction_forces()),
        ("x", plant.get_state_output_port()),
        ("estimate", ctrl.get_output_port_estimated_object_pose()),
    ):
        sink = builder.AddSystem(VectorLogSink(port.size(), publish_period=1e-3))
        builder.Connect(port, sink.get_input_port())
        logs[name] = sink
    diagram = builder.Build()
    sim = Simulator(diagram)
    t0 = time.perf_counter()
    sim.AdvanceTo(duration)
    wall = time.perf_counter() - t0
    ctx = sim.get_mutable_context()
    out = {k: v.FindLog(ctx) for k, v in logs.items()}
    body = world.object_body
    X = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(ctx), body)
    xs = out["x"].data()
    q_start = body.floating_positions_start()
    pos = xs[q_start + 4 : q_start + 7].T
    state = out["state"].data().reshape(3, 7, -1)[:, :, 1:]  # the first sample precedes the
    # first contact solve (no forces reported at initialization)
    margin = mu * state[:, 0] - state[:, 1]
    est = out["estimate"].data()
    quats = xs[q_start : q_start + 4].T
    est_err = max(
        _angle_deg(RotationMatrix(Quaternion(qq / np.linalg.norm(qq))).matrix().T @ e.reshape(3, 3))
        for qq, e in zip(quats, est[3:12].T)
    )
    return {
        "real_time_factor": duration / wall,
        "object_position_error_max_m": float(np.linalg.norm(pos, axis=1).max()),
        "object_position_error_max_time_s": float(
            out["x"].sample_times()[np.argmax(np.linalg.norm(pos, axis=1))]
        ),
        "object_position_error_final_m": float(np.linalg.norm(X.translation())),
        "object_rotation_deg": float(
            np.rad2deg(RotationMatrix(X.rotation()).ToAngleAxis().angle())
        ),
        "interaction_forces_final_N": out["fij"].data()[:, -1].tolist(),
        "friction_margin_min_N": float(margin.min()),
        "slip_speed_max_mps": float(state[:, 2].max()),
        "contact_lost": bool((state[:, 3] < 0.5).any()),
        "orientation_estimate_error_max_deg": float(est_err),
        "commanded_joint_error_final_deg": float(
            np.rad2deg(xs[0, -1]) - config["joint_reference_deg"]["q1"]
        ),
    }


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=2.0)
    for k, v in build_and_run(ap.parse_args().duration).items():
        print(f"  {k:36s} {v}")
