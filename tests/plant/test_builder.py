"""Plant builders: handles, grasp models, force sensors; the held-object check of the issue."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.math import RigidTransform
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_coop.errors import ConfigError, UnknownNameError
from drake_coop.plant import (
    GraspConfig,
    add_abdallah_world,
    add_arm_state_selector,
    add_planar_cell,
    make_arms_model_plant,
)
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.joint_pd import JointPdController

G = 9.81
OBJECT_MASS = 2.0  # [kg] Table I
HOLD_DRIFT_TOL = 5e-3  # [m] the issue: drift < 5 mm over 2 s
WEIGHT_RTOL = 0.01  # the issue: grasp forces sum to the weight ±1 %


def _hold_diagram(grasp=None, object_joint="quaternion"):
    builder = DiagramBuilder()
    h = add_abdallah_world(builder, grasp=grasp, object_joint=object_joint)
    sensor = add_grasp_force_sensor(builder, h)
    selector = add_arm_state_selector(builder, h)
    ctrl = builder.AddSystem(
        JointPdController(ArmModel.from_arms_plant(make_arms_model_plant("abdallah")), 400.0, 40.0)
    )
    q0 = h.plant.GetPositions(h.plant.CreateDefaultContext())[h.arm_position_indices]
    src = builder.AddSystem(ConstantVectorSource(q0))
    builder.Connect(selector.get_output_port(), ctrl.get_input_port_arm_state())
    builder.Connect(sensor.get_output_port_grasp_forces(), ctrl.get_input_port_grasp_forces())
    builder.Connect(src.get_output_port(), ctrl.get_input_port_desired_positions())
    builder.Connect(ctrl.get_output_port_actuation(), h.plant.get_actuation_input_port())
    return builder.Build(), h, sensor


@pytest.mark.parametrize("object_joint", ["quaternion", "rpy"])
def test_bushing_grasp_holds_the_object_and_forces_sum_to_weight(object_joint):
    diagram, h, sensor = _hold_diagram(object_joint=object_joint)
    sim = Simulator(diagram)
    ResetIntegratorFromFlags(sim, "radau3", 0.05)
    ctx = sim.get_mutable_context()
    pc = h.plant.GetMyContextFromRoot(ctx)
    p0 = h.plant.EvalBodyPoseInWorld(pc, h.object_body).translation()
    sim.AdvanceTo(2.0)
    p1 = h.plant.EvalBodyPoseInWorld(pc, h.object_body).translation()
    assert np.linalg.norm(p1 - p0) < HOLD_DRIFT_TOL
    f = sensor.get_output_port_grasp_forces().Eval(sensor.GetMyContextFromRoot(ctx)).reshape(2, 6)
    total = f[:, :3].sum(axis=0)
    assert total[2] == pytest.approx(OBJECT_MASS * G, rel=WEIGHT_RTOL)
    np.testing.assert_allclose(total[:2], 0.0, atol=WEIGHT_RTOL * OBJECT_MASS * G)
    # the static sag of two bushings in parallel is m g / (2 k)
    k = h.grasp.translational_stiffness
    assert p0[2] - p1[2] == pytest.approx(OBJECT_MASS * G / (2 * k), rel=0.05)


def test_sensor_reports_world_frame_force_of_a_stretched_bushing(bushing_world):
    """Independent check: stretch the right bushing by a known offset, compare f = −k·δ (on the
    object)."""
    h, pc = bushing_world.handles, bushing_world.plant_context
    X = h.plant.EvalBodyPoseInWorld(pc, h.object_body)
    delta = np.array([0.001, -0.002, 0.003])
    h.plant.SetFreeBodyPose(
        pc, h.object_body, RigidTransform(X.rotation(), X.translation() + delta)
    )
    f = bushing_world.forces().reshape(2, 6)
    k = h.grasp.translational_stiffness
    for i in range(2):
        # the object moved by δ away from both hands: each hand pulls it back
        np.testing.assert_allclose(f[i, :3], -k * delta, rtol=1e-6, atol=1e-9)


def test_sensor_converts_to_autodiff():
    diagram, h, sensor = _hold_diagram(object_joint="rpy")
    ad = diagram.ToAutoDiffXd()
    ctx = ad.CreateDefaultContext()
    assert ad.GetSubsystemByName("grasp_force_sensor") is not None
    out = (
        ad.GetSubsystemByName("grasp_force_sensor")
        .get_output_port(0)
        .Eval(ad.GetSubsystemByName("grasp_force_sensor").GetMyContextFromRoot(ctx))
    )
    assert isinstance(out[0], AutoDiffXd)


def test_rigid_grasp_on_discrete_sap_plant_reads_the_weight():
    builder = DiagramBuilder()
    h = add_abdallah_world(builder, grasp=GraspConfig(model="rigid", time_step=1e-3))
    assert h.plant.time_step() == 1e-3 and h.plant.num_constraints() == 2
    sensor = add_grasp_force_sensor(builder, h)
    src = builder.AddSystem(ConstantVectorSource(np.zeros(14)))
    builder.Connect(src.get_output_port(), h.plant.get_actuation_input_port())
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = h.plant.GetMyContextFromRoot(ctx)
    # Lock the arm joints so that only the two weld constraints carry the object.
    for j in h.arm_joints:
        j.Lock(pc)
    sim.AdvanceTo(0.2)
    f = sensor.get_output_port_grasp_forces().Eval(sensor.GetMyContextFromRoot(ctx)).reshape(2, 6)
    assert f[:, 2].sum() == pytest.approx(OBJECT_MASS * G, rel=WEIGHT_RTOL)


def test_planar_cell_contacts_touch_and_bad_names_are_rejected():
    builder = DiagramBuilder()
    h = add_planar_cell(builder, object="box", object_pose=(0.02, -0.01, 0.1))
    ctx = h.plant.CreateDefaultContext()
    for c in h.contacts:
        np.testing.assert_allclose(
            c.robot_frame.CalcPoseInWorld(ctx).translation(),
            c.object_frame.CalcPoseInWorld(ctx).translation(),
            atol=1e-12,
        )
    assert h.force_dim == 6 and h.num_arm_dofs == 4
    with pytest.raises(UnknownNameError, match="object.*box.*cylinder.*'sphere'"):
        add_planar_cell(DiagramBuilder(), object="sphere")
    with pytest.raises(UnknownNameError, match="grasp.model"):
        GraspConfig(model="glue")
    with pytest.raises(ConfigError, match="translational_stiffness"):
        GraspConfig(translational_stiffness=-1.0)
