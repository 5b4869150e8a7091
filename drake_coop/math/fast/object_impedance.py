"""Abdallah's whole controller per tick, compiled: the float fast path of
:class:`drake_coop.math.object_impedance_law.ObjectImpedanceLaw` (Eqs. 3–4, 10, 15, 17–22).

:func:`object_impedance_tick` does in one call what the law's ``estimate``, ``interaction``,
``null_space_acceleration`` and ``torque`` do in sequence, from the same inputs (the arm state
of :class:`~drake_coop.systems.arm_model.ArmState`, the grasp forces and the references) and
with the same configuration, packed once by :func:`pack_law`. The numpy law stays the reference
and the AutoDiffXd path; tests check equality to rtol 1e-10 over task × projector × annihilator ×
grasp kind.

Failures are returned as a status code (numba cannot build the reference's messages); the
caller then evaluates the numpy law on the same inputs, which raises the named error:

0 ok, 1 Ĵ rank deficient, 2 GᵀG not positive definite, 3 M not positive definite, 4 coincident
contacts of a pair, 5 a non-finite result, 6 collinear finger contacts or a rank-deficient G·S⊥.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.finger_geometry import finger_position_E, left_null_space
from drake_coop.math.fast.linalg import chol_solve, cholesky, mm, mtm, mtv, mv
from drake_coop.math.fast.rigid_body import tree_dynamics
from drake_coop.math.fast.rotations import (
    quaternion_to_rotation,
    rotation_log,
    rotation_to_quaternion,
    rpy_rotation,
    skew_into,
)

__all__ = [
    "CompiledObjectImpedanceLaw",
    "E_CONST",
    "E_FINGER_POSITION",
    "E_HAND_POSITION",
    "E_NUMERIC",
    "object_impedance_tick",
    "object_impedance_tick_from_state",
    "pack_law",
]

#: How the annihilator E is formed (see ObjectImpedanceLaw.annihilator).
E_CONST, E_HAND_POSITION, E_FINGER_POSITION, E_NUMERIC = 0, 1, 2, 3

#: The same tolerances as the reference (drake_coop.math.control / closed_chain / grasp).
GRAM_PIVOT_RTOL = 1e-12
COINCIDENT_ATOL = 1e-9

# layout of the packed integer configuration
(
    _I_N,
    _I_K,
    _I_ROWS,
    _I_NPAIRS,
    _I_DYNAMIC,
    _I_USES_M,
    _I_TAU_F,
    _I_ALL,
    _I_EMODE,
    _I_KPERP,
    _I_RE,
) = range(11)
_I_PAIRS = 11


def pack_law(law, E_mode: int, E_const=None, S_perp=None):
    """(ints, floats) of an ObjectImpedanceLaw for :func:`object_impedance_tick`."""
    n, k, rows = law.n, law.k, law.rows
    npairs = len(law.pairs)
    jg = law.joint_gains
    Mj_inv = np.zeros((n, n)) if jg.uses_mass_matrix else np.asarray(jg.inertia_inv, float)
    E_const = np.zeros((0, rows * k)) if E_const is None else np.asarray(E_const, float)
    S_perp = np.zeros((6, 0)) if S_perp is None else np.asarray(S_perp, float)
    ints = [
        n,
        k,
        rows,
        npairs,
        int(law.dynamic),
        int(jg.uses_mass_matrix),
        int(law.include_contact_torque),
        int(law.internal_components == "all"),
        int(E_mode),
        S_perp.shape[1],
        E_const.shape[0],
    ]
    for i, j in law.pairs:
        ints += [i, j]
    floats = [
        law._B_o,
        law._K_o,
        law._Mo_inv,
        law._B_j,
        law._K_j,
        Mj_inv,
        law._SpS,
        S_perp,
        E_const,
    ]
    # (where the offsets' positions start: grasp_offsets_start)
    floats += [
        np.array([p for p, _ in law.grasp_offsets]),
        np.array([R for _, R in law.grasp_offsets]),
    ]
    floats += [
        law.gravity,
        law.com_offset,
        [law.mass, law.damping, law.k_p, law.k_i, law.integral_limit, law.k_r, law.k_v, law.k_w],
    ]
    flat = np.concatenate([np.asarray(a, dtype=float).reshape(-1) for a in floats])
    return np.array(ints, dtype=np.int64), np.ascontiguousarray(flat)


def grasp_offsets_start(law, E_const=None, S_perp=None) -> int:
    """Where the grasp offsets' positions p_HO (k × 3) start in :func:`pack_law`'s floats."""
    n = law.n
    E_size = 0 if E_const is None else np.asarray(E_const).size
    S_size = 0 if S_perp is None else np.asarray(S_perp).size
    return 3 * 36 + 3 * n * n + 36 + S_size + E_size


@kernel
def object_impedance_tick(
    M, c, J, Jdv, q, v, p, R, f, x_des, F_des, q_ref, f_ref, xi, ints, floats, finger_E
):
    """One tick of Abdallah's controller (ObjectImpedanceLaw.estimate → interaction →
    null_space_acceleration → torque) on float inputs.

    Args:
        M, c, J, Jdv, q, v, p, R: the arms' :class:`ArmState` quantities (papers' order).
        f: stacked grasp forces on the object (rows·k,) [N, N·m].
        x_des: (p* [m], roll-pitch-yaw* [rad]) (6,). F_des: F* (6,). q_ref: q* (n,) [rad].
        f_ref: f*_ij per pair [N]. xi: the Eq. (15) integral states per pair [N·s].
        ints, floats: :func:`pack_law` of the law.
        finger_E: None, or a (6, 9) buffer for the finger annihilator of ``E_FINGER_POSITION``
            (Sec. IV case D). With None numba prunes that branch at compile time, so a hand
            grasp's kernels do not compile the finger geometry (measured 6–9 s cold); a
            finger law then returns status 6.

    Returns:
        (status, τ (n,) [N·m], ξ̇ (pairs,) [N], f_ij (pairs,) [N], estimate (24,): p_O,
        R_O row-major, ẏ, F).
    """
    n, k, rows, npairs = ints[_I_N], ints[_I_K], ints[_I_ROWS], ints[_I_NPAIRS]
    dynamic, uses_M, tau_f, all_int = (
        ints[_I_DYNAMIC],
        ints[_I_USES_M],
        ints[_I_TAU_F],
        ints[_I_ALL],
    )
    E_mode, kperp, rE = ints[_I_EMODE], ints[_I_KPERP], ints[_I_RE]
    m_rows = rows * k
    o = 0
    B_o = floats[o : o + 36].reshape((6, 6))
    o += 36
    K_o = floats[o : o + 36].reshape((6, 6))
    o += 36
    Mo_inv = floats[o : o + 36].reshape((6, 6))
    o += 36
    B_j = floats[o : o + n * n].reshape((n, n))
    o += n * n
    K_j = floats[o : o + n * n].reshape((n, n))
    o += n * n
    Mj_inv = floats[o : o + n * n].reshape((n, n))
    o += n * n
    SpS = floats[o : o + 36].reshape((6, 6))
    o += 36
    S_perp = floats[o : o + 6 * kperp].reshape((6, kperp))
    o += 6 * kperp
    E_const = floats[o : o + rE * m_rows].reshape((rE, m_rows))
    o += rE * m_rows
    p_HO = floats[o : o + 3 * k].reshape((k, 3))
    o += 3 * k
    R_HO = floats[o : o + 9 * k].reshape((k, 3, 3))
    o += 9 * k
    g = floats[o : o + 3]
    o += 3
    com = floats[o : o + 3]
    o += 3
    mass, lam, k_p, k_i, L_int, k_r = (
        floats[o],
        floats[o + 1],
        floats[o + 2],
        floats[o + 3],
        floats[o + 4],
        floats[o + 5],
    )
    k_v, k_w = floats[o + 6], floats[o + 7]

    tau = np.zeros(n)
    rates = np.zeros(npairs)
    fij = np.zeros(npairs)
    est = np.zeros(24)

    # ---- estimate (Eqs. 18-19): pose from the hands, G, F, ẏ = (GᵀG)⁻¹ Gᵀ J q̇
    p_O = np.zeros(3)
    qsum = np.zeros(4)
    qi = np.zeros(4)
    q0 = np.zeros(4)
    Ri = np.empty((3, 3))
    for i in range(k):
        p_O += p[i] + mv(R[i], p_HO[i])
        Ri[:, :] = mm(R[i], R_HO[i])
        rotation_to_quaternion(Ri, qi)
        if i == 0:
            q0[:] = qi
            qsum[:] = qi
        else:
            sign = 1.0 if qi @ q0 >= 0.0 else -1.0
            qsum += sign * qi
    p_O /= k
    R_O = np.empty((3, 3))
    quaternion_to_rotation(qsum, R_O)
    r = np.empty((k, 3))
    for i in range(k):
        r[i] = p[i] - p_O
    G = np.zeros((m_rows, 6))
    for i in range(k):
        b = rows * i
        x, y, w = r[i, 0], r[i, 1], r[i, 2]
        G[b, 0] = G[b + 1, 1] = G[b + 2, 2] = 1.0
        G[b, 4], G[b, 5] = w, -y
        G[b + 1, 3], G[b + 1, 5] = -w, x
        G[b + 2, 3], G[b + 2, 4] = y, -x
        if rows == 6:
            G[b + 3, 3] = G[b + 4, 4] = G[b + 5, 5] = 1.0
    F = np.zeros(6)
    F[0], F[1], F[2] = -mass * g[0], -mass * g[1], -mass * g[2]
    for i in range(k):
        fi = f[rows * i : rows * i + rows]
        tq0 = r[i, 1] * fi[2] - r[i, 2] * fi[1]
        tq1 = r[i, 2] * fi[0] - r[i, 0] * fi[2]
        tq2 = r[i, 0] * fi[1] - r[i, 1] * fi[0]
        if rows == 6:
            tq0 += fi[3]
            tq1 += fi[4]
            tq2 += fi[5]
        F[0] -= fi[0]
        F[1] -= fi[1]
        F[2] -= fi[2]
        F[3] -= tq0
        F[4] -= tq1
        F[5] -= tq2
    if com[0] != 0.0 or com[1] != 0.0 or com[2] != 0.0:
        rg = mv(R_O, com)
        F[3] -= mass * (rg[1] * g[2] - rg[2] * g[1])
        F[4] -= mass * (rg[2] * g[0] - rg[0] * g[2])
        F[5] -= mass * (rg[0] * g[1] - rg[1] * g[0])
    GtG = mtm(G, G)
    L6 = np.zeros((6, 6))
    if not cholesky(GtG, L6):
        return 2, tau, rates, fij, est
    Jv = mv(J, v)
    ydot = mtv(G, Jv).reshape((6, 1))
    chol_solve(L6, ydot)
    yd = ydot[:, 0].copy()
    est[0:3] = p_O
    est[3:12] = R_O.reshape(9)
    est[12:18] = yd
    est[18:24] = F

    # ---- interaction (Eq. 15 and the whole internal wrench)
    a_rel = np.zeros((k, rows))
    for pi_ in range(npairs):
        i, j = ints[_I_PAIRS + 2 * pi_], ints[_I_PAIRS + 2 * pi_ + 1]
        d = p[j] - p[i]
        dd = d @ d
        if not dd > COINCIDENT_ATOL * COINCIDENT_ATOL:
            return 4, tau, rates, fij, est
        u = d / np.sqrt(dd)
        fv = (
            (f[rows * i] - f[rows * j]) * u[0]
            + (f[rows * i + 1] - f[rows * j + 1]) * u[1]
            + (f[rows * i + 2] - f[rows * j + 2]) * u[2]
        )
        e = f_ref[pi_] - fv
        x = xi[pi_]
        x_eff = L_int if x > L_int else (-L_int if x < -L_int else x)
        hold = (x >= L_int and e > 0.0) or (x <= -L_int and e < 0.0)
        a = k_p * e + k_i * x_eff
        for t in range(3):
            a_rel[i, t] += a * u[t]
            a_rel[j, t] -= a * u[t]
        fij[pi_] = fv
        rates[pi_] = 0.0 if hold else e
    if all_int == 1:
        d = p[1] - p[0]
        u = d / np.sqrt(d @ d)
        df = f[0:3] - f[rows : rows + 3]
        dfu = df @ u
        for t in range(3):
            shear = df[t] - dfu * u[t]
            a_rel[0, t] -= k_p * shear
            a_rel[1, t] += k_p * shear
            dt_ = f[3 + t] - f[rows + 3 + t]
            a_rel[0, 3 + t] -= k_r * dt_
            a_rel[1, 3 + t] += k_r * dt_
        if k_v > 0.0 or k_w > 0.0:
            # relative-velocity damping (ObjectImpedanceLaw.interaction):
            # Δv = v₁ − v₂ − ω̄ × (p₁ − p₂)
            wm = 0.5 * (Jv[3:6] + Jv[rows + 3 : rows + 6])
            dv = np.empty(3)
            dv[0] = Jv[0] - Jv[rows] + (wm[1] * d[2] - wm[2] * d[1])
            dv[1] = Jv[1] - Jv[rows + 1] + (wm[2] * d[0] - wm[0] * d[2])
            dv[2] = Jv[2] - Jv[rows + 2] + (wm[0] * d[1] - wm[1] * d[0])
            dvu = dv @ u
            for t in range(3):
                lat = dv[t] - dvu * u[t]
                a_rel[0, t] -= k_v * lat
                a_rel[1, t] += k_v * lat
                dw = Jv[3 + t] - Jv[rows + 3 + t]
                a_rel[0, 3 + t] -= k_w * dw
                a_rel[1, 3 + t] += k_w * dw

    # ---- secondary task (Eq. 22): q̈*_ns = M_j⁻¹(τ_f − B_j q̇ − K_j Δq)
    rhs = -mv(B_j, v) - mv(K_j, q - q_ref)
    if tau_f == 1:
        rhs -= mtv(J, f)
    LM = np.zeros((n, n))
    if uses_M == 1 or dynamic == 1:
        if not cholesky(M, LM):
            return 3, tau, rates, fij, est
    if uses_M == 1:
        qdd_ns2 = rhs.reshape((n, 1)).copy()
        chol_solve(LM, qdd_ns2)
        qdd_ns = qdd_ns2[:, 0].copy()
    else:
        qdd_ns = mv(Mj_inv, rhs)

    # ---- primary task (Eq. 22) and closed-chain inverse dynamics (Eqs. 3, 10, 20-21)
    R_des = np.empty((3, 3))
    rpy_rotation(x_des[3], x_des[4], x_des[5], R_des)
    dy = np.empty(6)
    dy[0:3] = p_O - x_des[0:3]
    lg = np.empty(3)
    rotation_log(mm(R_O, R_des.T.copy()), lg)
    dy[3:6] = lg
    ydd = mv(Mo_inv, F - F_des - mv(B_o, yd) - mv(K_o, dy))
    h = np.empty(m_rows)
    wx, wy, wz = yd[3], yd[4], yd[5]
    for i in range(k):
        ri = r[i]
        # ω × (ω × r_i) + a_rel_i
        t0 = wy * ri[2] - wz * ri[1]
        t1 = wz * ri[0] - wx * ri[2]
        t2 = wx * ri[1] - wy * ri[0]
        b = rows * i
        h[b] = wy * t2 - wz * t1 + a_rel[i, 0]
        h[b + 1] = wz * t0 - wx * t2 + a_rel[i, 1]
        h[b + 2] = wx * t1 - wy * t0 + a_rel[i, 2]
        if rows == 6:
            h[b + 3] = a_rel[i, 3]
            h[b + 4] = a_rel[i, 4]
            h[b + 5] = a_rel[i, 5]
    if E_mode == E_CONST:
        E = E_const
    elif E_mode == E_HAND_POSITION:
        E = np.zeros((9, 12))
        for t in range(3):
            E[t, t] = 1.0
            E[3 + t, 6 + t] = 1.0
            E[6 + t, 3 + t] = 1.0
            E[6 + t, 9 + t] = -1.0
        # typed ints: literal ones would compile skew_into once per (row, col) value
        skew_into(E, np.int64(0), np.int64(3), r[0], 1.0)
        skew_into(E, np.int64(3), np.int64(9), r[1], 1.0)
    elif E_mode == E_FINGER_POSITION:
        if finger_E is None:  # resolved at compile time (the argument's type)
            return 6, tau, rates, fij, est
        E = finger_E
        if not finger_position_E(r, E):
            return 6, tau, rates, fij, est
    elif kperp == 0:
        E = np.eye(m_rows)
    else:
        E = np.empty((m_rows - kperp, m_rows))
        if not left_null_space(mm(G, S_perp), E):
            return 6, tau, rates, fij, est
    J_hat = mm(E, J)
    b_dy = mv(E, mv(G, mv(SpS, ydd)) + h - Jdv)
    nr = J_hat.shape[0]
    if dynamic == 1:
        X = J_hat.T.copy()
        chol_solve(LM, X)
    else:
        X = J_hat.T.copy()
    gram = mm(J_hat, X)
    if lam != 0.0:
        for t in range(nr):
            gram[t, t] += lam * lam
    Lg = np.zeros((nr, nr))
    if not cholesky(gram, Lg):
        return 1, tau, rates, fij, est
    if lam == 0.0 and nr > 0:
        dmin = Lg[0, 0]
        gmax = gram[0, 0]
        for t in range(nr):
            if Lg[t, t] < dmin:
                dmin = Lg[t, t]
            if gram[t, t] > gmax:
                gmax = gram[t, t]
        if not dmin * dmin > GRAM_PIVOT_RTOL * gmax:
            return 1, tau, rates, fij, est
    y = (b_dy - mv(J_hat, qdd_ns)).reshape((nr, 1))
    chol_solve(Lg, y)
    qdd = qdd_ns + mv(X, y[:, 0].copy())
    tau[:] = mv(M, qdd) + c + mtv(J, f)
    for t in range(n):
        if not np.isfinite(tau[t]):
            return 5, tau, rates, fij, est
    for t in range(24):
        if not np.isfinite(est[t]):
            return 5, tau, rates, fij, est
    for t in range(npairs):
        if not (np.isfinite(rates[t]) and np.isfinite(fij[t])):
            return 5, tau, rates, fij, est
    return 0, tau, rates, fij, est


class UnsupportedFastPath(Exception):
    """The compiled tick does not cover this configuration (the composable systems do)."""


class CompiledObjectImpedanceLaw:
    """The compiled tick of an :class:`~drake_coop.math.object_impedance_law.ObjectImpedanceLaw`.

    :meth:`tick` returns what the law's four per-tick methods return together; on any failure
    the numpy law is evaluated on the same inputs, so errors carry the reference's messages.
    """

    def __init__(self, law):
        from drake_coop.math.grasp import ContactKind

        self.law = law
        if law._E_const is not None:
            mode, E_const = E_CONST, law._E_const
        elif law._E_template is not None:
            mode, E_const = E_HAND_POSITION, None
        elif law.explicit:
            if not (
                law.grasp is ContactKind.POINT and law.k == 3 and law.selection.name == "position"
            ):
                raise AssertionError("explicit annihilator without a compiled form")
            mode, E_const = E_FINGER_POSITION, None
        else:
            mode, E_const = E_NUMERIC, None
        self.E_mode = mode
        #: the finger annihilator's buffer (None for any other E: see object_impedance_tick)
        self.finger_E = np.zeros((6, 9)) if mode == E_FINGER_POSITION else None
        self._ints, self._floats = pack_law(law, mode, E_const, law.selection.S_perp)
        self._offsets_at = grasp_offsets_start(law, E_const, law.selection.S_perp)

    @property
    def packed(self):
        """(ints, floats): the packed law of :func:`pack_law` (the floats' grasp offsets are
        the ones :meth:`set_grasp_offset_positions` last set)."""
        return self._ints, self._floats

    @property
    def offsets_at(self) -> int:
        """Where the grasp offsets' positions start in the packed floats."""
        return self._offsets_at

    def set_grasp_offset_positions(self, p_HO) -> None:
        """Replaces the grasp offsets' positions p_HO (k × 3) [m] in the compiled law and in the
        numpy law it falls back to (orientations unchanged): a finger grasp whose contacts roll
        on the object tracks where they are in the object frame."""
        p = np.asarray(p_HO, float).reshape(self.law.k, 3)
        self._floats[self._offsets_at : self._offsets_at + p.size] = p.reshape(-1)
        self.law.set_grasp_offset_positions(p)

    def tick(self, s, f, x_des, F_des, q_ref, f_ref, xi):
        """(τ, ξ̇, f_ij, estimate) for ArmState ``s`` (see :func:`object_impedance_tick`)."""
        status, tau, rates, fij, est = object_impedance_tick(
            s.M,
            s.c,
            s.J,
            s.Jdot_qdot,
            s.q,
            s.v,
            s.p,
            s.R,
            f,
            x_des,
            F_des,
            q_ref,
            f_ref,
            xi,
            self._ints,
            self._floats,
            self.finger_E,
        )
        if status != 0:
            return self.reference_tick(s, f, x_des, F_des, q_ref, f_ref, xi)
        return tau, rates, fij, est

    def reference_tick(self, s, f, x_des, F_des, q_ref, f_ref, xi):
        """The same tick by the numpy law (raises its named errors)."""
        return self.law.tick(s, f, x_des, F_des, q_ref, f_ref, xi)


@kernel
def object_impedance_tick_from_state(
    x, f, x_des, F_des, q_ref, f_ref, xi, tree_ints, tree_floats, ints, floats
):
    """:func:`object_impedance_tick` with the arms' model evaluated in the same call
    (:func:`~drake_coop.math.fast.rigid_body.tree_dynamics` at x = (q, q̇)), for hand grasps
    (no finger annihilator: a finger law returns status 6).

    Returns:
        (status, τ, ξ̇): what a sampled tick needs (fewer arrays to return to Python).
    """
    n = x.shape[0] // 2
    q = x[:n].copy()
    v = x[n:].copy()
    M, c, p, R, J, Jdv = tree_dynamics(q, v, tree_ints, tree_floats)
    status, tau, rates, _, _ = object_impedance_tick(
        M, c, J, Jdv, q, v, p, R, f, x_des, F_des, q_ref, f_ref, xi, ints, floats, None
    )
    return status, tau, rates
