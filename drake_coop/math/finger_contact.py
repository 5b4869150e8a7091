"""Point-contact (finger) grasps with Coulomb friction: the object pose from contact points,
friction-cone margins, and the smallest squeeze that keeps every contact in its cone.

Abdallah Sec. III-B models a finger as a no-slip point contact (3 rows of G per contact) and
Sec. V regulates the pairwise interaction forces f_ij = (f_i − f_j)·u_ij (Eq. 15). The paper
assumes the contacts do not slip; these functions tell how far each contact is from slipping
and choose the f_ij references that keep it so.

Conventions as in :mod:`drake_coop.math.grasp`: f_i is the force applied BY contact i ON the
object [N], world components; n_i is the object's outward surface normal at contact i (unit), so
the normal (pushing) force is f_n,i = −f_i·n_i ≥ 0 and the tangential force is
f_t,i = f_i + f_n,i n_i. The friction-cone margin is m_i = μ f_n,i − |f_t,i| [N]: positive
inside the cone, zero on its boundary (sliding), negative outside (impossible for a real
contact: the plant then slides).

Float only (per tick of a monitor or a reference planner, not linearized).
"""

from __future__ import annotations

import numpy as np

from drake_coop.errors import ConfigError, GeometryError
from drake_coop.math._validate import as_array, as_points, as_scalar

__all__ = [
    "COLLINEAR_RTOL",
    "rigid_fit",
    "normal_tangential",
    "friction_margins",
    "pairwise_contact_forces",
    "friction_squeeze",
]

#: Contact points whose second singular value (about their centroid) is below this fraction of
#: the first are collinear: a rigid fit leaves the rotation about their line undetermined.
COLLINEAR_RTOL = 1e-6


def rigid_fit(points_object, points_world, *, check: bool = True):
    """Object pose from three or more contact points: the rigid transform that maps the contact
    points recorded in the object frame at grasp time onto their current world positions, in
    the least-squares sense (Kabsch: the SVD of the points' cross-covariance).

    This is the pose estimate a point-contact grasp gives (Abdallah Sec. VI-A estimates the
    object's pose from the hands' kinematics; with fingers, the contact points alone carry it).
    Exact while the contacts neither slip nor roll; rolling moves the contact points on the
    object and the fit degrades gracefully (docs/guide/fingers.md).

    Args:
        points_object: c_i, the contact points in the object frame O, shape (k, 3) [m], k ≥ 3.
        points_world: p_i, the same contacts now, world frame, shape (k, 3) [m].
        check: validate the arguments and the object points' geometry (a per-tick caller that
            checked ``points_object`` once passes False).

    Returns:
        (p_WO (3,) [m], R_WO (3, 3)) with p_i ≈ p_WO + R_WO c_i.

    Raises:
        GeometryError: fewer than 3 points, or collinear points (rotation undetermined).
    """
    if not check:
        C, P = points_object, points_world
        cc, pc = C.mean(axis=0), P.mean(axis=0)
        U, _, Vt = np.linalg.svd((C - cc).T @ (P - pc))
        d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
        R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
        return pc - R @ cc, R
    C = as_points("points_object", points_object).astype(float)
    P = as_array("points_world", points_world, C.shape).astype(float)
    if C.shape[0] < 3:
        raise GeometryError(
            f"points_object: a rigid fit needs >= 3 contact points, got {C.shape[0]}"
        )
    cc, pc = C.mean(axis=0), P.mean(axis=0)
    A, B = C - cc, P - pc
    s = np.linalg.svd(A, compute_uv=False)
    if not s[0] > 0.0 or s[1] <= COLLINEAR_RTOL * s[0]:
        raise GeometryError(
            "points_object: the contact points are collinear (singular values "
            f"{s.tolist()}), so the rotation about their line is undetermined; use >= 3 "
            "non-collinear contacts"
        )
    H = A.T @ B
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    return pc - R @ cc, R


def normal_tangential(f, normals):
    """Per contact, the normal (pushing) force f_n = −f·n and the tangential force f_t.

    Args:
        f: contact forces on the object, shape (k, 3) [N].
        normals: the object's outward unit normals at the contacts, shape (k, 3).

    Returns:
        (f_n (k,) [N], f_t (k, 3) [N]).
    """
    F = as_points("f", f).astype(float)
    N = _unit_normals(normals, F.shape[0])
    fn = -np.einsum("ij,ij->i", F, N)
    return fn, F + fn[:, None] * N


def friction_margins(f, normals, mu: float):
    """Friction-cone margins m_i = μ f_n,i − |f_t,i| [N] (positive: inside the cone).

    Args:
        f: contact forces on the object, shape (k, 3) [N].
        normals: outward unit normals, shape (k, 3).
        mu: Coulomb friction coefficient, ≥ 0.

    Returns:
        m, shape (k,) [N].
    """
    m = as_scalar("mu", mu, low=0.0)
    fn, ft = normal_tangential(f, normals)
    return m * fn - np.linalg.norm(ft, axis=1)


def pairwise_contact_forces(points, wrench, squeeze, pairs=None):
    """The contact forces that balance ``wrench`` with the pairwise interaction forces f_ij all
    equal to ``squeeze`` (three contacts: 9 unknowns, 6 + 3 equations).

    Solves Gᵀ f = wrench (Abdallah Eq. 14, the net contact wrench about O) together with
    (f_i − f_j)·u_ij = squeeze for every pair (Eq. 15).

    Args:
        points: r_i, contact points relative to the object reference point O, shape (3, 3) [m].
        wrench: the net wrench the contacts must apply on the object (force [N], torque about O
            [N·m]), shape (6,): for a static hold, −(m g + F_ext).
        squeeze: f_ij [N] for every pair (a scalar, or one per pair).
        pairs: the three pairs (default (0, 1), (1, 2), (0, 2)).

    Returns:
        f, shape (3, 3) [N].

    Raises:
        GeometryError: collinear or coincident contacts (no unique solution).
    """
    from drake_coop.math.grasp import grasp_matrix, unit_vector

    r = as_points("points", points).astype(float)
    if r.shape[0] != 3:
        raise GeometryError(f"points: expected 3 contacts, got {r.shape[0]}")
    w = as_array("wrench", wrench, (6,)).astype(float)
    pairs = [(0, 1), (1, 2), (0, 2)] if pairs is None else [tuple(p) for p in pairs]
    s = np.broadcast_to(np.asarray(squeeze, float), (len(pairs),))
    G = grasp_matrix(r, "point")
    A = np.zeros((6 + len(pairs), 9))
    A[:6] = G.T
    for row, (i, j) in enumerate(pairs, start=6):
        u = unit_vector(r[i], r[j])
        A[row, 3 * i : 3 * i + 3] = u
        A[row, 3 * j : 3 * j + 3] = -u
    sv = np.linalg.svd(A, compute_uv=False)
    if sv[-1] <= 1e-9 * sv[0]:
        raise GeometryError(
            "points: the contacts are collinear or degenerate; the balance and pairwise-squeeze "
            "equations have no unique solution"
        )
    return np.linalg.solve(A, np.concatenate([w, s])).reshape(3, 3)


def friction_squeeze(
    points, normals, wrench, mu: float, *, margin: float = 0.0, s_max=None, pattern=None
):
    """The smallest equal pairwise squeeze f_ij = s that keeps every contact inside its friction
    cone by ``margin`` while the contacts apply ``wrench`` (see :func:`pairwise_contact_forces`).

    The contact forces are affine in s, so each margin μ f_n,i(s) − |f_t,i(s)| is concave in s
    and the feasible s form one interval; its lower end is found by bracketing (s = 1, 2, 4, …)
    and bisection (to 1e-9 relative). A feasible interval bounded above and narrower than the
    bracketing step can be missed (then ConfigError); with squeeze directions that press
    every contact harder, as in the shipped grasps, the interval is open upwards.

    Args:
        points: r_i relative to O, shape (3, 3) [m].
        normals: outward unit normals, shape (3, 3).
        wrench: net contact wrench on the object, shape (6,) [N, N·m].
        mu: friction coefficient > 0.
        margin: required margin [N], ≥ 0.
        s_max: upper bound of the search [N] (default 1e4).
        pattern: the pairs' f_ij per unit squeeze, shape (3,) (default (1, 1, 1): all equal;
            the reference is then s × pattern).

    Returns:
        s [N].

    Raises:
        ConfigError: no squeeze up to ``s_max`` gives the margin (the wrench cannot be held by
            friction at these contacts, e.g. μ too small for this geometry).
    """
    m_req = as_scalar("margin", margin, low=0.0)
    mu_v = as_scalar("mu", mu, low=0.0)
    if not mu_v > 0.0:
        raise ConfigError(f"mu: expected > 0 for a friction grasp, got {mu!r}")
    N = _unit_normals(normals, 3)
    hi = 1e4 if s_max is None else float(s_max)
    # f(s) = f_0 + s f_1: the balance of the wrench, and the unit equal squeeze
    f0 = pairwise_contact_forces(points, wrench, 0.0)
    unit = np.ones(3) if pattern is None else as_array("pattern", pattern, (3,)).astype(float)
    f1 = pairwise_contact_forces(points, np.zeros(6), unit)
    fn0, fn1 = -np.einsum("ij,ij->i", f0, N), -np.einsum("ij,ij->i", f1, N)
    ft0, ft1 = f0 + fn0[:, None] * N, f1 + fn1[:, None] * N

    def worst(s):
        return float(np.min(mu_v * (fn0 + s * fn1) - np.linalg.norm(ft0 + s * ft1, axis=1)))

    def ok(s):
        return worst(s) >= m_req

    if ok(0.0):
        # the wrench alone already presses every contact inside its cone: the lower end of the
        # feasible interval is at or below zero (a negative f_ij pulls the contacts apart)
        lo_s, hi_s = -hi, 0.0
        if ok(lo_s):
            return lo_s
    else:
        s = 1.0
        while s < hi and not ok(s):
            s *= 2.0
        s = min(s, hi)
        if not ok(s):
            raise ConfigError(
                f"mu: no squeeze up to {hi:g} N keeps every contact {m_req:g} N inside a "
                f"friction cone of mu = {mu_v:g} (best margin {worst(s):.3g} N): the wrench "
                "cannot be held by friction at these contacts"
            )
        lo_s, hi_s = (s / 2.0 if s > 1.0 else 0.0), s
    for _ in range(200):
        mid = 0.5 * (lo_s + hi_s)
        if ok(mid):
            hi_s = mid
        else:
            lo_s = mid
        if hi_s - lo_s <= 1e-9 * max(1.0, abs(hi_s)):
            break
    return hi_s


def _unit_normals(normals, k):
    N = as_array("normals", normals, (k, 3)).astype(float)
    norms = np.linalg.norm(N, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-6):
        raise GeometryError(f"normals: expected unit vectors, got norms {norms.tolist()}")
    return N
