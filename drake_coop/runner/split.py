"""A scenario's diagram split at the robot's driver interface, for ``drake-coop robot`` and
``drake-coop control`` over LCM (:mod:`drake_coop.runner.lcm_session`).

* The **robot side** (:func:`build_robot_side`) is the hardware: the plant, the object and its
  grasps, the grasp-force sensor with the scenario's ``faults:`` injected into what it reports,
  the scenario's disturbance and the run guard on the true state; its actuation comes from
  the ``command`` input through a :class:`~drake_coop.systems.safe_brake.SafeBrake` the driver
  latches when commands expire. It logs what a run logs, so its metrics are a run's.
* The **controller side** (:func:`build_controller_side`) is the scenario's controller, built
  by its spec as in a run, with the safety layer that reads measurements: the sensor validator
  on the ``grasp_forces`` input, the brake of ``on_sensor_fault: hold`` and the consistency
  monitor. Its world's plant is not simulated: it holds the measured arm state (set from the
  status messages before each tick), so what a controller reads of the world's structure and
  state is there. The torques leave by the ``actuation`` output.

:class:`ControllerTick` advances the controller side one tick from a measurement (arm q, q̇,
grasp forces) through Drake's public ``EvalUniquePeriodicDiscreteUpdate``, exactly as the
periodic event of an in-process run does, so a lockstep session reproduces the in-process run.
Only sampled controllers on continuous plants are supported (the plant of a discrete world
would take part in the controller side's periodic update).
"""

from __future__ import annotations

import dataclasses as dc
from typing import Any

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain, PassThrough

from drake_coop.errors import ScenarioError
from drake_coop.plant import add_arm_state_selector
from drake_coop.runner.build import (
    Built,
    Safety,
    _arm_effort_limits,
    _checked_world,
    add_brake,
    add_consistency_monitor,
    add_controller,
    add_disturbance,
    add_guard,
    add_validator,
    run_loggers,
)
from drake_coop.systems._ports import connect
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor

__all__ = [
    "ControllerSide",
    "ControllerTick",
    "RobotSide",
    "build_controller_side",
    "build_robot_side",
]

#: SafeBrake's mode input: 0 passes the command through, 2 holds the latched brake.
MODE_RUN, MODE_BRAKE = 0.0, 2.0


def check_splittable(scenario, handles=None) -> None:
    """Refuses (ScenarioError, one line) what the split does not support: a continuous
    controller; with the built world's ``handles``, a discrete plant or frictional contacts
    (read from the world's structure)."""
    ctrl = scenario.controller
    source = getattr(scenario, "source", "<scenario>")
    if not ctrl.is_sampled:
        raise ScenarioError(
            f"{source}: controller.{ctrl.type}.control_period: over LCM the controller ticks once "
            "per status message; expected a sampled controller (control_period > 0), got 0"
        )
    if handles is not None and (handles.plant.time_step() > 0.0 or handles.frictional_contacts):
        raise ScenarioError(
            f"{source}: world: over LCM this version supports hand grasps on a continuous plant "
            "(grasp.model: bushing); this world's plant is discrete or its contacts frictional"
        )


@dc.dataclass
class RobotSide(Built):
    """The robot side's :class:`~drake_coop.runner.build.Built` (its setup is the controller's,
    for the run guard's references and the run's metrics) and the driver's handles.

    Attributes:
        brake: the SafeBrake between the ``command`` input and the plant.
        brake_mode: the ConstantVectorSource of its mode (:data:`MODE_RUN`,
            :data:`MODE_BRAKE`).
        measured_forces: the output port of the grasp forces the robot reports (with faults).
    """

    brake: Any = None
    brake_mode: Any = None
    measured_forces: Any = None


@dc.dataclass
class ControllerSide:
    """The controller side's diagram and handles.

    Attributes:
        scenario, diagram, handles, setup: as :class:`~drake_coop.runner.build.Built`'s.
        safety: its validator, monitor and brake (no guard: that is the robot's).
        arms: the arms it drives (every arm, or the one of ``--arm``).
        tick: the :class:`ControllerTick` that advances it.
    """

    scenario: Any
    diagram: Any
    handles: Any
    setup: Any
    safety: Safety
    arms: tuple = ()
    tick: Any = None


def build_controller_side(scenario, arm: str | None = None) -> ControllerSide:
    """The controller side (module docstring). ``arm``: one arm's process of a distributed
    controller (its spec's ``per_arm``): only that arm's controller, the whole reference
    planner (its inputs are references, not measurements), the validator and brake on that
    arm's contact; its ``grasp_forces`` input is that arm's contact rows and its ``actuation``
    still the size of every arm (zero for the others). The consistency monitor needs every
    contact's force and is not run there (the robot side's guard still is)."""
    cfg = scenario.safety
    builder = DiagramBuilder()
    handles = _checked_world(builder, scenario, effort_limits=True)
    check_splittable(scenario, handles)
    driven = _driven_arms(scenario, handles, arm)
    sensor = add_grasp_force_sensor(builder, handles)
    selector = add_arm_state_selector(builder, handles)
    limits = _arm_effort_limits(handles)
    full = sensor.get_output_port_grasp_forces().size()
    rows = contact_rows(handles, driven)
    forces = builder.AddSystem(PassThrough(len(rows)))
    forces.set_name("measured_grasp_forces")
    builder.ExportInput(forces.get_input_port(), "grasp_forces")
    safety = Safety()
    val = add_validator(builder, scenario, forces.get_output_port())
    safety.validator = val
    validated = val.get_output_port_validated()
    if len(rows) < full:  # the other arms' rows are zero (their controllers are elsewhere)
        embed = np.zeros((full, len(rows)))
        embed[rows, np.arange(len(rows))] = 1.0
        gain = builder.AddSystem(MatrixGain(embed))
        gain.set_name("driven_contact_forces")
        connect(builder, validated, gain.get_input_port())
        validated = gain.get_output_port()
    out = builder.AddSystem(PassThrough(handles.num_arm_dofs))
    out.set_name("commanded_torques")
    actuation = out.get_input_port()
    if cfg.on_sensor_fault == "hold":
        brake = add_brake(builder, scenario, handles, limits, selector.get_output_port())
        connect(builder, brake.get_output_port_actuation(), out.get_input_port())
        connect(builder, val.get_output_port_mode(), brake.get_input_port_mode())
        connect(builder, validated, brake.get_input_port_held_grasp_forces())
        actuation = brake.get_input_port_commanded()
        safety.brake = brake
    builder.ExportOutput(out.get_output_port(), "actuation")
    setup = add_controller(
        builder,
        scenario,
        handles,
        sensor,
        selector,
        validated,
        actuation,
        driven_arms=None if arm is None else driven,
    )
    if cfg.consistency_monitor and arm is None:
        safety.monitor = add_consistency_monitor(
            builder,
            scenario,
            handles,
            validated,
            selector.get_output_port(),
            setup,
            setup.external_force,
        )
    diagram = builder.Build()
    suffix = "controller" if arm is None else f"{arm}_controller"
    diagram.set_name(f"{scenario.name or 'scenario'}_{suffix}")
    side = ControllerSide(scenario, diagram, handles, setup, safety, arms=driven)
    side.tick = ControllerTick(side)
    return side


def _driven_arms(scenario, handles, arm) -> tuple:
    """Every arm, or ``(arm,)`` after checking that it is one of the world's and that the
    controller runs per arm (ScenarioError, one line)."""
    arms = tuple(handles.arms)
    if arm is None:
        return arms
    source = getattr(scenario, "source", "<scenario>")
    ctrl = scenario.controller
    if not ctrl.spec.per_arm:
        raise ScenarioError(
            f"{source}: --arm {arm}: controller '{ctrl.type}' is centralized (it reads every "
            "arm); --arm runs one arm's controller of a distributed one"
        )
    if arm not in arms:
        raise ScenarioError(
            f"{source}: --arm: expected one of the world's arms {list(arms)}, got {arm!r}"
        )
    return (arm,)


def contact_rows(handles, arms) -> np.ndarray:
    """The rows of the stacked grasp forces that are the contacts of ``arms`` (a contact is
    named after its arm), in contact order."""
    rows: list[int] = []
    start = 0
    for c in handles.contacts:
        if c.name in arms:
            rows.extend(range(start, start + c.dim))
        start += c.dim
    return np.array(rows, dtype=int)


def joint_rows(handles, arms) -> np.ndarray:
    """The rows of the arm joints (papers' order) that are the joints of ``arms``."""
    return np.concatenate(
        [np.arange(handles.num_arm_dofs)[sl] for a, sl in handles.arms.items() if a in arms]
    ).astype(int)


def build_robot_side(scenario, setup=None) -> RobotSide:
    """The robot side (module docstring); ``setup`` is the controller's
    :class:`~drake_coop.controllers.spec.ControllerSetup` (default: from a controller side
    built here), for the guard's references and the metrics."""
    from drake_coop.systems.fault_injector import FaultInjector

    check_splittable(scenario)
    if setup is None:
        setup = build_controller_side(scenario).setup
    builder = DiagramBuilder()
    handles = _checked_world(builder, scenario, effort_limits=True)
    check_splittable(scenario, handles)
    sensor = add_grasp_force_sensor(builder, handles)
    selector = add_arm_state_selector(builder, handles)
    limits = _arm_effort_limits(handles)
    safety = Safety()
    port = sensor.get_output_port_grasp_forces()
    if scenario.faults:
        inj = builder.AddSystem(
            FaultInjector(
                port.size(), scenario.faults, horizon_s=scenario.simulation.duration + 1.0
            )
        )
        inj.set_name("fault_injector")
        connect(builder, port, inj.get_input_port_clean())
        port = inj.get_output_port_faulty()
        safety.injector = inj
    brake = add_brake(
        builder, scenario, handles, limits, selector.get_output_port(), name="driver_brake"
    )
    mode = builder.AddSystem(ConstantVectorSource([MODE_RUN]))
    mode.set_name("driver_brake_mode")
    connect(builder, brake.get_output_port_actuation(), handles.plant.get_actuation_input_port())
    connect(builder, mode.get_output_port(), brake.get_input_port_mode())
    connect(
        builder, sensor.get_output_port_grasp_forces(), brake.get_input_port_held_grasp_forces()
    )
    builder.ExportInput(brake.get_input_port_commanded(), "command")
    if scenario.safety.guard:
        safety.guard = add_guard(builder, scenario, handles, sensor, setup)
    add_disturbance(builder, scenario, handles)
    logs = run_loggers(builder, handles, sensor, scenario.simulation.log_period)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.name or 'scenario'}_robot")
    return RobotSide(
        scenario,
        diagram,
        handles,
        sensor,
        setup,
        logs,
        None,
        safety,
        limits,
        brake=brake,
        brake_mode=mode,
        measured_forces=port,
    )


class ControllerTick:
    """Advances a controller side by one tick from a measurement (module docstring).

    ``tick(t, q, v, f)`` sets the context's time to ``t`` [s], the world plant's joints of the
    side's arms to ``q`` [rad] and ``v`` [rad/s] (papers' order), the ``grasp_forces`` input
    to ``f`` (those arms' contacts), runs the periodic update and returns those arms' torques
    [N·m] (``actuation``), after the controller side's safety checks; :attr:`stop` is the
    first stop (SensorFault) they recorded; :attr:`rows` are those arms' joint rows (papers'
    order).
    """

    def __init__(self, side: ControllerSide):
        self.side = side
        d = side.diagram
        self.context = d.CreateDefaultContext()
        h = side.handles
        self._plant_ctx = h.plant.GetMyMutableContextFromRoot(self.context)
        self._x = h.plant.GetPositionsAndVelocities(self._plant_ctx).copy()
        self._nq = h.plant.num_positions()
        self.rows = joint_rows(h, side.arms)
        self._iq = h.arm_position_indices[self.rows]
        self._iv = self._nq + h.arm_velocity_indices[self.rows]
        self._forces = d.GetInputPort("grasp_forces")
        self._actuation = d.GetOutputPort("actuation")
        self.n = len(self.rows)
        self.force_size = self._forces.size()
        d.ExecuteInitializationEvents(self.context)
        self.stop = None

    def tick(self, t: float, q, v, f) -> np.ndarray:
        ctx = self.context
        ctx.SetTime(float(t))
        self._x[self._iq], self._x[self._iv] = q, v
        self.side.handles.plant.SetPositionsAndVelocities(self._plant_ctx, self._x)
        self._forces.FixValue(ctx, np.asarray(f, float))
        update = self.side.diagram.EvalUniquePeriodicDiscreteUpdate(ctx)
        ctx.SetDiscreteState(update)
        tau = np.array(self._actuation.Eval(ctx))[self.rows]
        safety = self.side.safety
        if safety.monitor is not None:
            safety.monitor.check(ctx)
        for s in (safety.validator, safety.monitor):
            if s is not None and s.stop is not None and self.stop is None:
                self.stop = s.stop
        if not np.all(np.isfinite(tau)):
            from drake_coop.errors import NonFiniteError

            raise NonFiniteError(f"controller: its torques at t = {t:.4f} s are not finite")
        return tau


def lockstep(scenario, duration: float | None = None):
    """Runs the two sides in lockstep in this process without a transport: per control period,
    the robot's measurement (arm q, q̇ and the reported grasp forces at t_k) goes to the
    controller's tick and its torques drive the robot until t_k+1; returns (robot side, its
    root context). What an LCM session with no delay does, and the reference it is tested
    against (the in-process run's numbers, ≤ 1e-9)."""
    from pydrake.systems.analysis import Simulator

    from drake_coop.runner.simulate import configure_integrator, safety_status

    controller = build_controller_side(scenario)
    robot = build_robot_side(scenario, controller.setup)
    sim = Simulator(robot.diagram)
    configure_integrator(sim, scenario.simulation)
    ctx = sim.get_mutable_context()
    h = robot.handles
    command = robot.diagram.GetInputPort("command")
    command.FixValue(ctx, np.zeros(h.num_arm_dofs))
    sim.set_monitor(lambda root: safety_status(robot.safety, root))
    sim.Initialize()
    plant_ctx = h.plant.GetMyContextFromRoot(ctx)
    forces = robot.measured_forces
    forces_ctx = forces.get_system().GetMyContextFromRoot(ctx)
    nq = h.plant.num_positions()
    dt = scenario.controller.control_period
    T = scenario.simulation.duration if duration is None else float(duration)
    for k in range(int(round(T / dt))):
        x = h.plant.GetPositionsAndVelocities(plant_ctx)
        tau = controller.tick.tick(
            k * dt,
            x[h.arm_position_indices],
            x[nq + h.arm_velocity_indices],
            forces.Eval(forces_ctx),
        )
        if controller.tick.stop is not None or robot.safety.stop() is not None:
            break
        command.FixValue(ctx, tau)
        sim.AdvanceTo((k + 1) * dt)
    return robot, ctx
