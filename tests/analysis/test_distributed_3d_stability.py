"""Szewczyk's stability conditions in 3-D against the linearization of the humanoid closed loop.

Eqs. (24)–(25) are sufficient (they make the force loop's forward block strictly positive real,
stable on any passive environment): on a small map over the damping b and force gain k_F of the
right hand's squeeze loop, every point that satisfies them must be stable in the linearization
of the whole 3-D loop (two 7-DOF arms, bushing grasps, bar, planner filters), the unstable
points must violate them, and some violating points are stable (the bar held by the other hand
is not the worst passive environment). Eq. (21) for hand grasps is checked against a
finite-difference Hessian of the potential Q of Eq. (16).
"""

import copy

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from scipy.spatial.transform import Rotation

from drake_coop.analysis.linearize import analysis_scenario, find_equilibrium, transfer_state
from drake_coop.analysis.maps import point_stability
from drake_coop.math.stability import force_loop_conditions, hand_stiffness_condition
from drake_coop.runner import build
from drake_coop.scenario import load_scenario

DAMPINGS = (10.0, 50.0, 400.0)  # b of the right hand's x (squeeze) component [N·s/m]
FORCE_GAINS = (1e-3, 0.03, 0.1)  # k_F [m/(s·N)]
#: Central second differences of Q with step H: error O(H²) relative to the Hessian entries.
H = 1e-4
HESSIAN_RTOL = 1e-5


@pytest.fixture(scope="module")
def scenario_and_seed():
    s = load_scenario("szewczyk_humanoid_transport")
    built = build(analysis_scenario(s), loggers=False)
    # the preloaded start is an equilibrium (references constant during the first pause)
    ctx, residual = find_equilibrium(built.diagram, None, settle_time=0.0)
    assert residual < 1e-8
    return s, (ctx.get_continuous_state_vector().CopyToVector(), ctx.get_time())


@pytest.mark.slow
def test_eq25_is_sufficient_on_a_gain_map_of_the_3d_loop(scenario_and_seed):
    s, seed = scenario_and_seed
    stable, holds = [], []
    for b in DAMPINGS:
        for k_f in FORCE_GAINS:
            sc = copy.deepcopy(s)
            g = sc.controller.config.hands["right"].x
            g.damping, g.force_gain = b, k_f
            r = point_stability(sc, seed)
            assert np.isfinite(r["max_real_part"])
            stable.append(r["stable"])
            holds.append(force_loop_conditions(g.mass, g.damping, g.stiffness, g.force_gain).ok)
    stable, holds = np.array(stable), np.array(holds)
    assert np.all(stable[holds])  # sufficient
    assert np.any(~stable) and np.all(~holds[~stable])  # the unstable points violate Eq. (25)
    assert np.any(stable & ~holds)  # and it is conservative


def _potential(q, r, R, sel, k, F):
    """Q of Eq. (16) for hand contacts fixed on the object, springs on the selected hand-frame
    components (frames held at the desired orientation), feedforward wrenches F."""
    dp, phi = q[:3], q[3:]
    Rq = Rotation.from_rotvec(phi).as_matrix()
    dX = []
    for i in range(len(r)):
        dX += list(R[i].T @ (dp + Rq @ r[i] - r[i])) + list(R[i].T @ phi)
    dX = np.array(dX)
    work = sum(F[i, :3] @ (dp + Rq @ r[i] - r[i]) + F[i, 3:] @ phi for i in range(len(r)))
    return 0.5 * np.sum(k * dX[sel] ** 2) - work


@pytest.mark.parametrize("seed", range(5))
def test_hand_stiffness_condition_is_the_hessian_of_the_potential(seed):
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.3, 0.3, (2, 3))
    R = Rotation.random(2, random_state=seed).as_matrix()
    sel = sorted(rng.choice(12, size=10, replace=False).tolist())
    k = rng.uniform(10.0, 1000.0, 10)
    F = rng.standard_normal((2, 6)) * 20.0
    res = hand_stiffness_condition(r, R, sel, k, wrenches=F)
    H_fd = np.zeros((6, 6))
    for a in range(6):
        for c in range(6):
            ea, ec = np.eye(6)[a] * H, np.eye(6)[c] * H
            H_fd[a, c] = (
                _potential(ea + ec, r, R, sel, k, F)
                - _potential(ea - ec, r, R, sel, k, F)
                - _potential(-ea + ec, r, R, sel, k, F)
                + _potential(-ea - ec, r, R, sel, k, F)
            ) / (4 * H * H)
    H_q = res.details["hessian_object"]
    np.testing.assert_allclose(H_q, H_fd, atol=HESSIAN_RTOL * np.abs(H_q).max())


def test_a_strong_squeeze_on_soft_hands_violates_eq21():
    r = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0]])
    R = np.array([np.eye(3), np.eye(3)])
    sel = list(range(12))
    soft = np.array([10.0] * 3 + [0.5] * 3 + [10.0] * 3 + [0.5] * 3)
    u = np.array([-1.0, 0.0, 0.0])  # hand 1 pushes toward hand 2
    for eta, ok in ((1.0, True), (20.0, False)):
        F = np.array([np.r_[eta * u, 0, 0, 0], np.r_[-eta * u, 0, 0, 0]])
        res = hand_stiffness_condition(r, R, sel, soft, wrenches=F)
        assert res.ok is ok
        # closed form about y and z: 2 k r² + 2 k_r − 2 η r
        lam = 2 * 10.0 * 0.04 + 2 * 0.5 - 2 * eta * 0.2
        eigs = np.linalg.eigvalsh(res.details["hessian_object"][3:, 3:])
        assert np.sum(np.isclose(eigs, lam, rtol=0.0, atol=1e-9)) == 2


def test_transfer_state_carries_the_bar_across_object_joint_types():
    """A sampled run's state (quaternion free body) into the analysis variant (RpyFloatingJoint):
    the bar's pose and spatial velocity and the arm joints carry over, the filters and force
    loops come from the discrete groups."""
    s = load_scenario("szewczyk_humanoid_transport")
    run_built = build(s, loggers=False)
    dst_built = build(analysis_scenario(s), loggers=False)
    src = run_built.diagram.CreateDefaultContext()
    plant = run_built.handles.plant
    pctx = plant.GetMyMutableContextFromRoot(src)
    rng = np.random.default_rng(2)
    body = run_built.handles.object_body
    X = RigidTransform(RollPitchYaw(rng.uniform(-1, 1, 3)), rng.uniform(-0.5, 0.5, 3))
    plant.SetFreeBodyPose(pctx, body, X)
    V = SpatialVelocity(rng.standard_normal(3), rng.standard_normal(3))
    plant.SetFreeBodySpatialVelocity(pctx, body, V)
    arms = run_built.handles.arm_position_indices
    q = plant.GetPositions(pctx)
    q[arms] = rng.uniform(-1, 1, arms.size)
    plant.SetPositions(pctx, q)
    planner = run_built.setup.controller.planner
    planner.GetMyMutableContextFromRoot(src).SetDiscreteState(0, rng.standard_normal(12) * 1e-3)
    dst = dst_built.diagram.CreateDefaultContext()
    transfer_state(run_built.diagram, src, dst_built.diagram, dst)
    dplant = dst_built.handles.plant
    dctx = dplant.GetMyContextFromRoot(dst)
    dbody = dst_built.handles.object_body
    X2 = dplant.EvalBodyPoseInWorld(dctx, dbody)
    V2 = dplant.EvalBodySpatialVelocityInWorld(dctx, dbody)
    np.testing.assert_allclose(X2.GetAsMatrix4(), X.GetAsMatrix4(), atol=1e-12)
    np.testing.assert_allclose(V2.get_coeffs(), V.get_coeffs(), atol=1e-12)
    np.testing.assert_allclose(
        dplant.GetPositions(dctx)[dst_built.handles.arm_position_indices], q[arms], atol=0
    )
    dplanner = dst_built.setup.controller.planner
    np.testing.assert_allclose(
        dplanner.GetMyContextFromRoot(dst).get_continuous_state_vector().CopyToVector(),
        planner.GetMyContextFromRoot(src).get_discrete_state(0).CopyToVector(),
        atol=0,
    )
