"""The fault figures of docs/guide/failure_behaviour.md: a 2 N bias and 1 N σ noise on one
grasp-force component, on each controller, with the consistency monitor (detection) and without
it (what the fault does to the loop). Not a timing benchmark (``make bench`` runs only
``bench_*.py``).

Run:  python benchmarks/fault_figures.py
"""

import pathlib
import tempfile

from drake_coop.errors import SafetyStop
from drake_coop.resources import diagrams_dir
from drake_coop.runner import run
from drake_coop.scenario import load_scenario_text

CASES = [
    # scenario, component (its meaning), onset [s]
    ("abdallah_position_only", 0, "right hand f_x", 0.5),
    ("szewczyk_transport", 4, "arm2 f_y", 1.0),
]


def _run(name, fault, monitor):
    text = (diagrams_dir() / f"{name}.yaml").read_text()
    text += f"\nfaults: [{fault}]\nsafety: {{consistency_monitor: {str(monitor).lower()}}}\n"
    s = load_scenario_text(text, filename=name)
    s.name = name
    with tempfile.TemporaryDirectory() as tmp:
        try:
            return run(s, pathlib.Path(tmp) / "o", meshcat=False, progress=False), None
        except SafetyStop as err:
            return err.result, err


def _effect(name, r):
    end = (
        "completed"
        if r["status"] == "completed"
        else f"stopped by the guard at t = {r['stop']['time_s']:.3f} s ({r['stop']['quantity']})"
    )
    return f"{end}; {_figures(name, r)}"


def _figures(name, r):
    pos = r["object_position_error_max_m"] * 1e3
    if name.startswith("abdallah"):
        f12 = r["interaction_force_final_N"]
        return f"object drift max {pos:.2f} mm, f12 final {f12:.2f} N (ref 20)"
    return (
        f"object drift max {pos:.2f} mm, internal-force error max "
        f"{r['internal_force_error_max_including_transients_N']:.2f} N (ref 12), η final "
        f"{r['internal_force_final_N']:.2f} N"
    )


def main():
    for name, index, what, t0 in CASES:
        clean, _ = _run(name, "{kind: bias, index: 0, value: 0.0}", False)
        print(f"{name}: fault-free: {_effect(name, clean)}")
        for label, fault in (
            ("2 N bias", f"{{kind: bias, index: {index}, value: 2.0, start_s: {t0}}}"),
            ("1 N σ noise", f"{{kind: noise, index: {index}, sigma: 1.0, seed: 1}}"),
        ):
            r, stop = _run(name, fault, True)
            det = (
                f"detected at t = {r['faults_detected'][0]['time_s']:.3f} s "
                f"({r['faults_detected'][0]['time_s'] - t0:.3f} s after onset), run stopped"
                if r["faults_detected"]
                else f"not flagged (residual max {r['grasp_force_residual_max_N']:.2f} N); "
                + _effect(name, r)
            )
            free, _ = _run(name, fault, False)
            print(f"  {label} on {what}: with the monitor: {det}")
            print(f"  {label} on {what}: without it: {_effect(name, free)}")


if __name__ == "__main__":
    main()
