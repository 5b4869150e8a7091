"""The LCM messages between a robot and its controller, in Drake's driver conventions.

Channels (one robot = the scenario's world): per arm ``<ARM>_STATUS`` and ``<ARM>_COMMAND`` in
the message types of the arm's driver (the world file's ``arms[i].driver``, :data:`DRIVERS`);
per contact ``<CONTACT>_FT`` (``drake.lcmt_force_torque``: the contact's force [N] and torque
[N·m] on the object, world frame; zero torque for a point contact). ``<ARM>`` and
``<CONTACT>`` are the world's arm and contact names in upper case.

* ``iiwa`` (the default): ``drake.lcmt_iiwa_status`` with the arm's joint count, as Drake's
  iiwa driver and ``SimIiwaDriver`` publish it, and ``drake.lcmt_iiwa_command`` in torque
  mode (``joint_torque`` the torque [N·m], ``joint_position`` the measured position echoed
  back). As in Drake's iiwa driver, the status's measured and commanded torques are reported
  negated; the command's torque is Drake's sign.
* ``panda``: ``drake.lcmt_panda_status`` (``joint_position``, ``joint_velocity``,
  ``joint_torque`` measured and ``joint_torque_desired``, Drake's sign as its
  ``PandaStatusSender``; ``control_mode`` torque) and ``drake.lcmt_panda_command`` with
  ``control_mode_expected`` torque and only ``joint_torque``, as Drake's Franka driver takes
  it (it refuses a command whose expected mode is not its own).

Every decoded message is checked: its joint count against the arm's, every value finite, and
the caller checks that ``utime`` does not go backwards; a bad one raises
:class:`MessageError` naming the channel, the expectation and what arrived, and nothing is
done with it.
"""

from __future__ import annotations

import numpy as np

from drake_coop.errors import ConfigError, SafetyStop

__all__ = [
    "DRIVERS",
    "IiwaMessages",
    "MessageError",
    "PandaMessages",
    "arm_drivers",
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


def _count(channel, what, expected, got):
    if got != expected:
        raise MessageError(
            f"{channel}: expected {expected} {what}, got {got}",
            quantity="message",
            value=float(got),
            where=channel,
        )


class IiwaMessages:
    """An arm's status and command in Drake's iiwa driver types (module docstring)."""

    name = "iiwa"
    encode_status = staticmethod(encode_status)
    decode_status = staticmethod(decode_status)
    encode_command = staticmethod(encode_command)
    decode_command = staticmethod(decode_command)


class PandaMessages:
    """An arm's status and command in Drake's Franka Panda driver types, torque mode (module
    docstring)."""

    name = "panda"

    @staticmethod
    def encode_status(utime: int, q, v, tau_commanded, tau_measured) -> bytes:
        """An ``lcmt_panda_status`` (positions [rad], velocities [rad/s], torques [N·m])."""
        from drake import lcmt_panda_status

        msg = lcmt_panda_status()
        n = len(q)
        msg.utime = msg.robot_utime = int(utime)
        msg.num_joints = n
        msg.joint_position = list(map(float, q))
        msg.joint_position_desired = list(map(float, q))
        msg.joint_velocity = list(map(float, v))
        msg.joint_velocity_desired = [0.0] * n
        msg.joint_acceleration_desired = [0.0] * n
        msg.joint_torque = list(map(float, tau_measured))
        msg.joint_torque_desired = list(map(float, tau_commanded))
        msg.joint_torque_external = [0.0] * n
        msg.control_command_success_rate = 1.0
        msg.control_mode = lcmt_panda_status.CONTROL_MODE_TORQUE
        return msg.encode()

    @staticmethod
    def decode_status(data: bytes, n: int, channel: str):
        """(utime, q, v) of a Panda status with ``n`` joints in torque mode (MessageError)."""
        from drake import lcmt_panda_status

        try:
            msg = lcmt_panda_status.decode(data)
        except (ValueError, OSError) as err:
            raise MessageError(
                f"{channel}: not an lcmt_panda_status ({err})", where=channel
            ) from None
        _count(channel, "joints", n, msg.num_joints)
        if not msg.control_mode & lcmt_panda_status.CONTROL_MODE_TORQUE:
            raise MessageError(
                f"{channel}: expected the driver in torque mode (control_mode "
                f"{lcmt_panda_status.CONTROL_MODE_TORQUE}), got control_mode {msg.control_mode}",
                quantity="message",
                value=float(msg.control_mode),
                where=channel,
            )
        t = msg.utime * 1e-6
        q = _finite(channel, "joint positions", msg.joint_position, t)
        v = _finite(channel, "joint velocities", msg.joint_velocity, t)
        return int(msg.utime), q, v

    @staticmethod
    def encode_command(utime: int, q, tau) -> bytes:
        """An ``lcmt_panda_command`` in torque mode (``joint_torque`` [N·m], Drake's sign;
        ``q`` is not sent: the torque mode takes no positions)."""
        from drake import lcmt_panda_command, lcmt_panda_status

        msg = lcmt_panda_command()
        msg.utime = int(utime)
        msg.num_joint_position = msg.num_joint_velocity = 0
        msg.joint_position, msg.joint_velocity = [], []
        msg.num_joint_torque = len(tau)
        msg.joint_torque = list(map(float, tau))
        msg.control_mode_expected = lcmt_panda_status.CONTROL_MODE_TORQUE
        return msg.encode()

    @staticmethod
    def decode_command(data: bytes, n: int, channel: str):
        """(utime, torques) of a Panda torque command for ``n`` joints (MessageError)."""
        from drake import lcmt_panda_command, lcmt_panda_status

        try:
            msg = lcmt_panda_command.decode(data)
        except (ValueError, OSError) as err:
            raise MessageError(
                f"{channel}: not an lcmt_panda_command ({err})", where=channel
            ) from None
        torque = lcmt_panda_status.CONTROL_MODE_TORQUE
        if msg.control_mode_expected != torque:
            raise MessageError(
                f"{channel}: expected control_mode_expected {torque} (torque), got "
                f"{msg.control_mode_expected}",
                quantity="message",
                value=float(msg.control_mode_expected),
                where=channel,
            )
        _count(channel, "torques (torque mode)", n, msg.num_joint_torque)
        tau = _finite(channel, "joint torques", msg.joint_torque, msg.utime * 1e-6)
        return int(msg.utime), tau


#: The message types per ``arms[i].driver`` of a world file.
DRIVERS = {"iiwa": IiwaMessages, "panda": PandaMessages}


def arm_drivers(handles) -> dict:
    """{arm: its messages class (:data:`DRIVERS`)}: the world file's ``driver`` per arm; iiwa
    for a world built in code."""
    described = getattr(handles, "description", None)
    named = {a.name: a.driver for a in described.arms} if described is not None else {}
    return {arm: DRIVERS[named.get(arm, "iiwa")] for arm in handles.arms}
