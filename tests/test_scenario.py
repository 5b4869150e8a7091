"""Scenario files: every shipped file loads; bad files fail naming the file, key and reason."""

import dataclasses as dc

import numpy as np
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
@pytest.mark.slow
def test_every_shipped_scenario_loads_and_round_trips(name):
    s = load_scenario(name)
    assert s.description
    again = load_scenario_text(dump_scenario(s), filename="dump")
    again.name = s.name
    assert dc.asdict(again) == dc.asdict(s)


def test_faults_round_trip():
    text = (diagrams_dir() / "hold_posture.yaml").read_text()
    text += "\nfaults: [{kind: noise, index: 2, sigma: 0.5, seed: 4, start_s: 0.1, end_s: 0.3}]\n"
    s = load_scenario_text(text, filename="f.yaml")
    again = load_scenario_text(dump_scenario(s), filename="dump")
    assert again.faults == s.faults and again.faults[0].end_s == 0.3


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


def test_object_mass_of_the_plant_and_of_the_controllers_model_are_separate():
    from drake_coop.runner import build

    text = (diagrams_dir() / "abdallah_position_only.yaml").read_text()
    s = load_scenario_text(text + "\n", filename="m.yaml")
    s.world.object_mass = 2.4
    s.controller.config.object_mass = 2.0
    s.controller.config.grasp_offset_errors = [0.005, 0, 0, 0, 0, 0]
    s.validate()
    built = build(s, loggers=False)
    body = built.handles.object_body
    assert body.default_mass() == 2.4
    # inertia scaled with the mass (same shape): Table I's 0.008 kg·m² × 1.2
    assert body.default_rotational_inertia().CopyToFullMatrix3()[0, 0] == pytest.approx(0.0096)
    law = built.setup.controller.law
    assert law.mass == 2.0
    from drake_coop.systems.object_impedance_config import grasp_offsets_from_world

    exact = grasp_offsets_from_world(built.handles)
    np.testing.assert_allclose(law.grasp_offsets[0][0] - exact[0][0], [0.005, 0, 0], atol=1e-12)
    np.testing.assert_allclose(law.grasp_offsets[1][0], exact[1][0], atol=1e-12)


def test_object_inertia_must_be_physical():
    text = (diagrams_dir() / "szewczyk_transport.yaml").read_text()
    text = text.replace(
        "  object: box\n", "  object: box\n  object_inertia: [1.0e-4, 1.0e-4, 5.0e-4]\n"
    )
    # refused at load, naming the file (before: only when the world was built)
    with pytest.raises(ScenarioError, match=r"^i\.yaml: world\.object_inertia: the principal"):
        load_scenario_text(text, filename="i.yaml")


def test_every_range_check_gives_one_message():
    """drake_coop.errors.check_finite: the one 'expected a finite value' message of the range
    checks (key, bound, unit, what arrived)."""
    import math

    from drake_coop.errors import ConfigError, check_finite

    assert check_finite("a", 0.0) == 0.0 and check_finite("a", 2, 1.0, strict=True) == 2
    for value, kw, text in [
        (-1, {}, "a: expected a finite value >= 0, got -1"),
        (0.0, {"strict": True, "unit": "s"}, "a: expected a finite value > 0 [s], got 0.0"),
        (math.nan, {}, "a: expected a finite value >= 0, got nan"),
        ("x", {}, "a: expected a finite value >= 0, got 'x'"),
    ]:
        with pytest.raises(ConfigError) as err:
            check_finite("a", value, **kw)
        assert str(err.value) == text
