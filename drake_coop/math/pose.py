"""Rotation helpers for object-pose estimation and references (scalar-generic, no Drake).

Abdallah Sec. VII-A represents the object orientation with xyz Euler angles; here they are
roll-pitch-yaw angles (r, p, y) with R = Rz(y) Ry(p) Rx(r) — rotations about the fixed world
x, then y, then z axes — the same convention as Drake's ``RollPitchYaw``.
"""

from __future__ import annotations

import math

import numpy as np

from drake_coop.errors import GeometryError, ShapeError
from drake_coop.math._validate import as_array, scalar_value, values

__all__ = [
    "mean_rotation",
    "mean_rotation_unchecked",
    "quaternion_to_rotation",
    "rotation_to_quaternion",
    "rotation_exp",
    "rpy_rates_to_angular",
    "rpy_rows",
    "rpy_to_rotation",
]


def rpy_to_rotation(rpy) -> np.ndarray:
    """R = Rz(y) Ry(p) Rx(r) from roll-pitch-yaw (xyz Euler) angles [rad], shape (3,) → (3, 3)."""
    a = as_array("rpy", rpy, (3,))
    generic = a.dtype == object
    return np.array(rpy_rows(a.tolist(), generic), dtype=object if generic else float)


def rpy_rows(rpy, generic: bool) -> list:
    """Kernel of :func:`rpy_to_rotation` on Python scalars, nested lists (no validation:
    for per-tick callers that checked their inputs once)."""
    sin, cos = (np.sin, np.cos) if generic else (math.sin, math.cos)
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = cos(r), sin(r), cos(p), sin(p), cos(y), sin(y)
    return [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]


def rpy_rates_to_angular(rpy, rpy_dot, rpy_ddot):
    """Angular velocity ω and acceleration α (world components) of R = Rz(y) Ry(p) Rx(r) from
    the roll-pitch-yaw angles and their first two time derivatives.

    ω = E ṙ with E = [Rz Ry x̂, Rz ŷ, ẑ] = [(c_y c_p, s_y c_p, −s_p), (−s_y, c_y, 0), (0, 0, 1)];
    α = E r̈ + Ė ṙ. Scalar-generic (float or AutoDiffXd object arrays).

    Args:
        rpy, rpy_dot, rpy_ddot: (r, p, y) [rad] and rates [rad/s, rad/s²], shape (3,) each.

    Returns:
        (ω, α), shape (3,) each [rad/s, rad/s²].
    """
    a = as_array("rpy", rpy, (3,))
    d = as_array("rpy_dot", rpy_dot, (3,))
    dd = as_array("rpy_ddot", rpy_ddot, (3,))
    generic = any(x.dtype == object for x in (a, d, dd))
    sin, cos = (np.sin, np.cos) if generic else (math.sin, math.cos)
    _, p, y = a.tolist()
    rd, pd, yd = d.tolist()
    cp, sp, cy, sy = cos(p), sin(p), cos(y), sin(y)
    E = [[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]]
    Ed = [
        [-sy * cp * yd - cy * sp * pd, -cy * yd, 0.0],
        [cy * cp * yd - sy * sp * pd, -sy * yd, 0.0],
        [-cp * pd, 0.0, 0.0],
    ]
    dt = object if generic else float
    E_, Ed_ = np.array(E, dtype=dt), np.array(Ed, dtype=dt)
    return E_ @ d, E_ @ dd + Ed_ @ d


def rotation_exp(phi) -> np.ndarray:
    """Rotation matrix exp(S(φ)) of a rotation vector φ (Rodrigues' formula), shape (3,) →
    (3, 3); the inverse of :func:`~drake_coop.math.control.rotation_log` for |φ| < π.

    Scalar-generic; the small-angle branch (|φ|² < 1e-12) uses the second-order series.
    """
    a = as_array("phi", phi, (3,))
    generic = a.dtype == object
    x, y, z = a.tolist()
    t2 = x * x + y * y + z * z
    if scalar_value(t2) < 1e-12:
        s, c = 1.0 - t2 / 6.0, 0.5 - t2 / 24.0
    else:
        sqrt, sin, cos = (np.sqrt, np.sin, np.cos) if generic else (math.sqrt, math.sin, math.cos)
        t = sqrt(t2)
        s, c = sin(t) / t, (1.0 - cos(t)) / t2
    rows = [
        [1.0 - c * (y * y + z * z), c * x * y - s * z, c * x * z + s * y],
        [c * x * y + s * z, 1.0 - c * (x * x + z * z), c * y * z - s * x],
        [c * x * z - s * y, c * y * z + s * x, 1.0 - c * (x * x + y * y)],
    ]
    return np.array(rows, dtype=object if generic else float)


def rotation_to_quaternion(R) -> np.ndarray:
    """Unit quaternion (w, x, y, z) with w >= 0 of a rotation matrix (Shepperd's method).

    The branch is chosen on the float values, so AutoDiffXd derivatives are exact.
    """
    Ra = as_array("R", R, (3, 3))
    return _quaternion(Ra)


def _quaternion(Ra: np.ndarray) -> np.ndarray:
    # Kernel of rotation_to_quaternion (no validation).
    generic = Ra.dtype == object
    return np.array(_quaternion_list(Ra.tolist(), generic), dtype=object if generic else float)


def _quaternion_list(rows, generic: bool) -> list:
    # Shepperd's method on Python scalars (floats or AutoDiffXd; comparisons use the values).
    sqrt = np.sqrt if generic else math.sqrt
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = rows
    tr = m00 + m11 + m22
    cand = [tr, m00, m11, m22]
    k = max(range(4), key=lambda i: cand[i])
    if k == 0:
        s = 2.0 * sqrt(1.0 + tr)
        q = [0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s]
    elif k == 1:
        s = 2.0 * sqrt(1.0 + m00 - m11 - m22)
        q = [(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s]
    elif k == 2:
        s = 2.0 * sqrt(1.0 + m11 - m00 - m22)
        q = [(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s]
    else:
        s = 2.0 * sqrt(1.0 + m22 - m00 - m11)
        q = [(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s]
    return [-x for x in q] if q[0] < 0.0 else q


def quaternion_to_rotation(q) -> np.ndarray:
    """Rotation matrix of a quaternion (w, x, y, z) (normalized here), shape (4,) → (3, 3)."""
    a = as_array("q", q, (4,))
    if not float(np.linalg.norm(values(a))) > 1e-12:
        raise GeometryError(f"q: expected a nonzero quaternion, got {values(a).tolist()}")
    return _rotation(a)


def _rotation(a: np.ndarray) -> np.ndarray:
    # Kernel of quaternion_to_rotation (no validation).
    generic = a.dtype == object
    return np.array(_rotation_list(a.tolist(), generic), dtype=object if generic else float)


def _rotation_list(q, generic: bool) -> list:
    sqrt = np.sqrt if generic else math.sqrt
    n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def mean_rotation(Rs) -> np.ndarray:
    """Mean of k rotations: normalized sum of their sign-aligned unit quaternions.

    Exact for equal rotations and the chordal L2 mean to first order for nearby ones (the
    hands' estimates of one object orientation differ only by the grasp deflection).

    Args:
        Rs: shape (k, 3, 3).
    Returns:
        shape (3, 3).
    """
    a = np.asarray(Rs) if not (isinstance(Rs, np.ndarray) and Rs.dtype == object) else Rs
    if a.ndim != 3 or a.shape[1:] != (3, 3) or a.shape[0] < 1:
        raise ShapeError(f"Rs: expected shape (k, 3, 3) with k >= 1, got {a.shape}")
    for R in a:
        v = values(as_array("Rs", R, (3, 3)))
        if not (np.allclose(v @ v.T, np.eye(3), atol=1e-6) and np.linalg.det(v) > 0):
            raise GeometryError(f"Rs: expected rotation matrices, got {v.tolist()}")
    return mean_rotation_unchecked(a)


def mean_rotation_unchecked(a) -> np.ndarray:
    """Kernel of :func:`mean_rotation` (no validation); ``a`` is a sequence of 3x3 arrays."""
    generic = any(R.dtype == object for R in a)
    qs = [_quaternion_list(R.tolist(), generic) for R in a]
    total = list(qs[0])
    for q in qs[1:]:
        sign = (
            1.0
            if q[0] * qs[0][0] + q[1] * qs[0][1] + q[2] * qs[0][2] + q[3] * qs[0][3] >= 0.0
            else -1.0
        )
        total = [t + sign * x for t, x in zip(total, q)]
    return np.array(_rotation_list(total, generic), dtype=object if generic else float)
