"""One tick of the finger-grasp controller, compiled: what
:class:`~drake_coop.systems.finger_impedance.FingerObjectImpedance` does per tick around the
object-impedance law (Abdallah Sec. III-B, cases C and D), in one call.

From the arm state x = (q, q̇), the sensed contact forces and points and the pose estimate the
tick uses, :func:`finger_tick`

1. evaluates the fingers' model at the sensed contact points (two
   :func:`~drake_coop.math.fast.rigid_body.tree_dynamics` passes, as
   ``CompiledArmModel.evaluate_at_points``: the first gives the distal bodies' poses, which turn
   the world points into body offsets; the second is evaluated with the contact frames there);
2. with the integrated estimate, re-expresses where the contacts are on the object,
   c_i = Rᵀ(p − p_i) (the law's grasp offsets, written into the packed law in place);
3. runs :func:`~drake_coop.math.fast.object_impedance.object_impedance_tick` with every
   contact's rotation set to the estimate's R;
4. saturates τ at the effort limits (anti-windup: ξ held while any joint saturates, and at the
   first tick), and integrates the next tick's pose estimate from Eq. (19)'s twist,
   p⁺ = p_O + ṗ_O T, R⁺ = exp([ω T]×) R_O.

The numpy path of the system stays the reference (tests compare the two to
``FINGER_TICK_RTOL``); a nonzero status makes the system re-run that path, which raises the
law's named error.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.object_impedance import object_impedance_tick
from drake_coop.math.fast.rigid_body import tree_dynamics

__all__ = ["finger_state_size", "finger_tick"]


def finger_state_size(n: int) -> int:
    """Length of the controller's discrete state for n joints: τ (n), ξ (3), f_ij (3), the
    estimate p_O + R_O (12), the saturated flags (n), the next tick's pose p + R (12)."""
    return 2 * n + 30


@kernel
def _exp_so3(w, R):
    """exp([w]×) of a rotation vector w [rad] into R (Rodrigues; I + [w]× below 1e-12 rad), the
    same formula as the system's numpy path."""
    a = np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    K = np.zeros((3, 3))
    K[0, 1], K[0, 2], K[1, 2] = -w[2], w[1], -w[0]
    K[1, 0], K[2, 0], K[2, 1] = w[2], -w[1], w[0]
    if a < 1e-12:
        s, c = 1.0, 0.0
    else:
        s, c = np.sin(a) / a, (1.0 - np.cos(a)) / (a * a)
    for i in range(3):
        for j in range(3):
            kk = 0.0
            for t in range(3):
                kk += K[i, t] * K[t, j]
            R[i, j] = (1.0 if i == j else 0.0) + s * K[i, j] + c * kk


@kernel
def finger_tick(
    x,
    f,
    P,
    pose,
    x_des,
    F_des,
    q_ref,
    f_ref,
    xi,
    R_BF,
    p_BF,
    p_BF_start,
    tree_ints,
    tree_floats,
    ints,
    floats,
    offsets_at,
    integrated,
    limits,
    period,
    first,
):
    """One finger-controller tick (see the module docstring).

    Args:
        x: arm state (2n,): q [rad], q̇ [rad/s]. f: contact forces on the object (9,) [N].
        P: sensed contact points, world (3, 3) [m]. pose: the estimate this tick starts from,
            p (3) [m] and R row-major (9) (the rigid fit, or last tick's integrated pose).
        x_des, F_des, q_ref, f_ref, xi: as :func:`object_impedance_tick`.
        R_BF (3, 3, 3), p_BF (3, 3): the contact frames in their bodies (the packed tree's);
            p_BF_start: where p_BF starts in ``tree_floats``.
        tree_ints, tree_floats: the packed tree (``rigid_body.pack_tree``).
        ints, floats: the packed law (``object_impedance.pack_law``; its grasp offsets, from
            ``offsets_at``, are overwritten in place when ``integrated``).
        integrated: track the contacts on the object (``orientation_estimate: integrated``).
        limits: effort limits (n,) [N·m]. period: T [s]. first: the tick at t = 0.

    Returns:
        (status, state): the law's status (0 ok) and the new discrete state, laid out as
        :func:`finger_state_size` says (meaningless unless status is 0).
    """
    n = x.shape[0] // 2
    k = P.shape[0]
    q = x[:n].copy()
    v = x[n:].copy()
    state = np.zeros(2 * n + 30)
    _, _, p, R, _, _ = tree_dynamics(q, v, tree_ints, tree_floats)
    moved = tree_floats.copy()
    for i in range(k):
        # R_WB = R_WF R_BFᵀ, p_WB = p_WF − R_WB p_BF, offset = R_WBᵀ (P_i − p_WB)
        R_WB = np.zeros((3, 3))
        for a in range(3):
            for b in range(3):
                acc = 0.0
                for t in range(3):
                    acc += R[i, a, t] * R_BF[i, b, t]
                R_WB[a, b] = acc
        d = np.zeros(3)
        for a in range(3):
            acc = 0.0
            for t in range(3):
                acc += R_WB[a, t] * p_BF[i, t]
            d[a] = P[i, a] - (p[i, a] - acc)
        for b in range(3):
            acc = 0.0
            for a in range(3):
                acc += R_WB[a, b] * d[a]
            moved[p_BF_start + 3 * i + b] = acc
    M, c, p2, _, J, Jdv = tree_dynamics(q, v, tree_ints, moved)
    R_O = pose[3:12].reshape((3, 3))
    if integrated:
        for i in range(k):
            for b in range(3):
                acc = 0.0
                for a in range(3):
                    acc += (pose[a] - P[i, a]) * R_O[a, b]
                floats[offsets_at + 3 * i + b] = acc
    Rs = np.zeros((k, 3, 3))
    for i in range(k):
        Rs[i] = R_O
    status, tau, rates, fij, est = object_impedance_tick(
        M,
        c,
        J,
        Jdv,
        q,
        v,
        p2,
        Rs,
        f,
        x_des,
        F_des,
        q_ref,
        f_ref,
        xi,
        ints,
        floats,
        np.zeros((6, 9)),
    )
    if status != 0:
        return status, state
    saturated = False
    for i in range(n):
        m = limits[i]
        if abs(tau[i]) > m:
            state[i] = m if tau[i] > 0.0 else -m
            state[n + 6 + 12 + i] = 1.0
            saturated = True
        else:
            state[i] = tau[i]
    for t in range(3):
        state[n + t] = xi[t] if (first or saturated) else xi[t] + period * rates[t]
        state[n + 3 + t] = fij[t]
    for t in range(12):
        state[n + 6 + t] = est[t]
    o = 2 * n + 18
    for t in range(3):
        state[o + t] = est[t] + est[12 + t] * period
    w = np.zeros(3)
    for t in range(3):
        w[t] = est[15 + t] * period
    E = np.zeros((3, 3))
    _exp_so3(w, E)
    for a in range(3):
        for b in range(3):
            acc = 0.0
            for t in range(3):
                acc += E[a, t] * est[3 + 3 * t + b]
            state[o + 3 + 3 * a + b] = acc
    return 0, state
