"""Scalar-generic dense linear algebra for the math layer.

Float inputs go to LAPACK through ``scipy.linalg.lapack`` (raw wrappers: a few µs per call,
versus ~10 µs for the ``scipy.linalg`` front ends). Object arrays (Drake's ``AutoDiffXd``, used
when Drake linearizes a closed loop) go through small pure-Python eliminations that need only
``+ - * /``, so derivatives propagate exactly. Pivoting decisions use the float values.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

from drake_coop.errors import (
    ArgumentTypeError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math._validate import is_object, values

#: Default relative tolerance for numerical rank decisions: singular values below
#: ``RANK_RTOL * max(shape) * sigma_max`` count as zero.
RANK_RTOL = 1e-10

#: A Cholesky pivot d_i² ≤ PIVOT_RTOL · A_ii, or a diagonal entry A_ii ≤ PIVOT_RTOL · max_j A_jj,
#: marks the SPD matrix A as numerically singular (:func:`cholesky_checked`). d_i²/A_ii is the
#: squared sine between row i of the Gram factor and the span of the rows before it, so the test
#: is invariant to scaling the constraint rows; λ_min(A) ≤ min(d_i², A_ii) makes a flagged
#: matrix also rank deficient for :func:`numerical_rank` (threshold RANK_RTOL·n·σ_max). No
#: eigendecomposition per call.
PIVOT_RTOL = 1e-12

_dpotrf = lapack.dpotrf


def cross(a, b):
    """a × b for (3,) vectors or row stacks (k, 3); scalar-generic (np.cross is slow on objects)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def cross3(a, b) -> list:
    """a × b for two 3-sequences of Python scalars (floats or AutoDiffXd), as a list: on
    3-vectors ~10x cheaper than np.cross, whose per-call overhead dominates at this size."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def cholesky_pivots_ok(
    c: np.ndarray, A: np.ndarray, scale: float = 0.0, rtol: float = PIVOT_RTOL
) -> bool:
    """Cholesky factor c of A passes the pivot test with ``rtol`` (False for NaN/inf pivots)."""
    a = A.diagonal().tolist()
    # A diagonal entry that is zero to rounding (a hand row fixed by the closure) would pass the
    # relative test with a rounding-noise pivot, hence the floor relative to the largest one.
    floor = rtol * max(max(a), scale)
    for i, d in enumerate(c.diagonal().tolist()):
        if not (d * d > rtol * a[i] and a[i] > floor):
            return False
    return True


def cholesky_checked(A: np.ndarray, scale: float = 0.0, rtol: float = PIVOT_RTOL):
    """Lower Cholesky factor of float A, or None when A is not numerically positive definite
    (:data:`PIVOT_RTOL` pivot test)."""
    c, info = _dpotrf(A, lower=1, clean=1)
    if info != 0 or not cholesky_pivots_ok(c, A, scale, rtol):
        return None
    return c


def skew(r) -> np.ndarray:
    """Cross-product matrix r^× with ``skew(r) @ x == np.cross(r, x)``; shape (3, 3)."""
    return np.array(
        [[0.0 * r[0], -r[2], r[1]], [r[2], 0.0 * r[0], -r[0]], [-r[1], r[0], 0.0 * r[0]]],
        dtype=r.dtype if isinstance(r, np.ndarray) and r.dtype == object else float,
    )


def _generic_ldlt(A: np.ndarray, name: str):
    # LDL^T without square roots; valid for SPD A (pivots checked on values).
    n = A.shape[0]
    L = np.empty((n, n), dtype=object)
    d = np.empty(n, dtype=object)
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s = s - L[j, k] * L[j, k] * d[k]
        if float(values(np.array([s], dtype=object))[0]) <= 0.0:
            raise NotPositiveDefiniteError(
                f"{name}: expected a positive definite matrix (LDL^T pivot {j} <= 0)"
            )
        d[j] = s
        L[j, j] = 1.0
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s = s - L[i, k] * L[j, k] * d[k]
            L[i, j] = s / d[j]
    return L, d


def _generic_ldlt_solve(L: np.ndarray, d: np.ndarray, B: np.ndarray) -> np.ndarray:
    n = L.shape[0]
    Y = np.array(B, dtype=object).reshape(n, -1).copy()
    for i in range(n):
        for k in range(i):
            Y[i] = Y[i] - L[i, k] * Y[k]
    for i in range(n):
        Y[i] = Y[i] / d[i]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            Y[i] = Y[i] - L[k, i] * Y[k]
    return Y.reshape(np.shape(B))


def _generic_cholesky_solve(A: np.ndarray, B: np.ndarray, name: str) -> np.ndarray:
    L, d = _generic_ldlt(A, name)
    return _generic_ldlt_solve(L, d, B)


def solve_spd(A: np.ndarray, B: np.ndarray, *, name: str = "A") -> np.ndarray:
    """Solves A X = B for symmetric positive definite A by Cholesky (never forms A⁻¹).

    Args:
        A: shape (n, n), SPD.
        B: shape (n,) or (n, k).
        name: argument name for the error message.

    Raises:
        NotPositiveDefiniteError: A is not positive definite (Cholesky fails).
    """
    if is_object(A, B):
        return _generic_cholesky_solve(
            np.asarray(A, dtype=object), np.asarray(B, dtype=object), name
        )
    c, info = lapack.dpotrf(A, lower=1, clean=0)
    if info != 0:
        raise NotPositiveDefiniteError(
            f"{name}: expected a positive definite matrix, Cholesky failed at pivot {info} of "
            f"{A.shape[0]}"
        )
    x, info = lapack.dpotrs(c, B, lower=1)
    return x


class SpdFactor:
    """A Cholesky (float: LAPACK) or LDLᵀ (AutoDiffXd) factorization of an SPD matrix, for
    several solves with one factorization (e.g. M for the secondary task and the projector).

    Raises:
        NotPositiveDefiniteError: the matrix is not positive definite.
    """

    def __init__(self, A: np.ndarray, *, name: str = "A"):
        self.generic = isinstance(A, np.ndarray) and A.dtype == object
        if self.generic:
            self._L, self._d = _generic_ldlt(A, name)
        else:
            c, info = lapack.dpotrf(A, lower=1, clean=0)
            if info != 0:
                raise NotPositiveDefiniteError(
                    f"{name}: expected a positive definite matrix, Cholesky failed at pivot {info} "
                    f"of {A.shape[0]}"
                )
            self._c = c

    def solve(self, B: np.ndarray) -> np.ndarray:
        """A⁻¹ B for B of shape (n,) or (n, k)."""
        if self.generic or (isinstance(B, np.ndarray) and B.dtype == object):
            if not self.generic:
                raise ArgumentTypeError(
                    "B: a float factor cannot solve an AutoDiffXd right-hand side"
                )
            return _generic_ldlt_solve(self._L, self._d, B)
        x, _ = lapack.dpotrs(self._c, B, lower=1)
        return x


def cholesky(A: np.ndarray, *, name: str = "A") -> np.ndarray:
    """Lower Cholesky factor L (A = L Lᵀ) of an SPD float matrix; raises
    NotPositiveDefiniteError."""
    c, info = lapack.dpotrf(A, lower=1, clean=1)
    if info != 0:
        raise NotPositiveDefiniteError(
            f"{name}: expected a positive definite matrix, Cholesky failed at pivot {info} of "
            f"{A.shape[0]}"
        )
    return c


def solve_lower(L: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Solves L X = B for lower-triangular float L (forward substitution, LAPACK dtrtrs)."""
    x, info = lapack.dtrtrs(L, B, lower=1)
    return x


def _generic_solve(A: np.ndarray, B: np.ndarray, name: str) -> np.ndarray:
    n = A.shape[0]
    M = np.array(A, dtype=object).copy()
    Y = np.array(B, dtype=object).reshape(n, -1).copy()
    for j in range(n):
        col = np.abs(values(M[j:, j]))
        p = j + int(np.argmax(col))
        if col[p - j] == 0.0:
            raise RankDeficiencyError(
                f"{name}: expected a nonsingular matrix, elimination found a zero pivot",
                rank=j,
                expected=n,
            )
        if p != j:
            M[[j, p]] = M[[p, j]]
            Y[[j, p]] = Y[[p, j]]
        for i in range(j + 1, n):
            f = M[i, j] / M[j, j]
            M[i, j:] = M[i, j:] - f * M[j, j:]
            Y[i] = Y[i] - f * Y[j]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            Y[i] = Y[i] - M[i, k] * Y[k]
        Y[i] = Y[i] / M[i, i]
    return Y.reshape(B.shape)


def solve(A: np.ndarray, B: np.ndarray, *, name: str = "A") -> np.ndarray:
    """Solves A X = B for a square nonsingular A (LU with partial pivoting).

    Raises:
        RankDeficiencyError: A is singular.
    """
    if is_object(A, B):
        return _generic_solve(A, B, name)
    lu, piv, x, info = lapack.dgesv(A, B)
    if info != 0:
        raise RankDeficiencyError(
            f"{name}: expected a nonsingular matrix, LU found a zero pivot at {info}",
            expected=A.shape[0],
        )
    return x


def right_pinv(A: np.ndarray, *, damping: float = 0.0, name: str = "A") -> np.ndarray:
    """Right pseudo-inverse A⁺ = Aᵀ (A Aᵀ + λ² I)⁻¹ of a full-row-rank A (λ = ``damping``).

    With ``damping = 0`` this is the Moore–Penrose pseudo-inverse of a full-row-rank matrix;
    ``damping > 0`` gives the damped least-squares inverse for near-singular A.

    Args:
        A: shape (m, n) with m <= n.
    Returns:
        shape (n, m).
    Raises:
        RankDeficiencyError: A A^T is singular (A not full row rank) and damping is zero.
    """
    AAt = A @ A.T
    if damping:
        AAt = AAt + (damping * damping) * np.eye(A.shape[0])
    try:
        X = solve_spd(AAt, A, name=name)
    except NotPositiveDefiniteError:
        raise RankDeficiencyError(
            f"{name}: expected full row rank {A.shape[0]}, got rank {numerical_rank(values(A))}",
            rank=numerical_rank(values(A)),
            expected=A.shape[0],
        ) from None
    return X.T


def left_pinv(A: np.ndarray, *, name: str = "A") -> np.ndarray:
    """Left pseudo-inverse A⁺ = (Aᵀ A)⁻¹ Aᵀ of a full-column-rank A, shape (n, m) for A (m, n)."""
    try:
        return solve_spd(A.T @ A, A.T, name=name)
    except NotPositiveDefiniteError:
        raise RankDeficiencyError(
            f"{name}: expected full column rank {A.shape[1]}, got rank {numerical_rank(values(A))}",
            rank=numerical_rank(values(A)),
            expected=A.shape[1],
        ) from None


def singular_values(A: np.ndarray) -> np.ndarray:
    """Singular values of the float values of A, descending."""
    return np.linalg.svd(values(A), compute_uv=False)


def numerical_rank(A: np.ndarray, rtol: float = RANK_RTOL) -> int:
    """Rank of A: singular values above ``rtol * max(A.shape) * sigma_max`` (absolute floor
    1e-300)."""
    s = singular_values(A)
    if s.size == 0 or s[0] == 0.0:
        return 0
    return int(np.count_nonzero(s > rtol * max(A.shape) * s[0]))


def null_space(A: np.ndarray, rtol: float = RANK_RTOL) -> np.ndarray:
    """Orthonormal basis of the null space of A (float values), shape (n, n - rank)."""
    v = values(A)
    if v.shape[0] == 0:
        return np.eye(v.shape[1])
    _, s, vt = np.linalg.svd(v)
    r = 0 if s.size == 0 or s[0] == 0.0 else int(np.count_nonzero(s > rtol * max(v.shape) * s[0]))
    return vt[r:].T.copy()


def check_rows(name: str, A: np.ndarray, rows: int) -> None:
    """Raises ShapeError when A does not have ``rows`` rows."""
    if A.shape[0] != rows:
        raise ShapeError(f"{name}: expected {rows} rows, got shape {A.shape}")
