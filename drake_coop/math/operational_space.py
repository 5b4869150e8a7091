"""Operational space compliance and inertia of tree and closed-chain robots (Jain).

Implements A. Jain, "Operational Space Inertia for Robots with Internal Loops": the tree OSCM
Γ_e = J_e M⁻¹ J_eᵀ (Eq. 5), the closed-chain OSCM Γ as a Schur complement (Lemma 2, Eqs. 10-11),
its loop-constraint form from the extended tree OSCM Γ_f (Lemma 6, Eqs. 22-25) and the mixed
loop/non-loop form (Eqs. 26-30), the squeeze forces and the existence of the OSIM Γ⁻¹ (Lemma 4),
and the closed-chain forward dynamics (Lemma 1, Eq. 8). ``operational_space_terms`` gives the
single-arm operational-space model Λ ẍ + μ = F used by the per-arm impedance law of Szewczyk.

Conventions: spatial vectors linear first, then angular (Jain's stacking is per node, 6 rows
each); SI units. Jain's A* is the transpose Aᵀ. Float inputs go to LAPACK (Cholesky, never an
explicit M⁻¹) and read only the lower triangle of the symmetric inputs M and Γ (no per-call
symmetry test, as in LAPACK); numpy object arrays of Drake's ``AutoDiffXd`` go through the
pure-Python
eliminations of :mod:`drake_coop.math._linalg` (``tree_oscm``, ``closed_chain_oscm``,
``loop_closure_oscm``, ``mixed_closure_oscm``, ``closed_chain_forward_dynamics``, ``osim`` and
``operational_space_terms`` are scalar-generic).

Errata of the transcription (checked numerically in tests/math/test_operational_space.py):

- Lemma 6 text: Γ is the Schur complement of Q Γ_b Qᵀ in X_l (Eq. 25), not "of Γ_e".
- Eqs. (27)-(30): the non-loop blocks lost their M⁻¹: they are J_e M⁻¹ G_nᵀ, Q J_b M⁻¹ G_nᵀ and
  G_n M⁻¹ J_bᵀ Qᵀ (printed J_e G_n*, Q J_b* M⁻¹ G_n* and G_n M⁻¹ J_b Q*).
- Lemma 4: a squeeze force "does [not] affect the system motion" (θ̈ = 0 through Eq. 8).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.linalg import blas, lapack

from drake_coop.errors import (
    ArgumentTypeError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math._linalg import (
    PIVOT_RTOL,
    cholesky,
    cholesky_checked,
    numerical_rank,
    solve_spd,
)
from drake_coop.math._validate import all_finite, as_array, is_object, values
from drake_coop.math.oscm_existence import (  # re-exported: Jain Lemma 4
    OscmRankCondition,
    SqueezeForces,
    oscm_rank_condition,
    osim,
    squeeze_forces,
)

__all__ = [
    "PIVOT_RTOL",
    "OperationalSpaceTerms",
    "OscmRankCondition",
    "SqueezeForces",
    "closed_chain_forward_dynamics",
    "closed_chain_oscm",
    "loop_closure_oscm",
    "mixed_closure_oscm",
    "operational_space_terms",
    "oscm_rank_condition",
    "osim",
    "squeeze_forces",
    "tree_oscm",
]

_PIVOT_RATIO = math.sqrt(PIVOT_RTOL)

_dposv = lapack.dposv
_dtrsm = blas.dtrsm
_dgemm = blas.dgemm
_dot = np.dot


# ----------------------------------------------------------------------------------------------
# private helpers


def _schur(A: np.ndarray, B: np.ndarray, D: np.ndarray):
    """A − B D⁻¹ Bᵀ for SPD D, or None when D is numerically singular.

    Float: Cholesky D = L Lᵀ, W = L⁻¹ Bᵀ, A − WᵀW (exactly symmetric for symmetric A).
    Object (AutoDiffXd): the singularity test runs on the values, then LDLᵀ solves.
    """
    if D.shape[0] == 0:
        return A.copy()
    if is_object(A, B, D):
        Dv = values(D)
        if cholesky_checked(np.ascontiguousarray(Dv)) is None:
            return None
        G = A - B @ solve_spd(D, B.T)
        return 0.5 * (G + G.T)
    c = cholesky_checked(D)
    if c is None:
        return None
    W = _dtrsm(1.0, c, B.T, lower=1)
    return A - W.T @ W


def _minv_rhs(M: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Float: (L⁻¹R, L) with M = L Lᵀ; object: (M⁻¹R, None)."""
    if is_object(M, R):
        if cholesky_checked(np.ascontiguousarray(values(M))) is None:
            raise NotPositiveDefiniteError(
                "M: expected a positive definite mass matrix (Cholesky failed)"
            )
        return solve_spd(M, R, name="M"), None
    L = cholesky(M, name="M")
    return _dtrsm(1.0, L, R, lower=1), L


def _gram(M: np.ndarray, A: np.ndarray) -> np.ndarray:
    """A M⁻¹ Aᵀ: float via L⁻¹Aᵀ (exactly symmetric), object via LDLᵀ (symmetrized)."""
    Y, L = _minv_rhs(M, A.T)
    if L is None:
        G = A @ Y
        return 0.5 * (G + G.T)
    return Y.T @ Y


def _rank_error(
    name: str, what: str, A: np.ndarray, expected: int, hint: str
) -> RankDeficiencyError:
    r = numerical_rank(values(A)) if A.size else 0
    got = f"numerical rank {r}" if r < expected else "an ill-conditioned matrix"
    return RankDeficiencyError(
        f"{name}: expected {what} of full rank {expected}, got {got}"
        f" (Cholesky pivot below PIVOT_RTOL={PIVOT_RTOL:g}); {hint}",
        rank=r,
        expected=expected,
    )


# ----------------------------------------------------------------------------------------------
# tree OSCM and the closed-chain OSCM


def tree_oscm(M, J) -> np.ndarray:
    """Tree operational space compliance matrix Γ_e = J M⁻¹ Jᵀ, Jain Eq. (5).

    Computed from the Cholesky factor M = L Lᵀ as Γ_e = YᵀY with Y = L⁻¹Jᵀ (no M⁻¹), so the
    result is symmetric by construction. Scalar-generic (float or AutoDiffXd object arrays).

    Args:
        M: joint-space mass matrix, shape (N, N), symmetric positive definite [kg, kg·m²].
        J: stacked end-effector Jacobian (linear rows first in each 6-row node block),
            shape (m, N) [m/rad or 1].

    Returns:
        Γ_e, shape (m, m) [1/kg, 1/(kg·m) or 1/(kg·m²) per block].

    Raises:
        ShapeError, NonFiniteError: bad shapes or entries.
        NotPositiveDefiniteError: M is not symmetric positive definite.
    """
    J = as_array("J", J, (None, None))
    N = J.shape[1]
    M = as_array("M", M, (N, N))
    return _gram(M, J)


def closed_chain_oscm(M, J_e, G_c) -> np.ndarray:
    """Closed-chain OSCM by the Schur complement, Jain Lemma 2, Eq. (10).

    Γ = Γ_e − J_e M⁻¹ G_cᵀ [G_c M⁻¹ G_cᵀ]⁻¹ G_c M⁻¹ J_eᵀ, the Schur complement of G_c M⁻¹ G_cᵀ in
    X = [J_e; G_c] M⁻¹ [J_eᵀ G_cᵀ] (Eq. 11). One Cholesky factor of M gives all blocks of X;
    a second one of G_c M⁻¹ G_cᵀ gives Γ = Γ_e − WᵀW (symmetric by construction). With n_c = 0
    (no closure constraints) Γ = Γ_e. Scalar-generic.

    Args:
        M: mass matrix of the tree system, shape (N, N), SPD.
        J_e: end-effector Jacobian, shape (m, N) (m = 6 n_e for n_e spatial nodes).
        G_c: closure-constraint matrix of G_c θ̇ = 0 (Eq. 6), shape (n_c, N), full row rank.

    Returns:
        Γ, shape (m, m), positive semidefinite (Lemma 3).

    Raises:
        ShapeError, NonFiniteError: bad shapes or entries.
        NotPositiveDefiniteError: M is not SPD.
        RankDeficiencyError: G_c does not have full row rank (G_c M⁻¹ G_cᵀ singular).
    """
    J_e = as_array("J_e", J_e, (None, None))
    m, N = J_e.shape
    M = as_array("M", M, (N, N))
    G_c = as_array("G_c", G_c, (None, N))
    X = _gram(M, np.concatenate((J_e, G_c), axis=0))
    G = _schur(X[:m, :m], X[:m, m:], X[m:, m:])
    if G is None:
        raise _rank_error(
            "G_c",
            "G_c M⁻¹ G_cᵀ",
            G_c,
            G_c.shape[0],
            "Jain Sec. 3 requires a full-row-rank closure-constraint matrix G_c",
        )
    return G


def loop_closure_oscm(Gamma_f, n_e: int, Q) -> np.ndarray:
    """Closed-chain OSCM by the Schur complement, Jain Lemma 6, Eq. (24).

    Γ = Γ_e − Γ_eb Qᵀ [Q Γ_b Qᵀ]⁻¹ Q Γ_ebᵀ, the Schur complement of Q Γ_b Qᵀ in
    X_l = diag(I, Q) Γ_f diag(I, Qᵀ) (Eq. 25), from the sub-blocks of the extended tree OSCM
    Γ_f = J_f M⁻¹ J_fᵀ of Eq. (22) (end-effector rows first, then the loop-closure nodes).
    Neither M⁻¹ nor a Jacobian is needed. Only Γ_e, Γ_eb and Γ_b (the first n_e rows and the
    last columns) are read; Γ_be = Γ_ebᵀ by symmetry of Γ_f. Float path: one Cholesky solve of
    Q Γ_b Qᵀ (LAPACK dposv) and one fused dgemm, symmetric to rounding; scalar-generic.

    Args:
        Gamma_f: extended tree OSCM, shape (n_e + n_b, n_e + n_b) with n_b = 6 × (number of
            closure nodes); symmetric positive semidefinite.
        n_e: number of end-effector ROWS of Gamma_f (e.g. 12 for two 6-D nodes), 0 < n_e.
        Q: loop-constraint matrix of Q V_b = 0 (Eq. 17), shape (n_c, n_b); n_c = 0 gives Γ_e.

    Returns:
        Γ, shape (n_e, n_e).

    Raises:
        ArgumentTypeError, ShapeError, NonFiniteError: bad n_e, shapes or entries.
        RankDeficiencyError: Q Γ_b Qᵀ is singular, i.e. G_c = Q J_b has no full row rank
            (names Q, with the rank found and the rank needed).
    """
    # Fast path for float arrays: wrong shapes or types raise inside it (numpy/f2py) and fall
    # through to the checked path, which names the argument. Its singularity test compares the
    # smallest and largest Cholesky pivots only (cheaper); whatever it rejects is re-decided by
    # the checked path with the full PIVOT_RTOL test. A NaN/inf in Q makes a pivot of Q Γ_b Qᵀ
    # NaN/inf (Gamma_f is finite), so Q needs no separate finiteness test here.
    try:
        if type(n_e) is int and n_e > 0 and all_finite(Gamma_f):
            T = _dot(Gamma_f[:, n_e:], Q.T)  # [Γ_eb Qᵀ; Γ_b Qᵀ]
            A = T[:n_e]
            S = _dot(Q, T[n_e:])  # Q Γ_b Qᵀ
            c, Z, info = _dposv(S, A.T)  # Z = (Q Γ_b Qᵀ)⁻¹ Q Γ_ebᵀ
            d = c.diagonal().tolist()
            # OpenBLAS's potrf lets NaN pivots through with info = 0, and min/max skip NaN.
            if info == 0 and math.isfinite(sum(d)) and min(d) > _PIVOT_RATIO * max(d):
                return _dgemm(-1.0, A.T, Z, 1.0, Gamma_f[:n_e, :n_e], 1)  # Γ_e − A Z
    except Exception:  # noqa: BLE001 - diagnosed below
        pass
    return _loop_closure_oscm_checked(Gamma_f, n_e, Q)


def _check_rows(name: str, n_e, n_f: int) -> int:
    if isinstance(n_e, bool) or not isinstance(n_e, (int, np.integer)):
        raise ArgumentTypeError(f"{name}: expected an int number of rows, got {type(n_e).__name__}")
    n_e = int(n_e)
    if not 0 < n_e <= n_f:
        raise ShapeError(f"{name}: expected 0 < {name} <= {n_f} (rows of Gamma_f), got {n_e}")
    return n_e


def _loop_closure_oscm_checked(Gamma_f, n_e, Q) -> np.ndarray:
    Gamma_f = as_array("Gamma_f", Gamma_f, (None, None))
    n_f = Gamma_f.shape[0]
    if Gamma_f.shape[1] != n_f:
        raise ShapeError(f"Gamma_f: expected a square matrix, got shape {Gamma_f.shape}")
    n_e = _check_rows("n_e", n_e, n_f)
    Q = as_array("Q", Q, (None, n_f - n_e))
    Ge = Gamma_f[:n_e, :n_e]
    if Q.shape[0] == 0:
        return Ge.copy()
    A = Gamma_f[:n_e, n_e:] @ Q.T
    S = Q @ Gamma_f[n_e:, n_e:] @ Q.T
    G = _schur(Ge, A, S)
    if G is None:
        rq = numerical_rank(values(Q))
        if rq < Q.shape[0]:
            raise RankDeficiencyError(
                f"Q: expected full row rank {Q.shape[0]} (independent loop constraints), got rank "
                f"{rq}",
                rank=rq,
                expected=Q.shape[0],
            )
        raise _rank_error(
            "Q",
            "Q Γ_b Qᵀ (= G_c M⁻¹ G_cᵀ, Jain Eq. 25)",
            S,
            Q.shape[0],
            "G_c = Q J_b must have full row rank: the closure nodes of Gamma_f "
            "cannot move along some constrained direction",
        )
    return G


def mixed_closure_oscm(Gamma_f, n_e: int, Q, J_e, J_b, M, G_n) -> np.ndarray:
    """Closed-chain OSCM with loop and non-loop constraints, Jain Eq. (30).

    Γ = Γ_e − [Γ_eb Qᵀ, J_e M⁻¹ G_nᵀ] Z⁻¹ [Γ_eb Qᵀ, J_e M⁻¹ G_nᵀ]ᵀ with
    Z = [[Q Γ_b Qᵀ, Q J_b M⁻¹ G_nᵀ], [G_n M⁻¹ J_bᵀ Qᵀ, G_n M⁻¹ G_nᵀ]] (Eq. 28), i.e. Lemma 2
    with G_c = [Q J_b; G_n] (Eq. 26). The loop blocks come from Γ_f; only the non-loop blocks
    use M (through its Cholesky factor). The transcription drops the M⁻¹ in the non-loop blocks
    of Eqs. (27)-(30) (erratum; dimensions require it). Scalar-generic.

    Args:
        Gamma_f: extended tree OSCM J_f M⁻¹ J_fᵀ, J_f = [J_e; J_b], shape (m + n_b, m + n_b).
        n_e: number of end-effector rows m of Gamma_f.
        Q: loop-constraint matrix, shape (n_l, n_b).
        J_e: end-effector Jacobian, shape (m, N).
        J_b: loop-closure node Jacobian, shape (n_b, N).
        M: mass matrix, shape (N, N), SPD.
        G_n: non-loop constraint matrix, shape (n_n, N).

    Returns:
        Γ, shape (m, m).

    Raises:
        ShapeError, NonFiniteError, NotPositiveDefiniteError: bad inputs.
        RankDeficiencyError: Z is singular (G_c = [Q J_b; G_n] has no full row rank).
    """
    Gamma_f = as_array("Gamma_f", Gamma_f, (None, None))
    n_f = Gamma_f.shape[0]
    if Gamma_f.shape[1] != n_f:
        raise ShapeError(f"Gamma_f: expected a square matrix, got shape {Gamma_f.shape}")
    n_e = _check_rows("n_e", n_e, n_f)
    n_b = n_f - n_e
    Q = as_array("Q", Q, (None, n_b))
    J_e = as_array("J_e", J_e, (n_e, None))
    N = J_e.shape[1]
    J_b = as_array("J_b", J_b, (n_b, N))
    M = as_array("M", M, (N, N))
    G_n = as_array("G_n", G_n, (None, N))
    Y, L = _minv_rhs(M, np.concatenate((J_e, J_b, G_n), axis=0).T)
    if L is None:  # object path: Y = M⁻¹ [J_eᵀ J_bᵀ G_nᵀ]
        Minv_Gn = Y[:, n_e + n_b :]
        JeMG = J_e @ Minv_Gn
        JbMG = J_b @ Minv_Gn
        GMG = G_n @ Minv_Gn
        GMG = 0.5 * (GMG + GMG.T)
    else:
        Ye, Yb, Yn = Y[:, :n_e], Y[:, n_e : n_e + n_b], Y[:, n_e + n_b :]
        JeMG, JbMG, GMG = Ye.T @ Yn, Yb.T @ Yn, Yn.T @ Yn
    QGb = Q @ Gamma_f[n_e:, n_e:] @ Q.T
    Z12 = Q @ JbMG
    Z = np.block([[0.5 * (QGb + QGb.T), Z12], [Z12.T, GMG]])
    B = np.concatenate((Gamma_f[:n_e, n_e:] @ Q.T, JeMG), axis=1)
    G = _schur(Gamma_f[:n_e, :n_e], B, Z)
    if G is None:
        raise _rank_error(
            "G_c = [Q J_b; G_n]",
            "Z (Jain Eq. 28)",
            Z,
            Z.shape[0],
            "loop and non-loop constraints must be independent (Jain Sec. 3)",
        )
    return G


def closed_chain_forward_dynamics(M, J_e, G_c, f_e, *, return_multipliers: bool = False):
    """Closed-chain forward dynamics θ̈ = M⁻¹{I − G_cᵀ[G_c M⁻¹ G_cᵀ]⁻¹ G_c M⁻¹} J_eᵀ f_e, Jain Lemma
    1, Eq. (8).

    Solves Eq. (7) M θ̈ − J_eᵀ f_e − G_cᵀ λ = 0, G_c θ̈ = 0 (system at rest, no joint torques or
    gravity, as assumed by Jain Sec. 2) with λ = −[G_c M⁻¹ G_cᵀ]⁻¹ G_c M⁻¹ J_eᵀ f_e.
    Scalar-generic.

    Args:
        M: mass matrix, shape (N, N), SPD.
        J_e: end-effector Jacobian, shape (m, N).
        G_c: closure-constraint matrix, shape (n_c, N), full row rank.
        f_e: stacked end-effector spatial forces (force then moment per node), shape (m,) [N, N·m].
        return_multipliers: also return λ.

    Returns:
        θ̈, shape (N,) [rad/s² or m/s²]; or (θ̈, λ) with λ shape (n_c,).

    Raises:
        RankDeficiencyError: G_c does not have full row rank.
    """
    J_e = as_array("J_e", J_e, (None, None))
    m, N = J_e.shape
    M = as_array("M", M, (N, N))
    G_c = as_array("G_c", G_c, (None, N))
    f_e = as_array("f_e", f_e, (m,))
    n_c = G_c.shape[0]
    u = J_e.T @ f_e
    Y, L = _minv_rhs(M, np.concatenate((u[:, None], G_c.T), axis=1))
    if L is None:
        Minv_u, Minv_G = Y[:, 0], Y[:, 1:]
        S = G_c @ Minv_G
        S = 0.5 * (S + S.T)
        rhs = G_c @ Minv_u
    else:
        yu, Yc = Y[:, 0], Y[:, 1:]
        S = Yc.T @ Yc
        rhs = Yc.T @ yu
    if n_c:
        if cholesky_checked(np.ascontiguousarray(values(S))) is None:
            raise _rank_error(
                "G_c",
                "G_c M⁻¹ G_cᵀ",
                G_c,
                n_c,
                "Jain Sec. 3 requires a full-row-rank closure-constraint matrix G_c",
            )
        lam = -solve_spd(S, rhs, name="G_c M⁻¹ G_cᵀ")
    else:
        lam = np.zeros(0, dtype=rhs.dtype)
    if L is None:
        qdd = Minv_u + Minv_G @ lam
    else:
        qdd = _dtrsm(1.0, L, (yu + Yc @ lam)[:, None], lower=1, trans_a=1)[:, 0]
    return (qdd, lam) if return_multipliers else qdd


# ----------------------------------------------------------------------------------------------
# single-arm operational space model (used by the Szewczyk per-arm impedance law)


class OperationalSpaceTerms(NamedTuple):
    """Operational-space model Λ ẍ + μ = F_cmd + F_ext of one arm (τ = Jᵀ F_cmd).

    Attributes:
        Lambda: operational space inertia Λ = (J M⁻¹ Jᵀ)⁻¹, shape (m, m).
        mu: operational bias μ = Λ (J M⁻¹ c − J̇q̇), shape (m,).
    """

    Lambda: np.ndarray
    mu: np.ndarray


def operational_space_terms(M, J, Jdot_qdot, c) -> OperationalSpaceTerms:
    """Operational-space inertia and bias of one arm, Jain Eqs. (4)-(5) (Λ^i, C^i of Szewczyk Eq.
    (9)).

    From M q̈ + c = τ + Jᵀ F_ext and ẍ = J q̈ + J̇q̇ (Jain Eqs. 2-4) with τ = Jᵀ F_cmd:
    ẍ = Γ (F_cmd + F_ext) − J M⁻¹ c + J̇q̇ with Γ = J M⁻¹ Jᵀ, hence exactly

        Λ ẍ + μ = F_cmd + F_ext,   Λ = Γ⁻¹,   μ = Λ (J M⁻¹ c − J̇q̇).

    Holds for a non-redundant arm (square J) and for a redundant one (m < N, then for
    τ = Jᵀ F_cmd with no extra null-space torque). Szewczyk's Eq. (9) is this relation with
    F_ext = −F^i (F^i: force of the effector on the object) and C^i = μ. Scalar-generic.

    Args:
        M: arm mass matrix, shape (N, N), SPD.
        J: task Jacobian, shape (m, N), full row rank (m ≤ N).
        Jdot_qdot: bias acceleration J̇q̇, shape (m,) [m/s², rad/s²].
        c: Coriolis, centrifugal and gravity torques (M q̈ + c = τ), shape (N,) [N·m].

    Returns:
        OperationalSpaceTerms(Lambda (m, m), mu (m,)).

    Raises:
        RankDeficiencyError: J has no full row rank (singular configuration).
    """
    J = as_array("J", J, (None, None))
    m, N = J.shape
    M = as_array("M", M, (N, N))
    Jdot_qdot = as_array("Jdot_qdot", Jdot_qdot, (m,))
    c = as_array("c", c, (N,))
    Y, L = _minv_rhs(M, np.concatenate((J.T, c[:, None]), axis=1))
    if L is None:
        Gam = J @ Y[:, :m]
        Gam = 0.5 * (Gam + Gam.T)
        JMc = J @ Y[:, m]
    else:
        YJ = Y[:, :m]
        Gam = YJ.T @ YJ
        JMc = YJ.T @ Y[:, m]
    try:
        Lam = osim(Gam, name="J M⁻¹ Jᵀ")
    except RankDeficiencyError as err:
        raise RankDeficiencyError(
            f"J: expected full row rank {m} (arm away from singularities), got J M⁻¹ Jᵀ of rank "
            f"{err.rank}, {m} needed",
            rank=err.rank,
            expected=m,
        ) from None
    return OperationalSpaceTerms(Lambda=Lam, mu=Lam @ (JMc - Jdot_qdot))
