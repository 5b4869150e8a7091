"""The whole scenario file (:class:`Scenario`): its blocks and the checks across them."""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclasses'
# types.

import dataclasses as dc

from drake_coop._bounds import check_bounds
from drake_coop.scenario.blocks import (
    ControllerConfig,
    CriterionConfig,
    DisturbanceConfig,
    InitialConfig,
    PlanarTaskConfig,
    SafetyConfig,
    SimulationConfig,
    VisualizationConfig,
)
from drake_coop.scenario.world import WorldConfig
from drake_coop.systems.fault_injector import FaultConfig

__all__ = [
    "Scenario",
]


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
