"""`drake-coop tune`: gains from the linearized closed loop, checked by simulation.

The tuner searches named gains of a scenario (dotted keys, as in sweeps, each in a box
``LOW:HIGH``) for the largest minimum damping ratio (``objective: damping``) or stability margin
``−max Re(λ)`` (``margin``) of the linearized closed loop of ``drake-coop analyze``:

1. The nominal scenario is analyzed in full (its poles "before", its structural zeros) and its
   equilibrium found once (:func:`~drake_coop.analysis.maps.equilibrium_state`).
2. Candidates are evaluated as one Dask job per round on the sweep engine's workers
   (:func:`~drake_coop.sweep.engine.evaluate_scenarios`): each is validated as a scenario (the
   gain dataclasses refuse gains that are not positive (semi)definite), Newton-refined from the
   shared equilibrium and linearized (:func:`~drake_coop.analysis.maps.point_stability`). A
   candidate is feasible when its loop is stable (structural zeros excluded) and every analytic
   condition of the controller that holds at the start (Szewczyk's Eqs. (24)–(25) and (44) for
   the distributed controllers) still holds.
3. The search: the start point and a Latin hypercube over the box (log-scaled for an axis with
   0 < LOW and HIGH ≥ 10 LOW), then rounds of Gaussian samples around the best point with a
   halving spread. Deterministic for a seed.
4. The best feasible points, in order, are simulated until one meets the scenario's
   ``criteria:`` (:mod:`drake_coop.runner.criteria`); a scenario without criteria must at least
   complete its run. That point is the result.

Outputs (``--out``, default ``out/tune/<scenario>``): ``tuned.yaml`` (the tuned scenario file,
loadable by every command), ``tune.json`` (the search: every evaluation, the objective, poles,
damping and criteria before and after), ``report.md``, ``poles.png`` (before and after),
``step_responses.png`` (the two runs overlaid), and the two runs' folders ``before/`` and
``after/`` (as ``drake-coop run`` writes them).
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import json
import math
import pathlib
import re
import shutil
from typing import Any

import numpy as np

from drake_coop.errors import ConfigError, DrakeCoopError

__all__ = ["OBJECTIVES", "TuneParameter", "parse_parameters", "tune"]

OBJECTIVES = ("damping", "margin")
#: An axis is searched in log space when 0 < LOW and HIGH / LOW reaches this.
LOG_RATIO = 10.0
#: Default number of linearized evaluations, and the share of them in the first (global) round.
DEFAULT_BUDGET = 32
GLOBAL_SHARE = 0.5
#: Rounds of local refinement after the first, and the first round's spread (unit box).
ROUNDS = 3
LOCAL_SPREAD = 0.25
#: How many of the best feasible points are simulated, at most, to find one that meets the
#: scenario's criteria.
MAX_VERIFIED = 3
#: Objectives equal to this many decimals are a tie (ζ to 0.001, a margin to 0.001 1/s),
#: broken by the other objective and then by the distance to the start point.
SCORE_DECIMALS = 3
#: A candidate whose refined equilibrium leaves ‖ẋ‖ above this is not scored (its
#: linearization is not about an equilibrium).
EQUILIBRIUM_TOL = 1e-6
#: The largest budget (each evaluation is a linearization of the whole loop).
MAX_BUDGET = 2000

_PARAM = re.compile(r"^([A-Za-z_][\w.\[\]]*)=([^:]+):([^:]+)$")


@dc.dataclass(frozen=True)
class TuneParameter:
    """One searched gain: a dotted scenario key and its box [low, high] (log-scaled if ``log``)."""

    key: str
    low: float
    high: float
    log: bool

    def value(self, u: float) -> float:
        """The value at ``u`` ∈ [0, 1] of the (log-)scaled axis."""
        if self.log:
            return float(math.exp(math.log(self.low) + u * math.log(self.high / self.low)))
        return float(self.low + u * (self.high - self.low))

    def unit(self, value: float) -> float:
        """The inverse of :meth:`value`, clipped to [0, 1]."""
        if self.log:
            u = (math.log(max(value, self.low)) - math.log(self.low)) / math.log(
                self.high / self.low
            )
        else:
            u = (value - self.low) / (self.high - self.low)
        return min(1.0, max(0.0, u))


def parse_parameters(texts, scenario) -> list[TuneParameter]:
    """``KEY=LOW:HIGH`` arguments as parameters, each key checked against ``scenario`` (it
    exists and holds a number).

    Raises:
        ConfigError: a malformed argument, a repeated key, bounds that are not finite with
            LOW < HIGH, or a key that is not a number of the scenario.
    """
    from drake_coop.sweep.spec import apply_values, get_key

    if not texts:
        raise ConfigError("--params: expected at least one KEY=LOW:HIGH (e.g. a dotted gain key)")
    out: list[TuneParameter] = []
    for text in texts:
        m = _PARAM.match(text.strip())
        if not m:
            raise ConfigError(f"--params {text!r}: expected KEY=LOW:HIGH, e.g. a.b.c=0.5:20")
        key = m.group(1)
        try:
            low, high = float(m.group(2)), float(m.group(3))
        except ValueError:
            raise ConfigError(f"--params {text!r}: LOW and HIGH must be numbers") from None
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ConfigError(f"--params {text!r}: expected finite LOW < HIGH, got {low}:{high}")
        if any(p.key == key for p in out):
            raise ConfigError(f"--params {key}: given twice")
        try:
            current = get_key(scenario, key)
        except DrakeCoopError as err:
            raise ConfigError(f"--params {key}: {err}") from None
        if isinstance(current, bool) or not isinstance(current, (int, float)):
            raise ConfigError(
                f"--params {key}: expected a numeric scenario key, it holds "
                f"{type(current).__name__} ({current!r})"
            )
        for bound in (low, high):  # the box's ends must be gains the scenario accepts
            try:
                apply_values(scenario, {key: bound}).validate()
            except DrakeCoopError as err:
                raise ConfigError(f"--params {key}={low:g}:{high:g}: at {bound:g}: {err}") from None
        out.append(TuneParameter(key, low, high, low > 0.0 and high / low >= LOG_RATIO))
    return out


def _score(row: dict, objective: str, start_conditions: dict) -> float:
    """The objective of a linearized candidate, −inf when it is infeasible."""
    if row.get("status") != "completed" or not row.get("stable"):
        return -math.inf
    residual = row.get("equilibrium_residual")
    if residual is not None and not residual <= EQUILIBRIUM_TOL:
        return -math.inf  # the Newton refinement did not reach the candidate's equilibrium
    for name, margin in start_conditions.items():
        if margin > 0.0 and not row.get(f"condition_margin.{name}", -1.0) > 0.0:
            return -math.inf  # an analytic condition that held at the start is violated
    if objective == "damping":
        z = row.get("min_damping_ratio")
        return float(z) if z is not None and math.isfinite(z) else -math.inf
    mrp = row.get("max_real_part")
    return -float(mrp) if mrp is not None and math.isfinite(mrp) else -math.inf


def _latin_hypercube(rng, n: int, d: int) -> np.ndarray:
    """n points of the unit cube, one per stratum on every axis."""
    u = (rng.random((n, d)) + np.arange(n)[:, None]) / n
    for j in range(d):
        u[:, j] = u[rng.permutation(n), j]
    return u


class _Search:
    """The candidates, their rows and scores, and the evaluation of a round on the workers."""

    def __init__(self, scenario, params, objective, stability, seed_state, start_conditions, dask):
        self.scenario, self.params, self.objective = scenario, params, objective
        self.stability, self.seed_state, self.dask = stability, seed_state, dask
        self.start_conditions = start_conditions
        self.evaluations: list[dict] = []

    def values(self, u) -> dict:
        return {p.key: p.value(float(x)) for p, x in zip(self.params, u)}

    def run_round(self, units, round_no: int) -> None:
        from drake_coop.sweep.engine import evaluate_scenarios
        from drake_coop.sweep.spec import apply_values

        todo: dict[int, Any] = {}
        seen = {tuple(np.round(e["unit"], 9)) for e in self.evaluations}
        for u in units:
            if tuple(np.round(u, 9)) in seen:  # a clipped sample on a box edge already evaluated
                continue
            seen.add(tuple(np.round(u, 9)))
            values = self.values(u)
            entry: dict[str, Any] = {
                "round": round_no,
                "values": values,
                "unit": list(map(float, u)),
            }
            i = len(self.evaluations)
            self.evaluations.append(entry)
            candidate = apply_values(self.scenario, values)
            try:
                candidate.validate()  # gains that are not positive (semi)definite are refused
            except DrakeCoopError as err:
                entry.update(status="invalid", error=str(err), score=-math.inf)
                continue
            todo[i] = candidate
        if not todo:
            return
        rows = evaluate_scenarios(
            todo,
            compute=("stability",),
            stability=self.stability,
            seed_state=self.seed_state,
            **self.dask,
        )
        for i, row in rows.items():
            entry = self.evaluations[i]
            entry.update(
                {
                    "status": row.get("status"),
                    "error": row.get("error"),
                    "stable": row.get("stable"),
                    "max_real_part": row.get("max_real_part"),
                    "min_damping_ratio": row.get("min_damping_ratio"),
                    "equilibrium_residual": row.get("equilibrium_residual"),
                    "conditions": {
                        k.split(".", 1)[1]: v
                        for k, v in row.items()
                        if k.startswith("condition_margin.")
                    },
                }
            )
            entry["score"] = _score(row, self.objective, self.start_conditions)

    def ranked(self, start_unit=None) -> list[dict]:
        """The feasible evaluations, best first: by the objective to :data:`SCORE_DECIMALS`,
        then the other objective, then the nearest to the start point (a tie keeps the start)."""
        ok = [e for e in self.evaluations if math.isfinite(e.get("score", -math.inf))]
        other = "margin" if self.objective == "damping" else "damping"

        def key(e):
            second = _score(e, other, {})
            near = (
                0.0
                if start_unit is None
                else -float(np.linalg.norm(np.array(e["unit"]) - np.asarray(start_unit)))
            )
            return (
                round(e["score"], SCORE_DECIMALS),
                round(second, SCORE_DECIMALS) if math.isfinite(second) else -math.inf,
                near,
            )

        return sorted(ok, key=key, reverse=True)


def _check_budget(budget: int) -> int:
    if isinstance(budget, bool) or not isinstance(budget, int) or not 2 <= budget <= MAX_BUDGET:
        raise ConfigError(f"--budget: expected an integer in [2, {MAX_BUDGET}], got {budget!r}")
    return budget


def tune(
    scenario,
    params: list[TuneParameter],
    out_dir,
    *,
    objective: str = "damping",
    budget: int = DEFAULT_BUDGET,
    seed: int = 0,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
    progress: bool = True,
) -> dict:
    """Tunes ``params`` of ``scenario`` (see the module docstring) and writes the outputs.

    Args:
        scenario: a loaded :class:`~drake_coop.scenario.Scenario`.
        params: from :func:`parse_parameters`.
        out_dir: the output folder (absent, empty or one drake-coop wrote; replaced whole).
        objective: "damping" (maximize the least damping ratio ζ of the non-structural modes)
            or "margin" (maximize −max Re(λ) [1/s]).
        budget: linearized evaluations in all (the start point included).
        seed: the search's random seed.
        workers, scheduler, client: the Dask cluster, as for sweeps.

    Returns:
        The tune.json dict: ``before`` and ``after`` (values, objective, min_damping_ratio,
        max_real_part, criteria), ``evaluations``, ``files``.

    Raises:
        ConfigError: bad arguments, or no candidate is feasible and meets the criteria (the
            outputs are written all the same, with ``"status": "failed"``).
        SimulationError: the nominal scenario has no equilibrium to linearize about.
    """
    from drake_coop.analysis.analyze import is_discrete_world
    from drake_coop.runner.output import discard_output, prepare_output
    from drake_coop.sweep.engine import check_workers, dask_client

    if objective not in OBJECTIVES:
        raise ConfigError(f"--objective: expected one of {list(OBJECTIVES)}, got {objective!r}")
    _check_budget(budget)
    if client is None and not scheduler:
        check_workers(workers, budget)
    if is_discrete_world(scenario):
        raise ConfigError(
            f"{scenario.name}: tune linearizes a continuous closed loop; this world is a "
            "discrete plant (frictional contact): analyze its sampled map with a sweep instead"
        )
    tmp = prepare_output(out_dir)
    kept = [False]  # a failed commit keeps the finished folder (its error names it)
    try:
        with contextlib.ExitStack() as stack:
            if client is None:  # one cluster for every round
                client = stack.enter_context(dask_client(workers, scheduler, budget))
            return _tune(
                scenario, params, out_dir, tmp, objective, budget, seed, client, progress, kept
            )
    except BaseException:
        if not kept[0]:
            discard_output(tmp)
        raise


def _commit(tmp, out_dir, kept) -> None:
    """The output folder replaced whole, with SIGINT/SIGTERM deferred (as ``run`` commits)."""
    from drake_coop._interrupt import deferred
    from drake_coop.runner.output import commit_output

    with deferred():
        try:
            commit_output(tmp, out_dir)
        except (ConfigError, OSError):
            kept[0] = True
            raise


def _tune(scenario, params, out_dir, tmp, objective, budget, seed, client, progress, kept) -> dict:
    from drake_coop.analysis.analyze import analyze
    from drake_coop.analysis.maps import equilibrium_state
    from drake_coop.runner.criteria import criteria_met
    from drake_coop.sweep.spec import apply_values, get_key

    if progress:
        print(f"tune {scenario.name}: the nominal run and its linearized loop", flush=True)
    before_run = _run_into(scenario, tmp / "before")
    missing = [k for k, row in (before_run.get("criteria") or {}).items() if row["value"] is None]
    if missing:  # a misspelled criterion would fail every candidate
        raise ConfigError(
            f"{scenario.name}: criteria.{missing[0]}: not a metric of this scenario's run "
            "(metrics.json names them)"
        )
    before_analysis = analyze(scenario, out_dir=tmp / "before_analysis")
    expected = int((before_analysis.get("structural_zeros_expected") or {}).get("count", 0))
    seed_state = equilibrium_state(scenario)
    start_values = {p.key: float(get_key(scenario, p.key)) for p in params}
    start_conditions = {
        k: float(v["margin"]) for k, v in (before_analysis.get("szewczyk_conditions") or {}).items()
    }
    search = _Search(
        scenario,
        params,
        objective,
        {"shared_equilibrium": True, "expected_zeros": expected},
        seed_state,
        start_conditions,
        {"client": client, "progress": progress},
    )
    rng = np.random.default_rng(seed)
    d = len(params)
    n_global = max(1, int(budget * GLOBAL_SHARE) - 1)
    start_u = np.array([p.unit(start_values[p.key]) for p in params])
    inside = all(p.low <= start_values[p.key] <= p.high for p in params)
    first = [start_u] if inside else []
    if progress:
        print(
            f"tune {scenario.name}: {budget} linearized evaluations of "
            + ", ".join(f"{p.key} in [{p.low:g}, {p.high:g}]" for p in params),
            flush=True,
        )
    search.run_round(first + list(_latin_hypercube(rng, n_global, d)), 0)
    left = budget - len(search.evaluations)
    for r in range(1, ROUNDS + 1):
        n = left // (ROUNDS - r + 1)
        left -= n
        best = search.ranked()
        if n <= 0:
            continue
        centre = np.array(best[0]["unit"]) if best else rng.random(d)
        spread = LOCAL_SPREAD * 0.5 ** (r - 1)
        units = np.clip(centre + spread * rng.standard_normal((n, d)), 0.0, 1.0)
        search.run_round(list(units), r)
    ranked = search.ranked(start_u if inside else None)
    # the best points in order, until one meets the scenario's criteria in simulation; each run
    # goes to after/ (a run folder, replaced by the next candidate's), the chosen one's stays
    chosen, chosen_run, verified = None, None, []
    for entry in ranked[:MAX_VERIFIED]:
        candidate = apply_values(scenario, entry["values"])
        try:
            result = _run_into(candidate, tmp / "after")
        except DrakeCoopError as err:
            verified.append({"values": entry["values"], "status": "failed", "error": str(err)})
            continue
        ok = result["status"] == "completed" and criteria_met(result.get("criteria") or {})
        verified.append(
            {
                "values": entry["values"],
                "status": result["status"],
                "criteria": result.get("criteria"),
                "criteria_met": ok,
            }
        )
        if ok:
            chosen, chosen_run = entry, result
            break
    report: dict[str, Any] = {
        "scenario": scenario.name,
        "objective": objective,
        "budget": budget,
        "seed": seed,
        "parameters": [dc.asdict(p) for p in params],
        "start_conditions": start_conditions,
        "verified": verified,
        "evaluations": search.evaluations,
    }
    report["before"] = _summary(before_analysis, start_values, objective)
    report["before_run"] = _run_summary(before_run)
    if chosen is None:
        report["status"] = "failed"
        reason = (
            "no candidate was stable"
            + (" and kept the analytic conditions" if start_conditions else "")
            if not ranked
            else f"none of the {len(verified)} best candidates met the scenario's criteria "
            "in simulation"
        )
        report["error"] = reason
        shutil.rmtree(tmp / "after", ignore_errors=True)  # a rejected candidate's run
        _write_json(tmp / "tune.json", report)
        _commit(tmp, out_dir, kept)
        raise ConfigError(
            f"tune {scenario.name}: {reason}; see {pathlib.Path(out_dir) / 'tune.json'}"
        )
    tuned = apply_values(scenario, chosen["values"])
    tuned.validate()
    after_analysis = analyze(tuned, out_dir=tmp / "after_analysis")
    report["status"] = "tuned"
    report["after"] = _summary(after_analysis, chosen["values"], objective)
    report["after_run"] = _run_summary(chosen_run or {})
    (tmp / "tuned.yaml").write_text(_tuned_text(scenario, tuned, report))
    _pole_plots(tmp / "poles.png", before_analysis, after_analysis, scenario.name)
    _step_responses(tmp / "step_responses.png", tmp, scenario.name)
    (tmp / "report.md").write_text(_markdown(report))
    report["files"] = [
        str(pathlib.Path(out_dir) / n)
        for n in ("tuned.yaml", "tune.json", "report.md", "poles.png", "step_responses.png")
    ]
    _write_json(tmp / "tune.json", report)
    _commit(tmp, out_dir, kept)
    return report


def _summary(analysis: dict, values: dict, objective: str) -> dict:
    z, mrp = analysis.get("min_damping_ratio"), analysis.get("max_real_part")
    return {
        "values": values,
        "min_damping_ratio": z,
        "max_real_part": mrp,
        "objective": (z if objective == "damping" else (None if mrp is None else -mrp)),
        "verdict": analysis.get("verdict"),
        "lightly_damped_modes": analysis.get("lightly_damped_modes"),
        "eigenvalues": analysis.get("eigenvalues"),
    }


def _run_into(scenario, folder: pathlib.Path) -> dict:
    """The scenario run as ``drake-coop run`` would (no replay) into ``folder``; its metrics."""
    from drake_coop.errors import SafetyStop
    from drake_coop.runner import run

    try:
        return run(scenario, folder, meshcat=False, progress=False)
    except SafetyStop as err:
        return err.result or {"status": err.status}


def _run_summary(result: dict) -> dict:
    return {
        "status": result.get("status"),
        "criteria": result.get("criteria"),
        "criteria_met": result.get("criteria_met"),
    }


def _tuned_text(scenario, tuned, report) -> str:
    from drake_coop.scenario import dump_scenario

    lines = [
        f"# {scenario.name}, tuned by drake-coop tune (objective: {report['objective']}):",
    ]
    for key, value in report["after"]["values"].items():
        lines.append(f"#   {key}: {report['before']['values'][key]:g} -> {value:.6g}")
    b, a = report["before"], report["after"]
    lines.append(
        f"# min damping ratio {b['min_damping_ratio']} -> {a['min_damping_ratio']}, "
        f"max Re(lambda) {b['max_real_part']} -> {a['max_real_part']} 1/s"
    )
    lines.append("# Resolved file (paths absolute); the search is in tune.json.")
    return "\n".join(lines) + "\n" + dump_scenario(tuned)


def _write_json(path: pathlib.Path, report: dict) -> None:
    def safe(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {str(k): safe(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [safe(x) for x in v]
        if isinstance(v, (np.floating, np.integer)):
            return safe(v.item())
        return v

    path.write_text(json.dumps(safe(report), indent=2))


def _markdown(report: dict) -> str:
    b, a = report["before"], report["after"]

    def fmt(v):
        return "–" if v is None else f"{v:.4g}"

    rows = [
        f"# drake-coop tune {report['scenario']} (objective: {report['objective']})",
        "",
        "| | before | after |",
        "|---|---|---|",
    ]
    for key in b["values"]:
        rows.append(f"| {key} | {b['values'][key]:.6g} | {a['values'][key]:.6g} |")
    rows.append(
        f"| min damping ratio ζ | {fmt(b['min_damping_ratio'])} | {fmt(a['min_damping_ratio'])} |"
    )
    rows.append(f"| max Re(λ) [1/s] | {fmt(b['max_real_part'])} | {fmt(a['max_real_part'])} |")
    rows.append(
        f"| lightly damped modes | {len(b['lightly_damped_modes'] or [])} "
        f"| {len(a['lightly_damped_modes'] or [])} |"
    )
    for name in ("before_run", "after_run"):
        crit = report[name].get("criteria") or {}
        if not crit:
            verdict = "none declared"
        else:
            verdict = ("met" if report[name].get("criteria_met") else "NOT met") + f" ({len(crit)})"
        rows.append(f"| criteria ({name.split('_')[0]} run) | {verdict} | |")
    rows += ["", "Criteria of the tuned run:", ""]
    for key, row in (report["after_run"].get("criteria") or {}).items():
        rows.append(f"- {key} = {fmt(row['value'])}: {'met' if row['passed'] else row['reason']}")
    rows += [
        "",
        f"{len(report['evaluations'])} linearized evaluations; "
        "poles.png (before/after), step_responses.png (the two runs overlaid).",
    ]
    return "\n".join(rows) + "\n"


def _pole_plots(path, before: dict, after: dict, name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_coop.analysis.report import damping_lines
    from drake_coop.plots import save_figure

    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    for analysis, label, marker, color in (
        (before, "before", "x", "tab:orange"),
        (after, "after", "o", "tab:blue"),
    ):
        ev = np.array([complex(r, i) for r, i in (analysis.get("eigenvalues") or [])])
        if ev.size:
            z = analysis.get("min_damping_ratio")
            ax.scatter(
                ev.real,
                ev.imag,
                marker=marker,
                facecolors="none" if marker == "o" else color,
                edgecolors=color if marker == "o" else None,
                color=color,
                label=f"{label} (min ζ = {z:.3g})" if z is not None else label,
            )
    ims = [i for a in (before, after) for _, i in (a.get("eigenvalues") or [])]
    damping_lines(ax, ims)
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel("Re(λ) [1/s]")
    ax.set_ylabel("Im(λ) [rad/s]")
    ax.set_title(f"{name}: closed-loop poles before and after tuning")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)
    plt.close(fig)


def _step_responses(path, tmp: pathlib.Path, name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_coop.plots import save_figure

    runs = {}
    for label in ("before", "after"):
        f = tmp / label / "signals.npz"
        if f.exists():
            with np.load(f) as d:
                runs[label] = {k: d[k] for k in d.files}
    force_key = next(
        (k for k in ("interaction_force", "internal_force") if all(k in s for s in runs.values())),
        None,
    )
    panels = 2 + (force_key is not None)
    fig, axes = plt.subplots(panels, 1, figsize=(7.0, 2.2 * panels), sharex=True)
    for label, s in runs.items():
        t = s["t"]
        style = "--" if label == "before" else "-"
        if "object_position_desired" in s:
            err = np.linalg.norm(s["object_position"] - s["object_position_desired"], axis=1)
            axes[0].plot(t, 1e3 * err, style, label=label)
        if "v_arms" in s:
            axes[1].plot(t, np.linalg.norm(s["v_arms"], axis=1), style, label=label)
        if force_key is not None:
            axes[2].plot(t, s[force_key], style, label=label)
    axes[0].set_ylabel("object position\nerror [mm]")
    axes[0].legend(fontsize=8)
    axes[1].set_ylabel("joint speed\n‖q̇‖ [rad/s]")
    if force_key is not None:
        axes[2].set_ylabel(f"{force_key.replace('_', ' ')} [N]")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{name}: runs before (dashed) and after (solid) tuning")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    save_figure(fig, path)
    plt.close(fig)
