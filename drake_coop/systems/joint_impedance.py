"""Abdallah's secondary task, the joint impedance in the closed-chain null space (Eq. 22), as a
Drake system (overview: :mod:`drake_coop.systems.object_impedance`)."""

from pydrake.systems.framework import LeafSystem_

from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.object_pose_vector import arm_kinematics_value

__all__ = ["JointImpedance", "JointImpedance_"]


@scalar_template("JointImpedance_", __name__)
def JointImpedance_(T):
    class Impl(LeafSystem_[T]):
        """Secondary task q̈*_ns = M_j⁻¹(τ_f − B_j q̇ − K_j Δq), Abdallah Eq. (22) (M_j = M
        allowed).

        τ_f = −Jᵀf (Eq. 17) from the measured grasp forces (dropped when the law's
        ``include_contact_torque`` is False).

        .. pydrake_system::

            name: JointImpedance
            input_ports:
            - arm_kinematics
            - grasp_forces
            - joint_reference
            output_ports:
            - null_space_acceleration

        Ports:
            arm_kinematics: ArmState (abstract).
            grasp_forces: stacked f on the object [N, N·m].
            joint_reference: q* [rad], size n.
            null_space_acceleration: q̈*_ns [rad/s²], size n.

        Args:
            law: the controller's ObjectImpedanceLaw (joint gains).
        """

        def _construct(self, law, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._law = law
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", arm_kinematics_value(law))
            self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * law.k)
            self._ref = self.DeclareVectorInputPort("joint_reference", law.n)
            self._qdd_ns = self.DeclareVectorOutputPort(
                "null_space_acceleration", law.n, self._calc
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._law, converter=converter)

        def get_input_port_arm_kinematics(self):
            """The ``arm_kinematics`` input port."""
            return self._kin

        def get_input_port_grasp_forces(self):
            """The ``grasp_forces`` input port."""
            return self._forces

        def get_input_port_joint_reference(self):
            """The ``joint_reference`` input port."""
            return self._ref

        def get_output_port_null_space_acceleration(self):
            """The ``null_space_acceleration`` output port."""
            return self._qdd_ns

        @names_bad_inputs
        def _calc(self, context, output):
            s = self._kin.Eval(context)
            output.SetFromVector(
                self._law.null_space_acceleration(
                    s.M,
                    s.J,
                    s.v,
                    s.q,
                    self._ref.Eval(context),
                    self._forces.Eval(context),
                    s.M_factor,
                )
            )

    return Impl


JointImpedance = JointImpedance_[None]
