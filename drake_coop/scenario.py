"""Scenario files (``diagrams/*.yaml``): a validated dataclass tree loaded with Drake's YAML.

A scenario names the world (model set, object, grasp model), the initial configuration, the
controller and its gains, the task, the duration and the integrator. Files are read with
``pydrake.common.yaml.yaml_load_typed``; before that, a schema pass rejects unknown keys and
wrong types with the file, the dotted key and the reason, and after it every value is range
checked the same way (:class:`drake_coop.errors.ScenarioError`).
"""

import dataclasses as dc
import math
import typing

from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load, yaml_load_typed
from pydrake.multibody.parsing import ModelDirective

from drake_coop._bounds import check_bounds
from drake_coop._schema import normalize_schema
from drake_coop._yaml_guard import checked_yaml_text, read_yaml_file
from drake_coop.controllers import registry
from drake_coop.errors import ConfigError, DrakeCoopError, ScenarioError
from drake_coop.plant.grasp_models import FingerContactConfig, GraspConfig
from drake_coop.plant.world import OBJECT_JOINTS
from drake_coop.plant.world_description import (
    ArmConfig,
    ContactConfig,
    ObjectConfig,
    WorldDescription,
    load_world_file,
    parse_directives,
)
from drake_coop.resources import diagrams_dir, scenario_path
from drake_coop.systems.fault_injector import FaultConfig
from drake_coop.systems.run_guard import GuardLimits

FINGER_OBJECT_NAMES = ("sphere", "box")
INTEGRATORS = (
    "radau3",
    "radau1",
    "implicit_euler",
    "runge_kutta3",
    "runge_kutta5",
    "bogacki_shampine3",
    "velocity_implicit_euler",
    "runge_kutta2",
    "semi_explicit_euler",
)
#: Fixed-step schemes (no error control; ``accuracy`` is ignored).
FIXED_STEP_INTEGRATORS = ("runge_kutta2", "semi_explicit_euler")


def _positive(where, name, v, *, allow_zero=False):
    ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        raise ConfigError(
            f"{where}.{name}: expected a finite value {'>=' if allow_zero else '>'} 0, got {v!r}"
        )


def _choice(where, name, v, choices):
    if v not in choices:
        raise ConfigError(f"{where}.{name}: expected one of {list(choices)}, got {v!r}")


@dc.dataclass
class WorldConfig:
    """The simulated world: a world file, inline model directives, or a shipped shorthand.

    A world is Drake model directives plus the arms, the object and the contacts
    (:mod:`drake_coop.plant.world_description`), given inline (``directives``, ``arms``,
    ``object``, ``contacts``) or in a world ``file``; ``model_set`` is a shorthand for a shipped
    world (:data:`drake_coop.plant.shorthands.WORLD_SHORTHANDS`: "abdallah", the Table I humanoid
    and bar, a world file; "planar_cell", Szewczyk's cell; "fingers", three 3-DOF fingers with
    frictional point contact). Nothing else names a world.

    Attributes:
        model_set: a shipped world's shorthand; "" (default) = ``file``/``directives``, or
            "abdallah" when neither is given.
        file: a world file (``package://`` URL or a path relative to the scenario file).
        directives: Drake model directives of the robots and the scene (Drake's schema).
        arms: the arms (:class:`~drake_coop.plant.world_description.ArmConfig`).
        object: the object: a model file or a primitive
            (:class:`~drake_coop.plant.world_description.ObjectConfig`); for a shorthand world,
            its name ("bar"; "box" or "cylinder" for planar_cell; "sphere" or "box" for fingers).
        contacts: which arm frame holds which object frame
            (:class:`~drake_coop.plant.world_description.ContactConfig`).
        object_joint: "quaternion" or "rpy" (3-D worlds; rpy for linearization).
        object_offset: offset of the object's initial position from the grasp [m], e.g. a pre-sag.
        grasp: the grasp model (bushing or rigid) and its stiffness/damping.
        object_mass: the object's mass [kg]; null = the model file's (bar 2 kg, box and
            cylinder 0.5 kg). The controllers' model of it is their own ``object_mass`` (null:
            the plant's), so a robustness study can make them differ.
        object_inertia: its principal inertia (Ixx, Iyy, Izz) about the centre of mass [kg·m²];
            empty = the model file's, scaled with ``object_mass``.
        contact: fingers only: the fingertip–object contact (Coulomb μ, stiffness, SAP
            relaxation time, the discrete plant's step), ``FingerContactConfig``.
    """

    model_set: str = ""
    file: str = ""
    directives: list[ModelDirective] = dc.field(default_factory=list)
    arms: list[ArmConfig] = dc.field(default_factory=list)
    object: ObjectConfig = dc.field(default_factory=ObjectConfig)
    contacts: list[ContactConfig] = dc.field(default_factory=list)
    object_joint: str = "quaternion"
    object_offset: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    grasp: GraspConfig = dc.field(default_factory=GraspConfig)
    object_mass: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    object_inertia: list[float] = dc.field(default_factory=list)
    contact: FingerContactConfig = dc.field(default_factory=FingerContactConfig)

    def __post_init__(self):
        #: the folder relative paths are taken from (the scenario file's), not a YAML key
        self.base_dir = None

    def with_absolute_paths(self) -> "WorldConfig":
        """A copy whose plain-path ``file`` entries (world file, directives, object) are absolute
        (``file://`` for directives), so that the text of a dumped scenario resolves from any
        folder (a sweep's workers)."""
        import copy
        import pathlib

        from drake_coop.plant.world_description import WorldDescription

        out = copy.deepcopy(self)
        base = pathlib.Path(self.base_dir) if self.base_dir is not None else pathlib.Path.cwd()
        if out.file and "://" not in out.file:
            out.file = str((base / out.file).resolve())
        desc = WorldDescription(directives=list(out.directives))
        desc.base_dir = base
        out.directives = desc.absolute_directives()
        if out.object.file and "://" not in out.object.file:
            out.object.file = str((base / out.object.file).resolve())
        return out

    @property
    def custom(self) -> bool:
        """True when the world is described here or in a file (not a shorthand)."""
        return bool(self.file or self.directives or self.arms or self.object.defined)

    @property
    def shorthand(self) -> str:
        """The shipped world's name, or "" for a described world."""
        if self.custom:
            return ""
        return self.model_set or "abdallah"

    def description(self) -> WorldDescription:
        """The world's description: ``file`` overlaid with the inline keys.

        Raises:
            WorldError: the file is missing or malformed, or a key is (named).
        """
        if self.file:
            desc = load_world_file(self.file, base_dir=self.base_dir)
        else:
            desc = WorldDescription()
            desc.base_dir = self.base_dir
        if self.directives:
            desc.directives = list(self.directives)
            desc.base_dir = self.base_dir
            desc.source = "world"
        for key in ("arms", "contacts"):
            if getattr(self, key):
                setattr(desc, key, list(getattr(self, key)))
        if self.object.defined:  # its plain file path is the scenario's, not the world file's
            desc.object = self.with_absolute_paths().object
        desc.validate(desc.source)
        return desc

    def validate(self, where="world"):
        from drake_coop.plant.shorthands import WORLD_SHORTHANDS

        if self.custom:
            if self.model_set:
                raise ConfigError(
                    f"{where}.model_set: a shorthand names a shipped world; this world is "
                    f"described (file/directives/arms/object), expected no model_set, got "
                    f"{self.model_set!r}"
                )
            if not self.file and not self.directives:
                raise ConfigError(
                    f"{where}: expected a world 'file' or 'directives' with the arms, object "
                    "and contacts"
                )
        else:
            _choice(where, "model_set", self.shorthand, sorted(WORLD_SHORTHANDS))
            objects = WORLD_SHORTHANDS[self.shorthand].objects
            _choice(where, "object", self.object.name or objects[0], objects)
        _choice(where, "object_joint", self.object_joint, OBJECT_JOINTS)
        if len(self.object_offset) != 3:
            raise ConfigError(
                f"{where}.object_offset: expected 3 values [m], got {len(self.object_offset)}"
            )
        self.grasp.validate(f"{where}.grasp")
        self.contact.validate(f"{where}.contact")
        if self.object_mass is not None:
            _positive(where, "object_mass", self.object_mass)
        if self.object_inertia and len(self.object_inertia) != 3:
            raise ConfigError(
                f"{where}.object_inertia: expected (Ixx, Iyy, Izz) [kg·m²], got "
                f"{len(self.object_inertia)} values"
            )
        for i, v in enumerate(self.object_inertia):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{where}.object_inertia[{i}]: expected > 0 [kg·m²], got {v!r}")
        if len(self.object_inertia) == 3:
            a, b, c = self.object_inertia
            if a + b < c or b + c < a or a + c < b:
                raise ConfigError(
                    f"{where}.object_inertia: the principal moments {list(self.object_inertia)} "
                    "violate the triangle inequality (no rigid body has them)"
                )

    @property
    def object_name(self) -> str:
        """The object's name (a shorthand world's choice, default its first)."""
        from drake_coop.plant.shorthands import WORLD_SHORTHANDS

        if self.object.name or self.custom:
            return self.object.name
        return WORLD_SHORTHANDS[self.shorthand].objects[0]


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
            time t (a crawling simulation is a result, not a hang) [s/s, s].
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
        guard: check the run after every step (:class:`~drake_coop.systems.run_guard.RunGuard`).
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
            change to this rate [N·m/s] per tick (Franka's driver refuses more than 1000
            N·m/s); 0 = off, the default: the shipped object-impedance scenarios' first ~25
            ticks need up to 3·10⁴ N·m/s, and limited to 1000 their run guard stops them
            (:mod:`drake_coop.runner.command_limits`).
        command_joint_limit_margin_deg: over LCM, the controller side stops when a measured
            joint comes within this margin of its position limit [deg]; 0 = off.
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
            if v is not None and not math.isfinite(v):
                raise ConfigError(f"{where}.{name}: expected a finite number, got {v!r}")
        if self.at_least is not None and self.at_most is not None and self.at_least > self.at_most:
            raise ConfigError(
                f"{where}: expected at_least <= at_most, got {self.at_least!r} > {self.at_most!r}"
            )


@dc.dataclass
class Scenario:
    """A whole scenario file.

    Attributes:
        description: one line, shown by ``drake-coop list``.
        world: the simulated world: robots, object, grasps (:class:`WorldConfig`).
        initial: the start pose and the grasp's initial squeeze (:class:`InitialConfig`).
        controller: the controller's ``type`` and its block (:class:`ControllerConfig`).
        simulation: duration, integrator, step, log period, wall-time bound
            (:class:`SimulationConfig`).
        task: the task's path or contact profile (:class:`PlanarTaskConfig`; the transport and
            the planar cell's contact task).
        disturbance: a step wrench on the object (:class:`DisturbanceConfig`).
        visualization: the Meshcat replay's frame rate and force arrows
            (:class:`VisualizationConfig`).
        safety: the run guard, sensor-fault policy and consistency monitor
            (:class:`SafetyConfig`).
        faults: injected sensor faults (:class:`~drake_coop.systems.fault_injector.FaultConfig`).
        criteria: what the run must achieve, by metric name (dotted for a nested metric:
            ``commanded_joint_errors_final_deg.q1``): :class:`CriterionConfig` bounds, checked
            by ``run`` (metrics.json ``criteria``) and by ``tune`` on its tuned point
            (:mod:`drake_coop.runner.criteria`).
    """

    description: str = ""
    world: WorldConfig = dc.field(default_factory=WorldConfig)
    initial: InitialConfig = dc.field(default_factory=InitialConfig)
    controller: ControllerConfig = dc.field(default_factory=ControllerConfig)
    simulation: SimulationConfig = dc.field(default_factory=SimulationConfig)
    task: PlanarTaskConfig = dc.field(default_factory=PlanarTaskConfig)
    disturbance: DisturbanceConfig = dc.field(default_factory=DisturbanceConfig)
    visualization: VisualizationConfig = dc.field(default_factory=VisualizationConfig)
    safety: SafetyConfig = dc.field(default_factory=SafetyConfig)
    faults: list[FaultConfig] = dc.field(default_factory=list)
    criteria: dict[str, CriterionConfig] = dc.field(default_factory=dict)
    name: str = ""

    def __post_init__(self):
        #: the file it was loaded from, for messages found when its world is built (not a key)
        self.source = "<scenario>"

    @property
    def contact_preload(self) -> float:
        """The internal force the grasp starts with [N]: ``initial.contact_preload``, or the
        controller's internal-force reference when the file leaves it null."""
        if self.initial.contact_preload is not None:
            return float(self.initial.contact_preload)
        return float(self.controller.spec.contact_preload(self.controller.config))

    def validate(self):
        for f in (
            "world",
            "initial",
            "controller",
            "simulation",
            "task",
            "disturbance",
            "visualization",
            "safety",
        ):
            getattr(self, f).validate(f)
        # the index bound of a fault (the grasp-force size: 6 per hand, 3 per point) and the
        # number of initial angles are checked when the world is built
        for i, fault in enumerate(self.faults):
            fault.validate(f"faults[{i}]")
        for metric, bound in self.criteria.items():
            bound.validate(f"criteria.{metric}")
        self.controller.spec.check_scenario(
            self.controller.config, self, f"controller.{self.controller.type}"
        )
        check_bounds(self)  # absurd periods, durations, gains and counts (drake_coop/_bounds.py)


# ------------------------------------------------------------------------------- schema pass


def _load_typed(schema, data):
    """``data`` (normalized by :func:`~drake_coop._schema.normalize_schema`) as a ``schema``
    instance, with Drake's ``yaml_load_typed`` (mappings are merged into the defaults)."""
    if not data:
        return schema()
    return yaml_load_typed(schema=schema, data=yaml_dump(data))


#: Blocks of the pre-registry scenario format that a migration message names.
_LEGACY_BLOCKS = {"distributed": "distributed_impedance"}


def _load_controller(raw) -> ControllerConfig:
    """The ``controller`` mapping: ``type`` plus one block named like it (see ControllerConfig)."""
    if raw is None:
        return ControllerConfig()
    if not isinstance(raw, dict):
        raise ConfigError(
            f"controller: expected a mapping with 'type' and its block, got {type(raw).__name__}"
        )
    kind = raw.get("type", "joint_pd")
    if not isinstance(kind, str):
        raise ConfigError(
            f"controller.type: expected a controller name {registry.available()}, got {kind!r}"
        )
    try:
        spec = registry.get(kind)
    except DrakeCoopError as err:
        raise ConfigError(str(err)) from None
    types = registry.available()
    for k in raw:
        if k in ("type", kind):
            continue
        if _LEGACY_BLOCKS.get(k) == kind:
            raise ConfigError(
                f"controller.{k}: the block of controller type '{kind}' is now named like the "
                "type; "
                f"rename 'controller.{k}' to 'controller.{kind}'"
            )
        if k in types or k in _LEGACY_BLOCKS:
            raise ConfigError(
                f"controller.{k}: only the chosen controller's block belongs here (type is "
                f"'{kind}'); remove 'controller.{k}' (older files listed every controller's block)"
            )
        raise ConfigError(f"controller.{k}: unknown key; valid keys here: ['type', '{kind}']")
    block = normalize_schema(raw.get(kind), spec.config_type, f"controller.{kind}")
    return ControllerConfig(
        kind, _load_typed(spec.config_type, block) if block else spec.default_config()
    )


def load_scenario_text(text: str, *, filename: str = "<string>", base_dir=None) -> Scenario:
    """Parses and validates a scenario from YAML text.

    Raises:
        ScenarioError: empty file, unknown key, wrong type or out-of-range value; the message
            starts with the file name and names the dotted key.
    """
    if not text.strip():
        raise ScenarioError(
            f"{filename}: empty scenario file; expected a mapping with at least 'world' and "
            f"'controller' (see diagrams/README.md)"
        )
    try:
        checked_yaml_text(text, filename)  # no aliases, duplicate keys or deep nesting
    except ConfigError as err:
        raise ScenarioError(str(err)) from None
    try:
        raw = yaml_load(data=text)
    except Exception as err:  # PyYAML's errors (Drake's YAML parser)
        raise ScenarioError(f"{filename}: not valid YAML: {err}") from None
    if raw is None:
        raise ScenarioError(
            f"{filename}: empty scenario file; expected a mapping with at least 'world' and "
            f"'controller' (see diagrams/README.md)"
        )
    if not isinstance(raw, dict):
        raise ScenarioError(
            f"{filename}: expected a mapping at the top level, got {type(raw).__name__}"
        )
    try:
        raw = dict(raw)
        controller = _load_controller(raw.pop("controller", None))
        directives = []
        world = raw.get("world")
        if isinstance(world, dict):
            world = raw["world"] = dict(world)
            directives = parse_directives(world.pop("directives", None), "world.directives")
            if isinstance(world.get("object"), str):  # a shorthand world's object by name
                world["object"] = {"name": world["object"]}
        scenario = _load_typed(Scenario, normalize_schema(raw, Scenario, ""))
        scenario.controller = controller
        scenario.world.directives = directives
        scenario.world.base_dir = base_dir
        scenario.source = filename
        scenario.validate()
    except ConfigError as err:
        raise ScenarioError(f"{filename}: {err}") from None
    except (RuntimeError, ValueError, TypeError, AssertionError) as err:
        raise ScenarioError(f"{filename}: {err}") from None
    return scenario


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as YAML text that :func:`load_scenario_text` reads back to an equal scenario."""
    data: dict[str, typing.Any] = {}
    for f in dc.fields(Scenario):
        value = getattr(scenario, f.name)
        if f.name == "controller":
            c = value
            data["controller"] = {"type": c.type, c.type: yaml_load(data=yaml_dump_typed(c.config))}
        elif f.name == "world":
            data[f.name] = yaml_load(data=yaml_dump_typed(value.with_absolute_paths()))
        elif dc.is_dataclass(value):
            data[f.name] = yaml_load(data=yaml_dump_typed(value))
        elif isinstance(value, list) and value and dc.is_dataclass(value[0]):
            data[f.name] = [yaml_load(data=yaml_dump_typed(v)) for v in value]
        elif f.name == "criteria":
            data[f.name] = {
                k: {n: getattr(v, n) for n in ("at_least", "at_most") if getattr(v, n) is not None}
                for k, v in value.items()
            }
        else:
            data[f.name] = value
    return yaml_dump(data)


def load_scenario(name_or_path: str) -> Scenario:
    """Loads ``diagrams/<name>.yaml`` or a scenario file path; see :func:`load_scenario_text`."""
    path = scenario_path(name_or_path)
    try:
        text = read_yaml_file(path)
    except ConfigError as err:
        raise ScenarioError(str(err)) from None
    scenario = load_scenario_text(text, filename=str(path), base_dir=path.parent)
    scenario.name = scenario.name or path.stem
    return scenario


def list_scenarios() -> list[tuple[str, str]]:
    """(name, description) of every scenario in ``diagrams/``, sorted by name."""
    out = []
    for path in sorted(diagrams_dir().glob("*.yaml")):
        try:
            out.append((path.stem, load_scenario(str(path)).description))
        except ScenarioError as err:
            out.append((path.stem, f"(invalid: {err})"))
    return out
