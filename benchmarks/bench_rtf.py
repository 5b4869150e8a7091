"""Real-time factor of each shipped scenario as shipped, against its plant alone, in the same run.

For every scenario (default: every shipped one that completes; ``--scenarios`` to choose):

* **as shipped**: ``runner.build(scenario)`` and ``runner.simulate`` — the controller, the default
  safety layer (sensor validator, run guard, consistency monitor), the loggers — exactly what
  ``drake-coop run --no-meshcat`` simulates; the real-time factor is simulate's own
  (simulated time / wall time of the stepping).
* **plant only**: the same world (``plant.shorthands.add_world``: the same plant, grasps,
  start pose and discrete/continuous stepping) with the controller replaced by a zero-cost
  ``ConstantVectorSource`` holding the torque the controller commanded at t = 0 (so the grasp
  starts as loaded), stepped by the same integrator settings (``configure_integrator``) for the
  same duration.

* **bare Python tick**: the plant-only world with the constant source replaced by the least a
  Python controller can be: one ``LeafSystem`` with a periodic discrete update at the
  scenario's control period (``Safety.check_period_s``) that reads the plant state and writes
  the same constant torque into its state, which a state output port feeds to the plant. Its
  RTF bounds what any controller written as a pydrake Python system reaches here (the issue's
  floors against it); "—" for a continuous controller.
* **separate checks**: the same scenario with ``safety.in_tick: false`` (the sensor validator,
  run guard and consistency monitor as separate systems instead of one compiled call per tick;
  the same numbers), interleaved with the runs as shipped.

The ratio RTF / RTF_plant is the fraction of the physical limit the library reaches (issue 21:
≥ 0.5, goal 0.7). Each is the median of ``--repeats`` runs after one warm-up run (the first run
compiles or loads the fast-path kernels). Public APIs only.

Run:  python benchmarks/bench_rtf.py [--scenarios A B ...] [--repeats 3] [--duration S]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from drake_coop.errors import SafetyStop
from drake_coop.plant.shorthands import add_world
from drake_coop.runner import build, configure_integrator, simulate
from drake_coop.runner.report import with_duration
from drake_coop.scenario import list_scenarios, load_scenario

#: Shipped scenarios that do not complete by design (they demonstrate a diverging loop).
NOT_TIMED = ("szewczyk_transport_unstable",)


def shipped_rtf(scenario) -> tuple[float, object, float, float]:
    """(real-time factor, the first commanded torque, simulated time, the control period [s],
    0 for a continuous controller) of the scenario as shipped; a scenario whose safety layer
    stops it (by design: ``fingers_low_squeeze`` slips) is timed up to the stop."""
    built = build(scenario)
    try:
        sig = simulate(built, progress=False)
    except SafetyStop as err:
        if err.signals is None:
            raise
        sig = err.signals
    period = float(built.safety.check_period_s)
    return float(sig["real_time_factor"]), sig["actuation"][0], float(sig["sim_time_s"]), period


def _world_rtf(scenario, duration, controller) -> float:
    """The real-time factor of the scenario's world, same stepping, over ``duration`` [s],
    with ``controller(builder, plant)`` wiring what drives the plant's actuation."""
    builder = DiagramBuilder()
    world = add_world(builder, scenario)
    controller(builder, world.plant)
    simulator = Simulator(builder.Build())
    configure_integrator(simulator, scenario.simulation)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(duration)
    return duration / (time.perf_counter() - start)


def plant_only_rtf(scenario, torque, duration) -> float:
    """The real-time factor of the scenario's world under a constant torque, same stepping,
    over ``duration`` [s]."""

    def constant(builder, plant):
        source = builder.AddSystem(ConstantVectorSource(torque))
        builder.Connect(source.get_output_port(), plant.get_actuation_input_port())

    return _world_rtf(scenario, duration, constant)


class BarePythonTick(LeafSystem):
    """A periodic Python update that reads the plant state and holds a constant torque (the
    cost floor of a Python tick; see the module docstring)."""

    def __init__(self, num_states: int, torque, period: float):
        super().__init__()
        self._state_in = self.DeclareVectorInputPort("plant_state", num_states)
        self._torque = np.array(torque, dtype=float)
        self._tau = self.DeclareDiscreteState(self._torque.copy())
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("actuation", self._tau)

    def _update(self, context, discrete_state):
        self._state_in.Eval(context)
        discrete_state.set_value(self._tau, self._torque)


def bare_tick_rtf(scenario, torque, duration, period) -> float:
    """The real-time factor of the scenario's world under :class:`BarePythonTick` at
    ``period`` [s], same stepping, over ``duration`` [s]."""

    def bare(builder, plant):
        tick = builder.AddSystem(BarePythonTick(plant.num_multibody_states(), torque, period))
        builder.Connect(plant.get_state_output_port(), tick.get_input_port(0))
        builder.Connect(tick.get_output_port(0), plant.get_actuation_input_port())

    return _world_rtf(scenario, duration, bare)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="+", help="scenario names (default: all shipped)")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per scenario")
    parser.add_argument("--duration", type=float, help="override every simulated duration [s]")
    args = parser.parse_args(argv)
    names = args.scenarios or [n for n, _ in list_scenarios() if n not in NOT_TIMED]
    print(
        f"{'scenario':38s} {'RTF as shipped':>15s} {'separate checks':>15s} "
        f"{'RTF plant only':>15s} {'ratio':>7s} {'bare Python tick':>17s}"
    )
    for name in names:
        scenario = with_duration(load_scenario(name), args.duration)
        separate = with_duration(load_scenario(name), args.duration)
        separate.safety.in_tick = False
        shipped_rtf(with_duration(scenario, 0.05))  # warm-up: kernels compiled or loaded
        shipped_rtf(with_duration(separate, 0.05))
        shipped, apart, plant, bare = [], [], [], []
        for _ in range(args.repeats):
            rtf, torque, t_end, period = shipped_rtf(scenario)
            shipped.append(rtf)
            apart.append(shipped_rtf(separate)[0])
            plant.append(plant_only_rtf(scenario, torque, t_end))
            if period > 0.0:
                bare.append(bare_tick_rtf(scenario, torque, t_end, period))
        a, c, b = statistics.median(shipped), statistics.median(apart), statistics.median(plant)
        d = f"{statistics.median(bare):17.2f}" if bare else f"{'—':>17s}"
        stopped = "" if t_end >= scenario.simulation.duration else f"  (stops at {t_end:.3f} s)"
        print(f"{name:38s} {a:15.2f} {c:15.2f} {b:15.2f} {a / b:7.2f} {d}{stopped}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
