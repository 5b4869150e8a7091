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
    return [0, 1] if world.model_set == "planar_cell" else [0, 1, 2]


class LivePlantOscm:
    """Precomputes the frames and Q of a world; :meth:`jacobians` / :meth:`compute` per q.

    Args:
        world: WorldHandles (its plant holds the arms and the object as a free body).
    """

    def __init__(self, world):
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
        """Γ by Lemma 6 (Eq. 24) from q: the benchmarked path (Drake calls + Schur complement)."""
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

    from drake_coop.plant import add_abdallah_world, add_planar_cell

    w = scenario.world
    if w.model_set == "abdallah":
        q0 = np.deg2rad(scenario.initial.q_deg) if scenario.initial.q_deg else None
        world = add_abdallah_world(DiagramBuilder(), grasp=w.grasp, q0=q0)
    else:
        world = add_planar_cell(
            DiagramBuilder(),
            object=w.object,
            grasp=w.grasp,
            object_pose=scenario.initial.object_pose,
            elbows=tuple(scenario.initial.elbows),
        )
    live = LivePlantOscm(world)
    return live.compute(world.plant.GetPositions(live.context))
