"""Closed-chain task definition, Abdallah Sec. III-C and IV.

The primary task controls ż = Sẏ, p of the six object DOFs. The free DOFs μ (ÿ = S⁺z̈ + S⊥μ,
Eq. 6) are eliminated from the contact constraints Jq̈ + J̇q̇ = Gÿ + h (Eq. 5) by a full-row-rank
annihilator E with E·G·S⊥ = 0 (Eq. 8), giving the closed-chain transformation
Ĵq̈ + Ĵ̇q̇ = Ĝÿ + ĥ (Eqs. 10–11).

Errata applied (see the papers' README):

- Sec. IV: position-only is S = [I₃ 0], S⁺ = [I₃; 0], S⊥ = [0; I₃]; orientation-only is
  S = [0 I₃], S⁺ = [0; I₃], S⊥ = [I₃; 0] (the transcription mixes them up).
- Sec. IV: for full pose, E = I_m with m = 6n (hands) or 3n (fingers), not "I₆".

E has m − (6 − p) rows (6n + p − 6 for hands, 3n + p − 6 for fingers). E is not unique; the
control law of Eq. (21) depends only on its row space (for full-row-rank Ĵ), so any E with the
right row space gives the same q̈*.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from drake_coop.errors import (
    ConfigError,
    GeometryError,
    RankDeficiencyError,
    ShapeError,
    UnknownNameError,
)
from drake_coop.math._linalg import RANK_RTOL, cross, numerical_rank, right_pinv, skew, solve_spd
from drake_coop.math._validate import as_array, as_points, values, zeros_like
from drake_coop.math.grasp import ContactKind

__all__ = [
    "TASK_NAMES",
    "COLLINEAR_RTOL",
    "RENUMBER_RTOL",
    "TaskSelection",
    "ClosedChain",
    "selection_matrix",
    "task_selection",
    "annihilator",
    "explicit_annihilator",
    "closed_chain_quantities",
]

#: Valid task names (Abdallah Sec. IV): full pose, position-only, orientation-only.
TASK_NAMES = ("pose", "position", "orientation")

#: Three finger contacts count as collinear when |(p₂−p₁)×(p₃−p₁)| <= COLLINEAR_RTOL · (longest
#: side)², i.e. when the sine of the triangle's largest angle deficit is below ~1e-6.
COLLINEAR_RTOL = 1e-6

#: Eq. (12) keeps the caller's contacts 1, 2 unless |r₁×r₂| < RENUMBER_RTOL · max_{i<j} |r_i×r_j|.
RENUMBER_RTOL = 0.1


def _task_name(task) -> str:
    if not isinstance(task, str) or task not in TASK_NAMES:
        raise UnknownNameError(
            f"task: expected one of {', '.join(map(repr, TASK_NAMES))}, got {task!r}"
        )
    return task


def selection_matrix(task: str) -> np.ndarray:
    """Selection matrix S of ż = Sẏ, Abdallah Sec. III-C / IV (with the Sec. IV erratum).

    Args:
        task: "pose" (S = I₆), "position" (S = [I₃ 0]) or "orientation" (S = [0 I₃]).

    Returns:
        S, shape (p, 6) with p = 6, 3, 3.

    Raises:
        UnknownNameError: unknown ``task``.
    """
    name = _task_name(task)
    eye = np.eye(6)
    return {"pose": eye, "position": eye[:3], "orientation": eye[3:]}[name].copy()


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class TaskSelection:
    """Selected object DOFs of the primary task, Abdallah Eq. (6).

    Attributes:
        S: selection matrix, shape (p, 6), full row rank.
        S_pinv: pseudo-inverse S⁺, shape (6, p).
        S_perp: orthonormal basis S⊥ of the null space of S, shape (6, 6 − p).
        p: number of selected DOFs.
        range_projector: S⁺S, shape (6, 6) (orthogonal projector onto the selected DOFs).
        name: the task name for named tasks, else None.
    """

    S: np.ndarray
    S_pinv: np.ndarray
    S_perp: np.ndarray
    p: int
    range_projector: np.ndarray
    name: str | None = None


@functools.cache
def _named_selection(name: str) -> TaskSelection:
    S = selection_matrix(name)
    eye = np.eye(6)
    S_perp = {"pose": np.zeros((6, 0)), "position": eye[:, 3:], "orientation": eye[:, :3]}[name]
    return TaskSelection(
        _readonly(S), _readonly(S.T), _readonly(S_perp), S.shape[0], _readonly(S.T @ S), name
    )


def task_selection(task_or_S) -> TaskSelection:
    """Task selection (S, S⁺, S⊥, p) from a task name or a selection matrix, Abdallah Eq. (6).

    Args:
        task_or_S: "pose", "position", "orientation", a :class:`TaskSelection` (returned as
            is), or any full-row-rank array of shape (p, 6), 1 <= p <= 6 (rank decided with
            ``RANK_RTOL``).

    Returns:
        The :class:`TaskSelection` (read-only float arrays).

    Raises:
        UnknownNameError: unknown task name.
        ShapeError, NonFiniteError: bad array.
        RankDeficiencyError: S does not have full row rank.
    """
    if isinstance(task_or_S, TaskSelection):
        return task_or_S
    if isinstance(task_or_S, str):
        return _named_selection(_task_name(task_or_S))
    S = values(as_array("S", task_or_S, (None, 6))).astype(float)
    p = S.shape[0]
    if not 1 <= p <= 6:
        raise ShapeError(f"S: expected shape (p, 6) with 1 <= p <= 6, got {S.shape}")
    rank = numerical_rank(S)
    if rank < p:
        raise RankDeficiencyError(
            f"S: expected full row rank {p}, got rank {rank}", rank=rank, expected=p
        )
    _, _, vt = np.linalg.svd(S)
    S_pinv = right_pinv(S, name="S")
    return TaskSelection(
        _readonly(S), _readonly(S_pinv), _readonly(vt[p:].T), p, _readonly(S_pinv @ S), None
    )


def annihilator(G, S) -> np.ndarray:
    """Numeric annihilator E of G·S⊥ (E·G·S⊥ = 0, full row rank), Abdallah Eq. (8).

    The rows of E are an orthonormal basis of the left null space of A = G·S⊥, found by SVD of
    the float values. G·S⊥ must have full column rank 6 − p: its smallest singular value must
    exceed ``RANK_RTOL · max(A.shape) · σ_max`` (RANK_RTOL = 1e-10).

    AutoDiffXd: with E₀ the float basis, the result is E = E₀ (I − A (AᵀA)⁻¹ Aᵀ) with A
    evaluated on the AutoDiffXd entries. Its value equals E₀ (E₀A = 0) and E·A = 0 holds
    identically, so the derivatives of E are those of a valid annihilator; since the control
    law depends only on E's row space, derivatives of Ĵ⁺, N and q̈* come out right.

    Args:
        G: grasp matrix, shape (m, 6).
        S: task name, selection matrix (p, 6) or :class:`TaskSelection`.

    Returns:
        E, shape (m − (6 − p), m); the identity I_m for full pose.

    Raises:
        RankDeficiencyError: G·S⊥ lacks full column rank (e.g. finger contacts all on one line
            through the reference point with a position-only task).
    """
    Ga = as_array("G", G, (None, 6))
    sel = task_selection(S)
    m, k = Ga.shape[0], 6 - sel.p
    if k == 0:
        return np.eye(m)
    A = Ga @ sel.S_perp
    U, s, _ = np.linalg.svd(values(A).astype(float), full_matrices=True)
    rank = 0 if s[0] == 0.0 else int(np.count_nonzero(s > RANK_RTOL * max(m, k) * s[0]))
    if rank < k:
        raise RankDeficiencyError(
            f"G·S_perp: expected full column rank {k} (the contacts must determine the free object "
            f"DOFs), got rank {rank}; e.g. finger contacts on one line through the reference point "
            "cannot fix a position-only task",
            rank=rank,
            expected=k,
        )
    E0 = U[:, k:].T.copy()
    if A.dtype != object:
        return E0
    X = solve_spd(A.T @ A, A.T, name="G·S_perp")
    return E0 - (E0 @ A) @ X


def _blocks(rows, like: np.ndarray) -> np.ndarray:
    """Assembles a block matrix from rows of 3×3 blocks (None = zero), keeping object dtype."""
    out = zeros_like((3 * len(rows), 3 * len(rows[0])), like)
    for bi, row in enumerate(rows):
        for bj, blk in enumerate(row):
            if blk is not None:
                out[3 * bi : 3 * bi + 3, 3 * bj : 3 * bj + 3] = blk
    return out


def _alpha_beta_gamma(r1, r2, r3):
    # Eq. (12) by Gram (pure arithmetic): with n = r1×r2, |n|² = |r1|²|r2|² − (r1·r2)².
    nvec = cross(r1, r2)
    n2 = nvec @ nvec
    a11, a22, a12 = r1 @ r1, r2 @ r2, r1 @ r2
    b1, b2 = r3 @ r1, r3 @ r2
    alpha = (b1 * a22 - b2 * a12) / n2
    beta = (b2 * a11 - b1 * a12) / n2
    gamma = (r3 @ nvec) / n2
    return alpha, beta, gamma


def _three_finger_position(r: np.ndarray) -> np.ndarray:
    rv = values(r).astype(float)
    sides = [rv[1] - rv[0], rv[2] - rv[0], rv[2] - rv[1]]
    longest2 = max(float(d @ d) for d in sides)
    area = float(np.linalg.norm(cross(sides[0], sides[1])))
    if longest2 == 0.0 or area <= COLLINEAR_RTOL * longest2:
        raise GeometryError(
            "contact_points: the three finger contacts are collinear (Abdallah Eq. 12 needs a "
            f"non-degenerate triangle), got |(p2-p1)x(p3-p1)| = {area:.3g} m² for sides up to "
            f"{np.sqrt(longest2):.3g} m"
        )
    crosses = {
        (i, j): float(np.linalg.norm(cross(rv[i], rv[j]))) for i, j in ((0, 1), (0, 2), (1, 2))
    }
    best = max(crosses, key=lambda pair: crosses[pair])
    first, second = (0, 1) if crosses[(0, 1)] >= RENUMBER_RTOL * crosses[best] else best
    order = (first, second, 3 - first - second)
    r1, r2, r3 = r[order[0]], r[order[1]], r[order[2]]
    alpha, beta, gamma = _alpha_beta_gamma(r1, r2, r3)
    eye = np.eye(3)
    Ep = _blocks([[None, None, None], [None, None, None]], r)
    Ep[0, 0:3] = r1
    Ep[1, 3:6] = r2
    Ep[2, 0:3] = r2
    Ep[2, 3:6] = r1
    Ep[3:6, 0:3] = alpha * eye - gamma * skew(r2)
    Ep[3:6, 3:6] = beta * eye + gamma * skew(r1)
    Ep[3:6, 6:9] = -eye
    # Column blocks of Ep follow the renumbered contacts; put them back in the caller's order.
    E = zeros_like((6, 9), r)
    for pos, contact in enumerate(order):
        E[:, 3 * contact : 3 * contact + 3] = Ep[:, 3 * pos : 3 * pos + 3]
    return E


def explicit_annihilator(contact_points, grasp: str, task) -> np.ndarray:
    """Closed-form annihilator E of G·S⊥, Abdallah Sec. IV (cases A–D, Eqs. 12–13).

    Supported: full pose for any grasp and n (E = I_m, erratum: the paper prints I₆); two hands
    orientation-only (A) and position-only (B); three fingers orientation-only (C) and
    position-only (D, Eqs. 12–13). For D the contacts are renumbered when r₁ × r₂ ≈ 0 (see
    :data:`RENUMBER_RTOL`); E's column blocks are then permuted back to the caller's contact
    order. Pure arithmetic, so AutoDiffXd contact points propagate derivatives.

    Args:
        contact_points: r_i, shape (n, 3) [m].
        grasp: "hand" or "point" ("finger"), see :class:`~drake_coop.math.grasp.ContactKind`.
        task: "pose", "position", "orientation", or a named :class:`TaskSelection`.

    Returns:
        E, shape (m − (6 − p), m) with m = 6n (hands) or 3n (fingers).

    Raises:
        UnknownNameError: unknown grasp or task.
        ConfigError: no closed form for this combination (use :func:`annihilator`).
        GeometryError: three collinear finger contacts (case D).
    """
    kind = ContactKind.parse(grasp)
    k = kind.rows
    if isinstance(task, TaskSelection):
        if task.name is None:
            raise ConfigError(
                "task: explicit_annihilator needs a named task ('pose', 'position', "
                "'orientation'), got a custom selection matrix; use annihilator(G, S)"
            )
        task = task.name
    elif not isinstance(task, str):
        raise ConfigError(
            f"task: explicit_annihilator needs a task name ('pose', 'position', 'orientation'), "
            f"got {type(task).__name__}; for a selection matrix use annihilator(G, S)"
        )
    name = _task_name(task)
    r = as_points("contact_points", contact_points)
    n = r.shape[0]
    if name == "pose":
        return np.eye(k * n)
    eye = np.eye(3)
    if kind is ContactKind.HAND and n == 2:
        if name == "orientation":
            return _blocks(
                [[eye, None, -eye, None], [None, eye, None, None], [None, None, None, eye]], r
            )
        return _blocks(
            [[eye, skew(r[0]), None, None], [None, None, eye, skew(r[1])], [None, eye, None, -eye]],
            r,
        )
    if kind is ContactKind.POINT and n == 3:
        if name == "orientation":
            return _blocks([[eye, -eye, None], [eye, None, -eye]], r)
        return _three_finger_position(r)
    raise ConfigError(
        f"explicit_annihilator: no closed form for grasp={grasp!r} with n={n} contacts and "
        f"task={name!r} "
        "(Abdallah Sec. IV covers full pose, two hands and three fingers); use annihilator(G, S)"
    )


@dataclass(frozen=True, eq=False)
class ClosedChain:
    """Closed-chain quantities of Ĵq̈ + Ĵ̇q̇ = Ĝÿ + ĥ, Abdallah Eqs. (10)–(11).

    Attributes:
        J_hat: Ĵ = E J, shape (r, nq).
        Jdot_qdot_hat: Ĵ̇q̇ = E J̇ q̇, shape (r,).
        G_hat: Ĝ = E G S⁺ S, shape (r, 6).
        h_hat: ĥ = E h, shape (r,).
    """

    J_hat: np.ndarray
    Jdot_qdot_hat: np.ndarray
    G_hat: np.ndarray
    h_hat: np.ndarray


def closed_chain_quantities(E, J, Jdot_qdot, G, S, h) -> ClosedChain:
    """Closed-chain Jacobian Ĵ = EJ, Ĵ̇q̇ = EJ̇q̇, Ĝ = EGS⁺S and ĥ = Eh, Abdallah Eq. (10).

    Args:
        E: annihilator of G·S⊥, shape (r, m).
        J: stacked contact Jacobians (rows like G), shape (m, nq).
        Jdot_qdot: J̇q̇, shape (m,) [m/s², rad/s²].
        G: grasp matrix, shape (m, 6).
        S: task name, selection matrix (p, 6) or :class:`TaskSelection`.
        h: velocity-product term, shape (m,) [m/s², rad/s²].

    Returns:
        :class:`ClosedChain`.
    """
    Ea = as_array("E", E, (None, None))
    m = Ea.shape[1]
    Ja = as_array("J", J, (m, None))
    jd = as_array("Jdot_qdot", Jdot_qdot, (m,))
    Ga = as_array("G", G, (m, 6))
    ha = as_array("h", h, (m,))
    sel = task_selection(S)
    G_hat = Ea @ Ga if sel.p == 6 else Ea @ (Ga @ sel.range_projector)
    return ClosedChain(Ea @ Ja, Ea @ jd, G_hat, Ea @ ha)
