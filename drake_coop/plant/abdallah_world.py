"""Abdallah's simulation world: the Table I two-arm humanoid holding the bar with two hands."""

from __future__ import annotations

import numpy as np

from drake_coop.math.grasp import ContactKind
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

__all__ = ["ABDALLAH_Q0_DEG", "BAR_URL", "HUMANOID_URL", "add_abdallah_world"]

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
    return handles
