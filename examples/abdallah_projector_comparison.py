"""Abdallah Sec. VII-B: the null-space projector and the task definition compared (a figure).

Runs the position-only experiment with the dynamically consistent projector (our default) and
with the orthogonal projector of Eq. (21) as printed (with and without τ_f in the secondary
law), and the full-pose variant, with the scenarios' safety layer on, then plots q1, q9 and the
object rotation of each. A variant the safety layer stops is plotted up to the stop and
labelled with its reason: with the shipped compliant 1 ms grasp both orthogonal variants are
stopped (diagrams/README.md "Null-space projector"). The figure is
diagrams/figures/abdallah_projectors.png.

Run:  python examples/abdallah_projector_comparison.py --duration 8 --out diagrams/figures
"""

import argparse
import copy
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_coop.errors import SafetyStop  # noqa: E402
from drake_coop.runner import build, simulate  # noqa: E402
from drake_coop.scenario import load_scenario  # noqa: E402


def variants():
    base = load_scenario("abdallah_position_only")
    orth = copy.deepcopy(base)
    orth.controller.object_impedance.projector = "orthogonal"
    orth_no_tau = copy.deepcopy(orth)
    orth_no_tau.controller.object_impedance.include_contact_torque = False
    full = load_scenario("abdallah_full_pose")
    return {
        "position-only, dynamic N (default)": base,
        "position-only, orthogonal N (Eq. 21)": orth,
        "position-only, orthogonal N, no tau_f": orth_no_tau,
        "full pose, dynamic N": full,
    }


def rotation_deg(R):
    return np.rad2deg(np.arccos(np.clip((np.einsum("ij,nij->n", R[0], R) - 1) / 2, -1, 1)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=8.0, help="simulated time [s]")
    parser.add_argument("--out", default="diagrams/figures")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.5), sharex=True)
    summary = {}
    for label, scenario in variants().items():
        stop = None
        try:
            sig = simulate(build(scenario), duration=args.duration, progress=False)
        except SafetyStop as err:  # the safety layer's verdict is the result for this variant
            if err.signals is None:
                raise
            sig, stop = err.signals, err
            label = f"{label}: stopped at {err.time_s:.3f} s ({err.quantity})"
        t, q = sig["t"], np.rad2deg(sig["q_arms"])
        rot = rotation_deg(sig["object_rotation"])
        axes[0].plot(t, q[:, 0], label=label)
        axes[1].plot(t, q[:, 8], label=label)
        axes[2].plot(t, rot, label=label)
        i2 = int(np.searchsorted(t, 2.0))
        reached = i2 < len(t)  # a run stopped before 2 s has no value there
        summary[label] = dict(
            stopped_at_s=None if stop is None else stop.time_s,
            q1_at_2s=q[i2, 0] if reached else None,
            q9_at_2s=q[i2, 8] if reached else None,
            q1_end=q[-1, 0],
            q9_end=q[-1, 8],
            rotation_end_deg=rot[-1],
        )
    for ax, ref, name in (
        (axes[0], 30.0, "q1 [deg]"),
        (axes[1], -10.0, "q9 [deg]"),
        (axes[2], None, "object rotation [deg]"),
    ):
        if ref is not None:
            ax.axhline(ref, ls=":", color="k", lw=1)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[2].set_xlabel("time [s]")
    axes[0].set_title("Abdallah Sec. VII-B: projector and task compared")
    fig.tight_layout()
    fig.savefig(out / "abdallah_projectors.png", dpi=110)
    for label, vals in summary.items():
        print(label + ": " + ", ".join(f"{k} = {v:.2f}" for k, v in vals.items() if v is not None))
    return summary


if __name__ == "__main__":
    main()
