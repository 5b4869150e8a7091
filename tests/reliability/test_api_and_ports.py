"""The Python API raises the project's own errors, never Drake's SystemExit (which escapes
``except Exception``): a controller wired twice, ports of the wrong size, a gain of the wrong
type. Meshcat ports are validated (0..65535) and a busy one is named, before anything is
written."""

import socket

import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from reliability_helpers import cli, one_line

from drake_coop.controllers.joint_pd import JointPdConfig
from drake_coop.errors import EXIT_CODES, ArgumentTypeError, ConfigError, WiringError
from drake_coop.plant import add_abdallah_world, add_arm_state_selector
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)


def _world():
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)
    sensor = add_grasp_force_sensor(builder, world)
    arm_state = add_arm_state_selector(builder, world)
    return builder, world, sensor, arm_state


@pytest.mark.parametrize("period", [0.0, 0.001], ids=["composable", "compiled_tick"])
def test_a_controller_added_twice_is_a_wiring_error(period):
    builder, world, sensor, arm_state = _world()
    config = ObjectImpedanceConfig.abdallah_sec_vii_b(task="position")
    config.control_period = period
    kwargs = dict(
        arm_state_port=arm_state.get_output_port(),
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=config,
    )
    add_object_impedance_controller(builder, world, **kwargs)
    try:
        add_object_impedance_controller(builder, world, **kwargs)
    except SystemExit:  # what Drake's DRAKE_DEMAND gives: must never reach the user
        pytest.fail("SystemExit escaped from a second controller on one builder")
    except WiringError as err:
        assert "'actuation' of 'plant' is already connected" in str(err)
        assert "added to this builder twice" in str(err)
    else:
        pytest.fail("the second controller was wired silently")


def test_a_port_of_the_wrong_size_is_a_wiring_error():
    builder, world, sensor, _ = _world()
    wrong = builder.AddSystem(ConstantVectorSource([0.0] * 5))
    wrong.set_name("five_values")
    with pytest.raises(WiringError, match=r"'five_values' has size 5.*expects 28"):
        add_object_impedance_controller(
            builder,
            world,
            arm_state_port=wrong.get_output_port(),
            grasp_forces_port=sensor.get_output_port_grasp_forces(),
            config=ObjectImpedanceConfig.abdallah_sec_vii_b(task="position"),
        )


@pytest.mark.parametrize(
    "field,value,match",
    [
        ("object_stiffness", ["400"] * 6, r"object_stiffness\[0\]: expected a number, got str"),
        ("interaction_force_reference", "20", "interaction_force_reference: expected a number"),
        ("control_period", True, "control_period: expected a number, got bool"),
        ("task", 3, "task: expected a string"),
    ],
)
def test_a_gain_of_the_wrong_type_is_named(field, value, match):
    _, world, _, _ = _world()
    config = ObjectImpedanceConfig.abdallah_sec_vii_b(task="position")
    setattr(config, field, value)
    with pytest.raises(ArgumentTypeError, match=match):
        config.validate(joint_names=world.joint_names)
    assert issubclass(ArgumentTypeError, TypeError)  # ``except TypeError`` still works


def test_a_joint_pd_gain_of_the_wrong_type_is_named():
    with pytest.raises(ArgumentTypeError, match="controller.joint_pd.kp: expected a number"):
        JointPdConfig(kp="400").validate()


@pytest.mark.parametrize("port", ["70000", "-1"])
def test_a_meshcat_port_out_of_range_is_refused(capsys, tmp_path, port):
    out = tmp_path / "out"
    code, stdout, stderr = cli(capsys, "run", "hold_posture", "--out", out, "--meshcat-port", port)
    assert code == EXIT_CODES["bad_input"] and "--meshcat-port" in one_line(stderr)
    assert "expected a TCP port 1..65535" in one_line(stderr)
    assert "running" not in stdout and not out.exists()


def test_a_busy_meshcat_port_is_named_and_nothing_is_written(capsys, tmp_path):
    with socket.socket() as busy:
        busy.bind(("localhost", 0))
        busy.listen()
        port = busy.getsockname()[1]
        out = tmp_path / "out"
        code, _, stderr = cli(
            capsys,
            "run",
            "hold_posture",
            "--out",
            out,
            "--duration",
            "0.05",
            "--meshcat-port",
            port,
        )
    assert code == EXIT_CODES["bad_input"]
    assert f"could not listen on port {port}" in one_line(stderr)
    assert not out.exists()
    assert issubclass(WiringError, ConfigError)
