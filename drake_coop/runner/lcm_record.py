"""Recorded LCM sessions: every message of a session in an LCM log file (``--record FILE``),
and the controller replayed offline from a log's status messages.

:class:`Recorder` writes the messages the robot side publishes (status, force/torque) and every
command it receives, as they go out and come in, into an ``lcm.EventLog`` (the LCM project's
log format, what ``lcm-logger`` writes and ``lcm-logplayer`` plays back), stamped with the
wall-clock time in microseconds: the session as the robot saw it. (A subscription to all
channels on udpm lost most messages in this version's DrakeLcm under load, measured: 3 of 600
commands in a lockstep run; the driver's own record is complete.)

:func:`replay_controller` reads a log, feeds every complete status (each arm's status and
each contact's force of one ``utime``, in order) to a fresh controller side's tick, and
compares the torques with the commands logged for that ``utime``: a controller replayed from
its own recording gives its commands again (floating-point identical operations).
"""

from __future__ import annotations

import time

import numpy as np

from drake_coop.errors import ConfigError
from drake_coop.runner.lcm_messages import arm_drivers, channels, decode_ft

__all__ = ["Recorder", "replay_controller"]


class Recorder:
    """Writes messages into the LCM log ``path`` (replaced): :meth:`write` each one, then
    :meth:`close`."""

    def __init__(self, path):
        import lcm as lcm_py

        try:
            self._log = lcm_py.EventLog(str(path), "w", overwrite=True)
        except (OSError, ValueError) as err:
            raise ConfigError(f"--record {path}: cannot write an LCM log there ({err})") from None
        self.path, self.count = path, 0

    def write(self, channel: str, data: bytes) -> None:
        """Appends one message (its channel and encoded bytes)."""
        if self._log is not None:
            self._log.write_event(int(time.time() * 1e6), channel, data)
            self.count += 1

    def close(self) -> None:
        """Closes the log."""
        if self._log is not None:
            self._log.close()
            self._log = None


def replay_controller(scenario, path) -> dict:
    """The controller replayed from the log ``path`` (module docstring). Returns {"ticks",
    "max_abs_torque_difference_Nm", "commands_compared"}; raises ConfigError when the log
    cannot be read or holds no status of this scenario's world."""
    import lcm as lcm_py

    from drake_coop.runner.split import build_controller_side

    side = build_controller_side(scenario)
    ch = channels(side.handles)
    drivers = arm_drivers(side.handles)
    arms = list(side.handles.arms)
    slices = dict(side.handles.arms)
    dims = [c.dim for c in side.handles.contacts]
    status_of = {c: a for a, c in ch["status"].items()}
    command_of = {c: a for a, c in ch["command"].items()}
    ft_of = {c: i for i, c in enumerate(ch["ft"])}
    try:
        log = lcm_py.EventLog(str(path), "r")
    except (OSError, ValueError) as err:
        raise ConfigError(f"{path}: not a readable LCM log ({err})") from None
    status: dict = {}
    ft: dict = {}
    logged: dict = {}  # utime -> {arm: tau}
    order: list[int] = []
    for event in log:
        c, data = event.channel, event.data
        if c in status_of:
            arm = status_of[c]
            u, q, v = drivers[arm].decode_status(data, slices[arm].stop - slices[arm].start, c)
            if u not in status:
                order.append(u)
            status.setdefault(u, {})[arm] = (q, v)
        elif c in ft_of:
            u, f = decode_ft(data, dims[ft_of[c]], c)
            ft.setdefault(u, {})[ft_of[c]] = f
        elif c in command_of:
            arm = command_of[c]
            u, tau = drivers[arm].decode_command(data, slices[arm].stop - slices[arm].start, c)
            logged.setdefault(u, {})[arm] = tau
    log.close()
    if not order:
        raise ConfigError(f"{path}: no status of this world's arms ({list(status_of)})")
    worst, compared, ticks = 0.0, 0, 0
    for u in sorted(set(order) & set(logged)):  # the ticks the controller ran (it answered)
        st, fu = status.get(u, {}), ft.get(u, {})
        if len(st) < len(arms) or len(fu) < len(dims):
            continue  # incomplete in the log: not a tick to replay
        q = np.concatenate([st[a][0] for a in arms])
        v = np.concatenate([st[a][1] for a in arms])
        f = np.concatenate([fu[i] for i in range(len(dims))])
        tau = side.tick.tick(u * 1e-6, q, v, f)
        ticks += 1
        for arm, t_logged in logged.get(u, {}).items():
            worst = max(worst, float(np.max(np.abs(tau[slices[arm]] - t_logged))))
            compared += 1
    return {"ticks": ticks, "commands_compared": compared, "max_abs_torque_difference_Nm": worst}
