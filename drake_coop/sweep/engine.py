"""The sweep engine: points on Dask, results journaled as they come, resumable.

``run_sweep(spec, out_dir)`` evaluates every point of a :class:`~drake_coop.sweep.spec.SweepSpec`
(:func:`~drake_coop.sweep.evaluate.evaluate_point`, one Dask task per point) on

* a ``distributed.LocalCluster`` it starts (``workers`` processes, one thread each; default:
  the core count), or
* an existing cluster (``scheduler="tcp://host:port"``); its workers must have drake_coop
  installed (the same version).

Results: every finished row is appended to ``DIR/rows.jsonl`` at once (one JSON line, flushed
and fsynced: an interrupted sweep loses at most the rows in flight, never a written one);
``DIR/results.parquet`` is rewritten from the journal at the end (one row per point, sorted by
``point_id``). ``DIR/spec.yaml`` is the spec and ``DIR/identity.json`` what its results depend on
(:func:`sweep_identity`: the spec's text, the base scenario as loaded, a world file's text and
the package version). Re-running the same sweep into the same DIR resumes: points already in the
journal are skipped; a different spec, an edited base scenario or world file, or another
drake_coop version is refused. On resume the journal is checked (:func:`read_journal`): a torn
last line (a crash mid-write) is cut off with a warning; a row that is not a JSON object, lacks
``point_id`` or ``status``, names a point the spec does not have, disagrees with that point's
values or seed, or repeats a point, is refused with its line number. One sweep writes into a DIR
at a time (a lock file). SIGINT/SIGTERM end a sweep with exit 130/143: the journal holds every
finished row, results.parquet the rows so far, the workers are shut down; rerun to resume.

Points are generated lazily and submitted a window at a time (at most
:data:`IN_FLIGHT_PER_WORKER` per worker), so a large sweep never holds every task in memory.
A progress line shows done / total and an ETA.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import pathlib
import re
import signal
import socket
import sys
import threading
import time
import uuid

from drake_coop.errors import ConfigError
from drake_coop.sweep.spec import SweepSpec

__all__ = [
    "check_workers",
    "evaluate_scenarios",
    "read_journal",
    "results_frame",
    "run_sweep",
    "sweep_identity",
]

JOURNAL = "rows.jsonl"
RESULTS = "results.parquet"
SPEC = "spec.yaml"
IDENTITY = "identity.json"
LOCK = ".sweep.lock"
#: Tasks submitted per worker ahead of the results (the rest are generated when needed).
IN_FLIGHT_PER_WORKER = 4
#: Local worker processes allowed per core (each holds its own Drake plant and compiled
#: kernels, a few hundred MB).
MAX_WORKERS_PER_CORE = 4
#: Seconds to wait for a TCP connection to ``--scheduler`` before refusing it.
SCHEDULER_CONNECT_TIMEOUT_S = 3.0
_SCHEDULER = re.compile(r"^(tcp|tls)://(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")


def _json_safe(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def read_journal(out_dir, spec: SweepSpec | None = None) -> dict[int, dict]:
    """The rows already written, by point id.

    A torn last line (a crash mid-write: no newline at its end, or not JSON) is cut off the
    file with a warning on stderr, so the next row starts on a line of its own. With ``spec``,
    every row is checked against the spec's points (see the module docstring).

    Raises:
        ConfigError: a malformed or foreign row (naming the journal and the line).
    """
    path = pathlib.Path(out_dir) / JOURNAL
    rows: dict[int, dict] = {}
    if not path.exists():
        return rows
    data = path.read_bytes()
    lines = data.split(b"\n")
    # the bytes after the last newline: empty, or a row a crash cut short
    complete, tail = lines[:-1], lines[-1]
    if tail.strip():
        try:
            json.loads(tail)
            whole = True
        except ValueError:
            whole = False
        if whole:
            complete.append(tail)
            with open(path, "ab") as fh:
                fh.write(b"\n")
        else:
            _cut_torn_tail(path, len(data) - len(tail), len(tail))
    elif complete and complete[-1].strip():
        try:
            json.loads(complete[-1])
        except ValueError:  # a torn line that happens to end in a newline byte
            cut = len(data) - len(tail) - len(complete[-1]) - 1
            _cut_torn_tail(path, cut, len(data) - cut)
            complete = complete[:-1]
    points = None
    if spec is not None:
        points = {p.point_id: p for p in spec.iter_points()}
    for number, line in enumerate(complete, start=1):
        if not line.strip():
            continue
        where = f"{path}: line {number}"
        try:
            row = json.loads(line)
        except ValueError:
            raise ConfigError(
                f"{where}: not a JSON row (a corrupted journal); move the folder away or "
                "delete it to start over"
            ) from None
        _check_row(row, where, points)
        pid = int(row["point_id"])
        if pid in rows:
            raise ConfigError(f"{where}: point {pid} is already in the journal (two sweeps wrote?)")
        rows[pid] = row
    return rows


def _cut_torn_tail(path: pathlib.Path, keep: int, torn: int) -> None:
    with open(path, "r+b") as fh:
        fh.truncate(keep)
        fh.flush()
        os.fsync(fh.fileno())
    print(
        f"drake-coop: warning: {path}: the last line was cut short ({torn} bytes, a crash while "
        "it was written); removed, its point runs again",
        file=sys.stderr,
        flush=True,
    )


def _check_row(row, where: str, points) -> None:
    if not isinstance(row, dict):
        raise ConfigError(f"{where}: expected a JSON object (a row), got {type(row).__name__}")
    pid = row.get("point_id")
    if isinstance(pid, bool) or not isinstance(pid, int):
        raise ConfigError(f"{where}: expected an integer point_id, got {pid!r}")
    if not isinstance(row.get("status"), str):
        raise ConfigError(f"{where}: the row of point {pid} has no status")
    if points is None:
        return
    point = points.get(pid)
    if point is None:
        raise ConfigError(
            f"{where}: point {pid} is not a point of this spec (0..{len(points) - 1}): a foreign "
            "row; use another --out"
        )
    if row.get("seed") != point.seed:
        raise ConfigError(
            f"{where}: point {pid} has seed {row.get('seed')!r}, the spec's is {point.seed}: a "
            "foreign row; use another --out"
        )
    for key, value in point.values.items():
        if key not in row or row[key] != value:
            raise ConfigError(
                f"{where}: point {pid} has {key} = {row.get(key)!r}, the spec's is {value!r}: a "
                "foreign row; use another --out"
            )


def results_frame(rows, keys):
    """The rows as a pandas DataFrame: point_id, the swept keys, status, error, then the rest."""
    import pandas as pd

    df = pd.DataFrame(sorted(rows, key=lambda r: r["point_id"]))
    first = ["point_id", *keys, "status", "error"]
    cols = [c for c in first if c in df.columns] + [c for c in df.columns if c not in first]
    return df[cols]


def sweep_identity(spec: SweepSpec) -> dict:
    """What a sweep's results depend on: digests of the spec's text, of the base scenario's file
    and of a world file it names (by content: the project folder may move between two runs),
    and the drake_coop version. Two runs into one folder must agree on all of it. (Model files
    the world loads are covered by the version for shipped ones, not for a user's own.)"""
    import drake_coop

    def digest(text: str) -> str:
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def text_of(path) -> str:
        try:
            return pathlib.Path(path).read_text(encoding="utf-8", errors="replace")
        except (OSError, TypeError):
            return ""

    world = ""
    ref = spec.scenario.world.file
    if ref:
        from drake_coop.plant.world_description import world_file_path

        with contextlib.suppress(Exception):
            world = text_of(world_file_path(ref, base_dir=spec.scenario.world.base_dir))
    base = text_of(getattr(spec.scenario, "source", ""))
    return {
        "spec": digest(spec.text),
        "base_scenario": digest(base) if base else None,
        "world_file": digest(world) if world else None,
        "drake_coop_version": drake_coop.__version__,
    }


_IDENTITY_WORDS = {
    "spec": "the sweep spec",
    "base_scenario": "the base scenario file",
    "world_file": "the world file",
    "drake_coop_version": "the drake_coop version",
}


def _prepare(spec: SweepSpec, out: pathlib.Path) -> None:
    """Checks (or starts) the results folder: see the module docstring."""
    from drake_coop.runner.output import resolve_out

    real = resolve_out(out)
    saved, ident = real / SPEC, real / IDENTITY
    identity = sweep_identity(spec)
    if real.is_dir() and any(real.iterdir()) and not saved.exists():
        raise ConfigError(
            f"--out {out}: the folder is not empty and holds no sweep ({SPEC}); nothing was "
            "touched - choose a new or empty folder"
        )
    real.mkdir(parents=True, exist_ok=True)
    if saved.exists():
        if saved.read_text() != spec.text:
            raise ConfigError(
                f"--out {out}: holds the results of a different sweep spec ({saved}); use "
                "another folder or delete it"
            )
        try:
            before = json.loads(ident.read_text())
        except (OSError, ValueError):
            before = None
        if before is None and (real / JOURNAL).exists():
            raise ConfigError(
                f"--out {out}: its rows have no {IDENTITY} (an older drake_coop wrote them), so "
                "they may not belong to this base scenario; use another folder or delete it"
            )
        if before is not None and before != identity:
            what = [w for k, w in _IDENTITY_WORDS.items() if before.get(k) != identity.get(k)]
            raise ConfigError(
                f"--out {out}: {' and '.join(what)} changed since its rows were computed "
                f"({before} -> {identity}); mixing both would be wrong - use another folder"
            )
    for path, text in ((saved, spec.text), (ident, json.dumps(identity, indent=2) + "\n")):
        if not path.exists():
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(text)
            os.replace(tmp, path)


@contextlib.contextmanager
def _locked(out: pathlib.Path):
    """One sweep at a time writes into ``out`` (an advisory lock on ``out/.sweep.lock``)."""
    import fcntl

    with open(out / LOCK, "w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise ConfigError(
                f"--out {out}: another sweep is writing into this folder right now"
            ) from None
        yield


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


def check_workers(workers, n_tasks: int, flag: str = "--workers") -> int:
    """The local worker count: ``workers`` (default: the core count, at most ``n_tasks``).

    Raises:
        ConfigError: not an integer in 1..min(n_tasks, MAX_WORKERS_PER_CORE x cores).
    """
    cores = os.cpu_count() or 1
    if workers is None:
        return max(1, min(cores, n_tasks))
    top = max(1, min(n_tasks, MAX_WORKERS_PER_CORE * cores))
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= top:
        why = (
            f"the point count {n_tasks}"
            if n_tasks <= MAX_WORKERS_PER_CORE * cores
            else f"{MAX_WORKERS_PER_CORE} per core ({cores} cores; each worker holds a Drake "
            "process of a few hundred MB)"
        )
        raise ConfigError(f"{flag}: expected 1..{top} worker processes ({why}), got {workers!r}")
    return workers


def check_scheduler(address: str) -> str:
    """``address`` if it is ``tcp://host:port`` (or ``tls://``) and something listens there.

    Raises:
        ConfigError: a malformed address, or no answer within SCHEDULER_CONNECT_TIMEOUT_S.
    """
    m = _SCHEDULER.match(str(address))
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise ConfigError(
            f"--scheduler: expected tcp://host:port (port 1..65535), e.g. tcp://10.0.0.5:8786, "
            f"got {address!r}"
        )
    host, port = m.group(2).strip("[]"), int(m.group(3))
    try:
        with socket.create_connection((host, port), timeout=SCHEDULER_CONNECT_TIMEOUT_S):
            pass
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise ConfigError(
            f"--scheduler {address}: no Dask scheduler answers there ({reason}, waited at most "
            f"{SCHEDULER_CONNECT_TIMEOUT_S:g} s)"
        ) from None
    return address


def _client(workers: int | None, scheduler: str | None, n_tasks: int = 1 << 30):
    """(client, cluster or None, worker count): a LocalCluster of processes, or a connection."""
    from distributed import Client, LocalCluster

    if scheduler:
        check_scheduler(scheduler)
        try:
            client = Client(scheduler, timeout="20s")
        except OSError as err:
            raise ConfigError(f"--scheduler {scheduler}: cannot connect ({err})") from None
        return client, None, max(1, len(client.scheduler_info().get("workers", {})))
    n = check_workers(workers, n_tasks)
    # The workers are started with SIGINT ignored (a spawned Python keeps an ignored SIGINT):
    # Ctrl-C reaches the whole process group, and the driver, not each worker, ends the sweep
    # and shuts the workers down (otherwise every worker prints its KeyboardInterrupt).
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",  # a free port: 8787 may be taken (no warning)
            # CRITICAL: a point's failure reaches its row; at shutdown a worker's heartbeat
            # racing the closing scheduler logs a CommClosedError traceback at ERROR (noise).
            silence_logs=logging.CRITICAL,
        )
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster, n


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None, n_tasks: int = 1 << 30):
    """A ``distributed.Client`` for several jobs (``drake-coop tune``'s rounds): a LocalCluster
    of ``workers`` processes (checked against ``n_tasks``), or a connection to ``scheduler``;
    closed on exit."""
    client, cluster, _ = _client(workers, scheduler, n_tasks)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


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
        workers: LocalCluster processes (default: the core count; 1..the point count).
        scheduler: the address of an existing Dask scheduler instead of a LocalCluster.
        client: an existing ``distributed.Client`` (tests); neither cluster is started.

    Raises:
        ConfigError: ``out_dir`` holds another sweep's results (or a malformed journal), the
            worker count is out of range, or the scheduler is unreachable.
        Interrupted: SIGINT/SIGTERM; the journal and results.parquet hold the rows so far.
    """
    out = pathlib.Path(out_dir)
    n_points = spec.num_points
    if client is None and not scheduler:
        check_workers(workers, n_points)
    _prepare(spec, out)
    out = out.resolve()
    with _locked(out):
        done = read_journal(out, spec)
        todo = sum(1 for p in spec.iter_points() if p.point_id not in done)
        bar = _Progress(n_points, n_points - todo, progress)
        try:
            if todo:
                _run_points(spec, out, done, bar, todo, workers, scheduler, client)
        finally:
            bar.close()
            df = results_frame(list(done.values()), spec.keys)
            tmp = out / (RESULTS + ".tmp")
            df.to_parquet(tmp, index=False)
            os.replace(tmp, out / RESULTS)
    return df


def _run_points(spec, out, done, bar, todo, workers, scheduler, client) -> None:
    from drake_coop.scenario import dump_scenario
    from drake_coop.sweep.evaluate import evaluate_point

    seed_state = _seed_state(spec)

    def tasks():
        for p in spec.iter_points():
            if p.point_id in done:
                continue
            yield {
                "point_id": p.point_id,
                "seed": p.seed,
                "values": p.values,
                "scenario_yaml": dump_scenario(spec.point_scenario(p)),
                "name": spec.scenario.name,
                "compute": spec.compute,
                "stability": spec.stability,
                "seed_state": seed_state,
            }

    own_client = client is None
    own_cluster = None
    n_workers = 1
    if own_client:
        # checked against the spec's points (run_sweep); a resume with fewer points left
        # starts only as many workers as there are points
        left = None if workers is None else min(workers, todo)
        client, own_cluster, n_workers = _client(left, scheduler, todo)
    else:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
    try:
        _evaluate_all(client, tasks(), out, done, bar, evaluate_point, n_workers)
    finally:
        if own_client:
            client.close()
        if own_cluster is not None:
            own_cluster.close()


def evaluate_scenarios(
    scenarios: dict,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    client=None,
    compute=("metrics",),
    stability: dict | None = None,
    seed_state=None,
) -> dict:
    """Runs a set of resolved scenarios as one Dask job, one task each (the points of a sweep
    whose variations are not a grid: ``drake-coop compare --robustness``, ``drake-coop tune``);
    returns {key: row} with the rows of :func:`~drake_coop.sweep.evaluate.evaluate_point`
    (``status``, ``error`` and every scalar metric and/or the stability keys; a failed run is a
    row, never an exception).

    Args:
        scenarios: {key: Scenario}; the keys are any hashable labels.
        workers, scheduler, client: as :func:`run_sweep`.
        compute, stability, seed_state: as a sweep spec's ``compute`` and ``stability`` and the
            shared equilibrium of ``stability.shared_equilibrium``
            (:func:`~drake_coop.analysis.maps.equilibrium_state`).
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
            "compute": tuple(compute),
            "stability": dict(stability or {}),
            "seed_state": seed_state,
        }
        for i, k in enumerate(keys)
    ]
    bar = _Progress(len(tasks), 0, progress)
    rows: dict = {}
    with contextlib.ExitStack() as stack:
        if client is None:
            client = stack.enter_context(dask_client(workers, scheduler, len(tasks)))
        stack.callback(bar.close)
        # keys unique to this call: a client reused for several jobs (tune's rounds) would
        # otherwise hand a new task an earlier task's result under the same key
        token = uuid.uuid4().hex[:12]
        futures = [
            client.submit(evaluate_point, t, key=f"run-{token}-{t['point_id']}", pure=False)
            for t in tasks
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
    return rows


def _evaluate_all(client, tasks, out, done, bar, fn, n_workers: int) -> None:
    """Submits ``tasks`` (an iterator) a window at a time and journals each finished row."""
    from distributed import as_completed

    window = IN_FLIGHT_PER_WORKER * max(1, n_workers)
    pending: dict = {}  # future key -> task (for a lost worker's row)
    token = uuid.uuid4().hex[:12]  # keys unique to this job on a shared scheduler

    def submit(n):
        for task in tasks:
            fut = client.submit(fn, task, key=f"point-{token}-{task['point_id']}", pure=False)
            pending[fut.key] = task
            queue.add(fut)
            n -= 1
            if n == 0:
                return

    queue = as_completed([])
    submit(window)
    try:
        with open(out / JOURNAL, "a", encoding="utf-8") as journal:
            for fut in queue:
                task = pending.pop(fut.key)
                try:
                    row = fut.result()
                except Exception as err:  # noqa: BLE001 - a worker lost mid-task: a failed row
                    text = str(err).strip()
                    row = {
                        "point_id": task["point_id"],
                        "seed": task["seed"],
                        **task["values"],
                        "status": "failed",
                        "error": f"{type(err).__name__}: {text.splitlines()[0] if text else ''}",
                    }
                line = json.dumps({k: _json_safe(v) for k, v in row.items()}) + "\n"
                done[int(row["point_id"])] = row  # first: results.parquet has what is journaled
                journal.write(line)  # one write per row: a crash tears at most the last line
                journal.flush()
                os.fsync(journal.fileno())
                bar.step()
                submit(1)
    except BaseException:
        client.cancel(list(queue.futures))
        raise
