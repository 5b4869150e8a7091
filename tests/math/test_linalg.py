"""Tests of the scalar-generic linear algebra kernels against numpy and autodiff derivatives."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from drake_coop.errors import (
    NonFiniteError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math import _linalg as la
from drake_coop.math._validate import as_array, as_gain_matrix

ATOL = 1e-9

finite = st.floats(-10, 10, allow_nan=False, allow_subnormal=False)


@given(arrays(float, (6, 9), elements=finite))
def test_right_pinv_matches_numpy(A):
    if np.linalg.matrix_rank(A) < 6 or np.linalg.cond(A) > 1e6:
        return
    ref = np.linalg.pinv(A)
    # the error of a pseudo-inverse scales with cond(A) times its own size (|A⁺| reaches
    # 5e4 at cond 1.6e5 among the drawn matrices)
    tol = ATOL * np.linalg.cond(A) * max(1.0, np.abs(ref).max())
    np.testing.assert_allclose(la.right_pinv(A), ref, rtol=0.0, atol=tol)


@given(arrays(float, (5, 5), elements=finite), arrays(float, (5, 3), elements=finite))
def test_solve_spd_and_solve(A, B):
    S = A @ A.T + np.eye(5)
    np.testing.assert_allclose(S @ la.solve_spd(S, B), B, atol=ATOL * np.linalg.cond(S))
    cond = np.linalg.cond(A)
    if cond < 1e8:
        np.testing.assert_allclose(
            A @ la.solve(A, B), B, atol=1e-12 * cond * max(1.0, np.abs(B).max())
        )


def test_generic_paths_match_float_paths_and_derivatives():
    autodiff = pytest.importorskip("pydrake.autodiffutils")
    rng = np.random.default_rng(1)
    A = rng.standard_normal((4, 4))
    S = A @ A.T + np.eye(4)
    b = rng.standard_normal(4)
    x = autodiff.InitializeAutoDiff(b).ravel()
    for f in (la.solve_spd, la.solve):
        X = f(S, x)
        vals = np.array([e.value() for e in X])
        np.testing.assert_allclose(vals, np.linalg.solve(S, b), atol=ATOL)
        grad = np.vstack([e.derivatives() for e in X])
        np.testing.assert_allclose(grad, np.linalg.inv(S), atol=ATOL)


def test_errors_name_the_argument():
    with pytest.raises(NotPositiveDefiniteError, match="M_j"):
        la.solve_spd(-np.eye(3), np.ones(3), name="M_j")
    with pytest.raises(RankDeficiencyError, match="J_hat.*rank 1"):
        la.right_pinv(np.array([[1.0, 0.0], [2.0, 0.0]]), name="J_hat")
    with pytest.raises(ShapeError, match=r"r: expected shape \(3,\), got \(2,\)"):
        as_array("r", [1.0, 2.0], (3,))
    with pytest.raises(NonFiniteError, match="q"):
        as_array("q", [np.nan], (1,))
    with pytest.raises(NotPositiveDefiniteError, match="K_o"):
        as_gain_matrix("K_o", [1.0, -1.0], 2, definite=False)
    # ValueError compatibility of the whole tree
    with pytest.raises(ValueError):
        as_array("q", [1.0], (2,))


def test_skew_is_cross_product():
    r, x = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.7, -1.1])
    np.testing.assert_allclose(la.skew(r) @ x, np.cross(r, x), atol=1e-15)


def test_null_space_and_rank():
    A = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]])
    assert la.numerical_rank(A) == 1
    Z = la.null_space(A)
    assert Z.shape == (3, 2)
    np.testing.assert_allclose(A @ Z, 0.0, atol=1e-12)
    np.testing.assert_allclose(Z.T @ Z, np.eye(2), atol=1e-12)
