"""Argument checks shared by the math layer.

Every public math function validates its inputs with these helpers so that bad input fails
early with a message naming the argument, the expectation and what arrived (never a NaN
result). They accept float arrays and numpy object arrays of Drake's ``AutoDiffXd`` (the
closed loop is linearized by autodiff); finiteness is checked on the values in both cases.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from drake_coop.errors import (
    ArgumentTypeError,
    ConfigError,
    NonFiniteError,
    NotPositiveDefiniteError,
    ShapeError,
)

#: Tolerance for symmetry checks of gain matrices, relative to their largest entry.
SYMMETRY_RTOL = 1e-9


def is_float(a: np.ndarray) -> bool:
    """True when ``a`` holds plain floats (not AutoDiffXd objects)."""
    return a.dtype != object


def values(a: np.ndarray) -> np.ndarray:
    """Float values of ``a`` (strips AutoDiffXd derivatives; identity for floats)."""
    if a.dtype != object:
        return a
    flat = [x.value() if hasattr(x, "value") else float(x) for x in a.ravel()]
    return np.asarray(flat, dtype=float).reshape(a.shape)


def _shape_str(shape: Sequence[int | None]) -> str:
    return "(" + ", ".join("n" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"


def as_array(name: str, x, shape: Sequence[int | None] | None = None) -> np.ndarray:
    """Converts ``x`` to an array (float, or object for AutoDiffXd) and checks shape and finiteness.

    Args:
        name: the argument's name, used in error messages.
        x: array-like input.
        shape: expected shape; ``None`` entries match any size. ``None`` skips the check.

    Raises:
        ArgumentTypeError: ``x`` is not numeric.
        ShapeError: the shape differs from ``shape``.
        NonFiniteError: an entry is NaN or infinite.
    """
    if isinstance(x, np.ndarray) and x.dtype == object:
        a = x
    else:
        try:
            a = np.asarray(x, dtype=float)
        except (TypeError, ValueError) as err:
            if isinstance(x, (list, tuple)):
                a = np.asarray(x, dtype=object)
                if not all(hasattr(e, "value") for e in a.ravel()):
                    raise ArgumentTypeError(
                        f"{name}: expected a numeric array, got {type(x).__name__} ({err})"
                    ) from None
            else:
                raise ArgumentTypeError(
                    f"{name}: expected a numeric array, got {type(x).__name__} ({err})"
                ) from None
    if shape is not None:
        ok = a.ndim == len(shape) and all(e is None or e == s for e, s in zip(shape, a.shape))
        if not ok:
            raise ShapeError(f"{name}: expected shape {_shape_str(shape)}, got {a.shape}")
    if a.dtype != object:
        if not np.all(np.isfinite(a)):
            raise NonFiniteError(f"{name}: expected finite entries, got {np.count_nonzero(~np.isfinite(a))} non-finite")
    elif not np.all(np.isfinite(values(a))):
        raise NonFiniteError(f"{name}: expected finite entries (AutoDiffXd values are not finite)")
    return a


def as_square(name: str, x, n: int | None = None) -> np.ndarray:
    """Like :func:`as_array` for a square matrix of size ``n`` (any size when ``None``)."""
    a = as_array(name, x, (n, n))
    if a.shape[0] != a.shape[1]:
        raise ShapeError(f"{name}: expected a square matrix, got shape {a.shape}")
    return a


def as_gain_matrix(name: str, x, n: int, *, definite: bool = True, allow_vector: bool = True) -> np.ndarray:
    """A symmetric gain matrix of size ``n``: positive definite, or semidefinite when ``definite`` is False.

    A scalar or a length-``n`` vector is accepted as a diagonal when ``allow_vector``.

    Raises:
        ShapeError, NonFiniteError: bad shape or entries.
        NotPositiveDefiniteError: not symmetric, or not positive (semi)definite.
    """
    a = np.asarray(x, dtype=float) if not (isinstance(x, np.ndarray) and x.dtype == object) else x
    if allow_vector and a.ndim == 0:
        a = np.full(n, float(a))
    if allow_vector and a.ndim == 1:
        a = as_array(name, a, (n,))
        a = np.diag(a)
    a = as_array(name, a, (n, n))
    v = values(a)
    scale = max(1.0, float(np.max(np.abs(v))))
    if not np.allclose(v, v.T, rtol=0.0, atol=SYMMETRY_RTOL * scale):
        raise NotPositiveDefiniteError(f"{name}: expected a symmetric matrix, got asymmetry {np.max(np.abs(v - v.T)):.3g}")
    w = np.linalg.eigvalsh(0.5 * (v + v.T))
    lo = float(w[0]) if w.size else 0.0
    if definite and lo <= 0.0:
        raise NotPositiveDefiniteError(f"{name}: expected a positive definite matrix, got smallest eigenvalue {lo:.6g}")
    if not definite and lo < -SYMMETRY_RTOL * scale:
        raise NotPositiveDefiniteError(
            f"{name}: expected a positive semidefinite matrix, got smallest eigenvalue {lo:.6g}"
        )
    return a


def as_scalar(name: str, x, *, low: float | None = None, high: float | None = None,
              low_open: bool = False) -> float:
    """A finite float in ``[low, high]`` (``(low, high]`` when ``low_open``).

    Raises:
        ArgumentTypeError: not a real number.
        NonFiniteError: NaN or infinite.
        ConfigError: out of range.
    """
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ArgumentTypeError(f"{name}: expected a real number, got {type(x).__name__}") from None
    if not np.isfinite(v):
        raise NonFiniteError(f"{name}: expected a finite number, got {v}")
    if low is not None and (v <= low if low_open else v < low):
        raise ConfigError(f"{name}: expected {'>' if low_open else '>='} {low}, got {v}")
    if high is not None and v > high:
        raise ConfigError(f"{name}: expected <= {high}, got {v}")
    return v
