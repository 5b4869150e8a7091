"""The :class:`SafeBrake`: the controller's torque, or the brake once the validator latches
(overview: :mod:`drake_coop.systems.faults`)."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_coop.systems.sensor_validator import MODE_BRAKE

__all__ = [
    "SafeBrake",
]


class SafeBrake(LeafSystem):
    """Passes the commanded torque, or brakes once the validator latches (mode ≥ 2).

    Brake torque: τ = −τ_g(q) + Jᵀ f_held + K (q_b − q) − D q̇: gravity compensation of the
    arms, the torques that balance the last valid grasp forces (the object stays held as it
    was: Abdallah Eq. 17's τ_f compensation, frozen), and a joint PD hold of the configuration
    q_b where the brake engaged — no force feedback. Clipped to the effort limits. K and D are
    scaled by each joint's inertia at q_b, K = ω² diag(M), D = 2 ζ ω diag(M): a brake of one
    bandwidth ω on every joint, which an explicit plant step h keeps stable while 2 ζ ω h < 2
    (a fixed D = 20 N·m·s/rad on the 0.008 kg·m² wrists of the Abdallah arm diverges at 1 ms).
    ω = 0 is damping-free; measured on abdallah_position_only, braking with damping only lets
    the closed chain's unstiffened directions drift and f12 collapses within 20 ms (the run
    guard then stops the run), hence the default hold.

    .. pydrake_system::

        name: SafeBrake
        input_ports:
        - commanded
        - arm_state
        - mode
        - held_grasp_forces
        output_ports:
        - actuation

    Ports:
        commanded: the controller's torques (arm joints' order) [N·m].
        arm_state: (q, q̇) of the arms.
        mode: the validator's mode (≥ 2: brake).
        held_grasp_forces: the validator's output (the last valid sample while braking).
        actuation: the torques to apply [N·m].

    Args:
        world: WorldHandles. limits: effort limits (n,) [N·m].
        bandwidth: ω [rad/s]. damping_ratio: ζ.
    """

    def __init__(self, world, limits, *, bandwidth: float = 20.0, damping_ratio: float = 1.0):
        super().__init__()
        self._w, self._zeta = float(bandwidth), float(damping_ratio)
        self._q_b = None
        self._K = self._Dv = None
        plant = world.plant
        self._plant, self._ctx = plant, plant.CreateDefaultContext()
        self._iq, self._iv = world.arm_position_indices, world.arm_velocity_indices
        self._n = len(self._iq)
        self._contacts = list(world.contacts)
        self._lim = np.asarray(limits, float)
        self._cmd = self.DeclareVectorInputPort("commanded", self._n)
        self._x = self.DeclareVectorInputPort("arm_state", 2 * self._n)
        self._mode = self.DeclareVectorInputPort("mode", 1)
        self._f = self.DeclareVectorInputPort(
            "held_grasp_forces", int(sum(c.dim for c in self._contacts))
        )
        self._out = self.DeclareVectorOutputPort("actuation", BasicVector(self._n), self._calc)

    def get_input_port_commanded(self):
        """The ``commanded`` input port."""
        return self._cmd

    def get_input_port_arm_state(self):
        """The ``arm_state`` input port."""
        return self._x

    def get_input_port_mode(self):
        """The ``mode`` input port."""
        return self._mode

    def get_input_port_held_grasp_forces(self):
        """The ``held_grasp_forces`` input port."""
        return self._f

    def get_output_port_actuation(self):
        """The ``actuation`` output port."""
        return self._out

    def brake_torque(self, context) -> np.ndarray:
        """τ = −τ_g(q) + Jᵀ f_held − D q̇, clipped (see the class docstring)."""
        from pydrake.multibody.tree import JacobianWrtVariable

        from drake_coop.plant.adapter import spatial_to_paper

        plant, ctx = self._plant, self._ctx
        x = self._x.Eval(context)
        q = np.array(plant.GetPositions(ctx))
        q[self._iq] = x[: self._n]
        plant.SetPositions(ctx, q)
        if self._q_b is None:
            # the configuration where the brake engaged, and the gains scaled by its inertia
            self._q_b = x[: self._n].copy()
            m = np.diag(plant.CalcMassMatrix(ctx))[self._iv]
            self._K, self._Dv = self._w**2 * m, 2.0 * self._zeta * self._w * m
        tau = (
            -plant.CalcGravityGeneralizedForces(ctx)[self._iv]
            - self._Dv * x[self._n :]
            + self._K * (self._q_b - x[: self._n])
        )
        f = self._f.Eval(context)
        w, row = plant.world_frame(), 0
        for c in self._contacts:
            J = spatial_to_paper(
                plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kV, c.robot_frame, np.zeros(3), w, w
                )
            )[: c.dim][:, self._iv]
            tau += J.T @ f[row : row + c.dim]
            row += c.dim
        return np.clip(tau, -self._lim, self._lim)

    def _calc(self, context, output):
        if self._mode.Eval(context)[0] < MODE_BRAKE:
            self._q_b = None
            output.SetFromVector(self._cmd.Eval(context))
        else:
            output.SetFromVector(self.brake_torque(context))
