"""Metrics, plots and the whole ``drake-coop run``: simulate, then write metrics.json,
signals.npz, PNG plots and the Meshcat replay."""

from __future__ import annotations

import json
import pathlib

import numpy as np

from drake_coop import plots, viz
from drake_coop.math.fast import cache_report
from drake_coop.runner.build import Built, build
from drake_coop.runner.simulate import simulate
from drake_coop.scenario import Scenario

__all__ = ["metrics", "run", "write_plots"]


def _rotation_angle_deg(R_a, R_b) -> float:
    c = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))


def metrics(built: Built, sig: dict) -> dict:
    """The common metrics of every run plus the controller's own (``extra_metrics``)."""
    h, setup = built.handles, built.setup
    t = sig["t"]
    p = sig["object_position"]
    p_des = (
        np.array([setup.desired_object_position(ti) for ti in t])
        if setup.desired_object_position
        else np.broadcast_to(p[0], p.shape)
    )
    err = np.linalg.norm(p - p_des, axis=1)
    out = {
        "scenario": built.scenario.name,
        "sim_time_s": sig["sim_time_s"],
        "wall_time_s": sig["wall_time_s"],
        "real_time_factor": sig["real_time_factor"],
        "q_final_deg": np.rad2deg(sig["q_arms"][-1]).tolist(),
        "object_position_final_m": p[-1].tolist(),
        "object_position_error_max_m": float(err.max()),
        "object_position_error_final_m": float(err[-1]),
        "object_rotation_change_deg": _rotation_angle_deg(
            sig["object_rotation"][0], sig["object_rotation"][-1]
        ),
        "contact_forces_final_N": {
            c.name: sig["contact_forces"][-1, i].tolist() for i, c in enumerate(h.contacts)
        },
        "grasp_force_sum_final_N": sig["contact_forces"][-1].sum(axis=0).tolist(),
    }
    if "interaction_force" in sig:
        out["interaction_force_final_N"] = float(sig["interaction_force"][-1])
    if setup.extra_metrics is not None:
        out.update(setup.extra_metrics(sig))
    return out


def write_plots(built: Built, sig: dict, out_dir: pathlib.Path) -> list[pathlib.Path]:
    """Joint angles, object pose and interaction force plots (PNG)."""
    h, setup = built.handles, built.setup
    names = [j.name() for j in h.arm_joints]
    paths = [out_dir / "joint_angles.png", out_dir / "object_pose.png"]
    plots.joint_angles(
        paths[0],
        sig["t"],
        np.rad2deg(sig["q_arms"]),
        names=names,
        bold=tuple(setup.joint_references_deg),
        references=setup.joint_references_deg,
        title=f"{built.scenario.name}: joint angles",
    )
    plots.object_pose(
        paths[1],
        sig["t"],
        sig["object_position"],
        np.rad2deg(sig["object_rpy"]),
        title=f"{built.scenario.name}: object pose",
    )
    if "interaction_force" in sig and setup.interaction_force_plot:
        paths.append(out_dir / "interaction_force.png")
        plots.interaction_force(
            paths[-1],
            sig["t"],
            sig["interaction_force"],
            reference=setup.interaction_force_reference,
            title=f"{built.scenario.name}: interaction force f_12",
        )
    if setup.extra_plots is not None:
        paths.extend(setup.extra_plots(sig, out_dir, built.scenario.name))
    return paths


def run(
    scenario: Scenario,
    out_dir,
    *,
    duration: float | None = None,
    meshcat: bool = True,
    progress: bool = True,
) -> dict:
    """Runs a scenario and writes metrics.json, signals.npz, PNG plots and replay.html into out_dir.

    Returns:
        The metrics dict (also written to metrics.json).
    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    mc = viz.start_meshcat() if meshcat else None
    built = build(scenario, meshcat=mc)
    if mc is not None:
        mc.StartRecording(
            frames_per_second=scenario.visualization.frame_rate,
            set_visualizations_while_recording=False,
        )
    sig = simulate(built, duration=duration, progress=progress)
    result = metrics(built, sig)
    # compiled kernels: how many were compiled (first run after install) or loaded, and the time
    result["fast_path"] = cache_report()
    np.savez_compressed(
        out_dir / "signals.npz", **{k: v for k, v in sig.items() if isinstance(v, np.ndarray)}
    )
    files = write_plots(built, sig, out_dir)
    if mc is not None:
        step = max(
            1,
            int(round(1.0 / (scenario.visualization.frame_rate * scenario.simulation.log_period))),
        )
        viz.add_force_arrows(
            mc,
            sig["t"][::step],
            sig["contact_points"][::step],
            sig["contact_forces"][::step],
            [c.name for c in built.handles.contacts],
            scenario.visualization.force_arrow_scale,
        )
        mc.StopRecording()
        mc.PublishRecording()
        (out_dir / "replay.html").write_text(mc.StaticHtml())
        files.append(out_dir / "replay.html")
    result["files"] = [str(f) for f in files]
    (out_dir / "metrics.json").write_text(json.dumps(result, indent=2))
    return result
