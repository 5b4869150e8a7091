"""Drake sources for :class:`drake_coop.math.trajectories.PiecewiseQuintic` trajectories."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    BasicVector_,
    LeafSystem_,
    NumericParameterIndex,
    ValueProducer,
)

from drake_coop.errors import ConfigError
from drake_coop.math.control import trajectory_feedforward_wrench
from drake_coop.math.pose import rpy_rates_to_angular, rpy_to_rotation
from drake_coop.systems._scalar import scalar_template


def _declare_time_map(system, T) -> int:
    """Declares the numeric parameter (t₀, τ₀, r) mapping the context time t to the
    trajectory's time τ = τ₀ + r (t − t₀) (default (0, 0, 1): τ = t); returns its index."""
    return system.DeclareNumericParameter(BasicVector_[T](np.array([0.0, 0.0, 1.0])))


def _trajectory_time(system, context) -> tuple[float, float]:
    """(τ, r): the trajectory's time of ``context`` [s] and its rate dτ/dt."""
    t = context.get_time()
    if type(t) is float:  # a float context: its parameter is a float vector (no conversion)
        m = context.get_numeric_parameter(system._time_map).get_value()
        t0, tau0, r = float(m[0]), float(m[1]), float(m[2])
        return tau0 + r * (t - t0), r
    m = context.get_numeric_parameter(system._time_map).CopyToVector()
    t0, tau0, r = (v.value() if hasattr(v, "value") else float(v) for v in m)
    t = t.value() if hasattr(t, "value") else float(t)
    return tau0 + r * (t - t0), r


def _set_time_map(system, context, t0: float, tau0: float, rate: float) -> None:
    context.get_mutable_numeric_parameter(system._time_map).SetFromVector(
        np.array([t0, tau0, rate], float)
    )


class _TimeMapped:
    """The time map of a trajectory source (a live session's reset and path speed)."""

    def trajectory_time(self, context) -> float:
        """The trajectory's time τ at ``context`` [s]."""
        return _trajectory_time(self, context)[0]

    def set_time_map(self, context, t0: float, tau0: float, rate: float) -> None:
        """From context time ``t0`` on, the trajectory runs from τ₀ at ``rate`` (dτ/dt ≥ 0;
        its velocity and acceleration outputs scale by r and r²): a reset is (t, 0, 1), a
        path speed change (t, τ(t), r)."""
        _set_time_map(self, context, t0, tau0, rate)


@scalar_template("QuinticTrajectorySource_", __name__)
def QuinticTrajectorySource_(T):
    class Impl(LeafSystem_[T], _TimeMapped):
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
            self._time_map = _declare_time_map(self, T)
            self._output = self.DeclareVectorOutputPort(
                "y0",
                3 * d if self._deriv else d,
                self._calc,
                prerequisites_of_calc={
                    self.time_ticket(),
                    self.numeric_parameter_ticket(NumericParameterIndex(self._time_map)),
                },
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._traj, other._deriv, other._sign, converter=converter)

        def get_output_port_value(self):
            """(q, q̇, q̈) or q at the context's time."""
            return self._output

        def _calc(self, context, output):
            tau, r = _trajectory_time(self, context)
            q, qd, qdd = self._traj.value(tau)
            out = np.concatenate([q, r * qd, r * r * qdd]) if self._deriv else q
            # x · 1.0 is x exactly: skip the product for the usual sign
            output.SetFromVector(out if self._sign == 1.0 else self._sign * out)

    return Impl


QuinticTrajectorySource = QuinticTrajectorySource_[None]


@scalar_template("ObjectTrajectoryReference_", __name__)
def ObjectTrajectoryReference_(T):
    class Impl(LeafSystem_[T], _TimeMapped):
        """A moving object reference for Abdallah's object impedance: the desired pose of a
        PiecewiseQuintic of (x, y, z, roll, pitch, yaw) and the desired wrench F* that turns
        Eq. (1) into an impedance about it
        (:func:`~drake_coop.math.control.trajectory_feedforward_wrench`).

        .. pydrake_system::

            name: ObjectTrajectoryReference
            output_ports:
            - desired_object_pose
            - desired_wrench

        Ports:
            desired_object_pose: (p* [m], roll-pitch-yaw* [rad]) at the context time, size 6.
            desired_wrench: F* = F*_user + F*_ff [N, N·m], size 6 (F*_user alone without
                gains).

        Args:
            trajectory: PiecewiseQuintic of dimension 6.
            gains: :class:`~drake_coop.math.control.ObjectImpedanceGains` for the feedforward,
                or None (no feedforward).
            user_wrench: F*_user, shape (6,) (default zero).
            mass: the controller's object mass [kg]; inertia: the object's inertia about its
                mass centre in the object frame (3, 3) [kg·m²] (turned to world axes with the
                desired orientation).
        """

        def _construct(
            self,
            trajectory,
            gains=None,
            user_wrench=None,
            mass=0.0,
            inertia=None,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter)
            if trajectory.dim != 6:
                raise ConfigError(
                    f"trajectory: expected (x, y, z, roll, pitch, yaw), got dimension "
                    f"{trajectory.dim}"
                )
            self._traj, self._gains = trajectory, gains
            self._mass = float(mass)
            self._inertia = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, float)
            self._user = np.zeros(6) if user_wrench is None else np.asarray(user_wrench, float)
            self._time_map = _declare_time_map(self, T)
            # pose and wrench of one time, computed once (the controller reads both per tick)
            self._cache = self.DeclareCacheEntry(
                "reference",
                ValueProducer(
                    lambda: AbstractValue.Make((np.zeros(6), np.zeros(6))), self._calc_reference
                ),
                prerequisites_of_calc={
                    self.time_ticket(),
                    self.numeric_parameter_ticket(NumericParameterIndex(self._time_map)),
                },
            )
            self._pose = self.DeclareVectorOutputPort(
                "desired_object_pose",
                6,
                lambda c, o: o.SetFromVector(self._cache.Eval(c)[0]),
                prerequisites_of_calc={self._cache.ticket()},
            )
            self._wrench = self.DeclareVectorOutputPort(
                "desired_wrench",
                6,
                lambda c, o: o.SetFromVector(self._cache.Eval(c)[1]),
                prerequisites_of_calc={self._cache.ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self,
                other._traj,
                other._gains,
                other._user,
                other._mass,
                other._inertia,
                converter=converter,
            )

        def get_output_port_desired_object_pose(self):
            """The ``desired_object_pose`` output port."""
            return self._pose

        def get_output_port_desired_wrench(self):
            """The ``desired_wrench`` output port."""
            return self._wrench

        def _calc_reference(self, context, value):
            tau, r = _trajectory_time(self, context)
            q, qd, qdd = self._traj.value(tau)
            qd, qdd = r * qd, r * r * qdd
            if self._gains is None:
                value.set_value((q, self._user))
                return
            w, alpha = rpy_rates_to_angular(q[3:], qd[3:], qdd[3:])
            R = rpy_to_rotation(q[3:])
            ff = trajectory_feedforward_wrench(
                np.concatenate([qd[:3], w]),
                np.concatenate([qdd[:3], alpha]),
                self._gains,
                mass=self._mass,
                inertia=R @ self._inertia @ R.T,
            )
            value.set_value((q, self._user + ff))

    return Impl


ObjectTrajectoryReference = ObjectTrajectoryReference_[None]


def drake_piecewise_polynomial(trajectory):
    """A :class:`~drake_coop.math.trajectories.PiecewiseQuintic` as Drake's
    ``PiecewisePolynomial``: per segment q_k + Δq (10u³ − 15u⁴ + 6u⁵), u = (t − t_k)/T, in
    powers of t − t_k (the same values and derivatives to ~1e-15). Drake clamps t to the first
    and last knot, where a rest-to-rest quintic holds still, as PiecewiseQuintic does.

    Raises:
        ConfigError: a trajectory of a single knot (no segment).
    """
    from pydrake.polynomial import Polynomial
    from pydrake.trajectories import PiecewisePolynomial

    t, q = trajectory.t, trajectory.q
    if t.shape[0] < 2:
        raise ConfigError("trajectory: a Drake PiecewisePolynomial needs two or more knots")
    segments = []
    for k in range(t.shape[0] - 1):
        T, dq = float(t[k + 1] - t[k]), q[k + 1] - q[k]
        M = np.empty((q.shape[1], 1), dtype=object)
        for d in range(q.shape[1]):
            M[d, 0] = Polynomial(
                [q[k, d], 0.0, 0.0, 10.0 * dq[d] / T**3, -15.0 * dq[d] / T**4, 6.0 * dq[d] / T**5]
            )
        segments.append(M)
    return PiecewisePolynomial(segments, [float(x) for x in t])


def add_quintic_source(builder, trajectory, name: str, *, with_derivatives=True, compiled=False):
    """Adds a named source of ``trajectory`` ((q, q̇, q̈), or q) and returns its output port:
    a :class:`QuinticTrajectorySource` (its time map serves a live session; it converts to
    AutoDiffXd), or with ``compiled`` Drake's C++ ``TrajectorySource`` of the same polynomials
    (:func:`drake_piecewise_polynomial`; no Python call per evaluation: a float run)."""
    if compiled and trajectory.t.shape[0] >= 2:
        from pydrake.systems.primitives import TrajectorySource

        src = builder.AddSystem(
            TrajectorySource(
                drake_piecewise_polynomial(trajectory),
                output_derivative_order=2 if with_derivatives else 0,
                zero_derivatives_beyond_limits=True,
            )
        )
        src.set_name(name)
        return src.get_output_port()
    src = builder.AddSystem(QuinticTrajectorySource(trajectory, with_derivatives=with_derivatives))
    src.set_name(name)
    return src.get_output_port_value()
