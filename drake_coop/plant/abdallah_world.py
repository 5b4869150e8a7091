"""Abdallah's simulation world: the Table I two-arm humanoid holding the bar with two hands."""

from __future__ import annotations

from typing import Any

import numpy as np

from drake_coop.errors import ConfigError, GeometryError
from drake_coop.math._linalg import right_pinv
from drake_coop.math.control import rotation_log
from drake_coop.math.distributed_spatial import hand_grasp_map, squeeze_basis
from drake_coop.math.grasp import ContactKind
from drake_coop.math.pose import rotation_exp
from drake_coop.plant.grasp_models import GraspConfig, attach_contact, new_plant
from drake_coop.plant.world import (
    OBJECT_JOINTS,
    WorldHandles,
    add_actuators,
    add_object_joint,
    add_object_model,
    arm_indices,
    check_choice,
    joint_of_body,
    make_parser,
    set_default_configuration,
)

__all__ = ["ABDALLAH_Q0_DEG", "BAR_URL", "HUMANOID_URL", "add_abdallah_world", "preload_grasps"]

#: Newton iterations of the preload's inverse kinematics stop below this pose error [m, rad].
PRELOAD_IK_TOL = 1e-12

#: Drake ``package://`` URLs of the shipped models.
HUMANOID_URL = "package://drake_coop/dual_arm_humanoid/dual_arm_humanoid.urdf"
BAR_URL = "package://drake_coop/bar_object/bar_object.sdf"

#: Abdallah Sec. VII-B start: upper arms hanging, lower arms forward (q4 = q11 = 90 deg).
ABDALLAH_Q0_DEG = (0, 0, 0, 90, 0, 0, 0, 0, 0, 0, 90, 0, 0, 0)


def add_abdallah_world(
    builder,
    *,
    grasp: GraspConfig | None = None,
    object_joint: str = "quaternion",
    q0=None,
    object_offset=(0.0, 0.0, 0.0),
    effort_limits: bool = True,
    object_mass: float | None = None,
    object_inertia=None,
    grasp_preload: float = 0.0,
) -> WorldHandles:
    """Abdallah's simulation world: the Table I two-arm humanoid holding the bar with two hands.

    The torso is welded to the world (origin at the centre between the shoulders, x right,
    y forward, z up; gravity −z). The bar's pose is set from the right hand's kinematics at
    ``q0`` (so the grasps start unstretched), plus ``object_offset``.

    Args:
        builder: a DiagramBuilder.
        grasp: grasp model (default: bushings, :class:`GraspConfig`).
        object_joint: "quaternion" (free body) or "rpy" (RpyFloatingJoint, for linearization).
        q0: initial arm angles q1..q14 [rad], shape (14,); default Sec. VII-B (q4 = q11 = 90°).
        object_offset: world offset of the object's initial position [m] (e.g. a pre-sag).
        effort_limits: keep the model's actuator effort limits (False: unlimited, for linear
            analysis).
        object_mass, object_inertia: the bar's mass [kg] and principal inertia (Ixx, Iyy, Izz)
            [kg·m²] instead of Table I's (see :func:`~drake_coop.plant.world.add_object_model`).
        grasp_preload: 0 (Sec. VII-B: the grasps start unstretched) or the interaction force
            f₁₂ [N] the grasps start with: the bar stays at its default pose and the arms start
            where the bushings carry its weight and this squeeze (:func:`preload_grasps`).

    Returns:
        WorldHandles with contacts [right hand (1), left hand (2)]; the plant is finalized.
    """
    grasp = grasp if grasp is not None else GraspConfig()
    grasp.validate()
    check_choice("object_joint", object_joint, OBJECT_JOINTS)
    plant, scene_graph = new_plant(builder, grasp)
    parser = make_parser(plant)
    (humanoid,) = parser.AddModels(url=HUMANOID_URL)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("torso", humanoid))
    bar = add_object_model(parser, BAR_URL, mass=object_mass, inertia=object_inertia)
    bar_body = plant.GetBodyByName("bar", bar)
    joint = add_object_joint(plant, bar_body, object_joint, "object_floating")
    contacts = []
    for side in ("right", "left"):
        contacts.append(
            attach_contact(
                plant,
                grasp,
                side,
                ContactKind.HAND,
                plant.GetFrameByName(f"{side}_grasp", humanoid),
                plant.GetFrameByName(f"{side}_grasp", bar),
                plant.GetBodyByName(f"{side}_hand", humanoid),
            )
        )
    add_actuators(plant, [plant.GetJointByName(f"q{i}", humanoid) for i in range(1, 15)])
    if not effort_limits:
        plant.RemoveAllJointActuatorEffortLimits()
    plant.Finalize()
    arm_joints = [plant.GetJointByName(f"q{i}", humanoid) for i in range(1, 15)]
    pos, vel = arm_indices(plant, arm_joints)
    handles = WorldHandles(
        model_set="abdallah",
        plant=plant,
        scene_graph=scene_graph,
        robot_instances={"humanoid": humanoid},
        object_instance=bar,
        object_body=bar_body,
        object_joint=joint if joint is not None else joint_of_body(plant, bar_body),
        contacts=contacts,
        arm_joints=arm_joints,
        arm_position_indices=pos,
        arm_velocity_indices=vel,
        grasp=grasp,
        arms={"right": slice(0, 7), "left": slice(7, 14)},
    )
    q0 = np.deg2rad(ABDALLAH_Q0_DEG) if q0 is None else np.asarray(q0, dtype=float)
    set_default_configuration(handles, q0, object_offset=object_offset)
    if grasp_preload:
        preload_grasps(handles, grasp_preload)
    return handles


def preload_grasps(handles: WorldHandles, f12: float) -> np.ndarray:
    """Moves the humanoid's default arm angles so that the bushing grasps hold the bar, at its
    default pose, in static equilibrium with the interaction force f₁₂ (Abdallah Eq. 15).

    The hands' wrenches on the bar are the minimum-norm split of its weight,
    W♯(−m g; 0) (Szewczyk Eq. 7 with :func:`~drake_coop.math.distributed_spatial.hand_grasp_map`),
    plus the squeeze f₁₂/2 per hand along the hand–hand axis. An isotropic linear bushing
    pulls the bar's grasp frame toward the hand's: each hand frame goes to the bar's grasp
    frame displaced by f/k_t and rotated by exp(S(t/k_r)) (small-angle bushing), and each
    arm's angles solve that pose by Newton steps on its 6 × 7 Jacobian (minimum-norm
    corrections from the unloaded angles).

    Returns:
        the new default arm angles q1..q14 [rad].

    Raises:
        ConfigError: f12 < 0 or the grasps are not bushings.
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
    F = (F + squeeze_basis(r) * (0.5 * f12)).reshape(2, 6)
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
            cols = np.nonzero(np.abs(J).max(axis=0) > 0.0)[0]  # this arm's joints
            dq = np.linalg.lstsq(J[:, cols], e, rcond=None)[0]
            q[idx[cols]] += dq
        else:
            raise GeometryError(
                f"initial.contact_preload: the {c.name} hand's preload pose was not reached "
                f"(pose error {np.abs(e).max():.3g} after 20 Newton steps)"
            )
    q_arms = q[handles.arm_position_indices]
    for j, qj in zip(handles.arm_joints, q_arms):
        j.set_default_angle(float(qj))
    return q_arms
