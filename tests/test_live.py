"""``drake-coop live`` driven headless through Meshcat's own API: the sliders by
``SetSliderValue``, the buttons by the message a browser sends on a click (Meshcat's
``_InjectWebsocketMessage``, what Drake's own Meshcat tests use), on Abdallah's Sec. VII-B scenario
(object impedance K_o = 200 N/m, B_o = 30 N·s/m, M_o = 1 kg, f*_12 = 20 N)."""

import json
import pathlib

import msgpack
import numpy as np
import pytest

from drake_coop import viz
from drake_coop.runner.live import BUTTONS, POSE_PREFIX, live

SCENARIO = pathlib.Path(__file__).parents[1] / "diagrams" / "abdallah_position_only.yaml"

#: The object impedance's gains along x (the scenario file's object_* entries).
K_O, B_O, M_O = 200.0, 30.0, 1.0
#: Abdallah's Done-means tolerances: a step of the target moves the object by it within 10 %,
#: the squeeze within 1 N, a push moves the object by F/K_o within 10 %.
STEP_M = 0.03
STEP_TOL = 0.10
FORCE_TOL_N = 1.0
PUSH_TOL = 0.10
#: The object is back at its target within this after a push ends or after a reset [m].
RETURN_TOL_M = 1.0e-3
#: The live target is reached within this of the wall's settling [s] (integration start-up).
START_S = 2.0


def _settling_time() -> float:
    """The slowest pole of M_o s² + B_o s + K_o: its 2 % settling time 4 / |Re s| [s]."""
    poles = np.roots([M_O, B_O, K_O])
    return 4.0 / float(np.min(np.abs(poles.real)))


#: No test waits longer than this for a session to reach a simulated time [s of wall time].
WALL_TIMEOUT_S = 120.0


def _advance(session, dt):
    """Runs ``dt`` of simulated time (a frozen or paused session would not: then it fails)."""
    t = session.time + dt
    session.advance_to(t, wall_timeout_s=WALL_TIMEOUT_S)
    assert session.time == pytest.approx(t), f"stopped at {session.time} ({session.frozen})"


def _click(mc, label):
    mc._InjectWebsocketMessage(msgpack.packb({"type": "button", "name": label}))


def _object_position(session):
    h = session.built.handles
    ctx = h.plant.GetMyContextFromRoot(session.simulator.get_context())
    return h.plant.EvalBodyPoseInWorld(ctx, h.object_body).translation().copy()


@pytest.fixture(scope="module")
def meshcat():
    return viz.start_meshcat(0)


@pytest.fixture
def session(meshcat):
    s = live(str(SCENARIO), meshcat, realtime_rate=0.0)
    yield s
    meshcat.DeleteAddedControls()


@pytest.mark.slow
def test_target_step_squeeze_push_pause_reset_stop_and_session_kept(session, meshcat, tmp_path):
    s, mc = session, meshcat
    _advance(s, START_S)
    p0 = _object_position(s)
    assert s.readout()["position_error_m"] < RETURN_TOL_M
    assert s.readout()["internal_force_N"] == pytest.approx(20.0, abs=FORCE_TOL_N)

    # a 3 cm step of the target along x: the object follows within the impedance's settling
    t_set = _settling_time()
    mc.SetSliderValue(f"{POSE_PREFIX}_x", mc.GetSliderValue(f"{POSE_PREFIX}_x") + STEP_M)
    _advance(s, t_set)
    moved = _object_position(s) - p0
    assert moved[0] == pytest.approx(STEP_M, rel=STEP_TOL)
    assert abs(moved[1]) < STEP_TOL * STEP_M and abs(moved[2]) < STEP_TOL * STEP_M

    # the squeeze slider to 30 N
    mc.SetSliderValue("f*_12 [N]", 30.0)
    _advance(s, 0.5)
    assert s.readout()["internal_force_N"] == pytest.approx(30.0, abs=FORCE_TOL_N)

    # a push: the object yields F/K_o along it, then returns
    p1 = _object_position(s)
    _click(mc, BUTTONS["push"][0])
    _advance(s, 1.0)  # within the push (PUSH_DURATION_S)
    F = np.asarray(s.scenario.disturbance.wrench[:3])
    assert (_object_position(s) - p1)[0] == pytest.approx(F[0] / K_O, rel=PUSH_TOL)
    _advance(s, 1.0 + t_set)  # the push ended; settled again
    assert np.linalg.norm(_object_position(s) - p1) < RETURN_TOL_M

    # pause: the simulated time stands still while the wall clock runs; resume goes on
    _click(mc, BUTTONS["pause"][0])
    t = s.time
    s.advance_to(t + 1.0, wall_timeout_s=0.3)
    assert s.time == t and s.readout()["guard"] == "paused"
    _click(mc, BUTTONS["pause"][0])
    _advance(s, 0.1)
    assert s.time == pytest.approx(t + 0.1)

    # reset: the start state, the sliders at their start values, and it holds there again
    _click(mc, BUTTONS["reset"][0])
    s.poll()
    assert np.allclose(_object_position(s), s._start_position())
    assert mc.GetSliderValue("f*_12 [N]") == pytest.approx(20.0)
    assert mc.GetSliderValue(f"{POSE_PREFIX}_x") == pytest.approx(p0[0], abs=1e-3)
    _advance(s, START_S)
    assert np.linalg.norm(_object_position(s) - p0) < RETURN_TOL_M

    # stop: the session ends where it is
    _click(mc, BUTTONS["stop"][0])
    t = s.time
    assert s.advance_to(t + 1.0) == t and s.stopped

    # the session is kept like a run, with the control inputs as signals
    out = tmp_path / "live"
    result = s.close(out)
    assert result["status"] == "completed"
    kinds = [e["kind"] for e in result["live"]["events"]]
    assert kinds == ["push", "pause", "resume", "reset", "stop"]
    assert {p.name for p in out.iterdir()} >= {"replay.html", "signals.npz", "metrics.json"}
    sig = np.load(out / "signals.npz")
    f_ref = sig["input_desired_interaction_forces"][:, 0]
    assert f_ref.max() == pytest.approx(30.0) and f_ref[0] == pytest.approx(20.0)
    pose = sig["input_desired_object_pose"][:, 0]
    assert pose.max() - pose[0] == pytest.approx(STEP_M, abs=1e-3)
    assert sig["input_push_wrench"][:, 0].max() == pytest.approx(F[0])
    assert np.all(np.diff(sig["t"]) > 0)  # one monotone record through the reset
    assert json.loads((out / "metrics.json").read_text())["live"]["resets"] == 1


@pytest.mark.slow
def test_sensor_bias_stops_with_the_reason_shown_and_reset_recovers(session, meshcat):
    s, mc = session, meshcat
    _advance(s, START_S)
    _click(mc, BUTTONS["bias"][0])
    s.advance_to(s.time + 2.0, wall_timeout_s=WALL_TIMEOUT_S, until_stop=True)
    assert s.frozen is not None, "the consistency monitor did not notice the bias"
    status = [b for b in mc.GetButtonNames() if b.startswith("status: STOPPED")]
    assert status and "click to reset" in status[0]
    t = s.time
    s.advance_to(t + 1.0, wall_timeout_s=0.3)
    assert s.time == t  # frozen
    _click(mc, status[0])  # the status button offers the reset
    _advance(s, START_S)
    assert s.frozen is None and "status: running" in mc.GetButtonNames()
    assert s.readout()["position_error_m"] < RETURN_TOL_M
    result = s.close()
    assert result["status"] == "completed" and len(result["live"]["stops"]) == 1


def _listening_addresses(port: int) -> set[str]:
    """The local addresses TCP sockets listen on at ``port`` (/proc/net/tcp and tcp6)."""
    out = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = pathlib.Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            addr, p = local.split(":")
            if state == "0A" and int(p, 16) == port:
                out.add(addr)
    return out


def test_meshcat_binds_loopback_only(meshcat):
    addrs = _listening_addresses(meshcat.port())
    assert addrs == {"0100007F"}, f"Meshcat listens on {addrs} (hex), expected 127.0.0.1 only"


#: Szewczyk's planar transport: the path held by ``path speed`` 0, nudged by 1 cm, η moved.
#: The paper's gains leave the object ringing after an abrupt stop (arm 2's x impedance:
#: ζ = 85 / (2 √(50 · 5400)) = 0.08, ω = 10.4 rad/s, decay time 1/(ζω) = 1.2 s), so each
#: reading waits RING_S (amplitude e^(−2.5) ≈ 8 % of its start).
RING_S = 3.0
NUDGE_M = 0.01
NUDGE_TOL = 0.2
HELD_DRIFT_M = 1.0e-3


@pytest.mark.slow
def test_distributed_path_speed_nudge_and_eta(meshcat):
    s, mc = live("szewczyk_transport", meshcat, realtime_rate=0.0), meshcat
    try:
        _advance(s, 1.0)  # on the square's first side
        mc.SetSliderValue("path speed", 0.0)  # the reference stops where it is
        _advance(s, RING_S)
        p = _object_position(s)
        _advance(s, 0.5)
        assert np.linalg.norm(_object_position(s) - p) < HELD_DRIFT_M
        mc.SetSliderValue("nudge x", NUDGE_M)
        _advance(s, RING_S)
        assert (_object_position(s) - p)[0] == pytest.approx(NUDGE_M, rel=NUDGE_TOL)
        mc.SetSliderValue("eta [N]", 20.0)
        _advance(s, 1.5)
        assert s.readout()["internal_force_N"] == pytest.approx(20.0, abs=FORCE_TOL_N)
        mc.SetSliderValue("path speed", 1.0)  # the path goes on from where it stopped
        q = _object_position(s)
        _advance(s, 0.5)
        assert np.linalg.norm(_object_position(s) - q) > 10 * HELD_DRIFT_M
        assert s.readout()["guard"] == "ok"
    finally:
        s.close()
        meshcat.DeleteAddedControls()


def test_live_cli_refuses_bad_input_with_one_line(capsys, tmp_path):
    from drake_coop.cli import main

    assert main(["live", "hold_posture", "--realtime-rate", "-1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--realtime-rate" in err[0] and "-1" in err[0]
    assert main(["live", "hold_posture", "--meshcat-port", "70000"]) == 2
    assert "--meshcat-port" in capsys.readouterr().err


@pytest.mark.slow
def test_squeeze_steps_reset_and_target_range_do_not_trip_the_guard(meshcat):
    """The review's cases: the guard follows the prefiltered squeeze with the widest recent
    bound, a reset gives it the start reference before the safety layer starts again, and a
    target slider cannot jump beyond the guard's excursion bound."""
    import copy

    from drake_coop.runner.live import TARGET_SPAN_OF_EXCURSION
    from drake_coop.scenario import load_scenario

    sc = copy.deepcopy(load_scenario(str(SCENARIO)))
    sc.safety.max_internal_force_error_N = 25.0
    s, mc = live(sc, meshcat, realtime_rate=0.0), meshcat
    try:
        _advance(s, START_S)
        mc.SetSliderValue("f*_12 [N]", 45.0)
        _advance(s, 1.0)
        assert s.readout()["internal_force_N"] == pytest.approx(45.0, abs=FORCE_TOL_N)
        mc.SetSliderValue("f*_12 [N]", 5.0)  # a 40 N step down, more than the 25 N bound
        _advance(s, 1.0)
        assert s.readout()["internal_force_N"] == pytest.approx(5.0, abs=FORCE_TOL_N)
        mc.SetSliderValue("f*_12 [N]", 45.0)
        _advance(s, 1.0)
        _click(mc, BUTTONS["reset"][0])  # back to 20 N with the guard's reference
        _advance(s, 0.5)
        x0 = mc.GetSliderValue(f"{POSE_PREFIX}_x")
        mc.SetSliderValue(f"{POSE_PREFIX}_x", x0 + 0.12)  # beyond the range: clamped
        span = TARGET_SPAN_OF_EXCURSION * sc.safety.max_object_excursion_m
        assert mc.GetSliderValue(f"{POSE_PREFIX}_x") <= x0 + span + 1e-3
        _advance(s, 1.0)
        assert s.frozen is None
        result = s.close()
        # the session's errors are against the target the user set
        assert result["object_position_error_final_m"] < RETURN_TOL_M
        assert result["criteria_met"] is None
        assert result["live"]["resets"] == 1
    finally:
        meshcat.DeleteAddedControls()


def test_a_diverging_session_freezes_and_records_it(meshcat):
    s = live(str(SCENARIO), meshcat, realtime_rate=0.0)
    try:
        _advance(s, 0.5)
        h = s.built.handles
        ctx = h.plant.GetMyMutableContextFromRoot(s.simulator.get_mutable_context())
        x = ctx.get_mutable_continuous_state_vector()  # the plant checks what it is given
        x.SetAtIndex(h.plant.num_positions(), np.nan)
        s.run(duration=1.0)  # a duration ends at the stop instead of waiting for a reset
        assert s.frozen is not None
        result = s.close()
        assert result["status"] == "diverged" and result["stop"]["quantity"] == "plant_state"
    finally:
        meshcat.DeleteAddedControls()


def test_a_second_session_on_the_same_meshcat_is_refused(meshcat):
    from drake_coop.errors import ConfigError

    s = live(str(SCENARIO), meshcat, realtime_rate=0.0)
    try:
        with pytest.raises(ConfigError, match="already has the live controls"):
            live(str(SCENARIO), meshcat, realtime_rate=0.0)
    finally:
        s.close()
    live(str(SCENARIO), meshcat, realtime_rate=0.0).close()  # closed: the controls are gone
