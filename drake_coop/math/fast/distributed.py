"""Szewczyk's per-arm law per tick, compiled: the float fast path of
:meth:`drake_coop.math.distributed_planner.ArmImpedanceLaw.step` for a 2-joint planar arm
(Eqs. 8–10, Fig. 8), with the arm's model evaluated in the same call.

Status codes (the caller then evaluates the numpy law, which raises the named error): 0 ok,
1 M not positive definite, 2 singular fingertip Jacobian, 3 non-finite torque.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.rigid_body import tree_dynamics

__all__ = ["arm_law_params", "arm_step_2dof", "arm_tick_from_state"]


def arm_law_params(law) -> np.ndarray:
    """(k_F, m, b, k) of an ArmImpedanceLaw's two contact-frame components, shape (8,)."""
    imp = law.impedance
    return np.ascontiguousarray(
        np.concatenate([law.force_gains, imp.mass, imp.damping, imp.stiffness])
    )


@kernel
def arm_step_2dof(M, c, J, Jdot_v, X, Xdot, F, ref, F_des, delta, params):
    """(status, τ (2,), δ̇ (2,)) — ArmImpedanceLaw._step_2dof on floats."""
    tau = np.zeros(2)
    dd = np.zeros(2)
    m00, m01, m11 = M[0, 0], M[0, 1], M[1, 1]
    j00, j01, j10, j11 = J[0, 0], J[0, 1], J[1, 0], J[1, 1]
    cp, sp = np.cos(ref[6]), np.sin(ref[6])
    fx, fy = F[0], F[1]
    Fc0, Fc1 = cp * fx + sp * fy, -sp * fx + cp * fy
    dd[0] = params[0] * (F_des[0] - Fc0)
    dd[1] = params[1] * (F_des[1] - Fc1)
    ex, ey = X[0] - ref[0], X[1] - ref[1]
    vx, vy = Xdot[0] - ref[2], Xdot[1] - ref[3]
    e0, e1 = cp * ex + sp * ey - delta[0], -sp * ex + cp * ey - delta[1]
    ed0, ed1 = cp * vx + sp * vy - dd[0], -sp * vx + cp * vy - dd[1]
    u0 = (params[4] * ed0 + params[6] * e0 + Fc0) / params[2]
    u1 = (params[5] * ed1 + params[7] * e1 + Fc1) / params[3]
    ax = ref[4] - (cp * u0 - sp * u1)
    ay = ref[5] - (sp * u0 + cp * u1)
    det = m00 * m11 - m01 * m01
    if not (det > 0.0 and m00 > 0.0):
        return 1, tau, dd
    i00, i01, i11 = m11 / det, -m01 / det, m00 / det
    x00, x10 = i00 * j00 + i01 * j01, i01 * j00 + i11 * j01
    x01, x11 = i00 * j10 + i01 * j11, i01 * j10 + i11 * j11
    g00, g01, g11 = j00 * x00 + j01 * x10, j00 * x01 + j01 * x11, j10 * x01 + j11 * x11
    b0 = ax + x00 * c[0] + x10 * c[1] - Jdot_v[0]
    b1 = ay + x01 * c[0] + x11 * c[1] - Jdot_v[1]
    gd = g00 * g11 - g01 * g01
    if not gd > 1e-12 * (g00 * g11):
        return 2, tau, dd
    f0 = (g11 * b0 - g01 * b1) / gd + fx
    f1 = (-g01 * b0 + g00 * b1) / gd + fy
    tau[0] = j00 * f0 + j10 * f1
    tau[1] = j01 * f0 + j11 * f1
    if not (np.isfinite(tau[0]) and np.isfinite(tau[1])):
        return 3, tau, dd
    return 0, tau, dd


@kernel
def arm_tick_from_state(x, F, ref, F_des, delta, tree_ints, tree_floats, params):
    """:func:`arm_step_2dof` with the arm's model (fingertip X = p, Ẋ = J q̇, planar rows) from
    :func:`~drake_coop.math.fast.rigid_body.tree_dynamics` at x = (q, q̇)."""
    q = x[:2].copy()
    v = x[2:].copy()
    M, c, p, _, J, Jdv = tree_dynamics(q, v, tree_ints, tree_floats)
    J2 = J[:2, :].copy()
    Xdot = np.empty(2)
    Xdot[0] = J2[0, 0] * v[0] + J2[0, 1] * v[1]
    Xdot[1] = J2[1, 0] * v[0] + J2[1, 1] * v[1]
    X = p[0, :2].copy()
    return arm_step_2dof(M, c, J2, Jdv[:2].copy(), X, Xdot, F, ref, F_des, delta, params)
