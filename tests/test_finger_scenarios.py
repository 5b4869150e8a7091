"""The finger scenarios (Abdallah Sec. IV cases C and D with three frictional point contacts)
against the issue's bounds: position held while the joint task rotates the sphere, orientation
held, the slip of a too-light squeeze detected from the contact forces within 50 ms of the
plant's slip (and the run stopped on contact loss), and the friction-derived squeeze that never
slips."""

import math

import pytest

from drake_coop.errors import SafetyStop
from drake_coop.runner import run
from drake_coop.scenario import load_scenario

pytestmark = pytest.mark.slow  # full simulations of the SAP finger grasps

POSITION_MAX_M = 2e-3
POSITION_FINAL_M = 0.5e-3
JOINT_BAND_DEG = 0.5
ROTATION_MIN_DEG = 10.0
ORIENTATION_MAX_DEG = 0.1  # measured 0.009 deg
FORCE_TOL_N = 0.1
SLIP_AGREEMENT_S = 0.05
SQUEEZE_RTOL = 0.02
FULL_POSE_ANGLE_DEG = 1.0  # the issue: within 2 mm and 1 deg (measured 0.73 mm, 0.58 deg)


def _run(name, tmp_path):
    try:
        return run(load_scenario(name), tmp_path, meshcat=False, progress=False), None
    except SafetyStop as err:
        return err.result, err


def test_position_only_holds_the_sphere_while_the_joint_task_rotates_it(tmp_path):
    m, stop = _run("fingers_position_only", tmp_path)
    assert stop is None and m["status"] == "completed"
    assert m["object_position_error_max_m"] <= POSITION_MAX_M
    assert m["object_position_error_final_m"] <= POSITION_FINAL_M
    assert abs(m["commanded_joint_errors_final_deg"]["q1"]) <= JOINT_BAND_DEG
    assert m["object_rotation_change_deg"] >= ROTATION_MIN_DEG
    assert m["friction_margin_min_N"] > 0.0 and not m["slip_detected"] and not m["contact_lost"]
    assert m["interaction_force_error_max_after_settle_N"] <= FORCE_TOL_N
    assert m["real_time_factor"] > 0.0


def test_orientation_only_holds_the_orientation(tmp_path):
    m, stop = _run("fingers_orientation_only", tmp_path)
    assert stop is None
    assert m["object_orientation_error_max_deg"] <= ORIENTATION_MAX_DEG
    assert m["friction_margin_min_N"] > 0.0 and not m["contact_lost"]
    assert m["interaction_force_error_max_after_settle_N"] <= FORCE_TOL_N


def test_low_squeeze_slips_detected_and_stopped_on_contact_loss(tmp_path):
    m, stop = _run("fingers_low_squeeze", tmp_path)
    assert m["slip_detected"]
    assert m["slip_onset_plant_s"] is not None
    assert abs(m["slip_onset_s"] - m["slip_onset_plant_s"]) <= SLIP_AGREEMENT_S
    assert isinstance(stop, SafetyStop) and m["status"] == "safety_stop"
    assert m["stop"]["quantity"] == "contact_lost"


def test_friction_derived_squeeze_never_slips(tmp_path):
    s = load_scenario("fingers_low_squeeze_friction")
    m, stop = _run("fingers_low_squeeze_friction", tmp_path)
    assert stop is None
    assert not m["slip_detected"] and not m["contact_lost"]
    assert m["friction_margin_min_N"] > 0.0
    # at rest: sqrt(3) (m g / 3 + margin) / mu (three equatorial contacts at 120 deg)
    cfg, mu = s.controller.config, s.world.contact.friction
    want = math.sqrt(3.0) * (0.1 * 9.81 / 3.0 + cfg.friction_margin) / mu
    assert m["interaction_forces_final_N"] == pytest.approx([want] * 3, rel=SQUEEZE_RTOL)


def test_full_pose_tracks_the_lift_and_turn(tmp_path):
    m, stop = _run("fingers_full_pose", tmp_path)
    assert stop is None
    assert m["object_position_error_max_m"] <= POSITION_MAX_M  # against the moving reference
    assert m["object_orientation_error_max_deg"] <= FULL_POSE_ANGLE_DEG
    assert m["object_rotation_change_deg"] == pytest.approx(10.0, abs=FULL_POSE_ANGLE_DEG)
    assert m["friction_margin_min_N"] > 0.0 and not m["slip_detected"] and not m["contact_lost"]


def test_box_position_only_holds_the_box_while_it_turns(tmp_path):
    m, stop = _run("fingers_box_position_only", tmp_path)
    assert stop is None
    assert m["object_position_error_max_m"] <= POSITION_MAX_M
    assert m["object_position_error_final_m"] <= POSITION_FINAL_M
    assert m["object_rotation_change_deg"] >= ROTATION_MIN_DEG
    assert m["friction_margin_min_N"] > 0.0 and not m["slip_detected"] and not m["contact_lost"]
    f12, f23, f13 = m["interaction_forces_final_N"]
    assert abs(f12 - 10.0) <= FORCE_TOL_N and abs(f13 - 10.0) <= FORCE_TOL_N
    assert abs(f23) <= FORCE_TOL_N
