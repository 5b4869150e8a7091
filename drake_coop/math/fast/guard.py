"""The run guard's per-step check, compiled (see :mod:`drake_coop.systems.run_guard`).

From the plant state x and the true grasp forces f, with the object's pose read from its joint
(a quaternion floating joint (qw, qx, qy, qz, x, y, z), an RPY floating joint (r, p, y, x, y, z)
or a planar joint (x, y, θ), each between the world and the object's body frame):

* contact points p_i = p_WO + R_WO p_OCi and their inward normals R_WO n_Oi;
* per contact the force magnitude |f_i| and, for hands, the torque magnitude |t_i|;
* per point contact the pull −f_i·n_i;
* the internal force s (f_1 − f_2)·u_12 of two contacts, u_12 = (p_2 − p_1)/|p_2 − p_1|
  (Abdallah Eq. 15: s = 1; Szewczyk's η, each contact's push: s = 1/2);
* the distance of the object from its desired position.

Returns (code, value, bound, index) of the first violated bound (code 0: none) and the peaks.
Codes: 1 non-finite state, 2 non-finite force, 3 contact force, 4 contact torque, 5 tension,
6 internal-force error, 7 object excursion.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.rotations import quaternion_matrix

__all__ = ["QUANTITIES", "guard_check"]

#: The quantity of each violation code (index = code).
QUANTITIES = (
    "",
    "plant_state",
    "grasp_forces",
    "contact_force_N",
    "contact_torque_Nm",
    "contact_tension_N",
    "internal_force_error_N",
    "object_excursion_m",
)
#: Object joint kinds.
QUATERNION, RPY, PLANAR = 0, 1, 2


@kernel
def _object_pose(x, kind, start, R, p):
    if kind == QUATERNION:
        quaternion_matrix(x[start], x[start + 1], x[start + 2], x[start + 3], R)
        p[0], p[1], p[2] = x[start + 4], x[start + 5], x[start + 6]
    elif kind == RPY:
        r, pi, y = x[start], x[start + 1], x[start + 2]
        cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(pi), np.sin(pi), np.cos(y), np.sin(y)
        R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
        R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
        R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr
        p[0], p[1], p[2] = x[start + 3], x[start + 4], x[start + 5]
    else:
        th = x[start + 2]
        c, s_ = np.cos(th), np.sin(th)
        R[0, 0], R[0, 1], R[0, 2] = c, -s_, 0.0
        R[1, 0], R[1, 1], R[1, 2] = s_, c, 0.0
        R[2, 0], R[2, 1], R[2, 2] = 0.0, 0.0, 1.0
        p[0], p[1], p[2] = x[start], x[start + 1], 0.0


#: :func:`guard_check`'s integer layout: the object joint's kind and position start, the number
#: of contacts, the internal-force check on/off, then per contact (rows, point flag) from
#: GI_CONTACTS.
GI_KIND, GI_START, GI_COUNT, GI_INTERNAL, GI_CONTACTS = 0, 1, 2, 3, 4
#: Its float layout: the bounds and the internal-force reference and scale, then per contact
#: p_OC (3) and n_OC (3) from GF_CONTACTS.
GF_MAX_FORCE, GF_MAX_TORQUE, GF_MAX_PULL, GF_INTERNAL_BOUND = 0, 1, 2, 3
GF_REFERENCE, GF_SCALE, GF_MAX_EXCURSION, GF_CONTACTS = 4, 5, 6, 7


@kernel
def guard_check(x, f, p_des, ints, floats, peaks):
    """(code, value, bound, index): the first violation (code 0: none); updates ``peaks`` (8,)
    in place (indexed by code) with the largest force, torque, pull, internal-force error and
    excursion.

    Args:
        x: plant state, shape (nx,). f: stacked grasp forces. p_des: desired object position.
        ints: (joint kind, position start, number of contacts k, internal force on/off, then per
            contact its rows (6 or 3) and point flag).
        floats: (max force, max torque, max pull, internal-force bound, reference, scale,
            max excursion, then per contact p_OC (3) and n_OC (3)).
        peaks: running maxima, shape (8,) (indexed by code).
    """
    for i in range(x.shape[0]):
        if not np.isfinite(x[i]):
            return 1, np.nan, np.nan, i
    for i in range(f.shape[0]):
        if not np.isfinite(f[i]):
            return 2, np.nan, np.nan, i
    kind, start, k, with_internal = ints[GI_KIND], ints[GI_START], ints[GI_COUNT], ints[GI_INTERNAL]
    f_max, t_max, pull_max = floats[GF_MAX_FORCE], floats[GF_MAX_TORQUE], floats[GF_MAX_PULL]
    e_bound, f_ref = floats[GF_INTERNAL_BOUND], floats[GF_REFERENCE]
    scale, d_max = floats[GF_SCALE], floats[GF_MAX_EXCURSION]
    R = np.empty((3, 3))
    p = np.empty(3)
    _object_pose(x, kind, start, R, p)
    pts = np.empty((k, 3))
    row = 0
    for i in range(k):
        rows, point = ints[GI_CONTACTS + 2 * i], ints[GI_CONTACTS + 1 + 2 * i]
        o = GF_CONTACTS + 6 * i
        for a in range(3):
            pts[i, a] = (
                p[a] + R[a, 0] * floats[o] + R[a, 1] * floats[o + 1] + R[a, 2] * floats[o + 2]
            )
        fx, fy, fz = f[row], f[row + 1], f[row + 2]
        mag = np.sqrt(fx * fx + fy * fy + fz * fz)
        peaks[3] = max(peaks[3], mag)
        if mag > f_max:
            return 3, mag, f_max, i
        if rows == 6:
            tm = np.sqrt(f[row + 3] ** 2 + f[row + 4] ** 2 + f[row + 5] ** 2)
            peaks[4] = max(peaks[4], tm)
            if tm > t_max:
                return 4, tm, t_max, i
        if point:
            pull = 0.0
            for a in range(3):
                n_a = R[a, 0] * floats[o + 3] + R[a, 1] * floats[o + 4] + R[a, 2] * floats[o + 5]
                pull -= f[row + a] * n_a
            peaks[5] = max(peaks[5], pull)
            if pull > pull_max:
                return 5, pull, pull_max, i
        row += rows
    if with_internal and k == 2:
        d0, d1, d2 = pts[1, 0] - pts[0, 0], pts[1, 1] - pts[0, 1], pts[1, 2] - pts[0, 2]
        dn = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        r2 = ints[GI_CONTACTS]  # the first contact's rows: where the second one's start
        s = 0.0
        if dn > 0.0:
            s = (
                ((f[0] - f[r2]) * d0 + (f[1] - f[r2 + 1]) * d1 + (f[2] - f[r2 + 2]) * d2)
                * scale
                / dn
            )
        err = abs(s - f_ref)
        peaks[6] = max(peaks[6], err)
        if err > e_bound:
            return 6, err, e_bound, -1
    e0, e1, e2 = p[0] - p_des[0], p[1] - p_des[1], p[2] - p_des[2]
    d = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
    peaks[7] = max(peaks[7], d)
    if d > d_max:
        return 7, d, d_max, -1
    return 0, 0.0, 0.0, -1


# ------------------------------------------------------------------------ sensor validation

#: validator_step events
V_OK, V_FAULT_START, V_FAULT, V_CLEARED, V_BRAKE = 0, 1, 2, 3, 4
#: validator fault kinds
K_NON_FINITE, K_STALE = 1, 2


@kernel
def validator_step(u, s, stale_ticks, hold_ticks):
    """One tick of :class:`drake_coop.systems.sensor_validator.SensorValidator`, updating its
    state ``s`` in place: s = (last valid (n), previous sample (n), bad ticks, identical ticks,
    mode, open).

    Returns (event, kind, index): event V_OK, V_FAULT_START (a fault episode begins),
    V_FAULT (it goes on), V_CLEARED (a valid sample ends it), V_BRAKE (the hold ran out:
    mode latches 2); kind K_NON_FINITE or K_STALE; index the first non-finite component (−1).
    """
    n = u.shape[0]
    kind, index = 0, -1
    for i in range(n):
        if not np.isfinite(u[i]):
            kind, index = K_NON_FINITE, i
            break
    same = s[2 * n + 1]
    if kind == 0:
        equal = True
        for i in range(n):
            if u[i] != s[n + i]:
                equal = False
                break
        same = same + 1.0 if equal else 0.0
        if same >= stale_ticks:
            kind = K_STALE
    else:
        same = 0.0
    for i in range(n):
        s[n + i] = u[i]
    s[2 * n + 1] = same
    mode, was_open = s[2 * n + 2], s[2 * n + 3] != 0.0
    if kind == 0:
        for i in range(n):
            s[i] = u[i]
        s[2 * n] = 0.0
        if mode == 1.0:
            s[2 * n + 2] = 0.0
        if was_open:
            s[2 * n + 3] = 0.0
            return V_CLEARED, 0, -1
        return V_OK, 0, -1
    s[2 * n] += 1.0
    s[2 * n + 3] = 1.0
    event = V_FAULT if was_open else V_FAULT_START
    if mode != 2.0:
        if s[2 * n] > hold_ticks:
            s[2 * n + 2] = 2.0
            event = V_BRAKE
        else:
            s[2 * n + 2] = 1.0
    return event, kind, index


# ---------------------------------------------------------------------- consistency monitor


@kernel
def consistency_tick(f, rows, v_frames, mass, g, ext, P, impulse, vel, count, period, m):
    """One sample of :class:`drake_coop.systems.consistency_monitor.ForceConsistencyMonitor`.

    Writes this sample into the rings ``impulse`` and ``vel`` (shape (m + 1, 3)) at
    ``count % (m + 1)`` and, once m samples precede it, returns the residual r of the module
    docstring of that class (its observable part P r) over the last m samples; else zeros.

    Args:
        f: stacked grasp forces; rows: the first row of each contact's force (k,).
        v_frames: the contact frames' velocities (k, 3) [m/s].
        mass [kg], g (3,) [m/s²], ext (3,) [N]: the object's mass, gravity, known external force.
        P: (3, 3) projector onto the observable components.
        count: samples taken before this one. period: the sample period [s].
    """
    k = rows.shape[0]
    slot = count % (m + 1)
    for a in range(3):
        total = mass * g[a] + ext[a]
        for i in range(k):
            total += f[rows[i] + a]
        impulse[slot, a] = total * period
        s = 0.0
        for i in range(k):
            s += v_frames[i, a]
        vel[slot, a] = s / k
    r = np.zeros(3)
    if count < m:
        return r
    oldest = (count + 1) % (m + 1)
    d = np.zeros(3)
    for a in range(3):
        J = 0.0
        for j in range(m + 1):
            if j != oldest:
                J += impulse[j, a]
        d[a] = (J - mass * (vel[slot, a] - vel[oldest, a])) / (m * period)
    for a in range(3):
        r[a] = P[a, 0] * d[0] + P[a, 1] * d[1] + P[a, 2] * d[2]
    return r
