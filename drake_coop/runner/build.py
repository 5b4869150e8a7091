"""Builds a scenario's diagram: world, grasp force sensor, the safety layer (fault injection,
sensor validation, consistency monitor, run guard, brake), controller (through its spec),
disturbance, signal loggers and the optional Meshcat visualizer."""

from __future__ import annotations

import dataclasses as dc
import math
from typing import Any

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_coop import viz
from drake_coop.controllers.spec import AddRequest, ControllerSetup
from drake_coop.errors import ConfigError, ScenarioError
from drake_coop.plant import WorldHandles, add_arm_state_selector
from drake_coop.plant.shorthands import add_world
from drake_coop.scenario import Scenario
from drake_coop.systems._ports import connect
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.tick_safety import NotFused

__all__ = [
    "Built",
    "add_brake",
    "add_controller",
    "add_consistency_monitor",
    "add_disturbance",
    "add_guard",
    "add_validator",
    "build",
    "preflight",
    "run_loggers",
]


@dc.dataclass
class Safety:
    """The safety layer's systems of a built scenario (None where not present)."""

    guard: Any = None
    validator: Any = None
    monitor: Any = None
    injector: Any = None
    brake: Any = None
    #: How often :func:`~drake_coop.runner.simulate.safety_status` runs the run guard and the
    #: consistency monitor [s]: a sampled controller's period (at each tick time, on the state
    #: that tick reads), or 0 for after every simulator step (a continuous controller, or
    #: ``safety.check_every_step``).
    check_period_s: float = 0.0
    #: The system that runs the validator, the guard and the monitor as one compiled call per
    #: tick (``safety.in_tick``: the object-impedance tick, or a CheckedGraspForces; its
    #: ``finish_safety`` checks a run's end), or None: the separate systems, checked by
    #: :func:`~drake_coop.runner.simulate.safety_status`.
    tick: Any = None
    _checked: float = dc.field(default=-math.inf, repr=False)
    _last_t: float = dc.field(default=-math.inf, repr=False)

    def due(self, t: float) -> bool:
        """True when the checks run at simulated time ``t`` [s] (see :attr:`check_period_s`):
        once at each tick time t = k·period > 0 (the state that tick reads), or after every
        step for period 0; time going back (a new run or a live session's reset) starts
        over."""
        p = self.check_period_s
        if t < self._last_t:
            self._checked = -math.inf
        self._last_t = t
        if p <= 0.0:
            return True
        k = t / p
        if t <= 0.0 or abs(k - round(k)) > 1e-6 or t <= self._checked:
            return False
        self._checked = t
        return True

    def stop(self):
        """The first recorded stop (SafetyStop / SensorFault) or None."""
        for s in (self.guard, self.validator, self.monitor):
            if s is None:
                continue
            err = getattr(s, "violation", None) or getattr(s, "stop", None)
            if err is not None:
                return err
        return None

    def faults_detected(self) -> list:
        out = []
        for s in (self.validator, self.monitor):
            if s is not None:
                out.extend(s.faults)
        return sorted(out, key=lambda f: f["time_s"])


@dc.dataclass
class Built:
    """A scenario's diagram and the handles a run needs."""

    scenario: Scenario
    diagram: Any
    handles: WorldHandles
    sensor: Any
    setup: ControllerSetup
    loggers: dict
    meshcat: Any = None
    safety: Safety = dc.field(default_factory=Safety)
    effort_limits: Any = None
    live: Any = None


def build(scenario: Scenario, *, meshcat=None, loggers: bool = True, live=None) -> Built:
    """Builds the scenario's diagram (world, force sensor, safety layer, controller, loggers,
    optional Meshcat).

    ``loggers=False`` leaves out the signal loggers, the safety layer and the measurement-only
    systems, and the actuator effort limits (linear analysis: every system must convert to
    AutoDiffXd, and a saturated loop has no local linearization).

    ``live`` (a :class:`~drake_coop.runner.live_inputs.LiveInputs`, for ``drake-coop live``)
    makes the controller's references live sources, adds a live push on the object in place of
    the scenario's step disturbance and a live bias on the grasp-force sensor; the run guard
    then compares the object with the live target.
    """
    in_tick = loggers and live is None and _may_run_in_tick(scenario)
    try:
        return _build(scenario, meshcat, loggers, live, in_tick)
    except NotFused:
        # the controller is not its compiled tick for this configuration
        return _build(scenario, meshcat, loggers, live, False)


def _build(scenario, meshcat, loggers, live, in_tick) -> Built:
    builder = DiagramBuilder()
    ctrl = scenario.controller
    handles = _checked_world(builder, scenario, effort_limits=loggers)
    if handles.frictional_contacts:
        from drake_coop.systems.contact_sensor import add_finger_contact_sensor

        sensor = add_finger_contact_sensor(builder, handles)
    else:
        sensor = add_grasp_force_sensor(builder, handles)
    selector = add_arm_state_selector(builder, handles)
    safety = Safety()
    if ctrl.is_sampled and not scenario.safety.check_every_step:
        safety.check_period_s = float(ctrl.control_period)
    limits = _arm_effort_limits(handles)
    grasp_port, actuation_port = None, None
    tick_safety = checked = None
    if in_tick and getattr(sensor, "forces_from_state", None) is not None:
        tick_safety = _tick_safety(scenario, handles, sensor)
        safety.validator = tick_safety.validator
        if not ctrl.spec.runs_tick_safety:
            # the checks in one system in front of the controller
            checked = _add_checked_forces(builder, handles, sensor, tick_safety)
            grasp_port = checked.get_output_port_validated()
    elif loggers:
        grasp_port, actuation_port = _add_sensor_safety(
            builder, scenario, handles, sensor, selector, safety, limits, live
        )
    setup = add_controller(
        builder,
        scenario,
        handles,
        sensor,
        selector,
        grasp_port,
        actuation_port,
        effort_limits=loggers,
        references=live,
        tick_safety=tick_safety if checked is None else None,
        float_run=loggers,
    )
    push_force = live.add_push(builder, handles) if live is not None else None
    if tick_safety is not None:
        safety.tick = tick_safety.owner
        if safety.tick is None:
            raise AssertionError(f"controller.{ctrl.type}: its add() ignored the tick safety")
        _add_tick_monitors(builder, scenario, handles, setup, safety, tick_safety)
    elif loggers:
        _add_monitors(builder, scenario, handles, sensor, selector, setup, safety, live, push_force)
    if live is None:
        add_disturbance(builder, scenario, handles)
    period = scenario.simulation.log_period
    logs: dict[str, Any] = {}
    if loggers:
        logs.update(run_loggers(builder, handles, sensor, period))
        if handles.frictional_contacts:
            # per finger: f_n, |f_t|, slip speed, in contact, normal (FingerContactSensor)
            logs["contact_state"] = LogVectorOutput(
                sensor.get_output_port_contact_state(), builder, period
            )
            # where the contacts are (they roll), world [m]
            logs["sensed_contact_points"] = LogVectorOutput(
                sensor.get_output_port_contact_points(), builder, period
            )
        # per-joint saturation flags, one sample per controller tick
        tick = ctrl.control_period if ctrl.is_sampled else period
        logs["saturation"] = [LogVectorOutput(p, builder, tick) for p in setup.saturation]
    if loggers and handles.wall_instance is not None and scenario.task.kind == "contact":
        from drake_coop.systems.disturbance import ContactForceReader

        reader = builder.AddSystem(ContactForceReader(handles.plant, handles.object_body))
        reader.set_name("wall_force_reader")
        connect(
            builder,
            handles.plant.get_contact_results_output_port(),
            reader.get_input_port_contact_results(),
        )
        logs["wall_force"] = LogVectorOutput(
            reader.get_output_port_contact_force(), builder, period
        )
    if meshcat is not None:
        viz.set_scene(meshcat, handles)
        viz.add_visualizer(builder, handles.scene_graph, meshcat, scenario.visualization.frame_rate)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "scenario")
    return Built(scenario, diagram, handles, sensor, setup, logs, meshcat, safety, limits, live)


def add_controller(
    builder,
    scenario,
    handles,
    sensor,
    selector,
    grasp_port,
    actuation_port,
    *,
    effort_limits=True,
    references=None,
    driven_arms=None,
    tick_safety=None,
    float_run=False,
):
    """Adds the scenario's controller through its spec (:class:`AddRequest`) and returns its
    ControllerSetup (``driven_arms``: one arm's process of a distributed controller;
    ``tick_safety``: the safety layer its tick runs, ``float_run``: a float simulation, see
    :class:`AddRequest`)."""
    ctrl = scenario.controller
    return ctrl.spec.add(
        AddRequest(
            builder=builder,
            world=handles,
            sensor=sensor,
            arm_state_port=selector.get_output_port(),
            config=ctrl.config,
            scenario=scenario,
            grasp_forces_port=grasp_port,
            actuation_port=actuation_port,
            effort_limits=effort_limits,
            references=references,
            driven_arms=driven_arms,
            tick_safety=tick_safety,
            float_run=float_run,
        )
    )


def add_disturbance(builder, scenario, handles):
    """The scenario's step wrench on the object (when enabled), into the plant's applied
    spatial force input; returns the system or None."""
    if not scenario.disturbance.enabled:
        return None
    from drake_coop.systems.disturbance import ObjectWrenchDisturbance

    d = scenario.disturbance
    dist = builder.AddSystem(ObjectWrenchDisturbance(handles.object_body, d.wrench, d.start_time))
    dist.set_name("object_disturbance")
    connect(
        builder,
        dist.get_output_port_applied_spatial_force(),
        handles.plant.get_applied_spatial_force_input_port(),
    )
    return dist


class _ValuesLog:
    """A VectorLog's reading API (``sample_times()``, ``data()``) over computed samples."""

    def __init__(self, times, data):
        self._t, self._data = times, data

    def sample_times(self):
        return self._t

    def data(self):
        return self._data


class StateFunctionLog:
    """The log of a sensor whose output is a function of the plant state alone (the bushing
    :class:`~drake_coop.systems.grasp_sensor.GraspForceSensor`), computed after the run from
    the state log instead of logged during it: the sensor's own output calculation on each
    logged state (its input port fixed to that state), so the same numbers bit for bit as a
    ``VectorLogSink`` on its output at the same times, without a Python call per log sample
    in the run. ``FindLog(root_context)`` reads like a VectorLogSink's; a non-finite state
    gives a row of NaN (a diverged run: :func:`~drake_coop.runner.simulate.signals` keeps the
    samples before it)."""

    def __init__(self, sensor, state_logger):
        self._sensor, self._state = sensor, state_logger
        self._context = sensor.CreateDefaultContext()

    def FindLog(self, root_context) -> _ValuesLog:
        state = self._state.FindLog(root_context)
        t, x = state.sample_times(), state.data()
        sensor, context = self._sensor, self._context
        state_in, out = sensor.get_input_port_plant_state(), sensor.get_output_port_grasp_forces()
        data = np.full((out.size(), x.shape[1]), np.nan)
        for k in range(x.shape[1]):
            xk = x[:, k]
            if not np.all(np.isfinite(xk)):
                break
            state_in.FixValue(context, xk)
            data[:, k] = out.Eval(context)
        return _ValuesLog(t, data)


def _state_function_sensor(sensor) -> bool:
    """True when ``sensor``'s output is a function of its ``plant_state`` input alone (its
    only input port, wired to the plant's state output by
    :func:`~drake_coop.systems.grasp_sensor.add_grasp_force_sensor`)."""
    from drake_coop.systems.grasp_sensor import GraspForceSensor

    return isinstance(sensor, GraspForceSensor) and sensor.num_input_ports() == 1


def run_loggers(builder, handles, sensor, period) -> dict:
    """The loggers every run has (what :func:`~drake_coop.runner.simulate.signals` reads):
    the plant state, the true grasp forces and the torques the plant applies (after its effort
    limits, actuator order), at ``period`` [s]. The bushing sensor's forces are computed from
    the state log after the run (:class:`StateFunctionLog`, the same numbers); the other
    sensors' are logged."""
    state = LogVectorOutput(handles.plant.get_state_output_port(), builder, period)
    if _state_function_sensor(sensor):
        forces = StateFunctionLog(sensor, state)
    else:
        forces = LogVectorOutput(sensor.get_output_port_grasp_forces(), builder, period)
    return {
        "state": state,
        "grasp_forces": forces,
        "actuation": LogVectorOutput(
            handles.plant.get_net_actuation_output_port(), builder, period
        ),
    }


def add_validator(builder, scenario, port):
    """The grasp-force SensorValidator of the scenario's safety settings on ``port`` (ticking
    with a sampled controller, every step with a continuous one)."""
    val = builder.AddSystem(_validator(scenario, port.size()))
    connect(builder, port, val.get_input_port_raw())
    return val


def _validator(scenario, size):
    from drake_coop.systems.sensor_validator import SensorValidator

    cfg, ctrl = scenario.safety, scenario.controller
    val = SensorValidator(
        size,
        ctrl.control_period if ctrl.is_sampled else 0.0,  # continuous: every step
        signal="grasp_forces",
        policy=cfg.on_sensor_fault,
        hold_ticks=cfg.hold_ticks,
        stale_ticks=cfg.stale_ticks,
    )
    val.set_name("grasp_force_validator")
    return val


def add_brake(builder, scenario, handles, limits, arm_state_port, name="safe_brake"):
    """A SafeBrake of the scenario's brake settings reading ``arm_state_port``; the caller
    connects its actuation, mode and held forces."""
    from drake_coop.systems.safe_brake import SafeBrake

    cfg = scenario.safety
    brake = builder.AddSystem(
        SafeBrake(
            handles, limits, bandwidth=cfg.brake_bandwidth, damping_ratio=cfg.brake_damping_ratio
        )
    )
    brake.set_name(name)
    connect(builder, arm_state_port, brake.get_input_port_arm_state())
    return brake


def add_consistency_monitor(
    builder, scenario, handles, grasp_port, arm_state_port, setup, external
):
    """The ForceConsistencyMonitor of the scenario's settings on the validated ``grasp_port``
    and ``arm_state_port``, with the known ``external`` force port (or None); sampled by the
    caller (``check``)."""
    mon = builder.AddSystem(_consistency_monitor(scenario, handles, setup))
    connect(builder, grasp_port, mon.get_input_port_grasp_forces())
    connect(builder, arm_state_port, mon.get_input_port_arm_state())
    external = _known_external_force(builder, scenario, external)
    if external is not None:
        connect(builder, external, mon.get_input_port_external_force())
    return mon


def _consistency_monitor(scenario, handles, setup):
    from drake_coop.systems.consistency_monitor import ForceConsistencyMonitor

    cfg = scenario.safety
    mon = ForceConsistencyMonitor(
        handles,
        period=cfg.consistency_period_s,
        window_s=cfg.consistency_window_s,
        threshold_N=cfg.consistency_threshold_N,
        planar=handles.planar,
        policy="stop" if cfg.on_sensor_fault == "stop" else "report",
        start_s=cfg.consistency_start_s,
        unknown_directions=setup.unknown_force_directions,
        periodic_event=False,  # sampled by simulate()'s monitor or the controller's tick
    )
    mon.set_name("force_consistency_monitor")
    return mon


def _known_external_force(builder, scenario, external):
    """The known external force port on the object (the controller's, else the scenario's
    step push as a C++ source), or None."""
    if external is None and scenario.disturbance.enabled:
        # the scenario's step push on the object is known to the simulation
        external = _step_force_source(builder, scenario)
    return external


def add_guard(builder, scenario, handles, sensor, setup, contact_state_size=None):
    """The RunGuard of the scenario's limits on the true plant state and grasp forces, with the
    controller's references (``setup``); checked by the caller (``simulate()``'s monitor, at
    the check times of :attr:`Safety.check_period_s`)."""
    guard = builder.AddSystem(_guard(scenario, handles, setup, contact_state_size))
    connect(builder, handles.plant.get_state_output_port(), guard.get_input_port_plant_state())
    connect(builder, sensor.get_output_port_grasp_forces(), guard.get_input_port_grasp_forces())
    return guard


def _guard(scenario, handles, setup, contact_state_size=None):
    from drake_coop.systems.run_guard import RunGuard

    guard = RunGuard(
        handles.plant,
        handles.contacts,
        handles.object_joint,
        scenario.safety.limits(),
        internal_force_scale=setup.internal_force_scale,
        internal_force_reference=setup.internal_force_reference,
        desired_object_position=setup.desired_object_position,
        per_step_event=False,  # run by simulate()'s monitor (Safety.check_period_s)
        contact_state_size=contact_state_size,
    )
    guard.set_name("run_guard")
    return guard


def _may_run_in_tick(scenario) -> bool:
    """Whether the scenario's safety layer may run as one compiled call per tick
    (``safety.in_tick``; inside the controller's tick when its spec supports it, else in a
    :class:`~drake_coop.systems.checked_grasp_forces.CheckedGraspForces` in front of it): a
    sampled controller, checked at ticks, no injected faults (their systems sit between the
    sensor and the validator) and the "stop" policy (the brake of "hold" reads the validator's
    mode port). The sensor must also have a compiled model (bushing grasps)."""
    cfg, ctrl = scenario.safety, scenario.controller
    return (
        cfg.in_tick
        and ctrl.is_sampled
        and not cfg.check_every_step
        and not scenario.faults
        and cfg.on_sensor_fault == "stop"
    )


def _tick_safety(scenario, handles, sensor):
    """The TickSafety (with its validator) of the scenario on the sensor's compiled model."""
    from drake_coop.systems.tick_safety import TickSafety

    plant = handles.plant
    size = sensor.get_output_port_grasp_forces().size()
    return TickSafety(
        sensor.forces_from_state,
        handles.arm_state_indices,
        plant.GetPositionsAndVelocities(plant.CreateDefaultContext()),
        _validator(scenario, size),
        float(scenario.controller.control_period),
    )


def _add_checked_forces(builder, handles, sensor, tick_safety):
    """A CheckedGraspForces on the plant state and the sensor, running ``tick_safety``."""
    from drake_coop.systems.checked_grasp_forces import CheckedGraspForces

    port = sensor.get_output_port_grasp_forces()
    checked = builder.AddSystem(CheckedGraspForces(tick_safety, port.size()))
    checked.set_name("checked_grasp_forces")
    plant = handles.plant
    connect(builder, plant.get_state_output_port(), checked.get_input_port_plant_state())
    connect(builder, port, checked.get_input_port_grasp_forces())
    return checked


def _add_tick_monitors(builder, scenario, handles, setup, safety, tick_safety):
    """The run guard and the consistency monitor of the scenario, run by the controller's tick
    (instances outside the diagram), and the known external force into the tick."""
    cfg = scenario.safety
    if cfg.guard:
        safety.guard = tick_safety.guard = _guard(scenario, handles, setup)
    if cfg.consistency_monitor:
        safety.monitor = tick_safety.monitor = _consistency_monitor(scenario, handles, setup)
        external = _known_external_force(builder, scenario, setup.external_force)
        if external is not None:
            connect(builder, external, safety.tick.get_input_port_external_force())
    tick_safety.prepare()


def _checked_world(builder, scenario, *, effort_limits: bool) -> WorldHandles:
    """The scenario's world, with what only the built world can tell checked: the faults'
    indices (the grasp forces' size) and what the controller needs of the world."""
    ctrl = scenario.controller
    try:
        handles = add_world(builder, scenario, effort_limits=effort_limits)
        for i, fault in enumerate(scenario.faults):
            fault.validate(f"faults[{i}]", handles.force_dim)
        ctrl.spec.check_world(ctrl.config, handles, f"controller.{ctrl.type}")
    except ConfigError as err:
        # named with the scenario file, like a load error
        source = getattr(scenario, "source", "<scenario>")
        raise ScenarioError(f"{source}: {err}") from None
    return handles


def preflight(scenario) -> WorldHandles:
    """Builds the scenario's world alone and runs the checks :func:`build` runs on it (bad worlds,
    fault indices, the controller's needs), so that a command refuses a bad scenario before it
    starts; returns the world's handles (``drake-coop show`` prints them)."""
    return _checked_world(DiagramBuilder(), scenario, effort_limits=True)


def _arm_effort_limits(handles) -> np.ndarray:
    """The plant's actuator effort limits in the arm joints' order [N·m]; checks that the
    actuation input takes the arm joints in that order (what controllers and the brake write)."""
    plant = handles.plant
    by_joint = {}
    for i in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(i)
        by_joint[act.joint().index()] = act
    out = []
    for k, j in enumerate(handles.arm_joints):
        act = by_joint.get(j.index())
        if act is None or act.input_start() != k:
            raise AssertionError(
                f"plant: arm joint {j.name()} must be actuated at actuation input entry {k}"
            )
        out.append(act.effort_limit())
    return np.array(out)


def _add_sensor_safety(builder, scenario, handles, sensor, selector, safety, limits, live):
    """Fault injection (and a live session's sensor bias) and validation of the grasp forces,
    and the brake; returns the grasp force port and the actuation port the controller connects
    to."""
    from drake_coop.systems.fault_injector import FaultInjector

    cfg = scenario.safety
    port = sensor.get_output_port_grasp_forces()
    size = port.size()
    if scenario.faults:
        inj = builder.AddSystem(
            FaultInjector(size, scenario.faults, horizon_s=scenario.simulation.duration + 1.0)
        )
        inj.set_name("fault_injector")
        connect(builder, port, inj.get_input_port_clean())
        port = inj.get_output_port_faulty()
        safety.injector = inj
    if live is not None:
        port = live.add_sensor_bias(builder, port)
    val = add_validator(builder, scenario, port)
    safety.validator = val
    actuation = None
    if cfg.on_sensor_fault == "hold":
        brake = add_brake(builder, scenario, handles, limits, selector.get_output_port())
        connect(
            builder, brake.get_output_port_actuation(), handles.plant.get_actuation_input_port()
        )
        connect(builder, val.get_output_port_mode(), brake.get_input_port_mode())
        connect(builder, val.get_output_port_validated(), brake.get_input_port_held_grasp_forces())
        actuation = brake.get_input_port_commanded()
        safety.brake = brake
    return val.get_output_port_validated(), actuation


def _add_monitors(builder, scenario, handles, sensor, selector, setup, safety, live, push_force):
    """The run guard (true state and forces) and the force consistency monitor; a live
    session's guard compares with the live target and its monitor knows the live push."""
    cfg = scenario.safety
    fingers = handles.frictional_contacts
    if cfg.guard:
        references = setup
        if live is not None:
            desired = live.desired_object_position(setup.desired_object_position)
            references = dc.replace(setup, desired_object_position=desired)
        guard = add_guard(
            builder,
            scenario,
            handles,
            sensor,
            references,
            contact_state_size=(sensor.get_output_port_contact_state().size() if fingers else None),
        )
        if fingers:
            connect(
                builder,
                sensor.get_output_port_contact_state(),
                guard.get_input_port_contact_state(),
            )
        safety.guard = guard
    if cfg.consistency_monitor:
        external = setup.external_force
        if push_force is not None:
            # a live session's push is known to the simulation
            if external is None:
                external = push_force
            else:
                from pydrake.systems.primitives import Adder

                add = builder.AddSystem(Adder(2, 3))
                add.set_name("known_external_force")
                builder.Connect(external, add.get_input_port(0))
                builder.Connect(push_force, add.get_input_port(1))
                external = add.get_output_port()
        safety.monitor = add_consistency_monitor(
            builder,
            scenario,
            handles,
            safety.validator.get_output_port_validated(),
            selector.get_output_port(),
            setup,
            external,
        )


def _step_force_source(builder, scenario):
    """The disturbance's force in the world [N] as a C++ source (zero before its start)."""
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    d = scenario.disturbance
    f = np.asarray(d.wrench[:3], float).reshape(3, 1)
    t0 = max(d.start_time, 1e-9)
    end = max(scenario.simulation.duration, t0) + 1.0
    traj = PiecewisePolynomial.ZeroOrderHold([0.0, t0, end], np.hstack([np.zeros((3, 1)), f, f]))
    src = builder.AddSystem(TrajectorySource(traj))
    src.set_name("known_disturbance_force")
    return src.get_output_port()
