"""The run guard: named quantities checked against bounds after a simulator step (every step
with its own per-step event; the runner checks at each control tick instead, see
:attr:`drake_coop.runner.build.Safety.check_period_s`).

A :class:`RunGuard` watches a closed loop from the outside (the true plant state and the true
grasp forces, not what the controller is told) and stops the simulation at the first step
where

* the plant state is not finite (``plant_state``; status "diverged"),
* a contact force magnitude exceeds ``max_contact_force_N`` (``contact_force_N``), or a hand's
  contact torque ``max_contact_torque_Nm`` (``contact_torque_Nm``),
* a unilateral (point) contact pulls: its push along the inward normal falls below
  −``max_tension_N`` (``contact_tension_N``),
* the internal (squeeze) force leaves its reference by more than
  ``max_internal_force_error_N`` (``internal_force_error_N``),
* the object leaves its desired position by more than ``max_object_excursion_m``
  (``object_excursion_m``).

A violation ends :meth:`Simulator.AdvanceTo` early (the event returns ReachedTermination) and
is kept in :attr:`RunGuard.violation` as a :class:`~drake_coop.errors.SafetyStop` (or
:class:`~drake_coop.errors.DivergenceError`) naming the quantity, its value, the bound, the time
and the contact; :func:`drake_coop.runner.simulate` raises it. :attr:`RunGuard.peaks` holds the
largest value of every quantity seen, for the run's metrics.

The inward normal of a point contact points from the contact toward the object's origin (the
shipped objects are convex, their contacts facing the origin). The grasp forces are those
applied BY the robot ON the object (:class:`~drake_coop.systems.grasp_sensor.GraspForceSensor`).
"""

import dataclasses as dc
from collections.abc import Callable

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_coop.errors import ConfigError, DivergenceError, SafetyStop, check_finite
from drake_coop.math.grasp import ContactKind

__all__ = ["GuardLimits", "RunGuard"]


@dc.dataclass
class GuardLimits:
    """Bounds of the run guard (the scenario's ``safety`` block; see the module docstring).

    Attributes:
        max_contact_force_N: largest contact force magnitude per contact [N].
        max_contact_torque_Nm: largest contact torque magnitude per hand contact [N·m].
        max_tension_N: largest pull of a point contact along its inward normal [N].
        max_internal_force_error_N: largest |internal force − reference| [N]; 0 = automatic,
            max(20 N, 2 |reference|).
        max_object_excursion_m: largest distance of the object from its desired position [m].
    """

    max_contact_force_N: float = 500.0
    max_contact_torque_Nm: float = 100.0
    max_tension_N: float = 0.5
    max_internal_force_error_N: float = 0.0
    max_object_excursion_m: float = 0.1

    def validate(self, where: str = "safety") -> None:
        """Raises ConfigError naming ``where`` and the key: every bound finite and > 0
        (max_internal_force_error_N and max_tension_N may be 0)."""
        for f in dc.fields(self):
            v = getattr(self, f.name)
            zero_ok = f.name in ("max_internal_force_error_N", "max_tension_N")
            check_finite(f"{where}.{f.name}", v, strict=not zero_ok)

    def internal_force_bound(self, reference: float) -> float:
        """The internal-force error bound for a reference [N] (automatic when 0)."""
        if self.max_internal_force_error_N > 0.0:
            return self.max_internal_force_error_N
        return max(20.0, 2.0 * abs(reference))


class RunGuard(LeafSystem):
    """Checks the closed loop after every step (see the module docstring); float only.

    .. pydrake_system::

        name: RunGuard
        input_ports:
        - plant_state
        - grasp_forces

    Ports:
        plant_state: the plant's state (q, v), size num_multibody_states.
        grasp_forces: the true grasp forces on the object, stacked per contact (f, t) for
            hands, f for points [N, N·m].

    The check is one compiled call (:func:`drake_coop.math.fast.guard.guard_check`; the same
    function in Python when the fast path is off). The desired object position is sampled
    every ``desired_period_s`` (it moves by far less than the excursion bound in that time).

    Args:
        plant: the world's MultibodyPlant. contacts: its contacts (``WorldHandles.contacts``).
        object_joint: the object's joint (quaternion or RPY floating, or planar, from the world
            to the object's body frame).
        limits: :class:`GuardLimits`.
        internal_force_scale: s of the internal force s (f₁ − f₂)·u₁₂ the controller
            regulates (two contacts), or None (no internal-force check).
        internal_force_reference: its reference [N].
        desired_object_position: callable t → desired object position (3,) [m], or None
            (the excursion is then measured from the initial position).
        desired_period_s: how often the desired position is sampled [s].
        forces_from_state: optional callable x ↦ (ok, stacked grasp forces), the sensor's
            compiled model (:func:`~drake_coop.systems.grasp_sensor.compiled_bushing_sensor`):
            the guard then computes the forces from the state itself, without evaluating the
            ``grasp_forces`` port at every step (the port stays the fallback).
        per_step_event: declare the per-step publish event that runs the check (the default).
            False: the caller runs :meth:`check` from the Simulator's monitor, which Drake
            calls after every step too (one Python call per step instead of two; the runner
            does this).
    """

    def __init__(
        self,
        plant,
        contacts,
        object_joint,
        limits: GuardLimits,
        *,
        internal_force_scale: float | None = None,
        internal_force_reference: float | None = None,
        desired_object_position: Callable | None = None,
        desired_period_s: float = 0.02,
        forces_from_state: Callable | None = None,
        per_step_event: bool = True,
        contact_state_size: int | None = None,
        contact_loss_checks: int = 5,
    ):
        super().__init__()
        from pydrake.multibody.tree import PlanarJoint, QuaternionFloatingJoint, RpyFloatingJoint

        from drake_coop.math.fast import guard as fg

        kinds = {
            QuaternionFloatingJoint: fg.QUATERNION,
            RpyFloatingJoint: fg.RPY,
            PlanarJoint: fg.PLANAR,
        }
        kind = kinds.get(type(object_joint))
        identity = (
            object_joint.frame_on_parent().GetFixedPoseInBodyFrame().IsExactlyIdentity()
            and object_joint.frame_on_child().GetFixedPoseInBodyFrame().IsExactlyIdentity()
            and object_joint.frame_on_parent().body().index() == plant.world_body().index()
        )
        if kind is None or not identity:
            raise ConfigError(
                "object_joint: RunGuard reads the object pose from a quaternion/RPY floating or "
                "planar joint between the world and the body frame, got "
                f"{type(object_joint).__name__}"
            )
        self._contacts = list(contacts)
        self._limits = limits
        with_internal = (
            internal_force_scale is not None
            and internal_force_reference is not None
            and len(self._contacts) == 2
        )
        self._f_bound = (
            limits.internal_force_bound(float(internal_force_reference or 0.0))
            if with_internal
            else None
        )
        ints = [kind, object_joint.position_start(), len(self._contacts), int(with_internal)]
        floats = [
            limits.max_contact_force_N,
            limits.max_contact_torque_Nm,
            limits.max_tension_N,
            self._f_bound or 0.0,
            float(internal_force_reference or 0.0),
            float(internal_force_scale or 0.0),
            limits.max_object_excursion_m,
        ]
        for c in self._contacts:
            ints += [c.dim, int(c.kind is ContactKind.POINT)]
            p_OC = c.object_frame.GetFixedPoseInBodyFrame().translation()
            n = float(np.linalg.norm(p_OC))
            floats += [*p_OC.tolist(), *((-p_OC / n).tolist() if n > 0 else [0.0, 0.0, 0.0])]
        self._ints = np.array(ints, dtype=np.int64)
        self._floats = np.array(floats, dtype=float)
        self._check_fn = fg.guard_check
        self._desired = desired_object_position
        self._desired_period = float(desired_period_s)
        self._forces_from_state = forces_from_state
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._forces = self.DeclareVectorInputPort(
            "grasp_forces", int(sum(c.dim for c in self._contacts))
        )
        # finger grasps: the contact sensor's per-contact state (in-contact flag at entry 3 of
        # each block of contact_state_size / k); a contact absent for contact_loss_checks
        # consecutive checks stops the run
        self._contact_state = None
        if contact_state_size is not None:
            self._contact_state = self.DeclareVectorInputPort("contact_state", contact_state_size)
            self._loss_checks = int(contact_loss_checks)
            self._absent = np.zeros(len(self._contacts), dtype=int)
        self.DeclareInitializationPublishEvent(self._reset)
        if per_step_event:
            self.DeclarePerStepPublishEvent(self._check)
        self._root_contexts: dict = {}
        self.violation: SafetyStop | None = None
        self._peaks = np.zeros(8)
        self._p_des = None
        self._t_des = -np.inf
        from drake_coop.math.fast import _jit

        x0 = np.zeros(plant.num_multibody_states())
        x0[object_joint.position_start()] = 1.0  # a unit quaternion (qw) for the warm-up call
        _jit.warm_up(
            "guard_check",
            self._check_fn,
            x0,
            np.zeros(int(sum(c.dim for c in self._contacts))),
            np.zeros(3),
            self._ints,
            self._floats,
            np.zeros(8),
        )

    def get_input_port_plant_state(self):
        """The ``plant_state`` input port."""
        return self._state

    def get_input_port_grasp_forces(self):
        """The ``grasp_forces`` input port."""
        return self._forces

    def get_input_port_contact_state(self):
        """The finger contact sensor's contact_state (present with ``contact_state_size``)."""
        return self._contact_state

    @property
    def internal_force_bound(self) -> float | None:
        """The internal-force error bound in use [N] (None when not checked)."""
        return self._f_bound

    @property
    def peaks(self) -> dict:
        """The largest value of every checked quantity so far, by name."""
        from drake_coop.math.fast.guard import QUANTITIES

        out = {}
        for code in range(3, 8):
            if code == 4 and not any(c.dim == 6 for c in self._contacts):
                continue
            if code == 5 and not any(c.kind is ContactKind.POINT for c in self._contacts):
                continue
            if code == 6 and self._f_bound is None:
                continue
            out[QUANTITIES[code]] = float(self._peaks[code])
        return out

    def set_internal_force_reference(self, reference: float, bound_reference=None) -> None:
        """Moves the internal force's reference [N] (a live session's squeeze slider), and its
        bound with it (:meth:`GuardLimits.internal_force_bound` of ``bound_reference``,
        default ``reference``); nothing without the check."""
        if self._f_bound is None:
            return
        from drake_coop.math.fast import guard as fg

        widest = float(reference if bound_reference is None else bound_reference)
        self._f_bound = self._limits.internal_force_bound(widest)
        self._floats[fg.GF_INTERNAL_BOUND] = self._f_bound
        self._floats[fg.GF_REFERENCE] = float(reference)

    def check(self, root_context):
        """Runs the check on a simulator's root context (for ``set_monitor``): EventStatus."""
        key = id(root_context)
        ctx = self._root_contexts.get(key)
        if ctx is None:
            ctx = self._root_contexts[key] = self.GetMyContextFromRoot(root_context)
        return self._check(ctx)

    def reset(self) -> None:
        """Forgets the violation, the peaks and the sampled desired position (a run's
        initialization)."""
        self.violation = None
        if self._contact_state is not None:
            self._absent[:] = 0
        self._peaks[:] = 0.0
        self._p_des, self._t_des = None, -np.inf

    def check_values(self, t: float, x: np.ndarray, f: np.ndarray) -> EventStatus:
        """Checks the plant state ``x`` and the true grasp forces ``f`` at time ``t`` [s]
        (what :meth:`check` does with its ports' values, without the finger contacts' loss
        check); records a violation (:attr:`violation`) and returns ReachedTermination on
        it (:mod:`drake_coop.systems.tick_safety` checks the initial state with it, on an
        instance outside any diagram)."""
        code, value, bound, index = self._check_fn(
            x, f, self.desired_position(t, x), self._ints, self._floats, self._peaks
        )
        if code == 0:
            return EventStatus.Succeeded()
        return self.record(t, int(code), value, bound, int(index))

    def desired_position(self, t: float, x: np.ndarray) -> np.ndarray:
        """The desired object position the check at time ``t`` [s] compares with (sampled
        every ``desired_period_s``; the initial position from the state ``x`` without one)."""
        if self._p_des is None or (
            self._desired is not None and t - self._t_des >= self._desired_period
        ):
            if self._desired is not None:
                # a writable copy: the kernel was compiled for writable arrays (a read-only
                # one, as a trajectory may return, would compile a second signature)
                self._p_des = np.array(self._desired(t), dtype=float)
            else:
                self._p_des = self._initial_position(x)
            self._t_des = t
        return self._p_des

    @property
    def kernel_arrays(self) -> tuple:
        """(ints, floats, peaks) of :func:`~drake_coop.math.fast.guard.guard_check` (the peaks
        updated in place)."""
        return self._ints, self._floats, self._peaks

    def _reset(self, context):
        self.reset()
        return self._check(context)

    def _check(self, context):
        x = self._state.Eval(context)
        t = context.get_time()
        f = None
        if self._forces_from_state is not None:
            ok, f = self._forces_from_state(x)
            if not ok:
                f = None
        if f is None:
            f = self._forces.Eval(context)
        status = self.check_values(t, x, f)
        ok = status.severity() == EventStatus.Severity.kSucceeded
        if ok and self._contact_state is not None and t > 0.0:
            return self._check_contacts(context, t)
        return status

    def _check_contacts(self, context, t):
        state = self._contact_state.Eval(context)
        absent, stride = self._absent, state.shape[0] // len(self._contacts)
        worst = 0
        for i in range(absent.shape[0]):  # entry 3 of each contact's state: in contact (1/0)
            absent[i] = 0 if state[stride * i + 3] > 0.5 else absent[i] + 1
            worst = max(worst, absent[i])
        if worst < self._loss_checks:
            return EventStatus.Succeeded()
        i = int(np.argmax(absent))
        where = f"contact {self._contacts[i].name}"
        self.violation = SafetyStop(
            f"run guard: contact lost at {where} (no contact for {self._loss_checks} "
            f"consecutive checks) at t = {t:.4f} s",
            quantity="contact_lost",
            time_s=t,
            where=where,
        )
        return EventStatus.ReachedTermination(self, str(self.violation))

    def _initial_position(self, x):
        from drake_coop.math.fast import guard as fg

        R, p = np.empty((3, 3)), np.empty(3)
        fg._object_pose(x, int(self._ints[fg.GI_KIND]), int(self._ints[fg.GI_START]), R, p)
        return p

    def record(self, t: float, code: int, value, bound, index: int) -> EventStatus:
        """Records the violation :func:`~drake_coop.math.fast.guard.guard_check` returned at
        time ``t`` [s] (:attr:`violation`) and returns ReachedTermination; for a tick that runs
        the kernel itself (:mod:`drake_coop.systems.tick_safety`)."""
        from drake_coop.math.fast.guard import QUANTITIES

        quantity = QUANTITIES[code]
        cls: type[SafetyStop]
        if code in (1, 2):
            where = f"entry {index}"
            what = f"{quantity} is not finite"
            cls = DivergenceError
            value = bound = None
        else:
            where = f"contact {self._contacts[index].name}" if index >= 0 else ""
            what = f"{quantity} {value:.4g} exceeds its bound {bound:.4g}"
            cls = SafetyStop
        place = f" at {where}" if where else ""
        self.violation = cls(
            f"run guard: {what}{place} at t = {t:.4f} s",
            quantity=quantity,
            value=None if value is None else float(value),
            bound=None if bound is None else float(bound),
            time_s=t,
            where=where,
        )
        return EventStatus.ReachedTermination(self, str(self.violation))
