"""The old single-module path of the world builders, kept so that existing imports work.

The builders live in :mod:`drake_coop.plant.grasp_models`, :mod:`~drake_coop.plant.world`,
:mod:`~drake_coop.plant.abdallah_world`, :mod:`~drake_coop.plant.planar_cell` and
:mod:`~drake_coop.plant.arms_plant`; import from ``drake_coop.plant`` in new code.
"""

import warnings

from drake_coop.plant.abdallah_world import (
    ABDALLAH_Q0_DEG,
    BAR_URL,
    HUMANOID_URL,
    add_abdallah_world,
)
from drake_coop.plant.arms_plant import ArmsPlant, make_arms_model_plant, make_arms_plant
from drake_coop.plant.grasp_models import GRASP_MODELS, Contact, GraspConfig
from drake_coop.plant.planar_cell import (
    OBJECT_CONTACT_RADIUS,
    PLANAR_ARM_URLS,
    PLANAR_ARMS,
    PLANAR_OBJECT_URLS,
    PLANAR_OBJECTS,
    PLANAR_WALL_URL,
    add_planar_cell,
    planar_initial_arm_angles,
    planar_two_link_ik,
    wall_face_x,
)
from drake_coop.plant.world import (
    OBJECT_JOINTS,
    WorldHandles,
    add_arm_state_selector,
    make_parser,
    object_pose_from_grasp,
    set_default_configuration,
)

__all__ = [
    "ABDALLAH_Q0_DEG",
    "ArmsPlant",
    "BAR_URL",
    "Contact",
    "GRASP_MODELS",
    "GraspConfig",
    "HUMANOID_URL",
    "OBJECT_CONTACT_RADIUS",
    "OBJECT_JOINTS",
    "PLANAR_ARMS",
    "PLANAR_ARM_URLS",
    "PLANAR_OBJECTS",
    "PLANAR_OBJECT_URLS",
    "PLANAR_WALL_URL",
    "WorldHandles",
    "add_abdallah_world",
    "add_arm_state_selector",
    "add_planar_cell",
    "make_arms_model_plant",
    "make_arms_plant",
    "make_parser",
    "object_pose_from_grasp",
    "planar_initial_arm_angles",
    "planar_two_link_ik",
    "set_default_configuration",
    "wall_face_x",
]

warnings.warn(
    "drake_coop.plant.builder is deprecated: import from drake_coop.plant (or its modules "
    "abdallah_world, arms_plant, grasp_models, planar_cell, world)",
    DeprecationWarning,
    stacklevel=2,
)
