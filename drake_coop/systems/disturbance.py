"""A step external wrench on the object (the disturbance input of the scenarios), a live push
(:class:`ObjectWrenchInput`) and the float-only wall-force reader of the contact task."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ExternallyAppliedSpatialForce, ExternallyAppliedSpatialForce_
from pydrake.systems.framework import LeafSystem, LeafSystem_

from drake_coop.errors import NonFiniteError, ShapeError
from drake_coop.plant.adapter import paper_to_spatial_force
from drake_coop.systems._scalar import scalar_template


@scalar_template("ObjectWrenchDisturbance_", __name__)
def ObjectWrenchDisturbance_(T):
    class Impl(LeafSystem_[T]):
        """Applies a wrench (papers' order: force [N], torque [N·m], world frame, at the body
        origin) to a body from ``start_time`` on; zero before. Output for the plant's
        ``applied_spatial_force`` input. Float and AutoDiffXd (the wrench carries no
        derivatives), so a diagram with a disturbance converts with ``ToAutoDiffXd()``.

        .. pydrake_system::

            name: ObjectWrenchDisturbance
            output_ports:
            - applied_spatial_force

        Args:
            body: the body the wrench acts on (the object).
            wrench: (f_x, f_y, f_z, τ_x, τ_y, τ_z), shape (6,).
            start_time: when the step starts [s].
        """

        def _construct(self, body, wrench, start_time: float, converter=None):
            LeafSystem_[T].__init__(self, converter)
            w = np.asarray(wrench, dtype=float)
            if w.shape != (6,):
                raise ShapeError(f"wrench: expected shape (6,) (force, torque), got {w.shape}")
            if not np.all(np.isfinite(w)):
                raise NonFiniteError(f"wrench: expected finite entries, got {w}")
            self._body = body
            self._body_index = body.index()
            self._wrench = w
            self._start = float(start_time)
            self._force = self.DeclareAbstractOutputPort(
                "applied_spatial_force",
                lambda: AbstractValue.Make([ExternallyAppliedSpatialForce_[T]()]),
                self._calc,
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._body, other._wrench, other._start, converter=converter)

        def get_output_port_applied_spatial_force(self):
            """The ``applied_spatial_force`` output port."""
            return self._force

        def _calc(self, context, output):
            F = ExternallyAppliedSpatialForce_[T]()
            F.body_index = self._body_index
            F.p_BoBq_B = np.zeros(3)
            on = context.get_time() >= self._start
            F.F_Bq_W = paper_to_spatial_force(self._wrench if on else np.zeros(6), T=T)
            output.set_value([F])

    return Impl


ObjectWrenchDisturbance = ObjectWrenchDisturbance_[None]


class ContactForceReader(LeafSystem):
    """Net point-contact force on one body from the plant's contact results (world frame) — the
    measured wall force of the contact task (not used by any controller).

    .. pydrake_system::

        name: ContactForceReader
        input_ports:
        - contact_results
        output_ports:
        - contact_force

    Args:
        plant: the MultibodyPlant. body: the body whose contact force is reported.
    """

    def __init__(self, plant, body):
        super().__init__()
        from pydrake.multibody.plant import ContactResults

        self._plant = plant
        self._body = body.index()
        self._inspector = None
        self._results = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults())
        )
        self._force = self.DeclareVectorOutputPort("contact_force", 3, self._calc)

    def get_input_port_contact_results(self):
        """The ``contact_results`` input port."""
        return self._results

    def get_output_port_contact_force(self):
        """The ``contact_force`` output port."""
        return self._force

    def _calc(self, context, output):
        results = self._results.Eval(context)
        f = np.zeros(3)
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            # contact_force() is the force on body B; the opposite acts on body A
            if info.bodyB_index() == self._body:
                f += info.contact_force()
            elif info.bodyA_index() == self._body:
                f -= info.contact_force()
        output.SetFromVector(f)


class ObjectWrenchInput(LeafSystem):
    """Applies the wrench on its input (papers' order: force [N], torque [N·m], world frame, at
    the body origin) to a body: a push a live session (``drake-coop live``) sets while the
    simulation runs. Float only.

    .. pydrake_system::

        name: ObjectWrenchInput
        input_ports:
        - wrench
        output_ports:
        - applied_spatial_force
        - force

    Ports:
        wrench: (f_x, f_y, f_z, τ_x, τ_y, τ_z) [N, N·m], size 6.
        applied_spatial_force: for the plant's ``applied_spatial_force`` input.
        force: the force part (f_x, f_y, f_z) [N], size 3 (the consistency monitor's known
            external force).
    """

    def __init__(self, body):
        super().__init__()
        self._body_index = body.index()
        self._wrench = self.DeclareVectorInputPort("wrench", 6)
        self._applied = self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc,
        )
        self._force = self.DeclareVectorOutputPort(
            "force", 3, lambda c, o: o.SetFromVector(self._wrench.Eval(c)[:3])
        )

    def get_input_port_wrench(self):
        """The ``wrench`` input port."""
        return self._wrench

    def get_output_port_applied_spatial_force(self):
        """The ``applied_spatial_force`` output port."""
        return self._applied

    def get_output_port_force(self):
        """The ``force`` output port."""
        return self._force

    def _calc(self, context, output):
        F = ExternallyAppliedSpatialForce()
        F.body_index = self._body_index
        F.p_BoBq_B = np.zeros(3)
        F.F_Bq_W = paper_to_spatial_force(np.asarray(self._wrench.Eval(context), float))
        output.set_value([F])
