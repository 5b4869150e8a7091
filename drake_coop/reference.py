"""Reference pages generated from the code: the scenario schema, the command line and the
keys of metrics.json.

* :func:`schema_fields` walks the scenario's dataclasses (:class:`drake_coop.scenario.Scenario`
  and every controller type's ``config_type``) and returns one :class:`SchemaField` per key:
  its dotted key, type, default and the meaning its class's docstring gives under
  ``Attributes:`` (units in brackets, as the docstrings write them).
* :func:`scenario_rst` and :func:`cli_rst` render them (and ``drake-coop``'s argparse parser)
  as reStructuredText; ``docs/conf.py`` writes them into ``docs/reference/`` at every build,
  so the pages cannot drift from the code.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import inspect
import re
import typing

__all__ = [
    "SchemaField",
    "attribute_docs",
    "cli_rst",
    "controller_diagrams",
    "diagrams_rst",
    "metrics_rst",
    "schema_fields",
    "scenario_rst",
]

_ATTR = re.compile(r"^(?P<names>[A-Za-z_][\w]*(?:\s*,\s*[A-Za-z_][\w]*)*)\s*:\s*(?P<text>.*)$")


@dc.dataclass
class SchemaField:
    """One key of the scenario schema.

    Attributes:
        key: the dotted key (``controller.object_impedance.object_damping``; ``[]`` marks a
            list's entries, ``{}`` a mapping's values).
        type: its type as the schema reads it.
        default: its default (repr), or "" for a nested block.
        doc: its meaning from the owning class's ``Attributes:`` section ("" if undocumented).
        owner: the dataclass it belongs to.
    """

    key: str
    type: str
    default: str
    doc: str
    owner: str


def attribute_docs(cls) -> dict[str, str]:
    """{attribute name: its text} of a class docstring's ``Attributes:`` section (Google style;
    ``a, b: text`` documents both), a base class's for what the class inherits."""
    out: dict[str, str] = {}
    for base in reversed(cls.__mro__):
        if base is not object and "__doc__" in vars(base):
            out.update(_own_attribute_docs(base))
    return out


def _own_attribute_docs(cls) -> dict[str, str]:
    doc = vars(cls).get("__doc__") or ""
    doc = inspect.cleandoc(doc)
    lines = doc.splitlines()
    out: dict[str, str] = {}
    try:
        start = next(i for i, ln in enumerate(lines) if ln.strip() == "Attributes:")
    except StopIteration:
        return out
    indent = None
    current: list[str] = []
    for ln in lines[start + 1 :]:
        if not ln.strip():
            continue
        width = len(ln) - len(ln.lstrip())
        if indent is None:
            indent = width
        if width < indent:
            break  # the section ended
        m = _ATTR.match(ln.strip()) if width == indent else None
        if m:
            current = [n.strip() for n in m.group("names").split(",")]
            for n in current:
                out[n] = m.group("text").strip()
        elif current:
            for n in current:
                out[n] = f"{out[n]} {ln.strip()}".strip()
    return out


def _type_name(tp) -> str:
    origin = typing.get_origin(tp)
    args = tuple(a for a in typing.get_args(tp) if a is not type(None))
    if origin is typing.Union:
        return (
            f"{_type_name(args[0])} or null"
            if len(args) == 1
            else " | ".join(map(_type_name, args))
        )
    if origin in (list, tuple):
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return f"mapping of {_type_name(args[1])}" if args else "mapping"
    return getattr(tp, "__name__", str(tp))


def _default(f) -> str:
    if f.default is not dc.MISSING:
        return repr(f.default)
    if f.default_factory is not dc.MISSING:
        value = f.default_factory()
        return "" if dc.is_dataclass(value) else repr(value)
    return ""


def _inner(tp):
    """The dataclass a field's type holds (itself, a list's entry, a mapping's value), and the
    key suffix that reaches it."""
    origin = typing.get_origin(tp)
    if origin is typing.Union:
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return _inner(args[0]) if len(args) == 1 else (None, "")
    if origin in (list, tuple):
        args = typing.get_args(tp)
        cls, suffix = _inner(args[0]) if args else (None, "")
        return cls, "[]" + suffix
    if origin is dict:
        args = typing.get_args(tp)
        cls, suffix = _inner(args[1]) if args else (None, "")
        return cls, "{}" + suffix
    return (tp, "") if dc.is_dataclass(tp) else (None, "")


def _walk(cls, prefix: str, out: list, seen: tuple) -> None:
    docs = attribute_docs(cls)
    hints = typing.get_type_hints(cls)
    for f in dc.fields(cls):
        if f.name == "name" and cls.__name__ == "Scenario":
            continue  # set from the file's name, not a key
        key = f"{prefix}{f.name}"
        tp = hints[f.name]
        if f.name == "controller" and cls.__name__ == "Scenario":
            _controllers(key, docs.get(f.name, ""), out, seen)
            continue
        inner, suffix = _inner(tp)
        out.append(
            SchemaField(key, _type_name(tp), _default(f), docs.get(f.name, ""), cls.__name__)
        )
        if inner is not None and inner not in seen:
            _walk(inner, f"{key}{suffix}.", out, (*seen, inner))


def _controllers(key: str, doc: str, out: list, seen: tuple) -> None:
    from drake_coop.controllers import registry

    out.append(
        SchemaField(
            f"{key}.type",
            "str",
            repr("joint_pd"),
            "the controller type: one of " + ", ".join(f"``{n}``" for n in registry.available()),
            "ControllerConfig",
        )
    )
    for name in registry.available():
        spec = registry.get(name)
        cls = spec.config_type
        out.append(
            SchemaField(f"{key}.{name}", cls.__name__, "", spec.description, "ControllerConfig")
        )
        _walk(cls, f"{key}.{name}.", out, (*seen, cls))


def schema_fields() -> list[SchemaField]:
    """Every key of the scenario schema, in the classes' order."""
    from drake_coop.scenario import Scenario

    out: list[SchemaField] = []
    _walk(Scenario, "", out, (Scenario,))
    return out


def _rst_text(s: str) -> str:
    return s.replace("|", "\\|").replace("*", "\\*") if "``" not in s else s.replace("|", "\\|")


def scenario_rst() -> str:
    """The scenario schema page (reStructuredText)."""
    lines = [
        "Scenario file reference",
        "=======================",
        "",
        "Every key a scenario file may hold, generated from the configuration dataclasses",
        "(:mod:`drake_coop.scenario` and each controller type's ``config_type``): type, default",
        "and meaning (units in brackets). A key's block is given as a YAML mapping; ``[]`` marks",
        "the entries of a list, ``{}`` the values of a mapping. Unknown keys are refused by name.",
        "",
    ]
    section = None
    for f in schema_fields():
        top = (
            f.key.split(".")[0]
            if not f.key.startswith("controller.")
            else ".".join(f.key.split(".")[:2])
        )
        if top != section:
            section = top
            lines += ["", f"``{top}``", "-" * (len(top) + 4), ""]
        lines += [
            f"``{f.key}``",
            f"   *{_rst_text(f.type)}*"
            + (f", default ``{f.default}``" if f.default else "")
            + (f" — {_rst_text(f.doc)}" if f.doc else ""),
            "",
        ]
    return "\n".join(lines) + "\n"


def _parser_rst(parser: argparse.ArgumentParser, title: str, level: str) -> list[str]:
    lines = [title, level * len(title), ""]
    if parser.description:
        lines += [parser.description, ""]
    lines += ["::", "", *("   " + ln for ln in parser.format_usage().strip().splitlines()), ""]
    for action in parser._actions:  # argparse has no public iterator of its arguments
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        names = ", ".join(action.option_strings) or action.dest
        meta = "" if action.nargs == 0 else f" {action.metavar or action.dest.upper()}"
        if not action.option_strings:
            meta = ""
        help_text = (action.help or "").replace("%(default)s", str(action.default))
        default = (
            f" (default: ``{action.default}``)"
            if action.default not in (None, False, argparse.SUPPRESS) and "default" not in help_text
            else ""
        )
        lines += [f"``{names}{meta}``", f"   {_rst_text(help_text)}{default}", ""]
    return lines


def cli_rst() -> str:
    """The command-line reference page (reStructuredText), from ``drake-coop``'s parser."""
    from drake_coop.cli import build_parser

    parser = build_parser()
    lines = ["Command-line reference", "======================", ""]
    if parser.description:
        lines += [parser.description, ""]
    if parser.epilog:
        lines += [parser.epilog, ""]
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {a.dest: a.help for a in sub._choices_actions}
    for name, p in sub.choices.items():
        p.description = p.description or helps.get(name)
        lines += _parser_rst(p, f"drake-coop {name}", "-")
    return "\n".join(lines) + "\n"


def metrics_rst() -> str:
    """The metrics.json reference page (reStructuredText), from
    :data:`drake_coop.runner.metrics_keys.METRICS` and ``BLOCKS``."""
    from drake_coop.runner.metrics_keys import BLOCKS, METRICS

    lines = [
        "metrics.json reference",
        "======================",
        "",
        "Every key a run, an LCM session or a live session writes into ``metrics.json``; the",
        "suite fails when a shipped scenario writes a key this page lacks",
        "(``tests/test_metrics_keys.py``). Units are in the key's suffix; ``null`` is a value",
        "that could not be computed, and ``metrics_notes`` says why.",
        "",
    ]
    for title, table in (("Top-level keys", METRICS), ("Inside the blocks", BLOCKS)):
        lines += [title, "-" * len(title), ""]
        for key in sorted(table):
            lines += [f"``{key}``", f"   {_rst_text(table[key])}", ""]
    return "\n".join(lines) + "\n"


def controller_diagrams() -> list[tuple[str, str, str]]:
    """One shipped scenario per controller type, its run diagram drawn by Drake
    (``GetGraphvizString``, one level deep): [(controller type, scenario name, dot source)],
    by type. The diagrams are the ones a run builds (plant, sensor, safety layer, controller,
    references, loggers), not drawings of them. Per type the first scenario (by name) whose
    world builds here is drawn (a world from an extra that is not installed is skipped)."""
    from drake_coop.errors import DrakeCoopError
    from drake_coop.runner import build
    from drake_coop.scenario import list_scenarios, load_scenario

    by_type: dict[str, list[str]] = {}
    for name, _ in list_scenarios():
        try:
            kind = load_scenario(name).controller.type
        except DrakeCoopError:
            continue
        by_type.setdefault(kind, []).append(name)
    out = []
    for kind in sorted(by_type):
        for name in by_type[kind]:
            try:
                built = build(load_scenario(name))
            except DrakeCoopError:
                continue
            out.append((kind, name, built.diagram.GetGraphvizString(max_depth=1)))
            break
    return out


def diagrams_rst(names: list[tuple[str, str]]) -> str:
    """The page of the controllers' diagrams: ``names`` [(controller type, scenario name)],
    each drawn from ``diagrams/<type>.dot`` next to the page."""
    lines = [
        "The controllers' Drake diagrams",
        "===============================",
        "",
        "Each controller type in the diagram a shipped scenario of that type builds, drawn by",
        "Drake's ``GetGraphvizString`` at every documentation build: the plant and scene graph,",
        "the grasp-force sensor, the safety layer (validator, run guard, consistency monitor),",
        "the controller's systems with their ports, its reference sources and the loggers.",
        "A run's fast paths show: the sampled object-impedance controller runs the safety layer",
        "in its own tick, the distributed controllers run theirs in ``CheckedGraspForces`` and",
        "tick both arms and the planner as one system (``one_system``; set it to false for the",
        "paper's one system per arm and the planner).",
        "",
    ]
    for kind, scenario in names:
        title = f"{kind} ({scenario})"
        lines += [title, "-" * len(title), "", f".. graphviz:: diagrams/{kind}.dot", ""]
    return "\n".join(lines) + "\n"
