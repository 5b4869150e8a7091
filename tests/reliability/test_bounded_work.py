"""Values that would hang the tool or eat the machine are refused at load, naming the key and
the bound (drake_coop/_bounds.py); a run that crawls anyway stops with status "timed_out"
instead of hanging. Each case: one line, exit 2, nothing written."""

import json
import re

import pytest
from reliability_helpers import cli, one_line

from drake_coop._bounds import MAX_EVENTS, MAX_GAIN, MAX_LOG_SAMPLES
from drake_coop.errors import EXIT_CODES, ConfigError, TimedOut
from drake_coop.resources import diagrams_dir
from drake_coop.runner import run
from drake_coop.scenario import load_scenario_text

HOLD = (diagrams_dir() / "hold_posture.yaml").read_text()
TRANSPORT = (diagrams_dir() / "szewczyk_transport.yaml").read_text()


def _edit(text, old, new):
    assert old in text, old
    return text.replace(old, new)


NOISE = """
faults:
  - {signal: grasp_forces, kind: noise, sigma: 0.1, index: 0, noise_period_s: PERIOD, seed: SEED}
"""


@pytest.mark.parametrize(
    "text,match",
    [
        (
            _edit(HOLD, "kp: 400.0", "kp: 1.0e+308"),
            re.escape(f"exceeds the bound {MAX_GAIN:g} for a gain"),
        ),
        (_edit(HOLD, "kp: 400.0", "kp: .inf"), "controller.joint_pd.kp"),
        (
            _edit(HOLD, "max_step: 0.02", "max_step: 0.02\n  log_period: 1.0e-9"),
            r"simulation.log_period: expected 0 or a period in \[1e-06",
        ),
        (
            _edit(HOLD, "max_step: 0.02", "max_step: 0.02\n  log_period: 1.0e-6"),
            re.escape(f"more than the bound {MAX_LOG_SAMPLES:.3g}"),
        ),
        (
            HOLD + NOISE.replace("PERIOD", "1.0e-12").replace("SEED", "1"),
            r"faults\[0\].noise_period_s: expected 0 or a period in \[1e-06",
        ),
        (
            _edit(HOLD, "duration: 2.0", "duration: 100.0")
            + NOISE.replace("PERIOD", "1.0e-6").replace("SEED", "1"),
            re.escape(f"more than the bound {MAX_EVENTS:.3g}"),
        ),
        (
            HOLD + NOISE.replace("PERIOD", "0.001").replace("SEED", "-3"),
            r"faults\[0\].seed: expected an integer seed",
        ),
        (_edit(TRANSPORT, "segment_duration: 1.5", "segment_duration: 1.0e-9"), "segment_duration"),
        (
            _edit(HOLD, "  object: bar", "  object: bar\n  object_inertia: [1.0, 1.0, 5.0]"),
            "triangle inequality",
        ),
        (_edit(HOLD, "type: joint_pd", "type: [joint_pd]"), "controller.type: expected a"),
        (HOLD + "\nsafety: {stale_ticks: 1000000000}\n", "expected a count of at most"),
        (HOLD + "\nvisualization: {frame_rate: 1.0e+9}\n", "visualization.frame_rate: expected a"),
    ],
    ids=[
        "gain_1e308",
        "gain_inf",
        "log_period_1e-9",
        "log_samples",
        "noise_period_1e-12",
        "noise_samples",
        "negative_seed",
        "segment_1e-9",
        "inertia",
        "type_list",
        "count",
        "frame_rate",
    ],
)
def test_absurd_values_are_refused_at_load_naming_the_key(capsys, tmp_path, text, match):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match) as err:
        load_scenario_text(text, filename=str(path))
    assert str(err.value).startswith(str(path))
    code, stdout, stderr = cli(capsys, "run", path, "--out", tmp_path / "out", "--no-meshcat")
    assert code == EXIT_CODES["bad_input"] and str(path) in one_line(stderr)
    assert "running" not in stdout and not (tmp_path / "out").exists()


def test_a_duration_override_is_bounded_like_the_files_own(capsys, tmp_path):
    out = tmp_path / "out"
    code, stdout, stderr = cli(capsys, "run", "hold_posture", "--duration", "1e9", "--out", out)
    assert code == EXIT_CODES["bad_input"] and "--duration 1e+09" in one_line(stderr)
    assert "samples over the run" in one_line(stderr)
    assert "running" not in stdout and not out.exists()


def test_a_negative_settle_time_is_refused(capsys):
    code, _, stderr = cli(capsys, "analyze", "hold_posture", "--settle", "-1")
    assert code == EXIT_CODES["bad_input"] and "--settle" in one_line(stderr)


#: A bound no simulation meets: no grace and 1 µs of wall time per simulated second.
SLOW = _edit(
    HOLD,
    "duration: 2.0",
    "duration: 0.5\n  max_wall_time_ratio: 1.0e-6\n  wall_time_grace_s: 0.0",
)


def test_a_crawling_run_stops_with_status_timed_out(capsys, tmp_path):
    path = tmp_path / "slow.yaml"
    path.write_text(SLOW)
    out = tmp_path / "out"
    code, _, stderr = cli(capsys, "run", path, "--out", out, "--no-meshcat")
    assert code == EXIT_CODES["timed_out"], stderr
    record = json.loads((out / "metrics.json").read_text())
    assert record["status"] == "timed_out" and record["stop"]["quantity"] == "wall_time_s"
    assert record["sim_time_s"] < 0.5


def test_timed_out_is_a_stop_of_the_python_api(tmp_path):
    text = SLOW
    with pytest.raises(TimedOut) as err:
        run(load_scenario_text(text), tmp_path / "out", meshcat=False, progress=False)
    assert err.value.result["status"] == "timed_out"


def test_a_run_checked_between_chunks_times_out_at_the_first_chunk_end(tmp_path):
    """A run whose safety layer runs in its tick has no per-step monitor: the wall-time bound
    is checked at each chunk end (runner.simulate.CHUNK_S), so an unmeetable bound stops it at
    the first one, on the tick grid, with status timed_out."""
    from drake_coop.runner import build
    from drake_coop.runner.simulate import CHUNK_S

    text = _edit(
        TRANSPORT,
        "simulation:\n",
        "simulation:\n  max_wall_time_ratio: 1.0e-6\n  wall_time_grace_s: 0.0\n",
    )
    scenario = load_scenario_text(text)
    assert build(scenario).safety.tick is not None  # the chunked path
    with pytest.raises(TimedOut) as err:
        run(scenario, tmp_path / "out", meshcat=False, progress=False)
    record = err.value.result
    assert record["status"] == "timed_out" and record["stop"]["quantity"] == "wall_time_s"
    assert record["sim_time_s"] == pytest.approx(CHUNK_S, abs=1e-12)
