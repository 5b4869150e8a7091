"""A Drake source for :class:`drake_coop.math.trajectories.PiecewiseQuintic` trajectories."""

import numpy as np
from pydrake.systems.framework import LeafSystem_

from drake_coop.systems._scalar import scalar_template


@scalar_template("QuinticTrajectorySource_", __name__)
def QuinticTrajectorySource_(T):
    class Impl(LeafSystem_[T]):
        """Outputs (q, q̇, q̈) of a PiecewiseQuintic at the context time (or q only).

        .. pydrake_system::

            name: QuinticTrajectorySource
            output_ports:
            - y0

        Args:
            trajectory: the PiecewiseQuintic (dimension d).
            with_derivatives: output (q, q̇, q̈), size 3d; else q, size d.
            sign: scale applied to the output (e.g. −1 for a reaction force).
        """

        def _construct(self, trajectory, with_derivatives=True, sign=1.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._traj, self._deriv, self._sign = trajectory, bool(with_derivatives), float(sign)
            d = trajectory.dim
            self._output = self.DeclareVectorOutputPort(
                "y0",
                3 * d if self._deriv else d,
                self._calc,
                prerequisites_of_calc={self.time_ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._traj, other._deriv, other._sign, converter=converter)

        def get_output_port_value(self):
            """(q, q̇, q̈) or q at the context's time."""
            return self._output

        def _calc(self, context, output):
            t = context.get_time()
            q, qd, qdd = self._traj.value(t.value() if hasattr(t, "value") else t)
            out = np.concatenate([q, qd, qdd]) if self._deriv else q
            output.SetFromVector(self._sign * out)

    return Impl


QuinticTrajectorySource = QuinticTrajectorySource_[None]
