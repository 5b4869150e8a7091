"""The ports of Abdallah's law that the one-system controllers share (the sampled and the
continuous compiled object-impedance systems, the finger controller): the grasp forces, the
four references and the actuation and saturation outputs, with their accessors. No kernel is
imported here (numba's import costs ~0.5 s; only systems that run a kernel pay it)."""

from __future__ import annotations

__all__ = ["LawPorts"]


class LawPorts:
    """The ports the compiled systems share: the grasp forces (``self._forces``), the four
    references (declared by :meth:`_declare_references`, in this order after the
    measurements), the actuation and the saturation flags (``self._actuation``,
    ``self._saturated``), and the law (``self._law``)."""

    def _declare_references(self, n, npairs):
        self._pose_des = self.DeclareVectorInputPort("desired_object_pose", 6)
        self._wrench_des = self.DeclareVectorInputPort("desired_wrench", 6)
        self._q_ref = self.DeclareVectorInputPort("joint_reference", n)
        self._f_ref = self.DeclareVectorInputPort("desired_interaction_forces", npairs)

    @property
    def law(self):
        """The numpy reference law this system compiles."""
        return self._law

    def get_input_port_grasp_forces(self):
        """The ``grasp_forces`` input port."""
        return self._forces

    def get_input_port_desired_object_pose(self):
        """The ``desired_object_pose`` input port."""
        return self._pose_des

    def get_input_port_desired_wrench(self):
        """The ``desired_wrench`` input port."""
        return self._wrench_des

    def get_input_port_joint_reference(self):
        """The ``joint_reference`` input port."""
        return self._q_ref

    def get_input_port_desired_interaction_forces(self):
        """The ``desired_interaction_forces`` input port."""
        return self._f_ref

    def get_output_port_actuation(self):
        """The ``actuation`` output port."""
        return self._actuation

    def get_output_port_torque_saturated(self):
        """The ``torque_saturated`` output port."""
        return self._saturated
