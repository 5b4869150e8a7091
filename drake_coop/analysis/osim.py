"""Jain's operational-space compliance of the live plant: the hands of a closed chain.

For a world from :mod:`drake_coop.plant` at a configuration q:

* the tree is the plant itself — the arms and the object as a free body, M = blockdiag(M_arms,
  M_object) (the grasps are force elements or constraints, not joints);
* the end-effector nodes are the robot's contact frames (hands or fingertips): J_e;
* the closure nodes are the robot's contact frames and the points of the object body that
  coincide with them at q, with the loop constraints Q (V_robot,i − V_object,i) = 0 along the
  grasp's constrained directions (all six for a hand, the three translations for a point
  contact, the two in-plane translations for the planar cell): J_b, G_c = Q J_b (Jain Eqs. 16–18).
  Taking the object point at the contact (rather than the object's grasp frame, which a
  compliant grasp or an arbitrary q moves away from it) keeps the loop closed at every q; the
  report gives the distance between the two (``closure_gap_m``).

It returns the tree OSCM Γ_e (Eq. 5), the closed-chain OSCM by Lemma 6 (Eq. 24, the Schur
complement of the extended tree OSCM Γ_f) and by Lemma 2 (Eq. 10) with their relative
difference, the rank condition of Lemma 4, the squeeze-force basis and whether the OSIM Γ⁻¹
exists. Spatial vectors in the papers' order (linear, angular) via the plant adapter.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from drake_coop.errors import RankDeficiencyError
from drake_coop.math.grasp import ContactKind
from drake_coop.math.operational_space import (
    closed_chain_oscm,
    loop_closure_oscm,
    oscm_rank_condition,
    osim,
    squeeze_forces,
    tree_oscm,
)
from drake_coop.plant.adapter import spatial_to_paper

#: Tolerance of the semidefiniteness checks of Lemma 3, relative to ‖Γ_e‖.
PSD_RTOL = 1e-10


def _rows(world, contact) -> list:
    if contact.kind is ContactKind.HAND:
        return list(range(6))
    return [0, 1] if world.planar else [0, 1, 2]


#: Agreement of the compiled route with the Drake route at construction [relative to max |Γ|].
FAST_CHECK_RTOL = 1e-10


class LivePlantOscm:
    """Precomputes the frames and Q of a world; :meth:`jacobians` / :meth:`compute` per q.

    :meth:`closed_chain` has a compiled route
    (:func:`~drake_coop.math.fast.operational_space.arms_object_closed_chain_oscm`: the arms
    model of :class:`~drake_coop.systems.arm_model.CompiledArmModel` and the object's
    inertia, no Drake call) for a world of arms holding one free object with every contact's rows
    complete (Abdallah's hands). It is checked at construction against the Drake route
    (:meth:`closed_chain_drake`) at the default and at perturbed configurations, to
    ``FAST_CHECK_RTOL``; any other world, or a failed check, keeps the Drake route
    (``self.fast`` is False).

    Args:
        world: WorldHandles (its plant holds the arms and the object as a free body).
        fast: try the compiled route (float plants only).
    """

    def __init__(self, world, *, fast: bool = True):
        self.world = world
        self.plant = world.plant
        self.context = self.plant.CreateDefaultContext()
        self.rows = [_rows(world, c) for c in world.contacts]
        self.n_e = sum(len(r) for r in self.rows)
        k = self.n_e
        # Q [V_robot; V_object] = V_robot − V_object on the constrained rows (Eq. 16, Q^rel = I)
        self.Q = np.hstack([np.eye(k), -np.eye(k)])
        self._W = self.plant.world_frame()
        self._z = np.zeros(3)
        self._fast = self._compiled_route() if fast else None

    @property
    def fast(self) -> bool:
        """Whether :meth:`closed_chain` uses the compiled route."""
        return self._fast is not None

    def _compiled_route(self):
        from pydrake.multibody.tree import QuaternionFloatingJoint

        from drake_coop.math.fast import available

        w = self.world
        full = all(len(r) == c.kind.rows for c, r in zip(w.contacts, self.rows))
        if not (available() and full and w.description is not None):
            return None
        if not isinstance(w.object_joint, QuaternionFloatingJoint):
            return None
        from drake_coop.math.fast import _jit
        from drake_coop.math.fast.operational_space import arms_object_closed_chain_oscm
        from drake_coop.plant import make_arms_model_plant
        from drake_coop.systems.arm_model import CompiledArmModel

        arms = make_arms_model_plant(w)
        scoped = [
            f"{w.plant.GetModelInstanceName(c.robot_frame.model_instance())}::{c.robot_frame.name()}"
            for c in w.contacts
        ]
        if scoped != list(arms.frame_names):
            return None
        model = CompiledArmModel.from_plant(arms.plant, arms.frame_names, arms.kinds)
        if model is None:
            return None
        M_BBo_B = w.object_body.CalcSpatialInertiaInBodyFrame(self.context)
        com = M_BBo_B.get_com()
        inertia = (
            M_BBo_B.get_mass(),
            np.ascontiguousarray(com, dtype=float),
            np.ascontiguousarray(M_BBo_B.Shift(com).CalcRotationalInertia().CopyToFullMatrix3()),
        )
        i_arm = np.asarray(w.arm_position_indices)
        j0 = w.object_joint.position_start()
        args = model._args

        def route(q):
            q = np.asarray(q, dtype=float)
            return arms_object_closed_chain_oscm(
                np.ascontiguousarray(q[i_arm]),
                np.ascontiguousarray(q[j0 : j0 + 7]),
                *args,
                *inertia,
            )

        q0 = self.plant.GetPositions(self.context).copy()
        _jit.warm_up("arms_object_closed_chain_oscm", route, q0)
        rng = np.random.default_rng(0)
        for trial in range(4):
            q = q0.copy()
            if trial:
                q[i_arm] += rng.uniform(-0.3, 0.3, i_arm.size)
                q[j0 + 4 : j0 + 7] += rng.uniform(-0.05, 0.05, 3)
                quat = q[j0 : j0 + 4] + rng.uniform(-0.2, 0.2, 4)
                q[j0 : j0 + 4] = quat / np.linalg.norm(quat)
            status, _, G = route(q)
            ref = self.closed_chain_drake(q)
            if status != 0 or not np.allclose(
                G, ref, rtol=0.0, atol=FAST_CHECK_RTOL * np.abs(ref).max()
            ):
                return None
        return route

    def _jac(self, frame, rows):
        J = spatial_to_paper(
            self.plant.CalcJacobianSpatialVelocity(
                self.context, JacobianWrtVariable.kV, frame, self._z, self._W, self._W
            )
        )
        return J[rows]

    def jacobians(self, q):
        """(M, J_e, J_b) at plant positions q (the plant's full q, free body included)."""
        plant, ctx = self.plant, self.context
        plant.SetPositions(ctx, q)
        M = plant.CalcMassMatrix(ctx)
        J_e = np.vstack(
            [self._jac(c.robot_frame, r) for c, r in zip(self.world.contacts, self.rows)]
        )
        body = self.world.object_body.body_frame()
        X_WO = body.CalcPoseInWorld(ctx)
        J_o = []
        for c, r in zip(self.world.contacts, self.rows):
            p_OC = (
                X_WO.inverse() @ c.robot_frame.CalcPoseInWorld(ctx).translation()
            )  # object point at the contact
            J_o.append(
                spatial_to_paper(
                    plant.CalcJacobianSpatialVelocity(
                        ctx, JacobianWrtVariable.kV, body, p_OC, self._W, self._W
                    )
                )[r]
            )
        return M, J_e, np.vstack([J_e, np.vstack(J_o)])

    def closure_gap(self, q) -> float:
        """Largest distance between a robot contact frame and the object's grasp frame [m]."""
        self.plant.SetPositions(self.context, q)
        return max(
            float(
                np.linalg.norm(
                    c.robot_frame.CalcPoseInWorld(self.context).translation()
                    - c.object_frame.CalcPoseInWorld(self.context).translation()
                )
            )
            for c in self.world.contacts
        )

    def closed_chain(self, q) -> np.ndarray:
        """Γ by Lemma 6 (Eq. 24) from q, shape (n_e, n_e): the compiled route when
        :attr:`fast`, else (or when the compiled route finds no closed chain, so that the
        error names the cause) :meth:`closed_chain_drake`."""
        if self._fast is not None:
            status, _, G = self._fast(q)
            if status == 0:
                return G
        return self.closed_chain_drake(q)

    def closed_chain_drake(self, q) -> np.ndarray:
        """Γ by Lemma 6 (Eq. 24) from q via Drake's M and Jacobians and the numpy Schur route."""
        M, J_e, J_b = self.jacobians(q)
        Gamma_f = tree_oscm(M, np.vstack([J_e, J_b]))
        return loop_closure_oscm(Gamma_f, self.n_e, self.Q)

    def compute(self, q) -> OscmReport:
        M, J_e, J_b = self.jacobians(q)
        G_c = self.Q @ J_b
        Gamma_e = tree_oscm(M, J_e)
        Gamma_f = tree_oscm(M, np.vstack([J_e, J_b]))
        Gamma = loop_closure_oscm(Gamma_f, self.n_e, self.Q)
        Gamma_l2 = closed_chain_oscm(M, J_e, G_c)
        rel = float(np.max(np.abs(Gamma - Gamma_l2)) / np.max(np.abs(Gamma_l2)))
        scale = float(np.max(np.abs(Gamma_e)))
        eig_gap = np.linalg.eigvalsh(0.5 * ((Gamma_e - Gamma) + (Gamma_e - Gamma).T))
        eig_g = np.linalg.eigvalsh(0.5 * (Gamma + Gamma.T))
        cond = oscm_rank_condition(J_e, G_c)
        sq = squeeze_forces(J_e, G_c)
        try:
            osim(Gamma, scale=scale)
            exists, why = True, "Γ is positive definite"
        except RankDeficiencyError as err:
            exists, why = False, str(err)
        return OscmReport(
            Gamma_e=Gamma_e,
            Gamma=Gamma,
            Gamma_lemma2=Gamma_l2,
            lemma6_vs_lemma2_rel_diff=rel,
            lemma3_holds=bool(
                eig_gap.min() >= -PSD_RTOL * scale and eig_g.min() >= -PSD_RTOL * scale
            ),
            min_eig_gamma_e_minus_gamma=float(eig_gap.min()),
            min_eig_gamma=float(eig_g.min()),
            rank=int(cond.rank),
            rank_needed=int(cond.expected),
            squeeze_basis=sq.forces,
            osim_exists=exists,
            osim_reason=why,
            n_e=self.n_e,
            G_c=G_c,
            J_e=J_e,
            M=M,
            closure_gap_m=self.closure_gap(q),
        )


@dc.dataclass
class OscmReport:
    """Results of :meth:`LivePlantOscm.compute` (see the module docstring)."""

    Gamma_e: np.ndarray
    Gamma: np.ndarray
    Gamma_lemma2: np.ndarray
    lemma6_vs_lemma2_rel_diff: float
    lemma3_holds: bool
    min_eig_gamma_e_minus_gamma: float
    min_eig_gamma: float
    rank: int
    rank_needed: int
    squeeze_basis: np.ndarray
    osim_exists: bool
    osim_reason: str
    n_e: int
    G_c: np.ndarray
    J_e: np.ndarray
    M: np.ndarray
    closure_gap_m: float = 0.0

    @property
    def gamma_rank(self) -> int:
        s = np.linalg.svd(self.Gamma, compute_uv=False)
        return int(np.count_nonzero(s > 1e-9 * s[0]))

    def as_dict(self) -> dict:
        return {
            "end_effector_rows": self.n_e,
            "tree_oscm_Gamma_e": self.Gamma_e.tolist(),
            "closed_chain_oscm_Gamma": self.Gamma.tolist(),
            "lemma6_vs_lemma2_max_rel_diff": self.lemma6_vs_lemma2_rel_diff,
            "lemma3_Gamma_e_ge_Gamma_ge_0": self.lemma3_holds,
            "min_eig_Gamma_e_minus_Gamma": self.min_eig_gamma_e_minus_gamma,
            "min_eig_Gamma": self.min_eig_gamma,
            "rank_Gamma": self.gamma_rank,
            "lemma4_rank": {"rank": self.rank, "needed": self.rank_needed},
            "squeeze_dimension": int(self.squeeze_basis.shape[1]),
            "squeeze_basis": self.squeeze_basis.tolist(),
            "osim_exists": self.osim_exists,
            "osim": self.osim_reason,
            "closure_gap_m": self.closure_gap_m,
        }


def osim_for_scenario(scenario) -> OscmReport:
    """The live-plant OSCM at the scenario's initial configuration."""
    from pydrake.systems.framework import DiagramBuilder

    from drake_coop.plant.shorthands import add_world

    world = add_world(DiagramBuilder(), scenario)
    live = LivePlantOscm(world)
    return live.compute(world.plant.GetPositions(live.context))


def pairwise_squeeze_residual(scenario, report: OscmReport) -> float:
    """For a finger grasp: how far the pairwise squeezes of Abdallah Sec. V (contacts i and j
    pushing toward each other along u_ij, for the pairs (1,2), (2,3), (1,3)) are from the span
    of Jain's squeeze forces (Lemma 4's basis, stacked per contact): the largest norm of their
    component outside it (0: the pairwise interaction forces are exactly the squeeze space)."""
    from drake_coop.math.grasp import unit_vector
    from drake_coop.plant.fingers_world import finger_grasp_points

    points, _ = finger_grasp_points(scenario.world.object_name)
    S = np.linalg.qr(report.squeeze_basis)[0]
    worst = 0.0
    for i, j in ((0, 1), (1, 2), (0, 2)):
        u = unit_vector(points[i], points[j])
        v = np.zeros(3 * len(points))
        v[3 * i : 3 * i + 3], v[3 * j : 3 * j + 3] = u, -u
        v /= np.linalg.norm(v)
        worst = max(worst, float(np.linalg.norm(v - S @ (S.T @ v))))
    return worst
