"""A 16-point sweep with 1 worker and with 2 workers, timed in the same run: the speed-up, and
whether the results are identical (the sweep's points and seeds do not depend on the workers).

The clusters are started (and their workers warmed: drake_coop imported, kernels loaded)
before the clock starts, so the times are the sweep's, not Dask's start-up.

Run:  python benchmarks/bench_sweep.py
"""

import pathlib
import tempfile
import time

import numpy as np

from drake_coop.sweep import load_sweep_text, run_sweep

SPEC = """\
scenario: szewczyk_transport
duration: 1.0
compute: [metrics]
samples: 16
seed: 3
random:
  controller.distributed_impedance.internal_force: {uniform: [10.0, 14.0]}
  world.object_mass: {normal: [0.5, 0.05], low: 0.3}
"""
SPEEDUP_REQUIRED = 1.7
COLUMNS = ["point_id", "status", "object_position_error_max_m", "internal_force_final_N"]


def _warm():
    from drake_coop.runner.report import evaluate
    from drake_coop.scenario import load_scenario

    s = load_scenario("szewczyk_transport")
    evaluate(s, duration=0.01)
    return True


def timed(workers: int):
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",  # a free port: 8787 may be taken (no warning)
            silence_logs=40,
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(_warm)
        spec = load_sweep_text(SPEC, filename="bench.yaml")
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            df = run_sweep(spec, pathlib.Path(tmp) / "o", client=client, progress=False)
            return time.perf_counter() - t0, df


def main():
    t1, df1 = timed(1)
    t2, df2 = timed(2)
    same = df1[COLUMNS].equals(df2[COLUMNS])
    print("16-point sweep (szewczyk_transport, 1 s each, Monte Carlo), wall time:")
    print(f"  1 worker   {t1:7.2f} s")
    print(f"  2 workers  {t2:7.2f} s")
    print(
        f"  speed-up   {t1 / t2:7.2f}   (required >= {SPEEDUP_REQUIRED}: "
        f"{'met' if t1 / t2 >= SPEEDUP_REQUIRED else 'MISSED'})"
    )
    print(f"  results identical: {same} ({int((df1['status'] == 'completed').sum())} completed)")
    assert np.isfinite(t1) and np.isfinite(t2)


if __name__ == "__main__":
    main()
