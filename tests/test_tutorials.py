"""Every tutorial in docs/tutorials runs as a user runs it (``python docs/tutorials/<file>``, in
its own process: a tutorial that registers a controller type does not leak it into the suite)
and what its text says holds."""

import json
import subprocess
import sys

import pytest

from drake_coop.resources import models_dir

TUTORIALS = models_dir().parent / "docs" / "tutorials"
#: The paper criteria the tutorials state (Szewczyk Sec. 5.3, Abdallah Sec. VII-B).
POSITION_TOL_M = 1e-3
FORCE_TOL_N = 1.0
#: The hand-spring tutorial's claim: the bar within 2 mm of its start.
HAND_SPRING_TOL_M = 2e-3
#: A fault detected within one control tick of its onset [s].
ONE_TICK_S = 1e-3 + 1e-9

pytestmark = pytest.mark.slow


def _run(name, *args, tmp_path) -> dict:
    proc = subprocess.run(
        [sys.executable, str(TUTORIALS / name), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    start = proc.stdout.index("{")
    return json.loads(proc.stdout[start:])


def test_every_tutorial_is_on_the_site_and_tested():
    page = (TUTORIALS.parent / "tutorials.md").read_text()
    files = sorted(p.name for p in TUTORIALS.glob("*.py"))
    assert files and all(f"tutorials/{f}" in page for f in files)
    tested = {name.split("test_")[-1] for name in globals() if name.startswith("test_")}
    assert {f[:-3] for f in files} <= tested


def test_compose_in_python(tmp_path):
    s = _run("compose_in_python.py", "--out", tmp_path / "o", tmp_path=tmp_path)
    assert s["object_position_error_max_m"] < POSITION_TOL_M
    assert s["object_lift_m"] == pytest.approx(0.02, abs=POSITION_TOL_M)
    assert s["squeeze_final_N"] == pytest.approx(s["squeeze_reference_N"], abs=FORCE_TOL_N)


def test_your_own_robot(tmp_path):
    s = _run("your_own_robot.py", "--out", tmp_path / "o", tmp_path=tmp_path)
    assert s["status"] == "completed"
    assert len(s["criteria"]) == 3 and all(passed for _, passed in s["criteria"].values())


def test_add_a_controller_type(tmp_path):
    s = _run("add_a_controller_type.py", "--out", tmp_path / "o", tmp_path=tmp_path)
    assert s["status"] == "completed" and "hand_spring" in s["types"]
    assert s["object_position_error_max_m"] < HAND_SPRING_TOL_M
    assert s["bad_gain"].startswith("bad.yaml: controller.hand_spring.damping: expected")


def test_sweep_and_monte_carlo(tmp_path):
    s = _run("sweep_and_monte_carlo.py", "--out", tmp_path / "o", tmp_path=tmp_path)
    for name in ("grid", "monte_carlo"):
        assert s[name]["points"] == 4 and s[name]["statuses"] == ["completed"]
        assert max(s[name]["object_position_error_max_m"]) < POSITION_TOL_M
        assert {"results.parquet", "rows.jsonl", "quantiles.csv"} <= set(s[name]["files"])
    assert "ecdf.png" in s["monte_carlo"]["files"]


def test_stability_analysis(tmp_path):
    s = _run("stability_analysis.py", tmp_path=tmp_path)
    shipped, detuned = s["shipped"], s["detuned"]
    assert shipped["stable"] and all(c["ok"] for c in shipped["conditions"].values())
    assert not detuned["stable"] and detuned["max_real_part"] > 0.0
    assert not detuned["conditions"]["F_y^1 Eqs. (24)-(25)"]["ok"]
    assert any(st.startswith("arm1") for st in detuned["least_damped"]["dominant_states"])


def test_fault_injection(tmp_path):
    s = _run("fault_injection.py", "--out", tmp_path / "o", tmp_path=tmp_path)
    stop = s["nan_stop"]
    assert stop["status"] == "safety_stop" and stop["stop_kind"] == "SensorFault"
    assert 0.0 <= stop["detection_delay_s"] <= ONE_TICK_S
    hold = s["nan_hold"]
    assert hold["status"] == "completed"
    assert hold["faults_detected"][0]["brake_s"] == pytest.approx(0.55, abs=ONE_TICK_S)
    assert hold["interaction_force_final_N"] == pytest.approx(20.0, abs=FORCE_TOL_N)
    bias = s["bias_2N"]
    assert bias["status"] == "safety_stop"
    assert bias["faults_detected"][0]["kind"] == "inconsistent"
