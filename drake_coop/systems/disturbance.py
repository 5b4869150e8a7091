"""A step external wrench on the object (the disturbance input of the scenarios)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from drake_coop.errors import ShapeError
from drake_coop.plant.adapter import paper_to_spatial_force


class ObjectWrenchDisturbance(LeafSystem):
    """Applies a wrench (papers' order: force [N], torque [N·m], world frame, at the body origin)
    to a body from ``start_time`` on; zero before. Output for the plant's
    ``applied_spatial_force`` input.

    .. pydrake_system::

        name: ObjectWrenchDisturbance
        output_ports:
        - applied_spatial_force

    Args:
        body: the body the wrench acts on (the object).
        wrench: (f_x, f_y, f_z, τ_x, τ_y, τ_z), shape (6,).
        start_time: when the step starts [s].
    """

    def __init__(self, body, wrench, start_time: float):
        super().__init__()
        w = np.asarray(wrench, dtype=float)
        if w.shape != (6,):
            raise ShapeError(f"wrench: expected shape (6,) (force, torque), got {w.shape}")
        self._body_index = body.index()
        self._wrench = w
        self._start = float(start_time)
        self.DeclareAbstractOutputPort("applied_spatial_force",
                                       lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, output):
        F = ExternallyAppliedSpatialForce()
        F.body_index = self._body_index
        F.p_BoBq_B = np.zeros(3)
        on = context.get_time() >= self._start
        F.F_Bq_W = paper_to_spatial_force(self._wrench if on else np.zeros(6))
        output.set_value([F])
