"""The single exception tree of drake_coop.

Every error raised on purpose by drake_coop derives from :class:`DrakeCoopError` and from the
built-in exception a caller would expect (``ValueError`` for bad values, ``TypeError`` for bad
types, ``RuntimeError`` for a failed simulation), so both ``except DrakeCoopError`` and
``except ValueError`` work. Messages name the argument, what was expected and what arrived.
"""

from __future__ import annotations

__all__ = [
    "DrakeCoopError",
    "ShapeError",
    "NonFiniteError",
    "RankDeficiencyError",
    "NotPositiveDefiniteError",
    "GeometryError",
    "UnknownNameError",
    "ConfigError",
    "ScenarioError",
    "ArgumentTypeError",
    "SimulationError",
]


class DrakeCoopError(Exception):
    """Base class of every error raised on purpose by drake_coop."""


class ShapeError(DrakeCoopError, ValueError):
    """An array argument has the wrong shape."""


class NonFiniteError(DrakeCoopError, ValueError):
    """An array argument contains NaN or infinity."""


class RankDeficiencyError(DrakeCoopError, ValueError):
    """A matrix that must have full (row/column) rank does not.

    Attributes:
        rank: the numerical rank found.
        expected: the rank required.
    """

    def __init__(self, message: str, *, rank: int | None = None, expected: int | None = None):
        super().__init__(message)
        self.rank = rank
        self.expected = expected


class NotPositiveDefiniteError(DrakeCoopError, ValueError):
    """A matrix that must be symmetric positive (semi-)definite is not."""


class GeometryError(DrakeCoopError, ValueError):
    """A grasp geometry is degenerate (e.g. collinear finger contacts)."""


class UnknownNameError(DrakeCoopError, ValueError):
    """A name (task, grasp type, scenario, frame, ...) is not one of the valid names."""


class ConfigError(DrakeCoopError, ValueError):
    """A gain or configuration value is out of range or inconsistent."""


class ScenarioError(ConfigError):
    """A scenario file is malformed: names the file, the key and the reason."""


class ArgumentTypeError(DrakeCoopError, TypeError):
    """An argument has the wrong type."""


class SimulationError(DrakeCoopError, RuntimeError):
    """A simulation failed (Drake's C++ failures arrive as SystemExit and are re-raised as this)."""
