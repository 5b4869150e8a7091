"""Compiled kinematics and dynamics of a tree of revolute (and welded) bodies, papers' order.

One kernel evaluates what a controller tick needs from its model of the arms, in a single call:
the joint-space inertia M (Σ_b Jᵀ_cm m J_cm + Jᵀ_ω I J_ω), the bias
c = C(q, q̇) q̇ − τ_g (Newton–Euler with q̈ = 0, gravity included: M q̈ + c = τ + τ_ext), and per
contact frame its position, orientation, Jacobian and bias acceleration J̇q̇, stacked
(v_1, ω_1, v_2, ω_2, …) for hands and (v_1, v_2, …) for points — the same quantities
:class:`drake_coop.systems.arm_model.ArmModel` gets from Drake's MultibodyPlant (its
``CalcMassMatrix``, ``CalcBiasTerm − CalcGravityGeneralizedForces``,
``CalcJacobianSpatialVelocity``, ``CalcBiasSpatialAcceleration``). The tree is described by
arrays extracted from a plant
(:meth:`drake_coop.systems.arm_model.CompiledArmModel.from_plant`), which checks the
kernel against Drake before using it.

Conventions (Drake's joint model): body B's joint connects frame F fixed on the parent P
(X_PF) to frame M fixed on B (X_MB = X_BM⁻¹); a revolute joint rotates M about the unit axis
``axis`` (the same in F and M) by q; a weld keeps M = F. Bodies are in topological order
(parents first); ``parent`` is −1 for the world. World-frame recursions: ω_B = ω_P + ŝ q̇,
v_B = v_F + ω_B × (p_B − p_F), and with q̈ = 0, α_B = α_P + ω_P × ŝ q̇,
a_B = a_F + α_B × r + ω_B × (ω_B × r), r = p_B − p_F.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.linalg import add_cross, add_cross_cross, mm3_into, mv3_into
from drake_coop.math.fast.rotations import axis_rotation, quaternion_to_rotation

__all__ = [
    "TREE_BODIES",
    "TREE_K",
    "TREE_NB",
    "pack_frame_tree",
    "pack_tree",
    "tree_dynamics",
    "tree_frame_states",
]


@kernel
def _joint_frame(b, P, R_PF, p_PF, R_WB, p_WB, v_B, w_B, R_WF, p_WF, v_F, d):
    """Frame F of body b's joint in the world (F is fixed on the parent P, or on the world).

    Sets X_WF (R_WF, p_WF), v_F = v_P + ω_P × d and ω_B ← ω_P (the joint's own rate is added by
    the caller); d = R_WP p_PF, zero at the root (P = −1).
    """
    if P >= 0:
        mm3_into(R_WB[P], R_PF[b], R_WF)
        mv3_into(R_WB[P], p_PF[b], d)
        for i in range(3):
            p_WF[i] = p_WB[P, i] + d[i]
            v_F[i] = v_B[P, i]
            w_B[b, i] = w_B[P, i]
        add_cross(v_F, w_B[P], d)
    else:
        for i in range(3):
            for j in range(3):
                R_WF[i, j] = R_PF[b, i, j]
            p_WF[i] = p_PF[b, i]
            v_F[i] = 0.0
            w_B[b, i] = 0.0
            d[i] = 0.0


@kernel
def _place_body(b, R_WM, R_MB, p_MB, p_WF, v_F, R_WB, p_WB, v_B, w_B, rb):
    """Body b's origin from its joint's frame M: X_WB = X_WM X_MB, v_B = v_F + ω_B × rb.

    rb = R_WM p_MB = p_B − p_F (M and F share their origin for the joints modelled here, the
    joint's own translation being in p_WF already); ω_B must be final.
    """
    mm3_into(R_WM, R_MB[b], R_WB[b])
    mv3_into(R_WM, p_MB[b], rb)
    for i in range(3):
        p_WB[b, i] = p_WF[i] + rb[i]
        v_B[b, i] = v_F[i]
    add_cross(v_B[b], w_B[b], rb)


#: The packed trees' integer header (:func:`pack_tree`, :func:`pack_frame_tree`): the number of
#: bodies and of frames, then the per-body arrays from TREE_BODIES.
TREE_NB, TREE_K, TREE_BODIES = 0, 1, 2


def pack_tree(
    parent,
    R_PF,
    p_PF,
    R_MB,
    p_MB,
    revolute,
    axis,
    index,
    mass,
    com,
    I_cm,
    frame_body,
    R_BFr,
    p_BFr,
    frame_rows,
    gravity,
):
    """The tree's arrays packed for :func:`tree_dynamics`: (ints, floats), two contiguous arrays
    (one argument each instead of sixteen: numba's per-argument cost dominates small trees)."""
    nb, k = len(parent), len(frame_body)
    ints = np.concatenate([[nb, k], parent, revolute, index, frame_body, frame_rows]).astype(
        np.int64
    )
    parts = [
        np.asarray(a, dtype=float).reshape(-1)
        for a in (R_PF, p_PF, R_MB, p_MB, axis, mass, com, I_cm, R_BFr, p_BFr, gravity)
    ]
    return ints, np.ascontiguousarray(np.concatenate(parts))


@kernel
def tree_dynamics(q, v, ints, floats):
    """(M, c, p, R, J, J̇q̇) of the tree at (q, q̇) (see the module docstring), from the packed
    description of :func:`pack_tree`."""
    nb, k = ints[TREE_NB], ints[TREE_K]
    o = TREE_BODIES
    parent = ints[o : o + nb]
    revolute = ints[o + nb : o + 2 * nb]
    index = ints[o + 2 * nb : o + 3 * nb]
    frame_body = ints[o + 3 * nb : o + 3 * nb + k]
    frame_rows = ints[o + 3 * nb + k : o + 3 * nb + 2 * k]
    f = 0
    R_PF = floats[f : f + 9 * nb].reshape((nb, 3, 3))
    f += 9 * nb
    p_PF = floats[f : f + 3 * nb].reshape((nb, 3))
    f += 3 * nb
    R_MB = floats[f : f + 9 * nb].reshape((nb, 3, 3))
    f += 9 * nb
    p_MB = floats[f : f + 3 * nb].reshape((nb, 3))
    f += 3 * nb
    axis = floats[f : f + 3 * nb].reshape((nb, 3))
    f += 3 * nb
    mass = floats[f : f + nb]
    f += nb
    com = floats[f : f + 3 * nb].reshape((nb, 3))
    f += 3 * nb
    I_cm = floats[f : f + 9 * nb].reshape((nb, 3, 3))
    f += 9 * nb
    R_BFr = floats[f : f + 9 * k].reshape((k, 3, 3))
    f += 9 * k
    p_BFr = floats[f : f + 3 * k].reshape((k, 3))
    f += 3 * k
    gravity = floats[f : f + 3]
    return _tree_dynamics(
        q,
        v,
        parent,
        R_PF,
        p_PF,
        R_MB,
        p_MB,
        revolute,
        axis,
        index,
        mass,
        com,
        I_cm,
        frame_body,
        R_BFr,
        p_BFr,
        frame_rows,
        gravity,
    )


@kernel
def _tree_dynamics(
    q,
    v,
    parent,
    R_PF,
    p_PF,
    R_MB,
    p_MB,
    revolute,
    axis,
    index,
    mass,
    com,
    I_cm,
    frame_body,
    R_BFr,
    p_BFr,
    frame_rows,
    gravity,
):
    """(M, c, p, R, J, J̇q̇) of the tree at (q, q̇); see the module docstring.

    Args:
        q, v: joint angles [rad] and rates [rad/s], shape (n,).
        parent: per body, the parent body index (−1: world), shape (nb,), topological order.
        R_PF, p_PF: X_PF per body, shapes (nb, 3, 3), (nb, 3) [m].
        R_MB, p_MB: X_MB per body.
        revolute: 1 for a revolute joint, 0 for a weld, shape (nb,).
        axis: unit joint axis in F, shape (nb, 3). index: the joint's q/v index (revolute).
        mass [kg], com (p_BBcm [m]), I_cm (about the COM, in B [kg·m²]): per body.
        frame_body: the body of each contact frame, shape (k,). R_BFr, p_BFr: X_BFr.
        frame_rows: 6 (hand: v and ω rows) or 3 (point: v rows) per frame.
        gravity: g in the world [m/s²], shape (3,).

    Returns:
        M (n, n), c (n,), p (k, 3), R (k, 3, 3), J (Σ rows, n), J̇q̇ (Σ rows,).
    """
    n = q.shape[0]
    nb = parent.shape[0]
    R_WB = np.empty((nb, 3, 3))
    p_WB = np.empty((nb, 3))
    w_B = np.empty((nb, 3))
    v_B = np.empty((nb, 3))
    al_B = np.empty((nb, 3))
    a_B = np.empty((nb, 3))
    # Jacobians of the body origins, columns only for the ancestor joints (dofs[b, :ndof[b]])
    Jw = np.zeros((nb, 3, n))
    Jv = np.zeros((nb, 3, n))
    dofs = np.empty((nb, n), dtype=np.int64)
    ndof = np.zeros(nb, dtype=np.int64)
    R_WF = np.empty((3, 3))
    R_WM = np.empty((3, 3))
    R_FM = np.empty((3, 3))
    p_WF = np.empty(3)
    s = np.empty(3)
    tmp = np.empty(3)
    v_F = np.empty(3)
    a_F = np.empty(3)
    rb = np.empty(3)
    d = np.empty(3)
    for b in range(nb):
        P = parent[b]
        _joint_frame(b, P, R_PF, p_PF, R_WB, p_WB, v_B, w_B, R_WF, p_WF, v_F, d)
        if P >= 0:
            # F is fixed on P: a_F = a_P + α_P × d + ω_P × (ω_P × d)
            for k in range(3):
                a_F[k] = a_B[P, k]
                al_B[b, k] = al_B[P, k]
            add_cross(a_F, al_B[P], d)
            add_cross_cross(a_F, w_B[P], d)
            nd = ndof[P]
            for jj in range(nd):
                dofs[b, jj] = dofs[P, jj]
        else:
            for i in range(3):
                a_F[i] = 0.0
                al_B[b, i] = 0.0
            nd = 0
        qd = 0.0
        if revolute[b] == 1:
            i = index[b]
            axis_rotation(axis[b], q[i], R_FM)
            mm3_into(R_WF, R_FM, R_WM)
            mv3_into(R_WF, axis[b], s)
            qd = v[i]
            # α_B = α_P + ω_P × ŝ q̇ (ω_B still holds ω_P here), then ω_B = ω_P + ŝ q̇
            tmp[0] = s[0] * qd
            tmp[1] = s[1] * qd
            tmp[2] = s[2] * qd
            add_cross(al_B[b], w_B[b], tmp)
            for k in range(3):
                w_B[b, k] += tmp[k]
            dofs[b, nd] = i
            nd += 1
        else:
            for i in range(3):
                for j in range(3):
                    R_WM[i, j] = R_WF[i, j]
        ndof[b] = nd
        _place_body(b, R_WM, R_MB, p_MB, p_WF, v_F, R_WB, p_WB, v_B, w_B, rb)
        for k in range(3):
            a_B[b, k] = a_F[k]
        add_cross(a_B[b], al_B[b], rb)
        add_cross_cross(a_B[b], w_B[b], rb)
        # Jacobian: the parent's columns shifted to this origin, plus this joint's column
        if P >= 0:
            for k in range(3):
                d[k] = p_WB[b, k] - p_WB[P, k]
            for jj in range(ndof[P]):
                j = dofs[P, jj]
                w0, w1, w2 = Jw[P, 0, j], Jw[P, 1, j], Jw[P, 2, j]
                Jw[b, 0, j], Jw[b, 1, j], Jw[b, 2, j] = w0, w1, w2
                Jv[b, 0, j] = Jv[P, 0, j] + w1 * d[2] - w2 * d[1]
                Jv[b, 1, j] = Jv[P, 1, j] + w2 * d[0] - w0 * d[2]
                Jv[b, 2, j] = Jv[P, 2, j] + w0 * d[1] - w1 * d[0]
        if revolute[b] == 1:
            i = index[b]
            Jw[b, 0, i], Jw[b, 1, i], Jw[b, 2, i] = s[0], s[1], s[2]
            Jv[b, 0, i] = s[1] * rb[2] - s[2] * rb[1]
            Jv[b, 1, i] = s[2] * rb[0] - s[0] * rb[2]
            Jv[b, 2, i] = s[0] * rb[1] - s[1] * rb[0]
    # M = Σ m Jcmᵀ Jcm + Jωᵀ I Jω and c = Σ Jcmᵀ m (a_cm − g) + Jωᵀ (I α + ω × I ω), per body COM
    M = np.zeros((n, n))
    c = np.zeros(n)
    Jc = np.empty((3, n))
    IJ = np.empty((3, n))
    Ic = np.empty((3, 3))
    T = np.empty((3, 3))
    rc = np.empty(3)
    f = np.empty(3)
    tau = np.empty(3)
    Iw = np.empty(3)
    for b in range(nb):
        nd = ndof[b]
        if nd == 0:
            continue
        m = mass[b]
        R = R_WB[b]
        mv3_into(R, com[b], rc)
        mm3_into(R, I_cm[b], T)
        for i in range(3):
            for j in range(3):
                Ic[i, j] = T[i, 0] * R[j, 0] + T[i, 1] * R[j, 1] + T[i, 2] * R[j, 2]
        for jj in range(nd):
            j = dofs[b, jj]
            w0, w1, w2 = Jw[b, 0, j], Jw[b, 1, j], Jw[b, 2, j]
            Jc[0, j] = Jv[b, 0, j] + w1 * rc[2] - w2 * rc[1]
            Jc[1, j] = Jv[b, 1, j] + w2 * rc[0] - w0 * rc[2]
            Jc[2, j] = Jv[b, 2, j] + w0 * rc[1] - w1 * rc[0]
            for k in range(3):
                IJ[k, j] = Ic[k, 0] * w0 + Ic[k, 1] * w1 + Ic[k, 2] * w2
        for ii in range(nd):
            i = dofs[b, ii]
            for jj in range(ii + 1):
                j = dofs[b, jj]
                val = m * (Jc[0, i] * Jc[0, j] + Jc[1, i] * Jc[1, j] + Jc[2, i] * Jc[2, j])
                val += Jw[b, 0, i] * IJ[0, j] + Jw[b, 1, i] * IJ[1, j] + Jw[b, 2, i] * IJ[2, j]
                M[i, j] += val
                if i != j:
                    M[j, i] += val
        # COM acceleration with q̈ = 0 and the Newton–Euler wrench about the COM
        for k in range(3):
            f[k] = a_B[b, k]
        add_cross(f, al_B[b], rc)
        add_cross_cross(f, w_B[b], rc)
        for k in range(3):
            f[k] = m * (f[k] - gravity[k])
        mv3_into(Ic, w_B[b], Iw)
        mv3_into(Ic, al_B[b], tau)
        add_cross(tau, w_B[b], Iw)
        for ii in range(nd):
            i = dofs[b, ii]
            c[i] += (
                Jc[0, i] * f[0]
                + Jc[1, i] * f[1]
                + Jc[2, i] * f[2]
                + Jw[b, 0, i] * tau[0]
                + Jw[b, 1, i] * tau[1]
                + Jw[b, 2, i] * tau[2]
            )
    # contact frames
    k_fr = frame_body.shape[0]
    rows = 0
    for fi in range(k_fr):
        rows += frame_rows[fi]
    p_out = np.empty((k_fr, 3))
    R_out = np.empty((k_fr, 3, 3))
    J = np.zeros((rows, n))
    Jdv = np.zeros(rows)
    row = 0
    rf = np.empty(3)
    acc = np.empty(3)
    for fi in range(k_fr):
        b = frame_body[fi]
        mv3_into(R_WB[b], p_BFr[fi], rf)
        for k in range(3):
            p_out[fi, k] = p_WB[b, k] + rf[k]
            acc[k] = a_B[b, k]
        mm3_into(R_WB[b], R_BFr[fi], R_out[fi])
        for jj in range(ndof[b]):
            j = dofs[b, jj]
            w0, w1, w2 = Jw[b, 0, j], Jw[b, 1, j], Jw[b, 2, j]
            J[row, j] = Jv[b, 0, j] + w1 * rf[2] - w2 * rf[1]
            J[row + 1, j] = Jv[b, 1, j] + w2 * rf[0] - w0 * rf[2]
            J[row + 2, j] = Jv[b, 2, j] + w0 * rf[1] - w1 * rf[0]
            if frame_rows[fi] == 6:
                J[row + 3, j], J[row + 4, j], J[row + 5, j] = w0, w1, w2
        add_cross(acc, al_B[b], rf)
        add_cross_cross(acc, w_B[b], rf)
        for k in range(3):
            Jdv[row + k] = acc[k]
            if frame_rows[fi] == 6:
                Jdv[row + 3 + k] = al_B[b, k]
        row += frame_rows[fi]
    return M, c, p_out, R_out, J, Jdv


# ------------------------------------------------------------------------------- world kinematics

#: Joint kinds of :func:`tree_frame_states`.
WELD, REVOLUTE, PLANAR, QUATERNION_FLOATING, RPY_FLOATING = 0, 1, 2, 3, 4


@kernel
def _joint_motion(kind, axis, q, v, qi, vi, R_FM, p_FM, w_FM, v_FM):
    """Pose and spatial velocity of M in F (expressed in F) for one joint."""
    for i in range(3):
        p_FM[i] = 0.0
        w_FM[i] = 0.0
        v_FM[i] = 0.0
        for j in range(3):
            R_FM[i, j] = 1.0 if i == j else 0.0
    if kind == REVOLUTE:
        axis_rotation(axis, q[qi], R_FM)
        for i in range(3):
            w_FM[i] = axis[i] * v[vi]
    elif kind == PLANAR:
        c, s = np.cos(q[qi + 2]), np.sin(q[qi + 2])
        R_FM[0, 0], R_FM[0, 1], R_FM[1, 0], R_FM[1, 1] = c, -s, s, c
        p_FM[0], p_FM[1] = q[qi], q[qi + 1]
        v_FM[0], v_FM[1] = v[vi], v[vi + 1]
        w_FM[2] = v[vi + 2]
    elif kind == QUATERNION_FLOATING:
        quaternion_to_rotation(q[qi : qi + 4], R_FM)
        for i in range(3):
            p_FM[i] = q[qi + 4 + i]
            w_FM[i] = v[vi + i]
            v_FM[i] = v[vi + 3 + i]
    elif kind == RPY_FLOATING:
        r, p, y = q[qi], q[qi + 1], q[qi + 2]
        cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
        R_FM[0, 0], R_FM[0, 1], R_FM[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
        R_FM[1, 0], R_FM[1, 1], R_FM[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
        R_FM[2, 0], R_FM[2, 1], R_FM[2, 2] = -sp, cp * sr, cp * cr
        for i in range(3):
            p_FM[i] = q[qi + 3 + i]
            w_FM[i] = v[vi + i]
            v_FM[i] = v[vi + 3 + i]


@kernel
def tree_frame_states(q, v, ints, floats):
    """World pose and spatial velocity of frames on a tree of welds, revolute, planar and
    floating joints (the world plant, for the grasp force sensor).

    Packed by :func:`pack_frame_tree`: per body (topological order) its parent, joint kind,
    q and v start indices, X_PF, X_MB and axis; per frame its body and X_BFr.

    Returns:
        p (k, 3) [m], R (k, 3, 3), v (k, 3) [m/s], ω (k, 3) [rad/s] of the frames, in the world.
    """
    nb, k = ints[TREE_NB], ints[TREE_K]
    o = TREE_BODIES
    parent = ints[o : o + nb]
    kind = ints[o + nb : o + 2 * nb]
    qstart = ints[o + 2 * nb : o + 3 * nb]
    vstart = ints[o + 3 * nb : o + 4 * nb]
    frame_body = ints[o + 4 * nb : o + 4 * nb + k]
    f = 0
    R_PF = floats[f : f + 9 * nb].reshape((nb, 3, 3))
    f += 9 * nb
    p_PF = floats[f : f + 3 * nb].reshape((nb, 3))
    f += 3 * nb
    R_MB = floats[f : f + 9 * nb].reshape((nb, 3, 3))
    f += 9 * nb
    p_MB = floats[f : f + 3 * nb].reshape((nb, 3))
    f += 3 * nb
    axis = floats[f : f + 3 * nb].reshape((nb, 3))
    f += 3 * nb
    R_BFr = floats[f : f + 9 * k].reshape((k, 3, 3))
    f += 9 * k
    p_BFr = floats[f : f + 3 * k].reshape((k, 3))
    R_WB = np.empty((nb, 3, 3))
    p_WB = np.empty((nb, 3))
    w_B = np.empty((nb, 3))
    v_B = np.empty((nb, 3))
    R_WF = np.empty((3, 3))
    R_WM = np.empty((3, 3))
    R_FM = np.empty((3, 3))
    p_FM = np.empty(3)
    w_FM = np.empty(3)
    v_FM = np.empty(3)
    p_WF = np.empty(3)
    v_F = np.empty(3)
    d = np.empty(3)
    tmp = np.empty(3)
    rb = np.empty(3)
    for b in range(nb):
        P = parent[b]
        _joint_frame(b, P, R_PF, p_PF, R_WB, p_WB, v_B, w_B, R_WF, p_WF, v_F, d)
        _joint_motion(kind[b], axis[b], q, v, qstart[b], vstart[b], R_FM, p_FM, w_FM, v_FM)
        mm3_into(R_WF, R_FM, R_WM)
        # M's origin and velocity: p_WM = p_WF + R_WF p_FM; ω_M = ω_F + R_WF w_FM;
        # v_M = v_F + ω_F × (R_WF p_FM) + R_WF v_FM
        mv3_into(R_WF, p_FM, d)
        mv3_into(R_WF, v_FM, tmp)
        for i in range(3):
            v_F[i] += tmp[i]
        add_cross(v_F, w_B[b], d)
        mv3_into(R_WF, w_FM, tmp)
        for i in range(3):
            p_WF[i] += d[i]
            w_B[b, i] += tmp[i]
        _place_body(b, R_WM, R_MB, p_MB, p_WF, v_F, R_WB, p_WB, v_B, w_B, rb)
    p = np.empty((k, 3))
    R = np.empty((k, 3, 3))
    vf = np.empty((k, 3))
    wf = np.empty((k, 3))
    for fi in range(k):
        b = frame_body[fi]
        mv3_into(R_WB[b], p_BFr[fi], d)
        mm3_into(R_WB[b], R_BFr[fi], R[fi])
        for i in range(3):
            p[fi, i] = p_WB[b, i] + d[i]
            vf[fi, i] = v_B[b, i]
            wf[fi, i] = w_B[b, i]
        add_cross(vf[fi], w_B[b], d)
    return p, R, vf, wf


def pack_frame_tree(
    parent, kind, qstart, vstart, R_PF, p_PF, R_MB, p_MB, axis, frame_body, R_BFr, p_BFr
):
    """(ints, floats) for :func:`tree_frame_states`."""
    nb, k = len(parent), len(frame_body)
    ints = np.concatenate([[nb, k], parent, kind, qstart, vstart, frame_body]).astype(np.int64)
    parts = [
        np.asarray(a, dtype=float).reshape(-1) for a in (R_PF, p_PF, R_MB, p_MB, axis, R_BFr, p_BFr)
    ]
    return ints, np.ascontiguousarray(np.concatenate(parts))
