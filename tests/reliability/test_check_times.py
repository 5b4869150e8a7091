"""When the run guard and the consistency monitor check a run (issue 21: no Python between
control ticks). A sampled controller's run is checked at each tick time, on the state that
tick reads; ``safety.check_every_step: true`` restores a check after every simulator step.
Both see the same stops, the tick-time one at most one control period minus one step later.
(The separate systems, ``safety.in_tick: false``, counted here; the one-call checks give the
same times, ``test_fused_tick.py``.)"""

import pytest

from drake_coop.errors import SafetyStop
from drake_coop.runner import build, simulate
from drake_coop.runner.build import Safety
from drake_coop.runner.report import with_duration
from drake_coop.scenario import load_scenario

#: szewczyk_transport: 5 ms control period, 1 ms simulator steps.
PERIOD_S, STEP_S = 0.005, 0.001


def _counting_guard(built):
    calls = []
    check = built.safety.guard.check

    def counted(root_context):
        calls.append(root_context.get_time())
        return check(root_context)

    built.safety.guard.check = counted
    return calls


@pytest.mark.slow
@pytest.mark.parametrize("every_step", [False, True])
def test_the_guard_runs_at_each_tick_or_after_every_step(every_step):
    scenario = with_duration(load_scenario("szewczyk_transport"), 0.1)
    scenario.safety.check_every_step = every_step
    scenario.safety.in_tick = False  # the separate guard, whose calls are counted
    built = build(scenario)
    assert built.safety.check_period_s == (0.0 if every_step else PERIOD_S)
    calls = _counting_guard(built)
    simulate(built, progress=False)
    if every_step:
        assert len(calls) == round(0.1 / STEP_S)
        return
    # every tick time after the start, up to the end of the run (the guard checks the
    # initial state at the initialization too)
    ticks = [round(t / PERIOD_S, 6) for t in calls]
    assert ticks == list(range(1, round(0.1 / PERIOD_S) + 1))


@pytest.mark.slow
def test_both_check_times_stop_the_unstable_loop_on_the_same_quantity():
    stops = {}
    for every_step in (True, False):
        scenario = load_scenario("szewczyk_transport_unstable")
        scenario.safety.check_every_step = every_step
        scenario.safety.in_tick = False
        with pytest.raises(SafetyStop) as err:
            simulate(build(scenario), progress=False)
        stops[every_step] = err.value
    per_step, at_ticks = stops[True], stops[False]
    assert per_step.quantity == at_ticks.quantity == "contact_tension_N"
    assert 0.0 <= at_ticks.time_s - per_step.time_s <= PERIOD_S - STEP_S + 1e-9
    assert round(at_ticks.time_s / PERIOD_S, 6).is_integer()


@pytest.mark.slow
def test_a_continuous_controller_is_checked_after_every_step():
    built = build(with_duration(load_scenario("hold_posture"), 0.1))
    assert built.safety.check_period_s == 0.0


def test_check_times_are_the_tick_times_and_start_over_when_time_goes_back():
    s = Safety(check_period_s=0.005)
    times = [0.001 * k for k in range(1, 13)]
    due = [t for t in times if s.due(t)]
    assert due == pytest.approx([0.005, 0.010])
    assert not s.due(0.002)  # a reset (a new run, a live session's restart)...
    assert not s.due(0.003) and s.due(0.005)  # ...checks at the next tick
    assert not s.due(0.005)  # once per tick time
    assert all(Safety().due(t) for t in times)  # period 0: every step
