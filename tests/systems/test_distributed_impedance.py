"""Distributed impedance systems: decentralization, FixValue vs the math layer, AutoDiff."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd, InitializeAutoDiff
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_coop.errors import RankDeficiencyError
from drake_coop.plant import add_planar_cell, make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.distributed_impedance import (
    ArmImpedanceController,
    DistributedImpedanceConfig,
    ReferencePlanner,
    add_distributed_impedance,
    make_planner,
)
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor

ATOL = 1e-10


def _world(builder=None, **kw):
    return add_planar_cell(builder or DiagramBuilder(), initial_squeeze=12.0, **kw)


def _closed_loop():
    """Continuous controllers, the box at rest, references constant: (diagram, world, handles)."""
    builder = DiagramBuilder()
    world = _world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    cfg = DistributedImpedanceConfig(control_period=0.0)
    ctrl = add_distributed_impedance(
        builder,
        world,
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=cfg,
        initial_internal_force=12.0,
    )
    for port, value in (
        (ctrl.desired_object_state, np.zeros(9)),
        (ctrl.desired_internal_force, [12.0]),
        (ctrl.desired_external_force, np.zeros(3)),
    ):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(), port)
    return builder.Build(), world, ctrl


def test_each_arm_controller_holds_and_reads_only_its_own_arm():
    """Szewczyk's point: every controller has its own arm's model and sensors, nothing else."""
    diagram, world, ctrl = _closed_loop()
    for k, (arm, c) in enumerate(ctrl.controllers.items()):
        plant = c.model.plant
        assert (
            plant.num_positions() == 2 and plant.num_model_instances() == 3
        )  # world, default, its arm
        assert plant.HasModelInstanceNamed(arm) and not plant.HasModelInstanceNamed(
            "arm2" if arm == "arm1" else "arm1"
        )
        assert {c.get_input_port(i).get_name() for i in range(c.num_input_ports())} == {
            "arm_state",
            "contact_force",
            "reference",
            "desired_contact_force",
        }
        sources = {
            c.get_input_port(dst[1]).get_name(): (
                src[0].get_name(),
                src[0].get_output_port(src[1]).get_name(),
            )
            for dst, src in diagram.connection_map().items()
            if dst[0] is c
        }
        assert sources["arm_state"] == (world.plant.get_name(), f"{arm}_state")
        assert sources["contact_force"] == ("contact_force_demux", f"y{k}")
        assert sources["reference"] == ("reference_planner", f"{arm}.reference")
        assert sources["desired_contact_force"] == (
            "reference_planner",
            f"{arm}.desired_contact_force",
        )


def test_controller_and_planner_outputs_equal_the_math_layer():
    world = _world()
    cfg = DistributedImpedanceConfig()
    planner = make_planner(world, cfg)
    law = cfg.arm1.law()
    dut = ArmImpedanceController(
        ArmModel.from_arms_plant(make_arms_model_plant("planar_cell", arm="arm1")), law, 0.0
    )
    ctx = dut.CreateDefaultContext()
    rng = np.random.default_rng(3)
    x = np.r_[-0.7, 1.6, 0.3, -0.2]
    f = np.r_[0.5, 11.0, 0.0]
    ref = np.r_[0.0, -0.07, 0.01, 0.02, 0.1, -0.1, 0.2]
    fdes = np.array([0.0, 12.0])
    for name, value in (
        ("arm_state", x),
        ("contact_force", f),
        ("reference", ref),
        ("desired_contact_force", fdes),
    ):
        dut.GetInputPort(name).FixValue(ctx, value)
    delta = np.r_[0.0, rng.standard_normal() * 1e-3]  # arm1: only y is force-controlled
    ctx.SetContinuousState(delta[1:])
    s = dut.model.evaluate(x[:2], x[2:])
    tau, dd = law.step(
        s.M, s.c, s.J[:2], s.Jdot_qdot[:2], s.p[0][:2], s.J[:2] @ s.v, f[:2], ref, fdes, delta
    )
    np.testing.assert_allclose(dut.get_output_port_actuation().Eval(ctx), tau, atol=ATOL)
    np.testing.assert_allclose(dut.EvalTimeDerivatives(ctx).CopyToVector(), dd[1:], atol=ATOL)

    sysp = ReferencePlanner(planner, ("arm1", "arm2"), 0.0)
    pctx = sysp.CreateDefaultContext()
    x_des = np.r_[0.01, -0.02, 0.1, 0.05, 0.0, 0.3, 0.2, -0.1, 1.0]
    sysp.get_input_port_desired_object_state().FixValue(pctx, x_des)
    sysp.get_input_port_desired_internal_force().FixValue(pctx, [12.0])
    sysp.get_input_port_desired_external_force().FixValue(pctx, [0.0, 0.0, 0.0])
    x_plus = rng.standard_normal(4) * 1e-3
    pctx.SetContinuousState(x_plus)
    refs, F_c, rate, _ = planner.plan(x_des, 12.0, np.zeros(3), x_plus)
    np.testing.assert_allclose(
        sysp.get_output_port_reference("arm2").Eval(pctx), refs[1], atol=ATOL
    )
    np.testing.assert_allclose(
        sysp.get_output_port_desired_contact_force("arm1").Eval(pctx), F_c[0], atol=ATOL
    )
    np.testing.assert_allclose(sysp.EvalTimeDerivatives(pctx).CopyToVector(), rate, atol=ATOL)


def test_rank_deficient_force_selection_is_rejected():
    builder = DiagramBuilder()
    world = _world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    cfg = DistributedImpedanceConfig()
    cfg.arm2.y.force_gain = 6e-3  # both normals force-controlled: nothing fixes the box's y
    with pytest.raises(RankDeficiencyError, match="force_controlled"):
        add_distributed_impedance(
            builder, world, grasp_forces_port=sensor.get_output_port_grasp_forces(), config=cfg
        )


def test_continuous_closed_loop_converts_to_autodiff():
    diagram, world, _ = _closed_loop()
    ctx = diagram.CreateDefaultContext()
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    xd = diagram.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(
        xd[world.plant.num_positions() : world.plant.num_multibody_states()], 0.0, atol=1e-6
    )
    ad = diagram.ToAutoDiffXd()
    actx = ad.CreateDefaultContext()
    actx.SetContinuousState(InitializeAutoDiff(x0).ravel())
    xd_ad = ad.EvalTimeDerivatives(actx).CopyToVector()
    assert isinstance(xd_ad[0], AutoDiffXd)
    np.testing.assert_allclose([e.value() for e in xd_ad], xd, atol=1e-9)


#: AutoDiff vs central differences, relative to the largest entry (measured 5e-11; step 1e-6).
AD_FD_RTOL = 1e-7


def test_continuous_closed_loop_derivatives_match_finite_differences():
    """The AutoDiffXd Jacobian of ẋ of the whole loop (plant, bushings, sensor, planner, both arm
    controllers with their force loops) equals central differences of the float diagram, every
    column, at a perturbed off-equilibrium state."""
    diagram, world, _ = _closed_loop()
    ctx = diagram.CreateDefaultContext()
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    x0 = x0 + 1e-3 * np.random.default_rng(1).standard_normal(x0.size)
    ad = diagram.ToAutoDiffXd()
    actx = ad.CreateDefaultContext()
    actx.SetContinuousState(InitializeAutoDiff(x0).ravel())
    xd_ad = ad.EvalTimeDerivatives(actx).CopyToVector()
    A = np.vstack([e.derivatives() for e in xd_ad])
    assert A.shape == (x0.size, x0.size)

    def xdot(x):
        ctx.SetContinuousState(x)
        return diagram.EvalTimeDerivatives(ctx).CopyToVector()

    np.testing.assert_allclose([e.value() for e in xd_ad], xdot(x0), rtol=1e-10, atol=1e-10)
    eps = 1e-6
    fd = np.column_stack(
        [(xdot(x0 + eps * e) - xdot(x0 - eps * e)) / (2 * eps) for e in np.eye(x0.size)]
    )
    assert np.abs(fd).max() > 1e3  # stiff bushings and impedance gains: a non-trivial Jacobian
    np.testing.assert_allclose(A, fd, rtol=AD_FD_RTOL, atol=AD_FD_RTOL * np.abs(fd).max())
