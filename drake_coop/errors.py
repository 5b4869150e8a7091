"""The single exception tree of drake_coop.

Every error raised on purpose by drake_coop derives from :class:`DrakeCoopError` and from the
built-in exception a caller would expect (``ValueError`` for bad values, ``TypeError`` for bad
types, ``RuntimeError`` for a failed simulation), so both ``except DrakeCoopError`` and
``except ValueError`` work. Messages name the argument, what was expected and what arrived.
"""

from __future__ import annotations

__all__ = [
    "check_finite",
    "DrakeCoopError",
    "ShapeError",
    "NonFiniteError",
    "RankDeficiencyError",
    "NotPositiveDefiniteError",
    "GeometryError",
    "UnknownNameError",
    "ConfigError",
    "ScenarioError",
    "WorldError",
    "WiringError",
    "ArgumentTypeError",
    "SimulationError",
    "SafetyStop",
    "DivergenceError",
    "SensorFault",
    "TimedOut",
    "Interrupted",
    "EXIT_CODES",
    "exit_code",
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


class WorldError(ConfigError):
    """A world (directives, arms, object, contacts) is malformed or cannot be built: names the
    file or key, what was expected and what arrived (an unknown frame lists the valid ones)."""


class WiringError(ConfigError):
    """Two ports cannot be connected: the input is already connected (a controller added twice
    to one builder), or the sizes or kinds of value differ. Names both ports and systems."""


class ArgumentTypeError(DrakeCoopError, TypeError):
    """An argument has the wrong type."""


class SimulationError(DrakeCoopError, RuntimeError):
    """A simulation failed (Drake's C++ failures arrive as SystemExit and are re-raised as this).

    Attributes:
        signals: the signals logged up to the failure (set by the runner), or None.
        result: the run's metrics dict (set by the runner once written), or None.
    """

    signals: dict | None = None
    result: dict | None = None


class SafetyStop(SimulationError):
    """The run guard stopped a simulation: a monitored quantity left its bound.

    Attributes:
        quantity: what was violated (e.g. "internal_force_error_N", "contact_tension_N").
        value: its value, bound: the bound it crossed (None for a non-finite value).
        time_s: simulated time of the violation [s].
        where: the contact, joint, port or system it concerns ("" when global).
        status: the run's status word in metrics.json ("safety_stop").
    """

    status = "safety_stop"

    def __init__(
        self, message: str, *, quantity: str = "", value=None, bound=None, time_s=None, where=""
    ):
        super().__init__(message)
        self.quantity, self.value, self.bound = quantity, value, bound
        self.time_s, self.where = time_s, where

    def record(self) -> dict:
        """The stop as the ``stop`` entry of metrics.json."""
        return {
            "status": self.status,
            "kind": type(self).__name__,
            "quantity": self.quantity,
            "value": self.value,
            "bound": self.bound,
            "time_s": self.time_s,
            "where": self.where,
            "message": str(self),
        }


class DivergenceError(SafetyStop):
    """The simulation diverged: a non-finite state, input or output (or Drake's own finiteness
    checks failed), at ``time_s``."""

    status = "diverged"


class SensorFault(SafetyStop):
    """A controller input (a sensor signal) was non-finite, stale or inconsistent, and the
    scenario's fault policy says stop (``safety.on_sensor_fault: stop``)."""

    status = "safety_stop"


class TimedOut(SafetyStop):
    """The run's wall time exceeded its bound for the simulated time reached
    (``simulation.max_wall_time_ratio`` and ``simulation.wall_time_grace_s``): the simulation
    was crawling (an absurdly stiff loop, a tiny step) instead of hanging the tool."""

    status = "timed_out"


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM ended a run or a sweep (:mod:`drake_coop._interrupt`).

    It derives from KeyboardInterrupt, not from :class:`DrakeCoopError`, on purpose: an
    interruption is not an error, and no ``except Exception`` (a sweep turning a worker's
    failure into a row, a best-effort cleanup) may swallow it.

    Attributes:
        signum: the signal (2 SIGINT, 15 SIGTERM). status: "interrupted".
        time_s: the simulated time reached (a run), or None.
        signals: the signals logged up to the interruption (set by the runner), or None.
        result: the run's metrics dict once written, or None.
    """

    status = "interrupted"

    def __init__(self, message: str = "interrupted", *, signum: int = 2, time_s=None):
        super().__init__(message)
        self.signum, self.time_s = signum, time_s
        self.signals: dict | None = None
        self.result: dict | None = None

    @property
    def exit_code(self) -> int:
        """128 + the signal number: 130 for SIGINT, 143 for SIGTERM (the shell's convention)."""
        return 128 + int(self.signum)

    def record(self) -> dict:
        """The interruption as the ``stop`` entry of metrics.json."""
        import signal

        return {
            "status": self.status,
            "kind": type(self).__name__,
            "signal": signal.Signals(self.signum).name,
            "time_s": self.time_s,
            "message": str(self),
        }


#: ``drake-coop`` exit codes: 0 the run completed (or the command succeeded); an interrupted run
#: or sweep exits 128 + the signal (130 SIGINT, 143 SIGTERM).
EXIT_CODES = {
    "completed": 0,
    "internal_error": 1,
    "bad_input": 2,
    "safety_stop": 3,
    "diverged": 4,
    "timed_out": 5,
    "interrupted_sigint": 130,
    "interrupted_sigterm": 143,
}


def exit_code(err: BaseException) -> int:
    """The documented exit code for an error (see :data:`EXIT_CODES`)."""
    if isinstance(err, Interrupted):
        return err.exit_code
    if isinstance(err, KeyboardInterrupt):
        return EXIT_CODES["interrupted_sigint"]
    if isinstance(err, DivergenceError):
        return EXIT_CODES["diverged"]
    if isinstance(err, TimedOut):
        return EXIT_CODES["timed_out"]
    if isinstance(err, SafetyStop):
        return EXIT_CODES["safety_stop"]
    if isinstance(err, SimulationError):
        return EXIT_CODES["internal_error"]
    if isinstance(err, DrakeCoopError):
        return EXIT_CODES["bad_input"]
    return EXIT_CODES["internal_error"]


def check_finite(
    key: str,
    value,
    low: float | None = 0.0,
    *,
    strict: bool = False,
    unit: str = "",
    error: type[DrakeCoopError] = ConfigError,
):
    """``value`` if it is a finite number ≥ ``low`` (> ``low`` when ``strict``; any finite
    number when ``low`` is None), else ``error`` (ConfigError by default) with the one message
    every range check gives: ``<key>: expected a finite value >= <low> [<unit>], got <value>``,
    or ``<key>: expected a finite number, got <value>`` without a bound (``key`` names the
    file's key or the argument)."""
    import math

    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and low is not None and not (value > low if strict else value >= low):
        ok = False
    if not ok:
        where = f" [{unit}]" if unit else ""
        if low is None:
            raise error(f"{key}: expected a finite number{where}, got {value!r}")
        raise error(
            f"{key}: expected a finite value {'>' if strict else '>='} {low:g}{where}, "
            f"got {value!r}"
        )
    return value
