"""Closed-chain inverse dynamics torque and contact joint torques, Abdallah Eqs. (17) and (20)."""

from __future__ import annotations

import numpy as np

from drake_coop.math._validate import as_array

__all__ = ["inverse_dynamics_torque", "contact_joint_torques"]


def inverse_dynamics_torque(M, qdd, c, tau_f) -> np.ndarray:
    """Inverse-dynamics joint torque τ = M q̈* + c − τ_f, Abdallah Eq. (20).

    Args:
        M: joint-space inertia matrix, shape (n, n) [kg·m²].
        qdd: commanded joint acceleration q̈*, shape (n,) [rad/s²].
        c: Coriolis, centripetal and gravity generalized forces (M q̈ + c − τ_f = τ), shape (n,)
            [N·m].
        tau_f: joint torques from contact forces, shape (n,) [N·m] (:func:`contact_joint_torques`).

    Returns:
        τ, shape (n,) [N·m].
    """
    qa = as_array("qdd", qdd, (None,))
    n = qa.shape[0]
    return as_array("M", M, (n, n)) @ qa + as_array("c", c, (n,)) - as_array("tau_f", tau_f, (n,))


def contact_joint_torques(J, f) -> np.ndarray:
    """Joint torques from contact forces τ_f = −Jᵀf, Abdallah Eq. (17).

    Args:
        J: stacked contact Jacobians (rows like G), shape (m, n).
        f: forces/torques applied BY the contacts ON the object, stacked like G's rows, shape
            (m,) [N, N·m]; the manipulator feels −f.

    Returns:
        τ_f, shape (n,) [N·m].
    """
    Ja = as_array("J", J, (None, None))
    return -(Ja.T @ as_array("f", f, (Ja.shape[0],)))
