"""The finger-grasp world: a palm with three 3-DOF fingers holding a sphere or a box by
frictional point contact (Abdallah Sec. IV cases C and D, Sec. VII with fingers).

Unlike the hand worlds, nothing attaches the object to the fingers: it is held by Drake's
compliant point contact with Coulomb friction on a discrete SAP plant (measured: the
continuous plant's regularized Stribeck friction needs steps of a few µs at these fingertip
masses, README of models/three_finger_hand). The fingertips start pressed into the object by
the preload that gives the requested squeeze, at the configuration found by inverse
kinematics.

Each contact's robot frame ``contact{i}`` is the fingertip point touching the object at grasp
time, fixed on the distal link; the contact sensor reports where the contact actually is as it
rolls (:mod:`drake_coop.systems.contact_sensor`).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import ProximityProperties, Role, RoleAssign
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import FixedOffsetFrame, JacobianWrtVariable

from drake_coop.errors import GeometryError, check_finite
from drake_coop.math.finger_contact import pairwise_contact_forces
from drake_coop.math.grasp import ContactKind
from drake_coop.plant.grasp_models import Contact, FingerContactConfig, GraspConfig
from drake_coop.plant.world import (
    WorldHandles,
    add_directives_file,
    add_object_model,
    arm_indices,
    check_choice,
    joint_of_body,
    make_parser,
)

__all__ = [
    "FINGER_OBJECTS",
    "FINGERS_HAND_URL",
    "FingerContactConfig",
    "add_fingers_world",
    "finger_grasp_points",
    "squeeze_pattern",
    "make_hand_plant",
    "solve_finger_ik",
]

FINGERS_HAND_URL = "package://drake_coop/three_finger_hand/three_finger_hand.sdf"
#: The hand with its palm welded PALM_HEIGHT above the object, as Drake model directives.
FINGERS_SCENE_URL = "package://drake_coop/worlds/three_finger_hand.dmd.yaml"
FINGER_OBJECTS = {
    "sphere": "package://drake_coop/three_finger_hand/sphere.sdf",
    "box": "package://drake_coop/three_finger_hand/box.sdf",
}
#: Model constants (models/three_finger_hand/make_sdf.py, README.md).
PALM_HEIGHT = 0.10  # [m] the palm above the object's centre
TIP_RADIUS = 0.01  # [m]
SPHERE_RADIUS = 0.035  # [m]
BOX_SIZE = (0.05, 0.10, 0.05)  # [m]
#: Inverse kinematics: Newton steps and the residual it must reach [m].
IK_ITERATIONS = 60
IK_TOL = 1e-10


def squeeze_pattern(obj: str) -> np.ndarray:
    """The pairwise interaction forces f_ij of a unit squeeze, pairs (1,2), (2,3), (1,3): the
    sphere's three contacts press equally (1, 1, 1); the box's fingers 2 and 3 share a face, so
    their f_23 would be a shear (0: finger 1 presses against the two, (1, 0, 1))."""
    check_choice("object", obj, tuple(FINGER_OBJECTS))
    return np.array([1.0, 1.0, 1.0]) if obj == "sphere" else np.array([1.0, 0.0, 1.0])


def finger_grasp_points(obj: str):
    """The grasp: per finger, the contact point on the object's surface and its outward normal,
    in the object frame (sphere: the equator at 0°, 120°, 240°; box: finger 1 on the +x face,
    fingers 2 and 3 on the −x face at y = ±25 mm).

    Returns:
        (points (3, 3) [m], normals (3, 3)).
    """
    check_choice("object", obj, tuple(FINGER_OBJECTS))
    if obj == "sphere":
        az = np.radians([0.0, 120.0, 240.0])
        n = np.stack([np.cos(az), np.sin(az), np.zeros(3)], axis=1)
        return SPHERE_RADIUS * n, n
    a = BOX_SIZE[0] / 2.0
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0]])
    p = np.array([[a, 0.0, 0.0], [-a, 0.025, 0.0], [-a, -0.025, 0.0]])
    return p, n


def make_hand_plant(*, effort_limits: bool = True):
    """A finalized continuous plant of the hand alone (palm welded as in the world), joints
    q1..q9 in the papers' order: the controllers' model (``make_arms_plant("fingers")``) and
    the IK's.

    Returns:
        (plant, joints).
    """
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    (hand,) = add_directives_file(make_parser(plant), FINGERS_SCENE_URL).values()
    joints = [plant.GetJointByName(f"q{i}", hand) for i in range(1, 10)]
    if not effort_limits:
        plant.RemoveAllJointActuatorEffortLimits()
    plant.Finalize()
    return plant, joints


def solve_finger_ik(arms_plant, targets, q_guess=None) -> np.ndarray:
    """Joint angles q1..q9 that put the fingertip sphere centres ``tip1..3`` at ``targets``
    (world, shape (3, 3) [m]), by Newton steps on the tip Jacobians from a curled guess.

    Raises:
        GeometryError: a target out of reach (residual above IK_TOL).
    """
    plant = arms_plant
    ctx = plant.CreateDefaultContext()
    q = np.array([0.0, 0.45, -1.5] * 3) if q_guess is None else np.array(q_guess, float)
    frames = [plant.GetFrameByName(f"tip{i}") for i in (1, 2, 3)]
    world = plant.world_frame()
    err = np.inf
    for _ in range(IK_ITERATIONS):
        plant.SetPositions(ctx, q)
        e = np.concatenate(
            [t - f.CalcPoseInWorld(ctx).translation() for t, f in zip(targets, frames)]
        )
        err = float(np.abs(e).max())
        if err < IK_TOL:
            return q
        J = np.vstack(
            [
                plant.CalcJacobianTranslationalVelocity(
                    ctx, JacobianWrtVariable.kV, f, np.zeros(3), world, world
                )
                for f in frames
            ]
        )
        q = q + np.linalg.lstsq(J, e, rcond=None)[0]
    raise GeometryError(
        f"finger grasp: the fingertips cannot reach the object (IK residual {err:.3g} m)"
    )


def add_fingers_world(
    builder,
    *,
    object: str = "sphere",
    contact: FingerContactConfig | None = None,
    squeeze: float = 10.0,
    effort_limits: bool = True,
    object_mass: float | None = None,
    object_inertia=None,
) -> WorldHandles:
    """The three-finger hand holding ``object`` by frictional point contact, on a discrete SAP
    plant.

    The palm is welded with its centre ``PALM_HEIGHT`` above the object's (world origin, z up,
    gravity −z). The fingertips start at the grasp points of :func:`finger_grasp_points`,
    pressed in by δ_i = f_n,i / k, f_n,i the normal forces of the contact forces that balance
    zero wrench with the pairwise f_ij = ``squeeze`` × :func:`squeeze_pattern`
    (:func:`~drake_coop.math.finger_contact.pairwise_contact_forces`; the sphere: s/√3 each;
    the box: finger 1 presses against fingers 2 and 3, f_23 = 0).

    Returns:
        WorldHandles (model_set "fingers") with three POINT contacts whose robot frames
        ``contact{i}`` are the grasp-time contact points on the distal links; the plant is
        finalized.
    """
    contact = contact if contact is not None else FingerContactConfig()
    contact.validate()
    check_choice("object", object, tuple(FINGER_OBJECTS))
    check_finite("squeeze", squeeze, unit="N")
    points, normals = finger_grasp_points(object)
    f0 = pairwise_contact_forces(points, np.zeros(6), squeeze * squeeze_pattern(object))
    fn = np.maximum(-np.einsum("ij,ij->i", f0, normals), 0.0)
    tips = points + (TIP_RADIUS - (fn / contact.stiffness)[:, None]) * normals
    arms, _ = make_hand_plant(effort_limits=effort_limits)
    q0 = solve_finger_ik(arms, tips)
    actx = arms.CreateDefaultContext()
    arms.SetPositions(actx, q0)
    offsets = []
    for i in (1, 2, 3):
        X_WD = arms.GetFrameByName(f"finger{i}_distal").CalcPoseInWorld(actx)
        offsets.append(X_WD.inverse() @ points[i - 1])

    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(
            time_step=contact.time_step,
            discrete_contact_approximation="sap",
            contact_model="point",
            # unsampled output ports: the contact results are those of the step taken FROM the
            # current state (no abstract state holding the previous step's), so the plant's
            # state is (q, v) alone and the period map by finite differences is complete
            use_sampled_output_ports=False,
        ),
        builder,
    )
    parser = make_parser(plant)
    (hand,) = add_directives_file(parser, FINGERS_SCENE_URL).values()
    inst = add_object_model(
        parser, FINGER_OBJECTS[object], mass=object_mass, inertia=object_inertia
    )
    body = plant.GetBodyByName(object, inst)
    _set_contact_properties(plant, scene_graph, contact)
    contacts = []
    for i in (1, 2, 3):
        distal = plant.GetFrameByName(f"finger{i}_distal", hand)
        robot = plant.AddFrame(
            FixedOffsetFrame(f"contact{i}", distal, RigidTransform(offsets[i - 1]))
        )
        obj_frame = plant.AddFrame(
            FixedOffsetFrame(f"object_contact{i}", body.body_frame(), RigidTransform(points[i - 1]))
        )
        contacts.append(Contact(f"finger{i}", ContactKind.POINT, robot, obj_frame))
    if not effort_limits:
        plant.RemoveAllJointActuatorEffortLimits()
    plant.Finalize()
    joints = [plant.GetJointByName(f"q{k}", hand) for k in range(1, 10)]
    pos, vel = arm_indices(plant, joints)
    object_joint = joint_of_body(plant, body)  # the quaternion free joint Finalize() added
    plant.SetDefaultPositions(hand, q0)
    plant.SetDefaultFloatingBaseBodyPose(body, RigidTransform())
    handles = WorldHandles(
        model_set="fingers",
        plant=plant,
        scene_graph=scene_graph,
        robot_instances={"hand": hand},
        object_instance=inst,
        object_body=body,
        object_joint=object_joint,
        contacts=contacts,
        arm_joints=joints,
        arm_position_indices=pos,
        arm_velocity_indices=vel,
        grasp=GraspConfig(),
        arms={f"finger{i}": slice(3 * (i - 1), 3 * i) for i in (1, 2, 3)},
        arms_model=hand_arms_model,
    )
    handles.finger_grasp = FingerGrasp(
        object, points, normals, contact, squeeze, -fn[:, None] * normals
    )
    return handles


@dc.dataclass(frozen=True)
class FingerGrasp:
    """The finger world's grasp: the object, grasp-time contact points and outward normals in
    the object frame (shape (3, 3)), the contact configuration, the initial squeeze [N] and the
    preload's contact forces on the object (normal only, shape (3, 3) [N])."""

    object: str
    points: np.ndarray
    normals: np.ndarray
    contact: FingerContactConfig
    squeeze: float
    preload_forces: np.ndarray


def _set_contact_properties(plant, scene_graph, contact: FingerContactConfig) -> None:
    """Gives every proximity geometry (fingertips, object) the scenario's μ, stiffness and
    relaxation time (before the plant is finalized)."""
    inspector = scene_graph.model_inspector()
    values = {
        "point_contact_stiffness": 2.0 * contact.stiffness,
        "relaxation_time": contact.relaxation_time,
        "coulomb_friction": CoulombFriction(contact.friction, contact.friction),
    }
    for gid in inspector.GetAllGeometryIds(Role.kProximity):
        props = ProximityProperties(inspector.GetProximityProperties(gid))
        for key, value in values.items():
            if props.HasProperty("material", key):
                props.UpdateProperty("material", key, value)
            else:
                props.AddProperty("material", key, value)
        scene_graph.AssignRole(plant.get_source_id(), gid, props, RoleAssign.kReplace)


def hand_arms_model(arm=None, effort_limits=True):
    """The three-finger hand's controller model (all nine joints; the fingertip sphere centres
    as point contacts: a finger controller evaluates its Jacobians at the sensed contact points
    on the distal links, :mod:`drake_coop.systems.finger_impedance`)."""
    from drake_coop.math.grasp import ContactKind
    from drake_coop.plant.world import ArmsPlant

    plant, joints = make_hand_plant(effort_limits=effort_limits)
    return ArmsPlant(plant, joints, ["tip1", "tip2", "tip3"], [ContactKind.POINT] * 3)
