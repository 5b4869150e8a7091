"""Tests of drake_coop.math.estimation (Abdallah Sec. VI-A, Eqs. 14, 18, 19)."""

import numpy as np
import pytest
from autodiff_check import ad_eval, fd_jac
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from drake_coop.errors import ConfigError, RankDeficiencyError, ShapeError
from drake_coop.math import estimation as es
from drake_coop.math import grasp as gr

ATOL_EXACT = 1e-12
ATOL_ID = 1e-9
ATOL_AD_FD = 1e-7
GRAVITY = np.array([0.0, 0.0, -9.81])

unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vec3 = arrays(float, (3,), elements=unit)


@given(
    st.integers(2, 4).flatmap(lambda n: arrays(float, (n, 9), elements=unit)),
    vec3,
    st.floats(0.0, 5.0),
    arrays(float, (6,), elements=st.floats(-10, 10)),
)
def test_static_balance_gives_the_external_wrench(data, r_G, mass, W):
    """Contact wrenches balancing gravity (+ a known external wrench W) are built with explicit
    cross products, independent of G; the estimate must return 0 (and W)."""
    r, f, t = data[:, :3], data[:, 3:6], data[:, 6:9]
    for external in (np.zeros(6), W):
        f, t = f.copy(), t.copy()
        # The last contact balances: Σ f_i + m g + W_f = 0, Σ (r_i × f_i + t_i) + r_G × m g + W_τ =
        # 0.
        f[-1] = -(f[:-1].sum(axis=0) + mass * GRAVITY + external[:3])
        t[-1] = -(
            np.cross(r, f).sum(axis=0)
            + t[:-1].sum(axis=0)
            + np.cross(r_G, mass * GRAVITY)
            + external[3:]
        )
        stacked = np.hstack([f, t]).ravel()
        G = gr.grasp_matrix(r, "hand")
        F = es.external_wrench_estimate(G, stacked, mass=mass, gravity=GRAVITY, r_G=r_G)
        np.testing.assert_allclose(F, external, atol=ATOL_ID)


def test_finger_grasp_holding_its_weight_and_internal_forces():
    r = np.array([[0.1, 0.0, 0.0], [-0.05, 0.08, 0.0], [-0.05, -0.08, 0.02]])
    G = gr.grasp_matrix(r, "finger")
    mass, r_G = 0.5, np.array([0.01, 0.0, -0.02])
    g_hat = es.gravity_wrench(GRAVITY, r_G)
    np.testing.assert_allclose(
        g_hat, np.concatenate([GRAVITY, np.cross(r_G, GRAVITY)]), atol=ATOL_EXACT
    )
    f = -np.linalg.pinv(G.T) @ (mass * g_hat)  # Gᵀ f + m ĝ = 0
    B = gr.internal_force_basis(G)
    for lam in (np.zeros(B.shape[1]), np.array([3.0, -2.0, 1.0])):  # squeeze changes nothing
        F = es.external_wrench_estimate(G, f + B @ lam, mass=mass, gravity=GRAVITY, r_G=r_G)
        np.testing.assert_allclose(F, 0.0, atol=ATOL_ID)
    # Neglecting the weight (mass 0) reports it as an external wrench.
    np.testing.assert_allclose(
        es.external_wrench_estimate(G, f, mass=0.0, gravity=GRAVITY), mass * g_hat, atol=ATOL_ID
    )


@given(st.sampled_from(["hand", "finger"]), st.integers(0, 6), st.data())
def test_velocity_estimate_recovers_rigid_body_velocity(grasp, extra_joints, data):
    n = 2 if grasp == "hand" else 3
    r = data.draw(arrays(float, (n, 3), elements=unit))
    G = gr.grasp_matrix(r, grasp)
    assume(np.linalg.svd(G, compute_uv=False)[-1] > 1e-2)
    nq = G.shape[0] + extra_joints
    J = data.draw(arrays(float, (G.shape[0], nq), elements=unit))
    qdot = data.draw(arrays(float, (nq,), elements=unit))
    ydot = data.draw(arrays(float, (6,), elements=unit))
    assume(qdot @ qdot > 1e-2)
    J = J + np.outer(G @ ydot - J @ qdot, qdot) / (qdot @ qdot)  # J q̇ = G ẏ
    np.testing.assert_allclose(es.object_velocity_estimate(G, J, qdot), ydot, atol=ATOL_ID)


def test_velocity_estimate_is_least_squares_for_inconsistent_contacts():
    rng = np.random.default_rng(2)
    G = gr.grasp_matrix(rng.uniform(-1, 1, (2, 3)), "hand")
    J, qdot = rng.standard_normal((12, 14)), rng.standard_normal(14)
    expected = np.linalg.lstsq(G, J @ qdot, rcond=None)[0]
    np.testing.assert_allclose(es.object_velocity_estimate(G, J, qdot), expected, atol=ATOL_ID)


def test_errors():
    G = gr.grasp_matrix(np.eye(2, 3), "hand")
    with pytest.raises(ConfigError, match="mass: expected >= 0.0, got -1.0"):
        es.external_wrench_estimate(G, np.zeros(12), mass=-1.0, gravity=GRAVITY)
    with pytest.raises(ShapeError, match=r"f: expected shape \(12,\), got \(6,\)"):
        es.external_wrench_estimate(G, np.zeros(6), mass=1.0, gravity=GRAVITY)
    with pytest.raises(ShapeError, match="gravity"):
        es.external_wrench_estimate(G, np.zeros(12), mass=1.0, gravity=[0.0, -9.81])
    collinear = gr.grasp_matrix(np.array([[0.1, 0, 0], [0.2, 0, 0], [0.3, 0, 0]]), "finger")
    with pytest.raises(RankDeficiencyError, match="G: expected full column rank 6, got rank 5"):
        es.object_velocity_estimate(collinear, np.eye(9), np.ones(9))
    with pytest.raises(ShapeError, match=r"qdot: expected shape \(9,\)"):
        es.object_velocity_estimate(collinear, np.eye(9), np.ones(8))


def test_autodiff_matches_float_and_finite_differences():
    rng = np.random.default_rng(6)
    r0 = rng.uniform(-1, 1, 6)
    f0 = rng.uniform(-5, 5, 12)
    rG0 = rng.uniform(-0.1, 0.1, 3)
    x0 = np.concatenate([r0, f0, rG0])

    def wrench(x):
        G = gr.grasp_matrix(x[:6].reshape(2, 3), "hand")
        return es.external_wrench_estimate(G, x[6:18], mass=2.0, gravity=GRAVITY, r_G=x[18:21])

    val, grad = ad_eval(wrench, x0)
    np.testing.assert_allclose(val, wrench(x0), atol=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(wrench, x0), atol=ATOL_AD_FD)

    J = rng.standard_normal((12, 14))
    x1 = np.concatenate([r0, rng.standard_normal(14)])

    def velocity(x):
        return es.object_velocity_estimate(gr.grasp_matrix(x[:6].reshape(2, 3), "hand"), J, x[6:])

    val, grad = ad_eval(velocity, x1)
    np.testing.assert_allclose(val, velocity(x1), atol=ATOL_ID)
    np.testing.assert_allclose(grad, fd_jac(velocity, x1), atol=1e-6)
