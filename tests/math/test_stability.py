"""Tests of the Szewczyk stability conditions: the paper's tables, boundaries, and cross-checks.

The force-loop conditions (24)-(25) are cross-checked against the strict real positiveness of
Eq. (23) on random gains; the closed-form stiffness condition (44) against the numeric
Hessian of Q (Eq. 21), which is itself checked against finite differences of Eq. (16)
implemented literally here.
"""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from drake_coop.errors import (
    ArgumentTypeError,
    ConfigError,
    GeometryError,
    NonFiniteError,
    RankDeficiencyError,
)
from drake_coop.math.distributed import (
    grasp_map,
    grasp_map_null_space,
    planar_pair_internal_force_basis,
)
from drake_coop.math.stability import (
    StabilityResult,
    force_loop_conditions,
    planar_stiffness_condition,
    position_stiffness_condition,
    spr_check,
)

R_HALF = 0.075  # transport object half-length [m]
ETA_TRANSPORT = 12.0  # desired internal force [N] (Sec. 5.3)
K1X, K2X, K2Y = 18900.0, 5400.0, 6100.0  # Table I [N/m]
#: Hessian of Q by central differences of Eq. (16) vs the analytic one, relative to ‖H‖.
RTOL_FD_HESSIAN = 1e-6
#: Boundary probes: relative offset of η from the (44) boundary.
BOUNDARY_OFFSET = 1e-6

seeds = st.integers(0, 2**32 - 1)


def rot2(t):
    return np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])


# ---------------------------------------------------------------------------------------------
# Eqs. (24)-(25), Tables I-II


@pytest.mark.parametrize("m", [30.0, 40.0, 50.0, 60.0])
def test_table1_force_loop_fy1_is_hyperstable(m):
    res = force_loop_conditions(m, 1930.0, 6200.0, 7e-3)
    assert isinstance(res, StabilityResult)
    assert res.ok and res.margin > 0.8 and res.details["eq24"]
    assert res.condition == "Szewczyk Eqs. (24)-(25)"
    assert spr_check(m, 1930.0, 6200.0, 7e-3).ok


@pytest.mark.parametrize("m", [40.0, 50.0, 60.0])
def test_table2_force_loop_fy2_violates_eq25_by_an_order_of_magnitude(m):
    # Reported as is: b(b + 1/k_F) = 85 (85 + 166.7) = 2.14e4 against m k = 2.2e5 … 3.2e5.
    res = force_loop_conditions(m, 85.0, 5400.0, 6e-3)
    assert not res.ok and res.margin < 0.0
    assert 1 / 16 < res.details["eq25_ratio"] < 1 / 9
    spr = spr_check(m, 85.0, 5400.0, 6e-3)
    assert not spr.ok and not spr.details["grid_ok"] and spr.margin < 0.0


@pytest.mark.parametrize("m", [30.0, 60.0])
def test_table2_force_loop_fy1_passes(m):
    assert force_loop_conditions(m, 630.0, 5800.0, 7e-3).ok


def test_eq25_violation_and_eq24_violations_are_results_not_errors():
    res = force_loop_conditions(60.0, 10.0, 6200.0, 7e-3)
    assert not res.ok and -1.0 < res.margin < 0.0
    for args, name in [
        ((-1.0, 1930, 6200, 7e-3), "m"),
        ((30, 0.0, 6200, 7e-3), "b"),
        ((30, 1930, -5.0, 7e-3), "k"),
        ((30, 1930, 6200, 0.0), "k_f"),
    ]:
        res = force_loop_conditions(*args)
        assert not res.ok and res.margin == -1.0 and res.details["violated"] == (name,)
    assert not spr_check(30, 1930, 6200, 0.0).ok  # pole at p = 0: not strictly positive real


def test_force_loop_input_errors():
    with pytest.raises(NonFiniteError, match="b: expected a finite number"):
        force_loop_conditions(30, np.nan, 6200, 7e-3)
    with pytest.raises(NonFiniteError, match="k_f"):
        spr_check(30, 1930, 6200, np.inf)
    with pytest.raises(ArgumentTypeError, match="m: expected a real number, got str"):
        force_loop_conditions("30", 1930, 6200, 7e-3)
    with pytest.raises(ArgumentTypeError, match="k: expected a real number, got bool"):
        force_loop_conditions(30, 1930, True, 7e-3)
    with pytest.raises(ConfigError, match="omegas"):
        spr_check(30, 1930, 6200, 7e-3, omegas=[-1.0, 2.0])


positive = st.floats(1e-3, 1e4)


@given(positive, positive, positive, st.floats(1e-5, 1.0))
def test_spr_check_agrees_with_eq25_on_random_gains(m, b, k, k_f):
    fl, spr = force_loop_conditions(m, b, k, k_f), spr_check(m, b, k, k_f)
    assert fl.ok == spr.ok
    assert np.sign(fl.margin) == np.sign(spr.margin) or fl.margin == 0.0


@given(positive, positive, st.floats(1e-5, 1.0), st.floats(1e-9, 1e-2), st.booleans())
def test_spr_check_agrees_with_eq25_near_the_boundary(m, b, k_f, eps, above):
    lhs = b * (b + 1.0 / k_f)
    k = lhs / m * (1.0 - eps if above else 1.0 + eps)  # m k just below / above b(b + 1/k_F)
    fl, spr = force_loop_conditions(m, b, k, k_f), spr_check(m, b, k, k_f)
    assert fl.ok == above == spr.ok
    if not above:
        # the grid alone sees the violation once it reaches past ω* = k √(k_F/−Δ)
        delta = spr.details["delta"]
        w_star = k * np.sqrt(k_f / -delta)
        grid = spr_check(m, b, k, k_f, omegas=[0.0, w_star * 0.5, w_star * 2.0])
        assert grid.details["re_min"] < 0.0 and not grid.details["grid_ok"]


def test_spr_check_re_h_matches_direct_evaluation():
    m, b, k, k_f = 40.0, 85.0, 5400.0, 6e-3
    w = np.logspace(-2, 4, 7)
    p = 1j * w
    h = (m * p**2 + b * p + k) / ((b * k_f + 1) * p + k * k_f)
    res = spr_check(m, b, k, k_f, omegas=w)
    assert res.details["re_min"] == pytest.approx(np.min(h.real), rel=1e-12)
    assert res.details["re_0"] == pytest.approx(1 / k_f)


# ---------------------------------------------------------------------------------------------
# Eq. (44) and Eq. (21)


def transport(k1x=K1X, k2x=K2X, k2y=K2Y, eta=ETA_TRANSPORT, r=R_HALF, theta=0.0):
    pts = [rot2(theta) @ [0.0, -r], rot2(theta) @ [0.0, r]]
    R = [rot2(theta), -rot2(theta)]
    return position_stiffness_condition(
        pts,
        R,
        [0, 2, 3],
        [k1x, k2x, k2y],
        eta=[eta],
        internal_basis=planar_pair_internal_force_basis(),
    )


def test_transport_grasp_table1_passes_eq44_and_eq21():
    res = planar_stiffness_condition(K1X, K2X, K2Y, ETA_TRANSPORT, R_HALF)
    assert res.ok and res.margin > 0.0 and res.condition == "Szewczyk Eq. (44)"
    assert res.details["series"] == pytest.approx(4200.0)
    assert res.details["threshold"] == pytest.approx(80.0)
    num = transport()
    assert num.ok and num.margin > 0.0 and num.condition == "Szewczyk Eq. (21)"


def test_transport_hessian_is_the_closed_form_and_the_corrected_eq43():
    r, e = R_HALF, ETA_TRANSPORT
    res = transport(theta=0.4)
    H_q = res.details["hessian_object"]  # q = (x, y, θ)
    d, s = K1X - K2X, K1X + K2X
    c, sn = np.cos(0.4), np.sin(0.4)
    Rw = np.eye(3)
    Rw[:2, :2] = rot2(0.4)
    # hint in the object frame (x along the object width), rotated into the base frame
    H_body = np.array([[s, 0.0, r * d], [0.0, K2Y, 0.0], [r * d, 0.0, r * r * s - 2 * e * r]])
    np.testing.assert_allclose(H_q, Rw @ H_body @ Rw.T, rtol=1e-12, atol=1e-9)
    t = e / (2 * r)
    K_star = np.array([[K1X - t, -t, 0.0], [-t, K2X - t, 0.0], [0.0, 0.0, K2Y]])  # printed πK*
    np.testing.assert_allclose(res.details["hessian_pi"], K_star, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(
        planar_stiffness_condition(K1X, K2X, K2Y, e, r).details["hessian_pi"], K_star
    )
    # printed (43) "πK > πK*": the difference is only semidefinite, never > 0
    assert np.min(np.linalg.eigvalsh(np.diag([K1X, K2X, K2Y]) - K_star)) == pytest.approx(
        0.0, abs=1e-9
    )
    np.testing.assert_allclose(res.details["equilibrium_residual"], 0.0, atol=1e-12)
    assert c * c + sn * sn == pytest.approx(1.0)


@given(
    st.floats(100.0, 20000.0),
    st.floats(100.0, 20000.0),
    st.floats(1.0, 10000.0),
    st.floats(0.02, 0.3),
    st.floats(-3.0, 3.0),
    st.booleans(),
)
def test_numeric_eq21_and_closed_form_eq44_share_the_boundary(k1x, k2x, k2y, r, theta, above):
    eta_star = 2 * r * k1x * k2x / (k1x + k2x)  # (44) boundary
    eta = eta_star * (1.0 - BOUNDARY_OFFSET if above else 1.0 + BOUNDARY_OFFSET)
    closed = planar_stiffness_condition(k1x, k2x, k2y, eta, r)
    numeric = transport(k1x, k2x, k2y, eta, r, theta)
    assert closed.ok == numeric.ok == above
    assert np.sign(closed.margin) == np.sign(numeric.margin)


@given(
    st.floats(-20000.0, 20000.0),
    st.floats(-20000.0, 20000.0),
    st.floats(-5000.0, 5000.0),
    st.floats(-50.0, 50.0),
    st.floats(0.02, 0.3),
)
def test_numeric_eq21_and_closed_form_eq44_agree_everywhere(k1x, k2x, k2y, eta, r):
    assume(min(abs(k1x + k2x), abs(k2y)) > 1e-3)
    closed = planar_stiffness_condition(k1x, k2x, k2y, eta, r)
    numeric = transport(k1x, k2x, k2y, eta, r)
    lam = numeric.details["eigenvalues"]
    assume(np.min(np.abs(lam)) > 1e-9 * np.max(np.abs(lam)))  # off the boundary
    assert closed.ok == numeric.ok
    assert np.sign(closed.margin) == np.sign(numeric.margin)


def test_squeezing_too_hard_destabilizes_rotation():
    # k_x¹ k_x²/(k_x¹ + k_x²) = 4200 N/m: the transport grasp tolerates η up to 2 r · 4200 = 630 N
    assert transport(eta=620.0).ok and not transport(eta=640.0).ok
    assert not planar_stiffness_condition(K1X, K2X, K2Y, 640.0, R_HALF).ok
    assert not planar_stiffness_condition(K1X, K2X, 0.0, 12.0, R_HALF).ok  # k_y² > 0 needed
    # (44) alone holds for k_x¹ = 1, k_x² = −2 (series 2 > t), but k_x¹ + k_x² < 0
    res = planar_stiffness_condition(1.0, -2.0, 1.0, 0.1, 1.0)
    assert not res.ok and res.margin < 0.0
    assert not transport(1.0, -2.0, 1.0, 0.1, 1.0).ok


# ---------------------------------------------------------------------------------------------
# Eq. (21) against a literal implementation of Eq. (16)


def literal_Q(pts, R, sel, k, F, mass, g, planar):
    """Q(q) of Eq. (16) with ΔX = X − X̃, frames fixed, contacts fixed on the object."""
    n, d = pts.shape

    def Q(q):
        p, phi = q[:d], q[d:]
        if planar:
            Rq = rot2(phi[0])
        else:
            Rq = Rotation.from_rotvec(phi).as_matrix()
        X = p + pts @ Rq.T  # contact positions, base frame
        dX_local = np.einsum("nji,nj->ni", R, X - pts).ravel()  # Rⁱᵀ(Xⁱ − X̃ⁱ)
        spring = 0.5 * np.sum(k * dX_local[sel] ** 2)
        return spring - dX_local @ F - mass * p @ g

    return Q


def fd_hessian(f, n, h=1e-4):
    H = np.empty((n, n))
    E = np.eye(n) * h
    for i in range(n):
        for j in range(n):
            H[i, j] = (f(E[i] + E[j]) - f(E[i] - E[j]) - f(-E[i] + E[j]) + f(-E[i] - E[j])) / (
                4 * h * h
            )
    return H


@st.composite
def random_grasps(draw):
    seed, planar = draw(seeds), draw(st.booleans())
    rng = np.random.default_rng(seed)
    d, dof = (2, 3) if planar else (3, 6)
    n = draw(st.integers(2 if planar else 3, 4))
    pts = rng.uniform(-0.2, 0.2, (n, d))
    R = np.stack(
        [
            rot2(rng.uniform(-3, 3)) if planar else Rotation.random(random_state=rng).as_matrix()
            for _ in range(n)
        ]
    )
    sel = sorted(rng.choice(d * n, dof, replace=False).tolist())
    W = grasp_map(pts, contact_rotations=R, planar=planar)
    assume(np.linalg.cond(W[:, sel]) < 1e3)
    k = rng.uniform(1000, 20000, dof)
    g = rng.standard_normal(d) * 9.81
    eta = rng.standard_normal(d * n - dof) * 10
    return pts, R, sel, k, eta, g, planar


@given(random_grasps())
def test_hessian_matches_finite_differences_of_the_literal_potential(grasp):
    pts, R, sel, k, eta, g, planar = grasp
    mass = 0.5
    res = position_stiffness_condition(pts, R, sel, k, eta=eta, mass=mass, gravity=g)
    F = res.details["feedforward_forces"]
    Q = literal_Q(pts, R, sel, k, F, mass, g, planar)
    n_q = 3 if planar else 6
    H_fd = fd_hessian(Q, n_q)
    H = res.details["hessian_object"]
    assert np.max(np.abs(H - H_fd)) < RTOL_FD_HESSIAN * np.max(np.abs(H))
    # the desired configuration is an equilibrium (Eqs. 18-19): zero gradient of Q
    grad = np.array([(Q(1e-6 * e) - Q(-1e-6 * e)) / 2e-6 for e in np.eye(n_q)])
    assert np.max(np.abs(grad)) < 1e-6 * np.max(np.abs(H)) + 1e-6
    np.testing.assert_allclose(res.details["equilibrium_residual"], 0.0, atol=1e-9)
    # Eq. (21) in π coordinates is congruent to the object-coordinate Hessian
    assert res.ok == bool(np.min(np.linalg.eigvalsh(H)) > 0.0)


def test_position_condition_errors():
    pts, R = [[0.0, -R_HALF], [0.0, R_HALF]], [np.eye(2), -np.eye(2)]
    with pytest.raises(
        ConfigError, match=r"selection: expected 3 distinct component indices in 0..3"
    ):
        position_stiffness_condition(pts, R, [0, 2], [1.0, 1.0])
    with pytest.raises(ConfigError, match="selection"):
        position_stiffness_condition(pts, R, [0, 0, 3], [1.0, 1.0, 1.0])
    with pytest.raises(ConfigError, match="selection"):
        position_stiffness_condition(pts, R, [True, 2, 3], [1.0, 1.0, 1.0])
    with pytest.raises(
        RankDeficiencyError, match=r"selection: expected πW̃ of full rank 3 .* got rank 2"
    ):
        position_stiffness_condition(
            pts, R, [1, 3, 0], [1.0, 1.0, 1.0]
        )  # both y: no x-rotation balance
    with pytest.raises(GeometryError, match="internal_basis"):
        position_stiffness_condition(
            pts,
            R,
            [0, 2, 3],
            [1.0, 1.0, 1.0],
            eta=[1.0],
            internal_basis=[[1.0], [0.0], [0.0], [0.0]],
        )
    with pytest.raises(GeometryError, match="r: expected a positive object half-length"):
        planar_stiffness_condition(1.0, 1.0, 1.0, 1.0, 0.0)
    with pytest.raises(RankDeficiencyError, match="W: expected full row rank 6"):
        position_stiffness_condition(
            [[0.1, 0, 0], [-0.1, 0, 0]], [np.eye(3)] * 2, [0, 1, 2, 3, 4, 5], np.ones(6)
        )


def test_spatial_three_finger_grasp_with_orthonormal_basis():
    # three fingers 120° apart, frames with local z toward the centre; squeeze along the normals
    pts = np.array([[0.05 * np.cos(a), 0.05 * np.sin(a), 0.0] for a in (0.0, 2.1, 4.2)])
    R = []
    for p in pts:
        z = -p / np.linalg.norm(p)
        x = np.array([0.0, 0.0, 1.0])
        R.append(np.column_stack([x, np.cross(z, x), z]))
    W = grasp_map(pts, contact_rotations=R)
    N = grasp_map_null_space(W)
    normals = np.zeros(9)
    normals[[2, 5, 8]] = 1.0
    eta = N.T @ normals * 5.0  # 5 N inward at each finger
    sel = [0, 1, 3, 4, 6, 7]  # tangential components position-controlled
    res = position_stiffness_condition(
        pts, R, sel, np.full(6, 3000.0), eta=eta, mass=0.2, gravity=[0, 0, -9.81]
    )
    assert res.details["hessian_object"].shape == (6, 6)
    np.testing.assert_allclose(res.details["equilibrium_residual"], 0.0, atol=1e-9)
    assert res.ok
    # squeezing hard enough makes it fail, as in the planar case
    bad = position_stiffness_condition(
        pts, R, sel, np.full(6, 3000.0), eta=eta * 200, mass=0.2, gravity=[0, 0, -9.81]
    )
    assert not bad.ok and bad.margin < 0.0
