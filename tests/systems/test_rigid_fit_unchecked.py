"""The per-tick (unchecked) rigid fit of finger contacts recovers a known pose when the contacts'
centroid is off the object origin and the object is rotated (drop into tests/systems/).

The finger controller and the friction squeeze planner call ``rigid_fit(C, P, check=False)``
every tick. The shipped sphere grasp has its three contacts' centroid at the object origin, so
the translation p_WO = p̄ − R c̄ is only exercised with c̄ ≠ 0 (the box grasp, a rolled contact
set); this pins it against the pose the points were generated from (p_i = p + R c_i).
"""

import numpy as np
import pytest

from drake_coop.math.finger_contact import rigid_fit
from drake_coop.math.pose import rpy_rows

#: The fit of noise-free points is exact up to rounding [m] / rotation entries.
FIT_TOL = 1e-12

#: Contact points in the object frame with their centroid well off the origin [m]
#: (a box-like grasp: two opposite faces and the bottom, shifted).
C_OFF_CENTRE = np.array(
    [
        [0.06, -0.03, 0.02],
        [-0.02, 0.05, 0.03],
        [0.03, 0.01, -0.04],
        [0.08, 0.04, 0.01],
    ]
)

POSES = [
    # (roll, pitch, yaw) [rad], p_WO [m]
    ((0.4, -0.3, 1.1), (0.30, -0.10, 0.20)),
    ((-1.2, 0.7, -2.5), (-0.05, 0.42, -0.33)),
    ((0.0, 0.0, np.pi / 2), (0.0, 0.0, 0.0)),
]


def _rotation(rpy):
    return np.array(rpy_rows(list(rpy), False), float)


@pytest.mark.parametrize("k", [3, 4])
@pytest.mark.parametrize("rpy,p", POSES)
def test_unchecked_fit_recovers_pose_of_rotated_off_centre_contacts(rpy, p, k):
    C = C_OFF_CENTRE[:k]
    assert np.linalg.norm(C.mean(axis=0)) > 0.01  # the case under test: centroid off origin
    R = _rotation(rpy)
    P = np.asarray(p) + C @ R.T  # p_i = p_WO + R_WO c_i
    p_fit, R_fit = rigid_fit(C, P, check=False)
    np.testing.assert_allclose(R_fit, R, rtol=0, atol=FIT_TOL)
    np.testing.assert_allclose(p_fit, p, rtol=0, atol=FIT_TOL)
    # the fitted pose maps every grasp-time point onto its current position
    np.testing.assert_allclose(p_fit + C @ R_fit.T, P, rtol=0, atol=FIT_TOL)


def test_unchecked_and_checked_fits_agree_on_noisy_points():
    # the per-tick path is the checked one without the argument checks: same least-squares pose
    rng = np.random.default_rng(3)
    C = C_OFF_CENTRE
    R = _rotation((0.9, -0.4, 0.25))
    P = np.array([0.1, 0.2, -0.3]) + C @ R.T + rng.normal(0.0, 1e-3, C.shape)
    p_u, R_u = rigid_fit(C, P, check=False)
    p_c, R_c = rigid_fit(C, P)
    np.testing.assert_allclose(p_u, p_c, rtol=0, atol=FIT_TOL)
    np.testing.assert_allclose(R_u, R_c, rtol=0, atol=FIT_TOL)
    # Kabsch: the least-squares translation puts the fitted centroid on the measured one
    np.testing.assert_allclose(p_u + R_u @ C.mean(axis=0), P.mean(axis=0), rtol=0, atol=FIT_TOL)
