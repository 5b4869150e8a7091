"""ForceConsistencyMonitor with ``start_s`` later than its window (drop into tests/reliability/):
the residual counts only from ``start_s`` on, even though the window is full long before; a
constant force bias is then flagged at the first sample at or after ``start_s`` with the
bias's size, and nothing before it enters ``history`` or ``residual_max_N``.

The shipped defaults have start_s = window_s = 0.2 s, where "window full" and "after start"
happen at the same tick. Here the monitor runs on its own (Abdallah's world, arms at rest:
v̂ = 0), fed forces that balance the object's weight plus a constant bias, so the residual is
the bias exactly: r = (1/T) ∫ (Σ f + m g) dt = bias.
"""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_coop.plant import add_abdallah_world
from drake_coop.systems.consistency_monitor import ForceConsistencyMonitor

PERIOD_S, WINDOW_S, START_S = 0.005, 0.05, 0.3
THRESHOLD_N = 1.5
BIAS_N = np.array([2.0, 0.0, -0.5])  # summed over the contacts; |x| above the threshold
#: Residual of consistent forces [N] (sums of the weight over a window: rounding only).
RESIDUAL_TOL_N = 1e-9
#: Sample times are multiples of PERIOD_S [s].
TIME_TOL_S = 1e-9


@pytest.fixture(scope="module")
def world():
    return add_abdallah_world(DiagramBuilder())


def _forces(world, bias):
    """Stacked grasp forces (f, t per hand) that hold the object's weight, plus ``bias`` on
    the first hand's force."""
    plant = world.plant
    ctx = plant.CreateDefaultContext()
    m = world.object_body.CalcSpatialInertiaInBodyFrame(ctx).get_mass()
    g = np.asarray(plant.gravity_field().gravity_vector(), float)
    dims = [c.dim for c in world.contacts]
    f = np.zeros(sum(dims))
    rows = np.cumsum([0] + dims)[:-1]
    for r in rows:
        f[r : r + 3] = -m * g / len(dims)
    f[rows[0] : rows[0] + 3] += bias
    return f


def _run(world, bias, *, start_s=START_S, until=0.5, policy="report"):
    mon = ForceConsistencyMonitor(
        world,
        period=PERIOD_S,
        window_s=WINDOW_S,
        threshold_N=THRESHOLD_N,
        policy=policy,
        start_s=start_s,
    )
    sim = Simulator(mon)
    ctx = sim.get_mutable_context()
    mon.get_input_port_grasp_forces().FixValue(ctx, _forces(world, bias))
    mon.get_input_port_arm_state().FixValue(ctx, np.zeros(2 * len(world.arm_position_indices)))
    sim.Initialize()
    sim.AdvanceTo(until)
    return mon


def test_consistent_forces_give_a_zero_residual(world):
    mon = _run(world, np.zeros(3))
    assert mon.faults == [] and mon.stop is None
    assert mon.residual_max_N == pytest.approx(0.0, abs=RESIDUAL_TOL_N)


def test_residual_counts_from_start_not_from_a_full_window(world):
    assert START_S > WINDOW_S + PERIOD_S  # the case under test
    mon = _run(world, BIAS_N)
    (fault,) = mon.faults
    assert fault["kind"] == "inconsistent" and fault["axis"] == "x"
    assert fault["time_s"] == pytest.approx(START_S, abs=TIME_TOL_S)
    assert fault["residual_N"] == pytest.approx(np.abs(BIAS_N).max(), abs=RESIDUAL_TOL_N)
    times = [t for t, _ in mon.history]
    assert min(times) == pytest.approx(START_S, abs=TIME_TOL_S)
    assert all(t >= START_S - TIME_TOL_S for t in times)
    assert mon.residual_max_N == pytest.approx(np.abs(BIAS_N).max(), abs=RESIDUAL_TOL_N)


def test_nothing_is_flagged_before_start(world):
    mon = _run(world, BIAS_N, until=START_S - 0.5 * PERIOD_S)
    assert mon.faults == [] and mon.history == [] and mon.residual_max_N == 0.0


def test_stop_policy_stops_at_start(world):
    mon = _run(world, BIAS_N, policy="stop")
    assert mon.stop is not None and mon.stop.quantity == "grasp_force_residual_N"
    assert mon.stop.time_s == pytest.approx(START_S, abs=TIME_TOL_S)
    assert mon.stop.bound == THRESHOLD_N


def test_with_an_early_start_the_window_decides(world):
    # start before the window is full: the first residual is the one of the first full window
    # (m = window / period samples precede it)
    mon = _run(world, BIAS_N, start_s=0.0, until=0.2)
    first = mon.faults[0]["time_s"]
    assert first == pytest.approx(WINDOW_S, abs=TIME_TOL_S)
    # no residual of a partial window is recorded either
    assert mon.history[0][0] == pytest.approx(WINDOW_S, abs=TIME_TOL_S)
    assert all(r == pytest.approx(np.abs(BIAS_N).max(), abs=RESIDUAL_TOL_N) for _, r in mon.history)
