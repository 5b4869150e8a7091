"""Parameter sweeps and Monte Carlo over any scenario, on Dask (``drake-coop sweep``).

Modules: :mod:`~drake_coop.sweep.spec` (the YAML spec, its keys and points),
:mod:`~drake_coop.sweep.evaluate` (one point, on a worker), :mod:`~drake_coop.sweep.engine`
(Dask, the journal, resume, results.parquet), :mod:`~drake_coop.sweep.report` (map, ECDF,
quantiles). The stability maps of ``drake-coop map`` are the shipped specs in
``diagrams/sweeps/`` (:func:`stability_map`).
"""

from __future__ import annotations

import pathlib

from drake_coop.sweep.spec import SweepSpec, load_sweep, load_sweep_text

__all__ = ["SweepSpec", "load_sweep", "load_sweep_text", "regrid", "run_sweep", "stability_map"]


def run_sweep(spec, out_dir, **kwargs):
    """See :func:`drake_coop.sweep.engine.run_sweep` (imports Dask on first use)."""
    from drake_coop.sweep.engine import run_sweep as _run

    return _run(spec, out_dir, **kwargs)


def regrid(spec: SweepSpec, n: int) -> SweepSpec:
    """The spec with ``n`` values per grid axis over the same range (geometric when the range
    spans more than a factor 20), its text marked so that a results folder tells them apart."""
    import dataclasses as dc

    import numpy as np

    from drake_coop.errors import ConfigError
    from drake_coop.sweep.spec import MAX_POINTS

    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"--grid: expected an integer >= 1 values per axis, got {n!r}")
    total = n ** len(spec.grid) * (spec.samples if spec.random else 1)
    if total > MAX_POINTS:
        raise ConfigError(
            f"--grid {n}: {total:,} points ({len(spec.grid)} axes) exceed the limit of "
            f"{MAX_POINTS:,}"
        )
    grid = {}
    for key, values in spec.grid.items():
        v = np.asarray(values, float)
        geo = np.all(v > 0) and v[-1] / v[0] > 20
        grid[key] = [float(x) for x in (np.geomspace if geo else np.linspace)(v[0], v[-1], n)]
    return dc.replace(spec, grid=grid, text=spec.text + f"\n# regridded: {n} values per axis\n")


def stability_map(
    name: str, *, out_dir=None, workers: int | None = None, grid: int | None = None, **kwargs
):
    """Runs the shipped map ``diagrams/sweeps/<name>.yaml`` and returns its
    :class:`~drake_coop.analysis.maps.MapResult` (``grid``: values per axis instead of the
    spec's). Results go to ``out_dir`` (default: a temporary folder)."""
    import tempfile

    from drake_coop.sweep.report import map_result

    spec = load_sweep(name)
    if grid:
        spec = regrid(spec, grid)
    if out_dir is None:
        with tempfile.TemporaryDirectory() as tmp:
            df = run_sweep(spec, pathlib.Path(tmp) / name, workers=workers, **kwargs)
    else:
        df = run_sweep(spec, out_dir, workers=workers, **kwargs)
    return map_result(spec, df)
