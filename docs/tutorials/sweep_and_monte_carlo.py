"""Tutorial: a parameter sweep and a Monte Carlo study on Dask.

A sweep spec names a scenario, what to compute per point (the run's metrics, the linearized
stability verdict, or both) and the parameters by their dotted scenario keys: a grid (the
Cartesian product of ``parameters``) or random draws (``samples``, ``seed``, ``random``; point
i draws from the seed and i alone, whichever worker runs it). ``run_sweep`` evaluates one Dask
task per point on a LocalCluster it starts and stops (or on your scheduler), appends every
finished point to ``rows.jsonl`` (a rerun resumes) and writes ``results.parquet``;
``write_report`` adds ``quantiles.csv`` and a plot. A point the safety layer stops is a row
with its status, not a crash of the sweep.

Here: Szewczyk's planar transport (Sec. 5), a 2 x 2 grid over one arm's y damping and force
gain, then 4 Monte Carlo draws of the box's mass, unknown to the planner. The same specs run
from the command line: ``drake-coop sweep SPEC.yaml --out DIR``.

Run:  python docs/tutorials/sweep_and_monte_carlo.py [--duration 1.5] [--workers 2]
"""

import argparse
import json
import pathlib

GRID = """\
scenario: szewczyk_transport
duration: {duration}
compute: [metrics]
parameters:
  controller.distributed_impedance.arm1.y.damping: {{values: [200.0, 500.0]}}
  controller.distributed_impedance.arm1.y.force_gain: {{values: [0.01, 0.03]}}
"""

MONTE_CARLO = """\
scenario: szewczyk_transport
duration: {duration}
compute: [metrics]
overrides:
  simulation.max_step: 0.0005
  controller.distributed_impedance.object_mass: 0.5   # the planner keeps the nominal mass
samples: 4
seed: 3
random:
  world.object_mass: {{normal: [0.5, 0.05], low: 0.3}}
"""


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.5)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default="out/tutorial_sweep")
    args = parser.parse_args(argv)
    from drake_coop.sweep import load_sweep_text, run_sweep
    from drake_coop.sweep.report import write_report

    out = pathlib.Path(args.out)
    summary = {}
    for name, text in (("grid", GRID), ("monte_carlo", MONTE_CARLO)):
        spec = load_sweep_text(text.format(duration=args.duration), filename=f"{name}.yaml")
        df = run_sweep(spec, out / name, workers=args.workers, progress=False)
        write_report(spec, df, out / name)  # quantiles.csv, ecdf.png or map.png (the CLI does)
        summary[name] = {
            "points": len(df),
            "statuses": sorted(set(df["status"])),
            "object_position_error_max_m": [float(v) for v in df["object_position_error_max_m"]],
            "files": sorted(p.name for p in (out / name).iterdir() if not p.name.startswith(".")),
        }
    print(json.dumps(summary, indent=2))
    return summary


if __name__ == "__main__":
    main()
