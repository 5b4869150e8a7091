"""The one adapter between Drake's (angular, linear) and the papers' (linear, angular) order."""

import numpy as np
import pytest
from pydrake.multibody.math import SpatialForce, SpatialVelocity

from drake_coop.errors import ShapeError
from drake_coop.plant.adapter import (
    spatial_force_to_paper,
    spatial_to_drake,
    spatial_to_paper,
    spatial_velocity_to_paper,
)


def test_single_and_stacked_vectors_and_jacobians():
    V = SpatialVelocity(w=[1.0, 2.0, 3.0], v=[4.0, 5.0, 6.0])
    np.testing.assert_array_equal(spatial_to_paper(V.get_coeffs()), [4, 5, 6, 1, 2, 3])
    np.testing.assert_array_equal(spatial_velocity_to_paper(V), [4, 5, 6, 1, 2, 3])
    F = SpatialForce(tau=[1.0, 2.0, 3.0], f=[4.0, 5.0, 6.0])
    np.testing.assert_array_equal(spatial_force_to_paper(F), [4, 5, 6, 1, 2, 3])
    J = np.arange(24.0).reshape(12, 2)
    Jp = spatial_to_paper(J)
    np.testing.assert_array_equal(Jp[:3], J[3:6])
    np.testing.assert_array_equal(Jp[9:12], J[6:9])
    np.testing.assert_array_equal(spatial_to_drake(Jp), J)


def test_rejects_non_spatial_shapes():
    with pytest.raises(ShapeError, match="multiple of 6"):
        spatial_to_paper(np.zeros(5))
