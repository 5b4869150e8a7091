"""Metrics, plots and the whole ``drake-coop run``: simulate, then write metrics.json,
signals.npz, PNG plots and the Meshcat replay."""

from __future__ import annotations

import json
import math
import pathlib
from typing import Any

import numpy as np

from drake_coop import plots, viz
from drake_coop._interrupt import deferred, pending
from drake_coop.errors import ConfigError, Interrupted, SafetyStop
from drake_coop.math.fast import cache_report
from drake_coop.runner.build import Built, build
from drake_coop.runner.criteria import check_criteria, criteria_met
from drake_coop.runner.output import (
    check_output,
    commit_output,
    discard_output,
    prepare_output,
)
from drake_coop.runner.simulate import check_duration, simulate
from drake_coop.scenario import Scenario

__all__ = ["evaluate", "metrics", "run", "with_duration", "write_plots"]


def _rotation_angle_deg(R_a, R_b) -> float:
    c = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))


#: Height of the friction cones drawn in a finger grasp's replay [m].
FRICTION_CONE_HEIGHT_M = 0.03


def metrics(built: Built, sig: dict) -> dict:
    """The common metrics of every run plus the controller's own (``extra_metrics``).

    A metric without data (a run stopped before any sample) is None, with the reason under
    ``metrics_notes``."""
    h, setup = built.handles, built.setup
    t = sig["t"]
    notes: dict = {}
    out: dict = {
        "scenario": built.scenario.name,
        "sim_time_s": sig["sim_time_s"],
        "wall_time_s": sig["wall_time_s"],
        "real_time_factor": sig["real_time_factor"],
    }
    if len(t) == 0:
        notes["all"] = "no samples were logged before the run ended"
        out["metrics_notes"] = notes
        return out
    p = sig["object_position"]
    p_des = (
        np.array([setup.desired_object_position(ti) for ti in t])
        if setup.desired_object_position
        else np.broadcast_to(p[0], p.shape)
    )
    err = np.linalg.norm(p - p_des, axis=1)
    sig["object_position_desired"] = np.asarray(p_des, float)
    out.update(
        {
            "q_final_deg": np.rad2deg(sig["q_arms"][-1]).tolist(),
            "object_position_final_m": p[-1].tolist(),
            "object_position_error_max_m": float(err.max()),
            "object_position_error_final_m": float(err[-1]),
            "object_position_error_rms_m": float(np.sqrt(np.mean(err**2))),
            "object_rotation_change_deg": _rotation_angle_deg(
                sig["object_rotation"][0], sig["object_rotation"][-1]
            ),
            "contact_forces_final_N": {
                c.name: sig["contact_forces"][-1, i].tolist() for i, c in enumerate(h.contacts)
            },
            "grasp_force_sum_final_N": sig["contact_forces"][-1].sum(axis=0).tolist(),
        }
    )
    if "interaction_force" in sig:
        out["interaction_force_final_N"] = float(sig["interaction_force"][-1])
    out.update(_torque_metrics(built, sig, notes))
    if setup.extra_metrics is not None:
        extra = setup.extra_metrics(sig)
        notes.update(extra.pop("metrics_notes", {}))
        out.update(extra)
    if notes:
        out["metrics_notes"] = notes
    return out


def _stopped_metrics(built: Built, sig: dict, stop) -> dict:
    """:func:`metrics`; for a run that stopped (diverged, interrupted), metrics that cannot be
    computed from its last samples (contact points coinciding at huge coordinates, ...) are
    left out with the reason under ``metrics_notes``, and the stop stays the status."""
    if stop is None:
        return metrics(built, sig)
    try:
        return metrics(built, sig)
    except Exception as err:  # noqa: BLE001 - the stop is the result; say why metrics are missing
        text = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        return {
            "scenario": built.scenario.name,
            "sim_time_s": sig.get("sim_time_s"),
            "wall_time_s": sig.get("wall_time_s"),
            "real_time_factor": sig.get("real_time_factor"),
            "metrics_notes": {"all": f"not computed from the signals of the stopped run: {text}"},
        }


def _torque_metrics(built: Built, sig: dict, notes: dict) -> dict:
    """Effort limits, the largest applied torques and the saturated fraction of ticks."""
    names = built.handles.joint_names
    out: dict = {"effort_limits_Nm": [float(x) for x in built.effort_limits]}
    if "actuation" in sig and len(sig["actuation"]):
        out["torque_max_abs_Nm"] = np.abs(sig["actuation"]).max(axis=0).tolist()
        # over every joint and sample: the largest |τ| and the RMS of the joint torques
        out["torque_peak_Nm"] = float(np.abs(sig["actuation"]).max())
        out["torque_rms_Nm"] = float(np.sqrt(np.mean(sig["actuation"] ** 2)))
    sat = sig.get("torque_saturated")
    if sat is not None and len(sat):
        frac = sat.mean(axis=0)
        out["torque_saturation_fraction"] = {n: float(f) for n, f in zip(names, frac)}
        out["torque_saturated_ticks_fraction"] = float(np.mean(sat.max(axis=1)))
    else:
        out["torque_saturation_fraction"] = None
        notes["torque_saturation_fraction"] = "no controller tick was logged"
    return out


def _safety_metrics(built: Built) -> dict:
    """The run guard's peaks and bounds and the faults the validators detected."""
    out: dict = {}
    s = built.safety
    if s.guard is not None:
        lim = built.scenario.safety.limits()
        bounds = {
            "contact_force_N": lim.max_contact_force_N,
            "contact_torque_Nm": lim.max_contact_torque_Nm,
            "contact_tension_N": lim.max_tension_N,
            "object_excursion_m": lim.max_object_excursion_m,
        }
        if s.guard.internal_force_bound is not None:
            bounds["internal_force_error_N"] = s.guard.internal_force_bound
        out["guard"] = {
            q: {"peak": s.guard.peaks.get(q), "bound": b}
            for q, b in bounds.items()
            if q in s.guard.peaks
        }
    out["faults_detected"] = s.faults_detected()
    if s.monitor is not None:
        out["grasp_force_residual_max_N"] = s.monitor.residual_max_N
    return out


def write_plots(built: Built, sig: dict, out_dir: pathlib.Path) -> list[pathlib.Path]:
    """Joint angles, object pose and interaction force plots (PNG)."""
    h, setup = built.handles, built.setup
    names = h.joint_names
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


def evaluate(scenario: Scenario, *, duration: float | None = None) -> dict:
    """Runs a scenario and returns its metrics dict, with ``status`` and ``stop`` as in
    metrics.json, writing nothing (a sweep point). A safety stop is a result, not an error.

    Raises:
        SimulationError, ConfigError: an internal failure or a bad scenario.
    """
    scenario = with_duration(scenario, duration)
    built = build(scenario)
    stop = None
    try:
        sig = simulate(built, progress=False)
    except SafetyStop as err:
        if err.signals is None:
            return {"scenario": scenario.name, "status": err.status, "stop": err.record()}
        stop, sig = err, err.signals
    result: dict[str, Any] = {"status": "completed" if stop is None else stop.status}
    result.update(_stopped_metrics(built, sig, stop))
    result.update(_safety_metrics(built))
    result["stop"] = stop.record() if stop is not None else None
    _add_criteria(scenario, result)
    return result


def _add_criteria(scenario: Scenario, result: dict) -> None:
    """metrics.json ``criteria`` (each bound, value and verdict) and ``criteria_met``, for a
    scenario with ``criteria:`` (:mod:`drake_coop.runner.criteria`)."""
    if scenario.criteria:
        checked = check_criteria(scenario, result)
        result["criteria"] = checked
        result["criteria_met"] = criteria_met(checked)


def run(
    scenario: Scenario,
    out_dir,
    *,
    duration: float | None = None,
    meshcat: bool = True,
    progress: bool = True,
    meshcat_port: int | None = None,
) -> dict:
    """Runs a scenario and writes metrics.json, signals.npz, PNG plots and replay.html into out_dir.

    The outputs are written into a temporary folder next to ``out_dir`` and renamed onto it at
    the end (:mod:`drake_coop.runner.output`: only an empty folder or one drake-coop wrote is
    replaced). metrics.json always says how the run ended: ``"status"`` is "completed",
    "safety_stop", "diverged" or "timed_out" (with ``"stop"``: the quantity, value, bound, time
    and place), "interrupted" (SIGINT/SIGTERM: the signals and metrics up to then) or "failed"
    (``"error"``). Whatever ends the run, no temporary folder is left behind.

    Returns:
        The metrics dict (also written to metrics.json) of a completed run.

    Raises:
        SafetyStop (DivergenceError, SensorFault, TimedOut): the run stopped; its outputs up to
            the stop are written, ``err.result`` is the metrics dict.
        Interrupted: SIGINT/SIGTERM (or KeyboardInterrupt); outputs as for a stop.
        ConfigError: bad ``duration`` or ``out_dir`` (nothing is simulated or written).
        SimulationError: any other failure (metrics.json records it).
    """
    scenario = with_duration(scenario, duration)
    check_output(out_dir)
    # a bad or busy port is bad input: refused before anything is written
    mc = viz.start_meshcat(meshcat_port) if meshcat else None
    tmp = prepare_output(out_dir)
    kept = False  # the finished run stays in tmp when it cannot replace out_dir (named)
    try:
        try:
            result = _run_into(scenario, tmp, out_dir, None, mc, progress)
        except BaseException as err:
            record = {"scenario": scenario.name, "status": "failed", "error": str(err)}
            if isinstance(err, (SafetyStop, Interrupted)):
                record = getattr(err, "result", None) or {
                    "scenario": scenario.name,
                    "status": err.status,
                    "stop": err.record(),
                }
            try:
                with deferred():
                    (tmp / "metrics.json").write_text(json.dumps(_json_safe(record), indent=2))
                    commit_output(tmp, out_dir)
            except (OSError, ConfigError):
                pass  # the run's own error is the one to report
            raise
        try:
            with deferred():  # the outputs are replaced whole; a signal is acted on after it
                commit_output(tmp, out_dir)
        except (OSError, ConfigError):
            kept = True
            raise
        late = pending()
        if late is not None:  # SIGINT/SIGTERM while the finished run was written
            late.args = (f"{late} after the run completed (its outputs are complete)",)
            late.result = result
            raise late
    finally:
        if not kept:
            discard_output(tmp)  # a no-op once renamed onto out_dir
    return result


def with_duration(scenario: Scenario, duration) -> Scenario:
    """``scenario`` with its simulated time overridden (a copy), range-checked as a scenario's
    own duration is (:mod:`drake_coop._bounds`: the events and log samples over the run)."""
    if duration is None:
        return scenario
    import copy

    from drake_coop._bounds import check_bounds

    d = check_duration(duration)
    s = copy.deepcopy(scenario)
    s.simulation.duration = d
    try:
        check_bounds(s, events_only=True)
    except ConfigError as err:
        raise ConfigError(f"--duration {d:g}: {err}") from None
    return s


def _run_into(scenario, tmp, out_dir, duration, mc, progress) -> dict:
    out_dir = pathlib.Path(out_dir)
    built = build(scenario, meshcat=mc)
    if mc is not None:
        mc.StartRecording(
            frames_per_second=scenario.visualization.frame_rate,
            set_visualizations_while_recording=False,
        )
    stop = None
    try:
        sig = simulate(built, duration=duration, progress=progress)
    except (SafetyStop, Interrupted) as err:
        if err.signals is None:
            raise
        stop, sig = err, err.signals
    return write_run(built, sig, stop, tmp, out_dir, mc)


def write_run(built: Built, sig: dict, stop, tmp, out_dir, mc, extra: dict | None = None) -> dict:
    """Writes a finished (or stopped) run's outputs into ``tmp``: metrics.json (with ``extra``
    merged in), signals.npz, the plots and, with Meshcat ``mc`` recording, replay.html (the
    grasp-force arrows and friction cones added to the recording). Returns the metrics dict;
    re-raises ``stop`` (a SafetyStop or Interrupted, ``stop.result`` set) after writing.
    ``drake-coop run`` and ``drake-coop live`` write their folders through it."""
    out_dir = pathlib.Path(out_dir)
    scenario = built.scenario
    with deferred():  # outputs written whole: a signal here is acted on after the commit
        result: dict[str, Any] = {"status": "completed" if stop is None else stop.status}
        result.update(_stopped_metrics(built, sig, stop))
        result.update(_safety_metrics(built))
        result["stop"] = stop.record() if stop is not None else None
        _add_criteria(scenario, result)
        if extra:
            result.update(extra)
        if isinstance(stop, Interrupted):
            # the user is waiting: the metrics and signals so far, no plots or replay
            np.savez_compressed(
                tmp / "signals.npz", **{k: v for k, v in sig.items() if isinstance(v, np.ndarray)}
            )
            result["files"] = [str(pathlib.Path(out_dir) / "signals.npz")]
            (tmp / "metrics.json").write_text(json.dumps(_json_safe(result), indent=2))
            stop.result = result
            raise stop
        # compiled kernels: how many were compiled (first run after install) or loaded, and the time
        result["fast_path"] = cache_report()
        np.savez_compressed(
            tmp / "signals.npz", **{k: v for k, v in sig.items() if isinstance(v, np.ndarray)}
        )
        files = []
        if len(sig["t"]) > 1:
            try:
                files = write_plots(built, sig, tmp)
            except Exception as err:  # noqa: BLE001 - only a stopped run's last samples may fail
                if stop is None:
                    raise
                text = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
                result.setdefault("metrics_notes", {})["plots"] = f"not drawn: {text}"
        if mc is not None:
            step = max(
                1,
                int(
                    round(
                        1.0 / (scenario.visualization.frame_rate * scenario.simulation.log_period)
                    )
                ),
            )
            viz.add_force_arrows(
                mc,
                sig["t"][::step],
                sig.get("sensed_contact_points", sig["contact_points"])[::step],
                sig["contact_forces"][::step],
                [c.name for c in built.handles.contacts],
                scenario.visualization.force_arrow_scale,
            )
            grasp = built.handles.finger_grasp
            if "contact_state" in sig and grasp is not None:
                cs = sig["contact_state"][::step]
                viz.add_friction_cones(
                    mc,
                    sig["t"][::step],
                    sig["sensed_contact_points"][::step],
                    cs[:, :, 4:7],
                    cs[:, :, 3],
                    grasp.contact.friction,
                    FRICTION_CONE_HEIGHT_M,
                )
            mc.StopRecording()
            mc.PublishRecording()
            (tmp / "replay.html").write_text(mc.StaticHtml())
            files.append(tmp / "replay.html")
        result["files"] = [str(out_dir / f.name) for f in files]
        (tmp / "metrics.json").write_text(json.dumps(_json_safe(result), indent=2))
        if stop is not None:
            stop.result = result
            raise stop
        return result


def _json_safe(value):
    """``value`` with non-finite floats as None (metrics.json is strict JSON)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value
