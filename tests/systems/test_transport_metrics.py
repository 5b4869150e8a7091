"""The 3-D transport metrics on hand-made signals (drop into tests/systems/): the internal-force
error outside transients ignores everything before the first motion and the transient window
after every start and stop of the path, and counts everything else; the orientation error is
the geodesic angle to the path's pose (drake_coop.controllers._transport.transport_metrics).

The path is the shipped square path lifted to 3-D (square_path, knots: 0, pause, …); the
signals are synthetic, so every expected number is known by construction.
"""

import types

import numpy as np
import pytest

from drake_coop.controllers._transport import transport_metrics
from drake_coop.math.pose import rpy_to_rotation
from drake_coop.math.trajectories import PiecewiseQuintic, square_path

#: f12 reference [N] and the errors planted in the synthetic f12 [N].
REFERENCE_N = 20.0
BEFORE_MOTION_ERROR_N = 9.0  # between the transient after t = 0 and the first motion
TRANSIENT_ERROR_N = 7.0  # inside a transient window after a knot
STEADY_ERROR_N = 0.25  # the one error that counts
#: Float comparisons of numbers the metrics copy or take a max of.
EXACT_TOL = 1e-12
#: Orientation comparisons [rad] (arccos of a trace near 1 loses half the digits).
ANGLE_TOL_RAD = 1e-7

PAUSE_S, SEGMENT_S, WINDOW_S = 1.0, 1.5, 0.2
LOG_S = 0.001


def _path():
    planar = square_path(side=0.1, segment_duration=SEGMENT_S, angle_deg=20.0, pause=PAUSE_S)
    n = len(planar.t)
    q = np.column_stack(
        [planar.q[:, 0], planar.q[:, 1], np.full(n, 0.3), np.zeros(n), np.zeros(n), planar.q[:, 2]]
    )
    return PiecewiseQuintic(planar.t, q)


def _signals(path, t, f12, tilt_rad=0.0):
    """Signals that track the path's orientation exactly (times a roll of ``tilt_rad``)."""
    R = []
    for ti in t:
        rpy = path.value(ti)[0][3:]
        R.append(rpy_to_rotation(rpy) @ rpy_to_rotation([tilt_rad, 0.0, 0.0]))
    return {"t": t, "object_rotation": np.array(R), "interaction_force": f12}


def _task():
    return types.SimpleNamespace(transient_window=WINDOW_S)


def test_error_before_the_first_motion_and_in_transients_is_excluded():
    path = _path()
    assert path.t[0] == 0.0 and path.t[1] == pytest.approx(PAUSE_S)  # the first motion
    assert PAUSE_S > 2 * WINDOW_S  # there is a pre-motion interval outside the first window
    t = np.arange(0.0, path.t[3] + 0.5, LOG_S)
    f12 = np.full(len(t), REFERENCE_N)
    before = (t >= WINDOW_S + 0.1) & (t < PAUSE_S - 0.1)  # outside [0, WINDOW): pre-motion
    f12[before] = REFERENCE_N + BEFORE_MOTION_ERROR_N
    after_start = (t >= path.t[1] + 0.05) & (t < path.t[1] + WINDOW_S - 0.05)
    f12[after_start] = REFERENCE_N - TRANSIENT_ERROR_N
    after_corner = (t >= path.t[2] + 0.01) & (t < path.t[2] + 0.1)
    f12[after_corner] = REFERENCE_N + TRANSIENT_ERROR_N
    steady = (t >= path.t[1] + WINDOW_S + 0.3) & (t < path.t[1] + WINDOW_S + 0.4)
    f12[steady] = REFERENCE_N - STEADY_ERROR_N
    out = transport_metrics(_signals(path, t, f12), path, _task(), REFERENCE_N)
    assert out["internal_force_error_max_N"] == pytest.approx(STEADY_ERROR_N, abs=EXACT_TOL)
    assert out["internal_force_error_max_including_transients_N"] == pytest.approx(
        BEFORE_MOTION_ERROR_N, abs=EXACT_TOL
    )
    assert out["internal_force_final_N"] == REFERENCE_N
    assert "metrics_notes" not in out
    assert out["object_orientation_error_max_rad"] == pytest.approx(0.0, abs=ANGLE_TOL_RAD)


def test_the_first_sample_after_the_window_of_the_first_motion_counts():
    path = _path()
    t = np.arange(0.0, path.t[2], LOG_S)
    f12 = np.full(len(t), REFERENCE_N)
    k = int(np.argmax(t >= path.t[1] + WINDOW_S))  # the first counted sample
    f12[k] = REFERENCE_N + STEADY_ERROR_N
    f12[k - 1] = REFERENCE_N + TRANSIENT_ERROR_N  # the last sample inside the window
    out = transport_metrics(_signals(path, t, f12), path, _task(), REFERENCE_N)
    assert out["internal_force_error_max_N"] == pytest.approx(STEADY_ERROR_N, abs=EXACT_TOL)


def test_a_run_that_ends_before_the_first_motion_has_no_steady_error():
    path = _path()
    t = np.arange(0.0, PAUSE_S - 0.1, LOG_S)  # past the first window, before the first motion
    f12 = np.full(len(t), REFERENCE_N + BEFORE_MOTION_ERROR_N)
    out = transport_metrics(_signals(path, t, f12), path, _task(), REFERENCE_N)
    assert out["internal_force_error_max_N"] is None
    assert "internal_force_error_max_N" in out["metrics_notes"]
    assert out["internal_force_error_max_including_transients_N"] == pytest.approx(
        BEFORE_MOTION_ERROR_N, abs=EXACT_TOL
    )


def test_orientation_error_is_the_geodesic_angle_to_the_path():
    path = _path()
    tilt = 0.01  # [rad] a constant roll off the path's pose
    t = np.arange(0.0, path.t[3], 10 * LOG_S)
    out = transport_metrics(
        _signals(path, t, np.full(len(t), REFERENCE_N), tilt_rad=tilt), path, _task(), REFERENCE_N
    )
    for key in ("max", "rms", "final"):
        assert out[f"object_orientation_error_{key}_rad"] == pytest.approx(tilt, abs=ANGLE_TOL_RAD)
