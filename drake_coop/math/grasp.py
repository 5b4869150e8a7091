"""Grasp kinematics and contact forces, Abdallah Sec. III and V.

Contacts are described by r_i, the vector from the object reference point O to contact i, in
world-aligned components [m]. Object velocities are ẏ = (v, ω): v the velocity of O, ω the
angular velocity, both in the world frame. Contact velocities ẋ are stacked contact by contact:
(v_1, ω_1, v_2, ω_2, …) for a hand grasp (rigid contact, 6 rows per contact) and
(v_1, v_2, …) for a finger grasp (no-slip point contact, 3 rows per contact), Abdallah Sec. III-B.
Contact forces f are stacked like the rows of G: (f_1, t_1, f_2, t_2, …) for hands and
(f_1, f_2, …) for fingers, each the force [N] / torque [N·m] applied BY the contact ON the
object, so that Gᵀf is the net contact wrench about O (Abdallah Eq. 14).

All per-tick functions accept float arrays and numpy object arrays of Drake's ``AutoDiffXd``.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence

import numpy as np

from drake_coop.errors import ConfigError, GeometryError, ShapeError, UnknownNameError
from drake_coop.math._linalg import RANK_RTOL, cross, null_space
from drake_coop.math._validate import (
    as_array,
    as_pairs,
    as_points,
    scalar_value,
    values,
    zeros_like,
)

__all__ = [
    "ContactKind",
    "GRASP_TYPES",
    "COINCIDENT_ATOL",
    "rows_per_contact",
    "grasp_matrix",
    "velocity_product",
    "unit_vector",
    "interaction_force",
    "interaction_forces",
    "internal_force_basis",
]


class ContactKind(str, enum.Enum):
    """The kind of a grasp contact, used by every layer (math, plant, systems, controllers).

    A rigid ``HAND`` contact constrains v_i and ω_i and transmits force and torque (6 rows of G
    and of f); a no-slip ``POINT`` contact (Abdallah's "finger", Sec. III-B) constrains v_i only
    and transmits force (3 rows). A ``str`` enum: ``ContactKind.HAND == "hand"``.
    """

    HAND = "hand"
    POINT = "point"

    @property
    def rows(self) -> int:
        """Rows of G (and entries of f) per contact: 6 or 3."""
        return 6 if self is ContactKind.HAND else 3

    @classmethod
    def parse(cls, value) -> ContactKind:
        """A ContactKind from itself or its name; "finger" is accepted for ``POINT`` (the papers'
        word).

        Raises:
            UnknownNameError: not a contact kind.
        """
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            if value == "finger":
                return cls.POINT
            try:
                return cls(value)
            except ValueError:
                pass
        raise UnknownNameError(
            f"grasp: expected one of {', '.join(map(repr, GRASP_TYPES))}, got {value!r}"
        )

    @classmethod
    def of_rows(cls, rows: int) -> ContactKind:
        """The kind with ``rows`` rows per contact (6 or 3)."""
        if rows == 6:
            return cls.HAND
        if rows == 3:
            return cls.POINT
        raise ShapeError(f"rows: expected 6 (hand) or 3 (point) rows per contact, got {rows}")

    @classmethod
    def common(cls, kinds) -> ContactKind:
        """The one kind shared by every contact of a grasp.

        Raises:
            ConfigError: mixed hand and point contacts.
        """
        parsed = {cls.parse(k) for k in kinds}
        if len(parsed) != 1:
            raise ConfigError(
                f"contacts: expected all hand or all point contacts, got "
                f"{sorted(k.value for k in parsed)}"
            )
        return parsed.pop()


#: Valid grasp names: "hand", "point" and "finger" (an alias of "point", the papers' word).
GRASP_TYPES = ("hand", "point", "finger")

#: Two contact points closer than this [m] have no defined unit vector u_ij.
COINCIDENT_ATOL = 1e-9


def rows_per_contact(grasp) -> int:
    """Rows of G per contact: 6 for "hand", 3 for "point" ("finger").

    Raises:
        UnknownNameError: ``grasp`` is not one of :data:`GRASP_TYPES`.
    """
    return ContactKind.parse(grasp).rows


def grasp_matrix(contact_points, grasp: str) -> np.ndarray:
    """Grasp matrix G of ẍ = Gÿ + h, Abdallah Eq. (4) (rows of Sec. III-B).

    Each contact contributes the rows [I₃  −r_i×] (linear velocity v_i = v + ω × r_i) and, for
    a hand grasp, [0  I₃] (angular velocity ω_i = ω).

    Args:
        contact_points: r_i, vectors from the object reference point O to the contacts in
            world components, shape (n, 3) [m].
        grasp: "hand" or "point" (or "finger"), see :class:`ContactKind`.

    Returns:
        G, shape (6n, 6) for hands (rows v_1, ω_1, v_2, ω_2, …) or (3n, 6) for fingers
        (rows v_1, v_2, …); columns (v, ω) of the object. Object dtype for AutoDiffXd input.

    Raises:
        UnknownNameError: unknown ``grasp``.
        ShapeError, NonFiniteError: bad ``contact_points``.
    """
    k = rows_per_contact(grasp)
    r = as_points("contact_points", contact_points)
    n = r.shape[0]
    G = zeros_like((n, k, 6), r)
    G[:, 0, 0] = G[:, 1, 1] = G[:, 2, 2] = 1.0
    # −r× = [[0, r_z, −r_y], [−r_z, 0, r_x], [r_y, −r_x, 0]]
    G[:, 0, 4] = r[:, 2]
    G[:, 0, 5] = -r[:, 1]
    G[:, 1, 3] = -r[:, 2]
    G[:, 1, 5] = r[:, 0]
    G[:, 2, 3] = r[:, 1]
    G[:, 2, 4] = -r[:, 0]
    if k == 6:
        G[:, 3, 3] = G[:, 4, 4] = G[:, 5, 5] = 1.0
    return G.reshape(n * k, 6)


def velocity_product(
    omega, contact_points, grasp: str, *, v_rel=None, a_rel=None, alpha_rel=None
) -> np.ndarray:
    """Velocity-product and relative-acceleration term h of ẍ = Gÿ + h, Abdallah Eqs. (3)–(4).

    Per contact, the linear rows are ω × (ω × r_i) + 2 ω × v_rel_i + a_rel_i and, for hands,
    the angular rows are α_rel_i. Relative terms default to zero (rigid grasp).

    Args:
        omega: object angular velocity ω in world components, shape (3,) [rad/s].
        contact_points: r_i, shape (n, 3) [m] (see :func:`grasp_matrix`).
        grasp: "hand" or "point" (or "finger"), see :class:`ContactKind`.
        v_rel: first derivative of r_i in the object frame B, world components, shape (n, 3) [m/s].
        a_rel: second derivative of r_i in the object frame B, world components, shape (n, 3)
            [m/s²].
        alpha_rel: angular acceleration of contact frame i relative to B, shape (n, 3) [rad/s²];
            hand grasps only.

    Returns:
        h, shape (6n,) for hands or (3n,) for fingers, stacked like the rows of G.

    Raises:
        UnknownNameError: unknown ``grasp``.
        ShapeError, NonFiniteError: bad arguments; ``alpha_rel`` given for a finger grasp.
    """
    k = rows_per_contact(grasp)
    r = as_points("contact_points", contact_points)
    w = as_array("omega", omega, (3,))
    n = r.shape[0]
    # ω × (ω × r) = ω (ω·r) − r (ω·ω)
    lin = np.outer(r @ w, w) - (w @ w) * r
    if v_rel is not None:
        lin = lin + 2.0 * cross(w, as_array("v_rel", v_rel, (n, 3)))
    if a_rel is not None:
        lin = lin + as_array("a_rel", a_rel, (n, 3))
    if k == 3:
        if alpha_rel is not None:
            raise ShapeError(
                "alpha_rel: a finger grasp constrains no angular motion, expected None, "
                f"got shape {np.shape(alpha_rel)}"
            )
        return lin.reshape(3 * n)
    if alpha_rel is None:
        ang = zeros_like((n, 3), lin)
    else:
        ang = as_array("alpha_rel", alpha_rel, (n, 3))
    return np.concatenate([lin, ang], axis=1).reshape(6 * n)


def unit_vector(p_i, p_j) -> np.ndarray:
    """Unit vector u_ij from contact point i to contact point j, Abdallah Eq. (15).

    Args:
        p_i, p_j: positions of contacts i and j in a common frame, shape (3,) [m] (world
            positions or the r_i of :func:`grasp_matrix`; only the difference matters).

    Returns:
        u_ij = (p_j − p_i)/|p_j − p_i|, shape (3,).

    Raises:
        GeometryError: the points are closer than :data:`COINCIDENT_ATOL`.
    """
    d = as_array("p_j", p_j, (3,)) - as_array("p_i", p_i, (3,))
    d2 = d @ d
    dist2 = scalar_value(d2)
    if dist2 <= COINCIDENT_ATOL**2:
        raise GeometryError(
            f"p_i, p_j: expected distinct contact points (> {COINCIDENT_ATOL} m apart), "
            f"got distance {np.sqrt(dist2):.3g} m"
        )
    return d / np.sqrt(d2)


def interaction_force(f_i, f_j, p_i, p_j):
    """Interaction (squeeze) force f_ij = (f_i − f_j)·u_ij, Abdallah Eq. (15) (erratum: f_i − f_j).

    f_i, f_j are the forces applied BY contacts i and j ON the object and u_ij points from
    contact i to contact j, so squeezing (both contacts pushing toward each other) is positive
    and pulling apart is negative. A symmetric squeeze with force magnitude s at each contact
    gives f_ij = 2s. The value is symmetric: f_ji = f_ij.

    Args:
        f_i, f_j: contact forces on the object, shape (3,) [N].
        p_i, p_j: contact positions, shape (3,) [m].

    Returns:
        f_ij, a scalar [N] (AutoDiffXd for AutoDiffXd input).

    Raises:
        GeometryError: coincident contact points.
    """
    u = unit_vector(p_i, p_j)
    return (as_array("f_i", f_i, (3,)) - as_array("f_j", f_j, (3,))) @ u


def interaction_forces(
    f, contact_points, grasp: str, pairs: Sequence[tuple[int, int]]
) -> np.ndarray:
    """Interaction forces f_ij of several contact pairs from stacked contact forces, Abdallah Eq.
    (15).

    Args:
        f: contact forces/torques on the object stacked like the rows of G, shape (6n,) for
            hands or (3n,) for fingers [N, N·m]; only the forces enter.
        contact_points: r_i, shape (n, 3) [m].
        grasp: "hand" or "point" (or "finger"), see :class:`ContactKind`.
        pairs: contact index pairs (i, j), zero-based.

    Returns:
        f_ij for each pair, shape (len(pairs),) [N] (see :func:`interaction_force` for the sign).
    """
    k = rows_per_contact(grasp)
    r = as_points("contact_points", contact_points)
    n = r.shape[0]
    fa = as_array("f", f, (k * n,)).reshape(n, k)
    out = [interaction_force(fa[i, :3], fa[j, :3], r[i], r[j]) for i, j in as_pairs(pairs, n)]
    return np.array(out, dtype=object if (fa.dtype == object or r.dtype == object) else float)


def internal_force_basis(G) -> np.ndarray:
    """Orthonormal basis of the internal forces, the null space of Gᵀ, Abdallah Sec. V / Eq. (14).

    Internal contact forces f_N = B λ leave the net contact wrench Gᵀ f unchanged. Computed by
    SVD of the float values (not a per-tick function); singular values of G below
    ``RANK_RTOL · max(G.shape) · σ_max`` (RANK_RTOL = 1e-10) count as zero.

    Args:
        G: grasp matrix, shape (m, 6) with m = 6n (hands) or 3n (fingers).

    Returns:
        B with orthonormal columns, shape (m, m − rank G): (6n, 6n − 6) for hands and
        (3n, 3n − 6) for non-collinear fingers.
    """
    Gv = values(as_array("G", G, (None, 6)))
    return null_space(Gv.T, rtol=RANK_RTOL)
