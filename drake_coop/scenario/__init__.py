"""Scenario files (``diagrams/*.yaml``): a validated dataclass tree loaded with Drake's YAML.

A scenario names the world (model set, object, grasp model), the initial configuration, the
controller and its gains, the task, the duration and the integrator. Files are read with
``pydrake.common.yaml.yaml_load_typed``; before that, a schema pass rejects unknown keys and
wrong types with the file, the dotted key and the reason, and after it every value is range
checked the same way (:class:`drake_coop.errors.ScenarioError`).

The package: :mod:`~drake_coop.scenario.world` (the ``world:`` block),
:mod:`~drake_coop.scenario.blocks` (the other blocks), :mod:`~drake_coop.scenario.document`
(:class:`Scenario`, the checks across blocks), :mod:`~drake_coop.scenario.load` (reading,
writing, listing). Everything is imported from ``drake_coop.scenario``.
"""

from drake_coop.scenario._checks import FINGER_OBJECT_NAMES, FIXED_STEP_INTEGRATORS, INTEGRATORS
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
from drake_coop.scenario.document import Scenario
from drake_coop.scenario.load import (
    dump_scenario,
    list_scenarios,
    load_scenario,
    load_scenario_text,
)
from drake_coop.scenario.world import WorldConfig
from drake_coop.systems.fault_injector import FaultConfig

__all__ = [
    "ControllerConfig",
    "CriterionConfig",
    "DisturbanceConfig",
    "FINGER_OBJECT_NAMES",
    "FIXED_STEP_INTEGRATORS",
    "FaultConfig",
    "INTEGRATORS",
    "InitialConfig",
    "PlanarTaskConfig",
    "SafetyConfig",
    "Scenario",
    "SimulationConfig",
    "VisualizationConfig",
    "WorldConfig",
    "dump_scenario",
    "list_scenarios",
    "load_scenario",
    "load_scenario_text",
]
