"""3-D distributed impedance systems on the humanoid: decentralization traced through the
scenario's diagram, FixValue vs the math layer, the per-arm model against the two-arm model."""

import numpy as np
import pytest

from drake_coop.errors import ConfigError
from drake_coop.plant import make_arms_model_plant
from drake_coop.runner import build
from drake_coop.scenario import load_scenario
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.distributed_impedance_3d import (
    DistributedImpedance3dConfig,
    HandImpedanceController,
    SpatialReferencePlannerSystem,
    make_spatial_planner,
)

#: FixValue outputs against the same math on the same numbers (only the call order differs).
ATOL = 1e-10


@pytest.fixture(scope="module")
def built():
    """The scenario with the paper's structure, one system per arm and the planner (a run's
    default ticks them as one system, whose per-arm inputs
    tests/systems/test_distributed_impedance_3d_tick.py checks)."""
    scenario = load_scenario("szewczyk_humanoid_transport")
    scenario.controller.config.one_system = False
    return build(scenario, loggers=True)


def _upstream(diagram, system, port_name):
    """The (system, output port) feeding ``system``'s input port ``port_name``."""
    for dst, src in diagram.connection_map().items():
        if dst[0] is system and system.get_input_port(dst[1]).get_name() == port_name:
            return src[0], src[0].get_output_port(src[1])
    raise AssertionError(f"{system.get_name()}.{port_name} is not connected")


def _trace_to(diagram, system, port_name, stop):
    """Follows single-input systems upstream from an input port until ``stop(system)``."""
    chain = []
    src, out = _upstream(diagram, system, port_name)
    while not stop(src):
        chain.append(src.get_name())
        assert src.num_input_ports() == 1, f"{src.get_name()} mixes inputs"
        src, out = _upstream(diagram, src, src.get_input_port(0).get_name())
    return src, out, chain


def test_each_arm_controller_holds_and_reads_only_its_own_arm(built):
    """Szewczyk's point in 3-D: each arm controller has its own 7-joint arm's model and reads
    only its own arm's joints and its own hand's wrench (through the sensor's fault/safety
    stages, which are per-entry), plus its planner outputs."""
    diagram, world = built.diagram, built.handles
    ctrl = built.setup.controller
    plant = world.plant
    humanoid = world.robot_instances["dual_arm_humanoid"]
    nq = plant.num_positions(humanoid)
    for k, (arm, c) in enumerate(ctrl.controllers.items()):
        model = c.model
        assert model.n == 7 and model.frame_names == [f"dual_arm_humanoid::{arm}_grasp"]
        own = [f"q{i}" for i in (range(1, 8) if arm == "right" else range(8, 15))]
        # the arm state: the plant's humanoid state through this arm's selector only
        sel, out = _upstream(diagram, c, "arm_state")
        assert sel is ctrl.selectors[arm]
        src, src_out = _upstream(diagram, sel, sel.get_input_port(0).get_name())
        assert (
            src is plant and src_out.get_name() == plant.get_state_output_port(humanoid).get_name()
        )
        D = sel.D()
        names = [plant.get_joint(j).name() for j in plant.GetJointIndices(humanoid)]
        q_names = [n for n in names if n.startswith("q")]
        used = sorted({int(np.nonzero(row)[0][0]) for row in D})
        picked = {q_names[i if i < nq else i - nq] for i in used}
        assert picked == set(own) and D.shape == (14, 2 * nq)
        # the hand wrench: output k of the demultiplexer of the sensed grasp forces
        demux, demux_out = _upstream(diagram, c, "hand_wrench")
        assert demux.get_name() == "hand_wrench_demux" and demux_out.size() == 6
        assert demux_out.get_index() == k
        # reference and desired wrench: this arm's planner outputs
        p, ref = _upstream(diagram, c, "reference")
        assert p is ctrl.planner and ref.get_name() == f"{arm}.reference"
        p, fd = _upstream(diagram, c, "desired_contact_wrench")
        assert p is ctrl.planner and fd.get_name() == f"{arm}.desired_contact_wrench"


def test_planner_reads_no_robot_signal(built):
    """The only shared computation takes task inputs only (desired motion, squeeze, wrench)."""
    diagram = built.diagram
    planner = built.setup.controller.planner
    sources = {
        planner.get_input_port(dst[1]).get_name(): src[0].get_name()
        for dst, src in diagram.connection_map().items()
        if dst[0] is planner
    }
    assert sources == {
        "desired_object_state": "desired_object_trajectory",
        "desired_internal_force": "desired_internal_force",
        "desired_external_force": "desired_external_force",
    }


def test_per_arm_model_equals_the_two_arm_model():
    full = ArmModel.from_arms_plant(make_arms_model_plant("abdallah"))
    rng = np.random.default_rng(4)
    q, v = rng.uniform(-1.5, 1.5, 14), rng.uniform(-2.0, 2.0, 14)
    s = full.evaluate(q, v)
    for k, arm in enumerate(("right", "left")):
        m = ArmModel.from_arms_plant(make_arms_model_plant("abdallah", arm=arm))
        a = m.evaluate(q[7 * k : 7 * k + 7], v[7 * k : 7 * k + 7])
        sl = slice(7 * k, 7 * k + 7)
        np.testing.assert_allclose(a.M, s.M[sl, sl], atol=ATOL)
        np.testing.assert_allclose(a.c, s.c[sl], atol=ATOL)
        np.testing.assert_allclose(a.J, s.J[6 * k : 6 * k + 6, sl], atol=ATOL)
        np.testing.assert_allclose(a.Jdot_qdot, s.Jdot_qdot[6 * k : 6 * k + 6], atol=ATOL)
        np.testing.assert_allclose(a.p[0], s.p[k], atol=ATOL)
        np.testing.assert_allclose(a.R[0], s.R[k], atol=ATOL)


def test_controller_and_planner_outputs_equal_the_math_layer(built):
    world = built.handles
    cfg = DistributedImpedance3dConfig()
    planner = make_spatial_planner(world, cfg)
    rng = np.random.default_rng(7)
    # no effort limits: the law's torque itself (random states ask for more than the limits)
    model = ArmModel.from_arms_plant(
        make_arms_model_plant("abdallah", arm="left", effort_limits=False)
    )
    cfg.hand.y.force_gain = 1e-3
    law = cfg.hand.law(np.zeros(7))
    dut = HandImpedanceController(model, law, 0.0)
    ctx = dut.CreateDefaultContext()
    x = np.r_[rng.uniform(-1, 1, 7), rng.uniform(-1, 1, 7)]
    wrench = rng.standard_normal(6) * 5
    fdes = rng.standard_normal(6) * 5
    x_des = np.r_[0.01, 0.5, -0.4, np.pi / 2, 0.05, 0.1, rng.standard_normal(12) * 0.1]
    x_plus = rng.standard_normal(12) * 1e-3
    refs, F_c, rate = planner.plan(x_des, 10.0, np.zeros(6), x_plus)
    for port, value in (
        (dut.get_input_port_arm_state(), x),
        (dut.get_input_port_hand_wrench(), wrench),
        (dut.get_input_port_reference(), refs[1]),
        (dut.get_input_port_desired_contact_wrench(), fdes),
    ):
        port.FixValue(ctx, value)
    delta = np.zeros(6)
    delta[1] = 2e-3
    ctx.SetContinuousState(delta[1:2])
    s = dut.model.evaluate(x[:7], x[7:])
    tau, dd = law.step(
        s.M, s.c, s.J, s.Jdot_qdot, s.q, s.v, s.p[0], s.R[0], wrench, refs[1], fdes, delta
    )
    np.testing.assert_allclose(dut.get_output_port_actuation().Eval(ctx), tau, atol=ATOL)
    np.testing.assert_allclose(dut.EvalTimeDerivatives(ctx).CopyToVector(), dd[1:2], atol=ATOL)

    sysp = SpatialReferencePlannerSystem(planner, ("right", "left"), 0.0)
    pctx = sysp.CreateDefaultContext()
    sysp.get_input_port_desired_object_state().FixValue(pctx, x_des)
    sysp.get_input_port_desired_internal_force().FixValue(pctx, [10.0])
    sysp.get_input_port_desired_external_force().FixValue(pctx, np.zeros(6))
    pctx.SetContinuousState(x_plus)
    np.testing.assert_allclose(
        sysp.get_output_port_reference("left").Eval(pctx), refs[1], atol=ATOL
    )
    np.testing.assert_allclose(
        sysp.get_output_port_desired_contact_wrench("right").Eval(pctx), F_c[0], atol=ATOL
    )
    np.testing.assert_allclose(sysp.EvalTimeDerivatives(pctx).CopyToVector(), rate, atol=ATOL)


def test_the_controller_needs_a_one_hand_model():
    model = ArmModel.from_arms_plant(make_arms_model_plant("abdallah"))
    with pytest.raises(ConfigError, match="one hand frame"):
        HandImpedanceController(model, DistributedImpedance3dConfig().hand.law(np.zeros(14)))


def _sampled_controller(period, force_gain=1e-3, effort_limits=False):
    cfg = DistributedImpedance3dConfig()
    cfg.hand.y.force_gain = force_gain
    model = ArmModel.from_arms_plant(
        make_arms_model_plant("abdallah", arm="right", effort_limits=effort_limits)
    )
    law = cfg.hand.law(np.deg2rad([0, 0, 0, 90, 0, 0, 0]))
    dut = HandImpedanceController(model, law, period)
    ctx = dut.CreateDefaultContext()
    q = np.deg2rad([0, 0, 0, 90, 0, 0, 0])
    dut.get_input_port_arm_state().FixValue(ctx, np.r_[q, np.zeros(7)])
    dut.get_input_port_reference().FixValue(
        ctx, np.r_[0.2, 0.5, -0.4, np.eye(3).reshape(9), np.zeros(12)]
    )
    dut.get_input_port_desired_contact_wrench().FixValue(ctx, [0.0, 3.0, 0, 0, 0, 0])
    return dut, ctx, law


def test_sampled_update_steps_the_force_loop_and_holds_it_while_saturated():
    """The discrete update: δ⁺ = δ + h δ̇ on the force-controlled component (Fig. 8, forward
    Euler at the sample period), the saturation flags held; with a clipped joint δ holds."""
    h = 0.001
    dut, ctx, law = _sampled_controller(h)
    dut.get_input_port_hand_wrench().FixValue(ctx, [0.0, 1.0, 0, 0, 0, 0])
    ctx.SetDiscreteState(0, [2e-4])
    new = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
    # δ̇ = k_F (F̃_c − F_c) with the reference frame at R̃ = I: 1e-3 · (3 − 1)
    np.testing.assert_allclose(new.get_vector(0).CopyToVector(), [2e-4 + h * 1e-3 * 2.0])
    np.testing.assert_allclose(new.get_vector(1).CopyToVector(), np.zeros(7))
    # a huge measured wrench saturates the shoulder: δ holds, the flags are set
    dut, ctx, _ = _sampled_controller(h, effort_limits=True)
    dut.get_input_port_hand_wrench().FixValue(ctx, [0.0, 5e4, 0, 0, 0, 0])
    ctx.SetDiscreteState(0, [2e-4])
    new = dut.EvalUniquePeriodicDiscreteUpdate(ctx)
    assert new.get_vector(1).CopyToVector().any()
    np.testing.assert_allclose(new.get_vector(0).CopyToVector(), [2e-4])


def test_sampled_planner_takes_exact_filter_steps(built):
    world = built.handles
    planner = make_spatial_planner(world, DistributedImpedance3dConfig())
    h = 0.001
    sysp = SpatialReferencePlannerSystem(planner, ("right", "left"), h)
    ctx = sysp.CreateDefaultContext()
    x_des = np.r_[0.0, 0.5, -0.4, np.pi / 2, 0, 0.1, np.zeros(12)]
    sysp.get_input_port_desired_object_state().FixValue(ctx, x_des)
    sysp.get_input_port_desired_internal_force().FixValue(ctx, [10.0])
    sysp.get_input_port_desired_external_force().FixValue(ctx, np.zeros(6))
    x_plus = np.linspace(-1e-3, 1e-3, 12)
    ctx.SetDiscreteState(x_plus)
    _, F_c, _ = planner.plan(x_des, 10.0, np.zeros(6), x_plus)
    new = sysp.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).CopyToVector()
    K = np.concatenate([z.stiffness for z in planner.impedances])
    B = np.concatenate([z.damping for z in planner.impedances])
    expected = x_plus + (1 - np.exp(-K * h / B)) * (F_c.reshape(-1) / K - x_plus)
    np.testing.assert_allclose(new, expected, rtol=1e-12, atol=1e-15)


def test_sampled_systems_convert_to_autodiff():
    from pydrake.autodiffutils import AutoDiffXd

    dut, _, _ = _sampled_controller(0.001)
    ad = dut.ToAutoDiffXd()
    ctx = ad.CreateDefaultContext()
    q = np.deg2rad([0, 0, 0, 90, 0, 0, 0])
    ad.get_input_port_arm_state().FixValue(ctx, [AutoDiffXd(v) for v in np.r_[q, np.zeros(7)]])
    ad.get_input_port_hand_wrench().FixValue(ctx, [AutoDiffXd(v) for v in [0, 1.0, 0, 0, 0, 0]])
    ad.get_input_port_reference().FixValue(
        ctx, [AutoDiffXd(v) for v in np.r_[0.2, 0.5, -0.4, np.eye(3).reshape(9), np.zeros(12)]]
    )
    ad.get_input_port_desired_contact_wrench().FixValue(ctx, [AutoDiffXd(0.0)] * 6)
    tau = ad.get_output_port_actuation().Eval(ctx)
    assert len(tau) == 7 and all(np.isfinite(t.value()) for t in tau)
    ad.EvalUniquePeriodicDiscreteUpdate(ctx)  # the discrete δ and flags are read as copies


def test_a_posture_of_the_wrong_size_is_refused():
    model = ArmModel.from_arms_plant(make_arms_model_plant("abdallah", arm="right"))
    with pytest.raises(ConfigError, match=r"law.posture: expected the 7 joint angles .* got 3"):
        HandImpedanceController(model, DistributedImpedance3dConfig().hand.law(np.zeros(3)))
