"""The interaction-force loop of Abdallah Eq. (15) and its extension to the whole internal
wrench."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from drake_coop.errors import ShapeError
from drake_coop.math._validate import (
    as_array,
    as_pairs,
    as_points,
    as_scalar,
    as_vector,
    values,
    zeros_like,
)
from drake_coop.math.grasp import unit_vector

__all__ = [
    "InteractionForcePI",
    "interaction_force_pi",
    "relative_acceleration_command",
    "InternalWrenchCommand",
    "internal_wrench_command",
]


class InteractionForcePI(NamedTuple):
    """Output of :func:`interaction_force_pi` (same shape as its f_ij argument)."""

    acceleration: Any  #: a [m/s²], the relative-acceleration magnitude per pair
    integral_rate: Any  #: d/dt of the integral state [N]


def interaction_force_pi(
    f_ij, f_ref, integral, *, k_p: float, k_i: float, integral_limit: float | None = None
) -> InteractionForcePI:
    """PI law of the interaction-force loop, a = k_P (f*_ij − f_ij) + k_I ∫(f*_ij − f_ij) dt,
    Abdallah Eq. (15).

    The integral ξ = ∫(f* − f) dt is held by the caller (e.g. as continuous state of a Drake
    system); this function returns its derivative. A positive error (too little squeeze) gives
    a > 0, which :func:`relative_acceleration_command` turns into contact accelerations toward
    each other, so squeeze increases.

    Anti-windup (``integral_limit`` L): the integral enters the law clamped to [−L, L], and the
    integration stops (rate 0) while ξ is at or beyond a limit and the error drives it further.

    Args:
        f_ij: measured interaction forces, scalar or shape (k,) [N].
        f_ref: desired interaction forces f*_ij, same shape [N].
        integral: integral state ξ, same shape [N·s].
        k_p: proportional gain k_P >= 0 [m/(s²·N)] (Table II: 0.2).
        k_i: integral gain k_I >= 0 [m/(s³·N)] (Table II: 0).
        integral_limit: L >= 0 [N·s], or None for no clamp.

    Returns:
        :class:`InteractionForcePI` (acceleration a [m/s²], integral_rate ξ̇ [N]), scalars when
        f_ij is a scalar, else shape (k,).
    """
    scalar = np.ndim(f_ij) == 0
    f = as_vector("f_ij", f_ij)
    k = f.shape[0]
    fr = as_vector("f_ref", f_ref)
    xi = as_vector("integral", integral)
    for name, a in (("f_ref", fr), ("integral", xi)):
        if a.shape[0] != k:
            raise ShapeError(
                f"{name}: expected the shape of f_ij {np.shape(f_ij)}, got {a.shape[0]} entries"
            )
    kp = as_scalar("k_p", k_p, low=0.0)
    ki = as_scalar("k_i", k_i, low=0.0)
    L = None if integral_limit is None else as_scalar("integral_limit", integral_limit, low=0.0)
    e = fr - f
    if L is None:
        xi_eff, rate = xi, e
    elif e.dtype != object and xi.dtype != object:
        xi_eff = np.clip(xi, -L, L)
        hold = ((xi >= L) & (e > 0.0)) | ((xi <= -L) & (e < 0.0))
        rate = np.where(hold, 0.0, e)
    else:
        xv, ev = values(xi), values(e)
        xi_eff = np.array(
            [L if xv[i] > L else (-L if xv[i] < -L else xi[i]) for i in range(k)], dtype=object
        )
        rate = np.array(
            [
                0.0 if (xv[i] >= L and ev[i] > 0.0) or (xv[i] <= -L and ev[i] < 0.0) else e[i]
                for i in range(k)
            ],
            dtype=object,
        )
    a = kp * e + ki * xi_eff
    if scalar:
        return InteractionForcePI(a[0], rate[0])
    return InteractionForcePI(a, rate)


def relative_acceleration_command(
    contact_points, pairs: Sequence[tuple[int, int]], accelerations
) -> np.ndarray:
    """Relative contact accelerations a_rel from the interaction-force loops, Abdallah Eq. (15).

    Convention: for pair (i, j) with loop output a, a_rel_i += a·u_ij and a_rel_j −= a·u_ij
    (u_ij from contact i to contact j). This is Eq. (15) applied to both ordered pairs: since
    f_ji = f_ij and u_ji = −u_ij, contact j gets a·u_ji. Both contacts move toward each other
    for a > 0 (more squeeze), symmetrically, so the pair's stacked a_rel lies along the line of
    the contacts and has zero net force and moment — it is in the null space of Gᵀ (an internal
    motion) and does not disturb the object task. Several pairs add up.

    Args:
        contact_points: r_i, shape (n, 3) [m].
        pairs: contact index pairs (i, j), zero-based.
        accelerations: a per pair, shape (len(pairs),) [m/s²] (:func:`interaction_force_pi`).

    Returns:
        a_rel, shape (n, 3) [m/s²], for ``velocity_product(..., a_rel=...)``.

    Raises:
        GeometryError: a pair's contact points coincide.
    """
    r = as_points("contact_points", contact_points)
    pr = as_pairs(pairs, r.shape[0])
    acc = as_vector("accelerations", accelerations)
    if acc.shape[0] != len(pr):
        raise ShapeError(
            f"accelerations: expected {len(pr)} entries (one per pair), got {acc.shape[0]}"
        )
    out = zeros_like(r.shape, acc if acc.dtype == object else r)
    for (i, j), a in zip(pr, acc):
        du = a * unit_vector(r[i], r[j])
        out[i] = out[i] + du
        out[j] = out[j] - du
    return out


class InternalWrenchCommand(NamedTuple):
    """Output of :func:`internal_wrench_command` for a two-hand grasp."""

    a_rel: np.ndarray  #: relative linear accelerations of hands 1 and 2, shape (2, 3) [m/s²]
    alpha_rel: np.ndarray  #: relative angular accelerations, shape (2, 3) [rad/s²]
    f_12: Any  #: measured interaction force (f_1 − f_2)·u_12 [N] (Eq. 15)
    integral_rate: Any  #: d/dt of the Eq. (15) integral state [N]


def internal_wrench_command(
    p_1,
    p_2,
    f_1,
    f_2,
    f_ref,
    *,
    k_p: float,
    k_r: float,
    k_i: float = 0.0,
    integral=0.0,
    integral_limit: float | None = None,
    twist_1=None,
    twist_2=None,
    k_v: float = 0.0,
    k_w: float = 0.0,
) -> InternalWrenchCommand:
    """The internal-force loop on the whole internal wrench of a two-hand grasp (reference law).

    Abdallah Eq. (15) regulates only the interaction force along u₁₂. The inverse dynamics
    cancels the measured grasp forces, so the other internal directions of a two-hand grasp
    (lateral shear, relative rotation) have no feedback at all: in the linearized closed loop
    they are double integrators. This law (``internal_force_components: all``) adds the same P
    law on them, driving them to zero:

        a = k_P (f*₁₂ − f₁₂) + k_I ξ            (Eq. 15 along u₁₂, with anti-windup)
        a_rel₁ = −a_rel₂ = a u₁₂ − k_P (Δf − (Δf·u₁₂) u₁₂),   Δf = f₁ − f₂
        α_rel₁ = −α_rel₂ = −k_R (t₁ − t₂)

    Along u₁₂ this is Eq. (15) (:func:`interaction_force_pi` and
    :func:`relative_acceleration_command`); the commands are antisymmetric, so the hands' mean
    acceleration (the object task) is not disturbed. With k_I = 0: a_rel₁ = k_P (f*₁₂ u₁₂ − Δf).

    Relative-velocity damping (an extension, not in the paper; ``internal_shear_damping`` k_V
    and ``internal_torque_damping`` k_Ω, both [1/s]): the force P law acts on the grasp's
    deflection through the grasp stiffness, so the only damping of the shear and relative-rotation
    loops is the grasp's own (ζ = c √(k_P / (2 k)) for a grasp of stiffness k and damping c:
    ζ = 0.011 for the relative rotation of Abdallah Sec. VII-B's bushing grasp). The hands'
    relative motion is measured, so it is damped directly:

        a_rel₁ −= k_V (Δv − (Δv·u₁₂) u₁₂),   Δv = v₁ − v₂ − ω̄ × (p₁ − p₂),   ω̄ = (ω₁ + ω₂)/2
        α_rel₁ −= k_Ω (ω₁ − ω₂)                 (and the opposite on hand 2)

    with (v_i, ω_i) the hand twists at the contact points. A rigid motion of hands and object
    (ω₁ = ω₂, v₁ − v₂ = ω × (p₁ − p₂)) gives Δv = 0 and ω₁ − ω₂ = 0: only the internal motion is
    damped, and the squeeze direction u₁₂ is left to Eq. (15). On the relative coordinate the
    term adds 2 k to 2ζω, i.e. Δζ ≈ k/ω.
    :class:`drake_coop.math.object_impedance_law.ObjectImpedanceLaw` computes the same per tick.

    Args:
        p_1, p_2: contact points of hands 1 and 2, shape (3,) [m].
        f_1, f_2: wrenches (force [N], torque [N·m]) applied BY each hand ON the object, shape (6,).
        f_ref: desired interaction force f*₁₂ [N].
        k_p: k_P >= 0 [m/(s²·N)]. k_r: k_R >= 0 [rad/(s²·N·m)]. k_i: k_I >= 0 [m/(s³·N)].
        integral: the Eq. (15) integral state ξ [N·s]. integral_limit: anti-windup clamp [N·s].
        twist_1, twist_2: hand twists (v [m/s], ω [rad/s]) at the contact points, shape (6,);
            needed when k_v or k_w > 0.
        k_v: k_V >= 0 [1/s], lateral relative-velocity damping. k_w: k_Ω >= 0 [1/s],
            relative angular-velocity damping.

    Returns:
        :class:`InternalWrenchCommand`.

    Raises:
        GeometryError: the contact points coincide.
    """
    w1, w2 = as_array("f_1", f_1, (6,)), as_array("f_2", f_2, (6,))
    pts = np.stack([as_array("p_1", p_1, (3,)), as_array("p_2", p_2, (3,))])
    u = unit_vector(pts[0], pts[1])
    df = w1[:3] - w2[:3]
    f_12 = df @ u
    pi = interaction_force_pi(
        f_12, f_ref, integral, k_p=k_p, k_i=k_i, integral_limit=integral_limit
    )
    a_rel = relative_acceleration_command(pts, [(0, 1)], [pi.acceleration])
    kp, kr = as_scalar("k_p", k_p, low=0.0), as_scalar("k_r", k_r, low=0.0)
    shear = df - f_12 * u
    a_rel = a_rel + np.array([-kp * shear, kp * shear])
    dt = w1[3:] - w2[3:]
    alpha_rel = np.array([-kr * dt, kr * dt])
    kv, kw = as_scalar("k_v", k_v, low=0.0), as_scalar("k_w", k_w, low=0.0)
    if kv > 0.0 or kw > 0.0:
        if twist_1 is None or twist_2 is None:
            raise ShapeError(
                "twist_1, twist_2: the hand twists (6,) are needed when k_v or k_w > 0"
            )
        V1, V2 = as_array("twist_1", twist_1, (6,)), as_array("twist_2", twist_2, (6,))
        dw = V1[3:] - V2[3:]
        dv = V1[:3] - V2[:3] - np.cross(0.5 * (V1[3:] + V2[3:]), pts[0] - pts[1])
        lateral = dv - (dv @ u) * u
        a_rel = a_rel + np.array([-kv * lateral, kv * lateral])
        alpha_rel = alpha_rel + np.array([-kw * dw, kw * dw])
    return InternalWrenchCommand(a_rel, alpha_rel, f_12, pi.integral_rate)
