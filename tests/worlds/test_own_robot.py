"""A user's own robot: the test writes a 7-joint arm's URDF and a world file (Drake model
directives + arms, object, contacts) and runs ``drake-coop run`` on it; no package file is
edited (issue "Your own robot")."""

import json

import own_arm

from drake_coop.cli import main

#: The object is held: final position error bound [m].
HELD_M = 1e-3
#: A joint task reaches its reference within this band [deg].
JOINT_BAND_DEG = 0.5
#: f12 within this band of its reference at the end [N].
FORCE_BAND_N = 1.0


def _run(capsys, tmp_path, text, name):
    """``drake-coop run`` of a scenario file written here; (metrics, stdout)."""
    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(text)
    out = tmp_path / f"{name}_out"
    code = main(["run", str(scenario), "--out", str(out), "--no-meshcat"])
    captured = capsys.readouterr()
    assert code == 0, captured.out + captured.err
    return json.loads((out / "metrics.json").read_text()), captured.out


def test_object_impedance_holds_the_box_with_the_users_own_arms(tmp_path, capsys):
    world = own_arm.write_world(tmp_path, 2)
    refs = {"a/j1": -1.2, "b/j1": 1.2}  # 10 deg from the solved start (-11.2, +11.2)
    m, log = _run(capsys, tmp_path, own_arm.object_impedance_scenario(world, refs, 3.0), "own_oi")
    assert "added 7 with the model file's <limit effort>" in log  # said in the run log
    assert m["status"] == "completed"
    assert m["object_position_error_final_m"] <= HELD_M
    for joint, err in m["commanded_joint_errors_final_deg"].items():
        assert abs(err) <= JOINT_BAND_DEG, joint
    assert abs(m["interaction_force_final_N"] - 20.0) <= FORCE_BAND_N
