"""A scenario over LCM (drake_coop.runner.lcm_session): over memq in one process it is the
in-process run; as two processes (``drake-coop robot`` and ``drake-coop control``) on udpm in a
network namespace the test creates it meets the task's bounds; the watchdogs stop either side
when its peer dies; malformed messages and bad URLs are refused by name. Every process is
started and stopped by its test."""

import json
import os
import shutil
import subprocess
import sys
import types

import numpy as np
import pytest

from drake_coop.errors import ConfigError, ScenarioError
from drake_coop.runner import build, simulate
from drake_coop.runner.lcm_messages import MessageError, channels, encode_command, encode_status
from drake_coop.runner.lcm_session import ControllerNode, RobotDriver, open_lcm, run_over_lcm
from drake_coop.runner.report import evaluate, with_duration
from drake_coop.scenario import load_scenario

SCENARIO = "abdallah_position_only"
#: memq in lockstep against the in-process run: only the order of floating-point operations
#: differs (doubles travel exactly).
MATCH_ATOL = 1e-9
#: The two-process run against the in-process one (the issue's bounds).
POSITION_TOL_M, ANGLE_TOL_DEG, FORCE_TOL_N = 1e-3, 0.5, 1.0
#: How long a namespace script may take [s of wall time] (builds, 3 s of real time, writes).
SCRIPT_TIMEOUT_S = 240
TWO_PROCESS_S = 3.0
#: The controller's run ends this much earlier than the robot's [s] (< command_expire).
CONTROL_MARGIN_S = 0.02
UDPM = "udpm://239.255.76.67:7667?ttl=0"


@pytest.mark.parametrize(
    "name,duration",
    [(SCENARIO, 1.0), ("szewczyk_humanoid_transport", 0.3), ("panda_position_only", 0.3)],
)
@pytest.mark.slow
def test_memq_run_equals_the_in_process_run(name, duration):
    sc = with_duration(load_scenario(name), duration)
    _, sig, stop, extra = run_over_lcm(sc, "memq://")
    assert stop is None
    ref = simulate(build(sc), progress=False)
    assert len(sig["t"]) == len(ref["t"])
    for key in ("q_arms", "v_arms", "object_position", "grasp_forces", "interaction_force"):
        scale = max(1.0, float(np.max(np.abs(ref[key]))))
        assert float(np.max(np.abs(sig[key] - ref[key]))) <= MATCH_ATOL * scale, key
    tel = extra["lcm"]
    ticks = round(duration / sc.controller.control_period)
    assert tel["robot"]["missed_ticks"] == 0 and tel["controller"]["ticks"] == ticks


@pytest.mark.parametrize(
    "name,duration", [("szewczyk_humanoid_transport", 0.3), ("szewczyk_transport", 0.5)]
)
@pytest.mark.slow
def test_one_controller_node_per_arm_equals_the_in_process_run(name, duration):
    """Each arm's node (``drake-coop control --arm``) reads only its own arm's status and force
    and runs its own copy of the planner: together they are the distributed controller."""
    sc = with_duration(load_scenario(name), duration)
    _, sig, stop, extra = run_over_lcm(sc, "memq://", per_arm=True)
    assert stop is None
    ref = simulate(build(sc), progress=False)
    for key in ("q_arms", "v_arms", "object_position", "grasp_forces"):
        scale = max(1.0, float(np.max(np.abs(ref[key]))))
        assert float(np.max(np.abs(sig[key] - ref[key]))) <= MATCH_ATOL * scale, key
    nodes = extra["lcm"]["controller"]
    ticks = round(duration / sc.controller.control_period)
    assert [n["arms"] for n in nodes] == [[a] for a in build(sc).handles.arms]
    assert all(n["ticks"] == ticks and not n["consistency_monitor"] for n in nodes)


def test_an_arm_node_reads_only_its_own_channels_and_arm_is_checked():
    sc = with_duration(load_scenario("szewczyk_humanoid_transport"), 0.1)
    lcm = open_lcm("memq://")
    right = ControllerNode(sc, lcm, arm="right")
    assert right.channels == {
        "status": {"right": "RIGHT_STATUS"},
        "command": {"right": "RIGHT_COMMAND"},
        "ft": ["RIGHT_FT"],
    }
    # the other arm's malformed status is not this node's: it goes on
    lcm.Publish("LEFT_STATUS", encode_status(0, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)))
    lcm.HandleSubscriptions(0)
    assert right.stop is None
    with pytest.raises(ScenarioError, match="expected one of the world's arms"):
        ControllerNode(sc, lcm, arm="middle")
    with pytest.raises(ScenarioError, match="is centralized"):
        ControllerNode(with_duration(load_scenario(SCENARIO), 0.1), lcm, arm="right")


#: A controller replayed offline from its own recording gives its commands again [N·m].
REPLAY_TOL_NM = 1e-12


def test_a_recorded_session_replayed_into_the_controller_gives_its_commands(tmp_path):
    from drake_coop.runner.lcm_record import replay_controller

    sc = with_duration(load_scenario(SCENARIO), 0.3)
    log = tmp_path / "session.lcmlog"
    run_over_lcm(sc, "memq://", record=log)
    result = replay_controller(sc, log)
    assert result["ticks"] == 300 and result["commands_compared"] == 600
    assert result["max_abs_torque_difference_Nm"] <= REPLAY_TOL_NM
    (tmp_path / "junk.lcmlog").write_bytes(b"not a log")
    with pytest.raises(ConfigError):
        replay_controller(sc, tmp_path / "junk.lcmlog")


#: The object's pose from the hands at rest against the plant's [m]: the grasp frames coincide.
POSE_FIT_TOL_M = 1e-9


@pytest.mark.parametrize("name", [SCENARIO, "szewczyk_transport", "panda_position_only"])
def test_the_object_pose_from_the_grasps_is_the_plants_at_rest(name):
    from pydrake.systems.framework import DiagramBuilder

    from drake_coop.plant.shorthands import add_world
    from drake_coop.runner.lcm_record import object_pose_from_grasps

    h = add_world(DiagramBuilder(), load_scenario(name))
    ctx = h.plant.CreateDefaultContext()
    X = object_pose_from_grasps(h, ctx)
    X_true = h.plant.EvalBodyPoseInWorld(ctx, h.object_body)
    assert np.allclose(X.translation(), X_true.translation(), atol=POSE_FIT_TOL_M)
    assert np.allclose(X.rotation().matrix(), X_true.rotation().matrix(), atol=1e-9)


def test_a_recorded_session_is_shown_in_meshcat(tmp_path, capsys):
    from drake_coop.cli import main

    sc = with_duration(load_scenario(SCENARIO), 0.3)
    log = tmp_path / "session.lcmlog"
    run_over_lcm(sc, "memq://", record=log)
    out = tmp_path / "view"
    code = main(["replay", str(log), SCENARIO, "--out", str(out), "--meshcat-port", "0"])
    text = capsys.readouterr().out
    assert code == 0, text
    # 300 ticks at the scenario's 30 frames/s replay: one frame per 1/30 s from t = 0
    assert "session view (9 frames, 0.30 s)" in text
    assert (out / "replay.html").stat().st_size > 100_000  # its pixels: tests/cli/test_browser.py
    # a folder of the user's own files is refused, and nothing in it is touched
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "replay.html").write_text("my notes")
    code = main(["replay", str(log), SCENARIO, "--out", str(mine), "--meshcat-port", "0"])
    assert code == 2 and (mine / "replay.html").read_text() == "my notes"


#: A torque-rate limit the humanoid transport exceeds in its first 0.2 s [N·m/s] (up to 10
#: N·m/s over its path; the test needs some ticks clipped).
LOW_RATE_NM_S = 0.5


def test_the_command_side_limits_the_torque_rate_and_stops_near_a_joint_limit(tmp_path):
    from drake_coop.runner.command_limits import JointLimitStop
    from drake_coop.runner.lcm_record import read_log, replay_controller

    sc = with_duration(load_scenario("szewczyk_humanoid_transport"), 0.2)
    sc.safety.command_torque_rate_max = LOW_RATE_NM_S
    log = tmp_path / "limited.lcmlog"
    _, _, stop, extra = run_over_lcm(sc, "memq://", record=log)
    assert extra["lcm"]["controller"]["torque_rate_limited_ticks"] > 0
    # every published command changed each torque by at most the rate times the period
    side = build(sc)
    session = read_log(side.handles, log)
    dt = sc.controller.control_period
    for arm in side.handles.arms:
        taus = np.array([session.commands[u][arm] for u in sorted(session.commands)])
        assert np.max(np.abs(np.diff(taus, axis=0))) <= LOW_RATE_NM_S * dt * (1 + 1e-12)
    # the replay applies the same limit: the log's commands again
    assert replay_controller(sc, log)["max_abs_torque_difference_Nm"] <= REPLAY_TOL_NM
    # a margin wider than any joint's distance to its limit: stopped before the first tick
    sc = with_duration(load_scenario("panda_position_only"), 0.1)
    sc.safety.command_joint_limit_margin_deg = 90.0
    lcm = open_lcm("memq://")
    node = ControllerNode(sc, lcm)
    robot = RobotDriver(sc, lcm, realtime=False, setup=node.side.setup)
    sent = []
    lcm.Subscribe("LEFT_COMMAND", lambda data: sent.append(data))
    robot.publish()
    for _ in range(3):
        lcm.HandleSubscriptions(0)
    assert isinstance(node.stop, JointLimitStop) and sent == [] and node.ticks == 0
    assert "within 90 deg of its limit" in str(node.stop) and "panda_joint" in str(node.stop)


def _memq_pair():
    sc = with_duration(load_scenario(SCENARIO), 0.1)
    lcm = open_lcm("memq://")
    node = ControllerNode(sc, lcm)
    robot = RobotDriver(sc, lcm, realtime=False, setup=node.side.setup)
    return sc, lcm, node, robot


def test_a_malformed_command_is_refused_by_channel_and_not_applied():
    _, lcm, node, robot = _memq_pair()
    robot.publish()
    n = robot._slices["right"].stop - robot._slices["right"].start
    lcm.Publish("RIGHT_COMMAND", encode_command(0, np.zeros(n), [np.nan] * n))
    lcm.HandleSubscriptions(0)
    assert isinstance(robot.stop, MessageError)
    assert "RIGHT_COMMAND" in str(robot.stop) and "finite" in str(robot.stop)
    assert np.all(robot._tau == 0.0)  # nothing applied from it


def test_a_malformed_status_is_refused_and_nothing_is_published():
    _, lcm, node, robot = _memq_pair()
    sent = []
    lcm.Subscribe("RIGHT_COMMAND", lambda data: sent.append(data))
    lcm.Publish(
        "RIGHT_STATUS", encode_status(0, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    )
    lcm.HandleSubscriptions(0)
    assert isinstance(node.stop, MessageError)
    assert "RIGHT_STATUS" in str(node.stop) and "expected 7 joints, got num_joints 3" in str(
        node.stop
    )
    robot.publish()  # a good status after it: a stopped controller publishes nothing
    for _ in range(3):
        lcm.HandleSubscriptions(0)
    assert sent == []


def test_a_repeated_status_gets_the_same_command_and_an_older_one_is_refused():
    _, lcm, node, robot = _memq_pair()
    sent = []
    lcm.Subscribe("RIGHT_COMMAND", lambda data: sent.append(data))
    robot.publish()
    for _ in range(2):
        lcm.HandleSubscriptions(0)
    assert node.ticks == 1 and node.stop is None and len(sent) == 1
    robot.publish()  # the same utime again (the start handshake; a lost command)
    for _ in range(2):
        lcm.HandleSubscriptions(0)
    assert node.ticks == 1 and node.stop is None and sent[1] == sent[0]
    assert robot.apply()
    robot.step()
    robot.publish()  # t = 1 ms: a new tick
    for _ in range(2):
        lcm.HandleSubscriptions(0)
    assert node.ticks == 2
    n = 7
    lcm.Publish(
        "RIGHT_STATUS", encode_status(0, np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))
    )
    lcm.HandleSubscriptions(0)
    assert isinstance(node.stop, MessageError) and "backwards" in str(node.stop)


def test_bad_urls_and_channel_clashes_are_one_line():
    with pytest.raises(ConfigError, match="--lcm: expected an LCM URL"):
        open_lcm("bogus")
    arms = {"left": slice(0, 1), "LEFT": slice(1, 2)}
    with pytest.raises(ConfigError, match="LEFT_STATUS"):
        channels(types.SimpleNamespace(arms=arms, contacts=[]))


def test_panda_arms_speak_the_panda_driver_types_and_a_wrong_mode_is_refused():
    from drake import lcmt_panda_command, lcmt_panda_status

    from drake_coop.plant.world_description import ARM_DRIVERS
    from drake_coop.runner.lcm_messages import DRIVERS, PandaMessages

    assert tuple(DRIVERS) == ARM_DRIVERS
    sc = with_duration(load_scenario("panda_position_only"), 0.1)
    lcm = open_lcm("memq://")
    node = ControllerNode(sc, lcm)
    robot = RobotDriver(sc, lcm, realtime=False, setup=node.side.setup)
    assert {a: d.name for a, d in node.drivers.items()} == {"left": "panda", "right": "panda"}
    got = {}
    for ch in ("LEFT_STATUS", "LEFT_COMMAND"):
        lcm.Subscribe(ch, lambda data, ch=ch: got.setdefault(ch, data))
    robot.publish()
    for _ in range(3):
        lcm.HandleSubscriptions(0)
    status = lcmt_panda_status.decode(got["LEFT_STATUS"])
    q = node.side.handles.plant.GetPositions(node.side.handles.plant.CreateDefaultContext())
    left = node.side.handles.arm_position_indices[node.side.handles.arms["left"]]
    assert status.num_joints == 7 and np.allclose(status.joint_position, q[left])
    assert status.control_mode == lcmt_panda_status.CONTROL_MODE_TORQUE
    command = lcmt_panda_command.decode(got["LEFT_COMMAND"])
    assert command.control_mode_expected == lcmt_panda_status.CONTROL_MODE_TORQUE
    assert command.num_joint_torque == 7 and command.num_joint_position == 0
    assert node.ticks == 1 and robot.has_commands()
    # a command expecting another mode is refused by name, as Drake's Franka driver does
    bad = lcmt_panda_command.decode(PandaMessages.encode_command(0, [], np.zeros(7)))
    bad.control_mode_expected = lcmt_panda_status.CONTROL_MODE_POSITION
    with pytest.raises(MessageError, match="LEFT_COMMAND: expected control_mode_expected 4"):
        PandaMessages.decode_command(bad.encode(), 7, "LEFT_COMMAND")
    st = lcmt_panda_status.decode(got["LEFT_STATUS"])
    st.control_mode = lcmt_panda_status.CONTROL_MODE_POSITION
    with pytest.raises(MessageError, match="LEFT_STATUS: expected the driver in torque mode"):
        PandaMessages.decode_status(st.encode(), 7, "LEFT_STATUS")


# ---- two processes in a network namespace ------------------------------------------------


def _namespace_available() -> bool:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return False
    probe = subprocess.run(["unshare", "-n", "true"], capture_output=True)
    return probe.returncode == 0


@pytest.fixture
def netns():
    """Skips without network namespaces (unshare -n) and ip; in CI (.ci/run installs them)
    their absence is a failure."""
    if not _namespace_available():
        if os.environ.get("CI"):
            pytest.fail("unshare -n or ip is not available (.ci/run installs iproute2)")
        pytest.skip("needs unshare -n (a network namespace) and ip")


def _cli(*args) -> str:
    return " ".join([sys.executable, "-m", "drake_coop.cli", *map(str, args)])


def _in_namespace(script: str) -> str:
    """Runs ``script`` (bash) in a new network namespace with multicast on its loopback;
    returns its stdout. Everything it started has ended when it returns (it waits for them)."""
    setup = "set -u; ip link set lo up; ip route add 224.0.0.0/4 dev lo; "
    proc = subprocess.run(
        ["unshare", "-n", "bash", "-c", setup + script],
        capture_output=True,
        text=True,
        timeout=SCRIPT_TIMEOUT_S,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def _codes(out: str) -> dict:
    return dict(line.split("=") for line in out.split() if "=" in line)


def _bg(var: str, log, *args) -> str:
    """A bash line starting ``drake-coop args`` in the background, its PID in ``$var``."""
    return f"{_cli(*args)} > {log} 2>&1 & {var}=$!; "


def _when_running(log) -> str:
    """Bash: wait until the robot's loop runs (its first commands came), then 2 s more."""
    return (
        f"for i in $(seq 600); do grep -q 'running at real time' {log} && sleep 2 && break; "
        "sleep 0.1; done; "
    )


def _robot(out, duration):
    return ("robot", SCENARIO, "--lcm", repr(UDPM), "--duration", duration, "--out", out)


def _control(out, *extra):
    return ("control", SCENARIO, "--lcm", repr(UDPM), "--out", out, *extra)


@pytest.mark.slow
def test_two_processes_over_udpm_meet_the_task_bounds(tmp_path, netns):
    r, c = tmp_path / "robot", tmp_path / "control"
    d = TWO_PROCESS_S
    log = tmp_path / "session.lcmlog"
    out = _in_namespace(
        _bg("R", tmp_path / "r.log", *_robot(r, d), "--record", log)
        # the controller ends CONTROL_MARGIN_S before the robot: its last statuses may be lost
        # on a loaded machine, and the robot holds the last command for less than its expiry
        + f"{_cli(*_control(c, '--duration', d - CONTROL_MARGIN_S))} > {tmp_path}/c.log 2>&1; "
        "echo control=$?; wait $R; echo robot=$?"
    )
    codes = _codes(out)
    assert codes == {"control": "0", "robot": "0"}, (out, (tmp_path / "r.log").read_text())
    robot = json.loads((r / "metrics.json").read_text())
    ref = evaluate(with_duration(load_scenario(SCENARIO), d))
    assert robot["status"] == "completed"
    err = robot["object_position_error_final_m"] - ref["object_position_error_final_m"]
    assert abs(err) < POSITION_TOL_M
    for q in ("q1", "q9"):
        got = robot["commanded_joint_errors_final_deg"][q]
        assert abs(got - ref["commanded_joint_errors_final_deg"][q]) < ANGLE_TOL_DEG
    assert abs(robot["interaction_force_final_N"] - ref["interaction_force_final_N"]) < FORCE_TOL_N
    assert (r / "lcm_timing.png").stat().st_size > 10_000  # the telemetry's histogram
    tel = robot["lcm"]
    assert tel["ticks"] == round(d / 0.001) and tel["status_to_command_latency_s"]["count"] > 0
    control = json.loads((c / "metrics.json").read_text())
    assert control["status"] == "completed" and control["lcm"]["ticks"] > 0
    # the robot's recording, replayed into the controller offline, gives the logged commands
    from drake_coop.runner.lcm_record import replay_controller

    replayed = replay_controller(load_scenario(SCENARIO), log)
    # the ticks the robot saw answered (a command lost on the bus is not in its record)
    assert 0 < replayed["ticks"] <= control["lcm"]["ticks"]
    assert replayed["commands_compared"] >= replayed["ticks"]
    assert replayed["max_abs_torque_difference_Nm"] <= REPLAY_TOL_NM


#: The humanoid's robot and two arm processes need about 1.1 ms of CPU per 1 ms tick here (2
#: cores; ~2 ms when the processes take turns on a core): the simulated robot runs at half
#: real time (``--realtime-rate``), see docs/guide/lcm.md.
HUMANOID_RATE = 0.5


@pytest.mark.slow
def test_each_arm_of_the_distributed_controller_in_its_own_process_meets_the_bounds(
    tmp_path, netns
):
    name = "szewczyk_humanoid_transport"
    sc = load_scenario(name)
    d = sc.simulation.duration
    robot_args = ("robot", name, "--lcm", repr(UDPM), "--out", tmp_path / "robot")
    script = _bg("R", tmp_path / "r.log", *robot_args, "--realtime-rate", HUMANOID_RATE)
    for k, arm in enumerate(("right", "left")):
        script += _bg(
            f"C{k}",
            tmp_path / f"{arm}.log",
            *("control", name, "--arm", arm, "--lcm", repr(UDPM)),
            *("--out", tmp_path / arm, "--duration", d - CONTROL_MARGIN_S),
        )
    out = _in_namespace(
        script + "wait $C0; echo right=$?; wait $C1; echo left=$?; wait $R; echo robot=$?"
    )
    assert _codes(out) == {"right": "0", "left": "0", "robot": "0"}, out
    robot = json.loads((tmp_path / "robot" / "metrics.json").read_text())
    assert robot["status"] == "completed" and robot["lcm"]["ticks"] == round(d / 0.001)
    # the scenario's own bounds (Szewczyk Sec. 5.3: 1 mm, 0.03 rad, 1 N), over the whole path
    criteria = robot["criteria"]
    assert set(criteria) == {
        "object_position_error_max_m",
        "object_orientation_error_max_rad",
        "internal_force_error_max_N",
    }
    assert all(c["passed"] for c in criteria.values()), criteria
    for arm in ("right", "left"):
        control = json.loads((tmp_path / arm / "metrics.json").read_text())
        assert control["status"] == "completed" and control["lcm"]["arms"] == [arm]


@pytest.mark.slow
def test_killing_the_controller_brakes_the_robot_and_killing_the_robot_stops_the_controller(
    tmp_path, netns
):
    r, c = tmp_path / "robot", tmp_path / "control"
    out = _in_namespace(
        _bg("R", tmp_path / "r.log", *_robot(r, 30))
        + _bg("C", tmp_path / "c.log", *_control(c))
        + _when_running(tmp_path / "r.log")
        + "kill -9 $C; wait $R; echo robot=$?; wait $C; echo control=$?"
    )
    assert _codes(out)["robot"] == "3", out
    robot = json.loads((r / "metrics.json").read_text())
    stop = robot["stop"]
    assert robot["status"] == "safety_stop" and stop["quantity"] == "command_age_s"
    assert "brake latched" in stop["message"]
    # it braked within command_expire plus one status period of the last command
    assert stop["value"] <= stop["bound"] + 0.001 + 1e-9
    # and the other way round: the robot dies, the controller stops within its bound
    r2, c2 = tmp_path / "robot2", tmp_path / "control2"
    out = _in_namespace(
        _bg("R", tmp_path / "r2.log", *_robot(r2, 30))
        + _bg("C", tmp_path / "c2.log", *_control(c2))
        + _when_running(tmp_path / "r2.log")
        + "kill -9 $R; wait $C; echo control=$?; wait $R; echo robot=$?"
    )
    assert _codes(out)["control"] == "3", out
    control = json.loads((c2 / "metrics.json").read_text())
    assert control["stop"]["quantity"] == "status_age_s"
    log = (tmp_path / "c2.log").read_text()
    assert len([ln for ln in log.splitlines() if ln.startswith("drake-coop:")]) == 1
    assert "Traceback" not in log


@pytest.mark.slow
def test_a_bus_without_a_route_is_refused_before_the_loop(tmp_path, netns):
    proc = subprocess.run(
        ["unshare", "-n", "bash", "-c", _cli(*_control(tmp_path / "c"))],
        capture_output=True,
        text=True,
        timeout=SCRIPT_TIMEOUT_S,
    )
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("drake-coop:")]
    assert len(lines) == 1 and "no route to the multicast group" in lines[0]
