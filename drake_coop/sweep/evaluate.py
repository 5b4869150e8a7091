"""One sweep point, evaluated where a worker runs it: the resolved scenario in, one row out.

:func:`evaluate_point` is what the engine submits to Dask: it takes the point's scenario as
YAML text (the resolved config, :func:`drake_coop.scenario.dump_scenario`), its id, seed and
swept values, and returns a flat row of scalars — ``status`` ("completed", "safety_stop",
"diverged" or "failed"), ``error`` (the failure's one-line message), every scalar metric of the
run and, with ``stability``, ``stable`` and ``max_real_part``. It never raises: a failing point
is a row with its error.
"""

from __future__ import annotations

import math
import time
from typing import Any

__all__ = ["evaluate_point", "scalar_metrics"]


def scalar_metrics(result: dict) -> dict:
    """The scalar entries of a run's metrics (numbers, booleans and None), by name; one level
    of nested mappings of scalars flattened with a dot (``guard.contact_force_N.peak``)."""
    out = {}
    for k, v in result.items():
        if k in (
            "files",
            "fast_path",
            "metrics_notes",
            "faults_detected",
            "scenario",
            "status",
            "criteria",
        ):
            continue
        if isinstance(v, bool) or v is None or isinstance(v, (int, float)):
            out[k] = v
        elif isinstance(v, dict):
            for k2, v2 in v.items():
                if isinstance(v2, bool) or isinstance(v2, (int, float)):
                    out[f"{k}.{k2}"] = v2
                elif isinstance(v2, dict):
                    for k3, v3 in v2.items():
                        if isinstance(v3, bool) or isinstance(v3, (int, float)):
                            out[f"{k}.{k2}.{k3}"] = v3
    return {
        k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v)
        for k, v in out.items()
    }


def evaluate_point(task: dict) -> dict:
    """Runs one point (see the module docstring). ``task`` keys: ``point_id``, ``seed``,
    ``values`` ({dotted key: value}), ``scenario_yaml``, ``name``, ``compute`` (tuple),
    ``stability`` (options), ``seed_state`` (the shared equilibrium or None)."""
    row: dict[str, Any] = {"point_id": int(task["point_id"]), "seed": int(task["seed"])}
    row.update(task["values"])
    row["status"], row["error"] = "completed", None
    start = time.perf_counter()
    try:
        from drake_coop.scenario import load_scenario_text

        scenario = load_scenario_text(task["scenario_yaml"], filename=f"point {task['point_id']}")
        scenario.name = task["name"]
        if "metrics" in task["compute"]:
            from drake_coop.runner.report import evaluate

            result = evaluate(scenario)
            row["status"] = result["status"]
            if result.get("stop"):
                row["error"] = result["stop"]["message"]
                row["stop_quantity"] = result["stop"]["quantity"]
                row["stop_time_s"] = result["stop"]["time_s"]
            row.update(scalar_metrics(result))
        if "stability" in task["compute"]:
            row.update(_stability(scenario, task))
    except Exception as err:  # noqa: BLE001 - a failing point is a row, the sweep goes on
        row["status"] = "failed"
        text = str(err).strip()
        row["error"] = f"{type(err).__name__}: {text.splitlines()[0] if text else ''}"
    row["eval_time_s"] = time.perf_counter() - start
    return row


def _stability(scenario, task) -> dict:
    opts = task.get("stability") or {}
    expected = int(opts.get("expected_zeros", 0))
    if opts.get("shared_equilibrium") or opts.get("sampled"):
        from drake_coop.analysis.maps import point_stability

        r = point_stability(
            scenario, task["seed_state"], expected_zeros=expected, sampled=bool(opts.get("sampled"))
        )
        out = {
            "stable": r["stable"],
            "max_real_part": r["max_real_part"],
            "equilibrium_residual": r["residual"],
            "min_damping_ratio": r["min_damping_ratio"],
        }
        for name, cond in r["conditions"].items():
            out[f"condition_margin.{name}"] = float(cond["margin"])
        if r.get("stable_with_scenario_integrator") is not None:
            out["stable_with_scenario_integrator"] = r["stable_with_scenario_integrator"]
        return out
    from drake_coop.analysis.analyze import analyze

    r = analyze(scenario)
    mrp = r.get("max_real_part")
    out = {
        "stable": bool(r.get("stable_excluding_neutral", r.get("stable"))),
        "max_real_part": float(mrp) if mrp is not None and math.isfinite(mrp) else None,
        "equilibrium_residual": float(r["equilibrium_residual"]),
        "verdict": r["verdict"],
        "min_damping_ratio": r.get("min_damping_ratio"),
    }
    for name, cond in r.get("szewczyk_conditions", {}).items():
        out[f"condition_margin.{name}"] = float(cond["margin"])
    if "sampled" in r:
        out["sampled_stable"] = bool(r["sampled"]["stable_excluding_neutral"])
        out["sampled_spectral_radius"] = float(r["sampled"]["spectral_radius"])
    return out
