"""Tutorial: check a controller's stability before it touches hardware.

``analyze`` settles the scenario's closed loop, refines the equilibrium by Newton, linearizes
the whole Drake diagram (plant, grasps, sensor, controller) by autodiff and by finite
differences, and classifies every mode: the verdict, the least damped modes with their
dominant states (the damping report), and, for Szewczyk's controller, the paper's analytic
conditions on the gains (Eqs. 24-25: the force loop's hyperstability bounds).

Here: Szewczyk's planar transport as shipped (stable), then the same scenario with arm 1's
force loop gains moved far outside Eq. (25), b (b + 1/k_F) < m k: the linearization finds the
growing modes in arm 1's joints and its controller's state, and Eq. (25) fails too. The same
from the command line: ``drake-coop analyze szewczyk_transport``.

Run:  python docs/tutorials/stability_analysis.py
"""

import json

from drake_coop.analysis.analyze import analyze
from drake_coop.scenario import load_scenario


def report(scenario) -> dict:
    """The verdict, the least damped mode and the paper's conditions of one scenario."""
    result = analyze(scenario)
    least = result["damping_report"][0] if result["damping_report"] else None
    return {
        "stable": result["stable"],
        "verdict": result["verdict"],
        "max_real_part": result["max_real_part"],
        "min_damping_ratio": result["min_damping_ratio"],
        "least_damped": least,
        "conditions": result.get("szewczyk_conditions"),
    }


def main(argv=None) -> dict:
    shipped = load_scenario("szewczyk_transport")
    detuned = load_scenario("szewczyk_transport")
    gains = detuned.controller.config.arm1.y  # the force-controlled normal direction
    gains.damping, gains.force_gain = 20.0, 0.2  # b = 20 N*s/m, k_F = 0.2 m/(s*N)
    summary = {"shipped": report(shipped), "detuned": report(detuned)}
    print(json.dumps(summary, indent=2, default=str))
    return summary


if __name__ == "__main__":
    main()
