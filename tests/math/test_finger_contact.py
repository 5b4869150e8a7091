"""Tests of drake_coop.math.finger_contact: the rigid fit of contact points recovers a known pose,
refuses collinear contacts; the friction margins against their definition; the pairwise
contact forces balance the wrench with the requested f_ij (Abdallah Eqs. 14, 15); the
friction-derived squeeze keeps every contact in its cone by the margin on random wrenches, and
is the smallest that does."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from drake_coop.errors import ConfigError, GeometryError
from drake_coop.math import finger_contact as fc
from drake_coop.math import grasp as gr
from drake_coop.math.pose import rpy_rows

ATOL_FIT = 1e-9  # [m] / rotation entries: the fit is exact for noise-free points
ATOL_BALANCE = 1e-9  # [N, N·m]
RTOL_SQUEEZE = 1e-6  # the bisection's tolerance, relative

unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
angle = st.floats(-np.pi, np.pi, allow_nan=False)


def _rot(rpy):
    return np.array(rpy_rows(list(rpy), False), float)


@given(
    st.integers(3, 6).flatmap(lambda n: arrays(float, (n, 3), elements=unit)),
    arrays(float, (3,), elements=angle),
    arrays(float, (3,), elements=unit),
)
def test_rigid_fit_recovers_a_known_pose(C, rpy, p):
    s = np.linalg.svd(C - C.mean(axis=0), compute_uv=False)
    assume(s[1] > 1e-2 * max(s[0], 1e-3) and s[0] > 1e-3)
    R = _rot(rpy)
    P = p + C @ R.T
    p_fit, R_fit = fc.rigid_fit(C, P)
    np.testing.assert_allclose(R_fit, R, atol=ATOL_FIT * 1e3)
    np.testing.assert_allclose(p_fit, p, atol=ATOL_FIT * 1e3)
    np.testing.assert_allclose(R_fit @ R_fit.T, np.eye(3), atol=ATOL_FIT)
    assert np.linalg.det(R_fit) > 0.0


def test_rigid_fit_refuses_collinear_and_too_few_contacts():
    line = np.array([[0.0, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    with pytest.raises(GeometryError, match="collinear"):
        fc.rigid_fit(line, line)
    with pytest.raises(GeometryError, match=">= 3"):
        fc.rigid_fit(line[:2], line[:2])


def test_margins_follow_the_definition():
    n = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    f = np.array([[-2.0, 0.5, 0.0], [0.3, -1.0, 0.4], [0.0, 0.0, 1.0]])  # the last one pulls
    fn, ft = fc.normal_tangential(f, n)
    np.testing.assert_allclose(fn, [2.0, 1.0, -1.0])
    np.testing.assert_allclose(ft, [[0, 0.5, 0], [0.3, 0, 0.4], [0, 0, 0]])
    np.testing.assert_allclose(fc.friction_margins(f, n, 0.5), [0.5, 0.0, -0.5])


def _three_contacts(radius, az_deg, z):
    az = np.radians(az_deg)
    r = np.stack([radius * np.cos(az), radius * np.sin(az), z], axis=1)
    return r, r / np.linalg.norm(r, axis=1)[:, None]  # on a sphere about O: n = r/|r|


@given(
    arrays(float, (6,), elements=st.floats(-2.0, 2.0)),
    st.floats(0.4, 1.5),
    st.floats(0.0, 0.5),
    arrays(float, (3,), elements=st.floats(-20.0, 20.0)),
    arrays(float, (3,), elements=st.floats(-0.01, 0.01)),
)
@settings(deadline=None)
def test_friction_squeeze_keeps_the_margin_on_random_wrenches(W, mu, margin, daz, dz):
    W = W * np.array([1, 1, 1, 0.02, 0.02, 0.02])  # torques of a 4 cm object
    r, n = _three_contacts(0.04, np.array([0.0, 120.0, 240.0]) + daz, dz)
    try:
        s = fc.friction_squeeze(r, n, W, mu, margin=margin)
    except ConfigError:
        # must be genuinely infeasible: no squeeze on a fine grid reaches the margin
        grid = np.linspace(-1e3, 1e3, 2001)
        best = max(
            np.min(fc.friction_margins(fc.pairwise_contact_forces(r, W, x), n, mu)) for x in grid
        )
        assert best < margin + 1e-6
        return
    f = fc.pairwise_contact_forces(r, W, s)
    np.testing.assert_allclose(gr.grasp_matrix(r, "point").T @ f.reshape(9), W, atol=ATOL_BALANCE)
    np.testing.assert_allclose(
        gr.interaction_forces(f.reshape(9), r, "point", [(0, 1), (1, 2), (0, 2)]),
        [s, s, s],
        atol=ATOL_BALANCE,
    )
    assert np.min(fc.friction_margins(f, n, mu)) >= margin - 1e-9
    # the smallest: a slightly smaller squeeze misses the margin
    below = s - RTOL_SQUEEZE * max(1.0, abs(s)) * 10
    if s > -1e4:
        assert np.min(fc.friction_margins(fc.pairwise_contact_forces(r, W, below), n, mu)) < margin


def test_sphere_hold_needs_the_weight_over_three_mu():
    """Three equatorial contacts at 120° holding a weight m g: each contact carries m g / 3
    tangentially and a squeeze s presses each with f_n = s/√3 (Eq. 15 with u_ij at 120°), so
    μ s/√3 = m g/3 + margin."""
    r, n = _three_contacts(0.045, np.array([0.0, 120.0, 240.0]), np.zeros(3))
    mg, mu, margin = 0.981, 0.8, 0.1
    s = fc.friction_squeeze(r, n, [0, 0, mg, 0, 0, 0], mu, margin=margin)
    assert s == pytest.approx(np.sqrt(3.0) * (mg / 3.0 + margin) / mu, rel=RTOL_SQUEEZE)


def test_unholdable_wrench_is_refused():
    r, n = _three_contacts(0.045, np.array([0.0, 120.0, 240.0]), np.zeros(3))
    with pytest.raises(ConfigError, match="cannot be held"):
        fc.friction_squeeze(r, n, [0, 0, 1.0, 0, 0, 0], 1e-3, margin=0.0, s_max=100.0)
