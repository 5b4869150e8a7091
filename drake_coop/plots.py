"""PNG plots in the style of the papers' figures (Abdallah Figs. 3–5, Szewczyk Figs. 12–13)."""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def joint_angles(
    path: pathlib.Path, t, q_deg, *, names, bold=(), references=None, title="Joint angles"
):
    """Joint angles vs time (Abdallah Fig. 4): commanded joints bold, references dotted.

    Args:
        t: times [s], shape (N,). q_deg: angles [deg], shape (N, n).
        names: n joint names. bold: indices of commanded joints.
        references: {index: reference [deg]} drawn dotted.
    """
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for i, name in enumerate(names):
        ax.plot(t, q_deg[:, i], lw=2.6 if i in bold else 0.9, label=name)
    for ref in (references or {}).values():
        ax.axhline(ref, ls=":", color="k", lw=1.2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint angle [deg]")
    ax.set_title(title)
    ax.legend(ncol=4, fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    save_figure(fig, path)


def object_pose(
    path: pathlib.Path,
    t,
    position,
    euler_deg,
    *,
    desired_position=None,
    desired_euler_deg=None,
    title="Object pose",
):
    """Object position [m] and xyz-Euler angles [deg] vs time (Abdallah Fig. 3)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for k, lab in enumerate("xyz"):
        (line,) = a1.plot(t, position[:, k], label=lab)
        if desired_position is not None:
            a1.plot(t, desired_position[:, k], ls=":", color=line.get_color())
        (line,) = a2.plot(t, euler_deg[:, k], label=lab)
        if desired_euler_deg is not None:
            a2.plot(t, desired_euler_deg[:, k], ls=":", color=line.get_color())
    a1.set_ylabel("position [m]")
    a2.set_ylabel("xyz Euler [deg]")
    a2.set_xlabel("time [s]")
    a1.set_title(title)
    for a in (a1, a2):
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    save_figure(fig, path)


def interaction_force(
    path: pathlib.Path, t, f, *, reference=None, label="f_12", title="Interaction force"
):
    """Interaction (squeeze) force vs time (Abdallah Fig. 5, Szewczyk Fig. 12a)."""
    _force_plot(path, t, f, label, reference, "reference", "force [N]", title)


def planar_tracking(path: pathlib.Path, t, actual, desired, *, title="Object tracking"):
    """Object x [m], y [m], θ [rad] vs time, actual solid and desired dotted (Szewczyk Fig. 12b–d).

    Args:
        actual, desired: shape (N, 3).
    """
    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
    for k, (ax, name) in enumerate(zip(axes, ("x [m]", "y [m]", "θ [rad]"))):
        ax.plot(t, actual[:, k], label="actual")
        ax.plot(t, desired[:, k], ls=":", color="k", label="desired")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time [s]")
    save_figure(fig, path)


def force_tracking(path: pathlib.Path, t, actual, desired, *, ylabel="force [N]", title="Force"):
    """A measured force and its reference vs time (Szewczyk Figs. 12a, 13)."""
    _force_plot(path, t, actual, "measured", desired, "desired", ylabel, title)


def _force_plot(path, t, f, label, reference, reference_label, ylabel, title):
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(t, f, label=label)
    if reference is not None:
        ax.plot(
            t, np.broadcast_to(reference, np.shape(t)), ls=":", color="k", label=reference_label
        )
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save_figure(fig, path)


def timing(path: pathlib.Path, series: dict, *, bound_s=None, title="Timing") -> None:
    """Histograms of durations (``series``: name → samples [s]) in milliseconds, log counts,
    with a dotted line at ``bound_s`` (e.g. the control period) when given."""
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for name, samples in series.items():
        a = 1e3 * np.asarray(samples, float)
        if a.size:
            ax.hist(a, bins=80, alpha=0.6, label=f"{name} (p99 {np.percentile(a, 99):.2f} ms)")
    if bound_s is not None:
        ax.axvline(1e3 * bound_s, ls=":", color="k", label=f"{1e3 * bound_s:g} ms")
    ax.set_yscale("log")
    ax.set_xlabel("duration [ms]")
    ax.set_ylabel("count")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save_figure(fig, path)


def save_figure(fig, path: pathlib.Path) -> None:
    """Lays out, writes (PNG, 110 dpi) and closes a figure: every drake_coop plot ends here."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
