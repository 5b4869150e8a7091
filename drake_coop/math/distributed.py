"""Distributed impedance: grasp map, internal forces, reference forces and the per-arm law (Szewczyk
Sec. 2).

Implements J. Szewczyk, F. Plumet, P. Bidaud, "Planning and Controlling Cooperating Robots
through Distributed Impedance" (J. Robotic Systems 19(6), 2002), Section 2: the grasp matrix W
of point contacts (Eq. 4), its right inverse W♯ and the internal-force basis N (Eq. 7), the
object dynamics terms Λ°, C° (Eq. 2), the desired contact forces F̃ (Eqs. 12-13), the
additional reference trajectory filter X̃₊ = F̃/(B p + K) (Eq. 14) and the force-based
impedance law of each arm (Eqs. 8-10).

Conventions: all vectors in base-frame components unless a contact frame is given; the object
reference point O° is the mass centre; wrenches are (force; moment) — linear first; SI units.
``F`` always denotes the force an effector applies ON the object; the arm feels −F.
Scalar-generic (float or numpy object arrays of AutoDiffXd): ``grasp_map``, ``right_inverse``,
``contact_forces``, ``object_dynamics_terms``, ``desired_contact_forces``, the reference filter
and ``impedance_operational_force``.

Errata of the transcription (evidence in tests/math/test_distributed.py):

- Eq. (4) prints −S(rⁱ) in the moment rows. The moment of Fⁱ about O° is rⁱ × Fⁱ = +S(rⁱ)Fⁱ,
  which is also what Eq. (5) Ẋ = WᵀV° (contact velocity v + Ω × rⁱ) and the numbers of
  Eq. (38) require (contact 1 at (0, −r), contact 2 at (0, +r), contact-frame y axes toward
  the centre give the third row (r, 0, r, 0) only with +S).
- Eq. (8) lost its tildes: −Fⁱ = Mⁱ(Ẍⁱ − X̃̈ⁱ) + Bⁱ(Ẋⁱ − X̃̇ⁱ) + Kⁱ(Xⁱ − X̃ⁱ) (papers/README).
- Eq. (10): from Eqs. (8)-(9) the term Λ M⁻¹(B ė + K e) enters with a minus sign and the
  reference acceleration term Λ X̃̈ is missing (and "Ẋ − X̃" should read Ẋ − X̃̇); see
  :func:`impedance_operational_force` for the derivation.
- Eq. (12): uⁱᵀ = (0_{3×3(i−1)}, I₃, 0_{3×3(n−i)}) (printed n − i + 1, which is 3 columns too many).
- Eq. (39): reproduced with the contact frames at orientation θ (rows 1-2) and the object at
  θ + δθ, i.e. δθ = θ_object − θ_frames; with the printed definition δθ = θ̃ − θ the sin(δθ)
  entries of the third row change sign (frames at the desired θ̃, object at θ).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from drake_coop.errors import (
    ConfigError,
    GeometryError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math._linalg import (
    cholesky_checked,
    null_space,
    numerical_rank,
    right_pinv,
    skew,
    solve,
)
from drake_coop.math._validate import (
    as_array,
    as_diagonal_or_matrix,
    as_gain_vector,
    as_scalar,
    is_float,
    is_object,
    values,
)

__all__ = [
    "ROTATION_ATOL",
    "INTERNAL_FORCE_ATOL",
    "ObjectDynamicsTerms",
    "TargetImpedance",
    "contact_force_component",
    "contact_forces",
    "desired_contact_forces",
    "grasp_map",
    "impedance_operational_force",
    "grasp_map_null_space",
    "object_dynamics_terms",
    "planar_object_dynamics_terms",
    "planar_pair_internal_force_basis",
    "reference_filter_derivative",
    "reference_filter_static",
    "reference_filter_step",
    "right_inverse",
]

#: Tolerance on ‖R Rᵀ − I‖_max for contact-frame rotation matrices.
ROTATION_ATOL = 1e-9
#: Tolerance on ‖W N‖_max relative to ‖W‖_max ‖N‖_max for an internal-force basis N.
INTERNAL_FORCE_ATOL = 1e-9


# ----------------------------------------------------------------------------------------------
# grasp map, Eqs. (3)-(7)


def _check_rotations(R: np.ndarray, d: int) -> None:
    v = values(R)
    err = np.max(np.abs(v @ v.transpose(0, 2, 1) - np.eye(d)), axis=(1, 2))
    det = np.linalg.det(v)
    for i in range(v.shape[0]):
        if not (err[i] <= ROTATION_ATOL and det[i] > 0.0):
            raise GeometryError(
                f"contact_rotations[{i}]: expected a rotation matrix (R Rᵀ = I, det R = +1), "
                f"got ‖R Rᵀ − I‖ = {err[i]:.3g}, det R = {det[i]:.6g}"
            )


def grasp_map(contact_points, *, contact_rotations=None, planar: bool = False) -> np.ndarray:
    """Grasp matrix W of point contacts, F° = W F, Szewczyk Eq. (4) (moment rows +S(rⁱ), see
    erratum).

    Column block i is [I₃; S(rⁱ)] (3-D, W is 6 × 3n) or [[1, 0], [0, 1], [−r_y, r_x]]
    (planar, W is 3 × 2n, rows F_x, F_y, M_z), where rⁱ = O°Oⁱ is the vector from the object
    reference point to contact i in base components. With ``contact_rotations`` the contact
    forces are given in contact-frame coordinates, Fⁱ_base = Rⁱ Fⁱ_local, and block i becomes
    W_i Rⁱ (the form of Eq. 38). Then Ẋ = Wᵀ V° (Eq. 5) gives the contact velocities in the
    same coordinates. Scalar-generic.

    Args:
        contact_points: rⁱ stacked row-wise, shape (n, 3), or (n, 2) when ``planar`` [m].
        contact_rotations: optional Rⁱ (contact frame → base), shape (n, 3, 3) or (n, 2, 2).
        planar: planar grasp (forces in the x-y plane, moment about z).

    Returns:
        W, shape (6, 3n) or (3, 2n) [1 and m].

    Raises:
        ShapeError, NonFiniteError: bad shapes or entries.
        GeometryError: a contact rotation is not a rotation matrix.
    """
    d = 2 if planar else 3
    r = as_array("contact_points", contact_points, (None, d))
    n = r.shape[0]
    if n == 0:
        raise ShapeError(f"contact_points: expected at least one contact, got shape {r.shape}")
    obj = not is_float(r)
    R = None
    if contact_rotations is not None:
        R = as_array("contact_rotations", contact_rotations, (n, d, d))
        _check_rotations(R, d)
        obj = obj or not is_float(R)
    dt = object if obj else float
    if planar:
        top = np.zeros((n, 2, 2), dtype=dt)
        top[:, 0, 0] = 1.0
        top[:, 1, 1] = 1.0
        mom = np.empty((n, 1, 2), dtype=dt)
        mom[:, 0, 0] = -r[:, 1]
        mom[:, 0, 1] = r[:, 0]
    else:
        top = np.zeros((n, 3, 3), dtype=dt)
        for k in range(3):
            top[:, k, k] = 1.0
        mom = np.stack([skew(r[i]) for i in range(n)]) if obj else _skews(r)
    if R is not None:
        top = R.astype(dt, copy=False)
        mom = mom @ R
    blocks = np.concatenate((top, mom), axis=1)  # (n, k, d): column blocks
    return blocks.transpose(1, 0, 2).reshape(blocks.shape[1], n * d)


def _skews(r: np.ndarray) -> np.ndarray:
    S = np.zeros((r.shape[0], 3, 3))
    S[:, 0, 1], S[:, 0, 2] = -r[:, 2], r[:, 1]
    S[:, 1, 0], S[:, 1, 2] = r[:, 2], -r[:, 0]
    S[:, 2, 0], S[:, 2, 1] = -r[:, 1], r[:, 0]
    return S


def right_inverse(W) -> np.ndarray:
    """Right generalized inverse W♯ = Wᵀ(W Wᵀ)⁻¹, Szewczyk Eq. (7).

    W W♯ = I; for full-row-rank W this is the Moore-Penrose inverse (minimum-norm contact
    forces for a given object wrench). Solved by Cholesky of W Wᵀ; scalar-generic.

    Args:
        W: grasp matrix, shape (k, c) with k ≤ c (k = 6 or 3 planar).

    Returns:
        W♯, shape (c, k).

    Raises:
        RankDeficiencyError: W has no full row rank (e.g. two contacts in 3-D, collinear contacts).
    """
    W = as_array("W", W, (None, None))
    if W.shape[0] > W.shape[1]:
        raise RankDeficiencyError(
            f"W: expected at least as many columns as rows, got shape {W.shape}",
            rank=numerical_rank(values(W)),
            expected=W.shape[0],
        )
    return right_pinv(W, name="W")


def grasp_map_null_space(W) -> np.ndarray:
    """Orthonormal basis N of the internal forces (null space of W), Szewczyk Eq. (7).

    The same space as :func:`drake_coop.math.grasp.internal_force_basis`, which takes Abdallah's
    G (the internal forces are null(Gᵀ) there); here the input is Szewczyk's W (3-D or planar)
    and W must have full row rank.

    Float only (an SVD of the values of W). For the paper's planar two-contact basis
    N = (0, 1, 0, 1)ᵀ see :func:`planar_pair_internal_force_basis`.

    Args:
        W: grasp matrix, shape (6, 3n) or (3, 2n), full row rank.

    Returns:
        N, shape (3n, 3n − 6) or (2n, 2n − 3), NᵀN = I, W N = 0.

    Raises:
        RankDeficiencyError: W has no full row rank.
    """
    Wv = values(as_array("W", W, (None, None)))
    k, c = Wv.shape
    rank = numerical_rank(Wv) if Wv.size else 0
    if rank < k:
        raise RankDeficiencyError(
            f"W: expected full row rank {k} (contacts that resist every object wrench, e.g. not "
            f"all on one line), got rank {rank}",
            rank=rank,
            expected=k,
        )
    return null_space(Wv)


def planar_pair_internal_force_basis(W=None) -> np.ndarray:
    """The paper's internal-force basis N = (0, 1, 0, 1)ᵀ of the planar two-contact grasp, Szewczyk
    Sec. 5.1.

    Valid when both contact frames have their local y axis along the line of the contacts,
    pointing toward the other contact (Fig. 11(a), Eq. 38): η > 0 then squeezes the object with
    η newtons at each contact. Not normalized (‖N‖ = √2): the orthonormal basis of
    :func:`grasp_map_null_space` gives η_orthonormal = √2 η.

    Args:
        W: optional planar grasp matrix, shape (3, 4), checked to satisfy W N = 0.

    Returns:
        N, shape (4, 1).

    Raises:
        GeometryError: W N ≠ 0 (the contact frames are not oriented as required).
    """
    N = np.array([[0.0], [1.0], [0.0], [1.0]])
    if W is not None:
        W = as_array("W", W, (3, 4))
        check_internal_forces(values(W), N, "N = (0, 1, 0, 1)ᵀ")
    return N


def check_internal_forces(Wv: np.ndarray, Nv: np.ndarray, name: str) -> None:
    """Raises GeometryError unless W N = 0 to :data:`INTERNAL_FORCE_ATOL` (float W and N)."""
    if Nv.size == 0:
        return
    res = float(np.max(np.abs(Wv @ Nv)))
    scale = float(np.max(np.abs(Wv))) * float(np.max(np.abs(Nv)))
    if not res <= INTERNAL_FORCE_ATOL * max(scale, 1e-300):
        raise GeometryError(f"{name}: expected internal forces (W N = 0), got ‖W N‖ = {res:.3g}")


def _check_W_N(W, N):
    W = as_array("W", W, (None, None))
    k, c = W.shape
    if type(N) is np.ndarray and N.ndim == 2 and N.shape[0] == c:
        N = as_array("N", N, N.shape)
    else:
        N = as_array("N", N, (c, None))
    check_internal_forces(values(W), values(N), "N")
    return W, N, k


def contact_forces(W, F_o, eta, N) -> np.ndarray:
    """Contact forces F = W♯ F° + N η° for an object wrench and internal loads, Szewczyk Eq. (7).

    Scalar-generic.

    Args:
        W: grasp matrix, shape (k, c).
        F_o: wrench F° the contacts must apply at O°, shape (k,) [N, N·m].
        eta: internal force magnitudes η°, shape (p,) [N].
        N: internal-force basis with W N = 0, shape (c, p).

    Returns:
        F, shape (c,) [N], with W F = F°.

    Raises:
        GeometryError: W N ≠ 0.
        RankDeficiencyError: W has no full row rank.
    """
    W, N, k = _check_W_N(W, N)
    F_o = as_array("F_o", F_o, (k,))
    eta = as_array("eta", eta, (N.shape[1],))
    return right_inverse(W) @ F_o + N @ eta


# ----------------------------------------------------------------------------------------------
# object dynamics and desired contact forces, Eqs. (2), (12)-(13)


class ObjectDynamicsTerms(NamedTuple):
    """Object inertia Λ° and bias C° of F_ext + F° = Λ° V̇° + C°, Szewczyk Eq. (2)."""

    Lambda: np.ndarray
    C: np.ndarray


def object_dynamics_terms(mass, inertia, omega, gravity) -> ObjectDynamicsTerms:
    """Object dynamics terms Λ° = diag(m° I₃, I°), C° = (−m° g; Ω° × I° Ω°), Szewczyk Eq. (2).

    I° is the inertia about the mass centre O° in base components (Euler's equation in base
    components: τ = I° Ω̇ + Ω × I° Ω). Scalar-generic in ``inertia``, ``omega``, ``gravity``.

    Args:
        mass: m° > 0 [kg].
        inertia: I°, shape (3, 3), symmetric positive definite [kg·m²].
        omega: Ω°, shape (3,) [rad/s].
        gravity: gravitational acceleration g, shape (3,) [m/s²] (e.g. (0, 0, −9.81)).

    Returns:
        ObjectDynamicsTerms(Lambda (6, 6), C (6,)).

    Raises:
        ConfigError: mass ≤ 0.
        NotPositiveDefiniteError: inertia is not symmetric positive definite.
    """
    m = as_scalar("mass", mass, low=0.0, low_open=True)
    I_o = as_array("inertia", inertia, (3, 3))
    omega = as_array("omega", omega, (3,))
    g = as_array("gravity", gravity, (3,))
    Iv = np.ascontiguousarray(values(I_o))
    asym = float(np.max(np.abs(Iv - Iv.T)))
    if not asym <= 1e-9 * float(np.max(np.abs(Iv))) or cholesky_checked(Iv) is None:
        raise NotPositiveDefiniteError(
            f"inertia: expected a symmetric positive definite 3×3 inertia, got asymmetry "
            f"{asym:.3g}, diagonal {np.diag(Iv).tolist()}"
        )
    dt = object if is_object(I_o, omega, g) else float
    Lam = np.zeros((6, 6), dtype=dt)
    Lam[0, 0] = Lam[1, 1] = Lam[2, 2] = m
    Lam[3:, 3:] = I_o
    C = np.concatenate((-m * g, np.cross(omega, I_o @ omega)))
    return ObjectDynamicsTerms(Lambda=Lam, C=C)


def planar_object_dynamics_terms(mass, inertia_zz, gravity=(0.0, 0.0)) -> ObjectDynamicsTerms:
    """Planar object dynamics terms Λ° = diag(m°, m°, I_zz), C° = (−m° g_x, −m° g_y, 0), Szewczyk
    Eq. (2).

    In the plane Ω × I Ω = 0 (Ω along z, a principal axis for planar motion).

    Args:
        mass: m° > 0 [kg].
        inertia_zz: I_zz > 0 about O° [kg·m²].
        gravity: in-plane gravitational acceleration, shape (2,) [m/s²]; (0, 0) for a
            horizontal plane (the transport task).

    Returns:
        ObjectDynamicsTerms(Lambda (3, 3), C (3,)).
    """
    m = as_scalar("mass", mass, low=0.0, low_open=True)
    izz = as_scalar("inertia_zz", inertia_zz, low=0.0, low_open=True)
    g = as_array("gravity", gravity, (2,))
    return ObjectDynamicsTerms(
        Lambda=np.diag([m, m, izz]), C=np.concatenate((-m * g, [0.0 * g[0]]))
    )


def desired_contact_forces(W, Lambda_o, Vdot_o, C_o, N, eta, F_ext=None) -> np.ndarray:
    """Desired contact forces F̃ = W♯(Λ° V̇° + C° − F_ext) + N η̃, Szewczyk Eq. (13) (with Eq. 2).

    Eq. (2) F_ext + F° = Λ° V̇° + C° fixes the wrench the contacts must apply; Eq. (13) prints
    the free-motion case F_ext = 0 (the default). The tildes (desired values) are the caller's:
    pass the desired W̃, Λ̃°, the desired acceleration and C̃°. Scalar-generic.

    Args:
        W: desired grasp matrix W̃, shape (k, c) (k = 6, or 3 planar).
        Lambda_o: object inertia Λ°, shape (k, k).
        Vdot_o: desired object acceleration V̇°, shape (k,) [m/s², rad/s²].
        C_o: object bias C°, shape (k,) [N, N·m].
        N: internal-force basis, W N = 0, shape (c, p).
        eta: desired internal loads η̃°, shape (p,) [N].
        F_ext: external wrench on the object at O°, shape (k,); default zero.

    Returns:
        F̃, shape (c,) [N]; F̃ⁱ = F̃[d i : d (i + 1)] (:func:`contact_force_component`).
    """
    W, N, k = _check_W_N(W, N)
    Lambda_o = as_array("Lambda_o", Lambda_o, (k, k))
    wrench = Lambda_o @ as_array("Vdot_o", Vdot_o, (k,)) + as_array("C_o", C_o, (k,))
    if F_ext is not None:
        wrench = wrench - as_array("F_ext", F_ext, (k,))
    return right_inverse(W) @ wrench + N @ as_array("eta", eta, (N.shape[1],))


def contact_force_component(F, i: int, dim: int = 3) -> np.ndarray:
    """Contact force Fⁱ = uⁱᵀ F of contact i, Szewczyk Eq. (12).

    Args:
        F: stacked contact forces, shape (dim · n,).
        i: 0-based contact index (the paper's i − 1).
        dim: components per contact (3, or 2 planar).

    Returns:
        Fⁱ, shape (dim,) (a copy).

    Raises:
        ShapeError: len(F) is not a multiple of dim.
        ConfigError: i out of range.
    """
    F = as_array("F", F, (None,))
    if (
        isinstance(dim, bool)
        or not isinstance(dim, (int, np.integer))
        or dim <= 0
        or F.shape[0] % dim
    ):
        raise ShapeError(f"F: expected a length that is a multiple of dim={dim}, got {F.shape[0]}")
    n = F.shape[0] // dim
    if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < n:
        raise ConfigError(f"i: expected a contact index in 0..{n - 1}, got {i!r}")
    return F[dim * i : dim * (i + 1)].copy()


# ----------------------------------------------------------------------------------------------
# additional reference trajectory, Eq. (14)


def reference_filter_derivative(x_plus, F_des, B, K) -> np.ndarray:
    """Rate of the additional reference X̃̇₊ = (F̃ − K X̃₊)/B, Szewczyk Eq. (14) (B p X̃₊ + K X̃₊ =
    F̃).

    Per component (diagonal B, K). Scalar-generic.

    Args:
        x_plus: X̃₊ⁱ, shape (d,) [m].
        F_des: F̃ⁱ, shape (d,) [N].
        B: damping diagonal, shape (d,) or scalar, > 0 [N·s/m].
        K: stiffness diagonal, shape (d,) or scalar, > 0 [N/m].

    Returns:
        X̃̇₊, shape (d,) [m/s].
    """
    x = as_array("x_plus", x_plus, (None,))
    d = x.shape[0]
    F = as_array("F_des", F_des, (d,))
    return (F - as_gain_vector("K", K, d) * x) / as_gain_vector("B", B, d)


def reference_filter_step(x_plus, F_des, B, K, dt) -> np.ndarray:
    """One exact zero-order-hold step of X̃₊ = F̃/(B p + K), Szewczyk Eq. (14).

    With F̃ constant over the step, X̃₊(t + dt) = X̃₊ + (1 − e^{−K dt / B}) (F̃/K − X̃₊) per
    component. Scalar-generic in x_plus and F_des (and in B, K through np.exp).

    Args:
        x_plus: X̃₊ⁱ at t, shape (d,) [m].
        F_des: F̃ⁱ held over [t, t + dt], shape (d,) [N].
        B: damping diagonal, shape (d,) or scalar, > 0 [N·s/m].
        K: stiffness diagonal, shape (d,) or scalar, > 0 [N/m].
        dt: step > 0 [s].

    Returns:
        X̃₊(t + dt), shape (d,) [m].
    """
    x = as_array("x_plus", x_plus, (None,))
    d = x.shape[0]
    F = as_array("F_des", F_des, (d,))
    Bv, Kv = as_gain_vector("B", B, d), as_gain_vector("K", K, d)
    h = as_scalar("dt", dt, low=0.0, low_open=True)
    if is_float(Bv) and is_float(Kv):
        a = -np.expm1(-Kv * h / Bv)  # accurate for small K dt / B
    else:
        a = 1.0 - np.exp(-Kv * h / Bv)
    return x + a * (F / Kv - x)


def reference_filter_static(F_des, K) -> np.ndarray:
    """Static limit of the reference filter, X̃₊ → F̃/K, Szewczyk Eq. (14) at p = 0.

    Args:
        F_des: F̃ⁱ, shape (d,) [N].
        K: stiffness diagonal, shape (d,) or scalar, > 0 [N/m].

    Returns:
        F̃/K, shape (d,) [m].
    """
    F = as_array("F_des", F_des, (None,))
    return F / as_gain_vector("K", K, F.shape[0])


# ----------------------------------------------------------------------------------------------
# per-arm force-based impedance law, Eqs. (8)-(10)


@dataclass(frozen=True)
class TargetImpedance:
    """Target impedance (Mⁱ, Bⁱ, Kⁱ) of one effector, Szewczyk Eq. (8); diagonal, validated once.

    Attributes:
        mass: diagonal of Mⁱ, shape (d,), > 0 [kg] (the paper's "N s²/m").
        damping: diagonal of Bⁱ, shape (d,), > 0 [N·s/m].
        stiffness: diagonal of Kⁱ, shape (d,), > 0 [N/m].
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray

    def __post_init__(self):
        size = None
        for field in ("mass", "damping", "stiffness"):
            raw = getattr(self, field)
            try:
                a = np.array(raw, dtype=float).reshape(-1) if np.ndim(raw) <= 1 else None
            except (TypeError, ValueError):
                a = None
            if a is None:
                raise ConfigError(
                    f"TargetImpedance.{field}: expected a vector of per-component "
                    f"diagonal values, got {raw!r}"
                )
            if size is None:
                size = a.shape[0]
            if a.shape[0] != size or size == 0:
                raise ConfigError(
                    f"TargetImpedance.{field}: expected {size} components "
                    f"(as mass), got {a.shape[0]}"
                )
            bad = [(k, float(v)) for k, v in enumerate(a) if not (np.isfinite(v) and v > 0.0)]
            if bad:
                k, v = bad[0]
                raise ConfigError(
                    f"TargetImpedance.{field}: expected finite positive entries, "
                    f"got {v} at index {k}"
                )
            a.flags.writeable = False
            object.__setattr__(self, field, a)

    @property
    def size(self) -> int:
        """Number of components d."""
        return int(self.mass.shape[0])


def _mul(G: np.ndarray, v: np.ndarray) -> np.ndarray:
    return G @ v if G.ndim == 2 else G * v


def impedance_operational_force(
    Lambda, mu, M, B, K, X, Xdot, X_ref, Xdot_ref, Xddot_ref, F
) -> np.ndarray:
    """Force-based impedance law of one arm, Szewczyk Eqs. (8)-(10) (Eq. 10 re-derived, see
    erratum).

    Arm model (Eq. 9, :func:`operational_space_terms`): Λ Ẍ + μ = F_cmd − F, where F is the
    force the effector applies on the object (the arm feels −F) and τ = Jᵀ F_cmd. Target
    (Eq. 8 with the tildes restored): −F = M(Ẍ − X̃̈) + B(Ẋ − X̃̇) + K(X − X̃). Solving the
    target for Ẍ and substituting:

        F_cmd = Λ X̃̈ − Λ M⁻¹ (B(Ẋ − X̃̇) + K(X − X̃)) + μ + (I − Λ M⁻¹) F
              = Λ (X̃̈ − M⁻¹(B(Ẋ − X̃̇) + K(X − X̃) + F)) + μ + F.

    The transcribed Eq. (10) has +Λ M⁻¹(B ė + K e) and no Λ X̃̈ term: with it the closed loop
    is not Eq. (8). Scalar-generic. Per-call checks are shapes and finiteness only; validate
    the gains once with :class:`TargetImpedance`.

    Args:
        Lambda: operational inertia Λ, shape (m, m) [kg].
        mu: operational bias μ (Szewczyk's Cⁱ), shape (m,) [N].
        M: target mass, diagonal shape (m,) or matrix (m, m), nonsingular [kg].
        B: target damping, shape (m,) or (m, m) [N·s/m].
        K: target stiffness, shape (m,) or (m, m) [N/m].
        X, Xdot: effector position and velocity, shape (m,) [m, m/s].
        X_ref, Xdot_ref, Xddot_ref: reference X̃ (= X̃_a + X̃₊), X̃̇, X̃̈, shape (m,).
        F: measured force of the effector on the object, shape (m,) [N].

    Returns:
        F_cmd, shape (m,) [N]; the joint torque is τ = Jᵀ F_cmd.

    Raises:
        ShapeError, NonFiniteError: bad shapes or entries.
        ConfigError: a diagonal target mass entry is not positive.
    """
    Lambda = as_array("Lambda", Lambda, (None, None))
    m = Lambda.shape[0]
    if Lambda.shape[1] != m:
        raise ShapeError(f"Lambda: expected a square matrix, got shape {Lambda.shape}")
    mu = as_array("mu", mu, (m,))
    M, B, K = (
        as_diagonal_or_matrix("M", M, m),
        as_diagonal_or_matrix("B", B, m),
        as_diagonal_or_matrix("K", K, m),
    )
    e = as_array("X", X, (m,)) - as_array("X_ref", X_ref, (m,))
    ed = as_array("Xdot", Xdot, (m,)) - as_array("Xdot_ref", Xdot_ref, (m,))
    F = as_array("F", F, (m,))
    u = _mul(B, ed) + _mul(K, e) + F
    if M.ndim == 2:
        Minv_u = solve(M, u, name="M")
    else:
        if not all(v > 0.0 for v in values(M).tolist()):
            raise ConfigError(f"M: expected positive target masses, got {values(M).tolist()}")
        Minv_u = u / M
    return Lambda @ (as_array("Xddot_ref", Xddot_ref, (m,)) - Minv_u) + mu + F
