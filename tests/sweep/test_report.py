"""Sweep tables and figures from a results frame (no simulation): the quantiles against numpy's,
computed over the completed points only, and the ECDF leaves out a metric the points do not
vary (a regulated force) while plotting the ones they do."""

import csv

import numpy as np
import pandas as pd

from drake_coop.sweep import load_sweep_text
from drake_coop.sweep import report as rep

SPEC = """\
scenario: szewczyk_transport
samples: 8
seed: 1
random:
  world.object_mass: {uniform: [0.4, 0.6]}
"""


def _frame():
    rng = np.random.default_rng(0)
    n = 8
    return pd.DataFrame(
        {
            "point_id": np.arange(n),
            "world.object_mass": rng.uniform(0.4, 0.6, n),
            "status": ["completed"] * 6 + ["safety_stop", "failed"],
            "error": [""] * 6 + ["run guard: ...", "boom"],
            "object_position_error_max_m": rng.uniform(1e-4, 1e-3, n),
            "internal_force_final_N": 12.0 + 1e-9 * rng.standard_normal(n),
        }
    )


def test_quantiles_are_numpys_over_completed_points(tmp_path):
    spec = load_sweep_text(SPEC, filename="mc.yaml")
    df = _frame()
    rep.write_report(spec, df, tmp_path)
    rows = {r["metric"]: r for r in csv.DictReader(open(tmp_path / "quantiles.csv"))}
    v = df["object_position_error_max_m"].to_numpy()[:6]
    row = rows["object_position_error_max_m"]
    assert int(row["n"]) == 6
    q = np.quantile(v, [0.05, 0.25, 0.5, 0.75, 0.95])
    got = [float(row[k]) for k in ("p5", "p25", "p50", "p75", "p95")]
    np.testing.assert_allclose(got, q, rtol=1e-5)  # 6 significant digits in the CSV
    assert "world.object_mass" not in rows  # a swept key is an input, not a metric
    assert (tmp_path / "ecdf.png").stat().st_size > 0


def test_ecdf_leaves_out_metrics_without_spread():
    df = _frame()
    assert rep._spread(df["object_position_error_max_m"])
    assert not rep._spread(df["internal_force_final_N"])
    assert not rep._spread(pd.Series([np.nan, np.nan]))
