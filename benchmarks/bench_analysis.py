"""Median time to linearize Abdallah's position-only closed loop (autodiff, Drake systems converted
once) next to central finite differences, and to compute the live plant's closed-chain OSCM from
q (Jain Lemma 6, Schur route: the compiled route, and the Drake calls + numpy route) next to the
naive explicit-inverse route — timed in the same run.

Run:  python benchmarks/bench_analysis.py
"""

import statistics
import time

import numpy as np

from drake_coop.analysis.linearize import Linearizer, analysis_scenario
from drake_coop.analysis.osim import LivePlantOscm
from drake_coop.runner import build
from drake_coop.scenario import load_scenario


def _median(fn, repeats, calls):
    fn()
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        for _ in range(calls):
            fn()
        samples.append((time.perf_counter_ns() - t0) / calls)
    return statistics.median(samples)


def linearization():
    built = build(analysis_scenario(load_scenario("abdallah_position_only")), loggers=False)
    ctx = built.diagram.CreateDefaultContext()
    lin = Linearizer(built.diagram)
    lin.autodiff(ctx)  # converts the diagram to AutoDiffXd once (reused for every linearization)
    A_ad = lin.autodiff(ctx)
    A_fd = lin.finite_difference(ctx)
    rel = np.max(np.abs(A_ad - A_fd)) / np.max(np.abs(A_ad))
    t_ad = _median(lambda: lin.autodiff(ctx), 5, 3) / 1e6
    t_fd = _median(lambda: lin.finite_difference(ctx), 3, 1) / 1e6
    return t_ad, t_fd, rel, A_ad.shape[0]


def oscm():
    from pydrake.systems.framework import DiagramBuilder

    from drake_coop.plant import add_abdallah_world

    world = add_abdallah_world(DiagramBuilder())
    live = LivePlantOscm(world)
    q = world.plant.GetPositions(live.context).copy()

    def naive():
        M, J_e, J_b = live.jacobians(q)
        G_c = live.Q @ J_b
        Minv = np.linalg.inv(M)
        X = J_e @ Minv @ G_c.T
        return J_e @ Minv @ J_e.T - X @ np.linalg.inv(G_c @ Minv @ G_c.T) @ X.T

    ref = naive()
    diff = np.max(np.abs(live.closed_chain(q) - ref)) / np.max(np.abs(ref))
    t_fast = _median(lambda: live.closed_chain(q), 7, 1000) / 1e3
    t_schur = _median(lambda: live.closed_chain_drake(q), 7, 300) / 1e3
    t_naive = _median(naive, 7, 300) / 1e3
    t_calls = _median(lambda: live.jacobians(q), 7, 300) / 1e3
    return live.fast, t_fast, t_schur, t_naive, t_calls, diff


def main():
    t_ad, t_fd, rel, n = linearization()
    print(f"linearization of the position-only closed loop ({n} states), median:")
    print(f"  autodiff (diagram converted once)   {t_ad:9.1f} ms")
    print(f"  central finite differences          {t_fd:9.1f} ms")
    print(
        f"  ratio FD / autodiff                 {t_fd / t_ad:9.2f}   (A agree to {rel:.2e} "
        "relative)"
    )
    print(f"  goal autodiff <= 100 ms: {'met' if t_ad <= 100 else 'MISSED'}")
    fast, t_f, t_s, t_n, t_c, diff = oscm()
    print("live-plant closed-chain OSCM from q (two hands + object, 20 DOF), median:")
    print(f"  LivePlantOscm.closed_chain ({'compiled' if fast else 'Drake'} route) {t_f:8.1f} µs")
    print(f"  Lemma 6 Schur route, Drake calls + numpy {t_s:8.1f} µs")
    print(f"  naive explicit inverses (same calls)     {t_n:8.1f} µs")
    print(f"  of which Drake calls (M, 4 Jacobians)    {t_c:8.1f} µs")
    print(
        f"  ratio Drake route / closed_chain         {t_s / t_f:8.2f}   (agree with the naive "
        f"route to {diff:.2e} relative)"
    )
    print(f"  goal closed_chain <= 40 µs: {'met' if t_f <= 40 else 'MISSED'}")


if __name__ == "__main__":
    main()
