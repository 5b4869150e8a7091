"""Null-space projectors and the commanded joint acceleration of Abdallah Eq. (21)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

from drake_coop.errors import ArgumentTypeError, RankDeficiencyError
from drake_coop.math._linalg import numerical_rank, solve_spd
from drake_coop.math._validate import as_array, as_scalar, values
from drake_coop.math.closed_chain import ClosedChain

__all__ = [
    "GRAM_PIVOT_RTOL",
    "Projector",
    "null_space_projector",
    "solve_gram",
    "JointAccelerationCommand",
    "commanded_joint_acceleration",
]

#: Ĵ counts as rank deficient (damping 0) when a Cholesky pivot of Ĵ W⁻¹ Ĵᵀ is below
#: GRAM_PIVOT_RTOL times its largest diagonal entry (roughly cond(Ĵ) > 1e6).
GRAM_PIVOT_RTOL = 1e-12


class Projector(NamedTuple):
    """Generalized inverse of Ĵ and the null-space projector N = I − Ĵ⁺Ĵ."""

    J_hat_pinv: np.ndarray  #: shape (n, r)
    N: np.ndarray  #: shape (n, n)


def null_space_projector(J_hat, *, weight=None, damping: float = 0.0) -> Projector:
    """Inverse Ĵ⁺ and null-space projector N = I − Ĵ⁺Ĵ of the closed-chain Jacobian, Abdallah Eq.
    (21).

    ``weight=None`` is the paper's orthogonal projector with the Moore–Penrose inverse
    Ĵ⁺ = Ĵᵀ(ĴĴᵀ)⁻¹ (N symmetric). ``weight=M`` (joint inertia) gives the dynamically consistent
    inverse Ĵ# = M⁻¹Ĵᵀ(ĴM⁻¹Ĵᵀ)⁻¹, so that ĴM⁻¹Nᵀ = 0 (null-space torques MN q̈ do not
    accelerate the task); it is computed with Cholesky solves, never an explicit inverse.
    ``damping`` λ > 0 replaces (·)⁻¹ by (· + λ²I)⁻¹ (damped least squares, approximate task);
    the default 0 is the exact paper law.

    Args:
        J_hat: Ĵ, shape (r, n), full row rank (when damping is 0).
        weight: None or a symmetric positive definite matrix, shape (n, n).
        damping: λ >= 0 [same units as Ĵ].

    Returns:
        :class:`Projector` (J_hat_pinv (n, r), N (n, n)).

    Raises:
        RankDeficiencyError: damping is 0 and Ĵ lacks full row rank (a Cholesky pivot of
            ĴW⁻¹Ĵᵀ below :data:`GRAM_PIVOT_RTOL` times its largest diagonal entry).
        NotPositiveDefiniteError: weight is not positive definite.
    """
    Jh = as_array("J_hat", J_hat, (None, None))
    r, n = Jh.shape
    lam = as_scalar("damping", damping, low=0.0)
    if weight is None:
        X = Jh.T
    else:
        X = solve_spd(as_array("weight", weight, (n, n)), Jh.T, name="weight")  # M⁻¹Ĵᵀ, (n, r)
    gram = Jh @ X
    if lam:
        gram = gram + (lam * lam) * np.eye(r)
    Jp = solve_gram(gram, X.T, Jh, check_rank=not lam).T
    return Projector(Jp, np.eye(n) - Jp @ Jh)


def solve_gram(gram: np.ndarray, B: np.ndarray, J: np.ndarray, *, check_rank: bool) -> np.ndarray:
    """Solves (Ĵ W⁻¹ Ĵᵀ) X = B by Cholesky; rank test on the Cholesky pivots (O(r), no SVD).

    Exactly rank-deficient Ĵ often survives Cholesky with a rounding-level pivot, so a pivot
    d_k <= GRAM_PIVOT_RTOL · max_k gram_kk also counts as rank deficiency.
    """
    generic = gram.dtype == object
    gv = values(gram) if generic else gram
    c, info = lapack.dpotrf(gv, lower=1, clean=0)
    if gv.shape[0]:
        d = c.diagonal()
        rank_ok = info == 0 and (
            not check_rank or d.min() ** 2 > GRAM_PIVOT_RTOL * gv.diagonal().max()
        )
    else:
        rank_ok = info == 0
    if not rank_ok:
        rank = numerical_rank(values(J))
        raise RankDeficiencyError(
            f"J_hat: expected full row rank {J.shape[0]}, got rank {rank}",
            rank=rank,
            expected=J.shape[0],
        )
    if generic or B.dtype == object:
        return solve_spd(gram, B, name="J_hat")
    x, _ = lapack.dpotrs(c, B, lower=1)
    return x


class JointAccelerationCommand(NamedTuple):
    """Result of :func:`commanded_joint_acceleration` (all arrays; nothing extra is computed)."""

    qdd: np.ndarray  #: q̈* = qdd_task + qdd_null, shape (n,) [rad/s²]
    qdd_task: np.ndarray  #: Ĵ⁺(Ĝÿ* + ĥ − Ĵ̇q̇), shape (n,)
    qdd_null: np.ndarray  #: N q̈*ns, shape (n,)
    J_hat_pinv: np.ndarray  #: shape (n, r)
    N: np.ndarray  #: shape (n, n)


def commanded_joint_acceleration(
    closed_chain: ClosedChain, qdot, ydd_des, qdd_ns, *, weight=None, damping: float = 0.0
) -> JointAccelerationCommand:
    """Commanded joint acceleration q̈* = Ĵ⁺(Ĝÿ* + ĥ − Ĵ̇q̇) + N q̈*ns, Abdallah Eq. (21).

    With damping 0 and full-row-rank Ĵ the result satisfies Ĵq̈* + Ĵ̇q̇ = Ĝÿ* + ĥ exactly.

    Args:
        closed_chain: :class:`ClosedChain` (Ĵ, Ĵ̇q̇, Ĝ, ĥ of Eq. 10).
        qdot: joint velocities q̇, shape (n,) [rad/s]. The velocity product enters through
            ``closed_chain.Jdot_qdot_hat`` (= E J̇q̇); q̇ is only checked against Ĵ's columns and
            may be None.
        ydd_des: commanded object acceleration ÿ*, shape (6,) [m/s², rad/s²].
        qdd_ns: secondary-task acceleration q̈*ns, shape (n,) [rad/s²].
        weight: None (orthogonal projector, the paper) or joint inertia M (dynamically
            consistent), see :func:`null_space_projector`.
        damping: damped-least-squares λ >= 0 (0 = exact).

    Returns:
        :class:`JointAccelerationCommand`.
    """
    if not isinstance(closed_chain, ClosedChain):
        raise ArgumentTypeError(
            f"closed_chain: expected ClosedChain, got {type(closed_chain).__name__}"
        )
    n = closed_chain.J_hat.shape[1]
    if qdot is not None:
        as_array("qdot", qdot, (n,))
    Jp, N = null_space_projector(closed_chain.J_hat, weight=weight, damping=damping)
    b = (
        closed_chain.G_hat @ as_array("ydd_des", ydd_des, (6,))
        + closed_chain.h_hat
        - closed_chain.Jdot_qdot_hat
    )
    qdd_task = Jp @ b
    qdd_null = N @ as_array("qdd_ns", qdd_ns, (n,))
    return JointAccelerationCommand(qdd_task + qdd_null, qdd_task, qdd_null, Jp, N)
