"""Quasi-static external wrench and object velocity estimates, Abdallah Sec. VI-A.

Wrenches are (force, torque about the object reference point O) in world components; object
velocities are ẏ = (v, ω). Both functions accept AutoDiffXd object arrays.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math._linalg import cross, left_pinv
from drake_coop.math._validate import as_array, as_scalar

__all__ = ["gravity_wrench", "external_wrench_estimate", "object_velocity_estimate"]


def gravity_wrench(gravity, r_G=None) -> np.ndarray:
    """Unit-mass gravity wrench ĝ = (g; r_G × g) about O, Abdallah Eq. (14).

    Args:
        gravity: gravity vector g in world components, shape (3,) [m/s²], e.g. (0, 0, −9.81).
        r_G: vector from O to the centre of mass, world components, shape (3,) [m]; zero when None.

    Returns:
        ĝ, shape (6,) [m/s², m²/s²].
    """
    g = as_array("gravity", gravity, (3,))
    if r_G is None:
        return np.concatenate([g, np.zeros(3)])
    return np.concatenate([g, cross(as_array("r_G", r_G, (3,)), g)])


def external_wrench_estimate(G, f, *, mass: float, gravity, r_G=None) -> np.ndarray:
    """Quasi-static external wrench estimate F = −Gᵀf − m ĝ, Abdallah Eq. (18) (from Eq. 14).

    The object's inertial wrench F_ma is neglected, so F is exact for a static object and in
    error by F_ma otherwise (the disturbance on the right of Eq. 23).

    Args:
        G: grasp matrix, shape (m, 6).
        f: contact forces/torques applied BY the contacts ON the object, stacked like the rows of
            G, shape (m,) [N, N·m].
        mass: object mass m [kg], >= 0.
        gravity: gravity vector g, shape (3,) [m/s²], e.g. (0, 0, −9.81).
        r_G: vector from O to the centre of mass, world components, shape (3,) [m]; zero when None.

    Returns:
        F, the net external wrench (force [N], torque about O [N·m]) on the object, shape (6,).
    """
    Ga = as_array("G", G, (None, 6))
    fa = as_array("f", f, (Ga.shape[0],))
    m = as_scalar("mass", mass, low=0.0)
    return -(Ga.T @ fa) - m * gravity_wrench(gravity, r_G)


def object_velocity_estimate(G, J, qdot) -> np.ndarray:
    """Least-squares rigid-body object velocity ẏ = G⁺ J q̇, Abdallah Eq. (19).

    G⁺ = (GᵀG)⁻¹Gᵀ is the left pseudo-inverse (G has full column rank for any hand grasp and
    for non-collinear fingers). Exact when the contact velocities Jq̇ are rigid-body consistent.

    Args:
        G: grasp matrix, shape (m, 6).
        J: stacked contact Jacobians (rows like G), shape (m, nq).
        qdot: joint velocities q̇, shape (nq,) [rad/s].

    Returns:
        ẏ = (v, ω), shape (6,) [m/s, rad/s].

    Raises:
        RankDeficiencyError: G lacks full column rank (e.g. collinear finger contacts).
    """
    Ga = as_array("G", G, (None, 6))
    Ja = as_array("J", J, (Ga.shape[0], None))
    qd = as_array("qdot", qdot, (Ja.shape[1],))
    return left_pinv(Ga, name="G") @ (Ja @ qd)
