"""The fingertip sensor's compiled arithmetic (math/fast/contact_reading.py) against the same
quantities computed independently with numpy from the point pairs: a finger with two pairs
(summed, force-weighted point), a finger that is body B of its pair (Drake's force and normal
flipped), a finger without contact (zeros, its held point reported)."""

import numpy as np

from drake_coop.math.fast.contact_reading import RAW_FIELDS, contact_reading, held_points

ATOL = 1e-12


def _pair(force_on_B, nhat_BA, point, slip, finger_is_A):
    return np.r_[force_on_B, nhat_BA, point, slip, 1.0 if finger_is_A else -1.0]


def test_contact_reading_equals_numpy():
    rng = np.random.default_rng(3)
    n0 = np.array([0.0, 0.0, 1.0])
    pairs = [  # (finger, force on B, n̂_BA, point, slip, finger is A)
        (0, rng.normal(size=3), n0, rng.normal(size=3), 0.01, True),
        (0, rng.normal(size=3), n0, rng.normal(size=3), 0.03, True),
        (2, rng.normal(size=3), np.array([1.0, 0.0, 0.0]), rng.normal(size=3), 0.02, False),
    ]
    raw = np.array([_pair(F, n, p, s, a) for _, F, n, p, s, a in pairs])
    assert raw.shape[1] == RAW_FIELDS
    f, points, state = contact_reading(raw, np.array([i for i, *_ in pairs], np.int64), 3)
    f, points, state = f.reshape(3, 3), points.reshape(3, 3), state.reshape(3, 7)
    # finger 1: two pairs as A, the force on the object is Drake's force on B
    F = pairs[0][1] + pairs[1][1]
    w = [np.linalg.norm(pairs[0][1]), np.linalg.norm(pairs[1][1])]
    np.testing.assert_allclose(f[0], F, atol=ATOL)
    np.testing.assert_allclose(points[0], (w[0] * pairs[0][3] + w[1] * pairs[1][3]) / sum(w))
    fn = -F @ n0
    np.testing.assert_allclose(state[0], [fn, np.linalg.norm(F + fn * n0), 0.03, 1.0, *n0])
    # finger 3 is body B: the force on the object and its outward normal flip
    F3, n3 = -pairs[2][1], -pairs[2][2]
    fn3 = -F3 @ n3
    np.testing.assert_allclose(f[2], F3, atol=ATOL)
    np.testing.assert_allclose(state[2], [fn3, np.linalg.norm(F3 + fn3 * n3), 0.02, 1.0, *n3])
    # finger 2: no contact
    assert not f[1].any() and not state[1].any()
    held = np.arange(9.0)
    out = held_points(points.reshape(-1), state.reshape(-1), held).reshape(3, 3)
    np.testing.assert_allclose(out[[0, 2]], points[[0, 2]], atol=ATOL)
    np.testing.assert_array_equal(out[1], held[3:6])


def test_zero_force_contact_keeps_the_held_point():
    raw = np.array([_pair(np.zeros(3), [0.0, 0.0, 1.0], [1.0, 2.0, 3.0], 0.0, True)])
    f, points, state = contact_reading(raw, np.array([1], np.int64), 3)
    assert np.isnan(points[3:6]).all() and state[7 + 3] == 1.0
    held = np.arange(9.0)
    np.testing.assert_array_equal(held_points(points, state, held), held)
