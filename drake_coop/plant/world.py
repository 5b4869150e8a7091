"""World handles and the helpers every world builder shares (parser, joints, default pose)."""

from __future__ import annotations

import dataclasses as dc
import pathlib
from collections.abc import Sequence
from typing import Any

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import PlanarJoint, RpyFloatingJoint

from drake_coop.errors import ShapeError, UnknownNameError
from drake_coop.plant.grasp_models import GraspConfig

__all__ = [
    "OBJECT_JOINTS",
    "ArmsPlant",
    "add_directives_file",
    "frame_by_name",
    "WorldHandles",
    "add_arm_state_selector",
    "make_parser",
    "object_pose_from_grasp",
    "set_default_configuration",
]

OBJECT_JOINTS = ("quaternion", "rpy")


@dc.dataclass
class WorldHandles:
    """What the world builders return (every world file's
    :func:`~drake_coop.plant.directives_world.add_directives_world`, :func:`add_planar_cell`,
    :func:`add_fingers_world`).

    Attributes:
        model_set: the world's name (a shorthand such as "abdallah", or a world file's stem);
            informational: nothing decides by it.
        plant, scene_graph: the MultibodyPlant and SceneGraph in the builder.
        robot_instances: model instance per robot name.
        object_instance, object_body, object_joint: the manipulated object and its joint.
        contacts: the grasp contacts, in the papers' order (Abdallah: 1 = right, 2 = left).
        arm_joints: the arm joints in the papers' order (Abdallah: q1..q14).
        arm_position_indices, arm_velocity_indices: their indices in the plant's q and v.
        grasp: the grasp configuration used.
        arms: arm names and, per arm, the slice of ``arm_joints`` it owns.
        wall_instance: the contact task's wall (planar cell only).
        finger_grasp: the finger world's grasp points, normals and contact configuration
            (:class:`~drake_coop.plant.fingers_world.FingerGrasp`; finger world only).
        description: the :class:`~drake_coop.plant.world_description.WorldDescription` a
            directives world was built from (None for the code-built worlds).
        notes: what the world builder decided for the user (actuators added, joints locked),
            for the run log.
        arms_model: callable ``(arm=None, effort_limits=True) -> ArmsPlant``: the controllers'
            arms-only plant of this world
            (:func:`~drake_coop.plant.arms_plant.make_arms_model_plant`).
    """

    model_set: str
    plant: MultibodyPlant
    scene_graph: object
    robot_instances: dict
    object_instance: object
    object_body: object
    object_joint: object
    contacts: list
    arm_joints: list
    arm_position_indices: np.ndarray
    arm_velocity_indices: np.ndarray
    grasp: GraspConfig
    arms: dict
    wall_instance: object = None
    finger_grasp: Any = None
    description: Any = None
    notes: list = dc.field(default_factory=list)
    arms_model: Any = None

    @property
    def planar(self) -> bool:
        """True when the object moves in a plane (a PlanarJoint: Szewczyk's planar cell)."""
        return isinstance(self.object_joint, PlanarJoint)

    @property
    def frictional_contacts(self) -> bool:
        """True when the grasps are frictional point contacts sensed from the plant's contact
        results (the finger world), not grasp elements."""
        return self.finger_grasp is not None

    @property
    def arm_state_indices(self) -> np.ndarray:
        """The arms' (q, q̇) entries in the plant's state (q, v), papers' joint order, size 2n
        (what :func:`add_arm_state_selector` selects)."""
        nq = self.plant.num_positions()
        return np.concatenate(
            [self.arm_position_indices, nq + np.asarray(self.arm_velocity_indices)]
        ).astype(np.int64)

    @property
    def joint_names(self) -> list[str]:
        """The arm joints' names as gains and references name them: the joint's own name, or
        ``<arm>/<joint>`` where two arms have a joint of that name (two copies of a robot)."""
        plain = [j.name() for j in self.arm_joints]
        arm_of = {k: a for a, sl in self.arms.items() for k in range(sl.start, sl.stop)}
        return [f"{arm_of[k]}/{n}" if plain.count(n) > 1 else n for k, n in enumerate(plain)]

    @property
    def num_arm_dofs(self) -> int:
        return len(self.arm_joints)

    @property
    def force_dim(self) -> int:
        """Length of the stacked contact force vector f (Abdallah Eq. 14)."""
        return sum(c.dim for c in self.contacts)


def frame_by_name(plant, name: str):
    """The frame ``name`` of ``plant``: a scoped name ``instance::frame`` (what a directives
    world's controller model uses: two copies of a robot have frames of the same name) or a
    name unique in the plant. Raises Drake's RuntimeError when there is none."""
    if "::" in name:
        scope, local = name.rsplit("::", 1)
        return plant.GetFrameByName(local, plant.GetModelInstanceByName(scope))
    return plant.GetFrameByName(name)


def add_directives_file(parser: Parser, url: str, *, only=None) -> dict:
    """Processes a Drake model-directives file (``package://`` URL) into the parser's plant;
    returns {model instance name: instance}. ``only``: the names of the ``add_model`` entries to
    keep (a controller's model of some of the robots; other directives are kept as they are)."""
    from pydrake.multibody.parsing import (
        LoadModelDirectives,
        ModelDirectives,
        ProcessModelDirectives,
    )

    directives = LoadModelDirectives(parser.package_map().ResolveUrl(url)).directives
    if only is not None:
        directives = [d for d in directives if d.add_model is None or d.add_model.name in set(only)]
    infos = ProcessModelDirectives(ModelDirectives(directives=directives), parser.plant(), parser)
    return {info.model_name: info.model_instance for info in infos}


def make_parser(plant: MultibodyPlant) -> Parser:
    """A Parser on ``plant`` that resolves ``package://drake_coop/...`` (and, when installed,
    ``package://example-robot-data/...``)."""
    from drake_coop.plant.world_description import add_package_paths

    parser = Parser(plant)
    add_package_paths(parser.package_map())
    return parser


def add_object_model(parser: Parser, url: str, *, mass=None, inertia=None):
    """Adds an object model (an SDFormat file with one link) and returns its model instance,
    with its mass [kg] and principal rotational inertia about the centre of mass (Ixx, Iyy, Izz)
    [kg·m²] replaced when given. A mass alone scales the model's inertia with it (the same shape
    and uniform density). The model files stay the papers' nominal values; robustness studies
    set these (``world.object_mass``, ``world.object_inertia``).

    Raises:
        ConfigError: a mass ≤ 0 or an inertia that is not three positive values satisfying
            the triangle inequality (named ``world.object_mass`` / ``world.object_inertia``).
    """
    import re

    from drake_coop.errors import ConfigError

    if mass is None and not inertia:
        (inst,) = parser.AddModels(url=url)
        return inst
    text = pathlib.Path(parser.package_map().ResolveUrl(url)).read_text()

    def value(tag: str) -> float:
        found = re.search(rf"<{tag}>\s*([^<]+)</{tag}>", text)
        if found is None:
            raise ConfigError(f"{url}: no <{tag}> to replace (an object model has one link)")
        return float(found.group(1))

    m0 = value("mass")
    diag0 = [value(k) for k in ("ixx", "iyy", "izz")]
    m = m0 if mass is None else float(mass)
    check_object_inertia(mass=m, inertia=inertia, given_mass=mass)
    diag = list(inertia) if inertia else [d * m / m0 for d in diag0]
    text = re.sub(r"<mass>[^<]+</mass>", f"<mass>{m!r}</mass>", text, count=1)
    for k, v in zip(("ixx", "iyy", "izz"), diag):
        text = re.sub(rf"<{k}>[^<]+</{k}>", f"<{k}>{v!r}</{k}>", text, count=1)
    (inst,) = parser.AddModelsFromString(text, "sdf")
    return inst


def check_object_inertia(*, mass: float, inertia, given_mass=None) -> None:
    """Checks an object's mass [kg] and principal inertia (Ixx, Iyy, Izz) [kg·m²] (None or empty:
    not given).

    Raises:
        ConfigError: a mass ≤ 0 or an inertia that is not three positive values satisfying
            the triangle inequality (named ``world.object_mass`` / ``world.object_inertia``).
    """
    import math

    from drake_coop.errors import ConfigError, check_finite

    if not (math.isfinite(mass) and mass > 0.0):
        # named with the value as the file gave it (given_mass), else the mass itself
        check_finite(
            "world.object_mass", mass if given_mass is None else given_mass, strict=True, unit="kg"
        )
        check_finite("world.object_mass", mass, strict=True, unit="kg")
    if not inertia:
        return
    diag = list(inertia)
    if len(diag) != 3 or not all(math.isfinite(d) and d > 0.0 for d in diag):
        raise ConfigError(
            f"world.object_inertia: expected (Ixx, Iyy, Izz) > 0 [kg·m²], got {list(inertia)}"
        )
    a, b, c = diag
    if a + b < c or b + c < a or a + c < b:
        raise ConfigError(
            f"world.object_inertia: the principal moments {diag} violate the triangle inequality "
            "(no rigid body has them)"
        )


def check_choice(name: str, value: str, choices: Sequence[str]) -> None:
    """Raises UnknownNameError naming ``name`` when ``value`` is not one of ``choices``."""
    if value not in choices:
        raise UnknownNameError(f"{name}: expected one of {list(choices)}, got '{value}'")


def add_object_joint(plant, body, object_joint: str, name: str):
    """The object's joint to the world: an RpyFloatingJoint for ``object_joint`` "rpy"; None for
    "quaternion" (Finalize() adds the quaternion free joint)."""
    if object_joint == "rpy":
        return plant.AddJoint(RpyFloatingJoint(name, plant.world_frame(), body.body_frame()))
    return None  # Finalize() adds a quaternion free joint


def joint_of_body(plant, body):
    """The joint whose child is ``body`` (e.g. the quaternion free joint Finalize() added)."""
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.child_body().index() == body.index():
            return joint
    raise AssertionError(f"no joint has body '{body.name()}' as its child")


def add_actuators(plant, joints):
    # Actuators are added here, not in the model files, so the URDF stays plain; the plant's
    # actuation input port then takes the arm torques in the papers' joint order. (Drake's
    # SDFormat parser already adds one per revolute joint: those are kept.)
    """Adds a joint actuator to every joint in ``joints`` that has none (the plant's actuation
    input then takes the arm torques in the papers' joint order)."""
    actuated = {
        plant.get_joint_actuator(i).joint().index() for i in plant.GetJointActuatorIndices()
    }
    for j in joints:
        if j.index() not in actuated:
            plant.AddJointActuator(f"{j.name()}_actuator", j)


def arm_indices(plant, joints):
    """(position indices, velocity indices) of ``joints`` in the plant's q and v."""
    pos = np.array([j.position_start() for j in joints])
    vel = np.array([j.velocity_start() for j in joints])
    return pos, vel


def set_default_configuration(
    handles: WorldHandles, q_arms, *, object_offset=(0.0, 0.0, 0.0)
) -> RigidTransform:
    """Sets the plant's default arm angles and places the object at the first contact's grasp.

    Args:
        q_arms: arm angles in the papers' order [rad], shape (num_arm_dofs,).
        object_offset: added to the object's position [m], shape (3,).
    Returns:
        X_WO, the object's default pose.
    """
    q_arms = np.asarray(q_arms, dtype=float)
    if q_arms.shape != (handles.num_arm_dofs,):
        raise ShapeError(f"q_arms: expected shape ({handles.num_arm_dofs},), got {q_arms.shape}")
    for j, qj in zip(handles.arm_joints, q_arms):
        j.set_default_angle(float(qj))
    X_WO = object_pose_from_grasp(handles, q_arms)
    X_WO = RigidTransform(
        X_WO.rotation(), X_WO.translation() + np.asarray(object_offset, dtype=float)
    )
    set_default_object_pose(handles, X_WO)
    return X_WO


def set_default_object_pose(handles: WorldHandles, X_WO: RigidTransform) -> None:
    """Sets the object's default pose to ``X_WO`` (world frame) through its joint: planar,
    RPY or quaternion floating."""
    plant, body = handles.plant, handles.object_body
    joint = handles.object_joint
    if isinstance(joint, PlanarJoint):
        theta = RollPitchYaw(X_WO.rotation()).yaw_angle()
        joint.set_default_translation(X_WO.translation()[:2])
        joint.set_default_rotation(theta)
    elif isinstance(joint, RpyFloatingJoint):
        joint.SetDefaultPose(X_WO)
    else:
        plant.SetDefaultFloatingBaseBodyPose(body, X_WO)


def object_pose_from_grasp(handles: WorldHandles, q_arms) -> RigidTransform:
    """X_WO such that the first contact's object frame coincides with its robot frame at q_arms."""
    plant = handles.plant
    context = plant.CreateDefaultContext()
    q = plant.GetPositions(context)
    q[handles.arm_position_indices] = q_arms
    plant.SetPositions(context, q)
    c = handles.contacts[0]
    X_WR = c.robot_frame.CalcPoseInWorld(context)
    X_OC = c.object_frame.GetFixedPoseInBodyFrame()
    return X_WR @ X_OC.inverse()


def add_arm_state_selector(builder, handles: WorldHandles):
    """Adds a MatrixGain that extracts the arm state (q_arms, q̇_arms), papers' joint order,
    from the plant's state output; returns it (output port 0, size 2n)."""
    from pydrake.systems.primitives import MatrixGain

    plant = handles.plant
    index = handles.arm_state_indices
    D = np.zeros((index.size, plant.num_multibody_states()))
    D[np.arange(index.size), index] = 1.0
    selector = builder.AddSystem(MatrixGain(D))
    selector.set_name("arm_state_selector")
    builder.Connect(plant.get_state_output_port(), selector.get_input_port())
    return selector


@dc.dataclass(frozen=True)
class ArmsPlant:
    """A controller's plant of the arms and the contact frames it controls.

    Attributes:
        plant: finalized MultibodyPlant of the arms only (q in the papers' joint order).
        joints: the joints in the papers' order.
        frame_names: the contact frames on the arms (hands or fingertips), contact order.
        kinds: the :class:`~drake_coop.math.grasp.ContactKind` of each contact frame.
    """

    plant: MultibodyPlant
    joints: list
    frame_names: list
    kinds: list
