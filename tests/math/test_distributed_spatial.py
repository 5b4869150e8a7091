"""Tests of 3-D distributed impedance (Szewczyk Eqs. 4, 7, 8–14 on SE(3) with hand grasps).

The 6-D per-arm law is plugged into random redundant 7-DOF arm models: the arm's response to
the torque must close Eq. (8) exactly, force loop included, whatever the null-space torque. The
planner's accompanying trajectories are checked against finite differences of the rigid-body
pose, its wrenches against Newton–Euler, and the RPY rate conversion against R(t).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from drake_coop.errors import ConfigError, GeometryError, NonFiniteError
from drake_coop.math.control import rotation_log
from drake_coop.math.distributed import TargetImpedance
from drake_coop.math.distributed_planner import measured_internal_force
from drake_coop.math.distributed_spatial import (
    SpatialArmImpedanceLaw,
    SpatialReferencePlanner,
    accompanying_hand_trajectory,
    hand_grasp_map,
    split_reference,
    squeeze_basis,
)
from drake_coop.math.pose import rotation_exp, rpy_rates_to_angular, rpy_to_rotation

#: Identities of a few dozen flops on O(1) numbers (closed-loop residuals, grasp statics).
EXACT_RTOL = 1e-9
#: Rounding of a closed-loop residual, per unit of the largest term and of cond(Λ⁻¹).
ROUNDING = 1e-12
#: Central differences with step H on smooth O(1) trajectories: error O(H²) ~ 1e-8.
H = 1e-4
FD_ATOL = 1e-6

seeds = st.integers(min_value=0, max_value=2**32 - 1)


def _rot(rng):
    return Rotation.from_rotvec(rng.uniform(-1.0, 1.0, 3)).as_matrix()


def _impedance(rng):
    return TargetImpedance(
        rng.uniform(1.0, 20.0, 6), rng.uniform(10.0, 400.0, 6), rng.uniform(100.0, 5000.0, 6)
    )


def _arm(rng, n=7):
    A = rng.standard_normal((n, n))
    M = A @ A.T + n * np.eye(n)
    return M, rng.standard_normal(n), rng.standard_normal((6, n)), rng.standard_normal(6)


def _reference(rng):
    return np.concatenate(
        (
            rng.standard_normal(3),
            _rot(rng).reshape(9),
            rng.standard_normal(6),
            rng.standard_normal(6),
        )
    )


@settings(max_examples=40, deadline=None)
@given(seeds, st.booleans())
def test_per_arm_law_closes_eq8_exactly_on_random_7dof_arms(seed, force_loop):
    rng = np.random.default_rng(seed)
    M, c, J, Jdv = _arm(rng)
    imp = _impedance(rng)
    kf = np.where(rng.uniform(size=6) < 0.5, rng.uniform(1e-4, 1e-2, 6), 0.0) if force_loop else 0
    law = SpatialArmImpedanceLaw(
        impedance=imp,
        force_gains=np.zeros(6) + kf,
        null_damping=rng.uniform(0.0, 10.0),
        null_stiffness=rng.uniform(0.0, 50.0),
        posture=rng.standard_normal(7),
    )
    q, v = rng.standard_normal(7), rng.standard_normal(7)
    p, R = rng.standard_normal(3), _rot(rng)
    F, F_des, ref = rng.standard_normal(6) * 5, rng.standard_normal(6) * 5, _reference(rng)
    delta = np.where(law.force_gains > 0, rng.standard_normal(6) * 1e-2, 0.0)
    tau, delta_dot = law.step(M, c, J, Jdv, q, v, p, R, F, ref, F_des, delta)

    # the arm's response: M q̈ + c = τ − Jᵀ F (the arm feels −F)
    qdd = np.linalg.solve(M, tau - c - J.T @ F)
    V, Vdot = J @ v, J @ qdd + Jdv
    p_r, R_r, V_r, A_r = split_reference(ref)
    R6 = np.kron(np.eye(2), R_r)
    F_c = R6.T @ F
    # Fig. 8: δ̇ = k_F (F̃_c − F_c) on the force-controlled components only
    np.testing.assert_allclose(delta_dot, law.force_gains * (F_des - F_c), rtol=EXACT_RTOL)
    e = np.concatenate((R_r.T @ (p - p_r), rotation_log((R_r.T @ R).tolist(), False))) - delta
    ed = R6.T @ (V - V_r) - delta_dot
    terms = (imp.mass * (R6.T @ (Vdot - A_r)), imp.damping * ed, imp.stiffness * e)
    # rounding: the torque passes Λ = (J M⁻¹ Jᵀ)⁻¹, so the residual scales with its condition
    scale = max(np.abs(x).max() for x in terms) * np.linalg.cond(J @ np.linalg.solve(M, J.T))
    np.testing.assert_allclose(sum(terms), -F_c, rtol=0, atol=ROUNDING * scale)


@settings(max_examples=20, deadline=None)
@given(seeds)
def test_null_space_torque_leaves_the_hand_acceleration(seed):
    rng = np.random.default_rng(seed)
    M, c, J, Jdv = _arm(rng)
    imp = _impedance(rng)
    args = (rng.standard_normal(7), rng.standard_normal(7), rng.standard_normal(3), _rot(rng))
    rest = (rng.standard_normal(6), _reference(rng), rng.standard_normal(6), np.zeros(6))
    plain = SpatialArmImpedanceLaw(impedance=imp)
    posture = SpatialArmImpedanceLaw(
        impedance=imp, null_damping=5.0, null_stiffness=30.0, posture=rng.standard_normal(7)
    )
    t0, _ = plain.step(M, c, J, Jdv, *args, *rest)
    t1, _ = posture.step(M, c, J, Jdv, *args, *rest)
    F = rest[0]
    a0 = J @ np.linalg.solve(M, t0 - c - J.T @ F)
    a1 = J @ np.linalg.solve(M, t1 - c - J.T @ F)
    np.testing.assert_allclose(a1, a0, rtol=EXACT_RTOL, atol=EXACT_RTOL * np.abs(a0).max())
    assert np.abs(t1 - t0).max() > 1e-3  # the posture torque does act (on the self-motion)
    # and it is the projected joint damper/spring: Jᵀ-orthogonal in the M⁻¹ metric
    dq = np.linalg.solve(M, t1 - t0)
    np.testing.assert_allclose(J @ dq, 0.0, atol=1e-9 * np.abs(dq).max())


def test_law_rejects_bad_configuration_and_reports_non_finite():
    imp6 = TargetImpedance([1.0] * 6, [1.0] * 6, [1.0] * 6)
    with pytest.raises(ConfigError, match="6-component"):
        SpatialArmImpedanceLaw(impedance=TargetImpedance([1.0] * 2, [1.0] * 2, [1.0] * 2))
    with pytest.raises(ConfigError, match="force_gains"):
        SpatialArmImpedanceLaw(impedance=imp6, force_gains=[-1.0, 0, 0, 0, 0, 0])
    with pytest.raises(ConfigError, match="posture"):
        SpatialArmImpedanceLaw(impedance=imp6, null_stiffness=1.0)
    rng = np.random.default_rng(0)
    M, c, J, Jdv = _arm(rng)
    law = SpatialArmImpedanceLaw(impedance=imp6)
    F = np.full(6, np.nan)
    with pytest.raises(NonFiniteError, match="tau"):
        law.step(
            M,
            c,
            J,
            Jdv,
            np.zeros(7),
            np.zeros(7),
            np.zeros(3),
            np.eye(3),
            F,
            _reference(rng),
            np.zeros(6),
            np.zeros(6),
        )


@settings(max_examples=30, deadline=None)
@given(seeds)
def test_rpy_rates_give_the_angular_velocity_and_acceleration_of_R(seed):
    rng = np.random.default_rng(seed)
    c0, c1, c2 = rng.uniform(-1, 1, (3, 3))

    def rpy(t):
        return c0 + c1 * t + c2 * t * t

    t = 0.3
    w, alpha = rpy_rates_to_angular(rpy(t), c1 + 2 * c2 * t, 2 * c2)

    def omega_fd(t):
        Rd = (rpy_to_rotation(rpy(t + H)) - rpy_to_rotation(rpy(t - H))) / (2 * H)
        S = Rd @ rpy_to_rotation(rpy(t)).T
        return np.array([S[2, 1], S[0, 2], S[1, 0]])

    np.testing.assert_allclose(w, omega_fd(t), atol=FD_ATOL)
    np.testing.assert_allclose(alpha, (omega_fd(t + H) - omega_fd(t - H)) / (2 * H), atol=1e-5)


@settings(max_examples=30, deadline=None)
@given(seeds)
def test_rotation_exp_inverts_rotation_log(seed):
    rng = np.random.default_rng(seed)
    phi = rng.uniform(-1.5, 1.5, 3)
    R = rotation_exp(phi)
    np.testing.assert_allclose(R, Rotation.from_rotvec(phi).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(rotation_log(R.tolist(), False), phi, atol=1e-12)
    tiny = phi * 1e-8
    np.testing.assert_allclose(
        rotation_exp(tiny), Rotation.from_rotvec(tiny).as_matrix(), atol=1e-15
    )


@settings(max_examples=30, deadline=None)
@given(seeds)
def test_accompanying_trajectory_matches_rigid_body_finite_differences(seed):
    rng = np.random.default_rng(seed)
    r_O, R_OG = rng.uniform(-0.3, 0.3, 3), _rot(rng)
    c = rng.uniform(-1, 1, (4, 6))

    def pose(t):  # a smooth object motion: position and rotation vector cubic in t
        x = c[0] + c[1] * t + c[2] * t**2 + c[3] * t**3
        return x[:3], Rotation.from_rotvec(x[3:] * 0.5).as_matrix()

    def motion(t):
        p, R = pose(t)
        v = (pose(t + H)[0] - pose(t - H)[0]) / (2 * H)
        a = (pose(t + H)[0] - 2 * p + pose(t - H)[0]) / H**2
        S = (pose(t + H)[1] - pose(t - H)[1]) @ R.T / (2 * H)
        return p, R, v, np.array([S[2, 1], S[0, 2], S[1, 0]]), a

    t = 0.4
    p, R, v, w, a = motion(t)
    w_f, w_b = motion(t + H)[3], motion(t - H)[3]
    alpha = (w_f - w_b) / (2 * H)
    p_a, R_a, V_a, A_a = accompanying_hand_trajectory(p, R, v, w, a, alpha, r_O, R_OG)

    def hand(t):
        pt, Rt = pose(t)
        return pt + Rt @ r_O, Rt @ R_OG

    ph, Rh = hand(t)
    np.testing.assert_allclose(p_a, ph, atol=1e-12)
    np.testing.assert_allclose(R_a, Rh, atol=1e-12)
    v_fd = (hand(t + H)[0] - hand(t - H)[0]) / (2 * H)
    a_fd = (hand(t + H)[0] - 2 * ph + hand(t - H)[0]) / H**2
    Sd = (hand(t + H)[1] - hand(t - H)[1]) @ Rh.T / (2 * H)
    np.testing.assert_allclose(V_a[:3], v_fd, atol=FD_ATOL)
    np.testing.assert_allclose(V_a[3:], [Sd[2, 1], Sd[0, 2], Sd[1, 0]], atol=FD_ATOL)
    np.testing.assert_allclose(A_a[:3], a_fd, atol=1e-4)  # second difference: error O(H²)/H²·ε


def _planner(rng, k=(2e4, 500.0), mass=2.0):
    offsets = [(np.array([0.2, 0.0, 0.0]), np.eye(3)), (np.array([-0.2, 0.0, 0.0]), np.eye(3))]
    imps = [_impedance(rng), _impedance(rng)]
    inertia = np.diag([0.008, 0.02, 0.03])
    return SpatialReferencePlanner(
        grasp_offsets=offsets,
        object_mass=mass,
        object_inertia=inertia,
        impedances=imps,
        contact_stiffness=k,
    )


@settings(max_examples=25, deadline=None)
@given(seeds)
def test_planner_wrenches_satisfy_newton_euler_and_the_squeeze(seed):
    rng = np.random.default_rng(seed)
    pl = _planner(rng)
    x = rng.uniform(-0.5, 0.5, 18)
    eta, F_ext = rng.uniform(0, 30), rng.standard_normal(6)
    p, R, v, w, a, al = pl.object_motion(x)
    F, r = pl.desired_wrenches(R, w, a, al, eta, F_ext)
    # Newton–Euler about O°: Σ f + F_ext = m (a − g); Σ (r × f + t) + M_ext = I α + ω × I ω
    I_w = R @ pl.inertia @ R.T
    np.testing.assert_allclose(F[:, :3].sum(0) + F_ext[:3], pl.mass * (a - pl.gravity), atol=1e-9)
    mom = sum(np.cross(r[i], F[i, :3]) + F[i, 3:] for i in range(2)) + F_ext[3:]
    np.testing.assert_allclose(mom, I_w @ al + np.cross(w, I_w @ w), atol=1e-9)
    # η̃ adds a pure squeeze of η̃ per hand: the measured squeeze grows by exactly η̃
    F0, _ = pl.desired_wrenches(R, w, a, al, 0.0, F_ext)
    squeeze = measured_internal_force(F[:, :3], r) - measured_internal_force(F0[:, :3], r)
    assert squeeze == pytest.approx(eta, abs=1e-9)
    np.testing.assert_allclose(hand_grasp_map(r) @ squeeze_basis(r), 0.0, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_a_resting_bushing_grasp_is_an_equilibrium_of_planner_and_law(seed):
    """Eq. (14) at rest, independently of the planner's own formulas: put each hand where a
    linear bushing (k_t, k_r) carries the planner's F̃ (frame displaced by F̃/k_t, rotated by
    exp(S(t̃/k_r))), with an external wrench that loads the hands' moments too; then with the
    measured wrench F = F̃, zero velocities and the filters at rest, the law commands no
    acceleration. Exact for gains isotropic within the translational and within the rotational
    block (the scenarios'): the law's gain frame R̃ and the filters' frame R̃ₐ differ by the
    rotational offset o_R, which only isotropic blocks do not see (SpatialArmImpedanceLaw)."""
    rng = np.random.default_rng(seed)
    k_t, k_r = 2e4, 500.0
    offsets = [(np.array([0.2, 0.0, 0.0]), np.eye(3)), (np.array([-0.2, 0.0, 0.0]), np.eye(3))]
    imps = [
        TargetImpedance(
            np.repeat(rng.uniform(1.0, 20.0, 2), 3),
            np.repeat(rng.uniform(10.0, 400.0, 2), 3),
            np.repeat(rng.uniform(100.0, 5000.0, 2), 3),
        )
        for _ in range(2)
    ]
    pl = SpatialReferencePlanner(
        grasp_offsets=offsets,
        object_mass=2.0,
        object_inertia=np.diag([0.008, 0.02, 0.03]),
        impedances=imps,
        contact_stiffness=(k_t, k_r),
    )
    x = np.zeros(18)
    x[:6] = np.r_[rng.uniform(-0.2, 0.2, 3), rng.uniform(-0.5, 0.5, 3)]
    F_ext = np.r_[rng.standard_normal(3), 0.3 * rng.standard_normal(3)]
    x_plus = pl.static_filter_state(x, 15.0, F_ext)
    refs, F_c, rates = pl.plan(x, 15.0, F_ext, x_plus)
    np.testing.assert_allclose(rates, 0.0, atol=1e-12)  # the filters are at rest
    p_o, R_o = x[:3], rpy_to_rotation(x[3:6])
    F_world, _ = pl.desired_wrenches(R_o, np.zeros(3), np.zeros(3), np.zeros(3), 15.0, F_ext)
    assert np.abs(F_world[:, 3:]).max() > 0.05  # the moments are loaded
    for i in range(2):
        law = SpatialArmImpedanceLaw(impedance=pl.impedances[i])
        G = p_o + R_o @ pl.r_O[i], R_o @ pl.R_OG[i]  # the bar's grasp frame
        f, t = F_world[i, :3], F_world[i, 3:]
        p_hand = G[0] + f / k_t
        R_hand = rotation_exp(t / k_r) @ G[1]
        A, _ = law.hand_acceleration(
            p_hand, R_hand, np.zeros(6), F_world[i], refs[i], F_c[i], np.zeros(6)
        )
        np.testing.assert_allclose(A, 0.0, atol=1e-10)


def test_filter_step_is_the_exact_first_order_response():
    rng = np.random.default_rng(5)
    pl = _planner(rng)
    F = rng.standard_normal((2, 6))
    x = pl.filter_step(np.zeros(12), F, 0.01)
    K, B = pl._K, pl._B
    np.testing.assert_allclose(x, F.reshape(-1) / K * (1 - np.exp(-K * 0.01 / B)), rtol=1e-12)


def test_geometry_errors():
    with pytest.raises(GeometryError):
        squeeze_basis(np.zeros((2, 3)))
    with pytest.raises(GeometryError):
        measured_internal_force(np.zeros((2, 3)), np.zeros((2, 3)))
    rng = np.random.default_rng(0)
    with pytest.raises(ConfigError, match="two hands"):
        SpatialReferencePlanner(
            grasp_offsets=[(np.zeros(3), np.eye(3))],
            object_mass=1.0,
            object_inertia=np.eye(3),
            impedances=[_impedance(rng)],
        )
