"""Injected sensor faults: :class:`FaultConfig` (an entry of a scenario's ``faults:``) and
:class:`FaultInjector`, which applies them to a signal (overview:
:mod:`drake_coop.systems.faults`)."""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads FaultConfig's
# types.

import dataclasses as dc
import math
import typing

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_coop.errors import ConfigError, check_finite

__all__ = [
    "FAULT_KINDS",
    "FAULT_SIGNALS",
    "FaultConfig",
    "FaultInjector",
]


FAULT_KINDS = ("bias", "noise", "nan", "inf", "stale", "dropout", "spike")
#: Signals a fault can be injected into.
FAULT_SIGNALS = ("grasp_forces",)


@dc.dataclass
class FaultConfig:
    """One injected fault (an entry of the scenario's ``faults`` list).

    Attributes:
        signal: the sensor signal ("grasp_forces").
        index: the component (0-based; −1: every component).
        kind: one of :data:`FAULT_KINDS`.
        value: bias or spike size [the signal's unit].
        sigma: noise standard deviation [the signal's unit].
        seed: noise seed.
        start_s: start time [s].
        end_s: end time [s] (None: to the end of the run).
        noise_period_s: noise sample period [s].
        spike_duration_s: a spike's length [s].
    """

    signal: str = "grasp_forces"
    index: int = 0
    kind: str = "bias"
    value: float = 0.0
    sigma: float = 0.0
    seed: int = 0
    start_s: float = 0.0
    end_s: typing.Optional[float] = None  # noqa: UP045 - yaml_load_typed reads typing.Optional
    noise_period_s: float = 0.001
    spike_duration_s: float = 0.001

    def validate(self, where: str, size: int | None = None) -> None:
        """Raises ConfigError naming ``where`` and the key; ``size`` is the signal's length (the
        index is checked against it when given)."""
        if self.signal not in FAULT_SIGNALS:
            raise ConfigError(
                f"{where}.signal: expected one of {list(FAULT_SIGNALS)}, got {self.signal!r}"
            )
        if self.kind not in FAULT_KINDS:
            raise ConfigError(
                f"{where}.kind: expected one of {list(FAULT_KINDS)}, got {self.kind!r}"
            )
        if size is not None and not -1 <= self.index < size:
            raise ConfigError(
                f"{where}.index: expected -1 (all) or 0..{size - 1} ({self.signal} has {size} "
                f"components), got {self.index}"
            )
        check_finite(f"{where}.start_s", self.start_s, unit="s")
        if self.end_s is not None and not (math.isfinite(self.end_s) and self.end_s > self.start_s):
            raise ConfigError(
                f"{where}.end_s: expected null or a finite time > start_s ({self.start_s}), got "
                f"{self.end_s}"
            )
        if self.kind in ("bias", "spike"):
            check_finite(f"{where}.value", self.value, None)
        if self.kind == "noise":
            check_finite(f"{where}.sigma", self.sigma, strict=True)
        for name in ("noise_period_s", "spike_duration_s"):
            check_finite(f"{where}.{name}", getattr(self, name), strict=True, unit="s")

    def active(self, t: float) -> bool:
        """Whether the fault acts at time ``t`` [s] (a spike for its ``spike_duration_s``)."""
        end = self.start_s + self.spike_duration_s if self.kind == "spike" else self.end_s
        return t >= self.start_s and (end is None or t < end)


class FaultInjector(LeafSystem):
    """Applies :class:`FaultConfig` faults to a vector signal (:mod:`drake_coop.systems.faults`).

    .. pydrake_system::

        name: FaultInjector
        input_ports:
        - clean
        output_ports:
        - faulty

    Args:
        size: the signal's size. faults: list of :class:`FaultConfig`.
        horizon_s: the longest simulated time [s] (noise sequences are drawn up to it).
    """

    def __init__(self, size: int, faults, horizon_s: float):
        super().__init__()
        self._faults = list(faults)
        self._size = int(size)
        self._noise = []
        for f in self._faults:
            if f.kind == "noise":
                # drawn up to the run's end only (an end_s far past it costs nothing)
                end = horizon_s if f.end_s is None else min(f.end_s, horizon_s)
                n = max(0, int(math.ceil((end - f.start_s) / f.noise_period_s))) + 2
                self._noise.append(np.random.default_rng(f.seed).standard_normal(n) * f.sigma)
            else:
                self._noise.append(None)
        self._in = self.DeclareVectorInputPort("clean", size)
        self._stale = [
            self.DeclareDiscreteState(size) if f.kind == "stale" else None for f in self._faults
        ]
        for f, s in zip(self._faults, self._stale):
            if s is not None:
                self.DeclarePeriodicDiscreteUpdateEvent(1e9, f.start_s, self._freeze(s))
        self._out = self.DeclareVectorOutputPort("faulty", size, self._calc)

    def get_input_port_clean(self):
        """The ``clean`` input port."""
        return self._in

    def get_output_port_faulty(self):
        """The ``faulty`` output port."""
        return self._out

    def _freeze(self, group):
        def update(context, discrete_state):
            discrete_state.set_value(group, self._in.Eval(context))

        return update

    def _calc(self, context, output):
        y = self._in.Eval(context).copy()
        t = context.get_time()
        for f, noise, stale in zip(self._faults, self._noise, self._stale):
            if not f.active(t):
                continue
            idx = slice(None) if f.index < 0 else f.index
            if f.kind in ("bias", "spike"):
                y[idx] += f.value
            elif f.kind == "noise":
                k = min(int((t - f.start_s) / f.noise_period_s), noise.size - 1)
                y[idx] += noise[k]
            elif f.kind == "nan":
                y[idx] = np.nan
            elif f.kind == "inf":
                y[idx] = np.inf
            elif f.kind == "dropout":
                y[idx] = 0.0
            elif f.kind == "stale":
                y[idx] = context.get_discrete_state(stale).get_value()[idx]
        output.SetFromVector(y)
