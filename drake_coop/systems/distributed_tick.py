"""Szewczyk's distributed impedance sampled as one system: both arms' ticks and the planner's
filter step in one periodic update (issue 21; float runs). Planar
(:class:`DistributedImpedanceTick`, the planar cell's two 2-joint arms) and in 3-D
(:class:`DistributedImpedance3dTick`, two 7-joint arms with hand grasps).

The paper's structure, one arm controller per arm and the shared reference planner
(:mod:`~drake_coop.systems.distributed_impedance`,
:mod:`~drake_coop.systems.distributed_impedance_3d`; Eqs. 8–14), costs a Python cache
evaluation, an update event and several port evaluations per system and tick; in the closed
loop those, not the compiled kernels, were most of the controller's time. This system computes
per tick, from the same inputs and with the same kernels, what those systems and the arms'
zero-order holds compute together:

1. the plan (each arm's reference and desired contact force, Eqs. 11–13) from the desired
   object state, η̃, the external wrench and the filter states X̃₊ (the planner's compiled
   kernel; the numpy planner names any error);
2. per arm, its law with its own arm's model, its own contact's force and its δ (the arm's
   compiled ``*_tick_from_state`` kernel; the numpy law names any error), the torque clipped at
   the arm's effort limits and δ held while a joint is clipped (anti-windup);
3. the state update: δ⁺ = δ + T δ̇, the exact zero-order-hold step of the Eq. (14) filters, and
   each arm's torques and saturation flags held for the next period (what the holds did: the
   plant's step at a tick time applies the previous tick's torques; zero before the first
   tick).

Each arm still reads only its own joints and its own contact's force and holds a model of its
own arm (``tests/systems/test_distributed_tick.py`` perturbs one arm's inputs and checks the
other's torques bit for bit); the per-arm systems stay for the linear analysis (they convert to
AutoDiffXd), for one arm's process over LCM and for users who compose the paper's structure by
hand. The same test runs both in closed loop: the same numbers.

Ports (both variants):

* ``plant_state``: the plant's state (q, v), size num_multibody_states; each arm's (q, q̇) is
  picked from it by index.
* ``grasp_forces``: the contacts' forces on the object, the grasp-force sensor's order (planar:
  the fingertip's world force (x, y, z), of which the arm reads (x, y); 3-D: (f, t) per hand,
  6) [N, N·m].
* ``desired_object_state``, ``desired_internal_force`` (1), ``desired_external_force``: the
  planner's (planar: 9 and 3; 3-D: 18 and 6).
* ``<arm>.actuation``: that arm's torques [N·m], held between ticks.
* ``<arm>.torque_saturated``: that arm's per-joint flags of the last tick (1 where clipped).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_coop.errors import ConfigError
from drake_coop.systems._distributed_common import PlannerInputPorts
from drake_coop.systems._ports import names_bad_inputs, raise_for_bad_inputs
from drake_coop.systems.arm_model import CompiledArmModel

__all__ = ["DistributedImpedance3dTick", "DistributedImpedanceTick", "TickArm"]


class TickArm:
    """One arm of a one-system tick.

    Args:
        name: the arm's (contact's) name.
        model: the compiled model of this arm only
            (:class:`~drake_coop.systems.arm_model.CompiledArmModel`).
        law: its per-arm law (planar ``ArmImpedanceLaw`` or 3-D ``SpatialArmImpedanceLaw``).
        state_index: the plant-state entries of its (q, q̇), the model's joint order (2n,).
        effort_limits: [N·m] (n,).
    """

    def __init__(self, name, model, law, state_index, effort_limits):
        if not isinstance(model, CompiledArmModel):
            raise ConfigError(
                f"arms.{name}: the one-system tick needs the arm's compiled model (numba and a "
                f"tree of revolute/weld joints), got {type(model).__name__}"
            )
        if len(state_index) != 2 * model.n or len(effort_limits) != model.n:
            raise ConfigError(
                f"arms.{name}: expected {2 * model.n} state indices and {model.n} effort limits, "
                f"got {len(state_index)} and {len(effort_limits)}"
            )
        self.name, self.model, self.law = name, model, law
        self.index = np.asarray(state_index, dtype=np.int64)
        self.n = model.n
        self.limits = np.ascontiguousarray(effort_limits, dtype=float)
        self.components = len(law.force_gains)
        self.fc = np.asarray(list(law.force_controlled), dtype=np.int64)
        self.args: tuple = ()  # the arm kernel's trailing arguments (set by the variant)
        self.delta = None  # the discrete state group of δ (force-controlled components only)
        self.tau = None  # the group of the held torques
        self.sat = None  # the group of the saturation flags


class _OneSystemTick(PlannerInputPorts, LeafSystem):
    """What both variants share: ports, state groups and the update (see the module
    docstring). A variant sets the sizes and implements :meth:`_plan`, :meth:`_arm_tick` and
    :meth:`_arm_reference`."""

    #: (desired object state, external wrench, forces per contact, filter states) sizes.
    SIZES: tuple[int, int, int, int] = (0, 0, 0, 0)

    def __init__(self, planner, arms, num_states: int, period: float, initial_filter_state=None):
        super().__init__()
        if not float(period) > 0.0:
            raise ConfigError(
                f"control_period: the one-system tick is sampled, expected > 0 [s], got {period!r}"
            )
        if len(arms) != 2:
            raise ConfigError(f"arms: expected the two contacts' arms, got {len(arms)}")
        n_x, n_ext, per_contact, n_filter = self.SIZES
        self._planner, self._period = planner, float(period)
        self._arms = list(arms)
        self._per_contact = per_contact
        x0 = (
            np.zeros(n_filter)
            if initial_filter_state is None
            else np.asarray(initial_filter_state, float)
        )
        if x0.shape != (n_filter,):
            raise ConfigError(f"initial_filter_state: expected shape ({n_filter},), got {x0.shape}")
        self._state = self.DeclareVectorInputPort("plant_state", int(num_states))
        self._forces = self.DeclareVectorInputPort("grasp_forces", per_contact * len(arms))
        self._xdes = self.DeclareVectorInputPort("desired_object_state", n_x)
        self._eta = self.DeclareVectorInputPort("desired_internal_force", 1)
        self._fext = self.DeclareVectorInputPort("desired_external_force", n_ext)
        self._filt = self.DeclareDiscreteState(x0)
        self._actuation, self._saturated = {}, {}
        for arm in self._arms:
            arm.tau = self.DeclareDiscreteState(arm.n)
            arm.sat = self.DeclareDiscreteState(arm.n)
            if arm.fc.size:
                arm.delta = self.DeclareDiscreteState(int(arm.fc.size))
            # the held torques and flags are state: read by the plant and the loggers in C++
            self._actuation[arm.name] = self.DeclareStateOutputPort(
                f"{arm.name}.actuation", arm.tau
            )
            self._saturated[arm.name] = self.DeclareStateOutputPort(
                f"{arm.name}.torque_saturated", arm.sat
            )
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._update)
        law_params, planner_params, warm_up_plan = self._kernels()
        for arm in self._arms:
            arm.args = (*arm.model.packed, law_params(arm.law))
        self._plan_params = planner_params(planner)
        warm_up_plan(self._plan_params, discrete=True)

    # ports
    def get_input_port_plant_state(self):
        """The ``plant_state`` input port."""
        return self._state

    def get_input_port_grasp_forces(self):
        """The ``grasp_forces`` input port."""
        return self._forces

    def get_output_port_actuation(self, arm: str):
        """``<arm>.actuation``: that arm's held torques [N·m]."""
        return self._actuation[arm]

    def get_output_port_torque_saturated(self, arm: str):
        """``<arm>.torque_saturated``."""
        return self._saturated[arm]

    @property
    def arms(self) -> tuple[str, ...]:
        """The arms' names, contact order."""
        return tuple(a.name for a in self._arms)

    @staticmethod
    def _kernels():
        """(the arm law's kernel parameters of a law, the planner's of a planner, the plan
        kernel's warm-up) of the variant's kernel module."""
        raise NotImplementedError

    def _plan(self, x_des, eta, F_ext, x_plus):
        """(references per arm, desired contact forces per arm)."""
        raise NotImplementedError

    def _arm_tick(self, arm, x_arm, force, ref, fdes, delta):
        """(status, τ, δ̇) of the arm's compiled kernel."""
        raise NotImplementedError

    def _arm_reference(self, arm, x_arm, force, ref, fdes, delta):
        """(τ, δ̇) of the arm's numpy law (raises its named errors)."""
        raise NotImplementedError

    @names_bad_inputs
    def _update(self, context, discrete_state):
        from drake_coop.math.fast.saturation import saturate_into

        x_des, F_ext = self._xdes.Eval(context), self._fext.Eval(context)
        eta = float(self._eta.Eval(context)[0])
        x_plus = context.get_discrete_state(self._filt).get_value()
        refs, F_c = self._plan(x_des, eta, F_ext, x_plus)
        x = self._state.Eval(context)
        forces = self._forces.Eval(context)
        for k, arm in enumerate(self._arms):
            delta = np.zeros(arm.components)
            if arm.delta is not None:
                delta[arm.fc] = context.get_discrete_state(arm.delta).get_value()
            x_arm = x[arm.index]
            force = self._arm_force(forces, k)
            status, tau, rate = self._arm_tick(arm, x_arm, force, refs[k], F_c[k], delta)
            if status != 0:
                raise_for_bad_inputs(self, context)  # a bad input is named, not computed with
                tau, rate = self._arm_reference(arm, x_arm, force, refs[k], F_c[k], delta)
            clipped = saturate_into(
                np.asarray(tau, float),
                arm.limits,
                discrete_state.get_mutable_vector(arm.tau).get_mutable_value(),
                discrete_state.get_mutable_vector(arm.sat).get_mutable_value(),
            )
            if arm.delta is not None and not clipped:  # anti-windup: δ holds while clipped
                discrete_state.get_mutable_vector(arm.delta).SetFromVector(
                    delta[arm.fc] + self._period * rate[arm.fc]
                )
        discrete_state.get_mutable_vector(self._filt).SetFromVector(
            self._planner.filter_step(x_plus, F_c, self._period)
        )

    def _arm_force(self, forces, k):
        s = self._per_contact * k
        return forces[s : s + self._per_contact]


class DistributedImpedance3dTick(_OneSystemTick):
    """Both arms and the planner of 3-D distributed impedance in one sampled update (module
    docstring), with the kernels of
    :class:`~drake_coop.systems.distributed_impedance_3d.HandImpedanceController` and
    :class:`~drake_coop.systems.distributed_impedance_3d.SpatialReferencePlannerSystem`.

    .. pydrake_system::

        name: DistributedImpedance3dTick
        input_ports:
        - plant_state
        - grasp_forces
        - desired_object_state
        - desired_internal_force
        - desired_external_force
        output_ports:
        - <arm>.actuation
        - <arm>.torque_saturated

    Args:
        planner: the :class:`~drake_coop.math.distributed_spatial.SpatialReferencePlanner`.
        arms: the two :class:`TickArm` (contact order; laws ``SpatialArmImpedanceLaw``).
        num_states: the plant's state size. period: T > 0 [s].
        initial_filter_state: X̃₊ at t = 0, size 12 (default zeros).
    """

    SIZES = (18, 6, 6, 12)

    @staticmethod
    def _kernels():
        from drake_coop.math.fast import distributed_spatial as kernels

        return kernels.hand_law_params, kernels.planner_params, kernels.warm_up_plan

    def _plan(self, x_des, eta, F_ext, x_plus):
        from drake_coop.math.fast.distributed_spatial import plan_two_hands

        status, refs, F_c, _ = plan_two_hands(x_des, eta, F_ext, x_plus, self._plan_params)
        if status != 0:  # the numpy planner names the error (or gives the plan)
            refs, F_c, _ = self._planner.plan(x_des, eta, F_ext, x_plus)
        return refs, F_c

    def _arm_tick(self, arm, x_arm, force, ref, fdes, delta):
        from drake_coop.math.fast.distributed_spatial import hand_tick_from_state

        return hand_tick_from_state(x_arm, force, ref, fdes, delta, *arm.args)

    def _arm_reference(self, arm, x_arm, force, ref, fdes, delta):
        n = arm.n
        s = arm.model.evaluate(x_arm[:n], x_arm[n:])
        return arm.law.step(
            s.M, s.c, s.J, s.Jdot_qdot, s.q, s.v, s.p[0], s.R[0], force, ref, fdes, delta
        )


class DistributedImpedanceTick(_OneSystemTick):
    """Both arms and the planner of planar distributed impedance in one sampled update (module
    docstring), with the kernels of
    :class:`~drake_coop.systems.distributed_impedance.ArmImpedanceController` and
    :class:`~drake_coop.systems.distributed_impedance.ReferencePlanner` (two 2-joint arms, two
    contacts).

    .. pydrake_system::

        name: DistributedImpedanceTick
        input_ports:
        - plant_state
        - grasp_forces
        - desired_object_state
        - desired_internal_force
        - desired_external_force
        output_ports:
        - <arm>.actuation
        - <arm>.torque_saturated

    Args:
        planner: the :class:`~drake_coop.math.distributed_planner.DistributedReferencePlanner`
            (two contacts).
        arms: the two :class:`TickArm` (contact order; laws ``ArmImpedanceLaw``, 2 joints).
        num_states: the plant's state size. period: T > 0 [s].
        initial_filter_state: X̃₊ at t = 0, size 4 (default zeros).
    """

    SIZES = (9, 3, 3, 4)

    def __init__(self, planner, arms, num_states, period, initial_filter_state=None):
        bad = [a.name for a in arms if a.n != 2]
        if bad or planner.n != 2:
            raise ConfigError(
                f"arms: the planar one-system tick takes two 2-joint arms, got {bad or arms}"
            )
        super().__init__(planner, arms, num_states, period, initial_filter_state)

    @staticmethod
    def _kernels():
        from drake_coop.math.fast import distributed as kernels

        return kernels.arm_law_params, kernels.planner_params, kernels.warm_up_plan

    def _plan(self, x_des, eta, F_ext, x_plus):
        from drake_coop.math.fast.distributed import plan_two_contacts

        status, refs, F_c, _, _ = plan_two_contacts(x_des, eta, F_ext, x_plus, self._plan_params)
        if status != 0:  # the numpy planner names the error (or gives the plan)
            refs, F_c, _, _ = self._planner.plan(x_des, eta, F_ext, x_plus)
        return refs, F_c

    def _arm_force(self, forces, k):
        return forces[3 * k : 3 * k + 2]  # (x, y) of the fingertip's world force (x, y, z)

    def _arm_tick(self, arm, x_arm, force, ref, fdes, delta):
        from drake_coop.math.fast.distributed import arm_tick_from_state

        return arm_tick_from_state(x_arm, force, ref, fdes, delta, *arm.args)

    def _arm_reference(self, arm, x_arm, force, ref, fdes, delta):
        n = arm.n
        s = arm.model.evaluate(x_arm[:n], x_arm[n:])
        return arm.law.step(
            s.M, s.c, s.J[:2], s.Jdot_qdot[:2], s.p[0][:2], s.J[:2] @ s.v, force, ref, fdes, delta
        )
