"""Old import paths kept for compatibility after a module was split: a module-level
``__getattr__`` (PEP 562) that finds a moved name in its new module and warns."""

from __future__ import annotations

import importlib
import warnings

__all__ = ["moved_names"]


def moved_names(module: str, moved: dict[str, str]):
    """The ``__getattr__`` of ``module`` for the names in ``moved`` ({name: new module}):
    ``from <module> import <name>`` still works and raises a DeprecationWarning naming the new
    path; any other missing name is an AttributeError."""

    def __getattr__(name: str):
        if name not in moved:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        warnings.warn(
            f"{module}.{name} moved to {moved[name]}.{name}; import it from there",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(moved[name]), name)

    return __getattr__
