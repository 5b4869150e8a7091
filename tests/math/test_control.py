"""Tests of drake_coop.math.control (Abdallah Sec. II, VI; Eqs. 1, 2, 15, 17, 20–22)."""

import numpy as np
import pytest
from autodiff_check import ad_eval, fd_jac
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from drake_coop.errors import (
    ArgumentTypeError,
    ConfigError,
    GeometryError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math import closed_chain as cc
from drake_coop.math import control as ct
from drake_coop.math import grasp as gr

ATOL_EXACT = 1e-12
ATOL_ID = 1e-9  # identities through Cholesky / pseudo-inverses of well-conditioned matrices
ATOL_ROTVEC = 1e-9
ATOL_AD_FD = 1e-6

unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


def _ad():
    return pytest.importorskip("pydrake.autodiffutils")


def _skew(d):
    return np.array(
        [[0.0 * d[0], -d[2], d[1]], [d[2], 0.0 * d[0], -d[0]], [-d[1], d[0], 0.0 * d[0]]],
        dtype=d.dtype,
    )


def _exp_so3(d):
    """Rodrigues' formula, scalar-generic (series for small angles so AutoDiffXd works at 0)."""
    K = _skew(d)
    t2 = d @ d
    t2v = t2.value() if hasattr(t2, "value") else float(t2)
    if t2v < 1e-8:
        a, b = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        t = np.sqrt(t2)
        a, b = np.sin(t) / t, (1.0 - np.cos(t)) / t2
    return np.eye(3) + a * K + b * (K @ K)


rotvecs = arrays(float, (3,), elements=st.floats(-2.0, 2.0))


# --------------------------------------------------------------------------- orientation error


@given(rotvecs, rotvecs)
def test_orientation_error_matches_scipy_rotvec(a, b):
    R_des = Rotation.from_rotvec(a).as_matrix()
    R = Rotation.from_rotvec(b).as_matrix()
    expected = Rotation.from_matrix(R @ R_des.T).as_rotvec()
    assume(np.linalg.norm(expected) < np.pi - 1e-6)
    np.testing.assert_allclose(ct.orientation_error(R, R_des), expected, atol=ATOL_ROTVEC)


@pytest.mark.parametrize(
    "angle", [0.0, 1e-9, 1e-7, 1e-3, 0.5, np.pi / 2, 2.0, 3.0, np.pi - 1e-6, np.pi - 1e-9, np.pi]
)
def test_orientation_error_is_the_log_over_the_whole_range(angle):
    rng = np.random.default_rng(int(angle * 1e3) % 1000)
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    R_des = Rotation.from_rotvec(rng.uniform(-2, 2, 3)).as_matrix()
    R_err = Rotation.from_rotvec(angle * axis).as_matrix()
    e = ct.orientation_error(R_err @ R_des, R_des)
    assert np.linalg.norm(e) == pytest.approx(angle, abs=1e-8)
    np.testing.assert_allclose(Rotation.from_rotvec(e).as_matrix(), R_err, atol=1e-8)
    if angle < np.pi - 1e-6:
        np.testing.assert_allclose(e, angle * axis, atol=1e-8)


def test_orientation_error_convention_desired_to_actual():
    R_des = Rotation.from_euler("x", 90, degrees=True).as_matrix()
    R = (
        Rotation.from_euler("z", 0.1).as_matrix() @ R_des
    )  # actual = desired turned +0.1 rad about world z
    np.testing.assert_allclose(ct.orientation_error(R, R_des), [0.0, 0.0, 0.1], atol=ATOL_EXACT)
    dy = ct.pose_error([1.0, 2.0, 3.0], R, [0.5, 2.0, 3.5], R_des)
    np.testing.assert_allclose(dy, [0.5, 0.0, -0.5, 0.0, 0.0, 0.1], atol=ATOL_EXACT)


def test_orientation_error_autodiff_at_zero_is_identity():
    ad = _ad()
    R_des = Rotation.from_rotvec([0.3, -1.2, 0.4]).as_matrix()
    d = ad.InitializeAutoDiff(np.zeros(3)).ravel()
    e = ct.orientation_error(_exp_so3(d) @ R_des, R_des)
    assert all(np.isfinite(x.derivatives()).all() for x in e)
    np.testing.assert_allclose(ad.ExtractValue(e).ravel(), 0.0, atol=ATOL_EXACT)
    np.testing.assert_allclose(ad.ExtractGradient(e), np.eye(3), atol=ATOL_EXACT)
    # Also with respect to the desired orientation: Δy moves opposite to a desired rotation.
    e = ct.orientation_error(R_des, _exp_so3(d) @ R_des)
    np.testing.assert_allclose(ad.ExtractGradient(e), -np.eye(3), atol=ATOL_EXACT)


@pytest.mark.parametrize(
    "d0",
    [
        [1e-8, -2e-8, 5e-9],
        [1e-4, 2e-4, -1e-4],
        [0.3, -0.4, 0.2],
        [1.5, 1.2, -0.5],
        [2.5, -1.0, 1.0],
    ],
)
def test_orientation_error_autodiff_matches_finite_differences(d0):
    R_des = Rotation.from_rotvec([0.1, 0.2, -0.3]).as_matrix()
    f = lambda d: ct.orientation_error(_exp_so3(d) @ R_des, R_des)  # noqa: E731
    val, grad = ad_eval(f, np.asarray(d0))
    np.testing.assert_allclose(val, f(np.asarray(d0)), atol=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(f, np.asarray(d0)), atol=ATOL_AD_FD)


def test_orientation_error_rejects_non_rotations():
    with pytest.raises(GeometryError, match=r"R: expected a rotation matrix .*got 0.364"):
        ct.orientation_error(1.1 * np.eye(3), np.eye(3))
    with pytest.raises(
        GeometryError, match=r"R_des: expected a proper rotation \(det = \+1\), got det = -1"
    ):
        ct.orientation_error(np.eye(3), np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ShapeError, match=r"R: expected shape \(3, 3\)"):
        ct.orientation_error(np.eye(4), np.eye(3))


# --------------------------------------------------------------------------- gains


def test_object_gains_forms_and_table_ii():
    g = ct.ObjectImpedanceGains.table_ii()
    np.testing.assert_array_equal(g.inertia, np.eye(6))
    np.testing.assert_array_equal(np.diag(g.damping), [30, 30, 30, 3, 3, 3])
    np.testing.assert_array_equal(np.diag(g.stiffness), [200, 200, 200, 5, 5, 5])
    full = np.diag([1.0, 2, 3, 4, 5, 6]) + 0.1
    g2 = ct.ObjectImpedanceGains(full.tolist(), 0.0, [1, 2, 3, 0, 0, 0])
    np.testing.assert_allclose(g2.inertia_inv @ full, np.eye(6), atol=ATOL_ID)
    assert g2.damping.dtype == float and not g2.stiffness.flags.writeable
    again = ct.ObjectImpedanceGains.from_dict(g2.to_dict())
    np.testing.assert_array_equal(again.stiffness, g2.stiffness)


def test_gains_from_yaml_plain_lists():
    yaml = pytest.importorskip("yaml")
    data = yaml.safe_load("""
object: {inertia: 1.0, damping: [30, 30, 30, 3, 3, 3], stiffness: [200, 200, 200, 5, 5, 5]}
joint: {inertia: M, damping: 20.0, stiffness: [600, 0, 0, 0, 0, 0, 0, 0, 600, 0, 0, 0, 0, 0]}
""")
    o = ct.ObjectImpedanceGains.from_dict(data["object"])
    j = ct.JointImpedanceGains.from_dict(data["joint"])
    ref_o, ref_j = ct.ObjectImpedanceGains.table_ii(), ct.JointImpedanceGains.table_ii()
    np.testing.assert_array_equal(o.damping, ref_o.damping)
    assert j.uses_mass_matrix and j.num_joints == 14 and j.inertia_inv is None
    np.testing.assert_array_equal(j.stiffness, ref_j.stiffness)
    np.testing.assert_array_equal(j.damping, 20.0 * np.eye(14))
    assert (
        ref_j.stiffness[0, 0] == ref_j.stiffness[8, 8] == 600.0
        and np.count_nonzero(ref_j.stiffness) == 2
    )


def test_gain_errors_name_the_field():
    with pytest.raises(
        ConfigError, match="ObjectImpedanceGains.inertia: expected a positive definite"
    ):
        ct.ObjectImpedanceGains([1, 1, 1, 1, 1, 0], 1.0, 1.0)
    with pytest.raises(
        ConfigError, match="ObjectImpedanceGains.damping: expected a positive semidefinite"
    ):
        ct.ObjectImpedanceGains(1.0, -1.0, 1.0)
    with pytest.raises(
        ConfigError, match="ObjectImpedanceGains.stiffness: expected a symmetric matrix"
    ):
        ct.ObjectImpedanceGains(1.0, 1.0, np.eye(6) + np.triu(np.ones((6, 6)), 1))
    with pytest.raises(
        ConfigError, match=r"ObjectImpedanceGains.stiffness: expected shape \(6,\), got \(5,\)"
    ):
        ct.ObjectImpedanceGains(1.0, 1.0, [1, 2, 3, 4, 5])
    with pytest.raises(ConfigError, match="ObjectImpedanceGains.damping: expected a number"):
        ct.ObjectImpedanceGains(1.0, "lots", 1.0)
    with pytest.raises(
        ConfigError, match=r"unknown key\(s\) 'stifness'; valid keys are 'inertia', 'damping'"
    ):
        ct.ObjectImpedanceGains.from_dict({"inertia": 1, "damping": 1, "stifness": 1})
    with pytest.raises(ConfigError, match=r"missing key\(s\) 'stiffness'"):
        ct.ObjectImpedanceGains.from_dict({"inertia": 1, "damping": 1})
    with pytest.raises(ConfigError, match="JointImpedanceGains.inertia: expected 'M'"):
        ct.JointImpedanceGains("mass", 1.0, 1.0, 3)
    with pytest.raises(ConfigError, match="JointImpedanceGains.num_joints: required"):
        ct.JointImpedanceGains("M", 1.0, 1.0)
    with pytest.raises(ConfigError, match="JointImpedanceGains.stiffness: expected size 3 .*got 4"):
        ct.JointImpedanceGains("M", [1, 1, 1], [1, 1, 1, 1])
    with pytest.raises(
        ConfigError, match="JointImpedanceGains.num_joints: expected a positive integer"
    ):
        ct.JointImpedanceGains("M", 1.0, 1.0, 0)
    with pytest.raises(
        ConfigError, match="JointImpedanceGains.inertia: expected a positive definite"
    ):
        ct.JointImpedanceGains(-np.eye(2), 1.0, 1.0)


# --------------------------------------------------------------------------- impedance laws


@given(arrays(float, (4, 6), elements=st.floats(-10, 10)))
def test_object_impedance_acceleration_solves_eq1(v):
    F, F_des, ydot, dy = v
    A = np.arange(36.0).reshape(6, 6) / 36.0
    g = ct.ObjectImpedanceGains(A @ A.T + np.eye(6), [30] * 3 + [3] * 3, [200] * 3 + [5] * 3)
    ydd = ct.object_impedance_acceleration(F, F_des, ydot, dy, g)
    np.testing.assert_allclose(
        g.inertia @ ydd + g.damping @ ydot + g.stiffness @ dy, F - F_des, atol=ATOL_ID * 100
    )


def test_joint_impedance_acceleration_with_mass_matrix_and_without_contact_torque():
    rng = np.random.default_rng(3)
    n = 5
    A = rng.standard_normal((n, n))
    M = A @ A.T + n * np.eye(n)
    tau_f, qdot, dq = rng.standard_normal((3, n))
    g = ct.JointImpedanceGains("M", 20.0, [600, 0, 0, 0, 10], n)
    qdd = ct.joint_impedance_acceleration(tau_f, qdot, dq, g, M)
    np.testing.assert_allclose(M @ qdd + g.damping @ qdot + g.stiffness @ dq, tau_f, atol=ATOL_ID)
    qdd0 = ct.joint_impedance_acceleration(None, qdot, dq, g, M, include_contact_torque=False)
    np.testing.assert_allclose(M @ qdd0 + g.damping @ qdot + g.stiffness @ dq, 0.0, atol=ATOL_ID)
    g2 = ct.JointImpedanceGains(np.diag([1.0, 2, 3, 4, 5]), 1.0, 0.0)
    np.testing.assert_allclose(
        ct.joint_impedance_acceleration(tau_f, qdot, dq, g2),
        (tau_f - qdot) / [1, 2, 3, 4, 5],
        atol=ATOL_ID,
    )
    with pytest.raises(ConfigError, match="M: required because JointImpedanceGains.inertia is 'M'"):
        ct.joint_impedance_acceleration(tau_f, qdot, dq, g)
    with pytest.raises(NotPositiveDefiniteError, match="M: expected a positive definite matrix"):
        ct.joint_impedance_acceleration(tau_f, qdot, dq, g, -M)
    with pytest.raises(
        ArgumentTypeError, match="gains: expected JointImpedanceGains, got ObjectImpedanceGains"
    ):
        ct.joint_impedance_acceleration(tau_f, qdot, dq, ct.ObjectImpedanceGains.table_ii(), M)
    with pytest.raises(ShapeError, match=r"qdot: expected shape \(5,\), got \(4,\)"):
        ct.joint_impedance_acceleration(tau_f, qdot[:4], dq, g, M)


# --------------------------------------------------------------------------- projectors


def _spd(rng, n):
    A = rng.standard_normal((n, n))
    return A @ A.T + np.eye(n)


@given(st.integers(1, 8), st.integers(1, 6), st.integers(0, 2**32 - 1))
def test_projector_properties(r, extra, seed):
    rng = np.random.default_rng(seed)
    n = r + extra
    J = rng.standard_normal((r, n))
    assume(np.linalg.svd(J, compute_uv=False)[-1] > 1e-2)
    M = _spd(rng, n)
    Jp, N = ct.null_space_projector(J)
    np.testing.assert_allclose(Jp, np.linalg.pinv(J), atol=ATOL_ID * np.linalg.cond(J))
    np.testing.assert_allclose(N, N.T, atol=ATOL_ID)
    for Jinv, P in (ct.null_space_projector(J), ct.null_space_projector(J, weight=M)):
        tol = ATOL_ID * np.linalg.cond(J) ** 2 * np.linalg.cond(M)
        np.testing.assert_allclose(J @ Jinv, np.eye(r), atol=tol)
        np.testing.assert_allclose(P @ P, P, atol=tol)
        np.testing.assert_allclose(J @ P, 0.0, atol=tol)
        assert np.linalg.matrix_rank(P, tol=1e-6) == n - r
    Jsharp, Nm = ct.null_space_projector(J, weight=M)
    tol = ATOL_ID * np.linalg.cond(J) ** 2 * np.linalg.cond(M)
    np.testing.assert_allclose(
        J @ np.linalg.solve(M, Nm.T), 0.0, atol=tol
    )  # dynamic consistency Ĵ M⁻¹ Nᵀ = 0
    np.testing.assert_allclose(M @ Nm, Nm.T @ M, atol=tol * np.abs(M).max())
    Minv = np.linalg.inv(M)
    np.testing.assert_allclose(Jsharp, Minv @ J.T @ np.linalg.inv(J @ Minv @ J.T), atol=tol)


def test_damped_projector_and_errors():
    rng = np.random.default_rng(4)
    J = rng.standard_normal((3, 5))
    M = _spd(rng, 5)
    lam = 0.3
    Jp, _ = ct.null_space_projector(J, damping=lam)
    np.testing.assert_allclose(Jp, J.T @ np.linalg.inv(J @ J.T + lam**2 * np.eye(3)), atol=ATOL_ID)
    Jp, _ = ct.null_space_projector(J, weight=M, damping=lam)
    Minv = np.linalg.inv(M)
    np.testing.assert_allclose(
        Jp, Minv @ J.T @ np.linalg.inv(J @ Minv @ J.T + lam**2 * np.eye(3)), atol=ATOL_ID
    )
    singular = np.vstack([J[:2], J[0]])
    with pytest.raises(RankDeficiencyError, match="J_hat: expected full row rank 3, got rank 2"):
        ct.null_space_projector(singular)
    with pytest.raises(RankDeficiencyError, match="J_hat: expected full row rank 3, got rank 2"):
        ct.null_space_projector(singular, weight=M)
    ct.null_space_projector(singular, damping=0.1)  # damped least squares tolerates it
    with pytest.raises(NotPositiveDefiniteError, match="weight: expected a positive definite"):
        ct.null_space_projector(J, weight=-M)
    with pytest.raises(ConfigError, match="damping: expected >= 0.0, got -0.1"):
        ct.null_space_projector(J, damping=-0.1)
    with pytest.raises(ShapeError, match=r"weight: expected shape \(5, 5\)"):
        ct.null_space_projector(J, weight=np.eye(4))


# --------------------------------------------------------------------------- q̈*


def _closed_chain(rng, grasp, task, nq):
    n = 2 if grasp == "hand" else 3
    r = rng.uniform(-0.5, 0.5, (n, 3))
    G = gr.grasp_matrix(r, grasp)
    h = gr.velocity_product(rng.uniform(-1, 1, 3), r, grasp, a_rel=rng.uniform(-1, 1, (n, 3)))
    J = rng.standard_normal((G.shape[0], nq))
    E = cc.explicit_annihilator(r, grasp, task)
    return cc.closed_chain_quantities(E, J, rng.standard_normal(G.shape[0]), G, task, h)


@given(
    st.sampled_from(["hand", "finger"]),
    st.sampled_from(["pose", "position", "orientation"]),
    st.booleans(),
    st.integers(0, 2**32 - 1),
)
def test_commanded_acceleration_achieves_the_closed_chain_task(grasp, task, weighted, seed):
    rng = np.random.default_rng(seed)
    nq = 14
    q = _closed_chain(rng, grasp, task, nq)
    assume(np.linalg.svd(q.J_hat, compute_uv=False)[-1] > 1e-2)
    M = _spd(rng, nq) if weighted else None
    ydd, qns, qdot = rng.standard_normal(6), rng.standard_normal(nq), rng.standard_normal(nq)
    out = ct.commanded_joint_acceleration(q, qdot, ydd, qns, weight=M)
    tol = ATOL_ID * np.linalg.cond(q.J_hat) ** 2 * (np.linalg.cond(M) if weighted else 1.0)
    np.testing.assert_allclose(
        q.J_hat @ out.qdd + q.Jdot_qdot_hat, q.G_hat @ ydd + q.h_hat, atol=tol
    )
    np.testing.assert_allclose(out.qdd, out.qdd_task + out.qdd_null, atol=ATOL_EXACT)
    np.testing.assert_allclose(q.J_hat @ out.qdd_null, 0.0, atol=tol)
    np.testing.assert_allclose(out.qdd_null, out.N @ qns, atol=ATOL_EXACT)
    if not weighted:  # Eq. (21): the minimum-norm task solution plus an orthogonal projection
        np.testing.assert_allclose(out.qdd_task @ out.qdd_null, 0.0, atol=tol * 10)


def test_commanded_acceleration_rejects_bad_inputs():
    q = _closed_chain(np.random.default_rng(1), "hand", "position", 14)
    with pytest.raises(ArgumentTypeError, match="closed_chain: expected ClosedChain"):
        ct.commanded_joint_acceleration((q.J_hat,), None, np.zeros(6), np.zeros(14))
    with pytest.raises(ShapeError, match=r"qdd_ns: expected shape \(14,\), got \(7,\)"):
        ct.commanded_joint_acceleration(q, None, np.zeros(6), np.zeros(7))
    with pytest.raises(ShapeError, match=r"qdot: expected shape \(14,\)"):
        ct.commanded_joint_acceleration(q, np.zeros(3), np.zeros(6), np.zeros(14))


@pytest.mark.parametrize("weighted", [False, True])
def test_commanded_acceleration_autodiff(weighted):
    rng = np.random.default_rng(12)
    nq = 11
    q0 = _closed_chain(rng, "hand", "position", nq)  # Ĵ is 9 × 11
    A = rng.standard_normal((nq, nq))
    dJ = rng.standard_normal(q0.J_hat.shape)
    x0 = np.concatenate([rng.standard_normal(6), rng.standard_normal(nq), [0.1, 0.2]])

    def qdd(x):
        J_hat = q0.J_hat + x[-2] * dJ
        q = cc.ClosedChain(J_hat, q0.Jdot_qdot_hat, q0.G_hat, q0.h_hat)
        M = (A + x[-1] * np.eye(nq)) @ (A + x[-1] * np.eye(nq)).T + np.eye(nq) if weighted else None
        return ct.commanded_joint_acceleration(q, None, x[:6], x[6 : 6 + nq], weight=M).qdd

    val, grad = ad_eval(qdd, x0)
    np.testing.assert_allclose(val, qdd(x0), atol=ATOL_ID)
    fd = fd_jac(qdd, x0)
    np.testing.assert_allclose(grad, fd, atol=ATOL_AD_FD * max(1.0, np.abs(fd).max()))


# --------------------------------------------------------------------------- dynamics


def test_inverse_dynamics_and_contact_torques():
    rng = np.random.default_rng(5)
    n, m = 7, 6
    M = _spd(rng, n)
    qdd, c, qdot = rng.standard_normal((3, n))
    J, f = rng.standard_normal((m, n)), rng.standard_normal(m)
    tau_f = ct.contact_joint_torques(J, f)
    np.testing.assert_allclose(tau_f, -J.T @ f, atol=ATOL_EXACT)
    # The manipulator feels −f: power of the reaction on the joints equals −f·(J q̇).
    assert tau_f @ qdot == pytest.approx(-f @ (J @ qdot), abs=1e-10)
    tau = ct.inverse_dynamics_torque(M, qdd, c, tau_f)
    np.testing.assert_allclose(M @ qdd + c - tau_f, tau, atol=ATOL_EXACT)  # Eq. (16) with q̈ = q̈*
    with pytest.raises(ShapeError, match=r"c: expected shape \(7,\), got \(6,\)"):
        ct.inverse_dynamics_torque(M, qdd, c[:6], tau_f)
    with pytest.raises(ShapeError, match=r"f: expected shape \(6,\)"):
        ct.contact_joint_torques(J, f[:3])


# --------------------------------------------------------------------------- internal-force loop


def test_interaction_force_pi_law_and_sign():
    out = ct.interaction_force_pi(15.0, 20.0, 2.0, k_p=0.2, k_i=0.5)
    assert out.acceleration == pytest.approx(0.2 * 5.0 + 0.5 * 2.0, abs=ATOL_EXACT)
    assert out.integral_rate == pytest.approx(5.0, abs=ATOL_EXACT)
    assert (
        ct.interaction_force_pi(25.0, 20.0, 0.0, k_p=0.2, k_i=0.0).acceleration < 0.0
    )  # too much squeeze
    v = ct.interaction_force_pi([15.0, 25.0], [20.0, 20.0], [0.0, 0.0], k_p=0.2, k_i=0.0)
    np.testing.assert_allclose(v.acceleration, [1.0, -1.0], atol=ATOL_EXACT)


def test_interaction_force_pi_anti_windup():
    kw = dict(k_p=0.0, k_i=1.0, integral_limit=3.0)
    at_limit = ct.interaction_force_pi(
        [10.0, 30.0, 30.0, 10.0], [20.0, 20.0, 20.0, 20.0], [5.0, 5.0, -5.0, -5.0], **kw
    )
    np.testing.assert_allclose(at_limit.acceleration, [3.0, 3.0, -3.0, -3.0], atol=ATOL_EXACT)
    # Integration stops only while the error pushes further out.
    np.testing.assert_allclose(at_limit.integral_rate, [0.0, -10.0, 0.0, 10.0], atol=ATOL_EXACT)
    inside = ct.interaction_force_pi(10.0, 20.0, 1.0, **kw)
    assert inside.acceleration == pytest.approx(1.0) and inside.integral_rate == pytest.approx(10.0)
    with pytest.raises(ConfigError, match="k_p: expected >= 0.0, got -1.0"):
        ct.interaction_force_pi(1.0, 2.0, 0.0, k_p=-1.0, k_i=0.0)
    with pytest.raises(ConfigError, match="integral_limit: expected >= 0.0"):
        ct.interaction_force_pi(1.0, 2.0, 0.0, k_p=1.0, k_i=0.0, integral_limit=-1.0)
    with pytest.raises(ShapeError, match="f_ref: expected the shape of f_ij"):
        ct.interaction_force_pi([1.0, 2.0], [2.0], [0.0, 0.0], k_p=1.0, k_i=0.0)


@pytest.mark.parametrize("xi0", [1.0, 5.0])
def test_interaction_force_pi_autodiff(xi0):
    kw = dict(k_p=0.2, k_i=0.7, integral_limit=3.0)

    def f(x):
        out = ct.interaction_force_pi(x[0], x[1], x[2], **kw)
        return np.array(
            [out.acceleration, out.integral_rate], dtype=object if x.dtype == object else float
        )

    x0 = np.array([15.0, 20.0, xi0])
    val, grad = ad_eval(f, x0)
    np.testing.assert_allclose(val, f(x0), atol=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(f, x0), atol=ATOL_AD_FD)
    ki_eff = 0.7 if xi0 < 3.0 else 0.0  # clamped integral has no derivative
    np.testing.assert_allclose(grad[0], [-0.2, 0.2, ki_eff], atol=ATOL_EXACT)


@given(arrays(float, (3, 3), elements=unit), arrays(float, (3,), elements=st.floats(-5, 5)))
def test_relative_acceleration_command_is_an_internal_squeeze(r, a):
    assume(min(np.linalg.norm(r[i] - r[j]) for i, j in ((0, 1), (0, 2), (1, 2))) > 1e-2)
    pairs = [(0, 1), (0, 2), (1, 2)]
    a_rel = ct.relative_acceleration_command(r, pairs, a)
    expected = np.zeros((3, 3))
    for (i, j), ak in zip(pairs, a):
        u = (r[j] - r[i]) / np.linalg.norm(r[j] - r[i])
        expected[i] += ak * u
        expected[j] -= ak * u
        # a > 0 makes the contacts approach: d²|p_j − p_i|/dt² = (a_rel_j − a_rel_i)·u_ij = −2a.
        one = ct.relative_acceleration_command(r, [(i, j)], [ak])
        assert (one[j] - one[i]) @ u == pytest.approx(-2 * ak, abs=1e-10)
    np.testing.assert_allclose(a_rel, expected, atol=ATOL_ID)
    hand = np.hstack([a_rel, np.zeros((3, 3))]).ravel()
    np.testing.assert_allclose(
        gr.grasp_matrix(r, "hand").T @ hand, 0.0, atol=1e-9
    )  # no net wrench direction
    np.testing.assert_allclose(gr.grasp_matrix(r, "finger").T @ a_rel.ravel(), 0.0, atol=1e-9)


@given(
    arrays(float, (2, 3), elements=unit),
    arrays(float, (12,), elements=st.floats(-20, 20)),
    st.floats(0.0, 30.0),
    st.floats(-3.0, 3.0),
)
def test_internal_wrench_command_is_eq_15_along_u_and_a_relative_motion(p, f, f_ref, xi):
    assume(np.linalg.norm(p[1] - p[0]) > 1e-2)
    kw = dict(k_p=0.2, k_r=0.3, k_i=0.5, integral=xi, integral_limit=2.0)
    out = ct.internal_wrench_command(p[0], p[1], f[:6], f[6:], f_ref, **kw)
    u = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    # Along u_12: Eq. (15) exactly (interaction force, PI with anti-windup, relative acceleration).
    assert out.f_12 == pytest.approx(gr.interaction_force(f[:3], f[6:9], p[0], p[1]), abs=ATOL_ID)
    pi = ct.interaction_force_pi(out.f_12, f_ref, xi, k_p=0.2, k_i=0.5, integral_limit=2.0)
    assert out.integral_rate == pytest.approx(pi.integral_rate, abs=ATOL_ID)
    eq15 = ct.relative_acceleration_command(p, [(0, 1)], [pi.acceleration])
    np.testing.assert_allclose(out.a_rel @ u, eq15 @ u, atol=ATOL_ID)
    # Across u: the P law drives the shear (f_1 − f_2)_⟂ and the relative torque to zero.
    df = f[:3] - f[6:9]
    np.testing.assert_allclose(
        out.a_rel[0] - (out.a_rel[0] @ u) * u, -0.2 * (df - (df @ u) * u), atol=ATOL_ID
    )
    np.testing.assert_allclose(out.alpha_rel[0], -0.3 * (f[3:6] - f[9:]), atol=ATOL_ID)
    # Antisymmetric: a relative motion of the hands, the object task (their mean) is untouched.
    np.testing.assert_allclose(out.a_rel.sum(axis=0), 0.0, atol=ATOL_ID)
    np.testing.assert_allclose(out.alpha_rel.sum(axis=0), 0.0, atol=ATOL_ID)


def test_internal_wrench_command_sign_and_pure_squeeze():
    p1, p2 = np.array([0.2, 0.0, 0.0]), np.array([-0.2, 0.0, 0.0])
    u = np.array([-1.0, 0.0, 0.0])
    squeeze = np.r_[5.0 * u, 0, 0, 0]  # 10 N interaction force, no shear, no torque
    out = ct.internal_wrench_command(p1, p2, squeeze, -squeeze, 20.0, k_p=0.2, k_r=0.3)
    assert out.f_12 == pytest.approx(10.0, abs=ATOL_EXACT)
    # too little squeeze: the hands approach each other, d²|p2 − p1|/dt² = −2 k_P e
    assert (out.a_rel[1] - out.a_rel[0]) @ u == pytest.approx(-2 * 0.2 * 10.0, abs=ATOL_EXACT)
    np.testing.assert_allclose(out.alpha_rel, 0.0, atol=ATOL_EXACT)
    with pytest.raises(GeometryError, match="distinct contact points"):
        ct.internal_wrench_command(p1, p1, squeeze, -squeeze, 20.0, k_p=0.2, k_r=0.3)


@given(
    arrays(float, (2, 3), elements=unit),
    arrays(float, (3,), elements=st.floats(-2, 2)),
    arrays(float, (3,), elements=st.floats(-2, 2)),
)
def test_relative_velocity_damping_leaves_a_rigid_motion_alone(p, v_o, w):
    """Hands moving with the object as one rigid body (ω₁ = ω₂ = ω, v_i = v_O + ω × p_i) get no
    damping command: the terms act on the internal motion only."""
    assume(np.linalg.norm(p[1] - p[0]) > 1e-2)
    kw = dict(k_p=0.2, k_r=0.3)
    zero = np.zeros(6)
    V = [np.r_[v_o + np.cross(w, pi), w] for pi in p]
    off = ct.internal_wrench_command(p[0], p[1], zero, zero, 0.0, **kw)
    on = ct.internal_wrench_command(
        p[0], p[1], zero, zero, 0.0, twist_1=V[0], twist_2=V[1], k_v=7.0, k_w=3.0, **kw
    )
    np.testing.assert_allclose(on.a_rel, off.a_rel, atol=ATOL_ID)
    np.testing.assert_allclose(on.alpha_rel, off.alpha_rel, atol=ATOL_ID)


def test_relative_velocity_damping_opposes_shear_and_twist_rates_not_the_squeeze():
    p1, p2 = np.array([0.2, 0.0, 0.0]), np.array([-0.2, 0.0, 0.0])
    zero = np.zeros(6)
    kw = dict(k_p=0.2, k_r=0.3, k_v=7.0, k_w=3.0)

    def cmd(V1, V2):
        return ct.internal_wrench_command(p1, p2, zero, zero, 0.0, twist_1=V1, twist_2=V2, **kw)

    # hand 1 slides sideways (+y) relative to hand 2: a_rel₁ = −k_V Δv, hand 2 the opposite
    out = cmd(np.r_[0, 0.1, 0, 0, 0, 0], zero)
    np.testing.assert_allclose(out.a_rel, [[0, -0.7, 0], [0, 0.7, 0]], atol=ATOL_EXACT)
    # a relative twist about the bar's axis: α_rel₁ = −k_Ω (ω₁ − ω₂), no shear command
    out = cmd(np.r_[0, 0, 0, 0.2, 0, 0], zero)
    np.testing.assert_allclose(out.alpha_rel, [[-0.6, 0, 0], [0.6, 0, 0]], atol=ATOL_EXACT)
    np.testing.assert_allclose(out.a_rel, 0.0, atol=ATOL_EXACT)
    # the hands approaching along u₁₂: left to Eq. (15) (no damping on the squeeze)
    out = cmd(np.r_[-0.1, 0, 0, 0, 0, 0], np.r_[0.1, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(out.a_rel, 0.0, atol=ATOL_EXACT)
    with pytest.raises(ShapeError, match="twist_1, twist_2"):
        ct.internal_wrench_command(p1, p2, zero, zero, 0.0, **kw)


def test_relative_acceleration_command_errors():
    r = np.array([[0.0, 0, 0], [0.0, 0, 0], [1.0, 0, 0]])
    with pytest.raises(GeometryError, match="distinct contact points"):
        ct.relative_acceleration_command(r, [(0, 1)], [1.0])
    with pytest.raises(
        ShapeError, match=r"accelerations: expected 2 entries \(one per pair\), got 1"
    ):
        ct.relative_acceleration_command(r, [(0, 2), (1, 2)], [1.0])
    with pytest.raises(ArgumentTypeError, match="pairs: expected a sequence of"):
        ct.relative_acceleration_command(r, [0, 2], [1.0])


def test_internal_force_loop_feeds_h_and_q_ddot():
    """End to end: the PI output, through a_rel in h and Eq. (21), accelerates the hands toward
    each other."""
    rng = np.random.default_rng(21)
    r = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0]])
    G = gr.grasp_matrix(r, "hand")
    J = rng.standard_normal((12, 14))
    a = ct.interaction_force_pi(0.0, 20.0, 0.0, k_p=0.2, k_i=0.0).acceleration  # 4 m/s²
    a_rel = ct.relative_acceleration_command(r, [(0, 1)], [a])
    h = gr.velocity_product(np.zeros(3), r, "hand", a_rel=a_rel)
    q = cc.closed_chain_quantities(np.eye(12), J, np.zeros(12), G, "pose", h)
    out = ct.commanded_joint_acceleration(q, None, np.zeros(6), np.zeros(14))
    xdd = (J @ out.qdd).reshape(2, 6)
    np.testing.assert_allclose(
        xdd[0, :3], [-a, 0.0, 0.0], atol=ATOL_ID
    )  # contact 0 at +x moves toward −x
    np.testing.assert_allclose(xdd[1, :3], [a, 0.0, 0.0], atol=ATOL_ID)


# --------------------------------------------------------------------------- AutoDiff of the laws


def test_impedance_laws_autodiff():
    g_o = ct.ObjectImpedanceGains.table_ii()
    rng = np.random.default_rng(13)
    x0 = rng.standard_normal(24)

    def f(x):
        return ct.object_impedance_acceleration(x[:6], x[6:12], x[12:18], x[18:24], g_o)

    val, grad = ad_eval(f, x0)
    np.testing.assert_allclose(val, f(x0), atol=ATOL_EXACT)
    np.testing.assert_allclose(
        grad, np.hstack([np.eye(6), -np.eye(6), -g_o.damping, -g_o.stiffness]), atol=ATOL_EXACT
    )

    n = 4
    g_j = ct.JointImpedanceGains("M", 2.0, [5.0, 0.0, 1.0, 0.0])
    A = rng.standard_normal((n, n))
    x1 = rng.standard_normal(3 * n + 1)

    def fj(x):
        M = (A + x[-1] * np.eye(n)) @ (A + x[-1] * np.eye(n)).T + np.eye(n)
        return ct.joint_impedance_acceleration(x[:n], x[n : 2 * n], x[2 * n : 3 * n], g_j, M)

    val, grad = ad_eval(fj, x1)
    np.testing.assert_allclose(val, fj(x1), atol=ATOL_ID)
    np.testing.assert_allclose(grad, fd_jac(fj, x1), atol=ATOL_AD_FD)


def test_dynamics_and_relative_acceleration_autodiff():
    rng = np.random.default_rng(14)
    n, m = 4, 6
    J = rng.standard_normal((m, n))
    x0 = rng.standard_normal(n * n + 3 * n + m)

    def tau(x):
        M = x[: n * n].reshape(n, n)
        qdd, c, f = x[n * n : n * n + n], x[n * n + n : n * n + 2 * n], x[n * n + 3 * n :]
        return ct.inverse_dynamics_torque(M, qdd, c, ct.contact_joint_torques(J, f))

    val, grad = ad_eval(tau, x0)
    np.testing.assert_allclose(val, tau(x0), atol=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(tau, x0), atol=ATOL_AD_FD)

    x1 = np.concatenate([rng.uniform(-1, 1, 9), [0.7, -0.3]])

    def rel(x):
        return ct.relative_acceleration_command(x[:9].reshape(3, 3), [(0, 1), (2, 1)], x[9:])

    val, grad = ad_eval(rel, x1)
    np.testing.assert_allclose(val, rel(x1).ravel(), atol=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(rel, x1), atol=ATOL_AD_FD)
