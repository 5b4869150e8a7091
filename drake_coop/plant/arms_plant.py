"""The controllers' model of the robot: a standalone plant of the arms only (no object)."""

from __future__ import annotations

import dataclasses as dc

from pydrake.multibody.plant import MultibodyPlant

from drake_coop.errors import UnknownNameError
from drake_coop.math.grasp import ContactKind
from drake_coop.plant.abdallah_world import HUMANOID_URL
from drake_coop.plant.fingers_world import make_hand_plant
from drake_coop.plant.planar_cell import PLANAR_ARM_URLS, PLANAR_ARMS
from drake_coop.plant.world import add_actuators, check_choice, make_parser

__all__ = ["HUMANOID_ARMS", "ArmsPlant", "make_arms_plant", "make_arms_model_plant"]

#: The humanoid's arms for a per-arm model: side -> the papers' joint numbers.
HUMANOID_ARMS = {"right": range(1, 8), "left": range(8, 15)}


def make_arms_plant(
    model_set: str, *, arm: str | None = None, effort_limits: bool = True
) -> tuple[MultibodyPlant, list]:
    """A finalized, standalone MultibodyPlant of the robot only (no object, no grasps).

    Controllers hold this model, like Drake's InverseDynamicsController: M, c and Jacobians of
    the arms, with no object dynamics (Abdallah Sec. VI). For the planar cell, ``arm`` selects
    one arm ("arm1" or "arm2"): a distributed controller holds only its own arm's model.
    For the humanoid, ``arm`` = "right" or "left" gives that arm alone: the other arm's joints
    are replaced by welds at their zero angle (its bodies become part of the fixed torso and
    do not enter the dynamics), so a distributed controller's model has the 7 joints of its
    own arm. ``effort_limits=False`` drops the models' actuator effort limits (linear analysis).

    Returns:
        (plant, joints) with the joints in the papers' order (plant q equals that order).
    """
    plant = MultibodyPlant(0.0)
    parser = make_parser(plant)
    if model_set == "abdallah":
        (humanoid,) = parser.AddModels(url=HUMANOID_URL)
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("torso", humanoid))
        numbers = list(range(1, 15))
        if arm is not None:
            check_choice("arm", str(arm), tuple(HUMANOID_ARMS))
            numbers = list(HUMANOID_ARMS[str(arm)])
            for i in range(1, 15):
                if i in numbers:
                    continue
                j = plant.GetJointByName(f"q{i}", humanoid)
                for a in list(plant.GetJointActuatorIndices()):
                    if plant.get_joint_actuator(a).joint().index() == j.index():
                        plant.RemoveJointActuator(plant.get_joint_actuator(a))
                parent, child = j.frame_on_parent(), j.frame_on_child()
                plant.RemoveJoint(j)
                plant.WeldFrames(parent, child)
        joints = [plant.GetJointByName(f"q{i}", humanoid) for i in numbers]
        add_actuators(plant, joints)
        if not effort_limits:
            plant.RemoveAllJointActuatorEffortLimits()
        plant.Finalize()
    elif model_set == "planar_cell":
        check_choice("arm", str(arm), PLANAR_ARMS)
        (inst,) = parser.AddModels(url=PLANAR_ARM_URLS[str(arm)])
        joints = [plant.GetJointByName(n, inst) for n in ("shoulder", "elbow")]
        add_actuators(plant, joints)
        if not effort_limits:
            plant.RemoveAllJointActuatorEffortLimits()
        plant.Finalize()
    elif model_set == "fingers":
        plant, joints = make_hand_plant(effort_limits=effort_limits)
    else:
        raise UnknownNameError(
            f"model_set: expected one of ['abdallah', 'planar_cell', 'fingers'], got '{model_set}'"
        )
    for k, j in enumerate(joints):
        if j.position_start() != k:
            raise AssertionError(
                f"arms plant: joint {j.name()} at q[{j.position_start()}], expected q[{k}]"
            )
    return plant, joints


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


def make_arms_model_plant(
    model_set: str, *, arm: str | None = None, effort_limits: bool = True
) -> ArmsPlant:
    """The arms plant of a model set with its contact frames: Abdallah's two hands (6-D
    contacts; one hand with ``arm``), the three fingertips, or one planar-cell arm's fingertip
    (point contact)."""
    plant, joints = make_arms_plant(model_set, arm=arm, effort_limits=effort_limits)
    if model_set == "abdallah":
        if arm is not None:
            return ArmsPlant(plant, joints, [f"{arm}_grasp"], [ContactKind.HAND])
        return ArmsPlant(plant, joints, ["right_grasp", "left_grasp"], [ContactKind.HAND] * 2)
    if model_set == "fingers":
        # the fingertip sphere centres; a finger controller evaluates its Jacobians at the
        # sensed contact points on the distal links (drake_coop.systems.finger_impedance)
        return ArmsPlant(plant, joints, ["tip1", "tip2", "tip3"], [ContactKind.POINT] * 3)
    return ArmsPlant(plant, joints, ["fingertip"], [ContactKind.POINT])
