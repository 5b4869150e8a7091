"""Rotations for the compiled kernels (numba): rotation matrix and quaternion, the rotation
log, roll-pitch-yaw, skew blocks."""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel

__all__ = [
    "SMALL_ANGLE2",
    "SMALL_ANGLE_SIN2",
    "axis_rotation",
    "quaternion_matrix",
    "quaternion_to_rotation",
    "rotation_exp",
    "rotation_log",
    "rotation_to_quaternion",
    "rpy_rotation",
    "skew_into",
]

#: Below this sin² of the angle the rotation log takes its small-angle form.
SMALL_ANGLE_SIN2 = 1e-12
#: Below this |φ|² the rotation exponential uses its series (as math.pose.rotation_exp).
SMALL_ANGLE2 = 1e-12


@kernel
def rotation_to_quaternion(R, q):
    # Shepperd's method, w >= 0 (pose.rotation_to_quaternion)
    m00, m01, m02 = R[0, 0], R[0, 1], R[0, 2]
    m10, m11, m12 = R[1, 0], R[1, 1], R[1, 2]
    m20, m21, m22 = R[2, 0], R[2, 1], R[2, 2]
    tr = m00 + m11 + m22
    best, kk = tr, 0
    if m00 > best:
        best, kk = m00, 1
    if m11 > best:
        best, kk = m11, 2
    if m22 > best:
        best, kk = m22, 3
    if kk == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q[0], q[1], q[2], q[3] = 0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s
    elif kk == 1:
        s = 2.0 * np.sqrt(1.0 + m00 - m11 - m22)
        q[0], q[1], q[2], q[3] = (m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s
    elif kk == 2:
        s = 2.0 * np.sqrt(1.0 + m11 - m00 - m22)
        q[0], q[1], q[2], q[3] = (m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s
    else:
        s = 2.0 * np.sqrt(1.0 + m22 - m00 - m11)
        q[0], q[1], q[2], q[3] = (m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s
    if q[0] < 0.0:
        for i in range(4):
            q[i] = -q[i]


@kernel
def quaternion_matrix(w, x, y, z, R):
    """R of the quaternion (w, x, y, z) scaled by 1 / |q|² (any nonzero norm), into ``R``."""
    s = 1.0 / (w * w + x * x + y * y + z * z)
    R[0, 0] = 1.0 - 2.0 * s * (y * y + z * z)
    R[0, 1] = 2.0 * s * (x * y - w * z)
    R[0, 2] = 2.0 * s * (x * z + w * y)
    R[1, 0] = 2.0 * s * (x * y + w * z)
    R[1, 1] = 1.0 - 2.0 * s * (x * x + z * z)
    R[1, 2] = 2.0 * s * (y * z - w * x)
    R[2, 0] = 2.0 * s * (x * z - w * y)
    R[2, 1] = 2.0 * s * (y * z + w * x)
    R[2, 2] = 1.0 - 2.0 * s * (x * x + y * y)


@kernel
def quaternion_to_rotation(q, R):
    n = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)


@kernel
def rotation_log(Rm, out):
    # control.orientation.rotation_log for floats
    r00, r01, r02 = Rm[0, 0], Rm[0, 1], Rm[0, 2]
    r10, r11, r12 = Rm[1, 0], Rm[1, 1], Rm[1, 2]
    r20, r21, r22 = Rm[2, 0], Rm[2, 1], Rm[2, 2]
    s0, s1, s2_ = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    s2 = s0 * s0 + s1 * s1 + s2_ * s2_
    if c < 0.0:
        B = np.empty((3, 3))
        B[0, 0], B[0, 1], B[0, 2] = r00 - c, 0.5 * (r01 + r10), 0.5 * (r02 + r20)
        B[1, 0], B[1, 1], B[1, 2] = 0.5 * (r01 + r10), r11 - c, 0.5 * (r12 + r21)
        B[2, 0], B[2, 1], B[2, 2] = 0.5 * (r02 + r20), 0.5 * (r12 + r21), r22 - c
        k = 0
        if B[1, 1] > B[k, k]:
            k = 1
        if B[2, 2] > B[k, k]:
            k = 2
        scale = 1.0 / np.sqrt(B[k, k] * (1.0 - c))
        a0, a1, a2 = B[0, k] * scale, B[1, k] * scale, B[2, k] * scale
        if a0 * s0 + a1 * s1 + a2 * s2_ < 0.0:
            a0, a1, a2 = -a0, -a1, -a2
        theta = np.arctan2(np.sqrt(s2), c) if s2 > 0.0 else np.pi
        out[0], out[1], out[2] = theta * a0, theta * a1, theta * a2
    else:
        if s2 < SMALL_ANGLE_SIN2:
            t = s2 / (c * c)
            factor = (1.0 - t / 3.0 + t * t / 5.0) / c
        else:
            sn = np.sqrt(s2)
            factor = np.arctan2(sn, c) / sn
        out[0], out[1], out[2] = factor * s0, factor * s1, factor * s2_


@kernel
def rpy_rotation(r, p, y, R):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr


@kernel
def skew_into(E, row, col, r, sign):
    # E[row:row+3, col:col+3] = sign * r×
    E[row, col + 1], E[row, col + 2] = -sign * r[2], sign * r[1]
    E[row + 1, col], E[row + 1, col + 2] = sign * r[2], -sign * r[0]
    E[row + 2, col], E[row + 2, col + 1] = -sign * r[1], sign * r[0]


@kernel
def axis_rotation(a, q, R):
    # Rodrigues: R = I + sin q [a]x + (1 - cos q) [a]x²  for a unit axis a
    s, c = np.sin(q), np.cos(q)
    t = 1.0 - c
    x, y, z = a[0], a[1], a[2]
    R[0, 0] = c + t * x * x
    R[0, 1] = t * x * y - s * z
    R[0, 2] = t * x * z + s * y
    R[1, 0] = t * x * y + s * z
    R[1, 1] = c + t * y * y
    R[1, 2] = t * y * z - s * x
    R[2, 0] = t * x * z - s * y
    R[2, 1] = t * y * z + s * x
    R[2, 2] = c + t * z * z


@kernel
def rotation_exp(phi, R):
    """Rodrigues' rotation exp(S(φ)) into R (math.pose.rotation_exp)."""
    x, y, z = phi[0], phi[1], phi[2]
    t2 = x * x + y * y + z * z
    if t2 < SMALL_ANGLE2:
        s, c = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        t = np.sqrt(t2)
        s, c = np.sin(t) / t, (1.0 - np.cos(t)) / t2
    R[0, 0], R[0, 1], R[0, 2] = 1.0 - c * (y * y + z * z), c * x * y - s * z, c * x * z + s * y
    R[1, 0], R[1, 1], R[1, 2] = c * x * y + s * z, 1.0 - c * (x * x + z * z), c * y * z - s * x
    R[2, 0], R[2, 1], R[2, 2] = c * x * z - s * y, c * y * z + s * x, 1.0 - c * (x * x + y * y)
