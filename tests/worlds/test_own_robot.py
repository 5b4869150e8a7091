"""A user's own robot: the test writes a 7-joint arm's URDF and a world file (Drake model
directives + arms, object, contacts) and runs ``drake-coop run`` on it; no package file is
edited (issue "Your own robot")."""

import json

import own_arm
import pytest

from drake_coop.cli import main

#: The object is held: final position error bound [m].
HELD_M = 1e-3
#: A joint task reaches its reference within this band [deg].
JOINT_BAND_DEG = 0.5
#: f12 within this band of its reference at the end [N].
FORCE_BAND_N = 1.0
#: Three arms share the object's weight to within this [N] (each carries m g / 3).
WEIGHT_SHARE_ATOL_N = 0.5


def _run(capsys, tmp_path, text, name):
    """``drake-coop run`` of a scenario file written here; (metrics, stdout)."""
    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(text)
    out = tmp_path / f"{name}_out"
    code = main(["run", str(scenario), "--out", str(out), "--no-meshcat"])
    captured = capsys.readouterr()
    assert code == 0, captured.out + captured.err
    return json.loads((out / "metrics.json").read_text()), captured.out


@pytest.mark.slow
def test_object_impedance_holds_the_box_with_the_users_own_arms(tmp_path, capsys):
    world = own_arm.write_world(tmp_path, 2)
    refs = {"a/j1": 3.3, "b/j1": -3.3}  # 10 deg from the solved start (-6.7, +6.7)
    m, log = _run(capsys, tmp_path, own_arm.object_impedance_scenario(world, refs, 3.0), "own_oi")
    assert "added 7 with the model file's <limit effort>" in log  # said in the run log
    assert m["status"] == "completed"
    assert m["object_position_error_final_m"] <= HELD_M
    for joint, err in m["commanded_joint_errors_final_deg"].items():
        assert abs(err) <= JOINT_BAND_DEG, joint
    assert abs(m["interaction_force_final_N"] - 20.0) <= FORCE_BAND_N


@pytest.mark.slow
def test_distributed_impedance_carries_the_box_with_the_users_own_arms(tmp_path, capsys):
    world = own_arm.write_world(tmp_path, 2)
    m, _ = _run(capsys, tmp_path, own_arm.distributed_scenario(world, 5.0), "own_di")
    assert m["status"] == "completed"
    assert m["object_position_error_max_m"] <= HELD_M
    assert m["internal_force_error_max_N"] <= FORCE_BAND_N
    assert abs(m["interaction_force_final_N"] - 20.0) <= FORCE_BAND_N


@pytest.mark.slow
def test_an_inline_world_is_the_same_world_as_its_file(tmp_path, capsys):
    world = own_arm.write_world(tmp_path, 2)
    by_file = own_arm.object_impedance_scenario(world, {"a/j1": 3.3}, 0.2)
    body = "".join("  " + ln + "\n" for ln in world.read_text().splitlines()[1:])
    inline = by_file.replace(f"  file: {world}\n", body)
    assert "  directives:" in inline and "file: own_arm.urdf" in inline  # relative to the file
    a, _ = _run(capsys, tmp_path, by_file, "by_file")
    b, _ = _run(capsys, tmp_path, inline, "inline")
    assert a["q_final_deg"] == b["q_final_deg"]
    assert a["object_position_final_m"] == b["object_position_final_m"]


@pytest.mark.slow
def test_three_arms_hold_the_box(tmp_path, capsys):
    """Nothing assumes two arms: three of them hold the box with Abdallah's controller, the three
    pairwise interaction forces f_ij = (f_i - f_j)·u_ij (Eq. 15 for each pair) regulated to 0,
    and share its weight. (Equal references of 20 N on the three pairs of this nearly collinear
    triangle are inconsistent, f_ab ≈ f_ac + f_cb: the P loop never settles and the box drifts,
    3.8 mm in 2 s.)"""
    world = own_arm.write_world(tmp_path, 3)
    text = own_arm.object_impedance_scenario(world, {}, 2.0, f_ref=0.0)
    m, _ = _run(capsys, tmp_path, text, "own3")
    assert m["status"] == "completed"
    assert m["closed_chain_null_space_dimension"] == 21 - (18 + 3 - 6)
    assert m["object_position_error_max_m"] <= HELD_M
    weight = 2.0 * 9.81
    import numpy as np

    f = np.load(tmp_path / "own3_out" / "signals.npz")["grasp_forces"][-1].reshape(3, 6)
    assert np.allclose(f[:, 2], weight / 3, atol=WEIGHT_SHARE_ATOL_N)


def test_a_dumped_scenario_resolves_its_files_from_any_folder(tmp_path, monkeypatch):
    """Sweep workers load a scenario from its dumped text: the world's relative paths (the world
    file, the directives' model files) are written absolute."""
    from drake_coop.plant.directives_world import add_directives_world
    from drake_coop.scenario import dump_scenario, load_scenario, load_scenario_text

    world = own_arm.write_world(tmp_path, 2)
    body = "".join("  " + ln + "\n" for ln in world.read_text().splitlines()[1:])
    text = own_arm.object_impedance_scenario(world, {}, 0.2).replace(f"  file: {world}\n", body)
    (tmp_path / "inline.yaml").write_text(text)
    for name, rel in (("inline.yaml", None), ("by_file.yaml", "own_world.yaml")):
        if rel is not None:
            (tmp_path / name).write_text(
                text.split("  directives:")[0] + f"  file: {rel}\n" + text[text.index("  grasp:") :]
            )
        s = load_scenario(str(tmp_path / name))
        other = tmp_path / "elsewhere"
        other.mkdir(exist_ok=True)
        monkeypatch.chdir(other)
        again = load_scenario_text(dump_scenario(s), filename="dumped")
        from pydrake.systems.framework import DiagramBuilder

        w = add_directives_world(DiagramBuilder(), again.world.description())
        assert w.num_arm_dofs == 14, name
