"""The safety layer run as one compiled call per tick (``safety.in_tick``, issue 21): inside
the object-impedance tick, or in a CheckedGraspForces in front of another sampled controller,
against the separate systems (``in_tick: false``): the same logged numbers, guard peaks and
monitor samples, and the same stops at the same times, including a stop at the run's last
instant (checked after the last step, where no tick follows)."""

import importlib

import numpy as np
import pytest

from drake_coop.errors import SafetyStop, SensorFault
from drake_coop.runner import build, simulate
from drake_coop.runner.report import with_duration
from drake_coop.scenario import load_scenario
from drake_coop.systems.fault_injector import FaultConfig

#: abdallah_object_impedance_step: the 5 N push starts at 0.5 s; the guard's object excursion
#: at the end of a 0.799 s and a 0.8 s run (measured): a bound between them stops the 0.8 s
#: run at its very end.
STEP, PUSH_END_S = "abdallah_object_impedance_step", 0.8
EXCURSION_BELOW_END_M = 0.02314  # 0.023112 at 0.799 s, 0.023165 at 0.8 s

SIGNALS = ("t", "q_arms", "v_arms", "grasp_forces", "actuation", "torque_saturated")


def _run(scenario, in_tick):
    scenario.safety.in_tick = in_tick
    built = build(scenario)
    assert (built.safety.tick is not None) == in_tick
    try:
        return built, simulate(built, progress=False), None
    except SafetyStop as err:
        return built, err.signals, err


def _both(scenario_of):
    return [_run(scenario_of(), in_tick) for in_tick in (False, True)]


def _assert_same_signals(a, b):
    for key in SIGNALS:
        np.testing.assert_array_equal(b[key], a[key], err_msg=key)
    assert b["sim_time_s"] == a["sim_time_s"]


@pytest.mark.parametrize(
    "name, duration",
    [
        (STEP, 0.7),  # the push: a known external force into the monitor
        ("panda_full_pose_transport", 0.6),  # the guard follows a moving desired position
        ("szewczyk_transport", 1.0),  # CheckedGraspForces: 5 ms ticks, 1 ms steps
    ],
)
def test_one_call_gives_the_separate_systems_numbers(name, duration):
    (b0, s0, e0), (b1, s1, e1) = _both(lambda: with_duration(load_scenario(name), duration))
    assert e0 is None and e1 is None
    _assert_same_signals(s0, s1)
    assert b1.safety.guard.peaks == b0.safety.guard.peaks
    assert b1.safety.monitor.history == b0.safety.monitor.history
    assert len(b1.safety.monitor.history) > 10


def _stopped(scenario_of, kind):
    (b0, s0, e0), (b1, s1, e1) = _both(scenario_of)
    assert isinstance(e0, kind) and type(e1) is type(e0)
    assert (e1.quantity, e1.time_s, e1.value, e1.bound) == (
        e0.quantity,
        e0.time_s,
        e0.value,
        e0.bound,
    )
    assert str(e1) == str(e0)
    _assert_same_signals(s0, s1)
    return e1


def test_a_guard_stop_comes_at_the_same_tick():
    def scenario():
        s = with_duration(load_scenario(STEP), 1.0)
        s.safety.max_object_excursion_m = 0.01
        return s

    stop = _stopped(scenario, SafetyStop)
    assert stop.quantity == "object_excursion_m" and 0.5 < stop.time_s < 1.0


def test_a_stop_at_the_last_instant_is_seen_too():
    def scenario():
        s = with_duration(load_scenario(STEP), PUSH_END_S)
        s.safety.max_object_excursion_m = EXCURSION_BELOW_END_M
        return s

    stop = _stopped(scenario, SafetyStop)
    assert stop.time_s == pytest.approx(PUSH_END_S)


def test_a_stop_between_the_arms_ticks_comes_at_the_same_tick():
    # szewczyk_transport_unstable: the distributed controller, checked by CheckedGraspForces
    stop = _stopped(lambda: load_scenario("szewczyk_transport_unstable"), SafetyStop)
    assert stop.quantity == "contact_tension_N" and stop.time_s == pytest.approx(1.13)


def test_a_consistency_stop_comes_at_the_same_sample():
    def scenario():
        s = with_duration(load_scenario("abdallah_position_only"), 0.5)
        s.safety.consistency_threshold_N = 1e-4  # below the fault-free residual
        return s

    stop = _stopped(scenario, SensorFault)
    assert stop.quantity == "grasp_force_residual_N"


@pytest.mark.parametrize(
    "change",
    [
        lambda s: setattr(s.safety, "in_tick", False),
        lambda s: setattr(s.safety, "check_every_step", True),
        lambda s: setattr(s.safety, "on_sensor_fault", "hold"),
        lambda s: s.faults.append(FaultConfig(kind="bias", value=1.0, start_s=0.1)),
    ],
    ids=["in_tick false", "check_every_step", "hold", "faults"],
)
def test_what_the_tick_cannot_run_keeps_the_separate_systems(change):
    scenario = load_scenario("abdallah_position_only")
    change(scenario)
    built = build(scenario)
    assert built.safety.tick is None
    names = {s.get_name() for s in built.diagram.GetSystems()}
    assert {"grasp_force_validator", "run_guard", "force_consistency_monitor"} <= names


@pytest.mark.parametrize(
    "name, runner",
    [
        ("abdallah_position_only", "object_impedance_tick"),
        ("szewczyk_transport", "checked_grasp_forces"),
        ("panda_distributed_transport", "checked_grasp_forces"),
    ],
)
def test_one_system_replaces_the_separate_systems(name, runner):
    built = build(load_scenario(name))
    names = {s.get_name() for s in built.diagram.GetSystems()}
    assert built.safety.tick.get_name() == runner
    assert not names & {"grasp_force_validator", "run_guard", "force_consistency_monitor"}


def test_finger_grasps_keep_the_separate_systems():
    # the finger contact sensor has no compiled bushing model
    built = build(load_scenario("fingers_position_only"))
    assert built.safety.tick is None


def test_a_controller_without_its_compiled_tick_keeps_the_separate_systems(monkeypatch):
    # the controller falls back to its composable systems (as with DRAKE_COOP_FAST=0): the
    # runner builds the separate safety systems instead
    module = importlib.import_module("drake_coop.systems.object_impedance")
    monkeypatch.setattr(module, "fast_available", lambda: False)
    built = build(load_scenario("abdallah_position_only"))
    names = {s.get_name() for s in built.diagram.GetSystems()}
    assert built.safety.tick is None
    assert "object_impedance_tick" not in names and "run_guard" in names
