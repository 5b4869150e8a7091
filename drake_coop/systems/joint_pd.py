"""Joint-space hold controller: gravity and contact-force compensation plus joint PD.

The default scenario ``hold_posture`` uses it to hold the initial grasp until the object-level
controllers take over. It is not one of the papers' controllers; it is the baseline they are
compared with (one joint controller per arm, as robosuite/franka_ros do).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_coop.errors import NonFiniteError
from drake_coop.math import as_gain_vector
from drake_coop.math.control.saturation import saturate
from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems._scalar import scalar_template


@scalar_template("JointPdController_", __name__)
def JointPdController_(T):
    class Impl(LeafSystem_[T]):
        """τ = −τ_g(q) + Jᵀf + K_p (q* − q) − K_d q̇.

        −τ_g cancels gravity on the arms; Jᵀf cancels the torques the measured grasp forces f
        exert on the arms (τ_f = −Jᵀf, Abdallah Eq. 17), so at rest the PD terms see no load.

        .. pydrake_system::

            name: JointPdController
            input_ports:
            - arm_state
            - grasp_forces
            - desired_positions
            output_ports:
            - actuation
            - torque_saturated

        Ports:
            arm_state: (q [rad], q̇ [rad/s]) of the arms, papers' joint order, size 2n.
            grasp_forces: stacked f from the grasp force sensor [N, N·m].
            desired_positions: q* [rad], size n.
            actuation: joint torques τ [N·m] clipped to the arm model's effort limits, size n.
            torque_saturated: per joint 1 where τ was clipped, else 0, size n.

        Args:
            arm_model: the controller's ArmModel (arms only).
            kp: joint stiffness [N·m/rad], scalar or shape (n,).
            kd: joint damping [N·m·s/rad], scalar or shape (n,).
        """

        def _construct(self, arm_model, kp, kd, converter=None):
            LeafSystem_[T].__init__(self, converter)
            n = arm_model.n
            self._source_model = arm_model
            self._model = arm_model.to_scalar(T)
            self._kp_in, self._kd_in = kp, kd
            self._kp = as_gain_vector("kp", kp, n, strict=False)
            self._kd = as_gain_vector("kd", kd, n, strict=False)
            self._n = n
            self._state = self.DeclareVectorInputPort("arm_state", 2 * n)
            self._forces = self.DeclareVectorInputPort("grasp_forces", sum(arm_model.dims))
            self._desired = self.DeclareVectorInputPort("desired_positions", n)
            self._limits = np.asarray(arm_model.effort_limits, float)
            self._actuation = self.DeclareVectorOutputPort(
                "actuation", n, lambda c, o: o.SetFromVector(self._torque(c)[0])
            )
            self._saturated = self.DeclareVectorOutputPort(
                "torque_saturated", n, lambda c, o: o.SetFromVector(self._torque(c)[1])
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other._source_model, other._kp_in, other._kd_in, converter=converter
            )

        def get_input_port_arm_state(self):
            """The ``arm_state`` input port."""
            return self._state

        def get_input_port_grasp_forces(self):
            """The ``grasp_forces`` input port."""
            return self._forces

        def get_input_port_desired_positions(self):
            """The ``desired_positions`` input port."""
            return self._desired

        def get_output_port_actuation(self):
            """The ``actuation`` output port."""
            return self._actuation

        def get_output_port_torque_saturated(self):
            """The ``torque_saturated`` output port."""
            return self._saturated

        @names_bad_inputs
        def _torque(self, context):
            x = self._state.Eval(context)
            q, v = x[: self._n], x[self._n :]
            s = self._model.evaluate(q, v)
            f = self._forces.Eval(context)
            tau_g = self._model.plant.CalcGravityGeneralizedForces(self._model.context)
            tau = -tau_g + s.J.T @ f + self._kp * (self._desired.Eval(context) - q) - self._kd * v
            if T is float and not np.all(np.isfinite(tau)):
                raise NonFiniteError(f"tau: the joint PD law produced non-finite values {tau}")
            return saturate(tau, self._limits)

    return Impl


JointPdController = JointPdController_[None]
