"""Injected sensor faults: each kind is detected (or, for the harmless ones, ridden out) and
the run never applies a non-finite torque; the figures are those of
docs/guide/failure_behaviour.md."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from reliability_helpers import run_or_stop, scenario

from drake_coop.errors import SensorFault
from drake_coop.systems.fault_injector import FaultConfig, FaultInjector
from drake_coop.systems.sensor_validator import SensorValidator

#: A bias is flagged within this time of its onset (the issue: 0.5 s).
DETECTION_S = 0.5


def _faulty(name, fault, safety=""):
    return scenario(name, f"faults: [{fault}]\n" + (f"safety: {safety}\n" if safety else ""))


def _finite_torques(result_sig_dir):
    sig = np.load(result_sig_dir / "signals.npz")
    return bool(np.all(np.isfinite(sig["actuation"])))


@pytest.mark.slow
def test_bias_on_abdallah_is_detected_within_half_a_second(tmp_path):
    s = _faulty("abdallah_position_only", "{kind: bias, index: 0, value: 2.0, start_s: 0.5}")
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SensorFault) and result["status"] == "safety_stop"
    (fault,) = result["faults_detected"]
    assert fault["kind"] == "inconsistent" and 0.5 <= fault["time_s"] <= 0.5 + DETECTION_S
    assert result["stop"]["quantity"] == "grasp_force_residual_N"
    assert _finite_torques(tmp_path / "o")


@pytest.mark.slow
def test_undetected_bias_drifts_the_object_and_the_squeeze(tmp_path):
    # the consistency monitor off: what the bias does to the closed loop (the figures of
    # docs/guide/failure_behaviour.md)
    s = _faulty(
        "abdallah_position_only",
        "{kind: bias, index: 0, value: 2.0, start_s: 0.5}",
        "{consistency_monitor: false}",
    )
    result, stop = run_or_stop(s, tmp_path / "o")
    assert stop is None and result["faults_detected"] == []
    assert result["object_position_error_max_m"] > 2e-3  # 0.55 mm without the fault
    assert abs(result["interaction_force_final_N"] - 20.0) > 1.0


@pytest.mark.slow
def test_noise_of_one_newton_raises_no_false_alarm(tmp_path):
    # σ = 1 N on one force component (on all twelve of the two hands the residual reaches
    # 1.5-1.7 N: a documented false alarm at the default threshold)
    s = _faulty("abdallah_position_only", "{kind: noise, index: 0, sigma: 1.0, seed: 7}")
    result, stop = run_or_stop(s, tmp_path / "o")
    assert stop is None and result["faults_detected"] == []
    assert result["grasp_force_residual_max_N"] < 1.0
    assert result["object_position_error_max_m"] < 2e-3


@pytest.mark.parametrize("kind", ["nan", "inf"])
@pytest.mark.slow
def test_non_finite_sample_stops_at_once_and_never_reaches_the_torque(tmp_path, kind):
    s = _faulty("abdallah_position_only", f"{{kind: {kind}, index: 3, start_s: 0.5}}")
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SensorFault)
    assert result["stop"]["time_s"] == pytest.approx(0.5, abs=1e-9)
    assert result["stop"]["where"] == "port grasp_forces[3]"
    assert _finite_torques(tmp_path / "o")


@pytest.mark.slow
def test_short_nan_burst_is_held_and_the_run_completes(tmp_path):
    s = _faulty(
        "abdallah_position_only",
        "{kind: nan, index: 3, start_s: 0.5, end_s: 0.52}",
        "{on_sensor_fault: hold}",
    )
    result, stop = run_or_stop(s, tmp_path / "o")
    assert stop is None and result["status"] == "completed"
    (fault,) = result["faults_detected"]
    assert fault["kind"] == "non_finite" and fault["cleared_s"] == pytest.approx(0.52)
    assert "brake_s" not in fault
    assert result["interaction_force_final_N"] == pytest.approx(20.0, abs=0.5)


@pytest.mark.slow
def test_persistent_nan_with_hold_brakes_and_keeps_the_object(tmp_path):
    s = _faulty(
        "abdallah_position_only", "{kind: nan, index: 3, start_s: 0.5}", "{on_sensor_fault: hold}"
    )
    result, stop = run_or_stop(s, tmp_path / "o")
    assert stop is None
    (fault,) = result["faults_detected"]
    assert fault["brake_s"] == pytest.approx(0.5 + 0.05, abs=2e-3)  # 50 held ticks at 1 kHz
    assert result["interaction_force_final_N"] == pytest.approx(20.0, abs=1.0)
    assert result["object_position_error_max_m"] < 2e-3
    assert _finite_torques(tmp_path / "o")


@pytest.mark.slow
def test_frozen_sensor_is_found_stale(tmp_path):
    s = _faulty("abdallah_position_only", "{kind: stale, index: -1, start_s: 1.0}")
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SensorFault) and result["faults_detected"][0]["kind"] == "stale"
    # 20 identical ticks at 1 kHz after the fault begins, the stop at the end of that step
    assert 1.0 < result["stop"]["time_s"] <= 1.0 + 0.022


@pytest.mark.slow
def test_dropped_sensor_is_found_within_a_few_ticks(tmp_path):
    # all forces 0: the momentum check sees the missing weight first, the staleness after 20
    s = _faulty("abdallah_position_only", "{kind: dropout, index: -1, start_s: 1.0}")
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SensorFault)
    assert result["faults_detected"][0]["kind"] in ("inconsistent", "stale")
    assert 1.0 < result["stop"]["time_s"] <= 1.0 + 0.022


@pytest.mark.slow
def test_a_one_millisecond_spike_is_ridden_out(tmp_path):
    s = _faulty("abdallah_position_only", "{kind: spike, index: 0, value: 50.0, start_s: 1.0}")
    result, stop = run_or_stop(s, tmp_path / "o")
    assert stop is None and result["interaction_force_final_N"] == pytest.approx(20.0, abs=0.5)


@pytest.mark.slow
def test_bias_on_szewczyk_is_detected_from_the_force_balance(tmp_path):
    s = _faulty("szewczyk_transport", "{kind: bias, index: 1, value: 2.0, start_s: 1.0}")
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SensorFault)
    assert 1.0 <= result["faults_detected"][0]["time_s"] <= 1.0 + DETECTION_S


def test_fault_injector_applies_each_kind_in_its_window():
    faults = [
        FaultConfig(kind="bias", index=0, value=2.0, start_s=0.1, end_s=0.2),
        FaultConfig(kind="dropout", index=1, start_s=0.1),
        FaultConfig(kind="nan", index=2, start_s=0.3),
        FaultConfig(kind="noise", index=3, sigma=1.0, seed=1, start_s=0.0),
    ]
    inj = FaultInjector(5, faults, horizon_s=1.0)
    ctx = inj.CreateDefaultContext()
    inj.get_input_port_clean().FixValue(ctx, np.arange(5.0))
    out = inj.get_output_port_faulty()
    ctx.SetTime(0.05)
    y = out.Eval(ctx)
    assert y[0] == 0.0 and y[1] == 1.0 and y[2] == 2.0 and y[4] == 4.0 and y[3] != 3.0
    ctx.SetTime(0.15)
    y = out.Eval(ctx)
    assert y[0] == 2.0 and y[1] == 0.0 and y[2] == 2.0
    ctx.SetTime(0.35)
    y = out.Eval(ctx)
    assert y[0] == 0.0 and np.isnan(y[2])
    # the noise is a fixed, seeded sequence: the same value at the same time
    ctx.SetTime(0.0505)
    assert out.Eval(ctx)[3] == y_noise_at(inj, 0.05)


def y_noise_at(inj, t):
    ctx = inj.CreateDefaultContext()
    inj.get_input_port_clean().FixValue(ctx, np.arange(5.0))
    ctx.SetTime(t)
    return inj.get_output_port_faulty().Eval(ctx)[3]


def test_validator_holds_the_last_valid_sample_and_never_outputs_nan():
    val = SensorValidator(3, 0.01, policy="hold", hold_ticks=2, stale_ticks=100)
    sim = Simulator(val)
    ctx = sim.get_mutable_context()
    port = val.get_input_port_raw()
    port.FixValue(ctx, [1.0, 2.0, 3.0])
    sim.Initialize()
    sim.AdvanceTo(0.015)
    assert list(val.get_output_port_validated().Eval(ctx)) == [1.0, 2.0, 3.0]
    port.FixValue(ctx, [1.0, np.nan, 3.0])
    sim.AdvanceTo(0.035)
    assert list(val.get_output_port_validated().Eval(ctx)) == [1.0, 2.0, 3.0]
    assert val.mode == 1.0 and val.faults[0]["index"] == 1
    sim.AdvanceTo(0.06)  # more than hold_ticks bad ticks: the brake latches
    assert val.mode == 2.0 and "brake_s" in val.faults[0]


def test_the_old_faults_import_path_still_works_and_warns():
    import importlib

    import drake_coop.systems.faults as old
    from drake_coop.systems.safe_brake import SafeBrake

    with pytest.warns(DeprecationWarning, match="moved to drake_coop.systems.safe_brake.SafeBrake"):
        assert old.SafeBrake is SafeBrake
    with pytest.warns(DeprecationWarning):
        from drake_coop.systems.faults import FaultConfig  # noqa: F401
    with pytest.raises(AttributeError):
        old.NoSuchThing  # noqa: B018
    importlib.reload(old)
