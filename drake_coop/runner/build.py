"""Builds a scenario's diagram: world, grasp force sensor, controller (through its spec),
disturbance, signal loggers and the optional Meshcat visualizer."""

from __future__ import annotations

import dataclasses as dc
from typing import Any

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from drake_coop import viz
from drake_coop.controllers.spec import AddRequest, ControllerSetup
from drake_coop.plant import (
    WorldHandles,
    add_abdallah_world,
    add_arm_state_selector,
    add_planar_cell,
)
from drake_coop.scenario import Scenario
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor

__all__ = ["Built", "build"]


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


def build(scenario: Scenario, *, meshcat=None, loggers: bool = True) -> Built:
    """Builds the scenario's diagram (world, force sensor, controller, loggers, optional Meshcat).

    ``loggers=False`` leaves out the signal loggers and measurement-only systems (linear
    analysis: every system must then convert to AutoDiffXd).
    """
    builder = DiagramBuilder()
    w = scenario.world
    if w.model_set == "abdallah":
        q0 = np.deg2rad(scenario.initial.q_deg) if scenario.initial.q_deg else None
        handles = add_abdallah_world(
            builder,
            grasp=w.grasp,
            object_joint=w.object_joint,
            q0=q0,
            object_offset=w.object_offset,
        )
    else:
        contact = scenario.task.kind == "contact"
        handles = add_planar_cell(
            builder,
            object=w.object,
            grasp=w.grasp,
            object_pose=scenario.initial.object_pose,
            initial_squeeze=scenario.initial.contact_preload,
            wall_contact=contact,
            elbows=tuple(scenario.initial.elbows),
            wall_stiffness=scenario.task.wall_stiffness,
            wall_dissipation=scenario.task.wall_dissipation,
        )
    sensor = add_grasp_force_sensor(builder, handles)
    selector = add_arm_state_selector(builder, handles)
    ctrl = scenario.controller
    setup = ctrl.spec.add(
        AddRequest(
            builder=builder,
            world=handles,
            sensor=sensor,
            arm_state_port=selector.get_output_port(),
            config=ctrl.config,
            scenario=scenario,
        )
    )
    if scenario.disturbance.enabled:
        from drake_coop.systems.disturbance import ObjectWrenchDisturbance

        dist = builder.AddSystem(
            ObjectWrenchDisturbance(
                handles.object_body, scenario.disturbance.wrench, scenario.disturbance.start_time
            )
        )
        dist.set_name("object_disturbance")
        builder.Connect(
            dist.get_output_port_applied_spatial_force(),
            handles.plant.get_applied_spatial_force_input_port(),
        )
    period = scenario.simulation.log_period
    logs: dict[str, Any] = {}
    if loggers:
        logs["state"] = LogVectorOutput(handles.plant.get_state_output_port(), builder, period)
        logs["grasp_forces"] = LogVectorOutput(
            sensor.get_output_port_grasp_forces(), builder, period
        )
    if loggers and w.model_set == "planar_cell" and scenario.task.kind == "contact":
        from drake_coop.systems.disturbance import ContactForceReader

        reader = builder.AddSystem(ContactForceReader(handles.plant, handles.object_body))
        reader.set_name("wall_force_reader")
        builder.Connect(
            handles.plant.get_contact_results_output_port(), reader.get_input_port_contact_results()
        )
        logs["wall_force"] = LogVectorOutput(
            reader.get_output_port_contact_force(), builder, period
        )
    if meshcat is not None:
        viz.set_scene(meshcat, handles.model_set)
        viz.add_visualizer(builder, handles.scene_graph, meshcat, scenario.visualization.frame_rate)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "scenario")
    return Built(scenario, diagram, handles, sensor, setup, logs, meshcat)
