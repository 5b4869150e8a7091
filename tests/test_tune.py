"""`drake-coop tune`: arguments, the criteria it keeps, and two tunes on 2 Dask workers."""

import json
import math

import numpy as np
import pytest

from drake_coop.errors import ConfigError, ScenarioError
from drake_coop.runner.criteria import check_criteria, criteria_met
from drake_coop.scenario import load_scenario, load_scenario_text
from drake_coop.sweep.spec import get_key, set_key
from drake_coop.tune import TuneParameter, parse_parameters, tune

SHEAR = "controller.object_impedance.internal_shear_damping"
TWIST = "controller.object_impedance.internal_torque_damping"
#: Done means: the tuned humanoid transport's least damping ratio (goal 0.3).
MIN_TUNED_ZETA = 0.1
#: The undamped relative-rotation loop: ζ = c_r √(k_R / (2 k_r)) for the bushing's rotational
#: stiffness k_r = 500 N·m/rad and damping c_r = 0.8 N·m·s/rad, k_R = 0.2 (relative tolerance:
#: the loop is coupled to the arms, the formula is for the relative rotation alone).
ZETA_RTOL = 0.1
# Szewczyk Eq. (25) on the transport's F_y¹ loop: b (b + 1/k_F) > m k, m = 45 kg, k = 6200 N/m
EQ25_M, EQ25_K = 45.0, 6200.0
B1 = "controller.distributed_impedance.arm1.y.damping"
KF1 = "controller.distributed_impedance.arm1.y.force_gain"
B2 = "controller.distributed_impedance.arm2.x.damping"


@pytest.fixture(scope="module")
def humanoid():
    return load_scenario("abdallah_humanoid_transport")


def test_parameters_are_parsed_and_checked_against_the_scenario(humanoid):
    (p,) = parse_parameters([f"{SHEAR}=0.5:50"], humanoid)
    assert p == TuneParameter(SHEAR, 0.5, 50.0, True)  # two decades: log-scaled
    (q,) = parse_parameters([f"{SHEAR}=1:5"], humanoid)
    assert not q.log
    for u in (0.0, 0.3, 1.0):
        assert p.unit(p.value(u)) == pytest.approx(u, abs=1e-12)
        assert q.unit(q.value(u)) == pytest.approx(u, abs=1e-12)
    assert p.value(0.5) == pytest.approx(5.0)  # the geometric middle
    for bad, match in (
        ([], "at least one"),
        ([f"{SHEAR}=1"], "KEY=LOW:HIGH"),
        ([f"{SHEAR}=5:1"], "LOW < HIGH"),
        ([f"{SHEAR}=a:1"], "numbers"),
        ([f"{SHEAR}=nan:1"], "finite"),
        ([f"{SHEAR}=1:2", f"{SHEAR}=1:3"], "given twice"),
        (["controller.object_impedance.no_such_gain=1:2"], "no_such_gain"),
        (["controller.object_impedance.task=1:2"], "numeric"),
    ):
        with pytest.raises(ConfigError, match=match):
            parse_parameters(bad, humanoid)


def test_tune_refuses_bad_arguments_before_any_work(humanoid, tmp_path):
    params = parse_parameters([f"{SHEAR}=1:5"], humanoid)
    with pytest.raises(ConfigError, match="--objective"):
        tune(humanoid, params, tmp_path / "a", objective="speed")
    with pytest.raises(ConfigError, match="--budget"):
        tune(humanoid, params, tmp_path / "a", budget=1)
    with pytest.raises(ConfigError, match="--workers"):
        tune(humanoid, params, tmp_path / "a", workers=0)
    assert not (tmp_path / "a").exists()


def test_criteria_bound_the_run_metrics_and_never_pass_by_default(humanoid):
    s = load_scenario("abdallah_position_only")
    result = {
        "commanded_joint_errors_final_deg": {"q1": 0.2, "q9": -0.7},
        "object_position_error_final_m": 4e-4,
        "interaction_force_final_N": 20.0,
        "interaction_force_overshoot_N": float("nan"),
    }
    checked = check_criteria(s, result)
    assert checked["commanded_joint_errors_final_deg.q1"]["passed"]
    assert not checked["commanded_joint_errors_final_deg.q9"]["passed"]
    assert checked["commanded_joint_errors_final_deg.q9"]["reason"] == "-0.7 < -0.5"
    assert checked["object_position_error_final_m"]["passed"]
    assert not checked["interaction_force_overshoot_N"]["passed"]  # NaN is not a pass
    assert checked["interaction_force_settle_time_s"]["reason"] == "not in the run's metrics"
    assert not criteria_met(checked)
    assert criteria_met({})


@pytest.mark.parametrize(
    "block, match",
    [
        ("criteria: {a_metric: {}}", "criteria.a_metric: expected at_least and/or at_most"),
        ("criteria: {a_metric: {at_least: 2, at_most: 1}}", "at_least <= at_most"),
        ("criteria: {a_metric: {at_mots: 1}}", "unknown key"),
    ],
)
def test_bad_criteria_are_refused_by_key(block, match):
    text = "world: {model_set: abdallah, object: bar}\ncontroller: {type: joint_pd}\n" + block
    with pytest.raises(ScenarioError, match=match):
        load_scenario_text(text, filename="s.yaml")


def _undamped(scenario):
    """The humanoid transport with the paper's internal-force law (no relative-velocity damping):
    the issue's starting point, least ζ = 0.011."""
    set_key(scenario, SHEAR, 0.0)
    set_key(scenario, TWIST, 0.0)
    scenario.validate()
    return scenario


@pytest.mark.slow
def test_tune_damps_the_humanoid_transport_and_keeps_its_criteria(tmp_path):
    scenario = _undamped(load_scenario("abdallah_humanoid_transport"))
    cfg = scenario.controller.config
    params = parse_parameters([f"{SHEAR}=0.5:50", f"{TWIST}=0.5:50"], scenario)
    report = tune(scenario, params, tmp_path / "tune", budget=8, workers=2, progress=False)
    expected = 0.8 * math.sqrt(cfg.internal_torque_kp / (2 * 500.0))
    assert report["before"]["min_damping_ratio"] == pytest.approx(expected, rel=ZETA_RTOL)
    assert report["after"]["min_damping_ratio"] >= MIN_TUNED_ZETA
    assert report["after_run"]["criteria_met"] and report["after_run"]["status"] == "completed"
    out = tmp_path / "tune"
    for name in ("tuned.yaml", "tune.json", "report.md", "poles.png", "step_responses.png"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "tune.json").read_text())["status"] == "tuned"
    for run in ("before", "after"):  # the two runs overlaid in step_responses.png
        assert json.loads((out / run / "metrics.json").read_text())["status"] == "completed"
    after = json.loads((out / "after" / "metrics.json").read_text())
    assert after["criteria_met"] is report["after_run"]["criteria_met"] is True
    tuned = load_scenario(str(out / "tuned.yaml"))  # a scenario file every command reads
    for key in (SHEAR, TWIST):
        assert get_key(tuned, key) == pytest.approx(report["after"]["values"][key])
        assert 0.5 <= get_key(tuned, key) <= 50.0
    assert len(report["evaluations"]) == 8


@pytest.mark.slow
def test_tune_of_the_distributed_transport_keeps_eq_25(tmp_path):
    scenario = load_scenario("szewczyk_transport")
    params = parse_parameters([f"{B1}=5:3000", f"{KF1}=0.001:1", f"{B2}=20:800"], scenario)
    report = tune(scenario, params, tmp_path / "tune", budget=10, workers=2, progress=False)
    after = report["after"]["values"]
    b, kf = after[B1], after[KF1]
    assert b * (b + 1.0 / kf) > EQ25_M * EQ25_K  # Eq. (25), computed here from the gains
    assert report["after"]["min_damping_ratio"] >= report["before"]["min_damping_ratio"] - 1e-3
    # every candidate that violates Eq. (25) was scored infeasible, whatever its poles
    violated = [
        e
        for e in report["evaluations"]
        if e["values"][B1] * (e["values"][B1] + 1.0 / e["values"][KF1]) <= EQ25_M * EQ25_K
    ]
    assert violated, "the box must reach past Eq. (25) for this test to mean anything"
    assert all(e["score"] is None or not np.isfinite(e["score"]) for e in violated)
    assert report["after_run"]["criteria_met"]


def test_a_box_the_scenario_refuses_is_refused_before_any_work(humanoid):
    with pytest.raises(ConfigError, match=r"--params .*internal_shear_damping=-5:-1: at -5"):
        parse_parameters([f"{SHEAR}=-5:-1"], humanoid)


@pytest.mark.slow
def test_a_criterion_that_names_no_metric_is_refused_after_the_nominal_run(tmp_path):
    scenario = load_scenario("abdallah_position_only")
    scenario.criteria["object_positon_error_final_m"] = scenario.criteria[
        "object_position_error_final_m"
    ]
    params = parse_parameters([f"{SHEAR}=1:30"], scenario)
    with pytest.raises(ConfigError, match="criteria.object_positon_error_final_m: not a metric"):
        tune(scenario, params, tmp_path / "t", budget=4, workers=1, progress=False)
    assert not (tmp_path / "t").exists()  # nothing half-written is left
    assert not list(tmp_path.iterdir())
