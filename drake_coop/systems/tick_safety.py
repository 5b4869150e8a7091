"""The runner's safety layer evaluated inside a sampled controller's own tick (issue 21: one
Python event per control tick).

A scenario's safety layer is, by default, four systems around the controller: the grasp-force
sensor, the :class:`~drake_coop.systems.sensor_validator.SensorValidator` between the sensor
and the controller, the :class:`~drake_coop.systems.run_guard.RunGuard` on the true state and
forces and the :class:`~drake_coop.systems.consistency_monitor.ForceConsistencyMonitor` on the
validated forces — each a Python system Drake dispatches into at every tick. A
:class:`TickSafety` runs the same objects (instances outside any diagram: their memory is on
the object, not in a Context) on the values the tick reads, in the tick's own event, as one
compiled call (:func:`~drake_coop.math.fast.tick_safety.tick_safety_step`): the forces from the
plant state by the sensor's compiled model, then, in the order the separate systems run at a
tick time, the validator, the guard and the monitor; Python only records what a fault or a
stop says. (Chained from Python, the same calls cost ~2.5× more per tick in the closed loop:
each Python line there runs several times slower than in a microbenchmark.) The numbers, the
stops and their times are those of the separate systems (``tests/reliability/test_fused_tick.py``).

The check times follow the separate systems as the runner schedules them
(:attr:`drake_coop.runner.build.Safety.check_period_s`): the validator at every tick from
t = 0; the guard once at the initialization and at every tick after t = 0; the monitor at the
ticks after t = 0, every ``consistency_period_s``; all three once more at the run's end
(:meth:`finish`, which :func:`drake_coop.runner.simulate` calls), where the separate systems
check the last step's state.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from pydrake.systems.framework import EventStatus

from drake_coop.errors import ConfigError

__all__ = ["NotFused", "TickSafety"]

_OK = EventStatus.Severity.kSucceeded


class NotFused(ConfigError):  # noqa: N818 - the runner's signal to build the separate systems
    """A controller cannot run the safety layer in its tick (it is not the compiled tick for
    this configuration); the runner then builds the separate safety systems."""


class TickSafety:
    """The validator, guard and monitor of a scenario, run by a sampled controller's tick.

    Args:
        sensor: the sensor's compiled bushing model
            (:func:`~drake_coop.systems.grasp_sensor.compiled_bushing_sensor`'s callable, with
            its ``kernel_arrays``); when it declines a state the tick evaluates the sensor's
            port instead.
        arm_state_indices: the entries of the plant state that are the arms' (q, q̇), papers'
            order (what :func:`~drake_coop.plant.add_arm_state_selector` selects), size 2n.
        default_state: the plant's default state (q, v) (where :meth:`prepare` compiles the
            call; its size is the plant's state size).
        validator: the sampled SensorValidator of the grasp forces, policy "stop".
        period: the controller's tick [s].

    The guard and the monitor are set once the controller's references are known
    (:attr:`guard`, :attr:`monitor`; None: not checked), then :meth:`prepare` packs the call.

    Raises:
        NotFused: the validator's policy is not "stop" (the brake of "hold" reads its mode
            port), or (:meth:`prepare`) the monitor has no compiled frame tree.
    """

    def __init__(self, sensor, arm_state_indices, default_state, validator, period: float):
        if validator.policy != "stop":
            raise NotFused(
                f"on_sensor_fault: the tick runs the validator with policy 'stop', got "
                f"{validator.policy!r}"
            )
        self.forces_from_state = sensor
        self.arm_state_indices = np.asarray(arm_state_indices, dtype=np.int64)
        self.default_state = np.array(default_state, dtype=float)
        self.num_states = self.default_state.size
        self.validator = validator
        self.period = float(period)
        #: the RunGuard (on the true state and forces) or None.
        self.guard: Any = None
        #: the ForceConsistencyMonitor (on the validated forces) or None.
        self.monitor: Any = None
        #: whether the external force port is connected (else zero).
        self.known_external_force = False
        #: the system that runs this layer (the controller's tick or a CheckedGraspForces),
        #: set by :meth:`bind`.
        self.owner = None
        self._ports: tuple = ()
        self._fixed: tuple = ()
        self._peaks = np.zeros(8)

    def prepare(self) -> float:
        """Packs the compiled call's fixed arrays (once the guard and the monitor are set)
        and compiles or loads it; returns the seconds that took."""
        from drake_coop.math.fast import _jit
        from drake_coop.math.fast.tick_safety import tick_safety_step

        s = self.forces_from_state.kernel_arrays
        mon = self.monitor.kernel_arrays if self.monitor is not None else _NO_MONITOR
        if mon is None:
            raise NotFused("safety.consistency_monitor: the monitor has no compiled frame tree")
        if self.guard is not None:
            g_ints, g_floats, self._peaks = self.guard.kernel_arrays
        else:
            g_ints, g_floats, self._peaks = np.zeros(4, np.int64), np.zeros(7), np.zeros(8)
        stale, hold = self.validator.tick_counts
        self._f_in = np.zeros(int(np.sum(s["rows"])))
        self._f_valid = np.zeros_like(self._f_in)
        self._x_arms = np.zeros(self.arm_state_indices.size)
        self._residual = np.zeros(3)
        self._no_external = np.zeros(3)
        # the fixed arguments of tick_safety_step, in its order, between the per-tick ones
        self._fixed = (
            (self.arm_state_indices, self._x_arms, s["nq"], s["tree_ints"], s["tree_floats"]),
            (s["consts"], s["rows"], self._f_in),
            (self.validator.mode_index, stale, hold, self._f_valid),
            (g_ints, g_floats),
            (
                mon["first_rows"],
                mon["frame_ints"],
                mon["frame_floats"],
                mon["q"],
                mon["v"],
                mon["q_index"],
                mon["v_index"],
                mon["mass"],
                mon["gravity"],
            ),
            (mon["projector"],),
            (mon["period"], mon["window"], self._residual),
        )
        self._window = mon["window"]
        x0 = self.default_state.copy()
        w = self._window
        scratch = self.validator.memory.copy()
        rings = (np.zeros((w + 1, 3)), np.zeros((w + 1, 3)))
        args = self._arguments(
            x0,
            False,
            False,
            scratch,
            False,
            _NO_POSITION,
            self._peaks.copy(),
            False,
            self._no_external,
            rings,
            0,
        )
        return _jit.warm_up("tick_safety_step", tick_safety_step, *args)

    def _arguments(
        self, x, have_forces, validate, memory, check_guard, p_des, peaks, sample, ext, rings, count
    ):
        a, b, c, d, e, f, g = self._fixed
        return (
            x,
            *a,
            have_forces,
            *b,
            validate,
            memory,
            *c,
            check_guard,
            p_des,
            *d,
            peaks,
            sample,
            *e,
            ext,
            *f,
            *rings,
            count,
            *g,
        )

    def bind(self, owner, plant_state, grasp_forces, external_force) -> None:
        """The system that runs this layer and its input ports: the plant state, the sensor's
        grasp forces (read only when the compiled model declines a state) and the known
        external force (zero when unconnected). A TickSafety serves one system."""
        if self.owner is not None:
            raise ConfigError("safety: a TickSafety serves one system")
        self.owner = owner
        self._ports = (plant_state, grasp_forces, external_force)

    def reset(self, context) -> EventStatus:
        """A run's initialization in the owner's ``context``: every check forgets its memory,
        and the guard checks the initial state (as its initialization event does)."""
        plant_state, grasp_forces, external = self._ports
        t0, x0 = context.get_time(), plant_state.Eval(context)
        self.known_external_force = external.HasValue(context)
        self.validator.reset()
        if self.monitor is not None:
            self.monitor.reset(t0)
        if self.guard is None:
            return EventStatus.Succeeded()
        self.guard.reset()
        ok, f = self.forces_from_state(x0)
        return self.guard.check_values(
            t0, x0, f if ok else np.array(grasp_forces.Eval(context), dtype=float)
        )

    def step(self, context, tick: bool = True):
        """One tick in the owner's ``context``: (status, validated forces, arm state); the
        arrays are this object's buffers, overwritten at the next call. A status other than
        None is a stop (the owner returns it; the stop is recorded on the check that made
        it). ``tick`` False: a read between ticks, the forces passed through the validator's
        current mode, nothing checked."""
        plant_state, grasp_forces, external = self._ports
        return self._step(
            context.get_time(),
            plant_state.Eval(context),
            lambda: grasp_forces.Eval(context),
            lambda: external.Eval(context),
            tick,
        )

    def finish(self, context):
        """The checks at the run's end in the owner's ``context`` when it is a tick time (the
        separate systems check the state the last step reached; no tick follows it): a stop
        status or None."""
        t = context.get_time()
        k = t / self.period
        if abs(k - round(k)) > 1e-6:
            return None  # between ticks: nothing is checked there
        return self.step(context)[0]

    def _step(self, t, x, forces: Callable, external: Callable, tick: bool):
        from drake_coop.math.fast.tick_safety import SENSOR_DECLINED, tick_safety_step

        v, g, m = self.validator, self.guard, self.monitor
        checks = tick and t > 0.0
        validate = tick and v.stop is None and v.due(t)
        check_guard = checks and g is not None
        sample = checks and m is not None and m.due(t)
        if sample:
            ext = external() if self.known_external_force else self._no_external
            rings, count = m.rings, m.samples
        else:
            ext, rings, count = self._no_external, _NO_RINGS, 0
        p_des = g.desired_position(t, x) if check_guard else _NO_POSITION
        memory, peaks = v.memory, self._peaks
        args = (validate, memory, check_guard, p_des, peaks, sample, ext, rings, count)
        result = tick_safety_step(*self._arguments(x, False, *args))
        if result[0] == SENSOR_DECLINED:
            # near the compiled model's gimbal lock: Drake's bushings, through the port
            self._f_in[:] = forces()
            result = tick_safety_step(*self._arguments(x, True, *args))
        _, ve, vk, vi, gc, gv, gb, gi = result
        if ve != 0:
            v.record(t, ve, vk, vi)  # policy "stop": a fault stops
            return EventStatus.ReachedTermination(None, str(v.stop)), self._f_valid, self._x_arms
        if gc != 0:
            return g.record(t, int(gc), gv, gb, int(gi)), self._f_valid, self._x_arms
        if sample:
            status = m.record(t, self._residual)
            if status.severity() != _OK:
                return status, self._f_valid, self._x_arms
        return None, self._f_valid, self._x_arms


_NO_POSITION = np.zeros(3)
_NO_RINGS = (np.zeros((3, 3)), np.zeros((3, 3)))
#: the monitor's arrays when there is none (never read: ``sample`` is False)
_NO_MONITOR = {
    "frame_ints": np.zeros(8, np.int64),
    "frame_floats": np.zeros(1),
    "q": np.zeros(1),
    "v": np.zeros(1),
    "q_index": np.zeros(0, np.int64),
    "v_index": np.zeros(0, np.int64),
    "first_rows": np.zeros(0, np.int64),
    "mass": 0.0,
    "gravity": np.zeros(3),
    "projector": np.zeros((3, 3)),
    "period": 1.0,
    "window": 2,
}
