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
@pytest.mark.slow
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


#: Transport bounds of the issue (goals 0.3 mm, 0.005 rad, 0.1 N are asserted as measured).
TRANSPORT_POSITION_M = 0.3e-3
TRANSPORT_ORIENTATION_RAD = 0.005
TRANSPORT_FORCE_N = 0.1


@needs_robots
@pytest.mark.slow
@pytest.mark.parametrize("name", ["panda_full_pose_transport", "panda_distributed_transport"])
def test_panda_transport_meets_the_goals(tmp_path, capsys, name):
    out = tmp_path / name
    assert main(["run", name, "--out", str(out), "--no-meshcat"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "completed"
    assert m["object_position_error_max_m"] <= TRANSPORT_POSITION_M
    assert m["object_orientation_error_max_rad"] <= TRANSPORT_ORIENTATION_RAD
    assert m["internal_force_error_max_N"] <= TRANSPORT_FORCE_N


@needs_robots
@pytest.mark.slow
def test_two_ur5s_leave_no_null_space_and_hold_the_bar_by_the_primary_task(tmp_path, capsys):
    out = tmp_path / "ur5"
    assert main(["run", "ur5_full_pose", "--out", str(out), "--no-meshcat"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["closed_chain_null_space_dimension"] == 0
    # the 2 N push against K_o = 2000 N/m: 1 mm, plus the grasps' own compliance
    dx = m["disturbance_displacement_m"][0]
    assert 1.0e-3 <= dx <= 1.0e-3 * (1 + UR5_COMPLIANCE_RTOL)


#: The bushings in series with K_o add to the push's displacement (measured 6 %).
UR5_COMPLIANCE_RTOL = 0.1


@needs_robots
def test_show_prints_the_world_and_writes_a_snapshot(tmp_path, capsys):
    from drake_coop.resources import models_dir

    world = models_dir() / "worlds" / "panda_pair.yaml"
    assert main(["show", str(world), "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "left/panda_joint4" in text and "effort limit 87 N·m" in text
    assert re.search(r"contact right .*start residual \d\.\d+e-\d+ m", text)
    assert "object                   box: 2 kg" in text
    assert "2 (full-pose task), 5 (position-only task) of 14 joints" in text
    html = (tmp_path / "show.html").read_text()
    assert "meshcat" in html.lower() and len(html) > 100_000
