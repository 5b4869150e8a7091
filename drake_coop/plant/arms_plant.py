"""The controllers' model of the robot: a standalone plant of the arms only (no object)."""

from __future__ import annotations

from pydrake.multibody.plant import MultibodyPlant

from drake_coop.errors import UnknownNameError
from drake_coop.plant.abdallah_world import add_abdallah_world
from drake_coop.plant.fingers_world import hand_arms_model
from drake_coop.plant.planar_cell import planar_arms_model
from drake_coop.plant.world import ArmsPlant

__all__ = ["SHORTHAND_ARMS_MODELS", "ArmsPlant", "make_arms_plant", "make_arms_model_plant"]


def make_arms_plant(
    world, *, arm: str | None = None, effort_limits: bool = True
) -> tuple[MultibodyPlant, list]:
    """A finalized, standalone MultibodyPlant of the robot only (no object, no grasps), and its
    joints in the arms' order (plant q equals that order); see :func:`make_arms_model_plant`."""
    arms = make_arms_model_plant(world, arm=arm, effort_limits=effort_limits)
    return arms.plant, arms.joints


def _abdallah(arm, effort_limits):
    from pydrake.systems.framework import DiagramBuilder

    world = add_abdallah_world(DiagramBuilder(), effort_limits=effort_limits)
    return world.arms_model(arm=arm, effort_limits=effort_limits)


#: The shorthand worlds' controller models by name (``make_arms_model_plant("planar_cell",
#: arm="arm1")``); a world's own handles carry theirs (``WorldHandles.arms_model``).
SHORTHAND_ARMS_MODELS = {
    "abdallah": _abdallah,
    "planar_cell": planar_arms_model,
    "fingers": hand_arms_model,
}


def make_arms_model_plant(
    world, *, arm: str | None = None, effort_limits: bool = True
) -> ArmsPlant:
    """A controller's model of a world's robot: a finalized, standalone MultibodyPlant of the
    arms only (no object, no grasps), with the contact frames it controls.

    Controllers hold this model, like Drake's InverseDynamicsController: M, c and Jacobians of
    the arms, with no object dynamics (Abdallah Sec. VI). It is built from the world itself
    (``world.arms_model``: for a directives world, the same directives without the object).
    ``arm`` gives that arm alone, the other arms' joints welded at their start angles (their
    bodies become part of the fixed base and do not enter the dynamics): a distributed
    controller's model. ``effort_limits=False`` drops the actuator effort limits (linear
    analysis).

    Args:
        world: :class:`~drake_coop.plant.world.WorldHandles`, or a shorthand world's name
            (``"abdallah"``, ``"planar_cell"``, ``"fingers"``).

    Returns:
        :class:`ArmsPlant` with q in the arms' joint order.
    """
    if isinstance(world, str):
        if world not in SHORTHAND_ARMS_MODELS:
            raise UnknownNameError(
                f"world: expected world handles or one of {sorted(SHORTHAND_ARMS_MODELS)}, "
                f"got {world!r}"
            )
        arms = SHORTHAND_ARMS_MODELS[world](arm, effort_limits)
    else:
        arms = world.arms_model(arm=arm, effort_limits=effort_limits)
    for k, j in enumerate(arms.joints):
        if j.position_start() != k:
            raise AssertionError(
                f"arms plant: joint {j.name()} at q[{j.position_start()}], expected q[{k}]"
            )
    return arms
