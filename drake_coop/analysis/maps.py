"""Stability maps: the per-point linearization of a grid over two gains, and its plot and table.

The grids are sweep specs (``diagrams/sweeps/*.yaml``, run by :mod:`drake_coop.sweep` on Dask;
``drake-coop map NAME`` runs one). One equilibrium is found for the scenario's nominal gains
(:func:`equilibrium_state`, or :func:`sampled_steady_state` for period maps: the swept gains —
damping, force-loop gains, target masses — do not move the static equilibrium, and each point
is Newton-refined anyway); every point then rebuilds the analysis diagram with its gains,
refines the equilibrium and linearizes by autodiff (:func:`point_stability`).

A point is stable when every mode decays apart from the structural zeros and the neutral
directions the scenario's structure predicts (``expected_zeros``, e.g. the contact task's free
object direction); points whose evaluation failed are marked as such, not as unstable.
Sampled maps (period maps) integrate the plant with the scenario's step refined
``ANALYSIS_REFINEMENT`` times, so the verdict is the sampled-data loop's, and also with the
scenario's own step: points stable only with the refined step are circled — there the
scenario's integrator is not converged and its growth is numerical.

Shipped maps (``diagrams/sweeps/``):

* ``transport_force_loop`` — b and k_F of Szewczyk's F_y¹ loop in the transport task, with the
  sufficient boundary of Eq. (25), b(b + 1/k_F) = m k.
* ``contact_mass_damping`` — the target mass m of arm 2 (the F_y² loop, which violates Eq. 25 as
  printed) against the contact damping c = 2 ζ_c √(k_c m_object) of the point contacts.
* ``object_impedance`` — Abdallah's translational object damping B_o against stiffness K_o.
* ``humanoid_force_loop`` — b and k_F of the right hand's squeeze loop of the 3-D distributed
  impedance on the humanoid, with the boundary of Eq. (25) (m = 10 kg, k = 4000 N/m).
"""

from __future__ import annotations

import csv
import dataclasses as dc
import pathlib
from collections.abc import Callable

import numpy as np

from drake_coop.errors import SimulationError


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


# ------------------------------------------------------------------------- one grid point


def point_stability(scenario, seed_state, *, expected_zeros: int = 0, sampled: bool = False):
    """The linearized verdict of one scenario from a shared seed state (a sweep point).

    Continuous (default): ``seed_state`` = (x_eq, t) of :func:`equilibrium_state`; the analysis
    variant of ``scenario`` starts there, Newton-refines its equilibrium and linearizes by
    autodiff. Sampled: ``seed_state`` = (t, continuous state, discrete groups) of
    :func:`sampled_steady_state`; the period map by finite differences with the plant
    integrated ``ANALYSIS_REFINEMENT`` times finer, and again with the scenario's own step.

    Returns:
        {"stable", "max_real_part", "residual", "stable_with_scenario_integrator" (None for
        continuous maps, or when the scenario's step fails over one period),
        "min_damping_ratio" (of the decaying non-structural modes, None if none),
        "conditions" (the controller's analytic
        conditions, {name: {"ok", "margin"}}, e.g. Szewczyk Eq. (25))}.
    """
    from drake_coop.analysis.analyze import ANALYSIS_REFINEMENT, integrator_setup
    from drake_coop.analysis.linearize import (
        Linearizer,
        analysis_scenario,
        find_equilibrium,
        sampled_linearization,
    )
    from drake_coop.analysis.report import stability_report
    from drake_coop.runner import build

    if sampled:
        built = build(scenario, loggers=False)
        ctx = built.diagram.CreateDefaultContext()
        t, xc, xd = seed_state
        ctx.SetTime(t)
        ctx.SetContinuousState(xc)
        for g, v in enumerate(xd):
            ctx.SetDiscreteState(g, v)
        period = scenario.controller.control_period
        model = sampled_linearization(
            built.diagram, ctx, period, configure=integrator_setup(scenario, ANALYSIS_REFINEMENT)
        )
        rep = stability_report(model, expected_zeros=expected_zeros)
        try:  # the same period map with the scenario's own integration step (what `run` does)
            own = stability_report(
                sampled_linearization(
                    built.diagram, ctx, period, configure=integrator_setup(scenario)
                ),
                expected_zeros=expected_zeros,
            ).stable_excluding_neutral
        except SimulationError:
            own = None  # the scenario's integrator fails over one period: not a verdict
        return {
            "stable": bool(rep.stable_excluding_neutral),
            "max_real_part": float(rep.max_real_part),
            "residual": float(model.equilibrium_residual),
            "stable_with_scenario_integrator": own,
            "min_damping_ratio": rep.min_damping_ratio,
            "conditions": dict(built.setup.stability_conditions),
        }
    s = analysis_scenario(scenario)
    built = build(s, loggers=False)
    ctx = built.diagram.CreateDefaultContext()
    x_eq, hold = seed_state
    ctx.SetTime(hold)
    ctx.SetContinuousState(x_eq)
    ctx, residual = find_equilibrium(built.diagram, ctx, settle_time=0.0)
    model = Linearizer(built.diagram).linearize(ctx, cross_check=False)
    rep = stability_report(model, expected_zeros=expected_zeros)
    return {
        "stable": bool(rep.stable_excluding_neutral),
        "max_real_part": float(rep.max_real_part),
        "residual": float(residual),
        "stable_with_scenario_integrator": None,
        "min_damping_ratio": rep.min_damping_ratio,
        "conditions": dict(built.setup.stability_conditions),
    }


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
