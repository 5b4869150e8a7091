"""The grasp-force :class:`SensorValidator`: non-finite and stale samples never reach the
controller (overview: :mod:`drake_coop.systems.faults`)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_coop.errors import ConfigError, SensorFault

__all__ = [
    "MODE_BRAKE",
    "MODE_HOLD",
    "MODE_OK",
    "MODE_STOPPED",
    "SensorValidator",
]


# validator modes (its state output ``mode``)
MODE_OK, MODE_HOLD, MODE_BRAKE, MODE_STOPPED = 0.0, 1.0, 2.0, 3.0


class SensorValidator(LeafSystem):
    """Validates a sensor signal every tick (see :mod:`drake_coop.systems.faults`).

    .. pydrake_system::

        name: SensorValidator
        input_ports:
        - raw
        output_ports:
        - validated
        - mode

    Ports:
        raw: the sensor signal as read (size n).
        validated: ``raw`` while it is valid; the last valid sample otherwise (never NaN).
        mode: 0 ok, 1 holding, 2 brake latched, 3 stopped (size 1).

    The validator is a monitor: its memory (the last valid sample, the counters, the mode) is
    kept on the system, not in the Context, so that it adds no state and no event to the
    closed loop (the unguarded loop integrates exactly the same; one Simulator per validator).
    A sampled controller's tick (``period > 0``) runs the check when it reads ``validated``
    at a new tick time, so this tick's sample reaches the controller with no added delay; a
    continuous controller's is checked after every step (a per-step publish event). A stop
    (policy "stop") is recorded in :attr:`stop` and ends the run at the end of the step:
    :func:`drake_coop.runner.simulate` checks it after every step (or call
    :meth:`check_stop` from your own Simulator monitor).

    Args:
        size: n. period: the tick [s] (a sampled controller's period), or 0 for a continuous
            controller (checked after every simulator step). signal: the signal's name.
        policy: "stop" or "hold". hold_ticks: ticks to hold before the brake latches.
        stale_ticks: identical consecutive samples that count as a stale sensor.
        initial: the value the validator assumes valid before the first sample.
    """

    def __init__(
        self,
        size: int,
        period: float,
        *,
        signal: str = "grasp_forces",
        policy: str = "stop",
        hold_ticks: int = 50,
        stale_ticks: int = 20,
        initial=None,
    ):
        super().__init__()
        if policy not in ("stop", "hold"):
            raise ConfigError(f"on_sensor_fault: expected 'stop' or 'hold', got {policy!r}")
        self._n, self._period, self._signal = int(size), float(period), signal
        self._policy, self._hold, self._stale_ticks = policy, int(hold_ticks), int(stale_ticks)
        self._raw = self.DeclareVectorInputPort("raw", size)
        n = self._n
        x0 = np.zeros(n) if initial is None else np.asarray(initial, float)
        # memory: last valid (n), previous sample (n), bad ticks, identical ticks, mode, open
        self._mode_index = 2 * n + 2
        self._s0 = np.concatenate([x0, np.full(n, np.nan), np.zeros(4)])
        self._mem = self._s0.copy()
        self._t_last = -np.inf
        self._out = self.DeclareVectorOutputPort(
            "validated", size, self._calc_sampled if self._period > 0.0 else self._calc
        )
        self._mode_out = self.DeclareVectorOutputPort(
            "mode", 1, lambda c, o: o.SetFromVector([self._mem[self._mode_index]])
        )
        self.DeclareInitializationPublishEvent(self._initialize)
        if self._period == 0.0:
            self.DeclarePerStepPublishEvent(self._check_step)
        else:
            # a tick is checked when the controller reads it; this event checks it when nobody
            # does (and ends the run on a stop)
            self.DeclarePeriodicPublishEvent(self._period, 0.0, self._publish_tick)
        #: the faults seen, in order: dicts (kind, signal, index, time_s[, cleared_s, brake_s]).
        self.faults: list = []
        #: the SensorFault that stopped the run (policy "stop"), or None.
        self.stop: SensorFault | None = None
        from drake_coop.math.fast import _jit
        from drake_coop.math.fast.guard import validator_step

        self._step = validator_step
        _jit.warm_up("validator_step", validator_step, np.zeros(n), self._s0.copy(), 20.0, 50.0)

    def get_input_port_raw(self):
        """The ``raw`` input port."""
        return self._raw

    def get_output_port_validated(self):
        """The ``validated`` output port."""
        return self._out

    def get_output_port_mode(self):
        """The ``mode`` output port."""
        return self._mode_out

    @property
    def mode(self) -> float:
        """0 ok, 1 holding, 2 brake latched, 3 stopped."""
        return float(self._mem[self._mode_index])

    def reset(self) -> None:
        """Forgets the faults, the stop and the memory (a run's initialization)."""
        self.faults, self.stop = [], None
        self._mem[:] = self._s0
        self._t_last = -np.inf

    def validate(self, t: float, u: np.ndarray) -> np.ndarray:
        """The validated sample for the raw sample ``u`` at time ``t`` [s] (a sampled
        validator): the first call at (or after) each tick time runs that tick's check, calls
        in between only pass the sample through: what ``validated`` outputs (``u`` itself while
        valid). :mod:`drake_coop.systems.tick_safety` runs the same kernel on this instance's
        :attr:`memory` and records through :meth:`record`."""
        if self.due(t):
            self._tick(t, u)
        return self._valid_value(u)

    def due(self, t: float) -> bool:
        """True (and the tick counted as checked) at the first call at or after each tick
        time ``t`` [s] of a sampled validator."""
        if t >= self._t_last + self._period * (1.0 - 1e-6) or self._t_last == -np.inf:
            self._t_last = t
            return True
        return False

    @property
    def policy(self) -> str:
        """ "stop" or "hold"."""
        return self._policy

    @property
    def memory(self) -> np.ndarray:
        """The validator's memory, updated in place by
        :func:`~drake_coop.math.fast.guard.validator_step`: (last valid (n), previous sample
        (n), bad ticks, identical ticks, mode, open); the mode at :attr:`mode_index`."""
        return self._mem

    @property
    def mode_index(self) -> int:
        """Where the mode is in :attr:`memory`."""
        return self._mode_index

    @property
    def tick_counts(self) -> tuple[float, float]:
        """(stale_ticks, hold_ticks) as the kernel takes them."""
        return float(self._stale_ticks), float(self._hold)

    def _initialize(self, context):
        self.reset()
        if self._period == 0.0:
            return self._check_step(context)
        return EventStatus.Succeeded()

    def _calc_sampled(self, context, output):
        output.SetFromVector(self.validate(context.get_time(), self._raw.Eval(context)))

    def _publish_tick(self, context):
        self._out.Eval(context)
        if self.stop is not None:
            return EventStatus.ReachedTermination(self, str(self.stop))
        return EventStatus.Succeeded()

    def _calc(self, context, output):
        output.SetFromVector(self._valid_value(self._raw.Eval(context)))

    def _valid_value(self, u):
        # the sum of the entries is finite iff every entry is (an inf or a NaN makes it NaN/inf
        # without a RuntimeWarning, which ``total - total`` gave for inf)
        if self._mem[self._mode_index] == MODE_OK and math.isfinite(u.sum()):
            return u
        return self._mem[: self._n].copy()

    def _check_step(self, context):
        self._tick(context.get_time(), self._raw.Eval(context))
        if self.stop is not None:
            return EventStatus.ReachedTermination(self, str(self.stop))
        return EventStatus.Succeeded()

    def _tick(self, t, u):
        if self.stop is not None:
            return
        event, kind, index = self._step(u, self._mem, float(self._stale_ticks), float(self._hold))
        self.record(t, event, kind, index)

    def record(self, t: float, event: int, kind: int, index: int) -> None:
        """Records what :func:`~drake_coop.math.fast.guard.validator_step` returned at time
        ``t`` [s] (a fault, its end, the brake; the stop of policy "stop"); for a tick that
        runs the kernel itself (:mod:`drake_coop.systems.tick_safety`)."""
        from drake_coop.math.fast import guard as fg

        if event == fg.V_OK:
            return
        t = float(t)
        if event == fg.V_CLEARED:
            self.faults[-1]["cleared_s"] = t
            return
        name = "non_finite" if kind == fg.K_NON_FINITE else "stale"
        if event == fg.V_FAULT_START:
            self.faults.append(
                {"kind": name, "signal": self._signal, "index": int(index), "time_s": t}
            )
        if event == fg.V_BRAKE:
            self.faults[-1]["brake_s"] = t
        if self._policy == "stop":
            what = (
                "not finite"
                if kind == fg.K_NON_FINITE
                else f"stale (unchanged for {self._stale_ticks} ticks)"
            )
            entry = f" component {index}" if index >= 0 else ""
            self.stop = SensorFault(
                f"sensor fault: input '{self._signal}'{entry} is {what} at t = {t:.4f} s",
                quantity=f"{self._signal}_{name}",
                time_s=t,
                where=f"port {self._signal}" + (f"[{index}]" if index >= 0 else ""),
            )
            self._mem[self._mode_index] = MODE_STOPPED
