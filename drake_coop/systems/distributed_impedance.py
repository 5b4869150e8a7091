"""Szewczyk's distributed impedance as Drake systems: one controller per arm, one shared planner.

* :class:`ArmImpedanceController` — one arm's force-based impedance controller with its external
  force loop (Eqs. 8–10, Fig. 8). It holds a model of **its own arm only** and its ports carry
  only that arm's state, its fingertip force sensor and its reference: the decentralization is
  the point of the paper.
* :class:`ReferencePlanner` — the only shared computation: per-arm references (Eqs. 11–14)
  from the desired object trajectory, internal load and external force.
* :func:`add_distributed_impedance` — wires both arms and the planner to the planar cell.

Sampled mode (``period > 0``, the paper's 5 ms): the planner's filters and the force loops are
discrete states updated every period and each arm's torque passes a zero-order hold; the plant
integrates in C++ between samples.
"""

import dataclasses as dc
from typing import Any, NamedTuple

import numpy as np
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.primitives import Demultiplexer, Multiplexer, ZeroOrderHold

from drake_coop.errors import ConfigError
from drake_coop.math.distributed_planner import (
    REFERENCE_SIZE,
    DistributedReferencePlanner,
    check_force_selection,
)
from drake_coop.plant.arms_plant import make_arms_model_plant
from drake_coop.systems._distributed_common import (
    ArmControllerMixin,
    ArmStep,
    FilterPlannerMixin,
    check_driven_arms,
    zero_torques,
)
from drake_coop.systems._ports import connect, names_bad_inputs, raise_for_bad_inputs
from drake_coop.systems._scalar import scalar_template
from drake_coop.systems.arm_model import ArmModel, CompiledArmModel
from drake_coop.systems.distributed_impedance_config import (
    ArmGainsConfig,
    ComponentGains,
    DistributedImpedanceConfig,
)

__all__ = [
    "OBJECT_STATE_SIZE",
    "ArmGainsConfig",
    "ArmImpedanceController",
    "ArmStep",
    "ComponentGains",
    "DistributedImpedanceConfig",
    "DistributedImpedanceHandles",
    "Plan",
    "ReferencePlanner",
    "add_distributed_impedance",
    "make_planner",
]

#: Size of the desired object state: (x, y, θ), their rates and accelerations.
OBJECT_STATE_SIZE = 9


class Plan(NamedTuple):
    """One evaluation of the planner (:meth:`DistributedReferencePlanner.plan`): the cache entry."""

    references: np.ndarray  #: per arm (X̃, X̃̇, X̃̈, φ), shape (n, 7)
    contact_forces: np.ndarray  #: per arm F̃ in its contact frame, shape (n, 2)
    filter_rates: np.ndarray  #: d/dt of the Eq. (14) filter states, size 2n
    frame_angles: np.ndarray  #: per arm φ [rad], size n

    @property
    def filter_input(self) -> np.ndarray:
        """What the Eq. (14) filters take: F̃ in the contact frames."""
        return self.contact_forces


@scalar_template("ArmImpedanceController_", __name__)
def ArmImpedanceController_(T):
    class Impl(ArmControllerMixin, LeafSystem_[T]):
        """One arm's force-based impedance controller with an external force loop, Szewczyk Eqs.
        (8)–(10).

        Holds only this arm's model (a 2-link planar arm). The target impedance is diagonal in the
        contact frame given by the reference's angle φ; along force-controlled components the
        reference velocity is modified by k_F(F̃ − F) (Fig. 8), integrated as the offset δ
        (continuous state, or discrete every ``period``; one entry per force-controlled component).

        .. pydrake_system::

            name: ArmImpedanceController
            input_ports:
            - arm_state
            - contact_force
            - reference
            - desired_contact_force
            output_ports:
            - actuation
            - torque_saturated

        Ports:
            arm_state: (q [rad], q̇ [rad/s]) of this arm, size 4.
            contact_force: this fingertip's force on the object, world (x, y, z) [N], size 3.
            reference: (X̃ [m], X̃̇ [m/s], X̃̈ [m/s²], φ [rad]), size 7 (from the planner).
            desired_contact_force: F̃ in the contact frame (x, y) [N], size 2.
            actuation: joint torques [N·m] clipped to the arm model's effort limits, size 2.
            torque_saturated: per joint 1 where τ was clipped, else 0, size 2. While a joint is
                clipped, δ holds (anti-windup of the force loop).

        Args:
            arm_model: the model of this arm only (:class:`~drake_coop.systems.arm_model.ArmModel`
                of its own arms plant, e.g. ``make_arms_model_plant("planar_cell", arm="arm1")``).
            law: :class:`~drake_coop.math.distributed_planner.ArmImpedanceLaw`.
            period: 0 (continuous force loop) or the sample period [s].
        """

        def _construct(self, arm_model, law, period=0.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._declare_arm_controller(
                T,
                arm_model,
                law,
                period,
                force_port=("contact_force", 3),
                reference_size=REFERENCE_SIZE,
                desired_port=("desired_contact_force", 2),
            )
            # float 2-joint arms with a compiled model: model and law in one compiled call
            self._fused = None
            if T is float and self._n == 2 and isinstance(self._model, CompiledArmModel):
                from drake_coop.math.fast import _jit
                from drake_coop.math.fast.distributed import arm_law_params, arm_tick_from_state

                self._fused = (*self._model._args, arm_law_params(law))
                z = np.zeros(2)
                _jit.warm_up(
                    "arm_tick_from_state",
                    arm_tick_from_state,
                    np.zeros(4),
                    z,
                    np.zeros(REFERENCE_SIZE),
                    z,
                    z,
                    *self._fused,
                )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other._source_model, other._law, other._period, converter=converter
            )

        def get_input_port_contact_force(self):
            """The ``contact_force`` input port."""
            return self._force

        def get_input_port_desired_contact_force(self):
            """The ``desired_contact_force`` input port."""
            return self._fdes

        @names_bad_inputs
        def _calc_step(self, context, value):
            x = self._state.Eval(context)
            if self._fused is not None:
                from drake_coop.math.fast.distributed import arm_tick_from_state

                status, tau, dd = arm_tick_from_state(
                    x,
                    self._force.Eval(context)[:2],
                    self._ref.Eval(context),
                    self._fdes.Eval(context),
                    self._delta_value(context),
                    *self._fused,
                )
                if status == 0:
                    value.set_value(self._saturated_step(tau, dd))
                    return
                raise_for_bad_inputs(self, context)  # a bad input is named, not computed with
            s = self._model.evaluate(x[: self._n], x[self._n :])
            X, Xd = s.p[0][:2], s.J[:2] @ s.v
            value.set_value(
                self._saturated_step(
                    *self._law.step(
                        s.M,
                        s.c,
                        s.J[:2],
                        s.Jdot_qdot[:2],
                        X,
                        Xd,
                        self._force.Eval(context)[:2],
                        self._ref.Eval(context),
                        self._fdes.Eval(context),
                        self._delta_value(context),
                    )
                )
            )

    return Impl


ArmImpedanceController = ArmImpedanceController_[None]


@scalar_template("ReferencePlanner_", __name__)
def ReferencePlanner_(T):
    class Impl(FilterPlannerMixin, LeafSystem_[T]):
        """The shared reference computation of distributed impedance, Szewczyk Eqs. (11)–(14).

        .. pydrake_system::

            name: ReferencePlanner
            input_ports:
            - desired_object_state
            - desired_internal_force
            - desired_external_force
            output_ports:
            - arm1.reference
            - arm1.desired_contact_force
            - arm2.reference
            - arm2.desired_contact_force

        Ports:
            desired_object_state: (x, y, θ, ẋ, ẏ, θ̇, ẍ, ÿ, θ̈) [m, rad and rates], size 9.
            desired_internal_force: η̃ [N], size 1.
            desired_external_force: wrench of the environment on the object (F_x, F_y, M_z)
                [N, N·m], size 3.
            <arm>.reference: (X̃, X̃̇, X̃̈, φ) for that arm, size 7.
            <arm>.desired_contact_force: F̃ in that arm's contact frame [N], size 2.

        Args:
            planner: :class:`~drake_coop.math.distributed_planner.DistributedReferencePlanner`.
            arms: arm names in contact order.
            period: 0 (continuous Eq. 14 filters) or the sample period [s] (exact ZOH filters).
        """

        def _construct(
            self,
            planner,
            arms=("arm1", "arm2"),
            period=0.0,
            initial_filter_state=None,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter)
            # float diagrams of two contacts: the compiled planner (same numbers, one call)
            fast = None
            from drake_coop.math.fast import available

            if T is float and planner.n == 2 and available():
                from drake_coop.math.fast.distributed import (
                    plan_two_contacts,
                    planner_params,
                    warm_up_plan,
                )

                fast = (plan_two_contacts, planner_params(planner))
                warm_up_plan(fast[1], discrete=float(period) > 0.0)
            m = planner.n
            self._declare_planner(
                T,
                planner,
                arms,
                period,
                initial_filter_state,
                sizes=(OBJECT_STATE_SIZE, 3, 2 * m, REFERENCE_SIZE),
                desired_port=("desired_contact_force", 2, "contact_forces"),
                placeholder=Plan(
                    np.zeros((m, REFERENCE_SIZE)), np.zeros((m, 2)), np.zeros(2 * m), np.zeros(m)
                ),
                fast=fast,
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self, other._planner, other._arms, other._period, other._x0, converter=converter
            )

        def get_output_port_desired_contact_force(self, arm: str):
            """``<arm>.desired_contact_force`` F̃ in the arm's contact frame, size 2."""
            return self._desired[arm]

    return Impl


ReferencePlanner = ReferencePlanner_[None]


@dc.dataclass
class DistributedImpedanceHandles:
    """What :func:`add_distributed_impedance` returns.

    Attributes:
        planner: the ReferencePlanner system; controllers: {arm: ArmImpedanceController}.
        planner_math: the DistributedReferencePlanner it runs.
        desired_object_state, desired_internal_force, desired_external_force: planner inputs.
        actuation: {arm: its joint-torque output port (after its zero-order hold when sampled)}.
        torque_saturated: {arm: its per-joint saturation flags port}.
        tick: the :class:`~drake_coop.systems.distributed_tick.DistributedImpedanceTick` when
            both arms and the planner tick as one system (``one_system``); then ``planner`` is
            None, ``controllers`` is empty, ``actuation`` holds the tick's per-arm outputs and
            the planner inputs are the tick's.
    """

    planner: object
    controllers: dict
    planner_math: DistributedReferencePlanner
    desired_object_state: object
    desired_internal_force: object
    desired_external_force: object
    actuation: dict = dc.field(default_factory=dict)
    torque_saturated: dict = dc.field(default_factory=dict)
    tick: Any = None


def make_planner(world, config: DistributedImpedanceConfig) -> DistributedReferencePlanner:
    """The planner math for a planar-cell world (contact geometry, object inertia from the
    model)."""
    plant = world.plant
    r_O = np.array(
        [c.object_frame.GetFixedPoseInBodyFrame().translation()[:2] for c in world.contacts]
    )
    ctx = plant.CreateDefaultContext()
    M = world.object_body.CalcSpatialInertiaInBodyFrame(ctx)
    I_zz = M.CalcRotationalInertia().CopyToFullMatrix3()[2, 2]
    # Object-mode frame offsets: contact frame y toward the object centre (Eq. 38).
    offsets = np.array([np.arctan2(r[0], -r[1]) for r in r_O])
    k_c = (
        world.grasp.translational_stiffness
        if (config.compensate_contact_deflection and world.grasp.model == "bushing")
        else 0.0
    )
    return DistributedReferencePlanner(
        contact_points=r_O,
        object_mass=config.object_mass if config.object_mass is not None else M.get_mass(),
        object_inertia=I_zz,
        impedances=[config.gains(c.name).impedance() for c in world.contacts],
        frame_mode=config.frame_mode,
        frame_offsets=offsets,
        contact_stiffness=k_c,
    )


def add_distributed_impedance(
    builder,
    world,
    *,
    grasp_forces_port,
    config: DistributedImpedanceConfig | None = None,
    wall_normal=None,
    initial_internal_force: float = 0.0,
    initial_object_pose=None,
    actuation_port=None,
    effort_limits: bool = True,
    driven_arms=None,
    one_system: bool = False,
):
    """Adds one ArmImpedanceController per arm and the shared ReferencePlanner to a planar cell.

    Each controller reads its own arm's state (the plant's per-instance state port), its own
    fingertip's force (its 3 entries of the grasp force sensor) and its planner outputs, and
    drives its own arm's actuation port.

    Args:
        builder: the DiagramBuilder holding ``world`` (from
            :func:`drake_coop.plant.add_planar_cell`).
        world: the planar-cell WorldHandles.
        grasp_forces_port: the grasp force sensor's output (3 entries per contact).
        config: gains and options (default: Table I, transport).
        wall_normal: for the contact task, the wall's inward normal in the object's plane
            (an extra position-controlled column in the πW rank check, Sec. 6.1), or None.
        initial_internal_force: the internal force the grasp starts with [N] (the plant
            builder's ``initial_squeeze``); the planner's filters start at the matching static
            value. 0: filters start at zero.
        initial_object_pose: (x, y, θ) at t = 0 (default: the plant's default pose).
        actuation_port: an input port taking all arms' torques, the plant's actuation order
            (arm1's joints, then arm2's); default: each arm drives its own instance's actuation
            input.
        effort_limits: the arm controllers saturate at their models' effort limits.
        driven_arms: the arms whose controllers are added (one arm's process of a distributed
            controller over LCM, :mod:`drake_coop.runner.split`; needs ``actuation_port``):
            the planner is whole (its inputs are the references, not measurements) and the
            other arms' torques are zero. Default: every arm.
        one_system: tick both arms and the planner in one system
            (:class:`~drake_coop.systems.distributed_tick.DistributedImpedanceTick`: the same
            numbers, a fraction of the per-tick Python) where it applies: sampled, every arm
            driven, numba available and both arms' models compiled; otherwise (and by default)
            one system per arm and the planner. The handles' ``tick`` says which.

    Raises:
        RankDeficiencyError: the force-controlled selection leaves πW rank deficient.
    """
    config = config if config is not None else DistributedImpedanceConfig()
    config.validate()
    planner_math = make_planner(world, config)
    # Sec. 2.3: validate the repartition at the initial configuration.
    ctx = world.plant.CreateDefaultContext()
    theta = (
        world.object_joint.get_rotation(ctx) if hasattr(world.object_joint, "get_rotation") else 0.0
    )
    x0 = np.zeros(OBJECT_STATE_SIZE)
    x0[2] = theta
    F_base, r = planner_math.contact_forces(x0, config.internal_force, np.zeros(3))
    W = planner_math.grasp_map_contact(theta, planner_math.frame_angles(theta, F_base))
    extra = None
    if wall_normal is not None:
        n = np.asarray(wall_normal, float)
        extra = np.array([[n[0]], [n[1]], [0.0]])  # the normal passes through the object's axis
    check_force_selection(
        W, config.force_controlled(), extra, free_directions=config.free_object_directions
    )
    period = config.control_period
    # Start the Eq. (14) filters at their static value F̃/K for the object at rest: a grasp that
    # starts with its internal load (initial_squeeze of the plant builder) starts in equilibrium.
    x_plus0 = None
    if initial_internal_force:
        x_des0 = np.zeros(OBJECT_STATE_SIZE)
        x_des0[:3] = initial_object_pose if initial_object_pose is not None else (0.0, 0.0, theta)
        _, F_c, _, _ = planner_math.plan(
            x_des0, initial_internal_force, np.zeros(3), np.zeros(2 * planner_math.n)
        )
        x_plus0 = (F_c / np.array([z.stiffness for z in planner_math.impedances])).reshape(-1)
    driven = check_driven_arms([c.name for c in world.contacts], driven_arms)
    if one_system and period > 0.0 and len(driven) == len(world.contacts):
        handles = _add_one_system(
            builder, world, planner_math, config, period, x_plus0, grasp_forces_port,
            actuation_port, effort_limits,
        )  # fmt: skip
        if handles is not None:
            return handles
    planner = builder.AddSystem(
        ReferencePlanner(planner_math, tuple(c.name for c in world.contacts), period, x_plus0)
    )
    planner.set_name("reference_planner")
    demux = builder.AddSystem(Demultiplexer([3] * len(world.contacts)))
    demux.set_name("contact_force_demux")
    connect(builder, grasp_forces_port, demux.get_input_port())
    controllers = {}
    actuation = {}
    saturated = {}
    mux = None
    if actuation_port is not None:
        mux = builder.AddSystem(Multiplexer([2] * len(world.contacts)))
        mux.set_name("actuation_mux")
        connect(builder, mux.get_output_port(0), actuation_port)
    if driven_arms is not None and mux is None:
        raise ConfigError("driven_arms: one arm's controller needs the actuation_port")
    for k, c in enumerate(world.contacts):
        if c.name not in driven:
            assert mux is not None  # checked above
            connect(builder, zero_torques(builder, c.name, 2), mux.get_input_port(k))
            continue
        model = ArmModel.from_arms_plant(
            make_arms_model_plant(world, arm=c.name, effort_limits=effort_limits)
        )
        ctrl = builder.AddSystem(ArmImpedanceController(model, config.gains(c.name).law(), period))
        ctrl.set_name(f"{c.name}.impedance_controller")
        inst = world.robot_instances[c.name]
        connect(builder, world.plant.get_state_output_port(inst), ctrl.get_input_port_arm_state())
        connect(builder, demux.get_output_port(k), ctrl.get_input_port_contact_force())
        connect(builder, planner.get_output_port_reference(c.name), ctrl.get_input_port_reference())
        connect(
            builder,
            planner.get_output_port_desired_contact_force(c.name),
            ctrl.get_input_port_desired_contact_force(),
        )
        out = ctrl.get_output_port_actuation()
        if period > 0.0:
            zoh = builder.AddSystem(ZeroOrderHold(period, out.size()))
            zoh.set_name(f"{c.name}.actuation_zoh")
            connect(builder, out, zoh.get_input_port())
            out = zoh.get_output_port()
        if mux is not None:
            connect(builder, out, mux.get_input_port(k))
        else:
            connect(builder, out, world.plant.get_actuation_input_port(inst))
        controllers[c.name] = ctrl
        actuation[c.name] = out
        saturated[c.name] = ctrl.get_output_port_torque_saturated()
    return DistributedImpedanceHandles(
        planner,
        controllers,
        planner_math,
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
    period,
    x_plus0,
    grasp_forces_port,
    actuation_port,
    effort_limits,
):
    """The one-system tick of :func:`add_distributed_impedance` (``one_system``), or None when
    it does not apply (not two contacts, an arm that is not two joints or whose model does not
    compile: the caller then adds the per-arm systems)."""
    from drake_coop.math.fast import available
    from drake_coop.systems.distributed_tick import DistributedImpedanceTick, TickArm

    if not available() or len(world.contacts) != 2:
        return None
    plant = world.plant
    nq = plant.num_positions()
    tick_arms = []
    for c in world.contacts:
        source = ArmModel.from_arms_plant(
            make_arms_model_plant(world, arm=c.name, effort_limits=effort_limits)
        )
        model = source.fast()
        if not isinstance(model, CompiledArmModel) or model.n != 2:
            return None
        # the arm's own instance state (q, v), as its per-arm controller reads it
        inst = world.robot_instances[c.name]
        q = plant.GetPositionsFromArray(inst, np.arange(nq, dtype=float))
        v = plant.GetVelocitiesFromArray(inst, np.arange(plant.num_velocities(), dtype=float))
        index = np.r_[q, nq + v].astype(np.int64)
        law = config.gains(c.name).law()
        tick_arms.append(TickArm(c.name, model, law, index, source.effort_limits))
    tick = builder.AddSystem(
        DistributedImpedanceTick(
            planner_math, tick_arms, plant.num_multibody_states(), period, x_plus0
        )
    )
    tick.set_name("distributed_impedance_tick")
    connect(builder, plant.get_state_output_port(), tick.get_input_port_plant_state())
    connect(builder, grasp_forces_port, tick.get_input_port_grasp_forces())
    names = [c.name for c in world.contacts]
    if actuation_port is not None:
        mux = builder.AddSystem(Multiplexer([2] * len(names)))
        mux.set_name("actuation_mux")
        for k, arm in enumerate(names):
            connect(builder, tick.get_output_port_actuation(arm), mux.get_input_port(k))
        connect(builder, mux.get_output_port(0), actuation_port)
    else:
        for arm in names:
            connect(
                builder,
                tick.get_output_port_actuation(arm),
                plant.get_actuation_input_port(world.robot_instances[arm]),
            )
    return DistributedImpedanceHandles(
        None,
        {},
        planner_math,
        tick.get_input_port_desired_object_state(),
        tick.get_input_port_desired_internal_force(),
        tick.get_input_port_desired_external_force(),
        {arm: tick.get_output_port_actuation(arm) for arm in names},
        {arm: tick.get_output_port_torque_saturated(arm) for arm in names},
        tick,
    )
