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
from typing import Any

from pydrake.systems.primitives import ZeroOrderHold

from drake_coop._moved import moved_names
from drake_coop.errors import ConfigError
from drake_coop.math.fast._jit import available as fast_available
from drake_coop.math.grasp import ContactKind
from drake_coop.math.object_impedance_law import ObjectImpedanceLaw
from drake_coop.plant.arms_plant import make_arms_model_plant
from drake_coop.systems._ports import connect
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.internal_force_pi import InternalForcePI as _InternalForcePI
from drake_coop.systems.joint_impedance import JointImpedance as _JointImpedance
from drake_coop.systems.kinematics import ArmKinematics
from drake_coop.systems.object_impedance_config import (
    ObjectImpedanceConfig,
    grasp_offsets_from_world,
)
from drake_coop.systems.object_impedance_inverse_dynamics import (
    ObjectImpedanceInverseDynamics as _ObjectImpedanceInverseDynamics,
)
from drake_coop.systems.object_state_estimator import ObjectStateEstimator as _ObjectStateEstimator

__all__ = [
    "ObjectImpedanceConfig",
    "ObjectImpedanceController",
    "add_object_impedance_controller",
    "grasp_offsets_from_world",
]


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
        tick: the one compiled system (fast path): the sampled
            :class:`~drake_coop.systems.object_impedance_tick.ObjectImpedanceTick` or the continuous
            :class:`~drake_coop.systems.object_impedance_continuous.ObjectImpedanceContinuous`;
            None on the composable path.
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
        """True when the controller is one compiled system (sampled or continuous)."""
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
    safety=None,
):
    """Adds Abdallah's controller (estimator, PI loop, joint impedance, object impedance + ID).

    A sampled controller (``config.control_period > 0``) is by default the float fast path: one
    :class:`~drake_coop.systems.object_impedance_tick.ObjectImpedanceTick` that evaluates the
    whole tick in one compiled call (same numbers as the composable systems). ``fast=False``
    keeps the composable systems (AutoDiffXd-capable, inspectable ports); a continuous
    controller uses them by default too (the linear analysis converts them to AutoDiffXd), and
    with ``fast=True`` it is one compiled continuous-time system instead,
    :class:`~drake_coop.systems.object_impedance_continuous.ObjectImpedanceContinuous` (float
    only, same numbers).

    Args:
        builder: the DiagramBuilder holding ``world``.
        world: :class:`drake_coop.plant.WorldHandles` of the Abdallah world.
        arm_state_port: output port with (q, q̇) of the arms (e.g. ``add_arm_state_selector``).
        grasp_forces_port: the grasp force sensor's output.
        config: gains and options (default: Sec. VII-B with Table II gains, position-only).
        arm_model: the controller's model of the arms (default: built from the model set).
        actuation_port: where the torques go (default: the plant's actuation input).
        fast: None (default: the fast path when sampled and numba is available), True (the
            compiled system, sampled or continuous), False (the composable systems).
        effort_limits: saturate the torques at the arm model's effort limits (the default
            model's are the robot's; False: the default model without limits).
        safety: a :class:`~drake_coop.systems.tick_safety.TickSafety` the compiled tick runs
            itself (the runner's fused safety layer): the tick then reads the plant's state
            output and takes ``grasp_forces_port`` as the true sensor's output. Needs the
            fast path (else :class:`~drake_coop.systems.tick_safety.NotFused`).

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
                tick = ObjectImpedanceTick(law, model, period, safety=safety)
            except UnsupportedFastPath:
                fast = False  # e.g. numeric annihilator with pinv_damping: the composable systems
    elif fast and period == 0.0:
        if safety is not None:
            raise ConfigError("safety: the tick runs the safety layer of a sampled controller")
        from drake_coop.systems.object_impedance_continuous import ObjectImpedanceContinuous

        tick = builder.AddSystem(ObjectImpedanceContinuous(law, model))
        tick.set_name("object_impedance_continuous")
        connect(builder, arm_state_port, tick.get_input_port_arm_state())
        connect(builder, grasp_forces_port, tick.get_input_port_grasp_forces())
        connect(builder, tick.get_output_port_actuation(), target)
        return _one_system_controller(tick, model)
    elif fast:
        from drake_coop.math.fast.object_impedance import UnsupportedFastPath
        from drake_coop.systems.object_impedance_tick import ObjectImpedanceTick

        try:
            tick = ObjectImpedanceTick(law, model, period, safety=safety)
        except UnsupportedFastPath as err:
            raise ConfigError(
                f"fast: the compiled tick does not cover this configuration ({err})"
            ) from None
    if safety is not None and not fast:
        from drake_coop.systems.tick_safety import NotFused

        raise NotFused(
            "safety: the tick runs the safety layer only as the compiled tick (fast path), "
            f"got fast={fast!r} for this configuration"
        )
    if fast:
        tick = builder.AddSystem(tick)
        tick.set_name("object_impedance_tick")
        if safety is None:
            connect(builder, arm_state_port, tick.get_input_port_arm_state())
        else:
            connect(builder, world.plant.get_state_output_port(), tick.get_input_port_plant_state())
        connect(builder, grasp_forces_port, tick.get_input_port_grasp_forces())
        connect(builder, tick.get_output_port_actuation(), target)
        return _one_system_controller(tick, model)
    kin = builder.AddSystem(ArmKinematics(model))
    kin.set_name("arm_kinematics")
    est = builder.AddSystem(_ObjectStateEstimator(law))
    est.set_name("object_state_estimator")
    pi = builder.AddSystem(_InternalForcePI(law, period))
    pi.set_name("internal_force_pi")
    ji = builder.AddSystem(_JointImpedance(law))
    ji.set_name("joint_impedance")
    idc = builder.AddSystem(_ObjectImpedanceInverseDynamics(law, model.effort_limits))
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


def _one_system_controller(system, model):
    """The handles of a one-system controller (the compiled tick or continuous system)."""
    return ObjectImpedanceController(
        None,
        None,
        None,
        None,
        None,
        None,
        system.get_input_port_desired_object_pose(),
        system.get_input_port_desired_wrench(),
        system.get_input_port_joint_reference(),
        system.get_input_port_desired_interaction_forces(),
        system.get_output_port_actuation(),
        system,
        model,
        system.get_output_port_torque_saturated(),
    )


#: The systems this module held before the split and the modules that hold them now.
_MOVED = {
    "POSE_SIZE": "drake_coop.systems.object_pose_vector",
    "pose_to_vector": "drake_coop.systems.object_pose_vector",
    "vector_to_pose": "drake_coop.systems.object_pose_vector",
    "ObjectEstimate": "drake_coop.systems.object_state_estimator",
    "ObjectStateEstimator": "drake_coop.systems.object_state_estimator",
    "ObjectStateEstimator_": "drake_coop.systems.object_state_estimator",
    "InternalForcePI": "drake_coop.systems.internal_force_pi",
    "InternalForcePI_": "drake_coop.systems.internal_force_pi",
    "JointImpedance": "drake_coop.systems.joint_impedance",
    "JointImpedance_": "drake_coop.systems.joint_impedance",
    "ObjectImpedanceInverseDynamics": "drake_coop.systems.object_impedance_inverse_dynamics",
    "ObjectImpedanceInverseDynamics_": "drake_coop.systems.object_impedance_inverse_dynamics",
}


__getattr__ = moved_names(__name__, _MOVED)
