"""Controllers as units: the registry, the tagged controller block, and a controller added by
one new module with no edit anywhere else."""

import sys
import textwrap

import numpy as np
import pytest

import drake_coop.controllers as controllers_pkg
from drake_coop.controllers import registry
from drake_coop.controllers.spec import ControllerSpec
from drake_coop.errors import ConfigError, ScenarioError, UnknownNameError
from drake_coop.runner import build
from drake_coop.scenario import dump_scenario, load_scenario, load_scenario_text

SHIPPED = [
    "distributed_impedance",
    "distributed_impedance_3d",
    "finger_impedance",
    "joint_pd",
    "object_impedance",
]


def test_registry_lists_and_loads_the_shipped_controllers():
    assert registry.available() == SHIPPED
    for name in SHIPPED:
        spec = registry.get(name)
        assert isinstance(spec, ControllerSpec) and spec.name == name
        assert spec.description and not hasattr(spec, "model_sets")  # no world by name
        spec.validate(spec.default_config(), f"controller.{name}")
    with pytest.raises(
        UnknownNameError,
        match=r"controller\.type: expected one of \['distributed_impedance', "
        r"'distributed_impedance_3d', 'finger_impedance', 'joint_pd', 'object_impedance'\], "
        r"got 'pid'",
    ):
        registry.get("pid")


def test_only_the_chosen_block_is_present_and_validated():
    ok = load_scenario_text(
        "controller: {type: joint_pd, joint_pd: {kp: 100.0}}", filename="a.yaml"
    )
    assert ok.controller.type == "joint_pd" and ok.controller.joint_pd.kp == 100.0
    assert ok.controller.config is ok.controller.joint_pd
    with pytest.raises(
        ScenarioError,
        match=r"b\.yaml: controller\.object_impedance: only the chosen controller's "
        r"block belongs here \(type is 'joint_pd'\); remove",
    ):
        load_scenario_text(
            "controller: {type: joint_pd, object_impedance: {task: pose}}", filename="b.yaml"
        )
    # an invalid block of another controller is not even looked at when absent; the chosen one is
    with pytest.raises(
        ScenarioError, match=r"controller\.joint_pd\.kp: expected a finite value >= 0"
    ):
        load_scenario_text("controller: {type: joint_pd, joint_pd: {kp: -1.0}}", filename="c.yaml")
    with pytest.raises(ScenarioError, match=r"controller\.joint_pd\.gain: unknown key"):
        load_scenario_text("controller: {type: joint_pd, joint_pd: {gain: 1.0}}", filename="d.yaml")
    # what a controller needs of a world is checked from the built world's structure
    planar = load_scenario_text(
        "world: {model_set: planar_cell, object: box}\ncontroller: {type: object_impedance}",
        filename="e.yaml",
    )
    with pytest.raises(
        ConfigError,
        match=r"controller\.object_impedance: Abdallah's object impedance needs at least two "
        r"hand grasps \(6-D contacts\); the world has 2 contacts of kinds \['POINT'\]",
    ):
        build(planar)


def test_old_files_fail_with_a_migration_message():
    old = load_scenario("szewczyk_transport")
    text = dump_scenario(old).replace("distributed_impedance:\n", "distributed:\n", 1)
    assert "  distributed:" in text
    with pytest.raises(
        ScenarioError,
        match=r"old\.yaml: controller\.distributed: the block of controller type "
        r"'distributed_impedance' is now named like the type; rename "
        r"'controller\.distributed' to 'controller\.distributed_impedance'",
    ):
        load_scenario_text(text, filename="old.yaml")


def test_gain_definiteness_is_checked_at_load_with_the_file_name():
    text = dump_scenario(load_scenario("abdallah_position_only")).replace(
        "object_inertia: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]",
        "object_inertia: [1.0, 1.0, -1.0, 1.0, 1.0, 1.0]",
    )
    assert "-1.0, 1.0, 1.0, 1.0]" in text
    with pytest.raises(
        ScenarioError,
        match=r"g\.yaml: controller\.object_impedance\.object_inertia\[2\]: expected > 0",
    ):
        load_scenario_text(text, filename="g.yaml")


PLUGIN = '''
"""A gravity-compensation-only controller: the test's example of adding a controller."""
import dataclasses as dc

from drake_coop.controllers.spec import ControllerSetup, ControllerSpec
from drake_coop.plant.arms_plant import make_arms_model_plant
from drake_coop.systems.joint_pd import JointPdController
from drake_coop.systems.arm_model import ArmModel
from drake_coop.controllers.spec import constant_source


@dc.dataclass
class GravityOnlyConfig:
    damping: float = 5.0

    def validate(self, where):
        if not self.damping >= 0.0:
            raise ValueError(f"{where}.damping: expected >= 0")


class GravityOnlySpec(ControllerSpec):
    name = "zz_gravity_only"
    config_type = GravityOnlyConfig
    description = "gravity and grasp-force compensation with joint damping"

    def add(self, request):
        b, world = request.builder, request.world
        model = ArmModel.from_arms_plant(make_arms_model_plant(world))
        ctrl = b.AddSystem(JointPdController(model, 0.0, request.config.damping))
        b.Connect(request.arm_state_port, ctrl.get_input_port_arm_state())
        b.Connect(request.sensor.get_output_port_grasp_forces(), ctrl.get_input_port_grasp_forces())
        b.Connect(constant_source(b, [0.0] * model.n, "unused_reference"),
        ctrl.get_input_port_desired_positions())
        b.Connect(ctrl.get_output_port_actuation(), world.plant.get_actuation_input_port())
        return ControllerSetup(controller=ctrl, actuation=ctrl.get_output_port_actuation())


SPEC = GravityOnlySpec()
'''


def test_a_new_controller_is_one_module(tmp_path, monkeypatch):
    """A controller module found on the package path is a scenario type: nothing else is edited."""
    from drake_coop.runner import build, simulate

    (tmp_path / "zz_gravity_only.py").write_text(textwrap.dedent(PLUGIN))
    monkeypatch.setattr(
        controllers_pkg, "__path__", list(controllers_pkg.__path__) + [str(tmp_path)]
    )
    registry.get.cache_clear()
    try:
        assert "zz_gravity_only" in registry.available()
        s = load_scenario_text(
            "controller: {type: zz_gravity_only, zz_gravity_only: {damping: 8.0}}",
            filename="plugin.yaml",
        )
        s.name = "plugin"
        assert s.controller.zz_gravity_only.damping == 8.0
        sig = simulate(build(s), duration=0.05, progress=False)
        assert np.isfinite(sig["q_arms"]).all()
        # held by gravity compensation: the arms barely move in 50 ms
        assert np.abs(sig["q_arms"][-1] - sig["q_arms"][0]).max() < 1e-2
    finally:
        registry.get.cache_clear()
        sys.modules.pop("drake_coop.controllers.zz_gravity_only", None)


def test_a_controller_kept_outside_the_package_is_registered(monkeypatch):
    """registry.register adds a spec from a user's own code (docs/tutorials/
    add_a_controller_type.py runs a whole scenario of such a type); names are checked."""
    from drake_coop.controllers.joint_pd import JointPdConfig

    monkeypatch.setattr(registry, "_REGISTERED", {})
    registry.get.cache_clear()

    class Mine(ControllerSpec):
        name = "my_pd"
        config_type = JointPdConfig

        def add(self, request):
            raise NotImplementedError

    spec = Mine()
    registry.register(spec)
    try:
        assert registry.get("my_pd") is spec and "my_pd" in registry.available()
        sc = load_scenario_text("controller: {type: my_pd, my_pd: {kp: 5.0}}", filename="m.yaml")
        assert sc.controller.config.kp == 5.0
        registry.register(spec)  # the same spec again: no change
        clash = Mine()
        clash.name = "joint_pd"
        with pytest.raises(ConfigError, match="controller type 'joint_pd' exists already"):
            registry.register(clash)
        with pytest.raises(ConfigError, match="controller type 'my_pd' exists already"):
            registry.register(Mine())
        with pytest.raises(ConfigError, match="expected a ControllerSpec"):
            registry.register(object())
    finally:
        registry.get.cache_clear()
