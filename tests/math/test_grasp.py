"""Tests of drake_coop.math.grasp (Abdallah Sec. III, V) against rigid-body kinematics."""

import numpy as np
import pytest
from autodiff_check import ad_eval, fd_jac
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from drake_coop.errors import (
    ConfigError,
    GeometryError,
    NonFiniteError,
    ShapeError,
    UnknownNameError,
)
from drake_coop.math import grasp as gr

ATOL_EXACT = 1e-12
ATOL_FD = 1e-7  # 4th-order central differences with FD_STEP on O(1) motions
FD_STEP = 1e-3
ATOL_AD_FD = 1e-7

unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vec3 = arrays(float, (3,), elements=unit)


def points(n):
    return arrays(float, (n, 3), elements=unit)


def _expm(phi):
    return Rotation.from_rotvec(phi).as_matrix()


def _vee(W):
    return np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2.0


def _d1(f, h=FD_STEP):
    return (-f(2 * h) + 8 * f(h) - 8 * f(-h) + f(-2 * h)) / (12 * h)


def _d2(f, h=FD_STEP):
    return (-f(2 * h) + 16 * f(h) - 30 * f(0.0) + 16 * f(-h) - f(-2 * h)) / (12 * h * h)


# --------------------------------------------------------------------------- G


@given(st.integers(1, 4).flatmap(points))
def test_grasp_matrix_rows_are_the_paper_blocks(r):
    for grasp, k in (("hand", 6), ("finger", 3)):
        G = gr.grasp_matrix(r, grasp)
        assert G.shape == (k * len(r), 6)
        for i, ri in enumerate(r):
            blk = G[k * i : k * i + k]
            x = np.array([0.3, -0.2, 0.7])
            np.testing.assert_allclose(blk[:3, :3], np.eye(3), atol=ATOL_EXACT)
            np.testing.assert_allclose(blk[:3, 3:] @ x, -np.cross(ri, x), atol=ATOL_EXACT)
            if k == 6:
                np.testing.assert_allclose(
                    blk[3:], np.hstack([np.zeros((3, 3)), np.eye(3)]), atol=ATOL_EXACT
                )


@given(st.integers(1, 3).flatmap(points), vec3, vec3, vec3)
def test_grasp_matrix_matches_velocity_of_points_on_a_rotating_body(r, phi, v, omega):
    R0 = _expm(phi)
    rB = r @ R0  # body-frame coordinates of the contacts (rows: R0ᵀ r_i)
    R = lambda t: _expm(omega * t) @ R0  # noqa: E731
    contact = lambda t: v * t + rB @ R(t).T  # noqa: E731  (n, 3) world positions
    xdot_fd = _d1(contact)
    omega_fd = _vee(_d1(R) @ R0.T)
    ydot = np.concatenate([v, omega])
    np.testing.assert_allclose(gr.grasp_matrix(r, "finger") @ ydot, xdot_fd.ravel(), atol=ATOL_FD)
    hand = (gr.grasp_matrix(r, "hand") @ ydot).reshape(-1, 6)
    np.testing.assert_allclose(hand[:, :3], xdot_fd, atol=ATOL_FD)
    np.testing.assert_allclose(hand[:, 3:], np.tile(omega_fd, (len(r), 1)), atol=ATOL_FD)


# --------------------------------------------------------------------------- h


@given(
    st.integers(1, 3).flatmap(
        lambda n: st.tuples(points(n), points(n), points(n), points(n), points(n))
    ),
    vec3,
    vec3,
    vec3,
    vec3,
)
def test_velocity_product_matches_second_derivative_of_contact_motion(
    rel, phi, omega, omega_dot, vdot
):
    r, vrelB, arelB, wrelB, alrelB = rel
    n = len(r)
    R0 = _expm(phi)
    rB0 = r @ R0
    v = np.array([0.2, -0.1, 0.4])
    # R(t) = exp((ωt + ω̇t²/2)×) R0 has angular velocity ω and angular acceleration ω̇ at t = 0.
    R = lambda t: _expm(omega * t + omega_dot * t * t / 2) @ R0  # noqa: E731
    rB = lambda t: rB0 + vrelB * t + arelB * t * t / 2  # noqa: E731
    contact = lambda t: v * t + vdot * t * t / 2 + np.einsum("ij,nj->ni", R(t), rB(t))  # noqa: E731
    xdd_fd = _d2(contact)
    ydd = np.concatenate([vdot, omega_dot])
    v_rel, a_rel = vrelB @ R0.T, arelB @ R0.T
    # Contact frames R_i(t) = R(t) exp((w_rel t + α t²/2)×): α_rel (ground-frame derivative of
    # the relative angular velocity R w_rel) = ω × R0 w_rel + R0 α.
    alpha_rel = np.cross(omega, wrelB @ R0.T) + alrelB @ R0.T
    lin = gr.grasp_matrix(r, "finger") @ ydd + gr.velocity_product(
        omega, r, "finger", v_rel=v_rel, a_rel=a_rel
    )
    np.testing.assert_allclose(lin, xdd_fd.ravel(), atol=ATOL_FD)

    hand = (
        gr.grasp_matrix(r, "hand") @ ydd
        + gr.velocity_product(omega, r, "hand", v_rel=v_rel, a_rel=a_rel, alpha_rel=alpha_rel)
    ).reshape(n, 6)
    np.testing.assert_allclose(hand[:, :3], xdd_fd, atol=ATOL_FD)
    for i in range(n):
        Ri = lambda t, i=i: R(t) @ _expm(wrelB[i] * t + alrelB[i] * t * t / 2)  # noqa: E731
        Rd, Rdd = _d1(Ri), _d2(Ri)
        # ω× = Ṙ Rᵀ, so ω̇× = R̈ Rᵀ + Ṙ Ṙᵀ.
        omega_i_dot = _vee(Rdd @ Ri(0.0).T + Rd @ Rd.T)
        np.testing.assert_allclose(hand[i, 3:], omega_i_dot, atol=ATOL_FD)


def test_velocity_product_rigid_grasp_is_centripetal_only():
    r = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0]])
    omega = np.array([0.0, 0.0, 3.0])
    h = gr.velocity_product(omega, r, "hand").reshape(2, 6)
    np.testing.assert_allclose(
        h[:, :3], [[-1.8, 0.0, 0.0], [1.8, 0.0, 0.0]], atol=ATOL_EXACT
    )  # −ω² r
    np.testing.assert_allclose(h[:, 3:], 0.0, atol=ATOL_EXACT)


# --------------------------------------------------------------------------- forces


@given(points(2), st.floats(0.1, 50.0))
def test_squeeze_is_positive_symmetric_and_internal(p, s):
    assume(np.linalg.norm(p[1] - p[0]) > 1e-2)
    u = gr.unit_vector(p[0], p[1])
    np.testing.assert_allclose(u, (p[1] - p[0]) / np.linalg.norm(p[1] - p[0]), atol=ATOL_EXACT)
    f_i, f_j = s * u, -s * u  # both contacts push toward each other
    assert gr.interaction_force(f_i, f_j, p[0], p[1]) == pytest.approx(2 * s, abs=1e-10)
    assert gr.interaction_force(f_j, f_i, p[1], p[0]) == pytest.approx(2 * s, abs=1e-10)
    assert gr.interaction_force(-f_i, -f_j, p[0], p[1]) == pytest.approx(
        -2 * s, abs=1e-10
    )  # pulling
    G = gr.grasp_matrix(p, "finger")
    np.testing.assert_allclose(G.T @ np.concatenate([f_i, f_j]), 0.0, atol=1e-10)
    # Forces orthogonal to the line do not count.
    w = np.cross(u, [0.3, 0.5, 0.8])
    assert gr.interaction_force(f_i + w, f_j, p[0], p[1]) == pytest.approx(2 * s, abs=1e-9)


def test_interaction_forces_of_stacked_hand_forces():
    r = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0], [0.0, 0.3, 0.0]])
    f = np.zeros(18)
    f[0:3] = [-5.0, 0.0, 0.0]  # contact 0 pushes toward contact 1 (−x)
    f[6:9] = [5.0, 0.0, 0.0]
    f[3:6] = [9.0, 9.0, 9.0]  # torques never enter
    out = gr.interaction_forces(f, r, "hand", [(0, 1), (1, 0), (0, 2)])
    u02 = (r[2] - r[0]) / np.linalg.norm(r[2] - r[0])
    np.testing.assert_allclose(out, [10.0, 10.0, f[0:3] @ u02], atol=ATOL_EXACT)


@given(st.integers(2, 4).flatmap(points), st.sampled_from(["hand", "finger"]), st.data())
def test_internal_forces_leave_net_wrench_unchanged(r, grasp, data):
    G = gr.grasp_matrix(r, grasp)
    rank = np.linalg.matrix_rank(G, tol=1e-8)
    assume(rank == 6 or grasp == "finger")
    B = gr.internal_force_basis(G)
    assert B.shape == (G.shape[0], G.shape[0] - rank)
    np.testing.assert_allclose(B.T @ B, np.eye(B.shape[1]), atol=1e-10)
    np.testing.assert_allclose(G.T @ B, 0.0, atol=1e-10)
    f = data.draw(arrays(float, (G.shape[0],), elements=unit))
    lam = data.draw(arrays(float, (B.shape[1],), elements=st.floats(-10, 10)))
    np.testing.assert_allclose(G.T @ (f + B @ lam), G.T @ f, atol=1e-9)


def test_internal_force_basis_dimension_for_two_hands():
    r = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0]])
    assert gr.internal_force_basis(gr.grasp_matrix(r, "hand")).shape == (12, 6)


# --------------------------------------------------------------------------- errors


def test_errors_name_the_argument():
    r = np.zeros((2, 3))
    with pytest.raises(
        UnknownNameError, match=r"grasp: expected one of 'hand', 'point', 'finger', got 'palm'"
    ):
        gr.grasp_matrix(r, "palm")
    with pytest.raises(ShapeError, match=r"contact_points: expected shape \(n, 3\), got \(2, 2\)"):
        gr.grasp_matrix(np.zeros((2, 2)), "hand")
    with pytest.raises(ShapeError, match="at least one contact"):
        gr.grasp_matrix(np.zeros((0, 3)), "hand")
    with pytest.raises(NonFiniteError, match="contact_points"):
        gr.grasp_matrix([[np.nan, 0, 0]], "hand")
    with pytest.raises(NonFiniteError, match="omega"):
        gr.velocity_product([np.inf, 0, 0], r, "hand")
    with pytest.raises(ShapeError, match=r"v_rel: expected shape \(2, 3\), got \(3, 3\)"):
        gr.velocity_product(np.zeros(3), r, "hand", v_rel=np.zeros((3, 3)))
    with pytest.raises(ShapeError, match="alpha_rel: a finger grasp"):
        gr.velocity_product(np.zeros(3), r, "finger", alpha_rel=np.zeros((2, 3)))
    with pytest.raises(GeometryError, match="p_i, p_j: expected distinct contact points"):
        gr.unit_vector([0.1, 0.2, 0.3], [0.1, 0.2, 0.3])
    with pytest.raises(
        ShapeError, match=r"pairs: expected distinct contact indices in \[0, 2\), got \(0, 2\)"
    ):
        gr.interaction_forces(np.zeros(12), np.eye(2, 3), "hand", [(0, 2)])
    with pytest.raises(ValueError):  # the whole tree is ValueError-compatible
        gr.grasp_matrix(r, "Hand")


# --------------------------------------------------------------------------- AutoDiff


def test_grasp_matrix_autodiff_matches_float_and_finite_differences():
    rng = np.random.default_rng(3)
    r0 = rng.uniform(-1, 1, 9)
    for grasp in ("hand", "finger"):
        f = lambda x, g=grasp: gr.grasp_matrix(x.reshape(3, 3), g)  # noqa: E731
        val, grad = ad_eval(f, r0)
        np.testing.assert_allclose(val, f(r0).ravel(), atol=ATOL_EXACT)
        np.testing.assert_allclose(grad, fd_jac(f, r0), atol=ATOL_AD_FD)


def test_velocity_product_autodiff_matches_float_and_finite_differences():
    rng = np.random.default_rng(4)
    n = 2
    x0 = rng.uniform(-1, 1, 3 + 4 * 3 * n)

    def f(x):
        w, rest = x[:3], x[3:].reshape(4, n, 3)
        return gr.velocity_product(
            w, rest[0], "hand", v_rel=rest[1], a_rel=rest[2], alpha_rel=rest[3]
        )

    val, grad = ad_eval(f, x0)
    np.testing.assert_allclose(val, f(x0), atol=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(f, x0), atol=ATOL_AD_FD)


def test_interaction_force_autodiff_gradient():
    rng = np.random.default_rng(5)
    x0 = rng.uniform(-1, 1, 12)
    f = lambda x: gr.interaction_force(x[0:3], x[3:6], x[6:9], x[9:12])  # noqa: E731
    val, grad = ad_eval(f, x0)
    assert val[0] == pytest.approx(float(f(x0)), abs=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(f, x0), atol=ATOL_AD_FD)


def test_contact_kind_is_one_enum_for_every_layer():
    assert gr.ContactKind.parse("hand") is gr.ContactKind.HAND and gr.ContactKind.HAND == "hand"
    assert gr.ContactKind.parse("finger") is gr.ContactKind.parse("point") is gr.ContactKind.POINT
    assert (gr.ContactKind.HAND.rows, gr.ContactKind.POINT.rows) == (6, 3)
    assert gr.ContactKind.of_rows(3) is gr.ContactKind.POINT
    assert gr.ContactKind.common(["point", gr.ContactKind.POINT]) is gr.ContactKind.POINT
    r = np.array([[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0], [0.0, 0.1, 0.0]])
    np.testing.assert_array_equal(
        gr.grasp_matrix(r, "finger"), gr.grasp_matrix(r, gr.ContactKind.POINT)
    )
    with pytest.raises(ConfigError, match="expected all hand or all point contacts"):
        gr.ContactKind.common(["hand", "point"])
    with pytest.raises(ShapeError, match="expected 6 \\(hand\\) or 3 \\(point\\) rows"):
        gr.ContactKind.of_rows(4)
