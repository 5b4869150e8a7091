"""A scenario over LCM: the robot side as a driver, the controller side as its client
(``drake-coop robot``, ``drake-coop control``, ``drake-coop run --lcm URL``).

Drake's hardware-sim convention (``examples/hardware_sim``, ``manipulation/kuka_iiwa``): the
robot (simulated here, or a real driver) only publishes status and listens for commands; the
controller talks LCM to it and only the LCM URL changes. Messages and channels:
:mod:`drake_coop.runner.lcm_messages`; the two diagrams: :mod:`drake_coop.runner.split`.

* :class:`RobotDriver` publishes every arm's status and every contact's force/torque at each
  control period, waits for the commands of that period (until the period's wall deadline in
  real time; in lockstep until they come), applies the newest, and steps the plant one period.
  The watchdog: when an arm's newest command is older than ``command_expire`` (default 50 ms,
  the iiwa driver's), it latches the brake (:class:`~drake_coop.systems.safe_brake.SafeBrake`),
  holds it for :data:`BRAKE_HOLD_S`, records the stop (``command_expired``) and ends.
* :class:`ControllerNode` ticks the controller once per complete status (every arm's status
  and every contact's force of one ``utime``) and publishes the commands with that ``utime``.
  It stops on a malformed message (by channel, nothing published from it), on ``utime`` going
  backwards, and when no status has come for ``status_timeout`` (default 0.1 s of wall time).
* Telemetry on both sides: the loop period, the status→command latency (wall time from a
  status to its command), missed ticks; p50/p99/max in metrics.json.

Over ``memq://`` (one process) both run in lockstep: the run is the in-process run, number for
number (:func:`run_over_lcm`).
"""

from __future__ import annotations

import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_coop.errors import ConfigError, SafetyStop
from drake_coop.runner.command_limits import CommandLimits
from drake_coop.runner.lcm_messages import (
    MessageError,
    arm_drivers,
    channels,
    decode_ft,
    encode_ft,
)
from drake_coop.runner.simulate import configure_integrator, safety_status, signals
from drake_coop.runner.split import MODE_BRAKE, build_controller_side, build_robot_side

__all__ = ["ControllerNode", "RobotDriver", "open_lcm", "run_over_lcm", "summary"]

#: Drake's iiwa driver expires commands after this long [s] (``--command_expire``).
COMMAND_EXPIRE_S = 0.05
#: The controller stops when no status came for this long [s of wall time].
STATUS_TIMEOUT_S = 0.1
#: Either side waits this long for its peer's first message [s of wall time] (start-up).
START_TIMEOUT_S = 60.0
#: Until every arm's first command came, the robot publishes its start status this often [s]:
#: well inside the controllers' status timeout, so an arm's process that answered first does
#: not time out while another one is still starting (measured with one process per arm: at
#: 0.1 s, the status timeout itself, the first process stopped after 103 ms).
START_REPUBLISH_S = 0.02
#: After a command expired the robot holds the brake this long [s] before it ends.
BRAKE_HOLD_S = 0.1


class CommandExpired(SafetyStop):
    """The robot's newest command is older than ``command_expire``: the brake is latched."""


class StatusTimeout(SafetyStop):
    """The controller received no status for its bound."""


def open_lcm(url: str):
    """A DrakeLcm on ``url`` (``memq://``, ``udpm://239.255.76.67:7667?ttl=0``, ...), or
    ConfigError naming ``--lcm`` when it cannot be opened (no multicast route, a bad URL)."""
    from pydrake.lcm import DrakeLcm

    if not isinstance(url, str) or "://" not in url:
        raise ConfigError(f"--lcm: expected an LCM URL such as memq:// or udpm://..., got {url!r}")
    if url.startswith("udpm://"):
        _check_route(url)
    try:
        return DrakeLcm(url)
    except RuntimeError as err:
        text = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise ConfigError(
            f"--lcm {url}: LCM could not open it ({text}); udpm needs a multicast route (ip "
            "route add 224.0.0.0/4 dev lo)"
        ) from None


def _check_route(url: str) -> None:
    """LCM's udpm only prints a warning when the multicast group has no route (and then
    neither sends nor receives): refuse it here, by connecting a UDP socket to the group."""
    import socket
    from urllib.parse import urlsplit

    try:
        parts = urlsplit(url)
        host, port = parts.hostname or "239.255.76.67", parts.port or 7667
    except ValueError as err:
        raise ConfigError(f"--lcm {url}: not a udpm URL ({err})") from None
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.connect((host, port))
    except OSError as err:
        raise ConfigError(
            f"--lcm {url}: no route to the multicast group {host} ({err.strerror}); on one "
            "machine: ip link set lo up; ip route add 224.0.0.0/4 dev lo"
        ) from None
    finally:
        sock.close()


def summary(samples) -> dict:
    """{p50, p99, max, count} of a list of durations [s] (None entries when empty)."""
    a = np.asarray(samples, float)
    if a.size == 0:
        return {"p50": None, "p99": None, "max": None, "count": 0}
    return {
        "p50": float(np.percentile(a, 50)),
        "p99": float(np.percentile(a, 99)),
        "max": float(a.max()),
        "count": int(a.size),
    }


def _utime(t: float) -> int:
    return int(round(t * 1e6))


class RobotDriver:
    """The robot side on LCM (module docstring).

    Args:
        scenario: the scenario (its world, faults, disturbance, guard).
        lcm: a DrakeLcm.
        command_expire: the watchdog's bound [s].
        realtime: pace the plant at ``realtime_rate`` and wait for a command at most until
            the period's wall deadline (0.9 of the period's wall duration); False: lockstep
            (wait for each command; memq).
        realtime_rate: simulated seconds per wall second when ``realtime`` (1: real time; a
            smaller rate gives the controllers more wall time per tick on a machine that
            cannot run every process at 1 kHz; Drake's hardware_sim has the same knob).
        setup: the controller's ControllerSetup (default: from a controller side built here).
    """

    def __init__(
        self,
        scenario,
        lcm,
        *,
        command_expire=COMMAND_EXPIRE_S,
        realtime=True,
        setup=None,
        realtime_rate=1.0,
    ):
        if not (math.isfinite(command_expire) and command_expire > 0.0):
            raise ConfigError(f"--command-expire: expected a time > 0 [s], got {command_expire}")
        if not (isinstance(realtime_rate, (int, float)) and 0.0 < realtime_rate < math.inf):
            raise ConfigError(
                f"--realtime-rate: expected a rate > 0 (1: real time), got {realtime_rate!r}"
            )
        self.rate = float(realtime_rate)
        self.scenario, self.lcm = scenario, lcm
        self.side = side = build_robot_side(scenario, setup)
        h = side.handles
        self.channels = channels(h)
        self.drivers = arm_drivers(h)
        self.expire, self.realtime = float(command_expire), bool(realtime)
        self.dt = scenario.controller.control_period
        self.sim = Simulator(side.diagram)
        configure_integrator(self.sim, scenario.simulation)
        self.ctx = self.sim.get_mutable_context()
        self._command = side.diagram.GetInputPort("command")
        self._tau = np.zeros(h.num_arm_dofs)
        self._command.FixValue(self.ctx, self._tau)
        self.sim.set_monitor(lambda root: safety_status(side.safety, root))
        self.sim.Initialize()
        self._plant_ctx = h.plant.GetMyContextFromRoot(self.ctx)
        f = side.measured_forces
        self._forces, self._forces_ctx = f, f.get_system().GetMyContextFromRoot(self.ctx)
        self._slices = dict(h.arms)
        self._newest: dict = {arm: None for arm in h.arms}  # (utime, tau)
        self._dims = [c.dim for c in h.contacts]
        self.stop: SafetyStop | None = None
        self.latency, self.period, self.missed = [], [], 0
        self.busy: list[float] = []  # per tick: publish, apply and step [s of wall time]
        self.overruns = 0
        self._sent_wall = None
        self._last_publish = None
        self.recorder = None  # a Recorder of what it publishes and receives
        self.ticks = 0  # statuses published as new ticks
        for arm, channel in self.channels["command"].items():
            lcm.Subscribe(
                channel, lambda data, arm=arm, channel=channel: self._on(arm, channel, data)
            )

    @property
    def time(self) -> float:
        """The simulated time [s]."""
        return self.ctx.get_time()

    def _on(self, arm, channel, data):
        if self.recorder is not None:
            self.recorder.write(channel, data)
        n = self._slices[arm].stop - self._slices[arm].start
        try:
            utime, tau = self.drivers[arm].decode_command(data, n, channel)
            prev = self._newest[arm]
            if prev is not None and utime < prev[0]:
                raise MessageError(
                    f"{channel}: utime went backwards ({utime} after {prev[0]})", where=channel
                )
        except MessageError as err:
            err.time_s = self.time
            self.stop = self.stop or err
            return
        self._newest[arm] = (utime, tau)
        if utime == _utime(self.time) and self._sent_wall is not None:
            if all(v is not None and v[0] == utime for v in self._newest.values()):
                self.latency.append(time.perf_counter() - self._sent_wall)

    def publish(self, timing: bool = True) -> None:
        """Publishes every arm's status and every contact's force/torque at the current time
        (``timing``: a new tick, counted in the loop-period telemetry; False: a repeat)."""
        h, t = self.side.handles, self.time
        u = _utime(t)
        x = h.plant.GetPositionsAndVelocities(self._plant_ctx)
        nq = h.plant.num_positions()
        q, v = x[h.arm_position_indices], x[nq + h.arm_velocity_indices]
        tau_meas = h.plant.get_net_actuation_output_port().Eval(self._plant_ctx)
        out = [
            (
                self.channels["status"][arm],
                self.drivers[arm].encode_status(u, q[sl], v[sl], self._tau[sl], tau_meas[sl]),
            )
            for arm, sl in self._slices.items()
        ]
        f = self._forces.Eval(self._forces_ctx)
        offsets = np.cumsum([0, *self._dims])
        for i, channel in enumerate(self.channels["ft"]):
            out.append((channel, encode_ft(u, f[offsets[i] : offsets[i + 1]])))
        for channel, msg in out:
            self.lcm.Publish(channel, msg)
            if self.recorder is not None:
                self.recorder.write(channel, msg)
        now = time.perf_counter()
        if not timing:
            return
        self.ticks += 1
        if self._last_publish is not None:
            self.period.append(now - self._last_publish)
        self._last_publish = self._sent_wall = now

    def has_commands(self) -> bool:
        """Every arm's command of the current time has come."""
        u = _utime(self.time)
        return all(v is not None and v[0] == u for v in self._newest.values())

    def wait(self, deadline: float, republish: float | None = None) -> None:
        """Handles LCM until this period's commands came, a message was bad or ``deadline``
        (perf_counter) passed; with ``republish`` [s], publishes the status again that often
        (the start: a controller that subscribed after the first status gets one)."""
        last = time.perf_counter()
        while not self.has_commands() and self.stop is None:
            now = time.perf_counter()
            left = deadline - now
            if left <= 0.0:
                break
            if republish is not None and now - last >= republish:
                self.publish(timing=False)
                last = now
            self.lcm.HandleSubscriptions(max(0, min(int(left * 1000), 5)))

    def apply(self) -> bool:
        """Applies the newest commands, or latches the brake when one is older than
        ``command_expire`` (the stop is recorded); False once braked."""
        t = self.time
        if not self.has_commands():
            self.missed += 1
        for arm, newest in self._newest.items():
            age = math.inf if newest is None else t - newest[0] * 1e-6
            if age > self.expire + 1e-9:
                self._brake(arm, age)
                return False
            self._tau[self._slices[arm]] = newest[1]
        self._command.FixValue(self.ctx, self._tau)
        return True

    def _brake(self, arm, age):
        mode = self.side.brake_mode
        mode.get_mutable_source_value(mode.GetMyMutableContextFromRoot(self.ctx)).SetFromVector(
            [MODE_BRAKE]
        )
        t = self.time
        what = "no command" if math.isinf(age) else f"its newest command is {age * 1e3:.1f} ms old"
        self.stop = self.stop or CommandExpired(
            f"robot: arm {arm}: {what} (> command_expire {self.expire * 1e3:.0f} ms) at "
            f"t = {t:.4f} s: brake latched",
            quantity="command_age_s",
            value=None if math.isinf(age) else age,
            bound=self.expire,
            time_s=t,
            where=self.channels["command"][arm],
        )

    def step(self) -> None:
        """Advances the plant one control period."""
        self.sim.AdvanceTo(self.time + self.dt)
        stop = self.side.safety.stop()
        if stop is not None:
            self.stop = self.stop or stop

    def run(self, duration: float, on_start=None) -> None:
        """The driver loop for ``duration`` simulated seconds (module docstring);
        ``on_start()`` is called once the first commands came (the clock starts). In real time
        tick k starts at the wall time clock + k · period (period = control period /
        ``realtime_rate``), or at once when the robot is late (it then runs slower than real
        time until it catches up, as Drake's Simulator paces); its commands are awaited for
        0.9 of a period after its status went out. A tick that ends after the next tick's start
        is an overrun; its own work (publish, apply, step) is the ``loop_busy_s`` telemetry."""
        from drake_coop._interrupt import deferred, pending

        n = int(round(duration / self.dt))
        period = self.dt / self.rate
        clock = 0.0  # the wall time of tick 0: when every arm's first command came
        with deferred():
            for k in range(n):
                t_publish = time.perf_counter()
                self.publish()
                sent = time.perf_counter()
                first = k == 0
                if first:
                    deadline = sent + START_TIMEOUT_S
                else:
                    deadline = sent + (0.9 * period if self.realtime else self.expire)
                self.wait(deadline, START_REPUBLISH_S if first else None)
                if first:
                    clock = time.perf_counter()
                    self._last_publish = None  # the start handshake is not a loop period
                    if on_start is not None and self.has_commands():
                        on_start()
                if self.stop is not None or pending() is not None:
                    break
                t_work = time.perf_counter()
                if not self.apply():
                    if self.realtime:
                        self.sim.set_target_realtime_rate(self.rate)
                    self.sim.AdvanceTo(self.time + BRAKE_HOLD_S)  # hold the brake, then end
                    break
                self.step()
                now = time.perf_counter()
                self.busy.append(sent - t_publish + now - t_work)
                if self.stop is not None:
                    break
                if self.realtime:
                    left = clock + (k + 1) * period - now
                    if left > 0.0:
                        time.sleep(left)
                    else:
                        self.overruns += 1

    def telemetry(self) -> dict:
        """metrics.json's ``lcm`` block of the robot side."""
        return {
            "side": "robot",
            "command_expire_s": self.expire,
            "realtime_rate": self.rate if self.realtime else None,
            "loop_period_s": summary(self.period),
            "loop_busy_s": summary(self.busy),
            "overruns": self.overruns,
            "status_to_command_latency_s": summary(self.latency),
            "missed_ticks": self.missed,
            "ticks": self.ticks,
        }


class ControllerNode:
    """The controller side on LCM (module docstring); ``arm``: one arm's controller of a
    distributed controller (``drake-coop control --arm``): it reads only that arm's status and
    its contact's force/torque and publishes only that arm's command."""

    def __init__(self, scenario, lcm, *, status_timeout=STATUS_TIMEOUT_S, arm=None):
        if not (math.isfinite(status_timeout) and status_timeout > 0.0):
            raise ConfigError(f"--status-timeout: expected a time > 0 [s], got {status_timeout}")
        self.scenario, self.lcm, self.timeout = scenario, lcm, float(status_timeout)
        self.side = build_controller_side(scenario, arm)
        h = self.side.handles
        arms = self.side.arms
        every = channels(h)
        self.drivers = arm_drivers(h)
        contacts = [i for i, c in enumerate(h.contacts) if c.name in arms]
        self.channels = {
            "status": {a: every["status"][a] for a in arms},
            "command": {a: every["command"][a] for a in arms},
            "ft": [every["ft"][i] for i in contacts],
        }
        # this side's arms' joints, in the order its tick takes and returns them
        sizes = [h.arms[a].stop - h.arms[a].start for a in arms]
        starts = np.cumsum([0, *sizes])
        self._slices = {a: slice(int(starts[k]), int(starts[k + 1])) for k, a in enumerate(arms)}
        self._dims = [h.contacts[i].dim for i in contacts]
        self.limits = CommandLimits(
            h, self.side.tick.rows, scenario.safety, scenario.controller.control_period
        )
        self._status: dict = {}  # utime -> {arm: (q, v)}
        self._ft: dict = {}  # utime -> {i: f}
        self._last_utime = -1
        self._sent = None  # the last tick's commands {channel: bytes}
        self._resend = False
        self.stop: SafetyStop | None = None
        self.ticks = 0
        self.compute, self.period = [], []
        self._last_tick_wall = None
        self.last_status_wall = None
        self.time = 0.0
        for arm, channel in self.channels["status"].items():
            lcm.Subscribe(
                channel, lambda data, arm=arm, channel=channel: self._on_status(arm, channel, data)
            )
        for i, channel in enumerate(self.channels["ft"]):
            lcm.Subscribe(channel, lambda data, i=i, channel=channel: self._on_ft(i, channel, data))

    def _bad(self, err: MessageError):
        err.time_s = self.time
        self.stop = self.stop or err

    def _check_utime(self, utime, channel):
        if utime == self._last_utime and self._sent is not None:
            self._resend = True  # the status of the last tick again (its command was lost)
            return
        if utime <= self._last_utime:
            raise MessageError(
                f"{channel}: utime went backwards or repeated ({utime} after {self._last_utime})",
                where=channel,
            )

    def _on_status(self, arm, channel, data):
        if self.stop is not None:
            return
        n = self._slices[arm].stop - self._slices[arm].start
        try:
            utime, q, v = self.drivers[arm].decode_status(data, n, channel)
            self._check_utime(utime, channel)
        except MessageError as err:
            return self._bad(err)
        if self._resend:  # idempotent: the same commands again, no new tick
            self._resend = False
            for ch, msg in self._sent.items():
                self.lcm.Publish(ch, msg)
            self.last_status_wall = time.perf_counter()
            return
        self.last_status_wall = time.perf_counter()
        self._status.setdefault(utime, {})[arm] = (q, v)
        self._maybe_tick(utime)

    def _on_ft(self, i, channel, data):
        if self.stop is not None:
            return
        try:
            utime, f = decode_ft(data, self._dims[i], channel)
            self._check_utime(utime, channel)
        except MessageError as err:
            return self._bad(err)
        if self._resend or utime == self._last_utime:
            self._resend = False
            return
        self._ft.setdefault(utime, {})[i] = f
        self._maybe_tick(utime)

    def _maybe_tick(self, utime):
        st, ft = self._status.get(utime, {}), self._ft.get(utime, {})
        if len(st) < len(self._slices) or len(ft) < len(self._dims):
            return
        del self._status[utime], self._ft[utime]
        for d in (self._status, self._ft):  # anything older is a missed tick: dropped
            for u in [u for u in d if u < utime]:
                del d[u]
        arms = list(self._slices)
        q = np.concatenate([st[a][0] for a in arms])
        v = np.concatenate([st[a][1] for a in arms])
        f = np.concatenate([ft[i] for i in range(len(self._dims))])
        start = time.perf_counter()
        self.time = utime * 1e-6
        try:
            self.limits.check_positions(self.time, q, ", ".join(self.channels["status"].values()))
        except SafetyStop as err:
            self.stop = self.stop or err
            return  # nothing is published from it
        tau = self.side.tick.tick(self.time, q, v, f)
        if self.side.tick.stop is not None:
            self.stop = self.stop or self.side.tick.stop
            return  # nothing is published from a stopped controller
        tau = self.limits.limit_rate(tau)
        self._sent = {}
        for arm in arms:
            sl = self._slices[arm]
            msg = self.drivers[arm].encode_command(utime, q[sl], tau[sl])
            self._sent[self.channels["command"][arm]] = msg
            self.lcm.Publish(self.channels["command"][arm], msg)
        now = time.perf_counter()
        self.compute.append(now - start)
        if self._last_tick_wall is not None:
            self.period.append(start - self._last_tick_wall)
        self._last_tick_wall = start
        self._last_utime = utime
        self.ticks += 1

    def run(self, duration: float | None = None) -> None:
        """Ticks on every status until ``duration`` of status time, a stop, a signal, or no
        status for ``status_timeout`` (then :class:`StatusTimeout`)."""
        from drake_coop._interrupt import deferred, pending

        start = time.perf_counter()
        with deferred():
            while self.stop is None and pending() is None:
                self.lcm.HandleSubscriptions(5)
                now = time.perf_counter()
                dt = self.scenario.controller.control_period
                if duration is not None and self.ticks and self.time >= duration - dt - 1e-9:
                    break  # the robot's last status of a run of ``duration`` is at T - dt
                if self.last_status_wall is None:
                    if now - start > START_TIMEOUT_S:
                        self._timeout(now - start)
                elif now - self.last_status_wall > self.timeout:
                    self._timeout(now - self.last_status_wall)

    def _timeout(self, age):
        channels_ = ", ".join(self.channels["status"].values())
        self.stop = StatusTimeout(
            f"controller: no status on {channels_} for {age * 1e3:.0f} ms (> status_timeout "
            f"{self.timeout * 1e3:.0f} ms) after t = {self.time:.4f} s",
            quantity="status_age_s",
            value=age,
            bound=self.timeout,
            time_s=self.time,
            where=channels_,
        )

    def telemetry(self) -> dict:
        """metrics.json's ``lcm`` block of the controller side."""
        return {
            "side": "controller",
            "arms": list(self.side.arms),
            "consistency_monitor": self.side.safety.monitor is not None,
            "status_timeout_s": self.timeout,
            "ticks": self.ticks,
            "torque_rate_max_Nm_per_s": self.limits.rate,
            "torque_rate_limited_ticks": self.limits.limited_ticks,
            "joint_limit_margin_deg": math.degrees(self.limits.margin),
            "tick_compute_s": summary(self.compute),
            "loop_period_s": summary(self.period),
        }


def run_over_lcm(
    scenario,
    url: str = "memq://",
    duration: float | None = None,
    record=None,
    *,
    per_arm: bool = False,
):
    """Both sides in this process over ``url`` in lockstep (the robot waits for each command),
    every message recorded into the LCM log ``record`` when given; ``per_arm``: one
    controller node per arm (what ``drake-coop control --arm`` runs in each arm's process).
    Returns (robot side, signals, stop or None, {"lcm": telemetry of both sides})."""
    lcm = open_lcm(url)
    if per_arm:  # the robot's guard and metrics read the whole controller's setup
        full = build_controller_side(scenario)
        setup = full.setup
        nodes = [ControllerNode(scenario, lcm, arm=a) for a in full.arms]
    else:
        nodes = [ControllerNode(scenario, lcm)]
        setup = nodes[0].side.setup
    robot = RobotDriver(scenario, lcm, realtime=False, setup=setup)
    recorder = _recorder(robot, record)
    T = scenario.simulation.duration if duration is None else float(duration)
    n = int(round(T / robot.dt))
    start = time.perf_counter()

    def node_stop():
        return next((nd.stop for nd in nodes if nd.stop is not None), None)

    for _ in range(n):
        robot.publish()
        for _ in range(100):  # memq delivers within HandleSubscriptions: status, then command
            if robot.has_commands() or robot.stop or node_stop():
                break
            lcm.HandleSubscriptions(0)
        if node_stop() is not None or robot.stop is not None:
            break
        if not robot.apply():
            break
        robot.step()
        if robot.stop is not None:
            break
    wall = time.perf_counter() - start
    _close(lcm, recorder)
    sig = signals(robot.side, robot.ctx)
    sig["wall_time_s"], sig["sim_time_s"] = wall, robot.time
    sig["real_time_factor"] = robot.time / wall if wall > 0 else float("inf")
    stop = robot.stop or node_stop()
    tele = [nd.telemetry() for nd in nodes]
    return (
        robot.side,
        sig,
        stop,
        {
            "lcm": {
                "url": url,
                "robot": robot.telemetry(),
                "controller": tele if per_arm else tele[0],
            }
        },
    )


def _recorder(robot, path):
    """Gives ``robot`` a :class:`~drake_coop.runner.lcm_record.Recorder` into ``path`` (None:
    no recording); returns it."""
    if path is None:
        return None
    from drake_coop.runner.lcm_record import Recorder

    robot.recorder = Recorder(path)
    return robot.recorder


def _close(lcm, recorder) -> None:
    """Takes in the commands still on the bus, then closes the recording."""
    if recorder is not None:
        for _ in range(5):
            lcm.HandleSubscriptions(1)
        recorder.close()


def _interrupted(side) -> None:
    """A SIGINT/SIGTERM that ended a side's loop is its stop (status "interrupted")."""
    from drake_coop._interrupt import pending

    signal_ = pending()
    if signal_ is not None and side.stop is None:
        signal_.time_s = side.time
        side.stop = signal_


def _write(out_dir, writer) -> dict:
    """Writes a side's folder through :mod:`drake_coop.runner.output` (``writer(tmp)`` returns
    the metrics); the folder is replaced whole."""
    from drake_coop.runner.output import check_output, commit_output, discard_output, prepare_output

    check_output(out_dir)
    tmp = prepare_output(out_dir)
    try:
        result = writer(tmp)
        commit_output(tmp, out_dir)
    finally:
        discard_output(tmp)
    return result


def _robot_outputs(side, sig, stop, extra, out_dir, robot=None) -> dict:
    from drake_coop.runner.report import write_run

    def writer(tmp):
        if robot is not None and robot.period:
            from drake_coop import plots

            plots.timing(
                tmp / "lcm_timing.png",
                {"loop period": robot.period, "status to command": robot.latency},
                bound_s=robot.dt,
                title=f"{side.scenario.name}: the robot's loop over LCM",
            )
        try:
            return write_run(side, sig, stop, tmp, out_dir, None, extra)
        except SafetyStop as err:
            return err.result

    return _write(out_dir, writer)


def robot_session(
    scenario,
    url,
    out_dir,
    *,
    duration=None,
    command_expire=COMMAND_EXPIRE_S,
    on_start=None,
    record=None,
    realtime_rate=1.0,
) -> dict:
    """``drake-coop robot``: the robot side at real time (or ``realtime_rate``) on ``url`` for
    the scenario's duration (or ``duration``); writes its run folder (metrics.json with status,
    stop and the ``lcm`` block, signals.npz, plots) and returns the metrics."""
    lcm = open_lcm(url)
    robot = RobotDriver(
        scenario, lcm, command_expire=command_expire, realtime=True, realtime_rate=realtime_rate
    )
    recorder = _recorder(robot, record)
    T = scenario.simulation.duration if duration is None else float(duration)
    start = time.perf_counter()
    robot.run(T, on_start)
    _interrupted(robot)
    _close(lcm, recorder)
    wall = time.perf_counter() - start
    sig = signals(robot.side, robot.ctx)
    sig["wall_time_s"], sig["sim_time_s"] = wall, robot.time
    sig["real_time_factor"] = robot.time / wall if wall > 0 else float("inf")
    return _robot_outputs(
        robot.side, sig, robot.stop, {"lcm": {"url": url, **robot.telemetry()}}, out_dir, robot
    )


def control_session(
    scenario, url, out_dir, *, duration=None, status_timeout=STATUS_TIMEOUT_S, arm=None
) -> dict:
    """``drake-coop control``: the controller side on ``url`` until ``duration`` of status
    time, a stop or a status timeout; writes metrics.json (status, stop, the ``lcm`` block)
    and returns it."""
    import json

    from drake_coop.runner.report import _json_safe

    lcm = open_lcm(url)
    node = ControllerNode(scenario, lcm, status_timeout=status_timeout, arm=arm)
    node.run(duration)
    _interrupted(node)
    stop = node.stop
    result = {
        "scenario": scenario.name,
        "status": "completed" if stop is None else stop.status,
        "stop": stop.record() if stop is not None else None,
        "sim_time_s": node.time,
        "lcm": {"url": url, **node.telemetry()},
    }

    def writer(tmp):
        (tmp / "metrics.json").write_text(json.dumps(_json_safe(result), indent=2))
        return result

    _write(out_dir, writer)
    return result


def memq_run(scenario, out_dir, *, url="memq://", duration=None, record=None) -> dict:
    """``drake-coop run --lcm memq://``: both sides in this process (:func:`run_over_lcm`);
    writes the run folder and returns the metrics."""
    side, sig, stop, extra = run_over_lcm(scenario, url, duration, record)
    return _robot_outputs(side, sig, stop, extra, out_dir)
