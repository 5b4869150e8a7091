"""ArmModel / ArmKinematics against Drake's own dynamics and finite differences of kinematics."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd, InitializeAutoDiff

from drake_coop.plant import make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.kinematics import ArmKinematics

RTOL_FD = 1e-6


@pytest.fixture(scope="module")
def model():
    return ArmModel.from_arms_plant(make_arms_model_plant("abdallah"))


def _qv(seed):
    rng = np.random.default_rng(seed)
    return np.deg2rad([0, 0, 0, 90, 0, 0, 0] * 2) + 0.3 * rng.standard_normal(
        14
    ), rng.standard_normal(14)


def test_bias_matches_forward_dynamics_of_the_arms(model):
    """M q̈ + c = τ: q̈ from the model equals the continuous plant's own time derivatives."""
    q, v = _qv(1)
    s = model.evaluate(q, v)
    tau = np.random.default_rng(2).standard_normal(14)
    plant, ctx = model.plant, model.plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    plant.SetVelocities(ctx, v)
    from pydrake.multibody.tree import MultibodyForces

    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(ctx, forces)  # gravity
    vdot_expected = np.linalg.solve(s.M, tau - s.c)
    tau_id = plant.CalcInverseDynamics(ctx, vdot_expected, forces)
    np.testing.assert_allclose(tau_id, tau, atol=1e-9)


def test_jacobians_and_bias_accelerations_in_papers_order(model):
    """J q̇ is (v, ω) of each hand: compare with finite differences of the frame poses."""
    q, v = _qv(3)
    s = model.evaluate(q, v)
    eps = 1e-7
    sp = model.evaluate(q + eps * v, v)
    sm = model.evaluate(q - eps * v, v)
    for i in range(2):
        v_fd = (sp.p[i] - sm.p[i]) / (2 * eps)
        dR = (sp.R[i] - sm.R[i]) / (2 * eps)
        W = dR @ s.R[i].T
        w_fd = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(s.J[6 * i : 6 * i + 3] @ v, v_fd, rtol=RTOL_FD, atol=1e-6)
        np.testing.assert_allclose(s.J[6 * i + 3 : 6 * i + 6] @ v, w_fd, rtol=RTOL_FD, atol=1e-6)
    # J̇q̇: d/dt (J q̇) at constant q̇ along q̇
    Jdv_fd = (sp.J @ v - sm.J @ v) / (2 * eps)
    np.testing.assert_allclose(s.Jdot_qdot, Jdv_fd, rtol=1e-5, atol=1e-5)


def test_arm_kinematics_system_shares_one_evaluation_and_converts_to_autodiff(model):
    dut = ArmKinematics(model)
    ctx = dut.CreateDefaultContext()
    q, v = _qv(4)
    dut.get_input_port().FixValue(ctx, np.r_[q, v])
    s = dut.get_output_port().Eval(ctx)
    M = model.evaluate(q, v).M  # Drake's; the float system uses the compiled model (same numbers)
    np.testing.assert_allclose(s.M, M, rtol=0.0, atol=1e-10 * np.abs(M).max())
    assert s is dut.get_output_port().Eval(ctx)  # cached: computed once per context change
    ad = dut.ToAutoDiffXd()
    actx = ad.CreateDefaultContext()
    ad.get_input_port().FixValue(actx, InitializeAutoDiff(np.r_[q, v]).ravel())
    s_ad = ad.get_output_port().Eval(actx)
    assert isinstance(s_ad.M[0, 0], AutoDiffXd)
    np.testing.assert_allclose(np.vectorize(lambda x: x.value())(s_ad.J), s.J, atol=1e-12)


def test_the_old_kinematics_import_paths_still_work_and_warn():
    import drake_coop.systems.kinematics as old
    from drake_coop.systems.arm_model import ArmModel
    from drake_coop.systems.drake_tree import frame_tree

    with pytest.warns(DeprecationWarning, match="moved to drake_coop.systems.arm_model.ArmModel"):
        assert old.ArmModel is ArmModel
    with pytest.warns(DeprecationWarning, match="drake_tree.frame_tree"):
        assert old.frame_tree is frame_tree
    with pytest.raises(AttributeError):
        old.NoSuchThing  # noqa: B018
