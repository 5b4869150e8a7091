"""Small dense linear algebra for the compiled kernels, by loops (numba): products, a
Cholesky factorization and its solve. Shapes as numpy's; no allocation beyond the result."""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel

__all__ = ["chol_solve", "cholesky", "mm", "mtm", "mtv", "mv"]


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
