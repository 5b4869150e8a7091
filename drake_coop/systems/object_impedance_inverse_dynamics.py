"""Abdallah's primary task and closed-chain inverse dynamics (Eqs. 10-11, 20-22) as a Drake
system (overview: :mod:`drake_coop.systems.object_impedance`)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer

from drake_coop.math.control.saturation import saturate
from drake_coop.math.object_impedance_law import ObjectImpedanceLaw
from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.object_pose_vector import POSE_SIZE, arm_kinematics_value, vector_to_pose

__all__ = ["ObjectImpedanceInverseDynamics", "ObjectImpedanceInverseDynamics_"]


@scalar_template("ObjectImpedanceInverseDynamics_", __name__)
def ObjectImpedanceInverseDynamics_(T):
    class Impl(LeafSystem_[T]):
        """Primary object impedance with closed-chain inverse dynamics, Abdallah Eqs. (10)–(11),
        (20)–(22).

        Per evaluation, with r_i = p_i − p_O from the estimated pose:
        G (Eq. 4), h with the relative accelerations a_rel (Eq. 3), E for the grasp and task
        (Sec. IV closed form or numeric), Ĵ = EJ, Ĵ̇q̇ = EJ̇q̇, Ĝ = EGS⁺S, ĥ = Eh (Eq. 10);
        ÿ* = M_o⁻¹(F − F* − B_o ẏ − K_o Δy) (Eq. 22) with the angle-axis orientation error;
        q̈* = Ĵ⁺(Ĝÿ* + ĥ − Ĵ̇q̇) + N q̈*_ns (Eq. 21); τ = M q̈* + c − τ_f, τ_f = −Jᵀf (Eqs. 17, 20).
        M and c are the arms-only model's: no object dynamics.

        .. pydrake_system::

            name: ObjectImpedanceInverseDynamics
            input_ports:
            - arm_kinematics
            - grasp_forces
            - estimated_object_pose
            - estimated_object_velocity
            - estimated_external_wrench
            - desired_object_pose
            - desired_wrench
            - null_space_acceleration
            - relative_accelerations
            output_ports:
            - actuation
            - torque_saturated

        Ports:
            arm_kinematics: ArmState (abstract).
            grasp_forces: stacked f on the object [N, N·m].
            estimated_object_pose: (p_WO [m], R_WO row-major), size 12.
            estimated_object_velocity: ẏ = (v, ω) [m/s, rad/s], size 6.
            estimated_external_wrench: F [N, N·m], size 6.
            desired_object_pose: (p* [m], roll-pitch-yaw* [rad]) — xyz Euler angles, size 6.
            desired_wrench: F* [N, N·m], size 6.
            null_space_acceleration: q̈*_ns [rad/s²], size n.
            relative_accelerations: (a_rel_i, α_rel_i) per hand [m/s², rad/s²], size rows·k.
            actuation: joint torques τ [N·m] clipped to ``effort_limits``, size n.
            torque_saturated: per joint 1 where τ was clipped, else 0 (float), size n.

        Args:
            law: the controller's ObjectImpedanceLaw (task, gains, projector, annihilator).
            effort_limits: per-joint torque limits [N·m], shape (n,) (None: unlimited).
        """

        def _construct(self, law, effort_limits=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._law = law
            self._limits = (
                np.full(law.n, np.inf)
                if effort_limits is None
                else np.asarray(effort_limits, float)
            )
            n, k = law.n, law.k
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", arm_kinematics_value(law))
            self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * k)
            self._pose = self.DeclareVectorInputPort("estimated_object_pose", POSE_SIZE)
            self._vel = self.DeclareVectorInputPort("estimated_object_velocity", 6)
            self._wrench = self.DeclareVectorInputPort("estimated_external_wrench", 6)
            self._pose_des = self.DeclareVectorInputPort("desired_object_pose", 6)
            self._wrench_des = self.DeclareVectorInputPort("desired_wrench", 6)
            self._qdd_ns = self.DeclareVectorInputPort("null_space_acceleration", n)
            self._a_rel = self.DeclareVectorInputPort("relative_accelerations", law.rows * k)
            self._torque = self.DeclareCacheEntry(
                "saturated_torque",
                ValueProducer(
                    lambda: AbstractValue.Make((np.zeros(n), np.zeros(n))), self._calc_torque
                ),
                prerequisites_of_calc={self.all_input_ports_ticket()},
            )
            self._actuation = self.DeclareVectorOutputPort(
                "actuation",
                n,
                lambda c, o: o.SetFromVector(self._torque.Eval(c)[0]),
                prerequisites_of_calc={self._torque.ticket()},
            )
            self._saturated = self.DeclareVectorOutputPort(
                "torque_saturated",
                n,
                lambda c, o: o.SetFromVector(self._torque.Eval(c)[1]),
                prerequisites_of_calc={self._torque.ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._law, other._limits, converter=converter)

        @property
        def law(self) -> ObjectImpedanceLaw:
            """The per-tick law this system evaluates."""
            return self._law

        def get_input_port_arm_kinematics(self):
            """The ``arm_kinematics`` input port."""
            return self._kin

        def get_input_port_grasp_forces(self):
            """The ``grasp_forces`` input port."""
            return self._forces

        def get_input_port_estimated_object_pose(self):
            """The ``estimated_object_pose`` input port."""
            return self._pose

        def get_input_port_estimated_object_velocity(self):
            """The ``estimated_object_velocity`` input port."""
            return self._vel

        def get_input_port_estimated_external_wrench(self):
            """The ``estimated_external_wrench`` input port."""
            return self._wrench

        def get_input_port_desired_object_pose(self):
            """The ``desired_object_pose`` input port."""
            return self._pose_des

        def get_input_port_desired_wrench(self):
            """The ``desired_wrench`` input port."""
            return self._wrench_des

        def get_input_port_null_space_acceleration(self):
            """The ``null_space_acceleration`` input port."""
            return self._qdd_ns

        def get_input_port_relative_accelerations(self):
            """The ``relative_accelerations`` input port."""
            return self._a_rel

        def get_output_port_actuation(self):
            """The ``actuation`` output port."""
            return self._actuation

        def get_output_port_torque_saturated(self):
            """The ``torque_saturated`` output port."""
            return self._saturated

        @names_bad_inputs
        def _calc_torque(self, context, value):
            s = self._kin.Eval(context)
            p_O, R_O = vector_to_pose(self._pose.Eval(context))
            tau = self._law.torque(
                s.M,
                s.c,
                s.J,
                s.Jdot_qdot,
                s.v,
                self._forces.Eval(context),
                s.p,
                p_O,
                R_O,
                self._vel.Eval(context),
                self._wrench.Eval(context),
                self._pose_des.Eval(context),
                self._wrench_des.Eval(context),
                self._qdd_ns.Eval(context),
                self._a_rel.Eval(context).reshape(self._law.k, self._law.rows),
                s.M_factor,
            )
            value.set_value(saturate(tau, self._limits))

    return Impl


ObjectImpedanceInverseDynamics = ObjectImpedanceInverseDynamics_[None]
