"""Jain's OSCM on the live plant: Lemma 6 = Lemma 2, Lemma 3, Lemma 4, and an independent check with
Pinocchio's constrained dynamics on the same URDF (optional dependency ``pin``)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.systems.framework import DiagramBuilder

from drake_coop.analysis.osim import LivePlantOscm, osim_for_scenario
from drake_coop.math.fast import available as fast_available
from drake_coop.plant import add_abdallah_world, add_planar_cell
from drake_coop.resources import models_dir
from drake_coop.scenario import load_scenario

RTOL_LEMMA = 1e-10  # the issue: the live-plant OSCM agrees with the Lemma 2 route to 1e-10 relative
RTOL_PIN = 1e-10
RTOL_FAST = 1e-10  # the compiled route against the Drake route, relative to max |Γ|


@pytest.fixture(scope="module")
def abdallah():
    world = add_abdallah_world(DiagramBuilder())
    live = LivePlantOscm(world)
    q = world.plant.GetPositions(live.context).copy()
    q[world.arm_position_indices] += np.random.default_rng(0).uniform(
        -0.2, 0.2, 14
    )  # a generic pose
    return world, live, q, live.compute(q)


def test_live_plant_lemma6_equals_lemma2_and_lemma3_holds(abdallah):
    _, _, _, r = abdallah
    assert r.lemma6_vs_lemma2_rel_diff <= RTOL_LEMMA
    assert r.lemma3_holds and r.min_eig_gamma >= -1e-10 * np.abs(r.Gamma_e).max()
    # two hands on one rigid object: 6 internal (squeeze) directions, no OSIM (Lemma 4)
    assert r.gamma_rank == 6 and r.squeeze_basis.shape[1] == 6 and not r.osim_exists
    # squeeze forces produce no end-effector acceleration: Γ x = 0
    np.testing.assert_allclose(r.Gamma @ r.squeeze_basis, 0.0, atol=1e-10 * np.abs(r.Gamma).max())


@pytest.mark.skipif(not fast_available(), reason="compiled fast path disabled")
@settings(max_examples=30, deadline=None)
@given(
    dq=st.lists(st.floats(-1.0, 1.0), min_size=14, max_size=14),
    dp=st.lists(st.floats(-0.1, 0.1), min_size=3, max_size=3),
    quat=st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
        lambda x: np.linalg.norm(x) > 0.1
    ),
)
def test_compiled_closed_chain_oscm_equals_the_drake_route(abdallah, dq, dp, quat):
    # any arm pose and any object pose (the compliant grasp lets the object leave the hands)
    world, live, q0, _ = abdallah
    assert live.fast
    q = q0.copy()
    q[world.arm_position_indices] += dq
    j0 = world.object_joint.position_start()
    q[j0 : j0 + 4] = np.asarray(quat) / np.linalg.norm(quat)
    q[j0 + 4 : j0 + 7] += dp
    ref = live.closed_chain_drake(q)
    np.testing.assert_allclose(
        live.closed_chain(q), ref, rtol=0.0, atol=RTOL_FAST * np.abs(ref).max()
    )


def test_compiled_route_only_where_it_applies():
    # the planar cell's 2-row point contacts are not the kernel's rows: the Drake route stays
    cell = add_planar_cell(DiagramBuilder())
    assert not LivePlantOscm(cell).fast
    world = add_abdallah_world(DiagramBuilder())
    slow = LivePlantOscm(world, fast=False)
    assert not slow.fast
    q = world.plant.GetPositions(slow.context)
    np.testing.assert_allclose(slow.closed_chain(q), slow.closed_chain_drake(q), rtol=0, atol=0)


def test_osim_command_on_both_model_sets():
    for name, rows, squeeze in (("abdallah_position_only", 12, 6), ("szewczyk_transport", 4, 1)):
        r = osim_for_scenario(load_scenario(name))
        assert r.n_e == rows and r.squeeze_basis.shape[1] == squeeze
        assert r.lemma6_vs_lemma2_rel_diff <= RTOL_LEMMA


def test_closed_chain_oscm_matches_pinocchio_constrained_dynamics(abdallah):
    pin = pytest.importorskip("pinocchio")
    world, live, q, r = abdallah
    plant = world.plant
    model = pin.buildModelFromUrdf(
        str(models_dir() / "dual_arm_humanoid" / "dual_arm_humanoid.urdf")
    )
    obj = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "object")
    model.appendBodyToJoint(
        obj, pin.Inertia(2.0, np.zeros(3), 0.008 * np.eye(3)), pin.SE3.Identity()
    )
    model.gravity.linear[:] = 0.0
    data = model.createData()
    # the same configuration: arm joints by name, the object's pose from the Drake plant
    plant.SetPositions(live.context, q)
    qp = pin.neutral(model)
    for i in range(1, 15):
        jid = model.getJointId(f"q{i}")
        qp[model.joints[jid].idx_q] = plant.GetJointByName(f"q{i}").get_angle(live.context)
    X = plant.EvalBodyPoseInWorld(live.context, world.object_body)
    quat = X.rotation().ToQuaternion()
    iq = model.joints[obj].idx_q
    qp[iq : iq + 7] = np.r_[X.translation(), quat.x(), quat.y(), quat.z(), quat.w()]
    pin.forwardKinematics(model, data, qp)
    pin.updateFramePlacements(model, data)
    contacts, hands = [], []
    for c in world.contacts:
        fid = model.getFrameId(c.robot_frame.name())
        hands.append(fid)
        X_OC = c.object_frame.GetFixedPoseInBodyFrame()
        # the bushing grasps start unstretched: at q the hand frame and the object frame coincide
        # only at the
        # default pose, so constrain the object frame where it is (placement from the current poses)
        oMh = data.oMf[fid]
        oMo = data.oMi[obj]
        contacts.append(
            pin.RigidConstraintModel(
                pin.ContactType.CONTACT_6D,
                model,
                model.frames[fid].parentJoint,
                model.frames[fid].placement,
                obj,
                oMo.inverse() * oMh,
                pin.ReferenceFrame.LOCAL,
            )
        )
        assert np.allclose(X_OC.translation()[1:], 0.0)
    models_vec = pin.StdVec_RigidConstraintModel()
    datas_vec = pin.StdVec_RigidConstraintData()
    for cm in contacts:
        models_vec.append(cm)
        datas_vec.append(cm.createData())
    pin.initConstraintDynamics(model, data, models_vec, datas_vec)
    pin.computeJointJacobians(model, data, qp)
    J_e = np.vstack(
        [
            pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            for fid in hands
        ]
    )
    settings = pin.ProximalSettings(1e-14, 0.0, 50)
    Gamma = np.zeros((12, 12))
    for k in range(12):
        f = np.zeros(12)
        f[k] = 1.0
        ddq = pin.constraintDynamics(
            model, data, qp, np.zeros(model.nv), J_e.T @ f, models_vec, datas_vec, settings
        )
        Gamma[:, k] = J_e @ ddq
    np.testing.assert_allclose(Gamma, r.Gamma, rtol=0, atol=RTOL_PIN * np.abs(Gamma).max())
    assert r.closure_gap_m > 0.1  # the arms were moved away from the object's grasp frames


@pytest.mark.parametrize("name", ["fingers_position_only", "fingers_box_position_only"])
def test_finger_grasp_squeeze_space_is_the_internal_forces(name):
    """Jain's squeeze forces of the three-finger grasp are the internal forces null(Gᵀ) of the
    point-contact grasp matrix (Abdallah Sec. V), and the three pairwise squeezes lie in them."""
    from drake_coop.analysis.osim import osim_for_scenario, pairwise_squeeze_residual
    from drake_coop.math.grasp import grasp_matrix, internal_force_basis
    from drake_coop.plant.fingers_world import finger_grasp_points
    from drake_coop.scenario import load_scenario

    s = load_scenario(name)
    r = osim_for_scenario(s)
    assert r.squeeze_basis.shape == (9, 3) and not r.osim_exists
    points, _ = finger_grasp_points(s.world.object_name)
    B = internal_force_basis(grasp_matrix(points, "point"))
    cosines = np.linalg.svd(
        np.linalg.qr(r.squeeze_basis)[0].T @ np.linalg.qr(B)[0], compute_uv=False
    )
    np.testing.assert_allclose(cosines, 1.0, atol=1e-9)
    assert pairwise_squeeze_residual(s, r) < 1e-9
