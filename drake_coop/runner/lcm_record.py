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

:func:`view_log` shows a log in Meshcat (``drake-coop replay FILE SCENARIO``): the arms as
their status reported them, the object where the hands hold it, the force arrows of the
force/torque messages, as a recording in ``replay.html``.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from drake_coop.errors import ConfigError
from drake_coop.runner.lcm_messages import arm_drivers, channels, decode_ft

__all__ = [
    "Recorder",
    "SessionLog",
    "object_pose_from_grasps",
    "read_log",
    "replay_controller",
    "view_log",
]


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


class SessionLog(NamedTuple):
    """A recorded session read by :func:`read_log`: per ``utime`` [µs], in status order.

    Attributes:
        order: the status utimes, in the order they were logged.
        status: {utime: {arm: (q [rad], v [rad/s])}}.
        ft: {utime: {contact index: its force entries}}.
        commands: {utime: {arm: torques [N·m]}}.
    """

    order: list
    status: dict
    ft: dict
    commands: dict

    def complete(self, arms, contacts: int):
        """The utimes with every arm's status and every contact's force, in order."""
        return [
            u
            for u in self.order
            if len(self.status.get(u, {})) == len(arms) and len(self.ft.get(u, {})) == contacts
        ]


def read_log(handles, path) -> SessionLog:
    """Reads the LCM log ``path`` of a session of the world ``handles`` (its channels and
    message types, :mod:`drake_coop.runner.lcm_messages`); ConfigError when the log cannot be
    read or holds no status of this world; MessageError (by channel) for a malformed message."""
    import lcm as lcm_py

    ch = channels(handles)
    drivers = arm_drivers(handles)
    slices = dict(handles.arms)
    dims = [c.dim for c in handles.contacts]
    status_of = {c: a for a, c in ch["status"].items()}
    command_of = {c: a for a, c in ch["command"].items()}
    ft_of = {c: i for i, c in enumerate(ch["ft"])}
    try:
        log = lcm_py.EventLog(str(path), "r")
    except (OSError, ValueError) as err:
        raise ConfigError(f"{path}: not a readable LCM log ({err})") from None
    out = SessionLog([], {}, {}, {})
    try:
        for event in log:
            c, data = event.channel, event.data
            if c in status_of:
                arm = status_of[c]
                n = slices[arm].stop - slices[arm].start
                u, q, v = drivers[arm].decode_status(data, n, c)
                if u not in out.status:
                    out.order.append(u)
                out.status.setdefault(u, {})[arm] = (q, v)
            elif c in ft_of:
                u, f = decode_ft(data, dims[ft_of[c]], c)
                out.ft.setdefault(u, {})[ft_of[c]] = f
            elif c in command_of:
                arm = command_of[c]
                n = slices[arm].stop - slices[arm].start
                u, tau = drivers[arm].decode_command(data, n, c)
                out.commands.setdefault(u, {})[arm] = tau
    except (OSError, ValueError) as err:  # a truncated or corrupt log
        raise ConfigError(f"{path}: not a readable LCM log ({err})") from None
    finally:
        log.close()
    if not out.order:
        raise ConfigError(f"{path}: no status of this world's arms ({list(status_of)})")
    return out


def replay_controller(scenario, path) -> dict:
    """The controller replayed from the log ``path`` (module docstring). Returns {"ticks",
    "max_abs_torque_difference_Nm", "commands_compared"}; raises ConfigError when the log
    cannot be read or holds no status of this scenario's world."""
    from drake_coop.runner.command_limits import CommandLimits
    from drake_coop.runner.split import build_controller_side

    side = build_controller_side(scenario)
    h = side.handles
    limits = CommandLimits(h, side.tick.rows, scenario.safety, scenario.controller.control_period)
    arms, slices = list(h.arms), dict(h.arms)
    session = read_log(h, path)
    worst, compared, ticks = 0.0, 0, 0
    complete = session.complete(arms, len(h.contacts))
    for u in sorted(set(complete) & set(session.commands)):  # the ticks the controller ran
        st, fu = session.status[u], session.ft[u]
        q = np.concatenate([st[a][0] for a in arms])
        v = np.concatenate([st[a][1] for a in arms])
        f = np.concatenate([fu[i] for i in range(len(h.contacts))])
        tau = limits.limit_rate(side.tick.tick(u * 1e-6, q, v, f))  # as the node publishes
        ticks += 1
        for arm, t_logged in session.commands[u].items():
            worst = max(worst, float(np.max(np.abs(tau[slices[arm]] - t_logged))))
            compared += 1
    return {"ticks": ticks, "commands_compared": compared, "max_abs_torque_difference_Nm": worst}


#: The length of a hand frame's axes in the object-pose fit [m] (points at the axis tips make
#: the fit's rotation the hands').
AXIS_POINT_M = 0.1


def object_pose_from_grasps(handles, plant_context):
    """The object's pose the arms' kinematics give (Abdallah Sec. VI-A: the object is where
    the hands hold it): the rigid fit (:func:`~drake_coop.math.finger_contact.rigid_fit`) of
    each contact's object frame (its origin; a hand's axes too) onto the robot frame holding
    it, world frame; exact for a grasp at rest, within the grasp's deflection otherwise. With
    fewer than three distinct points (two point contacts) the object keeps its default
    orientation and the contacts' centroid gives its position. Returns a RigidTransform."""
    from pydrake.math import RigidTransform, RotationMatrix

    from drake_coop.errors import GeometryError
    from drake_coop.math.finger_contact import rigid_fit

    plant = handles.plant
    body_frame = handles.object_body.body_frame()
    P_B, P_W = [], []
    for c in handles.contacts:
        X_BF = c.object_frame.CalcPose(plant_context, body_frame)
        X_WR = c.robot_frame.CalcPoseInWorld(plant_context)
        offsets = [np.zeros(3)]
        if c.dim == 6:
            offsets += list(AXIS_POINT_M * np.eye(3))
        for d in offsets:
            P_B.append(X_BF.multiply(d))
            P_W.append(X_WR.multiply(d))
    P_B, P_W = np.array(P_B), np.array(P_W)
    try:
        p, R = rigid_fit(P_B, P_W)
        return RigidTransform(RotationMatrix(R), p)
    except GeometryError:
        X0 = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), handles.object_body)
        R0 = X0.rotation().matrix()
        return RigidTransform(X0.rotation(), P_W.mean(axis=0) - R0 @ P_B.mean(axis=0))


def view_log(scenario, path, out_dir, *, meshcat_port=None, frame_rate=None) -> dict:
    """A recorded session in Meshcat: the arms from the status messages, the object where the
    hands hold it (:func:`object_pose_from_grasps`; the object's pose is not on the bus) and
    each contact's force arrow from its ``<CONTACT>_FT`` message at the robot frame holding it,
    as a Meshcat recording written to ``out_dir/replay.html`` (open it in a browser, offline).
    ``out_dir`` follows the run folders' rules (:mod:`drake_coop.runner.output`: an empty
    folder or one drake-coop wrote, replaced whole; a folder of the user's files is refused).
    Returns {"frames", "duration_s", "html"}."""
    import pathlib

    from pydrake.systems.framework import DiagramBuilder

    from drake_coop import viz
    from drake_coop.plant.shorthands import add_world
    from drake_coop.runner.output import (
        check_output,
        commit_output,
        discard_output,
        prepare_output,
    )

    check_output(out_dir)
    builder = DiagramBuilder()
    h = add_world(builder, scenario)
    session = read_log(h, path)
    arms = list(h.arms)
    times = session.complete(arms, len(h.contacts))
    if not times:
        raise ConfigError(f"{path}: no complete status (every arm's status and force) to show")
    meshcat = viz.start_meshcat(meshcat_port)
    viz.set_scene(meshcat, h)
    rate = float(frame_rate or scenario.visualization.frame_rate)
    viz.add_visualizer(builder, h.scene_graph, meshcat, rate)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant = h.plant
    plant_ctx = plant.GetMyMutableContextFromRoot(ctx)
    names = [c.name for c in h.contacts]
    viz.add_force_arrow_objects(meshcat, names)
    meshcat.StartRecording(frames_per_second=rate, set_visualizations_while_recording=False)
    q_all = plant.GetPositions(plant_ctx).copy()
    t0 = times[0] * 1e-6
    frames, next_t = 0, -np.inf
    for u in times:
        t = u * 1e-6 - t0
        if t < next_t - 1e-9:
            continue
        next_t = t + 1.0 / rate
        st = session.status[u]
        q_all[h.arm_position_indices] = np.concatenate([st[a][0] for a in arms])
        plant.SetPositions(plant_ctx, q_all)
        _set_object_pose(h, plant_ctx, object_pose_from_grasps(h, plant_ctx))
        ctx.SetTime(t)
        diagram.ForcedPublish(ctx)
        points = np.array(
            [c.robot_frame.CalcPoseInWorld(plant_ctx).translation() for c in h.contacts]
        )
        forces = np.array([session.ft[u][i][:3] for i in range(len(h.contacts))])
        viz.set_force_arrows(
            meshcat, points, forces, names, scenario.visualization.force_arrow_scale, t
        )
        frames += 1
    meshcat.StopRecording()
    meshcat.PublishRecording()
    tmp = prepare_output(out_dir)
    try:
        (tmp / "replay.html").write_text(meshcat.StaticHtml())
        commit_output(tmp, out_dir)
    finally:
        discard_output(tmp)
    html = pathlib.Path(out_dir) / "replay.html"
    return {"frames": frames, "duration_s": times[-1] * 1e-6 - t0, "html": str(html)}


def _set_object_pose(handles, plant_context, X_WB) -> None:
    """Puts the object at ``X_WB`` through its joint (a free body, an RpyFloatingJoint, or the
    planar cell's PlanarJoint: x, y and the yaw of ``X_WB``)."""
    joint = handles.object_joint
    if handles.planar:
        yaw = float(np.arctan2(X_WB.rotation().matrix()[1, 0], X_WB.rotation().matrix()[0, 0]))
        joint.set_pose(plant_context, X_WB.translation()[:2], yaw)
    elif joint is not None and hasattr(joint, "SetPose"):
        joint.SetPose(plant_context, X_WB)
    else:
        handles.plant.SetFreeBodyPose(plant_context, handles.object_body, X_WB)
