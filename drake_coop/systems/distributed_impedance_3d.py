"""Szewczyk's distributed impedance in 3-D as Drake systems, on the two-arm humanoid.

* :class:`HandImpedanceController` — one 7-DOF arm's 6-D force-based impedance controller with
  force loops and a damped self-motion (Eqs. 8–10, Fig. 8 in 3-D,
  :class:`~drake_coop.math.distributed_spatial.SpatialArmImpedanceLaw`). It holds a model of
  **its own arm only** (:func:`~drake_coop.plant.arms_plant.make_arms_model_plant` with
  ``arm``); its ports carry only that arm's state, its own hand's wrench sensor and its planner
  outputs.
* :class:`SpatialReferencePlannerSystem` — the only shared computation: per-hand references on
  SE(3) from the desired object motion, squeeze and external wrench (Eqs. 11–14,
  :class:`~drake_coop.math.distributed_spatial.SpatialReferencePlanner`).
* :func:`add_distributed_impedance_3d` — wires both arms and the planner to Abdallah's world.
  Each arm's state comes through its own selector (a MatrixGain that picks the arm's 7 angles
  and 7 rates out of the humanoid's state) and its wrench through its own output of the sensor
  demultiplexer.

Sampled mode (``period > 0``): the planner's filters and the force loops are discrete states
updated every period and each arm's torque passes a zero-order hold.
"""

import dataclasses as dc
from typing import Any, NamedTuple

import numpy as np
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.primitives import Demultiplexer, MatrixGain, Multiplexer, ZeroOrderHold

from drake_coop.errors import ConfigError
from drake_coop.math.distributed_spatial import (
    OBJECT_STATE_SIZE,
    REFERENCE_SIZE,
    SpatialReferencePlanner,
)
from drake_coop.plant.arms_plant import make_arms_model_plant
from drake_coop.systems._distributed_common import (
    ArmControllerMixin,
    FilterPlannerMixin,
    check_driven_arms,
    zero_torques,
)
from drake_coop.systems._ports import connect, names_bad_inputs, raise_for_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.arm_model import ArmModel, CompiledArmModel
from drake_coop.systems.distributed_impedance_3d_config import (
    COMPONENTS,
    DistributedImpedance3dConfig,
    HandGainsConfig,
)

__all__ = [
    "COMPONENTS",
    "DistributedImpedance3dConfig",
    "DistributedImpedance3dHandles",
    "HandGainsConfig",
    "HandImpedanceController",
    "SpatialPlan",
    "SpatialReferencePlannerSystem",
    "add_distributed_impedance_3d",
    "make_spatial_planner",
]


class SpatialPlan(NamedTuple):
    """One evaluation of the 3-D planner: the cache entry."""

    references: np.ndarray  #: per hand (p̃, R̃, Ṽ, Ṽ̇), shape (2, 24)
    contact_wrenches: np.ndarray  #: per hand F̃_c in its accompanying frame, shape (2, 6)
    filter_rates: np.ndarray  #: d/dt of the Eq. (14) filter states, size 12

    @property
    def filter_input(self) -> np.ndarray:
        """What the Eq. (14) filters take: F̃_c in the accompanying hand frames."""
        return self.contact_wrenches


@scalar_template("HandImpedanceController_", __name__)
def HandImpedanceController_(T):
    class Impl(ArmControllerMixin, LeafSystem_[T]):
        """One arm's 6-D force-based impedance with force loops, Szewczyk Eqs. (8)–(10) in 3-D.

        .. pydrake_system::

            name: HandImpedanceController
            input_ports:
            - arm_state
            - hand_wrench
            - reference
            - desired_contact_wrench
            output_ports:
            - actuation
            - torque_saturated

        Ports:
            arm_state: (q [rad], q̇ [rad/s]) of this arm only, size 2n (14).
            hand_wrench: this hand's wrench on the object (f [N], t [N·m]), world, size 6.
            reference: (p̃, R̃ row-major, Ṽ, Ṽ̇) of this hand, size 24 (from the planner).
            desired_contact_wrench: F̃_c in the reference hand frame [N, N·m], size 6.
            actuation: joint torques [N·m] clipped to the model's effort limits, size n.
            torque_saturated: per joint 1 where τ was clipped, else 0, size n. While a joint is
                clipped, the force-loop offsets δ hold (anti-windup).

        Args:
            arm_model: the model of this arm only (:class:`~drake_coop.systems.kinematics.
                ArmModel` with one hand frame).
            law: :class:`~drake_coop.math.distributed_spatial.SpatialArmImpedanceLaw`.
            period: 0 (continuous force loops) or the sample period [s].
        """

        def _construct(self, arm_model, law, period=0.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            if len(arm_model.frame_names) != 1 or arm_model.dims != [6]:
                raise ConfigError(
                    f"arm_model: expected one hand frame (6-D contact), got {arm_model.frame_names}"
                )
            posture = getattr(law, "posture", None)
            if posture is not None and posture.shape != (arm_model.n,):
                raise ConfigError(
                    f"law.posture: expected the {arm_model.n} joint angles of "
                    f"{arm_model.frame_names[0]}'s arm [rad], got {posture.shape[0]}"
                )
            self._declare_arm_controller(
                T,
                arm_model,
                law,
                period,
                force_port=("hand_wrench", 6),
                reference_size=REFERENCE_SIZE,
                desired_port=("desired_contact_wrench", 6),
            )
            # float arms with a compiled model: model and law in one compiled call (the numpy
            # law stays the reference, and names the error when the kernel reports one)
            self._fused = None
            if T is float and isinstance(self._model, CompiledArmModel):
                from drake_coop.math.fast import _jit
                from drake_coop.math.fast.distributed_spatial import (
                    hand_law_params,
                    hand_tick_from_state,
                )

                self._fused = (*self._model._args, hand_law_params(law))
                z6 = np.zeros(6)
                _jit.warm_up(
                    "hand_tick_from_state",
                    hand_tick_from_state,
                    np.zeros(2 * self._n),
                    z6,
                    np.r_[np.zeros(3), np.eye(3).reshape(9), np.zeros(12)],
                    z6,
                    z6,
                    *self._fused,
                )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other._source_model, other._law, other._period, converter=converter
            )

        def get_input_port_hand_wrench(self):
            """The ``hand_wrench`` input port."""
            return self._force

        def get_input_port_desired_contact_wrench(self):
            """The ``desired_contact_wrench`` input port."""
            return self._fdes

        @names_bad_inputs
        def _calc_step(self, context, value):
            x = self._state.Eval(context)
            n = self._n
            if self._fused is not None:
                from drake_coop.math.fast.distributed_spatial import hand_tick_from_state

                status, tau, delta_rate = hand_tick_from_state(
                    x,
                    self._force.Eval(context),
                    self._ref.Eval(context),
                    self._fdes.Eval(context),
                    self._delta_value(context),
                    *self._fused,
                )
                if status == 0:
                    value.set_value(self._saturated_step(tau, delta_rate))
                    return
                raise_for_bad_inputs(self, context)  # a bad input is named, not computed with
            s = self._model.evaluate(x[:n], x[n:])
            tau, delta_rate = self._law.step(
                s.M,
                s.c,
                s.J,
                s.Jdot_qdot,
                s.q,
                s.v,
                s.p[0],
                s.R[0],
                self._force.Eval(context),
                self._ref.Eval(context),
                self._fdes.Eval(context),
                self._delta_value(context),
            )
            value.set_value(self._saturated_step(tau, delta_rate))

    return Impl


HandImpedanceController = HandImpedanceController_[None]


@scalar_template("SpatialReferencePlannerSystem_", __name__)
def SpatialReferencePlannerSystem_(T):
    class Impl(FilterPlannerMixin, LeafSystem_[T]):
        """The shared reference computation of 3-D distributed impedance, Szewczyk Eqs. (11)–(14).

        .. pydrake_system::

            name: SpatialReferencePlannerSystem
            input_ports:
            - desired_object_state
            - desired_internal_force
            - desired_external_force
            output_ports:
            - <arm>.reference
            - <arm>.desired_contact_wrench

        Ports:
            desired_object_state: (p° [m], roll-pitch-yaw [rad], their first and second time
                derivatives), size 18.
            desired_internal_force: η̃ [N], each hand's push toward the other, size 1.
            desired_external_force: wrench of the environment on the object at O°, world
                (force, moment) [N, N·m], size 6.
            <arm>.reference: (p̃, R̃, Ṽ, Ṽ̇) for that hand, size 24.
            <arm>.desired_contact_wrench: F̃_c in that hand's accompanying frame, size 6.

        Args:
            planner: :class:`~drake_coop.math.distributed_spatial.SpatialReferencePlanner`.
            arms: arm names in contact order.
            period: 0 (continuous Eq. 14 filters) or the sample period [s] (exact ZOH filters).
            initial_filter_state: X̃₊ at t = 0, size 12 (default zeros).
        """

        def _construct(
            self,
            planner,
            arms=("right", "left"),
            period=0.0,
            initial_filter_state=None,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter)
            # float diagrams: the compiled planner (same numbers, one call)
            fast = None
            from drake_coop.math.fast import available

            if T is float and available():
                from drake_coop.math.fast.distributed_spatial import (
                    plan_two_hands,
                    planner_params,
                    warm_up_plan,
                )

                fast = (plan_two_hands, planner_params(planner))
                warm_up_plan(fast[1], discrete=float(period) > 0.0)
            self._declare_planner(
                T,
                planner,
                arms,
                period,
                initial_filter_state,
                sizes=(OBJECT_STATE_SIZE, 6, 12, REFERENCE_SIZE),
                desired_port=("desired_contact_wrench", 6, "contact_wrenches"),
                placeholder=SpatialPlan(
                    np.zeros((2, REFERENCE_SIZE)), np.zeros((2, 6)), np.zeros(12)
                ),
                fast=fast,
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other._planner, other._arms, other._period, other._x0, converter=converter
            )

        def get_output_port_desired_contact_wrench(self, arm: str):
            """``<arm>.desired_contact_wrench`` F̃_c in the hand's accompanying frame, size 6."""
            return self._desired[arm]

    return Impl


SpatialReferencePlannerSystem = SpatialReferencePlannerSystem_[None]


@dc.dataclass
class DistributedImpedance3dHandles:
    """What :func:`add_distributed_impedance_3d` returns.

    Attributes:
        planner: the SpatialReferencePlannerSystem; planner_math: the planner it runs.
        controllers: {arm: HandImpedanceController}; selectors: {arm: its state selector}.
        desired_object_state, desired_internal_force, desired_external_force: planner inputs.
        actuation: {arm: its joint-torque output (after its zero-order hold when sampled)}.
        torque_saturated: {arm: its per-joint saturation flags port}.
        tick: the :class:`~drake_coop.systems.distributed_tick.DistributedImpedance3dTick`
            when both arms and the planner tick as one system (``one_system``); then
            ``planner``, ``controllers`` and ``selectors`` are empty (None, {}), ``actuation``
            holds the tick's per-arm outputs and the planner inputs are the tick's.
    """

    planner: object
    planner_math: SpatialReferencePlanner
    controllers: dict
    selectors: dict
    desired_object_state: object
    desired_internal_force: object
    desired_external_force: object
    actuation: dict = dc.field(default_factory=dict)
    torque_saturated: dict = dc.field(default_factory=dict)
    tick: Any = None


def make_spatial_planner(world, config: DistributedImpedance3dConfig) -> SpatialReferencePlanner:
    """The 3-D planner for Abdallah's world: grasp frames, object inertia and grasp stiffness
    from the plant; the object mass from ``config.object_mass`` when given."""
    plant = world.plant
    ctx = plant.CreateDefaultContext()
    body = world.object_body
    G = body.CalcSpatialInertiaInBodyFrame(ctx)
    if np.linalg.norm(G.get_com()) > 1e-12:
        raise ConfigError(
            f"world.object: the 3-D planner takes the object frame at the mass centre, got the "
            f"centre at {G.get_com().tolist()} m in the body frame"
        )
    offsets = []
    for c in world.contacts:
        X = c.object_frame.GetFixedPoseInBodyFrame()
        offsets.append((X.translation(), X.rotation().matrix()))
    grasp = world.grasp
    k = (
        (grasp.translational_stiffness, grasp.rotational_stiffness)
        if (config.compensate_contact_deflection and grasp.model == "bushing")
        else (0.0, 0.0)
    )
    return SpatialReferencePlanner(
        grasp_offsets=offsets,
        object_mass=config.object_mass if config.object_mass is not None else G.get_mass(),
        object_inertia=G.CalcRotationalInertia().CopyToFullMatrix3(),
        impedances=[config.gains(c.name).impedance() for c in world.contacts],
        gravity=plant.gravity_field().gravity_vector(),
        contact_stiffness=k,
    )


def _selector(plant, instance, indices) -> np.ndarray:
    """The rows of the instance's state (q, v) that are the given arm joints' q and v."""
    nq, nv = plant.num_positions(instance), plant.num_velocities(instance)
    q_all = plant.GetPositionsFromArray(instance, np.arange(plant.num_positions(), dtype=float))
    v_all = plant.GetVelocitiesFromArray(instance, np.arange(plant.num_velocities(), dtype=float))
    D = np.zeros((2 * len(indices), nq + nv))
    for row, (qi, vi) in enumerate(indices):
        D[row, int(np.nonzero(q_all == qi)[0][0])] = 1.0
        D[len(indices) + row, nq + int(np.nonzero(v_all == vi)[0][0])] = 1.0
    return D


def add_distributed_impedance_3d(
    builder,
    world,
    *,
    grasp_forces_port,
    config: DistributedImpedance3dConfig | None = None,
    initial_object_state=None,
    actuation_port=None,
    effort_limits: bool = True,
    driven_arms=None,
    one_system: bool = False,
) -> DistributedImpedance3dHandles:
    """Adds one HandImpedanceController per arm and the shared planner to a two-hand world.

    Args:
        builder: the DiagramBuilder holding ``world``.
        world: WorldHandles of a world with two hand grasps (the humanoid, two Pandas, a user's
            arms); the arms in contact order.
        grasp_forces_port: the grasp sensor's output, (f, t) per hand, size 12.
        config: gains and options (default :class:`DistributedImpedance3dConfig`).
        initial_object_state: the desired object state at t = 0 (18,): the filters start at
            their static value for it (a grasp that starts loaded starts in equilibrium).
        actuation_port: an input port taking both arms' torques in the plant's actuation order
            (the arms' joints); default: the plant's actuation input.
        effort_limits: the arm controllers saturate at their models' effort limits.
        driven_arms: the arms whose controllers are added (one arm's process of a distributed
            controller over LCM, :mod:`drake_coop.runner.split`); the planner is whole (its
            inputs are the references, not measurements) and the other arms' torques are
            zero. Default: every arm.
        one_system: tick both arms and the planner in one system
            (:class:`~drake_coop.systems.distributed_tick.DistributedImpedance3dTick`:
            the same numbers, a fraction of the per-tick Python) where it applies: sampled,
            every arm driven, numba available and both arms' models compiled; otherwise (and by
            default) one system per arm and the planner. The handles' ``tick`` says which.
    """
    config = config if config is not None else DistributedImpedance3dConfig()
    config.validate()
    if len(world.contacts) != 2 or any(c.kind.rows != 6 for c in world.contacts):
        raise ConfigError(
            f"world: the 3-D distributed impedance drives two hand grasps, got contacts "
            f"{[(c.name, c.kind.name) for c in world.contacts]}"
        )
    planner_math = make_spatial_planner(world, config)
    period = config.control_period
    x0 = None
    if initial_object_state is not None:
        x0 = planner_math.static_filter_state(initial_object_state, config.internal_force)
    arms = tuple(c.name for c in world.contacts)
    driven = check_driven_arms(arms, driven_arms)
    if one_system and period > 0.0 and driven == arms:
        handles = _add_one_system(
            builder, world, planner_math, config, arms, period, x0, grasp_forces_port,
            actuation_port, effort_limits,
        )  # fmt: skip
        if handles is not None:
            return handles
    planner = builder.AddSystem(SpatialReferencePlannerSystem(planner_math, arms, period, x0))
    planner.set_name("reference_planner")
    demux = builder.AddSystem(Demultiplexer([6, 6]))
    demux.set_name("hand_wrench_demux")
    connect(builder, grasp_forces_port, demux.get_input_port())
    plant = world.plant
    sizes = [world.arms[arm].stop - world.arms[arm].start for arm in arms]
    mux = builder.AddSystem(Multiplexer(sizes))
    mux.set_name("actuation_mux")
    connect(
        builder,
        mux.get_output_port(0),
        actuation_port if actuation_port is not None else plant.get_actuation_input_port(),
    )
    ctx = plant.CreateDefaultContext()
    q_default = plant.GetPositions(ctx)
    controllers, selectors, actuation, saturated = {}, {}, {}, {}
    for k, arm in enumerate(arms):
        if arm not in driven:
            connect(builder, zero_torques(builder, arm, sizes[k]), mux.get_input_port(k))
            continue
        joints = world.arm_joints[world.arms[arm]]
        instance = joints[0].model_instance()
        if any(j.model_instance() != instance for j in joints):
            raise ConfigError(f"world: arm {arm!r} has joints in more than one model instance")
        sel = builder.AddSystem(
            MatrixGain(
                _selector(
                    plant, instance, [(j.position_start(), j.velocity_start()) for j in joints]
                )
            )
        )
        sel.set_name(f"{arm}.arm_state_selector")
        connect(builder, plant.get_state_output_port(instance), sel.get_input_port())
        model = ArmModel.from_arms_plant(
            make_arms_model_plant(world, arm=arm, effort_limits=effort_limits)
        )
        posture = np.array([q_default[j.position_start()] for j in joints])
        ctrl = builder.AddSystem(
            HandImpedanceController(model, config.gains(arm).law(posture), period)
        )
        ctrl.set_name(f"{arm}.impedance_controller")
        connect(builder, sel.get_output_port(), ctrl.get_input_port_arm_state())
        connect(builder, demux.get_output_port(k), ctrl.get_input_port_hand_wrench())
        connect(builder, planner.get_output_port_reference(arm), ctrl.get_input_port_reference())
        connect(
            builder,
            planner.get_output_port_desired_contact_wrench(arm),
            ctrl.get_input_port_desired_contact_wrench(),
        )
        out = ctrl.get_output_port_actuation()
        if period > 0.0:
            zoh = builder.AddSystem(ZeroOrderHold(period, out.size()))
            zoh.set_name(f"{arm}.actuation_zoh")
            connect(builder, out, zoh.get_input_port())
            out = zoh.get_output_port()
        connect(builder, out, mux.get_input_port(k))
        controllers[arm], selectors[arm], actuation[arm] = ctrl, sel, out
        saturated[arm] = ctrl.get_output_port_torque_saturated()
    return DistributedImpedance3dHandles(
        planner,
        planner_math,
        controllers,
        selectors,
        planner.get_input_port_desired_object_state(),
        planner.get_input_port_desired_internal_force(),
        planner.get_input_port_desired_external_force(),
        actuation,
        saturated,
    )


def _add_one_system(
    builder,
    world,
    planner_math,
    config,
    arms,
    period,
    x0,
    grasp_forces_port,
    actuation_port,
    effort_limits,
):
    """The one-system tick of :func:`add_distributed_impedance_3d` (``one_system``), or None
    when an arm's model does not compile (the caller then adds the per-arm systems)."""
    from drake_coop.math.fast import available
    from drake_coop.systems.distributed_tick import DistributedImpedance3dTick, TickArm

    if not available():
        return None
    plant = world.plant
    nq = plant.num_positions()
    q_default = plant.GetPositions(plant.CreateDefaultContext())
    tick_arms = []
    for arm in arms:
        joints = world.arm_joints[world.arms[arm]]
        source = ArmModel.from_arms_plant(
            make_arms_model_plant(world, arm=arm, effort_limits=effort_limits)
        )
        model = source.fast()
        if not isinstance(model, CompiledArmModel):
            return None
        posture = np.array([q_default[j.position_start()] for j in joints])
        index = [j.position_start() for j in joints] + [nq + j.velocity_start() for j in joints]
        law = config.gains(arm).law(posture)
        tick_arms.append(TickArm(arm, model, law, index, source.effort_limits))
    tick = builder.AddSystem(
        DistributedImpedance3dTick(
            planner_math, tick_arms, plant.num_multibody_states(), period, x0
        )
    )
    tick.set_name("distributed_impedance_3d_tick")
    connect(builder, plant.get_state_output_port(), tick.get_input_port_plant_state())
    connect(builder, grasp_forces_port, tick.get_input_port_grasp_forces())
    mux = builder.AddSystem(Multiplexer([a.n for a in tick_arms]))
    mux.set_name("actuation_mux")
    for k, arm in enumerate(arms):
        connect(builder, tick.get_output_port_actuation(arm), mux.get_input_port(k))
    connect(
        builder,
        mux.get_output_port(0),
        actuation_port if actuation_port is not None else plant.get_actuation_input_port(),
    )
    return DistributedImpedance3dHandles(
        None,
        planner_math,
        {},
        {},
        tick.get_input_port_desired_object_state(),
        tick.get_input_port_desired_internal_force(),
        tick.get_input_port_desired_external_force(),
        {arm: tick.get_output_port_actuation(arm) for arm in arms},
        {arm: tick.get_output_port_torque_saturated(arm) for arm in arms},
        tick,
    )
