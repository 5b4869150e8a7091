"""``drake-coop live``: a scenario at real time in Meshcat, its controller driven by the user.

The session builds the scenario as ``drake-coop run`` does, safety layer on, with the
controller's references as live inputs (:mod:`drake_coop.runner.live_inputs`), and advances the
simulator in chunks of one visualizer frame, paced by Drake's ``set_target_realtime_rate``.
Between chunks it reads the Meshcat controls made from the controller's own references:

* the object's target pose (Drake's ``MeshcatPoseSliders``, prefix ``target``: sliders
  ``target_x`` ... ``target_yaw``, and their keys) for object impedance, or a nudge of the
  moving reference (sliders ``nudge x`` ...) for the distributed controllers; a moving
  reference's speed (``path speed``: 1 the task's own, 0 holds it where it is);
* the internal-force reference (``f*_12`` or ``eta`` [N]); the secondary joint references of
  the stiffened joints (their names [deg]);
* the buttons of :data:`BUTTONS`: pause/resume, reset to the start, a push on the object (the
  scenario's disturbance wrench for :data:`PUSH_DURATION_S`), a sensor bias on/off (the
  scenario's first bias fault, else :data:`DEFAULT_BIAS_N` on component 0), stop;
* a gamepad, when one is connected, moves the target (left stick x/y, right stick z).

The grasp-force arrows (and a finger grasp's friction cones) follow the simulation live; a
readout (real-time rate, internal force, position and orientation error, guard state) is
printed on the terminal and shown in Meshcat as ``readout:`` sliders. A safety stop freezes
the scene: the status button names the reason and clicking it (or Reset) starts again.

On stop the session is kept like a run (:func:`~drake_coop.runner.report.write_run`):
replay.html, signals.npz (with every live input as ``input_<name>``) and metrics.json (with a
``live`` block: the stops, resets, pushes and pauses of the session).

A reset puts the state back to the start (the plant, the controller's and the prefilters'
states, every live input), keeps the simulated time running (the logs stay one monotone
record) and restarts the moving references at the current time (``set_time_map`` of the
trajectory sources, which also carries the path speed).
"""

from __future__ import annotations

import dataclasses as dc
import math
import sys
import time
from typing import Any

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from drake_coop._interrupt import deferred, pending
from drake_coop.errors import ConfigError, DrakeCoopError, GeometryError, SafetyStop, check_finite
from drake_coop.math.grasp import interaction_force
from drake_coop.runner.build import build
from drake_coop.runner.live_inputs import LiveInputs, target_position
from drake_coop.runner.simulate import configure_integrator, safety_status, signals

__all__ = ["BUTTONS", "LiveSession", "check_realtime_rate", "live"]

#: Half ranges of the sliders around their initial values, per control kind: a pose's position
#: [m] and angles [rad], forces [N] (never below 0), joints [deg], a nudge's entries [m, rad].
POSITION_SPAN_M = 0.15
ANGLE_SPAN_RAD = np.deg2rad(45.0)
FORCE_SPAN_N = 40.0
JOINT_SPAN_DEG = 45.0
NUDGE_SPAN = 0.1
#: Slider steps: position [m], angle [rad], force [N], joint [deg].
POSITION_STEP_M, ANGLE_STEP_RAD, FORCE_STEP_N, JOINT_STEP_DEG = 1e-3, 1e-3, 0.1, 0.1
#: A push lasts this long [s] (the object settles at F/K_o, then returns).
PUSH_DURATION_S = 1.5
#: The sensor bias of a scenario without a bias fault [N], on grasp-force component 0.
DEFAULT_BIAS_N = 10.0
#: After the squeeze reference moves, the guard keeps the widest bound of the references of
#: this long [s] (the loop's own settling).
GUARD_GRACE_S = 0.5
#: A target slider moves at most this fraction of the run guard's excursion bound from its
#: start (a jump of the whole range stays within the bound).
TARGET_SPAN_OF_EXCURSION = 0.45
#: The readout is refreshed every this many wall seconds.
READOUT_PERIOD_S = 0.5
#: The gamepad moves the target at this speed at full stick [m/s].
GAMEPAD_SPEED_M_S = 0.05
GAMEPAD_DEADBAND = 0.1
#: Button key -> (label, keycode).
BUTTONS = {
    "pause": ("Pause / resume", "Space"),
    "reset": ("Reset", "KeyR"),
    "push": ("Push object", "KeyP"),
    "bias": ("Sensor bias on/off", "KeyB"),
    "stop": ("Stop", "Escape"),
}
#: The moving references' speed slider (1: the task's own speed; 0 holds the reference).
PATH_SPEED = "path speed"
PATH_SPEED_MAX = 2.0
#: The pose sliders' prefix (Drake's MeshcatPoseSliders names them <prefix>_x ...).
POSE_PREFIX = "target"
STATUS_PREFIX = "status: "
READOUT_PREFIX = "readout: "


@dc.dataclass
class _Event:
    kind: str
    time_s: float
    detail: Any = None


def check_realtime_rate(rate) -> float:
    """``rate`` if it is a finite number >= 0 (0: as fast as it goes), else ConfigError naming
    ``--realtime-rate``."""
    try:
        r = float(rate)
    except (TypeError, ValueError):
        r = float("nan")
    return check_finite("--realtime-rate", r)


class LiveSession:
    """One live session of a scenario (see the module docstring).

    Args:
        scenario: the :class:`~drake_coop.scenario.Scenario`.
        meshcat: a Meshcat (e.g. :func:`drake_coop.viz.start_meshcat`; its own server).
        realtime_rate: the simulator's target real-time rate (0: as fast as it goes, for
            tests and scripts).
        progress: print the readout on the terminal.
    """

    def __init__(self, scenario, meshcat, *, realtime_rate: float = 1.0, progress: bool = True):
        check_realtime_rate(realtime_rate)
        from drake_coop import viz

        self.scenario = scenario
        self.meshcat = meshcat
        self.progress = progress
        ctrl = scenario.controller
        self.board = LiveInputs(
            ctrl.control_period if ctrl.is_sampled else 0.0, scenario.simulation.log_period
        )
        self.built = build(scenario, meshcat=meshcat, live=self.board)
        self.simulator = Simulator(self.built.diagram)
        configure_integrator(self.simulator, scenario.simulation)
        root = self.simulator.get_mutable_context()
        self.board.initialize(root)
        self.board.root_context = root
        self._start = root.Clone()
        self._moving = [s for s in self.built.diagram.GetSystems() if hasattr(s, "set_time_map")]
        self.events: list[_Event] = []
        self.paused = False
        self.frozen: Exception | None = None  # the safety stop the scene is frozen at
        self.stopped = False
        self._clicks: dict[str, int] = {}
        self._push_end: float | None = None
        self._bias_on = False
        self._wall_start = time.perf_counter()
        self._wall_paused = 0.0
        self._last_readout = -np.inf
        self._last: dict | None = None
        self._rate_window = (time.perf_counter(), 0.0)
        self.rate = float("nan")
        self.simulator.set_target_realtime_rate(float(realtime_rate))
        self.simulator.set_monitor(self._monitor)
        self.simulator.Initialize()
        self._frame = 1.0 / scenario.visualization.frame_rate
        names = [c.name for c in self.built.handles.contacts]
        self._contact_names = names
        viz.add_force_arrow_objects(meshcat, names)
        grasp = self.built.handles.finger_grasp
        if grasp is not None:
            viz.add_friction_cone_objects(
                meshcat, len(names), grasp.contact.friction, _cone_height()
            )
        meshcat.StartRecording(
            frames_per_second=scenario.visualization.frame_rate,
            set_visualizations_while_recording=True,
        )
        self._targets: list[tuple] = []  # (t, pose target, nudge, time map) from t on
        self._make_controls()
        self._record_target(0.0)
        self._draw()

    # ---- controls ---------------------------------------------------------------------------

    def _make_controls(self) -> None:
        mc = self.meshcat
        clash = sorted(set(mc.GetButtonNames()) & {label for label, _ in BUTTONS.values()})
        if clash:
            raise ConfigError(
                f"meshcat: already has the live controls {clash} (another session on it: close "
                "it first, or give this session its own Meshcat)"
            )
        self._pose, self._orientation_controlled = None, False
        self._seen: dict[str, float] = {}
        self._force_refs: list[tuple[float, float]] = []
        self._sliders: list[tuple[Any, int, str, float]] = []  # (input, entry, name, scale)
        for item in self.board.inputs.values():
            c = item.control
            if c is None:
                continue
            entries = range(item.initial.size) if c.entries is None else c.entries
            if c.kind == "pose":
                from pydrake.visualization import MeshcatPoseSliders

                p, rpy = item.initial[:3], item.initial[3:6]
                shown = set(entries)
                # MeshcatPoseSliders' order: roll, pitch, yaw, x, y, z
                visible = np.array([k in shown for k in (3, 4, 5, 0, 1, 2)])
                a = c.span or ANGLE_SPAN_RAD
                d = min(
                    c.span or POSITION_SPAN_M,
                    TARGET_SPAN_OF_EXCURSION * self.scenario.safety.max_object_excursion_m,
                )
                lo = np.r_[rpy - a, p - d]
                hi = np.r_[rpy + a, p + d]
                self._pose = (
                    item,
                    MeshcatPoseSliders(
                        mc,
                        RigidTransform(RollPitchYaw(rpy), p),
                        lower_limit=lo,
                        upper_limit=hi,
                        step=np.r_[[ANGLE_STEP_RAD] * 3, [POSITION_STEP_M] * 3],
                        prefix=POSE_PREFIX,
                        visible=visible,
                    ),
                )
                self._orientation_controlled = bool(shown & {3, 4, 5})
                self._pose_ctx = self._pose[1].CreateDefaultContext()
                names = ("roll", "pitch", "yaw", "x", "y", "z")
                self._pose_names = [f"{POSE_PREFIX}_{n}" for n, v in zip(names, visible) if v]
                self._pose_seen = np.array([mc.GetSliderValue(n) for n in self._pose_names])
                continue
            for k, label in zip(entries, c.labels):
                v = float(item.initial[k])
                if c.kind == "force":
                    span, step, scale, name = (
                        c.span or FORCE_SPAN_N,
                        FORCE_STEP_N,
                        1.0,
                        f"{label} [N]",
                    )
                    lo, hi = max(0.0, v - span), v + span
                elif c.kind == "joints":
                    span, step, scale = c.span or JOINT_SPAN_DEG, JOINT_STEP_DEG, np.pi / 180.0
                    name = f"{label} [deg]"
                    v = np.rad2deg(v)
                    lo, hi = v - span, v + span
                else:  # offset: a nudge, position [m] or angle [rad]
                    span, step, scale, name = c.span or NUDGE_SPAN, POSITION_STEP_M, 1.0, label
                    lo, hi = v - span, v + span
                mc.AddSlider(name, lo, hi, step, v)
                self._sliders.append((item, k, name, scale))
                self._seen[name] = mc.GetSliderValue(name)
        if self._moving:  # the moving references' speed (1: the task's own)
            mc.AddSlider(PATH_SPEED, 0.0, PATH_SPEED_MAX, 0.05, 1.0)
        for key, (label, code) in BUTTONS.items():
            mc.AddButton(label, code)
            self._clicks[key] = mc.GetButtonClicks(label)
        self._readouts = {}
        for key, (label, hi) in self._readout_sliders().items():
            name = READOUT_PREFIX + label
            mc.AddSlider(name, 0.0, hi, 1e-3, 0.0)
            self._readouts[key] = name
        self._status: str | None = None
        self._set_status("running")

    def _readout_sliders(self) -> dict:
        out = {"rate": ("real-time rate", 2.0), "position_error": ("position error [mm]", 50.0)}
        if self._pose is not None and self._orientation_controlled:
            out["orientation_error"] = ("orientation error [deg]", 45.0)
        if self._internal_force_item() is not None:
            out["internal_force"] = ("internal force [N]", 100.0)
        return out

    def _internal_force_item(self):
        item = self.board.by_role("internal_force")
        if item is None or len(self.built.handles.contacts) != 2:
            return None
        if self.built.setup.internal_force_scale is None:
            return None
        return item

    def _set_status(self, text: str) -> None:
        label = STATUS_PREFIX + text
        if label == self._status:
            return
        if self._status is not None:
            self.meshcat.DeleteButton(self._status)
        self.meshcat.AddButton(label)
        self._status = label
        self._status_clicks = self.meshcat.GetButtonClicks(label)

    def _clicked(self, key: str) -> bool:
        n = self.meshcat.GetButtonClicks(BUTTONS[key][0])
        hit = n > self._clicks[key]
        self._clicks[key] = n
        return hit

    def poll(self) -> None:
        """Reads the controls and buttons and applies them (called between chunks)."""
        mc, root = self.meshcat, self.simulator.get_mutable_context()
        t = root.get_time()
        if self._clicked("stop"):
            self.stopped = True
            self.events.append(_Event("stop", t))
            return
        status_clicked = self.meshcat.GetButtonClicks(self._status) > self._status_clicks
        if self._clicked("reset") or (self.frozen is not None and status_clicked):
            self.reset()
            return
        if self._clicked("pause"):
            self.paused = not self.paused
            self.events.append(_Event("pause" if self.paused else "resume", t))
            if not self.paused:
                self.simulator.ResetStatistics()  # pace from now, not from before the pause
        if self._clicked("push") and self.frozen is None:
            w = np.asarray(self.scenario.disturbance.wrench, float)
            self.board.inputs["push_wrench"].set(root, w)
            self._push_end = t + PUSH_DURATION_S
            self.events.append(_Event("push", t, w.tolist()))
        if self._clicked("bias"):
            self._bias_on = not self._bias_on
            self.board.inputs["sensor_bias"].set(root, self._bias() if self._bias_on else 0.0)
            self.events.append(_Event("bias_on" if self._bias_on else "bias_off", t))
        self._gamepad()
        changed = False
        if self._pose is not None:
            item, sliders = self._pose
            seen = np.array([mc.GetSliderValue(n) for n in self._pose_names])
            if not np.array_equal(seen, self._pose_seen):  # moved (Meshcat rounds to the step)
                self._pose_seen = seen
                X = sliders.get_output_port().Eval(self._pose_ctx)
                item.set(root, np.r_[X.translation(), RollPitchYaw(X.rotation()).vector()])
                changed = True
        values: dict[str, np.ndarray] = {}
        for item, k, name, scale in self._sliders:
            seen = mc.GetSliderValue(name)
            if seen != self._seen[name]:
                self._seen[name] = seen
                values.setdefault(item.name, item.get(root))[k] = seen * scale
        for name, v in values.items():
            self.board.inputs[name].set(root, v)
            changed = True
        rate = self._path_rate()
        if self._moving and rate != self.board.time_map[2]:
            t0, tau0, r = self.board.time_map
            self._set_time_map((t, tau0 + r * (t - t0), rate))
            self.events.append(_Event("path_speed", t, rate))
            changed = True
        if changed:
            self._record_target(t)
        self._sync_guard(t)
        self._paint_status()

    def _sync_guard(self, t: float) -> None:
        """Gives the run guard the internal-force reference the controller gets now (after its
        prefilter), with a bound no tighter than that of any reference of the last
        :data:`GUARD_GRACE_S` (a step of the squeeze slider does not trip the guard before the
        loop follows it)."""
        f_item = self._internal_force_item()
        guard = self.built.safety.guard
        if f_item is None or guard is None:
            return
        root = self.simulator.get_context()
        scale = f_item.control.guard_scale
        if f_item.prefilter is not None:
            ref = float(
                f_item.prefilter.get_output_port().Eval(
                    f_item.prefilter.GetMyContextFromRoot(root)
                )[0]
            )
        else:
            ref = float(f_item.get(root)[0])
        target = float(f_item.get(root)[0])
        self._force_refs = [(tt, v) for tt, v in self._force_refs if t - tt <= GUARD_GRACE_S]
        self._force_refs.append((t, target))
        widest = max([abs(ref)] + [abs(v) for _, v in self._force_refs])
        guard.set_internal_force_reference(scale * ref, bound_reference=scale * widest)

    def _record_target(self, t: float) -> None:
        """Notes the live target from ``t`` on (the session's metrics compare with it)."""
        root = self.simulator.get_context()
        pose = self.board.by_role("object_pose")
        nudge = self.board.by_role("object_nudge")
        self._targets.append(
            (
                t,
                None if pose is None else pose.get(root)[:3].copy(),
                None if nudge is None else nudge.get(root).copy(),
                self.board.time_map,
            )
        )

    def _live_desired_position(self):
        """t → the desired object position [m] the session had at t (from :meth:`_record_target`'s
        history), for the session's metrics."""
        fallback = self.built.setup.desired_object_position
        nudge = self.board.by_role("object_nudge")
        times = np.array([e[0] for e in self._targets])

        def desired(t):
            _, pose, offset, time_map = self._targets[
                max(0, int(np.searchsorted(times, t, side="right")) - 1)
            ]
            p = target_position(
                t, pose, fallback, time_map, nudge.control if nudge else None, offset
            )
            return self._start_position() if p is None else p

        return desired

    def _path_rate(self) -> float:
        return float(self.meshcat.GetSliderValue(PATH_SPEED)) if self._moving else 1.0

    def _set_time_map(self, time_map) -> None:
        """Maps the context time onto the moving references' time (τ = τ₀ + r (t − t₀))."""
        root = self.simulator.get_mutable_context()
        t0, tau0, rate = (float(v) for v in time_map)
        self.board.time_map = (t0, tau0, rate)
        for s in self._moving:
            s.set_time_map(s.GetMyMutableContextFromRoot(root), *self.board.time_map)

    def _bias(self) -> np.ndarray:
        size = self.board.inputs["sensor_bias"].initial.size
        b = np.zeros(size)
        fault = next((f for f in self.scenario.faults if f.kind == "bias"), None)
        if fault is None:
            b[0] = DEFAULT_BIAS_N
        elif fault.index == -1:
            b[:] = fault.value
        else:
            b[fault.index] = fault.value
        return b

    def _gamepad(self) -> None:
        if self._pose is None:
            return
        pad = self.meshcat.GetGamepad()
        if pad.index is None or len(pad.axes) < 4:
            return
        now = time.perf_counter()
        dt = min(0.1, now - getattr(self, "_pad_t", now))
        self._pad_t = now
        axes = np.array(pad.axes[:4], float)
        axes[np.abs(axes) < GAMEPAD_DEADBAND] = 0.0
        delta = GAMEPAD_SPEED_M_S * dt * np.array([axes[0], -axes[1], -axes[3]])
        for name, dv in zip(("x", "y", "z"), delta):
            slider = f"{POSE_PREFIX}_{name}"
            if dv and slider in self._pose_names:  # only the DOFs the task controls
                self.meshcat.SetSliderValue(slider, self.meshcat.GetSliderValue(slider) + dv)

    # ---- the loop ---------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """The simulated time [s]."""
        return self.simulator.get_context().get_time()

    def _monitor(self, root_context):
        if pending() is not None:
            return EventStatus.ReachedTermination(None, "interrupted")
        return safety_status(self.built.safety, root_context)

    def advance_to(
        self, t_end: float, *, wall_timeout_s: float | None = None, until_stop: bool = False
    ) -> float:
        """Runs the session (controls read between chunks) until the simulated time reaches
        ``t_end``, Stop is clicked, a signal arrives or ``wall_timeout_s`` of wall time passed
        (while paused or frozen, time stands still), or with ``until_stop`` a safety stop
        froze it; returns the simulated time."""
        wall0 = time.perf_counter()
        while True:
            self.poll()
            signal = pending()
            if signal is not None:
                self.stopped = True
                self.events.append(_Event("interrupted", self.time, str(signal)))
                break
            if self.stopped:
                break
            now = time.perf_counter()
            if wall_timeout_s is not None and now - wall0 >= wall_timeout_s:
                break
            t = self.time
            if t >= t_end - 1e-12 or (until_stop and self.frozen is not None):
                break
            if self.paused or self.frozen is not None:
                time.sleep(0.02)
                self._wall_paused += time.perf_counter() - now
                self._readout()
                continue
            target = min(t_end, t + self._frame)
            if self._push_end is not None and t < self._push_end:
                target = min(target, self._push_end)
            self._chunk(target)
            if self._push_end is not None and self.time >= self._push_end - 1e-12:
                self.board.inputs["push_wrench"].set(self.simulator.get_mutable_context(), 0.0)
                self._push_end = None
            if self.frozen is None:  # a frozen scene keeps its last good frame
                self._draw()
            self._readout()
        return self.time

    def run(self, duration: float | None = None) -> None:
        """Runs until Stop (or SIGINT/SIGTERM); with ``duration``, until that much simulated
        time has passed or a safety stop froze the session (nobody is there to reset it)."""
        with deferred():
            if duration is None:
                self.advance_to(math.inf)
            else:
                self.advance_to(self.time + duration, until_stop=True)

    def _chunk(self, target: float) -> None:
        from drake_coop.runner.simulate import as_divergence

        name = self.scenario.name or "scenario"
        try:
            with deferred():
                self.simulator.AdvanceTo(target)
            stop = self.built.safety.stop()
        except SafetyStop as err:
            stop = err
        except (DrakeCoopError, SystemExit, RuntimeError, ValueError, ArithmeticError) as err:
            from drake_coop.errors import SimulationError

            msg = str(err).splitlines()[0] if str(err) else type(err).__name__
            t = self.time
            stop = as_divergence(
                self.built,
                self.simulator.get_context(),
                SimulationError(f"simulation of '{name}' failed at t = {t:.4f} s: {msg}"),
                name,
            )
        if stop is not None and pending() is None:
            self.frozen = stop
            self.events.append(_Event("safety_stop", self.time, str(stop)))
            if self.progress:
                print(f"drake-coop live: stopped: {stop} (click Reset)", file=sys.stderr)

    def reset(self) -> None:
        """Back to the start: state, live inputs and sliders; the moving references restart
        now; a frozen session runs again."""
        root = self.simulator.get_mutable_context()
        t = root.get_time()
        root.SetStateAndParametersFrom(self._start)  # keeps the time (and the logs)
        self.board.initialize(root)
        if self._moving:
            self.meshcat.SetSliderValue(PATH_SPEED, 1.0)
        self._set_time_map((t, 0.0, 1.0))
        if self._pose is not None:
            item, sliders = self._pose
            p, rpy = item.initial[:3], item.initial[3:6]
            sliders.SetPose(RigidTransform(RollPitchYaw(rpy), p))
        for item, k, name, scale in self._sliders:
            self.meshcat.SetSliderValue(name, float(item.initial[k]) / scale)
        self._push_end, self._bias_on = None, False
        self._seen = {name: self.meshcat.GetSliderValue(name) for name in self._seen}
        if self._pose is not None:
            self._pose_seen = np.array([self.meshcat.GetSliderValue(n) for n in self._pose_names])
        self.frozen = None
        from drake_coop.runner.report import _safety_metrics

        # the segment's guard peaks and faults (Initialize starts the safety layer afresh)
        self.events.append(_Event("reset", t, _json_ready(_safety_metrics(self.built))))
        self._force_refs = []
        self._sync_guard(t)
        self._record_target(t)
        self.simulator.Initialize()  # the safety layer's initialization events: a fresh start
        self.simulator.ResetStatistics()
        self._draw()
        self._paint_status()

    # ---- what the user sees -----------------------------------------------------------------

    def _paint_status(self) -> None:
        if self.frozen is not None:
            text = str(self.frozen).splitlines()[0]
            self._set_status(f"STOPPED: {text[:110]} - click to reset")
        elif self.paused:
            self._set_status("paused")
        else:
            self._set_status("running")

    def _draw(self) -> None:
        from drake_coop import viz

        root = self.simulator.get_context()
        P, F, _ = self._contacts(root)
        viz.set_force_arrows(
            self.meshcat, P, F, self._contact_names, self.scenario.visualization.force_arrow_scale
        )
        sensor = self.built.sensor
        if self.built.handles.finger_grasp is not None:
            cs = sensor.get_output_port_contact_state().Eval(sensor.GetMyContextFromRoot(root))
            cs = np.asarray(cs).reshape(len(self._contact_names), -1)
            viz.set_friction_cones(self.meshcat, P, cs[:, 4:7], cs[:, 3])

    def _contacts(self, root):
        h, sensor = self.built.handles, self.built.sensor
        plant_ctx = h.plant.GetMyContextFromRoot(root)
        f = np.asarray(
            sensor.get_output_port_grasp_forces().Eval(sensor.GetMyContextFromRoot(root))
        )
        offsets = np.cumsum([0] + [c.dim for c in h.contacts])
        F = np.array([f[offsets[i] : offsets[i] + 3] for i in range(len(h.contacts))])
        if h.finger_grasp is not None:
            P = np.asarray(
                sensor.get_output_port_contact_points().Eval(sensor.GetMyContextFromRoot(root))
            ).reshape(-1, 3)
        else:
            P = np.array(
                [c.object_frame.CalcPoseInWorld(plant_ctx).translation() for c in h.contacts]
            )
        return P, F, plant_ctx

    def readout(self) -> dict:
        """The session's state now: time_s, real_time_rate, internal_force_N (the internal
        force the run guard watches, s·f₁₂ with the controller's ``internal_force_scale`` s:
        Abdallah's f₁₂, η of Szewczyk's planar controller, f₁₂ = 2η of the 3-D one; None for
        other grasps), position_error_m,
        orientation_error_deg (against the live target; None without one), guard ("ok",
        "paused" or the stop's message)."""
        root = self.simulator.get_context()
        t = root.get_time()
        P, F, plant_ctx = self._contacts(root)
        h = self.built.handles
        X = h.plant.EvalBodyPoseInWorld(plant_ctx, h.object_body)
        desired = self.board.desired_object_position(self.built.setup.desired_object_position)
        p_des = desired(t) if desired is not None else self._start_position()
        out = {
            "time_s": t,
            "real_time_rate": self.rate,
            "position_error_m": float(np.linalg.norm(X.translation() - p_des)),
            "orientation_error_deg": None,
            "internal_force_N": None,
            "guard": "ok" if self.frozen is None else str(self.frozen).splitlines()[0],
        }
        if self.paused and self.frozen is None:
            out["guard"] = "paused"
        if self._pose is not None and self._orientation_controlled:
            rpy = self._pose[0].get(root)[3:6]
            R = RollPitchYaw(rpy).ToRotationMatrix().matrix()
            c = (np.trace(R.T @ X.rotation().matrix()) - 1.0) / 2.0
            out["orientation_error_deg"] = float(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))
        if self._internal_force_item() is not None:
            try:
                f12 = interaction_force(F[0], F[1], P[0], P[1])
                out["internal_force_N"] = float(self.built.setup.internal_force_scale * f12)
            except GeometryError:
                out["internal_force_N"] = float("nan")
        return out

    def _start_position(self):
        h = self.built.handles
        ctx = h.plant.GetMyContextFromRoot(self._start)
        return h.plant.EvalBodyPoseInWorld(ctx, h.object_body).translation()

    def _readout(self) -> None:
        now = time.perf_counter()
        if now - self._last_readout < READOUT_PERIOD_S:
            return
        w0, t0 = self._rate_window
        t = self.time
        if now > w0 and not self.paused and self.frozen is None:
            self.rate = (t - t0) / (now - w0)
        self._rate_window = (now, t)
        self._last_readout = now
        if self.frozen is not None and self._last is not None:
            r = dict(self._last, guard=str(self.frozen).splitlines()[0])  # the state may be bad
        else:
            r = self._last = self.readout()
        values = {
            "rate": r["real_time_rate"],
            "position_error": 1e3 * r["position_error_m"],
            "orientation_error": r["orientation_error_deg"],
            "internal_force": r["internal_force_N"],
        }
        for key, name in self._readouts.items():
            v = values.get(key)
            if v is not None and math.isfinite(v):
                self.meshcat.SetSliderValue(name, float(v))
        if self.progress:
            f = r["internal_force_N"]
            parts = [
                f"t = {t:7.2f} s",
                f"rate {r['real_time_rate']:.2f}",
                f"|e_p| {1e3 * r['position_error_m']:.2f} mm",
            ]
            if r["orientation_error_deg"] is not None:
                parts.append(f"|e_R| {r['orientation_error_deg']:.2f} deg")
            if f is not None:
                parts.append(f"internal force {f:.2f} N")
            parts.append(f"guard {r['guard']}")
            print("  " + "  ".join(parts), file=sys.stderr, flush=True)

    # ---- the end ----------------------------------------------------------------------------

    def session_record(self) -> dict:
        """metrics.json's ``live`` block: the session's events with their times."""
        wall = time.perf_counter() - self._wall_start
        return {
            "live": {
                "events": [dc.asdict(e) for e in self.events],
                "stops": [e.detail for e in self.events if e.kind == "safety_stop"],
                "resets": sum(e.kind == "reset" for e in self.events),
                "pushes": sum(e.kind == "push" for e in self.events),
                "wall_time_s": wall,
                "paused_wall_time_s": self._wall_paused,
            }
        }

    def signals(self) -> dict:
        """The session's signals (as a run's, :func:`~drake_coop.runner.simulate.signals`)
        and the live inputs (``input_<name>``, ``input_<name>_t``)."""
        root = self.simulator.get_context()
        sig = signals(self.built, root)
        sig.update(self.board.signals(root))
        wall = max(time.perf_counter() - self._wall_start - self._wall_paused, 1e-9)
        sig["wall_time_s"] = wall
        sig["sim_time_s"] = root.get_time()
        sig["real_time_factor"] = root.get_time() / wall
        return sig

    def close(self, out_dir=None) -> dict:
        """Ends the session; with ``out_dir`` writes it like a run (replay.html, signals.npz,
        plots, metrics.json with the ``live`` block) and returns the metrics. A session that
        ends frozen at a safety stop records that stop (``status``, ``stop``); one frozen by
        an internal failure has status "failed" and its ``error``."""
        from drake_coop.runner.output import commit_output, discard_output, prepare_output
        from drake_coop.runner.report import metrics

        sig = self.signals()
        stop = self.frozen if isinstance(self.frozen, SafetyStop) else None
        # the session's errors are against the targets the user set, not the scenario's
        self.built.setup = dc.replace(
            self.built.setup, desired_object_position=self._live_desired_position()
        )
        extra = self.session_record()
        extra["criteria"] = None
        extra["criteria_met"] = None
        extra.setdefault("metrics_notes", {})["criteria"] = (
            "not judged: a live session's references are the user's (drake-coop run judges them)"
        )
        if self.frozen is not None and stop is None:  # an internal failure froze it
            extra.update({"status": "failed", "error": str(self.frozen).splitlines()[0]})
        result: dict
        if out_dir is None:
            self.meshcat.StopRecording()
            result = {"status": "completed" if stop is None else stop.status}
            result.update(metrics(self.built, sig) if len(sig["t"]) else {})
            result["stop"] = stop.record() if stop is not None else None
            result.update(extra)
            self.meshcat.DeleteAddedControls()
            return result
        from drake_coop.runner.report import write_run

        tmp = prepare_output(out_dir)
        try:
            try:
                result = write_run(self.built, sig, stop, tmp, out_dir, self.meshcat, extra)
            except SafetyStop as err:
                result = err.result or {}
            commit_output(tmp, out_dir)
        finally:
            discard_output(tmp)
            self.meshcat.DeleteAddedControls()
        return result


def _json_ready(value):
    """``value`` with numpy scalars and arrays as JSON numbers and lists."""
    import json

    return json.loads(
        json.dumps(value, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))
    )


def _cone_height() -> float:
    from drake_coop.runner.report import FRICTION_CONE_HEIGHT_M

    return FRICTION_CONE_HEIGHT_M


def live(scenario, meshcat=None, *, realtime_rate: float = 1.0, progress: bool = False):
    """A :class:`LiveSession` of ``scenario`` (a Scenario or a scenario file) in ``meshcat``
    (default: a new server on localhost), for notebooks::

        import drake_coop
        session = drake_coop.live("diagrams/abdallah_position_only.yaml")
        print(session.meshcat.web_url())  # open it; move the sliders
        session.run(duration=20.0)  # or until Stop is clicked
        session.close("out/live")  # replay.html, signals.npz, metrics.json
    """
    from drake_coop import viz
    from drake_coop.scenario import Scenario, load_scenario

    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    if meshcat is None:
        meshcat = viz.start_meshcat(None)
    return LiveSession(scenario, meshcat, realtime_rate=realtime_rate, progress=progress)
