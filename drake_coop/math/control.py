"""Object/joint impedance control law, Abdallah Sec. II and VI (Eqs. 1, 2, 15, 17, 20–22).

Per tick a controller evaluates

    Δy = pose_error(...)                                   Eq. (1), angle-axis orientation part
    ÿ*   = M_o⁻¹ (F − F* − B_o ẏ − K_o Δy)                  Eq. (22), object_impedance_acceleration
    q̈*ns = M_j⁻¹ (τ_f − B_j q̇ − K_j Δq)                     Eq. (22), joint_impedance_acceleration
    q̈*   = Ĵ⁺ (Ĝ ÿ* + ĥ − Ĵ̇q̇) + N q̈*ns                    Eq. (21), commanded_joint_acceleration
    τ    = M q̈* + c − τ_f,  τ_f = −Jᵀ f                     Eqs. (20), (17)

and closes the internal-force loop of Eq. (15) through the relative accelerations a_rel that
enter h (:func:`drake_coop.math.grasp.velocity_product`).

Gains are validated once in :class:`ObjectImpedanceGains` / :class:`JointImpedanceGains`; the
per-tick functions only check shapes and finiteness. Per-tick functions accept float arrays and
numpy object arrays of Drake's ``AutoDiffXd``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, NamedTuple, Sequence, Union

import numpy as np
from scipy.linalg import lapack

from drake_coop.errors import (
    ArgumentTypeError,
    ConfigError,
    DrakeCoopError,
    GeometryError,
    RankDeficiencyError,
    ShapeError,
)
from drake_coop.math._linalg import numerical_rank, solve_spd
from drake_coop.math._validate import as_array, as_gain_matrix, as_scalar, values
from drake_coop.math.closed_chain import ClosedChain
from drake_coop.math.grasp import _check_pairs, _points, _value, _zeros, unit_vector

__all__ = [
    "ROTATION_ATOL",
    "SMALL_ANGLE_SIN2",
    "GRAM_PIVOT_RTOL",
    "orientation_error",
    "pose_error",
    "ObjectImpedanceGains",
    "JointImpedanceGains",
    "object_impedance_acceleration",
    "joint_impedance_acceleration",
    "Projector",
    "null_space_projector",
    "JointAccelerationCommand",
    "commanded_joint_acceleration",
    "inverse_dynamics_torque",
    "contact_joint_torques",
    "InteractionForcePI",
    "interaction_force_pi",
    "relative_acceleration_command",
]

#: Rotation matrices must satisfy ‖R Rᵀ − I‖_F <= ROTATION_ATOL and det R > 0.
ROTATION_ATOL = 1e-6

#: Below this value of sin²θ the angle-axis map uses its Taylor series in sin²θ (no square root
#: of a possibly-zero quantity on the derivative path).
SMALL_ANGLE_SIN2 = 1e-12

#: Ĵ counts as rank deficient (damping 0) when a Cholesky pivot of Ĵ W⁻¹ Ĵᵀ is below
#: GRAM_PIVOT_RTOL times its largest diagonal entry (roughly cond(Ĵ) > 1e6).
GRAM_PIVOT_RTOL = 1e-12

_I3 = np.eye(3)

GainValue = Union[float, Sequence[float], Sequence[Sequence[float]]]


# --------------------------------------------------------------------------- orientation error


def _check_rotation(name: str, R: np.ndarray) -> None:
    v = values(R)
    d = (v @ v.T - _I3).ravel()
    err = float(np.sqrt(d @ d))
    if not err <= ROTATION_ATOL:
        raise GeometryError(f"{name}: expected a rotation matrix (‖R Rᵀ − I‖_F <= {ROTATION_ATOL}), got {err:.3g}")
    (a, b, c), (d_, e, f), (g, h, i) = v.tolist()
    det = a * (e * i - f * h) - b * (d_ * i - f * g) + c * (d_ * h - e * g)
    if det <= 0.0:
        raise GeometryError(f"{name}: expected a proper rotation (det = +1), got det = {det:.3g}")


def orientation_error(R, R_des) -> np.ndarray:
    """Angle-axis orientation error of R·R_desᵀ in world components, Abdallah Eq. (1) (Δy, angular part).

    Convention Δy = y − y*: the result is θ·a for the rotation R_err = R R_desᵀ that takes the
    desired orientation to the actual one (about world axis a by θ ∈ [0, π]); zero at R = R_des
    and ≈ the small rotation vector δ for R = exp(δ×) R_des.

    With s = vee(R_err − R_errᵀ)/2 = sinθ·a and c = (tr R_err − 1)/2 = cosθ the result is
    (atan2(|s|, c)/|s|)·s. For sin²θ < :data:`SMALL_ANGLE_SIN2` the factor is replaced by its
    series (1/c)(1 − t/3 + t²/5), t = |s|²/c², so AutoDiffXd derivatives are finite and exact at
    zero error. For θ > π/2 the axis is taken from the symmetric part
    (R_err + R_errᵀ)/2 − c I = (1 − c) a aᵀ (accurate up to θ = π). At exactly θ = π the sign of
    the axis is ambiguous (both are valid) and the map is not differentiable.

    Args:
        R: actual object orientation R_WO, shape (3, 3).
        R_des: desired orientation, shape (3, 3).

    Returns:
        Rotation vector θ·a, shape (3,) [rad].

    Raises:
        GeometryError: an argument is not a proper rotation matrix (tolerance ROTATION_ATOL).
    """
    Ra = as_array("R", R, (3, 3))
    Rd = as_array("R_des", R_des, (3, 3))
    _check_rotation("R", Ra)
    _check_rotation("R_des", Rd)
    return _rotation_log((Ra @ Rd.T).tolist(), Ra.dtype == object or Rd.dtype == object)


def _rotation_log(rows, generic: bool) -> np.ndarray:
    """Kernel of :func:`orientation_error`: the rotation vector of R_err given as nested lists
    (no validation; callers check their inputs)."""
    sqrt, atan2 = (np.sqrt, np.arctan2) if generic else (math.sqrt, math.atan2)
    # Scalar arithmetic on Python lists: ~10x cheaper than numpy indexing on 3x3 arrays.
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rows
    s0, s1, s2_ = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    s2 = s0 * s0 + s1 * s1 + s2_ * s2_
    s2v, cv = _value(s2), _value(c)
    if cv < 0.0:
        # θ > π/2: axis from the symmetric part (1 − c) a aᵀ, sign from s = sinθ·a.
        B = [[r00 - c, 0.5 * (r01 + r10), 0.5 * (r02 + r20)],
             [0.5 * (r01 + r10), r11 - c, 0.5 * (r12 + r21)],
             [0.5 * (r02 + r20), 0.5 * (r12 + r21), r22 - c]]
        k = max(range(3), key=lambda j: _value(B[j][j]))
        scale = 1.0 / sqrt(B[k][k] * (1.0 - c))
        axis = [B[0][k] * scale, B[1][k] * scale, B[2][k] * scale]
        if _value(axis[0] * s0 + axis[1] * s1 + axis[2] * s2_) < 0.0:
            axis = [-x for x in axis]
        theta = atan2(sqrt(s2), c) if s2v > 0.0 else math.pi
        out = [theta * x for x in axis]
    else:
        if s2v < SMALL_ANGLE_SIN2:
            t = s2 / (c * c)
            factor = (1.0 - t / 3.0 + t * t / 5.0) / c
        else:
            sn = sqrt(s2)
            factor = atan2(sn, c) / sn
        out = [factor * s0, factor * s1, factor * s2_]
    return np.array(out, dtype=object if generic else float)


def pose_error(p, R, p_des, R_des) -> np.ndarray:
    """Object pose error Δy = (p − p*, orientation_error(R, R*)), Abdallah Eq. (1).

    Args:
        p: actual position of the object reference point, shape (3,) [m].
        R: actual orientation, shape (3, 3).
        p_des: desired position, shape (3,) [m].
        R_des: desired orientation, shape (3, 3).

    Returns:
        Δy, shape (6,) [m, rad].
    """
    dp = as_array("p", p, (3,)) - as_array("p_des", p_des, (3,))
    return np.concatenate([dp, orientation_error(R, R_des)])


# --------------------------------------------------------------------------- gains


def _gain(owner: str, name: str, value, n: int, *, definite: bool) -> np.ndarray:
    label = f"{owner}.{name}"
    try:
        a = as_gain_matrix(label, value, n, definite=definite)
    except DrakeCoopError as err:
        raise ConfigError(str(err)) from err
    except (TypeError, ValueError) as err:
        raise ConfigError(f"{label}: expected a number, a list of {n} numbers or a {n}×{n} nested list, "
                          f"got {value!r} ({err})") from None
    a = np.array(values(a), dtype=float)
    a.setflags(write=False)
    return a


def _inverse(a: np.ndarray) -> np.ndarray:
    inv = np.linalg.inv(a)
    inv = 0.5 * (inv + inv.T)
    inv.setflags(write=False)
    return inv


def _check_keys(cls_name: str, data: Mapping[str, Any], required: tuple[str, ...], optional: tuple[str, ...]) -> None:
    if not isinstance(data, Mapping):
        raise ConfigError(f"{cls_name}: expected a mapping with keys {', '.join(required)}, got {type(data).__name__}")
    unknown = sorted(set(data) - set(required) - set(optional))
    if unknown:
        raise ConfigError(f"{cls_name}: unknown key(s) {', '.join(map(repr, unknown))}; valid keys are "
                          f"{', '.join(map(repr, required + optional))}")
    missing = [k for k in required if k not in data]
    if missing:
        raise ConfigError(f"{cls_name}: missing key(s) {', '.join(map(repr, missing))}")


@dataclass(frozen=True, eq=False)
class ObjectImpedanceGains:
    """Object impedance M_o, B_o, K_o of Abdallah Eq. (1), validated once.

    Each field accepts a scalar (times I₆), a list of 6 diagonal entries, or a 6×6 nested list /
    array; all must be symmetric, M_o positive definite, B_o and K_o positive semidefinite (a
    zero stiffness direction is pure force control). After construction the fields hold
    read-only float 6×6 arrays and ``inertia_inv`` holds M_o⁻¹.

    Attributes:
        inertia: M_o [kg | kg·m²], rows/columns (v, ω).
        damping: B_o [N·s/m | N·m·s/rad].
        stiffness: K_o [N/m | N·m/rad].
        inertia_inv: M_o⁻¹ (derived).
    """

    inertia: GainValue
    damping: GainValue
    stiffness: GainValue
    inertia_inv: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        owner = type(self).__name__
        M = _gain(owner, "inertia", self.inertia, 6, definite=True)
        object.__setattr__(self, "inertia", M)
        object.__setattr__(self, "damping", _gain(owner, "damping", self.damping, 6, definite=False))
        object.__setattr__(self, "stiffness", _gain(owner, "stiffness", self.stiffness, 6, definite=False))
        object.__setattr__(self, "inertia_inv", _inverse(M))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ObjectImpedanceGains":
        """From a mapping with keys inertia, damping, stiffness (e.g. parsed YAML of plain lists)."""
        _check_keys(cls.__name__, data, ("inertia", "damping", "stiffness"), ())
        return cls(data["inertia"], data["damping"], data["stiffness"])

    def to_dict(self) -> dict[str, list[list[float]]]:
        """Plain nested lists, the inverse of :meth:`from_dict`."""
        return {k: getattr(self, k).tolist() for k in ("inertia", "damping", "stiffness")}

    @classmethod
    def table_ii(cls) -> "ObjectImpedanceGains":
        """Abdallah Table II: M_o = I₆, B_o = diag(30 I₃, 3 I₃), K_o = diag(200 I₃, 5 I₃)."""
        return cls(1.0, [30.0] * 3 + [3.0] * 3, [200.0] * 3 + [5.0] * 3)


@dataclass(frozen=True, eq=False)
class JointImpedanceGains:
    """Joint impedance M_j, B_j, K_j of Abdallah Eq. (2), validated once.

    ``inertia`` is either the string "M" (M_j = M, the joint-space inertia of the plant,
    Table II) or a positive definite matrix; ``damping`` and ``stiffness`` are positive
    semidefinite. Each numeric field accepts a scalar (times I), a diagonal list or a nested
    n×n list. The size n is taken from the array-valued fields or from ``num_joints`` (needed
    when all numeric fields are scalars). After construction the numeric fields are read-only
    float n×n arrays and ``inertia_inv`` is M_j⁻¹ (None when inertia is "M").

    Attributes:
        inertia: "M" or M_j [kg·m²].
        damping: B_j [N·m·s/rad].
        stiffness: K_j [N·m/rad].
        num_joints: n.
        inertia_inv: M_j⁻¹ or None (derived).
    """

    inertia: Union[str, GainValue]
    damping: GainValue
    stiffness: GainValue
    num_joints: int | None = None
    inertia_inv: np.ndarray | None = field(init=False, repr=False)

    def __post_init__(self):
        owner = type(self).__name__
        if isinstance(self.inertia, str) and self.inertia != "M":
            raise ConfigError(f"{owner}.inertia: expected 'M' (the plant's mass matrix) or a matrix, got {self.inertia!r}")
        numeric = {k: getattr(self, k) for k in ("inertia", "damping", "stiffness")
                   if not isinstance(getattr(self, k), str)}
        sizes = {}
        for k, v in numeric.items():
            try:
                nd = np.ndim(v)
            except ValueError:  # ragged nested lists
                nd = -1
            if nd >= 1:
                try:
                    sizes[k] = len(v)
                except TypeError:
                    raise ConfigError(f"{owner}.{k}: expected a number or a list, got {v!r}") from None
        n = self.num_joints
        if n is not None:
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
                raise ConfigError(f"{owner}.num_joints: expected a positive integer, got {n!r}")
            n = int(n)
        for k, size in sizes.items():
            if n is None:
                n = size
            elif size != n:
                raise ConfigError(f"{owner}.{k}: expected size {n} (from "
                                  f"{'num_joints' if self.num_joints is not None else next(iter(sizes))}), got {size}")
        if n is None:
            raise ConfigError(f"{owner}.num_joints: required when inertia, damping and stiffness are all scalars")
        object.__setattr__(self, "num_joints", n)
        if isinstance(self.inertia, str):
            object.__setattr__(self, "inertia_inv", None)
        else:
            M = _gain(owner, "inertia", self.inertia, n, definite=True)
            object.__setattr__(self, "inertia", M)
            object.__setattr__(self, "inertia_inv", _inverse(M))
        object.__setattr__(self, "damping", _gain(owner, "damping", self.damping, n, definite=False))
        object.__setattr__(self, "stiffness", _gain(owner, "stiffness", self.stiffness, n, definite=False))

    @property
    def uses_mass_matrix(self) -> bool:
        """True when M_j = M (inertia == "M")."""
        return isinstance(self.inertia, str)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "JointImpedanceGains":
        """From a mapping with keys inertia, damping, stiffness and optionally num_joints."""
        _check_keys(cls.__name__, data, ("inertia", "damping", "stiffness"), ("num_joints",))
        return cls(data["inertia"], data["damping"], data["stiffness"], data.get("num_joints"))

    def to_dict(self) -> dict[str, Any]:
        """Plain Python values, the inverse of :meth:`from_dict`."""
        return {"inertia": self.inertia if self.uses_mass_matrix else self.inertia.tolist(),
                "damping": self.damping.tolist(), "stiffness": self.stiffness.tolist(),
                "num_joints": self.num_joints}

    @classmethod
    def table_ii(cls, num_joints: int = 14) -> "JointImpedanceGains":
        """Abdallah Table II: M_j = M, B_j = 20 I (all joints, erratum), K_j zero except K_j11 = K_j99 = 600."""
        stiffness = [0.0] * num_joints
        stiffness[0] = stiffness[8] = 600.0
        return cls("M", 20.0, stiffness, num_joints)


# --------------------------------------------------------------------------- impedance laws


def object_impedance_acceleration(F, F_des, ydot, dy, gains: ObjectImpedanceGains) -> np.ndarray:
    """Commanded object acceleration ÿ* = M_o⁻¹(F − F* − B_o ẏ − K_o Δy), Abdallah Eq. (22).

    Args:
        F: estimated external wrench on the object, shape (6,) [N, N·m] (Eq. 18).
        F_des: desired external wrench F*, shape (6,) [N, N·m].
        ydot: object velocity ẏ = (v, ω), shape (6,) [m/s, rad/s].
        dy: pose error Δy, shape (6,) [m, rad] (:func:`pose_error`).
        gains: validated :class:`ObjectImpedanceGains`.

    Returns:
        ÿ*, shape (6,) [m/s², rad/s²].
    """
    if not isinstance(gains, ObjectImpedanceGains):
        raise ArgumentTypeError(f"gains: expected ObjectImpedanceGains, got {type(gains).__name__}")
    rhs = (as_array("F", F, (6,)) - as_array("F_des", F_des, (6,))
           - gains.damping @ as_array("ydot", ydot, (6,)) - gains.stiffness @ as_array("dy", dy, (6,)))
    return gains.inertia_inv @ rhs


def joint_impedance_acceleration(tau_f, qdot, dq, gains: JointImpedanceGains, M=None, *,
                                 include_contact_torque: bool = True) -> np.ndarray:
    """Null-space joint acceleration q̈*ns = M_j⁻¹(τ_f − B_j q̇ − K_j Δq), Abdallah Eq. (22).

    With ``gains.inertia == "M"`` the system is solved with the Cholesky factor of the plant's
    mass matrix M (no explicit inverse).

    ``include_contact_torque=False`` drops τ_f. Why one might: at rest the contact forces that
    hold and squeeze the object give τ_f = −Jᵀf ≠ 0, and its projection N M_j⁻¹ τ_f into the
    closed-chain null space need not vanish (N is orthogonal, not dynamically consistent), so
    directions with zero K_j are pushed at constant force against damping only and drift.

    Args:
        tau_f: joint torques from contact forces τ_f = −Jᵀf, shape (n,) [N·m]; ignored (may be
            None) when ``include_contact_torque`` is False.
        qdot: joint velocities q̇, shape (n,) [rad/s].
        dq: joint position error Δq = q − q*, shape (n,) [rad].
        gains: validated :class:`JointImpedanceGains`.
        M: joint-space inertia matrix, shape (n, n) [kg·m²]; required when gains.inertia is "M".
        include_contact_torque: include τ_f (the paper's law) or not.

    Returns:
        q̈*ns, shape (n,) [rad/s²].

    Raises:
        ConfigError: M missing although gains.inertia is "M".
        NotPositiveDefiniteError: M not positive definite.
    """
    if not isinstance(gains, JointImpedanceGains):
        raise ArgumentTypeError(f"gains: expected JointImpedanceGains, got {type(gains).__name__}")
    n = gains.num_joints
    rhs = -(gains.damping @ as_array("qdot", qdot, (n,))) - gains.stiffness @ as_array("dq", dq, (n,))
    if include_contact_torque:
        rhs = rhs + as_array("tau_f", tau_f, (n,))
    if gains.uses_mass_matrix:
        if M is None:
            raise ConfigError("M: required because JointImpedanceGains.inertia is 'M' (M_j = M), got None")
        return solve_spd(as_array("M", M, (n, n)), rhs, name="M")
    return gains.inertia_inv @ rhs


# --------------------------------------------------------------------------- projection


class Projector(NamedTuple):
    """Generalized inverse of Ĵ and the null-space projector N = I − Ĵ⁺Ĵ."""

    J_hat_pinv: np.ndarray  #: shape (n, r)
    N: np.ndarray  #: shape (n, n)


def null_space_projector(J_hat, *, weight=None, damping: float = 0.0) -> Projector:
    """Inverse Ĵ⁺ and null-space projector N = I − Ĵ⁺Ĵ of the closed-chain Jacobian, Abdallah Eq. (21).

    ``weight=None`` is the paper's orthogonal projector with the Moore–Penrose inverse
    Ĵ⁺ = Ĵᵀ(ĴĴᵀ)⁻¹ (N symmetric). ``weight=M`` (joint inertia) gives the dynamically consistent
    inverse Ĵ# = M⁻¹Ĵᵀ(ĴM⁻¹Ĵᵀ)⁻¹, so that ĴM⁻¹Nᵀ = 0 (null-space torques MN q̈ do not
    accelerate the task); it is computed with Cholesky solves, never an explicit inverse.
    ``damping`` λ > 0 replaces (·)⁻¹ by (· + λ²I)⁻¹ (damped least squares, approximate task);
    the default 0 is the exact paper law.

    Args:
        J_hat: Ĵ, shape (r, n), full row rank (when damping is 0).
        weight: None or a symmetric positive definite matrix, shape (n, n).
        damping: λ >= 0 [same units as Ĵ].

    Returns:
        :class:`Projector` (J_hat_pinv (n, r), N (n, n)).

    Raises:
        RankDeficiencyError: damping is 0 and Ĵ lacks full row rank (a Cholesky pivot of
            ĴW⁻¹Ĵᵀ below :data:`GRAM_PIVOT_RTOL` times its largest diagonal entry).
        NotPositiveDefiniteError: weight is not positive definite.
    """
    Jh = as_array("J_hat", J_hat, (None, None))
    r, n = Jh.shape
    lam = as_scalar("damping", damping, low=0.0)
    if weight is None:
        X = Jh.T
    else:
        X = solve_spd(as_array("weight", weight, (n, n)), Jh.T, name="weight")  # M⁻¹Ĵᵀ, (n, r)
    gram = Jh @ X
    if lam:
        gram = gram + (lam * lam) * np.eye(r)
    Jp = _solve_gram(gram, X.T, Jh, check_rank=not lam).T
    return Projector(Jp, np.eye(n) - Jp @ Jh)


def _solve_gram(gram: np.ndarray, B: np.ndarray, J: np.ndarray, *, check_rank: bool) -> np.ndarray:
    """Solves (Ĵ W⁻¹ Ĵᵀ) X = B by Cholesky; rank test on the Cholesky pivots (O(r), no SVD).

    Exactly rank-deficient Ĵ often survives Cholesky with a rounding-level pivot, so a pivot
    d_k <= GRAM_PIVOT_RTOL · max_k gram_kk also counts as rank deficiency.
    """
    generic = gram.dtype == object
    gv = values(gram) if generic else gram
    c, info = lapack.dpotrf(gv, lower=1, clean=0)
    if gv.shape[0]:
        d = c.diagonal()
        rank_ok = info == 0 and (not check_rank or d.min() ** 2 > GRAM_PIVOT_RTOL * gv.diagonal().max())
    else:
        rank_ok = info == 0
    if not rank_ok:
        rank = numerical_rank(values(J))
        raise RankDeficiencyError(f"J_hat: expected full row rank {J.shape[0]}, got rank {rank}",
                                  rank=rank, expected=J.shape[0])
    if generic or B.dtype == object:
        return solve_spd(gram, B, name="J_hat")
    x, _ = lapack.dpotrs(c, B, lower=1)
    return x


class JointAccelerationCommand(NamedTuple):
    """Result of :func:`commanded_joint_acceleration` (all arrays; nothing extra is computed)."""

    qdd: np.ndarray  #: q̈* = qdd_task + qdd_null, shape (n,) [rad/s²]
    qdd_task: np.ndarray  #: Ĵ⁺(Ĝÿ* + ĥ − Ĵ̇q̇), shape (n,)
    qdd_null: np.ndarray  #: N q̈*ns, shape (n,)
    J_hat_pinv: np.ndarray  #: shape (n, r)
    N: np.ndarray  #: shape (n, n)


def commanded_joint_acceleration(closed_chain: ClosedChain, qdot, ydd_des, qdd_ns, *, weight=None,
                                 damping: float = 0.0) -> JointAccelerationCommand:
    """Commanded joint acceleration q̈* = Ĵ⁺(Ĝÿ* + ĥ − Ĵ̇q̇) + N q̈*ns, Abdallah Eq. (21).

    With damping 0 and full-row-rank Ĵ the result satisfies Ĵq̈* + Ĵ̇q̇ = Ĝÿ* + ĥ exactly.

    Args:
        closed_chain: :class:`ClosedChain` (Ĵ, Ĵ̇q̇, Ĝ, ĥ of Eq. 10).
        qdot: joint velocities q̇, shape (n,) [rad/s]. The velocity product enters through
            ``closed_chain.Jdot_qdot_hat`` (= E J̇q̇); q̇ is only checked against Ĵ's columns and
            may be None.
        ydd_des: commanded object acceleration ÿ*, shape (6,) [m/s², rad/s²].
        qdd_ns: secondary-task acceleration q̈*ns, shape (n,) [rad/s²].
        weight: None (orthogonal projector, the paper) or joint inertia M (dynamically
            consistent), see :func:`null_space_projector`.
        damping: damped-least-squares λ >= 0 (0 = exact).

    Returns:
        :class:`JointAccelerationCommand`.
    """
    if not isinstance(closed_chain, ClosedChain):
        raise ArgumentTypeError(f"closed_chain: expected ClosedChain, got {type(closed_chain).__name__}")
    n = closed_chain.J_hat.shape[1]
    if qdot is not None:
        as_array("qdot", qdot, (n,))
    Jp, N = null_space_projector(closed_chain.J_hat, weight=weight, damping=damping)
    b = closed_chain.G_hat @ as_array("ydd_des", ydd_des, (6,)) + closed_chain.h_hat - closed_chain.Jdot_qdot_hat
    qdd_task = Jp @ b
    qdd_null = N @ as_array("qdd_ns", qdd_ns, (n,))
    return JointAccelerationCommand(qdd_task + qdd_null, qdd_task, qdd_null, Jp, N)


# --------------------------------------------------------------------------- dynamics


def inverse_dynamics_torque(M, qdd, c, tau_f) -> np.ndarray:
    """Inverse-dynamics joint torque τ = M q̈* + c − τ_f, Abdallah Eq. (20).

    Args:
        M: joint-space inertia matrix, shape (n, n) [kg·m²].
        qdd: commanded joint acceleration q̈*, shape (n,) [rad/s²].
        c: Coriolis, centripetal and gravity generalized forces (M q̈ + c − τ_f = τ), shape (n,) [N·m].
        tau_f: joint torques from contact forces, shape (n,) [N·m] (:func:`contact_joint_torques`).

    Returns:
        τ, shape (n,) [N·m].
    """
    qa = as_array("qdd", qdd, (None,))
    n = qa.shape[0]
    return as_array("M", M, (n, n)) @ qa + as_array("c", c, (n,)) - as_array("tau_f", tau_f, (n,))


def contact_joint_torques(J, f) -> np.ndarray:
    """Joint torques from contact forces τ_f = −Jᵀf, Abdallah Eq. (17).

    Args:
        J: stacked contact Jacobians (rows like G), shape (m, n).
        f: forces/torques applied BY the contacts ON the object, stacked like G's rows, shape
            (m,) [N, N·m]; the manipulator feels −f.

    Returns:
        τ_f, shape (n,) [N·m].
    """
    Ja = as_array("J", J, (None, None))
    return -(Ja.T @ as_array("f", f, (Ja.shape[0],)))


# --------------------------------------------------------------------------- internal force loop


class InteractionForcePI(NamedTuple):
    """Output of :func:`interaction_force_pi` (same shape as its f_ij argument)."""

    acceleration: Any  #: a [m/s²], the relative-acceleration magnitude per pair
    integral_rate: Any  #: d/dt of the integral state [N]


def _as_vector(name: str, x) -> np.ndarray:
    if hasattr(x, "value") and not isinstance(x, np.ndarray):
        x = np.array([x], dtype=object)
    a = as_array(name, x)
    if a.ndim > 1:
        raise ShapeError(f"{name}: expected a scalar or shape (k,), got shape {a.shape}")
    return a.reshape(-1)


def interaction_force_pi(f_ij, f_ref, integral, *, k_p: float, k_i: float,
                         integral_limit: float | None = None) -> InteractionForcePI:
    """PI law of the interaction-force loop, a = k_P (f*_ij − f_ij) + k_I ∫(f*_ij − f_ij) dt, Abdallah Eq. (15).

    The integral ξ = ∫(f* − f) dt is held by the caller (e.g. as continuous state of a Drake
    system); this function returns its derivative. A positive error (too little squeeze) gives
    a > 0, which :func:`relative_acceleration_command` turns into contact accelerations toward
    each other, so squeeze increases.

    Anti-windup (``integral_limit`` L): the integral enters the law clamped to [−L, L], and the
    integration stops (rate 0) while ξ is at or beyond a limit and the error drives it further.

    Args:
        f_ij: measured interaction forces, scalar or shape (k,) [N].
        f_ref: desired interaction forces f*_ij, same shape [N].
        integral: integral state ξ, same shape [N·s].
        k_p: proportional gain k_P >= 0 [m/(s²·N)] (Table II: 0.2).
        k_i: integral gain k_I >= 0 [m/(s³·N)] (Table II: 0).
        integral_limit: L >= 0 [N·s], or None for no clamp.

    Returns:
        :class:`InteractionForcePI` (acceleration a [m/s²], integral_rate ξ̇ [N]), scalars when
        f_ij is a scalar, else shape (k,).
    """
    scalar = np.ndim(f_ij) == 0
    f = _as_vector("f_ij", f_ij)
    k = f.shape[0]
    fr = _as_vector("f_ref", f_ref)
    xi = _as_vector("integral", integral)
    for name, a in (("f_ref", fr), ("integral", xi)):
        if a.shape[0] != k:
            raise ShapeError(f"{name}: expected the shape of f_ij {np.shape(f_ij)}, got {a.shape[0]} entries")
    kp = as_scalar("k_p", k_p, low=0.0)
    ki = as_scalar("k_i", k_i, low=0.0)
    L = None if integral_limit is None else as_scalar("integral_limit", integral_limit, low=0.0)
    e = fr - f
    if L is None:
        xi_eff, rate = xi, e
    elif e.dtype != object and xi.dtype != object:
        xi_eff = np.clip(xi, -L, L)
        hold = ((xi >= L) & (e > 0.0)) | ((xi <= -L) & (e < 0.0))
        rate = np.where(hold, 0.0, e)
    else:
        xv, ev = values(xi), values(e)
        xi_eff = np.array([L if xv[i] > L else (-L if xv[i] < -L else xi[i]) for i in range(k)], dtype=object)
        rate = np.array([0.0 if (xv[i] >= L and ev[i] > 0.0) or (xv[i] <= -L and ev[i] < 0.0) else e[i]
                         for i in range(k)], dtype=object)
    a = kp * e + ki * xi_eff
    if scalar:
        return InteractionForcePI(a[0], rate[0])
    return InteractionForcePI(a, rate)


def relative_acceleration_command(contact_points, pairs: Sequence[tuple[int, int]], accelerations) -> np.ndarray:
    """Relative contact accelerations a_rel from the interaction-force loops, Abdallah Eq. (15).

    Convention: for pair (i, j) with loop output a, a_rel_i += a·u_ij and a_rel_j −= a·u_ij
    (u_ij from contact i to contact j). This is Eq. (15) applied to both ordered pairs: since
    f_ji = f_ij and u_ji = −u_ij, contact j gets a·u_ji. Both contacts move toward each other
    for a > 0 (more squeeze), symmetrically, so the pair's stacked a_rel lies along the line of
    the contacts and has zero net force and moment — it is in the null space of Gᵀ (an internal
    motion) and does not disturb the object task. Several pairs add up.

    Args:
        contact_points: r_i, shape (n, 3) [m].
        pairs: contact index pairs (i, j), zero-based.
        accelerations: a per pair, shape (len(pairs),) [m/s²] (:func:`interaction_force_pi`).

    Returns:
        a_rel, shape (n, 3) [m/s²], for ``velocity_product(..., a_rel=...)``.

    Raises:
        GeometryError: a pair's contact points coincide.
    """
    r = _points("contact_points", contact_points)
    pr = _check_pairs(pairs, r.shape[0])
    acc = _as_vector("accelerations", accelerations)
    if acc.shape[0] != len(pr):
        raise ShapeError(f"accelerations: expected {len(pr)} entries (one per pair), got {acc.shape[0]}")
    out = _zeros(r.shape, acc if acc.dtype == object else r)
    for (i, j), a in zip(pr, acc):
        du = a * unit_vector(r[i], r[j])
        out[i] = out[i] + du
        out[j] = out[j] - du
    return out
