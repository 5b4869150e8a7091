"""Argument checks shared by the math layer.

Every public math function validates its inputs with these helpers so that bad input fails
early with a message naming the argument, the expectation and what arrived (never a NaN
result). They accept float arrays and numpy object arrays of Drake's ``AutoDiffXd`` (the
closed loop is linearized by autodiff); finiteness is checked on the values in both cases.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.linalg import blas

from drake_coop.errors import (
    ArgumentTypeError,
    ConfigError,
    DrakeCoopError,
    NonFiniteError,
    NotPositiveDefiniteError,
    ShapeError,
    check_finite,
)

#: Tolerance for symmetry checks of gain matrices, relative to their largest entry.
SYMMETRY_RTOL = 1e-9

_F64 = np.dtype(np.float64)
_ZEROS: dict[int, np.ndarray] = {}
_ddot = blas.ddot
_isfinite = math.isfinite


def is_float(a: np.ndarray) -> bool:
    """True when ``a`` holds plain floats (not AutoDiffXd objects)."""
    return a.dtype != object


def is_object(*arrays) -> bool:
    """True when any argument is a numpy object array (AutoDiffXd entries)."""
    for a in arrays:
        if isinstance(a, np.ndarray) and a.dtype == object:
            return True
    return False


def scalar_value(x) -> float:
    """Float value of a scalar (AutoDiffXd or float), for branching decisions only."""
    return x.value() if hasattr(x, "value") else float(x)


def zero_vector(n: int) -> np.ndarray:
    """A cached read-only float zero vector of length n (for BLAS finiteness tests)."""
    z = _ZEROS.get(n)
    if z is None:
        if len(_ZEROS) > 256:
            _ZEROS.clear()
        z = np.zeros(n)
        z.flags.writeable = False
        _ZEROS[n] = z
    return z


def zeros_like(shape, like: np.ndarray) -> np.ndarray:
    """Float zeros, or an object array of float zeros (when ``like`` is an object array) that
    AutoDiffXd entries can be stored in."""
    if like.dtype == object:
        return np.full(shape, 0.0, dtype=object)
    return np.zeros(shape)


def all_finite(a: np.ndarray) -> bool:
    """True when every entry of the float array ``a`` is finite.

    x·0 = 0 for every finite x while NaN·0 = inf·0 = NaN, so one BLAS ddot with zeros decides
    the finiteness of all entries: 0.5 µs against 3 µs for np.isfinite(a).all(). The raw f2py
    ddot also leaves numpy's floating-point warnings (inf·0) out of it.
    """
    n = a.size
    return n == 0 or _isfinite(_ddot(a.ravel("K"), zero_vector(n)))


def values(a: np.ndarray) -> np.ndarray:
    """Float values of ``a`` (strips AutoDiffXd derivatives; identity for floats)."""
    if a.dtype != object:
        return a
    flat = [x.value() if hasattr(x, "value") else float(x) for x in a.ravel()]
    return np.asarray(flat, dtype=float).reshape(a.shape)


def _shape_str(shape: Sequence[int | None]) -> str:
    return (
        "("
        + ", ".join("n" if s is None else str(s) for s in shape)
        + ("," if len(shape) == 1 else "")
        + ")"
    )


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
    # Fast path for the per-tick float arrays: a finite float64 array of the expected shape is
    # returned as is (the slow path below returns the same object for such input).
    if (
        type(x) is np.ndarray
        and x.dtype == _F64
        and shape is not None
        and x.ndim == len(shape)
        and all(e is None or e == s for e, s in zip(shape, x.shape))
        and all_finite(x)
    ):
        return x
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
            raise NonFiniteError(
                f"{name}: expected finite entries, got {np.count_nonzero(~np.isfinite(a))} "
                "non-finite"
            )
    elif not np.all(np.isfinite(values(a))):
        raise NonFiniteError(f"{name}: expected finite entries (AutoDiffXd values are not finite)")
    return a


def as_square(name: str, x, n: int | None = None) -> np.ndarray:
    """Like :func:`as_array` for a square matrix of size ``n`` (any size when ``None``)."""
    a = as_array(name, x, (n, n))
    if a.shape[0] != a.shape[1]:
        raise ShapeError(f"{name}: expected a square matrix, got shape {a.shape}")
    return a


def as_gain_matrix(
    name: str, x, n: int, *, definite: bool = True, allow_vector: bool = True
) -> np.ndarray:
    """A symmetric gain matrix of size ``n``: positive definite, or semidefinite when ``definite``
    is False.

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
        raise NotPositiveDefiniteError(
            f"{name}: expected a symmetric matrix, got asymmetry {np.max(np.abs(v - v.T)):.3g}"
        )
    w = np.linalg.eigvalsh(0.5 * (v + v.T))
    lo = float(w[0]) if w.size else 0.0
    if definite and lo <= 0.0:
        raise NotPositiveDefiniteError(
            f"{name}: expected a positive definite matrix, got smallest eigenvalue {lo:.6g}"
        )
    if not definite and lo < -SYMMETRY_RTOL * scale:
        raise NotPositiveDefiniteError(
            f"{name}: expected a positive semidefinite matrix, got smallest eigenvalue {lo:.6g}"
        )
    return a


def as_scalar(
    name: str, x, *, low: float | None = None, high: float | None = None, low_open: bool = False
) -> float:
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
    check_finite(name, v, None, error=NonFiniteError)
    if low is not None and (v <= low if low_open else v < low):
        raise ConfigError(f"{name}: expected {'>' if low_open else '>='} {low}, got {v}")
    if high is not None and v > high:
        raise ConfigError(f"{name}: expected <= {high}, got {v}")
    return v


def as_vector(name: str, x) -> np.ndarray:
    """A scalar (float or AutoDiffXd) or a 1-D array as a finite 1-D array, shape (k,)."""
    if hasattr(x, "value") and not isinstance(x, np.ndarray):
        x = np.array([x], dtype=object)
    a = as_array(name, x)
    if a.ndim > 1:
        raise ShapeError(f"{name}: expected a scalar or shape (k,), got shape {a.shape}")
    return a.reshape(-1)


def as_points(name: str, x) -> np.ndarray:
    """Contact points (or vectors r_i), shape (n, 3) with n >= 1."""
    r = as_array(name, x, (None, 3))
    if r.shape[0] == 0:
        raise ShapeError(f"{name}: expected at least one contact, shape (n, 3), got {r.shape}")
    return r


def as_pairs(pairs, n: int) -> list[tuple[int, int]]:
    """Validated contact index pairs (i, j), 0 <= i, j < n, i != j."""
    try:
        out = [(int(i), int(j)) for i, j in pairs]
    except (TypeError, ValueError):
        raise ArgumentTypeError(
            f"pairs: expected a sequence of (i, j) contact index pairs, got {pairs!r}"
        ) from None
    for i, j in out:
        if not (0 <= i < n and 0 <= j < n) or i == j:
            raise ShapeError(
                f"pairs: expected distinct contact indices in [0, {n}), got ({i}, {j})"
            )
    return out


def as_gain(name: str, x, n: int, *, definite: bool) -> np.ndarray:
    """A validated gain matrix (:func:`as_gain_matrix`) as a read-only float n×n array; every
    failure is a ConfigError naming ``name`` (gains are configuration)."""
    try:
        a = as_gain_matrix(name, x, n, definite=definite)
    except DrakeCoopError as err:
        raise ConfigError(str(err)) from err
    except (TypeError, ValueError) as err:
        raise ConfigError(
            f"{name}: expected a number, a list of {n} numbers or a {n}×{n} nested list, "
            f"got {x!r} ({err})"
        ) from None
    a = np.array(values(a), dtype=float)
    a.setflags(write=False)
    return a


def as_gain_vector(name: str, x, n: int, *, strict: bool = True) -> np.ndarray:
    """A scalar (broadcast) or shape (n,) array of finite gains (float or AutoDiffXd), each > 0
    (``strict``) or >= 0.

    Raises:
        ShapeError, NonFiniteError: bad shape or entries.
        ConfigError: an entry is not positive (or negative when not ``strict``).
    """
    a = x if isinstance(x, np.ndarray) and x.dtype == object else np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = np.full(n, a.item() if a.dtype != object else a[()], dtype=a.dtype)
    a = as_array(name, a, (n,))
    v = values(a).tolist()
    if not all((e > 0.0) if strict else (e >= 0.0) for e in v):
        raise ConfigError(
            f"{name}: expected {'positive' if strict else 'non-negative'} entries, got {v}"
        )
    return a


def as_diagonal_or_matrix(name: str, x, m: int) -> np.ndarray:
    """A gain given as a (m, m) matrix or its (m,) diagonal (no definiteness check)."""
    if type(x) is np.ndarray and x.ndim == 2:
        return as_array(name, x, (m, m))
    return as_array(name, x, (m,))
