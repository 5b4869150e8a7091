"""SIGINT and SIGTERM are a status (docs/guide/failure_behaviour.md): ``drake-coop run`` and
``drake-coop sweep`` stop cleanly with exit 130/143, a run's metrics.json says "interrupted"
(with the signals so far), a sweep's journal holds every finished row, no temporary folder is
left and no process survives (the sweep's Dask workers included). Every process is started and
stopped by its test."""

import json
import os
import signal
import subprocess
import sys
import time

import psutil
import pytest

from drake_coop.cli import main

#: How long a test waits for a subprocess to reach the point where it is interrupted [s].
START_TIMEOUT_S = 300
#: How long an interrupted process may take to write its outputs and stop its workers [s].
STOP_TIMEOUT_S = 120
SIGNALS = [(signal.SIGTERM, 143), (signal.SIGINT, 130)]


def _cli(*args):
    return [sys.executable, "-m", "drake_coop.cli", *map(str, args)]


def _wait_for(predicate, proc, what):
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        if predicate():
            return
        if proc.poll() is not None:
            pytest.fail(f"the process ended (exit {proc.returncode}) before {what}")
        time.sleep(0.2)
    proc.kill()
    pytest.fail(f"timed out waiting for {what}")


def _interrupt(proc, sig):
    """Sends ``sig`` to the process (SIGINT to its whole group, as Ctrl-C in a terminal does),
    waits for it, and returns (exit code, the descendants still alive)."""
    family = psutil.Process(proc.pid).children(recursive=True)
    if sig == signal.SIGINT:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    try:
        code = proc.wait(timeout=STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail(f"the process did not stop within {STOP_TIMEOUT_S} s of {sig.name}")
    _, alive = psutil.wait_procs(family, timeout=30)
    for p in alive:
        p.kill()
    return code, alive


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


@pytest.mark.parametrize("sig,code", SIGNALS, ids=["SIGTERM", "SIGINT"])
@pytest.mark.slow
def test_an_interrupted_run_records_its_status_and_leaves_nothing_behind(tmp_path, sig, code):
    out = tmp_path / "run"
    proc = subprocess.Popen(
        _cli("run", "abdallah_position_only", "--out", out, "--duration", 300, "--no-meshcat"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    # the progress line comes every 2 s of wall time once the simulation runs
    line = []
    _wait_for(lambda: line.append(proc.stderr.readline()) or "t = " in line[-1], proc, "progress")
    got, alive = _interrupt(proc, sig)
    stderr = proc.stderr.read()
    assert got == code, stderr
    assert alive == []
    assert "Traceback" not in stderr and f"interrupted by {sig.name}" in stderr
    record = json.loads((out / "metrics.json").read_text())
    assert record["status"] == "interrupted" and record["stop"]["signal"] == sig.name
    assert 0.0 < record["sim_time_s"] < 300.0
    assert (out / "signals.npz").exists()
    assert _leftovers(tmp_path) == []


SPEC = """\
scenario: hold_posture
duration: 0.3
compute: [metrics]
parameters:
  controller.joint_pd.kp: {values: [300.0, 320.0, 340.0, 360.0, 380.0, 400.0, 420.0, 440.0]}
"""


@pytest.mark.slow
@pytest.mark.parametrize("sig,code", SIGNALS, ids=["SIGTERM", "SIGINT"])
def test_an_interrupted_sweep_stops_its_workers_and_resumes(tmp_path, sig, code):
    spec = tmp_path / "s.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "out"
    journal = out / "rows.jsonl"
    proc = subprocess.Popen(
        _cli("sweep", spec, "--out", out, "--workers", 2),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    _wait_for(lambda: journal.exists() and journal.read_text().count("\n") >= 1, proc, "a row")
    got, alive = _interrupt(proc, sig)
    stderr = proc.stderr.read()
    assert got == code, stderr
    assert alive == [], f"processes left behind: {alive}"
    assert "Traceback" not in stderr and "rerun the same command to resume" in stderr
    rows = [json.loads(x) for x in journal.read_text().splitlines()]
    assert 1 <= len(rows) < 8 and all(r["status"] == "completed" for r in rows)
    assert main(["sweep", str(spec), "--out", str(out), "--workers", "2"]) == 0
    ids = sorted(json.loads(x)["point_id"] for x in journal.read_text().splitlines())
    assert ids == list(range(8))


def test_a_signal_while_the_outputs_are_written_waits_for_them(tmp_path, monkeypatch):
    """SIGTERM while the finished run writes its plots: the outputs are written whole and
    committed (status "completed"), then the interruption is raised (exit 143)."""
    import drake_coop.runner.report as report
    from drake_coop._interrupt import interruptible
    from drake_coop.errors import Interrupted
    from drake_coop.scenario import load_scenario

    write_plots = report.write_plots

    def plots_with_a_signal(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        return write_plots(*args, **kwargs)

    monkeypatch.setattr(report, "write_plots", plots_with_a_signal)
    out = tmp_path / "run"
    with pytest.raises(Interrupted) as err, interruptible():
        report.run(load_scenario("hold_posture"), out, duration=0.05, meshcat=False)
    assert err.value.exit_code == 143 and "after the run completed" in str(err.value)
    record = json.loads((out / "metrics.json").read_text())
    assert record["status"] == "completed" and (out / "joint_angles.png").exists()
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.slow
def test_ctrl_c_ends_a_live_session_and_keeps_it(tmp_path, sig):
    """Ctrl-C (or SIGTERM) is how a terminal user ends ``drake-coop live``: the session is
    written whole (status completed, the signal among its events), exit 0, nothing left."""
    out = tmp_path / "live"
    proc = subprocess.Popen(
        _cli("live", "hold_posture", "--out", out, "--meshcat-port", 0),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    line = []
    _wait_for(lambda: line.append(proc.stderr.readline()) or "t = " in line[-1], proc, "readout")
    got, alive = _interrupt(proc, sig)
    stderr = proc.stderr.read()
    assert got == 0, stderr
    assert alive == [] and "Traceback" not in stderr
    record = json.loads((out / "metrics.json").read_text())
    assert record["status"] == "completed" and record["sim_time_s"] > 0.0
    assert record["live"]["events"][-1]["kind"] == "interrupted"
    assert (out / "replay.html").exists() and (out / "signals.npz").exists()
    assert _leftovers(tmp_path) == []
