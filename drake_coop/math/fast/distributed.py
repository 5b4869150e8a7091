"""Szewczyk's distributed impedance per tick, compiled (the float fast path):

* the per-arm law, :meth:`drake_coop.math.distributed_planner.ArmImpedanceLaw.step` for a
  2-joint planar arm (Eqs. 8–10, Fig. 8), with the arm's model evaluated in the same call;
* the shared reference planner, :meth:`DistributedReferencePlanner.plan` for two planar
  contacts (Eqs. 11–14), and its exact zero-order-hold filter step.

Status codes (the caller then evaluates the numpy law, which raises the named error): 0 ok,
1 M not positive definite, 2 singular fingertip Jacobian, 3 non-finite torque or reference.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel, warm_up
from drake_coop.math.fast.rigid_body import tree_dynamics

__all__ = [
    "ARM_DAMPING",
    "ARM_FORCE_GAIN",
    "ARM_MASS",
    "ARM_PARAMS_SIZE",
    "ARM_STIFFNESS",
    "PLAN_CONTACTS",
    "PLAN_CONTACT_SIZE",
    "PLAN_INERTIA",
    "PLAN_KC",
    "PLAN_MASS",
    "PLAN_OBJECT_FRAMES",
    "PLAN_R_O",
    "arm_law_params",
    "arm_step_2dof",
    "arm_tick_from_state",
    "plan_two_contacts",
    "planner_params",
    "warm_up_plan",
]


#: :func:`arm_law_params`' layout: where each pair (contact-frame components 0, 1) starts.
ARM_FORCE_GAIN, ARM_MASS, ARM_DAMPING, ARM_STIFFNESS, ARM_PARAMS_SIZE = 0, 2, 4, 6, 8
#: :func:`planner_params`' layout: m, I, k_c, the object-frames flag, r¹_O, r²_O (2 each),
#: then PLAN_CONTACT_SIZE floats per contact (B_x, B_y, K_x, K_y, φ⁰) from PLAN_CONTACTS.
PLAN_MASS, PLAN_INERTIA, PLAN_KC, PLAN_OBJECT_FRAMES, PLAN_R_O, PLAN_CONTACTS = 0, 1, 2, 3, 4, 8
PLAN_CONTACT_SIZE = 5


def arm_law_params(law) -> np.ndarray:
    """(k_F, m, b, k) of an ArmImpedanceLaw's two contact-frame components, shape (8,)
    (layout ``ARM_*``)."""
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
    dd[0] = params[ARM_FORCE_GAIN] * (F_des[0] - Fc0)
    dd[1] = params[ARM_FORCE_GAIN + 1] * (F_des[1] - Fc1)
    ex, ey = X[0] - ref[0], X[1] - ref[1]
    vx, vy = Xdot[0] - ref[2], Xdot[1] - ref[3]
    e0, e1 = cp * ex + sp * ey - delta[0], -sp * ex + cp * ey - delta[1]
    ed0, ed1 = cp * vx + sp * vy - dd[0], -sp * vx + cp * vy - dd[1]
    u0 = (params[ARM_DAMPING] * ed0 + params[ARM_STIFFNESS] * e0 + Fc0) / params[ARM_MASS]
    u1 = (params[ARM_DAMPING + 1] * ed1 + params[ARM_STIFFNESS + 1] * e1 + Fc1) / params[
        ARM_MASS + 1
    ]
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


def planner_params(planner) -> np.ndarray:
    """The float parameters of a two-contact DistributedReferencePlanner for
    :func:`plan_two_contacts`: (m, I, k_c, object-frames flag, r¹_O, r²_O, then per contact
    B_x, B_y, K_x, K_y, φ⁰), shape (18,) (layout ``PLAN_*``)."""
    if planner.n != 2:
        raise ValueError(f"planner_params: expected two contacts, got {planner.n}")
    head = [
        planner.mass,
        planner.inertia,
        planner.contact_stiffness,
        1.0 if planner.frame_mode == "object" else 0.0,
        *planner.r_O.reshape(-1).tolist(),
    ]
    for c in planner._contact_floats:
        head += list(c)
    return np.ascontiguousarray(np.array(head, dtype=float))


@kernel
def plan_two_contacts(x_des, eta, F_ext, x_plus, params):
    """(status, references (2, 7), F̃_c (2, 2) [N], Ẋ₊ (4,) [m/s], φ (2,) [rad]) — the float
    path of DistributedReferencePlanner.plan (Eqs. 11–14) for two planar contacts.

    Args:
        x_des: desired object (x, y, θ, ẋ, ẏ, θ̇, ẍ, ÿ, θ̈), shape (9,).
        eta: desired internal load η̃ [N]. F_ext: (F_x, F_y, M_z), shape (3,).
        x_plus: filter states X̃₊, contact components, shape (4,) [m].
        params: :func:`planner_params`.
    """
    x, y, th = x_des[0], x_des[1], x_des[2]
    xd, yd, thd = x_des[3], x_des[4], x_des[5]
    xdd, ydd, thdd = x_des[6], x_des[7], x_des[8]
    mass, inertia, kc = params[PLAN_MASS], params[PLAN_INERTIA], params[PLAN_KC]
    object_frames = params[PLAN_OBJECT_FRAMES] != 0.0
    ct, st = np.cos(th), np.sin(th)
    r = np.empty((2, 2))
    for i in range(2):
        a, b = params[PLAN_R_O + 2 * i], params[PLAN_R_O + 1 + 2 * i]
        r[i, 0] = ct * a - st * b
        r[i, 1] = st * a + ct * b
    # W♯ b in closed form (see DistributedReferencePlanner._plan_float)
    w0, w1, w2 = mass * xdd - F_ext[0], mass * ydd - F_ext[1], inertia * thdd - F_ext[2]
    sx, sy = r[0, 0] + r[1, 0], r[0, 1] + r[1, 1]
    dx, dy = r[1, 0] - r[0, 0], r[1, 1] - r[0, 1]
    dd = dx * dx + dy * dy
    y2 = (w2 + 0.5 * (sy * w0 - sx * w1)) / (0.5 * dd)
    y0, y1 = 0.5 * (w0 + sy * y2), 0.5 * (w1 - sx * y2)
    dn = np.sqrt(dd)
    ux, uy = eta * dx / dn, eta * dy / dn
    F_base = np.empty((2, 2))
    F_base[0, 0] = y0 - r[0, 1] * y2 + ux
    F_base[0, 1] = y1 + r[0, 0] * y2 + uy
    F_base[1, 0] = y0 - r[1, 1] * y2 - ux
    F_base[1, 1] = y1 + r[1, 0] * y2 - uy
    refs = np.empty((2, 7))
    F_c = np.empty((2, 2))
    rates = np.empty(4)
    phis = np.empty(2)
    for i in range(2):
        fx, fy = F_base[i, 0], F_base[i, 1]
        o = PLAN_CONTACTS + PLAN_CONTACT_SIZE * i
        bx, by, kx, ky, phi0 = params[o], params[o + 1], params[o + 2], params[o + 3], params[o + 4]
        phi = th + phi0 if object_frames else np.arctan2(-fx, fy)
        c, s_ = np.cos(phi), np.sin(phi)
        fcx, fcy = c * fx + s_ * fy, -s_ * fx + c * fy
        px, py = x_plus[2 * i], x_plus[2 * i + 1]
        rx_, ry_ = (fcx - kx * px) / bx, (fcy - ky * py) / by
        if kc != 0.0:
            ox, oy = px + fcx / kc, py + fcy / kc
        else:
            ox, oy = px, py
        rix, riy = r[i, 0], r[i, 1]
        Rox, Roy = c * ox - s_ * oy, s_ * ox + c * oy
        phi_dot = thd if object_frames else 0.0
        refs[i, 0] = x + rix + Rox
        refs[i, 1] = y + riy + Roy
        refs[i, 2] = xd - thd * riy + (c * rx_ - s_ * ry_) - phi_dot * Roy
        refs[i, 3] = yd + thd * rix + (s_ * rx_ + c * ry_) + phi_dot * Rox
        refs[i, 4] = xdd - thdd * riy - thd * thd * rix
        refs[i, 5] = ydd + thdd * rix - thd * thd * riy
        refs[i, 6] = phi
        F_c[i, 0], F_c[i, 1] = fcx, fcy
        rates[2 * i], rates[2 * i + 1] = rx_, ry_
        phis[i] = phi
    if not np.all(np.isfinite(refs)):
        return 3, refs, F_c, rates, phis
    return 0, refs, F_c, rates, phis


def warm_up_plan(params, discrete: bool) -> float:
    """Compiles (first run) or loads :func:`plan_two_contacts` for the filter state X̃₊ as a system
    passes it: a read-only state view when ``discrete`` (numba compiles one specialization
    per array type); returns the seconds it took."""
    x_plus = np.zeros(4)
    x_plus.flags.writeable = not discrete
    return warm_up(
        "plan_two_contacts", plan_two_contacts, np.zeros(9), 0.0, np.zeros(3), x_plus, params
    )
