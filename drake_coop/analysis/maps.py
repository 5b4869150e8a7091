"""Stability maps: sweep two gains on a grid, linearize at every point, plot and tabulate.

One equilibrium is found for the scenario's nominal gains (the swept gains — damping, force-loop
gains, target masses — do not move the static equilibrium, and each point is Newton-refined
anyway); every grid point then rebuilds the analysis diagram with its gains, refines the
equilibrium and linearizes by autodiff. Points run in parallel over the machine's cores.

A point is stable when every mode decays apart from the structural zeros and the neutral
directions the scenario's structure predicts (``expected_zeros``, e.g. the contact task's free
object direction); points whose evaluation failed are marked as such, not as unstable.
Sampled maps (period maps) integrate the plant with the scenario's step refined
``ANALYSIS_REFINEMENT`` times, so the verdict is the sampled-data loop's, and also with the
scenario's own step: points stable only with the refined step are circled — there the
scenario's integrator is not converged and its growth is numerical.

Presets (:data:`MAPS`):

* ``transport_force_loop`` — b and k_F of Szewczyk's F_y¹ loop in the transport task, with the
  sufficient boundary of Eq. (25), b(b + 1/k_F) = m k.
* ``contact_mass_damping`` — the target mass m of arm 2 (the F_y² loop, which violates Eq. 25 as
  printed) against the contact damping ratio ζ_c = c / (2√(k_c m_object)) of the point contacts.
* ``object_impedance`` — Abdallah's translational object damping B_o against stiffness K_o.
"""

from __future__ import annotations

import csv
import dataclasses as dc
import multiprocessing
import os
import pathlib
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from drake_coop.errors import SimulationError, UnknownNameError


@dc.dataclass
class Axis:
    """One swept parameter: a label, its grid values and how it sets the scenario."""

    label: str
    values: np.ndarray
    overrides: Callable[[float], dict]  # value -> {dotted path: value}


@dc.dataclass
class MapSpec:
    name: str
    scenario: str
    x: Axis
    y: Axis
    expected_zeros: int = 0
    # (x, y) -> margin (> 0: the sufficient condition holds), or None
    analytic: Callable[[float, float], float] | None = None
    analytic_label: str = ""
    disable_disturbance: bool = False
    sampled: bool = False  # analyze the sampled loop (period map) instead of the continuous variant


def _scalar(path):
    return lambda v: {path: float(v)}


def _mass(arm):
    return lambda v: {
        f"controller.distributed_impedance.{arm}.x.mass": float(v),
        f"controller.distributed_impedance.{arm}.y.mass": float(v),
    }


def _contact_damping(k_c=1.0e5, m_obj=0.5):
    return lambda z: {"world.grasp.translational_damping": float(2.0 * z * np.sqrt(k_c * m_obj))}


def _object_gain(field, angular):
    return lambda v: {f"controller.object_impedance.{field}": [float(v)] * 3 + list(angular)}


def _eq25(m, k):
    def margin(b, kf):
        lhs = b * (b + 1.0 / kf)
        return (lhs - m * k) / (lhs + m * k)

    return margin


MAPS = {
    "transport_force_loop": MapSpec(
        "transport_force_loop",
        "szewczyk_transport",
        Axis(
            "b of F_y¹ [N·s/m]",
            np.geomspace(5.0, 3000.0, 10),
            _scalar("controller.distributed_impedance.arm1.y.damping"),
        ),
        Axis(
            "k_F of F_y¹ [m/(s·N)]",
            np.geomspace(1e-3, 1.0, 10),
            _scalar("controller.distributed_impedance.arm1.y.force_gain"),
        ),
        analytic=_eq25(45.0, 6200.0),
        analytic_label="Eq. (25): b(b + 1/k_F) = m k",
    ),
    "contact_mass_damping": MapSpec(
        "contact_mass_damping",
        "szewczyk_contact",
        Axis("target mass m of arm 2 [kg]", np.linspace(20.0, 80.0, 9), _mass("arm2")),
        Axis("contact damping ratio ζ_c", np.geomspace(0.01, 0.4, 9), _contact_damping()),
        expected_zeros=1,
        sampled=True,
        analytic=lambda m, z: _eq25(m, 5400.0)(85.0, 6e-3),
        analytic_label="Eq. (25) for F_y² (fails everywhere)",
    ),
    "object_impedance": MapSpec(
        "object_impedance",
        "abdallah_object_impedance_step",
        Axis(
            "B_o translational [N·s/m]",
            np.geomspace(1.0, 300.0, 8),
            _object_gain("object_damping", [3.0] * 3),
        ),
        Axis(
            "K_o translational [N/m]",
            np.geomspace(10.0, 3000.0, 8),
            _object_gain("object_stiffness", [5.0] * 3),
        ),
        expected_zeros=3,
        disable_disturbance=True,
    ),
}


# ------------------------------------------------------------------------------- the workers

_WORK: dict[str, Any] = {}


def _init_worker(scenario, x_eq, hold, expected_zeros, sampled):
    _WORK.update(
        scenario=scenario, x_eq=x_eq, hold=hold, expected_zeros=expected_zeros, sampled=sampled
    )


def _evaluate_sampled(i, j, overrides):
    import copy

    from drake_coop.analysis.analyze import ANALYSIS_REFINEMENT, integrator_setup
    from drake_coop.analysis.linearize import sampled_linearization, set_by_path
    from drake_coop.analysis.report import stability_report
    from drake_coop.runner import build

    s = copy.deepcopy(_WORK["scenario"])
    for path, value in overrides.items():
        set_by_path(s, path, value)
    s.validate()
    built = build(s, loggers=False)
    ctx = built.diagram.CreateDefaultContext()
    t, xc, xd = _WORK["x_eq"]
    ctx.SetTime(t)
    ctx.SetContinuousState(xc)
    for g, v in enumerate(xd):
        ctx.SetDiscreteState(g, v)
    period = s.controller.control_period
    model = sampled_linearization(
        built.diagram, ctx, period, configure=integrator_setup(s, ANALYSIS_REFINEMENT)
    )
    rep = stability_report(model, expected_zeros=_WORK["expected_zeros"])
    try:  # the same period map with the scenario's own integration step (what `run` does)
        own = stability_report(
            sampled_linearization(built.diagram, ctx, period, configure=integrator_setup(s)),
            expected_zeros=_WORK["expected_zeros"],
        ).stable_excluding_neutral
    except SimulationError:
        own = (
            None  # the scenario's integrator fails over one period: shown as such, not as a verdict
        )
    return i, j, rep.max_real_part, rep.stable_excluding_neutral, model.equilibrium_residual, own


def _evaluate(task):
    """One grid point: (i, j, overrides) -> (i, j, max real part, stable, residual, stable with the
    scenario's integrator (sampled maps; None otherwise))."""
    from drake_coop.analysis.linearize import Linearizer, analysis_scenario, find_equilibrium
    from drake_coop.analysis.report import stability_report
    from drake_coop.runner import build

    i, j, overrides = task
    try:
        if _WORK["sampled"]:
            return _evaluate_sampled(i, j, overrides)
        s = analysis_scenario(_WORK["scenario"], **overrides)
        built = build(s, loggers=False)
        ctx = built.diagram.CreateDefaultContext()
        ctx.SetTime(_WORK["hold"])
        ctx.SetContinuousState(_WORK["x_eq"])
        ctx, residual = find_equilibrium(built.diagram, ctx, settle_time=0.0)
        model = Linearizer(built.diagram).linearize(ctx, cross_check=False)
        rep = stability_report(model, expected_zeros=_WORK["expected_zeros"])
        return i, j, rep.max_real_part, rep.stable_excluding_neutral, residual, None
    except Exception as err:  # a failing point is reported (as "failed"), not fatal
        return i, j, float("nan"), None, repr(err), None


def _progress(done, total, start):
    width = 30
    k = int(width * done / total)
    rate = done / max(time.time() - start, 1e-9)
    sys.stderr.write(f"\r  [{'#' * k}{'.' * (width - k)}] {done}/{total} points, {rate:.1f}/s")
    sys.stderr.flush()


@dc.dataclass
class MapResult:
    spec: MapSpec
    max_real_part: np.ndarray  # (len(y), len(x))
    stable: np.ndarray
    residual: np.ndarray
    failed: np.ndarray = None  # points whose evaluation raised (neither stable nor unstable)
    #: sampled maps: the verdict with the scenario's own integration step, 1/0, NaN where it
    #: fails (``stable`` is that of the refined, converged integration; where they differ, the
    #: difference is numerical)
    scenario_integrator_stable: np.ndarray = None

    def to_csv(self, path):
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            own = self.scenario_integrator_stable
            w.writerow(
                [
                    self.spec.x.label,
                    self.spec.y.label,
                    "max_real_part_1_per_s",
                    "stable",
                    "equilibrium_residual",
                    "analytic_margin",
                ]
                + (["stable_with_scenario_integrator"] if own is not None else [])
            )
            for j, yv in enumerate(self.spec.y.values):
                for i, xv in enumerate(self.spec.x.values):
                    a = self.spec.analytic(xv, yv) if self.spec.analytic else ""
                    failed = self.failed is not None and self.failed[j, i]
                    state = "failed" if failed else bool(self.stable[j, i])
                    row = [xv, yv, self.max_real_part[j, i], state, self.residual[j, i], a]
                    if own is not None:
                        row.append("failed" if failed or np.isnan(own[j, i]) else bool(own[j, i]))
                    w.writerow(row)


def sampled_steady_state(scenario):
    """The nominal sampled run's state at the end, with the converged plant integration of
    :func:`~drake_coop.analysis.analyze.settle_sampled`: (time, continuous state, discrete groups).

    Raises:
        SimulationError: the nominal run diverges (a map needs a periodic steady state).
    """
    from drake_coop.analysis.analyze import settle_sampled
    from drake_coop.runner import build

    built = build(scenario, loggers=False)
    ctx, diverged = settle_sampled(
        scenario, built, max(built.setup.hold_time, scenario.simulation.duration)
    )
    if diverged is not None:
        raise SimulationError(
            f"stability map: the nominal run of '{scenario.name}' diverges at "
            f"t = {diverged[0]:.3f} s ({diverged[1]})"
        )
    return (
        ctx.get_time(),
        ctx.get_continuous_state_vector().CopyToVector(),
        [
            ctx.get_discrete_state(g).get_value().copy()
            for g in range(ctx.num_discrete_state_groups())
        ],
    )


def equilibrium_state(scenario):
    """The nominal scenario's equilibrium (continuous analysis variant): state vector and time."""
    from drake_coop.analysis.analyze import sampled_seed
    from drake_coop.analysis.linearize import analysis_scenario, find_equilibrium
    from drake_coop.runner import build

    built = build(analysis_scenario(scenario), loggers=False)
    hold = built.setup.hold_time
    if hold and scenario.controller.is_sampled:
        ctx, _, diverged = sampled_seed(scenario, built)
        if diverged:
            raise SimulationError(f"stability map: {diverged}")
        ctx, _ = find_equilibrium(built.diagram, ctx, settle_time=0.0)
    else:
        ctx, _ = find_equilibrium(built.diagram, settle_time=scenario.simulation.duration)
    return ctx.get_continuous_state_vector().CopyToVector(), ctx.get_time()


def stability_map(
    name: str, *, processes: int | None = None, grid: int | None = None, progress: bool = True
):
    """Computes a preset map (see :data:`MAPS`); ``grid`` overrides the number of values per
    axis."""
    from drake_coop.scenario import load_scenario

    if name not in MAPS:
        raise UnknownNameError(f"map: expected one of {sorted(MAPS)}, got {name!r}")
    spec = MAPS[name]
    if grid:
        spec = dc.replace(
            spec,
            x=dc.replace(spec.x, values=_regrid(spec.x.values, grid)),
            y=dc.replace(spec.y, values=_regrid(spec.y.values, grid)),
        )
    scenario = load_scenario(spec.scenario)
    if spec.disable_disturbance:
        scenario.disturbance.enabled = False
    if spec.sampled:
        x_eq, hold = sampled_steady_state(scenario), 0.0
    else:
        x_eq, hold = equilibrium_state(scenario)
    tasks = [
        (i, j, {**spec.x.overrides(xv), **spec.y.overrides(yv)})
        for j, yv in enumerate(spec.y.values)
        for i, xv in enumerate(spec.x.values)
    ]
    shape = (len(spec.y.values), len(spec.x.values))
    re, st, res = np.full(shape, np.nan), np.zeros(shape, bool), np.full(shape, np.nan)
    failed = np.zeros(shape, bool)
    own = np.full(shape, np.nan) if spec.sampled else None  # 1 stable, 0 unstable, NaN failed
    processes = processes or os.cpu_count() or 1
    ctx = multiprocessing.get_context("fork")
    start = time.time()
    with ctx.Pool(
        processes,
        initializer=_init_worker,
        initargs=(scenario, x_eq, hold, spec.expected_zeros, spec.sampled),
    ) as pool:
        for k, (i, j, r, s, q, o) in enumerate(pool.imap_unordered(_evaluate, tasks), start=1):
            re[j, i], st[j, i], failed[j, i] = r, bool(s), s is None
            if own is not None and o is not None:
                own[j, i] = float(bool(o))
            res[j, i] = q if isinstance(q, float) else np.nan
            if progress:
                _progress(k, len(tasks), start)
    if progress:
        sys.stderr.write("\n")
    return MapResult(spec, re, st, res, failed, own)


def _regrid(values, n):
    v = np.asarray(values, float)
    if np.all(v > 0) and v[-1] / v[0] > 20:
        return np.geomspace(v[0], v[-1], n)
    return np.linspace(v[0], v[-1], n)


def plot_map(result: MapResult, path: pathlib.Path):
    """The stable / unstable regions (from the eigenvalues) with the analytic boundary over them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    from drake_coop.plots import save_figure

    spec = result.spec
    X, Y = np.meshgrid(spec.x.values, spec.y.values)
    fig, ax = plt.subplots(figsize=(6.8, 5.6))
    state = result.stable.astype(float)
    if result.failed is not None:
        state[result.failed] = 0.5
    ax.pcolormesh(
        X,
        Y,
        state,
        cmap=ListedColormap(["#e8a0a0", "#cccccc", "#a0d8a0"]),
        shading="nearest",
        vmin=0,
        vmax=1,
    )
    for (j, i), s in np.ndenumerate(result.stable):
        ax.plot(spec.x.values[i], spec.y.values[j], "o" if s else "x", color="k", ms=3)
    if result.failed is not None and result.failed.any():
        ax.plot([], [], "s", color="#cccccc", label="evaluation failed")
    own = result.scenario_integrator_stable
    if own is not None:
        ok = ~result.failed if result.failed is not None else np.ones(own.shape, bool)
        marks = (
            (
                result.stable & (own == 0.0) & ok,
                "o",
                "#b00000",
                "unstable only with the scenario's integration step (numerical)",
            ),
            (
                ~result.stable & (own == 1.0) & ok,
                "D",
                "#0050b0",
                "stable only with the scenario's integration step (it hides an instability)",
            ),
            (np.isnan(own) & ok, "s", "#808080", "the scenario's integration step fails"),
        )
        for mask, marker, colour, label in marks:
            for (j, i), hit in np.ndenumerate(mask):
                if hit:
                    ax.plot(
                        spec.x.values[i],
                        spec.y.values[j],
                        marker,
                        mfc="none",
                        mec=colour,
                        ms=8,
                        mew=1.2,
                    )
            if mask.any():
                ax.plot([], [], marker, mfc="none", mec=colour, ms=8, mew=1.2, label=label)
    if spec.analytic is not None:
        xs = (
            np.geomspace(spec.x.values[0], spec.x.values[-1], 200)
            if spec.x.values[-1] / spec.x.values[0] > 20
            else np.linspace(spec.x.values[0], spec.x.values[-1], 200)
        )
        ys = (
            np.geomspace(spec.y.values[0], spec.y.values[-1], 200)
            if spec.y.values[-1] / spec.y.values[0] > 20
            else np.linspace(spec.y.values[0], spec.y.values[-1], 200)
        )
        XX, YY = np.meshgrid(xs, ys)
        M = np.vectorize(spec.analytic)(XX, YY)
        if np.nanmin(M) < 0 < np.nanmax(M):
            ax.contour(XX, YY, M, levels=[0.0], colors="b", linewidths=1.5)
        ax.plot([], [], color="b", label=spec.analytic_label + " (sufficient)")
    for axis, setter in ((spec.x, ax.set_xscale), (spec.y, ax.set_yscale)):
        if axis.values[-1] / axis.values[0] > 20:
            setter("log")
    ax.plot([], [], "s", color="#a0d8a0", label="stable (linearization)")
    ax.plot([], [], "s", color="#e8a0a0", label="unstable (linearization)")
    ax.set_xlabel(spec.x.label)
    ax.set_ylabel(spec.y.label)
    ax.set_title(
        f"stability map: {spec.name}"
        + (" (sampled loop, period map)" if spec.sampled else " (continuous controllers)"),
        fontsize=10,
    )
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    save_figure(fig, path)
