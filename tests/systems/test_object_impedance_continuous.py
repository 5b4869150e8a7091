"""The compiled continuous-time object impedance (``fast=True`` with ``control_period = 0``)
against the composable systems: the same actuation, saturation flags and integral rates at
arbitrary inputs, and the same closed-loop run."""

import numpy as np
import pytest
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_coop.plant import add_abdallah_world, add_arm_state_selector
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)
from drake_coop.systems.object_impedance_continuous import ObjectImpedanceContinuous

#: One evaluation: the compiled kernel against the numpy law (the tick's own tolerance).
EVAL_RTOL = 1e-9
#: A 0.3 s closed-loop run with an error-controlled integrator: both evaluate the same function
#: up to rounding, which may move a step-size decision.
RUN_ATOL_RAD = 1e-7


def _diagram(fast, config):
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    selector = add_arm_state_selector(builder, world)
    ctrl = add_object_impedance_controller(
        builder,
        world,
        arm_state_port=selector.get_output_port(),
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
        fast=fast,
    )
    ctx = world.plant.CreateDefaultContext()
    X = world.plant.EvalBodyPoseInWorld(ctx, world.object_body)
    q0 = world.plant.GetPositions(ctx)[world.arm_position_indices]
    for port, value in (
        (ctrl.desired_object_pose, np.r_[X.translation(), RollPitchYaw(X.rotation()).vector()]),
        (ctrl.desired_wrench, np.zeros(6)),
        (ctrl.joint_reference, config.joint_reference(world.joint_names, q0)),
        (ctrl.desired_interaction_forces, [20.0]),
    ):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(), port)
    log = LogVectorOutput(world.plant.get_state_output_port(), builder, 0.01)
    return builder.Build(), world, ctrl, log


@pytest.fixture(scope="module")
def config():
    c = ObjectImpedanceConfig.abdallah_sec_vii_b()
    c.internal_force_ki = 2.0  # an integral state, so the derivatives are compared too
    assert c.control_period == 0.0
    return c


def test_one_evaluation_equals_the_composable_systems(config):
    (d0, w0, c0, _), (d1, w1, c1, _) = _diagram(False, config), _diagram(True, config)
    assert isinstance(c1.tick, ObjectImpedanceContinuous) and c0.tick is None
    rng = np.random.default_rng(3)
    for _ in range(3):
        ctxs = [d.CreateDefaultContext() for d in (d0, d1)]
        x = w0.plant.GetPositionsAndVelocities(w0.plant.CreateDefaultContext())
        x = x + 1e-3 * rng.standard_normal(x.size)
        xi = rng.standard_normal(1)
        for w, ctx in ((w0, ctxs[0]), (w1, ctxs[1])):
            w.plant.SetPositionsAndVelocities(w.plant.GetMyMutableContextFromRoot(ctx), x)
        pi = c0.internal_force
        pi.GetMyMutableContextFromRoot(ctxs[0]).SetContinuousState(xi)
        c1.tick.GetMyMutableContextFromRoot(ctxs[1]).SetContinuousState(xi)
        tau0 = c0.actuation.Eval(c0.inverse_dynamics.GetMyContextFromRoot(ctxs[0]))
        tau1 = c1.actuation.Eval(c1.tick.GetMyContextFromRoot(ctxs[1]))
        np.testing.assert_allclose(tau1, tau0, rtol=EVAL_RTOL, atol=EVAL_RTOL * np.abs(tau0).max())
        r0 = d0.EvalTimeDerivatives(ctxs[0]).CopyToVector()
        r1 = d1.EvalTimeDerivatives(ctxs[1]).CopyToVector()
        np.testing.assert_allclose(r1, r0, rtol=EVAL_RTOL, atol=EVAL_RTOL * np.abs(r0).max())


def test_a_closed_loop_run_equals_the_composable_systems(config):
    out = []
    for fast in (False, True):
        diagram, world, _, log = _diagram(fast, config)
        sim = Simulator(diagram)
        sim.get_mutable_integrator().set_target_accuracy(1e-5)
        sim.AdvanceTo(0.3)
        out.append(log.FindLog(sim.get_context()).data())
    assert out[0].shape == out[1].shape
    np.testing.assert_allclose(out[1], out[0], rtol=0.0, atol=RUN_ATOL_RAD)
