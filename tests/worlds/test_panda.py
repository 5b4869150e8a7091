"""The shipped real-arm worlds (example-robot-data's Franka Panda): the scenarios meet the issue's
bounds, and no code decides by a world's name."""

import json
import pathlib
import re

import pytest

from drake_coop.cli import main
from drake_coop.plant.world_description import example_robot_data_path

needs_robots = pytest.mark.skipif(
    example_robot_data_path() is None,
    reason="example-robot-data is not installed (pip install drake_coop[robots])",
)

HELD_M = 1e-3  #: final object position error bound [m]
MOVE_DEG = 10.0  #: the joint tasks move at least this far [deg]
JOINT_BAND_DEG = 0.5  #: and end within this band of their references [deg]
FORCE_BAND_N = 1.0  #: f12 within this band of 20 N after settling [N]

PACKAGE = pathlib.Path(__file__).resolve().parents[2] / "drake_coop"


def test_no_code_branches_on_a_worlds_name():
    pattern = re.compile(r"model_set ==|model_set !=|model_set in|model_sets = ")
    hits = [
        f"{p.relative_to(PACKAGE)}:{k}"
        for p in sorted(PACKAGE.rglob("*.py"))
        for k, line in enumerate(p.read_text().splitlines(), start=1)
        if pattern.search(line)
    ]
    assert not hits, hits


@needs_robots
def test_panda_position_only_holds_the_bar_while_the_joint_tasks_move(tmp_path, capsys):
    out = tmp_path / "panda"
    assert main(["run", "panda_position_only", "--out", str(out), "--no-meshcat"]) == 0
    log = capsys.readouterr().out
    assert "the model has no actuators; added 7" in log
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "completed"
    assert m["object_position_error_final_m"] <= HELD_M
    q = json.loads((out / "metrics.json").read_text())["q_final_deg"]
    assert abs(q[0] - (-19.66)) >= MOVE_DEG and abs(q[7] - 19.67) >= MOVE_DEG
    for joint, err in m["commanded_joint_errors_final_deg"].items():
        assert abs(err) <= JOINT_BAND_DEG, joint
    assert m["interaction_force_error_max_after_settle_N"] <= FORCE_BAND_N
