"""Sweep figures and tables: the 2-D stability map of two grid keys, and for Monte Carlo an ECDF
per metric with a table of quantiles.

* ``map.png`` (with ``plot: {x, y}`` and ``compute: [stability]``): the stable / unstable /
  failed regions of the linearization over the grid
  (:func:`drake_coop.analysis.maps.plot_map`), with a named analytic boundary
  (:data:`BOUNDARIES`) drawn over them.
* ``quantiles.csv``: per numeric metric, n, mean and the 5/25/50/75/95 % quantiles over the
  completed points.
* ``ecdf.png`` (Monte Carlo): the empirical CDF of each of the key metrics.
"""

from __future__ import annotations

import pathlib

import numpy as np

__all__ = ["BOUNDARIES", "KEY_METRICS", "map_result", "write_report"]


def _eq25(m, k):
    """Szewczyk Eq. (25)'s sufficient condition b (b + 1/k_F) > m k as a signed margin."""

    def margin(b, kf):
        lhs = b * (b + 1.0 / kf)
        return (lhs - m * k) / (lhs + m * k)

    return margin


#: Named analytic boundaries over (x, y) of a 2-D map: (margin function, legend label).
BOUNDARIES = {
    "eq25_transport_F_y1": (_eq25(45.0, 6200.0), "Eq. (25): b(b + 1/k_F) = m k"),
    "eq25_humanoid_right_x": (_eq25(10.0, 4000.0), "Eq. (25): b(b + 1/k_F) = m k"),
    "eq25_contact_F_y2": (
        lambda m, z: _eq25(m, 5400.0)(85.0, 6e-3),
        "Eq. (25) for F_y² (fails everywhere)",
    ),
}

#: Metrics summarized first (when present): the papers' criteria.
KEY_METRICS = (
    "object_position_error_max_m",
    "object_position_error_final_m",
    "interaction_force_final_N",
    "interaction_force_error_max_after_settle_N",
    "internal_force_error_max_N",
    "internal_force_final_N",
    "object_orientation_error_max_rad",
    "max_real_part",
)

#: A metric whose range over the points is below this fraction of its size is left out of
#: ecdf.png (it stays in quantiles.csv).
SPREAD_RTOL = 1e-6


def write_report(spec, df, out_dir) -> list[pathlib.Path]:
    """Writes the figures and tables that apply to the spec (see the module docstring)."""
    out = pathlib.Path(out_dir)
    files = [_quantiles(df, spec, out / "quantiles.csv")]
    if spec.plot.get("x") and spec.plot.get("y") and "stable" in df.columns:
        files.append(_map(spec, df, out / "map.png"))
    if spec.random:
        files.append(_ecdf(df, spec, out / "ecdf.png"))
    return files


def _numeric(df, spec):
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    skip = {"point_id", "seed", "eval_time_s", *spec.keys}
    cols = []
    for c in df.columns:
        if c in skip or not is_numeric_dtype(df[c]) or is_bool_dtype(df[c]):
            continue
        cols.append(c)
    key = [c for c in KEY_METRICS if c in cols]
    return key + [c for c in cols if c not in key]


def _quantiles(df, spec, path):
    import csv

    ok = df[df["status"] == "completed"] if "status" in df.columns else df
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["metric", "n", "mean", "p5", "p25", "p50", "p75", "p95"])
        for c in _numeric(ok, spec):
            v = ok[c].dropna().to_numpy(float)
            if not v.size:
                continue
            q = np.quantile(v, [0.05, 0.25, 0.5, 0.75, 0.95])
            w.writerow([c, v.size, f"{v.mean():.6g}", *(f"{x:.6g}" for x in q)])
    return path


def _spread(series) -> bool:
    """Whether a metric varies over the points by more than SPREAD_RTOL of its size (a metric
    the controller holds exactly, like a regulated force, has no distribution to plot)."""
    v = series.dropna().to_numpy(float)
    if not v.size:
        return False
    return bool(np.ptp(v) > SPREAD_RTOL * max(1.0, float(np.max(np.abs(v)))))


def _ecdf(df, spec, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_coop.plots import save_figure

    ok = df[df["status"] == "completed"]
    cols = [c for c in _numeric(ok, spec) if c in KEY_METRICS and _spread(ok[c])][:6]
    n = max(1, len(cols))
    fig, axes = plt.subplots(1, n, figsize=(3.2 * n, 3.0), squeeze=False)
    for ax, c in zip(axes[0], cols):
        v = np.sort(ok[c].dropna().to_numpy(float))
        ax.step(v, np.arange(1, v.size + 1) / v.size, where="post")
        ax.set_xlabel(c, fontsize=7)
        ax.set_ylabel("fraction of points ≤", fontsize=7)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7)
        ax.ticklabel_format(axis="x", useOffset=False)
    failed = int((df["status"] != "completed").sum())
    fig.suptitle(
        f"{spec.scenario.name}: {len(ok)} of {len(df)} points completed"
        + (f" ({failed} stopped or failed)" if failed else ""),
        fontsize=9,
    )
    save_figure(fig, path)
    return path


def _map(spec, df, path):
    from drake_coop.analysis.maps import plot_map

    plot_map(map_result(spec, df), path)
    return path


def map_result(spec, df):
    """The sweep's 2-D stability map (``plot: {x, y}``) as a
    :class:`~drake_coop.analysis.maps.MapResult` (for :func:`~drake_coop.analysis.maps.plot_map`
    and its CSV)."""
    from drake_coop.analysis.maps import Axis, MapResult, MapSpec

    kx, ky = spec.plot["x"], spec.plot["y"]
    xs, ys = np.array(spec.grid[kx]), np.array(spec.grid[ky])
    shape = (len(ys), len(xs))
    re, st, res = np.full(shape, np.nan), np.zeros(shape, bool), np.full(shape, np.nan)
    failed = np.zeros(shape, bool)
    own = np.full(shape, np.nan) if "stable_with_scenario_integrator" in df.columns else None
    for _, row in df.iterrows():
        i = int(np.argmin(np.abs(xs - row[kx])))
        j = int(np.argmin(np.abs(ys - row[ky])))
        if row["status"] == "failed" or row.get("stable") is None or row["stable"] != row["stable"]:
            failed[j, i] = True
            continue
        st[j, i] = bool(row["stable"])
        re[j, i] = row.get("max_real_part", np.nan)
        res[j, i] = row.get("equilibrium_residual", np.nan)
        if own is not None:
            o = row.get("stable_with_scenario_integrator")
            own[j, i] = np.nan if o is None or o != o else float(bool(o))
    labels = spec.plot.get("labels") or {}
    boundary = BOUNDARIES.get(spec.plot.get("boundary", ""), (None, ""))
    mspec = MapSpec(
        name=pathlib.Path(spec.path).stem,
        scenario=spec.scenario.name,
        x=Axis(labels.get(kx, kx), xs, lambda v: {kx: v}),
        y=Axis(labels.get(ky, ky), ys, lambda v: {ky: v}),
        expected_zeros=int(spec.stability.get("expected_zeros", 0)),
        analytic=boundary[0],
        analytic_label=boundary[1],
        sampled=bool(spec.stability.get("sampled")),
    )
    return MapResult(mspec, re, st, res, failed, own)
