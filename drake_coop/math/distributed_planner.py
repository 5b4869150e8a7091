"""Distributed impedance per tick: the shared reference planner and the per-arm law (Szewczyk Secs.
2–3).

Planar (the paper's experiments move the object in a horizontal plane): object configuration
(x, y, θ), point-contact forces (F_x, F_y), contact frames given by their angle φ in the plane.
Validated once at construction; per tick only the results are checked for finiteness.

Contact-frame conventions (Eq. 38): contact i's frame has its y axis along the direction in
which the effector pushes (toward the object for a squeeze). In ``frame_mode="object"`` the
frames turn with the desired object orientation, φ_i = θ̃ + φ_i⁰ (transport task, Fig. 11a);
in ``frame_mode="force"`` each frame's y axis is aligned with the desired contact force F̃ⁱ, as
in the contact task ("because F_ext changes during the task, contact-frame orientations also
change", Sec. 6). The additional trajectory (Eq. 14) and the external force loop (Fig. 8) are
both integrated in these rotating contact-frame components — the paper's choice: each
manipulator's impedance and force loop are defined along its own contact axes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from drake_coop.errors import (
    ConfigError,
    GeometryError,
    NonFiniteError,
    NotPositiveDefiniteError,
    RankDeficiencyError,
    ShapeError,
    UnknownNameError,
)
from drake_coop.math._linalg import SpdFactor, numerical_rank, solve_spd
from drake_coop.math._validate import as_array, as_scalar
from drake_coop.math.distributed import (
    TargetImpedance,
    grasp_map,
    reference_filter_step,
    right_inverse,
)

FRAME_MODES = ("object", "force")
#: Size of a per-arm reference: X̃ (2), X̃̇ (2), X̃̈ (2) [m, m/s, m/s²] and the frame angle φ [rad].
REFERENCE_SIZE = 7
_J2 = np.array([[0.0, -1.0], [1.0, 0.0]])  # ẑ × (·) in the plane


def rot2(phi) -> np.ndarray:
    """Planar rotation R(φ) (contact frame → base), shape (2, 2); scalar-generic."""
    generic = not isinstance(phi, (float, int))
    c, s = (np.cos(phi), np.sin(phi)) if generic else (math.cos(phi), math.sin(phi))
    return np.array([[c, -s], [s, c]], dtype=object if generic else float)


def _finite(name, x):
    if x.dtype != object and not np.isfinite(x).all():
        raise NonFiniteError(
            f"{name}: the distributed impedance law produced non-finite values {x.tolist()}"
        )
    return x


def check_force_selection(
    W, force_controlled: Sequence[int], extra_position_rows=None, *, free_directions: int = 0
) -> int:
    """Validates the choice of force-controlled components, Szewczyk Sec. 2.3: the remaining
    (purely impedance-controlled) columns πW of W must have full row rank, so that they fix the
    object's configuration (n_π ≥ 3 planar, ≥ 6 spatial).

    Args:
        W: grasp map in contact-frame components, shape (d, m) (d = 3 planar, 6 spatial).
        force_controlled: indices of the force-controlled components in the stacked vector.
        extra_position_rows: optional columns to add to πW, shape (d, e) — environment contacts
            with infinite normal impedance (the wall of the contact task, Sec. 6.1).
        free_directions: object directions deliberately left to the force loops (default 0:
            Sec. 3's full-rank requirement). The contact task of Sec. 6 needs 1: a frictionless
            wall whose normal passes through the cylinder's axis and two tangential position
            components give πW of rank 2, whatever the contact-frame angles (the sum of the two
            tangential columns is the only one that moves y and θ).

    Returns:
        n_π, the number of purely impedance-controlled components (including the extra ones).

    Raises:
        RankDeficiencyError: πW is rank deficient; names the selection.
    """
    Wa = as_array("W", W, (None, None))
    d, m = Wa.shape
    sel = sorted({int(i) for i in force_controlled})
    if any(i < 0 or i >= m for i in sel):
        raise ShapeError(f"force_controlled: expected component indices in [0, {m}), got {sel}")
    pi = [i for i in range(m) if i not in sel]
    W_pi = Wa[:, pi]
    if extra_position_rows is not None:
        W_pi = np.hstack([W_pi, as_array("extra_position_rows", extra_position_rows, (d, None))])
    rank = numerical_rank(W_pi) if W_pi.size else 0
    needed = d - int(free_directions)
    if rank < needed:
        raise RankDeficiencyError(
            f"force_controlled: the purely impedance-controlled components {pi} give πW of rank "
            f"{rank}, "
            f"expected {needed} (they must fix the object; choose fewer or other force-controlled "
            "components "
            f"than {sel})",
            rank=rank,
            expected=needed,
        )
    return W_pi.shape[1]


class ArmImpedanceLaw:
    """Per-arm force-based impedance with an external force loop, Szewczyk Eqs. (8)–(10), Fig. 8.

    The target impedance (Mⁱ, Bⁱ, Kⁱ diagonal in the contact frame) becomes, in base
    components at frame angle φ, R diag(·) Rᵀ. Along the force-controlled components v the
    reference velocity is modified by k_Fᵛ(F̃ᵛ − Fᵛ) (Fig. 8): the offset δ (contact-frame
    components) has δ̇ = k_F ⊙ (F̃_c − F_c) and enters as X̃ + Rδ, X̃̇ + Rδ̇. Then
    F_cmd = Λ X̃̈ − ΛM⁻¹(Bė + Ke) + μ + (I − ΛM⁻¹)F (Eq. 10 re-derived, as
    :func:`~drake_coop.math.distributed.impedance_operational_force` with Λ, μ of
    :func:`~drake_coop.math.operational_space.operational_space_terms`; computed here in
    contact-frame components with one factorization of M, equal to them — tested) and τ = JᵀF_cmd.

    Args:
        impedance: the target impedance (2 components: contact-frame x, y).
        force_gains: k_F per component [m/(s·N)]; 0 = pure impedance.
    """

    def __init__(self, *, impedance: TargetImpedance, force_gains=(0.0, 0.0)):
        if not isinstance(impedance, TargetImpedance) or impedance.size != 2:
            raise ConfigError(
                f"impedance: expected a 2-component TargetImpedance, got {impedance!r}"
            )
        kf = as_array("force_gains", force_gains, (2,)).astype(float)
        if np.any(kf < 0):
            raise ConfigError(f"force_gains: expected k_F >= 0 [m/(s·N)], got {kf.tolist()}")
        self.impedance, self.force_gains = impedance, kf
        self.force_controlled = [i for i in range(2) if kf[i] > 0.0]

    def step(self, M, c, J, Jdot_v, X, Xdot, F, reference, F_des, delta):
        """One evaluation.

        Args:
            M, c: arm inertia (n, n) and bias (n,). J: fingertip Jacobian (2, n) (planar rows).
            Jdot_v: J̇q̇ (2,). X, Xdot: fingertip position and velocity (2,).
            F: measured force of the fingertip on the object, base components (2,) [N].
            reference: (X̃, X̃̇, X̃̈, φ), shape (7,). F_des: F̃ in contact components (2,) [N].
            delta: force-loop offset δ, contact components (2,) [m].
        Returns:
            (τ (n,) [N·m], δ̇ (2,) [m/s]).
        """
        if M.shape == (2, 2) and J.shape == (2, 2):
            return self._step_2dof(M, c, J, Jdot_v, X, Xdot, F, reference, F_des, delta)
        ref = reference
        R = rot2(ref[6])
        F_c = R.T @ F
        delta_dot = self.force_gains * (F_des - F_c)
        # Errors and the target law in contact-frame components (diagonal gains), then back to
        # base: a_des = X̃̈ − R M⁻¹(B ė_c + K e_c + F_c) (Eq. 8 solved for Ẍ).
        e_c = R.T @ (X - ref[0:2]) - delta
        ed_c = R.T @ (Xdot - ref[2:4]) - delta_dot
        imp = self.impedance
        a_des = ref[4:6] - R @ ((imp.damping * ed_c + imp.stiffness * e_c + F_c) / imp.mass)
        # Λ = (J M⁻¹ Jᵀ)⁻¹ and μ = Λ(J M⁻¹ c − J̇q̇) (Eq. 9, as operational_space_terms) with one
        # Cholesky factor of M; F_cmd = Λ a_des + μ + F = Λ(a_des + J M⁻¹ c − J̇q̇) + F.
        X_ = SpdFactor(M, name="M").solve(J.T)  # M⁻¹Jᵀ
        F_cmd = solve_spd(J @ X_, a_des + X_.T @ c - Jdot_v, name="J M^-1 J^T") + F
        return _finite("tau", J.T @ F_cmd), delta_dot

    def _step_2dof(self, M, c, J, Jdot_v, X, Xdot, F, ref, F_des, delta):
        # The same law as step() for a 2-joint arm, on Python scalars (floats or AutoDiffXd):
        # on 2x2 matrices numpy's per-call overhead is most of the cost.
        generic = any(a.dtype == object for a in (M, J, X, F, ref))
        cos, sin = (np.cos, np.sin) if generic else (math.cos, math.sin)
        (m00, m01), (_, m11) = M.tolist()
        (j00, j01), (j10, j11) = J.tolist()
        cp, sp = cos(ref[6]), sin(ref[6])
        fx, fy = F.tolist()
        Fc = [cp * fx + sp * fy, -sp * fx + cp * fy]
        kf = self.force_gains
        dd = [kf[0] * (F_des[0] - Fc[0]), kf[1] * (F_des[1] - Fc[1])]
        ex, ey = X[0] - ref[0], X[1] - ref[1]
        vx, vy = Xdot[0] - ref[2], Xdot[1] - ref[3]
        e_c = [cp * ex + sp * ey - delta[0], -sp * ex + cp * ey - delta[1]]
        ed_c = [cp * vx + sp * vy - dd[0], -sp * vx + cp * vy - dd[1]]
        imp = self.impedance
        u = [
            (imp.damping[k] * ed_c[k] + imp.stiffness[k] * e_c[k] + Fc[k]) / imp.mass[k]
            for k in range(2)
        ]
        ax = ref[4] - (cp * u[0] - sp * u[1])
        ay = ref[5] - (sp * u[0] + cp * u[1])
        det = m00 * m11 - m01 * m01
        if not (
            float(getattr(det, "value", lambda: det)()) > 0.0
            and float(getattr(m00, "value", lambda: m00)()) > 0.0
        ):
            raise NotPositiveDefiniteError("M: expected a positive definite 2x2 inertia matrix")
        # M⁻¹Jᵀ, Γ = J M⁻¹ Jᵀ, F_cmd = Γ⁻¹(a_des + J M⁻¹ c − J̇q̇) + F, τ = Jᵀ F_cmd
        i00, i01, i11 = m11 / det, -m01 / det, m00 / det
        x00, x10 = i00 * j00 + i01 * j01, i01 * j00 + i11 * j01  # column 0 of M⁻¹Jᵀ
        x01, x11 = i00 * j10 + i01 * j11, i01 * j10 + i11 * j11  # column 1
        g00, g01, g11 = j00 * x00 + j01 * x10, j00 * x01 + j01 * x11, j10 * x01 + j11 * x11
        c0, c1 = c.tolist()
        b0 = ax + x00 * c0 + x10 * c1 - Jdot_v[0]
        b1 = ay + x01 * c0 + x11 * c1 - Jdot_v[1]
        gd = g00 * g11 - g01 * g01
        if not float(getattr(gd, "value", lambda: gd)()) > 1e-12 * float(
            getattr(g00 * g11, "value", lambda: g00 * g11)()
        ):
            raise RankDeficiencyError(
                "J: expected a nonsingular 2x2 fingertip Jacobian (the arm is at a singularity)",
                rank=1,
                expected=2,
            )
        f0 = (g11 * b0 - g01 * b1) / gd + fx
        f1 = (-g01 * b0 + g00 * b1) / gd + fy
        dt = object if generic else float
        tau = np.array([j00 * f0 + j10 * f1, j01 * f0 + j11 * f1], dtype=dt)
        return _finite("tau", tau), np.array(dd, dtype=dt)


class DistributedReferencePlanner:
    """The shared part of distributed impedance: per-arm references from the object task,
    Szewczyk Eqs. (11)–(14).

    Per contact i with rⁱ = R(θ̃) rⁱ_O:

    - accompanying trajectory (Eq. 11, read as X̃ₐⁱ = X̃° + R(θ̃) rⁱ_O; the transcription's
      −°R̃_bᵀ is the same rotation with Szewczyk's frame naming) and its first two derivatives;
    - desired contact forces (Eqs. 12–13): F̃ = W̃♯(Λ̃° Ṽ̇° + C̃° − F̃_ext) + Ñ η̃ in base
      components (Ñ: the squeeze along the line of the contacts, so η̃ is each contact's push);
      F̃ⁱ_c = R(φᵢ)ᵀ F̃ⁱ in its contact frame;
    - additional trajectory (Eq. 14): X̃₊ⁱ = F̃ⁱ_c/(Bⁱp + Kⁱ) per contact-frame component, plus
      the static deflection F̃ⁱ_c/k_c of compliant contacts (k_c = 0: none), so that the object's
      contact point, not the fingertip, follows X̃ₐ;
    - reference X̃ⁱ = X̃ₐⁱ + R(φᵢ)X̃₊ⁱ, X̃̇ⁱ = X̃̇ₐⁱ + R(φᵢ)X̃̇₊ⁱ + φ̇ᵢ ẑ×R(φᵢ)X̃₊ⁱ (φ̇ = θ̇ for
      object frames, neglected for force-aligned frames), X̃̈ⁱ = X̃̈ₐⁱ.

    What X̃̇ⁱ omits, deliberately: the rate of the deflection term, R(φ) d/dt(F̃ⁱ_c/k_c) (it is
    zero when F̃_c is constant in the contact frame — a held squeeze, the transport at rest
    between moves — and of order |Ḟ̃_c|/k_c otherwise: 2e-5 m/s for a 2 N/s force ramp on
    the scenarios' k_c = 1e5 N/m), the rotation rate of force-aligned frames, and X̃₊'s second
    derivative in
    X̃̈ⁱ. Szewczyk's Eq. (14) defines X̃₊ only as a position offset; these terms enter the
    impedance as a small velocity/acceleration feed-forward error, not as a steady-state error.

    Args:
        contact_points: rⁱ_O in the object frame, shape (n, 2) [m].
        object_mass: m° [kg]. object_inertia: I°_zz [kg·m²].
        impedances: per contact its TargetImpedance (B, K of the filter).
        frame_mode: "object" or "force" (module docstring).
        frame_offsets: φᵢ⁰ for object frames [rad], shape (n,).
        contact_stiffness: k_c of the grasp springs [N/m] (0 = rigid, no deflection term).
    """

    def __init__(
        self,
        *,
        contact_points,
        object_mass: float,
        object_inertia: float,
        impedances,
        frame_mode: str = "object",
        frame_offsets=None,
        contact_stiffness: float = 0.0,
    ):
        self.r_O = as_array("contact_points", contact_points, (None, 2)).astype(float)
        self.n = self.r_O.shape[0]
        if self.n != 2:
            raise ConfigError(
                f"contact_points: the planner handles two point contacts (Szewczyk Secs. 5–6), "
                f"got {self.n}"
            )
        self.mass = as_scalar("object_mass", object_mass, low=0.0, low_open=True)
        self.inertia = as_scalar("object_inertia", object_inertia, low=0.0, low_open=True)
        if len(impedances) != self.n or not all(
            isinstance(z, TargetImpedance) and z.size == 2 for z in impedances
        ):
            raise ConfigError(
                f"impedances: expected {self.n} two-component TargetImpedance objects"
            )
        self.impedances = list(impedances)
        if frame_mode not in FRAME_MODES:
            raise UnknownNameError(
                f"frame_mode: expected one of {list(FRAME_MODES)}, got {frame_mode!r}"
            )
        self.frame_mode = frame_mode
        self.frame_offsets = (
            as_array("frame_offsets", frame_offsets, (self.n,)).astype(float)
            if frame_offsets is not None
            else np.zeros(self.n)
        )
        self.contact_stiffness = as_scalar("contact_stiffness", contact_stiffness, low=0.0)
        self.Lambda_o = np.diag([self.mass, self.mass, self.inertia])
        self._B = np.concatenate([z.damping for z in self.impedances])
        self._K = np.concatenate([z.stiffness for z in self.impedances])
        self._filter_coeff: dict = {}
        # per contact (B_x, B_y, K_x, K_y, φ⁰) as Python floats, for the float path of plan()
        self._contact_floats = [
            (*z.damping.tolist(), *z.stiffness.tolist(), float(o))
            for z, o in zip(self.impedances, self.frame_offsets)
        ]
        gap = float(np.linalg.norm(self.r_O[1] - self.r_O[0]))
        if not gap > 1e-9:
            raise GeometryError(f"contact_points: the two contacts coincide (distance {gap:.3g} m)")

    def contact_forces(self, x_des, eta, F_ext):
        """F̃ in base components, shape (n, 2), Eq. (13) (see the class docstring)."""
        th, a_o = x_des[2], x_des[6:9]
        r = self.r_O @ rot2(th).T
        W = grasp_map(r, planar=True)
        d = r[1] - r[0]
        u = d / np.sqrt(d @ d)
        N = np.concatenate([u, -u])
        F = right_inverse(W) @ (self.Lambda_o @ a_o - F_ext) + N * eta
        return F.reshape(self.n, 2), r

    def frame_angles(self, theta, F_base):
        """Contact frame angles φᵢ [rad], shape (n,)."""
        if self.frame_mode == "object":
            return [theta + o for o in self.frame_offsets]
        return [
            np.arctan2(-f[0], f[1]) if not isinstance(f[0], float) else math.atan2(-f[0], f[1])
            for f in F_base
        ]

    def plan(self, x_des, eta, F_ext, x_plus):
        """References, desired contact-frame forces and the filter's rate.

        Args:
            x_des: desired object (x, y, θ, ẋ, ẏ, θ̇, ẍ, ÿ, θ̈), shape (9,) [m, rad, /s, /s²].
            eta: desired internal load η̃ [N] (each contact's push for two contacts).
            F_ext: desired external wrench on the object (F_x, F_y, M_z) [N, N·m], shape (3,).
            x_plus: filter state X̃₊ per contact, contact components, shape (2n,) [m].
        Returns:
            (references (n, 7), F̃_c (n, 2) [N], Ẋ₊ (2n,) [m/s], φ (n,) [rad]).
        """
        if (
            type(x_des) is np.ndarray
            and x_des.dtype == float
            and type(x_plus) is np.ndarray
            and x_plus.dtype == float
            and type(F_ext) is np.ndarray
            and F_ext.dtype == float
            and isinstance(eta, float)
            and x_des.shape == (9,)
            and x_plus.shape == (4,)
            and F_ext.shape == (3,)
        ):
            return self._plan_float(x_des, eta, F_ext, x_plus)
        return self._plan_generic(x_des, eta, F_ext, x_plus)

    def _plan_generic(self, x_des, eta, F_ext, x_plus):
        F_base, r = self.contact_forces(x_des, eta, F_ext)
        th_d, thdd = x_des[5], x_des[8]
        phis = self.frame_angles(x_des[2], F_base)
        x_plus = x_plus.reshape(self.n, 2)
        refs, F_c_all, rates = [], [], []
        for i in range(self.n):
            R = rot2(phis[i])
            F_c = R.T @ F_base[i]
            B, K = self.impedances[i].damping, self.impedances[i].stiffness
            rate = (F_c - K * x_plus[i]) / B
            offset = x_plus[i] + (
                F_c / self.contact_stiffness if self.contact_stiffness else 0.0 * F_c
            )
            Jr = _J2 @ r[i]
            X_a = x_des[0:2] + r[i]
            Xd_a = x_des[3:5] + th_d * Jr
            Xdd_a = x_des[6:8] + thdd * Jr - th_d * th_d * r[i]
            Ro = R @ offset
            phi_dot = th_d if self.frame_mode == "object" else 0.0 * th_d
            refs.append(
                np.concatenate([X_a + Ro, Xd_a + R @ rate + phi_dot * (_J2 @ Ro), Xdd_a, [phis[i]]])
            )
            F_c_all.append(F_c)
            rates.append(rate)
        refs = np.array(refs)
        return _finite("references", refs), np.array(F_c_all), np.concatenate(rates), np.array(phis)

    def _plan_float(self, x_des, eta, F_ext, x_plus):
        # The same computation as _plan_generic for two planar contacts on Python floats (numpy's
        # per-call overhead on 2-vectors is most of the cost; tests check both paths agree).
        # W♯ b in closed form: with s = r¹ + r², W Wᵀ = [[2, 0, −s_y], [0, 2, s_x], [−s_y, s_x,
        # |r¹|² + |r²|²]], eliminated to y₂ = (b₂ + (s_y b₀ − s_x b₁)/2) / (|r¹ − r²|²/2).
        xs = x_des.tolist()
        x, y, th, xd, yd, thd, xdd, ydd, thdd = xs
        ct, st = math.cos(th), math.sin(th)
        (a1, b1), (a2, b2) = self.r_O.tolist()
        r = ((ct * a1 - st * b1, st * a1 + ct * b1), (ct * a2 - st * b2, st * a2 + ct * b2))
        fe = F_ext.tolist()
        w0, w1, w2 = self.mass * xdd - fe[0], self.mass * ydd - fe[1], self.inertia * thdd - fe[2]
        sx, sy = r[0][0] + r[1][0], r[0][1] + r[1][1]
        dx, dy = r[1][0] - r[0][0], r[1][1] - r[0][1]
        dd = dx * dx + dy * dy
        y2 = (w2 + 0.5 * (sy * w0 - sx * w1)) / (0.5 * dd)
        y0, y1 = 0.5 * (w0 + sy * y2), 0.5 * (w1 - sx * y2)
        dn = math.sqrt(dd)
        ux, uy = eta * dx / dn, eta * dy / dn
        F_base = (
            (y0 - r[0][1] * y2 + ux, y1 + r[0][0] * y2 + uy),
            (y0 - r[1][1] * y2 - ux, y1 + r[1][0] * y2 - uy),
        )
        xp = x_plus.tolist()
        object_frames = self.frame_mode == "object"
        kc = self.contact_stiffness
        refs, F_c_all, rates, phis = [], [], [], []
        for i in range(2):
            fx, fy = F_base[i]
            bx, by, kx, ky, phi0 = self._contact_floats[i]
            phi = th + phi0 if object_frames else math.atan2(-fx, fy)
            c, s_ = math.cos(phi), math.sin(phi)
            fcx, fcy = c * fx + s_ * fy, -s_ * fx + c * fy
            px, py = xp[2 * i], xp[2 * i + 1]
            rx_, ry_ = (fcx - kx * px) / bx, (fcy - ky * py) / by
            ox, oy = (px + fcx / kc, py + fcy / kc) if kc else (px, py)
            rix, riy = r[i]
            Rox, Roy = c * ox - s_ * oy, s_ * ox + c * oy
            phi_dot = thd if object_frames else 0.0
            refs.append(
                (
                    x + rix + Rox,
                    y + riy + Roy,
                    xd - thd * riy + (c * rx_ - s_ * ry_) - phi_dot * Roy,
                    yd + thd * rix + (s_ * rx_ + c * ry_) + phi_dot * Rox,
                    xdd - thdd * riy - thd * thd * rix,
                    ydd + thdd * rix - thd * thd * riy,
                    phi,
                )
            )
            F_c_all.append((fcx, fcy))
            rates += (rx_, ry_)
            phis.append(phi)
        return (
            _finite("references", np.array(refs)),
            np.array(F_c_all),
            np.array(rates),
            np.array(phis),
        )

    def filter_step(self, x_plus, F_c, dt: float):
        """Exact zero-order-hold update of the Eq. (14) filters over dt [s]."""
        F = np.asarray(F_c).reshape(-1)
        x = np.asarray(x_plus)
        if x.dtype == float and F.dtype == float and x.shape == F.shape == self._K.shape:
            # the same exact step as reference_filter_step, its coefficients computed once per dt
            a = self._filter_coeff.get(dt)
            if a is None:
                h = as_scalar("dt", dt, low=0.0, low_open=True)
                a = self._filter_coeff.setdefault(dt, -np.expm1(-self._K * h / self._B))
            return _finite("x_plus", x + a * (F / self._K - x))
        return reference_filter_step(x_plus, F, self._B, self._K, dt)

    def grasp_map_contact(self, theta, phis):
        """W̃ in contact-frame components at orientation θ and frame angles φ, shape (3, 2n)."""
        r = self.r_O @ rot2(theta).T
        return grasp_map(r, contact_rotations=np.array([rot2(p) for p in phis]), planar=True)


def measured_internal_force(F_base, contact_points_base) -> float:
    """Internal load η of two point contacts from their measured forces: the least-squares
    component along the squeeze direction Ñ = (u₁₂, −u₁₂)/‖·‖ scaled so that a pure squeeze of
    η per contact gives η (Szewczyk Eq. 7 with the planner's Ñ): η = (F¹ − F²)·u₁₂ / 2.

    Args:
        F_base: forces of the effectors on the object, base components, shape (2, d) [N].
        contact_points_base: contact positions, shape (2, d) [m].
    """
    F = as_array("F_base", F_base, (2, None))
    p = as_array("contact_points_base", contact_points_base, (2, F.shape[1]))
    d = p[1] - p[0]
    n = float(np.linalg.norm(d))
    if not n > 1e-9:
        raise GeometryError(f"contact_points_base: the two contacts coincide (distance {n:.3g} m)")
    return float((F[0] - F[1]) @ (d / n) / 2.0)
