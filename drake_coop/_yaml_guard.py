"""The checks every YAML file drake-coop reads passes first (scenarios, world files, sweep
specs): a size bound, UTF-8 text, no anchors or aliases, no duplicate keys, a nesting bound.

YAML's aliases let a few hundred bytes expand to gigabytes (a "billion laughs"); duplicate keys
are accepted by YAML loaders, the last one silently winning; deep nesting ends in a
RecursionError. The check walks PyYAML's event stream, which needs no recursion and builds no
objects, so a hostile file is refused in milliseconds with one line naming the file, the line
and what was found.
"""

from __future__ import annotations

import pathlib

from drake_coop.errors import ConfigError

__all__ = ["MAX_DEPTH", "MAX_FILE_BYTES", "checked_yaml_text", "read_yaml_file"]

#: The largest YAML file accepted [bytes] (the shipped files are a few kB).
MAX_FILE_BYTES = 2_000_000
#: The deepest nesting of mappings and sequences accepted.
MAX_DEPTH = 32


def read_yaml_file(path, where: str | None = None) -> str:
    """The text of a YAML file after :func:`checked_yaml_text`.

    Raises:
        ConfigError: the file is missing, unreadable, too large, not UTF-8, or fails the checks
            of :func:`checked_yaml_text`; the message names the file.
    """
    p = pathlib.Path(path)
    name = where or str(p)
    try:
        size = p.stat().st_size
    except OSError as err:
        raise ConfigError(f"{name}: cannot read the file ({err.strerror})") from None
    if size > MAX_FILE_BYTES:
        raise ConfigError(
            f"{name}: {size} bytes, larger than the {MAX_FILE_BYTES} a scenario, world or sweep "
            "file may have"
        )
    try:
        data = p.read_bytes()
    except OSError as err:
        raise ConfigError(f"{name}: cannot read the file ({err.strerror})") from None
    return checked_yaml_text(_decode(data, name), name)


def _decode(data: bytes, name: str) -> str:
    for bom, enc in (
        (b"\xff\xfe\x00\x00", "UTF-32"),
        (b"\x00\x00\xfe\xff", "UTF-32"),
        (b"\xff\xfe", "UTF-16"),
        (b"\xfe\xff", "UTF-16"),
    ):
        if data.startswith(bom):
            raise ConfigError(f"{name}: the file is {enc} text; expected UTF-8 (save it as UTF-8)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise ConfigError(
            f"{name}: not UTF-8 text (byte {data[err.start]:#04x} at line {line}); expected a "
            "UTF-8 YAML file"
        ) from None
    return text.removeprefix("\ufeff")


def checked_yaml_text(text: str, name: str) -> str:
    """``text`` unchanged once it passes the checks (module docstring).

    Raises:
        ConfigError: an anchor or alias, a duplicate key (both lines named), nesting deeper
            than :data:`MAX_DEPTH`, a text larger than :data:`MAX_FILE_BYTES`, or YAML that does
            not parse (PyYAML's message, first line).
    """
    import yaml

    if len(text) > MAX_FILE_BYTES:
        raise ConfigError(f"{name}: larger than the {MAX_FILE_BYTES} bytes a file may have")
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    stack: list[dict] = []  # per open collection: kind, key lines, whether a key comes next
    try:
        for ev in yaml.parse(text, Loader=loader):
            line = ev.start_mark.line + 1 if ev.start_mark is not None else 0
            anchor = getattr(ev, "anchor", None)
            if isinstance(ev, yaml.AliasEvent) or anchor is not None:
                raise ConfigError(
                    f"{name}: line {line}: YAML anchors and aliases (&, *) are not accepted; "
                    "write the values out"
                )
            if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                _take_slot(stack)
                if len(stack) >= MAX_DEPTH:
                    raise ConfigError(f"{name}: line {line}: nested deeper than {MAX_DEPTH} levels")
                kind = "map" if isinstance(ev, yaml.MappingStartEvent) else "seq"
                stack.append({"kind": kind, "keys": {}, "key_next": True})
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                stack.pop()
            elif isinstance(ev, yaml.ScalarEvent):
                top = stack[-1] if stack else None
                if top is not None and top["kind"] == "map" and top["key_next"]:
                    first = top["keys"].get(ev.value)
                    if first is not None:
                        raise ConfigError(
                            f"{name}: line {line}: duplicate key '{ev.value}' (first at line "
                            f"{first}); each key may appear once"
                        )
                    top["keys"][ev.value] = line
                _take_slot(stack)
    except yaml.YAMLError as err:
        first = " ".join(str(err).split("\n")[0].split())
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{name}: not valid YAML{where}: {first}") from None
    return text


def _take_slot(stack: list[dict]) -> None:
    """A node was read: the innermost mapping goes from key to value or back."""
    if stack and stack[-1]["kind"] == "map":
        stack[-1]["key_next"] = not stack[-1]["key_next"]
