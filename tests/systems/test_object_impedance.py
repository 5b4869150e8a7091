"""Abdallah's controller systems: FixValue outputs vs the math layer, wiring, AutoDiff, and the
closed loop against the paper's claims (Sec. VII-B)."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd, InitializeAutoDiff
from pydrake.common.value import AbstractValue
from pydrake.math import RollPitchYaw
from pydrake.systems.framework import DiagramBuilder

from drake_coop.math.control import (
    JointImpedanceGains,
    contact_joint_torques,
    joint_impedance_acceleration,
)
from drake_coop.math.grasp import interaction_forces
from drake_coop.plant import add_abdallah_world, add_arm_state_selector, make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.internal_force_pi import InternalForcePI
from drake_coop.systems.joint_impedance import JointImpedance
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)
from drake_coop.systems.object_impedance_inverse_dynamics import ObjectImpedanceInverseDynamics
from drake_coop.systems.object_pose_vector import vector_to_pose
from drake_coop.systems.object_state_estimator import ObjectStateEstimator

ATOL = 1e-10
N = 14


@pytest.fixture(scope="module")
def world():
    return add_abdallah_world(DiagramBuilder())


@pytest.fixture(scope="module")
def model():
    return ArmModel.from_arms_plant(make_arms_model_plant("abdallah"))


@pytest.fixture(scope="module")
def law(world):
    # with the relative-velocity damping (an extension) on: the systems must carry it too
    return ObjectImpedanceConfig.abdallah_sec_vii_b(
        internal_force_ki=0.5, internal_shear_damping=20.0, internal_torque_damping=10.0
    ).law(world)


def _state(model, seed=0, q=None):
    rng = np.random.default_rng(seed)
    q = np.deg2rad([0, 0, 0, 90, 0, 0, 0] * 2) + 0.05 * rng.standard_normal(N) if q is None else q
    return model.evaluate(q, 0.2 * rng.standard_normal(N))


def _fix(system, context, name, value):
    port = system.GetInputPort(name)
    if name == "arm_kinematics":
        port.FixValue(context, AbstractValue.Make(value))
    else:
        port.FixValue(context, np.asarray(value, dtype=float))


def test_estimator_recovers_the_true_pose_and_a_known_wrench(world, model, law):
    """At the initial grasp the pose estimate is the plant's object pose; forces that hold the
    weight and add a known wrench give F = that wrench (Eq. 18)."""
    dut = ObjectStateEstimator(law)
    ctx = dut.CreateDefaultContext()
    plant_ctx = world.plant.CreateDefaultContext()
    q0 = world.plant.GetPositions(plant_ctx)[world.arm_position_indices]
    s = model.evaluate(q0, np.zeros(N))
    X_WO = world.plant.EvalBodyPoseInWorld(plant_ctx, world.object_body)
    # Static balance Gᵀf + m ĝ + F_ext = 0 with an external force F_ext at O: each hand carries
    # half the weight and half of −F_ext (forces along the bar's axis through O, no moments).
    F_ext = np.array([3.0, -1.0, 2.0, 0.0, 0.0, 0.0])
    weight = 2.0 * 9.81 * np.array([0.0, 0.0, 1.0])
    f_each = np.r_[weight / 2 - F_ext[:3] / 2, 0.0, 0.0, 0.0]
    _fix(dut, ctx, "arm_kinematics", s)
    _fix(dut, ctx, "grasp_forces", np.r_[f_each, f_each])
    p, R = vector_to_pose(dut.get_output_port_estimated_object_pose().Eval(ctx))
    np.testing.assert_allclose(p, X_WO.translation(), atol=1e-12)
    np.testing.assert_allclose(R, X_WO.rotation().matrix(), atol=1e-12)
    np.testing.assert_allclose(
        dut.get_output_port_estimated_external_wrench().Eval(ctx), F_ext, atol=1e-9
    )
    np.testing.assert_allclose(
        dut.get_output_port_estimated_object_velocity().Eval(ctx), 0.0, atol=1e-12
    )


def test_estimator_pi_joint_impedance_and_id_equal_the_law(model, law):
    s = _state(model, 1)
    rng = np.random.default_rng(5)
    f = rng.standard_normal(12)
    est = ObjectStateEstimator(law)
    ectx = est.CreateDefaultContext()
    _fix(est, ectx, "arm_kinematics", s)
    _fix(est, ectx, "grasp_forces", f)
    p_O, R_O, ydot, F = law.estimate(s.p, s.R, s.J, s.v, f)
    np.testing.assert_allclose(
        est.get_output_port_estimated_object_velocity().Eval(ectx), ydot, atol=ATOL
    )
    np.testing.assert_allclose(
        est.get_output_port_estimated_external_wrench().Eval(ectx), F, atol=ATOL
    )

    pi = InternalForcePI(law, 0.0)
    pctx = pi.CreateDefaultContext()
    _fix(pi, pctx, "arm_kinematics", s)
    _fix(pi, pctx, "grasp_forces", f)
    _fix(pi, pctx, "desired_interaction_forces", [20.0])
    pctx.SetContinuousState([0.7])
    a_rel, fij, rate = law.interaction(s.p, f, [20.0], [0.7], s.J @ s.v)
    np.testing.assert_allclose(
        pi.get_output_port_interaction_forces().Eval(pctx),
        interaction_forces(f, s.p, "hand", [(0, 1)]),
        atol=ATOL,
    )
    np.testing.assert_allclose(
        pi.get_output_port_relative_accelerations().Eval(pctx), a_rel.ravel(), atol=ATOL
    )
    np.testing.assert_allclose(pi.EvalTimeDerivatives(pctx).CopyToVector(), rate, atol=ATOL)

    ji = JointImpedance(law)
    jctx = ji.CreateDefaultContext()
    q_ref = s.q + 0.1
    _fix(ji, jctx, "arm_kinematics", s)
    _fix(ji, jctx, "grasp_forces", f)
    _fix(ji, jctx, "joint_reference", q_ref)
    qdd_ns = ji.get_output_port_null_space_acceleration().Eval(jctx)
    expected = joint_impedance_acceleration(
        contact_joint_torques(s.J, f), s.v, s.q - q_ref, JointImpedanceGains.table_ii(N), s.M
    )
    np.testing.assert_allclose(qdd_ns, expected, atol=ATOL)

    idc = ObjectImpedanceInverseDynamics(law)
    ictx = idc.CreateDefaultContext()
    x_des = np.r_[p_O + 0.01, 1.5, 0.1, -0.1]
    for name, val in (
        ("arm_kinematics", s),
        ("grasp_forces", f),
        ("estimated_object_pose", np.r_[p_O, R_O.ravel()]),
        ("estimated_object_velocity", ydot),
        ("estimated_external_wrench", F),
        ("desired_object_pose", x_des),
        ("desired_wrench", np.zeros(6)),
        ("null_space_acceleration", qdd_ns),
        ("relative_accelerations", a_rel.ravel()),
    ):
        _fix(idc, ictx, name, val)
    tau = law.torque(
        s.M,
        s.c,
        s.J,
        s.Jdot_qdot,
        s.v,
        f,
        s.p,
        p_O,
        R_O,
        ydot,
        F,
        x_des,
        np.zeros(6),
        qdd_ns,
        a_rel,
    )
    np.testing.assert_allclose(idc.get_output_port_actuation().Eval(ictx), tau, atol=1e-9)


def _closed_loop(config, object_joint="rpy"):
    builder = DiagramBuilder()
    world = add_abdallah_world(builder, object_joint=object_joint)
    sensor = add_grasp_force_sensor(builder, world)
    selector = add_arm_state_selector(builder, world)
    ctrl = add_object_impedance_controller(
        builder,
        world,
        arm_state_port=selector.get_output_port(),
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
    )
    from pydrake.systems.primitives import ConstantVectorSource

    ctx = world.plant.CreateDefaultContext()
    X = world.plant.EvalBodyPoseInWorld(ctx, world.object_body)
    q0 = world.plant.GetPositions(ctx)[world.arm_position_indices]
    names = [j.name() for j in world.arm_joints]
    for port, value in (
        (ctrl.desired_object_pose, np.r_[X.translation(), RollPitchYaw(X.rotation()).vector()]),
        (ctrl.desired_wrench, np.zeros(6)),
        (ctrl.joint_reference, config.joint_reference(names, q0)),
        (ctrl.desired_interaction_forces, [20.0]),
    ):
        builder.Connect(builder.AddSystem(ConstantVectorSource(value)).get_output_port(), port)
    return builder.Build(), world, ctrl


def test_controller_reads_only_arm_state_and_grasp_forces():
    """The controller never reads the object's true state: trace every controller input port."""
    diagram, world, ctrl = _closed_loop(ObjectImpedanceConfig.abdallah_sec_vii_b())
    systems = {
        s.get_name()
        for s in (
            ctrl.kinematics,
            ctrl.estimator,
            ctrl.internal_force,
            ctrl.joint_impedance,
            ctrl.inverse_dynamics,
        )
    }
    allowed = systems | {"arm_state_selector", "grasp_force_sensor"}
    for dst, src in diagram.connection_map().items():
        dst_name = dst[0].get_name()
        if dst_name in systems:
            src_name = src[0].get_name()
            assert src_name in allowed or src_name.startswith(
                "drake/systems/ConstantVectorSource"
            ), f"{dst_name}.{dst[0].get_input_port(dst[1]).get_name()} reads from {src_name}"
    # the only plant-connected inputs are the arm state (through the selector) and the sensor
    sel_inputs = [
        src[0].get_name()
        for dst, src in diagram.connection_map().items()
        if dst[0].get_name() == "arm_state_selector"
    ]
    assert sel_inputs == [world.plant.get_name()]


def test_closed_loop_converts_to_autodiff_and_derivatives_match_finite_differences():
    diagram, world, _ = _closed_loop(
        ObjectImpedanceConfig.abdallah_sec_vii_b(
            internal_force_ki=0.5, internal_shear_damping=20.0, internal_torque_damping=10.0
        )
    )
    ad = diagram.ToAutoDiffXd()
    ctx = diagram.CreateDefaultContext()
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    x0 = x0 + 1e-3 * np.random.default_rng(0).standard_normal(x0.size)
    actx = ad.CreateDefaultContext()
    actx.SetContinuousState(InitializeAutoDiff(x0).ravel())
    xd_ad = ad.EvalTimeDerivatives(actx).CopyToVector()
    ctx.SetContinuousState(x0)
    xd = diagram.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose([e.value() for e in xd_ad], xd, rtol=1e-10, atol=1e-10)
    A = np.vstack([e.derivatives() for e in xd_ad])
    eps = 1e-6
    for k in (0, 8, 20, x0.size - 1):  # q1, q9, an object coordinate, the PI integral
        e = np.zeros(x0.size)
        e[k] = eps
        ctx.SetContinuousState(x0 + e)
        xp = diagram.EvalTimeDerivatives(ctx).CopyToVector()
        ctx.SetContinuousState(x0 - e)
        xm = diagram.EvalTimeDerivatives(ctx).CopyToVector()
        fd = (xp - xm) / (2 * eps)
        np.testing.assert_allclose(A[:, k], fd, rtol=1e-4, atol=1e-4 * max(1.0, np.abs(fd).max()))
    assert isinstance(xd_ad[0], AutoDiffXd)


def test_the_old_object_impedance_import_paths_still_work_and_warn():
    import drake_coop.systems.object_impedance as old
    from drake_coop.systems.joint_impedance import JointImpedance
    from drake_coop.systems.object_impedance import (  # the composition API: no warning
        ObjectImpedanceConfig,
        add_object_impedance_controller,
    )

    assert ObjectImpedanceConfig and add_object_impedance_controller
    with pytest.warns(DeprecationWarning, match="moved to drake_coop.systems.joint_impedance"):
        assert old.JointImpedance is JointImpedance
    with pytest.raises(AttributeError):
        old.NoSuchThing  # noqa: B018
