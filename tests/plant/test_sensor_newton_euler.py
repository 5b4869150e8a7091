"""Grasp force sensors against the object's Newton–Euler equations (independent check of the
sensed torques and of the moment point O_i).

The sensors report, per contact, the force and torque the robot applies ON the object at the
object contact point O_i, world frame, papers' order (f_i, t_i) (Abdallah Eq. 14's f). The only
other force on the free object is gravity, so for the object's COM c, mass m and inertia I_c:

    Σ f_i + m g        = m a_c
    Σ (t_i + (O_i − c) × f_i) = I_c α + ω × I_c ω

with a_c, α, ω taken from the plant (not from the sensor), at a moving, off-equilibrium state.
(For an isotropic bushing f_i is parallel to the hand–O_i offset, so moving the moment point
from O_i to the hand tip changes nothing; the lever terms about the COM are what the check
exercises.)
"""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_coop.plant import GraspConfig, add_abdallah_world
from drake_coop.plant.adapter import spatial_velocity_to_paper
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor

#: Continuous bushing plant: the residual is round-off of the plant's own dynamics [N, N·m].
BUSHING_RESIDUAL_ATOL = 1e-7
#: Discrete SAP plant (unsampled ports): the sensor works from the robot bodies' discrete
#: accelerations and joint reactions, the check from the object's; both come from the same step.
#: What is left is the weld's compliance: the sensor takes moments about the hand tip, the check
#: about O_i, a few µm apart (measured 1e-4 N·m of 13 N at t = 0.05 s). Relative to the forces.
RIGID_RESIDUAL_RTOL = 2e-5


def _object_residuals(h, pc, f):
    """Newton–Euler residuals of the object (force [N], moment about the COM [N·m])."""
    plant, body = h.plant, h.object_body
    X = plant.EvalBodyPoseInWorld(pc, body)
    R = X.rotation().matrix()
    M = body.CalcSpatialInertiaInBodyFrame(pc)
    m, com_B = M.get_mass(), M.get_com()
    r = R @ com_B
    c = X.translation() + r
    v_w = spatial_velocity_to_paper(plant.EvalBodySpatialVelocityInWorld(pc, body))
    a_w = spatial_velocity_to_paper(
        plant.get_body_spatial_accelerations_output_port().Eval(pc)[int(body.index())]
    )
    w, alpha = v_w[3:], a_w[3:]
    a_c = a_w[:3] + np.cross(alpha, r) + np.cross(w, np.cross(w, r))
    I_c = R @ M.Shift(com_B).CalcRotationalInertia().CopyToFullMatrix3() @ R.T
    g = plant.gravity_field().gravity_vector()
    f_sum, t_sum = np.zeros(3), np.zeros(3)
    for c_i, fi in zip(h.contacts, f.reshape(len(h.contacts), 6)):
        O_i = c_i.object_frame.CalcPoseInWorld(pc).translation()
        f_sum += fi[:3]
        t_sum += fi[3:] + np.cross(O_i - c, fi[:3])
    lever = t_sum - sum(fi[3:] for fi in f.reshape(len(h.contacts), 6))
    return (
        f_sum + m * g - m * a_c,
        t_sum - (I_c @ alpha + np.cross(w, I_c @ w)),
        np.abs(f).max(),
        lever,
    )


def test_bushing_sensor_satisfies_object_newton_euler_at_a_moving_state(bushing_world):
    h, pc = bushing_world.handles, bushing_world.plant_context
    # Move the object off both hands (translation and rotation, so the bushings carry torques),
    # and give it a twist so that the gyroscopic term is exercised.
    X = h.plant.EvalBodyPoseInWorld(pc, h.object_body)
    dR = RollPitchYaw(0.03, -0.02, 0.05).ToRotationMatrix()
    h.plant.SetFreeBodyPose(
        pc,
        h.object_body,
        RigidTransform(dR @ X.rotation(), X.translation() + [0.004, -0.003, 0.002]),
    )
    h.plant.SetFreeBodySpatialVelocity(
        pc, h.object_body, SpatialVelocity(w=[0.4, -0.7, 0.9], v=[0.05, 0.02, -0.03])
    )
    f = bushing_world.forces()
    res_f, res_t, scale, lever = _object_residuals(h, pc, f)
    assert scale > 10.0  # the state really loads the grasps (not a trivial zero check)
    # the moment point matters: Σ (O_i − c) × f_i is far above the tolerance, so torques
    # reported about another point (the COM, the wrist) would fail the balance
    assert np.linalg.norm(lever) > 1e4 * BUSHING_RESIDUAL_ATOL * scale
    np.testing.assert_allclose(res_f, 0.0, atol=BUSHING_RESIDUAL_ATOL * scale)
    np.testing.assert_allclose(res_t, 0.0, atol=BUSHING_RESIDUAL_ATOL * scale)


def test_rigid_sensor_satisfies_object_newton_euler_while_the_arms_move():
    builder = DiagramBuilder()
    h = add_abdallah_world(builder, grasp=GraspConfig(model="rigid", time_step=1e-3))
    sensor = add_grasp_force_sensor(builder, h)
    # an unbalanced, asymmetric actuation: the arms and the object accelerate and rotate
    tau = np.linspace(-3.0, 4.0, h.num_arm_dofs)
    src = builder.AddSystem(ConstantVectorSource(tau))
    builder.Connect(src.get_output_port(), h.plant.get_actuation_input_port())
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = h.plant.GetMyContextFromRoot(ctx)
    sim.AdvanceTo(0.05)
    f = sensor.get_output_port_grasp_forces().Eval(sensor.GetMyContextFromRoot(ctx))
    res_f, res_t, scale, lever = _object_residuals(h, pc, f)
    assert np.linalg.norm(lever) > 100 * RIGID_RESIDUAL_RTOL * scale
    accel = h.plant.get_body_spatial_accelerations_output_port().Eval(pc)[
        int(h.object_body.index())
    ]
    assert np.linalg.norm(spatial_velocity_to_paper(accel)[3:]) > 0.1  # the object really rotates
    np.testing.assert_allclose(res_f, 0.0, atol=RIGID_RESIDUAL_RTOL * scale)
    np.testing.assert_allclose(res_t, 0.0, atol=RIGID_RESIDUAL_RTOL * scale)


def test_rigid_sensor_rejects_sampled_ports():
    from pydrake.multibody.plant import MultibodyPlant

    from drake_coop.errors import ConfigError
    from drake_coop.systems.grasp_sensor import RigidGraspForceSensor

    plant = MultibodyPlant(time_step=1e-3)  # Drake's default: sampled output ports
    plant.Finalize()
    with pytest.raises(ConfigError, match="unsampled output ports"):
        RigidGraspForceSensor(plant, [])
