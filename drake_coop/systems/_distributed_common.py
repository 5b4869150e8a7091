"""What the planar and the 3-D distributed impedance systems share (Szewczyk Secs. 2–3): one
arm's controller with its force-loop offsets δ and torque saturation, and the planner with its
Eq. (14) filter states — continuous, or discrete every sample period.

The systems (:mod:`~drake_coop.systems.distributed_impedance`,
:mod:`~drake_coop.systems.distributed_impedance_3d`) subclass these mixins next to
``LeafSystem_[T]`` and add what differs: their ports' names and sizes, the law or planner they
call, and their compiled fast path.
"""

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector_, ValueProducer

from drake_coop.errors import ConfigError
from drake_coop.math.control.saturation import saturate
from drake_coop.systems._ports import names_bad_inputs

__all__ = [
    "ArmControllerMixin",
    "ArmStep",
    "FilterPlannerMixin",
    "PlannerInputPorts",
    "tick_systems",
]


def _discrete_value(context, index, is_float: bool) -> np.ndarray:
    """A discrete state group's value: the read-only view for float (what the compiled kernels
    were specialized for), a copy for AutoDiffXd (Drake gives no view of object arrays)."""
    group = context.get_discrete_state(index)
    return group.get_value() if is_float else group.CopyToVector()


class ArmStep(NamedTuple):
    """One evaluation of an arm's law: the controller's cache entry."""

    tau: np.ndarray  #: joint torques [N·m] (clipped to the effort limits), size n
    delta_rate: np.ndarray  #: d/dt of the force-loop offsets δ (0 on a saturated tick)
    saturated: np.ndarray  #: per joint 1.0 where τ was clipped, size n


class ArmControllerMixin:
    """One arm's controller: ports, δ along the force-controlled components, the law's cache,
    the clipped actuation and the held saturation flags (anti-windup: δ holds while a joint is
    clipped). The subclass calls :meth:`_declare_arm_controller` and defines ``_calc_step``."""

    def _declare_arm_controller(
        self, T, arm_model, law, period, *, force_port, reference_size, desired_port
    ):
        """Declares everything but the law: ``force_port`` / ``desired_port`` are (name, size).
        The full δ vector has one entry per contact-frame component of the law (its
        ``force_gains``)."""
        self._law, self._period = law, float(period)
        self._float = T is float
        self._source_model = arm_model
        model = arm_model.to_scalar(T)
        self._model = model.fast() if T is float else model
        n = self._n = self._model.n
        self._components = len(law.force_gains)
        self._state = self.DeclareVectorInputPort("arm_state", 2 * n)
        self._force = self.DeclareVectorInputPort(*force_port)
        self._ref = self.DeclareVectorInputPort("reference", reference_size)
        self._fdes = self.DeclareVectorInputPort(*desired_port)
        # δ is a state only along the force-controlled components (no structural zeros)
        self._fc = list(law.force_controlled)
        # δ's entries in the full per-component vector (an index array: the list would be
        # converted at every tick); None when δ has every component
        every = self._fc == list(range(self._components))
        self._fc_index = None if every else np.asarray(self._fc, dtype=np.int64)
        self._delta = None
        if self._fc:
            if self._period > 0.0:
                self._delta = self.DeclareDiscreteState(len(self._fc))
                self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
            else:
                self._delta = self.DeclareContinuousState(len(self._fc))
        # One evaluation of the law per context change, shared by the output and the update.
        placeholder = ArmStep(np.zeros(n), np.zeros(self._components), np.zeros(n))
        self._limits = np.asarray(arm_model.effort_limits, float)
        self._cache = self.DeclareCacheEntry(
            "law",
            ValueProducer(lambda: AbstractValue.Make(placeholder), self._calc_step),
            prerequisites_of_calc={self.all_input_ports_ticket(), self.all_state_ticket()},
        )
        self._actuation = self.DeclareVectorOutputPort(
            "actuation", n, self._calc_tau, prerequisites_of_calc={self._cache.ticket()}
        )
        if self._period > 0.0:
            # sampled: the flags of the tick, held with its torque (read in C++)
            self._sat = self.DeclareDiscreteState(n)
            if self._delta is None:
                self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
            self._saturated = self.DeclareStateOutputPort("torque_saturated", self._sat)
        else:
            self._sat = None
            self._saturated = self.DeclareVectorOutputPort(
                "torque_saturated",
                n,
                lambda c, o: o.SetFromVector(self._step(c).saturated),
                prerequisites_of_calc={self._cache.ticket()},
            )

    def get_input_port_arm_state(self):
        """The ``arm_state`` input port."""
        return self._state

    def get_input_port_reference(self):
        """The ``reference`` input port."""
        return self._ref

    def get_output_port_actuation(self):
        """The ``actuation`` output port."""
        return self._actuation

    def get_output_port_torque_saturated(self):
        """The ``torque_saturated`` output port."""
        return self._saturated

    @property
    def model(self):
        """The arm model this controller holds (its own arm only)."""
        return self._model

    @property
    def law(self):
        """The per-arm law it evaluates."""
        return self._law

    def _saturated_step(self, tau, delta_rate):
        tau, flags = saturate(tau, self._limits)
        if flags.any():
            delta_rate = delta_rate * 0.0
        return ArmStep(tau, delta_rate, flags)

    def _delta_value(self, context):
        if self._delta is None:
            return np.zeros(self._components)
        if self._period > 0.0:
            d = _discrete_value(context, self._delta, self._float)
        else:
            d = context.get_continuous_state_vector().CopyToVector()
        if self._fc_index is None:
            return np.array(d)  # every component: a copy (d may be the state's read-only view)
        full = np.zeros(self._components, dtype=d.dtype)
        full[self._fc_index] = d
        return full

    def _step(self, context):
        return self._cache.Eval(context)

    def _calc_tau(self, context, output):
        output.SetFromVector(self._step(context).tau)

    def DoCalcTimeDerivatives(self, context, derivatives):
        """The continuous variant's state rates (period 0): the force loop's Δ̇ of the
        force-controlled components."""
        if self._delta is not None and self._period == 0.0:
            derivatives.get_mutable_vector().SetFromVector(self._step(context).delta_rate[self._fc])

    def _update(self, context, discrete_state):
        step = self._step(context)
        if self._delta is not None:
            d = self._delta_value(context) + self._period * step.delta_rate
            discrete_state.get_mutable_vector(self._delta).SetFromVector(d[self._fc])
        if step.saturated.any() or _discrete_value(context, self._sat, self._float).any():
            discrete_state.get_mutable_vector(self._sat).SetFromVector(step.saturated)


class PlannerInputPorts:
    """The accessors of a planner's task inputs (``self._xdes``, ``self._eta``, ``self._fext``):
    the planner systems and the one-system ticks (:mod:`~drake_coop.systems.distributed_tick`)."""

    def get_input_port_desired_object_state(self):
        """The ``desired_object_state`` input port."""
        return self._xdes

    def get_input_port_desired_internal_force(self):
        """The ``desired_internal_force`` input port."""
        return self._eta

    def get_input_port_desired_external_force(self):
        """The ``desired_external_force`` input port."""
        return self._fext


class FilterPlannerMixin(PlannerInputPorts):
    """The shared planner: task inputs, the Eq. (14) filter states (continuous, or exact
    zero-order-hold steps every period), the plan (the numpy planner, or its compiled float
    kernel when given), its cache and per-arm outputs. The subclass calls
    :meth:`_declare_planner`; its plan NamedTuple has ``references``, ``filter_rates`` and a
    ``filter_input`` (the forces the filters take)."""

    def _declare_planner(
        self,
        T,
        planner,
        arms,
        period,
        initial_filter_state,
        *,
        sizes,
        desired_port,
        placeholder,
        fast=None,
    ):
        """``sizes`` = (object state, external wrench, filter state, reference) sizes;
        ``desired_port`` = (the per-arm output's name suffix, its size, the plan's field);
        ``placeholder`` a plan of the right shapes (its type is the plan's); ``fast`` =
        (kernel, params) of the compiled plan, whose status 0 means its plan stands (else the
        numpy planner computes it and names any error)."""
        self._planner, self._arms, self._period = planner, tuple(arms), float(period)
        self._plan_type, self._fast = type(placeholder), fast
        self._float = T is float
        n_x, n_ext, n_filter, n_ref = sizes
        x0 = (
            np.zeros(n_filter)
            if initial_filter_state is None
            else np.asarray(initial_filter_state, float)
        )
        if x0.shape != (n_filter,):
            raise ConfigError(f"initial_filter_state: expected shape ({n_filter},), got {x0.shape}")
        self._x0 = x0
        self._xdes = self.DeclareVectorInputPort("desired_object_state", n_x)
        self._eta = self.DeclareVectorInputPort("desired_internal_force", 1)
        self._fext = self.DeclareVectorInputPort("desired_external_force", n_ext)
        if self._period > 0.0:
            self._filt = self.DeclareDiscreteState(x0)
            self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        else:
            self._filt = self.DeclareContinuousState(BasicVector_[T](x0.tolist()))
        self._cache = self.DeclareCacheEntry(
            "plan",
            ValueProducer(lambda: AbstractValue.Make(placeholder), self._calc_plan),
            prerequisites_of_calc={self.all_input_ports_ticket(), self.all_state_ticket()},
        )
        suffix, size, field = desired_port
        self._references, self._desired = {}, {}
        for i, arm in enumerate(self._arms):
            self._references[arm] = self.DeclareVectorOutputPort(
                f"{arm}.reference",
                n_ref,
                lambda c, o, i=i: o.SetFromVector(self._plan(c).references[i]),
                prerequisites_of_calc={self._cache.ticket()},
            )
            self._desired[arm] = self.DeclareVectorOutputPort(
                f"{arm}.{suffix}",
                size,
                lambda c, o, i=i: o.SetFromVector(getattr(self._plan(c), field)[i]),
                prerequisites_of_calc={self._cache.ticket()},
            )

    def get_output_port_reference(self, arm: str):
        """``<arm>.reference``, that arm's reference from the planner."""
        return self._references[arm]

    def _x_plus(self, context):
        if self._period > 0.0:
            return _discrete_value(context, self._filt, self._float)
        return context.get_continuous_state_vector().CopyToVector()

    @names_bad_inputs
    def _calc_plan(self, context, value):
        x_des, F_ext, x_plus = (
            self._xdes.Eval(context),
            self._fext.Eval(context),
            self._x_plus(context),
        )
        if self._fast is not None:
            kernel, params = self._fast
            status, *plan = kernel(x_des, float(self._eta.Eval(context)[0]), F_ext, x_plus, params)
            if status == 0:
                value.set_value(self._plan_type(*plan))
                return
        plan = self._planner.plan(x_des, self._eta.Eval(context)[0], F_ext, x_plus)
        value.set_value(self._plan_type(*plan))

    def _plan(self, context):
        return self._cache.Eval(context)

    def DoCalcTimeDerivatives(self, context, derivatives):
        """The continuous variant's state rates (period 0): the reference planner's filter
        states."""
        if self._period == 0.0:
            derivatives.get_mutable_vector().SetFromVector(self._plan(context).filter_rates)

    def _update(self, context, discrete_state):
        F_c = self._plan(context).filter_input
        discrete_state.get_mutable_vector(self._filt).SetFromVector(
            self._planner.filter_step(self._x_plus(context), F_c, self._period)
        )


def check_driven_arms(arms, driven_arms) -> tuple:
    """The arms a distributed controller adds its per-arm controllers for: ``driven_arms``
    (one arm's process over LCM) or, when None, every arm; ConfigError when one is not an arm
    of the world or none is given."""
    if driven_arms is None:
        return tuple(arms)
    driven = tuple(driven_arms)
    unknown = [a for a in driven if a not in arms]
    if unknown or not driven:
        raise ConfigError(
            f"--arm: expected one of the world's arms {list(arms)}, got {list(driven) or 'none'}"
        )
    return driven


def zero_torques(builder, arm: str, size: int):
    """A constant zero torque source for an arm another process drives; its output port."""
    from pydrake.systems.primitives import ConstantVectorSource

    src = builder.AddSystem(ConstantVectorSource(np.zeros(size)))
    src.set_name(f"{arm}.driven_elsewhere")
    return src.get_output_port()


def tick_systems(handles, period: float) -> list:
    """The systems whose periodic updates make one control tick of a distributed controller's
    handles (:attr:`~drake_coop.controllers.spec.ControllerSetup.tick_systems`): its one-system
    tick, else the planner and the per-arm controllers when sampled (none when continuous)."""
    if handles.tick is not None:
        return [handles.tick]
    return [handles.planner, *handles.controllers.values()] if period else []
