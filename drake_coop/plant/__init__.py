"""Plant builders: the simulated worlds of the papers, with grasp models and force sensors.

:func:`add_abdallah_world` (two-arm humanoid + bar, Abdallah Table I) and
:func:`add_planar_cell` (Szewczyk's two planar arms + box or cylinder + wall) add their models
to a DiagramBuilder and return handles; :func:`make_arms_model_plant` gives a controller its
own plant of the arms. :mod:`drake_coop.plant.adapter` is the single place where Drake's
(angular, linear) spatial vectors become the papers' (linear, angular).

Modules: :mod:`~drake_coop.plant.grasp_models` (bushing / rigid grasps),
:mod:`~drake_coop.plant.world` (handles, shared helpers), :mod:`~drake_coop.plant.abdallah_world`,
:mod:`~drake_coop.plant.planar_cell`,
:mod:`~drake_coop.plant.arms_plant`, :mod:`~drake_coop.plant.fingers_world` (three fingers
holding a sphere or box by frictional point contact).
"""

from drake_coop.plant.abdallah_world import add_abdallah_world
from drake_coop.plant.arms_plant import ArmsPlant, make_arms_model_plant, make_arms_plant
from drake_coop.plant.grasp_models import Contact, GraspConfig
from drake_coop.plant.planar_cell import add_planar_cell
from drake_coop.plant.world import WorldHandles, add_arm_state_selector, make_parser

__all__ = [
    "ArmsPlant",
    "Contact",
    "GraspConfig",
    "WorldHandles",
    "add_abdallah_world",
    "add_arm_state_selector",
    "add_planar_cell",
    "make_arms_model_plant",
    "make_arms_plant",
    "make_parser",
]
