"""Range checks that keep a scenario's work bounded (issue "nothing hangs"): every number of a
scenario's dataclass tree, by the kind its key names, is checked at load, so an absurd value is
refused naming its key and the bound instead of hanging the tool or asking for terabytes.

=================  ==========================================  ===============================
kind               keys (the last part of the dotted key)      bound
=================  ==========================================  ===============================
period / step      ``*period*``, ``max_step``, ``time_step``   0 (continuous) or
                                                               >= :data:`MIN_PERIOD_S`, and
                                                               duration / period <=
                                                               :data:`MAX_EVENTS`
                                                               (:data:`MAX_LOG_SAMPLES` for
                                                               ``log_period``)
rate               ``*rate`` (not ``*_ratio``), ``*_hz``       <= 1 / MIN_PERIOD_S and
                                                               rate x duration <= MAX_EVENTS
duration           ``*duration*``                              0 or >= :data:`MIN_DURATION_S`
time               a period, duration, ``*_s``, ``*time*``     <= :data:`MAX_TIME_S`
gain               ``kp kd ki``, ``*stiffness* *damping*       ``|v| <=`` :data:`MAX_GAIN`
                   *gain* *mass* *inertia*``
count              an integer (``*ticks``, ``index``, ...)     ``|v| <=`` :data:`MAX_COUNT`
seed               ``seed``                                    0 <= v < 2**32
anything else      every other number                          ``|v| <=`` :data:`MAX_MAGNITUDE`
=================  ==========================================  ===============================

The bounds are far outside any physical use (a 1e9 N/m contact is stiffer than steel on a
1 mm² patch; 1e7 events per run is three hours of a 1 kHz loop); they only catch values that
cannot be meant. Pure Python, no Drake.
"""

from __future__ import annotations

import dataclasses as dc
import re

from drake_coop.errors import ConfigError, check_finite

__all__ = ["MAX_EVENTS", "MAX_GAIN", "MAX_LOG_SAMPLES", "check_bounds"]

#: The shortest period or step [s] (1 MHz).
MIN_PERIOD_S = 1e-6
#: The shortest non-zero duration (a segment, a ramp, a spike, the run) [s].
MIN_DURATION_S = 1e-4
#: The longest time anywhere in a scenario [s] (about 11.6 days).
MAX_TIME_S = 1e6
#: The most events of one periodic source in one run (duration / period).
MAX_EVENTS = 10_000_000
#: The most logged samples in one run (duration / log_period).
MAX_LOG_SAMPLES = 1_000_000
#: The largest gain, stiffness, damping, mass or inertia [SI].
MAX_GAIN = 1e9
#: The largest integer count.
MAX_COUNT = 10_000_000
#: The largest magnitude of any other number.
MAX_MAGNITUDE = 1e12

_GAIN = re.compile(r"^(kp|kd|ki)$|stiffness|damping|gain|mass|inertia|_kp$|_ki$|_kd$")
_PERIOD = re.compile(r"period|^max_step$|^time_step$")
_DURATION = re.compile(r"duration")
_RATE = re.compile(r"(^|_)rate$|_hz$")
_TIME = re.compile(r"_s$|time|^pause$")
#: Keys that look like a kind but are not (ratios, fractions, limits in other units).
_NOT_GAIN = {"brake_damping_ratio", "pinv_damping"}


def check_bounds(scenario, duration: float | None = None, *, events_only: bool = False) -> None:
    """Checks every number of ``scenario`` (see the module docstring).

    Args:
        duration: the simulated time the events are counted over (default the scenario's).
        events_only: only the bounds that depend on the duration (periods, rates): for a
            duration override of a scenario that was checked when it was loaded.

    Raises:
        ConfigError: ``key: value ... the bound`` for the first value out of its bound.
    """
    d = float(duration if duration is not None else scenario.simulation.duration)
    config = getattr(scenario.controller, "config", None)
    numbers = list(_numbers(scenario, ""))
    if config is not None:
        numbers += list(_numbers(config, f"controller.{scenario.controller.type}"))
    for key, field, value in numbers:
        if events_only and not (_PERIOD.search(field) or _RATE.search(field)):
            continue
        _check(key, field, value, d)


def _numbers(obj, path, field=""):
    """(dotted key, the field holding it, number) for every int/float in a dataclass tree;
    entries of a dict or list field belong to that field (``joint_stiffness.q1`` is a
    stiffness)."""
    if dc.is_dataclass(obj) and not isinstance(obj, type):
        for f in dc.fields(obj):
            if f.name in ("directives", "controller"):  # Drake's own; the controller: below
                continue
            key = f"{path}.{f.name}" if path else f.name
            yield from _numbers(getattr(obj, f.name), key, f.name)
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _numbers(v, f"{path}.{k}", field)
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            yield from _numbers(v, f"{path}[{i}]", field)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield path, field, obj


def _check(key: str, name: str, v, duration: float) -> None:
    if isinstance(v, float):
        check_finite(key, v, None)
    if name == "seed":
        if not (isinstance(v, int) and 0 <= v < 2**32):
            raise ConfigError(f"{key}: expected an integer seed in 0..2**32-1, got {v!r}")
        return
    if _PERIOD.search(name):
        if v < 0 or (0 < v < MIN_PERIOD_S) or v > MAX_TIME_S:
            raise ConfigError(
                f"{key}: expected 0 or a period in [{MIN_PERIOD_S:g}, {MAX_TIME_S:g}] s, got {v!r}"
            )
        if v > 0:
            top = MAX_LOG_SAMPLES if name == "log_period" else MAX_EVENTS
            if duration / v > top:
                raise ConfigError(
                    f"{key}: {v:g} s gives {duration / v:.3g} samples over the run's "
                    f"{duration:g} s, more than the bound {top:.3g}; expected >= "
                    f"{duration / top:.3g} s"
                )
        return
    if _RATE.search(name):
        if v < 0 or v > 1.0 / MIN_PERIOD_S or v * duration > MAX_EVENTS:
            raise ConfigError(
                f"{key}: expected a rate in [0, {1.0 / MIN_PERIOD_S:g}] 1/s with at most "
                f"{MAX_EVENTS:.3g} events over the run's {duration:g} s, got {v!r}"
            )
        return
    if _DURATION.search(name):
        if v < 0 or (0 < v < MIN_DURATION_S) or v > MAX_TIME_S:
            raise ConfigError(
                f"{key}: expected 0 or a duration in [{MIN_DURATION_S:g}, {MAX_TIME_S:g}] s, got "
                f"{v!r}"
            )
        return
    if _TIME.search(name) and isinstance(v, float):
        if abs(v) > MAX_TIME_S:
            raise ConfigError(f"{key}: expected |t| <= {MAX_TIME_S:g} s, got {v!r}")
        return
    if _GAIN.search(name) and name not in _NOT_GAIN:
        if abs(v) > MAX_GAIN:
            raise ConfigError(
                f"{key}: {v!r} exceeds the bound {MAX_GAIN:g} for a gain, stiffness, damping, "
                "mass or inertia [SI]"
            )
        return
    if isinstance(v, int):
        if abs(v) > MAX_COUNT:
            raise ConfigError(f"{key}: expected a count of at most {MAX_COUNT:,}, got {v!r}")
        return
    if abs(v) > MAX_MAGNITUDE:
        raise ConfigError(f"{key}: {v!r} exceeds {MAX_MAGNITUDE:g}; not a meaningful value")
