"""The schema pass of the YAML files (scenarios, world files): before Drake's ``yaml_load_typed``
reads a mapping into a dataclass, unknown keys, wrong types and non-finite numbers are refused
with the dotted key, and numbers are made floats where the schema says float."""

import dataclasses as dc
import typing

from drake_coop.errors import ConfigError, check_finite

__all__ = ["normalize_schema"]


def _strip_optional(tp):
    if typing.get_origin(tp) is typing.Union:
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0]
    return tp


def normalize_schema(data, schema, key: str):
    """Checks ``data`` against ``schema`` and returns it with numbers as floats where the schema
    says float: unknown keys, wrong types and non-finite numbers are refused with the dotted key."""
    schema = _strip_optional(schema)
    where = key or "<top>"
    if dc.is_dataclass(schema):
        if data is None:
            return {}
        if not isinstance(data, dict):
            raise ConfigError(f"{where}: expected a mapping, got {type(data).__name__}")
        hints = typing.get_type_hints(schema)
        fields = {f.name for f in dc.fields(schema)}
        out = {}
        for k, v in data.items():
            sub = f"{key}.{k}" if key else k
            if k not in fields:
                raise ConfigError(f"{sub}: unknown key; valid keys here: {sorted(fields)}")
            out[k] = normalize_schema(v, hints[k], sub)
        return out
    origin = typing.get_origin(schema)
    if origin is dict:
        if not isinstance(data, dict):
            raise ConfigError(f"{key}: expected a mapping, got {type(data).__name__} ({data!r})")
        kt, vt = typing.get_args(schema)
        return {
            normalize_schema(k, kt, f"{key} key"): normalize_schema(v, vt, f"{key}.{k}")
            for k, v in data.items()
        }
    if origin in (list, list):
        if not isinstance(data, list):
            raise ConfigError(f"{key}: expected a list, got {type(data).__name__} ({data!r})")
        (inner,) = typing.get_args(schema)
        return [normalize_schema(v, inner, f"{key}[{i}]") for i, v in enumerate(data)]
    if schema is float:
        value = data
        if isinstance(data, str):  # PyYAML (YAML 1.1) reads 1.0e5 as a string
            try:
                value = float(data)
            except ValueError:
                raise ConfigError(f"{key}: expected a number, got str ({data!r})") from None
        elif isinstance(data, bool) or not isinstance(data, (int, float)):
            raise ConfigError(f"{key}: expected a number, got {type(data).__name__} ({data!r})")
        return float(check_finite(key, value, None))
    if schema is int:
        if isinstance(data, bool) or not isinstance(data, int):
            raise ConfigError(f"{key}: expected an integer, got {type(data).__name__} ({data!r})")
    elif schema is bool:
        if not isinstance(data, bool):
            raise ConfigError(f"{key}: expected true/false, got {type(data).__name__} ({data!r})")
    elif schema is str:
        if not isinstance(data, str):
            raise ConfigError(f"{key}: expected a string, got {type(data).__name__} ({data!r})")
    return data


def check_types(obj, where: str) -> None:
    """Checks a dataclass instance built in Python (not read from YAML) against its type hints:
    a float field holds a real number (not a bool or a string), an int an integer, a list or
    dict its element type, an Optional may be None, nested dataclasses recursively. Run at the
    start of a config's ``validate`` so that ``config.kp = "400"`` is refused naming the field
    instead of failing deep inside the checks of its value.

    Raises:
        ArgumentTypeError: ``where.field: expected ..., got ...``.
    """
    if not dc.is_dataclass(obj):
        return
    hints = typing.get_type_hints(type(obj))
    for f in dc.fields(obj):
        if f.name in hints:
            _check_type(getattr(obj, f.name), hints[f.name], f"{where}.{f.name}")


def _check_type(value, tp, where: str) -> None:
    import numbers

    from drake_coop.errors import ArgumentTypeError

    def refuse(expected: str):
        raise ArgumentTypeError(
            f"{where}: expected {expected}, got {type(value).__name__} ({value!r})"
        )

    if typing.get_origin(tp) is typing.Union:
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return
        if len(args) != 1:
            return  # a union of several types: left to the field's own check
        tp = args[0]
    origin = typing.get_origin(tp)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            refuse("a number")
    elif tp is int:
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            refuse("an integer")
    elif tp is str:
        if not isinstance(value, str):
            refuse("a string")
    elif tp is bool:
        if not isinstance(value, bool):
            refuse("true or false")
    elif origin is list:
        import numpy as np

        if not isinstance(value, (list, tuple, np.ndarray)):
            refuse("a list")
        (inner,) = typing.get_args(tp) or (typing.Any,)
        for i, v in enumerate(value):
            _check_type(v, inner, f"{where}[{i}]")
    elif origin is dict:
        if not isinstance(value, dict):
            refuse("a mapping")
        _, inner = typing.get_args(tp) or (typing.Any, typing.Any)
        for k, v in value.items():
            _check_type(v, inner, f"{where}.{k}")
    elif dc.is_dataclass(tp):
        if not dc.is_dataclass(value):
            refuse(f"a {getattr(tp, '__name__', tp)}")
        check_types(value, where)
