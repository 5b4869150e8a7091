"""A run that diverges is reported as "diverged" (drop into tests/reliability/; uses
reliability_helpers.py):

* with its signals readable (metrics computed up to the divergence), both through
  :func:`drake_coop.runner.run` (metrics.json, the SafetyStop's ``result``) and through
  :func:`drake_coop.runner.report.evaluate` (a sweep point's row) — the existing divergence test
  (test_divergence_and_saturation.py) diverges gradually, its last samples are too large for
  the metrics (the contact points coincide in floating point), so it only reaches the
  no-signals branch;
* when the plant state is still finite but the true grasp forces are not (the sensor
  overflowed first), the stop names ``grasp_forces`` and its first non-finite entry, not the
  sensor fault that noticed it.

The divergence: a 1e308 N·m torque step on the object at 0.05 s makes the plant's state
non-finite within one step (Drake's own finiteness check), so every logged sample before it
is an ordinary one.
"""

import numpy as np
import pytest
from reliability_helpers import metrics, run_or_stop, scenario

from drake_coop.errors import DivergenceError, SafetyStop, SensorFault
from drake_coop.runner import build
from drake_coop.runner.report import evaluate

#: The step on the object [s] and the run's length [s].
KICK_S = 0.05
DURATION_S = 0.1
#: The run stops within one plant step (1 ms) of the kick [s].
STOP_WITHIN_S = 0.002
#: A huge but finite torque [N·m]: the object's angular acceleration overflows in one step.
#: A scenario file may not hold it (drake_coop/_bounds.py refuses |v| > 1e12 at load), so it is
#: set on the loaded scenario, as a Python user could.
KICK_NM = 1.0e308
KICK = "disturbance: {enabled: true, start_time: 0.05, wrench: [0, 0, 0, 1.0, 1.0, 0]}\n"
#: An object velocity whose grasp damping force overflows while the state stays finite [m/s].
OVERFLOW_SPEED = 1.0e307


def _kicked():
    s = scenario("abdallah_position_only", KICK)
    s.disturbance.wrench = [0.0, 0.0, 0.0, KICK_NM, KICK_NM, 0.0]
    return s


def _check_diverged_with_metrics(result):
    assert result["status"] == "diverged"
    assert result["stop"]["status"] == "diverged" and result["stop"]["kind"] == "DivergenceError"
    assert KICK_S <= result["stop"]["time_s"] <= KICK_S + STOP_WITHIN_S
    # the signals were read: the metrics are there and finite
    assert np.isfinite(result["object_position_error_max_m"])
    assert np.isfinite(result["interaction_force_final_N"])
    assert result["sim_time_s"] == pytest.approx(result["stop"]["time_s"], abs=STOP_WITHIN_S)


def test_diverged_run_with_signals_writes_status_diverged(tmp_path):
    result, stop = run_or_stop(_kicked(), tmp_path / "o", duration=DURATION_S)
    assert isinstance(stop, DivergenceError)
    _check_diverged_with_metrics(result)
    written = metrics(tmp_path / "o")
    _check_diverged_with_metrics(written)
    assert (tmp_path / "o" / "signals.npz").exists()


def test_diverged_sweep_point_with_signals_has_status_diverged():
    result = evaluate(_kicked(), duration=DURATION_S)
    _check_diverged_with_metrics(result)


# -------------------------------------------- non-finite true forces with a finite plant state


@pytest.fixture(scope="module")
def built():
    return build(scenario("abdallah_position_only"))


def _root_context(built, object_speed=0.0, nan_state=False):
    ctx = built.diagram.CreateDefaultContext()
    plant = built.handles.plant
    pc = plant.GetMyMutableContextFromRoot(ctx)
    v = np.zeros(plant.num_velocities(built.handles.object_instance))
    v[3] = object_speed  # the object's floating joint: (angular, translational) velocity
    plant.SetVelocities(pc, built.handles.object_instance, v)
    if nan_state:  # (SetPositions refuses NaN: write the state vector itself)
        i = int(built.handles.arm_position_indices[2])
        if pc.num_continuous_states():
            pc.get_mutable_continuous_state_vector().SetAtIndex(i, np.nan)
        else:
            pc.get_mutable_discrete_state(0).SetAtIndex(i, np.nan)
    return ctx


def _as_divergence(built, ctx, failure):
    from drake_coop.runner.simulate import as_divergence

    with np.errstate(all="ignore"):  # the overflowing sensor (numpy path without numba)
        return as_divergence(built, ctx, failure, "abdallah_position_only")


def _sensor_fault():
    return SensorFault(
        "sensor fault: input 'grasp_forces' component 0 is not finite at t = 0.0000 s",
        quantity="grasp_forces_non_finite",
        time_s=0.0,
        where="port grasp_forces[0]",
    )


def test_non_finite_true_forces_with_a_finite_state_are_a_divergence(built):
    ctx = _root_context(built, object_speed=OVERFLOW_SPEED)
    plant = built.handles.plant
    assert np.all(np.isfinite(plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(ctx))))
    with np.errstate(all="ignore"):
        f = built.sensor.get_output_port_grasp_forces().Eval(built.sensor.GetMyContextFromRoot(ctx))
    first = int(np.nonzero(~np.isfinite(f))[0][0])
    err = _as_divergence(built, ctx, _sensor_fault())
    assert isinstance(err, DivergenceError) and err.status == "diverged"
    assert err.record()["status"] == "diverged"
    assert err.quantity == "grasp_forces" and err.where == f"entry {first}"
    assert "true grasp forces is not finite" in str(err)
    assert "first noticed as: sensor fault" in str(err)


def test_non_finite_state_is_named_as_the_plant_state(built):
    ctx = _root_context(built, nan_state=True)
    err = _as_divergence(built, ctx, _sensor_fault())
    assert isinstance(err, DivergenceError) and err.quantity == "plant_state"
    plant = built.handles.plant
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(ctx))
    assert err.where == f"entry {int(np.nonzero(~np.isfinite(x))[0][0])}"


def test_a_sensor_fault_of_a_finite_loop_stays_a_safety_stop(built):
    fault = _sensor_fault()
    err = _as_divergence(built, _root_context(built), fault)
    assert err is fault and isinstance(err, SafetyStop) and err.status == "safety_stop"
