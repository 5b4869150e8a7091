"""The sweep engine on Dask: a LocalCluster started here, a real scheduler and two workers
started as separate processes on 127.0.0.1, resume after a SIGKILL, and bad specs refused
before any worker starts. Every server is started and stopped by its test."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from drake_coop.cli import main
from drake_coop.sweep import load_sweep_text, run_sweep

SPEC = """\
scenario: szewczyk_transport
duration: 0.3
compute: [metrics]
overrides:
  safety.consistency_monitor: false
parameters:
  controller.distributed_impedance.arm1.y.damping: {values: [1930.0, 800.0]}
  world.grasp.translational_stiffness: {values: [1.0e+5, 1.0e+8]}
"""
#: 1e8 N/m contacts cannot be integrated with the scenario's 1 ms explicit steps: those points
#: diverge, and their rows say so (the sweep goes on).
TIMEOUT_S = 600


def _spec(tmp_path, text=SPEC, name="s.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _check_results(out, n):
    df = pd.read_parquet(out / "results.parquet")
    assert sorted(df["point_id"]) == list(range(n))
    assert (out / "spec.yaml").exists()
    lines = (out / "rows.jsonl").read_text().splitlines()
    ids = [json.loads(x)["point_id"] for x in lines]
    assert sorted(ids) == list(range(n))  # every point exactly once
    return df


@pytest.mark.slow
def test_sweep_on_a_local_cluster_records_failed_points(tmp_path):
    spec = load_sweep_text(SPEC, filename=str(tmp_path / "s.yaml"))
    out = tmp_path / "out"
    df = run_sweep(spec, out, workers=2, progress=False)
    _check_results(out, 4)
    stiff = df["world.grasp.translational_stiffness"] == 1.0e8
    assert set(df.loc[~stiff, "status"]) == {"completed"}
    assert set(df.loc[stiff, "status"]) <= {"diverged", "safety_stop", "failed"}
    assert df.loc[stiff, "error"].notna().all()
    assert df.loc[~stiff, "internal_force_error_max_including_transients_N"].max() < 1.0
    # rerun: nothing left to do, the same results
    again = run_sweep(spec, out, workers=2, progress=False)
    pd.testing.assert_frame_equal(again, df)


def test_a_different_spec_into_the_same_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "spec.yaml").write_text("scenario: hold_posture\n")
    code = main(["sweep", str(_spec(tmp_path)), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "holds the results of a different sweep spec" in err


def test_bad_spec_is_one_line_before_any_worker_starts(tmp_path, capsys):
    bad = _spec(tmp_path, SPEC.replace("damping: {values", "dampng: {values"), "bad.yaml")
    out = tmp_path / "out"
    code = main(["sweep", str(bad), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "bad.yaml" in err and "dampng" in err
    assert not out.exists()


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_sweep_on_a_separate_scheduler_and_two_workers(tmp_path, capsys):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    procs = [
        subprocess.Popen(
            [*dask, "--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        time.sleep(2.0)
        for i in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "distributed.cli.dask_worker",
                        address,
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--host",
                        "127.0.0.1",
                        "--name",
                        f"w{i}",
                        "--no-dashboard",
                    ],
                    env=env,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        from distributed import Client

        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=120)
            workers = set(c.scheduler_info()["workers"])
        out = tmp_path / "out"
        code = main(["sweep", str(_spec(tmp_path)), "--out", str(out), "--scheduler", address])
        assert code == 0, capsys.readouterr().err
        df = _check_results(out, 4)
        assert len(workers) == 2 and (df["status"] == "completed").sum() == 2
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.mark.slow
def test_killed_sweep_resumes_with_every_point_exactly_once(tmp_path):
    text = SPEC.replace(
        "[1930.0, 800.0]", "[1930.0, 1800.0, 1600.0, 1400.0, 1200.0, 1000.0, 900.0, 800.0]"
    ).replace("  world.grasp.translational_stiffness: {values: [1.0e+5, 1.0e+8]}\n", "")
    spec = _spec(tmp_path, text)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "drake_coop.cli", "sweep", str(spec), "--out", str(out)]
    cmd += ["--workers", "2"]
    proc = subprocess.Popen(
        cmd, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    journal = out / "rows.jsonl"
    deadline = time.time() + TIMEOUT_S
    while time.time() < deadline:
        if journal.exists() and len(journal.read_text().splitlines()) >= 2:
            break
        if proc.poll() is not None:
            pytest.fail("the sweep ended before it could be killed")
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)  # the driver and its LocalCluster workers
    proc.wait(timeout=30)
    written = len(journal.read_text().splitlines())
    assert 2 <= written < 8
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "2"]) == 0
    df = _check_results(out, 8)
    assert (df["status"] == "completed").all()


def _stale_row():
    return {"point_id": 0, "status": "completed", "sim_time_s": -1.0}


@pytest.mark.slow
def test_jobs_on_one_client_get_their_own_results():
    """``drake-coop tune`` runs several jobs on one cluster: a job's task keys are its own. With
    keys reused across jobs, Dask hands a new task the result a task of the same key still held
    on the scheduler has (here one held on purpose; in a tune, the previous round's, until the
    scheduler has released it)."""
    from drake_coop.runner.report import with_duration
    from drake_coop.scenario import load_scenario
    from drake_coop.sweep.engine import dask_client, evaluate_scenarios

    base = load_scenario("szewczyk_transport")
    with dask_client(workers=2) as client:
        held = [client.submit(_stale_row, key=k, pure=False) for k in ("run-0", "run-1")]
        for f in held:
            f.result()
        for duration in (0.1, 0.2):
            jobs = {k: with_duration(base, duration * (k + 1)) for k in (0, 1)}
            rows = evaluate_scenarios(jobs, client=client, progress=False)
            for k, row in rows.items():
                assert row["status"] == "completed"
                assert row["sim_time_s"] == pytest.approx(duration * (k + 1))
