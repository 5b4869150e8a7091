"""Scenario files: every shipped file loads; bad files fail naming the file, key and reason."""

import dataclasses as dc

import pytest

from drake_coop.errors import ScenarioError, UnknownNameError
from drake_coop.resources import diagrams_dir
from drake_coop.scenario import (
    Scenario,
    dump_scenario,
    list_scenarios,
    load_scenario,
    load_scenario_text,
)

SHIPPED = sorted(p.stem for p in diagrams_dir().glob("*.yaml"))


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_scenario_loads_and_round_trips(name):
    s = load_scenario(name)
    assert s.description
    again = load_scenario_text(dump_scenario(s), filename="dump")
    again.name = s.name
    assert dc.asdict(again) == dc.asdict(s)


def test_list_has_descriptions():
    names = dict(list_scenarios())
    assert "hold_posture" in names and "invalid" not in names["hold_posture"]


@pytest.mark.parametrize(
    "text,match",
    [
        (
            "simulation: {durration: 2.0}",
            r"bad\.yaml: simulation\.durration: unknown key; valid keys here: \[.*'duration'",
        ),
        (
            "simulation: {duration: abc}",
            r"bad\.yaml: simulation\.duration: expected a number, got str",
        ),
        (
            "simulation: {duration: -1}",
            r"bad\.yaml: simulation\.duration: expected a finite value > 0, got -1",
        ),
        (
            "world: {grasp: {model: glue}}",
            r"bad\.yaml: world\.grasp\.model: expected one of \['bushing', 'rigid'\], got 'glue'",
        ),
        (
            "world: {grasp: {translational_stiffness: -5}}",
            r"world\.grasp\.translational_stiffness: expected a finite value >= 0",
        ),
        (
            "controller: {type: magic}",
            r"controller\.type: expected one of \[.*'joint_pd'.*\], got 'magic'",
        ),
        ("initial: {q_deg: [1, 2]}", r"initial\.q_deg: expected 14 angles"),
        ("world: [1, 2]", r"world: expected a mapping"),
        ("simulation: {integrator: euler_forward}", r"simulation\.integrator: expected one of"),
    ],
)
def test_bad_files_name_file_key_and_reason(text, match):
    with pytest.raises(ScenarioError, match=match):
        load_scenario_text(text, filename="bad.yaml")


def test_scenario_error_is_a_value_error_and_unknown_names_list_the_valid_ones():
    with pytest.raises(ValueError):
        load_scenario_text("world: {model_set: moon}", filename="x.yaml")
    with pytest.raises(UnknownNameError, match="hold_posture"):
        load_scenario("no_such_scenario")


def test_defaults_are_valid():
    Scenario().validate()


def test_rigid_grasp_with_object_impedance_is_refused_with_one_line_reason():
    # measured: Abdallah's 1 kHz controller on the weld-constrained SAP plant diverges (t = 0.95 s)
    text = (diagrams_dir() / "abdallah_position_only.yaml").read_text()
    assert "model: bushing" in text
    with pytest.raises(ScenarioError, match=r"r\.yaml: world\.grasp\.model: 'rigid' is not") as e:
        load_scenario_text(text.replace("model: bushing", "model: rigid"), filename="r.yaml")
    assert "\n" not in str(e.value)


def test_rigid_grasp_with_a_continuous_controller_is_refused():
    # measured: DiagramBuilder reports an algebraic loop through body_spatial_accelerations
    text = (diagrams_dir() / "hold_posture.yaml").read_text()
    assert "model: bushing" in text
    text = text.replace("model: bushing", "model: rigid")
    with pytest.raises(ScenarioError, match=r"'rigid' needs a sampled controller \(controller "):
        load_scenario_text(text, filename="h.yaml")
