"""Benchmark of the closed-chain OSCM routes of Jain on a two-hand, 14-DOF problem.

Problem (fixed seed): two 7-DOF arms on a fixed torso, so the mass matrix is block diagonal,
M = blockdiag(M_right, M_left) (14×14, SPD), and each hand Jacobian acts on its own arm's
joints, J_e = blockdiag(J_right, J_left) (12×14). Both hand Jacobians are expressed at the
same point, the centre of a massless object held rigidly by both hands. That grasp is the loop
constraint of Jain Eq. (16) with the closure nodes = the two hand frames again and
Q = [I₆, −I₆] (n_c = 6): V_right − V_left = 0. Hence

- Lemma 2 / Eq. (10) input: M, J_e and G_c = Q J_b with J_b = J_e (6×14);
- Lemma 6 / Eq. (24) input: the extended tree OSCM Γ_f = J_f M⁻¹ J_fᵀ, J_f = [J_e; J_b]
  (24×24, computed once: step (a) of Jain Sec. 5.1 belongs to a tree-OSCM algorithm), n_e = 12
  and Q. Only step (b), the Schur complement, is timed.

Routes timed in the same run (median over REPEATS × CALLS calls, time.perf_counter_ns, GC off):

- ``closed_chain_oscm``  (Cholesky of M and of G_c M⁻¹ G_cᵀ, validated),
- ``loop_closure_oscm``  (dposv + dgemm on Γ_f blocks, validated),
- naive Eq. (10) with explicit inverses np.linalg.inv(M) and np.linalg.inv(G M⁻¹ Gᵀ),
- naive Eq. (24) with np.linalg.inv(Q Γ_b Qᵀ) (no validation).

All routes are checked to agree (relative 1e-10) before timing; the script exits with status 1
if they do not. Goal: loop_closure_oscm ≤ 12 µs and ≥ 2× faster than the naive Eq. (10).

Run: ``python benchmarks/bench_math.py`` (options: ``--calls``, ``--repeats``).
"""

from __future__ import annotations

import argparse
import gc
import sys
import time
from pathlib import Path

import numpy as np

try:
    from drake_coop.math.operational_space import closed_chain_oscm, loop_closure_oscm
except ModuleNotFoundError:  # run from a source checkout without installing the package
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from drake_coop.math.operational_space import closed_chain_oscm, loop_closure_oscm

GOAL_US = 12.0  # loop_closure_oscm median [µs]
GOAL_SPEEDUP = 2.0  # against the naive Eq. (10) route, same run
RTOL_AGREE = 1e-10


def _arm_mass_matrix(rng: np.random.Generator, n: int = 7) -> np.ndarray:
    """SPD arm mass matrix with eigenvalues 0.05 … 5 kg·m² (wrist to shoulder)."""
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return (U * np.geomspace(0.05, 5.0, n)) @ U.T


def _hand_jacobian(rng: np.random.Generator, n: int = 7, reach: float = 0.6) -> np.ndarray:
    """6×n hand Jacobian at the object point: linear rows ~ reach [m/rad], angular rows ~ 1."""
    J = rng.standard_normal((6, n))
    J[:3] *= reach
    return J


def problem(seed: int = 0):
    rng = np.random.default_rng(seed)
    M = np.zeros((14, 14))
    M[:7, :7], M[7:, 7:] = _arm_mass_matrix(rng), _arm_mass_matrix(rng)
    J_e = np.zeros((12, 14))
    J_e[:6, :7], J_e[6:, 7:] = _hand_jacobian(rng), _hand_jacobian(rng)
    Q = np.hstack([np.eye(6), -np.eye(6)])
    J_b = J_e  # closure nodes = the hand frames at the object point
    G_c = Q @ J_b
    J_f = np.vstack([J_e, J_b])
    L = np.linalg.cholesky(M)
    Y = np.linalg.solve(L, J_f.T)
    Gamma_f = Y.T @ Y  # Eq. (22), symmetric
    return M, J_e, G_c, Gamma_f, Q


def naive_eq10(M, J_e, G_c):
    Mi = np.linalg.inv(M)
    A = J_e @ Mi @ G_c.T
    return J_e @ Mi @ J_e.T - A @ np.linalg.inv(G_c @ Mi @ G_c.T) @ A.T


def naive_eq24(Gamma_f, n_e, Q):
    G_e, G_eb, G_b = Gamma_f[:n_e, :n_e], Gamma_f[:n_e, n_e:], Gamma_f[n_e:, n_e:]
    A = G_eb @ Q.T
    return G_e - A @ np.linalg.inv(Q @ G_b @ Q.T) @ A.T


def _time_us(f, calls: int) -> float:
    t0 = time.perf_counter_ns()
    for _ in range(calls):
        f()
    return (time.perf_counter_ns() - t0) / calls / 1e3


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args(argv)

    M, J_e, G_c, Gamma_f, Q = problem()
    routes = {
        "closed_chain_oscm (Eq. 10)": lambda: closed_chain_oscm(M, J_e, G_c),
        "loop_closure_oscm (Eq. 24)": lambda: loop_closure_oscm(Gamma_f, 12, Q),
        "naive Eq. (10), np.linalg.inv": lambda: naive_eq10(M, J_e, G_c),
        "naive Eq. (24), np.linalg.inv": lambda: naive_eq24(Gamma_f, 12, Q),
    }
    results = {name: f() for name, f in routes.items()}
    ref = results["naive Eq. (10), np.linalg.inv"]
    scale = np.max(np.abs(ref))
    worst = max(np.max(np.abs(G - ref)) / scale for G in results.values())
    print("two hands, rigid massless object: M 14x14, J_e 12x14, Gamma_f 24x24, Q = [I6, -I6]")
    print(
        f"routes agree: max relative difference {worst:.2e} (tolerance {RTOL_AGREE:g}); "
        f"rank(Gamma) = {np.linalg.matrix_rank(ref)} of 12 (6 squeeze directions)"
    )
    if not worst <= RTOL_AGREE:
        print("FAIL: routes disagree", file=sys.stderr)
        return 1

    samples = {name: [] for name in routes}
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for f in routes.values():
            _time_us(f, max(1, args.calls // 10))  # warm-up
        for _ in range(args.repeats):  # interleaved repeats: drift hits every route alike
            for name, f in routes.items():
                samples[name].append(_time_us(f, args.calls))
    finally:
        if gc_was_enabled:
            gc.enable()
    med = {name: float(np.median(s)) for name, s in samples.items()}

    print(f"median over {args.repeats} x {args.calls} calls [µs]:")
    for name, v in med.items():
        print(f"  {name:32s} {v:8.2f}")
    loop, cc = med["loop_closure_oscm (Eq. 24)"], med["closed_chain_oscm (Eq. 10)"]
    n10, n24 = med["naive Eq. (10), np.linalg.inv"], med["naive Eq. (24), np.linalg.inv"]
    print("ratios (naive / ours, > 1 means ours is faster):")
    print(f"  naive Eq. (10) / loop_closure_oscm   {n10 / loop:6.2f}")
    print(f"  naive Eq. (10) / closed_chain_oscm   {n10 / cc:6.2f}")
    print(f"  naive Eq. (24) / loop_closure_oscm   {n24 / loop:6.2f}")
    print(f"  closed_chain_oscm / loop_closure_oscm {cc / loop:5.2f}")
    met = loop <= GOAL_US and n10 / loop >= GOAL_SPEEDUP
    print(
        f"goal (loop_closure_oscm <= {GOAL_US:g} µs and >= {GOAL_SPEEDUP:g}x naive Eq. (10)): "
        f"{'met' if met else 'MISSED'}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
