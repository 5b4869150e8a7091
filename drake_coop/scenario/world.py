"""The scenario's ``world:`` block (:class:`WorldConfig`): a shorthand world or a world file, the
grasp model, and the checks that need the world's kind."""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclasses'
# types.

import dataclasses as dc
import math
import typing

from pydrake.multibody.parsing import ModelDirective

from drake_coop.errors import ConfigError
from drake_coop.plant.grasp_models import FingerContactConfig, GraspConfig
from drake_coop.plant.world import OBJECT_JOINTS
from drake_coop.plant.world_description import (
    ArmConfig,
    ContactConfig,
    ObjectConfig,
    WorldDescription,
    load_world_file,
)
from drake_coop.scenario._checks import _choice, _positive

__all__ = [
    "WorldConfig",
]


@dc.dataclass
class WorldConfig:
    """The simulated world: a world file, inline model directives, or a shipped shorthand.

    A world is Drake model directives plus the arms, the object and the contacts
    (:mod:`drake_coop.plant.world_description`), given inline (``directives``, ``arms``,
    ``object``, ``contacts``) or in a world ``file``; ``model_set`` is a shorthand for a shipped
    world (:data:`drake_coop.plant.shorthands.WORLD_SHORTHANDS`: "abdallah", the Table I humanoid
    and bar, a world file; "planar_cell", Szewczyk's cell; "fingers", three 3-DOF fingers with
    frictional point contact). Nothing else names a world.

    Attributes:
        model_set: a shipped world's shorthand; "" (default) = ``file``/``directives``, or
            "abdallah" when neither is given.
        file: a world file (``package://`` URL or a path relative to the scenario file).
        directives: Drake model directives of the robots and the scene (Drake's schema).
        arms: the arms (:class:`~drake_coop.plant.world_description.ArmConfig`).
        object: the object: a model file or a primitive
            (:class:`~drake_coop.plant.world_description.ObjectConfig`); for a shorthand world,
            its name ("bar"; "box" or "cylinder" for planar_cell; "sphere" or "box" for fingers).
        contacts: which arm frame holds which object frame
            (:class:`~drake_coop.plant.world_description.ContactConfig`).
        object_joint: "quaternion" or "rpy" (3-D worlds; rpy for linearization).
        object_offset: offset of the object's initial position from the grasp [m], e.g. a pre-sag.
        grasp: the grasp model (bushing or rigid) and its stiffness/damping.
        object_mass: the object's mass [kg]; null = the model file's (bar 2 kg, box and
            cylinder 0.5 kg). The controllers' model of it is their own ``object_mass`` (null:
            the plant's), so a robustness study can make them differ.
        object_inertia: its principal inertia (Ixx, Iyy, Izz) about the centre of mass [kg·m²];
            empty = the model file's, scaled with ``object_mass``.
        contact: fingers only: the fingertip–object contact (Coulomb μ, stiffness, SAP
            relaxation time, the discrete plant's step), ``FingerContactConfig``.
    """

    model_set: str = ""
    file: str = ""
    directives: list[ModelDirective] = dc.field(default_factory=list)
    arms: list[ArmConfig] = dc.field(default_factory=list)
    object: ObjectConfig = dc.field(default_factory=ObjectConfig)
    contacts: list[ContactConfig] = dc.field(default_factory=list)
    object_joint: str = "quaternion"
    object_offset: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    grasp: GraspConfig = dc.field(default_factory=GraspConfig)
    object_mass: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    object_inertia: list[float] = dc.field(default_factory=list)
    contact: FingerContactConfig = dc.field(default_factory=FingerContactConfig)

    def __post_init__(self):
        #: the folder relative paths are taken from (the scenario file's), not a YAML key
        self.base_dir = None

    def with_absolute_paths(self) -> "WorldConfig":
        """A copy whose plain-path ``file`` entries (world file, directives, object) are absolute
        (``file://`` for directives), so that the text of a dumped scenario resolves from any
        folder (a sweep's workers)."""
        import copy
        import pathlib

        from drake_coop.plant.world_description import WorldDescription

        out = copy.deepcopy(self)
        base = pathlib.Path(self.base_dir) if self.base_dir is not None else pathlib.Path.cwd()
        if out.file and "://" not in out.file:
            out.file = str((base / out.file).resolve())
        desc = WorldDescription(directives=list(out.directives))
        desc.base_dir = base
        out.directives = desc.absolute_directives()
        if out.object.file and "://" not in out.object.file:
            out.object.file = str((base / out.object.file).resolve())
        return out

    @property
    def custom(self) -> bool:
        """True when the world is described here or in a file (not a shorthand)."""
        return bool(self.file or self.directives or self.arms or self.object.defined)

    @property
    def shorthand(self) -> str:
        """The shipped world's name, or "" for a described world."""
        if self.custom:
            return ""
        return self.model_set or "abdallah"

    def description(self) -> WorldDescription:
        """The world's description: ``file`` overlaid with the inline keys.

        Raises:
            WorldError: the file is missing or malformed, or a key is (named).
        """
        if self.file:
            desc = load_world_file(self.file, base_dir=self.base_dir)
        else:
            desc = WorldDescription()
            desc.base_dir = self.base_dir
        if self.directives:
            desc.directives = list(self.directives)
            desc.base_dir = self.base_dir
            desc.source = "world"
        for key in ("arms", "contacts"):
            if getattr(self, key):
                setattr(desc, key, list(getattr(self, key)))
        if self.object.defined:  # its plain file path is the scenario's, not the world file's
            desc.object = self.with_absolute_paths().object
        desc.validate(desc.source)
        return desc

    def validate(self, where="world"):
        from drake_coop.plant.shorthands import WORLD_SHORTHANDS

        if self.custom:
            if self.model_set:
                raise ConfigError(
                    f"{where}.model_set: a shorthand names a shipped world; this world is "
                    f"described (file/directives/arms/object), expected no model_set, got "
                    f"{self.model_set!r}"
                )
            if not self.file and not self.directives:
                raise ConfigError(
                    f"{where}: expected a world 'file' or 'directives' with the arms, object "
                    "and contacts"
                )
        else:
            _choice(where, "model_set", self.shorthand, sorted(WORLD_SHORTHANDS))
            objects = WORLD_SHORTHANDS[self.shorthand].objects
            _choice(where, "object", self.object.name or objects[0], objects)
        _choice(where, "object_joint", self.object_joint, OBJECT_JOINTS)
        if len(self.object_offset) != 3:
            raise ConfigError(
                f"{where}.object_offset: expected 3 values [m], got {len(self.object_offset)}"
            )
        self.grasp.validate(f"{where}.grasp")
        self.contact.validate(f"{where}.contact")
        if self.object_mass is not None:
            _positive(where, "object_mass", self.object_mass)
        if self.object_inertia and len(self.object_inertia) != 3:
            raise ConfigError(
                f"{where}.object_inertia: expected (Ixx, Iyy, Izz) [kg·m²], got "
                f"{len(self.object_inertia)} values"
            )
        for i, v in enumerate(self.object_inertia):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{where}.object_inertia[{i}]: expected > 0 [kg·m²], got {v!r}")
        if len(self.object_inertia) == 3:
            a, b, c = self.object_inertia
            if a + b < c or b + c < a or a + c < b:
                raise ConfigError(
                    f"{where}.object_inertia: the principal moments {list(self.object_inertia)} "
                    "violate the triangle inequality (no rigid body has them)"
                )

    @property
    def object_name(self) -> str:
        """The object's name (a shorthand world's choice, default its first)."""
        from drake_coop.plant.shorthands import WORLD_SHORTHANDS

        if self.object.name or self.custom:
            return self.object.name
        return WORLD_SHORTHANDS[self.shorthand].objects[0]
