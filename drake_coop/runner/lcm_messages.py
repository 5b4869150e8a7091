"""The LCM messages between a robot and its controller, in Drake's driver conventions.

Channels (one robot = the scenario's world): per arm ``<ARM>_STATUS`` (``drake.lcmt_iiwa_status``
with the arm's joint count, as Drake's iiwa driver and ``SimIiwaDriver`` publish it) and
``<ARM>_COMMAND`` (``drake.lcmt_iiwa_command``, torque mode: ``joint_torque`` is the torque
[N·m], ``joint_position`` the measured position echoed back); per contact ``<CONTACT>_FT``
(``drake.lcmt_force_torque``: the contact's force [N] and torque [N·m] on the object, world
frame; zero torque for a point contact). ``<ARM>`` and ``<CONTACT>`` are the world's arm and
contact names in upper case. As in Drake's iiwa driver, the status's measured and commanded
torques are reported negated (the driver's sign convention); the command's torque is Drake's.

Every decoded message is checked: its joint count against the arm's, every value finite, and
the caller checks that ``utime`` does not go backwards; a bad one raises
:class:`MessageError` naming the channel, the expectation and what arrived, and nothing is
done with it.
"""

from __future__ import annotations

import numpy as np

from drake_coop.errors import ConfigError, SafetyStop

__all__ = [
    "MessageError",
    "channels",
    "decode_command",
    "decode_ft",
    "decode_status",
    "encode_command",
    "encode_ft",
    "encode_status",
]


class MessageError(SafetyStop):
    """A malformed LCM message (wrong size, a non-finite value, utime going backwards)."""

    status = "safety_stop"


def channels(handles) -> dict:
    """{"status": {arm: channel}, "command": {arm: channel}, "ft": [channel per contact]} of a
    world; raises ConfigError when two names give the same channel."""
    status = {arm: f"{arm.upper()}_STATUS" for arm in handles.arms}
    command = {arm: f"{arm.upper()}_COMMAND" for arm in handles.arms}
    ft = [f"{c.name.upper()}_FT" for c in handles.contacts]
    out = {"status": status, "command": command, "ft": ft}
    names = [*status.values(), *command.values(), *ft]
    clash = sorted({n for n in names if names.count(n) > 1})
    if clash:
        raise ConfigError(
            f"world: the arm and contact names give the LCM channels {clash} twice; expected "
            "names distinct ignoring case"
        )
    return out


def _finite(channel, what, values, t=None):
    a = np.asarray(values, float)
    if not np.all(np.isfinite(a)):
        i = int(np.nonzero(~np.isfinite(a))[0][0])
        raise MessageError(
            f"{channel}: expected finite {what}, got {a[i]} at entry {i}",
            quantity="message",
            value=float(a[i]),
            time_s=t,
            where=channel,
        )
    return a


def encode_status(utime: int, q, v, tau_commanded, tau_measured) -> bytes:
    """An ``lcmt_iiwa_status`` of one arm (positions [rad], velocities [rad/s], torques [N·m]
    in Drake's sign, reported negated)."""
    from drake import lcmt_iiwa_status

    msg = lcmt_iiwa_status()
    msg.utime = int(utime)
    n = len(q)
    msg.num_joints = n
    msg.joint_position_measured = list(map(float, q))
    msg.joint_velocity_estimated = list(map(float, v))
    msg.joint_position_commanded = list(map(float, q))
    msg.joint_position_ipo = [0.0] * n
    msg.joint_torque_commanded = [-float(x) for x in tau_commanded]
    msg.joint_torque_measured = [-float(x) for x in tau_measured]
    msg.joint_torque_external = [0.0] * n
    return msg.encode()


def decode_status(data: bytes, n: int, channel: str):
    """(utime, q, v) of an arm's status with ``n`` joints (MessageError if malformed)."""
    from drake import lcmt_iiwa_status

    try:
        msg = lcmt_iiwa_status.decode(data)
    except (ValueError, OSError) as err:
        raise MessageError(f"{channel}: not an lcmt_iiwa_status ({err})", where=channel) from None
    if msg.num_joints != n:
        raise MessageError(
            f"{channel}: expected {n} joints, got num_joints {msg.num_joints}",
            quantity="message",
            value=float(msg.num_joints),
            where=channel,
        )
    t = msg.utime * 1e-6
    q = _finite(channel, "joint positions", msg.joint_position_measured, t)
    v = _finite(channel, "joint velocities", msg.joint_velocity_estimated, t)
    return int(msg.utime), q, v


def encode_command(utime: int, q, tau) -> bytes:
    """An ``lcmt_iiwa_command`` in torque mode (``joint_torque`` [N·m], Drake's sign)."""
    from drake import lcmt_iiwa_command

    msg = lcmt_iiwa_command()
    msg.utime = int(utime)
    msg.num_joints = len(q)
    msg.joint_position = list(map(float, q))
    msg.num_torques = len(tau)
    msg.joint_torque = list(map(float, tau))
    return msg.encode()


def decode_command(data: bytes, n: int, channel: str):
    """(utime, torques) of an arm's command with ``n`` joints (MessageError if malformed)."""
    from drake import lcmt_iiwa_command

    try:
        msg = lcmt_iiwa_command.decode(data)
    except (ValueError, OSError) as err:
        raise MessageError(f"{channel}: not an lcmt_iiwa_command ({err})", where=channel) from None
    if msg.num_torques != n:
        raise MessageError(
            f"{channel}: expected {n} torques (torque mode), got num_torques {msg.num_torques}",
            quantity="message",
            value=float(msg.num_torques),
            where=channel,
        )
    tau = _finite(channel, "joint torques", msg.joint_torque, msg.utime * 1e-6)
    return int(msg.utime), tau


def encode_ft(utime: int, wrench) -> bytes:
    """An ``lcmt_force_torque`` of one contact: (f [N], τ [N·m]) (τ zero for a point
    contact's 3 entries)."""
    from drake import lcmt_force_torque

    w = np.zeros(6)
    w[: len(wrench)] = wrench
    msg = lcmt_force_torque()
    msg.timestamp = int(utime)
    msg.fx, msg.fy, msg.fz, msg.tx, msg.ty, msg.tz = map(float, w)
    return msg.encode()


def decode_ft(data: bytes, dim: int, channel: str):
    """(utime, the contact's ``dim`` force entries) of an ``lcmt_force_torque``."""
    from drake import lcmt_force_torque

    try:
        msg = lcmt_force_torque.decode(data)
    except (ValueError, OSError) as err:
        raise MessageError(f"{channel}: not an lcmt_force_torque ({err})", where=channel) from None
    w = [msg.fx, msg.fy, msg.fz, msg.tx, msg.ty, msg.tz][:dim]
    return int(msg.timestamp), _finite(channel, "forces", w, msg.timestamp * 1e-6)
