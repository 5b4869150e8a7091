"""Sensor faults: injection, detection and the safe reaction (float systems).

The runner places them between the grasp force sensor and the controller::

    sensor ─► FaultInjector ─► SensorValidator ─► controller ─► [SafeBrake] ─► plant
                 (faults:)       (non-finite, stale)               (hold policy)
    ForceConsistencyMonitor reads the validated forces and the arm state (bias, drift)

* :class:`FaultInjector` corrupts chosen components over a time window: ``bias`` (+value),
  ``noise`` (Gaussian, σ = ``sigma``, a seeded sequence sampled every ``noise_period_s``),
  ``nan``, ``inf``, ``stale`` (the component frozen at its value at ``start_s``), ``dropout``
  (0), ``spike`` (+value for one ``spike_duration_s``).
* :class:`SensorValidator` passes valid samples through unchanged and never lets a non-finite
  one reach the controller: on a non-finite sample, or one bit-identical to the previous tick's
  for ``stale_ticks`` ticks, it records a fault and, per policy, stops the run (``stop``: a
  :class:`~drake_coop.errors.SensorFault` naming the port, component and time) or holds the
  last valid value (``hold``) for up to ``hold_ticks`` ticks, then latches the brake mode.
* :class:`ForceConsistencyMonitor` checks the measured grasp forces against the object's
  dynamics (see its docstring): a bias shows as a residual that a noise-free, fault-free run
  does not have.
* :class:`SafeBrake` passes the controller's torque until the validator latches the brake, then
  applies gravity compensation and joint damping only (no force feedback), within the limits.
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads FaultConfig's types.

import dataclasses as dc
import math
import typing

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from drake_coop.errors import ConfigError, SensorFault

__all__ = [
    "FAULT_KINDS",
    "FaultConfig",
    "FaultInjector",
    "ForceConsistencyMonitor",
    "SafeBrake",
    "SensorValidator",
]

FAULT_KINDS = ("bias", "noise", "nan", "inf", "stale", "dropout", "spike")
#: Signals a fault can be injected into.
FAULT_SIGNALS = ("grasp_forces",)

# validator modes (its state output ``mode``)
MODE_OK, MODE_HOLD, MODE_BRAKE, MODE_STOPPED = 0.0, 1.0, 2.0, 3.0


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
        if not (math.isfinite(self.start_s) and self.start_s >= 0.0):
            raise ConfigError(
                f"{where}.start_s: expected a finite time >= 0 [s], got {self.start_s}"
            )
        if self.end_s is not None and not (math.isfinite(self.end_s) and self.end_s > self.start_s):
            raise ConfigError(
                f"{where}.end_s: expected null or a finite time > start_s ({self.start_s}), got "
                f"{self.end_s}"
            )
        if self.kind in ("bias", "spike") and not math.isfinite(self.value):
            raise ConfigError(f"{where}.value: expected a finite number, got {self.value}")
        if self.kind == "noise" and not (math.isfinite(self.sigma) and self.sigma > 0.0):
            raise ConfigError(f"{where}.sigma: expected a finite value > 0, got {self.sigma}")
        for name in ("noise_period_s", "spike_duration_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ConfigError(f"{where}.{name}: expected a finite value > 0 [s], got {v}")

    def active(self, t: float) -> bool:
        """Whether the fault acts at time ``t`` [s] (a spike for its ``spike_duration_s``)."""
        end = self.start_s + self.spike_duration_s if self.kind == "spike" else self.end_s
        return t >= self.start_s and (end is None or t < end)


class FaultInjector(LeafSystem):
    """Applies :class:`FaultConfig` faults to a vector signal (see the module docstring).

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


class SensorValidator(LeafSystem):
    """Validates a sensor signal every tick (see the module docstring).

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

    def _initialize(self, context):
        self.faults, self.stop = [], None
        self._mem[:] = self._s0
        self._t_last = -np.inf
        if self._period == 0.0:
            return self._check_step(context)
        return EventStatus.Succeeded()

    def _calc_sampled(self, context, output):
        # the first read at (or after) the next tick time runs that tick's check; reads in
        # between only pass the sample through
        u = self._raw.Eval(context)
        t = context.get_time()
        if t >= self._t_last + self._period * (1.0 - 1e-6) or self._t_last == -np.inf:
            self._t_last = t
            self._tick(t, u)
        self._out_value(u, output)

    def _publish_tick(self, context):
        self._out.Eval(context)
        if self.stop is not None:
            return EventStatus.ReachedTermination(self, str(self.stop))
        return EventStatus.Succeeded()

    def _calc(self, context, output):
        self._out_value(self._raw.Eval(context), output)

    def _out_value(self, u, output):
        # the sum of the entries is finite iff every entry is (an inf or a NaN makes it NaN/inf
        # without a RuntimeWarning, which ``total - total`` gave for inf)
        if self._mem[self._mode_index] == MODE_OK and math.isfinite(u.sum()):
            output.SetFromVector(u)
        else:
            output.SetFromVector(self._mem[: self._n])

    def _check_step(self, context):
        self._tick(context.get_time(), self._raw.Eval(context))
        if self.stop is not None:
            return EventStatus.ReachedTermination(self, str(self.stop))
        return EventStatus.Succeeded()

    def _tick(self, t, u):
        from drake_coop.math.fast import guard as fg

        if self.stop is not None:
            return
        event, kind, index = self._step(u, self._mem, float(self._stale_ticks), float(self._hold))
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


class ForceConsistencyMonitor(LeafSystem):
    """Checks the measured contact forces against the object's momentum (bias detection).

    Newton's law for the held object over a window T: ∫ (Σᵢ fᵢ + m g + F_ext) dt =
    m (v(t) − v(t − T)), with v the object velocity. The monitor estimates v as the mean
    velocity of the robot's contact frames (from the arm state, through the world plant's
    kinematics of the arms only: what the controller knows), and the residual

        r = (1/T) ∫ (Σᵢ fᵢ + m g + F_ext) dt − m (v̂(t) − v̂(t − T)) / T

    (:func:`~drake_coop.math.fast.guard.consistency_tick`) is zero for consistent sensors up
    to the grasps' deflection rates and the quadrature error, and tends to a bias's sum over
    the contacts when one is present. A residual above ``threshold_N`` (once the window is
    full, after ``start_s``) is a fault: kind "inconsistent", with the largest component.

    Measured (docs/guide/failure_behaviour.md): a fault-free run stays below 0.01 N after the
    grasp settles; σ = 1 N noise on one force component gives 0.4–0.55 N; on all twelve
    components of the two hands 1.5–1.7 N, above the default 1.5 N (the controller's response
    to the noisy torques shakes the hands about the object, which v̂ cannot see) — a false
    alarm; raise ``consistency_threshold_N`` for such sensors. (A Hann-weighted window,
    integrated by parts, measured worse: 1.9 N.)

    .. pydrake_system::

        name: ForceConsistencyMonitor
        input_ports:
        - grasp_forces
        - arm_state
        - external_force

    Ports:
        grasp_forces: the validated grasp forces (stacked per contact).
        arm_state: (q, q̇) of the arms, papers' order.
        external_force: the known external force on the object in the world [N], size 3 (e.g.
            the contact task's desired wall force); 0 when unconnected.

    Args:
        world: WorldHandles (plant, contacts, arm joints, object body).
        period: sample period [s]. window_s: T [s]. threshold_N: residual bound [N].
        planar: only the x, y components count (the planar cell: gravity is along z).
        policy: "stop" (the run ends with a SensorFault) or "report".
        start_s: the residual counts from this time on [s] (the grasp's initial settling: the
            hands' mean velocity is not the object's while the grasps deflect under the
            object's weight and the first squeeze).
        unknown_directions: unit vectors (world) along which an unmeasured external force may
            act (e.g. a frictionless wall's normal); the residual's components along them are
            removed (a bias along them is then not detectable).
        periodic_event: declare the periodic publish event that samples every ``period``
            (default). False: the caller runs :meth:`check` from the Simulator's monitor after
            every step (it samples when a period has passed; the runner does this).
    """

    def __init__(
        self,
        world,
        *,
        period: float = 0.005,
        window_s: float = 0.2,
        threshold_N: float = 1.5,
        planar: bool = False,
        policy: str = "stop",
        start_s: float = 0.2,
        unknown_directions=(),
        periodic_event: bool = True,
    ):
        super().__init__()
        plant = world.plant
        self._plant, self._ctx = plant, plant.CreateDefaultContext()
        self._contacts = list(world.contacts)
        self._dims = [c.dim for c in self._contacts]
        self._first_rows = np.cumsum([0] + self._dims)[:-1].astype(np.int64)
        self._no_ext = np.zeros(3)
        self._iq, self._iv = world.arm_position_indices, world.arm_velocity_indices
        self._n = len(self._iq)
        ctx = plant.CreateDefaultContext()
        self._mass = float(world.object_body.CalcSpatialInertiaInBodyFrame(ctx).get_mass())
        self._g = np.asarray(plant.gravity_field().gravity_vector(), float)
        self._planar = bool(planar)
        self._period, self._T, self._thr = float(period), float(window_s), float(threshold_N)
        self._policy = policy
        self._start = float(start_s)
        self._start_at = self._start
        self._m = max(2, int(round(self._T / self._period)))
        P = np.eye(3)
        for d in unknown_directions:
            d = np.asarray(d, float) / np.linalg.norm(d)
            P = P - np.outer(P @ d, P @ d) / float(d @ P @ d)
        if planar:
            P[2, :] = 0.0
            P[:, 2] = 0.0
        self._P = P  # the residual's observable part
        # the contact frames' velocities from the arm state: compiled kinematics of the world
        # plant (its object joint is irrelevant: the frames are on the arms), else Drake's
        from drake_coop.systems.kinematics import frame_tree

        self._tree = frame_tree(plant, [c.robot_frame for c in self._contacts])
        self._q = np.array(plant.GetPositions(ctx))
        self._v = np.zeros(plant.num_velocities())
        self._f_in = self.DeclareVectorInputPort("grasp_forces", int(sum(self._dims)))
        self._x_in = self.DeclareVectorInputPort("arm_state", 2 * self._n)
        self._ext_in = self.DeclareVectorInputPort("external_force", 3)
        if periodic_event:
            self.DeclarePeriodicPublishEvent(self._period, 0.0, self._tick)
        self.DeclareInitializationPublishEvent(self._reset)
        self._root_contexts: dict = {}
        self._next = 0.0
        self.faults: list = []
        self.stop: SensorFault | None = None
        self.residual_max_N = 0.0
        self._reset(None)
        from drake_coop.math.fast import _jit
        from drake_coop.math.fast.guard import consistency_tick

        _jit.warm_up(
            "consistency_tick",
            consistency_tick,
            np.zeros(int(sum(self._dims))),
            self._first_rows,
            np.zeros((len(self._contacts), 3)),
            1.0,
            self._g,
            self._no_ext,
            self._P,
            np.zeros((self._m + 1, 3)),
            np.zeros((self._m + 1, 3)),
            0,
            self._period,
            self._m,
        )

    def get_input_port_grasp_forces(self):
        """The ``grasp_forces`` input port."""
        return self._f_in

    def get_input_port_arm_state(self):
        """The ``arm_state`` input port."""
        return self._x_in

    def get_input_port_external_force(self):
        """The ``external_force`` input port."""
        return self._ext_in

    def check(self, root_context):
        """Samples when a period has passed since the last sample (for ``set_monitor``)."""
        key = id(root_context)
        ctx = self._root_contexts.get(key)
        if ctx is None:
            ctx = self._root_contexts[key] = self.GetMyContextFromRoot(root_context)
        if ctx.get_time() + 1e-12 < self._next:
            return EventStatus.Succeeded()
        self._next = ctx.get_time() + self._period
        return self._tick(ctx)

    def _reset(self, context):
        self._next = 0.0
        # start_s counts from the initialization (t = 0 in a run; a live session's reset)
        self._start_at = (0.0 if context is None else context.get_time()) + self._start
        self.faults, self.stop, self.residual_max_N = [], None, 0.0
        self.history: list = []  # (t, |r|) per tick once the window is full
        m = self._m
        self._impulse = np.zeros((m + 1, 3))  # ring: (Σf + m g + F_ext) · period per tick
        self._vel = np.zeros((m + 1, 3))  # ring: v̂ per tick
        self._count = 0
        return EventStatus.Succeeded()

    def _frame_velocities(self, x):
        self._q[self._iq] = x[: self._n]
        self._v[self._iv] = x[self._n :]
        if self._tree is not None:
            from drake_coop.math.fast.rigid_body import tree_frame_states

            return tree_frame_states(self._q, self._v, *self._tree)[2]
        plant, ctx = self._plant, self._ctx
        plant.SetPositions(ctx, self._q)
        plant.SetVelocities(ctx, self._v)
        w = plant.world_frame()
        return np.array(
            [c.robot_frame.CalcSpatialVelocity(ctx, w, w).translational() for c in self._contacts]
        )

    def _tick(self, context):
        from drake_coop.math.fast.guard import consistency_tick

        f = self._f_in.Eval(context)
        x = self._x_in.Eval(context)
        ext = self._ext_in.Eval(context) if self._ext_in.HasValue(context) else self._no_ext
        r = consistency_tick(
            f,
            self._first_rows,
            self._frame_velocities(x),
            self._mass,
            self._g,
            ext,
            self._P,
            self._impulse,
            self._vel,
            self._count,
            self._period,
            self._m,
        )
        self._count += 1
        if self._count <= self._m or context.get_time() < self._start_at:
            return EventStatus.Succeeded()
        mag = float(np.max(np.abs(r)))
        self.history.append((context.get_time(), mag))
        if mag > self.residual_max_N:
            self.residual_max_N = mag
        if mag > self._thr and not self.faults:
            t = context.get_time()
            axis = "xyz"[int(np.argmax(np.abs(r)))]
            self.faults.append(
                {
                    "kind": "inconsistent",
                    "signal": "grasp_forces",
                    "index": -1,
                    "axis": axis,
                    "residual_N": mag,
                    "time_s": float(t),
                }
            )
            if self._policy == "stop":
                self.stop = SensorFault(
                    f"sensor fault: input 'grasp_forces' is inconsistent with the object's "
                    f"momentum (residual {mag:.3g} N along {axis} > {self._thr:g} N: a bias?) "
                    f"at t = {t:.4f} s",
                    quantity="grasp_force_residual_N",
                    value=mag,
                    bound=self._thr,
                    time_s=float(t),
                    where="port grasp_forces",
                )
                return EventStatus.ReachedTermination(self, str(self.stop))
        return EventStatus.Succeeded()


class SafeBrake(LeafSystem):
    """Passes the commanded torque, or brakes once the validator latches (mode ≥ 2).

    Brake torque: τ = −τ_g(q) + Jᵀ f_held + K (q_b − q) − D q̇: gravity compensation of the
    arms, the torques that balance the last valid grasp forces (the object stays held as it
    was: Abdallah Eq. 17's τ_f compensation, frozen), and a joint PD hold of the configuration
    q_b where the brake engaged — no force feedback. Clipped to the effort limits. K and D are
    scaled by each joint's inertia at q_b, K = ω² diag(M), D = 2 ζ ω diag(M): a brake of one
    bandwidth ω on every joint, which an explicit plant step h keeps stable while 2 ζ ω h < 2
    (a fixed D = 20 N·m·s/rad on the 0.008 kg·m² wrists of the Abdallah arm diverges at 1 ms).
    ω = 0 is damping-free; measured on abdallah_position_only, braking with damping only lets
    the closed chain's unstiffened directions drift and f12 collapses within 20 ms (the run
    guard then stops the run), hence the default hold.

    .. pydrake_system::

        name: SafeBrake
        input_ports:
        - commanded
        - arm_state
        - mode
        - held_grasp_forces
        output_ports:
        - actuation

    Ports:
        commanded: the controller's torques (arm joints' order) [N·m].
        arm_state: (q, q̇) of the arms.
        mode: the validator's mode (≥ 2: brake).
        held_grasp_forces: the validator's output (the last valid sample while braking).
        actuation: the torques to apply [N·m].

    Args:
        world: WorldHandles. limits: effort limits (n,) [N·m].
        bandwidth: ω [rad/s]. damping_ratio: ζ.
    """

    def __init__(self, world, limits, *, bandwidth: float = 20.0, damping_ratio: float = 1.0):
        super().__init__()
        self._w, self._zeta = float(bandwidth), float(damping_ratio)
        self._q_b = None
        self._K = self._Dv = None
        plant = world.plant
        self._plant, self._ctx = plant, plant.CreateDefaultContext()
        self._iq, self._iv = world.arm_position_indices, world.arm_velocity_indices
        self._n = len(self._iq)
        self._contacts = list(world.contacts)
        self._lim = np.asarray(limits, float)
        self._cmd = self.DeclareVectorInputPort("commanded", self._n)
        self._x = self.DeclareVectorInputPort("arm_state", 2 * self._n)
        self._mode = self.DeclareVectorInputPort("mode", 1)
        self._f = self.DeclareVectorInputPort(
            "held_grasp_forces", int(sum(c.dim for c in self._contacts))
        )
        self._out = self.DeclareVectorOutputPort("actuation", BasicVector(self._n), self._calc)

    def get_input_port_commanded(self):
        """The ``commanded`` input port."""
        return self._cmd

    def get_input_port_arm_state(self):
        """The ``arm_state`` input port."""
        return self._x

    def get_input_port_mode(self):
        """The ``mode`` input port."""
        return self._mode

    def get_input_port_held_grasp_forces(self):
        """The ``held_grasp_forces`` input port."""
        return self._f

    def get_output_port_actuation(self):
        """The ``actuation`` output port."""
        return self._out

    def brake_torque(self, context) -> np.ndarray:
        """τ = −τ_g(q) + Jᵀ f_held − D q̇, clipped (see the class docstring)."""
        from pydrake.multibody.tree import JacobianWrtVariable

        from drake_coop.plant.adapter import spatial_to_paper

        plant, ctx = self._plant, self._ctx
        x = self._x.Eval(context)
        q = np.array(plant.GetPositions(ctx))
        q[self._iq] = x[: self._n]
        plant.SetPositions(ctx, q)
        if self._q_b is None:
            # the configuration where the brake engaged, and the gains scaled by its inertia
            self._q_b = x[: self._n].copy()
            m = np.diag(plant.CalcMassMatrix(ctx))[self._iv]
            self._K, self._Dv = self._w**2 * m, 2.0 * self._zeta * self._w * m
        tau = (
            -plant.CalcGravityGeneralizedForces(ctx)[self._iv]
            - self._Dv * x[self._n :]
            + self._K * (self._q_b - x[: self._n])
        )
        f = self._f.Eval(context)
        w, row = plant.world_frame(), 0
        for c in self._contacts:
            J = spatial_to_paper(
                plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kV, c.robot_frame, np.zeros(3), w, w
                )
            )[: c.dim][:, self._iv]
            tau += J.T @ f[row : row + c.dim]
            row += c.dim
        return np.clip(tau, -self._lim, self._lim)

    def _calc(self, context, output):
        if self._mode.Eval(context)[0] < MODE_BRAKE:
            self._q_b = None
            output.SetFromVector(self._cmd.Eval(context))
        else:
            output.SetFromVector(self.brake_torque(context))
