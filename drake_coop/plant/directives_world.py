"""A world built from its description (Drake model directives + arms, object, contacts), and the
controllers' arms-only plants built from the same directives.

:func:`add_directives_world` is the world of every scenario whose ``world:`` is a file or holds
``directives:`` (the humanoid's shorthand ``model_set: abdallah`` is such a file,
``models/worlds/abdallah_humanoid.yaml``). :func:`make_directives_arms_plant` builds a controller's
model the way the manipulation course's station builds its controller plant: the same
directives, the robots only (no object), so that the model cannot disagree with the world it
controls. What a controller needs of the world is read from its structure here (instances,
joints, frames, actuators); nothing depends on a robot's name.
"""

from __future__ import annotations

import logging
import math
import pathlib
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, PrismaticJoint, RevoluteJoint

from drake_coop.errors import WorldError
from drake_coop.math.grasp import ContactKind
from drake_coop.plant.grasp_models import GraspConfig, attach_contact, new_plant
from drake_coop.plant.start_pose import preload_grasps, reach_grasps
from drake_coop.plant.world import (
    OBJECT_JOINTS,
    ArmsPlant,
    WorldHandles,
    add_object_joint,
    add_object_model,
    arm_indices,
    check_choice,
    joint_of_body,
    make_parser,
    set_default_configuration,
    set_default_object_pose,
)
from drake_coop.plant.world_description import WorldDescription

__all__ = [
    "add_directives_world",
    "find_frame",
    "make_directives_arms_plant",
    "world_bounding_box",
]


def _one_line(err) -> str:
    return " ".join(str(err).split())


def _at(desc) -> str:
    """The prefix of a key of ``desc`` in a message: ``world.`` (a scenario's inline world) or
    ``<world file>: ``."""
    return "world." if desc.source == "world" else f"{desc.source}: "


def _instance(plant, name: str, where: str):
    if plant.HasModelInstanceNamed(name):
        return plant.GetModelInstanceByName(name)
    raise WorldError(f"{where}: no model instance {name!r}; the world has {_instances(plant)}")


def _instances(plant) -> list[str]:
    from pydrake.multibody.tree import ModelInstanceIndex

    out = []
    for i in range(plant.num_model_instances()):
        name = plant.GetModelInstanceName(ModelInstanceIndex(i))
        if name not in ("WorldModelInstance", "DefaultModelInstance"):
            out.append(name)
    return out


def find_frame(plant, name: str, instance=None, where: str = "frame"):
    """The frame ``name`` (``scope::name``, or a name in ``instance``).

    Raises:
        WorldError: no such frame; the message lists the frames of that instance.
    """
    if "::" in name:
        scope, local = name.rsplit("::", 1)
        instance = _instance(plant, scope, where)
    else:
        local = name
        if instance is None:
            if plant.HasFrameNamed(local):
                return plant.GetFrameByName(local)
            raise WorldError(f"{where}: no frame {name!r} in the world")
    if plant.HasFrameNamed(local, instance):
        return plant.GetFrameByName(local, instance)
    frames = sorted(plant.get_frame(i).name() for i in plant.GetFrameIndices(instance))
    raise WorldError(
        f"{where}: no frame {local!r} in model instance "
        f"{plant.GetModelInstanceName(instance)!r}; its frames: {frames}"
    )


class _ParserWarnings(logging.Handler):
    """Collects the Drake parser's warnings while directives are processed (one note for the run
    log instead of a line per joint of each copy of a model)."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record):
        self.messages.append(record.getMessage())


def _process_directives(desc: WorldDescription, plant, parser) -> list[str]:
    """Processes the directives into ``plant``; returns a note summarizing Drake's parser
    warnings (empty when there were none)."""
    logger = logging.getLogger("drake")
    handler = _ParserWarnings()
    saved = logger.propagate, list(logger.handlers)
    logger.handlers = [handler]
    logger.propagate = False
    try:
        ProcessModelDirectives(
            ModelDirectives(directives=desc.resolved_directives(parser.package_map())),
            plant,
            parser,
        )
    except RuntimeError as err:
        raise WorldError(f"{_at(desc)}directives: {_one_line(err)}") from None
    finally:
        logger.propagate, logger.handlers = saved[0], saved[1]
    if not handler.messages:
        return []
    kinds = sorted({m.split("warning: ", 1)[-1] for m in handler.messages})
    return [f"Drake's parser: {len(handler.messages)} warning(s): {'; '.join(kinds)}"]


def _primitive_sdf(o, mass: float, inertia) -> str:
    s = o.size
    if o.shape == "box":
        geometry = f"<box><size>{s[0]!r} {s[1]!r} {s[2]!r}</size></box>"
        moments = [
            mass * (s[1] ** 2 + s[2] ** 2) / 12.0,
            mass * (s[0] ** 2 + s[2] ** 2) / 12.0,
            mass * (s[0] ** 2 + s[1] ** 2) / 12.0,
        ]
    elif o.shape == "cylinder":
        r, h = s
        geometry = f"<cylinder><radius>{r!r}</radius><length>{h!r}</length></cylinder>"
        i_xy = mass * (3.0 * r * r + h * h) / 12.0
        moments = [i_xy, i_xy, mass * r * r / 2.0]
    else:
        (r,) = s
        geometry = f"<sphere><radius>{r!r}</radius></sphere>"
        moments = [0.4 * mass * r * r] * 3
    if inertia:
        moments = list(inertia)
    name = o.name or "object"
    rgba = " ".join(repr(float(c)) for c in o.color)
    return (
        f'<?xml version="1.0"?><sdf version="1.9"><model name="{name}"><link name="{name}">'
        f"<inertial><mass>{mass!r}</mass><inertia><ixx>{moments[0]!r}</ixx><iyy>"
        f"{moments[1]!r}</iyy><izz>{moments[2]!r}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>"
        f"</inertia></inertial><visual name='visual'><geometry>{geometry}</geometry>"
        f"<material><diffuse>{rgba}</diffuse></material></visual></link></model></sdf>"
    )


def _add_object(desc: WorldDescription, plant, parser, mass, inertia):
    o = desc.object
    where = f"{_at(desc)}object"
    if o.shape:
        from drake_coop.plant.world import check_object_inertia

        m = float(mass) if mass is not None else float(o.mass)
        check_object_inertia(mass=m, inertia=inertia)
        (inst,) = parser.AddModelsFromString(_primitive_sdf(o, m, inertia), "sdf")
    else:
        url = desc.resolve_url(o.file)
        try:
            inst = add_object_model(parser, url, mass=mass, inertia=inertia)
        except (RuntimeError, ValueError) as err:
            if isinstance(err, WorldError):
                raise
            raise WorldError(f"{where}.file: {_one_line(err)}") from None
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(inst)]
    if o.body:
        match = [b for b in bodies if b.name() == o.body]
        if not match:
            raise WorldError(
                f"{where}.body: no body {o.body!r} in the object model; its bodies: "
                f"{[b.name() for b in bodies]}"
            )
        body = match[0]
    elif len(bodies) == 1:
        body = bodies[0]
    else:
        raise WorldError(
            f"{where}.body: the object model has {len(bodies)} bodies "
            f"{[b.name() for b in bodies]}; name the held one"
        )
    if not body.default_mass() > 0.0:
        raise WorldError(
            f"{where}: the object body {body.name()!r} has no mass (got "
            f"{body.default_mass()!r} kg); give it an <inertial> or set world.object_mass"
        )
    for f in o.frames:
        X = RigidTransform(RollPitchYaw(np.deg2rad(f.rpy_deg)), np.asarray(f.translation, float))
        plant.AddFrame(FixedOffsetFrame(f.name, body.body_frame(), X))
    return inst, body


def _locked_transform(joint) -> RigidTransform:
    """X_FM of a 1-DOF joint at its default position (the weld that replaces it)."""
    q = float(joint.default_positions()[0])
    if isinstance(joint, RevoluteJoint):
        return RigidTransform(AngleAxis(q, joint.revolute_axis()), np.zeros(3))
    if isinstance(joint, PrismaticJoint):
        return RigidTransform(np.asarray(joint.translation_axis()) * q)
    raise WorldError(f"joint {joint.name()!r}: only revolute and prismatic joints can be locked")


def _weld_joint(plant, joint) -> None:
    """Replaces a 1-DOF joint by a weld at its default position (removing its actuator)."""
    for a in list(plant.GetJointActuatorIndices()):
        if plant.get_joint_actuator(a).joint().index() == joint.index():
            plant.RemoveJointActuator(plant.get_joint_actuator(a))
    X = _locked_transform(joint)
    parent, child = joint.frame_on_parent(), joint.frame_on_child()
    plant.RemoveJoint(joint)
    plant.WeldFrames(parent, child, X)


def _resolve_arms(desc: WorldDescription, plant):
    """Per arm: (config, instance, joints, frame), with the joints of each arm checked."""
    out: list = []
    owner: dict = {}
    for i, a in enumerate(desc.arms):
        where = f"{_at(desc)}arms[{i}]"
        inst = _instance(plant, a.instance_name, f"{where}.model_instance")
        dof1 = [
            plant.get_joint(j)
            for j in plant.GetJointIndices(inst)
            if plant.get_joint(j).num_positions() == 1
        ]
        if a.joints:
            by_name = {j.name(): j for j in dof1}
            joints = []
            for name in a.joints:
                if name not in by_name:
                    raise WorldError(
                        f"{where}.joints: no 1-DOF joint {name!r} in model instance "
                        f"{a.instance_name!r}; its joints: {sorted(by_name)}"
                    )
                joints.append(by_name[name])
        else:
            joints = dof1
        if not joints:
            raise WorldError(
                f"{where}: model instance {a.instance_name!r} has no 1-DOF joints to control"
            )
        for j in joints:
            if j.index() in owner:
                raise WorldError(
                    f"{where}.joints: joint {j.name()!r} already belongs to arm "
                    f"{owner[j.index()]!r} (two arms share it)"
                )
            owner[j.index()] = a.name
        frame = find_frame(plant, a.frame, inst, f"{where}.frame")
        out.append((a, inst, joints, frame))
    return out


def _lock_unowned_joints(plant, arms, object_instance=None) -> tuple[list[str], int]:
    """Welds every 1-DOF joint no arm owns (a gripper's fingers) at its default position.

    Drake cannot remove a joint while the plant has constraints; the only ones at this point
    are the model files' couplers (a URDF ``<mimic>``, the Panda's second finger), which then
    couple locked joints: they are removed first.

    Returns:
        (the locked joints' scoped names, the number of coupler constraints removed).
    """
    owned = {j.index() for _, _, joints, _ in arms for j in joints}
    unowned = [
        plant.get_joint(i)
        for i in plant.GetJointIndices()
        if plant.get_joint(i).model_instance() != object_instance
        and plant.get_joint(i).num_positions() == 1
        and i not in owned
    ]
    removed = 0
    if unowned:
        for cid in list(plant.GetConstraintIds()):
            plant.RemoveConstraint(cid)
            removed += 1
    locked = []
    for j in unowned:
        locked.append(f"{plant.GetModelInstanceName(j.model_instance())}::{j.name()}")
        _weld_joint(plant, j)
    return locked, removed


def _model_file(desc: WorldDescription, plant, instance) -> pathlib.Path | None:
    """The model file of an instance added by an add_model directive (None if not found)."""
    name = plant.GetModelInstanceName(instance)
    for d in desc.resolved_directives():
        if d.add_model is not None and d.add_model.name == name:
            try:
                return pathlib.Path(
                    make_parser(MultibodyPlant(0.0)).package_map().ResolveUrl(d.add_model.file)
                )
            except RuntimeError:
                return None
    return None


def _file_effort_limits(path: pathlib.Path | None) -> dict:
    """{joint name: effort limit} from a URDF's ``<limit effort>`` or an SDFormat
    ``<axis><limit><effort>`` (positive, finite values only)."""
    if path is None or not path.is_file():
        return {}
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError:
        return {}
    out = {}
    for joint in root.iter("joint"):
        value = None
        lim = joint.find("limit")
        if lim is not None and lim.get("effort") is not None:
            value = lim.get("effort")
        eff = joint.find("axis/limit/effort")
        if eff is not None and eff.text:
            value = eff.text
        try:
            v = float(value) if value is not None else math.nan
        except ValueError:
            continue
        if math.isfinite(v) and v > 0:
            out[joint.get("name")] = v
    return out


def _add_arm_actuators(desc: WorldDescription, plant, arms) -> list[str]:
    """One actuator per arm joint, in the arms' joint order (the plant's actuation input then
    takes the arm torques in that order), with the effort limits of the arm's config, else of
    the model's actuators, else of the model file's ``<limit effort>``. Returns run-log notes.

    Raises:
        WorldError: a joint has neither an actuator nor a limit (named).
    """
    notes = []
    existing = {}
    for i in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(i)
        existing[act.joint().index()] = act
    all_joints = [j for _, _, joints, _ in arms for j in joints]
    # keep the model's actuators when they already come in the arms' order, else re-add all
    order = [existing[j.index()].index() for j in all_joints if j.index() in existing]
    in_order = order == sorted(order) and len(existing) == len(order)
    saved = {}
    if not in_order:
        for j_index, act in existing.items():
            saved[j_index] = (
                act.effort_limit(),
                act.default_rotor_inertia(),
                act.default_gear_ratio(),
            )
            plant.RemoveJointActuator(act)
        existing = {}
    for k, (a, inst, joints, _) in enumerate(arms):
        where = f"{_at(desc)}arms[{k}]"
        if a.effort_limits and len(a.effort_limits) != len(joints):
            raise WorldError(
                f"{where}.effort_limits: expected {len(joints)} values (one per joint), got "
                f"{len(a.effort_limits)}"
            )
        from_file = None
        added = []
        for n, j in enumerate(joints):
            act = existing.get(j.index())
            limit = a.effort_limits[n] if a.effort_limits else None
            if act is None:
                if j.index() in saved:
                    lim0, rotor, gear = saved[j.index()]
                    act = plant.AddJointActuator(f"{j.name()}_actuator", j, lim0)
                    act.set_default_rotor_inertia(rotor)
                    act.set_default_gear_ratio(gear)
                else:
                    if limit is None:
                        if from_file is None:
                            from_file = _file_effort_limits(_model_file(desc, plant, inst))
                        limit = from_file.get(j.name())
                        if limit is None:
                            raise WorldError(
                                f"{where}: joint {j.name()!r} of model instance "
                                f"{a.instance_name!r} has no actuator and no effort limit "
                                f"(expected a URDF <limit effort> or {where}.effort_limits)"
                            )
                        added.append(limit)
                    act = plant.AddJointActuator(f"{j.name()}_actuator", j, limit)
            if limit is not None:
                act.set_effort_limit(float(limit))
        if added:
            notes.append(
                f"arm {a.name!r}: the model has no actuators; added {len(added)} with the model "
                f"file's <limit effort> {added} [N·m]"
            )
        elif a.effort_limits:
            src = f" ({a.effort_limits_source})" if a.effort_limits_source else ""
            notes.append(f"arm {a.name!r}: effort limits {list(a.effort_limits)} [N·m]{src}")
    return notes


def _check_free_dofs(desc: WorldDescription, plant, arm_joints, object_joint) -> None:
    """Every degree of freedom is an arm joint's or the object's (a floating robot base is
    refused)."""
    allowed = {j.index() for j in arm_joints} | {object_joint.index()}
    for index in plant.GetJointIndices():
        j = plant.get_joint(index)
        if j.num_velocities() == 0 or index in allowed:
            continue
        inst = plant.GetModelInstanceName(j.model_instance())
        raise WorldError(
            f"{_at(desc)}directives: body {j.child_body().name()!r} of model instance "
            f"{inst!r} moves freely ({j.type_name()} joint {j.name()!r}) but belongs to no arm; "
            "weld it (add_weld) or list its joints in an arm"
        )


def add_directives_world(
    builder,
    desc: WorldDescription,
    *,
    grasp: GraspConfig | None = None,
    object_joint: str = "quaternion",
    q0=None,
    object_offset=(0.0, 0.0, 0.0),
    effort_limits: bool = True,
    object_mass: float | None = None,
    object_inertia=None,
    grasp_preload: float = 0.0,
    name: str = "",
) -> WorldHandles:
    """The world of a :class:`~drake_coop.plant.world_description.WorldDescription`.

    The robots come from the directives; the object is added as a free body (a quaternion
    floating joint, or an RpyFloatingJoint for linearization); each contact attaches its arm's
    frame to its object frame with the grasp model (bushing or rigid, ``grasp``). Arm joints
    without an actuator get one (effort limit from the arm's config or the model file); other
    1-DOF joints of the robots (grippers) are welded at their default positions.

    The start pose: the arm joints at ``q0`` (default: the directives' default joint positions),
    the object at ``object.position`` or at the first contact's hand; then every arm off its
    grasp frame is moved onto it by inverse kinematics (:func:`reach_grasps`), or, with
    ``grasp_preload`` > 0, every arm to where the bushings carry the object's weight and that
    squeeze (:func:`~drake_coop.plant.start_pose.preload_grasps`); last, the object is moved by
    ``object_offset`` (it starts off its grasps, e.g. a pre-sag).

    Args:
        q0: arm angles in the arms' joint order [rad], shape (num_arm_dofs,).
        name: the world's name (a shorthand's name, or the file's stem), for messages.

    Returns:
        WorldHandles with contacts in the description's order; the plant is finalized.

    Raises:
        WorldError: a malformed description or an unreachable grasp, naming the file and key.
    """
    desc.validate(desc.source)
    grasp = grasp if grasp is not None else GraspConfig()
    grasp.validate()
    check_choice("object_joint", object_joint, OBJECT_JOINTS)
    plant, scene_graph = new_plant(builder, grasp)
    parser = make_parser(plant)
    parse_notes = _process_directives(desc, plant, parser)
    obj_inst, obj_body = _add_object(desc, plant, parser, object_mass, object_inertia)
    joint = add_object_joint(plant, obj_body, object_joint, "object_floating")
    arms = _resolve_arms(desc, plant)
    locked, couplers = _lock_unowned_joints(plant, arms, obj_inst)
    frames = {a.name: frame for a, _, _, frame in arms}
    contacts = []
    for i, c in enumerate(desc.contacts):
        kind = ContactKind.HAND if c.kind == "hand" else ContactKind.POINT
        obj_frame = find_frame(
            plant, c.object_frame, obj_inst, f"{_at(desc)}contacts[{i}].object_frame"
        )
        robot = frames[c.arm]
        contacts.append(attach_contact(plant, grasp, c.arm, kind, robot, obj_frame, robot.body()))
    notes = parse_notes + _add_arm_actuators(desc, plant, arms)
    if locked:
        notes.append(f"welded at their default positions (no arm owns them): {locked}")
    if couplers:
        notes.append(f"removed {couplers} coupler constraint(s) of the model files (<mimic>)")
    if not effort_limits:
        plant.RemoveAllJointActuatorEffortLimits()
    plant.Finalize()
    arm_joints = [j for _, _, joints, _ in arms for j in joints]
    obj_joint = joint if joint is not None else joint_of_body(plant, obj_body)
    _check_free_dofs(desc, plant, arm_joints, obj_joint)
    pos, vel = arm_indices(plant, arm_joints)
    slices, k = {}, 0
    for a, _, joints, _ in arms:
        slices[a.name] = slice(k, k + len(joints))
        k += len(joints)
    instances: dict = {}
    for _, inst, _, _ in arms:
        instances.setdefault(plant.GetModelInstanceName(inst), inst)
    handles = WorldHandles(
        model_set=name,
        plant=plant,
        scene_graph=scene_graph,
        robot_instances=instances,
        object_instance=obj_inst,
        object_body=obj_body,
        object_joint=obj_joint,
        contacts=contacts,
        arm_joints=arm_joints,
        arm_position_indices=pos,
        arm_velocity_indices=vel,
        grasp=grasp,
        arms=slices,
    )
    handles.description = desc
    handles.notes = notes
    handles.arms_model = lambda arm=None, effort_limits=True: make_directives_arms_plant(
        handles, arm=arm, effort_limits=effort_limits
    )
    if q0 is None:
        q0 = np.array([float(j.default_positions()[0]) for j in arm_joints])
    else:
        q0 = np.asarray(q0, dtype=float)
        if q0.shape != (len(arm_joints),):
            raise WorldError(
                f"initial.q_deg: expected {len(arm_joints)} angles (the arms' joints "
                f"{handles.joint_names}) [deg], got {q0.size}"
            )
    X_WO = set_default_configuration(handles, q0)
    o = desc.object
    if o.position:
        X_WO = RigidTransform(
            RollPitchYaw(np.deg2rad(o.rpy_deg or [0.0, 0.0, 0.0])), np.asarray(o.position, float)
        )
        set_default_object_pose(handles, X_WO)
    if grasp_preload:
        preload_grasps(handles, grasp_preload)
    else:
        reach_grasps(handles)
    offset = np.asarray(object_offset, float)
    if np.any(offset != 0.0):  # the object starts off its grasps (e.g. a pre-sag)
        set_default_object_pose(
            handles, RigidTransform(X_WO.rotation(), X_WO.translation() + offset)
        )
    handles.notes.extend(joint_limit_notes(handles))
    return handles


def joint_limit_notes(handles) -> list[str]:
    """One note per arm joint whose start angle is outside its position limits (a continuous
    plant does not enforce them: the start pose should respect the robot's)."""
    out = []
    for name, j in zip(handles.joint_names, handles.arm_joints):
        q = float(j.default_positions()[0])
        lo, hi = float(j.position_lower_limits()[0]), float(j.position_upper_limits()[0])
        if not lo <= q <= hi:
            out.append(
                f"start pose: joint {name} = {q:.4g} outside its limits [{lo:.4g}, {hi:.4g}]"
            )
    return out


def make_directives_arms_plant(handles, *, arm: str | None = None, effort_limits: bool = True):
    """A controller's model of a directives world: the same directives, no object, the arms'
    joints as in the world (other 1-DOF joints welded at their default positions, actuators with
    the world's effort limits). With ``arm``, only that arm's joints move: the other arms'
    joints are welded at their start angles (a distributed controller holds its own arm only).

    Returns:
        :class:`~drake_coop.plant.arms_plant.ArmsPlant` with q in the arms' joint order and the
        contact frames as scoped names (``instance::frame``).

    Raises:
        WorldError: the arms are not listed in their models' tree order (the model's q order).
    """
    desc: WorldDescription = handles.description
    plant = MultibodyPlant(0.0)
    parser = make_parser(plant)
    _process_directives(desc, plant, parser)
    arms = _resolve_arms(desc, plant)
    _lock_unowned_joints(plant, arms)
    start = {
        (plant_j.model_instance(), plant_j.name()): float(world_j.default_positions()[0])
        for (_, _, joints, _), world_joints in zip(arms, _world_arm_joints(handles))
        for plant_j, world_j in zip(joints, world_joints)
    }
    if arm is not None:
        check_choice("arm", str(arm), [a.name for a, *_ in arms])
        keep = []
        for a, inst, joints, frame in arms:
            if a.name == arm:
                keep.append((a, inst, joints, frame))
                continue
            for j in joints:
                j.set_default_positions([start[(j.model_instance(), j.name())]])
                _weld_joint(plant, j)
        arms = keep
    _add_arm_actuators(desc, plant, arms)
    if not effort_limits:
        plant.RemoveAllJointActuatorEffortLimits()
    plant.Finalize()
    joints = [j for _, _, js, _ in arms for j in js]
    for k, j in enumerate(joints):
        if j.position_start() != k:
            raise WorldError(
                f"{_at(desc)}arms: list the arms (and their joints) in the order the "
                f"directives add them; the controller's model has joint {j.name()!r} at q"
                f"[{j.position_start()}], its arm order puts it at {k}"
            )
    by_arm = {a.name: (inst, frame) for a, inst, _, frame in arms}
    names, kinds = [], []
    for c in handles.contacts:
        if c.name not in by_arm:
            continue
        inst, frame = by_arm[c.name]
        names.append(f"{plant.GetModelInstanceName(frame.model_instance())}::{frame.name()}")
        kinds.append(c.kind)
    return ArmsPlant(plant, joints, names, kinds)


def _world_arm_joints(handles) -> list[list[Any]]:
    return [handles.arm_joints[sl] for sl in handles.arms.values()]


def world_bounding_box(handles) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) corners [m] of the body origins and the object at the default pose (for
    the camera)."""
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    pts = []
    for index in range(plant.num_bodies()):
        from pydrake.multibody.tree import BodyIndex

        body = plant.get_body(BodyIndex(index))
        if body.index() == plant.world_body().index():
            continue
        pts.append(plant.EvalBodyPoseInWorld(ctx, body).translation())
    P = np.array(pts) if pts else np.zeros((1, 3))
    return P.min(axis=0), P.max(axis=0)
