"""Tutorial: inject sensor faults and read what the safety layer did.

A scenario's ``faults:`` list puts faults between the grasp-force sensor and the controller
(kinds bias, noise, nan, inf, stale, dropout, spike; on one component or all, from ``start_s``
to ``end_s``). The safety layer then acts as configured in ``safety:``: the sensor validator
never lets a non-finite or stale sample reach the controller (``on_sensor_fault: stop`` ends the
run; ``hold`` holds the last valid sample for ``hold_ticks`` ticks, then brakes), the
consistency monitor compares the measured forces with the object's momentum (a bias), and the
run guard bounds the contact forces, the internal force error and the object's excursion.

Here: Abdallah's position-only hold on the humanoid (Sec. VII-B), with the right hand's f_x
sample going NaN at t = 0.5 s, once with ``stop`` and once with ``hold`` (the brake latches
50 ticks later and the bar is still held), then a 2 N bias, which only the momentum check
can see. Every run's metrics.json records the outcome: ``status``, ``stop`` (quantity, value,
bound, time, place) and ``faults_detected``.

Run:  python docs/tutorials/fault_injection.py [--duration 1.2] [--out out/tutorial_faults]
"""

import argparse
import copy
import json
import pathlib

from drake_coop.errors import SafetyStop
from drake_coop.runner import run
from drake_coop.scenario import FaultConfig, load_scenario

ONSET_S = 0.5


def case(base, out, duration, fault: FaultConfig, policy: str) -> dict:
    """One run of ``base`` with ``fault`` and ``safety.on_sensor_fault: policy``."""
    scenario = copy.deepcopy(base)
    scenario.faults = [fault]
    scenario.safety.on_sensor_fault = policy
    try:
        metrics = run(scenario, out, duration=duration, meshcat=False, progress=False)
    except SafetyStop as stop:  # the run was stopped: its metrics.json says how and when
        metrics = stop.result
    stop = metrics.get("stop") or {}
    return {
        "status": metrics["status"],
        "stop_kind": stop.get("kind"),
        "stop_time_s": stop.get("time_s"),
        "detection_delay_s": None if stop.get("time_s") is None else stop["time_s"] - ONSET_S,
        "faults_detected": metrics.get("faults_detected"),
        "object_position_error_final_m": metrics.get("object_position_error_final_m"),
        "interaction_force_final_N": metrics.get("interaction_force_final_N"),
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.2)
    parser.add_argument("--out", default="out/tutorial_faults")
    args = parser.parse_args(argv)
    base = load_scenario("abdallah_position_only")
    out = pathlib.Path(args.out)
    nan = FaultConfig(signal="grasp_forces", index=0, kind="nan", start_s=ONSET_S)
    bias = FaultConfig(signal="grasp_forces", index=0, kind="bias", value=2.0, start_s=ONSET_S)
    summary = {
        "nan_stop": case(base, out / "nan_stop", args.duration, nan, "stop"),
        "nan_hold": case(base, out / "nan_hold", args.duration, nan, "hold"),
        "bias_2N": case(base, out / "bias", args.duration, bias, "stop"),
    }
    print(json.dumps(summary, indent=2))
    return summary


if __name__ == "__main__":
    main()
