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
from typing import List

from pydrake.common.yaml import yaml_load, yaml_load_typed

from drake_coop.errors import ConfigError, ScenarioError
from drake_coop.plant.builder import OBJECT_JOINTS, PLANAR_OBJECTS, GraspConfig
from drake_coop.resources import diagrams_dir, scenario_path
from drake_coop.systems.distributed_impedance import DistributedImpedanceConfig
from drake_coop.systems.object_impedance import ObjectImpedanceConfig

MODEL_SETS = ("abdallah", "planar_cell")
INTEGRATORS = ("radau3", "radau1", "implicit_euler", "runge_kutta3", "runge_kutta5", "bogacki_shampine3",
               "velocity_implicit_euler", "runge_kutta2", "semi_explicit_euler")
#: Fixed-step schemes (no error control; ``accuracy`` is ignored).
FIXED_STEP_INTEGRATORS = ("runge_kutta2", "semi_explicit_euler")


def _positive(where, name, v, *, allow_zero=False):
    ok = isinstance(v, (int, float)) and math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        raise ConfigError(f"{where}.{name}: expected a finite value {'>=' if allow_zero else '>'} 0, got {v!r}")


def _choice(where, name, v, choices):
    if v not in choices:
        raise ConfigError(f"{where}.{name}: expected one of {list(choices)}, got {v!r}")


@dc.dataclass
class WorldConfig:
    """The simulated world.

    Attributes:
        model_set: "abdallah" (Table I humanoid + bar) or "planar_cell" (Szewczyk's cell).
        object: "bar" for abdallah; "box" or "cylinder" for planar_cell.
        object_joint: "quaternion" or "rpy" (abdallah only; rpy for linearization).
        object_offset: offset of the object's initial position from the grasp [m], e.g. a pre-sag.
        grasp: the grasp model (bushing or rigid) and its stiffness/damping.
    """

    model_set: str = "abdallah"
    object: str = "bar"
    object_joint: str = "quaternion"
    object_offset: List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    grasp: GraspConfig = dc.field(default_factory=GraspConfig)

    def validate(self, where="world"):
        _choice(where, "model_set", self.model_set, MODEL_SETS)
        objects = ("bar",) if self.model_set == "abdallah" else PLANAR_OBJECTS
        _choice(where, "object", self.object, objects)
        _choice(where, "object_joint", self.object_joint, OBJECT_JOINTS)
        if len(self.object_offset) != 3:
            raise ConfigError(f"{where}.object_offset: expected 3 values [m], got {len(self.object_offset)}")
        self.grasp.validate(f"{where}.grasp")


@dc.dataclass
class InitialConfig:
    """Initial configuration.

    Attributes:
        q_deg: arm joint angles in the papers' order [deg]; empty = the model's default
            (Abdallah Sec. VII-B: q4 = q11 = 90°). Planar cell: computed from object_pose.
        object_pose: planar cell only: the object's (x [m], y [m], θ [rad]).
        contact_preload: planar cell only: internal force the grasp starts with [N] (0 = the
            fingertips just touch).
        elbows: planar cell only: elbow branch (+1 / −1) of arm1 and arm2.
    """

    q_deg: List[float] = dc.field(default_factory=list)
    object_pose: List[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    contact_preload: float = 0.0
    elbows: List[float] = dc.field(default_factory=lambda: [1.0, -1.0])

    def validate(self, where="initial"):
        if len(self.object_pose) != 3:
            raise ConfigError(f"{where}.object_pose: expected (x, y, theta), got {len(self.object_pose)} values")
        _positive(where, "contact_preload", self.contact_preload, allow_zero=True)
        if len(self.elbows) != 2 or any(e not in (1.0, -1.0) for e in self.elbows):
            raise ConfigError(f"{where}.elbows: expected two values in {{+1, -1}}, got {self.elbows}")


@dc.dataclass
class JointPdConfig:
    """The joint-space hold controller (gravity and grasp-force compensation + joint PD).

    Attributes:
        kp: joint stiffness [N·m/rad]. kd: joint damping [N·m·s/rad].
        q_ref_deg: joint references [deg]; empty = hold the initial configuration.
    """

    kp: float = 400.0
    kd: float = 40.0
    q_ref_deg: List[float] = dc.field(default_factory=list)

    def validate(self, where="controller.joint_pd"):
        _positive(where, "kp", self.kp, allow_zero=True)
        _positive(where, "kd", self.kd, allow_zero=True)


@dc.dataclass
class ControllerConfig:
    """Which controller drives the arms, and its parameters (one sub-block per type).

    Attributes:
        type: a name registered in :data:`drake_coop.runner.CONTROLLERS`.
        joint_pd: gains of the "joint_pd" controller.
        object_impedance: gains and options of the "object_impedance" controller (Abdallah).
        distributed: gains and options of the "distributed_impedance" controllers (Szewczyk).
    """

    type: str = "joint_pd"
    joint_pd: JointPdConfig = dc.field(default_factory=JointPdConfig)
    object_impedance: ObjectImpedanceConfig = dc.field(default_factory=ObjectImpedanceConfig)
    distributed: DistributedImpedanceConfig = dc.field(default_factory=DistributedImpedanceConfig)

    def validate(self, where="controller"):
        from drake_coop.runner import CONTROLLERS

        _choice(where, "type", self.type, tuple(CONTROLLERS))
        self.joint_pd.validate(f"{where}.joint_pd")
        self.object_impedance.validate(f"{where}.object_impedance")
        self.distributed.validate(f"{where}.distributed")


@dc.dataclass
class SimulationConfig:
    """Simulation settings.

    Attributes:
        duration: simulated time [s].
        integrator: Drake integrator scheme name (see :data:`INTEGRATORS`).
        accuracy: the integrator's target accuracy (error-controlled schemes).
        max_step: the integrator's maximum step [s].
        log_period: period of the logged signals [s].
    """

    duration: float = 2.0
    integrator: str = "radau3"
    accuracy: float = 1e-4
    max_step: float = 0.01
    log_period: float = 0.005

    def validate(self, where="simulation"):
        _positive(where, "duration", self.duration)
        _choice(where, "integrator", self.integrator, INTEGRATORS)
        _positive(where, "accuracy", self.accuracy)
        _positive(where, "max_step", self.max_step)
        _positive(where, "log_period", self.log_period)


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
        wall_stiffness: point-contact stiffness of the wall [N/m]; wall_dissipation [s/m].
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
    wall_forces: List[float] = dc.field(default_factory=lambda: [0.5, 7.5, 3.0, 7.5, 0.5])
    ramp_duration: float = 0.5
    hold_duration: float = 1.0
    wall_stiffness: float = 1.0e6
    wall_dissipation: float = 1.0
    transient_window: float = 0.3

    def validate(self, where="task"):
        _choice(where, "kind", self.kind, ("transport", "contact"))
        for name in ("side", "segment_duration", "approach_duration", "ramp_duration", "hold_duration",
                     "wall_stiffness"):
            _positive(where, name, getattr(self, name))
        for name in ("pause", "approach_gap", "wall_dissipation", "transient_window"):
            _positive(where, name, getattr(self, name), allow_zero=True)
        if not self.wall_forces or any(f < 0 for f in self.wall_forces):
            raise ConfigError(f"{where}.wall_forces: expected a non-empty list of forces >= 0 [N], got {self.wall_forces}")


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
    wrench: List[float] = dc.field(default_factory=lambda: [5.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def validate(self, where="disturbance"):
        _positive(where, "start_time", self.start_time, allow_zero=True)
        if len(self.wrench) != 6:
            raise ConfigError(f"{where}.wrench: expected 6 values (force, torque), got {len(self.wrench)}")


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
class Scenario:
    """A whole scenario file.

    Attributes:
        description: one line, shown by ``drake-coop list``.
        world, initial, controller, simulation, task, disturbance, visualization: see their classes
            (``task`` is used by the planar-cell scenarios).
    """

    description: str = ""
    world: WorldConfig = dc.field(default_factory=WorldConfig)
    initial: InitialConfig = dc.field(default_factory=InitialConfig)
    controller: ControllerConfig = dc.field(default_factory=ControllerConfig)
    simulation: SimulationConfig = dc.field(default_factory=SimulationConfig)
    task: PlanarTaskConfig = dc.field(default_factory=PlanarTaskConfig)
    disturbance: DisturbanceConfig = dc.field(default_factory=DisturbanceConfig)
    visualization: VisualizationConfig = dc.field(default_factory=VisualizationConfig)
    name: str = ""

    def validate(self):
        for f in ("world", "initial", "controller", "simulation", "task", "disturbance", "visualization"):
            getattr(self, f).validate(f)
        if self.initial.q_deg and self.world.model_set == "abdallah" and len(self.initial.q_deg) != 14:
            raise ConfigError(f"initial.q_deg: expected 14 angles (q1..q14) [deg], got {len(self.initial.q_deg)}")


# ------------------------------------------------------------------------------- schema pass

def _strip_optional(tp):
    if typing.get_origin(tp) is typing.Union:
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0]
    return tp


def _check_schema(data, schema, key: str) -> None:
    """Rejects unknown keys and wrong scalar types, naming the dotted key."""
    schema = _strip_optional(schema)
    if dc.is_dataclass(schema):
        if data is None:
            return
        if not isinstance(data, dict):
            raise ConfigError(f"{key or '<top>'}: expected a mapping, got {type(data).__name__}")
        hints = typing.get_type_hints(schema)
        fields = {f.name for f in dc.fields(schema)}
        for k, v in data.items():
            sub = f"{key}.{k}" if key else k
            if k not in fields:
                raise ConfigError(f"{sub}: unknown key; valid keys here: {sorted(fields)}")
            _check_schema(v, hints[k], sub)
        return
    origin = typing.get_origin(schema)
    if origin is dict:
        if not isinstance(data, dict):
            raise ConfigError(f"{key}: expected a mapping, got {type(data).__name__} ({data!r})")
        kt, vt = typing.get_args(schema)
        for k, v in data.items():
            _check_schema(k, kt, f"{key} key")
            _check_schema(v, vt, f"{key}.{k}")
        return
    if origin in (list, List):
        if not isinstance(data, list):
            raise ConfigError(f"{key}: expected a list, got {type(data).__name__} ({data!r})")
        (inner,) = typing.get_args(schema)
        for i, v in enumerate(data):
            _check_schema(v, inner, f"{key}[{i}]")
        return
    if schema is float:
        if isinstance(data, str):  # PyYAML (YAML 1.1) reads 1.0e5 as a string; Drake converts it
            try:
                float(data)
                return
            except ValueError:
                pass
        if isinstance(data, bool) or not isinstance(data, (int, float)):
            raise ConfigError(f"{key}: expected a number, got {type(data).__name__} ({data!r})")
    elif schema is int:
        if isinstance(data, bool) or not isinstance(data, int):
            raise ConfigError(f"{key}: expected an integer, got {type(data).__name__} ({data!r})")
    elif schema is bool:
        if not isinstance(data, bool):
            raise ConfigError(f"{key}: expected true/false, got {type(data).__name__} ({data!r})")
    elif schema is str:
        if not isinstance(data, str):
            raise ConfigError(f"{key}: expected a string, got {type(data).__name__} ({data!r})")


def load_scenario_text(text: str, *, filename: str = "<string>") -> Scenario:
    """Parses and validates a scenario from YAML text.

    Raises:
        ScenarioError: unknown key, wrong type or out-of-range value; the message starts with
            the file name and names the key.
    """
    try:
        raw = yaml_load(data=text) or {}
    except Exception as err:  # PyYAML's errors (Drake's YAML parser)
        raise ScenarioError(f"{filename}: not valid YAML: {err}") from None
    try:
        _check_schema(raw, Scenario, "")
        scenario = yaml_load_typed(schema=Scenario, data=text)
        scenario.validate()
    except ConfigError as err:
        raise ScenarioError(f"{filename}: {err}") from None
    except (RuntimeError, ValueError, TypeError, AssertionError) as err:
        raise ScenarioError(f"{filename}: {err}") from None
    return scenario


def load_scenario(name_or_path: str) -> Scenario:
    """Loads ``diagrams/<name>.yaml`` or a scenario file path; see :func:`load_scenario_text`."""
    path = scenario_path(name_or_path)
    scenario = load_scenario_text(path.read_text(), filename=str(path))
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
