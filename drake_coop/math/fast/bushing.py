"""Compiled grasp-force sensor: the force and torque of Drake's ``LinearBushingRollPitchYaw`` on
the object, from the poses and spatial velocities of its two frames.

The bushing model (Drake's class documentation, "quasi-symmetric" bushing): frames A (on the
robot) and C (on the object); q = roll-pitch-yaw of R_AC and q̇ from w_AC (angular velocity of C in
A) via q̇ = N w_AC; gimbal torques τ = −K₀₁₂ q − D₀₁₂ q̇; frame B halfway between A and C (origin
midway, orientation the half angle-axis of R_AC, angular velocity w_AB = w_AC / 2); r = p_AoCo
with components [x y z] in B and their rates (the derivative of r in B); force on C
𝐟 = −Kxyz [x y z] − Dxyz [ẋ ẏ ż] (in B), applied at the midpoint; torque on C 𝐭 = Nᵀ τ (in A).
Moved to Co: the moment about Co is 𝐭 − ½ r × 𝐟.

:class:`drake_coop.systems.grasp_sensor.GraspForceSensor` uses this kernel for float plants
after checking it against Drake's ``CalcBushingSpatialForceOnFrameC`` at random states.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.linalg import mtm, mtv, mv
from drake_coop.math.fast.rigid_body import tree_frame_states
from drake_coop.math.fast.rotations import quaternion_matrix, rotation_to_quaternion

__all__ = ["bushing_forces_from_state"]


@kernel
def _bushing_on_C(
    R_WA, p_WA, v_WA, w_WA, R_WC, p_WC, v_WC, w_WC, k012, d012, kxyz, dxyz, out, row, rows
):
    """Writes the bushing's force on C (world) and, for 6 rows, its moment about Co (world)."""
    R_AC = mtm(R_WA, R_WC)
    dp = p_WC - p_WA
    r_A = mtv(R_WA, dp)
    w_AC_A = mtv(R_WA, w_WC - w_WA)
    # velocity of Co measured in A, expressed in A
    wxd = np.empty(3)
    wxd[0] = w_WA[1] * dp[2] - w_WA[2] * dp[1]
    wxd[1] = w_WA[2] * dp[0] - w_WA[0] * dp[2]
    wxd[2] = w_WA[0] * dp[1] - w_WA[1] * dp[0]
    v_ACo_A = mtv(R_WA, v_WC - v_WA - wxd)
    # unit quaternion of R_AC, w >= 0 (renormalised: R_AC is a product of rounded rotations)
    qa = np.empty(4)
    rotation_to_quaternion(R_AC, qa)
    qa *= 1.0 / np.sqrt(qa[0] * qa[0] + qa[1] * qa[1] + qa[2] * qa[2] + qa[3] * qa[3])
    # R_AB: the half angle-axis rotation
    e0 = np.sqrt(0.5 * (qa[0] + 1.0))
    h = 1.0 / (2.0 * e0)
    e1, e2, e3 = qa[1] * h, qa[2] * h, qa[3] * h
    R_AB = np.empty((3, 3))
    quaternion_matrix(e0, e1, e2, e3, R_AB)  # (e0..e3) is unit: the scale 1/|e|² is 1
    # roll-pitch-yaw of R_AC (from its quaternion and matrix)
    R22, R21, R10, R00, R20 = R_AC[2, 2], R_AC[2, 1], R_AC[1, 0], R_AC[0, 0], R_AC[2, 0]
    rsum = np.sqrt((R22 * R22 + R21 * R21 + R10 * R10 + R00 * R00) / 2.0)
    pitch = np.arctan2(-R20, rsum)
    w_, x_, y_, z_ = qa[0], qa[1], qa[2], qa[3]
    yA, xA = x_ + z_, w_ - y_
    yB, xB = z_ - x_, w_ + y_
    eps = 2.220446049250313e-16
    zA = 0.0 if (abs(yA) <= eps and abs(xA) <= eps) else np.arctan2(yA, xA)
    zB = 0.0 if (abs(yB) <= eps and abs(xB) <= eps) else np.arctan2(yB, xB)
    roll, yaw = zA - zB, zA + zB
    if roll > np.pi:
        roll -= 2 * np.pi
    if roll < -np.pi:
        roll += 2 * np.pi
    if yaw > np.pi:
        yaw -= 2 * np.pi
    if yaw < -np.pi:
        yaw += 2 * np.pi
    # q̇ = N w_AC_A and the gimbal torques
    sp, cp = np.sin(pitch), np.cos(pitch)
    sy, cy = np.sin(yaw), np.cos(yaw)
    N = np.empty((3, 3))
    N[0, 0], N[0, 1], N[0, 2] = cy / cp, sy / cp, 0.0
    N[1, 0], N[1, 1], N[1, 2] = -sy, cy, 0.0
    N[2, 0], N[2, 1], N[2, 2] = cy / cp * sp, sy / cp * sp, 1.0
    qd = mv(N, w_AC_A)
    tau = np.empty(3)
    tau[0] = -k012[0] * roll - d012[0] * qd[0]
    tau[1] = -k012[1] * pitch - d012[1] * qd[1]
    tau[2] = -k012[2] * yaw - d012[2] * qd[2]
    t_A = mtv(N, tau)
    # force: r in B and its rate in B (w_AB = w_AC / 2)
    r_B = mtv(R_AB, r_A)
    hw = 0.5 * w_AC_A
    wr = np.empty(3)
    wr[0] = hw[1] * r_A[2] - hw[2] * r_A[1]
    wr[1] = hw[2] * r_A[0] - hw[0] * r_A[2]
    wr[2] = hw[0] * r_A[1] - hw[1] * r_A[0]
    rdot_B = mtv(R_AB, v_ACo_A - wr)
    f_B = -kxyz * r_B - dxyz * rdot_B
    f_A = mv(R_AB, f_B)
    f_W = mv(R_WA, f_A)
    for i in range(3):
        out[row + i] = f_W[i]
    if rows == 6:
        m = np.empty(3)
        m[0] = t_A[0] - 0.5 * (r_A[1] * f_A[2] - r_A[2] * f_A[1])
        m[1] = t_A[1] - 0.5 * (r_A[2] * f_A[0] - r_A[0] * f_A[2])
        m[2] = t_A[2] - 0.5 * (r_A[0] * f_A[1] - r_A[1] * f_A[0])
        m_W = mv(R_WA, m)
        for i in range(3):
            out[row + 3 + i] = m_W[i]
    return cp


@kernel
def bushing_forces_from_state(x, nq, tree_ints, tree_floats, consts, rows):
    """Stacked grasp forces on the object (papers' order, world frame) from the plant state.

    Args:
        x: the plant state (q, v). nq: the number of positions.
        tree_ints, tree_floats: :func:`~drake_coop.math.fast.rigid_body.pack_frame_tree` with
            the frames A₁, C₁, A₂, C₂, … (robot frame, then object frame, per contact).
        consts: per contact k₀₁₂, d₀₁₂, kxyz, dxyz, shape (k, 12).
        rows: 6 (hand) or 3 (point) per contact.

    Returns:
        (ok, f): f stacked (f_i, t_i) or f_i per contact; ok False near gimbal lock.
    """
    q = x[:nq].copy()
    v = x[nq:].copy()
    p, R, vf, wf = tree_frame_states(q, v, tree_ints, tree_floats)
    k = rows.shape[0]
    total = 0
    for i in range(k):
        total += rows[i]
    out = np.empty(total)
    # the first row as a computed int: a literal 0 made numba compile _bushing_on_C twice (for
    # Literal[int](0) and for int64: 3.6 s + 1.4 s cold, measured)
    row = total - total
    ok = True
    for i in range(k):
        a, c = 2 * i, 2 * i + 1
        cp = _bushing_on_C(
            R[a],
            p[a],
            vf[a],
            wf[a],
            R[c],
            p[c],
            vf[c],
            wf[c],
            consts[i, 0:3],
            consts[i, 3:6],
            consts[i, 6:9],
            consts[i, 9:12],
            out,
            row,
            rows[i],
        )
        if not abs(cp) > 0.008:  # Drake's gimbal-lock tolerance on cos(pitch)
            ok = False
        row += rows[i]
    return ok, out
