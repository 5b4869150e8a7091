"""Abdallah Sec. VII-B reproduced: the scenario runs checked against the paper's claims.

Marked slow (they simulate seconds of the closed loop); CI runs them.
"""

import importlib.util
import pathlib

import pytest

from drake_coop.runner import run
from drake_coop.scenario import load_scenario

pytestmark = pytest.mark.slow

JOINT_TOL_DEG = 0.5  # the issue: |error| <= 0.5 deg at the end ("no steady-state error")
POS_MAX_TOL = 5e-3  # [m] object position deviation, max over the run
POS_FINAL_TOL = 1e-3  # [m] at the end
FORCE_TOL = 1.0  # [N] interaction force after it settles
ROTATION_MIN_DEG = 10.0  # position-only rotates the object to satisfy the joints
FULL_POSE_ROTATION_MAX_DEG = 1.0
IMPEDANCE_RTOL = 0.05  # F / K_o within 5 %
#: The squeeze with the shipped prefilter (issue 22): overshoot at most 5 % of f*_12 (the
#: paper's step gives 42 %), settling into the ±0.5 N band within 0.2 s.
OVERSHOOT_MAX_FRACTION = 0.05
SETTLE_MAX_S = 0.2
ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def position_only(tmp_path_factory):
    return run(
        load_scenario("abdallah_position_only"),
        tmp_path_factory.mktemp("pos"),
        meshcat=False,
        progress=False,
    )


def test_position_only_reaches_the_joint_references_holding_the_object(position_only):
    m = position_only
    for name, err in m["commanded_joint_errors_final_deg"].items():
        assert abs(err) <= JOINT_TOL_DEG, name
    assert m["q_final_deg"][0] == pytest.approx(30.0, abs=JOINT_TOL_DEG)
    assert m["q_final_deg"][8] == pytest.approx(-10.0, abs=JOINT_TOL_DEG)
    assert m["object_position_error_max_m"] <= POS_MAX_TOL
    assert m["object_position_error_final_m"] <= POS_FINAL_TOL
    assert m["object_rotation_change_deg"] >= ROTATION_MIN_DEG


def test_position_only_regulates_the_interaction_force(position_only):
    m = position_only
    assert m["interaction_force_final_N"] == pytest.approx(20.0, abs=FORCE_TOL)
    assert m["interaction_force_error_max_after_settle_N"] <= FORCE_TOL
    assert (
        m["interaction_force_settle_time_s"] is not None
        and m["interaction_force_settle_time_s"] <= SETTLE_MAX_S
    )
    assert m["interaction_force_overshoot_N"] <= OVERSHOOT_MAX_FRACTION * 20.0


def test_position_only_meets_the_criteria_its_file_declares(position_only):
    """The file's ``criteria:`` (the paper's outcome and the squeeze response) are checked by
    the run and recorded in metrics.json, each against the value computed above."""
    m = position_only
    assert m["criteria_met"] is True
    assert set(m["criteria"]) >= {
        "commanded_joint_errors_final_deg.q1",
        "commanded_joint_errors_final_deg.q9",
        "object_position_error_final_m",
        "interaction_force_final_N",
    }
    q1 = m["criteria"]["commanded_joint_errors_final_deg.q1"]
    # the criterion's value is the joint's error, recomputed here from its final angle
    assert q1["value"] == pytest.approx(m["q_final_deg"][0] - 30.0, abs=1e-9) and q1["passed"]
    assert (q1["at_least"], q1["at_most"]) == (-JOINT_TOL_DEG, JOINT_TOL_DEG)
    f12 = m["criteria"]["interaction_force_final_N"]
    assert f12["passed"] == (19.0 <= m["interaction_force_final_N"] <= 21.0)


def test_full_pose_keeps_the_orientation_and_moves_only_by_self_motion(tmp_path, position_only):
    m = run(load_scenario("abdallah_full_pose"), tmp_path, meshcat=False, progress=False)
    assert m["object_rotation_change_deg"] <= FULL_POSE_ROTATION_MAX_DEG
    assert m["object_position_error_max_m"] <= POS_MAX_TOL
    # Both arms' hands stay on the fixed object; q9 uses the left arm's self-motion. q1 starts at an
    # unstable balance point of the right arm's self-motion (see diagrams/README.md); we report it.
    assert m["q_final_deg"][8] == pytest.approx(-10.0, abs=JOINT_TOL_DEG)
    assert m["interaction_force_final_N"] == pytest.approx(20.0, abs=FORCE_TOL)


def test_true_object_impedance_under_a_step_force(tmp_path):
    s = load_scenario("abdallah_object_impedance_step")
    m = run(s, tmp_path / "kj0", meshcat=False, progress=False)
    dx = m["disturbance_displacement_m"][0]
    assert dx == pytest.approx(5.0 / 200.0, rel=IMPEDANCE_RTOL)
    assert (
        abs(m["disturbance_displacement_m"][1]) < 1e-3
        and abs(m["disturbance_displacement_m"][2]) < 1e-3
    )
    # with the secondary task active (Table II joint stiffness) the object response is the same
    s.controller.object_impedance.joint_stiffness = {"q1": 600.0, "q9": 600.0}
    m2 = run(s, tmp_path / "kj", meshcat=False, progress=False)
    assert m2["disturbance_displacement_m"][0] == pytest.approx(dx, rel=IMPEDANCE_RTOL)


def test_python_example_composes_and_runs(tmp_path):
    path = ROOT / "examples" / "abdallah_fig3_5_position_only.py"
    spec = importlib.util.spec_from_file_location("example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    final = mod.main(["--duration", "3.5", "--out", str(tmp_path), "--no-meshcat"])
    assert final["object_z_m"] == pytest.approx(-0.4 + mod.LIFT, abs=POS_FINAL_TOL)
    assert final["f12_N"] == pytest.approx(20.0, abs=FORCE_TOL)
    for png in ("joint_angles.png", "object_pose.png", "interaction_force.png"):
        assert (tmp_path / png).stat().st_size > 5000
