"""SensorValidator on its own (drop into tests/reliability/): a continuous controller's validator
(period 0, checked after every simulator step) never passes a non-finite sample and stops on
it; a sampled validator calls a signal stale after exactly ``stale_ticks`` bit-identical
repeats, not one tick earlier or later (module docstring of drake_coop.systems.faults).

Tick convention (validator_step): a sample equal to the previous tick's counts one repeat; the
stale fault is raised at the tick where the repeats reach ``stale_ticks``. A constant signal
from t = 0 (the first tick has no previous sample) is therefore stale at tick ``stale_ticks``.
"""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_coop.errors import SensorFault
from drake_coop.systems.sensor_validator import SensorValidator

#: Sampled validator tick [s].
PERIOD_S = 0.01
#: Tick times are compared to this [s] (they are multiples of PERIOD_S in floating point).
TIME_TOL_S = 1e-9
#: Validator modes (the ``mode`` port; the module's MODE_* constants).
MODE_OK, MODE_HOLD, MODE_STOPPED = 0.0, 1.0, 3.0

CLEAN = [1.0, 2.0, 3.0]


def _sim(val, raw):
    sim = Simulator(val)
    ctx = sim.get_mutable_context()
    val.get_input_port_raw().FixValue(ctx, raw)
    return sim, ctx


# ------------------------------------------------------------- continuous (period 0) validator


@pytest.mark.parametrize(
    "bad",
    [np.nan, np.inf, -np.inf],
)
def test_continuous_validator_never_passes_a_non_finite_sample_and_stops(bad):
    val = SensorValidator(3, 0.0, policy="stop", stale_ticks=1000)
    sim, ctx = _sim(val, CLEAN)
    sim.Initialize()
    sim.AdvanceTo(0.01)
    out = val.get_output_port_validated()
    assert list(out.Eval(ctx)) == CLEAN and val.stop is None and val.mode == MODE_OK
    val.get_input_port_raw().FixValue(ctx, [1.0, bad, 3.0])
    # read between steps (what a continuous controller does inside the next step): the last
    # valid sample, never the non-finite one
    assert list(out.Eval(ctx)) == CLEAN
    sim.AdvanceTo(0.02)  # the per-step check records the fault and ends the run
    assert isinstance(val.stop, SensorFault)
    assert val.stop.where == "port grasp_forces[1]"
    assert val.stop.quantity == "grasp_forces_non_finite"
    (fault,) = val.faults
    assert fault["kind"] == "non_finite" and fault["index"] == 1
    assert val.get_output_port_mode().Eval(ctx)[0] == MODE_STOPPED
    assert list(out.Eval(ctx)) == CLEAN


def test_continuous_validator_flags_a_non_finite_sample_at_initialization():
    val = SensorValidator(3, 0.0, policy="stop")
    sim, ctx = _sim(val, [np.nan, 2.0, 3.0])
    sim.Initialize()
    assert isinstance(val.stop, SensorFault)
    assert val.stop.time_s == pytest.approx(0.0, abs=TIME_TOL_S)
    assert val.faults[0]["index"] == 0
    assert np.all(np.isfinite(val.get_output_port_validated().Eval(ctx)))


def test_continuous_validator_with_hold_keeps_the_last_valid_sample():
    val = SensorValidator(3, 0.0, policy="hold", hold_ticks=1000, stale_ticks=1000)
    sim, ctx = _sim(val, CLEAN)
    sim.Initialize()
    sim.AdvanceTo(0.01)
    val.get_input_port_raw().FixValue(ctx, [1.0, 2.0, np.nan])
    sim.AdvanceTo(0.02)
    assert val.stop is None and val.mode == MODE_HOLD
    assert val.faults[0]["kind"] == "non_finite" and val.faults[0]["index"] == 2
    assert list(val.get_output_port_validated().Eval(ctx)) == CLEAN
    val.get_input_port_raw().FixValue(ctx, [4.0, 5.0, 6.0])  # the sensor recovers
    sim.AdvanceTo(0.03)
    assert val.mode == MODE_OK and "cleared_s" in val.faults[0]
    assert list(val.get_output_port_validated().Eval(ctx)) == [4.0, 5.0, 6.0]


# ---------------------------------------------------------------- stale at the exact tick count


@pytest.mark.parametrize("stale_ticks", [1, 3, 20])
def test_constant_signal_is_stale_at_exactly_stale_ticks_repeats(stale_ticks):
    val = SensorValidator(3, PERIOD_S, policy="hold", hold_ticks=1000, stale_ticks=stale_ticks)
    sim, ctx = _sim(val, CLEAN)
    sim.Initialize()
    # ticks 0 .. stale_ticks - 1: at most stale_ticks - 1 repeats, not stale
    sim.AdvanceTo((stale_ticks - 0.5) * PERIOD_S)
    assert val.faults == [] and val.mode == MODE_OK
    # tick stale_ticks: the stale_ticks-th repeat
    sim.AdvanceTo((stale_ticks + 0.5) * PERIOD_S)
    (fault,) = val.faults
    assert fault["kind"] == "stale" and fault["index"] == -1
    assert fault["time_s"] == pytest.approx(stale_ticks * PERIOD_S, abs=TIME_TOL_S)
    assert val.mode == MODE_HOLD


@pytest.mark.parametrize("stale_ticks", [2, 3, 20])
def test_signal_that_changes_after_one_fewer_repeat_is_never_stale(stale_ticks):
    # the value is held for stale_ticks - 1 repeats (stale_ticks ticks), then changes
    val = SensorValidator(3, PERIOD_S, policy="stop", stale_ticks=stale_ticks)
    sim, ctx = _sim(val, CLEAN)
    sim.Initialize()
    port = val.get_input_port_raw()
    for k in range(1, 4 * stale_ticks + 1):
        if k % stale_ticks == 0:
            port.FixValue(ctx, np.array(CLEAN) + k)  # read by tick k
        sim.AdvanceTo((k + 0.5) * PERIOD_S)
    assert val.faults == [] and val.stop is None and val.mode == MODE_OK


def test_stale_stop_names_the_tick_count():
    val = SensorValidator(3, PERIOD_S, policy="stop", stale_ticks=4)
    sim, ctx = _sim(val, CLEAN)
    sim.Initialize()
    sim.AdvanceTo(10 * PERIOD_S)  # the stop ends the run at tick 4
    assert isinstance(val.stop, SensorFault)
    assert val.stop.quantity == "grasp_forces_stale"
    assert val.stop.time_s == pytest.approx(4 * PERIOD_S, abs=TIME_TOL_S)
    assert "unchanged for 4 ticks" in str(val.stop)
