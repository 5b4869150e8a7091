"""Maps a scenario's ``controller.type`` to its
:class:`~drake_coop.controllers.spec.ControllerSpec`.

Every module of :mod:`drake_coop.controllers` other than ``spec`` and ``registry`` (and names
starting with ``_``) is a controller type named like the module; it is imported only when its
type is used. Adding a controller is adding such a module: nothing here or elsewhere changes.
A controller kept outside the package (a user's own, a notebook's) is added with
:func:`register`.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil

from drake_coop.errors import UnknownNameError

__all__ = ["available", "get", "register"]

#: Specs added by :func:`register`, by name.
_REGISTERED: dict = {}

_NOT_CONTROLLERS = frozenset({"spec", "registry"})


def available() -> list[str]:
    """The controller types, sorted (module names; nothing is imported)."""
    import drake_coop.controllers as package

    return sorted(
        {
            m.name
            for m in pkgutil.iter_modules(package.__path__)
            if not m.name.startswith("_") and m.name not in _NOT_CONTROLLERS
        }
        | set(_REGISTERED)
    )


@functools.cache
def get(name: str):
    """The spec of controller type ``name``.

    Raises:
        UnknownNameError: no such controller type (the message lists the valid ones).
    """
    from drake_coop.controllers.spec import ControllerSpec

    if isinstance(name, str) and name in _REGISTERED:
        return _REGISTERED[name]
    names = available()
    if not isinstance(name, str) or name not in names:
        raise UnknownNameError(f"controller.type: expected one of {names}, got {name!r}")
    module = importlib.import_module(f"drake_coop.controllers.{name}")
    spec = getattr(module, "SPEC", None)
    if not isinstance(spec, ControllerSpec) or spec.name != name:
        raise UnknownNameError(
            f"controller.type: module drake_coop.controllers.{name} defines no SPEC "
            f"(a ControllerSpec named {name!r})"
        )
    return spec


def register(spec) -> None:
    """Adds a controller type kept outside the package: scenarios may then name
    ``controller.type: <spec.name>`` with a ``controller.<spec.name>`` block of its
    ``config_type`` (docs tutorial "Add a controller type").

    Raises:
        ConfigError: ``spec`` is not a :class:`~drake_coop.controllers.spec.ControllerSpec`
            with a name and a config type, or its name is a shipped type or another
            registered spec's.
    """
    from drake_coop.controllers.spec import ControllerSpec
    from drake_coop.errors import ConfigError

    name = getattr(spec, "name", None)
    if not isinstance(spec, ControllerSpec) or not isinstance(name, str) or not name:
        raise ConfigError(f"register: expected a ControllerSpec with a name, got {spec!r}")
    if not isinstance(getattr(spec, "config_type", None), type):
        raise ConfigError(f"register: controller {name!r}: expected a config_type dataclass")
    if not name.isidentifier():
        raise ConfigError(
            f"register: expected a controller name usable as a YAML key, got {name!r}"
        )
    shipped = set(available()) - set(_REGISTERED)
    if name in shipped or (name in _REGISTERED and _REGISTERED[name] is not spec):
        raise ConfigError(f"register: controller type {name!r} exists already")
    _REGISTERED[name] = spec
    get.cache_clear()
