"""Abdallah's object impedance controller as composable Drake systems (Secs. II–VI).

Four LeafSystems, each a thin wrapper over :mod:`drake_coop.math`, plus the shared
:class:`~drake_coop.systems.kinematics.ArmKinematics`:

* :class:`ObjectStateEstimator` — object pose from the hands' kinematics, velocity
  ẏ = G⁺Jq̇ (Eq. 19) and the quasi-static external wrench F = −Gᵀf − mĝ (Eq. 18). The
  controller never reads the object's true state from the plant.
* :class:`InternalForcePI` — the interaction-force loop of Eq. (15): relative accelerations
  a_rel from the measured contact forces, PI with anti-windup.
* :class:`JointImpedance` — the secondary task q̈*_ns = M_j⁻¹(τ_f − B_j q̇ − K_j Δq) (Eq. 22).
* :class:`ObjectImpedanceInverseDynamics` — the primary task ÿ* (Eq. 22), the closed-chain
  transform (Eqs. 10–11), q̈* (Eq. 21) and τ = M q̈* + c − τ_f (Eq. 20), with a model of the arms
  only (no object dynamics), like Drake's InverseDynamicsController.

:func:`add_object_impedance_controller` wires them to a world from :mod:`drake_coop.plant`.

Null-space projector (design decision, see diagrams/README.md): Eq. (21) projects q̈*_ns with
the orthogonal N = I − Ĵ⁺Ĵ. ``projector="dynamic"`` uses the inertia-weighted (dynamically
consistent) inverse Ĵ# = M⁻¹Ĵᵀ(ĴM⁻¹Ĵᵀ)⁻¹ instead; then M N q̈*_ns = Nᵀ(τ_f − B_j q̇ − K_j Δq) for
M_j = M, i.e. the joint impedance torques are projected so that they cannot accelerate the
primary task. Both are offered; the scenarios say which they use and why.
"""

import dataclasses as dc
from typing import Any, NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.primitives import ZeroOrderHold

from drake_coop.errors import ConfigError
from drake_coop.math.control.saturation import saturate
from drake_coop.math.fast._jit import available as fast_available
from drake_coop.math.grasp import ContactKind
from drake_coop.math.object_impedance_law import ObjectImpedanceLaw
from drake_coop.plant.arms_plant import make_arms_model_plant
from drake_coop.systems._ports import connect, names_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.arm_model import ArmModel, ArmState
from drake_coop.systems.kinematics import ArmKinematics
from drake_coop.systems.object_impedance_config import (
    ObjectImpedanceConfig,
    grasp_offsets_from_world,
)

__all__ = [
    "POSE_SIZE",
    "InternalForcePI",
    "JointImpedance",
    "ObjectEstimate",
    "ObjectImpedanceConfig",
    "ObjectImpedanceController",
    "ObjectImpedanceInverseDynamics",
    "ObjectStateEstimator",
    "add_object_impedance_controller",
    "grasp_offsets_from_world",
    "pose_to_vector",
    "vector_to_pose",
]

#: Size of the estimated-pose vector: position (3) and the rotation matrix R_WO row by row (9).
POSE_SIZE = 12


def pose_to_vector(p, R) -> np.ndarray:
    """(p, R) → the 12-vector of the ``estimated_object_pose`` port."""
    return np.concatenate([np.asarray(p).reshape(3), np.asarray(R).reshape(9)])


def vector_to_pose(x):
    """The 12-vector of ``estimated_object_pose`` → (p (3,), R (3, 3))."""
    return x[:3], x[3:12].reshape(3, 3)


class ObjectEstimate(NamedTuple):
    """One evaluation of :class:`ObjectStateEstimator` (its cache entry)."""

    pose: np.ndarray  #: (p_WO [m], R_WO row-major), size 12
    velocity: np.ndarray  #: ẏ = (v [m/s], ω [rad/s]), size 6
    wrench: np.ndarray  #: F = (force [N], torque about O [N·m]), size 6


def _kinematics_value(law):
    """Model value of the abstract ``arm_kinematics`` input port (an ArmState of the law's
    shapes)."""
    return AbstractValue.Make(ArmState.placeholder(law.n, [law.rows] * law.k))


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
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", _kinematics_value(law))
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


@scalar_template("InternalForcePI_", __name__)
def InternalForcePI_(T):
    class Impl(LeafSystem_[T]):
        """Interaction-force PI loop, Abdallah Eq. (15): a_rel from measured contact forces.

        f_ij = (f_i − f_j)·u_ij per pair (squeeze positive), a = k_P e + k_I ∫e dt with
        e = f*_ij − f_ij, and a_rel_i = +a u_ij, a_rel_j = −a u_ij (both contacts approach for
        a > 0; zero net wrench, so the object task is not disturbed). The integral is a state
        only when k_I > 0: continuous (``period`` = 0) or discrete, updated every ``period``.
        Anti-windup: the integral is clamped to ±integral_limit.

        .. pydrake_system::

            name: InternalForcePI
            input_ports:
            - arm_kinematics
            - grasp_forces
            - desired_interaction_forces
            output_ports:
            - relative_accelerations
            - interaction_forces

        Ports:
            arm_kinematics: ArmState (abstract); contact points p_i (and J, q̇ for the hands'
                twists when the relative-velocity damping k_V, k_Ω is on).
            grasp_forces: stacked f on the object [N, N·m].
            desired_interaction_forces: f*_ij per pair [N].
            relative_accelerations: (a_rel_i [m/s²], α_rel_i [rad/s²]) per hand (or a_rel_i per
                finger), size rows·k.
            interaction_forces: measured f_ij per pair [N].

        Args:
            law: the controller's ObjectImpedanceLaw (pairs, k_P, k_I, clamp).
            period: 0 (continuous integral) or the discrete update period [s].
        """

        def _construct(self, law, period=0.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._law, self._period = law, float(period)
            if self._period < 0:
                raise ConfigError(f"period: expected >= 0 [s], got {self._period}")
            npairs = len(law.pairs)
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", _kinematics_value(law))
            self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * law.k)
            self._ref = self.DeclareVectorInputPort("desired_interaction_forces", npairs)
            self._integral = None
            if law.k_i > 0.0:
                if self._period > 0.0:
                    self._integral = self.DeclareDiscreteState(npairs)
                    self.DeclarePeriodicDiscreteUpdateEvent(
                        self._period, 0.0, self._discrete_update
                    )
                else:
                    self._integral = self.DeclareContinuousState(npairs)
            self._arel = self.DeclareVectorOutputPort(
                "relative_accelerations", law.rows * law.k, self._calc_arel
            )
            self._fij = self.DeclareVectorOutputPort("interaction_forces", npairs, self._calc_fij)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._law, other._period, converter=converter)

        def get_input_port_arm_kinematics(self):
            """The ``arm_kinematics`` input port."""
            return self._kin

        def get_input_port_grasp_forces(self):
            """The ``grasp_forces`` input port."""
            return self._forces

        def get_input_port_desired_interaction_forces(self):
            """The ``desired_interaction_forces`` input port."""
            return self._ref

        def get_output_port_relative_accelerations(self):
            """The ``relative_accelerations`` output port."""
            return self._arel

        def get_output_port_interaction_forces(self):
            """The ``interaction_forces`` output port."""
            return self._fij

        def _xi(self, context):
            if self._integral is None:
                return np.zeros(len(self._law.pairs))
            if self._period > 0.0:
                return context.get_discrete_state(self._integral).get_value()
            return context.get_continuous_state_vector().CopyToVector()

        def _pi(self, context):
            s = self._kin.Eval(context)
            law = self._law
            twists = s.J @ s.v if (law.k_v > 0.0 or law.k_w > 0.0) else None
            return law.interaction(
                s.p, self._forces.Eval(context), self._ref.Eval(context), self._xi(context), twists
            )

        @names_bad_inputs
        def _calc_arel(self, context, output):
            output.SetFromVector(self._pi(context)[0].reshape(-1))

        @names_bad_inputs
        def _calc_fij(self, context, output):
            output.SetFromVector(self._pi(context)[1])

        def DoCalcTimeDerivatives(self, context, derivatives):
            """The continuous variant's state rate (period 0): the integral of the internal-force
            error."""
            if self._integral is not None and self._period == 0.0:
                derivatives.get_mutable_vector().SetFromVector(self._pi(context)[2])

        def _discrete_update(self, context, discrete_state):
            discrete_state.get_mutable_vector(self._integral).SetFromVector(
                self._xi(context) + self._period * self._pi(context)[2]
            )

    return Impl


InternalForcePI = InternalForcePI_[None]


@scalar_template("JointImpedance_", __name__)
def JointImpedance_(T):
    class Impl(LeafSystem_[T]):
        """Secondary task q̈*_ns = M_j⁻¹(τ_f − B_j q̇ − K_j Δq), Abdallah Eq. (22) (M_j = M
        allowed).

        τ_f = −Jᵀf (Eq. 17) from the measured grasp forces (dropped when the law's
        ``include_contact_torque`` is False).

        .. pydrake_system::

            name: JointImpedance
            input_ports:
            - arm_kinematics
            - grasp_forces
            - joint_reference
            output_ports:
            - null_space_acceleration

        Ports:
            arm_kinematics: ArmState (abstract).
            grasp_forces: stacked f on the object [N, N·m].
            joint_reference: q* [rad], size n.
            null_space_acceleration: q̈*_ns [rad/s²], size n.

        Args:
            law: the controller's ObjectImpedanceLaw (joint gains).
        """

        def _construct(self, law, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._law = law
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", _kinematics_value(law))
            self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * law.k)
            self._ref = self.DeclareVectorInputPort("joint_reference", law.n)
            self._qdd_ns = self.DeclareVectorOutputPort(
                "null_space_acceleration", law.n, self._calc
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._law, converter=converter)

        def get_input_port_arm_kinematics(self):
            """The ``arm_kinematics`` input port."""
            return self._kin

        def get_input_port_grasp_forces(self):
            """The ``grasp_forces`` input port."""
            return self._forces

        def get_input_port_joint_reference(self):
            """The ``joint_reference`` input port."""
            return self._ref

        def get_output_port_null_space_acceleration(self):
            """The ``null_space_acceleration`` output port."""
            return self._qdd_ns

        @names_bad_inputs
        def _calc(self, context, output):
            s = self._kin.Eval(context)
            output.SetFromVector(
                self._law.null_space_acceleration(
                    s.M,
                    s.J,
                    s.v,
                    s.q,
                    self._ref.Eval(context),
                    self._forces.Eval(context),
                    s.M_factor,
                )
            )

    return Impl


JointImpedance = JointImpedance_[None]


@scalar_template("ObjectImpedanceInverseDynamics_", __name__)
def ObjectImpedanceInverseDynamics_(T):
    class Impl(LeafSystem_[T]):
        """Primary object impedance with closed-chain inverse dynamics, Abdallah Eqs. (10)–(11),
        (20)–(22).

        Per evaluation, with r_i = p_i − p_O from the estimated pose:
        G (Eq. 4), h with the relative accelerations a_rel (Eq. 3), E for the grasp and task
        (Sec. IV closed form or numeric), Ĵ = EJ, Ĵ̇q̇ = EJ̇q̇, Ĝ = EGS⁺S, ĥ = Eh (Eq. 10);
        ÿ* = M_o⁻¹(F − F* − B_o ẏ − K_o Δy) (Eq. 22) with the angle-axis orientation error;
        q̈* = Ĵ⁺(Ĝÿ* + ĥ − Ĵ̇q̇) + N q̈*_ns (Eq. 21); τ = M q̈* + c − τ_f, τ_f = −Jᵀf (Eqs. 17, 20).
        M and c are the arms-only model's: no object dynamics.

        .. pydrake_system::

            name: ObjectImpedanceInverseDynamics
            input_ports:
            - arm_kinematics
            - grasp_forces
            - estimated_object_pose
            - estimated_object_velocity
            - estimated_external_wrench
            - desired_object_pose
            - desired_wrench
            - null_space_acceleration
            - relative_accelerations
            output_ports:
            - actuation
            - torque_saturated

        Ports:
            arm_kinematics: ArmState (abstract).
            grasp_forces: stacked f on the object [N, N·m].
            estimated_object_pose: (p_WO [m], R_WO row-major), size 12.
            estimated_object_velocity: ẏ = (v, ω) [m/s, rad/s], size 6.
            estimated_external_wrench: F [N, N·m], size 6.
            desired_object_pose: (p* [m], roll-pitch-yaw* [rad]) — xyz Euler angles, size 6.
            desired_wrench: F* [N, N·m], size 6.
            null_space_acceleration: q̈*_ns [rad/s²], size n.
            relative_accelerations: (a_rel_i, α_rel_i) per hand [m/s², rad/s²], size rows·k.
            actuation: joint torques τ [N·m] clipped to ``effort_limits``, size n.
            torque_saturated: per joint 1 where τ was clipped, else 0 (float), size n.

        Args:
            law: the controller's ObjectImpedanceLaw (task, gains, projector, annihilator).
            effort_limits: per-joint torque limits [N·m], shape (n,) (None: unlimited).
        """

        def _construct(self, law, effort_limits=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._law = law
            self._limits = (
                np.full(law.n, np.inf)
                if effort_limits is None
                else np.asarray(effort_limits, float)
            )
            n, k = law.n, law.k
            self._kin = self.DeclareAbstractInputPort("arm_kinematics", _kinematics_value(law))
            self._forces = self.DeclareVectorInputPort("grasp_forces", law.rows * k)
            self._pose = self.DeclareVectorInputPort("estimated_object_pose", POSE_SIZE)
            self._vel = self.DeclareVectorInputPort("estimated_object_velocity", 6)
            self._wrench = self.DeclareVectorInputPort("estimated_external_wrench", 6)
            self._pose_des = self.DeclareVectorInputPort("desired_object_pose", 6)
            self._wrench_des = self.DeclareVectorInputPort("desired_wrench", 6)
            self._qdd_ns = self.DeclareVectorInputPort("null_space_acceleration", n)
            self._a_rel = self.DeclareVectorInputPort("relative_accelerations", law.rows * k)
            self._torque = self.DeclareCacheEntry(
                "saturated_torque",
                ValueProducer(
                    lambda: AbstractValue.Make((np.zeros(n), np.zeros(n))), self._calc_torque
                ),
                prerequisites_of_calc={self.all_input_ports_ticket()},
            )
            self._actuation = self.DeclareVectorOutputPort(
                "actuation",
                n,
                lambda c, o: o.SetFromVector(self._torque.Eval(c)[0]),
                prerequisites_of_calc={self._torque.ticket()},
            )
            self._saturated = self.DeclareVectorOutputPort(
                "torque_saturated",
                n,
                lambda c, o: o.SetFromVector(self._torque.Eval(c)[1]),
                prerequisites_of_calc={self._torque.ticket()},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._law, other._limits, converter=converter)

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

        def get_input_port_estimated_object_pose(self):
            """The ``estimated_object_pose`` input port."""
            return self._pose

        def get_input_port_estimated_object_velocity(self):
            """The ``estimated_object_velocity`` input port."""
            return self._vel

        def get_input_port_estimated_external_wrench(self):
            """The ``estimated_external_wrench`` input port."""
            return self._wrench

        def get_input_port_desired_object_pose(self):
            """The ``desired_object_pose`` input port."""
            return self._pose_des

        def get_input_port_desired_wrench(self):
            """The ``desired_wrench`` input port."""
            return self._wrench_des

        def get_input_port_null_space_acceleration(self):
            """The ``null_space_acceleration`` input port."""
            return self._qdd_ns

        def get_input_port_relative_accelerations(self):
            """The ``relative_accelerations`` input port."""
            return self._a_rel

        def get_output_port_actuation(self):
            """The ``actuation`` output port."""
            return self._actuation

        def get_output_port_torque_saturated(self):
            """The ``torque_saturated`` output port."""
            return self._saturated

        @names_bad_inputs
        def _calc_torque(self, context, value):
            s = self._kin.Eval(context)
            p_O, R_O = vector_to_pose(self._pose.Eval(context))
            tau = self._law.torque(
                s.M,
                s.c,
                s.J,
                s.Jdot_qdot,
                s.v,
                self._forces.Eval(context),
                s.p,
                p_O,
                R_O,
                self._vel.Eval(context),
                self._wrench.Eval(context),
                self._pose_des.Eval(context),
                self._wrench_des.Eval(context),
                self._qdd_ns.Eval(context),
                self._a_rel.Eval(context).reshape(self._law.k, self._law.rows),
                s.M_factor,
            )
            value.set_value(saturate(tau, self._limits))

    return Impl


ObjectImpedanceInverseDynamics = ObjectImpedanceInverseDynamics_[None]


@dc.dataclass
class ObjectImpedanceController:
    """Handles returned by :func:`add_object_impedance_controller`.

    The input ports are left for the caller to drive (or use :func:`connect_constant_references`).

    Attributes:
        kinematics, estimator, internal_force, joint_impedance, inverse_dynamics: the composable
            systems (None on the fast path).
        zoh: the zero-order hold on the actuation (sampled composable mode) or None.
        desired_object_pose, desired_wrench, joint_reference, desired_interaction_forces:
            the input ports to drive.
        actuation: the joint-torque output port (after the zero-order hold when sampled).
        torque_saturated: per-joint saturation flags (1: clipped to the effort limit).
        tick: the fused :class:`~drake_coop.systems.object_impedance_tick.ObjectImpedanceTick`
            (fast path) or None.
        arm_model: the controller's model of the arms.
    """

    kinematics: Any
    estimator: Any
    internal_force: Any
    joint_impedance: Any
    inverse_dynamics: Any
    zoh: Any
    desired_object_pose: Any
    desired_wrench: Any
    joint_reference: Any
    desired_interaction_forces: Any
    actuation: Any = None
    tick: Any = None
    arm_model: Any = None
    torque_saturated: Any = None

    @property
    def law(self) -> ObjectImpedanceLaw:
        """The per-tick law shared by the controller's systems."""
        return self.tick.law if self.tick is not None else self.inverse_dynamics.law

    @property
    def fast(self) -> bool:
        """True when the controller is the one-system compiled tick."""
        return self.tick is not None


def add_object_impedance_controller(
    builder,
    world,
    *,
    arm_state_port,
    grasp_forces_port,
    config: ObjectImpedanceConfig | None = None,
    arm_model: ArmModel | None = None,
    actuation_port=None,
    fast: bool | None = None,
    effort_limits: bool = True,
):
    """Adds Abdallah's controller (estimator, PI loop, joint impedance, object impedance + ID).

    A sampled controller (``config.control_period > 0``) is by default the float fast path: one
    :class:`~drake_coop.systems.object_impedance_tick.ObjectImpedanceTick` that evaluates the
    whole tick in one compiled call (same numbers as the composable systems). ``fast=False``
    keeps the composable systems (AutoDiffXd-capable, inspectable ports); a continuous
    controller always uses them.

    Args:
        builder: the DiagramBuilder holding ``world``.
        world: :class:`drake_coop.plant.WorldHandles` of the Abdallah world.
        arm_state_port: output port with (q, q̇) of the arms (e.g. ``add_arm_state_selector``).
        grasp_forces_port: the grasp force sensor's output.
        config: gains and options (default: Sec. VII-B with Table II gains, position-only).
        arm_model: the controller's model of the arms (default: built from the model set).
        actuation_port: where the torques go (default: the plant's actuation input).
        fast: None (default: the fast path when sampled and numba is available), True, False.
        effort_limits: saturate the torques at the arm model's effort limits (the default
            model's are the robot's; False: the default model without limits).

    Returns:
        :class:`ObjectImpedanceController` with the input ports to drive.
    """
    config = config if config is not None else ObjectImpedanceConfig.abdallah_sec_vii_b()
    joint_names = world.joint_names
    config.validate(joint_names=joint_names)
    model = (
        arm_model
        if arm_model is not None
        else ArmModel.from_arms_plant(make_arms_model_plant(world, effort_limits=effort_limits))
    )
    if ContactKind.common(c.kind for c in world.contacts) is not ContactKind.HAND:
        raise ConfigError(
            "world: the object impedance estimator needs hand grasps (6-D contacts) for the object "
            "orientation; finger grasps would need a pose estimate from >= 3 contact points"
        )
    period = config.control_period
    law = config.law(world)
    target = (
        actuation_port if actuation_port is not None else world.plant.get_actuation_input_port()
    )
    tick = None
    if fast is None:
        fast = period > 0.0 and fast_available()
        if fast:
            from drake_coop.math.fast.object_impedance import UnsupportedFastPath
            from drake_coop.systems.object_impedance_tick import ObjectImpedanceTick

            try:
                tick = ObjectImpedanceTick(law, model, period)
            except UnsupportedFastPath:
                fast = False  # e.g. numeric annihilator with pinv_damping: the composable systems
    elif fast:
        from drake_coop.math.fast.object_impedance import UnsupportedFastPath
        from drake_coop.systems.object_impedance_tick import ObjectImpedanceTick

        try:
            tick = ObjectImpedanceTick(law, model, period)
        except UnsupportedFastPath as err:
            raise ConfigError(
                f"fast: the compiled tick does not cover this configuration ({err})"
            ) from None
    if fast:
        tick = builder.AddSystem(tick)
        tick.set_name("object_impedance_tick")
        connect(builder, arm_state_port, tick.get_input_port_arm_state())
        connect(builder, grasp_forces_port, tick.get_input_port_grasp_forces())
        connect(builder, tick.get_output_port_actuation(), target)
        return ObjectImpedanceController(
            None,
            None,
            None,
            None,
            None,
            None,
            tick.get_input_port_desired_object_pose(),
            tick.get_input_port_desired_wrench(),
            tick.get_input_port_joint_reference(),
            tick.get_input_port_desired_interaction_forces(),
            tick.get_output_port_actuation(),
            tick,
            model,
            tick.get_output_port_torque_saturated(),
        )
    kin = builder.AddSystem(ArmKinematics(model))
    kin.set_name("arm_kinematics")
    est = builder.AddSystem(ObjectStateEstimator(law))
    est.set_name("object_state_estimator")
    pi = builder.AddSystem(InternalForcePI(law, period))
    pi.set_name("internal_force_pi")
    ji = builder.AddSystem(JointImpedance(law))
    ji.set_name("joint_impedance")
    idc = builder.AddSystem(ObjectImpedanceInverseDynamics(law, model.effort_limits))
    idc.set_name("object_impedance_inverse_dynamics")
    connect(builder, arm_state_port, kin.get_input_port_arm_state())
    for system in (est, pi, ji, idc):
        connect(
            builder, kin.get_output_port_arm_kinematics(), system.get_input_port_arm_kinematics()
        )
        connect(builder, grasp_forces_port, system.get_input_port_grasp_forces())
    connect(
        builder,
        est.get_output_port_estimated_object_pose(),
        idc.get_input_port_estimated_object_pose(),
    )
    connect(
        builder,
        est.get_output_port_estimated_object_velocity(),
        idc.get_input_port_estimated_object_velocity(),
    )
    connect(
        builder,
        est.get_output_port_estimated_external_wrench(),
        idc.get_input_port_estimated_external_wrench(),
    )
    connect(
        builder,
        ji.get_output_port_null_space_acceleration(),
        idc.get_input_port_null_space_acceleration(),
    )
    connect(
        builder,
        pi.get_output_port_relative_accelerations(),
        idc.get_input_port_relative_accelerations(),
    )
    zoh = None
    actuation = idc.get_output_port_actuation()
    if period > 0.0:
        zoh = builder.AddSystem(ZeroOrderHold(period, len(joint_names)))
        zoh.set_name("actuation_zoh")
        connect(builder, actuation, zoh.get_input_port())
        actuation = zoh.get_output_port()
    connect(builder, actuation, target)
    return ObjectImpedanceController(
        kin,
        est,
        pi,
        ji,
        idc,
        zoh,
        idc.get_input_port_desired_object_pose(),
        idc.get_input_port_desired_wrench(),
        ji.get_input_port_joint_reference(),
        pi.get_input_port_desired_interaction_forces(),
        actuation,
        arm_model=model,
        torque_saturated=idc.get_output_port_torque_saturated(),
    )
