"""The compiled float fast path (numba): per-tick kernels equal to the numpy reference laws.

Imported only by the fast systems (never by the numpy reference or the AutoDiffXd path):

* :mod:`~drake_coop.math.fast.rigid_body` — M, c, contact poses, Jacobians and J̇q̇ of a tree of
  revolute bodies in one call.
* :mod:`~drake_coop.math.fast.object_impedance` — Abdallah's whole controller per tick.
* :mod:`~drake_coop.math.fast.distributed` — Szewczyk's per-arm law and planar planner.

Tests check every kernel against its reference (the numpy law, or Drake for the rigid body
kernel) to rtol 1e-10.
"""

from drake_coop.math.fast._jit import LOAD_TIMES, available, cache_report

__all__ = ["LOAD_TIMES", "available", "cache_report"]
