"""The run's logs (issue 21: no Python call per log sample where none is needed): the bushing
sensor's grasp forces, computed after the run from the state log (``StateFunctionLog``),
equal a VectorLogSink on the sensor's output in the same run bit for bit; the sensors whose
output is not a function of the state alone keep a logger."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, VectorLogSink

from drake_coop.plant import add_abdallah_world
from drake_coop.runner import build
from drake_coop.runner.build import StateFunctionLog, run_loggers
from drake_coop.runner.report import with_duration
from drake_coop.scenario import load_scenario
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor

LOG_PERIOD_S = 0.002


def test_forces_from_the_state_log_equal_a_logger_of_the_sensor():
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    logs = run_loggers(builder, world, sensor, LOG_PERIOD_S)
    assert isinstance(logs["grasp_forces"], StateFunctionLog)
    reference = LogVectorOutput(sensor.get_output_port_grasp_forces(), builder, LOG_PERIOD_S)
    # a torque that moves the hands against the object: forces far from their start values
    torque = np.linspace(-3.0, 3.0, world.plant.num_actuated_dofs())
    source = builder.AddSystem(ConstantVectorSource(torque))
    builder.Connect(source.get_output_port(), world.plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.2)
    root = simulator.get_context()
    want = reference.FindLog(root)
    got = logs["grasp_forces"].FindLog(root)
    np.testing.assert_array_equal(got.sample_times(), want.sample_times())
    np.testing.assert_array_equal(got.data(), want.data())
    assert np.ptp(want.data(), axis=1).max() > 1.0  # [N]: the forces did change


def test_a_non_finite_state_gives_non_finite_forces_from_there():
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    state = LogVectorOutput(world.plant.get_state_output_port(), builder, LOG_PERIOD_S)
    log = StateFunctionLog(sensor, state)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    x = world.plant.GetPositionsAndVelocities(world.plant.GetMyContextFromRoot(context))
    for t, bad in ((0.0, False), (0.002, True), (0.004, False)):
        y = x.copy()
        if bad:
            y[0] = np.nan
        state.FindMutableLog(context).AddData(t, y)
    data = log.FindLog(context).data()
    assert np.all(np.isfinite(data[:, 0])) and np.all(np.isnan(data[:, 1:]))


def test_a_finger_run_keeps_a_logger_of_its_contact_sensor():
    built = build(with_duration(load_scenario("fingers_position_only"), 0.01))
    assert isinstance(built.loggers["grasp_forces"], VectorLogSink)
