"""The :class:`ForceConsistencyMonitor`: the measured grasp forces against the object's
momentum (overview: :mod:`drake_coop.systems.faults`)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_coop.errors import SensorFault

__all__ = [
    "ForceConsistencyMonitor",
]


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
        from drake_coop.systems.drake_tree import frame_tree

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
        if not self.due(ctx.get_time()):
            return EventStatus.Succeeded()
        return self._tick(ctx)

    def _reset(self, context):
        self.reset(0.0 if context is None else context.get_time())
        return EventStatus.Succeeded()

    def reset(self, t0: float = 0.0) -> None:
        """Forgets the samples, faults and stop; ``start_s`` counts from ``t0`` [s] (a run's
        initialization, or a live session's reset)."""
        self._next = 0.0
        self._start_at = t0 + self._start
        self.faults, self.stop, self.residual_max_N = [], None, 0.0
        self.history: list = []  # (t, |r|) per tick once the window is full
        m = self._m
        self._impulse = np.zeros((m + 1, 3))  # ring: (Σf + m g + F_ext) · period per tick
        self._vel = np.zeros((m + 1, 3))  # ring: v̂ per tick
        self._count = 0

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
        f = self._f_in.Eval(context)
        x = self._x_in.Eval(context)
        ext = self._ext_in.Eval(context) if self._ext_in.HasValue(context) else self._no_ext
        return self._tick_values(context.get_time(), f, x, ext)

    def _tick_values(self, t, f, x, ext):
        from drake_coop.math.fast.guard import consistency_tick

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
        return self.record(t, r)

    def due(self, t: float) -> bool:
        """True (and the next sample scheduled a period later) when a period has passed since
        the last sample at time ``t`` [s]."""
        if t + 1e-12 < self._next:
            return False
        self._next = t + self._period
        return True

    @property
    def kernel_arrays(self):
        """What :func:`~drake_coop.math.fast.guard.consistency_tick` and the contact frames'
        velocities take, or None without a compiled frame tree: a dict of the frame tree
        (``frame_ints``, ``frame_floats``), the plant's q and v the arm state is written into
        (``q``, ``v``) at ``q_index`` / ``v_index``, ``first_rows``, ``mass`` [kg], ``gravity``
        [m/s²], ``projector``, the rings ``impulse`` / ``velocity``, ``period`` [s] and
        ``window`` (samples)."""
        if self._tree is None:
            return None
        return {
            "frame_ints": self._tree[0],
            "frame_floats": self._tree[1],
            "q": self._q,
            "v": self._v,
            "q_index": np.asarray(self._iq, dtype=np.int64),
            "v_index": np.asarray(self._iv, dtype=np.int64),
            "first_rows": self._first_rows,
            "mass": self._mass,
            "gravity": self._g,
            "projector": self._P,
            "period": self._period,
            "window": self._m,
        }

    @property
    def samples(self) -> int:
        """Samples taken since the reset."""
        return self._count

    @property
    def rings(self):
        """(impulse, velocity): the rings of the current window (replaced at a reset)."""
        return self._impulse, self._vel

    def record(self, t: float, r: np.ndarray) -> EventStatus:
        """Counts the sample of residual ``r`` (3,) [N] that
        :func:`~drake_coop.math.fast.guard.consistency_tick` returned at time ``t`` [s] and
        records a fault (and the stop of policy "stop"); for a tick that runs the kernel
        itself (:mod:`drake_coop.systems.tick_safety`)."""
        self._count += 1
        if self._count <= self._m or t < self._start_at:
            return EventStatus.Succeeded()
        mag = float(np.max(np.abs(r)))
        self.history.append((t, mag))
        if mag > self.residual_max_N:
            self.residual_max_N = mag
        if mag > self._thr and not self.faults:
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
