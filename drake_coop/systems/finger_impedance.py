"""Abdallah's object impedance for finger grasps: three frictional point contacts (Sec. III-B,
cases C and D of Sec. IV, pairwise interaction forces of Sec. V).

One sampled system evaluates, every ``control_period``, the same per-tick law as the hands'
controller (:class:`~drake_coop.math.object_impedance_law.ObjectImpedanceLaw` with
``grasp="point"``, k = 3, the explicit annihilators of cases C, D or the full pose), with what a
point-contact grasp changes:

* The object pose comes from the contact points. At the grasp it is a rigid-body fit
  (:func:`~drake_coop.math.finger_contact.rigid_fit`) of the sensed contact points to the
  grasp-time points in the object frame. Then, by default (``orientation_estimate:
  integrated``), the pose is integrated from Eq. (19)'s twist, because the fit is biased once
  the fingertips roll (measured: 6.9° behind at 29°; integrated, 0.05°).

  - Every tick, the contacts' object-frame points are re-expressed from that pose,
    c_i = Rᵀ(p_i − p). The law's estimate, fed R for every contact with grasp offsets (−c_i, I),
    then returns exactly that pose: p_O = mean(p_i − R c_i).
  - ``orientation_estimate: fit`` keeps the fit every tick, with the grasp-time points.

* The velocity is ẏ = G⁺ J q̇ (Eq. 19) and the external wrench F = −Gᵀf − m ĝ (Eq. 18) with
  the point-contact G.
* The contact Jacobians are taken at the sensed contact points on the distal links
  (:meth:`~drake_coop.systems.arm_model.ArmModel.evaluate_at_points`), not at a fixed
  fingertip point. Measured: with the Jacobian at the fingertip sphere's centre, the friction
  force's moment about it (1 cm × 0.33 N) is left uncompensated on the 4e-5 kg·m² distal links
  and the hand lets the sphere sink 31 mm; at the grasp-time contact point it holds, until
  rolling moves the contact (a 10° joint-task rotation then diverges); at the sensed point it
  holds (examples/fingers_position_only.py: 0.24 mm final while rotating the
  sphere 29°).
* The internal forces are the three pairwise f_ij (pairs (1,2), (2,3), (1,3)), PI per Eq. (15).

Ports (papers' order, SI):
    arm_state (18): q1..q9 [rad], q̇ [rad/s].
    grasp_forces (9), contact_points (9): from the
    :class:`~drake_coop.systems.contact_sensor.FingerContactSensor`.
    desired_object_pose (6): p* [m], roll-pitch-yaw* [rad]. desired_wrench (6): F* [N, N·m].
    joint_reference (9) [rad]. desired_interaction_forces (3): f*_12, f*_23, f*_13 [N].
    actuation (9) [N·m] (held between ticks); interaction_forces (3) [N];
    estimated_object_pose (12): p_O [m] and R_WO row-major; torque_saturated (9).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_coop.errors import ConfigError
from drake_coop.math.finger_contact import rigid_fit
from drake_coop.math.object_impedance_law import ObjectImpedanceLaw
from drake_coop.plant import make_arms_model_plant
from drake_coop.systems._ports import connect, names_bad_inputs
from drake_coop.systems.arm_model import ArmModel, CompiledArmModel
from drake_coop.systems.law_ports import LawPorts

__all__ = [
    "FINGER_PAIRS",
    "FingerObjectImpedance",
    "FrictionSqueezePlanner",
    "add_finger_impedance_controller",
    "finger_law",
]

#: How the object's pose is estimated: "integrated" (the rigid fit at the grasp, then Eq. 19's
#: twist integrated; the contacts' object-frame points are tracked as they roll) or "fit" (the
#: rigid fit of the contact points to the grasp-time points every tick; right only without
#: rolling).
ORIENTATION_ESTIMATES = ("integrated", "fit")

#: The interaction-force pairs (zero-based contact indices), Sec. V.
FINGER_PAIRS = ((0, 1), (1, 2), (0, 2))


def finger_law(config, world) -> ObjectImpedanceLaw:
    """The per-tick law of ``config`` (an
    :class:`~drake_coop.systems.object_impedance_config.ObjectImpedanceConfig`) for the finger
    world: point contacts, grasp offsets (−c_i, I) with c_i the grasp points in the object frame.
    """
    grasp = world.finger_grasp
    if grasp is None:
        raise ConfigError("world: the finger controller needs the finger world")
    names = world.joint_names
    config.validate(joint_names=names)
    c = np.asarray(grasp.points, float)
    return config.law(world, grasp_offsets=[(-ci, np.eye(3)) for ci in c], pairs=FINGER_PAIRS)


class FingerObjectImpedance(LawPorts, LeafSystem):
    """The sampled finger-grasp controller (see the module docstring for the law and ports).

    Args:
        world: finger-world handles.
        config: ObjectImpedanceConfig (task, gains, k_P, k_I, control_period > 0).
        effort_limits: saturate at the model's actuator limits (with anti-windup of the PI
            integrals while saturated).
        fast: None (default: the compiled tick when numba is available), True, False (the
            numpy law and the model's own evaluation). Both give the same numbers: the whole
            tick (the model at the sensed points, the contacts' object-frame points, the law,
            the saturation and the next pose) is one compiled call,
            :func:`~drake_coop.math.fast.finger_tick.finger_tick`, tested against the numpy
            path to 1e-10.
    """

    def __init__(self, world, config, *, effort_limits: bool = True, fast: bool | None = None):
        super().__init__()
        period = float(config.control_period)
        if not period > 0.0:
            raise ConfigError(
                "controller.object_impedance.control_period: the finger controller is sampled, "
                f"expected > 0 [s], got {period!r}"
            )
        self._law = finger_law(config, world)
        model = ArmModel.from_arms_plant(make_arms_model_plant(world, effort_limits=effort_limits))
        # the compiled tree model when it reproduces Drake's (checked at construction)
        self.model = model.fast() if fast is None or fast else model
        self.period = period
        self._points_object = np.asarray(world.finger_grasp.points, float)
        rigid_fit(self._points_object, self._points_object)  # refuses collinear grasp points
        self.compiled = None
        if fast is None or fast:
            from drake_coop.math.fast._jit import available
            from drake_coop.math.fast.object_impedance import (
                CompiledObjectImpedanceLaw,
                UnsupportedFastPath,
            )

            if available():
                try:
                    self.compiled = CompiledObjectImpedanceLaw(self.law)
                except UnsupportedFastPath:
                    if fast:
                        raise
            elif fast:
                raise ConfigError("fast: the compiled law needs numba, which is not available")
        self._preload = np.asarray(world.finger_grasp.preload_forces, float).reshape(-1)
        self._limits = np.ascontiguousarray(self.model.effort_limits, float)
        n = self.model.n
        self._arm_state = self.DeclareVectorInputPort("arm_state", 2 * n)
        self._forces = self.DeclareVectorInputPort("grasp_forces", 9)
        self._points = self.DeclareVectorInputPort("contact_points", 9)
        self._declare_references(n, len(FINGER_PAIRS))
        # discrete state: τ (n), ξ (3), f_ij (3), estimate p_O + R (12), saturated flags (n),
        # the pose estimate for the next tick (p 3 + R 9, integrated mode)
        self._size = (n, 3, 3, 12, n, 12)
        self.orientation_estimate = getattr(config, "orientation_estimate", "integrated")
        if self.orientation_estimate not in ORIENTATION_ESTIMATES:
            raise ConfigError(
                f"orientation_estimate: expected one of {list(ORIENTATION_ESTIMATES)}, got "
                f"{self.orientation_estimate!r}"
            )
        self._x = self.DeclareDiscreteState(BasicVector(np.zeros(sum(self._size))))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        sl = np.cumsum((0,) + self._size)
        self._slices = [slice(a, b) for a, b in zip(sl[:-1], sl[1:])]
        # the whole tick in one compiled call (math/fast/finger_tick.py) when both the law and
        # the fingers' model are compiled; the numpy path below stays the reference
        self._tick_args = None
        if self.compiled is not None and isinstance(self.model, CompiledArmModel):
            R_BF, p_BF, p_BF_start = self.model.point_frames()
            law_ints, law_floats = self.compiled.packed
            self._tick_args = (
                R_BF,
                p_BF,
                p_BF_start,
                *self.model.packed,
                law_ints,
                law_floats,
                self.compiled.offsets_at,
                self.orientation_estimate == "integrated",
                self._limits,
                self.period,
            )
        self._actuation = self.DeclareVectorOutputPort(
            "actuation", n, lambda c, o: o.SetFromVector(self._part(c, 0)), {self.xd_ticket()}
        )
        self._fij = self.DeclareVectorOutputPort(
            "interaction_forces",
            3,
            lambda c, o: o.SetFromVector(self._part(c, 2)),
            {self.xd_ticket()},
        )
        self._estimate = self.DeclareVectorOutputPort(
            "estimated_object_pose",
            12,
            lambda c, o: o.SetFromVector(self._part(c, 3)),
            {self.xd_ticket()},
        )
        self._saturated = self.DeclareVectorOutputPort(
            "torque_saturated",
            n,
            lambda c, o: o.SetFromVector(self._part(c, 4)),
            {self.xd_ticket()},
        )

    # ports
    def get_input_port_arm_state(self):
        """The ``arm_state`` input port."""
        return self._arm_state

    def get_input_port_contact_points(self):
        """The ``contact_points`` input port."""
        return self._points

    def get_output_port_interaction_forces(self):
        """The ``interaction_forces`` output port."""
        return self._fij

    def get_output_port_estimated_object_pose(self):
        """The ``estimated_object_pose`` output port."""
        return self._estimate

    def _part(self, context, i):
        return context.get_discrete_state(self._x).get_value()[self._slices[i]]

    def _initialize(self, context, discrete_state):
        # the first tick before the plant's first step (else the first step runs with zero
        # torque); a simulation started later from a given state (linearization, resume)
        # keeps that state
        if context.get_time() == 0.0:
            self._update(context, discrete_state)
        else:
            discrete_state.get_mutable_vector(self._x).SetFromVector(
                context.get_discrete_state(self._x).get_value()
            )

    @names_bad_inputs
    def _update(self, context, discrete_state):
        if self._tick_args is None:
            return self._update_reference(context, discrete_state)
        from drake_coop.math.fast.finger_tick import finger_tick

        first = context.get_time() == 0.0
        x = self._arm_state.Eval(context)
        f = self._forces.Eval(context)
        if first:  # the grasp is established with the world's preload forces (as below)
            f = self._preload
        P = self._points.Eval(context).reshape(3, 3)
        old = context.get_discrete_state(self._x).get_value()
        pose = old[self._slices[5]].copy()  # writable, as the fit's (one kernel signature)
        if self.orientation_estimate == "fit" or not pose.any():
            p_fit, R_fit = rigid_fit(self._points_object, P, check=False)
            pose = np.concatenate([p_fit, R_fit.reshape(9)])
        status, state = finger_tick(
            x,
            f,
            P,
            pose,
            self._pose_des.Eval(context),
            self._wrench_des.Eval(context),
            self._q_ref.Eval(context),
            self._f_ref.Eval(context),
            old[self._slices[1]].copy(),
            *self._tick_args,
            first,
        )
        if status != 0:  # the numpy path on the same inputs raises the law's named error
            return self._update_reference(context, discrete_state)
        # (the kernel moved the compiled law's grasp offsets; the numpy law's follow when the
        # reference path runs, which sets both)
        discrete_state.get_mutable_vector(self._x).SetFromVector(state)

    def _update_reference(self, context, discrete_state):
        """The tick by the numpy law and the model's own evaluation (the reference of the
        compiled :func:`~drake_coop.math.fast.finger_tick.finger_tick`)."""
        law, n = self.law, self.model.n
        x = self._arm_state.Eval(context)
        q, v = x[:n], x[n:]
        f = np.asarray(self._forces.Eval(context), float)
        if context.get_time() == 0.0:
            # the first tick: the grasp is established with the world's preload forces (the
            # plant's contact step from the initial state would be solved with the zero torque
            # this tick replaces)
            f = self._preload
        P = np.asarray(self._points.Eval(context), float).reshape(3, 3)
        s = self.model.evaluate_at_points(q, v, P)
        old = context.get_discrete_state(self._x).get_value()
        pose_next = old[self._slices[5]]
        if self.orientation_estimate == "fit" or not pose_next.any():
            p_int, R = rigid_fit(self._points_object, P, check=False)
        else:
            p_int, R = pose_next[:3], pose_next[3:].reshape(3, 3)
        if self.orientation_estimate == "integrated":
            # where the contacts are on the object now (they roll): the law's estimate then
            # returns exactly the integrated pose, p_O = mean(p_i + R (R^T (p_int - p_i)))
            (self.compiled or law).set_grasp_offset_positions((p_int - P) @ R)
        s.R = np.ascontiguousarray(np.broadcast_to(R, (3, 3, 3)))
        xi = old[self._slices[1]]
        x_des = self._pose_des.Eval(context)
        F_des = self._wrench_des.Eval(context)
        q_ref = self._q_ref.Eval(context)
        f_ref = self._f_ref.Eval(context)
        tau, rates, fij, est = (self.compiled or law).tick(s, f, x_des, F_des, q_ref, f_ref, xi)
        p_O, R_O, ydot = est[:3], est[3:12].reshape(3, 3), est[12:18]
        sat = np.abs(tau) > self._limits
        tau = np.clip(tau, -self._limits, self._limits)
        if context.get_time() > 0.0 and not sat.any():  # anti-windup: hold ξ while saturated
            xi = xi + self.period * rates
        yd = np.asarray(ydot, float)
        p_next = np.asarray(p_O, float) + yd[:3] * self.period
        R_next = _exp_so3(yd[3:] * self.period) @ R_O
        discrete_state.get_mutable_vector(self._x).SetFromVector(
            np.concatenate(
                [tau, xi, fij, p_O, R_O.reshape(9), sat.astype(float), p_next, R_next.reshape(9)]
            )
        )


def _exp_so3(w) -> np.ndarray:
    """The rotation exp([w]×) of a rotation vector w [rad] (Rodrigues)."""
    a = float(np.linalg.norm(w))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if a < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(a) / a * K + (1.0 - np.cos(a)) / (a * a) * (K @ K)


def add_finger_impedance_controller(
    builder,
    world,
    *,
    arm_state_port,
    sensor,
    config,
    actuation_port=None,
    effort_limits=True,
    grasp_forces_port=None,
) -> FingerObjectImpedance:
    """Adds a :class:`FingerObjectImpedance` reading ``arm_state_port`` and the contact
    ``sensor`` (:class:`~drake_coop.systems.contact_sensor.FingerContactSensor`; its forces, or
    ``grasp_forces_port``, e.g. the safety layer's validated signal), driving
    ``actuation_port`` (default: the plant's actuation input). Its reference input ports are
    left for the caller to drive."""
    ctrl = builder.AddSystem(FingerObjectImpedance(world, config, effort_limits=effort_limits))
    ctrl.set_name("finger_object_impedance")
    connect(builder, arm_state_port, ctrl.get_input_port_arm_state())
    forces = (
        grasp_forces_port
        if grasp_forces_port is not None
        else sensor.get_output_port_grasp_forces()
    )
    connect(builder, forces, ctrl.get_input_port_grasp_forces())
    connect(builder, sensor.get_output_port_contact_points(), ctrl.get_input_port_contact_points())
    target = (
        actuation_port if actuation_port is not None else world.plant.get_actuation_input_port()
    )
    connect(builder, ctrl.get_output_port_actuation(), target)
    return ctrl


class FrictionSqueezePlanner(LeafSystem):
    """The interaction-force references derived from the friction cones: every
    ``period``, the smallest squeeze f*_ij = s × pattern_ij that keeps every contact inside
    its friction cone by ``margin`` for the net wrench the contacts apply now
    (:func:`~drake_coop.math.finger_contact.friction_squeeze`).

    The wrench is Gᵀ f of the sensed forces about the fitted object origin (the object's
    weight, its inertial force and any external wrench: what the contacts must supply; the
    internal forces do not enter it), the normals are the grasp-time normals rotated by the
    fitted orientation.

    Ports: contact_points (9) [m], grasp_forces (9) [N] in; desired_interaction_forces (3) [N]
    out (held between updates; the initial value is ``initial``).

    Args:
        world: finger-world handles. mu: the controller's friction coefficient. margin [N].
        period [s]. initial: the references before the first update [N].
        s_min, s_max: clamp of the reference [N].
        pattern: f_ij per unit squeeze (default (1, 1, 1); the box: (1, 0, 1),
            :func:`~drake_coop.plant.fingers_world.squeeze_pattern`).
    """

    def __init__(self, world, *, mu, margin, period, initial, s_min=0.0, s_max=100.0, pattern=None):
        super().__init__()
        grasp = world.finger_grasp
        self.pattern = np.ones(3) if pattern is None else np.asarray(pattern, float)
        self._C = np.asarray(grasp.points, float)
        self._N = np.asarray(grasp.normals, float)
        rigid_fit(self._C, self._C)
        self.mu, self.margin = float(mu), float(margin)
        self.s_min, self.s_max = float(s_min), float(s_max)
        self._points = self.DeclareVectorInputPort("contact_points", 9)
        self._forces = self.DeclareVectorInputPort("grasp_forces", 9)
        self._s = self.DeclareDiscreteState(float(initial) * self.pattern)
        self.DeclarePeriodicDiscreteUpdateEvent(float(period), 0.0, self._update)
        self._out = self.DeclareStateOutputPort("desired_interaction_forces", self._s)

    def get_input_port_contact_points(self):
        """The ``contact_points`` input port."""
        return self._points

    def get_input_port_grasp_forces(self):
        """The ``grasp_forces`` input port."""
        return self._forces

    def get_output_port_desired_interaction_forces(self):
        """The ``desired_interaction_forces`` output port."""
        return self._out

    def squeeze(self, P, f) -> float:
        """The reference for sensed contact points P (3, 3) and forces f (9,) [N]."""
        from drake_coop.math.finger_contact import friction_squeeze
        from drake_coop.math.grasp import grasp_matrix

        p_O, R = rigid_fit(self._C, P, check=False)
        r = P - p_O
        W = grasp_matrix(r, "point").T @ f
        try:
            s = friction_squeeze(
                r,
                self._N @ R.T,
                W,
                self.mu,
                margin=self.margin,
                s_max=self.s_max,
                pattern=self.pattern,
            )
        except ConfigError:
            s = self.s_max  # the wrench cannot be held with the margin: squeeze as hard as allowed
        return float(min(max(s, self.s_min), self.s_max))

    def _update(self, context, discrete_state):
        P = np.asarray(self._points.Eval(context), float).reshape(3, 3)
        f = np.asarray(self._forces.Eval(context), float)
        discrete_state.get_mutable_vector(self._s).SetFromVector(self.squeeze(P, f) * self.pattern)
