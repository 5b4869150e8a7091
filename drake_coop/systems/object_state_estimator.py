"""Abdallah's object state estimator (Eqs. 18-19) as a Drake system: the object's pose from the
hands' kinematics, its velocity and the quasi-static external wrench (overview:
:mod:`drake_coop.systems.object_impedance`)."""

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer

from drake_coop.math.object_impedance_law import ObjectImpedanceLaw
from drake_coop.systems._ports import names_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.object_pose_vector import POSE_SIZE, arm_kinematics_value, pose_to_vector

__all__ = ["ObjectEstimate", "ObjectStateEstimator", "ObjectStateEstimator_"]


class ObjectEstimate(NamedTuple):
    """One evaluation of :class:`ObjectStateEstimator` (its cache entry)."""

    pose: np.ndarray  #: (p_WO [m], R_WO row-major), size 12
    velocity: np.ndarray  #: ẏ = (v [m/s], ω [rad/s]), size 6
    wrench: np.ndarray  #: F = (force [N], torque about O [N·m]), size 6


@scalar_template("ObjectStateEstimator_", __name__)
def ObjectStateEstimator_(T):
    class Impl(LeafSystem_[T]):
        """Object pose, velocity (Abdallah Eq. 19) and external wrench (Eq. 18) from the arms.

        The pose comes from the hands' kinematics and the grasp offsets X_HO (object frame in
        each hand's grasp frame, fixed at grasp time): each hand gives X_WO = X_WH·X_HO; the
        position is their mean and the orientation their quaternion mean. With G built from
        r_i = p_i − p_O: ẏ = G⁺Jq̇ and F = −Gᵀf − m ĝ with ĝ = (g; r_G × g). Computed by
        :meth:`drake_coop.math.object_impedance_law.ObjectImpedanceLaw.estimate`.

        .. pydrake_system::

            name: ObjectStateEstimator
            input_ports:
            - arm_kinematics
            - grasp_forces
            output_ports:
            - estimated_object_pose
            - estimated_object_velocity
            - estimated_external_wrench

        Ports:
            arm_kinematics: :class:`~drake_coop.systems.arm_model.ArmState` (abstract).
            grasp_forces: stacked contact forces f on the object, (f_i, t_i) per hand [N, N·m].
            estimated_object_pose: (p_WO [m], R_WO row-major), size 12.
            estimated_object_velocity: ẏ = (v [m/s], ω [rad/s]), size 6.
            estimated_external_wrench: F = (force [N], torque about O [N·m]), size 6.

        Args:
            law: the controller's :class:`~drake_coop.math.object_impedance_law.ObjectImpedanceLaw`.
        """

        def _construct(self, law, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._law = law
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", arm_kinematics_value(law))
            self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * law.k)
            placeholder = ObjectEstimate(np.zeros(POSE_SIZE), np.zeros(6), np.zeros(6))
            self._cache = self.DeclareCacheEntry(
                "estimate",
                ValueProducer(lambda: AbstractValue.Make(placeholder), self._calc_estimate),
                prerequisites_of_calc={self.all_input_ports_ticket()},
            )
            self._pose = self.DeclareVectorOutputPort(
                "estimated_object_pose",
                POSE_SIZE,
                self._out_pose,
                prerequisites_of_calc={self._cache.ticket()},
            )
            self._velocity = self.DeclareVectorOutputPort(
                "estimated_object_velocity",
                6,
                self._out_velocity,
                prerequisites_of_calc={self._cache.ticket()},
            )
            self._wrench = self.DeclareVectorOutputPort(
                "estimated_external_wrench",
                6,
                self._out_wrench,
                prerequisites_of_calc={self._cache.ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._law, converter=converter)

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

        def get_output_port_estimated_object_pose(self):
            """The ``estimated_object_pose`` output port."""
            return self._pose

        def get_output_port_estimated_object_velocity(self):
            """The ``estimated_object_velocity`` output port."""
            return self._velocity

        def get_output_port_estimated_external_wrench(self):
            """The ``estimated_external_wrench`` output port."""
            return self._wrench

        @names_bad_inputs
        def _calc_estimate(self, context, value):
            s = self._kin.Eval(context)
            p_O, R_O, ydot, F = self._law.estimate(s.p, s.R, s.J, s.v, self._forces.Eval(context))
            value.set_value(ObjectEstimate(pose_to_vector(p_O, R_O), ydot, F))

        def _out_pose(self, context, output):
            output.SetFromVector(self._cache.Eval(context).pose)

        def _out_velocity(self, context, output):
            output.SetFromVector(self._cache.Eval(context).velocity)

        def _out_wrench(self, context, output):
            output.SetFromVector(self._cache.Eval(context).wrench)

    return Impl


ObjectStateEstimator = ObjectStateEstimator_[None]
