"""Szewczyk's cell: two planar 2-link arms holding a box or cylinder by point contacts, and a
wall."""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.tree import PlanarJoint

from drake_coop.errors import ConfigError, check_finite
from drake_coop.math.grasp import ContactKind
from drake_coop.plant.grasp_models import GraspConfig, attach_contact, new_plant
from drake_coop.plant.world import (
    WorldHandles,
    add_actuators,
    add_directives_file,
    add_object_model,
    arm_indices,
    check_choice,
    make_parser,
    set_default_object_pose,
)

__all__ = [
    "OBJECT_CONTACT_RADIUS",
    "PLANAR_ARMS",
    "PLANAR_ARM_URLS",
    "PLANAR_OBJECTS",
    "PLANAR_OBJECT_URLS",
    "PLANAR_WALL_URL",
    "add_planar_cell",
    "planar_initial_arm_angles",
    "planar_two_link_ik",
    "wall_face_x",
]

PLANAR_ARM_URLS = {
    "arm1": "package://drake_coop/planar_cell/arm1.sdf",
    "arm2": "package://drake_coop/planar_cell/arm2.sdf",
}
PLANAR_WALL_URL = "package://drake_coop/planar_cell/wall.sdf"
#: The cell's robots and wall as Drake model directives (the arms and wall files above).
PLANAR_SCENE_URL = "package://drake_coop/worlds/planar_cell_scene.dmd.yaml"
PLANAR_OBJECT_URLS = {
    "box": "package://drake_coop/planar_cell/box.sdf",
    "cylinder": "package://drake_coop/planar_cell/cylinder.sdf",
}
PLANAR_ARMS = ("arm1", "arm2")
PLANAR_OBJECTS = tuple(PLANAR_OBJECT_URLS)


def planar_two_link_ik(p_base, yaw, lengths, p_target, *, elbow: float = 1.0) -> np.ndarray:
    """Joint angles (shoulder, elbow) [rad] placing a planar 2-link fingertip at p_target.

    Args:
        p_base: base position in the world [m], shape (2,).
        yaw: base yaw [rad].
        lengths: (l1, l2) [m].
        p_target: fingertip target [m], shape (2,).
        elbow: +1 or −1, the elbow branch.
    Raises:
        ConfigError: the target is out of reach.
    """
    l1, l2 = lengths
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.asarray(p_target, float) - np.asarray(p_base, float)
    x, y = c * d[0] + s * d[1], -s * d[0] + c * d[1]
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if not -1.0 <= c2 <= 1.0:
        raise ConfigError(
            f"p_target: {tuple(p_target)} is out of reach of an arm at {tuple(p_base)} "
            f"with links {lengths} (|d| = {math.hypot(x, y):.3f} m)"
        )
    q2 = elbow * math.acos(c2)
    q1 = math.atan2(y, x) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return np.array([q1, q2])


def add_planar_cell(
    builder,
    *,
    object: str = "box",
    grasp: GraspConfig | None = None,
    object_pose=(0.0, 0.0, 0.0),
    elbows=(1.0, -1.0),
    initial_squeeze: float = 0.0,
    wall_contact: bool = False,
    wall_stiffness: float = 1.0e6,
    wall_dissipation: float = 1.0,
    effort_limits: bool = True,
    object_mass: float | None = None,
    object_inertia=None,
) -> WorldHandles:
    """Szewczyk's cell: two planar 2-link arms (joints about the vertical) holding an object
    through point contacts, moving in the horizontal plane (gravity along the joint axes).

    The object is on a PlanarJoint (x, y, θ) in the world's x-y plane; contact 1 is arm1's
    fingertip on the object's frame ``contact1`` (at (0, −r)), contact 2 is arm2's on
    ``contact2`` (at (0, +r)). The arms start where their fingertips touch the contacts.

    Args:
        object: "box" (transport task, Sec. 5) or "cylinder" (contact task, Sec. 6).
        grasp: grasp model; point contacts hold translation only.
        object_pose: initial (x [m], y [m], θ [rad]) of the object.
        elbows: elbow branch (+1/−1) per arm for the initial inverse kinematics.
        initial_squeeze: each fingertip starts pressed toward the other contact so that its
            bushing pushes with this force [N] (a grasp already established; 0 = touching).
        wall_contact: give the wall and the object frictionless compliant point contact
            (the contact task). The object's collision shape is a sphere of its radius at its
            centre, which meets the vertical wall at the cylinder's mid-height.
        wall_stiffness: point-contact stiffness [N/m]. wall_dissipation: Hunt–Crossley
            dissipation [s/m].
        effort_limits: keep the models' actuator effort limits (False: unlimited, for linear
            analysis).
        object_mass, object_inertia: the object's mass [kg] and principal inertia (Ixx, Iyy,
            Izz) [kg·m²] instead of the model file's (see
            :func:`~drake_coop.plant.world.add_object_model`).
    """
    grasp = grasp if grasp is not None else GraspConfig()
    grasp.validate()
    check_choice("object", object, PLANAR_OBJECTS)
    plant, scene_graph = new_plant(builder, grasp)
    parser = make_parser(plant)
    scene = add_directives_file(parser, PLANAR_SCENE_URL)
    robots = {arm: scene[arm] for arm in PLANAR_ARMS}
    wall = scene["wall"]
    obj = add_object_model(
        parser, PLANAR_OBJECT_URLS[object], mass=object_mass, inertia=object_inertia
    )
    body = plant.GetBodyByName(object, obj)
    joint = plant.AddJoint(
        PlanarJoint("object_planar", plant.world_frame(), body.body_frame(), damping=[0, 0, 0])
    )
    if wall_contact:
        _add_wall_contact(
            plant, plant.GetBodyByName("wall", wall), body, object, wall_stiffness, wall_dissipation
        )
    contacts = []
    for k, arm in enumerate(PLANAR_ARMS, start=1):
        contacts.append(
            attach_contact(
                plant,
                grasp,
                arm,
                ContactKind.POINT,
                plant.GetFrameByName("fingertip", robots[arm]),
                plant.GetFrameByName(f"contact{k}", obj),
                plant.GetBodyByName("link2", robots[arm]),
            )
        )
    add_actuators(
        plant,
        [plant.GetJointByName(n, robots[a]) for a in PLANAR_ARMS for n in ("shoulder", "elbow")],
    )
    if not effort_limits:
        plant.RemoveAllJointActuatorEffortLimits()
    plant.Finalize()
    arm_joints = [
        plant.GetJointByName(n, robots[a]) for a in PLANAR_ARMS for n in ("shoulder", "elbow")
    ]
    pos, vel = arm_indices(plant, arm_joints)
    handles = WorldHandles(
        model_set="planar_cell",
        plant=plant,
        scene_graph=scene_graph,
        robot_instances=robots,
        object_instance=obj,
        object_body=body,
        object_joint=joint,
        contacts=contacts,
        arm_joints=arm_joints,
        wall_instance=wall,
        arm_position_indices=pos,
        arm_velocity_indices=vel,
        grasp=grasp,
        arms={"arm1": slice(0, 2), "arm2": slice(2, 4)},
        arms_model=planar_arms_model,
    )
    x, y, th = (float(v) for v in object_pose)
    X_WO = RigidTransform(RotationMatrix.MakeZRotation(th), [x, y, 0.0])
    set_default_object_pose(handles, X_WO)
    q = planar_initial_arm_angles(handles, X_WO, elbows=elbows, squeeze=initial_squeeze)
    for j, qj in zip(arm_joints, q):
        j.set_default_angle(float(qj))
    return handles


# : Collision radius of the planar objects for the wall contact [m] (cylinder radius; box half-
# width).
OBJECT_CONTACT_RADIUS = {"cylinder": 0.05, "box": 0.025}


def _add_wall_contact(plant, wall_body, body, object_name, stiffness, dissipation):
    from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, Sphere
    from pydrake.multibody.plant import ContactModel, CoulombFriction

    for name, value in (("wall_stiffness", stiffness), ("wall_dissipation", dissipation)):
        check_finite(name, value)
    plant.set_contact_model(ContactModel.kPoint)
    props = ProximityProperties()
    AddContactMaterial(
        dissipation=dissipation,
        point_stiffness=stiffness,
        friction=CoulombFriction(0.0, 0.0),
        properties=props,
    )
    # The wall link frame is at the centre of its 0.04 x 0.6 x 0.1 m box
    # (models/planar_cell/make_sdf.py).
    plant.RegisterCollisionGeometry(
        wall_body, RigidTransform(), Box(0.04, 0.6, 0.1), "wall_collision", props
    )
    plant.RegisterCollisionGeometry(
        body,
        RigidTransform(),
        Sphere(OBJECT_CONTACT_RADIUS[object_name]),
        f"{object_name}_collision",
        props,
    )


def wall_face_x(handles: WorldHandles) -> float:
    """x of the contact task's wall face in the world [m] (the wall model's frame ``face``)."""
    plant = handles.plant
    return float(
        plant.GetFrameByName("face", handles.wall_instance)
        .CalcPoseInWorld(plant.CreateDefaultContext())
        .translation()[0]
    )


def planar_initial_arm_angles(
    handles: WorldHandles, X_WO: RigidTransform, *, elbows=(1.0, -1.0), squeeze: float = 0.0
) -> np.ndarray:
    """Arm angles [rad] (arm1 shoulder, elbow, arm2 shoulder, elbow) touching the contacts at X_WO.

    With ``squeeze`` > 0 [N] each fingertip is placed squeeze / k_c further toward the other
    contact (k_c: the bushing stiffness), so the grasp starts with that internal force.
    The arm geometry (base pose, link lengths) is read from the plant, not assumed.
    """
    plant = handles.plant
    context = plant.CreateDefaultContext()
    points = [
        (X_WO @ c.object_frame.GetFixedPoseInBodyFrame()).translation()[:2]
        for c in handles.contacts
    ]
    k_c = handles.grasp.translational_stiffness
    q = []
    for k, (c, elbow) in enumerate(zip(handles.contacts, elbows)):
        inst = handles.robot_instances[c.name]
        X_WB = plant.GetFrameByName("base", inst).CalcPoseInWorld(context)
        l1 = float(
            np.linalg.norm(
                plant.GetJointByName("elbow", inst)
                .frame_on_parent()
                .GetFixedPoseInBodyFrame()
                .translation()
            )
        )
        l2 = float(np.linalg.norm(c.robot_frame.GetFixedPoseInBodyFrame().translation()))
        yaw = RollPitchYaw(X_WB.rotation()).yaw_angle()
        p_target = points[k]
        if squeeze and handles.grasp.model == "bushing":
            other = points[1 - k] if len(points) == 2 else np.mean(points, axis=0)
            u = (other - p_target) / np.linalg.norm(other - p_target)
            p_target = p_target + squeeze / k_c * u
        q.extend(planar_two_link_ik(X_WB.translation()[:2], yaw, (l1, l2), p_target, elbow=elbow))
    return np.array(q)


def planar_arms_model(arm=None, effort_limits=True):
    """The planar cell's controller model: one arm's own plant (``arm`` "arm1" or "arm2"; a
    distributed controller), its fingertip a point contact."""
    from pydrake.multibody.plant import MultibodyPlant

    from drake_coop.plant.world import ArmsPlant

    check_choice("arm", str(arm), PLANAR_ARMS)
    plant = MultibodyPlant(0.0)
    parser = make_parser(plant)
    inst = add_directives_file(parser, PLANAR_SCENE_URL, only=[str(arm)])[str(arm)]
    joints = [plant.GetJointByName(n, inst) for n in ("shoulder", "elbow")]
    add_actuators(plant, joints)
    if not effort_limits:
        plant.RemoveAllJointActuatorEffortLimits()
    plant.Finalize()
    return ArmsPlant(plant, joints, ["fingertip"], [ContactKind.POINT])
