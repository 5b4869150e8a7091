"""Szewczyk's distributed impedance in 3-D, for hand grasps: the per-arm 6-D law and the SE(3)
reference planner (Szewczyk Secs. 2–3 lifted from the plane).

The paper develops the method in 3-D notation but runs it on two planar arms with point
contacts. Here each effector is a redundant 7-DOF arm holding the object with its hand, so each
contact transmits a force AND a moment. What changes, equation by equation:

- Eq. (4), grasp map: a hand contact has six columns, [I₃ 0; S(rⁱ) I₃] (force, moment at the
  contact point), so two hands give W of 6 × 12 (:func:`hand_grasp_map`); the internal loads
  (Eq. 7) span null(W), 6-dimensional: squeeze along the hand–hand axis, twist about it, and
  four shear/bending pairs. The planner loads only the squeeze, η̃ per hand
  (:func:`squeeze_basis`); the other five desired internal loads are zero.
- Eq. (8), target impedance: six components per hand, diagonal in the reference hand frame R̃.
  Position error R̃ᵀ(p − p̃); orientation error the rotation vector log(R̃ᵀR) in the same frame;
  velocity and acceleration errors R̃ᵀ(v − ṽ), R̃ᵀ(ω − ω̃), R̃ᵀ(ω̇ − ω̃̇). The closed loop
  M R̃₆ᵀ(V̇ − Ṽ̇) + B ė + K e = −F_c holds exactly (tested); since d/dt log(R̃ᵀR) equals
  R̃ᵀ(ω − ω̃) only to first order in the error, it is the orientation impedance linearized about
  the reference, as any 3-D extension of Eq. (8) with a minimal orientation error is.
- Eqs. (9)–(10), the arm: Λ = (J M⁻¹ Jᵀ)⁻¹ of the 6 × 7 hand Jacobian, Eq. (10) as re-derived
  in :mod:`drake_coop.math.distributed`. The arm is redundant (the paper's arms are not): the
  self-motion gets a joint damper and spring toward a posture through the dynamically
  consistent null-space projector (I − Jᵀ Λ J M⁻¹), which leaves the hand's acceleration, so
  Eq. (8), unchanged (:class:`SpatialArmImpedanceLaw`).
- Eq. (11), accompanying trajectories on SE(3): p̃ₐⁱ = p̃° + R̃° rⁱ_O, R̃ₐⁱ = R̃° R_OGⁱ, twist
  (ṽ° + ω̃° × rⁱ, ω̃°), acceleration (ã° + α̃° × rⁱ + ω̃° × (ω̃° × rⁱ), α̃°)
  (:func:`accompanying_hand_trajectory`, checked against finite differences of the pose).
- Eq. (13): Λ° = diag(m° I₃, R̃° I°_body R̃°ᵀ), C° = (−m° g, ω̃° × I° ω̃°): the humanoid lifts the
  object against gravity (the planar task was horizontal).
- Eq. (14): six filters per hand, X̃₊ = F̃_c/(B p + K) per contact-frame component. The
  translational offset adds, the rotational offset composes on the right: p̃ = p̃ₐ + R̃ₐ o_p,
  R̃ = R̃ₐ exp(S(o_R)), with o = X̃₊ + F̃_c/k_c the filter plus the static deflection of the
  compliant grasp (bushing stiffness k_c; k_t translational, k_r rotational).
- Eqs. (23)–(25), force loops: unchanged, per contact-frame component (one scalar loop each);
  Eq. (21), stiffness: :func:`drake_coop.math.stability.hand_stiffness_condition` (hand
  contacts add a rotational block); Eq. (44) is the planar closed form and does not apply.

Vector order: the papers' (linear, angular); wrenches (force; moment about the contact point).
``F`` is the wrench a hand applies ON the object (the arm feels −F). SI units. The law and the
planner are scalar-generic (float or numpy object arrays of AutoDiffXd).
"""

from __future__ import annotations

import numpy as np

from drake_coop.errors import ConfigError, GeometryError, NonFiniteError, ShapeError
from drake_coop.math._linalg import SpdFactor, cross, right_pinv, skew, solve_spd
from drake_coop.math._validate import as_array, as_scalar, values
from drake_coop.math.control.orientation import rotation_log
from drake_coop.math.distributed import TargetImpedance
from drake_coop.math.pose import rotation_exp, rpy_rates_to_angular, rpy_to_rotation

__all__ = [
    "OBJECT_STATE_SIZE",
    "REFERENCE_SIZE",
    "SpatialArmImpedanceLaw",
    "SpatialReferencePlanner",
    "accompanying_hand_trajectory",
    "hand_grasp_map",
    "split_reference",
    "squeeze_basis",
]

#: Per-arm reference: p̃ (3) [m], R̃ row-major (9), Ṽ = (ṽ, ω̃) (6) [m/s, rad/s],
#: Ṽ̇ = (ã, α̃) (6) [m/s², rad/s²].
REFERENCE_SIZE = 24
#: Desired object state: p° (3), roll-pitch-yaw (3), their first and second derivatives.
OBJECT_STATE_SIZE = 18


def _finite(name, x):
    if x.dtype != object and not np.isfinite(x).all():
        raise NonFiniteError(
            f"{name}: the 3-D distributed impedance law produced non-finite values {x.tolist()}"
        )
    return x


def _block_rotate(R, x):
    """blockdiag(R, R) x for x of size 6."""
    return np.concatenate((R @ x[:3], R @ x[3:]))


def hand_grasp_map(contact_points) -> np.ndarray:
    """Grasp map W of hand contacts, F° = W F, Szewczyk Eq. (4) for contacts that transmit a
    force and a moment: column block i is [I₃ 0; S(rⁱ) I₃].

    Args:
        contact_points: rⁱ from O° to contact i, base components, shape (n, 3) [m].

    Returns:
        W, shape (6, 6n); F stacks (fⁱ, tⁱ) per contact (force [N], moment about the contact
        point [N·m]). Scalar-generic.
    """
    r = as_array("contact_points", contact_points, (None, 3))
    if r.shape[0] == 0:
        raise ShapeError("contact_points: expected at least one contact, got none")
    dt = object if r.dtype == object else float
    blocks = []
    for ri in r:
        B = np.zeros((6, 6), dtype=dt)
        for k in range(6):
            B[k, k] = 1.0
        B[3:, :3] = skew(ri)
        blocks.append(B)
    return np.hstack(blocks)


def squeeze_basis(contact_points) -> np.ndarray:
    """The squeeze of two hand contacts: Ñ = (u, 0, −u, 0), u = (r² − r¹)/‖r² − r¹‖, Szewczyk
    Eq. (7) with η̃ the push of each hand toward the other (W Ñ = 0).

    Args:
        contact_points: r¹, r², shape (2, 3) [m].

    Returns:
        Ñ, shape (12,).

    Raises:
        GeometryError: the contacts coincide.
    """
    r = as_array("contact_points", contact_points, (2, 3))
    d = r[1] - r[0]
    n = float(np.linalg.norm(values(d)))
    if not n > 1e-9:
        raise GeometryError(f"contact_points: the two hands coincide (distance {n:.3g} m)")
    u = d / np.sqrt(d @ d) if d.dtype == object else d / n
    z = 0.0 * u
    return np.concatenate((u, z, -u, z))


def accompanying_hand_trajectory(p_o, R_o, v_o, w_o, a_o, alpha_o, r_O, R_OG):
    """A hand's accompanying trajectory on SE(3), Szewczyk Eq. (11) and its derivatives: the
    grasp frame G rigidly attached to the desired object motion.

    Args:
        p_o, R_o: desired object pose (position [m] (3,), rotation (3, 3)).
        v_o, w_o: desired object velocity and angular velocity, world (3,) each.
        a_o, alpha_o: desired object acceleration and angular acceleration, world (3,) each.
        r_O, R_OG: the grasp frame in the object frame (position [m] (3,), rotation (3, 3)).

    Returns:
        (p̃ₐ (3,), R̃ₐ (3, 3), Ṽₐ = (v, ω) (6,), Ṽ̇ₐ = (a, α) (6,)), world components.
    """
    r = R_o @ r_O
    wr = cross(w_o, r)
    return (
        p_o + r,
        R_o @ R_OG,
        np.concatenate((v_o + wr, w_o)),
        np.concatenate((a_o + cross(alpha_o, r) + cross(w_o, wr), alpha_o)),
    )


def split_reference(reference):
    """(p̃ (3,), R̃ (3, 3), Ṽ (6,), Ṽ̇ (6,)) of a packed per-arm reference of size 24."""
    return reference[0:3], reference[3:12].reshape(3, 3), reference[12:18], reference[18:24]


def _impedance6(impedance) -> TargetImpedance:
    if not isinstance(impedance, TargetImpedance) or impedance.size != 6:
        raise ConfigError(
            f"impedance: expected a 6-component TargetImpedance (x, y, z, rx, ry, rz of the hand "
            f"frame), got {impedance!r}"
        )
    return impedance


class SpatialArmImpedanceLaw:
    """One redundant arm's 6-D force-based impedance with force loops and a damped self-motion,
    Szewczyk Eqs. (8)–(10) and Fig. 8 in 3-D (module docstring).

    Per tick, with R̃ the reference hand frame and R̃₆ = blockdiag(R̃, R̃):

    - force loop (Fig. 8) on the components with k_F > 0: δ̇ = k_F ⊙ (F̃_c − F_c), F_c = R̃₆ᵀ F;
    - errors e = (R̃ᵀ(p − p̃), log(R̃ᵀR)) − δ, ė = R̃₆ᵀ(V − Ṽ) − δ̇;
    - commanded hand acceleration V̇* = Ṽ̇ − R̃₆ M⁻¹(B ė + K e + F_c) (Eq. 8 solved for V̇);
    - F_cmd = Λ(V̇* + J M⁻¹ c − J̇q̇) + F (Eq. 10 re-derived, Λ = (J M⁻¹ Jᵀ)⁻¹);
    - τ = Jᵀ F_cmd + (I − Jᵀ Λ J M⁻¹)(−D q̇ − K_n (q − q_n)) (posture in the null space).

    Then the arm M q̈ + c = τ − Jᵀ F gives J q̈ + J̇q̇ = V̇*, i.e. Eq. (8) in contact-frame
    components, M R̃₆ᵀ(V̇ − Ṽ̇) + B ė + K e = −F_c, whatever the null-space torque.

    The gains act in the reference frame R̃, which includes Eq. (14)'s rotational offset o_R;
    the planner's filters X̃₊ and F̃_c are in the accompanying frame R̃ₐ = R̃ exp(−S(o_R)). Gains
    isotropic within the translational and within the rotational block (the shipped
    scenarios') do not see the difference, and a resting bushing grasp is then an exact
    equilibrium (tested); anisotropic gains see a first-order error |o_R| ΔK |X̃₊| (o_R ≈
    t̃/k_r: 1e-4 rad with the scenarios' hand moments).

    Args:
        impedance: 6-component TargetImpedance (x, y, z [kg, N·s/m, N/m]; rx, ry, rz
            [kg·m², N·m·s/rad, N·m/rad]) in the reference hand frame.
        force_gains: k_F per component, shape (6,) [m/(s·N), rad/(s·N·m)]; 0 = pure impedance.
        null_damping: D [N·m·s/rad] ≥ 0 of the self-motion.
        null_stiffness: K_n [N·m/rad] ≥ 0 toward ``posture``.
        posture: q_n [rad], shape (n,); required when null_stiffness > 0.
    """

    def __init__(
        self,
        *,
        impedance: TargetImpedance,
        force_gains=(0.0,) * 6,
        null_damping: float = 0.0,
        null_stiffness: float = 0.0,
        posture=None,
    ):
        self.impedance = _impedance6(impedance)
        kf = as_array("force_gains", force_gains, (6,)).astype(float)
        if np.any(kf < 0):
            raise ConfigError(f"force_gains: expected k_F >= 0, got {kf.tolist()}")
        self.force_gains = kf
        self.force_controlled = [i for i in range(6) if kf[i] > 0.0]
        self.null_damping = as_scalar("null_damping", null_damping, low=0.0)
        self.null_stiffness = as_scalar("null_stiffness", null_stiffness, low=0.0)
        if posture is None:
            if self.null_stiffness > 0.0:
                raise ConfigError("posture: required when null_stiffness > 0")
            self.posture = None
        else:
            self.posture = as_array("posture", posture, (None,)).astype(float)
        self._Minv = 1.0 / self.impedance.mass

    def hand_acceleration(self, p, R, V, F, reference, F_des, delta):
        """The commanded hand acceleration V̇* (world, (6,)) and δ̇ (6,) of one tick.

        Args:
            p, R: hand (grasp frame) position [m] (3,) and rotation (3, 3).
            V: hand twist (v, ω), world (6,). F: wrench of the hand on the object, world (6,).
            reference: packed (p̃, R̃, Ṽ, Ṽ̇), size 24. F_des: F̃_c in the reference frame (6,).
            The planner gives F̃_c in the accompanying frame R̃ₐ = R̃ exp(−S(o_R)): the two
            differ by the rotational offset o_R of Eq. (14), a relative error |o_R| on the
            force-looped component (1e-3 with the scenarios' grasps and gains).
            delta: force-loop offsets δ (6,) (zero where there is no force loop).
        """
        p_r, R_r, V_r, A_r = split_reference(reference)
        RT = R_r.T
        F_c = _block_rotate(RT, F)
        delta_dot = self.force_gains * (F_des - F_c)
        generic = any(x.dtype == object for x in (R, R_r))
        e = np.concatenate((RT @ (p - p_r), rotation_log((RT @ R).tolist(), generic))) - delta
        ed = _block_rotate(RT, V - V_r) - delta_dot
        imp = self.impedance
        u = (imp.damping * ed + imp.stiffness * e + F_c) * self._Minv
        return A_r - _block_rotate(R_r, u), delta_dot

    def step(self, M, c, J, Jdot_v, q, v, p, R, F, reference, F_des, delta):
        """One evaluation.

        Args:
            M, c: arm inertia (n, n) and bias (n,) (M q̈ + c = τ + τ_ext).
            J, Jdot_v: hand Jacobian (6, n) (rows v, ω) and J̇q̇ (6,).
            q, v: joint angles and rates (n,). p, R: hand position and rotation.
            F, reference, F_des, delta: see :meth:`hand_acceleration`.

        Returns:
            (τ (n,) [N·m], δ̇ (6,)).
        """
        V = J @ v
        A, delta_dot = self.hand_acceleration(p, R, V, F, reference, F_des, delta)
        fac = SpdFactor(M, name="M")
        X = fac.solve(J.T)  # M⁻¹Jᵀ, (n, 6)
        Lam_inv = J @ X
        F_cmd = solve_spd(Lam_inv, A + X.T @ c - Jdot_v, name="J M^-1 J^T") + F
        tau = J.T @ F_cmd
        if self.null_damping or self.null_stiffness:
            tau0 = -self.null_damping * v
            if self.null_stiffness:
                tau0 = tau0 - self.null_stiffness * (q - self.posture)
            # (I − Jᵀ Λ J M⁻¹) τ₀ = τ₀ − Jᵀ Λ (M⁻¹Jᵀ)ᵀ τ₀
            tau = tau + tau0 - J.T @ solve_spd(Lam_inv, X.T @ tau0, name="J M^-1 J^T")
        return _finite("tau", tau), delta_dot


class SpatialReferencePlanner:
    """The shared part of 3-D distributed impedance for two hands: per-hand references from the
    desired object motion, Szewczyk Eqs. (11)–(14) on SE(3) (module docstring).

    Per hand i, from the desired object state (pose, twist, acceleration):

    - accompanying trajectory (Eq. 11): :func:`accompanying_hand_trajectory`;
    - desired wrenches (Eqs. 12–13): F̃ = W̃♯(Λ̃° Ṽ̇° + C̃° − F̃_ext) + Ñ η̃ (W̃ of
      :func:`hand_grasp_map` at the desired pose, Ñ of :func:`squeeze_basis`), and
      F̃ⁱ_c = R̃ₐ₆ᵀ F̃ⁱ in the accompanying hand frame;
    - additional trajectory (Eq. 14): X̃₊ = F̃_c/(B p + K) per component (state x₊, 6 per hand),
      plus the grasp's static deflection F̃_c/k_c; reference p̃ = p̃ₐ + R̃ₐ o_p,
      R̃ = R̃ₐ exp(S(o_R)), ṽ = ṽₐ + R̃ₐ ẋ₊_p + ω̃ × R̃ₐ o_p, ω̃ = ω̃ₐ + R̃ₐ ẋ₊_R, Ṽ̇ = Ṽ̇ₐ.

    What the reference twist and acceleration omit, as in the planar planner: the rate of the
    deflection term F̃_c/k_c and the second derivative of X̃₊ (a velocity/acceleration
    feedforward error of order |d F̃_c/dt|/k_c, no steady-state error), and the coupling of the
    rotational offset's rate with ω̃ (second order in the offset: 1e-3 rad offsets here).

    Args:
        grasp_offsets: per hand (r_O [m] (3,), R_OG (3, 3)), the grasp frames in the object
            frame, whose origin is the object's mass centre O°.
        object_mass: m° [kg]. object_inertia: I° about O°, object frame (3, 3) [kg·m²].
        impedances: per hand its 6-component TargetImpedance (B, K of the filters).
        gravity: g [m/s²] (3,).
        contact_stiffness: (k_t [N/m], k_r [N·m/rad]) of the grasps; (0, 0) for rigid grasps.
    """

    def __init__(
        self,
        *,
        grasp_offsets,
        object_mass: float,
        object_inertia,
        impedances,
        gravity=(0.0, 0.0, -9.81),
        contact_stiffness=(0.0, 0.0),
    ):
        if len(grasp_offsets) != 2:
            raise ConfigError(
                f"grasp_offsets: the 3-D planner handles two hands, got {len(grasp_offsets)}"
            )
        self.r_O = np.array([as_array("r_O", r, (3,)).astype(float) for r, _ in grasp_offsets])
        self.R_OG = np.array([as_array("R_OG", R, (3, 3)).astype(float) for _, R in grasp_offsets])
        if not float(np.linalg.norm(self.r_O[1] - self.r_O[0])) > 1e-9:
            raise GeometryError("grasp_offsets: the two hands coincide")
        self.mass = as_scalar("object_mass", object_mass, low=0.0, low_open=True)
        self.inertia = as_array("object_inertia", object_inertia, (3, 3)).astype(float)
        if len(impedances) != 2:
            raise ConfigError(f"impedances: expected 2, got {len(impedances)}")
        self.impedances = [_impedance6(z) for z in impedances]
        self.gravity = as_array("gravity", gravity, (3,)).astype(float)
        k = as_array("contact_stiffness", contact_stiffness, (2,)).astype(float)
        if np.any(k < 0):
            raise ConfigError(f"contact_stiffness: expected >= 0, got {k.tolist()}")
        self.contact_stiffness = k
        with np.errstate(divide="ignore"):
            inv = np.where(k > 0, 1.0 / np.where(k > 0, k, 1.0), 0.0)
        self._compliance = np.repeat(inv, 3)  # (1/k_t ×3, 1/k_r ×3), 0 for rigid
        self._B = np.concatenate([z.damping for z in self.impedances])
        self._K = np.concatenate([z.stiffness for z in self.impedances])
        self._filter_coeff: dict = {}

    def object_motion(self, x_des):
        """(p, R, v, ω, a, α) of the desired object state (18,) (Eq. 11's inputs)."""
        w, alpha = rpy_rates_to_angular(x_des[3:6], x_des[9:12], x_des[15:18])
        return x_des[0:3], rpy_to_rotation(x_des[3:6]), x_des[6:9], w, x_des[12:15], alpha

    def desired_wrenches(self, R_o, w_o, a_o, alpha_o, eta, F_ext):
        """F̃ in world components, shape (2, 6), and the contact points rⁱ (2, 3) (Eq. 13)."""
        r = self.r_O @ R_o.T
        I_w = R_o @ self.inertia @ R_o.T
        wrench = np.concatenate(
            (self.mass * (a_o - self.gravity), I_w @ alpha_o + cross(w_o, I_w @ w_o))
        )
        W = hand_grasp_map(r)
        F = right_pinv(W, name="W") @ (wrench - F_ext) + squeeze_basis(r) * eta
        return F.reshape(2, 6), r

    def plan(self, x_des, eta, F_ext, x_plus):
        """References, desired contact-frame wrenches and the filters' rates.

        Args:
            x_des: desired object state (p, rpy, ṗ, ṙpy, p̈, r̈py), shape (18,).
            eta: desired squeeze η̃ [N] per hand.
            F_ext: desired external wrench on the object at O°, world (6,) [N, N·m].
            x_plus: filter states X̃₊, per hand (6,) in its accompanying frame, shape (12,).

        Returns:
            (references (2, 24), F̃_c (2, 6), Ẋ₊ (12,)).
        """
        p_o, R_o, v_o, w_o, a_o, al_o = self.object_motion(x_des)
        F_base, _ = self.desired_wrenches(R_o, w_o, a_o, al_o, eta, F_ext)
        refs, F_cs, rates = [], [], []
        for i in range(2):
            p_a, R_a, V_a, A_a = accompanying_hand_trajectory(
                p_o, R_o, v_o, w_o, a_o, al_o, self.r_O[i], self.R_OG[i]
            )
            F_c = _block_rotate(R_a.T, F_base[i])
            xp = x_plus[6 * i : 6 * i + 6]
            z = self.impedances[i]
            rate = (F_c - z.stiffness * xp) / z.damping
            o = xp + F_c * self._compliance
            off_p = R_a @ o[:3]
            p_r = p_a + off_p
            R_r = R_a @ rotation_exp(o[3:])
            V_r = np.concatenate(
                (V_a[:3] + R_a @ rate[:3] + cross(V_a[3:], off_p), V_a[3:] + R_a @ rate[3:])
            )
            refs.append(np.concatenate((p_r, R_r.reshape(9), V_r, A_a)))
            F_cs.append(F_c)
            rates.append(rate)
        return _finite("references", np.array(refs)), np.array(F_cs), np.concatenate(rates)

    def static_filter_state(self, x_des, eta, F_ext=None) -> np.ndarray:
        """X̃₊ at rest, F̃_c/K (12,): the filters' state for a grasp that starts loaded."""
        F_ext = np.zeros(6) if F_ext is None else F_ext
        _, F_c, _ = self.plan(np.asarray(x_des, float), float(eta), F_ext, np.zeros(12))
        return F_c.reshape(-1) / self._K

    def filter_step(self, x_plus, F_c, dt: float):
        """Exact zero-order-hold update of the twelve Eq. (14) filters over dt [s]."""
        F = np.asarray(F_c).reshape(-1)
        x = np.asarray(x_plus)
        a = self._filter_coeff.get(dt)
        if a is None:
            h = as_scalar("dt", dt, low=0.0, low_open=True)
            a = self._filter_coeff.setdefault(dt, -np.expm1(-self._K * h / self._B))
        return _finite("x_plus", x + a * (F / self._K - x))
