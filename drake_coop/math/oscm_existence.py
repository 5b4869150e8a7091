"""Squeeze forces and existence of the operational space inertia (OSIM), Jain Lemma 4.

For a closed-chain system with end-effector Jacobian J_e and closure constraint G_c, the
squeeze forces are the end-effector forces that cause no motion (θ̈ = 0 through Jain Eq. 8);
the OSIM Γ⁻¹ exists iff there are none, i.e. iff [J_e; G_c] has full row rank. Split out of
:mod:`drake_coop.math.operational_space`, which re-exports these names.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from drake_coop.errors import NotPositiveDefiniteError, RankDeficiencyError, ShapeError
from drake_coop.math._linalg import (
    RANK_RTOL,
    cholesky_checked,
    null_space,
    numerical_rank,
    solve_spd,
)
from drake_coop.math._validate import as_array, as_scalar, is_object, values

__all__ = ["OscmRankCondition", "SqueezeForces", "oscm_rank_condition", "osim", "squeeze_forces"]


# ----------------------------------------------------------------------------------------------
# Lemma 4: squeeze forces and existence of the OSIM


@dataclass(frozen=True)
class SqueezeForces:
    """Squeeze end-effector forces of a closed-chain system, Jain Lemma 4.

    Attributes:
        forces: orthonormal basis of the squeeze forces f_e = x, shape (m, dimension) [N, N·m].
        multipliers: the matching Lagrange multipliers λ = y with J_eᵀ x + G_cᵀ y = 0,
            shape (n_c, dimension); Eq. (7) produces exactly these λ, so θ̈ = 0.
        dimension: number of squeeze directions (dimension of the null space of [J_eᵀ G_cᵀ]).
    """

    forces: np.ndarray
    multipliers: np.ndarray
    dimension: int


@dataclass(frozen=True)
class OscmRankCondition:
    """Lemma 4 test: Γ ≻ 0 iff [J_e; G_c] has full row rank.

    Attributes:
        rank: numerical rank of [J_e; G_c].
        expected: m + n_c, the number of rows.
        ok: rank == expected (Γ positive definite, the OSIM exists).
    """

    rank: int
    expected: int
    ok: bool

    @property
    def squeeze_dimension(self) -> int:
        """Number of squeeze directions, expected − rank (G_c of full row rank)."""
        return self.expected - self.rank


def _two_jacobians(J_e, G_c):
    J_e = as_array("J_e", J_e, (None, None))
    G_c = as_array("G_c", G_c, (None, J_e.shape[1]))
    return values(J_e), values(G_c)


def oscm_rank_condition(J_e, G_c, *, rtol: float = RANK_RTOL) -> OscmRankCondition:
    """Positive definiteness of the closed-chain OSCM, Jain Lemma 4.

    Γ ≻ 0 ⇔ [J_e; G_c] has full row rank (rank decided by SVD with ``rtol``, see
    :func:`drake_coop.math._linalg.numerical_rank`). For the tree case pass G_c with 0 rows.

    Args:
        J_e: end-effector Jacobian, shape (m, N).
        G_c: closure-constraint matrix, shape (n_c, N).
        rtol: relative singular-value threshold.

    Returns:
        OscmRankCondition(rank, expected = m + n_c, ok).
    """
    Je, Gc = _two_jacobians(J_e, G_c)
    A = np.concatenate((Je, Gc), axis=0)
    r = numerical_rank(A, rtol) if A.size else 0
    return OscmRankCondition(rank=r, expected=A.shape[0], ok=r == A.shape[0])


def squeeze_forces(J_e, G_c, *, rtol: float = RANK_RTOL) -> SqueezeForces:
    """Squeeze end-effector forces, Jain Lemma 4.

    The null space of [J_eᵀ G_cᵀ] (shape N × (m + n_c)) holds the pairs (x, y) with
    J_eᵀ x = −G_cᵀ y; f_e = x then gives θ̈ = 0 through Eq. (8). The x parts are returned
    orthonormalized (QR) with the y parts transformed alike, so J_eᵀ X + G_cᵀ Y = 0 still holds.

    Args:
        J_e: end-effector Jacobian, shape (m, N).
        G_c: closure-constraint matrix, shape (n_c, N), full row rank (0 rows: tree squeezes).
        rtol: relative singular-value threshold of the null-space computation.

    Returns:
        SqueezeForces(forces (m, d), multipliers (n_c, d), dimension d).

    Raises:
        RankDeficiencyError: G_c does not have full row rank.
    """
    Je, Gc = _two_jacobians(J_e, G_c)
    m, n_c = Je.shape[0], Gc.shape[0]
    if n_c:
        rc = numerical_rank(Gc, rtol)
        if rc < n_c:
            raise RankDeficiencyError(
                f"G_c: expected full row rank {n_c}, got rank {rc}", rank=rc, expected=n_c
            )
    Z = null_space(np.concatenate((Je, Gc), axis=0).T, rtol)
    d = Z.shape[1]
    if d == 0:
        return SqueezeForces(np.zeros((m, 0)), np.zeros((n_c, 0)), 0)
    Qx, R = np.linalg.qr(Z[:m])
    # R is invertible: x = 0 forces G_cᵀ y = 0, hence y = 0, for full-row-rank G_c.
    Y = np.linalg.solve(R.T, Z[m:].T).T
    return SqueezeForces(forces=Qx, multipliers=Y, dimension=d)


def osim(Gamma, *, scale: float | None = None, name: str = "Gamma") -> np.ndarray:
    """Operational space inertia matrix Λ = Γ⁻¹ (exists iff Γ ≻ 0), Jain Lemma 4.

    Float: Cholesky of Γ, then Γ⁻¹ from the factor (symmetrized); object arrays: LDLᵀ solves.
    Γ is singular when a Cholesky pivot d_i² ≤ RANK_RTOL·m·Γ_ii or a diagonal entry
    Γ_ii ≤ RANK_RTOL·m·max(max_j Γ_jj, scale) — the threshold of :func:`numerical_rank`, since Γ
    from a closed chain carries rounding noise of order cond(G_c M⁻¹ G_cᵀ)·ε·‖Γ_e‖ in its
    null directions. No eigendecomposition unless Γ is singular; then the error reports the
    numerical rank (eigenvalues ≤ RANK_RTOL·m·max(λ_max, scale) count as zero) and the number
    of squeeze directions m − rank.

    Γ alone carries no absolute scale: a Γ that is zero to rounding in every direction (e.g.
    a 1×1 Γ of a hand row the closure fixes) looks positive definite. Pass ``scale`` (e.g. the
    largest diagonal entry of the tree OSCM Γ_e) to make such directions count as zero.

    Args:
        Gamma: OSCM, shape (m, m), symmetric positive semidefinite [1/kg, ...]; only its lower
            triangle is read.
        scale: optional compliance scale [same units as Gamma], see above.
        name: argument name used in error messages.

    Returns:
        Λ, shape (m, m) [kg, ...].

    Raises:
        RankDeficiencyError: Γ is singular (rank found vs. m needed, squeeze directions).
        NotPositiveDefiniteError: Γ is of full rank but indefinite, or not symmetric.
    """
    G = as_array(name, Gamma, (None, None))
    m = G.shape[0]
    if G.shape[1] != m:
        raise ShapeError(f"{name}: expected a square matrix, got shape {G.shape}")
    if m == 0:
        return np.zeros((0, 0))
    ref = 0.0 if scale is None else as_scalar("scale", scale, low=0.0)
    Gv = np.ascontiguousarray(values(G))
    c = cholesky_checked(Gv, ref, RANK_RTOL * m)
    if c is None:
        w = np.linalg.eigvalsh(np.tril(Gv) + np.tril(Gv, -1).T)
        # Scale from the largest eigenvalue: with none positive, Γ is zero to rounding (rank 0).
        top = max(float(w[-1]), ref)
        tol = RANK_RTOL * m * top if top > 0.0 else np.inf
        if w[0] < -tol:
            raise NotPositiveDefiniteError(
                f"{name}: expected a positive semidefinite OSCM, got smallest eigenvalue {w[0]:.6g}"
            )
        r = int(np.count_nonzero(w > tol))
        if r == m:
            raise NotPositiveDefiniteError(
                f"{name}: expected a numerically positive definite OSCM, Cholesky failed "
                f"(smallest eigenvalue {w[0]:.6g}, largest {w[-1]:.6g})"
            )
        raise RankDeficiencyError(
            f"{name}: the OSIM {name}⁻¹ does not exist: {name} has rank {r}, {m} needed "
            f"({m - r} squeeze direction{'s' if m - r != 1 else ''}; Jain Lemma 4: "
            f"[J_e; G_c] lacks full row rank)",
            rank=r,
            expected=m,
        )
    if is_object(G):
        Lam = solve_spd(G, np.eye(m, dtype=object), name=name)
    else:
        Lam, _ = lapack.dpotrs(c, np.eye(m), lower=1)
    return 0.5 * (Lam + Lam.T)
