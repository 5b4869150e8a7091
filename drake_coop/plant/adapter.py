"""The one adapter between Drake's spatial-vector order and the papers' order.

Drake orders spatial vectors (velocities V, accelerations A, forces F) as (angular, linear):
``V = (ω, v)``, ``F = (τ, f)``. The math layer follows the papers: (linear, angular),
``ẏ = (v, ω)`` (Abdallah Eq. 1), wrenches ``(f, τ)``. Every conversion in drake_coop goes
through the functions below; nothing else permutes spatial vectors.

All functions accept float arrays and numpy object arrays (AutoDiffXd) alike.
"""

from __future__ import annotations

import numpy as np

from drake_coop.errors import ShapeError

#: Row permutation taking Drake's (angular, linear) to the papers' (linear, angular). It is its
#: own inverse.
DRAKE_TO_PAPER = np.array([3, 4, 5, 0, 1, 2])


_INDEX_CACHE: dict = {}


def _check6(name: str, a: np.ndarray) -> None:
    if a.shape[0] % 6:
        raise ShapeError(
            f"{name}: expected a multiple of 6 rows (stacked spatial vectors), got shape {a.shape}"
        )


def _permutation(rows: int) -> np.ndarray:
    idx = _INDEX_CACHE.get(rows)
    if idx is None:
        k = rows // 6
        idx = (DRAKE_TO_PAPER[None, :] + 6 * np.arange(k)[:, None]).ravel()
        _INDEX_CACHE[rows] = idx
    return idx


def spatial_to_paper(x) -> np.ndarray:
    """Drake (angular, linear) → papers (linear, angular), for one or several stacked 6-vectors.

    Args:
        x: shape (6k,) or (6k, m) (e.g. a stacked spatial Jacobian), in Drake's order.
    Returns:
        Same shape, each 6-row block reordered to (linear, angular).
    """
    a = np.asarray(x)
    _check6("x", a)
    return a[_permutation(a.shape[0])]


def spatial_to_drake(x) -> np.ndarray:
    """Papers (linear, angular) → Drake (angular, linear); the inverse of
    :func:`spatial_to_paper`."""
    return spatial_to_paper(x)  # the block permutation is an involution


def spatial_force_to_paper(F) -> np.ndarray:
    """A pydrake ``SpatialForce`` → wrench (f, τ) in the papers' order, shape (6,)."""
    return np.concatenate([F.translational(), F.rotational()])


def paper_to_spatial_force(w, T=float):
    """A wrench (f, τ) in the papers' order, shape (6,) → a pydrake ``SpatialForce_[T]``.

    Args:
        w: (f [N], τ [N·m]), shape (6,); floats, or AutoDiffXd entries when ``T`` is AutoDiffXd.
        T: the scalar type of the result (float or AutoDiffXd).
    """
    from pydrake.multibody.math import SpatialForce_

    w = np.asarray(w, dtype=float if T is float else object)
    if w.shape != (6,):
        raise ShapeError(f"w: expected a wrench of shape (6,) (force, torque), got {w.shape}")
    if T is not float:
        w = np.array([x if isinstance(x, T) else T(float(x)) for x in w], dtype=object)
    return SpatialForce_[T](tau=w[3:], f=w[:3])


def spatial_velocity_to_paper(V) -> np.ndarray:
    """A pydrake ``SpatialVelocity`` (or ``SpatialAcceleration``) → (v, ω), shape (6,)."""
    return np.concatenate([V.translational(), V.rotational()])
