"""The drake-coop command line: list, run (outputs and their contents), clear errors."""

import json

import numpy as np
import pytest

from drake_coop.cli import main

G = 9.81
BAR_MASS = 2.0  # [kg]


def test_list_prints_every_scenario(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "hold_posture" in out and "holds the bar" in out


@pytest.mark.slow
def test_run_writes_outputs_with_real_content(tmp_path, capsys):
    assert (
        main(["run", "hold_posture", "--out", str(tmp_path), "--duration", "0.3", "--no-meshcat"])
        == 0
    )
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert len(metrics["q_final_deg"]) == 14
    assert metrics["q_final_deg"][3] == pytest.approx(90.0, abs=0.1)
    assert metrics["sim_time_s"] == pytest.approx(0.3)
    assert metrics["real_time_factor"] > 0
    assert metrics["grasp_force_sum_final_N"][2] == pytest.approx(BAR_MASS * G, rel=0.01)
    sig = np.load(tmp_path / "signals.npz")
    assert sig["t"][-1] == pytest.approx(0.3, abs=0.01)
    assert sig["q_arms"].shape[1] == 14 and sig["contact_forces"].shape[1:] == (2, 3)
    for png in ("joint_angles.png", "object_pose.png", "interaction_force.png"):
        assert (tmp_path / png).stat().st_size > 5000
    out = capsys.readouterr().out
    assert "real_time_factor" in out and "q_final_deg" in out


def test_run_reports_bad_scenarios_clearly(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("simulation: {durration: 1}\n")
    assert main(["run", str(bad), "--no-meshcat"]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "simulation.durration" in err
