"""Tests of drake_coop.math.closed_chain (Abdallah Sec. III-C, IV)."""

import itertools

import numpy as np
import pytest
from autodiff_check import ad_eval, fd_jac
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from drake_coop.errors import (
    ConfigError,
    GeometryError,
    RankDeficiencyError,
    ShapeError,
    UnknownNameError,
)
from drake_coop.math import closed_chain as cc
from drake_coop.math import grasp as gr
from drake_coop.math.control import commanded_joint_acceleration

ATOL_EXACT = 1e-12
ATOL_ID = 1e-9  # identities through a pseudo-inverse / SVD of O(1) well-conditioned matrices
ATOL_AD_FD = 1e-6

unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
GRASPS = ("hand", "finger")
TASKS = ("pose", "position", "orientation")
PAPER_N = {"hand": 2, "finger": 3}


def points(n):
    return arrays(float, (n, 3), elements=unit)


def _triangle_ok(r):
    d1, d2 = r[1] - r[0], r[2] - r[0]
    return np.linalg.norm(np.cross(d1, d2)) > 0.05 and np.all(np.linalg.norm(r, axis=1) > 0.05)


def _rank(A):
    return np.linalg.matrix_rank(A, tol=1e-8)


# --------------------------------------------------------------------------- S


def test_named_selections_follow_the_erratum():
    pos, ori = cc.task_selection("position"), cc.task_selection("orientation")
    np.testing.assert_array_equal(pos.S, np.hstack([np.eye(3), np.zeros((3, 3))]))
    np.testing.assert_array_equal(pos.S_pinv, np.vstack([np.eye(3), np.zeros((3, 3))]))
    np.testing.assert_array_equal(
        pos.S_perp, np.vstack([np.zeros((3, 3)), np.eye(3)])
    )  # orientation free
    np.testing.assert_array_equal(ori.S, np.hstack([np.zeros((3, 3)), np.eye(3)]))
    np.testing.assert_array_equal(
        ori.S_perp, np.vstack([np.eye(3), np.zeros((3, 3))])
    )  # position free
    pose = cc.task_selection("pose")
    assert pose.p == 6 and pose.S_perp.shape == (6, 0)
    np.testing.assert_array_equal(cc.selection_matrix("pose"), np.eye(6))
    assert cc.task_selection(pos) is pos
    with pytest.raises(ValueError):
        pos.S[0, 0] = 2.0  # read-only


@given(st.integers(1, 6), st.data())
def test_custom_selection_properties(p, data):
    S = data.draw(arrays(float, (p, 6), elements=unit))
    assume(np.linalg.svd(S, compute_uv=False)[-1] > 1e-2)
    sel = cc.task_selection(S)
    assert sel.p == p and sel.name is None
    np.testing.assert_allclose(S @ sel.S_pinv, np.eye(p), atol=ATOL_ID)
    np.testing.assert_allclose(S @ sel.S_perp, 0.0, atol=ATOL_ID)
    np.testing.assert_allclose(sel.S_perp.T @ sel.S_perp, np.eye(6 - p), atol=ATOL_ID)
    np.testing.assert_allclose(
        sel.range_projector + sel.S_perp @ sel.S_perp.T, np.eye(6), atol=ATOL_ID
    )


# --------------------------------------------------------------------------- E


def _check_annihilator(E, G, sel):
    m = G.shape[0]
    rows = m - (6 - sel.p)
    assert E.shape == (rows, m)
    np.testing.assert_allclose(E @ G @ sel.S_perp, 0.0, atol=ATOL_ID)
    assert _rank(E) == rows


@given(st.sampled_from(GRASPS), st.sampled_from(TASKS), st.integers(0, 2), st.data())
def test_numeric_annihilator_all_grasps_and_tasks(grasp, task, extra, data):
    n = PAPER_N[grasp] + extra
    r = data.draw(points(n))
    if grasp == "finger":
        assume(_triangle_ok(r[:3]))
    G = gr.grasp_matrix(r, grasp)
    sel = cc.task_selection(task)
    E = cc.annihilator(G, task)
    _check_annihilator(E, G, sel)
    np.testing.assert_allclose(E @ E.T, np.eye(E.shape[0]), atol=ATOL_ID)  # orthonormal rows
    if n == PAPER_N[grasp]:
        assert E.shape[0] == {"hand": 6 * n, "finger": 3 * n}[grasp] + sel.p - 6


@given(st.sampled_from(GRASPS), st.sampled_from(TASKS), st.data())
def test_explicit_annihilator_matches_numeric_row_space(grasp, task, data):
    n = PAPER_N[grasp]
    r = data.draw(points(n))
    if grasp == "finger":
        assume(_triangle_ok(r))
    G = gr.grasp_matrix(r, grasp)
    sel = cc.task_selection(task)
    E = cc.explicit_annihilator(r, grasp, task)
    _check_annihilator(E, G, sel)
    E_num = cc.annihilator(G, sel)
    # Same row space: E's rows have no component outside the orthonormal rows of E_num.
    np.testing.assert_allclose(
        E - (E @ E_num.T) @ E_num, 0.0, atol=ATOL_ID * max(1.0, np.abs(E).max())
    )


def test_explicit_paper_cases_written_out():
    r = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0]])
    I3, Z = np.eye(3), np.zeros((3, 3))
    np.testing.assert_array_equal(
        cc.explicit_annihilator(r, "hand", "orientation"),
        np.block([[I3, Z, -I3, Z], [Z, I3, Z, Z], [Z, Z, Z, I3]]),
    )
    np.testing.assert_allclose(
        cc.explicit_annihilator(r, "hand", "position"),
        np.block([[I3, gr_skew(r[0]), Z, Z], [Z, Z, I3, gr_skew(r[1])], [Z, I3, Z, -I3]]),
    )
    np.testing.assert_array_equal(
        cc.explicit_annihilator(np.eye(3), "finger", "orientation"),
        np.block([[I3, -I3, Z], [I3, Z, -I3]]),
    )
    # Full pose: I_m, m = 6n / 3n (erratum: the paper prints I_6).
    np.testing.assert_array_equal(
        cc.explicit_annihilator(np.zeros((3, 3)), "hand", "pose"), np.eye(18)
    )
    np.testing.assert_array_equal(cc.explicit_annihilator(np.eye(3), "finger", "pose"), np.eye(9))
    # Eq. (12)-(13) with r1 = e_x, r2 = e_y, r3 = (1, 2, 3): α = 1, β = 2, γ = 3.
    r3 = np.array([[1.0, 0, 0], [0, 1.0, 0], [1.0, 2.0, 3.0]])
    E = cc.explicit_annihilator(r3, "finger", "position")
    np.testing.assert_allclose(E[3:, 0:3], 1.0 * I3 - 3.0 * gr_skew(r3[1]), atol=ATOL_EXACT)
    np.testing.assert_allclose(E[3:, 3:6], 2.0 * I3 + 3.0 * gr_skew(r3[0]), atol=ATOL_EXACT)
    np.testing.assert_array_equal(E[3:, 6:9], -I3)


def gr_skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


@pytest.mark.parametrize(
    "r",
    [
        [[0.1, 0.2, 0.3], [0.2, 0.4, 0.6], [0.0, 0.5, -0.2]],  # r1 ∥ r2
        [[0.0, 0.0, 0.0], [0.2, 0.4, 0.6], [0.0, 0.5, -0.2]],  # contact 1 at the reference point
        [[0.3, 0.1, 0.0], [0.0, 0.0, 0.0], [0.0, 0.5, -0.2]],  # contact 2 at the reference point
    ],
)
def test_three_finger_position_renumbers_and_permutes_back(r):
    r = np.asarray(r)
    G = gr.grasp_matrix(r, "finger")
    E = cc.explicit_annihilator(r, "finger", "position")
    _check_annihilator(E, G, cc.task_selection("position"))
    E_num = cc.annihilator(G, "position")
    np.testing.assert_allclose(E - (E @ E_num.T) @ E_num, 0.0, atol=ATOL_ID)


@given(points(3), st.permutations([0, 1, 2]))
def test_three_finger_position_is_consistent_under_contact_permutation(r, perm):
    assume(_triangle_ok(r))
    perm = list(perm)
    E = cc.explicit_annihilator(r, "finger", "position")
    E_p = cc.explicit_annihilator(r[perm], "finger", "position")
    cols = np.concatenate([np.arange(3 * k, 3 * k + 3) for k in perm])
    E_back = np.zeros_like(E_p)
    E_back[:, cols] = E_p  # columns of E_p follow the permuted contacts
    stacked = np.vstack([E, E_back])
    assert _rank(stacked) == 6


def test_degenerate_geometries_raise():
    collinear = np.array([[0.0, 0.0, 0.1], [0.1, 0.0, 0.1], [0.3, 0.0, 0.1]])
    with pytest.raises(GeometryError, match="collinear.*Eq. 12"):
        cc.explicit_annihilator(collinear, "finger", "position")
    through_origin = np.array([[0.1, 0.0, 0.0], [0.2, 0.0, 0.0], [-0.3, 0.0, 0.0]])
    with pytest.raises(
        RankDeficiencyError, match=r"G·S_perp: expected full column rank 3.*got rank 2"
    ) as info:
        cc.annihilator(gr.grasp_matrix(through_origin, "finger"), "position")
    assert info.value.rank == 2 and info.value.expected == 3


def test_unsupported_and_unknown_names():
    with pytest.raises(ConfigError, match=r"grasp='finger' with n=2 .*use annihilator\(G, S\)"):
        cc.explicit_annihilator(np.eye(2, 3), "finger", "position")
    with pytest.raises(ConfigError, match=r"n=3 .*use annihilator"):
        cc.explicit_annihilator(np.eye(3), "hand", "orientation")
    with pytest.raises(ConfigError, match="custom selection matrix; use annihilator"):
        cc.explicit_annihilator(np.eye(3), "finger", cc.task_selection(np.eye(6)[:4]))
    with pytest.raises(ConfigError, match="got ndarray; for a selection matrix use annihilator"):
        cc.explicit_annihilator(np.eye(3), "finger", np.eye(6)[:3])
    with pytest.raises(
        UnknownNameError,
        match=r"task: expected one of 'pose', 'position', 'orientation', got 'yaw'",
    ):
        cc.selection_matrix("yaw")
    with pytest.raises(UnknownNameError, match="grasp"):
        cc.explicit_annihilator(np.eye(3), "claw", "pose")
    with pytest.raises(RankDeficiencyError, match="S: expected full row rank 2, got rank 1"):
        cc.task_selection([[1, 0, 0, 0, 0, 0], [2, 0, 0, 0, 0, 0]])
    with pytest.raises(ShapeError, match=r"S: expected shape \(n, 6\)"):
        cc.task_selection(np.eye(3))
    with pytest.raises(ShapeError, match=r"J: expected shape \(12, n\), got \(11, 14\)"):
        cc.closed_chain_quantities(
            np.eye(12), np.zeros((11, 14)), np.zeros(12), np.zeros((12, 6)), "pose", np.zeros(12)
        )


# --------------------------------------------------------------------------- closed chain


def _random_motion(rng, grasp, n, nq):
    r = rng.uniform(-0.5, 0.5, (n, 3))
    omega = rng.uniform(-1, 1, 3)
    a_rel = rng.uniform(-1, 1, (n, 3))
    G = gr.grasp_matrix(r, grasp)
    h = gr.velocity_product(omega, r, grasp, a_rel=a_rel)
    J = rng.standard_normal((G.shape[0], nq))
    return r, G, h, J


@pytest.mark.parametrize("grasp,task", list(itertools.product(GRASPS, TASKS)))
@pytest.mark.parametrize("kind", ["numeric", "explicit"])
def test_closed_chain_identity_for_consistent_motion(grasp, task, kind):
    rng = np.random.default_rng(hash((grasp, task, kind)) % 2**32)
    n = PAPER_N[grasp]
    for _ in range(5):
        r, G, h, J = _random_motion(rng, grasp, n, 14)
        ydd, qdd = rng.standard_normal(6), rng.standard_normal(14)
        Jdot_qdot = G @ ydd + h - J @ qdd  # makes J q̈ + J̇q̇ = G ÿ + h (Eq. 5)
        E = (
            cc.annihilator(G, task)
            if kind == "numeric"
            else cc.explicit_annihilator(r, grasp, task)
        )
        q = cc.closed_chain_quantities(E, J, Jdot_qdot, G, task, h)
        np.testing.assert_allclose(
            q.J_hat @ qdd + q.Jdot_qdot_hat, q.G_hat @ ydd + q.h_hat, atol=ATOL_ID
        )
        sel = cc.task_selection(task)
        np.testing.assert_allclose(q.G_hat, E @ G @ sel.S_pinv @ sel.S, atol=ATOL_EXACT)
        np.testing.assert_allclose(q.J_hat, E @ J, atol=ATOL_EXACT)
        # Ĝ only sees the selected DOFs: any free motion S⊥μ is invisible.
        np.testing.assert_allclose(q.G_hat @ sel.S_perp, 0.0, atol=ATOL_EXACT)


def test_q_ddot_is_the_same_for_explicit_and_numeric_annihilators():
    rng = np.random.default_rng(11)
    for grasp, task in itertools.product(GRASPS, ("position", "orientation")):
        r, G, h, J = _random_motion(rng, grasp, PAPER_N[grasp], 14)
        jd, ydd, qns = (
            rng.standard_normal(G.shape[0]),
            rng.standard_normal(6),
            rng.standard_normal(14),
        )
        out = []
        for E in (cc.annihilator(G, task), cc.explicit_annihilator(r, grasp, task)):
            q = cc.closed_chain_quantities(E, J, jd, G, task, h)
            out.append(commanded_joint_acceleration(q, None, ydd, qns).qdd)
        np.testing.assert_allclose(out[0], out[1], atol=ATOL_ID)


# --------------------------------------------------------------------------- AutoDiff


@pytest.mark.parametrize(
    "grasp,task,n",
    [
        ("hand", "position", 2),
        ("hand", "orientation", 2),
        ("finger", "position", 3),
        ("finger", "orientation", 3),
    ],
)
def test_explicit_annihilator_autodiff(grasp, task, n):
    rng = np.random.default_rng(7)
    r0 = rng.uniform(-1, 1, 3 * n)
    f = lambda x: cc.explicit_annihilator(x.reshape(n, 3), grasp, task)  # noqa: E731
    val, grad = ad_eval(f, r0)
    np.testing.assert_allclose(val, f(r0).ravel(), atol=ATOL_EXACT)
    np.testing.assert_allclose(grad, fd_jac(f, r0), atol=ATOL_AD_FD)


def test_numeric_annihilator_autodiff_value_and_exact_annihilation():
    rng = np.random.default_rng(8)
    r0 = rng.uniform(-1, 1, 9)
    S_perp = cc.task_selection("position").S_perp

    def EA(x):
        G = gr.grasp_matrix(x.reshape(3, 3), "finger")
        return cc.annihilator(G, "position") @ G @ S_perp

    val, grad = ad_eval(
        lambda x: cc.annihilator(gr.grasp_matrix(x.reshape(3, 3), "finger"), "position"), r0
    )
    np.testing.assert_allclose(
        val,
        cc.annihilator(gr.grasp_matrix(r0.reshape(3, 3), "finger"), "position").ravel(),
        atol=ATOL_EXACT,
    )
    val, grad = ad_eval(EA, r0)
    np.testing.assert_allclose(val, 0.0, atol=ATOL_ID)
    np.testing.assert_allclose(grad, 0.0, atol=ATOL_ID)  # E·G·S⊥ = 0 to first order too


@pytest.mark.parametrize(
    "grasp,task,kind",
    [
        ("hand", "position", "numeric"),
        ("finger", "position", "numeric"),
        ("hand", "orientation", "numeric"),
        ("hand", "position", "explicit"),
    ],
)
def test_q_ddot_derivative_through_annihilator(grasp, task, kind):
    rng = np.random.default_rng(9)
    n = PAPER_N[grasp]
    m = {"hand": 6, "finger": 3}[grasp] * n
    nq = m + 2
    J = rng.standard_normal((m, nq))
    jd, ydd, qns = rng.standard_normal(m), rng.standard_normal(6), rng.standard_normal(nq)
    x0 = np.concatenate([rng.uniform(-0.6, 0.6, 3 * n), rng.uniform(-1, 1, 3)])

    def qdd(x):
        r, omega = x[: 3 * n].reshape(n, 3), x[3 * n :]
        G = gr.grasp_matrix(r, grasp)
        E = (
            cc.annihilator(G, task)
            if kind == "numeric"
            else cc.explicit_annihilator(r, grasp, task)
        )
        q = cc.closed_chain_quantities(E, J, jd, G, task, gr.velocity_product(omega, r, grasp))
        return commanded_joint_acceleration(q, None, ydd, qns).qdd

    val, grad = ad_eval(qdd, x0)
    np.testing.assert_allclose(val, qdd(x0), atol=ATOL_ID)
    fd = fd_jac(qdd, x0)
    assert np.abs(fd).max() > 1e-3  # the test can see a wrong derivative
    np.testing.assert_allclose(grad, fd, atol=ATOL_AD_FD * max(1.0, np.abs(fd).max()))
