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
from drake_coop.math.fast.rigid_body import tree_dynamics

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
SMALL_ANGLE_SIN2 = 1e-12
COLLINEAR_RTOL = 1e-6
RENUMBER_RTOL = 0.1
RANK_RTOL = 1e-10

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
def _mm(A, B):
    """A B by loops (numba's @ calls BLAS, whose per-call cost dominates at these sizes)."""
    n, k = A.shape
    m = B.shape[1]
    out = np.zeros((n, m))
    for i in range(n):
        for t in range(k):
            a = A[i, t]
            if a != 0.0:
                for j in range(m):
                    out[i, j] += a * B[t, j]
    return out


@kernel
def _mtm(A, B):
    """Aᵀ B by loops."""
    k, n = A.shape
    m = B.shape[1]
    out = np.zeros((n, m))
    for t in range(k):
        for i in range(n):
            a = A[t, i]
            if a != 0.0:
                for j in range(m):
                    out[i, j] += a * B[t, j]
    return out


@kernel
def _mv(A, x):
    """A x by loops."""
    n, k = A.shape
    out = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for t in range(k):
            acc += A[i, t] * x[t]
        out[i] = acc
    return out


@kernel
def _mtv(A, x):
    """Aᵀ x by loops."""
    k, n = A.shape
    out = np.zeros(n)
    for t in range(k):
        xt = x[t]
        if xt != 0.0:
            for i in range(n):
                out[i] += A[t, i] * xt
    return out


# ------------------------------------------------------------------------------- small kernels


@kernel
def _cholesky(A, L):
    """Lower Cholesky factor of SPD A into L; False when a pivot is not positive."""
    n = A.shape[0]
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
        for i in range(j):
            L[i, j] = 0.0
    return True


@kernel
def _chol_solve(L, B):
    """Solves L Lᵀ X = B in place; B shape (n,) or (n, m) as 2-D (n, m)."""
    n, m = B.shape
    for c in range(m):
        for i in range(n):
            t = B[i, c]
            for k in range(i):
                t -= L[i, k] * B[k, c]
            B[i, c] = t / L[i, i]
        for i in range(n - 1, -1, -1):
            t = B[i, c]
            for k in range(i + 1, n):
                t -= L[k, i] * B[k, c]
            B[i, c] = t / L[i, i]


@kernel
def _quaternion(R, q):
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
def _quat_to_rotation(q, R):
    n = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / n, q[1] / n, q[2] / n, q[3] / n
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)


@kernel
def _rotation_log(Rm, out):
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
def _rpy_rotation(r, p, y, R):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr


@kernel
def _skew_into(E, row, col, r, sign):
    # E[row:row+3, col:col+3] = sign * r×
    E[row, col + 1], E[row, col + 2] = -sign * r[2], sign * r[1]
    E[row + 1, col], E[row + 1, col + 2] = sign * r[2], -sign * r[0]
    E[row + 2, col], E[row + 2, col + 1] = -sign * r[1], sign * r[0]


@kernel
def _finger_position_E(r, E):
    """Abdallah Sec. IV case D (Eqs. 12–13) as closed_chain._three_finger_position; False when
    the contacts are collinear."""
    d01 = r[1] - r[0]
    d02 = r[2] - r[0]
    d12 = r[2] - r[1]
    longest2 = max(d01 @ d01, max(d02 @ d02, d12 @ d12))
    cx = d01[1] * d02[2] - d01[2] * d02[1]
    cy = d01[2] * d02[0] - d01[0] * d02[2]
    cz = d01[0] * d02[1] - d01[1] * d02[0]
    area = np.sqrt(cx * cx + cy * cy + cz * cz)
    if longest2 == 0.0 or area <= COLLINEAR_RTOL * longest2:
        return False
    pairs = ((0, 1), (0, 2), (1, 2))
    norms = np.empty(3)
    for t in range(3):
        a, b = pairs[t]
        x = r[a, 1] * r[b, 2] - r[a, 2] * r[b, 1]
        y = r[a, 2] * r[b, 0] - r[a, 0] * r[b, 2]
        z = r[a, 0] * r[b, 1] - r[a, 1] * r[b, 0]
        norms[t] = np.sqrt(x * x + y * y + z * z)
    best = 0
    for t in range(1, 3):
        if norms[t] > norms[best]:
            best = t
    if norms[0] >= RENUMBER_RTOL * norms[best]:
        first, second = 0, 1
    else:
        first, second = pairs[best]
    order = (first, second, 3 - first - second)
    r1, r2, r3 = r[order[0]], r[order[1]], r[order[2]]
    nx = r1[1] * r2[2] - r1[2] * r2[1]
    ny = r1[2] * r2[0] - r1[0] * r2[2]
    nz = r1[0] * r2[1] - r1[1] * r2[0]
    n2 = nx * nx + ny * ny + nz * nz
    a11, a22, a12 = r1 @ r1, r2 @ r2, r1 @ r2
    b1, b2 = r3 @ r1, r3 @ r2
    alpha = (b1 * a22 - b2 * a12) / n2
    beta = (b2 * a11 - b1 * a12) / n2
    gamma = (r3[0] * nx + r3[1] * ny + r3[2] * nz) / n2
    Ep = np.zeros((6, 9))
    Ep[0, 0:3] = r1
    Ep[1, 3:6] = r2
    Ep[2, 0:3] = r2
    Ep[2, 3:6] = r1
    for i in range(3):
        Ep[3 + i, i] = alpha
        Ep[3 + i, 3 + i] = beta
        Ep[3 + i, 6 + i] = -1.0
    _skew_into(Ep, 3, 0, r2, -gamma)
    _skew_into(Ep, 3, 3, r1, gamma)
    for pos in range(3):
        contact = order[pos]
        E[:, 3 * contact : 3 * contact + 3] = Ep[:, 3 * pos : 3 * pos + 3]
    return True


@kernel
def _left_null_space(A, E):
    """Rows of E: an orthonormal basis of the left null space of A (m×k, m > k), from a full
    Householder QR (A = Q R: the last m − k columns of Q). The numpy law takes U of an SVD
    instead: another basis of the same row space, and the control law depends only on E's row
    space (with pinv_damping = 0, the compiled path's condition). False when A lacks full column
    rank: a pivot |R_jj| below 10·RANK_RTOL·m·max|R_ii| (stricter than the reference's
    singular-value test, which then decides)."""
    m, k = A.shape
    R = A.copy()
    Q = np.eye(m)
    w = np.empty(m)
    for j in range(k):
        norm = 0.0
        for i in range(j, m):
            norm += R[i, j] * R[i, j]
        norm = np.sqrt(norm)
        if norm == 0.0:
            return False
        alpha = -norm if R[j, j] >= 0.0 else norm
        vnorm2 = 0.0
        for i in range(m):
            w[i] = 0.0
        for i in range(j, m):
            w[i] = R[i, j]
        w[j] -= alpha
        for i in range(j, m):
            vnorm2 += w[i] * w[i]
        if vnorm2 == 0.0:
            continue
        # R ← (I − 2wwᵀ/wᵀw) R, Q ← Q (I − 2wwᵀ/wᵀw)
        for c in range(k):
            d = 0.0
            for i in range(j, m):
                d += w[i] * R[i, c]
            d *= 2.0 / vnorm2
            for i in range(j, m):
                R[i, c] -= d * w[i]
        for r in range(m):
            d = 0.0
            for i in range(j, m):
                d += Q[r, i] * w[i]
            d *= 2.0 / vnorm2
            for i in range(j, m):
                Q[r, i] -= d * w[i]
    rmax = 0.0
    for j in range(k):
        rmax = max(rmax, abs(R[j, j]))
    for j in range(k):
        if not abs(R[j, j]) > 10.0 * RANK_RTOL * m * rmax:
            return False
    for r in range(m - k):
        for c in range(m):
            E[r, c] = Q[c, k + r]
    return True


# ------------------------------------------------------------------------------- the tick


@kernel
def object_impedance_tick(
    M, c, J, Jdv, q, v, p, R, f, x_des, F_des, q_ref, f_ref, xi, ints, floats
):
    """One tick of Abdallah's controller (ObjectImpedanceLaw.estimate → interaction →
    null_space_acceleration → torque) on float inputs.

    Args:
        M, c, J, Jdv, q, v, p, R: the arms' :class:`ArmState` quantities (papers' order).
        f: stacked grasp forces on the object (rows·k,) [N, N·m].
        x_des: (p* [m], roll-pitch-yaw* [rad]) (6,). F_des: F* (6,). q_ref: q* (n,) [rad].
        f_ref: f*_ij per pair [N]. xi: the Eq. (15) integral states per pair [N·s].
        ints, floats: :func:`pack_law` of the law.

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
        p_O += p[i] + _mv(R[i], p_HO[i])
        Ri[:, :] = _mm(R[i], R_HO[i])
        _quaternion(Ri, qi)
        if i == 0:
            q0[:] = qi
            qsum[:] = qi
        else:
            sign = 1.0 if qi @ q0 >= 0.0 else -1.0
            qsum += sign * qi
    p_O /= k
    R_O = np.empty((3, 3))
    _quat_to_rotation(qsum, R_O)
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
        rg = _mv(R_O, com)
        F[3] -= mass * (rg[1] * g[2] - rg[2] * g[1])
        F[4] -= mass * (rg[2] * g[0] - rg[0] * g[2])
        F[5] -= mass * (rg[0] * g[1] - rg[1] * g[0])
    GtG = _mtm(G, G)
    L6 = np.zeros((6, 6))
    if not _cholesky(GtG, L6):
        return 2, tau, rates, fij, est
    Jv = _mv(J, v)
    ydot = _mtv(G, Jv).reshape((6, 1))
    _chol_solve(L6, ydot)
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
    rhs = -_mv(B_j, v) - _mv(K_j, q - q_ref)
    if tau_f == 1:
        rhs -= _mtv(J, f)
    LM = np.zeros((n, n))
    if uses_M == 1 or dynamic == 1:
        if not _cholesky(M, LM):
            return 3, tau, rates, fij, est
    if uses_M == 1:
        qdd_ns2 = rhs.reshape((n, 1)).copy()
        _chol_solve(LM, qdd_ns2)
        qdd_ns = qdd_ns2[:, 0].copy()
    else:
        qdd_ns = _mv(Mj_inv, rhs)

    # ---- primary task (Eq. 22) and closed-chain inverse dynamics (Eqs. 3, 10, 20-21)
    R_des = np.empty((3, 3))
    _rpy_rotation(x_des[3], x_des[4], x_des[5], R_des)
    dy = np.empty(6)
    dy[0:3] = p_O - x_des[0:3]
    lg = np.empty(3)
    _rotation_log(_mm(R_O, R_des.T.copy()), lg)
    dy[3:6] = lg
    ydd = _mv(Mo_inv, F - F_des - _mv(B_o, yd) - _mv(K_o, dy))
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
        _skew_into(E, 0, 3, r[0], 1.0)
        _skew_into(E, 3, 9, r[1], 1.0)
    elif E_mode == E_FINGER_POSITION:
        E = np.zeros((6, 9))
        if not _finger_position_E(r, E):
            return 6, tau, rates, fij, est
    elif kperp == 0:
        E = np.eye(m_rows)
    else:
        E = np.empty((m_rows - kperp, m_rows))
        if not _left_null_space(_mm(G, S_perp), E):
            return 6, tau, rates, fij, est
    J_hat = _mm(E, J)
    b_dy = _mv(E, _mv(G, _mv(SpS, ydd)) + h - Jdv)
    nr = J_hat.shape[0]
    if dynamic == 1:
        X = J_hat.T.copy()
        _chol_solve(LM, X)
    else:
        X = J_hat.T.copy()
    gram = _mm(J_hat, X)
    if lam != 0.0:
        for t in range(nr):
            gram[t, t] += lam * lam
    Lg = np.zeros((nr, nr))
    if not _cholesky(gram, Lg):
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
    y = (b_dy - _mv(J_hat, qdd_ns)).reshape((nr, 1))
    _chol_solve(Lg, y)
    qdd = qdd_ns + _mv(X, y[:, 0].copy())
    tau[:] = _mv(M, qdd) + c + _mtv(J, f)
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
        self._ints, self._floats = pack_law(law, mode, E_const, law.selection.S_perp)
        self._offsets_at = grasp_offsets_start(law, E_const, law.selection.S_perp)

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
    (:func:`~drake_coop.math.fast.rigid_body.tree_dynamics` at x = (q, q̇)).

    Returns:
        (status, τ, ξ̇): what a sampled tick needs (fewer arrays to return to Python).
    """
    n = x.shape[0] // 2
    q = x[:n].copy()
    v = x[n:].copy()
    M, c, p, R, J, Jdv = tree_dynamics(q, v, tree_ints, tree_floats)
    status, tau, rates, _, _ = object_impedance_tick(
        M, c, J, Jdv, q, v, p, R, f, x_des, F_des, q_ref, f_ref, xi, ints, floats
    )
    return status, tau, rates
