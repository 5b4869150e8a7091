"""Abdallah's whole controller per tick, validated once (Eqs. 3–4, 10, 15, 17–22).

:class:`ObjectImpedanceLaw` is what the Drake systems of :mod:`drake_coop.systems.object_impedance`
call every tick. It computes the same quantities as the public functions of
:mod:`drake_coop.math.grasp`, :mod:`~drake_coop.math.closed_chain`,
:mod:`~drake_coop.math.estimation` and :mod:`~drake_coop.math.control` (the tests check this
equality on random inputs), but validates its configuration once at construction and, per tick,
only the finiteness of what it returns: its inputs come from Drake ports whose sizes are fixed,
and the per-call argument checks of the public functions cost more than the arithmetic on this
problem size (14 joints, 2 hands). Float inputs go to LAPACK; AutoDiffXd inputs (linearization)
go through the scalar-generic kernels of :mod:`drake_coop.math._linalg`.

Vector order: the papers' (linear, angular). Units SI.
"""

from __future__ import annotations

import numpy as np

from drake_coop.errors import (
    ArgumentTypeError,
    ConfigError,
    GeometryError,
    NonFiniteError,
    ShapeError,
    UnknownNameError,
)
from drake_coop.math._linalg import SpdFactor, cross3, solve_spd
from drake_coop.math._validate import as_array, as_pairs, as_scalar, scalar_value
from drake_coop.math.closed_chain import annihilator, explicit_annihilator, task_selection
from drake_coop.math.control import (
    JointImpedanceGains,
    ObjectImpedanceGains,
    rotation_log,
    solve_gram,
)
from drake_coop.math.grasp import COINCIDENT_ATOL, ContactKind
from drake_coop.math.pose import mean_rotation_unchecked, rpy_rows

PROJECTORS = ("orthogonal", "dynamic")
ANNIHILATORS = ("explicit", "numeric")


def _check_finite(name: str, x: np.ndarray) -> np.ndarray:
    if x.dtype != object and not np.isfinite(x).all():
        raise NonFiniteError(f"{name}: the control law produced non-finite values {x.tolist()}")
    return x


class ObjectImpedanceLaw:
    """Abdallah's object impedance controller (estimation, internal force, secondary, primary + ID).

    Args:
        num_joints: n, the arms' joints (papers' order).
        grasp: a :class:`~drake_coop.math.grasp.ContactKind` or its name: "hand" (6-D contacts)
            or "point" (Abdallah's "finger", Sec. III-B).
        num_contacts: number of contacts k.
        task: "pose", "position", "orientation" or a p×6 selection matrix S (Sec. III-C).
        object_gains: M_o, B_o, K_o (:class:`~drake_coop.math.control.ObjectImpedanceGains`).
        joint_gains: M_j, B_j, K_j (:class:`~drake_coop.math.control.JointImpedanceGains`).
        projector: "orthogonal" (Eq. 21 as printed: N = I − Ĵ⁺Ĵ) or "dynamic"
            (Ĵ# = M⁻¹Ĵᵀ(ĴM⁻¹Ĵᵀ)⁻¹, N = I − Ĵ#Ĵ).
        annihilator: "explicit" (Sec. IV closed forms) or "numeric" (:func:`annihilator`).
        pinv_damping: damped-least-squares λ [units of Ĵ]; 0 = the exact law.
        include_contact_torque: keep τ_f in the secondary law (Eq. 22 as printed).
        mass: object mass m [kg]; gravity: g [m/s²], shape (3,).
        grasp_offsets: per contact, (p_HO [m], R_HO): the object frame in the contact frame
            (hand grasps: used for the pose estimate).
        com_offset: r_G in the object frame [m], shape (3,) (Eq. 14).
        pairs: contact pairs of the interaction-force loops (Eq. 15).
        k_p: k_P [m/(s²·N)]; k_i: k_I [m/(s³·N)]; integral_limit: anti-windup clamp [N·s].
        internal_components: "squeeze" — Eq. (15) as printed: only the interaction force along
            u_ij is regulated; "all" (two hands) — the same P law on the whole internal wrench:
            a_rel₁ = −a_rel₂ = k_P (f*₁₂ u₁₂ − (f₁ − f₂)) and α_rel₁ = −α_rel₂ = −k_R (t₁ − t₂).
            Along u₁₂ this is Eq. (15); it adds feedback on the five other internal directions
            (lateral shear, relative rotation), which Eq. (15) leaves without any: the inverse
            dynamics cancels the measured grasp forces, so those relative hand motions are
            double integrators (linear analysis: pairs of near-zero eigenvalues).
        k_r: k_R [rad/(s²·N·m)] of the relative-rotation part ("all").
        k_v, k_w: relative-velocity damping of the lateral shear and of the relative rotation
            [1/s] ("all"; an extension, 0 = off): a_rel₁ −= k_V Δv_⊥, α_rel₁ −= k_Ω (ω₁ − ω₂),
            opposite on hand 2, from the hand twists Jq̇
            (:func:`~drake_coop.math.control.internal_wrench_command` gives the formulas).
    """

    def __init__(
        self,
        *,
        num_joints: int,
        grasp: ContactKind | str = ContactKind.HAND,
        num_contacts: int = 2,
        task="position",
        object_gains: ObjectImpedanceGains,
        joint_gains: JointImpedanceGains,
        projector: str = "dynamic",
        annihilator: str = "explicit",
        pinv_damping: float = 0.0,
        include_contact_torque: bool = True,
        mass: float,
        gravity,
        grasp_offsets,
        com_offset=(0.0, 0.0, 0.0),
        pairs=((0, 1),),
        k_p: float = 0.2,
        k_i: float = 0.0,
        integral_limit: float = 100.0,
        internal_components: str = "squeeze",
        k_r: float = 0.0,
        k_v: float = 0.0,
        k_w: float = 0.0,
    ):
        grasp = ContactKind.parse(grasp)
        hand, point = grasp is ContactKind.HAND, grasp is ContactKind.POINT
        if projector not in PROJECTORS:
            raise UnknownNameError(
                f"projector: expected one of {list(PROJECTORS)}, got {projector!r}"
            )
        if annihilator not in ANNIHILATORS:
            raise UnknownNameError(
                f"annihilator: expected one of {list(ANNIHILATORS)}, got {annihilator!r}"
            )
        if not isinstance(object_gains, ObjectImpedanceGains):
            raise ArgumentTypeError(
                f"object_gains: expected ObjectImpedanceGains, got {type(object_gains).__name__}"
            )
        if not isinstance(joint_gains, JointImpedanceGains):
            raise ArgumentTypeError(
                f"joint_gains: expected JointImpedanceGains, got {type(joint_gains).__name__}"
            )
        if joint_gains.num_joints != int(num_joints):
            raise ShapeError(
                f"joint_gains: expected {num_joints} joints, got {joint_gains.num_joints}"
            )
        self.n, self.k, self.grasp = int(num_joints), int(num_contacts), grasp
        self.rows = grasp.rows
        self.selection = task_selection(task)
        self.task = task
        self.object_gains, self.joint_gains = object_gains, joint_gains
        self.dynamic = projector == "dynamic"
        self.explicit = annihilator == "explicit"
        self.damping = as_scalar("pinv_damping", pinv_damping, low=0.0)
        self.include_contact_torque = bool(include_contact_torque)
        self.mass = as_scalar("mass", mass, low=0.0)
        self.gravity = as_array("gravity", gravity, (3,)).astype(float)
        self.com_offset = as_array("com_offset", com_offset, (3,)).astype(float)
        if not isinstance(grasp_offsets, (list, tuple)):
            raise ArgumentTypeError(
                "grasp_offsets: expected a list of (p_HO, R_HO) pairs, got "
                f"{type(grasp_offsets).__name__}"
            )
        if len(grasp_offsets) != self.k:
            raise ShapeError(
                f"grasp_offsets: expected {self.k} (p_HO, R_HO) pairs, got {len(grasp_offsets)}"
            )
        self.grasp_offsets = [
            (as_array("p_HO", p, (3,)).astype(float), as_array("R_HO", R, (3, 3)).astype(float))
            for p, R in grasp_offsets
        ]
        self.pairs = as_pairs(pairs, self.k)
        self.k_p = as_scalar("k_p", k_p, low=0.0)
        self.k_i = as_scalar("k_i", k_i, low=0.0)
        self.integral_limit = as_scalar("integral_limit", integral_limit, low=0.0)
        if internal_components not in ("squeeze", "all"):
            raise UnknownNameError(
                f"internal_components: expected 'squeeze' or 'all', got {internal_components!r}"
            )
        if internal_components == "all" and not (hand and self.k == 2):
            raise ConfigError(
                "internal_components: 'all' is defined for a two-hand grasp; use 'squeeze'"
            )
        self.internal_components = internal_components
        self.k_r = as_scalar("k_r", k_r, low=0.0)
        self.k_v = as_scalar("k_v", k_v, low=0.0)
        self.k_w = as_scalar("k_w", k_w, low=0.0)
        if (self.k_v > 0.0 or self.k_w > 0.0) and internal_components != "all":
            raise ConfigError(
                "k_v, k_w: relative-velocity damping acts on the internal wrench of a two-hand "
                f"grasp (internal_components 'all'), got {internal_components!r}"
            )
        self._SpS = self.selection.range_projector  # S⁺S, (6, 6)
        self._G_template = np.zeros((self.rows * self.k, 6))
        for i in range(self.k):
            self._G_template[self.rows * i : self.rows * i + 3, :3] = np.eye(3)
            if self.rows == 6:
                self._G_template[self.rows * i + 3 : self.rows * i + 6, 3:] = np.eye(3)
        self._E_const = None  # E that does not depend on the contact points (Sec. IV)
        self._E_template = None
        name = self.selection.name if self.explicit else None
        if self.explicit:
            if self.selection.name is None:
                raise ConfigError(
                    "annihilator: 'explicit' needs a named task; use 'numeric' for a selection "
                    "matrix"
                )
            r0 = (
                np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])[: self.k]
                if self.k <= 3
                else None
            )
            if name == "pose" or (
                name == "orientation" and ((hand and self.k == 2) or (point and self.k == 3))
            ):
                self._E_const = explicit_annihilator(
                    r0
                    if r0 is not None
                    else np.eye(3)[:1].repeat(self.k, 0)
                    if name != "pose"
                    else np.zeros((self.k, 3)),
                    grasp,
                    name,
                )
            elif name == "position" and hand and self.k == 2:
                # Sec. IV-B: E = [[I, r1×, 0, 0], [0, 0, I, r2×], [0, I, 0, −I]]; r× blocks filled
                # per tick.
                self._E_template = explicit_annihilator(
                    np.zeros((2, 3)), ContactKind.HAND, "position"
                )
            elif not (name == "position" and point and self.k == 3):
                explicit_annihilator(np.zeros((self.k, 3)), grasp, name)  # raises the ConfigError
        self._B_o, self._K_o, self._Mo_inv = (
            object_gains.damping,
            object_gains.stiffness,
            object_gains.inertia_inv,
        )
        self._B_j, self._K_j = joint_gains.damping, joint_gains.stiffness

    def set_grasp_offset_positions(self, p_HO) -> None:
        """Replaces the grasp offsets' positions p_HO (k × 3) [m], orientations unchanged: a
        finger grasp whose contacts roll on the object tracks where they are in the object
        frame."""
        p = as_array("p_HO", p_HO, (self.k, 3)).astype(float)
        self.grasp_offsets = [(pi.copy(), R) for pi, (_, R) in zip(p, self.grasp_offsets)]

    def tick(self, s, f, x_des, F_des, q_ref, f_ref, xi):
        """The whole tick: (τ, ξ̇, f_ij, estimate) with estimate = (p_O, R_O row-major, ẏ, F)
        (24,), for an arm state ``s`` with M, c, J, Jdot_qdot, q, v, p, R (see the per-tick
        methods below); what the compiled tick computes in one call."""
        p_O, R_O, ydot, F = self.estimate(s.p, s.R, s.J, s.v, f)
        twists = s.J @ s.v if (self.k_v > 0.0 or self.k_w > 0.0) else None
        a_rel, fij, rates = self.interaction(s.p, f, f_ref, xi, twists)
        qdd_ns = self.null_space_acceleration(s.M, s.J, s.v, s.q, q_ref, f)
        tau = self.torque(
            s.M, s.c, s.J, s.Jdot_qdot, s.v, f, s.p, p_O, R_O, ydot, F, x_des, F_des, qdd_ns, a_rel
        )
        return tau, rates, fij, np.concatenate([p_O, R_O.reshape(9), ydot, F])

    # ------------------------------------------------------------------------------- helpers

    def grasp_matrix(self, r) -> np.ndarray:
        """G of Abdallah Eq. (4) for contact vectors r (k, 3) (rows [I −r×; 0 I] or [I −r×])."""
        generic = isinstance(r, np.ndarray) and r.dtype == object
        G = self._G_template.astype(object) if generic else self._G_template.copy()
        rows = self.rows
        for i, (x, y, w) in enumerate(r.tolist() if isinstance(r, np.ndarray) else r):
            b = rows * i
            # −r× = [[0, w, −y], [−w, 0, x], [y, −x, 0]]
            G[b, 4], G[b, 5] = w, -y
            G[b + 1, 3], G[b + 1, 5] = -w, x
            G[b + 2, 3], G[b + 2, 4] = y, -x
        return G

    def annihilator(self, r, G) -> np.ndarray:
        """E of G·S⊥ for the current contact vectors (Sec. IV closed form or numeric)."""
        if self._E_const is not None:
            return self._E_const
        if self._E_template is not None:
            generic = isinstance(r, np.ndarray) and r.dtype == object
            E = self._E_template.astype(object) if generic else self._E_template.copy()
            for i, (x, y, w) in enumerate(r.tolist()):
                b = 6 * i + 3  # first column of the ω_i block
                row = 3 * i
                # r× = [[0, −w, y], [w, 0, −x], [−y, x, 0]]
                E[row, b + 1], E[row, b + 2] = -w, y
                E[row + 1, b], E[row + 1, b + 2] = w, -x
                E[row + 2, b], E[row + 2, b + 1] = -y, x
            return E
        if self.explicit:
            return explicit_annihilator(r, self.grasp, self.task)
        return annihilator(G, self.selection.S)

    # -------------------------------------------------------------------------- per tick

    def estimate(self, p, R, J, v, f):
        """Object pose from the hands' kinematics, ẏ = G⁺Jq̇ (Eq. 19) and F = −Gᵀf − mĝ (Eq. 18).

        Args:
            p: contact frame origins p_i [m], shape (k, 3). R: their orientations, (k, 3, 3).
            J: stacked contact Jacobian (papers' rows), (rows·k, n). v: q̇ [rad/s], (n,).
            f: stacked contact forces on the object [N, N·m], (rows·k,).
        Returns:
            (p_O (3,), R_O (3, 3), ẏ (6,), F (6,)).
        """
        p_est = [p[i] + R[i] @ po for i, (po, _) in enumerate(self.grasp_offsets)]
        p_O = sum(p_est[1:], p_est[0]) / self.k
        R_O = mean_rotation_unchecked([R[i] @ Ro for i, (_, Ro) in enumerate(self.grasp_offsets)])
        r = p - p_O
        G = self.grasp_matrix(r)
        fk = f.reshape(self.k, self.rows).tolist()
        m, g = self.mass, self.gravity
        F = [-m * g[0], -m * g[1], -m * g[2], 0.0, 0.0, 0.0]
        for ri, fi in zip(r.tolist(), fk):
            tq = cross3(ri, fi)
            if self.rows == 6:
                tq = [tq[0] + fi[3], tq[1] + fi[4], tq[2] + fi[5]]
            F = [F[0] - fi[0], F[1] - fi[1], F[2] - fi[2], F[3] - tq[0], F[4] - tq[1], F[5] - tq[2]]
        generic = isinstance(r, np.ndarray) and r.dtype == object or f.dtype == object
        F = np.array(F, dtype=object if generic else float)
        if self.com_offset.any():
            F[3:] = F[3:] - m * np.array(cross3((R_O @ self.com_offset).tolist(), g.tolist()))
        ydot = solve_spd(G.T @ G, G.T @ (J @ v), name="G^T G")
        return p_O, R_O, _check_finite("ydot", ydot), _check_finite("F", F)

    def interaction(self, p, f, f_ref, xi, twists=None):
        """Interaction forces f_ij = (f_i − f_j)·u_ij and the PI command of Eq. (15).

        Args:
            p: contact positions [m], (k, 3). f: stacked contact forces, (rows·k,).
            f_ref: f*_ij per pair [N]. xi: integral state per pair [N·s].
            twists: the stacked contact twists Jq̇ (rows·k,), needed when k_v or k_w > 0.
        Returns:
            (relative accelerations (k, rows): (a_rel_i [m/s²], α_rel_i [rad/s²]) per hand or
            a_rel_i
            per finger, f_ij (pairs,) [N], ξ̇ (pairs,) [N]).
        """
        fk = f.reshape(self.k, self.rows)
        twists = None if twists is None else np.asarray(twists)
        generic = object in (fk.dtype, p.dtype, getattr(twists, "dtype", None))
        a_rel = np.zeros((self.k, self.rows), dtype=object if generic else float)
        fij, rates = [], []
        L = self.integral_limit
        for (i, j), ref, x in zip(self.pairs, f_ref, xi):
            d = p[j] - p[i]
            dd = d @ d
            if not scalar_value(dd) > COINCIDENT_ATOL**2:
                raise GeometryError(
                    f"p: contacts {i} and {j} coincide (distance <= {COINCIDENT_ATOL} m)"
                )
            u = d / np.sqrt(dd)
            fv = (fk[i, :3] - fk[j, :3]) @ u
            e = ref - fv
            xv, ev = scalar_value(x), scalar_value(e)
            x_eff = L if xv > L else (-L if xv < -L else x)
            hold = (xv >= L and ev > 0.0) or (xv <= -L and ev < 0.0)
            a = self.k_p * e + self.k_i * x_eff
            a_rel[i, :3] += a * u
            a_rel[j, :3] -= a * u
            fij.append(fv)
            rates.append(0.0 * e if hold else e)
        if self.internal_components == "all":
            # the other internal directions: lateral shear and relative torque, P law (to zero)
            d = p[1] - p[0]
            u = d / np.sqrt(d @ d)
            df = fk[0, :3] - fk[1, :3]
            shear = df - (df @ u) * u
            a_rel[0, :3] -= self.k_p * shear
            a_rel[1, :3] += self.k_p * shear
            dt_ = fk[0, 3:] - fk[1, 3:]
            a_rel[0, 3:] -= self.k_r * dt_
            a_rel[1, 3:] += self.k_r * dt_
            if self.k_v > 0.0 or self.k_w > 0.0:
                if twists is None:
                    raise ShapeError("twists: Jq̇ is needed when k_v or k_w > 0")
                V = twists.reshape(2, 6)
                dw = V[0, 3:] - V[1, 3:]
                wm = (0.5 * (V[0, 3:] + V[1, 3:])).tolist()
                dv = V[0, :3] - V[1, :3] - np.array(cross3(wm, (-d).tolist()))
                lat = dv - (dv @ u) * u
                a_rel[0, :3] -= self.k_v * lat
                a_rel[1, :3] += self.k_v * lat
                a_rel[0, 3:] -= self.k_w * dw
                a_rel[1, 3:] += self.k_w * dw
        dt = object if generic else float
        return (
            _check_finite("a_rel", a_rel),
            _check_finite("f_ij", np.array(fij, dtype=dt)),
            _check_finite("integral_rate", np.array(rates, dtype=dt)),
        )

    def null_space_acceleration(self, M, J, v, q, q_ref, f, M_factor: SpdFactor | None = None):
        """Secondary task q̈*_ns = M_j⁻¹(τ_f − B_j q̇ − K_j Δq), τ_f = −Jᵀf (Eqs. 17, 22)."""
        rhs = -(self._B_j @ v) - self._K_j @ (q - q_ref)
        if self.include_contact_torque:
            rhs = rhs - J.T @ f
        if self.joint_gains.uses_mass_matrix:
            factor = M_factor if M_factor is not None else SpdFactor(M, name="M")
            return _check_finite("qdd_ns", factor.solve(rhs))
        return _check_finite("qdd_ns", self.joint_gains.inertia_inv @ rhs)

    def torque(
        self,
        M,
        c,
        J,
        Jdot_v,
        v,
        f,
        p,
        p_O,
        R_O,
        ydot,
        F,
        x_des,
        F_des,
        qdd_ns,
        a_rel,
        M_factor: SpdFactor | None = None,
    ):
        """Primary task and closed-chain inverse dynamics, Eqs. (3), (10), (20)–(22).

        Args:
            M, c: arms' inertia (n, n) and bias (n,) (M q̈ + c = τ + τ_ext).
            J, Jdot_v: stacked contact Jacobian (rows·k, n) and J̇q̇ (rows·k,).
            v: q̇ (n,). f: stacked contact forces (rows·k,).
            p: contact positions (k, 3). p_O, R_O, ydot, F: the estimates.
            x_des: (p* [m], roll-pitch-yaw* [rad]) (6,). F_des: F* (6,).
            qdd_ns: secondary acceleration (n,). a_rel: relative accelerations (k, rows) as
                returned by :meth:`interaction` (a_rel_i and, for hands, α_rel_i).
        Returns:
            τ (n,) [N·m].
        """
        r = p - p_O
        G = self.grasp_matrix(r)
        generic = any(isinstance(a, np.ndarray) and a.dtype == object for a in (r, ydot, a_rel))
        w = ydot[3:].tolist()
        h = []
        for ri, ai in zip(r.tolist(), a_rel.tolist()):
            wr = cross3(w, cross3(w, ri))  # ω×(ω×r_i) + a_rel_i (v_rel = 0); angular rows α_rel_i
            h.extend([wr[0] + ai[0], wr[1] + ai[1], wr[2] + ai[2]])
            if self.rows == 6:
                h.extend(ai[3:6])
        h = np.array(h, dtype=object if generic else float)
        E = self.annihilator(r, G)
        J_hat = E @ J
        b_dy = E @ (G @ (self._SpS @ self._ydd(p_O, R_O, ydot, F, x_des, F_des)) + h - Jdot_v)
        factor = None
        if self.dynamic:
            factor = M_factor if M_factor is not None else SpdFactor(M, name="M")
            X = factor.solve(J_hat.T)  # M⁻¹Ĵᵀ
        else:
            X = J_hat.T
        gram = J_hat @ X
        if self.damping:
            gram = gram + (self.damping**2) * np.eye(gram.shape[0])
        y = solve_gram(
            gram, (b_dy - J_hat @ qdd_ns).reshape(-1, 1), J_hat, check_rank=not self.damping
        )
        qdd = qdd_ns + X @ y.reshape(-1)
        tau = M @ qdd + c + J.T @ f
        return _check_finite("tau", tau)

    def _ydd(self, p_O, R_O, ydot, F, x_des, F_des):
        """ÿ* = M_o⁻¹(F − F* − B_o ẏ − K_o Δy) with Δy = (p − p*, log(R R*ᵀ)) (Eqs. 1, 22)."""
        generic = any(isinstance(a, np.ndarray) and a.dtype == object for a in (R_O, x_des))
        R_des = np.array(rpy_rows(x_des[3:].tolist(), generic), dtype=object if generic else float)
        dy = np.concatenate([p_O - x_des[:3], rotation_log((R_O @ R_des.T).tolist(), generic)])
        return self._Mo_inv @ (F - F_des - self._B_o @ ydot - self._K_o @ dy)
