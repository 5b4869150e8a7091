"""`drake-coop analyze`: linearize a scenario's closed loop at its final equilibrium and report.

The scenario is turned into its analysis variant (continuous controllers, RPY object joint),
settled by simulating its duration, refined to ẋ = 0 by Newton, linearized by autodiff and by
finite differences (their relative difference is reported), and its modes are classified. For
scenarios whose controllers are sampled, the one-period map of the sampled loop is analyzed
too (spectral radius). Distributed-impedance scenarios also report Szewczyk's analytic
conditions next to the linearization's verdict.
"""

from __future__ import annotations

import json
import pathlib

import numpy as np
from pydrake.multibody.tree import RpyFloatingJoint
from pydrake.systems.analysis import Simulator

from drake_coop.analysis.linearize import (
    Linearizer,
    analysis_scenario,
    find_equilibrium,
    sampled_linearization,
    transfer_state,
)
from drake_coop.analysis.report import pole_plot, stability_report
from drake_coop.errors import DrakeCoopError, SimulationError
from drake_coop.runner import build, configure_integrator


def is_discrete_world(scenario) -> bool:
    """True when the scenario's world is a discrete plant (frictional contact on SAP): its loop
    is analysed by the sampled period map, not by a continuous linearization."""
    from pydrake.systems.framework import DiagramBuilder

    from drake_coop.plant.shorthands import add_world

    return add_world(DiagramBuilder(), scenario).plant.time_step() > 0.0


def expected_structural_zeros(built, context) -> dict | None:
    """The zero eigenvalues the controller's structure predicts (its ControllerSetup says), or
    None."""
    fn = built.setup.structural_zeros
    return fn(context) if fn is not None else None


def analyze(
    scenario, *, settle_time: float | None = None, out_dir=None, sampled: bool | None = None
) -> dict:
    """Runs the analysis of one scenario; returns the JSON-ready result (see module docstring).

    Keys: ``stable``, ``max_real_part``, ``eigenvalues``, ``method``,
    ``autodiff_vs_fd_max_rel_diff``, ``equilibrium_residual``, ``structural_zeros`` (+ the
    expected count and reason), ``slowest_mode``, ``fastest_mode``, ``offending_modes``,
    ``verdict``, and ``szewczyk_conditions`` / ``sampled`` where they apply.
    """
    if is_discrete_world(scenario):
        return _analyze_discrete(scenario, settle_time, out_dir)
    analysis = analysis_scenario(scenario)
    built = build(analysis, loggers=False)
    hold = built.setup.hold_time
    start = None
    settle = scenario.simulation.duration if settle_time is None else float(settle_time)
    do_sampled = (
        sampled is None and scenario.controller.is_sampled and built.handles.planar
    ) or sampled
    settled = None
    diverged = None
    if hold and scenario.controller.is_sampled:
        start, settled, diverged = sampled_seed(scenario, built)
        # the sampled run has settled (or the start is at rest): only Newton refines —
        # settling an unstable continuous variant would diverge
        settle = 0.0 if settle_time is None else float(settle_time)
    ctx, residual = find_equilibrium(built.diagram, start, settle_time=settle)
    model = Linearizer(built.diagram).linearize(ctx)
    expected = expected_structural_zeros(built, ctx)
    report = stability_report(model, expected_zeros=expected["count"] if expected else 0)
    out = {
        "scenario": scenario.name,
        "analysis_variant": "continuous controllers"
        + (
            ", RpyFloatingJoint object"
            if isinstance(built.handles.object_joint, RpyFloatingJoint)
            else ""
        ),
        "settle_time_s": settle,
        "equilibrium_time_s": float(ctx.get_time()),
        "method": model.method,
        "autodiff_vs_fd_max_rel_diff": model.autodiff_vs_fd_max_rel_diff,
        "equilibrium_residual": residual,
        "num_states": int(model.A.shape[0]),
    }
    out.update(report.as_dict())
    out["verdict"] = report.verdict()
    if diverged:
        out["simulation"] = diverged
    if expected is not None:
        out["structural_zeros_expected"] = expected
    if built.setup.stability_conditions:
        out["szewczyk_conditions"] = built.setup.stability_conditions
    if do_sampled:
        out["sampled"] = analyze_sampled(
            scenario,
            max(hold, scenario.simulation.duration),
            expected["count"] if expected else 0,
            settled=settled,
        )
    if out_dir is not None:
        out_dir = pathlib.Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        pole_plot(out_dir / "poles.png", report, title=f"{scenario.name}: closed-loop poles")
        (out_dir / "analysis.json").write_text(json.dumps(out, indent=2, default=float))
    return out


#: The finger controller's integrated pose estimate (p 3 + R 9 entries) integrates the measured
#: twist without a correction: its perturbations persist, neutral modes of the period map.
FINGER_ESTIMATOR_NEUTRAL_MODES = 12
#: Finger grasps: modes of the period map with |Re λ| below this [1/s] (e-folding > 50 s) are
#: neutral (dead-reckoning estimate, unstiffened object directions, stiction creep): reported
#: apart, not in the verdict.
FINGER_NEUTRAL_TOL = 0.02


#: The simulation check of a growing mode: the perturbation's size [relative to the largest state
#: entry] and the time it runs [s] (at most; 3 e-foldings of the mode when shorter).
MODE_CHECK_EPS = 1e-5
MODE_CHECK_MAX_S = 0.5


def _check_mode_by_simulation(built, ctx, direction, growth_rate) -> dict:
    """Runs the loop from the linearization state and from it perturbed along ``direction``
    (a mode of the period map, real part) and compares how the difference grows with
    e^(Re λ T): ``confirmed`` when the simulated growth reaches at least the square root of the
    predicted one (half its log)."""
    groups = ctx.num_discrete_state_groups()
    sizes = [ctx.get_discrete_state(g).size() for g in range(groups)]

    def get(c):
        return np.concatenate([c.get_discrete_state(g).get_value() for g in range(groups)])

    def put(c, x):
        i = 0
        for g, n in enumerate(sizes):
            c.SetDiscreteState(g, x[i : i + n])
            i += n

    x0 = get(ctx)
    d = np.asarray(direction, float)
    d = d / np.abs(d).max()
    eps = MODE_CHECK_EPS * max(1.0, float(np.abs(x0).max()))
    T = min(MODE_CHECK_MAX_S, 3.0 / growth_rate) if growth_rate > 0 else MODE_CHECK_MAX_S
    ends = []
    for scale in (0.0, eps):
        c = ctx.Clone()
        put(c, x0 + scale * d)
        sim = Simulator(built.diagram, c)
        try:
            sim.AdvanceTo(ctx.get_time() + T)
        except (SystemExit, RuntimeError, DrakeCoopError):
            return {
                "confirmed": True,
                "growth": float("inf"),
                "predicted_growth": float(np.exp(growth_rate * T)),
                "time_s": T,
                "note": "the perturbed run failed",
            }
        ends.append(get(sim.get_context()))
    growth = float(np.abs(ends[1] - ends[0]).max() / eps)
    predicted = float(np.exp(growth_rate * T))
    return {
        "confirmed": bool(growth >= np.sqrt(predicted)),
        "growth": growth,
        "predicted_growth": predicted,
        "time_s": T,
    }


def _analyze_discrete(scenario, settle_time, out_dir) -> dict:
    """The finger grasps: a discrete SAP plant and a float-only sampled controller (no
    AutoDiffXd: the contact solve and the controller are float), so the loop is analyzed only
    through its one-period map Φ by central finite differences (:func:`sampled_linearization`)
    at the state the scenario's run reaches after ``settle_time`` (default its duration)."""
    built = build(scenario, loggers=False)
    settle = scenario.simulation.duration if settle_time is None else float(settle_time)
    period = scenario.controller.control_period
    ctx, diverged = settle_sampled(scenario, built, settle)
    model = sampled_linearization(built.diagram, ctx, period)
    integrated = getattr(scenario.controller.config, "orientation_estimate", "") == "integrated"
    reason = (
        "modes with |Re λ| < {tol:g} 1/s: the integrated pose estimate (p, R) dead-reckons the "
        "measured twist, the object directions no task stiffens, and SAP's regularized "
        "stiction, which creeps (~2e-5 m/s)"
        if integrated
        else "modes with |Re λ| < {tol:g} 1/s: the object directions no task stiffens and SAP's "
        "regularized stiction, which creeps (~2e-5 m/s)"
    ).format(tol=FINGER_NEUTRAL_TOL)
    mu, vectors = np.linalg.eig(model.A)
    mu = mu.astype(complex)
    lam = np.log(np.where(np.abs(mu) > 0.0, mu, 1e-300)) / period  # equivalent continuous
    neutral = np.abs(lam.real) < FINGER_NEUTRAL_TOL
    rest = lam[~neutral]
    worst = float(rest.real.max()) if rest.size else -np.inf
    slowest = rest[np.argmax(rest.real)] if rest.size else None
    stable = worst < 0.0
    report = stability_report(model, expected_zeros=int(neutral.sum()))
    out = {
        "scenario": scenario.name,
        "analysis_variant": "the sampled loop on the discrete SAP plant: its one-period map by "
        "central finite differences (no AutoDiffXd: contact solve and controller are float)",
        "settle_time_s": settle,
        "equilibrium_time_s": float(ctx.get_time()),
        "method": model.method,
        "autodiff_vs_fd_max_rel_diff": None,
        "equilibrium_residual": model.equilibrium_residual,
        "num_states": int(model.A.shape[0]),
        "period_s": period,
    }
    out.update(report.as_dict())
    out["stable_excluding_neutral"] = bool(stable)
    out["max_real_part"] = worst
    out["neutral_modes"] = {
        "count": int(neutral.sum()),
        "max_real_part": float(lam[neutral].real.max()) if neutral.any() else None,
        "reason": reason,
    }
    out["verdict"] = (
        f"{'STABLE' if stable else 'UNSTABLE'} excluding {int(neutral.sum())} neutral modes "
        f"(|Re λ| < {FINGER_NEUTRAL_TOL:g} 1/s, Re λ up to "
        f"{out['neutral_modes']['max_real_part'] or 0.0:.2g}): max Re(λ) of the others = "
        f"{worst:.4g} 1/s"
        + (f", slowest λ = {slowest.real:.4g}{slowest.imag:+.4g}j" if slowest is not None else "")
    )
    out["structural_zeros_expected"] = {"count": int(neutral.sum()), "reason": reason}
    if not stable and rest.size:
        # the frictional contact solve is not smooth everywhere: check the worst mode against
        # the nonlinear loop before calling it unstable
        V = vectors[:, ~neutral]
        k = int(np.argmax(rest.real))
        check = _check_mode_by_simulation(built, ctx, np.real(V[:, k]), float(rest[k].real))
        out["worst_mode_simulation_check"] = check
        if not check["confirmed"]:
            out["verdict"] += (
                "; NOT confirmed by simulation: a perturbation along it grew "
                f"x{check['growth']:.3g} in {check['time_s']:.3g} s where the linearization "
                "predicts "
                f"x{check['predicted_growth']:.3g} (the frictional contact solve's period map "
                "is not smooth there)"
            )
    if diverged:
        out["simulation"] = diverged
    if out_dir is not None:
        out_dir = pathlib.Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        pole_plot(out_dir / "poles.png", report, title=f"{scenario.name}: period-map modes")
        (out_dir / "analysis.json").write_text(json.dumps(out, indent=2, default=float))
    return out


#: The period map of a sampled loop is that of the physical sampled-data system only if the
#: plant's integration between samples is converged. The analysis integrates it with the
#: scenario's scheme at 1/ANALYSIS_REFINEMENT of its step (error-controlled schemes: also
#: accuracy / ANALYSIS_REFINEMENT²), checks that a twice finer step gives the same answer, and
#: compares with the scenario's own settings. Measured on szewczyk_contact at m = 60 kg,
#: ζ_c = 2 %, at its loaded steady state: semi_explicit_euler ρ = 1.067 at 1 ms, 1.0000035 at
#: 0.5 ms and below; runge_kutta2 ρ = 2.3 at 1 ms (the run diverges), 1.08 at 0.5 ms (the run is
#: not regulated), 1.0000035 at 0.2 ms and below (the neutral direction; the run is regulated).
ANALYSIS_REFINEMENT = 5
#: Spectral radii that differ by more than this [-] are not converged.
RHO_AGREEMENT_TOL = 1e-3
#: ... nor are spectral abscissae of the non-neutral modes (equivalent continuous eigenvalues)
#: that differ by more than this fraction of the larger magnitude (plus 1e-3 1/s).
ABSCISSA_AGREEMENT_RTOL = 0.05


def integrator_setup(scenario, refine: int = 1):
    """A callable that gives a Simulator the scenario's integrator settings, with the step (and
    for error-controlled schemes the accuracy) refined ``refine`` times."""
    cfg = scenario.simulation

    def configure(simulator):
        configure_integrator(simulator, cfg, refine)

    return configure


def _agree(a, b) -> tuple[bool, bool]:
    """(same verdict, converged) of two stability reports of the same period map."""
    same = a.stable_excluding_neutral == b.stable_excluding_neutral
    ra, rb = a.max_real_part, b.max_real_part
    abscissa_ok = (
        not (np.isfinite(ra) and np.isfinite(rb))
        or abs(ra - rb) <= ABSCISSA_AGREEMENT_RTOL * max(abs(ra), abs(rb)) + 1e-3
    )
    return same, same and abs(
        a.spectral_radius - b.spectral_radius
    ) <= RHO_AGREEMENT_TOL and abscissa_ok


def _finite_or_none(x):
    return float(x) if np.isfinite(x) else None


def sampled_seed(scenario, analysis_built):
    """The start of the continuous analysis variant of a sampled scenario with a hold phase:
    the scenario itself (sampled, fast: the plant integrates in C++ between samples) is run
    with :func:`settle_sampled` to the end of its references and its state transferred into
    ``analysis_built``'s diagram. Returns ``(start context, settled, diverged)``: ``settled`` is
    ``(run built, (context, divergence))`` for :func:`analyze_sampled` to reuse; ``diverged``
    None, or a message — then the start is the variant's default state (at rest) at the hold time.
    """
    run_built = build(scenario, loggers=False)
    hold = analysis_built.setup.hold_time
    settled = (
        run_built,
        settle_sampled(scenario, run_built, max(hold, scenario.simulation.duration)),
    )
    run_ctx, failed = settled[1]
    start = analysis_built.diagram.CreateDefaultContext()
    if failed is not None:
        start.SetTime(hold)
        return start, settled, f"the sampled run diverged at t = {failed[0]:.3f} s ({failed[1]})"
    transfer_state(run_built.diagram, run_ctx, analysis_built.diagram, start)
    return start, settled, None


def settle_sampled(scenario, built, settle_time: float):
    """Simulates a sampled scenario's diagram with the converged (refined) plant integration to
    the sample instant nearest ``settle_time``: ``(context, diverged)``.

    ``diverged`` is None, or ``(time [s], reason)`` when that run failed — then the context is
    the one reached after ten periods from the start instead.

    Raises:
        SimulationError: the loop fails within ten periods too.
    """
    period = scenario.controller.control_period
    refined = integrator_setup(scenario, ANALYSIS_REFINEMENT)

    def run(t_end):
        sim = Simulator(built.diagram)
        refined(sim)
        sim.Initialize()
        try:
            sim.AdvanceTo(period * round(t_end / period))
            return sim, None
        except (SystemExit, RuntimeError, DrakeCoopError) as err:
            return None, (sim.get_context().get_time(), str(err).splitlines()[0][:160])

    sim, diverged = run(settle_time)
    if sim is None:
        sim, again = run(10 * period)
        if sim is None:
            raise SimulationError(
                f"settle_sampled: the sampled loop of '{scenario.name}' diverges within ten "
                f"periods ({again[1]})"
            )
    return sim.get_context(), diverged


def analyze_sampled(scenario, settle_time: float, expected_zeros: int = 0, *, settled=None) -> dict:
    """The sampled loop's one-period map Φ at its periodic steady state: |λ(Φ)| < 1 ⇔ stable.

    The verdict is that of the physical sampled-data loop: the plant is integrated with the
    scenario's scheme refined :data:`ANALYSIS_REFINEMENT` times (settling and Φ);
    ``refinement_converged`` says whether twice that refinement gives the same Φ verdict,
    spectral radius and abscissa. Φ is also computed with the scenario's own integrator at the
    same state (``scenario_integrator``): ``integrator_verdicts_agree`` is False when only one
    of the two is stable — an instability (or a divergence of ``drake-coop run``) seen only with
    the scenario's step is numerical, not the controller's; ``integrator_converged`` also needs
    the spectral radii within :data:`RHO_AGREEMENT_TOL` and the abscissae within
    :data:`ABSCISSA_AGREEMENT_RTOL`. If settling diverges, Φ is taken after ten periods from the
    start instead (``settled`` False, with the time of the divergence): a linearization about
    the start, not about a periodic steady state — ``periodic_residual`` says how far from one.

    ``settled``: ``(built, (context, diverged))`` from :func:`settle_sampled` on this scenario,
    to reuse a run already made (``analyze`` does); settled here otherwise.
    """
    import copy

    s = copy.deepcopy(scenario)
    if settled is None:
        built = build(s, loggers=False)
        ctx, diverged = settle_sampled(s, built, settle_time)
    else:
        built, (ctx, diverged) = settled
    period = s.controller.control_period
    refined = integrator_setup(s, ANALYSIS_REFINEMENT)
    model = sampled_linearization(built.diagram, ctx, period, configure=refined)
    rep = stability_report(model, expected_zeros=expected_zeros)
    finer = stability_report(
        sampled_linearization(
            built.diagram, ctx, period, configure=integrator_setup(s, 2 * ANALYSIS_REFINEMENT)
        ),
        expected_zeros=expected_zeros,
    )
    _, refinement_converged = _agree(rep, finer)
    own_failed = None
    try:
        own = stability_report(
            sampled_linearization(built.diagram, ctx, period, configure=integrator_setup(s)),
            expected_zeros=expected_zeros,
        )
        own_out = {
            "spectral_radius": own.spectral_radius,
            "stable_excluding_neutral": own.stable_excluding_neutral,
            "max_real_part_equivalent": _finite_or_none(own.max_real_part),
            "verdict": own.verdict(),
        }
        agree, converged = _agree(own, rep)
    except SimulationError as err:
        own_failed = str(err)
        own_out = {
            "spectral_radius": None,
            "stable_excluding_neutral": None,
            "max_real_part_equivalent": None,
            "verdict": f"the scenario's integrator fails over one period ({err})",
        }
        agree = converged = False
    cfg = s.simulation
    return {
        "period_s": period,
        "spectral_radius": rep.spectral_radius,
        "stable": rep.stable,
        "stable_excluding_neutral": rep.stable_excluding_neutral,
        "max_real_part_equivalent": _finite_or_none(rep.max_real_part),
        "verdict": rep.verdict(),
        "settled": diverged is None,
        "settle_diverged_at_s": None if diverged is None else diverged[0],
        "settle_divergence": None if diverged is None else diverged[1],
        "linearized_at_s": ctx.get_time(),
        "periodic_residual": model.equilibrium_residual,
        "plant_integration": f"{cfg.integrator}, step {cfg.max_step / ANALYSIS_REFINEMENT:g} s "
        f"(the scenario's {cfg.max_step:g} s / {ANALYSIS_REFINEMENT})",
        "refinement_converged": bool(refinement_converged),
        "spectral_radius_finer": finer.spectral_radius,
        "scenario_integrator": own_out,
        "scenario_integrator_failed": own_failed,
        "integrator_verdicts_agree": bool(agree),
        "integrator_converged": bool(converged),
    }
