"""The inputs a live session (``drake-coop live``) moves while a scenario's controller runs.

:class:`LiveInputs` is the ``references`` board of a controller's
:class:`~drake_coop.controllers.spec.AddRequest`: where a run gets constant sources and fixed
trajectories, a live diagram gets

* a ``ConstantVectorSource`` per reference (C++), whose value in the context the session sets
  between simulation chunks, so nothing Python runs per step for it;
* for a reference a run shapes by a prefilter (:func:`~drake_coop.controllers.spec.shaped_step`,
  the squeeze's ``interaction_force_prefilter_s``), the same critically damped second-order
  filter as a discrete ``LinearSystem`` at the controller's period (exact zero-order-hold
  discretisation), so a slider's step reaches the controller shaped as a run's step does;
* a nudge of a moving reference: an ``Adder`` of the trajectory and a live offset;
* a push on the object (:class:`~drake_coop.systems.disturbance.ObjectWrenchInput`) and a
  bias added to the grasp-force sensor before the safety layer validates it.

Every live source is logged at the scenario's log period (a session keeps its control inputs as
signals). Nothing here reads Meshcat: :mod:`drake_coop.runner.live` maps the controls onto
these inputs.
"""

from __future__ import annotations

import dataclasses as dc
from typing import Any

import numpy as np
from pydrake.systems.primitives import Adder, ConstantVectorSource, LinearSystem, LogVectorOutput

from drake_coop.errors import ConfigError

__all__ = ["LiveInput", "LiveInputs", "prefilter_matrices", "target_position"]

#: The prefilter's period when the controller is continuous [s].
CONTINUOUS_PREFILTER_PERIOD_S = 0.001


def prefilter_matrices(tau: float, period: float) -> tuple[np.ndarray, np.ndarray]:
    """(Φ, Γ) of one channel of the critically damped prefilter ÿ = (u − y)/τ² − 2ẏ/τ, state
    (y, ẏ), discretised exactly with a zero-order hold of ``period`` h: A = −I/τ + N with N
    nilpotent (N² = 0), so Φ = e^(−h/τ)(I + N h), and Γ = (I − Φ)(1, 0)ᵀ (unit DC gain).
    Its step response at the sample times is :func:`~drake_coop.controllers.spec.shaped_step`."""
    if not (tau > 0.0 and period > 0.0):
        raise ConfigError(f"prefilter: expected tau > 0 and period > 0, got {tau}, {period}")
    N = np.array([[1.0 / tau, 1.0], [-1.0 / tau**2, -1.0 / tau]])
    Phi = np.exp(-period / tau) * (np.eye(2) + N * period)
    Gamma = (np.eye(2) - Phi)[:, 0]
    return Phi, Gamma


def target_position(t, pose, fallback, time_map, nudge_control=None, nudge=None):
    """The desired object position [m] at time ``t`` of a live session: the live target's
    position ``pose`` when there is one, else ``fallback`` (the run's t → position, or None)
    at the references' time τ = τ₀ + r (t − t₀) of ``time_map`` (t₀, τ₀, r), plus the nudge's
    position entries (those of ``nudge_control`` labelled "... x", "... y", "... z")."""
    if pose is not None:
        return np.asarray(pose, float)
    if fallback is None:
        return None
    t0, tau0, r = time_map
    base = np.array(fallback(tau0 + r * (t - t0)), float)
    if nudge_control is not None and nudge is not None:
        for k, label in zip(nudge_control.entries, nudge_control.labels):
            axis = label.split()[-1]
            if axis in ("x", "y", "z"):
                base["xyz".index(axis)] += nudge[k]
    return base


@dc.dataclass
class LiveInput:
    """One live input.

    Attributes:
        name: the source's name (the controller's reference name, "push_wrench",
            "sensor_bias").
        source: the ConstantVectorSource whose value the session sets.
        initial: its value at the start (and after a reset), shape (n,).
        control: the :class:`~drake_coop.controllers.spec.LiveControl` (None: not shown).
        prefilter: the discrete prefilter after the source, or None; prefilter_state0 its
            initial state.
        logger: the VectorLogSink of the source's value.
    """

    name: str
    source: Any
    initial: np.ndarray
    control: Any = None
    prefilter: Any = None
    prefilter_state0: np.ndarray | None = None
    logger: Any = None

    def set(self, root_context, value) -> None:
        """Sets the source's value (shape (n,), or a scalar for every entry) in the diagram's
        root context."""
        v = np.broadcast_to(np.asarray(value, float), self.initial.shape)
        ctx = self.source.GetMyMutableContextFromRoot(root_context)
        self.source.get_mutable_source_value(ctx).SetFromVector(np.array(v))

    def get(self, root_context) -> np.ndarray:
        """The source's current value."""
        ctx = self.source.GetMyContextFromRoot(root_context)
        return np.array(self.source.get_source_value(ctx).CopyToVector())


class LiveInputs:
    """The board of live inputs of one diagram (see the module docstring).

    Args:
        control_period: the controller's period [s] (0: continuous), the prefilters' period.
        log_period: the scenario's log period [s].
    """

    def __init__(self, control_period: float, log_period: float):
        self.period = float(control_period) or CONTINUOUS_PREFILTER_PERIOD_S
        self.log_period = float(log_period)
        self.inputs: dict[str, LiveInput] = {}
        #: the diagram's root context while a session runs (the guard reads the live target)
        self.root_context = None
        #: the moving references' time map (t₀, τ₀, r): τ = τ₀ + r (t − t₀) (a session's reset
        #: and path speed; the trajectory sources' ``set_time_map``)
        self.time_map = (0.0, 0.0, 1.0)

    def _source(self, builder, name, value, control) -> LiveInput:
        if name in self.inputs:
            raise ConfigError(f"live input {name!r}: declared twice")
        value = np.atleast_1d(np.asarray(value, dtype=float))
        src = builder.AddSystem(ConstantVectorSource(value))
        src.set_name(f"live_{name}")
        item = LiveInput(name, src, value.copy(), control)
        item.logger = LogVectorOutput(src.get_output_port(), builder, self.log_period)
        self.inputs[name] = item
        return item

    def reference(self, builder, name, value, *, tau=0.0, start=None, control=None):
        """A live reference (:meth:`~drake_coop.controllers.spec.AddRequest.reference`)."""
        item = self._source(builder, name, value, control)
        if tau <= 0.0:
            return item.source.get_output_port()
        n = item.initial.size
        Phi, Gamma = prefilter_matrices(tau, self.period)
        filt = builder.AddSystem(
            LinearSystem(
                np.kron(np.eye(n), Phi),
                np.kron(np.eye(n), Gamma.reshape(2, 1)),
                np.kron(np.eye(n), np.array([[1.0, 0.0]])),
                np.zeros((n, n)),
                self.period,
            )
        )
        filt.set_name(f"live_{name}_prefilter")
        builder.Connect(item.source.get_output_port(), filt.get_input_port())
        y0 = item.initial if start is None else np.broadcast_to(np.asarray(start, float), (n,))
        item.prefilter = filt
        item.prefilter_state0 = np.ravel(np.column_stack([y0, np.zeros(n)]))
        return filt.get_output_port()

    def nudged(self, builder, port, name, control):
        """``port`` plus a live offset of its leading ``len(control.labels)`` entries."""
        item = self._source(builder, name, np.zeros(port.size()), control)
        if control is not None and control.entries is None:
            item.control = dc.replace(control, entries=tuple(range(len(control.labels))))
        add = builder.AddSystem(Adder(2, port.size()))
        add.set_name(f"live_{name}_adder")
        builder.Connect(port, add.get_input_port(0))
        builder.Connect(item.source.get_output_port(), add.get_input_port(1))
        return add.get_output_port()

    def add_push(self, builder, handles):
        """The live push on the object; returns its force output port (size 3, world [N])."""
        from drake_coop.systems.disturbance import ObjectWrenchInput

        item = self._source(builder, "push_wrench", np.zeros(6), None)
        push = builder.AddSystem(ObjectWrenchInput(handles.object_body))
        push.set_name("live_push")
        builder.Connect(item.source.get_output_port(), push.get_input_port_wrench())
        builder.Connect(
            push.get_output_port_applied_spatial_force(),
            handles.plant.get_applied_spatial_force_input_port(),
        )
        return push.get_output_port_force()

    def add_sensor_bias(self, builder, port):
        """``port`` (the grasp-force signal) plus a live bias; returns the biased port."""
        item = self._source(builder, "sensor_bias", np.zeros(port.size()), None)
        add = builder.AddSystem(Adder(2, port.size()))
        add.set_name("live_sensor_bias_adder")
        builder.Connect(port, add.get_input_port(0))
        builder.Connect(item.source.get_output_port(), add.get_input_port(1))
        return add.get_output_port()

    def by_role(self, role: str) -> LiveInput | None:
        """The input whose control has ``role`` ("object_pose", "internal_force", ...)."""
        for item in self.inputs.values():
            if item.control is not None and item.control.role == role:
                return item
        return None

    def desired_object_position(self, fallback):
        """A callable t → the desired object position [m] as the live session sets it: the
        live target's position, or ``fallback`` (the run's t → position, or None) at the
        references' time plus the live nudge's position entries."""

        def desired(t):
            ctx = self.root_context
            pose, nudge = self.by_role("object_pose"), self.by_role("object_nudge")
            return target_position(
                t,
                None if pose is None or ctx is None else pose.get(ctx)[:3],
                fallback,
                self.time_map,
                nudge.control if nudge is not None else None,
                None if nudge is None or ctx is None else nudge.get(ctx),
            )

        return desired if fallback is not None or self.by_role("object_pose") else None

    def initialize(self, root_context) -> None:
        """Sets every source to its initial value and every prefilter to its initial state."""
        for item in self.inputs.values():
            item.set(root_context, item.initial)
            if item.prefilter is not None:
                ctx = item.prefilter.GetMyMutableContextFromRoot(root_context)
                ctx.SetDiscreteState(item.prefilter_state0)

    def signals(self, root_context) -> dict:
        """``input_<name>`` (samples × n) and ``input_<name>_t`` of every live input's log."""
        out = {}
        for name, item in self.inputs.items():
            log = item.logger.FindLog(root_context)
            out[f"input_{name}_t"] = log.sample_times().copy()
            out[f"input_{name}"] = log.data().T.copy()
        return out
