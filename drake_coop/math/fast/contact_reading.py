"""The fingertip contact sensor's arithmetic, compiled: per-finger forces, points and the
normal/tangential split from the plant's point-pair contacts
(:class:`~drake_coop.systems.contact_sensor.FingerContactSensor`; its Python part only copies
what Drake's ``ContactResults`` holds into one array).
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel

__all__ = ["RAW_FIELDS", "contact_reading", "held_points"]

#: Columns of :func:`contact_reading`'s ``raw`` rows, one per point pair between a fingertip and
#: the object: Drake's contact force on body B (3) [N], Drake's normal n̂_BA_W (3), the contact
#: point, world (3) [m], the slip speed [m/s], and +1 when the fingertip is body A (−1 when B).
RAW_FIELDS = 11


@kernel
def contact_reading(raw, fingers, k):
    """(forces (3k,), points (3k,), state (7k,)) of ``k`` fingers from ``m`` point pairs.

    Per finger: the force BY the fingertip ON the object f (the sum over its pairs) [N]; the
    point, the force-weighted mean of its pairs' points [m] (NaN for a zero force), or 0 while
    it has no contact; and the state (f_n = −f·n [N], |f_t| = |f + f_n n| [N], the largest
    slip speed [m/s], in contact 1/0, the object's outward normal n (3), its last pair's).

    Args:
        raw: (m, RAW_FIELDS) rows (see :data:`RAW_FIELDS`). fingers: (m,) each row's finger.
        k: the number of fingers.
    """
    f = np.zeros((k, 3))
    pw = np.zeros((k, 3))
    wsum = np.zeros(k)
    state = np.zeros((k, 7))
    for j in range(raw.shape[0]):
        i = fingers[j]
        s = raw[j, 10]  # the force on the object and its outward normal: B's when A is the finger
        mag = 0.0
        for a in range(3):
            mag += raw[j, a] * raw[j, a]
        mag = np.sqrt(mag)
        for a in range(3):
            f[i, a] += s * raw[j, a]
            pw[i, a] += mag * raw[j, 6 + a]
            state[i, 4 + a] = s * raw[j, 3 + a]
        wsum[i] += mag
        state[i, 2] = max(state[i, 2], raw[j, 9])
        state[i, 3] = 1.0
    points = np.zeros((k, 3))
    for i in range(k):
        if state[i, 3] != 0.0:
            fn = -(f[i, 0] * state[i, 4] + f[i, 1] * state[i, 5] + f[i, 2] * state[i, 6])
            state[i, 0] = fn
            ft = 0.0
            for a in range(3):
                d = f[i, a] + fn * state[i, 4 + a]
                ft += d * d
            state[i, 1] = np.sqrt(ft)
            for a in range(3):
                points[i, a] = pw[i, a] / wsum[i] if wsum[i] > 0.0 else np.nan
    return f.reshape(-1), points.reshape(-1), state.reshape(-1)


@kernel
def held_points(points, state, held):
    """The contact points to report (3k,): each finger's sensed point while it is in contact and
    finite, else its ``held`` last point."""
    out = held.copy()
    k = held.shape[0] // 3
    for i in range(k):
        if state[7 * i + 3] != 0.0:
            x, y, z = points[3 * i], points[3 * i + 1], points[3 * i + 2]
            if np.isfinite(x) and np.isfinite(y) and np.isfinite(z):
                out[3 * i], out[3 * i + 1], out[3 * i + 2] = x, y, z
    return out
