"""Bad worlds are refused before any simulation, each with one line naming the file and the key,
what was expected and what arrived (issue "Your own robot")."""

import re
import sys

import pytest
from reliability_helpers import cli, one_line

from drake_coop.errors import EXIT_CODES

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1] / "worlds"))
import own_arm  # noqa: E402

FULL_JOINTS = "joints: [j1, j2, j3, j4, j5, j6, j7]"


def _edit_world(text: str, case: str) -> str:
    edits = {
        "unknown_file": lambda t: t.replace("file: own_arm.urdf", "file: missing_arm.urdf", 1),
        "unknown_package": lambda t: t.replace(
            "file: own_arm.urdf", "file: package://no_such_package/arm.urdf", 1
        ),
        "unknown_key": lambda t: t.replace("{name: a, frame: tool}", "{name: a, fram: tool}"),
        "unknown_instance": lambda t: t.replace(
            "{name: a, frame: tool}", "{name: a, model_instance: arm_a, frame: tool}"
        ),
        "unknown_frame": lambda t: t.replace("{name: a, frame: tool}", "{name: a, frame: tol}"),
        "unknown_driver": lambda t: t.replace(
            "{name: a, frame: tool}", "{name: a, frame: tool, driver: ethercat}"
        ),
        "unknown_joint": lambda t: t.replace(
            "{name: a, frame: tool}", "{name: a, frame: tool, joints: [j1, j2, j9]}"
        ),
        "shared_joint": lambda t: t.replace(
            "{name: b, frame: tool}", "{name: b, model_instance: a, frame: tool}"
        ),
        "contact_on_no_arm": lambda t: t.replace(
            "- {arm: b, object_frame", "- {arm: c, object_frame"
        ),
        "unknown_object_frame": lambda t: t.replace(
            "object_frame: b_grasp", "object_frame: b_grip"
        ),
        "unreachable": lambda t: t.replace(
            "position: [0.4, 0.0, 0.3]", "position: [3.0, 0.0, 0.3]"
        ),
        "massless_object": lambda t: t.replace("mass: 2.0", "mass: 0.0"),
        "floating_base": lambda t: re.sub(
            r"- add_weld:\n    parent: world\n    child: b::base\n.*\n", "", t
        ),
    }
    return edits[case](text)


CASES = [
    ("unknown_file", r"directives: .*missing_arm\.urdf"),
    ("unknown_package", r"directives: .*no_such_package"),
    ("unknown_key", r"own_world\.yaml: arms\[0\]\.fram: unknown key; valid keys here: \["),
    (
        "unknown_instance",
        r"arms\[0\]\.model_instance: no model instance 'arm_a'; the world has \['a', 'b', 'box'\]",
    ),
    ("unknown_frame", r"arms\[0\]\.frame: no frame 'tol' in model instance 'a'; its frames: \["),
    (
        "unknown_driver",
        r"arms\[0\]\.driver: expected one of \['iiwa', 'panda'\] \(its LCM message types\), got "
        r"'ethercat'",
    ),
    ("unknown_joint", r"arms\[0\]\.joints: no 1-DOF joint 'j9' in model instance 'a'; its joints"),
    ("shared_joint", r"arms\[1\]\.joints: joint 'j1' already belongs to arm 'a'"),
    ("contact_on_no_arm", r"contacts\[1\]\.arm: expected one of the arms \['a', 'b'\], got 'c'"),
    ("unknown_object_frame", r"contacts\[1\]\.object_frame: no frame 'b_grip' in model instance"),
    ("unreachable", r"contacts\[0\]: arm 'a' cannot reach its grasp frame 'a_grasp' .*residual \d"),
    ("massless_object", r"object\.mass: expected the object's mass > 0 \[kg\], got 0\.0"),
    ("floating_base", r"directives: body 'base' of model instance 'b' moves freely .* weld it"),
]


@pytest.mark.parametrize("case, match", CASES, ids=[c for c, _ in CASES])
def test_a_bad_world_is_one_line_naming_file_and_key(capsys, tmp_path, case, match):
    world = own_arm.write_world(tmp_path, 2)
    world.write_text(_edit_world(world.read_text(), case))
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(own_arm.object_impedance_scenario(world, {}, 1.0))
    out = tmp_path / "out"
    code, stdout, stderr = cli(capsys, "run", scenario, "--out", out, "--no-meshcat")
    assert code == EXIT_CODES["bad_input"], stderr
    line = one_line(stderr)
    assert str(world) in line and re.search(match, line), line
    assert "running" not in stdout and not out.exists()


def test_gains_for_an_arm_the_world_lacks_are_refused(capsys, tmp_path):
    world = own_arm.write_world(tmp_path, 2)
    text = own_arm.distributed_scenario(world, 1.0).replace("      a: {y:", "      c: {y:")
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    code, _, stderr = cli(capsys, "run", scenario, "--out", tmp_path / "o", "--no-meshcat")
    assert code == EXIT_CODES["bad_input"]
    line = one_line(stderr)
    assert str(scenario) in line and re.search(
        r"controller\.distributed_impedance_3d\.hands: no arm named \['c'\] in the world; its "
        r"arms: \['a', 'b'\]",
        line,
    ), line


def _six_joint_world(tmp_path):
    world = own_arm.write_world(tmp_path, 2)
    six = "joints: [j1, j2, j3, j4, j5, j6]"
    text = world.read_text().replace("frame: tool}", f"frame: tool, {six}}}")
    world.write_text(text)
    return world


def test_a_joint_task_the_null_space_cannot_carry_is_refused(capsys, tmp_path):
    world = _six_joint_world(tmp_path)  # 2 x 6 joints, two hand grasps, full pose: no null space
    text = own_arm.object_impedance_scenario(world, {"a/j1": 0.0}, 1.0).replace(
        "task: position", "task: pose"
    )
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    code, stdout, stderr = cli(capsys, "run", scenario, "--out", tmp_path / "o", "--no-meshcat")
    assert code == EXIT_CODES["bad_input"]
    line = one_line(stderr)
    assert str(scenario) in line and re.search(
        r"controller\.object_impedance\.joint_stiffness: the world leaves no closed-chain joint "
        r"null space .*2 hand grasps on 12 joints, task 'pose'.* run the primary task alone",
        line,
    ), line
    assert "running" not in stdout


def test_the_primary_task_runs_and_reports_the_empty_null_space(capsys, tmp_path):
    world = _six_joint_world(tmp_path)
    text = own_arm.object_impedance_scenario(world, {}, 0.3).replace("task: position", "task: pose")
    scenario = tmp_path / "ok.yaml"
    scenario.write_text(text)
    out = tmp_path / "o"
    code, stdout, _ = cli(capsys, "run", scenario, "--out", out, "--no-meshcat")
    assert code == 0
    import json

    m = json.loads((out / "metrics.json").read_text())
    assert m["closed_chain_null_space_dimension"] == 0
    assert "welded at their default positions" in stdout  # j7 of each arm, said in the log


def test_an_arm_without_actuators_or_limits_is_refused(capsys, tmp_path):
    world = own_arm.write_world(tmp_path, 2)
    urdf = tmp_path / "own_arm.urdf"
    urdf.write_text(urdf.read_text().replace('effort="80.0"', "", 1))  # j3 loses its limit
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(own_arm.object_impedance_scenario(world, {}, 1.0))
    code, _, stderr = cli(capsys, "run", scenario, "--out", tmp_path / "o", "--no-meshcat")
    assert code == EXIT_CODES["bad_input"]
    line = one_line(stderr)
    assert str(world) in line and re.search(
        r"arms\[0\]: joint 'j3' of model instance 'a' has no actuator and no effort limit", line
    ), line
