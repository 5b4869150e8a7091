"""Szewczyk's per-arm law and reference planner against the paper's equations, independently."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from drake_coop.errors import ConfigError, RankDeficiencyError
from drake_coop.math.distributed import TargetImpedance, grasp_map
from drake_coop.math.distributed_planner import (
    ArmImpedanceLaw,
    DistributedReferencePlanner,
    check_force_selection,
    measured_internal_force,
    rot2,
)
from drake_coop.math.fast.distributed import plan_two_contacts, planner_params

RTOL = 1e-9
RTOL_FAST = 1e-10  # compiled kernels against the numpy law (the fast-path issue)
R_BOX = 0.075  # [m] Szewczyk Sec. 5: half-length of the box
TABLE_I = [
    TargetImpedance([45.0, 45.0], [1260.0, 1930.0], [18900.0, 6200.0]),
    TargetImpedance([50.0, 50.0], [85.0, 170.0], [5400.0, 6100.0]),
]


def _planner(mode="object", k_c=0.0):
    return DistributedReferencePlanner(
        contact_points=[[0.0, -R_BOX], [0.0, R_BOX]],
        object_mass=0.5,
        object_inertia=1.04e-3,
        impedances=TABLE_I,
        frame_mode=mode,
        frame_offsets=[0.0, np.pi],
        contact_stiffness=k_c,
    )


@settings(max_examples=30)
@given(st.integers(0, 10_000), st.floats(0.0, 0.02))
def test_arm_law_closes_the_target_impedance_with_the_force_loop(seed, k_f):
    """Plugging τ into the arm dynamics M q̈ + c = τ − JᵀF gives −F = M(Ẍ − X̃̈) + B(Ẋ − X̃̇') + K(X
    − X̃')
    with the target gains rotated to the contact frame and X̃' = X̃ + Rδ, X̃̇' = X̃̇ + Rδ̇ (Eq. 8,
    Fig. 8)."""
    rng = np.random.default_rng(seed)
    n = 2
    A = rng.standard_normal((n, n))
    M = A @ A.T + np.eye(n)
    c, J, Jdv = (
        rng.standard_normal(n),
        rng.standard_normal((2, n)) + 2 * np.eye(2),
        rng.standard_normal(2),
    )
    X, Xd, F = rng.standard_normal(2), rng.standard_normal(2), rng.standard_normal(2)
    ref = np.r_[rng.standard_normal(6), rng.uniform(-np.pi, np.pi)]
    F_des, delta = rng.standard_normal(2), rng.standard_normal(2)
    imp = TargetImpedance([40.0, 55.0], [300.0, 900.0], [5000.0, 7000.0])
    law = ArmImpedanceLaw(impedance=imp, force_gains=[0.0, k_f])
    tau, delta_dot = law.step(M, c, J, Jdv, X, Xd, F, ref, F_des, delta)
    qdd = np.linalg.solve(M, tau - c - J.T @ F)
    Xdd = J @ qdd + Jdv
    R = rot2(ref[6])
    np.testing.assert_allclose(delta_dot, [0.0, k_f * (F_des[1] - (R.T @ F)[1])], atol=1e-12)
    Xr, Xdr = ref[0:2] + R @ delta, ref[2:4] + R @ delta_dot
    D = lambda v: R @ np.diag(v) @ R.T  # noqa: E731
    residual = (
        D(imp.mass) @ (Xdd - ref[4:6])
        + D(imp.damping) @ (Xd - Xdr)
        + D(imp.stiffness) @ (X - Xr)
        + F
    )
    np.testing.assert_allclose(residual, 0.0, atol=1e-8 * (1 + np.abs(F).max() + 1e4))


def test_planner_at_rest_in_object_frames_matches_eq_38_and_the_static_filter():
    planner = _planner("object", k_c=1e5)
    x_des = np.zeros(9)
    F_base, r = planner.contact_forces(x_des, 12.0, np.zeros(3))
    np.testing.assert_allclose(F_base, [[0.0, 12.0], [0.0, -12.0]], atol=1e-12)  # a pure squeeze
    x_plus = np.array([0.0, 12.0 / 6200.0, 0.0, 12.0 / 6100.0])  # the static value F̃/K
    refs, F_c, rate, phis = planner.plan(x_des, 12.0, np.zeros(3), x_plus)
    np.testing.assert_allclose(phis, [0.0, np.pi])
    np.testing.assert_allclose(
        F_c, [[0.0, 12.0], [0.0, 12.0]], atol=1e-12
    )  # Ñ = (0, 1, 0, 1) in contact frames
    np.testing.assert_allclose(rate, 0.0, atol=1e-12)
    # X̃ = X̃ₐ + R(F̃/K + F̃/k_c): contact 1 pushed toward +y, contact 2 toward −y
    np.testing.assert_allclose(refs[0, :2], [0.0, -R_BOX + 12 / 6200 + 12 / 1e5], atol=1e-12)
    np.testing.assert_allclose(refs[1, :2], [0.0, R_BOX - 12 / 6100 - 12 / 1e5], atol=1e-12)
    # the contact-frame grasp map is Eq. (38) at θ = 0
    W = planner.grasp_map_contact(0.0, phis)
    np.testing.assert_allclose(W, [[1, 0, -1, 0], [0, 1, 0, -1], [R_BOX, 0, R_BOX, 0]], atol=1e-12)


@settings(max_examples=30)
@given(st.integers(0, 10_000), st.sampled_from(["object", "force"]))
def test_desired_forces_produce_the_planned_object_wrench_and_internal_load(seed, mode):
    rng = np.random.default_rng(seed)
    planner = _planner(mode)
    x_des = rng.standard_normal(9) * [0.1, 0.1, 0.5, 0.2, 0.2, 1, 1, 1, 3]
    F_ext = rng.standard_normal(3)
    F_base, r = planner.contact_forces(x_des, 12.0, F_ext)
    W = grasp_map(r, planar=True)
    np.testing.assert_allclose(
        W @ F_base.ravel(), planner.Lambda_o @ x_des[6:9] - F_ext, atol=1e-10
    )  # Eq. (2)
    assert measured_internal_force(F_base, r) == pytest.approx(12.0, abs=1e-9)
    refs, F_c, _, phis = planner.plan(x_des, 12.0, F_ext, np.zeros(4))
    for i in range(2):
        np.testing.assert_allclose(rot2(phis[i]) @ F_c[i], F_base[i], atol=1e-12)
        if mode == "force":  # the frame's y axis is along F̃ⁱ (Sec. 6)
            assert abs(F_c[i][0]) < 1e-9 and F_c[i][1] > 0


def test_accompanying_trajectory_is_the_rigid_contact_point_motion():
    """Eq. (11) and its derivatives against finite differences of X° + R(θ) rⁱ along a path."""
    planner = _planner("object")

    def x_of(t):
        p = np.array([0.1 * np.sin(t), 0.05 * t * t, 0.3 * np.sin(2 * t)])
        v = np.array([0.1 * np.cos(t), 0.1 * t, 0.6 * np.cos(2 * t)])
        a = np.array([-0.1 * np.sin(t), 0.1, -1.2 * np.sin(2 * t)])
        return np.r_[p, v, a]

    t = 0.7
    refs, _, rate, phis = planner.plan(x_of(t), 0.0, np.zeros(3), np.zeros(4))
    for i in range(2):
        pos = lambda s, i=i: planner.plan(x_of(s), 0.0, np.zeros(3), np.zeros(4))[0][i, :2]  # noqa: E731
        h = 1e-5
        # X̃̇ also carries the Eq. (14) filter's rate R(φ)Ẋ₊ (here the state is held at zero)
        vel = (pos(t + h) - pos(t - h)) / (2 * h) + rot2(phis[i]) @ rate[2 * i : 2 * i + 2]
        np.testing.assert_allclose(refs[i, 2:4], vel, rtol=1e-6, atol=1e-9)
        h = 1e-3  # second differences: O(h²) truncation, roundoff ~ε/h²
        acc = (
            -pos(t + 2 * h) + 16 * pos(t + h) - 30 * pos(t) + 16 * pos(t - h) - pos(t - 2 * h)
        ) / (12 * h * h)
        np.testing.assert_allclose(refs[i, 4:6], acc, rtol=1e-6, atol=1e-8)


def test_reference_velocity_carries_the_rotating_frame_term_with_a_deflected_filter():
    """X̃̇ⁱ = X̃̇ₐⁱ + R(φ)X̃̇₊ⁱ + φ̇ ẑ×R(φ)(X̃₊ⁱ + F̃ⁱ_c/k_c) against a finite difference of X̃ⁱ.

    The object spins at constant θ̇ with a pure squeeze (F̃_ext = 0, no acceleration): F̃ⁱ_c is
    then constant in the object-fixed contact frames, so the omitted d/dt(F̃_c/k_c) is zero and the
    finite difference of X̃ⁱ(t) (with X̃₊ advanced by its own rate) must match exactly.
    """
    planner = _planner("object", k_c=2e3)
    omega, eta = 1.7, 12.0  # [rad/s], [N]
    x_plus0 = np.array([1e-3, 3e-3, -2e-3, 1.5e-3])  # [m], off its static value: the filter moves

    def x_of(t):
        return np.r_[
            0.02 + 0.1 * t, -0.01 + 0.05 * t, 0.3 + omega * t, 0.1, 0.05, omega, 0.0, 0.0, 0.0
        ]

    refs, F_c, rate, phis = planner.plan(x_of(0.0), eta, np.zeros(3), x_plus0)
    h = 1e-6

    def pos(s):
        return planner.plan(x_of(s), eta, np.zeros(3), x_plus0 + s * rate)[0][:, :2]

    vel = (pos(h) - pos(-h)) / (2 * h)
    np.testing.assert_allclose(refs[:, 2:4], vel, rtol=1e-6, atol=1e-9)
    # the rotating-frame term is not negligible here: dropping it would fail by far
    for i in range(2):
        offset = x_plus0[2 * i : 2 * i + 2] + F_c[i] / planner.contact_stiffness
        term = omega * (np.array([[0.0, -1.0], [1.0, 0.0]]) @ rot2(phis[i]) @ offset)
        assert np.linalg.norm(term) > 1e4 * 1e-9


@settings(max_examples=60)
@given(st.integers(0, 10_000), st.sampled_from(["object", "force"]), st.sampled_from([0.0, 1e5]))
def test_float_fast_path_equals_the_generic_plan(seed, mode, k_c):
    """plan() on float inputs takes a closed-form two-contact path; it must equal the generic one
    (grasp map, right inverse by Cholesky, rot2 matrices) entry by entry."""
    rng = np.random.default_rng(seed)
    # asymmetric contacts (r¹ + r² ≠ 0), so that every term of the closed-form W♯ is exercised
    points = rng.uniform(-0.2, 0.2, (2, 2))
    points[1] += 0.05 * np.sign(points[1] - points[0] + 1e-12)  # at least 5 cm apart
    planner = DistributedReferencePlanner(
        contact_points=points,
        object_mass=0.5,
        object_inertia=1.04e-3,
        impedances=TABLE_I,
        frame_mode=mode,
        frame_offsets=rng.uniform(-3, 3, 2),
        contact_stiffness=k_c,
    )
    assert np.linalg.norm(points.sum(axis=0)) > 0.0
    x_des = rng.standard_normal(9) * [0.1, 0.1, 2.0, 0.2, 0.2, 1, 1, 1, 3]
    F_ext, x_plus, eta = (
        rng.standard_normal(3),
        1e-3 * rng.standard_normal(4),
        float(rng.uniform(0, 20)),
    )
    fast = planner.plan(x_des, eta, F_ext, x_plus)
    generic = planner._plan_generic(x_des, eta, F_ext, x_plus)
    for a, b in zip(fast, generic):
        np.testing.assert_allclose(a, b, rtol=RTOL, atol=1e-12)
    # the compiled planner of the float diagrams (math/fast/distributed.py), the same numbers
    status, *compiled = plan_two_contacts(x_des, eta, F_ext, x_plus, planner_params(planner))
    assert status == 0
    for a, b in zip(compiled, generic):
        np.testing.assert_allclose(a, b, rtol=RTOL_FAST, atol=1e-12)


def test_float_filter_step_equals_the_exact_zoh_step():
    from drake_coop.math.distributed import reference_filter_step

    planner = _planner()
    rng = np.random.default_rng(3)
    x, F = 1e-3 * rng.standard_normal(4), rng.standard_normal((2, 2))
    for dt in (0.005, 0.005, 1e-4):  # the second call reuses the cached coefficients
        np.testing.assert_allclose(
            planner.filter_step(x, F, dt),
            reference_filter_step(x, F.ravel(), planner._B, planner._K, dt),
            rtol=1e-14,
        )


def test_force_selection_rank_check():
    planner = _planner("object")
    W = planner.grasp_map_contact(0.0, [0.0, np.pi])
    assert check_force_selection(W, [1]) == 3  # Sec. 5: F_y¹ force-controlled, πW of Eq. (40)
    with pytest.raises(RankDeficiencyError, match=r"force_controlled: .*rank 2, expected 3"):
        check_force_selection(W, [1, 3])  # both normals force-controlled: the object's y is free
    # contact task: two tangential position components and a frictionless wall through the axis
    wall = np.array([[-1.0], [0.0], [0.0]])
    with pytest.raises(RankDeficiencyError):
        check_force_selection(W, [1, 3], wall)
    assert check_force_selection(W, [1, 3], wall, free_directions=1) == 3


def test_bad_configuration_errors():
    with pytest.raises(ConfigError, match="force_gains"):
        ArmImpedanceLaw(impedance=TABLE_I[0], force_gains=[0.0, -1.0])
    with pytest.raises(ConfigError, match="two point contacts"):
        DistributedReferencePlanner(
            contact_points=[[0, 1], [1, 0], [0, 0]],
            object_mass=1,
            object_inertia=1,
            impedances=TABLE_I + TABLE_I[:1],
        )


def test_arm_law_equals_the_public_eq_9_10_functions():
    from drake_coop.math.distributed import impedance_operational_force
    from drake_coop.math.operational_space import operational_space_terms

    rng = np.random.default_rng(9)
    A = rng.standard_normal((2, 2))
    M = A @ A.T + np.eye(2)
    c, J, Jdv = (
        rng.standard_normal(2),
        rng.standard_normal((2, 2)) + 2 * np.eye(2),
        rng.standard_normal(2),
    )
    X, Xd, F = rng.standard_normal(2), rng.standard_normal(2), rng.standard_normal(2)
    ref = np.r_[rng.standard_normal(6), 0.7]
    law = ArmImpedanceLaw(impedance=TABLE_I[0], force_gains=[0.0, 7e-3])
    delta, F_des = np.array([1e-3, -2e-3]), np.array([0.0, 12.0])
    tau, dd = law.step(M, c, J, Jdv, X, Xd, F, ref, F_des, delta)
    R = rot2(0.7)
    D = lambda v: R @ np.diag(v) @ R.T  # noqa: E731
    Lam, mu = operational_space_terms(M, J, Jdv, c)
    F_cmd = impedance_operational_force(
        Lam,
        mu,
        D(TABLE_I[0].mass),
        D(TABLE_I[0].damping),
        D(TABLE_I[0].stiffness),
        X,
        Xd,
        ref[:2] + R @ delta,
        ref[2:4] + R @ dd,
        ref[4:6],
        F,
    )
    np.testing.assert_allclose(tau, J.T @ F_cmd, rtol=1e-10, atol=1e-9)


@settings(max_examples=20)
@given(st.integers(0, 10_000))
def test_two_joint_fast_path_equals_the_general_law(seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((2, 2))
    M = A @ A.T + np.eye(2)
    c, J, Jdv = (
        rng.standard_normal(2),
        rng.standard_normal((2, 2)) + 2 * np.eye(2),
        rng.standard_normal(2),
    )
    args = (
        rng.standard_normal(2),
        rng.standard_normal(2),
        rng.standard_normal(2),
        np.r_[rng.standard_normal(6), rng.uniform(-3, 3)],
        rng.standard_normal(2),
        rng.standard_normal(2),
    )
    law = ArmImpedanceLaw(impedance=TABLE_I[1], force_gains=[1e-3, 7e-3])
    fast = law.step(M, c, J, Jdv, *args)
    # the general (numpy) path: a 3-joint arm whose third joint does nothing
    M3 = np.eye(3)
    M3[:2, :2] = M
    J3 = np.hstack([J, np.zeros((2, 1))])
    general = law.step(M3, np.r_[c, 0.0], J3, Jdv, *args)
    np.testing.assert_allclose(fast[0], general[0][:2], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fast[1], general[1], rtol=1e-12, atol=1e-12)
