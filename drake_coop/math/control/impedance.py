"""Object and joint impedance gains and laws, Abdallah Eqs. (1), (2) and (22).

Gains are validated once in :class:`ObjectImpedanceGains` / :class:`JointImpedanceGains`; the
per-tick laws only check shapes and finiteness.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Union

import numpy as np

from drake_coop.errors import ArgumentTypeError, ConfigError
from drake_coop.math._linalg import cross3, solve_spd
from drake_coop.math._validate import as_array, as_gain, as_scalar

__all__ = [
    "GainValue",
    "ObjectImpedanceGains",
    "JointImpedanceGains",
    "trajectory_feedforward_wrench",
    "object_impedance_acceleration",
    "joint_impedance_acceleration",
]

GainValue = Union[float, Sequence[float], Sequence[Sequence[float]]]


def _gain(owner: str, name: str, value, n: int, *, definite: bool) -> np.ndarray:
    return as_gain(f"{owner}.{name}", value, n, definite=definite)


def _inverse(a: np.ndarray) -> np.ndarray:
    inv = np.linalg.inv(a)
    inv = 0.5 * (inv + inv.T)
    inv.setflags(write=False)
    return inv


def _check_keys(
    cls_name: str, data: Mapping[str, Any], required: tuple[str, ...], optional: tuple[str, ...]
) -> None:
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"{cls_name}: expected a mapping with keys {', '.join(required)}, got "
            f"{type(data).__name__}"
        )
    unknown = sorted(set(data) - set(required) - set(optional))
    if unknown:
        raise ConfigError(
            f"{cls_name}: unknown key(s) {', '.join(map(repr, unknown))}; valid keys are "
            f"{', '.join(map(repr, required + optional))}"
        )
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
        object.__setattr__(
            self, "damping", _gain(owner, "damping", self.damping, 6, definite=False)
        )
        object.__setattr__(
            self, "stiffness", _gain(owner, "stiffness", self.stiffness, 6, definite=False)
        )
        object.__setattr__(self, "inertia_inv", _inverse(M))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ObjectImpedanceGains:
        """From a mapping with keys inertia, damping, stiffness (e.g. parsed YAML of plain
        lists)."""
        _check_keys(cls.__name__, data, ("inertia", "damping", "stiffness"), ())
        return cls(data["inertia"], data["damping"], data["stiffness"])

    def to_dict(self) -> dict[str, list[list[float]]]:
        """Plain nested lists, the inverse of :meth:`from_dict`."""
        return {k: getattr(self, k).tolist() for k in ("inertia", "damping", "stiffness")}

    @classmethod
    def table_ii(cls) -> ObjectImpedanceGains:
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
            raise ConfigError(
                f"{owner}.inertia: expected 'M' (the plant's mass matrix) or a matrix, got "
                f"{self.inertia!r}"
            )
        numeric = {
            k: getattr(self, k)
            for k in ("inertia", "damping", "stiffness")
            if not isinstance(getattr(self, k), str)
        }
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
                    raise ConfigError(
                        f"{owner}.{k}: expected a number or a list, got {v!r}"
                    ) from None
        n = self.num_joints
        if n is not None:
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
                raise ConfigError(f"{owner}.num_joints: expected a positive integer, got {n!r}")
            n = int(n)
        for k, size in sizes.items():
            if n is None:
                n = size
            elif size != n:
                raise ConfigError(
                    f"{owner}.{k}: expected size {n} (from "
                    f"{'num_joints' if self.num_joints is not None else next(iter(sizes))}), got "
                    f"{size}"
                )
        if n is None:
            raise ConfigError(
                f"{owner}.num_joints: required when inertia, damping and stiffness are all scalars"
            )
        object.__setattr__(self, "num_joints", n)
        if isinstance(self.inertia, str):
            object.__setattr__(self, "inertia_inv", None)
        else:
            M = _gain(owner, "inertia", self.inertia, n, definite=True)
            object.__setattr__(self, "inertia", M)
            object.__setattr__(self, "inertia_inv", _inverse(M))
        object.__setattr__(
            self, "damping", _gain(owner, "damping", self.damping, n, definite=False)
        )
        object.__setattr__(
            self, "stiffness", _gain(owner, "stiffness", self.stiffness, n, definite=False)
        )

    @property
    def uses_mass_matrix(self) -> bool:
        """True when M_j = M (inertia == "M")."""
        return isinstance(self.inertia, str)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> JointImpedanceGains:
        """From a mapping with keys inertia, damping, stiffness and optionally num_joints."""
        _check_keys(cls.__name__, data, ("inertia", "damping", "stiffness"), ("num_joints",))
        return cls(data["inertia"], data["damping"], data["stiffness"], data.get("num_joints"))

    def to_dict(self) -> dict[str, Any]:
        """Plain Python values, the inverse of :meth:`from_dict`."""
        # after __post_init__ the numeric fields are float arrays
        arrays: dict[str, Any] = {k: getattr(self, k) for k in ("inertia", "damping", "stiffness")}
        return {
            "inertia": self.inertia if self.uses_mass_matrix else arrays["inertia"].tolist(),
            "damping": arrays["damping"].tolist(),
            "stiffness": arrays["stiffness"].tolist(),
            "num_joints": self.num_joints,
        }

    @classmethod
    def table_ii(cls, num_joints: int = 14) -> JointImpedanceGains:
        """Abdallah Table II: M_j = M, B_j = 20 I (all joints, erratum), K_j zero except K_j11 =
        K_j99 = 600."""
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
    rhs = (
        as_array("F", F, (6,))
        - as_array("F_des", F_des, (6,))
        - gains.damping @ as_array("ydot", ydot, (6,))
        - gains.stiffness @ as_array("dy", dy, (6,))
    )
    return gains.inertia_inv @ rhs


def trajectory_feedforward_wrench(
    ydot_des, yddot_des, gains: ObjectImpedanceGains, *, mass: float, inertia
) -> np.ndarray:
    """The desired wrench that makes Abdallah's Eq. (1) an impedance about a moving reference:
    F*_ff = −((M_o + Λ°) ÿ_d + B_o ẏ_d + (0; ω_d × I° ω_d)), Λ° = diag(m I₃, I°).

    Eq. (1), M_o ÿ + B_o ẏ + K_o Δy = F − F*, is an impedance about a fixed pose. Two things
    make it lag a moving reference y_d(t):

    - the damping acts on ẏ, not on ẏ − ẏ_d: a lag of about K_o⁻¹ B_o ẏ_d (B_o/K_o = 0.15 s
      with Table II's gains: 19 mm at 0.125 m/s);
    - the estimate of Eq. (18), F = −Gᵀf − m g, contains the object's own inertial wrench:
      with the hands' wrenches Gᵀf = m(ÿ − g) − F_ext (and I°α + ω × I°ω for the moment),
      F = F_ext − Λ°ÿ − (0; ω × I°ω). The closed loop is therefore
      (M_o + Λ°) ÿ + B_o ẏ + K_o Δy = F_ext − F*: the object's inertia adds to the target
      inertia (m = 2 kg to M_o = 1 kg on the bar), a lag of K_o⁻¹ m ÿ_d (2.6 mm at 0.26 m/s²).

    With F* = F*_user + F*_ff the loop becomes
    (M_o + Λ°)(ÿ − ÿ_d) + B_o(ẏ − ẏ_d) + K_o Δy = F_ext − F*_user, the standard target
    impedance about the trajectory (with the apparent inertia M_o + Λ°). This is an extension
    of the paper (its Sec. VII references are steps), applied through the existing F* input:
    the controller itself is unchanged.

    Args:
        ydot_des: desired object twist ẏ_d = (v, ω), world, shape (6,) [m/s, rad/s].
        yddot_des: desired object acceleration (a, α), world, shape (6,) [m/s², rad/s²].
        gains: validated :class:`ObjectImpedanceGains`.
        mass: the controller's object mass m (the one of Eq. 18) [kg].
        inertia: the object's rotational inertia I° about its mass centre, world, (3, 3)
            [kg·m²].

    Returns:
        F*_ff, shape (6,) [N, N·m].
    """
    if not isinstance(gains, ObjectImpedanceGains):
        raise ArgumentTypeError(f"gains: expected ObjectImpedanceGains, got {type(gains).__name__}")
    yd = as_array("ydot_des", ydot_des, (6,))
    ydd = as_array("yddot_des", yddot_des, (6,))
    m = as_scalar("mass", mass, low=0.0)
    I_o = as_array("inertia", inertia, (3, 3))
    w = yd[3:]
    Iw = I_o @ w
    obj = np.concatenate((m * ydd[:3], I_o @ ydd[3:] + np.array(cross3(w, Iw), dtype=Iw.dtype)))
    return -(gains.inertia @ ydd + gains.damping @ yd + obj)


def joint_impedance_acceleration(
    tau_f, qdot, dq, gains: JointImpedanceGains, M=None, *, include_contact_torque: bool = True
) -> np.ndarray:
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
    rhs = -(gains.damping @ as_array("qdot", qdot, (n,))) - gains.stiffness @ as_array(
        "dq", dq, (n,)
    )
    if include_contact_torque:
        rhs = rhs + as_array("tau_f", tau_f, (n,))
    if gains.uses_mass_matrix:
        if M is None:
            raise ConfigError(
                "M: required because JointImpedanceGains.inertia is 'M' (M_j = M), got None"
            )
        return solve_spd(as_array("M", M, (n, n)), rhs, name="M")
    return gains.inertia_inv @ rhs
