"""Divergence and saturation: an unstable loop stops with the quantity and the time, within
0.5 s of its growth crossing the bound; torques never exceed the effort limits; huge commands
saturate and stop safely; nothing written looks like a success."""

import numpy as np
import pytest
from reliability_helpers import cli, metrics, run_or_stop, scenario

from drake_coop.errors import EXIT_CODES, DivergenceError, SafetyStop
from drake_coop.math.distributed_planner import measured_internal_force
from drake_coop.resources import diagrams_dir

#: The stop must come within this time of the growth crossing its bound (the issue).
STOP_LATENCY_S = 0.5
SHIPPED = sorted(p.stem for p in diagrams_dir().glob("*.yaml"))


def _needs_robots(name: str) -> bool:
    """The scenario's world loads example-robot-data's models (the ``robots`` extra)."""
    from drake_coop.resources import models_dir

    text = (diagrams_dir() / f"{name}.yaml").read_text()
    for world in (models_dir() / "worlds").glob("*.yaml"):
        if f"worlds/{world.name}" in text:
            text += world.read_text()
    return "example-robot-data" in text


def _shipped_params():
    from drake_coop.plant.world_description import example_robot_data_path

    missing = example_robot_data_path() is None
    skip = pytest.mark.skip(reason="example-robot-data is not installed (the robots extra)")
    return [pytest.param(n, marks=skip) if missing and _needs_robots(n) else n for n in SHIPPED]


@pytest.mark.slow
def test_unstable_variant_exits_nonzero_naming_quantity_and_time(capsys, tmp_path):
    out = tmp_path / "u"
    code, stdout, stderr = cli(
        capsys, "run", "szewczyk_transport_unstable", "--out", out, "--no-meshcat"
    )
    assert code == EXIT_CODES["safety_stop"]
    m = metrics(out)
    assert m["status"] == "safety_stop" and m["stop"]["quantity"] == "contact_tension_N"
    assert "contact_tension_N" in stderr and "t = " in stderr
    # the same run without the guard: when does a fingertip's pull first exceed the bound?
    s = scenario("szewczyk_transport_unstable", "safety: {guard: false}\n")
    free, _ = run_or_stop(s, tmp_path / "free")
    sig = np.load(tmp_path / "free" / "signals.npz")
    pulls = []
    for F, P in zip(sig["contact_forces"], sig["contact_points"]):
        inward = (P[::-1] - P) / np.linalg.norm(P[1] - P[0])  # toward the other contact
        pulls.append(max(-(F[i] @ inward[i]) for i in range(2)))
    crossing = sig["t"][int(np.argmax(np.array(pulls) > m["stop"]["bound"]))]
    assert abs(m["stop"]["time_s"] - crossing) <= STOP_LATENCY_S


@pytest.mark.slow
def test_huge_force_gain_never_completes(tmp_path):
    text = "safety: {consistency_monitor: false}\n"
    s = scenario("szewczyk_transport", text)
    s.controller.config.arm1.y.force_gain = 10.0  # 1400x the Table I gain
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SafetyStop) and result["status"] in ("safety_stop", "diverged")
    assert metrics(tmp_path / "o")["status"] != "completed"


def test_abdallah_with_a_huge_internal_force_gain_stops_with_a_named_quantity(tmp_path):
    s = scenario("abdallah_position_only")
    s.controller.config.internal_force_kp = 200.0  # 1000x Sec. VII-B
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SafetyStop)
    assert result["stop"]["quantity"] and result["stop"]["time_s"] is not None
    assert "gimbal" not in str(stop).lower()


def test_non_finite_state_is_a_divergence_with_exit_code_4(capsys, tmp_path):
    # the guard off and a plant step beyond the grasps' stability limit (4 ms; 1 ms is the
    # shipped, converged one): the state becomes NaN. The sensor validator notices it first
    # (the forces read NaN), but the run is reported as what it is: diverged.
    path = tmp_path / "blow.yaml"
    text = (diagrams_dir() / "szewczyk_transport.yaml").read_text()
    text = text.replace("max_step: 0.001", "max_step: 0.004")
    path.write_text(text + "\nsafety: {guard: false, consistency_monitor: false}\n")
    out = tmp_path / "o"
    code, _, stderr = cli(capsys, "run", path, "--out", out, "--no-meshcat")
    assert code == EXIT_CODES["diverged"]
    m = metrics(out)
    assert m["status"] == "diverged" and m["stop"]["quantity"] in ("plant_state", "grasp_forces")
    assert "diverged at t = " in stderr


def test_divergence_error_is_a_safety_stop_with_its_own_status():
    err = DivergenceError("x", quantity="plant_state", time_s=1.0)
    assert isinstance(err, SafetyStop) and err.record()["status"] == "diverged"


@pytest.mark.parametrize("name", _shipped_params())
@pytest.mark.slow
def test_commanded_torque_stays_within_the_effort_limits(tmp_path, name):
    s = scenario(name, "safety: {guard: false}\n" if name.endswith("unstable") else "")
    result, _ = run_or_stop(s, tmp_path / "o", duration=min(s.simulation.duration, 3.0))
    limits = np.array(result["effort_limits_Nm"])
    assert np.all(np.isfinite(limits))
    sig = np.load(tmp_path / "o" / "signals.npz")
    assert np.all(np.abs(sig["actuation"]) <= limits * (1 + 1e-12))
    if not name.endswith("unstable"):
        assert result["torque_saturated_ticks_fraction"] == 0.0  # the limits never bind


def test_huge_desired_wrench_saturates_and_stops_with_the_cause(tmp_path):
    s = scenario("abdallah_position_only")
    s.controller.config.desired_wrench = [1e5, 0, 0, 0, 0, 0]
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SafetyStop) and result["status"] == "safety_stop"
    assert result["torque_saturated_ticks_fraction"] > 0.5
    assert result["stop"]["quantity"] in (
        "contact_torque_Nm",
        "contact_force_N",
        "object_excursion_m",
    )
    sig = np.load(tmp_path / "o" / "signals.npz")
    assert np.all(np.abs(sig["actuation"]) <= np.array(result["effort_limits_Nm"]) * (1 + 1e-12))


def test_one_metre_step_of_the_reference_is_refused_by_the_guard(tmp_path):
    s = scenario("abdallah_position_only")
    p0 = [0.0, 0.5, -0.4]
    s.controller.config.desired_position = [p0[0] + 1.0, p0[1], p0[2]]
    result, stop = run_or_stop(s, tmp_path / "o")
    assert isinstance(stop, SafetyStop) and result["stop"]["quantity"] == "object_excursion_m"
    assert result["stop"]["value"] == pytest.approx(1.0, abs=0.01)


def test_saturated_tick_holds_the_integral(tmp_path):
    # anti-windup: with k_I > 0 and every joint clipped, the Eq. (15) integral does not move
    s = scenario("abdallah_position_only", "safety: {guard: false, consistency_monitor: false}\n")
    s.controller.config.internal_force_ki = 5.0
    s.controller.config.desired_wrench = [1e5, 0, 0, 0, 0, 0]
    from drake_coop.runner import build
    from drake_coop.runner.simulate import make_simulator

    built = build(s)
    sim = make_simulator(built)
    tick = built.setup.controller.tick
    ctx = tick.GetMyContextFromRoot(sim.get_context())
    sim.AdvanceTo(0.005)
    assert tick.get_output_port_torque_saturated().Eval(ctx).any()
    xi0 = tick.internal_force_integral(ctx)
    sim.AdvanceTo(0.008)
    assert tick.get_output_port_torque_saturated().Eval(ctx).any()
    np.testing.assert_array_equal(tick.internal_force_integral(ctx), xi0)


def test_internal_force_of_the_guard_is_the_planner_measure():
    # the guard's internal force s (f1 - f2)·u12 with s = 1/2 equals Szewczyk's η
    F = np.array([[0.3, 12.0, 0.0], [0.1, -12.0, 0.0]])
    P = np.array([[0.0, -0.075, 0.0], [0.0, 0.075, 0.0]])
    u = (P[1] - P[0]) / np.linalg.norm(P[1] - P[0])
    assert 0.5 * (F[0] - F[1]) @ u == pytest.approx(measured_internal_force(F[:, :2], P[:, :2]))
