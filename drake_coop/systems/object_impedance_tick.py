"""Abdallah's controller as one sampled system: the float fast path of
:func:`drake_coop.systems.object_impedance.add_object_impedance_controller`.

One periodic event per tick evaluates everything — the arms' model (M, c, J, J̇q̇ of the hands),
the estimator (Eqs. 18–19), the internal-force loop (Eq. 15), the joint impedance (Eq. 22) and
the object impedance with closed-chain inverse dynamics (Eqs. 10–11, 20–22) — in one compiled
call (:class:`~drake_coop.systems.object_impedance_compiled.CompiledObjectImpedance`), and holds
the torque until the next tick (the zero-order hold of the composable systems). The composable
systems of :mod:`drake_coop.systems.object_impedance` give the same numbers
(``tests/math/test_fast_object_impedance.py``) and stay the path for linearization (this system
is float only); a continuous controller's compiled form is
:class:`~drake_coop.systems.object_impedance_continuous.ObjectImpedanceContinuous`."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_coop.errors import ConfigError
from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.law_ports import LawPorts
from drake_coop.systems.object_impedance_compiled import CompiledObjectImpedance

__all__ = ["ObjectImpedanceTick"]


class ObjectImpedanceTick(LawPorts, LeafSystem):
    """Abdallah's whole controller, one evaluation per tick (float, sampled).

    .. pydrake_system::

        name: ObjectImpedanceTick
        input_ports:
        - arm_state
        - grasp_forces
        - desired_object_pose
        - desired_wrench
        - joint_reference
        - desired_interaction_forces
        output_ports:
        - actuation
        - torque_saturated

    Ports:
        arm_state: (q [rad], q̇ [rad/s]) of the arms, papers' joint order, size 2n.
        grasp_forces: stacked contact forces f on the object [N, N·m].
        desired_object_pose: (p* [m], roll-pitch-yaw* [rad]), size 6.
        desired_wrench: F* [N, N·m], size 6.
        joint_reference: q* [rad], size n.
        desired_interaction_forces: f*_ij per pair [N].
        actuation: joint torques τ [N·m] held over the period, clipped to the arm model's effort
            limits, size n.
        torque_saturated: per joint 1 where this tick's τ was clipped, else 0, size n.

    State: discrete groups τ (n), the saturation flags (n) and, when k_I > 0, the Eq. (15)
    integrals (held on a saturated tick: anti-windup); updated every ``period`` from t = 0.

    With ``safety`` (a :class:`~drake_coop.systems.tick_safety.TickSafety`: the runner's
    safety layer run in this tick, issue 21's one event per tick) the tick reads the whole
    plant state instead of ``arm_state``, computes the grasp forces from it by the sensor's
    compiled model, validates them and checks the run guard and the consistency monitor before
    the law runs; a stop ends the simulation at that tick (ReachedTermination, the stop kept on
    the check that made it). Its ports are then:

    .. pydrake_system::

        name: ObjectImpedanceTick (with safety)
        input_ports:
        - plant_state
        - grasp_forces
        - external_force
        - desired_object_pose
        - desired_wrench
        - joint_reference
        - desired_interaction_forces
        output_ports:
        - actuation
        - torque_saturated

    plant_state: the plant's state (q, v), size num_multibody_states. grasp_forces: the true
    sensor's output, read only when its compiled model declines a state. external_force: the
    known external force on the object for the consistency monitor [N], size 3 (zero when
    unconnected).

    Args:
        law: the controller's :class:`~drake_coop.math.object_impedance_law.ObjectImpedanceLaw`.
        arm_model: the controller's :class:`~drake_coop.systems.arm_model.ArmModel` (float).
        period: the sample period [s], > 0.
        safety: a :class:`~drake_coop.systems.tick_safety.TickSafety` to run in the tick, or
            None (the inputs are the arm state and the validated grasp forces).
    """

    def __init__(self, law, arm_model: ArmModel, period: float, *, safety=None):
        super().__init__()
        if not period > 0.0:
            raise ConfigError(
                f"period: ObjectImpedanceTick is a sampled system, expected > 0 [s], got {period}"
            )
        self._impl = CompiledObjectImpedance(law, arm_model, "ObjectImpedanceTick")
        self._law = law
        self._period = float(period)
        self._model = arm_model
        n, npairs = law.n, len(law.pairs)
        self._n, self._npairs = n, npairs
        self._with_integral = law.k_i > 0.0
        self._safety = safety
        self._state_port = self._plant_state = self._external = None
        if safety is None:
            self._state_port = self.DeclareVectorInputPort("arm_state", 2 * n)
        else:
            self._plant_state = self.DeclareVectorInputPort("plant_state", safety.num_states)
            self.DeclareInitializationPublishEvent(lambda context: safety.reset(context))
        self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * law.k)
        if safety is not None:
            self._external = self.DeclareVectorInputPort("external_force", 3)
            safety.bind(self, self._plant_state, self._forces, self._external)
        self._declare_references(n, npairs)
        # τ is its own discrete group so that the output copies it in C++ (no Python call per step)
        self._tau = self.DeclareDiscreteState(n)
        self._xi = self.DeclareDiscreteState(npairs) if self._with_integral else None
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        self._actuation = self.DeclareStateOutputPort("actuation", self._tau)
        self._sat = self.DeclareDiscreteState(n)
        self._saturated = self.DeclareStateOutputPort("torque_saturated", self._sat)
        self._tau_out, self._flags = np.zeros(n), np.zeros(n)  # the saturation's outputs
        self._no_xi = np.zeros(npairs)
        self.load_time_s = self._impl.load_time_s

    @property
    def uses_compiled_model(self) -> bool:
        """True when the arms' model is the compiled one (else Drake's calls, same numbers)."""
        return self._impl.uses_compiled_model

    @property
    def safety(self):
        """The :class:`~drake_coop.systems.tick_safety.TickSafety` this tick runs, or None."""
        return self._safety

    def get_input_port_arm_state(self):
        """The ``arm_state`` input port (None with ``safety``: the tick reads the plant
        state)."""
        return self._state_port

    def get_input_port_plant_state(self):
        """The ``plant_state`` input port (with ``safety``, else None)."""
        return self._plant_state

    def get_input_port_external_force(self):
        """The ``external_force`` input port (with ``safety``, else None)."""
        return self._external

    def internal_force_integral(self, context) -> np.ndarray:
        """The Eq. (15) integrals ξ in ``context`` (zeros when k_I = 0)."""
        if self._xi is None:
            return self._no_xi.copy()
        return context.get_discrete_state(self._xi).get_value().copy()

    def tick(self, x, f, x_des, F_des, q_ref, f_ref, xi):
        """(τ, ξ̇) of one tick from the arm state x = (q, q̇) and the inputs (before the
        saturation; :meth:`CompiledObjectImpedance.tick
        <drake_coop.systems.object_impedance_compiled.CompiledObjectImpedance.tick>`)."""
        return self._impl.tick(x, f, x_des, F_des, q_ref, f_ref, xi)

    def finish_safety(self, root_context):
        """The safety layer's checks at a run's end (:meth:`TickSafety.finish
        <drake_coop.systems.tick_safety.TickSafety.finish>`) in the diagram's ``root_context``:
        a stop status or None."""
        return self._safety.finish(self.GetMyContextFromRoot(root_context))

    @names_bad_inputs
    def _update(self, context, discrete_state):
        xi = (
            context.get_discrete_state(self._xi).get_value() if self._with_integral else self._no_xi
        )
        if self._safety is not None:
            status, f, x = self._safety.step(context)
            if status is not None:
                return status
        else:
            x, f = self._state_port.Eval(context), self._forces.Eval(context)
        tau, rates = self.tick(
            x,
            f,
            self._pose_des.Eval(context),
            self._wrench_des.Eval(context),
            self._q_ref.Eval(context),
            self._f_ref.Eval(context),
            xi,
        )
        clipped = self._impl.saturate(tau, self._tau_out, self._flags)
        discrete_state.set_value(self._tau, self._tau_out)
        discrete_state.set_value(self._sat, self._flags)
        if self._with_integral and not clipped:
            discrete_state.set_value(self._xi, xi + self._period * rates)
