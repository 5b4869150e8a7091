"""Compiled closed-chain OSCM of arms holding one free rigid object (Jain Lemma 6, Eq. 24).

The live plant of :mod:`drake_coop.plant` is a tree of the arms plus the object as a free body,
its mass matrix block diagonal, M = blockdiag(M_a, M_o), because the grasps are force elements
or constraints, not joints. With the end-effector nodes at the robot's contact frames (Jacobian
J_e on the arm columns only) and the closure nodes at those frames and at the object points C_i
that coincide with them (J_b = [J_e; J_o], J_o on the object columns only), the extended tree
OSCM of Eq. (22) is

    Γ_f = J_f M⁻¹ J_fᵀ = [[A, A, 0], [A, A, 0], [0, 0, B]],
    A = J_e M_a⁻¹ J_eᵀ (the arms' tree OSCM, Eq. 5),   B = J_o M_o⁻¹ J_oᵀ (the object's),

and with Q = [I, −I] (Eq. 16, Q^rel = I) the Schur complement of Eq. (24) is

    Γ = Γ_e − Γ_eb Qᵀ [Q Γ_b Qᵀ]⁻¹ Q Γ_ebᵀ = A − A (A + B)⁻¹ A.

The object's velocity coordinates are taken as (v_cm, ω) in the world, where M_o =
diag(m I₃, I_cm) and a point C moves with v_C = v_cm − [r×] ω, r = p_C − p_cm: Γ does not depend
on the velocity coordinates (J T, Tᵀ M T with T invertible give the same J M⁻¹ Jᵀ), so this
equals the plant's Γ in its own (ω, v) coordinates. The arm part comes from
:func:`~drake_coop.math.fast.rigid_body.tree_dynamics`. Rows in the papers' order: (v, ω) per
hand, v per point contact. The caller (:class:`drake_coop.analysis.osim.LivePlantOscm`) checks
the kernel against the Drake route before using it.
"""

from __future__ import annotations

import math

import numpy as np

from drake_coop.math._linalg import PIVOT_RTOL
from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.linalg import chol_solve, cholesky
from drake_coop.math.fast.rigid_body import TREE_BODIES, TREE_K, TREE_NB, tree_dynamics
from drake_coop.math.fast.rotations import quaternion_matrix

__all__ = ["arms_object_closed_chain_oscm"]

#: Smallest Cholesky pivot of A + B relative to the largest (as the numpy Lemma 6 fast path).
PIVOT_RATIO = math.sqrt(PIVOT_RTOL)


@kernel
def _is_hand(ints, i):
    """Whether contact frame i of a packed tree has 6 rows (frame_rows of pack_tree)."""
    nb, k = ints[TREE_NB], ints[TREE_K]
    return ints[TREE_BODIES + 3 * nb + k + i] == 6


@kernel
def arms_object_closed_chain_oscm(q_arm, q_object, ints, floats, mass, com_O, I_cm_O):
    """(status, Γ_e, Γ) of arms grasping one free object at (q_arm, q_object).

    Args:
        q_arm: arm joint angles [rad], shape (n,) (the arms model's q order).
        q_object: the object's free-body positions (qw, qx, qy, qz, x, y, z) (Drake's
            QuaternionFloatingJoint order; the quaternion is normalized here), shape (7,).
        ints, floats: the arms tree of :func:`~drake_coop.math.fast.rigid_body.pack_tree`, its
            frames the robot's contact frames (rows 6 for a hand, 3 for a point contact).
        mass: object mass [kg]. com_O: its COM in the object frame [m], shape (3,).
        I_cm_O: its rotational inertia about the COM in the object frame [kg·m²], (3, 3).

    Returns:
        status (0: ok; 1: M_a not positive definite; 2: A + B singular, no closed chain),
        Γ_e = A, shape (m, m), and Γ (Eq. 24), shape (m, m), m = Σ rows.
    """
    n = q_arm.shape[0]
    M, _c, p, _R, J, _a = tree_dynamics(q_arm, np.zeros(n), ints, floats)
    m = J.shape[0]
    k = p.shape[0]
    A = np.zeros((m, m))
    G = np.zeros((m, m))
    L = np.empty((n, n))
    if not cholesky(M, L):
        return 1, A, G
    Y = np.ascontiguousarray(J.T)  # M_a⁻¹ J_eᵀ
    chol_solve(L, Y)
    A[:, :] = J @ Y
    # object: R_WO, p_cm, I_cm in the world, and its inverse inertia
    R = np.empty((3, 3))
    quaternion_matrix(q_object[0], q_object[1], q_object[2], q_object[3], R)
    p_cm = q_object[4:7] + R @ com_O
    I_W = R @ I_cm_O @ R.T
    L3 = np.empty((3, 3))
    if not cholesky(I_W, L3):
        return 1, A, G
    Iinv = np.eye(3)
    chol_solve(L3, Iinv)
    # J_o rows per contact: hand [[I, −[r×]], [0, I]], point [I, −[r×]]; columns (v_cm, ω)
    Jo = np.zeros((m, 6))
    row = 0
    for i in range(k):
        r = p[i] - p_cm
        rows = 6 if _is_hand(ints, i) else 3
        for a in range(3):
            Jo[row + a, a] = 1.0
        # −[r×]
        Jo[row + 0, 4] = r[2]
        Jo[row + 0, 5] = -r[1]
        Jo[row + 1, 3] = -r[2]
        Jo[row + 1, 5] = r[0]
        Jo[row + 2, 3] = r[1]
        Jo[row + 2, 4] = -r[0]
        if rows == 6:
            for a in range(3):
                Jo[row + 3 + a, 3 + a] = 1.0
        row += rows
    Minv_o = np.zeros((6, 6))
    for a in range(3):
        Minv_o[a, a] = 1.0 / mass
    Minv_o[3:, 3:] = Iinv
    B = Jo @ Minv_o @ Jo.T
    S = A + B
    LS = np.empty((m, m))
    if not cholesky(S, LS):
        return 2, A, G
    d_max = 0.0
    d_min = np.inf
    for i in range(m):
        d_max = max(d_max, LS[i, i])
        d_min = min(d_min, LS[i, i])
    if d_min <= PIVOT_RATIO * d_max:
        return 2, A, G
    Z = A.copy()  # (A + B)⁻¹ A
    chol_solve(LS, Z)
    G[:, :] = A - A @ Z
    return 0, A, G
