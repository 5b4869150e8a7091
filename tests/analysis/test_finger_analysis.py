"""drake-coop analyze on the finger grasps: the period map of the sampled loop on the discrete
SAP plant by finite differences (no AutoDiffXd there). The shipped full-pose grasp is stable
apart from its neutral modes; Table II's orientation gains on the orientation-only grasp give a
growing mode, and the nonlinear loop confirms it."""

import pytest

from drake_coop.analysis.analyze import FINGER_NEUTRAL_TOL, analyze
from drake_coop.resources import diagrams_dir
from drake_coop.scenario import load_scenario, load_scenario_text

SETTLE_S = 0.4  # before the full pose's trajectory starts (0.5 s): a held grasp


@pytest.mark.slow
def test_full_pose_grasp_is_stable_apart_from_neutral_modes():
    r = analyze(load_scenario("fingers_full_pose"), settle_time=SETTLE_S)
    assert r["method"] == "sampled_finite_difference"
    assert r["stable_excluding_neutral"] and r["max_real_part"] < 0.0
    assert abs(r["neutral_modes"]["max_real_part"]) < FINGER_NEUTRAL_TOL
    assert r["verdict"].startswith("STABLE")


@pytest.mark.slow
def test_table_ii_orientation_gains_give_a_growing_mode_the_simulation_confirms():
    text = (diagrams_dir() / "fingers_orientation_only.yaml").read_text()
    text = text.replace(
        "object_damping: [30, 30, 30, 40, 40, 40]", "object_damping: [30, 30, 30, 3, 3, 3]"
    )
    text = text.replace(
        "object_stiffness: [200, 200, 200, 400, 400, 400]",
        "object_stiffness: [200, 200, 200, 5, 5, 5]",
    )
    s = load_scenario_text(text, filename="table_ii_gains.yaml")
    r = analyze(s, settle_time=SETTLE_S)
    assert not r["stable_excluding_neutral"] and r["max_real_part"] > 1.0
    check = r["worst_mode_simulation_check"]
    assert check["confirmed"] and check["growth"] > 5.0
