"""Actuator saturation: commanded torques clipped to the effort limits.

Neither paper bounds the torques; a real arm does. Every controller clips its output with
:func:`saturate` and reports which joints were clipped (its ``torque_saturated`` port), and
stops integrating while a joint is clipped (conditional-integration anti-windup): the
internal-force PI's integral (Abdallah Eq. 15 with k_I > 0) and the force loops' correction
(Szewczyk Eq. 9) hold their value on a saturated tick.
"""

from __future__ import annotations

import numpy as np

__all__ = ["saturate"]


def saturate(tau, limits):
    """(τ clipped to ±limits, per-joint flags 1.0 where clipped else 0.0).

    Args:
        tau: commanded torques [N·m], shape (n,); float or AutoDiffXd object array.
        limits: effort limits [N·m], shape (n,), > 0 (inf: unlimited).

    Returns:
        (τ_sat with the dtype of ``tau``, flags float shape (n,)).
    """
    lim = np.asarray(limits, dtype=float)
    if getattr(tau, "dtype", None) is np.dtype(object):
        out = tau.copy()
        flags = np.zeros(len(tau))
        for i, (t, m) in enumerate(zip(tau, lim)):
            if t > m:
                out[i], flags[i] = t * 0.0 + m, 1.0
            elif t < -m:
                out[i], flags[i] = t * 0.0 - m, 1.0
        return out, flags
    tau = np.asarray(tau, dtype=float)
    over = np.abs(tau) > lim
    if not over.any():
        return tau, np.zeros(tau.shape[0])
    return np.clip(tau, -lim, lim), over.astype(float)
