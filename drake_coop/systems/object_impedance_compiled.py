"""Abdallah's whole control law on an arm model, compiled: what the float fast-path systems
(:class:`~drake_coop.systems.object_impedance_tick.ObjectImpedanceTick`, sampled, and
:class:`~drake_coop.systems.object_impedance_continuous.ObjectImpedanceContinuous`) evaluate.

One call computes the arms' model (M, c, J, J̇q̇ of the hands), the estimator (Eqs. 18–19), the
internal-force loop (Eq. 15), the joint impedance (Eq. 22) and the object impedance with
closed-chain inverse dynamics (Eqs. 10–11, 20–22)
(:func:`drake_coop.math.fast.object_impedance.object_impedance_tick_from_state`), then clips
the torques to the model's effort limits (:func:`~drake_coop.math.fast.saturation.saturate_into`).
"""

from __future__ import annotations

import numpy as np

from drake_coop.errors import ConfigError, NonFiniteError
from drake_coop.math.fast import _jit
from drake_coop.math.fast.object_impedance import (
    CompiledObjectImpedanceLaw,
    object_impedance_tick_from_state,
)
from drake_coop.math.fast.saturation import saturate_into
from drake_coop.systems.arm_model import ArmModel, CompiledArmModel

__all__ = ["CompiledObjectImpedance"]


class CompiledObjectImpedance:
    """Abdallah's law (an :class:`~drake_coop.math.object_impedance_law.ObjectImpedanceLaw`)
    on an :class:`~drake_coop.systems.arm_model.ArmModel` (float), compiled.

    Args:
        law: the controller's law. arm_model: the controller's model of the arms.
        name: the system's class name, for the error without numba.

    Attributes:
        load_time_s: the seconds compiling (first run) or loading the kernels took.
    """

    def __init__(self, law, arm_model: ArmModel, name: str):
        if not _jit.available():
            raise ConfigError(
                f"{name} needs the compiled fast path (numba); use the composable systems "
                "(add_object_impedance_controller(..., fast=False))"
            )
        self.law = law
        self.model = arm_model
        self._compiled = CompiledObjectImpedanceLaw(law)
        compiled_model = CompiledArmModel.from_plant(
            arm_model.plant, arm_model.frame_names, arm_model.kinds
        )
        self._tree = compiled_model._args if compiled_model is not None else None
        self.n, self.npairs = law.n, len(law.pairs)
        self.limits = np.array(arm_model.effort_limits, dtype=float)
        self.load_time_s = self._warm_up()

    @property
    def uses_compiled_model(self) -> bool:
        """True when the arms' model is the compiled one (else Drake's calls, same numbers)."""
        return self._tree is not None

    def tick(self, x, f, x_des, F_des, q_ref, f_ref, xi):
        """(τ, ξ̇) before saturation from the arm state x = (q, q̇) [rad, rad/s], the grasp
        forces f [N, N·m], the desired pose (p* [m], rpy* [rad]) and wrench F*, the joint
        references q* [rad], the interaction-force references f*_ij [N] and the Eq. (15)
        integrals ξ."""
        if self._tree is not None:
            status, tau, rates = object_impedance_tick_from_state(
                x,
                f,
                x_des,
                F_des,
                q_ref,
                f_ref,
                xi,
                *self._tree,
                self._compiled._ints,
                self._compiled._floats,
            )
            if status == 0:
                return tau, rates
        if not all(np.all(np.isfinite(a)) for a in (x, f, x_des, F_des, q_ref, f_ref, xi)):
            # named by names_bad_inputs (system, port, entry, time) before any law runs on it
            raise NonFiniteError("an input of the tick is not finite")
        s = self.model.evaluate(x[: self.n], x[self.n :])
        tau, rates, _, _ = self._compiled.tick(s, f, x_des, F_des, q_ref, f_ref, xi)
        return tau, rates

    def saturate(self, tau, out, flags) -> bool:
        """τ clipped to ±the effort limits into ``out``, per-joint flags into ``flags``; True
        when any joint was clipped."""
        return saturate_into(tau, self.limits, out, flags)

    def _warm_up(self) -> float:
        n, law = self.n, self.law
        # at the model's default joint positions (a start-like pose): q = 0 is a singular
        # configuration of many arms (a Panda stands straight up), where the law refuses Ĵ
        x = np.zeros(2 * n)
        plant = self.model.plant
        x[:n] = plant.GetPositions(plant.CreateDefaultContext())
        f = np.zeros(law.rows * law.k)
        zeros_p = np.zeros(self.npairs)
        sat = _jit.warm_up(
            "saturate_into", saturate_into, np.zeros(n), self.limits, np.zeros(n), np.zeros(n)
        )
        if self._tree is not None:
            return sat + _jit.warm_up(
                "object_impedance_tick_from_state",
                object_impedance_tick_from_state,
                x,
                f,
                np.zeros(6),
                np.zeros(6),
                np.zeros(n),
                zeros_p,
                zeros_p,
                *self._tree,
                self._compiled._ints,
                self._compiled._floats,
            )
        s = self.model.evaluate(x[:n], x[n:])
        return sat + _jit.warm_up(
            "object_impedance_tick",
            self._compiled.tick,
            s,
            f,
            np.zeros(6),
            np.zeros(6),
            np.zeros(n),
            zeros_p,
            zeros_p,
        )
