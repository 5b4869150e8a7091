"""Abdallah's controller as one continuous-time system, compiled: the float fast path of
:func:`drake_coop.systems.object_impedance.add_object_impedance_controller` for a continuous
controller (``control_period = 0``, ``fast=True``).

The composable systems of :mod:`drake_coop.systems.object_impedance` evaluate the law in five
Python systems at every evaluation of the actuation (each integrator stage), on AutoDiffXd-capable
code; this system evaluates the same law in one compiled call
(:class:`~drake_coop.systems.object_impedance_compiled.CompiledObjectImpedance`), once per
change of its inputs or state (a cache entry). Same numbers
(``tests/systems/test_object_impedance_continuous.py``); float only, so the linear analysis
(which converts the loop to AutoDiffXd) keeps the composable systems.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.law_ports import LawPorts
from drake_coop.systems.object_impedance_compiled import CompiledObjectImpedance

__all__ = ["ObjectImpedanceContinuous"]


class _Evaluation(NamedTuple):
    tau: np.ndarray  #: clipped torques [N·m], size n
    saturated: np.ndarray  #: per joint 1.0 where clipped, size n
    rates: np.ndarray  #: ξ̇, the Eq. (15) integrals' rates, size pairs


class ObjectImpedanceContinuous(LawPorts, LeafSystem):
    """Abdallah's whole controller in continuous time (float, compiled).

    .. pydrake_system::

        name: ObjectImpedanceContinuous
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

    Ports: as :class:`~drake_coop.systems.object_impedance_tick.ObjectImpedanceTick`'s
    (arm_state (q [rad], q̇ [rad/s]) size 2n; grasp_forces [N, N·m]; desired_object_pose
    (p* [m], rpy* [rad]); desired_wrench F* [N, N·m]; joint_reference q* [rad] size n;
    desired_interaction_forces f*_ij [N]); actuation: τ [N·m] clipped to the arm model's effort
    limits, size n; torque_saturated: per joint 1 where τ is clipped, else 0.

    State: when k_I > 0, the Eq. (15) integrals ξ (continuous, ξ̇ = the internal-force error
    as in the composable :class:`~drake_coop.systems.internal_force_pi.InternalForcePI`, which
    has no anti-windup in continuous time either).

    Args:
        law: the controller's :class:`~drake_coop.math.object_impedance_law.ObjectImpedanceLaw`.
        arm_model: the controller's :class:`~drake_coop.systems.arm_model.ArmModel` (float).
    """

    def __init__(self, law, arm_model: ArmModel):
        super().__init__()
        self._impl = CompiledObjectImpedance(law, arm_model, "ObjectImpedanceContinuous")
        n, npairs = law.n, len(law.pairs)
        self._law, self._n, self._npairs = law, n, npairs
        self._state_port = self.DeclareVectorInputPort("arm_state", 2 * n)
        self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * law.k)
        self._declare_references(n, npairs)
        self._with_integral = law.k_i > 0.0
        if self._with_integral:
            self.DeclareContinuousState(npairs)
        self._no_xi = np.zeros(npairs)
        placeholder = _Evaluation(np.zeros(n), np.zeros(n), np.zeros(npairs))
        self._cache = self.DeclareCacheEntry(
            "law",
            ValueProducer(lambda: AbstractValue.Make(placeholder), self._evaluate),
            prerequisites_of_calc={self.all_input_ports_ticket(), self.all_state_ticket()},
        )
        ticket = {self._cache.ticket()}
        self._actuation = self.DeclareVectorOutputPort(
            "actuation",
            n,
            lambda c, o: o.SetFromVector(self._cache.Eval(c).tau),
            prerequisites_of_calc=ticket,
        )
        self._saturated = self.DeclareVectorOutputPort(
            "torque_saturated",
            n,
            lambda c, o: o.SetFromVector(self._cache.Eval(c).saturated),
            prerequisites_of_calc=ticket,
        )
        self.load_time_s = self._impl.load_time_s

    def get_input_port_arm_state(self):
        """The ``arm_state`` input port."""
        return self._state_port

    def internal_force_integral(self, context) -> np.ndarray:
        """The Eq. (15) integrals ξ in ``context`` (zeros when k_I = 0)."""
        if not self._with_integral:
            return self._no_xi.copy()
        return context.get_continuous_state_vector().CopyToVector()

    def DoCalcTimeDerivatives(self, context, derivatives):
        """ξ̇ (when k_I > 0)."""
        if self._with_integral:
            derivatives.get_mutable_vector().SetFromVector(self._cache.Eval(context).rates)

    @names_bad_inputs
    def _evaluate(self, context, value):
        xi = (
            context.get_continuous_state_vector().CopyToVector()
            if self._with_integral
            else self._no_xi
        )
        tau, rates = self._impl.tick(
            self._state_port.Eval(context),
            self._forces.Eval(context),
            self._pose_des.Eval(context),
            self._wrench_des.Eval(context),
            self._q_ref.Eval(context),
            self._f_ref.Eval(context),
            xi,
        )
        out, flags = np.empty(self._n), np.empty(self._n)
        self._impl.saturate(tau, out, flags)
        value.set_value(_Evaluation(out, flags, rates))
