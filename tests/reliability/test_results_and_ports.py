"""Results are atomic and never stale; a NaN or inf on any controller input names the system,
the port and the time."""

import json

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from reliability_helpers import cli, metrics

from drake_coop.errors import EXIT_CODES, NonFiniteError
from drake_coop.plant import add_abdallah_world, add_arm_state_selector, make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.distributed_impedance import (
    ArmImpedanceController,
    DistributedImpedanceConfig,
)
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.joint_pd import JointPdController
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)


@pytest.mark.slow
def test_completed_run_says_so_and_leaves_no_temporary_folders(capsys, tmp_path):
    out = tmp_path / "ok"
    code, _, _ = cli(
        capsys, "run", "hold_posture", "--out", out, "--duration", "0.2", "--no-meshcat"
    )
    assert code == 0 and metrics(out)["status"] == "completed" and metrics(out)["stop"] is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok"]


@pytest.mark.slow
def test_failed_rerun_leaves_no_complete_looking_metrics(capsys, tmp_path):
    out = tmp_path / "o"
    assert (
        cli(capsys, "run", "szewczyk_transport", "--out", out, "--duration", "0.3", "--no-meshcat")[
            0
        ]
        == 0
    )
    assert metrics(out)["status"] == "completed"
    code, _, _ = cli(capsys, "run", "szewczyk_transport_unstable", "--out", out, "--no-meshcat")
    assert code == EXIT_CODES["safety_stop"]
    m = metrics(out)
    assert m["status"] == "safety_stop" and m["scenario"] == "szewczyk_transport_unstable"


def test_internal_failure_is_recorded_in_metrics(capsys, tmp_path, monkeypatch):
    import drake_coop.runner.report as report

    def boom(*args, **kwargs):
        raise RuntimeError("the simulator broke")

    monkeypatch.setattr(report, "simulate", boom)
    out = tmp_path / "o"
    code, _, stderr = cli(capsys, "run", "hold_posture", "--out", out, "--no-meshcat")
    assert code == EXIT_CODES["internal_error"]
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "failed" and "the simulator broke" in m["error"]


@pytest.mark.slow
def test_short_run_reports_missing_metrics_as_null_with_a_reason(capsys, tmp_path):
    out = tmp_path / "o"
    code, _, _ = cli(
        capsys, "run", "szewczyk_transport", "--out", out, "--duration", "0.5", "--no-meshcat"
    )
    assert code == 0
    m = metrics(out)
    assert m["internal_force_error_max_N"] is None
    assert "transient" in m["metrics_notes"]["internal_force_error_max_N"]


def _abdallah_diagram(period):
    b = DiagramBuilder()
    w = add_abdallah_world(b)
    sensor = add_grasp_force_sensor(b, w)
    sel = add_arm_state_selector(b, w)
    c = add_object_impedance_controller(
        b,
        w,
        arm_state_port=sel.get_output_port(),
        grasp_forces_port=sensor.get_output_port_grasp_forces(),
        config=ObjectImpedanceConfig.abdallah_sec_vii_b(control_period=period),
    )
    names = (
        "desired_object_pose",
        "desired_wrench",
        "joint_reference",
        "desired_interaction_forces",
    )
    for name in names:
        b.ExportInput(getattr(c, name), name)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    values = {
        "desired_object_pose": [0.0, 0.5, -0.4, 0.0, 0.0, 0.0],
        "desired_wrench": np.zeros(6),
        "joint_reference": np.zeros(14),
        "desired_interaction_forces": [20.0],
    }
    return d, ctx, values


@pytest.mark.parametrize(
    "period,port,bad,system",
    [
        (0.001, "desired_object_pose", 5, "object_impedance_tick"),
        (0.001, "joint_reference", 0, "object_impedance_tick"),
        (0.0, "desired_wrench", 0, "object_impedance_inverse_dynamics"),
        (0.0, "desired_interaction_forces", 0, "internal_force_pi"),
    ],
)
def test_nan_on_an_abdallah_input_names_system_port_and_time(period, port, bad, system):
    d, ctx, values = _abdallah_diagram(period)
    for i in range(d.num_input_ports()):
        name = d.get_input_port(i).get_name()
        v = np.array(values[name], float)
        if name == port:
            v[bad] = np.nan
        d.get_input_port(i).FixValue(ctx, v)
    with pytest.raises(
        NonFiniteError, match=rf"{system}: input port '{port}' entry {bad} is nan at t = 0\.0000 s"
    ):
        Simulator(d, ctx).AdvanceTo(0.01)


def test_inf_on_an_arm_controller_reference_names_the_port():
    model = ArmModel.from_arms_plant(make_arms_model_plant("planar_cell", arm="arm1"))
    ctrl = ArmImpedanceController(model, DistributedImpedanceConfig().gains("arm1").law(), 0.005)
    ctrl.set_name("arm1.impedance_controller")
    ctx = ctrl.CreateDefaultContext()
    ctrl.get_input_port_arm_state().FixValue(ctx, [0.5, 1.0, 0.0, 0.0])
    ctrl.get_input_port_contact_force().FixValue(ctx, [0.0, 12.0, 0.0])
    ref = np.zeros(7)
    ref[2] = np.inf
    ctrl.get_input_port_reference().FixValue(ctx, ref)
    ctrl.get_input_port_desired_contact_force().FixValue(ctx, [0.0, 12.0])
    with pytest.raises(
        NonFiniteError, match=r"arm1\.impedance_controller: input port 'reference' entry 2 is inf"
    ):
        ctrl.get_output_port_actuation().Eval(ctx)


def test_nan_on_the_joint_pd_reference_names_the_port():
    model = ArmModel.from_arms_plant(make_arms_model_plant("abdallah"))
    pd = JointPdController(model, 400.0, 40.0)
    pd.set_name("joint_pd")
    ctx = pd.CreateDefaultContext()
    pd.get_input_port_arm_state().FixValue(ctx, np.zeros(28))
    pd.get_input_port_grasp_forces().FixValue(ctx, np.zeros(12))
    q = np.zeros(14)
    q[4] = np.nan
    pd.get_input_port_desired_positions().FixValue(ctx, q)
    with pytest.raises(NonFiniteError, match=r"joint_pd: input port 'desired_positions' entry 4"):
        pd.get_output_port_actuation().Eval(ctx)
