"""The start pose of a world: every grasp frame on its object frame, or preloaded.

* :func:`reach_grasps`: inverse kinematics that puts each arm's grasp frame on its object frame
  at the object's default pose (an unreachable grasp is refused with its residual);
* :func:`preload_grasps`: the same with the bushings carrying the object's weight and a squeeze;
* :func:`grasp_residuals`: how far each grasp frame is from its object frame.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from drake_coop.errors import ConfigError, GeometryError, WorldError
from drake_coop.math._linalg import right_pinv
from drake_coop.math.control import rotation_log
from drake_coop.math.distributed_spatial import hand_grasp_map, squeeze_basis
from drake_coop.math.grasp import ContactKind
from drake_coop.math.pose import rotation_exp

__all__ = [
    "GRASP_REACH_TOL",
    "PRELOAD_IK_TOL",
    "grasp_residuals",
    "preload_grasps",
    "reach_grasps",
]

#: Newton iterations of the preload's inverse kinematics stop below this pose error [m, rad].
PRELOAD_IK_TOL = 1e-12
#: A grasp frame counts as on its object frame within this pose error [m, rad]; the start-pose
#: inverse kinematics stops below it.
GRASP_REACH_TOL = 1e-9
#: Newton steps of the start-pose inverse kinematics before an unreachable grasp is refused.
GRASP_REACH_STEPS = 100


def grasp_residuals(handles, context=None) -> list[tuple[str, float, float]]:
    """Per contact at the default (or given) plant context: (arm, position error [m], rotation
    error [rad]) between its arm frame and its object frame (rotation 0 for point contacts)."""
    from drake_coop.math.control import rotation_log

    plant = handles.plant
    ctx = context if context is not None else plant.CreateDefaultContext()
    out = []
    for c in handles.contacts:
        X_R = c.robot_frame.CalcPoseInWorld(ctx)
        X_O = c.object_frame.CalcPoseInWorld(ctx)
        dp = float(np.linalg.norm(X_O.translation() - X_R.translation()))
        dR = 0.0
        if c.kind is ContactKind.HAND:
            w = rotation_log((X_O.rotation().matrix() @ X_R.rotation().matrix().T).tolist(), False)
            dR = float(np.linalg.norm(w))
        out.append((c.name, dp, dR))
    return out


def _at(handles) -> str:
    source = handles.description.source if handles.description is not None else "world"
    return "world." if source == "world" else f"{source}: "


def reach_grasps(handles) -> np.ndarray:
    """Moves each arm whose frame is off its object frame (at the object's default pose) onto it
    by damped Newton steps on its own joints; returns the arm angles [rad].

    Raises:
        WorldError: an arm cannot reach its grasp (its residual after the steps, named).
    """
    from pydrake.multibody.tree import JacobianWrtVariable

    from drake_coop.math.control import rotation_log
    from drake_coop.plant.adapter import spatial_to_paper

    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    q = plant.GetPositions(ctx)
    world = plant.world_frame()
    idx = handles.arm_position_indices
    moved = False
    for i, c in enumerate(handles.contacts):
        X_T = c.object_frame.CalcPoseInWorld(ctx)
        rows = slice(0, 6) if c.kind is ContactKind.HAND else slice(0, 3)
        cols = np.arange(handles.arms[c.name].start, handles.arms[c.name].stop)
        e = np.zeros(6)
        for _ in range(GRASP_REACH_STEPS):
            plant.SetPositions(ctx, q)
            X_R = c.robot_frame.CalcPoseInWorld(ctx)
            e = np.concatenate(
                (
                    X_T.translation() - X_R.translation(),
                    rotation_log(
                        (X_T.rotation().matrix() @ X_R.rotation().matrix().T).tolist(), False
                    ),
                )
            )[rows]
            if np.abs(e).max() < GRASP_REACH_TOL:
                break
            J = spatial_to_paper(
                plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kQDot, c.robot_frame, np.zeros(3), world, world
                )
            )[rows][:, idx[cols]]
            lam = 1e-6 + 1e-2 * float(e @ e)  # damped least squares far from the solution
            dq = J.T @ np.linalg.solve(J @ J.T + lam * np.eye(J.shape[0]), e)
            step = np.abs(dq).max()
            if step > 0.2:
                dq *= 0.2 / step
            q[idx[cols]] += dq
            moved = True
        else:
            raise WorldError(
                f"{_at(handles)}contacts[{i}]: arm {c.name!r} cannot reach its grasp "
                f"frame {c.object_frame.name()!r} from the start pose (residual "
                f"{np.linalg.norm(e[:3]):.3g} m, {np.linalg.norm(e[3:]):.3g} rad after "
                f"{GRASP_REACH_STEPS} Newton steps); move the object or the arm's default joint "
                "positions"
            )
    q_arms = q[idx]
    if moved:
        for j, qj in zip(handles.arm_joints, q_arms):
            j.set_default_positions([float(qj)])
    return q_arms


def preload_grasps(handles, f12: float) -> np.ndarray:
    """Moves the default arm angles so that the bushing hand grasps hold the object, at its
    default pose, in static equilibrium with the interaction force f₁₂ (Abdallah Eq. 15).

    The hands' wrenches on the bar are the minimum-norm split of its weight,
    W♯(−m g; 0) (Szewczyk Eq. 7 with :func:`~drake_coop.math.distributed_spatial.hand_grasp_map`),
    plus the squeeze f₁₂/2 per hand along the hand–hand axis. An isotropic linear bushing
    pulls the bar's grasp frame toward the hand's: each hand frame goes to the bar's grasp
    frame displaced by f/k_t and rotated by exp(S(t/k_r)) (small-angle bushing), and each
    arm's angles solve that pose by Newton steps on its 6 × 7 Jacobian (minimum-norm
    corrections from the unloaded angles, on that arm's joints only). Any number of hands
    shares the weight; a squeeze f₁₂ > 0 needs two.

    Returns:
        the new default arm angles, the arms' joint order [rad].

    Raises:
        ConfigError: f12 < 0, the grasps are not bushing hand grasps, or a squeeze with other
            than two hands.
        GeometryError: the inverse kinematics did not converge.
    """
    from pydrake.multibody.tree import JacobianWrtVariable

    from drake_coop.plant.adapter import spatial_to_paper

    if not f12 >= 0.0:
        raise ConfigError(f"initial.contact_preload: expected >= 0 [N], got {f12!r}")
    grasp = handles.grasp
    if grasp.model != "bushing":
        raise ConfigError(
            f"initial.contact_preload: a preload needs bushing grasps, got {grasp.model!r}"
        )
    if any(c.kind is not ContactKind.HAND for c in handles.contacts):
        raise ConfigError("initial.contact_preload: a preload needs hand grasps (6-D contacts)")
    if f12 > 0.0 and len(handles.contacts) != 2:
        raise ConfigError(
            f"initial.contact_preload: a squeeze f12 > 0 is defined for two hands, the world has "
            f"{len(handles.contacts)}"
        )
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    body: Any = handles.object_body
    X_WO = plant.EvalBodyPoseInWorld(ctx, body)
    com = body.CalcSpatialInertiaInBodyFrame(ctx).get_com()
    if np.linalg.norm(com) > 1e-12:
        raise ConfigError(
            f"initial.contact_preload: the preload splits the weight about the object frame's "
            f"origin; expected the mass centre there, got {com.tolist()} m in the body frame"
        )
    m = plant.CalcTotalMass(ctx, [handles.object_instance])
    g = plant.gravity_field().gravity_vector()
    targets = [c.object_frame.CalcPoseInWorld(ctx) for c in handles.contacts]
    r = np.array([X.translation() for X in targets]) - X_WO.translation()
    F = right_pinv(hand_grasp_map(r), name="W") @ np.concatenate((-m * g, np.zeros(3)))
    if f12 > 0.0:
        F = F + squeeze_basis(r) * (0.5 * f12)
    F = F.reshape(-1, 6)
    q = plant.GetPositions(ctx)
    world = plant.world_frame()
    for c, X, Fi in zip(handles.contacts, targets, F):
        p_des = X.translation() + Fi[:3] / grasp.translational_stiffness
        R_des = rotation_exp(Fi[3:] / grasp.rotational_stiffness) @ X.rotation().matrix()
        idx = handles.arm_position_indices
        for _ in range(20):
            plant.SetPositions(ctx, q)
            Xr = c.robot_frame.CalcPoseInWorld(ctx)
            e = np.concatenate(
                (
                    p_des - Xr.translation(),
                    rotation_log((R_des @ Xr.rotation().matrix().T).tolist(), False),
                )
            )
            if np.abs(e).max() < PRELOAD_IK_TOL:
                break
            J = spatial_to_paper(
                plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kQDot, c.robot_frame, np.zeros(3), world, world
                )
            )[:, idx]
            own = np.zeros(idx.size, bool)
            own[handles.arms[c.name]] = True
            cols = np.nonzero(own & (np.abs(J).max(axis=0) > 0.0))[0]  # this arm's joints
            dq = np.linalg.lstsq(J[:, cols], e, rcond=None)[0]
            q[idx[cols]] += dq
        else:
            raise GeometryError(
                f"initial.contact_preload: arm {c.name!r}: its preload pose was not reached "
                f"(pose error {np.abs(e).max():.3g} after 20 Newton steps)"
            )
    q_arms = q[handles.arm_position_indices]
    for j, qj in zip(handles.arm_joints, q_arms):
        j.set_default_positions([float(qj)])
    return q_arms
