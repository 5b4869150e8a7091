"""Helpers for the math tests: AutoDiffXd evaluation and central finite-difference Jacobians."""

import numpy as np
import pytest

#: Central-difference step of the AutoDiff-vs-FD checks.
AD_FD_STEP = 1e-6


def ad_eval(fun, x0):
    """(values, Jacobian) of fun at x0 by AutoDiffXd (pydrake is only needed by the tests)."""
    ad = pytest.importorskip("pydrake.autodiffutils")
    xa = ad.InitializeAutoDiff(np.asarray(x0, float)).ravel()
    out = np.asarray(fun(xa), dtype=object).ravel()
    val = np.array([e.value() if hasattr(e, "value") else float(e) for e in out])
    grad = np.zeros((out.size, len(x0)))
    for k, e in enumerate(out):
        if hasattr(e, "derivatives") and e.derivatives().size:
            grad[k] = e.derivatives()
    return val, grad


def fd_jac(fun, x0, step=AD_FD_STEP):
    """Central finite-difference Jacobian of fun at x0."""
    x0 = np.asarray(x0, float)
    cols = []
    for k in range(x0.size):
        dx = np.zeros_like(x0)
        dx[k] = step
        cols.append((np.ravel(fun(x0 + dx)) - np.ravel(fun(x0 - dx))) / (2 * step))
    return np.stack(cols, axis=1)
