"""Tests of the Szewczyk distributed-impedance math (Sec. 2) against independent computations.

Grasp maps are checked against rigid-body statics and kinematics written with np.cross, the
paper's Eqs. (38)-(41) are reproduced entry by entry, the reference filter against a matrix
exponential, and the per-arm impedance law by plugging it into a random arm model.
"""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.linalg import expm

from drake_coop.errors import (
    ConfigError,
    GeometryError,
    NonFiniteError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math.distributed import (
    TargetImpedance,
    contact_force_component,
    contact_forces,
    desired_contact_forces,
    grasp_map,
    grasp_map_null_space,
    impedance_operational_force,
    object_dynamics_terms,
    planar_object_dynamics_terms,
    planar_pair_internal_force_basis,
    reference_filter_derivative,
    reference_filter_static,
    reference_filter_step,
    right_inverse,
)
from drake_coop.math.operational_space import operational_space_terms

#: Exact identities evaluated in floating point (sums of a few products of O(1) numbers).
ATOL_EXACT = 1e-12
#: Identities that go through a solve (W♯, N, Λ), relative to the largest entry involved.
RTOL_SOLVE = 1e-9
#: Closed-loop impedance residual, relative to the force scale.
RTOL_LOOP = 1e-9

R_HALF = 0.075  # transport object half-length [m] (papers/README: 15 cm long)
seeds = st.integers(0, 2**32 - 1)


def rot2(t):
    return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])


def random_rotation(rng):
    Q, R = np.linalg.qr(rng.standard_normal((3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def spd(rng, n, cond=50.0):
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return (U * np.exp(rng.uniform(0.0, np.log(cond), n))) @ U.T


def transport_grasp(theta_frames=0.0, theta_object=None, r=R_HALF):
    """Fig. 11: contact 1 at (0, −r), contact 2 at (0, +r) of the object, local y toward the
    centre."""
    theta_object = theta_frames if theta_object is None else theta_object
    p = [rot2(theta_object) @ [0.0, -r], rot2(theta_object) @ [0.0, r]]
    R = [rot2(theta_frames), -rot2(theta_frames)]
    return grasp_map(p, contact_rotations=R, planar=True)


# ---------------------------------------------------------------------------------------------
# W (Eqs. 3-5): statics, kinematics, the +S(r) erratum


@given(seeds, st.integers(1, 5))
def test_grasp_map_is_rigid_body_statics_and_kinematics(seed, n):
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.3, 0.3, (n, 3))
    F = rng.standard_normal((n, 3))
    W = grasp_map(r)
    assert W.shape == (6, 3 * n)
    wrench = np.concatenate([F.sum(0), np.cross(r, F).sum(0)])  # Σ Fⁱ, Σ rⁱ × Fⁱ
    np.testing.assert_allclose(W @ F.ravel(), wrench, atol=ATOL_EXACT)
    v, w = rng.standard_normal(3), rng.standard_normal(3)
    np.testing.assert_allclose(
        W.T @ np.concatenate([v, w]), (v + np.cross(w, r)).ravel(), atol=ATOL_EXACT
    )  # Eq. (5): Ẋⁱ = v + Ω × rⁱ
    # contact frames: forces given in local coordinates
    R = np.stack([random_rotation(rng) for _ in range(n)])
    W_loc = grasp_map(r, contact_rotations=R)
    F_loc = np.einsum("nji,nj->ni", R, F)  # Rᵀ F
    np.testing.assert_allclose(W_loc @ F_loc.ravel(), wrench, atol=ATOL_EXACT)


def test_printed_minus_s_of_eq4_contradicts_eq5():
    # The transcription's −S(rⁱ) would make Wᵀ V° = v − Ω × rⁱ, not the rigid contact velocity.
    r = np.array([[0.1, -0.2, 0.05]])
    W = grasp_map(r)
    W_printed = W.copy()
    W_printed[3:] *= -1.0
    V = np.array([0.0, 0.0, 0.0, 0.3, -0.1, 0.7])
    true_velocity = np.cross(V[3:], r[0])
    np.testing.assert_allclose(W.T @ V, true_velocity, atol=ATOL_EXACT)
    assert np.max(np.abs(W_printed.T @ V - true_velocity)) > 0.1


@given(seeds, st.integers(1, 5))
def test_planar_grasp_map_matches_the_xy_slice_of_the_spatial_one(seed, n):
    rng = np.random.default_rng(seed)
    r = rng.uniform(-0.3, 0.3, (n, 2))
    W3 = grasp_map(np.column_stack([r, np.zeros(n)]))
    rows, cols = [0, 1, 5], [3 * i + k for i in range(n) for k in (0, 1)]
    np.testing.assert_allclose(grasp_map(r, planar=True), W3[np.ix_(rows, cols)], atol=0)


@pytest.mark.parametrize("theta", [0.0, 0.3, -1.1, 2.5])
def test_eq38_transport_grasp_matrix(theta):
    c, s, r = np.cos(theta), np.sin(theta), R_HALF
    eq38 = np.array([[c, -s, -c, s], [s, c, -s, -c], [r, 0.0, r, 0.0]])
    W = transport_grasp(theta)
    np.testing.assert_allclose(W, eq38, atol=ATOL_EXACT)
    # with the printed −S(rⁱ) the third row would be (−r, 0, −r, 0)
    np.testing.assert_allclose(planar_pair_internal_force_basis(W), [[0], [1], [0], [1]])
    np.testing.assert_allclose(W @ [0, 1, 0, 1], 0.0, atol=ATOL_EXACT)


@pytest.mark.parametrize("theta, delta", [(0.0, 0.2), (0.4, -0.3), (-1.0, 0.05)])
def test_eq39_to_41_perturbed_orientation(theta, delta):
    c, s, r = np.cos(theta), np.sin(theta), R_HALF
    cd, sd = np.cos(delta), np.sin(delta)
    eq39 = np.array([[c, -s, -c, s], [s, c, -s, -c], [r * cd, r * sd, r * cd, r * sd]])
    # Eq. (39) holds with the frames at θ and the object at θ + δθ (δθ = θ_object − θ_frames) ...
    W = transport_grasp(theta_frames=theta, theta_object=theta + delta)
    np.testing.assert_allclose(W, eq39, atol=ATOL_EXACT)
    np.testing.assert_allclose(
        W[:, [0, 2, 3]], [[c, -c, s], [s, -s, -c], [r * cd, r * cd, r * sd]], atol=ATOL_EXACT
    )  # Eq. (40), π = {x¹, x², y²}
    np.testing.assert_allclose(W[:, 1], [-s, c, r * sd], atol=ATOL_EXACT)  # Eq. (41)
    # ... while the printed definition δθ = θ̃ − θ (frames at θ̃, object at θ) flips the sines
    W_def = transport_grasp(theta_frames=theta, theta_object=theta - delta)
    np.testing.assert_allclose(W_def[2], [r * cd, -r * sd, r * cd, -r * sd], atol=ATOL_EXACT)
    # the squeeze now produces a moment: the sensitivity the paper discusses
    np.testing.assert_allclose(W @ [0, 1, 0, 1], [0, 0, 2 * r * sd], atol=ATOL_EXACT)
    with pytest.raises(GeometryError, match=r"N = \(0, 1, 0, 1\)ᵀ: expected internal forces"):
        planar_pair_internal_force_basis(W)
    assert abs(np.linalg.det(W[:, [0, 2, 3]])) > 0.0  # πW stays nonsingular for |δθ| < 90°


# ---------------------------------------------------------------------------------------------
# W♯, N, F = W♯F° + Nη (Eq. 7)


@st.composite
def grasps(draw):
    seed, n, planar = draw(seeds), draw(st.integers(2, 5)), draw(st.booleans())
    rng = np.random.default_rng(seed)
    d = 2 if planar else 3
    assume(planar or n >= 3)
    r = rng.uniform(-0.2, 0.2, (n, d))
    R = np.stack([rot2(rng.uniform(-3, 3)) if planar else random_rotation(rng) for _ in range(n)])
    W = grasp_map(r, contact_rotations=R, planar=planar)
    assume(np.linalg.cond(W) < 1e4)
    return W, d, n, rng


@given(grasps())
def test_right_inverse_and_internal_force_basis(grasp):
    W, d, n, rng = grasp
    k = W.shape[0]
    Ws = right_inverse(W)
    np.testing.assert_allclose(W @ Ws, np.eye(k), atol=RTOL_SOLVE)
    np.testing.assert_allclose(Ws, np.linalg.pinv(W), atol=RTOL_SOLVE * np.linalg.cond(W))
    N = grasp_map_null_space(W)
    assert N.shape == (d * n, d * n - k)  # 3n − 6 (n_φ of Sec. 3) or 2n − 3
    np.testing.assert_allclose(W @ N, 0.0, atol=RTOL_SOLVE)
    np.testing.assert_allclose(N.T @ N, np.eye(N.shape[1]), atol=RTOL_SOLVE)
    F_o, eta = rng.standard_normal(k), rng.standard_normal(N.shape[1])
    F = contact_forces(W, F_o, eta, N)
    np.testing.assert_allclose(W @ F, F_o, atol=RTOL_SOLVE)  # internal forces leave F° unchanged
    np.testing.assert_allclose(N.T @ F, eta, atol=RTOL_SOLVE)  # W♯F° ⟂ null(W)


def test_rank_deficient_grasps_name_w():
    two_contacts = grasp_map([[0.1, 0, 0], [-0.1, 0, 0]])  # rotation about the contact line is free
    with pytest.raises(RankDeficiencyError, match=r"W: expected full row rank 6 .* got rank 5"):
        grasp_map_null_space(two_contacts)
    with pytest.raises(RankDeficiencyError, match="W: expected full row rank 6, got rank 5"):
        right_inverse(two_contacts)
    collinear = grasp_map([[0.1, 0, 0], [0.0, 0, 0], [-0.2, 0, 0]])
    with pytest.raises(RankDeficiencyError, match="got rank 5"):
        grasp_map_null_space(collinear)
    with pytest.raises(RankDeficiencyError, match="W: expected at least as many columns"):
        right_inverse(grasp_map([[0.1, 0, 0]]))


def test_contact_force_inputs_are_checked():
    W = transport_grasp(0.2)
    N = planar_pair_internal_force_basis()
    with pytest.raises(GeometryError, match=r"N: expected internal forces \(W N = 0\)"):
        contact_forces(W, np.zeros(3), [1.0], np.array([[1.0], [0.0], [0.0], [0.0]]))
    with pytest.raises(ShapeError, match=r"eta: expected shape \(1,\), got \(2,\)"):
        contact_forces(W, np.zeros(3), [1.0, 2.0], N)
    with pytest.raises(ShapeError, match=r"F_o: expected shape \(3,\)"):
        contact_forces(W, np.zeros(6), [1.0], N)
    with pytest.raises(NonFiniteError, match="F_o"):
        contact_forces(W, [np.nan, 0, 0], [1.0], N)
    with pytest.raises(ShapeError, match=r"contact_points: expected shape \(n, 2\)"):
        grasp_map(np.zeros((2, 3)), planar=True)
    with pytest.raises(GeometryError, match=r"contact_rotations\[1\]: expected a rotation matrix"):
        grasp_map(
            np.zeros((2, 2)), contact_rotations=[np.eye(2), np.diag([1.0, -1.0])], planar=True
        )
    with pytest.raises(GeometryError, match=r"contact_rotations\[0\]"):
        grasp_map(np.zeros((1, 3)), contact_rotations=[2 * np.eye(3)])


def test_transport_squeeze_forces_with_the_papers_basis():
    W = transport_grasp(0.7)
    F = contact_forces(W, np.zeros(3), [12.0], planar_pair_internal_force_basis(W))
    np.testing.assert_allclose(F, [0, 12.0, 0, 12.0], atol=ATOL_EXACT)  # 12 N inward at each finger
    np.testing.assert_allclose(contact_force_component(F, 1, dim=2), [0.0, 12.0])


# ---------------------------------------------------------------------------------------------
# Λ°, C° (Eq. 2), F̃ (Eqs. 12-13)


def test_object_dynamics_gyroscopic_term_is_the_rate_of_angular_momentum():
    rng = np.random.default_rng(0)
    I_body = np.diag([0.002, 0.005, 0.008])
    R0, w = random_rotation(rng), np.array([0.4, -1.3, 2.0])

    def momentum(t):  # constant Ω: h(t) = R(t) I_body R(t)ᵀ Ω, R(t) = exp(S(Ω) t) R0
        S = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        R = expm(S * t) @ R0
        return R @ I_body @ R.T @ w

    h = 1e-5
    dh = (momentum(h) - momentum(-h)) / (2 * h)
    I_o = R0 @ I_body @ R0.T
    g = np.array([0.0, 0.0, -9.81])
    Lam, C = object_dynamics_terms(0.5, I_o, w, g)
    np.testing.assert_allclose(C[3:], dh, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(C[:3], [0.0, 0.0, 0.5 * 9.81], atol=ATOL_EXACT)  # −m° g
    np.testing.assert_allclose(
        Lam, np.block([[0.5 * np.eye(3), np.zeros((3, 3))], [np.zeros((3, 3)), I_o]])
    )
    Lp, Cp = planar_object_dynamics_terms(0.5, 1e-3, gravity=[0.0, -9.81])
    np.testing.assert_allclose(Lp, np.diag([0.5, 0.5, 1e-3]))
    np.testing.assert_allclose(Cp, [0.0, 0.5 * 9.81, 0.0])
    with pytest.raises(NotPositiveDefiniteError, match="inertia"):
        object_dynamics_terms(0.5, np.diag([1.0, -1.0, 1.0]), w, g)
    with pytest.raises(ConfigError, match="mass: expected > 0"):
        object_dynamics_terms(0.0, I_o, w, g)


@given(grasps(), st.booleans())
def test_desired_contact_forces_realize_the_object_dynamics(grasp, with_external):
    W, d, n, rng = grasp
    k = W.shape[0]
    N = grasp_map_null_space(W)
    if k == 6:
        Lam, C = object_dynamics_terms(
            0.5, spd(rng, 3, 4.0) * 1e-3, rng.standard_normal(3), [0, 0, -9.81]
        )
    else:
        Lam, C = planar_object_dynamics_terms(0.5, 1e-3, rng.standard_normal(2))
    Vdot, eta = rng.standard_normal(k), rng.standard_normal(N.shape[1])
    F_ext = rng.standard_normal(k) if with_external else None
    F = desired_contact_forces(W, Lam, Vdot, C, N, eta, F_ext)
    # Eq. (2): F_ext + W F̃ = Λ° V̇° + C°
    lhs = W @ F + (0.0 if F_ext is None else F_ext)
    np.testing.assert_allclose(lhs, Lam @ Vdot + C, atol=RTOL_SOLVE * max(1.0, np.max(np.abs(C))))
    F_i = contact_force_component(F, n - 1, dim=d)
    np.testing.assert_array_equal(F_i, F[-d:])


def test_contact_force_component_errors():
    with pytest.raises(ConfigError, match=r"i: expected a contact index in 0..1, got 2"):
        contact_force_component(np.zeros(6), 2)
    with pytest.raises(ShapeError, match="multiple of dim=3"):
        contact_force_component(np.zeros(5), 0)


# ---------------------------------------------------------------------------------------------
# reference filter (Eq. 14)


@given(seeds, st.integers(1, 4), st.floats(1e-4, 0.5))
def test_reference_filter_step_is_the_exact_zoh_solution(seed, d, dt):
    rng = np.random.default_rng(seed)
    B, K = rng.uniform(50, 2000, d), rng.uniform(100, 20000, d)
    x, F = rng.standard_normal(d) * 1e-3, rng.standard_normal(d) * 10
    # independent: exp of the augmented system d/dt [x; F] = [[−K/B, 1/B], [0, 0]] [x; F]
    ref = np.empty(d)
    for j in range(d):
        A = np.array([[-K[j] / B[j], 1.0 / B[j]], [0.0, 0.0]])
        ref[j] = (expm(A * dt) @ [x[j], F[j]])[0]
    np.testing.assert_allclose(reference_filter_step(x, F, B, K, dt), ref, rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(reference_filter_derivative(x, F, B, K), (F - K * x) / B, rtol=1e-14)
    # many steps converge to the static limit F/K of Eq. (14) at p = 0
    y, tau = x.copy(), np.max(B / K)
    for _ in range(100):  # 40 time constants
        y = reference_filter_step(y, F, B, K, 0.4 * tau)
    np.testing.assert_allclose(y, reference_filter_static(F, K), rtol=1e-9)
    np.testing.assert_allclose(reference_filter_static(F, K) * K, F, rtol=1e-14)


def test_reference_filter_small_step_and_errors():
    x, F, B, K = np.array([0.001]), np.array([12.0]), 1930.0, 6200.0
    dt = 1e-9
    step = reference_filter_step(x, F, B, K, dt)
    np.testing.assert_allclose((step - x) / dt, reference_filter_derivative(x, F, B, K), rtol=1e-6)
    with pytest.raises(ConfigError, match="K: expected positive entries"):
        reference_filter_step(x, F, B, [0.0], 0.005)
    with pytest.raises(ConfigError, match="dt: expected > 0"):
        reference_filter_step(x, F, B, K, 0.0)
    with pytest.raises(ShapeError, match=r"F_des: expected shape \(1,\)"):
        reference_filter_derivative(x, [1.0, 2.0], B, K)


# ---------------------------------------------------------------------------------------------
# per-arm impedance law (Eqs. 8-10) in closed loop


@st.composite
def arms(draw):
    seed = draw(seeds)
    m = draw(st.sampled_from([2, 3, 6]))
    N = draw(st.integers(m, m + 3))
    rng = np.random.default_rng(seed)
    J = rng.standard_normal((m, N))
    assume(np.linalg.cond(J) < 1e3)
    return rng, spd(rng, N), J, rng.standard_normal(N), rng.standard_normal(m)


def _closed_loop_residual(rng, M_arm, J, c, Jdqd, law):
    m = J.shape[0]
    imp = TargetImpedance(
        mass=rng.uniform(30, 60, m),
        damping=rng.uniform(85, 2000, m),
        stiffness=rng.uniform(5000, 19000, m),
    )
    X, Xd, Xr, Xdr, Xddr = (rng.standard_normal(m) * s for s in (0.01, 0.1, 0.01, 0.1, 1.0))
    F = rng.standard_normal(m) * 10  # force of the effector on the object
    Lam, mu = operational_space_terms(M_arm, J, Jdqd, c)
    F_cmd = law(Lam, mu, imp.mass, imp.damping, imp.stiffness, X, Xd, Xr, Xdr, Xddr, F)
    tau = J.T @ F_cmd
    qdd = np.linalg.solve(M_arm, tau + J.T @ (-F) - c)  # the arm feels −F
    Xdd = J @ qdd + Jdqd
    terms = [imp.mass * (Xdd - Xddr), imp.damping * (Xd - Xdr), imp.stiffness * (X - Xr), F]
    scale = max(np.max(np.abs(t)) for t in terms)  # residual relative to the largest term
    return np.max(np.abs(-F - sum(terms[:3]))) / scale


@given(arms())
def test_impedance_law_gives_the_target_impedance_in_closed_loop(arm):
    rng, M_arm, J, c, Jdqd = arm
    assert _closed_loop_residual(rng, M_arm, J, c, Jdqd, impedance_operational_force) < RTOL_LOOP


def test_transcribed_eq10_does_not_give_the_target_impedance():
    def eq10_as_printed(Lam, mu, M, B, K, X, Xd, Xr, Xdr, Xddr, F):
        LMi = Lam / M  # Λ M⁻¹ for diagonal M
        return LMi @ (B * (Xd - Xdr) + K * (X - Xr)) + mu + (np.eye(len(M)) - LMi) @ F

    rng = np.random.default_rng(3)
    M_arm, J = spd(rng, 3), rng.standard_normal((3, 3))
    res = _closed_loop_residual(
        rng, M_arm, J, rng.standard_normal(3), rng.standard_normal(3), eq10_as_printed
    )
    assert res > 1.0


def test_impedance_law_with_matrix_gains_and_errors():
    rng = np.random.default_rng(8)
    m = 3
    Lam, mu = spd(rng, m), rng.standard_normal(m)
    Md, Bd, Kd = spd(rng, m), spd(rng, m), spd(rng, m)
    args = [rng.standard_normal(m) for _ in range(6)]
    X, Xd, Xr, Xdr, Xddr, F = args
    F_cmd = impedance_operational_force(Lam, mu, Md, Bd, Kd, *args)
    ref = (
        Lam @ Xddr
        - Lam @ np.linalg.solve(Md, Bd @ (Xd - Xdr) + Kd @ (X - Xr))
        + mu
        + (np.eye(m) - Lam @ np.linalg.inv(Md)) @ F
    )
    np.testing.assert_allclose(F_cmd, ref, rtol=1e-10, atol=1e-12)
    with pytest.raises(ShapeError, match=r"F: expected shape \(3,\)"):
        impedance_operational_force(
            Lam, mu, np.ones(3), np.ones(3), np.ones(3), X, Xd, Xr, Xdr, Xddr, F[:2]
        )
    with pytest.raises(ConfigError, match="M: expected positive target masses"):
        impedance_operational_force(Lam, mu, np.zeros(3), np.ones(3), np.ones(3), *args)
    with pytest.raises(NonFiniteError, match="X_ref"):
        impedance_operational_force(
            Lam, mu, np.ones(3), np.ones(3), np.ones(3), X, Xd, Xr * np.inf, Xdr, Xddr, F
        )


def test_target_impedance_validation():
    imp = TargetImpedance(mass=[30, 40], damping=[1930, 85], stiffness=[6200, 5400])
    assert imp.size == 2 and imp.stiffness.dtype == float
    with pytest.raises(ValueError):
        imp.mass[0] = 1.0  # read-only
    with pytest.raises(
        ConfigError,
        match=r"TargetImpedance.damping: expected finite positive entries, got -1.0 at index 1",
    ):
        TargetImpedance(mass=[30, 40], damping=[1930, -1], stiffness=[6200, 5400])
    with pytest.raises(ConfigError, match=r"TargetImpedance.stiffness: expected 2 components"):
        TargetImpedance(mass=[30, 40], damping=[1, 1], stiffness=[6200])
    with pytest.raises(
        ConfigError, match=r"TargetImpedance.mass: expected finite positive entries, got nan"
    ):
        TargetImpedance(mass=[np.nan], damping=[1], stiffness=[1])
    with pytest.raises(ConfigError, match="TargetImpedance.mass: expected a vector"):
        TargetImpedance(mass=np.eye(2), damping=[1, 1], stiffness=[1, 1])


# ---------------------------------------------------------------------------------------------
# AutoDiffXd


def _ad():
    return pytest.importorskip("pydrake.autodiffutils")


def _vals_ders(X):
    """Values and derivatives of an object array; plain floats in it count as constants."""
    X = np.asarray(X)
    k = max(e.derivatives().size for e in X.flat if hasattr(e, "derivatives"))
    v = np.vectorize(lambda e: e.value() if hasattr(e, "value") else float(e), otypes=[float])(X)

    def der(e, i):
        return e.derivatives()[i] if hasattr(e, "derivatives") and e.derivatives().size else 0.0

    d = np.stack([np.vectorize(lambda e, i=i: der(e, i), otypes=[float])(X) for i in range(k)], -1)
    return v, d


def _check_autodiff(f, p0, rtol=1e-6):
    ad = _ad()
    p = ad.InitializeAutoDiff(np.asarray(p0, dtype=float)).ravel()
    v, d = _vals_ders(f(p))
    ref = np.asarray(f(np.asarray(p0, dtype=float)), dtype=float)
    np.testing.assert_allclose(v, ref, rtol=1e-12, atol=1e-12 * max(1.0, np.max(np.abs(ref))))
    h = 1e-6
    fd = np.stack(
        [
            (np.asarray(f(p0 + h * e), float) - np.asarray(f(p0 - h * e), float)) / (2 * h)
            for e in np.eye(len(p0))
        ],
        -1,
    )
    np.testing.assert_allclose(d, fd, rtol=rtol, atol=rtol * max(1.0, np.max(np.abs(fd))))


def test_grasp_map_and_desired_forces_autodiff():
    r = R_HALF
    N = planar_pair_internal_force_basis()
    Lam, C = planar_object_dynamics_terms(0.5, 1e-3)

    def forces(p):  # p = (θ, η, a_x)
        th = p[0]
        c, s = np.cos(th), np.sin(th)
        Rt = np.array([[c, -s], [s, c]])
        pts = np.array([Rt @ np.array([0.0, -r]), Rt @ np.array([0.0, r])])
        W = grasp_map(pts, contact_rotations=np.array([Rt, -Rt]), planar=True)
        return desired_contact_forces(
            W, Lam, np.array([p[2], 0.0 * p[2], 1.0]), C, N, np.array([p[1]])
        )

    _check_autodiff(forces, np.array([0.3, 12.0, 0.5]))

    def pinv(p):
        pts = np.array([[p[0], 0.1, 0.0], [-0.1, p[1], 0.02], [0.0 * p[0], -0.1, p[2]]])
        return right_inverse(grasp_map(pts))

    _check_autodiff(pinv, np.array([0.1, 0.05, 0.1]))


def test_reference_filter_and_impedance_law_autodiff():
    B, K = np.array([1930.0, 85.0]), np.array([6200.0, 5400.0])

    def filt(p):
        x, F = p[:2], p[2:]
        return np.concatenate(
            [
                reference_filter_step(x, F, B, K, 0.005),
                reference_filter_derivative(x, F, B, K),
                reference_filter_static(F, K),
            ]
        )

    _check_autodiff(filt, np.array([1e-3, -2e-3, 12.0, 3.0]))

    def filt_gains(p):
        return reference_filter_step(
            np.array([1e-3, 2e-3]), np.array([12.0, 3.0]), p[:2], p[2:], 0.005
        )

    _check_autodiff(filt_gains, np.concatenate([B, K]))

    rng = np.random.default_rng(4)
    M_arm, J = spd(rng, 3), rng.standard_normal((2, 3))

    def law(p):  # p = (q-ish parameter scaling J, X, F)
        Jp = J * (1.0 + p[0])
        Lam, mu = operational_space_terms(
            M_arm, Jp, np.array([0.1, 0.0 * p[0]]), np.array([1.0, 2.0, 3.0 + 0.0 * p[0]])
        )
        return impedance_operational_force(
            Lam,
            mu,
            np.array([30.0, 40.0]),
            B,
            K,
            np.array([p[1], 0.0 * p[1]]),
            np.zeros(2),
            np.zeros(2),
            np.zeros(2),
            np.zeros(2),
            np.array([p[2], 1.0]),
        )

    _check_autodiff(law, np.array([0.1, 0.01, 5.0]))


def test_object_dynamics_terms_autodiff():
    I_o = np.diag([0.002, 0.005, 0.008])

    def terms(p):  # p = Ω
        Lam, C = object_dynamics_terms(0.5, I_o, p, np.array([0.0, 0.0, -9.81]))
        return np.concatenate([C, Lam[3:, 3:].ravel() + 0.0 * p[0]])

    _check_autodiff(terms, np.array([0.4, -1.3, 2.0]))
