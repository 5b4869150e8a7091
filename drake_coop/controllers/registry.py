"""Maps a scenario's ``controller.type`` to its
:class:`~drake_coop.controllers.spec.ControllerSpec`.

Every module of :mod:`drake_coop.controllers` other than ``spec`` and ``registry`` (and names
starting with ``_``) is a controller type named like the module; it is imported only when its
type is used. Adding a controller is adding such a module: nothing here or elsewhere changes.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil

from drake_coop.errors import UnknownNameError

__all__ = ["available", "get"]

_NOT_CONTROLLERS = frozenset({"spec", "registry"})


def available() -> list[str]:
    """The controller types, sorted (module names; nothing is imported)."""
    import drake_coop.controllers as package

    return sorted(
        m.name
        for m in pkgutil.iter_modules(package.__path__)
        if not m.name.startswith("_") and m.name not in _NOT_CONTROLLERS
    )


@functools.cache
def get(name: str):
    """The spec of controller type ``name``.

    Raises:
        UnknownNameError: no such controller type (the message lists the valid ones).
    """
    from drake_coop.controllers.spec import ControllerSpec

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
