"""Abdallah's interaction-force loop (Eq. 15) as a Drake system (overview:
:mod:`drake_coop.systems.object_impedance`)."""

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_coop.errors import ConfigError
from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.object_pose_vector import arm_kinematics_value

__all__ = ["InternalForcePI", "InternalForcePI_"]


@scalar_template("InternalForcePI_", __name__)
def InternalForcePI_(T):
    class Impl(LeafSystem_[T]):
        """Interaction-force PI loop, Abdallah Eq. (15): a_rel from measured contact forces.

        f_ij = (f_i − f_j)·u_ij per pair (squeeze positive), a = k_P e + k_I ∫e dt with
        e = f*_ij − f_ij, and a_rel_i = +a u_ij, a_rel_j = −a u_ij (both contacts approach for
        a > 0; zero net wrench, so the object task is not disturbed). The integral is a state
        only when k_I > 0: continuous (``period`` = 0) or discrete, updated every ``period``.
        Anti-windup: the integral is clamped to ±integral_limit.

        .. pydrake_system::

            name: InternalForcePI
            input_ports:
            - arm_kinematics
            - grasp_forces
            - desired_interaction_forces
            output_ports:
            - relative_accelerations
            - interaction_forces

        Ports:
            arm_kinematics: ArmState (abstract); contact points p_i (and J, q̇ for the hands'
                twists when the relative-velocity damping k_V, k_Ω is on).
            grasp_forces: stacked f on the object [N, N·m].
            desired_interaction_forces: f*_ij per pair [N].
            relative_accelerations: (a_rel_i [m/s²], α_rel_i [rad/s²]) per hand (or a_rel_i per
                finger), size rows·k.
            interaction_forces: measured f_ij per pair [N].

        Args:
            law: the controller's ObjectImpedanceLaw (pairs, k_P, k_I, clamp).
            period: 0 (continuous integral) or the discrete update period [s].
        """

        def _construct(self, law, period=0.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._law, self._period = law, float(period)
            if self._period < 0:
                raise ConfigError(f"period: expected >= 0 [s], got {self._period}")
            npairs = len(law.pairs)
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", arm_kinematics_value(law))
            self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * law.k)
            self._ref = self.DeclareVectorInputPort("desired_interaction_forces", npairs)
            self._integral = None
            if law.k_i > 0.0:
                if self._period > 0.0:
                    self._integral = self.DeclareDiscreteState(npairs)
                    self.DeclarePeriodicDiscreteUpdateEvent(
                        self._period, 0.0, self._discrete_update
                    )
                else:
                    self._integral = self.DeclareContinuousState(npairs)
            self._arel = self.DeclareVectorOutputPort(
                "relative_accelerations", law.rows * law.k, self._calc_arel
            )
            self._fij = self.DeclareVectorOutputPort("interaction_forces", npairs, self._calc_fij)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._law, other._period, converter=converter)

        def get_input_port_arm_kinematics(self):
            """The ``arm_kinematics`` input port."""
            return self._kin

        def get_input_port_grasp_forces(self):
            """The ``grasp_forces`` input port."""
            return self._forces

        def get_input_port_desired_interaction_forces(self):
            """The ``desired_interaction_forces`` input port."""
            return self._ref

        def get_output_port_relative_accelerations(self):
            """The ``relative_accelerations`` output port."""
            return self._arel

        def get_output_port_interaction_forces(self):
            """The ``interaction_forces`` output port."""
            return self._fij

        def _xi(self, context):
            if self._integral is None:
                return np.zeros(len(self._law.pairs))
            if self._period > 0.0:
                return context.get_discrete_state(self._integral).get_value()
            return context.get_continuous_state_vector().CopyToVector()

        def _pi(self, context):
            s = self._kin.Eval(context)
            law = self._law
            twists = s.J @ s.v if (law.k_v > 0.0 or law.k_w > 0.0) else None
            return law.interaction(
                s.p, self._forces.Eval(context), self._ref.Eval(context), self._xi(context), twists
            )

        @names_bad_inputs
        def _calc_arel(self, context, output):
            output.SetFromVector(self._pi(context)[0].reshape(-1))

        @names_bad_inputs
        def _calc_fij(self, context, output):
            output.SetFromVector(self._pi(context)[1])

        def DoCalcTimeDerivatives(self, context, derivatives):
            """The continuous variant's state rate (period 0): the integral of the internal-force
            error."""
            if self._integral is not None and self._period == 0.0:
                derivatives.get_mutable_vector().SetFromVector(self._pi(context)[2])

        def _discrete_update(self, context, discrete_state):
            discrete_state.get_mutable_vector(self._integral).SetFromVector(
                self._xi(context) + self._period * self._pi(context)[2]
            )

    return Impl


InternalForcePI = InternalForcePI_[None]
