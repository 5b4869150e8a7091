"""A scenario's ``criteria:``: bounds on its run's scalar metrics, checked after the run.

A criterion names a metric of metrics.json (a nested one by a dotted path,
``commanded_joint_errors_final_deg.q1``) and bounds it (``at_least`` / ``at_most``). The check
is part of the run's result (metrics.json ``criteria`` and ``criteria_met``) and is what
``drake-coop tune`` requires of its tuned point. A metric that the run does not report, or that
is not a finite number, fails its criterion with that reason: a criterion never passes by
default.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["check_criteria", "criteria_met", "metric_value"]


def metric_value(result: dict, key: str) -> Any:
    """The value of ``key`` (dotted for nested mappings) in a metrics dict, or None."""
    value: Any = result
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def check_criteria(scenario, result: dict) -> dict:
    """{metric: {"value", "at_least", "at_most", "passed", "reason"?}} of ``scenario.criteria``
    against a run's metrics dict (``passed`` False for a metric that is missing or not finite)."""
    out: dict[str, dict] = {}
    for key, bound in scenario.criteria.items():
        v = metric_value(result, key)
        row: dict[str, Any] = {"value": v, "at_least": bound.at_least, "at_most": bound.at_most}
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            row["passed"] = False
            row["reason"] = (
                "not in the run's metrics" if v is None else f"not a number ({type(v).__name__})"
            )
        elif not math.isfinite(v):
            row["passed"] = False
            row["reason"] = f"not finite ({v!r})"
        else:
            low_ok = bound.at_least is None or v >= bound.at_least
            high_ok = bound.at_most is None or v <= bound.at_most
            row["passed"] = bool(low_ok and high_ok)
            if not row["passed"]:
                row["reason"] = (
                    f"{v:.6g} < {bound.at_least:g}"
                    if not low_ok
                    else f"{v:.6g} > {bound.at_most:g}"
                )
        out[key] = row
    return out


def criteria_met(checked: dict) -> bool:
    """True when every criterion of :func:`check_criteria`'s result passed (True for none)."""
    return all(row["passed"] for row in checked.values())
