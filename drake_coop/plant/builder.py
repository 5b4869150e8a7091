"""Adds the papers' worlds to a DiagramBuilder and returns handles (plant, frames, contacts).

Grasp models (see ../shared/DRAKE_NOTES.md for the measured trade-offs):

* ``"bushing"`` (default): compliant spring-damper grasps on a continuous plant
  (``time_step = 0``), as in Abdallah Sec. VII-A ("contact constraints ... enforced through
  spring-damper forces"). A hand grasp is a 6-DOF ``LinearBushingRollPitchYaw``; a point
  contact (finger) is the same element with zero torque stiffness and damping, so it holds
  translation only. Continuous plants can be linearized (drake_coop.analysis).
* ``"rigid"``: weld (hand) or ball (point) constraints on a discrete SAP plant.

Contact forces are read by :class:`drake_coop.systems.grasp_sensor.GraspForceSensor`, the
force sensors of the controllers.
"""


import dataclasses as dc
import math
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    AddMultibodyPlantSceneGraph,
    MultibodyPlantConfig,
    MultibodyPlant,
)
from pydrake.multibody.tree import LinearBushingRollPitchYaw, PlanarJoint, RpyFloatingJoint

from drake_coop.errors import ConfigError, ShapeError, UnknownNameError
from drake_coop.resources import package_xml

#: Drake ``package://`` URLs of the shipped models.
HUMANOID_URL = "package://drake_coop/dual_arm_humanoid/dual_arm_humanoid.urdf"
BAR_URL = "package://drake_coop/bar_object/bar_object.sdf"
PLANAR_ARM_URLS = {
    "arm1": "package://drake_coop/planar_cell/arm1.sdf",
    "arm2": "package://drake_coop/planar_cell/arm2.sdf",
}
PLANAR_WALL_URL = "package://drake_coop/planar_cell/wall.sdf"
PLANAR_OBJECT_URLS = {
    "box": "package://drake_coop/planar_cell/box.sdf",
    "cylinder": "package://drake_coop/planar_cell/cylinder.sdf",
}

GRASP_MODELS = ("bushing", "rigid")
OBJECT_JOINTS = ("quaternion", "rpy")

#: Abdallah Sec. VII-B start: upper arms hanging, lower arms forward (q4 = q11 = 90 deg).
ABDALLAH_Q0_DEG = (0, 0, 0, 90, 0, 0, 0, 0, 0, 0, 90, 0, 0, 0)


@dc.dataclass
class GraspConfig:
    """Grasp attachment model and its parameters.

    Attributes:
        model: "bushing" (spring-damper, continuous plant) or "rigid" (SAP constraints).
        translational_stiffness: bushing force stiffness per axis [N/m].
        translational_damping: bushing force damping per axis [N·s/m].
        rotational_stiffness: bushing torque stiffness per axis [N·m/rad] (hand grasps only).
        rotational_damping: bushing torque damping per axis [N·m·s/rad] (hand grasps only).
        time_step: discrete plant period for "rigid" [s] (ignored for "bushing").
    """

    model: str = "bushing"
    translational_stiffness: float = 1.0e5
    translational_damping: float = 400.0
    rotational_stiffness: float = 500.0
    rotational_damping: float = 5.0
    time_step: float = 1.0e-3

    def __post_init__(self):
        self.validate()

    def validate(self, where: str = "grasp") -> None:
        """Raises ConfigError naming the field when a value is out of range."""
        if self.model not in GRASP_MODELS:
            raise UnknownNameError(f"{where}.model: expected one of {list(GRASP_MODELS)}, got '{self.model}'")
        for name in ("translational_stiffness", "translational_damping", "rotational_stiffness",
                     "rotational_damping"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ConfigError(f"{where}.{name}: expected a finite value >= 0, got {v!r}")
        if self.model == "bushing" and self.translational_stiffness <= 0.0:
            raise ConfigError(f"{where}.translational_stiffness: expected > 0 for a bushing grasp, got "
                              f"{self.translational_stiffness}")
        if self.model == "rigid" and not (math.isfinite(self.time_step) and self.time_step > 0.0):
            raise ConfigError(f"{where}.time_step: expected > 0 for a rigid grasp (discrete SAP plant), got "
                              f"{self.time_step}")


@dc.dataclass(frozen=True)
class Contact:
    """One grasp contact between a robot frame and an object frame.

    Attributes:
        name: contact name ("right", "left", "arm1", ...), also the arm it belongs to.
        kind: "hand" (transmits force and torque) or "point" (force only).
        robot_frame: frame on the robot (hand tip or fingertip).
        object_frame: frame on the object (its origin is the contact point O_i).
        bushing: the spring-damper element (None for rigid grasps).
        constraint_body: the robot body whose joint reaction measures a rigid grasp's force.
    """

    name: str
    kind: str
    robot_frame: object
    object_frame: object
    bushing: object = None
    constraint_body: object = None

    @property
    def dim(self) -> int:
        """Components of this contact in the stacked force vector f: 6 (f, τ) or 3 (f)."""
        return 6 if self.kind == "hand" else 3


@dc.dataclass
class WorldHandles:
    """What :func:`add_abdallah_world` and :func:`add_planar_cell` return.

    Attributes:
        model_set: "abdallah" or "planar_cell".
        plant, scene_graph: the MultibodyPlant and SceneGraph in the builder.
        robot_instances: model instance per robot name.
        object_instance, object_body, object_joint: the manipulated object and its joint.
        contacts: the grasp contacts, in the papers' order (Abdallah: 1 = right, 2 = left).
        arm_joints: the arm joints in the papers' order (Abdallah: q1..q14).
        arm_position_indices, arm_velocity_indices: their indices in the plant's q and v.
        grasp: the grasp configuration used.
        arms: arm names and, per arm, the slice of ``arm_joints`` it owns.
        wall_instance: the contact task's wall (planar cell only).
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

    @property
    def num_arm_dofs(self) -> int:
        return len(self.arm_joints)

    @property
    def force_dim(self) -> int:
        """Length of the stacked contact force vector f (Abdallah Eq. 14)."""
        return sum(c.dim for c in self.contacts)


def make_parser(plant: MultibodyPlant) -> Parser:
    """A Parser on ``plant`` that resolves ``package://drake_coop/...``."""
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(package_xml()))
    return parser


def _check_choice(name: str, value: str, choices: Sequence[str]) -> None:
    if value not in choices:
        raise UnknownNameError(f"{name}: expected one of {list(choices)}, got '{value}'")


def _new_plant(builder, grasp: GraspConfig):
    if grasp.model != "rigid":
        return AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    # Unsampled output ports: the reaction forces and body accelerations the rigid grasp sensor
    # reads are then those of the step taken FROM the current state, consistent with the
    # state's kinematics. Drake's default (sampled ports) reports the previous step's values,
    # which leaves the sensor's Newton–Euler balance off by O(h) (0.3 N of 13 N at h = 1 ms in
    # tests/plant/test_sensor_newton_euler.py); it is also what Linearize needs.
    config = MultibodyPlantConfig(time_step=grasp.time_step, discrete_contact_approximation="sap",
                                  use_sampled_output_ports=False)
    return AddMultibodyPlant(config, builder)


def _add_object_joint(plant, body, object_joint: str, name: str):
    if object_joint == "rpy":
        return plant.AddJoint(RpyFloatingJoint(name, plant.world_frame(), body.body_frame()))
    return None  # Finalize() adds a quaternion free joint


def _attach(plant, grasp: GraspConfig, name: str, kind: str, robot_frame, object_frame, constraint_body):
    if grasp.model == "bushing":
        kt, ct = grasp.translational_stiffness, grasp.translational_damping
        kr, cr = (grasp.rotational_stiffness, grasp.rotational_damping) if kind == "hand" else (0.0, 0.0)
        bushing = plant.AddForceElement(LinearBushingRollPitchYaw(
            robot_frame, object_frame, [kr] * 3, [cr] * 3, [kt] * 3, [ct] * 3))
        return Contact(name, kind, robot_frame, object_frame, bushing=bushing, constraint_body=constraint_body)
    X_A = robot_frame.GetFixedPoseInBodyFrame()
    X_B = object_frame.GetFixedPoseInBodyFrame()
    if kind == "hand":
        plant.AddWeldConstraint(robot_frame.body(), X_A, object_frame.body(), X_B)
    else:
        plant.AddBallConstraint(robot_frame.body(), X_A.translation(), object_frame.body(), X_B.translation())
    return Contact(name, kind, robot_frame, object_frame, constraint_body=constraint_body)


def _joint_of_body(plant, body):
    """The joint whose child is ``body`` (e.g. the quaternion free joint Finalize() added)."""
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.child_body().index() == body.index():
            return joint
    raise AssertionError(f"no joint has body '{body.name()}' as its child")


def _add_actuators(plant, joints):
    # Actuators are added here, not in the model files, so the URDF stays plain; the plant's
    # actuation input port then takes the arm torques in the papers' joint order. (Drake's
    # SDFormat parser already adds one per revolute joint: those are kept.)
    actuated = {plant.get_joint_actuator(i).joint().index() for i in plant.GetJointActuatorIndices()}
    for j in joints:
        if j.index() not in actuated:
            plant.AddJointActuator(f"{j.name()}_actuator", j)


def _arm_indices(plant, joints):
    pos = np.array([j.position_start() for j in joints])
    vel = np.array([j.velocity_start() for j in joints])
    return pos, vel


def add_abdallah_world(builder, *, grasp: GraspConfig | None = None, object_joint: str = "quaternion",
                       q0=None, object_offset=(0.0, 0.0, 0.0)) -> WorldHandles:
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

    Returns:
        WorldHandles with contacts [right hand (1), left hand (2)]; the plant is finalized.
    """
    grasp = grasp if grasp is not None else GraspConfig()
    grasp.validate()
    _check_choice("object_joint", object_joint, OBJECT_JOINTS)
    plant, scene_graph = _new_plant(builder, grasp)
    parser = make_parser(plant)
    (humanoid,) = parser.AddModels(url=HUMANOID_URL)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("torso", humanoid))
    (bar,) = parser.AddModels(url=BAR_URL)
    bar_body = plant.GetBodyByName("bar", bar)
    joint = _add_object_joint(plant, bar_body, object_joint, "object_floating")
    contacts = []
    for side in ("right", "left"):
        contacts.append(_attach(plant, grasp, side, "hand",
                                plant.GetFrameByName(f"{side}_grasp", humanoid),
                                plant.GetFrameByName(f"{side}_grasp", bar),
                                plant.GetBodyByName(f"{side}_hand", humanoid)))
    _add_actuators(plant, [plant.GetJointByName(f"q{i}", humanoid) for i in range(1, 15)])
    plant.Finalize()
    arm_joints = [plant.GetJointByName(f"q{i}", humanoid) for i in range(1, 15)]
    pos, vel = _arm_indices(plant, arm_joints)
    handles = WorldHandles(
        model_set="abdallah", plant=plant, scene_graph=scene_graph, robot_instances={"humanoid": humanoid},
        object_instance=bar, object_body=bar_body,
        object_joint=joint if joint is not None else _joint_of_body(plant, bar_body),
        contacts=contacts, arm_joints=arm_joints, arm_position_indices=pos, arm_velocity_indices=vel,
        grasp=grasp, arms={"right": slice(0, 7), "left": slice(7, 14)})
    q0 = np.deg2rad(ABDALLAH_Q0_DEG) if q0 is None else np.asarray(q0, dtype=float)
    set_default_configuration(handles, q0, object_offset=object_offset)
    return handles


def set_default_configuration(handles: WorldHandles, q_arms, *, object_offset=(0.0, 0.0, 0.0)) -> RigidTransform:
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
    X_WO = RigidTransform(X_WO.rotation(), X_WO.translation() + np.asarray(object_offset, dtype=float))
    _set_default_object_pose(handles, X_WO)
    return X_WO


def _set_default_object_pose(handles: WorldHandles, X_WO: RigidTransform) -> None:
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
    n, nx, nq = handles.num_arm_dofs, plant.num_multibody_states(), plant.num_positions()
    D = np.zeros((2 * n, nx))
    D[np.arange(n), handles.arm_position_indices] = 1.0
    D[n + np.arange(n), nq + handles.arm_velocity_indices] = 1.0
    selector = builder.AddSystem(MatrixGain(D))
    selector.set_name("arm_state_selector")
    builder.Connect(plant.get_state_output_port(), selector.get_input_port())
    return selector


def make_arms_plant(model_set: str, *, arm: str | None = None) -> tuple[MultibodyPlant, list]:
    """A finalized, standalone MultibodyPlant of the robot only (no object, no grasps).

    Controllers hold this model, like Drake's InverseDynamicsController: M, c and Jacobians of
    the arms, with no object dynamics (Abdallah Sec. VI). For the planar cell, ``arm`` selects
    one arm ("arm1" or "arm2"): a distributed controller holds only its own arm's model.

    Returns:
        (plant, joints) with the joints in the papers' order (plant q equals that order).
    """
    plant = MultibodyPlant(0.0)
    parser = make_parser(plant)
    if model_set == "abdallah":
        (humanoid,) = parser.AddModels(url=HUMANOID_URL)
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("torso", humanoid))
        joints = [plant.GetJointByName(f"q{i}", humanoid) for i in range(1, 15)]
        _add_actuators(plant, joints)
        plant.Finalize()
    elif model_set == "planar_cell":
        _check_choice("arm", arm, PLANAR_ARMS)
        (inst,) = parser.AddModels(url=PLANAR_ARM_URLS[arm])
        joints = [plant.GetJointByName(n, inst) for n in ("shoulder", "elbow")]
        _add_actuators(plant, joints)
        plant.Finalize()
    else:
        raise UnknownNameError(f"model_set: expected one of ['abdallah', 'planar_cell'], got '{model_set}'")
    for k, j in enumerate(joints):
        if j.position_start() != k:
            raise AssertionError(f"arms plant: joint {j.name()} at q[{j.position_start()}], expected q[{k}]")
    return plant, joints


# ----------------------------------------------------------------------------- planar cell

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
        raise ConfigError(f"p_target: {tuple(p_target)} is out of reach of an arm at {tuple(p_base)} "
                          f"with links {lengths} (|d| = {math.hypot(x, y):.3f} m)")
    q2 = elbow * math.acos(c2)
    q1 = math.atan2(y, x) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return np.array([q1, q2])


def add_planar_cell(builder, *, object: str = "box", grasp: GraspConfig | None = None,
                    object_pose=(0.0, 0.0, 0.0), elbows=(1.0, -1.0), initial_squeeze: float = 0.0,
                    wall_contact: bool = False,
                    wall_stiffness: float = 1.0e6, wall_dissipation: float = 1.0) -> WorldHandles:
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
    """
    grasp = grasp if grasp is not None else GraspConfig()
    grasp.validate()
    _check_choice("object", object, PLANAR_OBJECTS)
    plant, scene_graph = _new_plant(builder, grasp)
    parser = make_parser(plant)
    robots = {arm: parser.AddModels(url=PLANAR_ARM_URLS[arm])[0] for arm in PLANAR_ARMS}
    (wall,) = parser.AddModels(url=PLANAR_WALL_URL)
    (obj,) = parser.AddModels(url=PLANAR_OBJECT_URLS[object])
    body = plant.GetBodyByName(object, obj)
    joint = plant.AddJoint(PlanarJoint("object_planar", plant.world_frame(), body.body_frame(), damping=[0, 0, 0]))
    if wall_contact:
        _add_wall_contact(plant, plant.GetBodyByName("wall", wall), body, object, wall_stiffness, wall_dissipation)
    contacts = []
    for k, arm in enumerate(PLANAR_ARMS, start=1):
        contacts.append(_attach(plant, grasp, arm, "point", plant.GetFrameByName("fingertip", robots[arm]),
                                plant.GetFrameByName(f"contact{k}", obj), plant.GetBodyByName("link2", robots[arm])))
    _add_actuators(plant, [plant.GetJointByName(n, robots[a]) for a in PLANAR_ARMS for n in ("shoulder", "elbow")])
    plant.Finalize()
    arm_joints = [plant.GetJointByName(n, robots[a]) for a in PLANAR_ARMS for n in ("shoulder", "elbow")]
    pos, vel = _arm_indices(plant, arm_joints)
    handles = WorldHandles(
        model_set="planar_cell", plant=plant, scene_graph=scene_graph, robot_instances=robots,
        object_instance=obj, object_body=body, object_joint=joint, contacts=contacts, arm_joints=arm_joints,
        wall_instance=wall,
        arm_position_indices=pos, arm_velocity_indices=vel, grasp=grasp,
        arms={"arm1": slice(0, 2), "arm2": slice(2, 4)})
    x, y, th = (float(v) for v in object_pose)
    X_WO = RigidTransform(RotationMatrix.MakeZRotation(th), [x, y, 0.0])
    _set_default_object_pose(handles, X_WO)
    q = planar_initial_arm_angles(handles, X_WO, elbows=elbows, squeeze=initial_squeeze)
    for j, qj in zip(arm_joints, q):
        j.set_default_angle(float(qj))
    return handles


#: Collision radius of the planar objects for the wall contact [m] (cylinder radius; box half-width).
OBJECT_CONTACT_RADIUS = {"cylinder": 0.05, "box": 0.025}


def _add_wall_contact(plant, wall_body, body, object_name, stiffness, dissipation):
    from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, Sphere
    from pydrake.multibody.plant import ContactModel, CoulombFriction

    for name, value in (("wall_stiffness", stiffness), ("wall_dissipation", dissipation)):
        if not (math.isfinite(value) and value >= 0.0):
            raise ConfigError(f"{name}: expected a finite value >= 0, got {value}")
    plant.set_contact_model(ContactModel.kPoint)
    props = ProximityProperties()
    AddContactMaterial(dissipation=dissipation, point_stiffness=stiffness, friction=CoulombFriction(0.0, 0.0),
                       properties=props)
    # The wall link frame is at the centre of its 0.04 x 0.6 x 0.1 m box (models/planar_cell/make_sdf.py).
    plant.RegisterCollisionGeometry(wall_body, RigidTransform(), Box(0.04, 0.6, 0.1), "wall_collision", props)
    plant.RegisterCollisionGeometry(body, RigidTransform(), Sphere(OBJECT_CONTACT_RADIUS[object_name]),
                                    f"{object_name}_collision", props)


def wall_face_x(handles: WorldHandles) -> float:
    """x of the contact task's wall face in the world [m] (the wall model's frame ``face``)."""
    plant = handles.plant
    return float(plant.GetFrameByName("face", handles.wall_instance).CalcPoseInWorld(
        plant.CreateDefaultContext()).translation()[0])


def planar_initial_arm_angles(handles: WorldHandles, X_WO: RigidTransform, *, elbows=(1.0, -1.0),
                              squeeze: float = 0.0) -> np.ndarray:
    """Arm angles [rad] (arm1 shoulder, elbow, arm2 shoulder, elbow) touching the contacts at X_WO.

    With ``squeeze`` > 0 [N] each fingertip is placed squeeze / k_c further toward the other
    contact (k_c: the bushing stiffness), so the grasp starts with that internal force.
    The arm geometry (base pose, link lengths) is read from the plant, not assumed.
    """
    plant = handles.plant
    context = plant.CreateDefaultContext()
    points = [(X_WO @ c.object_frame.GetFixedPoseInBodyFrame()).translation()[:2] for c in handles.contacts]
    k_c = handles.grasp.translational_stiffness
    q = []
    for k, (c, elbow) in enumerate(zip(handles.contacts, elbows)):
        inst = handles.robot_instances[c.name]
        X_WB = plant.GetFrameByName("base", inst).CalcPoseInWorld(context)
        l1 = float(np.linalg.norm(plant.GetJointByName("elbow", inst).frame_on_parent()
                                  .GetFixedPoseInBodyFrame().translation()))
        l2 = float(np.linalg.norm(c.robot_frame.GetFixedPoseInBodyFrame().translation()))
        yaw = RollPitchYaw(X_WB.rotation()).yaw_angle()
        p_target = points[k]
        if squeeze and handles.grasp.model == "bushing":
            other = points[1 - k] if len(points) == 2 else np.mean(points, axis=0)
            u = (other - p_target) / np.linalg.norm(other - p_target)
            p_target = p_target + squeeze / k_c * u
        q.extend(planar_two_link_ik(X_WB.translation()[:2], yaw, (l1, l2), p_target, elbow=elbow))
    return np.array(q)
