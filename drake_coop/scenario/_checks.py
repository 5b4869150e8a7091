"""Shared value checks and choices of the scenario's blocks."""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclasses'
# types.

from drake_coop.errors import ConfigError, check_finite

__all__ = [
    "FINGER_OBJECT_NAMES",
    "FIXED_STEP_INTEGRATORS",
    "INTEGRATORS",
]


FINGER_OBJECT_NAMES = ("sphere", "box")
INTEGRATORS = (
    "radau3",
    "radau1",
    "implicit_euler",
    "runge_kutta3",
    "runge_kutta5",
    "bogacki_shampine3",
    "velocity_implicit_euler",
    "runge_kutta2",
    "semi_explicit_euler",
)
#: Fixed-step schemes (no error control; ``accuracy`` is ignored).
FIXED_STEP_INTEGRATORS = ("runge_kutta2", "semi_explicit_euler")


def _positive(where, name, v, *, allow_zero=False):
    check_finite(f"{where}.{name}", v, strict=not allow_zero)


def _choice(where, name, v, choices):
    if v not in choices:
        raise ConfigError(f"{where}.{name}: expected one of {list(choices)}, got {v!r}")
