"""Szewczyk Sec. 5.3 / 6 task profiles: rest-to-rest quintics, the square path, the contact
profile."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from drake_coop.errors import ConfigError
from drake_coop.math.trajectories import (
    PiecewiseQuintic,
    contact_task_profile,
    quintic,
    square_path,
)


@given(st.floats(0.0, 1.0))
def test_quintic_is_rest_to_rest_and_its_derivatives_are_consistent(tau):
    s, ds, dds = quintic(tau)
    assert 0.0 <= s <= 1.0
    h = 1e-6
    if 1e-5 < tau < 1 - 1e-5:
        assert ds == pytest.approx((quintic(tau + h)[0] - quintic(tau - h)[0]) / (2 * h), abs=1e-6)
        assert dds == pytest.approx((quintic(tau + h)[1] - quintic(tau - h)[1]) / (2 * h), abs=1e-5)
    for end in (0.0, 1.0):
        assert quintic(end)[1] == 0.0 and quintic(end)[2] == 0.0


def test_square_path_visits_the_corners_with_alternating_swings():
    path = square_path(side=0.1, segment_duration=1.5, angle_deg=20.0, pause=0.5)
    knots = path.t
    corners = np.array([path.value(t)[0] for t in knots])
    np.testing.assert_allclose(corners[0], [0, 0, 0])
    np.testing.assert_allclose(corners[-1], [0, 0, 0], atol=1e-12)  # back to the start
    xy = {tuple(np.round(c[:2], 9)) for c in corners}
    assert xy == {(0.0, 0.0), (0.1, 0.0), (0.1, 0.1), (0.0, 0.1)}
    angles = sorted({round(float(np.rad2deg(c[2])), 9) for c in corners})
    assert angles == [-20.0, 0.0, 20.0]
    for t in knots:  # every knot is at rest
        _, v, a = path.value(t)
        np.testing.assert_allclose(v, 0.0, atol=1e-12)
        np.testing.assert_allclose(a, 0.0, atol=1e-12)
    # the middle stop: two knots with the same pose (the pause)
    assert any(np.allclose(corners[k], corners[k + 1]) for k in range(1, len(corners) - 2))
    # velocity is the derivative of position inside a segment
    t, h = 1.3, 1e-6
    np.testing.assert_allclose(
        path.value(t)[1], (path.value(t + h)[0] - path.value(t - h)[0]) / (2 * h), atol=1e-6
    )


def test_contact_profile_holds_each_force_level():
    path, force, holds = contact_task_profile(
        start=(0.14, 0.0, 0.0), touch_x=0.15, wall_forces=[0.5, 7.5, 3.0]
    )
    assert path.value(path.end_time)[0][0] == pytest.approx(0.15)
    assert [F for _, _, F in holds] == [0.5, 7.5, 3.0]
    for t0, t1, F in holds:
        for t in np.linspace(t0, t1, 5):
            assert force.value(t)[0][0] == pytest.approx(F)
    with pytest.raises(ConfigError, match="times"):
        PiecewiseQuintic([0.0, 0.0], [[0.0], [1.0]])
