"""The worlds a scenario can name, and the one function that builds a scenario's world.

A described world (``world.file`` or ``world.directives``) is built from its description
(:func:`drake_coop.plant.directives_world.add_directives_world`). ``world.model_set`` is a
shorthand for a shipped world: this table is the only place that maps a name to a world.
"abdallah" is a world file like any user's; the planar cell (planar joints and a wall) and the
three-finger hand (frictional contact on a SAP plant) are built by their own code.
"""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable

import numpy as np

from drake_coop.plant.world import WorldHandles

__all__ = ["WORLD_SHORTHANDS", "WorldShorthand", "add_world"]


@dc.dataclass(frozen=True)
class WorldShorthand:
    """A shipped world: its objects (the first is the default) and its builder
    ``(builder, scenario, effort_limits) -> WorldHandles``."""

    objects: tuple[str, ...]
    build: Callable
    description: str = ""


def _abdallah(builder, scenario, effort_limits):
    from drake_coop.plant.abdallah_world import ABDALLAH_WORLD_URL
    from drake_coop.plant.world_description import load_world_file

    return _from_description(
        builder, scenario, load_world_file(ABDALLAH_WORLD_URL), effort_limits, "abdallah"
    )


def _planar_cell(builder, scenario, effort_limits):
    from drake_coop.plant.planar_cell import add_planar_cell

    w = scenario.world
    return add_planar_cell(
        builder,
        object=w.object_name,
        grasp=w.grasp,
        object_pose=scenario.initial.object_pose,
        initial_squeeze=scenario.contact_preload,
        wall_contact=scenario.task.kind == "contact",
        elbows=tuple(scenario.initial.elbows),
        wall_stiffness=scenario.task.wall_stiffness,
        wall_dissipation=scenario.task.wall_dissipation,
        effort_limits=effort_limits,
        object_mass=w.object_mass,
        object_inertia=w.object_inertia or None,
    )


def _fingers(builder, scenario, effort_limits):
    from drake_coop.plant.fingers_world import add_fingers_world

    w = scenario.world
    return add_fingers_world(
        builder,
        object=w.object_name,
        contact=w.contact,
        squeeze=scenario.contact_preload,
        effort_limits=effort_limits,
        object_mass=w.object_mass,
        object_inertia=w.object_inertia or None,
    )


#: The shipped worlds by shorthand name (``world.model_set``).
WORLD_SHORTHANDS = {
    "abdallah": WorldShorthand(
        ("bar",), _abdallah, "Abdallah's Table I humanoid and bar (models/worlds)"
    ),
    "planar_cell": WorldShorthand(
        ("box", "cylinder"), _planar_cell, "Szewczyk's planar two-arm cell"
    ),
    "fingers": WorldShorthand(("sphere", "box"), _fingers, "three 3-DOF fingers, friction"),
}


def _from_description(builder, scenario, desc, effort_limits, name):
    w = scenario.world
    q0 = np.deg2rad(scenario.initial.q_deg) if scenario.initial.q_deg else None
    from drake_coop.plant.directives_world import add_directives_world

    return add_directives_world(
        builder,
        desc,
        grasp=w.grasp,
        object_joint=w.object_joint,
        q0=q0,
        object_offset=w.object_offset,
        effort_limits=effort_limits,
        object_mass=w.object_mass,
        object_inertia=w.object_inertia or None,
        grasp_preload=scenario.contact_preload,
        name=name,
    )


def add_world(builder, scenario, *, effort_limits: bool = True) -> WorldHandles:
    """Adds the scenario's world to ``builder`` and returns its handles.

    Raises:
        WorldError / ConfigError: a malformed world, naming the file or key.
    """
    w = scenario.world
    if w.custom:
        desc = w.description()
        name = desc.source.rsplit("/", 1)[-1].removesuffix(".yaml") if w.file else "world"
        return _from_description(builder, scenario, desc, effort_limits, name)
    return WORLD_SHORTHANDS[w.shorthand].build(builder, scenario, effort_limits)
