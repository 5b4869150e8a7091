"""``drake-coop compare A B [...]``: the same metrics of several scenarios side by side.

Each scenario is run (:func:`drake_coop.runner.run`, into ``DIR/<name>/``). Then
``DIR/comparison.md`` gets two tables, and ``object_position.png``, ``joint_torque.png``,
``tracking_error.png`` and ``internal_force.png`` overlay the scenarios' signals.

* The metrics table has one column per scenario: tracking error (position and orientation, max
  and RMS), internal-force error, peak and RMS joint torque, the controller's tick time
  (:func:`tick_time`: median, and its ratio to the plant's derivatives timed in the same loop),
  the real-time factor, the run's status and, with ``analyze``, the stability margin (max Re λ
  of ``drake-coop analyze``).
* With ``robustness``, each scenario is rerun under the same perturbations, every rerun with the
  plant integrated at half the scenario's step (:data:`ROBUSTNESS_STEP_FACTOR`: with 1 ms
  explicit steps a 20 % lighter bar diverges numerically within 0.12 s under either humanoid
  controller; the half-step nominal run is the table's first row, so the perturbations' effect
  is read against it):

  * the object's mass −20 % and +20 %, unknown to the controller (its model keeps the nominal
    mass);
  * a 2 N bias on the first grasp-force component from 0.2 s;
  * 1 N σ noise on it;
  * the controller sampled at 5 ms, or at 1 ms if it already runs at 5 ms (the issue's
    "5 ms vs 1 ms").

  The reruns are one job on the sweep engine (Dask: a LocalCluster of ``workers`` processes or
  an existing ``scheduler``; :func:`drake_coop.sweep.engine.evaluate_scenarios`) and the fault
  injection of ``faults:``; they write no folders. The table gives the position and orientation
  error max, the internal-force error and the status.

The columns are read from each run's metrics.json under the names the controllers use. An
internal-force error is ``internal_force_error_max_N`` (outside the path's starts and stops:
Szewczyk's η on the planar cell, f12 on the humanoid transport for both controllers) or else
``interaction_force_error_max_after_settle_N`` (Abdallah's f12 on a step, the finger f_ij).
Orientation errors in degrees are converted to radians. A metric a scenario does not have is
"—".
"""

from __future__ import annotations

import copy
import math
import pathlib
from typing import Any

import numpy as np

from drake_coop.errors import ConfigError, SafetyStop
from drake_coop.runner.output import safe_name

__all__ = ["PERTURBATIONS", "compare", "write_comparison"]

#: The robustness perturbations: (label, what it changes).
PERTURBATIONS = (
    ("mass -20 %", "world.object_mass x 0.8, the controller's model nominal"),
    ("mass +20 %", "world.object_mass x 1.2, the controller's model nominal"),
    ("bias 2 N", "grasp_forces[0] + 2 N from 0.2 s"),
    ("noise 1 N", "grasp_forces[0] + N(0, 1 N)"),
    ("other sampling", "control_period 5 ms, or 1 ms for a controller already at 5 ms"),
)
#: The robustness reruns integrate the plant at this fraction of the scenario's max_step.
ROBUSTNESS_STEP_FACTOR = 0.5
#: The first row of the robustness table: the scenario itself at the robustness step.
NOMINAL = "nominal"
BIAS_N = 2.0
NOISE_SIGMA_N = 1.0
FAULT_START_S = 0.2
SLOW_PERIOD_S = 0.005
FAST_PERIOD_S = 0.001


def _get(m, *keys):
    for k in keys:
        v = m.get(k)
        if v is not None:
            return v
    return None


def _orientation_rad(m):
    v = m.get("object_orientation_error_max_rad")
    if v is not None:
        return float(v)
    v = m.get("object_orientation_error_max_deg")
    return None if v is None else math.radians(float(v))


def _internal_force_error(m):
    # a controller that reports the outside-transients error keeps it, even when a short run
    # has no sample for it ("—"): no other quantity stands in for it
    if "internal_force_error_max_N" in m:
        return m["internal_force_error_max_N"]
    return m.get("interaction_force_error_max_after_settle_N")


def _orientation_rms_rad(m):
    v = m.get("object_orientation_error_rms_rad")
    return None if v is None else float(v)


#: The metrics table's rows: (label, function of metrics.json, format).
ROWS = (
    ("status", lambda m: m.get("status"), "{}"),
    ("position error max [mm]", lambda m: _scale(m.get("object_position_error_max_m")), "{:.3f}"),
    ("position error RMS [mm]", lambda m: _scale(m.get("object_position_error_rms_m")), "{:.3f}"),
    ("orientation error max [rad]", _orientation_rad, "{:.4f}"),
    ("orientation error RMS [rad]", _orientation_rms_rad, "{:.4f}"),
    ("internal-force error max [N]", _internal_force_error, "{:.3f}"),
    ("joint torque peak [N·m]", lambda m: m.get("torque_peak_Nm"), "{:.2f}"),
    ("joint torque RMS [N·m]", lambda m: m.get("torque_rms_Nm"), "{:.2f}"),
    ("controller tick, median [µs]", lambda m: m.get("controller_tick_us"), "{:.1f}"),
    (
        "tick / plant derivatives (same run)",
        lambda m: m.get("controller_tick_ratio_to_plant_derivatives"),
        "{:.2f}",
    ),
    ("real-time factor", lambda m: m.get("real_time_factor"), "{:.2f}"),
    ("stability margin max Re λ [1/s]", lambda m: m.get("analysis_max_real_part"), "{:.4g}"),
    ("min damping ratio ζ", lambda m: m.get("analysis_min_damping_ratio"), "{:.3g}"),
    (
        "lightly damped modes (ζ < 0.05)",
        lambda m: m.get("analysis_lightly_damped_modes"),
        "{:d}",
    ),
)


def _scale(v, k=1e3):
    return None if v is None else float(v) * k


def _fmt(v, fmt):
    if v is None:
        return "—"
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)
    try:
        return fmt.format(v)
    except (TypeError, ValueError):
        return str(v)


#: Repetitions of the tick timing (the median is reported; the VM is noisy).
TICK_REPEATS = 301
#: The plant state and the time are nudged by this much between repetitions so that nothing is
#: cached [m, rad, s].
TICK_NUDGE = 1e-12


def tick_time(scenario) -> dict:
    """The median time of one control tick of a sampled controller: its systems' periodic
    updates (:attr:`~drake_coop.controllers.spec.ControllerSetup.tick_systems`), with the sensor
    and reference evaluations they pull, at the scenario's initial state; and as a reference
    timed in the same loop, the plant's time derivatives (the cost the plant adds per step).

    Returns:
        {"controller_tick_us", "plant_derivatives_us", "controller_tick_ratio_to_plant_derivatives"}
        (None values for a continuous controller).
    """
    import time

    from drake_coop.runner import build

    built = build(scenario, loggers=False)
    systems = built.setup.tick_systems
    if not systems:
        return {
            "controller_tick_us": None,
            "plant_derivatives_us": None,
            "controller_tick_ratio_to_plant_derivatives": None,
        }
    plant = built.handles.plant
    ctx = built.diagram.CreateDefaultContext()
    pctx = plant.GetMyMutableContextFromRoot(ctx)
    subs = [s.GetMyContextFromRoot(ctx) for s in systems]
    x0 = plant.GetPositionsAndVelocities(pctx)
    t0_ = ctx.get_time()
    tick, deriv = [], []
    for i in range(TICK_REPEATS):
        # a new state and time: nothing of the tick (sensor, references, planner) is cached
        plant.SetPositionsAndVelocities(pctx, x0 + (i % 2) * TICK_NUDGE)
        ctx.SetTime(t0_ + (i % 2) * TICK_NUDGE)
        t0 = time.perf_counter()
        for system, sub in zip(systems, subs):
            system.EvalUniquePeriodicDiscreteUpdate(sub)
        t1 = time.perf_counter()
        if plant.time_step() > 0.0:
            plant.EvalUniquePeriodicDiscreteUpdate(pctx)
        else:
            plant.EvalTimeDerivatives(pctx)
        t2 = time.perf_counter()
        tick.append(t1 - t0)
        deriv.append(t2 - t1)
    tick_us, deriv_us = 1e6 * float(np.median(tick)), 1e6 * float(np.median(deriv))
    return {
        "controller_tick_us": tick_us,
        "plant_derivatives_us": deriv_us,
        "controller_tick_ratio_to_plant_derivatives": tick_us / deriv_us,
    }


def _run(scenario, out_dir, duration):
    from drake_coop.runner import run

    try:
        return run(scenario, out_dir, duration=duration, meshcat=False, progress=False)
    except SafetyStop as err:
        return err.result if getattr(err, "result", None) else {"status": err.status}


def _nominal_mass(scenario) -> float:
    from drake_coop.runner import build

    body: Any = build(scenario, loggers=False).handles.object_body
    return float(body.default_mass())


def perturbed(scenario, label: str):
    """A copy of ``scenario`` under the robustness perturbation ``label`` (or :data:`NOMINAL`:
    none), its plant step scaled by :data:`ROBUSTNESS_STEP_FACTOR`.

    Raises:
        ConfigError: the perturbation does not apply (e.g. no sampled controller).
    """
    from drake_coop.systems.fault_injector import FaultConfig

    s = copy.deepcopy(scenario)
    s.simulation.max_step = scenario.simulation.max_step * ROBUSTNESS_STEP_FACTOR
    cfg = s.controller.config
    if label == NOMINAL:
        pass
    elif label.startswith("mass"):
        m = _nominal_mass(scenario)
        if hasattr(cfg, "object_mass"):
            cfg.object_mass = m  # the controller's model keeps the nominal mass
        s.world.object_mass = m * (0.8 if "-" in label else 1.2)
    elif label.startswith("bias"):
        s.faults = [
            *s.faults,
            FaultConfig(kind="bias", index=0, value=BIAS_N, start_s=FAULT_START_S),
        ]
        s.safety.consistency_monitor = False  # the effect on the loop, not the detection
    elif label.startswith("noise"):
        s.faults = [*s.faults, FaultConfig(kind="noise", index=0, sigma=NOISE_SIGMA_N, seed=1)]
        s.safety.consistency_monitor = False
    elif label.startswith("other sampling"):
        period = getattr(cfg, "control_period", 0.0)
        if not period > 0.0:
            raise ConfigError(f"{label}: controller '{s.controller.type}' is not sampled")
        cfg.control_period = FAST_PERIOD_S if period == SLOW_PERIOD_S else SLOW_PERIOD_S
    else:
        raise ConfigError(f"perturbation: unknown {label!r}")
    s.validate()
    return s


def compare(
    names,
    out_dir,
    *,
    duration: float | None = None,
    analyze: bool = False,
    robustness: bool = False,
    progress: bool = True,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
) -> dict:
    """Runs the scenarios (names or paths) and writes ``comparison.md`` and the plots into
    ``out_dir`` (see the module docstring); returns {"metrics": {name: metrics}, "robustness":
    {name: {label: metrics}}, "files": [...]}.

    The robustness reruns are one job on the sweep engine
    (:func:`drake_coop.sweep.engine.evaluate_scenarios`): a LocalCluster of ``workers``
    processes (default: the core count), an existing scheduler, or ``client``.

    Raises:
        ConfigError / ScenarioError: a scenario that does not load, fewer than two scenarios.
    """
    from drake_coop.scenario import load_scenario

    if len(names) < 2:
        raise ConfigError(f"compare: expected at least two scenarios, got {len(names)}")
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scenarios = [load_scenario(n) for n in names]
    labels = [s.name for s in scenarios]
    if len(set(labels)) != len(labels):
        raise ConfigError(f"compare: the scenarios' names repeat: {labels}")
    metrics: dict[str, dict] = {}
    robust: dict[str, dict] = {}
    for s in scenarios:
        if progress:
            print(f"  running {s.name}", flush=True)
        m = _run(s, out / safe_name(s.name), duration)
        m.update(tick_time(s))
        if analyze:
            from drake_coop.analysis.analyze import analyze as run_analysis

            try:
                a = run_analysis(s)
                m["analysis_max_real_part"] = a.get("max_real_part")
                m["analysis_min_damping_ratio"] = a.get("min_damping_ratio")
                m["analysis_lightly_damped_modes"] = len(a.get("lightly_damped_modes", []))
            except Exception as err:  # noqa: BLE001 - reported in the table, the compare goes on
                m["analysis_error"] = str(err).splitlines()[0]
        metrics[s.name] = m
    if robustness:
        from drake_coop.sweep.engine import evaluate_scenarios

        runs = {}
        for s in scenarios:
            robust[s.name] = {}
            for label, _ in ((NOMINAL, ""), *PERTURBATIONS):
                try:
                    p = perturbed(s, label)
                except ConfigError as err:
                    robust[s.name][label] = {"status": f"n/a ({err})"}
                    continue
                if duration is not None:
                    p.simulation.duration = float(duration)
                runs[(s.name, label)] = p
        if progress:
            print(f"  robustness: {len(runs)} runs on the sweep engine", flush=True)
        rows = evaluate_scenarios(
            runs, workers=workers, scheduler=scheduler, progress=progress, client=client
        )
        for (name, label), row in rows.items():
            robust[name][label] = row
    files = write_comparison(out, metrics, robust)
    files += _plots(out, labels)
    return {"metrics": metrics, "robustness": robust, "files": [str(f) for f in files]}


def write_comparison(out, metrics: dict, robust: dict) -> list[pathlib.Path]:
    """Writes ``comparison.md`` (the metrics table, and the robustness table when given)."""
    names = list(metrics)
    lines = ["# Comparison", "", "| metric | " + " | ".join(f"`{n}`" for n in names) + " |"]
    lines.append("|---|" + "---|" * len(names))
    for label, fn, fmt in ROWS:
        lines.append(f"| {label} | " + " | ".join(_fmt(fn(metrics[n]), fmt) for n in names) + " |")
    if robust:
        lines += [
            "",
            "## Robustness: the same perturbations for every scenario",
            "",
            f"Every run of this table integrates the plant at {ROBUSTNESS_STEP_FACTOR:g} × the "
            "scenario's step.",
            "",
            "Each cell: position error max [mm] / orientation error max [rad] / internal-force "
            "error max [N] / status.",
            "",
            "| perturbation | " + " | ".join(f"`{n}`" for n in names) + " |",
            "|---|" + "---|" * len(names),
        ]
        nominal = (NOMINAL, f"the scenario, plant step × {ROBUSTNESS_STEP_FACTOR:g}")
        for label, what in (nominal, *PERTURBATIONS):
            cells = []
            for n in names:
                m = robust.get(n, {}).get(label, {})
                cells.append(
                    f"{_fmt(_scale(m.get('object_position_error_max_m')), '{:.3f}')} / "
                    f"{_fmt(_orientation_rad(m), '{:.4f}')} / "
                    f"{_fmt(_internal_force_error(m), '{:.3f}')} / {m.get('status', '—')}"
                )
            lines.append(f"| {label} ({what}) | " + " | ".join(cells) + " |")
    path = pathlib.Path(out) / "comparison.md"
    path.write_text("\n".join(lines) + "\n")
    return [path]


def _plots(out, names) -> list[pathlib.Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_coop.plots import save_figure

    sigs = {}
    for n in names:
        f = pathlib.Path(out) / n / "signals.npz"
        if f.exists():
            sigs[n] = np.load(f)
    files: list[pathlib.Path] = []
    if not sigs:
        return files
    fig, axes = plt.subplots(3, 1, figsize=(7, 6), sharex=True)
    for n, s in sigs.items():
        p = s["object_position"]
        for i, ax in enumerate(axes):
            ax.plot(s["t"], 1e3 * (p[:, i] - p[0, i]), label=n)
    for ax, c in zip(axes, "xyz"):
        ax.set_ylabel(f"Δ{c} [mm]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title("object position from its start")
    axes[-1].set_xlabel("t [s]")
    files.append(pathlib.Path(out) / "object_position.png")
    save_figure(fig, files[-1])

    def line_plot(name, curves, ylabel, title, log=False):
        fig, ax = plt.subplots(figsize=(7, 3))
        for label, (t, y) in curves.items():
            (ax.semilogy if log else ax.plot)(t, y, label=label)
        ax.set_ylabel(ylabel)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3, which="both" if log else "major")
        ax.legend(fontsize=8)
        ax.set_title(title)
        files.append(pathlib.Path(out) / name)
        save_figure(fig, files[-1])

    line_plot(
        "joint_torque.png",
        {
            n: (s["t"][: len(s["actuation"])], np.linalg.norm(s["actuation"], axis=1))
            for n, s in sigs.items()
            if "actuation" in s
        },
        "‖τ‖ [N·m]",
        "joint torque norm",
    )
    tracked = {}
    for n, s in sigs.items():
        if "object_position_desired" in s:
            err = np.linalg.norm(s["object_position"] - s["object_position_desired"], axis=1)
            tracked[n] = (s["t"], np.maximum(1e3 * err, 1e-6))
    if tracked:
        line_plot(
            "tracking_error.png",
            tracked,
            "‖p − p_des‖ [mm]",
            "object position tracking error",
            log=True,
        )
    forced = {}
    for n, s in sigs.items():
        f = s["internal_force"] if "internal_force" in s else s.get("interaction_force")
        if f is not None:
            forced[n] = (s["t"][: len(f)], f)
    if forced:
        line_plot(
            "internal_force.png",
            forced,
            "internal force [N]",
            "internal force (each controller's own definition, see its metrics)",
        )
    return files
