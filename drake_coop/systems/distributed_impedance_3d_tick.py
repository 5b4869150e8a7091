"""Szewczyk's 3-D distributed impedance sampled as one system: both arms' ticks and the
planner's filter step in one periodic update (issue 21; float runs).

The paper's structure, one :class:`~drake_coop.systems.distributed_impedance_3d.
HandImpedanceController` per arm and the shared :class:`~drake_coop.systems.
distributed_impedance_3d.SpatialReferencePlannerSystem` (Eqs. 8–14), costs a Python cache
evaluation, an update event and several port evaluations per system and tick; in the closed
loop those, not the compiled kernels, were most of the controller's time. This system computes
per tick, from the same inputs and with the same kernels, what those systems and the arms'
zero-order holds compute together:

1. the plan (references and F̃_c of each hand, Eqs. 11–13) from the desired object state, η̃,
   the external wrench and the filter states X̃₊ (:func:`~drake_coop.math.fast.
   distributed_spatial.plan_two_hands`);
2. per arm, the law with its own arm's model, its own hand's wrench and its δ
   (:func:`~drake_coop.math.fast.distributed_spatial.hand_tick_from_state`), the torque clipped
   at the arm's effort limits and δ held while a joint is clipped (anti-windup);
3. the state update: δ⁺ = δ + T δ̇, the exact zero-order-hold step of the Eq. (14) filters, and
   the torques and saturation flags held for the next period (what the holds did: the plant's
   step at a tick time applies the previous tick's torque; zero before the first tick).

Each arm still reads only its own arm's state and wrench and holds a model of its own arm; the
per-arm systems stay for the linear analysis (they convert to AutoDiffXd), for one arm's process
over LCM and for users who compose the paper's structure by hand. ``tests/systems/
test_distributed_impedance_3d_tick.py`` runs both in closed loop: the same numbers.

.. pydrake_system::

    name: DistributedImpedance3dTick
    input_ports:
    - plant_state
    - grasp_forces
    - desired_object_state
    - desired_internal_force
    - desired_external_force
    output_ports:
    - actuation
    - <arm>.torque_saturated

Ports:
    plant_state: the plant's state (q, v), size num_multibody_states; each arm's (q, q̇) is
        picked from it by index.
    grasp_forces: (f [N], t [N·m]) per hand on the object, world, size 12, arms' order.
    desired_object_state (18), desired_internal_force (1), desired_external_force (6): as the
        planner's.
    actuation: both arms' torques [N·m], the arms' order (the plant's actuation order of their
        joints), held between ticks.
    <arm>.torque_saturated: that arm's per-joint flags of the last tick (1 where clipped).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_coop.errors import ConfigError
from drake_coop.systems._ports import names_bad_inputs, raise_for_bad_inputs
from drake_coop.systems.arm_model import CompiledArmModel

__all__ = ["DistributedImpedance3dTick"]


class _Arm:
    """One arm's part of the tick: its state indices, model, law and state groups."""

    def __init__(self, name, model, law, state_index, limits):
        from drake_coop.math.fast.distributed_spatial import hand_law_params

        self.name, self.model, self.law = name, model, law
        self.index = np.asarray(state_index, dtype=np.int64)
        self.n = model.n
        self.limits = np.ascontiguousarray(limits, dtype=float)
        self.args = (*model.packed, hand_law_params(law))
        self.components = len(law.force_gains)
        self.fc = np.asarray(list(law.force_controlled), dtype=np.int64)
        self.delta = None  # the discrete state group of δ (force-controlled components only)
        self.sat = None  # the group of the saturation flags


class DistributedImpedance3dTick(LeafSystem):
    """Both arms and the planner of 3-D distributed impedance in one sampled update (see the
    module docstring for the law, the ports and what stays separate).

    Args:
        planner: the :class:`~drake_coop.math.distributed_spatial.SpatialReferencePlanner`.
        arms: per arm in contact order, (name, compiled model of that arm only
            (:class:`~drake_coop.systems.arm_model.CompiledArmModel`), its
            :class:`~drake_coop.math.distributed_spatial.SpatialArmImpedanceLaw`, the plant-state
            indices of its (q, q̇) in the model's joint order, its effort limits [N·m]).
        num_states: the plant's state size.
        period: the sample period T > 0 [s].
        initial_filter_state: X̃₊ at t = 0, size 12 (default zeros).

    Raises:
        ConfigError: not two arms, a model that is not compiled, a period ≤ 0, sizes that do
            not match.
    """

    def __init__(self, planner, arms, num_states: int, period: float, initial_filter_state=None):
        super().__init__()
        from drake_coop.math.distributed_spatial import OBJECT_STATE_SIZE
        from drake_coop.math.fast import _jit
        from drake_coop.math.fast.distributed_spatial import plan_two_hands, planner_params

        if not float(period) > 0.0:
            raise ConfigError(
                f"control_period: the one-system tick is sampled, expected > 0 [s], got {period!r}"
            )
        if len(arms) != 2:
            raise ConfigError(f"arms: expected the two hands' arms, got {len(arms)}")
        self._planner, self._period = planner, float(period)
        self._plan_params = planner_params(planner)
        self._arms = []
        for name, model, law, index, limits in arms:
            if not isinstance(model, CompiledArmModel):
                raise ConfigError(
                    f"arms.{name}: the one-system tick needs the arm's compiled model (numba "
                    f"and a tree of revolute/weld joints), got {type(model).__name__}"
                )
            if len(index) != 2 * model.n or len(limits) != model.n:
                raise ConfigError(
                    f"arms.{name}: expected {2 * model.n} state indices and {model.n} effort "
                    f"limits, got {len(index)} and {len(limits)}"
                )
            self._arms.append(_Arm(name, model, law, index, limits))
        x0 = np.zeros(12) if initial_filter_state is None else np.asarray(initial_filter_state)
        if x0.shape != (12,):
            raise ConfigError(f"initial_filter_state: expected shape (12,), got {x0.shape}")
        self._x0 = x0.astype(float)
        self._state = self.DeclareVectorInputPort("plant_state", int(num_states))
        self._forces = self.DeclareVectorInputPort("grasp_forces", 12)
        self._xdes = self.DeclareVectorInputPort("desired_object_state", OBJECT_STATE_SIZE)
        self._eta = self.DeclareVectorInputPort("desired_internal_force", 1)
        self._fext = self.DeclareVectorInputPort("desired_external_force", 6)
        self._filt = self.DeclareDiscreteState(self._x0)
        sizes = [a.n for a in self._arms]
        self._tau = self.DeclareDiscreteState(int(sum(sizes)))
        self._tau_slices = []
        start = 0
        for arm in self._arms:
            self._tau_slices.append(slice(start, start + arm.n))
            start += arm.n
            if arm.fc.size:
                arm.delta = self.DeclareDiscreteState(int(arm.fc.size))
            arm.sat = self.DeclareDiscreteState(arm.n)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        # the held torques and flags are state: read by the plant and the loggers in C++
        self._actuation = self.DeclareStateOutputPort("actuation", self._tau)
        self._saturated = {
            a.name: self.DeclareStateOutputPort(f"{a.name}.torque_saturated", a.sat)
            for a in self._arms
        }
        x_plus = np.zeros(12)
        x_plus.flags.writeable = False  # as the tick passes it (a read-only state view)
        _jit.warm_up(
            "plan_two_hands",
            plan_two_hands,
            np.zeros(OBJECT_STATE_SIZE),
            0.0,
            np.zeros(6),
            x_plus,
            self._plan_params,
        )

    # ports
    def get_input_port_plant_state(self):
        """The ``plant_state`` input port."""
        return self._state

    def get_input_port_grasp_forces(self):
        """The ``grasp_forces`` input port."""
        return self._forces

    def get_input_port_desired_object_state(self):
        """The ``desired_object_state`` input port."""
        return self._xdes

    def get_input_port_desired_internal_force(self):
        """The ``desired_internal_force`` input port."""
        return self._eta

    def get_input_port_desired_external_force(self):
        """The ``desired_external_force`` input port."""
        return self._fext

    def get_output_port_actuation(self):
        """The ``actuation`` output port (both arms, the arms' order)."""
        return self._actuation

    def get_output_port_torque_saturated(self, arm: str):
        """``<arm>.torque_saturated``."""
        return self._saturated[arm]

    @property
    def arms(self) -> tuple[str, ...]:
        """The arms' names, contact order."""
        return tuple(a.name for a in self._arms)

    @names_bad_inputs
    def _update(self, context, discrete_state):
        from drake_coop.math.fast.distributed_spatial import hand_tick_from_state, plan_two_hands
        from drake_coop.math.fast.saturation import saturate_into

        x_des, F_ext = self._xdes.Eval(context), self._fext.Eval(context)
        eta = float(self._eta.Eval(context)[0])
        x_plus = context.get_discrete_state(self._filt).get_value()
        status, refs, F_c, _ = plan_two_hands(x_des, eta, F_ext, x_plus, self._plan_params)
        if status != 0:  # the numpy planner names the error (or gives the plan)
            refs, F_c, _ = self._planner.plan(x_des, eta, F_ext, x_plus)
        x = self._state.Eval(context)
        wrenches = self._forces.Eval(context)
        tau_out = discrete_state.get_mutable_vector(self._tau).get_mutable_value()
        for k, arm in enumerate(self._arms):
            delta = np.zeros(arm.components)
            if arm.delta is not None:
                delta[arm.fc] = context.get_discrete_state(arm.delta).get_value()
            x_arm = x[arm.index]
            wrench = wrenches[6 * k : 6 * k + 6]
            status, tau, rate = hand_tick_from_state(
                x_arm, wrench, refs[k], F_c[k], delta, *arm.args
            )
            if status != 0:
                raise_for_bad_inputs(self, context)  # a bad input is named, not computed with
                n = arm.n
                s = arm.model.evaluate(x_arm[:n], x_arm[n:])
                tau, rate = arm.law.step(
                    s.M, s.c, s.J, s.Jdot_qdot, s.q, s.v, s.p[0], s.R[0], wrench, refs[k],
                    F_c[k], delta,
                )  # fmt: skip
            flags = discrete_state.get_mutable_vector(arm.sat).get_mutable_value()
            clipped = saturate_into(
                np.asarray(tau, float), arm.limits, tau_out[self._tau_slices[k]], flags
            )
            if arm.delta is not None and not clipped:  # anti-windup: δ holds while clipped
                discrete_state.get_mutable_vector(arm.delta).SetFromVector(
                    delta[arm.fc] + self._period * rate[arm.fc]
                )
        discrete_state.get_mutable_vector(self._filt).SetFromVector(
            self._planner.filter_step(x_plus, F_c, self._period)
        )
