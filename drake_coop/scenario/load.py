"""Reading, writing and listing scenario files (Drake's YAML, a schema pass first)."""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclasses'
# types.

import dataclasses as dc
import typing

from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load, yaml_load_typed

from drake_coop._schema import normalize_schema
from drake_coop._yaml_guard import checked_yaml_text, read_yaml_file
from drake_coop.controllers import registry
from drake_coop.errors import ConfigError, DrakeCoopError, ScenarioError
from drake_coop.plant.world_description import parse_directives
from drake_coop.resources import diagrams_dir, scenario_path
from drake_coop.scenario.blocks import ControllerConfig
from drake_coop.scenario.document import Scenario

__all__ = [
    "dump_scenario",
    "list_scenarios",
    "load_scenario",
    "load_scenario_text",
]


# ------------------------------------------------------------------------------- schema pass


def _load_typed(schema, data):
    """``data`` (normalized by :func:`~drake_coop._schema.normalize_schema`) as a ``schema``
    instance, with Drake's ``yaml_load_typed`` (mappings are merged into the defaults)."""
    if not data:
        return schema()
    return yaml_load_typed(schema=schema, data=yaml_dump(data))


#: Blocks of the pre-registry scenario format that a migration message names.
_LEGACY_BLOCKS = {"distributed": "distributed_impedance"}


def _load_controller(raw) -> ControllerConfig:
    """The ``controller`` mapping: ``type`` plus one block named like it (see ControllerConfig)."""
    if raw is None:
        return ControllerConfig()
    if not isinstance(raw, dict):
        raise ConfigError(
            f"controller: expected a mapping with 'type' and its block, got {type(raw).__name__}"
        )
    kind = raw.get("type", "joint_pd")
    if not isinstance(kind, str):
        raise ConfigError(
            f"controller.type: expected a controller name {registry.available()}, got {kind!r}"
        )
    try:
        spec = registry.get(kind)
    except DrakeCoopError as err:
        raise ConfigError(str(err)) from None
    types = registry.available()
    for k in raw:
        if k in ("type", kind):
            continue
        if _LEGACY_BLOCKS.get(k) == kind:
            raise ConfigError(
                f"controller.{k}: the block of controller type '{kind}' is now named like the "
                "type; "
                f"rename 'controller.{k}' to 'controller.{kind}'"
            )
        if k in types or k in _LEGACY_BLOCKS:
            raise ConfigError(
                f"controller.{k}: only the chosen controller's block belongs here (type is "
                f"'{kind}'); remove 'controller.{k}' (older files listed every controller's block)"
            )
        raise ConfigError(f"controller.{k}: unknown key; valid keys here: ['type', '{kind}']")
    block = normalize_schema(raw.get(kind), spec.config_type, f"controller.{kind}")
    return ControllerConfig(
        kind, _load_typed(spec.config_type, block) if block else spec.default_config()
    )


def load_scenario_text(text: str, *, filename: str = "<string>", base_dir=None) -> Scenario:
    """Parses and validates a scenario from YAML text.

    Raises:
        ScenarioError: empty file, unknown key, wrong type or out-of-range value; the message
            starts with the file name and names the dotted key.
    """
    if not text.strip():
        raise ScenarioError(
            f"{filename}: empty scenario file; expected a mapping with at least 'world' and "
            f"'controller' (see diagrams/README.md)"
        )
    try:
        checked_yaml_text(text, filename)  # no aliases, duplicate keys or deep nesting
    except ConfigError as err:
        raise ScenarioError(str(err)) from None
    try:
        raw = yaml_load(data=text)
    except Exception as err:  # PyYAML's errors (Drake's YAML parser)
        raise ScenarioError(f"{filename}: not valid YAML: {err}") from None
    if raw is None:
        raise ScenarioError(
            f"{filename}: empty scenario file; expected a mapping with at least 'world' and "
            f"'controller' (see diagrams/README.md)"
        )
    if not isinstance(raw, dict):
        raise ScenarioError(
            f"{filename}: expected a mapping at the top level, got {type(raw).__name__}"
        )
    try:
        raw = dict(raw)
        controller = _load_controller(raw.pop("controller", None))
        directives = []
        world = raw.get("world")
        if isinstance(world, dict):
            world = raw["world"] = dict(world)
            directives = parse_directives(world.pop("directives", None), "world.directives")
            if isinstance(world.get("object"), str):  # a shorthand world's object by name
                world["object"] = {"name": world["object"]}
        scenario = _load_typed(Scenario, normalize_schema(raw, Scenario, ""))
        scenario.controller = controller
        scenario.world.directives = directives
        scenario.world.base_dir = base_dir
        scenario.source = filename
        scenario.validate()
    except ConfigError as err:
        raise ScenarioError(f"{filename}: {err}") from None
    except (RuntimeError, ValueError, TypeError, AssertionError) as err:
        raise ScenarioError(f"{filename}: {err}") from None
    return scenario


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as YAML text that :func:`load_scenario_text` reads back to an equal scenario."""
    data: dict[str, typing.Any] = {}
    for f in dc.fields(Scenario):
        value = getattr(scenario, f.name)
        if f.name == "controller":
            c = value
            data["controller"] = {"type": c.type, c.type: yaml_load(data=yaml_dump_typed(c.config))}
        elif f.name == "world":
            data[f.name] = yaml_load(data=yaml_dump_typed(value.with_absolute_paths()))
        elif dc.is_dataclass(value):
            data[f.name] = yaml_load(data=yaml_dump_typed(value))
        elif isinstance(value, list) and value and dc.is_dataclass(value[0]):
            data[f.name] = [yaml_load(data=yaml_dump_typed(v)) for v in value]
        elif f.name == "criteria":
            data[f.name] = {
                k: {n: getattr(v, n) for n in ("at_least", "at_most") if getattr(v, n) is not None}
                for k, v in value.items()
            }
        else:
            data[f.name] = value
    return yaml_dump(data)


def load_scenario(name_or_path: str) -> Scenario:
    """Loads ``diagrams/<name>.yaml`` or a scenario file path; see :func:`load_scenario_text`."""
    path = scenario_path(name_or_path)
    try:
        text = read_yaml_file(path)
    except ConfigError as err:
        raise ScenarioError(str(err)) from None
    scenario = load_scenario_text(text, filename=str(path), base_dir=path.parent)
    scenario.name = scenario.name or path.stem
    return scenario


def list_scenarios() -> list[tuple[str, str]]:
    """(name, description) of every scenario in ``diagrams/``, sorted by name."""
    out = []
    for path in sorted(diagrams_dir().glob("*.yaml")):
        try:
            out.append((path.stem, load_scenario(str(path)).description))
        except ScenarioError as err:
            out.append((path.stem, f"(invalid: {err})"))
    return out
