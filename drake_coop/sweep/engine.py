"""The sweep engine: points on Dask, results journaled as they come, resumable.

``run_sweep(spec, out_dir)`` evaluates every point of a :class:`~drake_coop.sweep.spec.SweepSpec`
(:func:`~drake_coop.sweep.evaluate.evaluate_point`, one Dask task per point) on

* a ``distributed.LocalCluster`` it starts (``workers`` processes, one thread each; default:
  the core count), or
* an existing cluster (``scheduler="tcp://host:port"``); its workers must have drake_coop
  installed (the same version).

Results: every finished row is appended to ``DIR/rows.jsonl`` at once (one JSON line, flushed
and fsynced: an interrupted sweep loses at most the rows in flight, never a written one, and a
torn last line is ignored); ``DIR/results.parquet`` is rewritten from the journal at the end (one
row per point, sorted by ``point_id``). ``DIR/spec.yaml`` is the spec; re-running the same spec
into the same DIR resumes (points already in the journal are skipped), a different spec is
refused. A progress line shows done / total and an ETA.
"""

from __future__ import annotations

import json
import logging
import math
import os
import pathlib
import sys
import time

from drake_coop.errors import ConfigError
from drake_coop.sweep.spec import SweepSpec

__all__ = ["evaluate_scenarios", "read_journal", "results_frame", "run_sweep"]

JOURNAL = "rows.jsonl"
RESULTS = "results.parquet"
SPEC = "spec.yaml"


def _json_safe(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def read_journal(out_dir) -> dict[int, dict]:
    """The rows already written, by point id (a torn last line is skipped)."""
    path = pathlib.Path(out_dir) / JOURNAL
    rows: dict[int, dict] = {}
    if not path.exists():
        return rows
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue  # the line a killed sweep was writing
            rows[int(row["point_id"])] = row
    return rows


def results_frame(rows, keys):
    """The rows as a pandas DataFrame: point_id, the swept keys, status, error, then the rest."""
    import pandas as pd

    df = pd.DataFrame(sorted(rows, key=lambda r: r["point_id"]))
    first = ["point_id", *keys, "status", "error"]
    cols = [c for c in first if c in df.columns] + [c for c in df.columns if c not in first]
    return df[cols]


def _prepare(spec: SweepSpec, out: pathlib.Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    saved = out / SPEC
    if saved.exists():
        if saved.read_text() != spec.text:
            raise ConfigError(
                f"--out {out}: holds the results of a different sweep spec ({saved}); use "
                "another folder or delete it"
            )
    else:
        tmp = saved.with_suffix(".yaml.tmp")
        tmp.write_text(spec.text)
        os.replace(tmp, saved)


def _seed_state(spec: SweepSpec):
    """The shared equilibrium (or sampled steady state) for ``stability.shared_equilibrium``."""
    opts = spec.stability
    if "stability" not in spec.compute or not (
        opts.get("shared_equilibrium") or opts.get("sampled")
    ):
        return None
    from drake_coop.analysis.maps import equilibrium_state, sampled_steady_state

    if opts.get("sampled"):
        return sampled_steady_state(spec.scenario)
    return equilibrium_state(spec.scenario)


class _Progress:
    def __init__(self, total: int, done: int, enabled: bool):
        self.total, self.done, self.start_done = total, done, done
        self.enabled, self.t0 = enabled, time.time()

    def step(self):
        self.done += 1
        if not self.enabled:
            return
        width = 30
        k = int(width * self.done / max(self.total, 1))
        new = self.done - self.start_done
        elapsed = time.time() - self.t0
        eta = elapsed / new * (self.total - self.done) if new else float("nan")
        eta_s = f"{eta:5.0f} s" if math.isfinite(eta) else "    ?"
        sys.stderr.write(
            f"\r  [{'#' * k}{'.' * (width - k)}] {self.done}/{self.total} points, ETA {eta_s}"
        )
        sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _client(workers: int | None, scheduler: str | None):
    """(client, cluster or None): a LocalCluster of processes, or a connection."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="20s"), None
        except OSError as err:
            raise ConfigError(f"--scheduler {scheduler}: cannot connect ({err})") from None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        # CRITICAL: a point's failure reaches its row; at shutdown a worker's heartbeat racing
        # the closing scheduler logs a CommClosedError traceback at ERROR, which is noise.
        silence_logs=logging.CRITICAL,
    )
    return Client(cluster), cluster


def run_sweep(
    spec: SweepSpec,
    out_dir,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    client=None,
):
    """Evaluates the spec's points not yet in ``out_dir`` and writes the results (see the
    module docstring); returns the results DataFrame (every point, sorted by ``point_id``).

    Args:
        workers: LocalCluster processes (default: the core count).
        scheduler: the address of an existing Dask scheduler instead of a LocalCluster.
        client: an existing ``distributed.Client`` (tests); neither cluster is started.

    Raises:
        ConfigError: ``out_dir`` holds another spec's results, or the scheduler is unreachable.
    """
    from drake_coop.scenario import dump_scenario
    from drake_coop.sweep.evaluate import evaluate_point

    out = pathlib.Path(out_dir)
    _prepare(spec, out)
    done = read_journal(out)
    points = spec.points()
    todo = [p for p in points if p.point_id not in done]
    bar = _Progress(len(points), len(points) - len(todo), progress)
    if todo:
        seed_state = _seed_state(spec)
        tasks = []
        for p in todo:
            s = spec.point_scenario(p)
            tasks.append(
                {
                    "point_id": p.point_id,
                    "seed": p.seed,
                    "values": p.values,
                    "scenario_yaml": dump_scenario(s),
                    "name": spec.scenario.name,
                    "compute": spec.compute,
                    "stability": spec.stability,
                    "seed_state": seed_state,
                }
            )
        own_client = client is None
        own_cluster = None
        if own_client:
            client, own_cluster = _client(workers, scheduler)
        try:
            _evaluate_all(client, tasks, out, done, bar, evaluate_point)
        finally:
            if own_client:
                client.close()
            if own_cluster is not None:
                own_cluster.close()
    bar.close()
    df = results_frame(list(done.values()), spec.keys)
    tmp = out / (RESULTS + ".tmp")
    df.to_parquet(tmp, index=False)
    os.replace(tmp, out / RESULTS)
    return df


def evaluate_scenarios(
    scenarios: dict,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    client=None,
) -> dict:
    """Runs a set of resolved scenarios as one Dask job, one task each (the points of a sweep
    whose variations are not a grid: ``drake-coop compare --robustness``); returns {key: row}
    with the rows of :func:`~drake_coop.sweep.evaluate.evaluate_point` (``status``, ``error``
    and every scalar metric; a failed run is a row, never an exception).

    Args:
        scenarios: {key: Scenario}; the keys are any hashable labels.
        workers, scheduler, client: as :func:`run_sweep`.
    """
    from distributed import as_completed

    from drake_coop.scenario import dump_scenario
    from drake_coop.sweep.evaluate import evaluate_point

    keys = list(scenarios)
    tasks = [
        {
            "point_id": i,
            "seed": 0,
            "values": {},
            "scenario_yaml": dump_scenario(scenarios[k]),
            "name": scenarios[k].name,
            "compute": ("metrics",),
            "stability": {},
            "seed_state": None,
        }
        for i, k in enumerate(keys)
    ]
    bar = _Progress(len(tasks), 0, progress)
    own_cluster = None
    own_client = client is None
    if own_client:
        client, own_cluster = _client(workers, scheduler)
    rows: dict = {}
    try:
        futures = [
            client.submit(evaluate_point, t, key=f"run-{t['point_id']}", pure=False) for t in tasks
        ]
        for fut in as_completed(futures):
            pid = int(str(fut.key).split("-")[-1])
            try:
                row = fut.result()
            except Exception as err:  # noqa: BLE001 - a worker lost mid-task: a failed row
                text = str(err).strip()
                row = {
                    "point_id": pid,
                    "status": "failed",
                    "error": f"{type(err).__name__}: {text.splitlines()[0] if text else ''}",
                }
            rows[keys[pid]] = row
            bar.step()
    finally:
        bar.close()
        if own_client:
            client.close()
        if own_cluster is not None:
            own_cluster.close()
    return rows


def _evaluate_all(client, tasks, out, done, bar, fn):
    from distributed import as_completed

    futures = [client.submit(fn, t, key=f"point-{t['point_id']}", pure=False) for t in tasks]
    with open(out / JOURNAL, "a", encoding="utf-8") as journal:
        for fut in as_completed(futures):
            try:
                row = fut.result()
            except Exception as err:  # noqa: BLE001 - a worker lost mid-task: a failed row
                pid = int(str(fut.key).split("-")[-1])
                task = next(t for t in tasks if t["point_id"] == pid)
                text = str(err).strip()
                row = {
                    "point_id": pid,
                    "seed": task["seed"],
                    **task["values"],
                    "status": "failed",
                    "error": f"{type(err).__name__}: {text.splitlines()[0] if text else ''}",
                }
            journal.write(json.dumps({k: _json_safe(v) for k, v in row.items()}) + "\n")
            journal.flush()
            os.fsync(journal.fileno())
            done[int(row["point_id"])] = row
            bar.step()
