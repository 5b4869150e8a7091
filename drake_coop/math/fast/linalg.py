"""Small dense linear algebra for the compiled kernels, by loops (numba): products, a
Cholesky factorization and its solve. Shapes as numpy's; no allocation beyond the result.
The ``*_into`` and ``add_*`` forms write into ``out`` (3-vectors, 3×3 matrices) for loops that
must not allocate."""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel

__all__ = [
    "add_cross",
    "add_cross_cross",
    "chol_solve",
    "cholesky",
    "cross_into",
    "mm",
    "mm3_into",
    "mtm",
    "mtv",
    "mv",
    "mv3_into",
]


@kernel
def mm(A, B):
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
def mtm(A, B):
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
def mv(A, x):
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
def mtv(A, x):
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
def cholesky(A, L):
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
def chol_solve(L, B):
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
def mv3_into(R, x, out):
    # out = R x for 3x3 R
    out[0] = R[0, 0] * x[0] + R[0, 1] * x[1] + R[0, 2] * x[2]
    out[1] = R[1, 0] * x[0] + R[1, 1] * x[1] + R[1, 2] * x[2]
    out[2] = R[2, 0] * x[0] + R[2, 1] * x[1] + R[2, 2] * x[2]


@kernel
def mm3_into(A, B, out):
    # out = A B for 3x3 A, B
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@kernel
def cross_into(a, b, out):
    # out = a × b
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@kernel
def add_cross(out, w, r):
    # out += w × r
    out[0] += w[1] * r[2] - w[2] * r[1]
    out[1] += w[2] * r[0] - w[0] * r[2]
    out[2] += w[0] * r[1] - w[1] * r[0]


@kernel
def add_cross_cross(out, w, r):
    # out += w × (w × r)
    t0 = w[1] * r[2] - w[2] * r[1]
    t1 = w[2] * r[0] - w[0] * r[2]
    t2 = w[0] * r[1] - w[1] * r[0]
    out[0] += w[1] * t2 - w[2] * t1
    out[1] += w[2] * t0 - w[0] * t2
    out[2] += w[0] * t1 - w[1] * t0
