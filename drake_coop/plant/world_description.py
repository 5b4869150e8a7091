"""A world as a file: Drake model directives plus what a cooperative controller needs on top.

A world file (``models/worlds/*.yaml``, or the ``world:`` block of a scenario) holds

* ``directives``: Drake's own :class:`~pydrake.multibody.parsing.ModelDirective` list
  (``add_model``, ``add_weld``, ``add_frame``, ``default_joint_positions`` …), loaded with Drake's
  YAML and processed by ``ProcessModelDirectives``, as Drake's ``examples/hardware_sim`` does;
* ``arms``: one :class:`ArmConfig` per arm (its model instance, its joints, its grasping frame,
  its effort limits);
* ``object``: the held object, a model file or a primitive (:class:`ObjectConfig`), with its
  grasp frames;
* ``contacts``: which arm holds which object frame, and how (:class:`ContactConfig`).

Packages resolve for ``package://drake_coop/...`` and, when the ``example-robot-data`` wheel is
installed, ``package://example-robot-data/...`` (:func:`add_package_paths`). A ``file:`` that is
a plain path (no ``scheme://``) is taken relative to the file that names it.

The world is built by :func:`drake_coop.plant.directives_world.add_directives_world`; the
controllers' arms-only plants come from the same directives
(:func:`drake_coop.plant.directives_world.make_directives_arms_plant`).
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the field types.

import dataclasses as dc
import functools
import importlib.metadata
import math
import pathlib
import typing

from pydrake.common.yaml import yaml_dump, yaml_load, yaml_load_typed
from pydrake.multibody.parsing import ModelDirective

from drake_coop._schema import normalize_schema
from drake_coop.errors import ConfigError, WorldError, check_finite

__all__ = [
    "ARM_DRIVERS",
    "CONTACT_KINDS",
    "OBJECT_SHAPES",
    "ArmConfig",
    "ContactConfig",
    "ObjectConfig",
    "ObjectFrameConfig",
    "WorldDescription",
    "add_package_paths",
    "example_robot_data_path",
    "load_world_file",
    "parse_directives",
]

#: How an arm frame holds an object frame: "hand" (force and torque, a 6-D grasp) or "point"
#: (force only).
CONTACT_KINDS = ("hand", "point")
#: The LCM drivers an arm can speak (its ``driver`` key; :mod:`drake_coop.runner.lcm_messages`).
ARM_DRIVERS = ("iiwa", "panda")
#: Primitive objects and the number of ``size`` values each takes [m].
OBJECT_SHAPES = {"box": 3, "cylinder": 2, "sphere": 1}


@dc.dataclass
class ArmConfig:
    """One arm of a world.

    Attributes:
        name: the arm's name: its contact's name, the prefix of its ports and gains.
        model_instance: the directives' model instance holding its joints (default: ``name``).
        joints: its joints in control order (default: the instance's 1-DOF joints in tree
            order). Other 1-DOF joints of the instance (a gripper's fingers) are welded at their
            default position.
        frame: the frame that grasps (a hand or fingertip frame of the instance, or a frame
            from an ``add_frame`` directive; ``scope::name`` or a name in the instance).
        effort_limits: per joint [N·m or N]; empty = the model's actuators', or the URDF
            ``<limit effort>`` when the model has no actuators (the run log says so).
        effort_limits_source: where the numbers come from (a data sheet), for the reader.
        driver: the LCM message types its driver speaks (``drake-coop robot`` / ``control``):
            ``iiwa`` (Drake's ``lcmt_iiwa_status`` / ``lcmt_iiwa_command`` with the arm's joint
            count, torques in the status negated as Drake's iiwa driver reports them) or
            ``panda`` (``lcmt_panda_status`` / ``lcmt_panda_command`` in torque mode, as
            Drake's Franka driver).
    """

    name: str = ""
    model_instance: str = ""
    joints: list[str] = dc.field(default_factory=list)
    frame: str = ""
    effort_limits: list[float] = dc.field(default_factory=list)
    effort_limits_source: str = ""
    driver: str = "iiwa"

    @property
    def instance_name(self) -> str:
        return self.model_instance or self.name


@dc.dataclass
class ObjectFrameConfig:
    """A grasp frame added on the object's body.

    Attributes:
        name: the frame's name (what a contact's ``object_frame`` names).
        translation: its origin in the body frame [m].
        rpy_deg: its orientation in the body frame, roll-pitch-yaw [deg].
    """

    name: str = ""
    translation: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_deg: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dc.dataclass
class ObjectConfig:
    """The held object: a model file with one body, or a primitive.

    Attributes:
        name: the object's name (the model instance of a primitive; for a shorthand world,
            which of its objects: ``bar``, ``box``, ``cylinder``, ``sphere``).
        file: an SDFormat/URDF model with one body (``package://`` URL or a path).
        body: the body's name in that file (default: its only body).
        shape: a primitive instead of a file: "box", "cylinder" (axis z) or "sphere".
        size: box (x, y, z) edge lengths, cylinder (radius, length), sphere (radius) [m].
        mass: the primitive's mass [kg] (uniform density); a file's mass is
            ``world.object_mass`` (null: the file's).
        color: RGBA of the primitive's visual.
        frames: grasp frames added on the body (a file may also define its own frames).
        position: the object's start position in the world [m]; empty = where the first
            contact's arm frame holds it at the arms' default joint positions. Given, every arm
            is moved onto its grasp by inverse kinematics from its default joint positions.
        rpy_deg: the object's start orientation (roll, pitch, yaw) [deg], with ``position``.
    """

    name: str = ""
    file: str = ""
    body: str = ""
    shape: str = ""
    size: list[float] = dc.field(default_factory=list)
    mass: float = 0.0
    color: list[float] = dc.field(default_factory=lambda: [0.85, 0.45, 0.1, 1.0])
    frames: list[ObjectFrameConfig] = dc.field(default_factory=list)
    position: list[float] = dc.field(default_factory=list)
    rpy_deg: list[float] = dc.field(default_factory=list)

    @property
    def defined(self) -> bool:
        """True when the object is described here (a file or a shape), not only named."""
        return bool(self.file or self.shape)


@dc.dataclass
class ContactConfig:
    """One grasp: an arm's frame holding an object frame.

    Attributes:
        arm: the arm (its ``frame`` is the robot side of the contact).
        object_frame: the object frame it holds (a frame of the object's file or of
            ``object.frames``).
        kind: "hand" (6-D: force and torque) or "point" (force only). The grasp model
            (bushing spring-damper or rigid constraint) and its parameters are ``world.grasp``.
    """

    arm: str = ""
    object_frame: str = ""
    kind: str = "hand"


@dc.dataclass
class WorldDescription:
    """A world file's content (see the module docstring).

    Attributes:
        description: one line about the world, for ``drake-coop show``.
        directives: Drake model directives of the robots and the fixed scene (not the object).
        arms, object, contacts: see :class:`ArmConfig`, :class:`ObjectConfig`,
            :class:`ContactConfig`.
        collision_geometry: load the robots' collision geometry (default false: the grasps are
            spring-damper or constraint elements, and contact between the robots, or a hand and
            the object, would add forces the controllers do not model; Drake 1.51 also cannot
            take the convex hull of the ``.stl`` collision meshes of the example-robot-data
            arms). False loads each model from a copy without its ``<collision>`` elements.
        base_dir: the folder relative ``file:`` paths are taken from (not a YAML key).
        source: the file it came from, for messages (not a YAML key).
    """

    description: str = ""
    directives: list[ModelDirective] = dc.field(default_factory=list)
    arms: list[ArmConfig] = dc.field(default_factory=list)
    object: ObjectConfig = dc.field(default_factory=ObjectConfig)
    contacts: list[ContactConfig] = dc.field(default_factory=list)
    collision_geometry: bool = False

    def __post_init__(self):
        self.base_dir: typing.Optional[pathlib.Path] = None  # noqa: UP045
        self.source: str = "world"

    def validate(self, where: str = "world") -> None:
        """Checks what can be checked without building the plant (names, sizes, kinds).

        ``where``: "world" (a scenario's inline world: keys ``world.arms[0]...``) or the world
        file's path (keys ``<file>: arms[0]...``)."""
        p = "world." if where == "world" else f"{where}: "
        if not self.directives:
            raise WorldError(f"{p}directives: expected at least one directive (add_model)")
        if not self.arms:
            raise WorldError(f"{p}arms: expected at least one arm, got none")
        names = [a.name for a in self.arms]
        for i, a in enumerate(self.arms):
            if not a.name:
                raise WorldError(f"{p}arms[{i}].name: expected a name, got ''")
            if not a.frame:
                raise WorldError(
                    f"{p}arms[{i}].frame: expected the frame that grasps (a hand or "
                    "fingertip frame), got ''"
                )
            if a.driver not in ARM_DRIVERS:
                raise WorldError(
                    f"{p}arms[{i}].driver: expected one of {list(ARM_DRIVERS)} (its LCM message "
                    f"types), got {a.driver!r}"
                )
            for k, v in enumerate(a.effort_limits):
                check_finite(
                    f"{p}arms[{i}].effort_limits[{k}]", v, strict=True, unit="N·m", error=WorldError
                )
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise WorldError(f"{p}arms: arm names must differ, got {dup} more than once")
        self._validate_object(f"{p}object")
        if not self.contacts:
            raise WorldError(f"{p}contacts: expected at least one contact, got none")
        held = set()
        for i, c in enumerate(self.contacts):
            if c.arm not in names:
                raise WorldError(
                    f"{p}contacts[{i}].arm: expected one of the arms {names}, got {c.arm!r}"
                )
            if c.arm in held:
                raise WorldError(
                    f"{p}contacts[{i}].arm: arm {c.arm!r} already holds a contact (one "
                    "contact per arm)"
                )
            held.add(c.arm)
            if c.kind not in CONTACT_KINDS:
                raise WorldError(
                    f"{p}contacts[{i}].kind: expected one of {list(CONTACT_KINDS)}, got {c.kind!r}"
                )
            if not c.object_frame:
                raise WorldError(f"{p}contacts[{i}].object_frame: expected a frame name")

    def _validate_object(self, key: str) -> None:
        o = self.object
        if o.file and o.shape:
            raise WorldError(f"{key}: expected a file or a shape, got both")
        if not o.defined:
            raise WorldError(
                f"{key}: expected a model 'file' or a primitive 'shape' "
                f"({sorted(OBJECT_SHAPES)}), got neither"
            )
        if o.shape:
            if o.shape not in OBJECT_SHAPES:
                raise WorldError(
                    f"{key}.shape: expected one of {sorted(OBJECT_SHAPES)}, got {o.shape!r}"
                )
            n = OBJECT_SHAPES[o.shape]
            if len(o.size) != n or not all(math.isfinite(s) and s > 0 for s in o.size):
                raise WorldError(
                    f"{key}.size: a {o.shape} takes {n} sizes > 0 [m], got {list(o.size)}"
                )
            if not (math.isfinite(o.mass) and o.mass > 0):
                raise WorldError(f"{key}.mass: expected the object's mass > 0 [kg], got {o.mass!r}")
        if o.position and len(o.position) != 3 or o.rpy_deg and len(o.rpy_deg) != 3:
            raise WorldError(
                f"{key}.position / rpy_deg: expected 3 values each [m, deg], got "
                f"{list(o.position)} and {list(o.rpy_deg)}"
            )
        if o.rpy_deg and not o.position:
            raise WorldError(f"{key}.rpy_deg: expected a position with it")
        for i, f in enumerate(o.frames):
            if not f.name or len(f.translation) != 3 or len(f.rpy_deg) != 3:
                raise WorldError(
                    f"{key}.frames[{i}]: expected a name, translation (3) [m] and rpy_deg (3)"
                )

    def resolve_url(self, url: str) -> str:
        """``url`` as Drake takes it: ``scheme://...`` unchanged, a plain path made a
        ``file://`` URL relative to :attr:`base_dir`."""
        if "://" in url or not url:
            return url
        p = pathlib.Path(url)
        if not p.is_absolute():
            p = (self.base_dir or pathlib.Path.cwd()) / p
        return f"file://{p.resolve()}"

    def absolute_directives(self) -> list:
        """The directives with plain-path ``file:`` entries as ``file://`` URLs (nothing else
        changed: what a dumped scenario writes)."""
        from pydrake.multibody.parsing import AddDirectives, AddModel

        out = []
        for d in self.directives:
            if d.add_model is not None and "://" not in d.add_model.file:
                m = d.add_model
                d = ModelDirective(
                    add_model=AddModel(
                        file=self.resolve_url(m.file),
                        name=m.name,
                        default_joint_positions=m.default_joint_positions,
                        default_free_body_pose=m.default_free_body_pose,
                    )
                )
            elif d.add_directives is not None and "://" not in d.add_directives.file:
                d = ModelDirective(
                    add_directives=AddDirectives(
                        file=self.resolve_url(d.add_directives.file),
                        model_namespace=d.add_directives.model_namespace,
                    )
                )
            out.append(d)
        return out

    def resolved_directives(self, package_map=None) -> list:
        """:meth:`absolute_directives` with each model file replaced by its prepared copy (no
        collision geometry unless ``collision_geometry``, no URDF world link; see
        :func:`_prepared_model`): what the world builder processes."""
        out = []
        for d in self.absolute_directives():
            if d.add_model is not None:
                d = ModelDirective(add_model=_copy_add_model(d.add_model, self, package_map))
            out.append(d)
        return out


def _copy_add_model(add_model, desc, package_map):
    from pydrake.multibody.parsing import AddModel

    url = _prepared_model(add_model.file, desc.collision_geometry, package_map)
    return AddModel(
        file=url,
        name=add_model.name,
        default_joint_positions=add_model.default_joint_positions,
        default_free_body_pose=add_model.default_free_body_pose,
    )


def _prepared_model(url: str, collision_geometry: bool, package_map=None) -> str:
    """The model at ``url`` as a world loads it: a ``file://`` URL of a copy, cached by content
    in the user's cache folder, without its ``<collision>`` elements (unless
    ``collision_geometry``) and without a URDF's own weld to the world (a ``world`` link: the
    UR5 URDFs weld ``base_link`` to it, which would put every copy at the origin; the
    directives' ``add_weld`` places the model). Relative mesh paths are made absolute. ``url``
    itself when there is nothing to change or it cannot be resolved (Drake then reports the
    problem when it loads it)."""
    import hashlib
    import os
    import re
    import tempfile

    from pydrake.multibody.parsing import PackageMap

    if package_map is None:
        package_map = PackageMap()
        add_package_paths(package_map)
    try:
        path = pathlib.Path(package_map.ResolveUrl(url))
        text = path.read_text()
    except (RuntimeError, OSError):
        return url
    if path.suffix not in (".urdf", ".sdf"):
        return url
    stripped = text
    if not collision_geometry:
        stripped = re.sub(r"<collision\b[^>]*/>", "", stripped)
        stripped = re.sub(r"<collision\b.*?</collision>", "", stripped, flags=re.DOTALL)
    if path.suffix == ".urdf":
        stripped = re.sub(r'<link\s+name="world"\s*/>', "", stripped)
        stripped = re.sub(r'<link\s+name="world"\s*>\s*</link>', "", stripped)
        stripped = re.sub(
            r'<joint\b(?:(?!</joint>).)*<parent\s+link="world"\s*/>.*?</joint>',
            "",
            stripped,
            flags=re.DOTALL,
        )
    if stripped == text:
        return url

    def absolute(match):
        ref = match.group(2)
        if "://" in ref or ref.startswith("/"):
            return match.group(0)
        return f"{match.group(1)}file://{(path.parent / ref).resolve()}{match.group(3)}"

    stripped = re.sub(r'(filename=")([^"]+)(")', absolute, stripped)
    stripped = re.sub(r"(<uri>\s*)([^<\s]+)(\s*</uri>)", absolute, stripped)
    digest = hashlib.sha256((str(path) + "\0" + text).encode()).hexdigest()[:16]
    base = pathlib.Path(os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache")
    folder = base / "drake_coop" / "prepared_models"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        folder = pathlib.Path(tempfile.gettempdir()) / f"drake_coop_models_{os.getuid()}"
        folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"{digest}_{path.name}"
    if not target.is_file():
        tmp = target.with_suffix(target.suffix + f".tmp{os.getpid()}")
        tmp.write_text(stripped)
        os.replace(tmp, target)
    return f"file://{target}"


@functools.lru_cache(maxsize=1)
def example_robot_data_path() -> typing.Optional[pathlib.Path]:  # noqa: UP045
    """The folder of the ``example-robot-data`` wheel's models (the one holding its
    package.xml), or None when the wheel is not installed (``pip install drake_coop[robots]``)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in dist.files or []:
        if str(f).endswith("share/example-robot-data/package.xml"):
            return pathlib.Path(str(dist.locate_file(f))).parent
    return None


def add_package_paths(package_map) -> None:
    """Makes ``package://drake_coop/...`` and, when installed, ``package://example-robot-data/...``
    resolve in a Drake PackageMap. (example-robot-data's package.xml names its package
    ``example_robot_descriptions`` while its URDFs say ``example-robot-data``: both names are
    added.)"""
    from drake_coop.resources import package_xml

    if not package_map.Contains("drake_coop"):
        package_map.AddPackageXml(str(package_xml()))
    erd = example_robot_data_path()
    if erd is not None:
        for name in ("example-robot-data", "example_robot_descriptions"):
            if not package_map.Contains(name):
                package_map.Add(name, str(erd))


def parse_directives(raw, where: str) -> list:
    """Drake model directives from loaded YAML data (a list of mappings), each checked against
    Drake's schema; an unknown key names ``where[i]``."""
    if raw is None:
        return []
    if not isinstance(raw, list):
        raise WorldError(f"{where}: expected a list of model directives, got {type(raw).__name__}")
    out = []
    for i, item in enumerate(raw):
        if not isinstance(item, dict) or len(item) != 1:
            raise WorldError(
                f"{where}[{i}]: expected one directive (add_model, add_weld, add_frame, "
                f"add_model_instance, add_directives, add_collision_filter_group), got {item!r}"
            )
        try:
            out.append(yaml_load_typed(schema=ModelDirective, data=yaml_dump(item)))
        except RuntimeError as err:
            raise WorldError(f"{where}[{i}]: {_one_line(err)}") from None
    return out


def _one_line(err) -> str:
    return " ".join(str(err).split())


def description_from_data(data: dict, *, where: str, base_dir=None, source="world"):
    """A :class:`WorldDescription` from loaded YAML data (keys: description, directives, arms,
    object, contacts); unknown keys and wrong types name ``where: key``."""
    data = dict(data)
    directives = parse_directives(data.pop("directives", None), f"{where}: directives")
    try:
        norm = normalize_schema(data, WorldDescription, "")
    except ConfigError as err:
        raise WorldError(f"{where}: {err}") from None
    desc = (
        yaml_load_typed(schema=WorldDescription, data=yaml_dump(norm))
        if norm
        else WorldDescription()
    )
    desc.directives = directives
    desc.base_dir = pathlib.Path(base_dir) if base_dir is not None else None
    desc.source = source
    return desc


def world_file_path(url_or_path: str, *, base_dir=None, where: str = "world.file"):
    """The file of a world file reference: a ``package://`` URL resolved with the project's
    package map, or a path (relative to ``base_dir``). Not checked for existence.

    Raises:
        WorldError: a URL that does not resolve.
    """
    from pydrake.multibody.parsing import PackageMap

    if "://" in url_or_path:
        pm = PackageMap()
        add_package_paths(pm)
        try:
            path = pathlib.Path(pm.ResolveUrl(url_or_path))
        except RuntimeError as err:
            raise WorldError(f"{where}: {_one_line(err)}") from None
    else:
        path = pathlib.Path(url_or_path)
        if not path.is_absolute() and base_dir is not None:
            path = pathlib.Path(base_dir) / path
    return path


def load_world_file(url_or_path: str, *, base_dir=None, where: str = "world.file"):
    """Loads a world file (``package://`` URL or path, relative to ``base_dir``).

    Raises:
        WorldError: the file does not exist, is not YAML, or has an unknown key (named).
    """
    path = world_file_path(url_or_path, base_dir=base_dir, where=where)
    if not path.is_file():
        raise WorldError(f"{where}: no world file at {str(path)!r}")
    from drake_coop._yaml_guard import read_yaml_file

    try:
        text = read_yaml_file(path)
    except ConfigError as err:
        raise WorldError(str(err)) from None
    try:
        data = yaml_load(data=text)
    except Exception as err:  # PyYAML's errors
        raise WorldError(f"{path}: not valid YAML: {_one_line(err)}") from None
    if not isinstance(data, dict):
        raise WorldError(f"{path}: expected a mapping (directives, arms, object, contacts)")
    return description_from_data(data, where=str(path), base_dir=path.parent, source=str(path))
