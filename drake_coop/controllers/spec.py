"""The controller spec: everything that belongs to one controller type, in one unit.

A controller type is one module ``drake_coop/controllers/<type>.py`` that defines ``SPEC``, an
instance of a :class:`ControllerSpec` subclass. The spec owns

* its configuration dataclass (:attr:`ControllerSpec.config_type`, the scenario file's
  ``controller.<type>`` block, loaded with Drake's ``yaml_load_typed``) and its validation;
* what it needs of a world, checked from the world's structure
  (:meth:`ControllerSpec.check_world`: contact kinds, number of arms, null-space dimension);
* how it is added to a diagram (:meth:`ControllerSpec.add`, which returns a
  :class:`ControllerSetup` with its ports, references, metrics, plots and the structural zeros
  the linear analysis should expect);
* its control period and its continuous variant for analysis.

Runner, analysis, maps and CLI use only this interface (:mod:`drake_coop.controllers.registry`
finds the module from the YAML ``type``); nothing outside the controller's own module names a
controller type.
"""

from __future__ import annotations

import abc
import copy
import dataclasses as dc
from collections.abc import Callable
from typing import Any, ClassVar, Protocol

import numpy as np

from drake_coop.errors import ConfigError

__all__ = [
    "AddRequest",
    "ControllerSetup",
    "ControllerSpec",
    "LiveControl",
    "ScenarioLike",
    "TASK_ENTRIES",
    "constant_source",
]


class ScenarioLike(Protocol):
    """What a controller may read of its scenario (:class:`drake_coop.scenario.Scenario`)."""

    name: str
    world: Any
    initial: Any
    task: Any
    disturbance: Any
    simulation: Any

    @property
    def contact_preload(self) -> float: ...


#: The entries of a desired object pose (x, y, z, roll, pitch, yaw) each primary task controls.
TASK_ENTRIES = {"pose": (0, 1, 2, 3, 4, 5), "position": (0, 1, 2), "orientation": (3, 4, 5)}


@dc.dataclass(frozen=True)
class LiveControl:
    """How a live session (``drake-coop live``) presents one reference to its user.

    Attributes:
        kind: "pose" (x, y, z [m], roll, pitch, yaw [rad]: Meshcat pose sliders), "force"
            (one slider per entry [N]), "joints" (a slider per named entry [deg] in the
            session, [rad] in the reference) or "offset" (a nudge of a moving reference).
        labels: one name per entry (slider names), or per controlled entry with ``entries``.
        entries: the entries that get a control (default: all).
        span: the sliders' half range around the initial value ([m] for a pose's position,
            [N], [deg] or the offset's unit); 0: the live session's default for the kind.
        role: what the entry means for the session's readout and tests: "object_pose",
            "internal_force", "joint_reference" or "object_nudge".
        guard_scale: an "internal_force" reference times this is the run guard's internal
            force reference (:attr:`ControllerSetup.internal_force_reference`; Szewczyk's 3-D
            controller: f₁₂ = 2 η).
    """

    kind: str
    labels: tuple = ()
    entries: tuple | None = None
    span: float = 0.0
    role: str = ""
    guard_scale: float = 1.0


@dc.dataclass
class AddRequest:
    """Everything :meth:`ControllerSpec.add` gets: where to add the controller and what to read.

    Attributes:
        builder: the DiagramBuilder.
        world: :class:`~drake_coop.plant.WorldHandles` of the scenario's world.
        sensor: the grasp force sensor system (``get_output_port_grasp_forces()``).
        arm_state_port: output port with (q, q̇) of all arms, papers' joint order.
        config: the controller's configuration (an instance of the spec's ``config_type``).
        scenario: the whole scenario (initial state, task, disturbance), read only.
        grasp_forces_port: the grasp forces the controller reads (the sensor's output, or the
            validated signal of the runner's safety layer); None = the sensor's output.
        actuation_port: the input port the controller's torques go to, the plant's actuation
            order (arm joints, papers' order); None = the plant's actuation input.
        effort_limits: the controller saturates its torques at its arm model's effort limits
            (False for linear analysis, whose world has none either).
        references: where the controller's references come from (:meth:`reference`,
            :meth:`nudged`): None = constant sources and fixed trajectories (a run); a live
            session's board (:class:`drake_coop.runner.live_inputs.LiveInputs`) makes them
            sources a user moves while the controller runs.
        driven_arms: the arms this controller drives (one arm's process of a distributed
            controller over LCM; only specs with ``per_arm`` take it); None = every arm.
        tick_safety: the runner's safety layer for the controller's tick to run itself
            (:class:`~drake_coop.systems.tick_safety.TickSafety`; only specs with
            ``runs_tick_safety`` get one): the controller then reads the plant state and
            ``grasp_forces_port`` is the true sensor's output. None: the separate systems.
        float_run: the diagram is a float simulation (the runner's run, not the linear
            analysis, whose diagram converts to AutoDiffXd): the controller may build
            float-only systems (a distributed controller's one-system tick).
    """

    builder: Any
    world: Any
    sensor: Any
    arm_state_port: Any
    config: Any
    scenario: ScenarioLike
    grasp_forces_port: Any = None
    actuation_port: Any = None
    effort_limits: bool = True
    references: Any = None
    driven_arms: tuple | None = None
    tick_safety: Any = None
    float_run: bool = False

    def reference(self, name: str, value, *, tau: float = 0.0, start=None, control=None):
        """Adds the source of one of the controller's references and returns its output port.

        Args:
            name: the source system's name (e.g. "desired_interaction_forces").
            value: the reference, shape (n,).
            tau: a critically damped second-order prefilter's time constant [s] from
                ``start`` to ``value`` (:func:`shaped_step`); 0: the value from t = 0.
            start: the prefilter's initial value (default ``value``).
            control: what a live session lets the user move (:class:`LiveControl`); None:
                the reference stays constant there too.
        """
        if self.references is not None:
            return self.references.reference(
                self.builder, name, value, tau=tau, start=start, control=control
            )
        if tau > 0.0:
            return shaped_step_source(
                self.builder, value, tau, name, start=value if start is None else start
            )
        return constant_source(self.builder, value, name)

    def trajectory(self, name: str, trajectory, *, with_derivatives: bool = True):
        """Adds the source of a moving reference (a
        :class:`~drake_coop.math.trajectories.PiecewiseQuintic`: (q, q̇, q̈), or q) and returns
        its output port: Drake's C++ source of the same polynomials in a float run, the
        time-mapped Python source in a live session (reset, path speed) and in the linear
        analysis (AutoDiffXd)."""
        from drake_coop.systems.trajectory_source import add_quintic_source

        return add_quintic_source(
            self.builder,
            trajectory,
            name,
            with_derivatives=with_derivatives,
            compiled=self.float_run and self.references is None,
        )

    def nudged(self, port, name: str, control: LiveControl):
        """``port`` (a desired object state: the pose first) with an offset a live session's
        user moves (``control``, its ``size`` leading entries); ``port`` itself in a run."""
        if self.references is None:
            return port
        return self.references.nudged(self.builder, port, name, control)

    def grasp_forces(self):
        """The grasp-force port to connect to the controller."""
        if self.grasp_forces_port is not None:
            return self.grasp_forces_port
        return self.sensor.get_output_port_grasp_forces()

    def actuation(self):
        """The input port the controller's torques drive."""
        if self.actuation_port is not None:
            return self.actuation_port
        return self.world.plant.get_actuation_input_port()


@dc.dataclass
class ControllerSetup:
    """What a controller tells the runner and the analysis once it is added.

    Attributes:
        controller: the controller's handles (system, subdiagram or a dataclass of systems).
        actuation: the port(s) its torques leave by (after any zero-order hold), for monitoring.
        joint_references_deg: {joint index: reference [deg]} (bold + dotted in the joint plot).
        interaction_force_reference: the squeeze reference [N] or None.
        desired_object_position: callable t → desired object position [m] (default: initial).
        extra_metrics: callable (signals dict) → dict of the controller's own metrics.
        extra_plots: callable (signals dict, out_dir, name) → list of PNG paths it wrote.
        interaction_force_plot: write the Abdallah-style f_12 plot.
        stability_conditions: analytic stability conditions of the gains, by name.
        hold_time: time from which on every reference is constant [s] (linear analysis).
        structural_zeros: callable (root context) → None or {"count": int, "reason": str, ...}:
            the zero eigenvalues the linearized closed loop must have by structure.
        internal_force_scale: the internal force the controller regulates is s (f₁ − f₂)·u₁₂
            of its two contacts' forces on the object, u₁₂ from contact 1 to 2 (Abdallah's
            f₁₂, Eq. 15: s = 1; Szewczyk's η, each contact's push: s = 1/2), for the run
            guard; None when it regulates none.
        internal_force_reference: its reference [N].
        saturation: output ports of per-joint saturation flags (1: the torque was clipped to
            the effort limit this tick), concatenated in the arm joints' order.
        external_force: output port of the known external force on the object in the world
            (size 3, [N]) for the consistency monitor, or None (no external force).
        unknown_force_directions: unit vectors (world) along which an unmeasured external force
            may act on the object (a frictionless wall's normal), for the consistency monitor.
        tick_systems: the sampled controller's systems whose periodic updates make one control
            tick (``drake-coop compare`` times them); empty for continuous controllers.
    """

    controller: object
    actuation: object = None
    joint_references_deg: dict = dc.field(default_factory=dict)
    interaction_force_reference: float | None = None
    desired_object_position: Callable | None = None
    extra_metrics: Callable | None = None
    extra_plots: Callable | None = None
    interaction_force_plot: bool = True
    stability_conditions: dict = dc.field(default_factory=dict)
    hold_time: float = 0.0
    structural_zeros: Callable | None = None
    internal_force_scale: float | None = None
    internal_force_reference: float | None = None
    saturation: list = dc.field(default_factory=list)
    external_force: object = None
    unknown_force_directions: list = dc.field(default_factory=list)
    tick_systems: list = dc.field(default_factory=list)


class ControllerSpec(abc.ABC):
    """One controller type. Subclass it in ``drake_coop/controllers/<name>.py`` and set ``SPEC``.

    Class attributes:
        name: the scenario file's ``controller.type``; equals the module name.
        config_type: the dataclass of the ``controller.<name>`` block (``validate(where)``).
        description: one line for ``drake-coop`` and the docs.
        per_arm: one arm's controller runs alone (``drake-coop control --arm``), True or False.
        runs_tick_safety: ``add`` takes ``AddRequest.tick_safety``, True or False.

    A ``runs_tick_safety`` spec's sampled compiled tick runs the safety layer in its own event
    (:mod:`drake_coop.systems.tick_safety`) and raises
    :class:`~drake_coop.systems.tick_safety.NotFused` where it cannot.

    A ``per_arm`` spec's arm controllers read only their own arm's state, contact force and
    references; its ``add`` takes ``AddRequest.driven_arms``.
    """

    name: ClassVar[str]
    config_type: ClassVar[type]
    description: ClassVar[str] = ""
    per_arm: ClassVar[bool] = False
    runs_tick_safety: ClassVar[bool] = False

    def default_config(self):
        """The configuration of an absent or empty block."""
        return self.config_type()

    def validate(self, config, where: str) -> None:
        """Raises ConfigError naming ``where`` and the field (default:
        ``config.validate(where)``)."""
        config.validate(where)

    def check_scenario(self, config, scenario: ScenarioLike, where: str) -> None:
        """Checks the combination of this controller with the scenario's settings (at load
        time, before any world is built); what it needs of the world itself is
        :meth:`check_world`."""
        if scenario.world.grasp.model == "rigid" and self.control_period(config) == 0.0:
            # the rigid grasp's force sensor reads the discrete plant's accelerations, which
            # depend on the actuation: a continuous controller closes an algebraic loop
            need = (
                f"{where}.control_period > 0"
                if hasattr(config, "control_period")
                else f"controller '{self.name}' is continuous"
            )
            raise ConfigError(
                f"world.grasp.model: 'rigid' needs a sampled controller ({need}): its grasp-force "
                "sensor reads the plant's accelerations, an algebraic loop with a continuous one"
            )

    def check_world(self, config, world, where: str) -> None:
        """Checks what this controller needs of the built world (``world``: its
        :class:`~drake_coop.plant.world.WorldHandles`) from its structure: contact kinds, the
        number of arms, joint names, the null space a task needs. Called by the runner before
        the controller is added; raises ConfigError with a one-line reason (default: none)."""
        return None

    def contact_preload(self, config) -> float:
        """The internal force an established grasp starts with under this controller [N]
        (``initial.contact_preload: null``); 0 by default."""
        return 0.0

    def control_period(self, config) -> float:
        """The controller's sample period [s] (0: continuous)."""
        return float(getattr(config, "control_period", 0.0))

    def continuous(self, config):
        """The continuous variant of ``config`` for linear analysis (a copy, period 0)."""
        out = copy.deepcopy(config)
        if hasattr(out, "control_period"):
            out.control_period = 0.0
        return out

    @abc.abstractmethod
    def add(self, request: AddRequest) -> ControllerSetup:
        """Adds the controller to ``request.builder``, connects it to the plant's actuation and
        the references it needs, and returns its :class:`ControllerSetup`."""


#: A shaped step is sampled this many times per time constant, up to SHAPED_STEP_SPAN of them
#: (where 1 − (1 + t/τ) e^(−t/τ) is within 1e-4 of 1); it holds its final value after that.
SHAPED_STEP_SAMPLES_PER_TAU = 20
SHAPED_STEP_SPAN = 12


def shaped_step(t, tau: float):
    """The unit step through a critically damped second-order prefilter of time constant
    ``tau`` [s]: s(t) = 1 − (1 + t/τ) e^(−t/τ) for t ≥ 0 (no overshoot, zero slope at t = 0,
    63 % at ≈ 2.15 τ). ``tau`` = 0: the step itself."""
    t = np.asarray(t, dtype=float)
    if tau <= 0.0:
        return np.where(t >= 0.0, 1.0, 0.0)
    x = np.maximum(t, 0.0) / tau
    return 1.0 - (1.0 + x) * np.exp(-x)


def shaped_step_source(builder, value, tau: float, name: str, start=0.0):
    """Adds a source going from ``start`` to ``value`` along :func:`shaped_step` (t, ``tau``)
    from t = 0 (a TrajectorySource over a first-order hold of the samples; ``tau`` = 0 or
    ``start`` = ``value``: a constant source) and returns its output port."""
    value = np.asarray(value, dtype=float)
    start = np.broadcast_to(np.asarray(start, dtype=float), value.shape)
    if tau <= 0.0 or np.array_equal(start, value):
        return constant_source(builder, value, name)
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    n = SHAPED_STEP_SAMPLES_PER_TAU * SHAPED_STEP_SPAN
    t = np.linspace(0.0, SHAPED_STEP_SPAN * tau, n + 1)
    samples = start[:, None] + np.outer(value - start, shaped_step(t, tau))
    samples[:, -1] = value  # exactly the final value from then on (held beyond the last knot)
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(t, samples)))
    src.set_name(name)
    return src.get_output_port()


def constant_source(builder, value, name: str):
    """Adds a named ConstantVectorSource of ``value`` and returns its output port."""
    from pydrake.systems.primitives import ConstantVectorSource

    src = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
    src.set_name(name)
    return src.get_output_port()
