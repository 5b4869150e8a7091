"""Shared fixture of the plant tests: the Abdallah world with its grasp force sensor."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_coop.plant import add_abdallah_world
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor


@dc.dataclass
class SensedWorld:
    handles: object  # WorldHandles
    sensor: object
    context: object  # the diagram's root context
    plant_context: object

    def forces(self) -> np.ndarray:
        """The sensor's grasp_forces output at the current context."""
        return self.sensor.get_output_port_grasp_forces().Eval(
            self.sensor.GetMyContextFromRoot(self.context)
        )


@pytest.fixture
def bushing_world() -> SensedWorld:
    """Default Abdallah world (bushing grasps) + sensor, built, zero actuation fixed."""
    builder = DiagramBuilder()
    h = add_abdallah_world(builder)
    sensor = add_grasp_force_sensor(builder, h)
    ctx = builder.Build().CreateDefaultContext()
    pc = h.plant.GetMyContextFromRoot(ctx)
    h.plant.get_actuation_input_port().FixValue(pc, np.zeros(h.num_arm_dofs))
    return SensedWorld(h, sensor, ctx, pc)
