"""Object pose error of Abdallah Eq. (1): position difference and angle-axis orientation error."""

from __future__ import annotations

import math

import numpy as np

from drake_coop.errors import GeometryError
from drake_coop.math._validate import as_array, scalar_value, values

__all__ = ["ROTATION_ATOL", "SMALL_ANGLE_SIN2", "orientation_error", "pose_error", "rotation_log"]

#: Rotation matrices must satisfy ‖R Rᵀ − I‖_F <= ROTATION_ATOL and det R > 0.
ROTATION_ATOL = 1e-6

#: Below this value of sin²θ the angle-axis map uses its Taylor series in sin²θ (no square root
#: of a possibly-zero quantity on the derivative path).
SMALL_ANGLE_SIN2 = 1e-12

_I3 = np.eye(3)


def _check_rotation(name: str, R: np.ndarray) -> None:
    v = values(R)
    d = (v @ v.T - _I3).ravel()
    err = float(np.sqrt(d @ d))
    if not err <= ROTATION_ATOL:
        raise GeometryError(
            f"{name}: expected a rotation matrix (‖R Rᵀ − I‖_F <= {ROTATION_ATOL}), got {err:.3g}"
        )
    (a, b, c), (d_, e, f), (g, h, i) = v.tolist()
    det = a * (e * i - f * h) - b * (d_ * i - f * g) + c * (d_ * h - e * g)
    if det <= 0.0:
        raise GeometryError(f"{name}: expected a proper rotation (det = +1), got det = {det:.3g}")


def orientation_error(R, R_des) -> np.ndarray:
    """Angle-axis orientation error of R·R_desᵀ in world components, Abdallah Eq. (1) (Δy, angular
    part).

    Convention Δy = y − y*: the result is θ·a for the rotation R_err = R R_desᵀ that takes the
    desired orientation to the actual one (about world axis a by θ ∈ [0, π]); zero at R = R_des
    and ≈ the small rotation vector δ for R = exp(δ×) R_des.

    With s = vee(R_err − R_errᵀ)/2 = sinθ·a and c = (tr R_err − 1)/2 = cosθ the result is
    (atan2(|s|, c)/|s|)·s. For sin²θ < :data:`SMALL_ANGLE_SIN2` the factor is replaced by its
    series (1/c)(1 − t/3 + t²/5), t = |s|²/c², so AutoDiffXd derivatives are finite and exact at
    zero error. For θ > π/2 the axis is taken from the symmetric part
    (R_err + R_errᵀ)/2 − c I = (1 − c) a aᵀ (accurate up to θ = π). At exactly θ = π the sign of
    the axis is ambiguous (both are valid) and the map is not differentiable.

    Args:
        R: actual object orientation R_WO, shape (3, 3).
        R_des: desired orientation, shape (3, 3).

    Returns:
        Rotation vector θ·a, shape (3,) [rad].

    Raises:
        GeometryError: an argument is not a proper rotation matrix (tolerance ROTATION_ATOL).
    """
    Ra = as_array("R", R, (3, 3))
    Rd = as_array("R_des", R_des, (3, 3))
    _check_rotation("R", Ra)
    _check_rotation("R_des", Rd)
    return rotation_log((Ra @ Rd.T).tolist(), Ra.dtype == object or Rd.dtype == object)


def rotation_log(rows, generic: bool) -> np.ndarray:
    """Kernel of :func:`orientation_error`: the rotation vector of R_err given as nested lists
    (no validation: for per-tick callers that checked their inputs once)."""
    sqrt, atan2 = (np.sqrt, np.arctan2) if generic else (math.sqrt, math.atan2)
    # Scalar arithmetic on Python lists: ~10x cheaper than numpy indexing on 3x3 arrays.
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rows
    s0, s1, s2_ = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    s2 = s0 * s0 + s1 * s1 + s2_ * s2_
    s2v, cv = scalar_value(s2), scalar_value(c)
    if cv < 0.0:
        # θ > π/2: axis from the symmetric part (1 − c) a aᵀ, sign from s = sinθ·a.
        B = [
            [r00 - c, 0.5 * (r01 + r10), 0.5 * (r02 + r20)],
            [0.5 * (r01 + r10), r11 - c, 0.5 * (r12 + r21)],
            [0.5 * (r02 + r20), 0.5 * (r12 + r21), r22 - c],
        ]
        k = max(range(3), key=lambda j: scalar_value(B[j][j]))
        scale = 1.0 / sqrt(B[k][k] * (1.0 - c))
        axis = [B[0][k] * scale, B[1][k] * scale, B[2][k] * scale]
        if scalar_value(axis[0] * s0 + axis[1] * s1 + axis[2] * s2_) < 0.0:
            axis = [-x for x in axis]
        theta = atan2(sqrt(s2), c) if s2v > 0.0 else math.pi
        out = [theta * x for x in axis]
    else:
        if s2v < SMALL_ANGLE_SIN2:
            t = s2 / (c * c)
            factor = (1.0 - t / 3.0 + t * t / 5.0) / c
        else:
            sn = sqrt(s2)
            factor = atan2(sn, c) / sn
        out = [factor * s0, factor * s1, factor * s2_]
    return np.array(out, dtype=object if generic else float)


def pose_error(p, R, p_des, R_des) -> np.ndarray:
    """Object pose error Δy = (p − p*, orientation_error(R, R*)), Abdallah Eq. (1).

    Args:
        p: actual position of the object reference point, shape (3,) [m].
        R: actual orientation, shape (3, 3).
        p_des: desired position, shape (3,) [m].
        R_des: desired orientation, shape (3, 3).

    Returns:
        Δy, shape (6,) [m, rad].
    """
    dp = as_array("p", p, (3,)) - as_array("p_des", p_des, (3,))
    return np.concatenate([dp, orientation_error(R, R_des)])
