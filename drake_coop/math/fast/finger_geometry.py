"""Finger-grasp geometry for the compiled kernels (numba): the position annihilator E of point
contacts (Abdallah Eq. 3 for fingers) and a left null space by Householder QR."""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.rotations import skew_into

__all__ = ["COLLINEAR_RTOL", "RANK_RTOL", "RENUMBER_RTOL", "finger_position_E", "left_null_space"]

#: The reference's tolerances (drake_coop.math.grasp): collinear contacts, contact renumbering,
#: the rank of a left null space.
COLLINEAR_RTOL = 1e-6
RENUMBER_RTOL = 0.1
RANK_RTOL = 1e-10


@kernel
def finger_position_E(r, E):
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
    # typed ints: literal ones would compile skew_into once per (row, col) value
    skew_into(Ep, np.int64(3), np.int64(0), r2, -gamma)
    skew_into(Ep, np.int64(3), np.int64(3), r1, gamma)
    for pos in range(3):
        contact = order[pos]
        E[:, 3 * contact : 3 * contact + 3] = Ep[:, 3 * pos : 3 * pos + 3]
    return True


@kernel
def left_null_space(A, E):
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
