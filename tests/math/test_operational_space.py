"""Tests of the Jain closed-chain OSCM/OSIM layer against independent dense computations.

Every lemma is checked on random SPD mass matrices and random Jacobians (hypothesis draws the
sizes and a seed; numpy builds the matrices with controlled conditioning), against formulas
evaluated here with explicit inverses, which the module under test never uses.
"""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from drake_coop.errors import (
    ArgumentTypeError,
    NonFiniteError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math._linalg import solve_spd
from drake_coop.math._validate import all_finite
from drake_coop.math.operational_space import (
    closed_chain_forward_dynamics,
    closed_chain_oscm,
    loop_closure_oscm,
    mixed_closure_oscm,
    operational_space_terms,
    oscm_rank_condition,
    osim,
    squeeze_forces,
    tree_oscm,
)

#: Agreement of the different closed forms of one lemma, relative to ‖Γ_e‖.
RTOL_LEMMA = 1e-10
#: Rounding-level asymmetry of the dposv/dgemm route, relative to ‖Γ_e‖ · cond(G_c M⁻¹ G_cᵀ).
RTOL_ROUNDING = 1e-14
#: Eigenvalue floor for "Γ ⪰ 0" and "Γ_e − Γ ⪰ 0", relative to λ_max(Γ_e) · cond(G_c M⁻¹ G_cᵀ).
RTOL_PSD = 1e-14
#: Relative threshold that counts an eigenvalue of Γ as zero.
RTOL_ZERO_EIG = 1e-9
#: Derivative agreement of AutoDiffXd against analytic or central-difference derivatives.
RTOL_AUTODIFF = 1e-9
RTOL_FD = 1e-6

seeds = st.integers(0, 2**32 - 1)


def spd(rng, n, cond=50.0):
    """Random SPD matrix with eigenvalues log-uniform in [1, cond] (kg·m² scale)."""
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return (U * np.exp(rng.uniform(0.0, np.log(cond), n))) @ U.T


def rel(A, B, scale):
    return np.max(np.abs(np.asarray(A) - np.asarray(B))) / scale


def explicit_closed_chain(M, J_e, G_c):
    """Eq. (12) with explicit inverses: Γ = J_e M⁻¹ P⊥ J_eᵀ, P = G_cᵀ(G_c M⁻¹ G_cᵀ)⁻¹ G_c M⁻¹."""
    Mi = np.linalg.inv(M)
    P = G_c.T @ np.linalg.inv(G_c @ Mi @ G_c.T) @ G_c @ Mi
    Pp = np.eye(M.shape[0]) - P
    eq12 = J_e @ Mi @ Pp @ J_e.T
    eq15 = J_e @ Pp.T @ Mi @ Pp @ J_e.T
    return eq12, eq15, P


@st.composite
def loop_problems(draw):
    """Tree system with n_e end-effector nodes and n_b closure nodes; n_c loop constraints."""
    seed = draw(seeds)
    n_e = draw(st.integers(1, 2))
    n_b = draw(st.integers(1, 2))
    N = draw(st.integers(6 * n_e + 1, 6 * (n_e + n_b) + 2))
    n_c = draw(st.integers(1, min(6 * n_b, N - 1)))
    rng = np.random.default_rng(seed)
    M = spd(rng, N)
    J_e = rng.standard_normal((6 * n_e, N))
    J_b = rng.standard_normal((6 * n_b, N))
    Q = rng.standard_normal((n_c, 6 * n_b))
    return M, J_e, J_b, Q


def _gamma_f(M, J_e, J_b):
    J_f = np.vstack([J_e, J_b])
    G = J_f @ np.linalg.solve(M, J_f.T)
    return 0.5 * (G + G.T)


# ---------------------------------------------------------------------------------------------
# Eq. (5), Lemma 2 (Eqs. 10-12, 15), Lemma 6 (Eq. 24), Eq. (30)


@given(seeds, st.integers(1, 15), st.integers(1, 12))
def test_tree_oscm_equals_explicit_inverse_and_is_symmetric(seed, N, m):
    rng = np.random.default_rng(seed)
    M, J = spd(rng, N), rng.standard_normal((m, N))
    G = tree_oscm(M, J)
    ref = J @ np.linalg.inv(M) @ J.T
    assert rel(G, ref, np.max(np.abs(ref))) < RTOL_LEMMA
    np.testing.assert_array_equal(G, G.T)  # YᵀY: symmetric by construction, not by rounding


@given(loop_problems())
def test_lemma2_equals_projection_form_and_lemma6(problem):
    M, J_e, J_b, Q = problem
    G_c = Q @ J_b
    S = G_c @ np.linalg.solve(M, G_c.T)
    assume(np.linalg.cond(S) < 1e6)
    scale = np.max(np.abs(tree_oscm(M, J_e)))
    eq10 = closed_chain_oscm(M, J_e, G_c)
    eq12, eq15, P = explicit_closed_chain(M, J_e, G_c)
    eq24 = loop_closure_oscm(_gamma_f(M, J_e, J_b), J_e.shape[0], Q)
    assert rel(eq10, eq12, scale) < RTOL_LEMMA
    assert rel(eq10, eq15, scale) < RTOL_LEMMA
    assert rel(eq24, eq10, scale) < RTOL_LEMMA
    np.testing.assert_allclose(P @ P, P, atol=1e-8 * np.max(np.abs(P)))  # P is a projector
    np.testing.assert_array_equal(eq10, eq10.T)
    assert rel(eq24, eq24.T, scale) < RTOL_ROUNDING * np.linalg.cond(
        S
    )  # dgemm: symmetric to rounding


@given(loop_problems(), st.integers(1, 3), seeds)
def test_mixed_closure_equals_lemma2_with_stacked_constraints(problem, n_n, seed):
    M, J_e, J_b, Q = problem
    N = M.shape[0]
    assume(Q.shape[0] + n_n < N)
    G_n = np.random.default_rng(seed).standard_normal((n_n, N))
    G_c = np.vstack([Q @ J_b, G_n])  # Eq. (26)
    S = G_c @ np.linalg.solve(M, G_c.T)
    assume(np.linalg.cond(S) < 1e6)
    scale = np.max(np.abs(tree_oscm(M, J_e)))
    eq30 = mixed_closure_oscm(_gamma_f(M, J_e, J_b), J_e.shape[0], Q, J_e, J_b, M, G_n)
    assert rel(eq30, closed_chain_oscm(M, J_e, G_c), scale) < RTOL_LEMMA
    assert rel(eq30, explicit_closed_chain(M, J_e, G_c)[0], scale) < RTOL_LEMMA


@given(loop_problems())
def test_lemma3_closure_makes_the_system_stiffer(problem):
    M, J_e, J_b, Q = problem
    G_e = tree_oscm(M, J_e)
    G_c = Q @ J_b
    G = closed_chain_oscm(M, J_e, G_c)
    top = np.max(np.linalg.eigvalsh(G_e)) * np.linalg.cond(G_c @ np.linalg.solve(M, G_c.T))
    assert np.min(np.linalg.eigvalsh(G_e - G)) >= -RTOL_PSD * top  # Γ_e ⪰ Γ
    assert np.min(np.linalg.eigvalsh(G)) >= -RTOL_PSD * top  # Γ ⪰ 0


def test_no_closure_constraints_reduce_to_the_tree_oscm():
    rng = np.random.default_rng(3)
    M, J_e, J_b = spd(rng, 9), rng.standard_normal((6, 9)), rng.standard_normal((6, 9))
    G_e = tree_oscm(M, J_e)
    np.testing.assert_allclose(closed_chain_oscm(M, J_e, np.zeros((0, 9))), G_e, rtol=0, atol=0)
    np.testing.assert_allclose(
        loop_closure_oscm(_gamma_f(M, J_e, J_b), 6, np.zeros((0, 6))),
        _gamma_f(M, J_e, J_b)[:6, :6],
        rtol=0,
        atol=0,
    )


def _two_hands_on_one_object(rng, N=14):
    """Two 6-D hand nodes expressed at the same object point, rigidly holding a massless object."""
    M = spd(rng, N)
    J_e = rng.standard_normal((12, N))
    Q = np.hstack([np.eye(6), -np.eye(6)])  # V_1 − V_2 = 0 (Jain Eq. 16, Q_rel = I)
    return M, J_e, Q


def test_two_hands_rigid_grasp_moves_as_one_body_and_squeezes_in_six_directions():
    M, J_e, Q = _two_hands_on_one_object(np.random.default_rng(7))
    G_f = _gamma_f(M, J_e, J_e)  # closure nodes = the hand nodes again
    G = loop_closure_oscm(G_f, 12, Q)
    scale = np.max(np.abs(G_f))
    assert rel(G, closed_chain_oscm(M, J_e, Q @ J_e), scale) < RTOL_LEMMA
    assert rel(G[:6], G[6:], scale) < RTOL_LEMMA  # both hands accelerate alike
    cond = oscm_rank_condition(J_e, Q @ J_e)
    assert (cond.rank, cond.expected, cond.ok, cond.squeeze_dimension) == (12, 18, False, 6)
    sq = squeeze_forces(J_e, Q @ J_e)
    assert sq.dimension == 6
    # squeeze wrenches are equal and opposite on the two hands
    np.testing.assert_allclose(sq.forces[:6], -sq.forces[6:], atol=1e-12)
    with pytest.raises(RankDeficiencyError, match=r"rank 6, 12 needed \(6 squeeze directions"):
        osim(G)


# ---------------------------------------------------------------------------------------------
# Lemma 4, Lemma 1


@st.composite
def rank_problems(draw):
    """Random closed chains, a third of them made rank deficient on purpose."""
    seed = draw(seeds)
    N = draw(st.integers(4, 12))
    m = draw(st.integers(1, N))
    n_c = draw(st.integers(0, N - 1))
    mode = draw(st.sampled_from(["random", "row_from_constraints", "dependent_rows"]))
    rng = np.random.default_rng(seed)
    M = spd(rng, N)
    J_e = rng.standard_normal((m, N))
    G_c = rng.standard_normal((n_c, N))
    if mode == "row_from_constraints" and n_c > 0:
        J_e[0] = rng.standard_normal(n_c) @ G_c  # a hand row the closure already fixes
    elif mode == "dependent_rows" and m > 1:
        J_e[-1] = J_e[0] - 2.0 * J_e[m // 2]  # a tree squeeze
    return M, J_e, G_c


@given(rank_problems())
def test_lemma4_positive_definiteness_iff_full_row_rank(problem):
    M, J_e, G_c = problem
    stacked = np.vstack([J_e, G_c])
    # rounding noise in the null directions of Γ grows with cond(G_c M⁻¹ G_cᵀ)
    assume(np.linalg.cond(G_c @ np.linalg.solve(M, G_c.T)) < 1e5 if G_c.shape[0] else True)
    # singular values either clearly nonzero or zero to rounding: no borderline draws
    s = np.linalg.svd(stacked, compute_uv=False)
    assume(not np.any((s > 1e-13 * s[0]) & (s < 1e-3 * s[0])))
    G = closed_chain_oscm(M, J_e, G_c)
    w = np.linalg.eigvalsh(G)
    G_e = tree_oscm(M, J_e)
    zero = w <= RTOL_ZERO_EIG * np.max(np.linalg.eigvalsh(G_e))
    cond = oscm_rank_condition(J_e, G_c)
    assert cond.expected == J_e.shape[0] + G_c.shape[0]
    assert cond.ok == (not zero.any())
    assert cond.squeeze_dimension == int(np.count_nonzero(zero))
    sq = squeeze_forces(J_e, G_c)
    assert sq.dimension == cond.squeeze_dimension
    X, Y = sq.forces, sq.multipliers
    np.testing.assert_allclose(X.T @ X, np.eye(sq.dimension), atol=1e-10)
    np.testing.assert_allclose(J_e.T @ X + G_c.T @ Y, 0.0, atol=1e-9)
    np.testing.assert_allclose(G @ X, 0.0, atol=1e-9 * max(1.0, np.max(np.abs(G))))
    for k in range(sq.dimension):
        qdd, lam = closed_chain_forward_dynamics(M, J_e, G_c, X[:, k], return_multipliers=True)
        np.testing.assert_allclose(qdd, 0.0, atol=1e-9)  # a squeeze force does not move it
        np.testing.assert_allclose(lam, Y[:, k], atol=1e-8)  # λ of Eq. (7) = the y part
    scale = np.max(np.diag(G_e))
    if cond.ok:
        Lam = osim(G, scale=scale)
        np.testing.assert_allclose(Lam @ G, np.eye(G.shape[0]), atol=1e-7 * np.linalg.cond(G))
    else:
        with pytest.raises(RankDeficiencyError, match="squeeze direction") as err:
            osim(G, scale=scale)
        assert err.value.expected == G.shape[0]
        assert err.value.rank == G.shape[0] - cond.squeeze_dimension


@given(loop_problems(), seeds)
def test_lemma1_forward_dynamics_solves_the_constrained_equations(problem, seed):
    M, J_e, J_b, Q = problem
    G_c = Q @ J_b
    assume(np.linalg.cond(G_c @ np.linalg.solve(M, G_c.T)) < 1e6)
    f_e = np.random.default_rng(seed).standard_normal(J_e.shape[0])
    qdd, lam = closed_chain_forward_dynamics(M, J_e, G_c, f_e, return_multipliers=True)
    N, n_c = M.shape[0], G_c.shape[0]
    # Eq. (7) as one KKT system, solved densely here
    K = np.block([[M, -G_c.T], [G_c, np.zeros((n_c, n_c))]])
    ref = np.linalg.solve(K, np.concatenate([J_e.T @ f_e, np.zeros(n_c)]))
    scale = max(1.0, np.max(np.abs(ref)))
    assert rel(qdd, ref[:N], scale) < 1e-9
    assert rel(lam, ref[N:], scale) < 1e-9
    # α_e = Γ f_e (Eq. 9) with the closed-chain Γ
    G = closed_chain_oscm(M, J_e, G_c)
    assert rel(J_e @ qdd, G @ f_e, scale) < 1e-9
    assert closed_chain_forward_dynamics(M, J_e, G_c, f_e).shape == (N,)


# ---------------------------------------------------------------------------------------------
# single-arm operational-space model


@given(seeds, st.integers(2, 9), st.integers(1, 6))
def test_operational_space_terms_map_arm_dynamics_to_task_space(seed, N, m):
    assume(m <= N)
    rng = np.random.default_rng(seed)
    M, J = spd(rng, N), rng.standard_normal((m, N))
    assume(np.linalg.cond(J) < 1e4)
    Jdqd, c = rng.standard_normal(m), rng.standard_normal(N)
    F_cmd, F_ext = rng.standard_normal(m), rng.standard_normal(m)
    Lam, mu = operational_space_terms(M, J, Jdqd, c)
    qdd = np.linalg.solve(M, J.T @ (F_cmd + F_ext) - c)  # M q̈ + c = Jᵀ F_cmd + Jᵀ F_ext
    xdd = J @ qdd + Jdqd
    lhs = Lam @ xdd + mu
    assert rel(lhs, F_cmd + F_ext, max(1.0, np.max(np.abs(lhs)))) < 1e-8
    np.testing.assert_allclose(
        Lam, np.linalg.inv(J @ np.linalg.inv(M) @ J.T), rtol=1e-8, atol=1e-8 * np.max(np.abs(Lam))
    )
    np.testing.assert_array_equal(Lam, Lam.T)


def test_operational_space_terms_at_a_singularity_names_J():
    rng = np.random.default_rng(0)
    J = rng.standard_normal((3, 5))
    J[2] = J[0] + J[1]
    with pytest.raises(RankDeficiencyError, match=r"J: expected full row rank 3.*rank 2, 3 needed"):
        operational_space_terms(spd(rng, 5), J, np.zeros(3), np.zeros(5))


# ---------------------------------------------------------------------------------------------
# AutoDiffXd


def _autodiff():
    return pytest.importorskip("pydrake.autodiffutils")


def _param_problem(seed=11, N=8, m=6, n_b=6, n_c=4, k=3):
    """M(p) = M0 + Σ p_i M_i, J(p), J_b(p) affine in a parameter p ∈ R^k (at p = 0)."""
    rng = np.random.default_rng(seed)
    M0 = spd(rng, N)
    Ms = [0.1 * (lambda A: A + A.T)(rng.standard_normal((N, N))) for _ in range(k)]
    J0, Js = rng.standard_normal((m, N)), [rng.standard_normal((m, N)) for _ in range(k)]
    B0, Bs = rng.standard_normal((n_b, N)), [rng.standard_normal((n_b, N)) for _ in range(k)]
    Q = rng.standard_normal((n_c, n_b))

    def at(p):
        return (
            M0 + sum(pi * Mi for pi, Mi in zip(p, Ms)),
            J0 + sum(pi * Ji for pi, Ji in zip(p, Js)),
            B0 + sum(pi * Bi for pi, Bi in zip(p, Bs)),
        )

    return at, Q, (M0, Ms, J0, Js)


def _split(X):
    vals = np.vectorize(lambda e: e.value(), otypes=[float])(X)
    der = np.stack(
        [
            np.vectorize(lambda e, i=i: e.derivatives()[i], otypes=[float])(X)
            for i in range(X.flat[0].derivatives().size)
        ],
        axis=-1,
    )
    return vals, der


def _fd(f, k, h=1e-6):
    return np.stack(
        [(f(h * np.eye(k)[i]) - f(-h * np.eye(k)[i])) / (2 * h) for i in range(k)], axis=-1
    )


def test_tree_oscm_autodiff_matches_float_and_analytic_derivative():
    ad = _autodiff()
    at, _, (M0, Ms, J0, Js) = _param_problem()
    p = ad.InitializeAutoDiff(np.zeros(3)).ravel()
    vals, der = _split(tree_oscm(*at(p)[:2]))
    np.testing.assert_allclose(vals, tree_oscm(M0, J0), rtol=0, atol=1e-12)
    Mi = np.linalg.inv(M0)
    for i in range(3):  # dΓ = dJ M⁻¹Jᵀ + J M⁻¹ dJᵀ − J M⁻¹ dM M⁻¹ Jᵀ
        dG = Js[i] @ Mi @ J0.T + J0 @ Mi @ Js[i].T - J0 @ Mi @ Ms[i] @ Mi @ J0.T
        assert rel(der[..., i], dG, np.max(np.abs(dG))) < RTOL_AUTODIFF


@pytest.mark.parametrize("route", ["lemma2", "lemma6", "mixed", "dynamics", "osim", "terms"])
def test_closed_chain_routes_autodiff_match_float_and_finite_differences(route):
    ad = _autodiff()
    at, Q, _ = _param_problem()
    G_n = np.random.default_rng(5).standard_normal((1, 8))
    f_e = np.linspace(-1.0, 1.0, 6)

    def f(p):
        M, J, Jb = at(p)
        if route == "lemma2":
            return closed_chain_oscm(M, J, Q @ Jb)
        if route == "lemma6":
            J_f = np.vstack([J, Jb])
            return loop_closure_oscm(J_f @ solve_spd(M, J_f.T), 6, Q)
        if route == "mixed":
            J_f = np.vstack([J, Jb])
            return mixed_closure_oscm(J_f @ solve_spd(M, J_f.T), 6, Q, J, Jb, M, G_n)
        if route == "dynamics":
            return closed_chain_forward_dynamics(M, J, Q @ Jb, f_e)
        if route == "osim":
            return osim(tree_oscm(M, J))
        Lam, mu = operational_space_terms(M, J, 0.1 * f_e, np.ones(8) + 0 * M[0])
        return np.concatenate([Lam.ravel(), mu])

    p = ad.InitializeAutoDiff(np.zeros(3)).ravel()
    vals, der = _split(np.asarray(f(p)))
    ref = np.asarray(f(np.zeros(3)), dtype=float)
    assert rel(vals, ref, np.max(np.abs(ref))) < 1e-11
    fd = _fd(lambda p: np.asarray(f(p), dtype=float), 3)
    assert rel(der, fd, np.max(np.abs(fd))) < RTOL_FD


# ---------------------------------------------------------------------------------------------
# errors


def test_errors_name_the_argument():
    rng = np.random.default_rng(2)
    M, J = spd(rng, 6), rng.standard_normal((4, 6))
    with pytest.raises(ShapeError, match=r"M: expected shape \(6, 6\), got \(5, 5\)"):
        tree_oscm(M[:5, :5], J)
    with pytest.raises(NonFiniteError, match="J"):
        tree_oscm(M, np.where(J > 1.0, np.nan, J))
    with pytest.raises(NotPositiveDefiniteError, match="M"):
        tree_oscm(-M, J)
    with pytest.raises(ShapeError, match=r"G_c: expected shape \(n, 6\), got \(2, 5\)"):
        closed_chain_oscm(M, J, np.ones((2, 5)))
    G_c = rng.standard_normal((3, 6))
    G_c[2] = 2.0 * G_c[0]
    with pytest.raises(
        RankDeficiencyError, match=r"G_c: .*full rank 3, got numerical rank 2"
    ) as err:
        closed_chain_oscm(M, J, G_c)
    assert (err.value.rank, err.value.expected) == (2, 3)
    with pytest.raises(RankDeficiencyError, match="G_c"):
        closed_chain_forward_dynamics(M, J, G_c, np.ones(4))
    with pytest.raises(RankDeficiencyError, match=r"G_c: expected full row rank 3, got rank 2"):
        squeeze_forces(J, G_c)
    with pytest.raises(ShapeError, match=r"f_e: expected shape \(4,\)"):
        closed_chain_forward_dynamics(M, J, G_c[:2], np.ones(3))
    with pytest.raises(ValueError):  # the whole tree is also ValueError
        tree_oscm(M, J[:, :5])


def test_loop_closure_errors_name_q_and_n_e():
    rng = np.random.default_rng(4)
    M, J_e, J_b = spd(rng, 14), rng.standard_normal((12, 14)), rng.standard_normal((12, 14))
    G_f = _gamma_f(M, J_e, J_b)
    Q = rng.standard_normal((6, 12))
    Q_dup = np.vstack([Q[:5], Q[0]])
    with pytest.raises(
        RankDeficiencyError, match=r"Q: expected full row rank 6 .*got rank 5"
    ) as err:
        loop_closure_oscm(G_f, 12, Q_dup)
    assert (err.value.rank, err.value.expected) == (5, 6)
    # Q of full rank but the closure nodes cannot move along one constrained direction
    J_b2 = J_b.copy()
    J_b2[:6] = J_b2[6:]  # both closure nodes are the same node: Q = [I, −I] constrains nothing real
    with pytest.raises(
        RankDeficiencyError, match=r"Q: expected Q Γ_b Qᵀ .*full rank 6, got numerical rank 0"
    ):
        loop_closure_oscm(_gamma_f(M, J_e, J_b2), 12, np.hstack([np.eye(6), -np.eye(6)]))
    with pytest.raises(ShapeError, match=r"Q: expected shape \(n, 12\), got \(6, 11\)"):
        loop_closure_oscm(G_f, 12, Q[:, :11])
    with pytest.raises(ShapeError, match=r"n_e: expected 0 < n_e <= 24"):
        loop_closure_oscm(G_f, 0, Q)
    with pytest.raises(ArgumentTypeError, match="n_e: expected an int"):
        loop_closure_oscm(G_f, 12.0, Q)
    with pytest.raises(ShapeError, match="Gamma_f: expected a square matrix"):
        loop_closure_oscm(G_f[:, :23], 12, Q[:, :11])
    for bad in (np.nan, np.inf, -np.inf):
        G_bad = G_f.copy()
        G_bad[20, 3] = bad  # the Γ_be block, which the Schur route does not otherwise read
        with pytest.raises(NonFiniteError, match="Gamma_f"):
            loop_closure_oscm(G_bad, 12, Q)
        Q_bad = Q.copy()
        Q_bad[5, 11] = bad
        with pytest.raises(NonFiniteError, match="Q"):
            loop_closure_oscm(G_f, 12, Q_bad)


def test_osim_errors():
    with pytest.raises(
        RankDeficiencyError, match=r"Gamma: the OSIM .* rank 1, 2 needed \(1 squeeze direction;"
    ):
        osim(np.array([[1.0, 1.0], [1.0, 1.0]]))
    with pytest.raises(NotPositiveDefiniteError, match="smallest eigenvalue -1"):
        osim(np.diag([1.0, -1.0]))
    with pytest.raises(ShapeError, match="Gamma: expected a square matrix"):
        osim(np.ones((2, 3)))
    np.testing.assert_allclose(osim(np.diag([2.0, 4.0])), np.diag([0.5, 0.25]), rtol=1e-15)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_finiteness_fast_check_sees_every_entry(value):
    # the BLAS-dot finiteness test must catch a bad entry anywhere, in C and Fortran order
    a = np.arange(35.0).reshape(5, 7)
    for order in "CF":
        for k in range(a.size):
            b = np.array(a, order=order)
            b.flat[k] = value
            assert not all_finite(b)
        assert all_finite(np.array(a, order=order))
    assert all_finite(np.zeros((0, 3)))
