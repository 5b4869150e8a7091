"""Stability conditions of distributed impedance control (Szewczyk Sec. 3 and 5.1).

Implements the hyperstability conditions of the force loops (Eqs. 23-25), a numerical strict
real-positiveness check of h^v(p) (Eq. 23), the closed-form planar stiffness condition of the
transport grasp (Eq. 44) and the general numeric form of the position-stiffness condition
(Eq. 21): positive definiteness of the Hessian of the potential Q of Eq. (16).

A violated condition is a result, not an error: every check returns a :class:`StabilityResult`
whose ``margin`` is positive when the condition holds and negative when it is violated (each
function documents its normalization). Errors are reserved for unusable input (non-numeric,
NaN/inf, impossible geometry).

Errata of the transcription (evidence in tests/math/test_stability.py):

- Eq. (16): with the printed definitions −ΔX = X − X̃ the force and gravity terms of Q have the
  wrong sign and Eq. (17) does not follow; Q is the potential energy, and (17) holds, with
  ΔX = X − X̃ (likewise π ΔX and ΔX^G).
- Eq. (43) as printed, πK > πK*, is never satisfied strictly (πK − πK* = η/(2r)·[[1, 1, 0],
  [1, 1, 0], [0, 0, 0]] is only semidefinite). The printed πK* is itself the Hessian of Q in the
  π coordinates, and Eq. (44) is exactly πK* ≻ 0 (given k_x¹ + k_x² > 0, which the paper's
  positive stiffnesses imply).
- Table II, row F_y² (m 40-60, b = 85, k = 5400, k_F = 6·10⁻³) violates Eq. (25) by a factor
  10-15: b(b + 1/k_F) = 2.14·10⁴ against m k = 2.16·10⁵-3.24·10⁵ (reported as is).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drake_coop.errors import (
    ArgumentTypeError,
    ConfigError,
    GeometryError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math._linalg import numerical_rank
from drake_coop.math._validate import as_array, as_scalar
from drake_coop.math.distributed import (
    check_internal_forces,
    grasp_map,
    grasp_map_null_space,
    right_inverse,
)
from drake_coop.math.distributed_spatial import hand_grasp_map

__all__ = [
    "StabilityResult",
    "force_loop_conditions",
    "hand_stiffness_condition",
    "planar_stiffness_condition",
    "position_stiffness_condition",
    "spr_check",
]


@dataclass(frozen=True)
class StabilityResult:
    """Outcome of one stability condition.

    Attributes:
        condition: which condition, e.g. "Szewczyk Eq. (25)".
        ok: True when the condition holds.
        margin: dimensionless; > 0 when satisfied, < 0 (or 0 on the boundary) when violated.
            The normalization is documented by the function that returns the result.
        details: the quantities behind the decision (names as in the paper).
    """

    condition: str
    ok: bool
    margin: float
    details: Mapping[str, Any] = field(default_factory=dict)


def _real(name: str, x) -> float:
    if isinstance(x, (bool, np.bool_, str, bytes)):
        raise ArgumentTypeError(f"{name}: expected a real number, got {type(x).__name__}")
    return as_scalar(name, x)


# ----------------------------------------------------------------------------------------------
# force loops, Eqs. (23)-(25)


def force_loop_conditions(m, b, k, k_f) -> StabilityResult:
    """Hyperstability conditions of one force-controlled component, Szewczyk Eqs. (24)-(25).

    (24): k_F > 0, k > 0, b > 0, m > 0; (25): b (b + 1/k_F) > m k. Together they make the
    forward block h^v(p) of Eq. (23) strictly positive real (see :func:`spr_check`).

    Margin: (b(b + 1/k_F) − m k) / (b(b + 1/k_F) + m k) ∈ (−1, 1) when (24) holds (relative
    excess of Eq. 25); −1 when (24) is violated. Non-positive gains are a failing result, not an
    error; non-numeric or non-finite input raises.

    Args:
        m: target mass m^v [kg].
        b: target damping b^v [N·s/m].
        k: target stiffness k^v [N/m].
        k_f: force-loop gain k_F^v [m/(s·N)].

    Returns:
        StabilityResult(condition "Szewczyk Eqs. (24)-(25)", details: eq24, violated (names
        of the non-positive parameters), eq25_lhs, eq25_rhs, eq25_ratio = lhs/rhs).

    Raises:
        ArgumentTypeError: a parameter is not a real number.
        NonFiniteError: a parameter is NaN or infinite.
    """
    vals = {"m": _real("m", m), "b": _real("b", b), "k": _real("k", k), "k_f": _real("k_f", k_f)}
    violated = tuple(name for name, v in vals.items() if not v > 0.0)
    mv, bv, kv, kf = vals["m"], vals["b"], vals["k"], vals["k_f"]
    details: dict[str, Any] = {"eq24": not violated, "violated": violated}
    if violated:
        details.update(eq25_lhs=None, eq25_rhs=None, eq25_ratio=None)
        return StabilityResult("Szewczyk Eqs. (24)-(25)", False, -1.0, details)
    lhs, rhs = bv * (bv + 1.0 / kf), mv * kv
    details.update(eq25_lhs=lhs, eq25_rhs=rhs, eq25_ratio=lhs / rhs)
    margin = (lhs - rhs) / (lhs + rhs)
    return StabilityResult("Szewczyk Eqs. (24)-(25)", lhs > rhs, margin, details)


def spr_check(m, b, k, k_f, omegas=None) -> StabilityResult:
    """Strict real positiveness of h^v(p) = (m p² + b p + k)/((b k_F + 1) p + k k_F), Szewczyk Eq.
    (23).

    Numerical cross-check of Eqs. (24)-(25). With d1 = b k_F + 1, d0 = k k_F and
    Δ = b d1 − m d0 = k_F (b (b + 1/k_F) − m k):

        Re h(jω) = (k d0 + ω² Δ) / (d0² + d1² ω²),   Re h(0) = 1/k_F,   Re h(j∞) = Δ/d1².

    Given (24), d0, d1 > 0, the pole −d0/d1 is stable, h(0) > 0 and the improper part has the
    positive residue m/d1 at infinity; the numerator k d0 + ω² Δ is then positive for every
    ω ∈ [0, ∞], limit included, iff Δ > 0, i.e. iff b (b + 1/k_F) > m k: Eq. (25). (For Δ < 0,
    Re h(jω) < 0 above ω* = k √(k_F/−Δ); for Δ = 0, Re h(j∞) = 0, not strict.) For m > 0 this
    check therefore agrees with :func:`force_loop_conditions`; with m ≤ 0 it judges h only
    (e.g. m, b, k all negative with b < −1/k_F can give an SPR h that violates Eq. 24).

    Checked: finite pole in Re p < 0 (d1 ≠ 0, d0/d1 > 0), residue m/d1 > 0 at infinity,
    Re h(jω) > 0 on the grid and in the limits ω → 0 and ω → ∞ (exact formulas above).

    Margin: k_F · min(Re h(jω)) over the grid and both limits (= 1 at ω = 0), or −1 when h has
    a pole in Re p ≥ 0, is undefined, or has a non-positive residue at infinity.

    Args:
        m, b, k, k_f: as in :func:`force_loop_conditions`.
        omegas: frequency grid [rad/s], shape (n,), ω ≥ 0; default 801 log-spaced points over
            [10⁻⁴, 10⁴] × the characteristic frequencies √(k/m) and d0/d1.

    Returns:
        StabilityResult(condition "Szewczyk Eq. (23) SPR", details: pole, residue_inf, re_0,
        re_inf, re_min, omega_min (argmin on the grid), grid_ok).
    """
    mv, bv, kv, kf = _real("m", m), _real("b", b), _real("k", k), _real("k_f", k_f)
    d1, d0 = bv * kf + 1.0, kv * kf
    delta = bv * d1 - mv * d0
    cond = "Szewczyk Eq. (23) SPR"
    details: dict[str, Any] = {"d1": d1, "d0": d0, "delta": delta}
    if d1 == 0.0:
        details["reason"] = "b k_F + 1 = 0: no finite pole, double pole at infinity"
        return StabilityResult(cond, False, -1.0, details)
    pole = -d0 / d1
    residue = mv / d1
    details.update(pole=pole, residue_inf=residue)
    if not pole < 0.0:
        details["reason"] = "pole of h in Re p >= 0"
        return StabilityResult(cond, False, -1.0, details)
    if not residue > 0.0:
        details["reason"] = "non-positive residue m/(b k_F + 1) of the pole at infinity"
        return StabilityResult(cond, False, -1.0, details)
    if omegas is None:
        scales = [d0 / d1] + ([math.sqrt(abs(kv / mv))] if kv != 0.0 else [])
        w = np.logspace(math.log10(min(scales)) - 4.0, math.log10(max(scales)) + 4.0, 801)
    else:
        w = as_array("omegas", omegas, (None,))
        if w.size == 0 or not np.all(w >= 0.0):
            raise ConfigError(f"omegas: expected a non-empty grid of frequencies >= 0, got {w!r}")
    w2 = w * w
    re = (kv * d0 + w2 * delta) / (d0 * d0 + d1 * d1 * w2)
    re_0, re_inf = kv / d0, delta / (d1 * d1)
    i_min = int(np.argmin(re))
    details.update(
        re_0=re_0,
        re_inf=re_inf,
        re_min=float(re[i_min]),
        omega_min=float(w[i_min]),
        grid_ok=bool(np.all(re > 0.0)),
    )
    low = min(float(re[i_min]), re_0, re_inf)
    ok = details["grid_ok"] and re_0 > 0.0 and re_inf > 0.0
    return StabilityResult(cond, ok, kf * low, details)


# ----------------------------------------------------------------------------------------------
# position stiffness, Eqs. (16)-(21), (42)-(44)


def planar_stiffness_condition(k1x, k2x, k2y, eta, r) -> StabilityResult:
    """Stiffness condition of the planar two-contact transport grasp, Szewczyk Eq. (44).

    k_x¹ k_x² / (k_x¹ + k_x²) > η̃°/(2r) and k_y² > 0, plus k_x¹ + k_x² > 0, which the paper's
    positive stiffnesses imply and without which (44) does not imply Eq. (21). Equivalent to the
    positive definiteness of the π-coordinate Hessian of Q (the printed πK* of Eq. 43):
    [[k_x¹ − t, −t, 0], [−t, k_x² − t, 0], [0, 0, k_y²]], t = η̃°/(2r).

    Margin: min(k_x¹ + k_x², k_x¹k_x²/(k_x¹ + k_x²) − t, k_y²) / max(|k_x¹|, |k_x²|, |k_y²|, |t|)
    (the first term replaces the second when k_x¹ + k_x² ≤ 0).

    Args:
        k1x: stiffness of the x component at contact 1 [N/m].
        k2x: stiffness of the x component at contact 2 [N/m].
        k2y: stiffness of the y component at contact 2 [N/m].
        eta: internal load η̃° with N = (0, 1, 0, 1)ᵀ (squeeze per contact, > 0 inward) [N].
        r: object half-length, > 0 [m].

    Returns:
        StabilityResult(condition "Szewczyk Eq. (44)", details: series, threshold, parallel,
        hessian_pi).

    Raises:
        GeometryError: r ≤ 0.
    """
    k1, k2, ky, e = _real("k1x", k1x), _real("k2x", k2x), _real("k2y", k2y), _real("eta", eta)
    rr = _real("r", r)
    if not rr > 0.0:
        raise GeometryError(f"r: expected a positive object half-length, got {rr}")
    t = e / (2.0 * rr)
    parallel = k1 + k2
    series = k1 * k2 / parallel if parallel > 0.0 else None
    terms = [parallel, ky] + ([series - t] if series is not None else [])
    scale = max(abs(k1), abs(k2), abs(ky), abs(t))
    margin = min(terms) / scale if scale > 0.0 else 0.0
    ok = parallel > 0.0 and series is not None and series > t and ky > 0.0
    H = np.array([[k1 - t, -t, 0.0], [-t, k2 - t, 0.0], [0.0, 0.0, ky]])
    return StabilityResult(
        "Szewczyk Eq. (44)",
        ok,
        margin,
        {"series": series, "threshold": t, "parallel": parallel, "hessian_pi": H},
    )


def _selection(selection, dof: int, size: int) -> list[int]:
    try:
        items = list(selection)
        sel = [operator.index(i) for i in items if not isinstance(i, (bool, np.bool_))]
    except TypeError:
        items, sel = [selection], []
    if (
        len(sel) != len(items)
        or len(sel) != dof
        or len(set(sel)) != dof
        or not all(0 <= i < size for i in sel)
    ):
        raise ConfigError(
            f"selection: expected {dof} distinct component indices in 0..{size - 1} "
            f"(n_π = {dof}, Szewczyk Sec. 3), got {items!r}"
        )
    return sel


def position_stiffness_condition(
    contact_points,
    contact_rotations,
    selection: Sequence[int],
    stiffness,
    *,
    eta=None,
    internal_basis=None,
    mass: float = 0.0,
    gravity=None,
) -> StabilityResult:
    """Position-stiffness condition in numeric form: Hessian of Q (Eq. 16) ≻ 0, Szewczyk Eq. (21).

    Model (the paper's Sec. 3.1): contacts fixed on the object; each contact's impedance acts
    along its contact-frame axes, the frames held at their desired orientation; the n_π
    selected components carry springs k; every component carries the feedforward force
    F̃ = W̃♯C̃° + Ñη̃ (force loops hold the others at F̃); gravity acts at O° = G. With
    ΔX = X − X̃ (see the Eq. 16 erratum),

        Q(q) = ½ πΔXᵀ πK πΔX − ΔXᵀ F̃ − m° (X^G − X̃^G)ᵀ g,

    whose Hessian at the desired configuration (where ∂Q/∂q = C̃° − W̃F̃ = 0) is, in object
    coordinates q = (position of O°, rotation vector φ in base components),

        H_q = πW̃ πK πW̃ᵀ + blockdiag(0, Σᵢ [(fⁱ·rⁱ) I − ½(fⁱ rⁱᵀ + rⁱ fⁱᵀ)]),

    fⁱ = Rⁱ F̃ⁱ the base-frame feedforward force at contact i (planar: the rotation block is
    Σᵢ fⁱ·rⁱ). Eq. (21) is taken in the paper's coordinates πX (dπX/dq = πW̃ᵀ):
    H_πX = πW̃⁻¹ H_q πW̃⁻ᵀ = πK + πW̃⁻¹ D πW̃⁻ᵀ, homogeneous in N/m and congruent to H_q.

    Margin: λ_min(H_πX) / max|πK|.

    Args:
        contact_points: rⁱ at the desired configuration (base components), shape (n, 3) or
            (n, 2) for a planar grasp [m].
        contact_rotations: contact frames Rⁱ at the desired orientation, shape (n, 3, 3) or
            (n, 2, 2).
        selection: indices of the n_π purely impedance-controlled components in the stacked
            contact-frame vector (x¹, y¹[, z¹], x², ...); n_π = 6 (3 planar), πW̃ nonsingular.
        stiffness: πK diagonal, shape (n_π,) [N/m] (non-positive entries give a failing result).
        eta: internal loads η̃°, shape (p,) [N]; default zero.
        internal_basis: Ñ, shape (dn, p), W̃Ñ = 0; default the orthonormal basis of W̃.
        mass: m° ≥ 0 [kg] (only the gravity compensation C̃° = (−m° g; 0) depends on it).
        gravity: g, shape (3,) or (2,) [m/s²]; default zero (horizontal planar task).

    Returns:
        StabilityResult(condition "Szewczyk Eq. (21)", details: hessian_pi, hessian_object,
        eigenvalues (of hessian_pi), feedforward_forces F̃, equilibrium_residual W̃F̃ − C̃°).

    Raises:
        ConfigError: selection has the wrong number of entries, repeats or is out of range.
        RankDeficiencyError: πW̃ is singular (the π components do not fix the object) or W̃ has
            no full row rank.
        GeometryError: Ñ is not an internal-force basis.
    """
    pts = as_array("contact_points", contact_points, (None, None))
    n, d = pts.shape
    if d not in (2, 3):
        raise ShapeError(f"contact_points: expected shape (n, 3) or (n, 2), got {pts.shape}")
    planar = d == 2
    dof = 3 if planar else 6
    W = grasp_map(pts, contact_rotations=contact_rotations, planar=planar)
    R = np.asarray(contact_rotations, dtype=float)
    W_sharp = right_inverse(W)  # W̃ of full row rank (Szewczyk Sec. 2)
    sel = _selection(selection, dof, d * n)
    k = as_array("stiffness", stiffness, (dof,))
    W_pi = W[:, sel]
    rank = numerical_rank(W_pi)
    if rank < dof:
        raise RankDeficiencyError(
            f"selection: expected πW̃ of full rank {dof} (the π components must fix the object "
            f"configuration), got rank {rank}",
            rank=rank,
            expected=dof,
        )
    N = (
        grasp_map_null_space(W)
        if internal_basis is None
        else as_array("internal_basis", internal_basis, (d * n, None))
    )
    check_internal_forces(W, N, "internal_basis")
    eta_v = np.zeros(N.shape[1]) if eta is None else as_array("eta", eta, (N.shape[1],))
    m_o = as_scalar("mass", mass, low=0.0)
    g = np.zeros(d) if gravity is None else as_array("gravity", gravity, (d,))
    C = np.concatenate((-m_o * g, np.zeros(dof - d)))
    F = W_sharp @ C + N @ eta_v
    f = np.einsum("nij,nj->ni", R, F.reshape(n, d))  # base-frame feedforward forces
    H = W_pi @ (k[:, None] * W_pi.T)
    if planar:
        H[2, 2] += float(np.sum(f * pts))
    else:
        for ri, fi in zip(pts, f):
            H[3:, 3:] += float(fi @ ri) * np.eye(3) - 0.5 * (np.outer(fi, ri) + np.outer(ri, fi))
    X = np.linalg.solve(W_pi, H)
    H_pi = np.linalg.solve(W_pi, X.T).T
    H_pi = 0.5 * (H_pi + H_pi.T)
    lam = np.linalg.eigvalsh(H_pi)
    scale = float(np.max(np.abs(k)))
    if scale == 0.0:
        scale = max(float(np.max(np.abs(lam))), 1e-300)
    details = {
        "hessian_pi": H_pi,
        "hessian_object": H,
        "eigenvalues": lam,
        "feedforward_forces": F,
        "equilibrium_residual": W @ F - C,
    }
    return StabilityResult("Szewczyk Eq. (21)", bool(lam[0] > 0.0), float(lam[0]) / scale, details)


def hand_stiffness_condition(
    contact_points, contact_rotations, selection: Sequence[int], stiffness, *, wrenches=None
) -> StabilityResult:
    """Position-stiffness condition for hand grasps in 3-D: Hessian of Q (Eq. 16) ≻ 0, Szewczyk
    Eq. (21) with contacts that transmit a force and a moment.

    The model of :func:`position_stiffness_condition` with six impedance components per
    contact (hand frame x, y, z, rx, ry, rz): contact i's grasp-map block is
    [Rⁱ 0; S(rⁱ)Rⁱ Rⁱ] (:func:`~drake_coop.math.distributed_spatial.hand_grasp_map` in hand-frame
    components), and with the selected components' springs πK

        H_q = πW̃ πK πW̃ᵀ + blockdiag(0, Σᵢ [(fⁱ·rⁱ) I − ½(fⁱ rⁱᵀ + rⁱ fⁱᵀ)]),

    fⁱ the feedforward force of hand i in base components (the squeeze makes fⁱ·rⁱ < 0: it
    softens the rotation). The feedforward moments add no second-order term in this model (the
    hand frames are held at their desired orientation). Any number n_π ≥ 6 of selected
    components is allowed (hands leave one or two components to force loops, not six).

    Margin: λ_min of D^{-½} H_q D^{-½}, D = diag(πW̃ πK πW̃ᵀ) (dimensionless, invariant to the
    units of position and rotation).

    Args:
        contact_points: rⁱ from O° (base components), shape (n, 3) [m].
        contact_rotations: hand frames Rⁱ at the desired pose, shape (n, 3, 3).
        selection: indices of the purely impedance-controlled components in the stacked
            hand-frame vector (x¹, y¹, z¹, rx¹, ry¹, rz¹, x², ...).
        stiffness: their stiffnesses πK, shape (n_π,) [N/m, N·m/rad].
        wrenches: feedforward wrenches F̃ⁱ (force, moment) in base components, shape (n, 6).

    Returns:
        StabilityResult(condition "Szewczyk Eq. (21), hand grasps", details: hessian_object,
        eigenvalues (of the normalized Hessian)).

    Raises:
        ConfigError: bad selection. RankDeficiencyError: the π components do not fix the object.
    """
    pts = as_array("contact_points", contact_points, (None, 3))
    n = pts.shape[0]
    R = as_array("contact_rotations", contact_rotations, (n, 3, 3))
    sel = [int(i) for i in selection]
    if len(set(sel)) != len(sel) or not all(0 <= i < 6 * n for i in sel):
        raise ConfigError(
            f"selection: expected distinct component indices in 0..{6 * n - 1}, got {sel}"
        )
    k = as_array("stiffness", stiffness, (len(sel),))
    W = hand_grasp_map(pts) @ _block_diag_rotations(R)
    W_pi = W[:, sel]
    rank = numerical_rank(W_pi) if W_pi.size else 0
    if rank < 6:
        raise RankDeficiencyError(
            f"selection: expected πW̃ of rank 6 (the π components must fix the object), got "
            f"rank {rank}",
            rank=rank,
            expected=6,
        )
    H0 = W_pi @ (k[:, None] * W_pi.T)
    H = H0.copy()
    if wrenches is not None:
        F = as_array("wrenches", wrenches, (n, 6))
        for ri, fi in zip(pts, F[:, :3]):
            H[3:, 3:] += float(fi @ ri) * np.eye(3) - 0.5 * (np.outer(fi, ri) + np.outer(ri, fi))
    d = np.sqrt(np.clip(np.diag(H0), 1e-300, None))
    Hn = H / np.outer(d, d)
    lam = np.linalg.eigvalsh(0.5 * (Hn + Hn.T))
    return StabilityResult(
        "Szewczyk Eq. (21), hand grasps",
        bool(lam[0] > 0.0),
        float(lam[0]),
        {"hessian_object": H, "eigenvalues": lam},
    )


def _block_diag_rotations(R: np.ndarray) -> np.ndarray:
    """blockdiag(R¹, R¹, R², R², ...): hand-frame wrench components to base components."""
    n = R.shape[0]
    out = np.zeros((6 * n, 6 * n))
    for i in range(n):
        out[6 * i : 6 * i + 3, 6 * i : 6 * i + 3] = R[i]
        out[6 * i + 3 : 6 * i + 6, 6 * i + 3 : 6 * i + 6] = R[i]
    return out
