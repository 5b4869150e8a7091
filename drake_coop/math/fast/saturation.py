"""Actuator saturation, compiled: :func:`drake_coop.math.control.saturation.saturate` for a
float tick, writing into preallocated arrays (no allocation, one call)."""

from __future__ import annotations

from drake_coop.math.fast._jit import kernel

__all__ = ["saturate_into"]


@kernel
def saturate_into(tau, limits, out, flags):
    """τ clipped to ±limits into ``out`` and per-joint flags (1.0 where clipped, else 0.0)
    into ``flags``, shapes (n,) [N·m]; returns True when any joint was clipped. The same
    numbers as ``saturate``: |τ_i| > limit_i is clipped to ±limit_i, anything else (a NaN
    too) passes unchanged."""
    clipped = False
    for i in range(tau.shape[0]):
        t, m = tau[i], limits[i]
        if abs(t) > m:
            out[i] = m if t > 0.0 else -m
            flags[i] = 1.0
            clipped = True
        else:
            out[i] = t
            flags[i] = 0.0
    return clipped
