"""Rotation helpers against Drake/scipy (independent implementations) and AutoDiff derivatives."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from drake_coop.errors import ShapeError
from drake_coop.math.pose import (
    mean_rotation,
    quaternion_to_rotation,
    rotation_to_quaternion,
    rpy_to_rotation,
)

ATOL = 1e-12
angles = st.floats(-3.0, 3.0, allow_nan=False)


@given(angles, st.floats(-1.5, 1.5), angles)
def test_rpy_matches_scipy_extrinsic_xyz(r, p, y):
    np.testing.assert_allclose(
        rpy_to_rotation([r, p, y]), Rotation.from_euler("xyz", [r, p, y]).as_matrix(), atol=ATOL
    )


@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4))
def test_quaternion_round_trip(q):
    q = np.array(q)
    if np.linalg.norm(q) < 0.1:
        return
    R = quaternion_to_rotation(q)
    np.testing.assert_allclose(R, Rotation.from_quat(q[[1, 2, 3, 0]]).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(quaternion_to_rotation(rotation_to_quaternion(R)), R, atol=1e-12)


def test_mean_rotation_is_exact_for_equal_and_symmetric_for_opposite_perturbations():
    R0 = Rotation.from_euler("xyz", [1.2, -0.3, 0.4]).as_matrix()
    np.testing.assert_allclose(mean_rotation([R0, R0]), R0, atol=ATOL)
    d = Rotation.from_rotvec([0.01, -0.02, 0.005]).as_matrix()
    np.testing.assert_allclose(mean_rotation([d @ R0, d.T @ R0]), R0, atol=1e-9)
    # quaternion sign flips do not matter
    with pytest.raises(ShapeError, match="Rs"):
        mean_rotation(np.zeros((2, 3)))


def test_autodiff_derivatives_of_rpy_and_mean():
    ad = pytest.importorskip("pydrake.autodiffutils")
    x0 = np.array([0.3, -0.2, 0.9])
    x = ad.InitializeAutoDiff(x0).ravel()
    R = rpy_to_rotation(x)
    J = np.vstack([e.derivatives() for e in R.ravel()])
    eps = 1e-6
    J_fd = np.column_stack(
        [
            (rpy_to_rotation(x0 + eps * e) - rpy_to_rotation(x0 - eps * e)).ravel() / (2 * eps)
            for e in np.eye(3)
        ]
    )
    np.testing.assert_allclose(J, J_fd, atol=1e-8)
    Rm = mean_rotation([R, R])
    np.testing.assert_allclose(np.vstack([e.derivatives() for e in Rm.ravel()]), J_fd, atol=1e-8)
