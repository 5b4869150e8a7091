"""Plant builders: the simulated worlds of the papers, with grasp models and force sensors.

:func:`add_abdallah_world` (two-arm humanoid + bar, Abdallah Table I) and
:func:`add_planar_cell` (Szewczyk's two planar arms + box or cylinder + wall) add their models
to a DiagramBuilder and return handles; :mod:`drake_coop.plant.adapter` is the single place
where Drake's (angular, linear) spatial vectors become the papers' (linear, angular).
"""

from drake_coop.plant.builder import (
    Contact,
    GraspConfig,
    WorldHandles,
    add_abdallah_world,
    add_arm_state_selector,
    add_planar_cell,
    make_arms_plant,
    make_parser,
)

__all__ = [
    "Contact",
    "GraspConfig",
    "WorldHandles",
    "add_abdallah_world",
    "add_arm_state_selector",
    "add_planar_cell",
    "make_arms_plant",
    "make_parser",
]
