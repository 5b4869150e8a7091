"""ObjectImpedanceLaw (the per-tick fused law) equals the composition of the public functions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from drake_coop.errors import ConfigError, NonFiniteError, ShapeError, UnknownNameError
from drake_coop.math.closed_chain import (
    annihilator,
    closed_chain_quantities,
    explicit_annihilator,
    task_selection,
)
from drake_coop.math.control import (
    JointImpedanceGains,
    ObjectImpedanceGains,
    commanded_joint_acceleration,
    contact_joint_torques,
    interaction_force_pi,
    internal_wrench_command,
    inverse_dynamics_torque,
    joint_impedance_acceleration,
    object_impedance_acceleration,
    pose_error,
    relative_acceleration_command,
)
from drake_coop.math.estimation import external_wrench_estimate, object_velocity_estimate
from drake_coop.math.grasp import grasp_matrix, interaction_forces, velocity_product
from drake_coop.math.object_impedance_law import ObjectImpedanceLaw
from drake_coop.math.pose import mean_rotation, rpy_to_rotation

RTOL = 1e-9
N = 14
G_VEC = np.array([0.0, 0.0, -9.81])


def _law(
    task="position", projector="dynamic", annihilator_="explicit", rng=None, offsets=None, **kw
):
    return ObjectImpedanceLaw(
        num_joints=N,
        task=task,
        object_gains=ObjectImpedanceGains.table_ii(),
        joint_gains=JointImpedanceGains.table_ii(N),
        projector=projector,
        annihilator=annihilator_,
        mass=2.0,
        gravity=G_VEC,
        grasp_offsets=offsets or [(np.array([0.0, 0, 0]), np.eye(3))] * 2,
        **kw,
    )


def _problem(seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((N, N))
    M = A @ A.T + N * np.eye(N)
    R_O = Rotation.random(random_state=seed).as_matrix()
    p_O = rng.standard_normal(3)
    r_obj = np.array([[0.2, 0, 0], [-0.2, 0, 0]]) + 0.05 * rng.standard_normal((2, 3))
    p = p_O + r_obj @ R_O.T
    R = np.array([R_O, R_O])
    return dict(
        rng=rng,
        M=M,
        c=rng.standard_normal(N),
        J=rng.standard_normal((12, N)),
        Jdv=rng.standard_normal(12),
        v=rng.standard_normal(N),
        q=rng.standard_normal(N),
        f=rng.standard_normal(12),
        p=p,
        R=R,
        p_O=p_O,
        R_O=R_O,
    )


@settings(max_examples=25)
@given(st.integers(0, 10_000))
def test_estimate_equals_eqs_18_19(seed):
    P = _problem(seed)
    law = _law()
    p_O, R_O, ydot, F = law.estimate(P["p"], P["R"], P["J"], P["v"], P["f"])
    np.testing.assert_allclose(p_O, P["p"].mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(R_O, mean_rotation(P["R"]), atol=1e-12)
    G = grasp_matrix(P["p"] - p_O, "hand")
    np.testing.assert_allclose(
        F, external_wrench_estimate(G, P["f"], mass=2.0, gravity=G_VEC), rtol=RTOL, atol=1e-12
    )
    np.testing.assert_allclose(
        ydot, object_velocity_estimate(G, P["J"], P["v"]), rtol=RTOL, atol=1e-12
    )


@settings(max_examples=25)
@given(
    st.integers(0, 10_000),
    st.sampled_from(["pose", "position", "orientation"]),
    st.sampled_from(["dynamic", "orthogonal"]),
    st.sampled_from(["explicit", "numeric"]),
)
def test_torque_equals_eqs_10_20_21_22(seed, task, projector, ann):
    P = _problem(seed)
    rng = P["rng"]
    law = _law(task, projector, ann)
    ydot, F, F_des = rng.standard_normal(6), rng.standard_normal(6), rng.standard_normal(6)
    x_des = np.r_[P["p_O"] + 0.01 * rng.standard_normal(3), rng.uniform(-0.5, 0.5, 3)]
    qdd_ns, a_rel = rng.standard_normal(N), rng.standard_normal((2, 6))
    tau = law.torque(
        P["M"],
        P["c"],
        P["J"],
        P["Jdv"],
        P["v"],
        P["f"],
        P["p"],
        P["p_O"],
        P["R_O"],
        ydot,
        F,
        x_des,
        F_des,
        qdd_ns,
        a_rel,
    )
    # the same law from the public functions
    r = P["p"] - P["p_O"]
    G = grasp_matrix(r, "hand")
    h = velocity_product(ydot[3:], r, "hand", a_rel=a_rel[:, :3], alpha_rel=a_rel[:, 3:])
    S = task_selection(task).S
    E = explicit_annihilator(r, "hand", task) if ann == "explicit" else annihilator(G, S)
    cc = closed_chain_quantities(E, P["J"], P["Jdv"], G, S, h)
    dy = pose_error(P["p_O"], P["R_O"], x_des[:3], rpy_to_rotation(x_des[3:]))
    ydd = object_impedance_acceleration(F, F_des, ydot, dy, ObjectImpedanceGains.table_ii())
    cmd = commanded_joint_acceleration(
        cc, P["v"], ydd, qdd_ns, weight=P["M"] if projector == "dynamic" else None
    )
    ref = inverse_dynamics_torque(P["M"], cmd.qdd, P["c"], contact_joint_torques(P["J"], P["f"]))
    np.testing.assert_allclose(tau, ref, rtol=1e-8, atol=1e-8 * np.abs(ref).max())


@settings(max_examples=25)
@given(st.integers(0, 10_000), st.booleans())
def test_null_space_and_interaction_equal_eqs_15_22(seed, with_tau_f):
    P = _problem(seed)
    law = _law(include_contact_torque=with_tau_f, k_i=0.3, integral_limit=2.0)
    q_ref = P["q"] + 0.1
    qdd = law.null_space_acceleration(P["M"], P["J"], P["v"], P["q"], q_ref, P["f"])
    ref = joint_impedance_acceleration(
        contact_joint_torques(P["J"], P["f"]),
        P["v"],
        P["q"] - q_ref,
        JointImpedanceGains.table_ii(N),
        P["M"],
        include_contact_torque=with_tau_f,
    )
    np.testing.assert_allclose(qdd, ref, rtol=RTOL, atol=1e-12)
    xi = np.array([2.5])  # beyond the clamp: exercises the anti-windup branch
    a_rel, fij, rate = law.interaction(P["p"], P["f"], [20.0], xi)
    f_ref = interaction_forces(P["f"], P["p"], "hand", [(0, 1)])
    np.testing.assert_allclose(fij, f_ref, rtol=RTOL)
    pi = interaction_force_pi(f_ref, [20.0], xi, k_p=0.2, k_i=0.3, integral_limit=2.0)
    np.testing.assert_allclose(rate, pi.integral_rate, atol=1e-12)
    np.testing.assert_allclose(
        a_rel[:, :3], relative_acceleration_command(P["p"], [(0, 1)], pi.acceleration), atol=1e-12
    )
    np.testing.assert_allclose(
        a_rel[:, 3:], 0.0
    )  # Eq. (15) as printed: no relative rotation command


@settings(max_examples=25)
@given(st.integers(0, 10_000), st.floats(-3.0, 3.0))
def test_interaction_on_all_components_equals_the_reference_law(seed, xi):
    P = _problem(seed)
    law = _law(internal_components="all", k_r=0.3, k_i=0.5, integral_limit=2.0, k_v=7.0, k_w=3.0)
    twists = np.random.default_rng(seed).normal(size=12)
    a_rel, fij, rate = law.interaction(P["p"], P["f"], [20.0], [xi], twists)
    ref = internal_wrench_command(
        P["p"][0],
        P["p"][1],
        P["f"][:6],
        P["f"][6:],
        20.0,
        k_p=0.2,
        k_r=0.3,
        k_i=0.5,
        integral=xi,
        integral_limit=2.0,
        twist_1=twists[:6],
        twist_2=twists[6:],
        k_v=7.0,
        k_w=3.0,
    )
    np.testing.assert_allclose(a_rel[:, :3], ref.a_rel, rtol=RTOL, atol=1e-12)
    np.testing.assert_allclose(a_rel[:, 3:], ref.alpha_rel, rtol=RTOL, atol=1e-12)
    np.testing.assert_allclose(fij, [ref.f_12], rtol=RTOL)
    np.testing.assert_allclose(rate, [ref.integral_rate], atol=1e-12)


def test_internal_loop_on_all_components_keeps_eq_15_along_u_and_opposes_shear_and_twist():
    P = _problem(21)
    law = _law(internal_components="all", k_r=0.3)
    squeeze = _law()
    p = P["p"]
    u = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    # a pure squeeze at the reference plus a shear s ⟂ u and a relative torque t
    s_vec = np.cross(u, [0.0, 0.0, 1.0])
    t_vec = np.array([0.3, -0.2, 0.1])
    f = np.r_[10 * u + s_vec, t_vec, -10 * u - s_vec, -t_vec]
    a_all, fij, _ = law.interaction(p, f, [20.0], [0.0])
    a_sq, _, _ = squeeze.interaction(p, f, [20.0], [0.0])
    np.testing.assert_allclose(fij, [20.0], atol=1e-12)
    np.testing.assert_allclose(a_all[:, :3] @ u, a_sq[:, :3] @ u, atol=1e-12)  # Eq. (15) along u
    np.testing.assert_allclose(a_all[0, :3], -0.2 * 2 * s_vec, atol=1e-12)  # k_P (0 − (f1 − f2)_⊥)
    np.testing.assert_allclose(a_all[0, 3:], -0.3 * 2 * t_vec, atol=1e-12)
    np.testing.assert_allclose(a_all[0] + a_all[1], 0.0, atol=1e-12)  # a relative (internal) motion


def test_torque_realizes_the_closed_chain_task():
    """Independent check: the commanded q̈* satisfies Ĵq̈* + Ĵ̇q̇ = Ĝÿ* + ĥ (Eq. 11), read back
    from τ."""
    P = _problem(7)
    law = _law("position")
    rng = P["rng"]
    ydot, F = rng.standard_normal(6), rng.standard_normal(6)
    x_des, qdd_ns, a_rel = np.r_[P["p_O"], 0.1, 0.2, 0.3], rng.standard_normal(N), np.zeros((2, 6))
    tau = law.torque(
        P["M"],
        P["c"],
        P["J"],
        P["Jdv"],
        P["v"],
        P["f"],
        P["p"],
        P["p_O"],
        P["R_O"],
        ydot,
        F,
        x_des,
        np.zeros(6),
        qdd_ns,
        a_rel,
    )
    qdd = np.linalg.solve(P["M"], tau - P["c"] - P["J"].T @ P["f"])
    r = P["p"] - P["p_O"]
    E = explicit_annihilator(r, "hand", "position")
    G = grasp_matrix(r, "hand")
    ydd = law._ydd(P["p_O"], P["R_O"], ydot, F, x_des, np.zeros(6))
    S = task_selection("position").S
    lhs = E @ P["J"] @ qdd + E @ P["Jdv"]
    rhs = E @ G @ np.linalg.pinv(S) @ S @ ydd + E @ velocity_product(ydot[3:], r, "hand")
    np.testing.assert_allclose(lhs, rhs, rtol=1e-8, atol=1e-9)


def test_configuration_errors_are_clear():
    with pytest.raises(UnknownNameError, match="projector"):
        _law(projector="oblique")
    with pytest.raises(ShapeError, match="joint_gains: expected 7 joints, got 14"):
        ObjectImpedanceLaw(
            num_joints=7,
            object_gains=ObjectImpedanceGains.table_ii(),
            joint_gains=JointImpedanceGains.table_ii(14),
            mass=1.0,
            gravity=G_VEC,
            grasp_offsets=[(np.zeros(3), np.eye(3))] * 2,
        )
    with pytest.raises(ConfigError, match="no closed form"):
        ObjectImpedanceLaw(
            num_joints=N,
            num_contacts=3,
            object_gains=ObjectImpedanceGains.table_ii(),
            joint_gains=JointImpedanceGains.table_ii(N),
            mass=1.0,
            gravity=G_VEC,
            grasp_offsets=[(np.zeros(3), np.eye(3))] * 3,
            pairs=[(0, 1)],
        )


def test_non_finite_results_are_errors_not_nan():
    P = _problem(3)
    law = _law()
    f = P["f"].copy()
    f[0] = np.inf
    with pytest.raises(NonFiniteError, match="F"):
        law.estimate(P["p"], P["R"], P["J"], P["v"], f)


def test_autodiff_torque_matches_float_and_finite_differences():
    ad = pytest.importorskip("pydrake.autodiffutils")
    P = _problem(11)
    law = _law("position")
    rng = P["rng"]
    ydot, F = rng.standard_normal(6), rng.standard_normal(6)
    x_des, a_rel = np.r_[P["p_O"], 0.1, 0.2, 0.3], np.zeros((2, 6))
    v0 = P["v"]

    def tau(v):
        return law.torque(
            P["M"],
            P["c"],
            P["J"],
            P["Jdv"],
            v,
            P["f"],
            P["p"],
            P["p_O"],
            P["R_O"],
            ydot,
            F,
            x_des,
            np.zeros(6),
            v,
            a_rel,
        )

    v_ad = ad.InitializeAutoDiff(v0).ravel()
    t_ad = tau(v_ad)
    np.testing.assert_allclose([e.value() for e in t_ad], tau(v0), rtol=1e-12)
    D = np.vstack([e.derivatives() for e in t_ad])
    eps = 1e-6
    D_fd = np.column_stack([(tau(v0 + eps * e) - tau(v0 - eps * e)) / (2 * eps) for e in np.eye(N)])
    np.testing.assert_allclose(D, D_fd, rtol=1e-6, atol=1e-6)
