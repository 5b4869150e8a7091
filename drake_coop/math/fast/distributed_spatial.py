"""Szewczyk's distributed impedance in 3-D per tick, compiled (the float fast path):

* the per-arm 6-D law, :meth:`drake_coop.math.distributed_spatial.SpatialArmImpedanceLaw.step`,
  with the arm's model evaluated in the same call (:func:`hand_tick_from_state`);
* the shared SE(3) planner, :meth:`~drake_coop.math.distributed_spatial.SpatialReferencePlanner
  .plan` for two hands (:func:`plan_two_hands`).

The numpy classes stay the reference (and the AutoDiffXd path); tests check the planner against
them to rtol 1e-10 and the per-arm tick to 1e-13 × cond(J M⁻¹ Jᵀ) (both routes lose digits in
proportion to that condition number: 1e-12 at cond 2.5e6). Status codes (the caller then
evaluates the numpy law, which raises the named error): 0 ok, 1 M not positive definite, 2
J M⁻¹ Jᵀ not positive definite (a singular hand Jacobian), 3 non-finite result.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel, warm_up
from drake_coop.math.fast.linalg import chol_solve, cholesky, cross_into, mm, mtm, mtv, mv
from drake_coop.math.fast.rigid_body import tree_dynamics
from drake_coop.math.fast.rotations import rotation_exp, rotation_log, rpy_rotation

__all__ = [
    "HAND_DAMPING",
    "HAND_FORCE_GAIN",
    "HAND_MASS",
    "HAND_NULL_DAMPING",
    "HAND_NULL_STIFFNESS",
    "HAND_POSTURE",
    "HAND_STIFFNESS",
    "PLANNER_SIZE",
    "PLAN_B",
    "PLAN_COMPLIANCE",
    "PLAN_GRAVITY",
    "PLAN_INERTIA",
    "PLAN_K",
    "PLAN_MASS",
    "PLAN_R_O",
    "PLAN_R_OG",
    "hand_law_params",
    "hand_tick_from_state",
    "plan_two_hands",
    "planner_params",
    "warm_up_plan",
]

#: :func:`hand_law_params`' layout: where each 6-vector (per hand-frame component) starts, the
#: null-space damping and stiffness, and the posture q_n (n entries) from HAND_POSTURE.
HAND_MASS, HAND_DAMPING, HAND_STIFFNESS, HAND_FORCE_GAIN = 0, 6, 12, 18
HAND_NULL_DAMPING, HAND_NULL_STIFFNESS, HAND_POSTURE = 24, 25, 26
#: :func:`planner_params`' layout: r_O (2 x 3), R_OG (2 x 9), m, I (9), g (3), the contact
#: compliance (6), B (12), K (12); PLANNER_SIZE floats in all.
PLAN_R_O, PLAN_R_OG, PLAN_MASS, PLAN_INERTIA, PLAN_GRAVITY = 0, 6, 24, 25, 34
PLAN_COMPLIANCE, PLAN_B, PLAN_K, PLANNER_SIZE = 37, 43, 55, 67


def hand_law_params(law) -> np.ndarray:
    """(m, b, k, k_F per component, D, K_n, then the posture q_n) of a SpatialArmImpedanceLaw,
    for :func:`hand_tick_from_state`, shape (26 + n,) (layout ``HAND_*``)."""
    imp = law.impedance
    posture = law.posture if law.posture is not None else np.zeros(0)
    return np.ascontiguousarray(
        np.concatenate(
            [
                imp.mass,
                imp.damping,
                imp.stiffness,
                law.force_gains,
                [law.null_damping, law.null_stiffness],
                posture,
            ]
        ).astype(float)
    )


@kernel
def _rot6(R, x, out, transpose):
    """blockdiag(R, R) x, or its transpose's product when ``transpose`` (callers pass
    ``np.bool_(...)``: a literal True/False would compile this once per value)."""
    for b in range(2):
        for i in range(3):
            acc = 0.0
            for j in range(3):
                acc += (R[j, i] if transpose else R[i, j]) * x[3 * b + j]
            out[3 * b + i] = acc


@kernel
def hand_tick_from_state(x, F, ref, F_des, delta, tree_ints, tree_floats, params):
    """(status, τ (n,), δ̇ (6,)) — SpatialArmImpedanceLaw.step with the arm's model from
    :func:`~drake_coop.math.fast.rigid_body.tree_dynamics` at x = (q, q̇) (one hand frame).

    Args:
        x: (q, q̇), shape (2n,). F: hand wrench on the object, world (6,).
        ref: packed (p̃, R̃, Ṽ, Ṽ̇) (24,). F_des: F̃_c (6,). delta: δ (6,).
        params: :func:`hand_law_params`.
    """
    n = x.shape[0] // 2
    q = x[:n].copy()
    v = x[n:].copy()
    M, c, p, R, J, Jdv = tree_dynamics(q, v, tree_ints, tree_floats)
    tau = np.zeros(n)
    dd = np.zeros(6)
    m_ = params[HAND_MASS : HAND_MASS + 6]
    b_ = params[HAND_DAMPING : HAND_DAMPING + 6]
    k_ = params[HAND_STIFFNESS : HAND_STIFFNESS + 6]
    kf = params[HAND_FORCE_GAIN : HAND_FORCE_GAIN + 6]
    null_d, null_k = params[HAND_NULL_DAMPING], params[HAND_NULL_STIFFNESS]
    R_r = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            R_r[i, j] = ref[3 + 3 * i + j]
    V = mv(J, v)
    F_c = np.empty(6)
    _rot6(R_r, F, F_c, np.bool_(True))
    for i in range(6):
        dd[i] = kf[i] * (F_des[i] - F_c[i])
    e = np.empty(6)
    dp = np.empty(3)
    for i in range(3):
        dp[i] = p[0, i] - ref[i]
    e[:3] = mtv(R_r, dp)
    R_e = mtm(R_r, R[0].copy())  # R̃ᵀ R
    log = np.empty(3)
    rotation_log(R_e, log)
    for i in range(3):
        e[3 + i] = log[i]
    dV = np.empty(6)
    for i in range(6):
        dV[i] = V[i] - ref[12 + i]
    ed = np.empty(6)
    _rot6(R_r, dV, ed, np.bool_(True))
    u = np.empty(6)
    for i in range(6):
        u[i] = (b_[i] * (ed[i] - dd[i]) + k_[i] * (e[i] - delta[i]) + F_c[i]) / m_[i]
    Ru = np.empty(6)
    _rot6(R_r, u, Ru, np.bool_(False))
    L = np.zeros((n, n))
    if not cholesky(M, L):
        return 1, tau, dd
    X = J.T.copy()  # → M⁻¹Jᵀ
    chol_solve(L, X)
    G = mm(J, X)
    Lg = np.zeros((6, 6))
    if not cholesky(G, Lg):
        return 2, tau, dd
    rhs = np.empty((6, 1))
    Xc = mtv(X, c)
    for i in range(6):
        rhs[i, 0] = ref[18 + i] - Ru[i] + Xc[i] - Jdv[i]
    chol_solve(Lg, rhs)
    F_cmd = np.empty(6)
    for i in range(6):
        F_cmd[i] = rhs[i, 0] + F[i]
    tau = mtv(J, F_cmd)
    if null_d != 0.0 or null_k != 0.0:
        tau0 = np.empty(n)
        for i in range(n):
            tau0[i] = -null_d * v[i]
            if null_k != 0.0:
                tau0[i] -= null_k * (q[i] - params[HAND_POSTURE + i])
        z = mtv(X, tau0)
        w = np.empty((6, 1))
        for i in range(6):
            w[i, 0] = z[i]
        chol_solve(Lg, w)
        wv = np.empty(6)
        for i in range(6):
            wv[i] = w[i, 0]
        back = mtv(J, wv)
        for i in range(n):
            tau[i] += tau0[i] - back[i]
    if not np.all(np.isfinite(tau)):
        return 3, tau, dd
    return 0, tau, dd


def planner_params(planner) -> np.ndarray:
    """The float parameters of a SpatialReferencePlanner for :func:`plan_two_hands`: r_O (2×3),
    R_OG (2×9), m, I° (9), g (3), compliance (6), B (12), K (12), shape (67,) (layout
    ``PLAN_*``)."""
    return np.ascontiguousarray(
        np.concatenate(
            [
                planner.r_O.reshape(-1),
                planner.R_OG.reshape(-1),
                [planner.mass],
                planner.inertia.reshape(-1),
                planner.gravity,
                planner._compliance,
                planner._B,
                planner._K,
            ]
        ).astype(float)
    )


@kernel
def plan_two_hands(x_des, eta, F_ext, x_plus, params):
    """(status, references (2, 24), F̃_c (2, 6), Ẋ₊ (12,)) — the float path of
    SpatialReferencePlanner.plan (Eqs. 11–14 on SE(3), two hands).

    Args:
        x_des: desired object (p, rpy, ṗ, ṙpy, p̈, r̈py), shape (18,).
        eta: η̃ [N]. F_ext: desired external wrench (6,). x_plus: filter states (12,).
        params: :func:`planner_params`.
    """
    refs = np.zeros((2, 24))
    F_cs = np.zeros((2, 6))
    rates = np.zeros(12)
    r_O = params[PLAN_R_O : PLAN_R_O + 6].reshape((2, 3))
    R_OG = params[PLAN_R_OG : PLAN_R_OG + 18].reshape((2, 3, 3))
    mass = params[PLAN_MASS]
    I_b = params[PLAN_INERTIA : PLAN_INERTIA + 9].reshape((3, 3))
    g = params[PLAN_GRAVITY : PLAN_GRAVITY + 3]
    compliance = params[PLAN_COMPLIANCE : PLAN_COMPLIANCE + 6]
    B = params[PLAN_B : PLAN_B + 12]
    K = params[PLAN_K : PLAN_K + 12]
    # object motion (rpy rates → ω, α; math.pose.rpy_rates_to_angular)
    R_o = np.empty((3, 3))
    rpy_rotation(x_des[3], x_des[4], x_des[5], R_o)
    pp, yy = x_des[4], x_des[5]
    rd, pd, yd = x_des[9], x_des[10], x_des[11]
    rdd, pdd, ydd = x_des[15], x_des[16], x_des[17]
    cp, sp, cy, sy = np.cos(pp), np.sin(pp), np.cos(yy), np.sin(yy)
    w = np.empty(3)
    w[0] = cy * cp * rd - sy * pd
    w[1] = sy * cp * rd + cy * pd
    w[2] = -sp * rd + yd
    al = np.empty(3)
    al[0] = cy * cp * rdd - sy * pdd + (-sy * cp * yd - cy * sp * pd) * rd - cy * yd * pd
    al[1] = sy * cp * rdd + cy * pdd + (cy * cp * yd - sy * sp * pd) * rd - sy * yd * pd
    al[2] = -sp * rdd + ydd - cp * pd * rd
    v_o = x_des[6:9]
    a_o = x_des[12:15]
    # desired wrenches (Eq. 13): F = W♯(Λ° V̇° + C° − F_ext) + Ñ η̃
    r = np.empty((2, 3))
    for i in range(2):
        r[i] = mv(R_o, r_O[i].copy())
    I_w = mm(mm(R_o, I_b), R_o.T.copy())
    Iw_w = mv(I_w, w)
    wxIw = np.empty(3)
    cross_into(w, Iw_w, wxIw)
    Ia = mv(I_w, al)
    wrench = np.empty((6, 1))
    for a in range(3):
        wrench[a, 0] = mass * (a_o[a] - g[a]) - F_ext[a]
        wrench[3 + a, 0] = Ia[a] + wxIw[a] - F_ext[3 + a]
    # W Wᵀ = Σᵢ [[I, S(rⁱ)ᵀ], [S(rⁱ), S(rⁱ)S(rⁱ)ᵀ + I]]
    WW = np.zeros((6, 6))
    for i in range(2):
        S = np.zeros((3, 3))
        S[0, 1], S[0, 2] = -r[i, 2], r[i, 1]
        S[1, 0], S[1, 2] = r[i, 2], -r[i, 0]
        S[2, 0], S[2, 1] = -r[i, 1], r[i, 0]
        for a in range(3):
            WW[a, a] += 1.0
            WW[3 + a, 3 + a] += 1.0
            for b in range(3):
                WW[a, 3 + b] += S[b, a]
                WW[3 + a, b] += S[a, b]
                acc = 0.0
                for t in range(3):
                    acc += S[a, t] * S[b, t]
                WW[3 + a, 3 + b] += acc
    L = np.zeros((6, 6))
    if not cholesky(WW, L):
        return 2, refs, F_cs, rates
    chol_solve(L, wrench)  # y = (W Wᵀ)⁻¹ b
    y_f = np.empty(3)
    y_m = np.empty(3)
    for a in range(3):
        y_f[a], y_m[a] = wrench[a, 0], wrench[3 + a, 0]
    d = np.empty(3)
    for a in range(3):
        d[a] = r[1, a] - r[0, a]
    dn = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    F = np.empty((2, 6))
    ym_x_r = np.empty(3)
    for i in range(2):
        cross_into(y_m, r[i], ym_x_r)  # Wᵀ y: f = y_f + y_m × rⁱ, t = y_m
        sign = 1.0 if i == 0 else -1.0
        for a in range(3):
            F[i, a] = y_f[a] + ym_x_r[a] + sign * eta * d[a] / dn
            F[i, 3 + a] = y_m[a]
    wxr = np.empty(3)
    wxwr = np.empty(3)
    axr = np.empty(3)
    R_x = np.empty((3, 3))
    F_c = np.empty(6)
    o = np.empty(6)
    wxoff = np.empty(3)
    for i in range(2):
        R_a = mm(R_o, R_OG[i].copy())
        _rot6(R_a, F[i], F_c, np.bool_(True))
        for k in range(6):
            xk = x_plus[6 * i + k]
            rates[6 * i + k] = (F_c[k] - K[6 * i + k] * xk) / B[6 * i + k]
            o[k] = xk + F_c[k] * compliance[k]
            F_cs[i, k] = F_c[k]
        off = mv(R_a, o[:3].copy())
        rotation_exp(o[3:], R_x)
        R_r = mm(R_a, R_x)
        ri = r[i].copy()
        cross_into(w, ri, wxr)
        cross_into(w, wxr, wxwr)
        cross_into(al, ri, axr)
        cross_into(w, off, wxoff)
        for a in range(3):
            refs[i, a] = x_des[a] + ri[a] + off[a]
            rp = 0.0
            rR = 0.0
            for b in range(3):
                rp += R_a[a, b] * rates[6 * i + b]
                rR += R_a[a, b] * rates[6 * i + 3 + b]
            refs[i, 12 + a] = v_o[a] + wxr[a] + rp + wxoff[a]
            refs[i, 15 + a] = w[a] + rR
            refs[i, 18 + a] = a_o[a] + axr[a] + wxwr[a]
            refs[i, 21 + a] = al[a]
            for b in range(3):
                refs[i, 3 + 3 * a + b] = R_r[a, b]
    if not (np.all(np.isfinite(refs)) and np.all(np.isfinite(rates))):
        return 3, refs, F_cs, rates
    return 0, refs, F_cs, rates


def warm_up_plan(params, discrete: bool) -> float:
    """Compiles (first run) or loads :func:`plan_two_hands` for the filter state X̃₊ as a system
    passes it: a read-only state view when ``discrete`` (numba compiles one specialization
    per array type); returns the seconds it took."""
    x_plus = np.zeros(12)
    x_plus.flags.writeable = not discrete
    return warm_up("plan_two_hands", plan_two_hands, np.zeros(18), 0.0, np.zeros(6), x_plus, params)
