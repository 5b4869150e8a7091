"""The scenario's other blocks: ``initial``, ``controller``, ``simulation``, ``task``,
``disturbance``, ``visualization``, ``safety`` and one entry of ``criteria``."""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclasses'
# types.

import dataclasses as dc
import typing

from drake_coop.controllers import registry
from drake_coop.errors import ConfigError, check_finite
from drake_coop.scenario._checks import INTEGRATORS, _choice, _positive
from drake_coop.systems.run_guard import GuardLimits

__all__ = [
    "ControllerConfig",
    "CriterionConfig",
    "DisturbanceConfig",
    "InitialConfig",
    "PlanarTaskConfig",
    "SafetyConfig",
    "SimulationConfig",
    "VisualizationConfig",
]


@dc.dataclass
class InitialConfig:
    """Initial configuration.

    Attributes:
        q_deg: arm joint angles in the papers' order [deg]; empty = the model's default
            (Abdallah Sec. VII-B: q4 = q11 = 90°). Planar cell: computed from object_pose.
        object_pose: planar cell only: the object's (x [m], y [m], θ [rad]).
        contact_preload: internal force the grasp starts with [N] (0 = the fingertips just
            touch, or the humanoid's grasps start unstretched; fingers: the pairwise squeeze
            f_ij; humanoid: f12, and the grasps also start carrying the bar's weight); null (the
            default) = the controller's internal-force reference, so that a changed reference
            starts established (Abdallah's object impedance: 0, Sec. VII-B's start).
        elbows: planar cell only: elbow branch (+1 / −1) of arm1 and arm2.
    """

    q_deg: list[float] = dc.field(default_factory=list)
    object_pose: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    contact_preload: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    elbows: list[float] = dc.field(default_factory=lambda: [1.0, -1.0])

    def validate(self, where="initial"):
        if len(self.object_pose) != 3:
            raise ConfigError(
                f"{where}.object_pose: expected (x, y, theta), got {len(self.object_pose)} values"
            )
        if self.contact_preload is not None:
            _positive(where, "contact_preload", self.contact_preload, allow_zero=True)
        if len(self.elbows) != 2 or any(e not in (1.0, -1.0) for e in self.elbows):
            raise ConfigError(
                f"{where}.elbows: expected two values in {{+1, -1}}, got {self.elbows}"
            )


class ControllerConfig:
    """The scenario's controller: ``type`` and the one block named like it.

    In a scenario file::

        controller:
          type: object_impedance        # a module of drake_coop.controllers
          object_impedance: {...}       # that controller's block (its spec's config_type)

    Only the chosen controller's block may appear, and only it is validated. ``controller.<type>``
    reads the block (so dotted keys such as ``controller.object_impedance.object_damping`` work).

    Attributes:
        type: the controller type (see :func:`drake_coop.controllers.registry.available`).
        config: its configuration (an instance of ``spec.config_type``).
        spec: its :class:`~drake_coop.controllers.spec.ControllerSpec`.
    """

    def __init__(self, type: str = "joint_pd", config=None):
        spec = registry.get(type)
        self.__dict__.update(
            type=type, spec=spec, config=config if config is not None else spec.default_config()
        )

    def __getattr__(self, name):
        d = self.__dict__
        if "type" in d and name == d["type"]:
            return d["config"]
        raise AttributeError(
            f"controller: no field {name!r} (the block of this scenario's controller is "
            f"{d.get('type')!r})"
        )

    def __setattr__(self, name, value):
        if name == self.__dict__.get("type"):
            name = "config"
        if name not in ("config",):
            raise AttributeError(f"controller.{name}: read-only (choose the type when loading)")
        self.__dict__[name] = value

    def __repr__(self):
        return f"ControllerConfig(type={self.type!r}, config={self.config!r})"

    def __eq__(self, other):
        return isinstance(other, ControllerConfig) and (self.type, self.config) == (
            other.type,
            other.config,
        )

    @property
    def control_period(self) -> float:
        """The controller's sample period [s] (0: continuous)."""
        return self.spec.control_period(self.config)

    @property
    def is_sampled(self) -> bool:
        return self.control_period > 0.0

    def continuous(self) -> "ControllerConfig":
        """The continuous variant (for linear analysis)."""
        return ControllerConfig(self.type, self.spec.continuous(self.config))

    def validate(self, where="controller"):
        self.spec.validate(self.config, f"{where}.{self.type}")


@dc.dataclass
class SimulationConfig:
    """Simulation settings.

    Attributes:
        duration: simulated time [s].
        integrator: Drake integrator scheme name (see :data:`INTEGRATORS`).
        accuracy: the integrator's target accuracy (error-controlled schemes).
        max_step: the integrator's maximum step [s].
        log_period: period of the logged signals [s].
        max_wall_time_ratio, wall_time_grace_s: the run stops with status ``timed_out`` when
            its wall time exceeds ``wall_time_grace_s + max_wall_time_ratio * t`` at simulated
            time t (a crawling simulation is a result, not a hang; checked after each step,
            or every ``runner.simulate.CHUNK_S`` of simulated time in a run whose safety
            layer runs in its tick) [s/s, s].
    """

    duration: float = 2.0
    integrator: str = "radau3"
    accuracy: float = 1e-4
    max_step: float = 0.01
    log_period: float = 0.005
    max_wall_time_ratio: float = 200.0
    wall_time_grace_s: float = 120.0

    def validate(self, where="simulation"):
        _positive(where, "duration", self.duration)
        _choice(where, "integrator", self.integrator, INTEGRATORS)
        _positive(where, "accuracy", self.accuracy)
        _positive(where, "max_step", self.max_step)
        _positive(where, "log_period", self.log_period)
        _positive(where, "max_wall_time_ratio", self.max_wall_time_ratio)
        _positive(where, "wall_time_grace_s", self.wall_time_grace_s, allow_zero=True)


@dc.dataclass
class PlanarTaskConfig:
    """Szewczyk's tasks on the planar cell.

    Attributes:
        kind: "transport" (Sec. 5: square path, ±angle swings) or "contact" (Sec. 6: press the
            object against the wall with a stepped contact force).
        side, segment_duration, angle_deg, pause: the square path [m, s, deg, s].
        approach_gap: initial gap between the object and the wall [m] (contact task).
        approach_duration: time to close the gap [s].
        wall_forces: desired contact-force levels of the hold phases [N] (Sec. 6: 0.5–7.5 N).
        ramp_duration, hold_duration: per level [s].
        wall_stiffness: point-contact stiffness of the wall [N/m].
        wall_dissipation: its Hunt-Crossley dissipation [s/m].
        transient_window: time after each start/stop excluded from the "outside transients"
            metrics [s].
    """

    kind: str = "transport"
    side: float = 0.10
    segment_duration: float = 1.5
    angle_deg: float = 20.0
    pause: float = 0.5
    approach_gap: float = 0.01
    approach_duration: float = 1.0
    wall_forces: list[float] = dc.field(default_factory=lambda: [0.5, 7.5, 3.0, 7.5, 0.5])
    ramp_duration: float = 0.5
    hold_duration: float = 1.0
    wall_stiffness: float = 1.0e6
    wall_dissipation: float = 1.0
    transient_window: float = 0.3

    def validate(self, where="task"):
        _choice(where, "kind", self.kind, ("transport", "contact"))
        for name in (
            "side",
            "segment_duration",
            "approach_duration",
            "ramp_duration",
            "hold_duration",
            "wall_stiffness",
        ):
            _positive(where, name, getattr(self, name))
        for name in ("pause", "approach_gap", "wall_dissipation", "transient_window"):
            _positive(where, name, getattr(self, name), allow_zero=True)
        if not self.wall_forces or any(f < 0 for f in self.wall_forces):
            raise ConfigError(
                f"{where}.wall_forces: expected a non-empty list of forces >= 0 [N], got "
                f"{self.wall_forces}"
            )


@dc.dataclass
class DisturbanceConfig:
    """A step wrench on the object (the scenario's disturbance input).

    Attributes:
        enabled: apply it or not.
        start_time: step time [s].
        wrench: (f_x, f_y, f_z [N], τ_x, τ_y, τ_z [N·m]) in world axes, at the object's origin.
    """

    enabled: bool = False
    start_time: float = 1.0
    wrench: list[float] = dc.field(default_factory=lambda: [5.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def validate(self, where="disturbance"):
        _positive(where, "start_time", self.start_time, allow_zero=True)
        if len(self.wrench) != 6:
            raise ConfigError(
                f"{where}.wrench: expected 6 values (force, torque), got {len(self.wrench)}"
            )


@dc.dataclass
class VisualizationConfig:
    """Meshcat replay settings.

    Attributes:
        frame_rate: frames per second of the recording [1/s].
        force_arrow_scale: arrow length per newton of grasp force [m/N].
    """

    frame_rate: float = 30.0
    force_arrow_scale: float = 0.005

    def validate(self, where="visualization"):
        _positive(where, "frame_rate", self.frame_rate)
        _positive(where, "force_arrow_scale", self.force_arrow_scale)


@dc.dataclass
class SafetyConfig:
    """The run guard, the sensor-fault policy and the consistency monitor
    (docs/guide/failure_behaviour.md).

    Attributes:
        guard: check the run (:class:`~drake_coop.systems.run_guard.RunGuard`; when: see
            ``check_every_step``).
        max_contact_force_N: the guard's bound on any contact force [N]
            (:class:`~drake_coop.systems.run_guard.GuardLimits`).
        max_contact_torque_Nm: its bound on any contact torque [N·m].
        max_tension_N: the largest pull a contact may exert on the object [N] (a grasp
            pushes).
        max_internal_force_error_N: its bound on the internal force's error [N]; 0 = automatic,
            max(20 N, 2 |reference|).
        max_object_excursion_m: its bound on the object's distance from its desired position
            [m].
        on_sensor_fault: "stop" (a SensorFault ends the run) or "hold" (hold the last valid
            sample for ``hold_ticks`` ticks, then brake: gravity and held grasp-force
            compensation with a joint PD hold, scaled by each joint's inertia
            (:class:`~drake_coop.systems.safe_brake.SafeBrake`); consistency faults are reported and
            the run goes on).
        hold_ticks: with "hold", how many controller ticks the last valid sample is held
            before the brake latches.
        stale_ticks: identical consecutive samples that count as a stale sensor.
        brake_bandwidth: the brake's joint PD hold bandwidth [rad/s].
        brake_damping_ratio: its damping ratio.
        consistency_monitor: check the grasp forces against the object's momentum.
        consistency_threshold_N: the monitor's residual bound [N].
        consistency_window_s: its averaging window [s].
        consistency_period_s: its sample period [s].
        consistency_start_s: when it starts counting, after the grasp settles [s] (from the
            start, or from a live session's reset).
        command_torque_rate_max: over LCM, the controller side limits each joint's torque
            change to this rate [N·m/s] per tick (libfranka's torque-rate limit is 1000
            N·m/s); 0 = off, the default: the shipped object-impedance scenarios' first ~25
            ticks need up to 3·10⁴ N·m/s, and limited to 1000 their run guard stops them
            (:mod:`drake_coop.runner.command_limits`).
        command_joint_limit_margin_deg: over LCM, the controller side stops when a measured
            joint comes within this margin of its position limit [deg]; 0 = off.
        check_every_step: run the guard and the consistency monitor after every simulator
            step. False (the default): at each control tick of a sampled controller, on the
            state that tick reads (no Python between ticks; a stop comes at most one control
            period minus one step later), and after every step of a continuous one.
        in_tick: run the sensor validator, the guard and the consistency monitor as one
            compiled call per tick (:mod:`drake_coop.systems.tick_safety`): inside the
            object-impedance tick, or in one system in front of another sampled controller
            (:class:`~drake_coop.systems.checked_grasp_forces.CheckedGraspForces`); bushing
            grasps, no injected faults, ``on_sensor_fault: stop``, per-tick checks. Same
            numbers and stops as the separate systems, which false keeps.
    """

    guard: bool = True
    max_contact_force_N: float = 500.0
    max_contact_torque_Nm: float = 100.0
    max_tension_N: float = 0.5
    max_internal_force_error_N: float = 0.0
    max_object_excursion_m: float = 0.1
    on_sensor_fault: str = "stop"
    hold_ticks: int = 50
    stale_ticks: int = 20
    brake_bandwidth: float = 20.0
    brake_damping_ratio: float = 1.0
    consistency_monitor: bool = True
    consistency_threshold_N: float = 1.5
    consistency_window_s: float = 0.2
    consistency_period_s: float = 0.005
    consistency_start_s: float = 0.2
    command_torque_rate_max: float = 0.0
    command_joint_limit_margin_deg: float = 2.0
    check_every_step: bool = False
    in_tick: bool = True

    def limits(self) -> GuardLimits:
        return GuardLimits(**{f.name: getattr(self, f.name) for f in dc.fields(GuardLimits)})

    def validate(self, where="safety"):
        self.limits().validate(where)
        _choice(where, "on_sensor_fault", self.on_sensor_fault, ("stop", "hold"))
        for name in ("hold_ticks", "stale_ticks"):
            v = getattr(self, name)
            if v < 1:
                raise ConfigError(f"{where}.{name}: expected an integer >= 1, got {v}")
        _positive(where, "brake_bandwidth", self.brake_bandwidth, allow_zero=True)
        _positive(where, "brake_damping_ratio", self.brake_damping_ratio, allow_zero=True)
        _positive(where, "consistency_start_s", self.consistency_start_s, allow_zero=True)
        for name in ("command_torque_rate_max", "command_joint_limit_margin_deg"):
            _positive(where, name, getattr(self, name), allow_zero=True)
        for name in (
            "consistency_threshold_N",
            "consistency_window_s",
            "consistency_period_s",
        ):
            _positive(where, name, getattr(self, name))
        if self.consistency_window_s < 2 * self.consistency_period_s:
            raise ConfigError(
                f"{where}.consistency_window_s: expected at least two periods "
                f"({2 * self.consistency_period_s:g} s), got {self.consistency_window_s:g}"
            )


@dc.dataclass
class CriterionConfig:
    """A bound on one scalar metric of the run (metrics.json), e.g. a paper's published
    figure: ``object_position_error_max_m: {at_most: 1.0e-3}``.

    Attributes:
        at_least, at_most: the metric's lower and upper bound (null = none; at least one).
    """

    at_least: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    at_most: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed

    def validate(self, where):
        if self.at_least is None and self.at_most is None:
            raise ConfigError(f"{where}: expected at_least and/or at_most, got neither")
        for name in ("at_least", "at_most"):
            v = getattr(self, name)
            if v is not None:
                check_finite(f"{where}.{name}", v, None)
        if self.at_least is not None and self.at_most is not None and self.at_least > self.at_most:
            raise ConfigError(
                f"{where}: expected at_least <= at_most, got {self.at_least!r} > {self.at_most!r}"
            )
