"""Builds a scenario's diagram, simulates it and writes its outputs (metrics, signals, plots, replay).

``drake-coop run`` is a thin wrapper over :func:`run`. Controllers register themselves in
:data:`CONTROLLERS`: a function ``(builder, handles, sensor, arm_state_port, scenario) ->
ControllerSetup`` that adds the controller, connects it to the plant's actuation and says what
the run should report.
"""

from __future__ import annotations

import dataclasses as dc
import json
import pathlib
import sys
import time
from typing import Callable

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_coop import plots, viz
from drake_coop.errors import ConfigError, SimulationError
from drake_coop.math.grasp import interaction_force
from drake_coop.plant.builder import (
    add_abdallah_world,
    add_arm_state_selector,
    add_planar_cell,
)
from drake_coop.scenario import Scenario
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor
from drake_coop.systems.joint_pd import JointPdController
from drake_coop.systems.kinematics import ArmModel


@dc.dataclass
class ControllerSetup:
    """What a controller adder tells the runner.

    Attributes:
        controller: the controller system (or subdiagram) added.
        joint_references_deg: {joint index: reference [deg]} (bold + dotted in the joint plot).
        interaction_force_reference: the squeeze reference [N] or None.
        desired_object_position: callable t → desired object position [m] (default: initial).
        extra_metrics: callable (signals dict) → dict of scenario-specific metrics.
        extra_plots: callable (signals dict, out_dir, name) → list of PNG paths it wrote.
        interaction_force_plot: write the Abdallah-style f_12 plot.
        stability_conditions: analytic stability conditions of the gains (Szewczyk), by name.
        hold_time: time from which on every reference is constant [s] (linear analysis).
    """

    controller: object
    joint_references_deg: dict = dc.field(default_factory=dict)
    interaction_force_reference: float | None = None
    desired_object_position: Callable | None = None
    extra_metrics: Callable | None = None
    extra_plots: Callable | None = None
    interaction_force_plot: bool = True
    stability_conditions: dict = dc.field(default_factory=dict)
    hold_time: float = 0.0


def _add_joint_pd(builder, handles, sensor, arm_state_port, scenario: Scenario) -> ControllerSetup:
    cfg = scenario.controller.joint_pd
    model = ArmModel.for_model_set(handles.model_set) if handles.model_set == "abdallah" else None
    if model is None:
        raise ConfigError("controller.type: 'joint_pd' drives Abdallah's humanoid; for the planar cell use "
                          "'distributed_impedance'")
    ctrl = builder.AddSystem(JointPdController(model, cfg.kp, cfg.kd))
    ctrl.set_name("joint_pd")
    q0 = handles.plant.GetPositions(handles.plant.CreateDefaultContext())[handles.arm_position_indices]
    q_ref = np.deg2rad(cfg.q_ref_deg) if cfg.q_ref_deg else q0
    src = builder.AddSystem(ConstantVectorSource(q_ref))
    src.set_name("joint_reference")
    builder.Connect(arm_state_port, ctrl.GetInputPort("arm_state"))
    builder.Connect(sensor.get_output_port_grasp_forces(), ctrl.GetInputPort("grasp_forces"))
    builder.Connect(src.get_output_port(), ctrl.GetInputPort("desired_positions"))
    builder.Connect(ctrl.GetOutputPort("actuation"), handles.plant.get_actuation_input_port())
    refs = {i: float(np.rad2deg(r)) for i, r in enumerate(q_ref)} if cfg.q_ref_deg else {}
    return ControllerSetup(controller=ctrl, joint_references_deg=refs)


def _constant(builder, value, name):
    src = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
    src.set_name(name)
    return src.get_output_port()


def _add_object_impedance(builder, handles, sensor, arm_state_port, scenario: Scenario) -> ControllerSetup:
    from drake_coop.systems.object_impedance import add_object_impedance_controller

    cfg = scenario.controller.object_impedance
    ctrl = add_object_impedance_controller(builder, handles, arm_state_port=arm_state_port,
                                           grasp_forces_port=sensor.get_output_port_grasp_forces(), config=cfg)
    plant = handles.plant
    ctx = plant.CreateDefaultContext()
    X_WO = plant.EvalBodyPoseInWorld(ctx, handles.object_body)
    p_des = np.array(cfg.desired_position, float) if cfg.desired_position else X_WO.translation()
    rpy_des = np.deg2rad(cfg.desired_rpy_deg) if cfg.desired_rpy_deg else RollPitchYaw(X_WO.rotation()).vector()
    names = [j.name() for j in handles.arm_joints]
    q0 = plant.GetPositions(ctx)[handles.arm_position_indices]
    q_ref = cfg.joint_reference(names, q0)
    builder.Connect(_constant(builder, np.r_[p_des, rpy_des], "desired_object_pose"), ctrl.desired_object_pose)
    builder.Connect(_constant(builder, np.zeros(6), "desired_wrench"), ctrl.desired_wrench)
    builder.Connect(_constant(builder, q_ref, "joint_reference"), ctrl.joint_reference)
    n_pairs = ctrl.desired_interaction_forces.size()
    builder.Connect(_constant(builder, [cfg.interaction_force_reference] * n_pairs, "desired_interaction_forces"),
                    ctrl.desired_interaction_forces)
    refs = {names.index(n): float(v) for n, v in cfg.joint_reference_deg.items()}
    stiffness = np.diag(cfg.object_gains().stiffness)
    dist = scenario.disturbance

    def extra(sig):
        t, f = sig["t"], sig.get("interaction_force")
        out = {"controller": {"task": cfg.task, "projector": cfg.projector, "control_period_s": cfg.control_period}}
        q_deg = np.rad2deg(sig["q_arms"])
        err = {n: float(q_deg[-1, names.index(n)] - v) for n, v in cfg.joint_reference_deg.items()}
        out["commanded_joint_errors_final_deg"] = err
        within = np.all([np.abs(q_deg[:, names.index(n)] - v) <= 0.5 for n, v in cfg.joint_reference_deg.items()],
                        axis=0) if err else np.ones(len(t), bool)
        # first time after which every commanded joint stays within 0.5 deg of its reference
        bad = np.nonzero(~within)[0]
        out["commanded_joints_within_0p5deg_time_s"] = float(t[bad[-1] + 1]) if bad.size and bad[-1] + 1 < len(t) \
            else (0.0 if not bad.size else None)
        if f is not None:
            e = np.abs(f - cfg.interaction_force_reference)
            settled = np.nonzero(e <= 0.5)[0]
            if settled.size:
                i0 = settled[0]
                out["interaction_force_settle_time_s"] = float(t[i0])
                out["interaction_force_error_max_after_settle_N"] = float(e[i0:].max())
            else:
                out["interaction_force_settle_time_s"] = None
                out["interaction_force_error_max_after_settle_N"] = float(e.max())
        if dist.enabled:
            i0 = max(0, int(np.searchsorted(t, dist.start_time)) - 1)
            disp = sig["object_position"][-1] - sig["object_position"][i0]
            expected = np.divide(np.asarray(dist.wrench[:3]), stiffness[:3], out=np.full(3, np.nan),
                                 where=stiffness[:3] > 0)
            out["disturbance_displacement_m"] = disp.tolist()
            out["disturbance_expected_displacement_m"] = [None if np.isnan(x) else float(x) for x in expected]
        return out

    return ControllerSetup(controller=ctrl, joint_references_deg=refs,
                           interaction_force_reference=cfg.interaction_force_reference,
                           desired_object_position=lambda t: p_des, extra_metrics=extra)


def _add_distributed(builder, handles, sensor, arm_state_port, scenario: Scenario) -> ControllerSetup:
    from drake_coop.math import stability
    from drake_coop.math.distributed_planner import measured_internal_force
    from drake_coop.math.trajectories import contact_task_profile, square_path
    from drake_coop.plant.builder import OBJECT_CONTACT_RADIUS, wall_face_x
    from drake_coop.systems.distributed_impedance import add_distributed_impedance
    from drake_coop.systems.trajectory_source import QuinticTrajectorySource

    cfg, task = scenario.controller.distributed, scenario.task
    x0, y0, th0 = (float(v) for v in scenario.initial.object_pose)
    holds, force_traj = [], None
    if task.kind == "transport":
        path = square_path(center=(x0, y0), theta0=th0, side=task.side, segment_duration=task.segment_duration,
                           angle_deg=task.angle_deg, pause=task.pause)
        wall = None
    else:
        touch_x = wall_face_x(handles) - OBJECT_CONTACT_RADIUS[scenario.world.object]
        path, force_traj, holds = contact_task_profile(
            start=(x0, y0, th0), touch_x=touch_x, approach_duration=task.approach_duration,
            wall_forces=task.wall_forces, ramp_duration=task.ramp_duration, hold_duration=task.hold_duration,
            pause=task.pause or 0.3)
        wall = (-1.0, 0.0)  # the wall pushes the object toward −x
    ctrl = add_distributed_impedance(builder, handles, grasp_forces_port=sensor.get_output_port_grasp_forces(),
                                     config=cfg, wall_normal=wall,
                                     initial_internal_force=scenario.initial.contact_preload,
                                     initial_object_pose=(x0, y0, th0))
    src = builder.AddSystem(QuinticTrajectorySource(path))
    src.set_name("desired_object_trajectory")
    builder.Connect(src.get_output_port(), ctrl.desired_object_state)
    builder.Connect(_constant(builder, [cfg.internal_force], "desired_internal_force"), ctrl.desired_internal_force)
    if force_traj is not None:
        # the environment's wrench on the object: (−F_wall, 0, 0)
        from drake_coop.math.trajectories import PiecewiseQuintic

        wrench = PiecewiseQuintic(force_traj.t, np.column_stack([-force_traj.q[:, 0], np.zeros((len(force_traj.t), 2))]))
        fsrc = builder.AddSystem(QuinticTrajectorySource(wrench, with_derivatives=False))
        fsrc.set_name("desired_external_force")
        builder.Connect(fsrc.get_output_port(), ctrl.desired_external_force)
    else:
        builder.Connect(_constant(builder, np.zeros(3), "desired_external_force"), ctrl.desired_external_force)

    # Stability conditions of the scenario's gains (Szewczyk Eqs. 24-25 per force loop, Eq. 44).
    conditions = {}
    for arm in ("arm1", "arm2"):
        for comp in ("x", "y"):
            g = getattr(cfg.gains(arm), comp)
            if g.force_gain > 0:
                r = stability.force_loop_conditions(g.mass, g.damping, g.stiffness, g.force_gain)
                conditions[f"F_{comp}^{arm[-1]} Eqs. (24)-(25)"] = {"ok": r.ok, "margin": r.margin}
    r_half = float(np.linalg.norm(ctrl.planner_math.r_O[0]))
    if task.kind == "transport" and cfg.force_controlled() == [1]:
        r = stability.planar_stiffness_condition(cfg.arm1.x.stiffness, cfg.arm2.x.stiffness, cfg.arm2.y.stiffness,
                                                 cfg.internal_force, r_half)
        conditions["Eq. (44)"] = {"ok": r.ok, "margin": r.margin}

    def desired(t):
        return path.value(t)[0]

    def extra(sig):
        t = sig["t"]
        des = np.array([desired(ti) for ti in t])
        R = sig["object_rotation"]
        theta = np.arctan2(R[:, 1, 0], R[:, 0, 0])
        th_err = np.abs(np.angle(np.exp(1j * (theta - des[:, 2]))))
        pos_err = np.linalg.norm(sig["object_position"][:, :2] - des[:, :2], axis=1)
        eta = np.array([measured_internal_force(F[:, :2], P[:, :2])
                        for F, P in zip(sig["contact_forces"], sig["contact_points"])])
        eta_err = np.abs(eta - cfg.internal_force)
        out = {"controller": {"type": "distributed_impedance", "control_period_s": cfg.control_period,
                              "frame_mode": cfg.frame_mode, "force_controlled_components": cfg.force_controlled()},
               "stability_conditions": conditions,
               "internal_force_final_N": float(eta[-1])}
        if task.kind == "transport":
            # exclude the start/stop transients: a window after every knot where the path starts or stops
            knots = path.t
            mask = np.ones(len(t), bool)
            for tk in knots:
                mask &= ~((t >= tk) & (t < tk + task.transient_window))
            mask &= t >= knots[1]  # before the first motion starts nothing is planned
            out.update({
                "object_position_error_max_m": float(pos_err.max()),
                "object_position_error_final_m": float(pos_err[-1]),
                "object_orientation_error_max_rad": float(th_err.max()),
                "internal_force_error_max_N": float(eta_err[mask].max()),
                "internal_force_error_max_including_transients_N": float(eta_err.max()),
            })
        else:
            # the wall's push on the object (measured from the plant's contact results), and as a
            # cross-check the fingers' net +x push (equal at rest: quasi-static balance)
            F_wall = -sig["wall_force"][:, 0]
            F_fingers = sig["contact_forces"][:, :, 0].sum(axis=1)
            cf, ifs, qs = [], [], []
            for (ts, te, F) in holds:
                i = min(int(np.searchsorted(t, te)) - 1, len(t) - 1)
                cf.append(abs(F_wall[i] - F))
                qs.append(abs(F_fingers[i] - F_wall[i]))
                ifs.append(float(eta_err[i]))
            out.update({
                "contact_force_error_final_N": float(max(cf)),
                "internal_force_error_final_N": float(max(ifs)),
                "contact_force_errors_per_hold_N": [float(x) for x in cf],
                "internal_force_errors_per_hold_N": ifs,
                "wall_force_final_N": float(F_wall[-1]),
                "quasi_static_balance_error_max_N": float(max(qs)),
            })
        sig["internal_force"] = eta
        return out

    def extra_plots(sig, out_dir, name):
        t = sig["t"]
        des = np.array([desired(ti) for ti in t])
        R = sig["object_rotation"]
        actual = np.column_stack([sig["object_position"][:, :2], np.arctan2(R[:, 1, 0], R[:, 0, 0])])
        eta = np.array([measured_internal_force(F[:, :2], P[:, :2])
                        for F, P in zip(sig["contact_forces"], sig["contact_points"])])
        paths = [out_dir / "object_tracking.png", out_dir / "internal_force.png"]
        plots.planar_tracking(paths[0], t, actual, des, title=f"{name}: object x, y, θ (Fig. 12b-d)")
        plots.force_tracking(paths[1], t, eta, cfg.internal_force, ylabel="internal force η [N]",
                             title=f"{name}: internal force (Fig. 12a / 13)")
        if "wall_force" in sig:
            paths.append(out_dir / "contact_force.png")
            plots.force_tracking(paths[2], t, -sig["wall_force"][:, 0],
                                 np.array([force_traj.value(ti)[0][0] for ti in t]), ylabel="contact force [N]",
                                 title=f"{name}: contact force on the wall (Fig. 13)")
        return paths

    return ControllerSetup(controller=ctrl, interaction_force_reference=None,
                           desired_object_position=lambda t: np.r_[desired(t)[:2], 0.0], extra_metrics=extra,
                           extra_plots=extra_plots, interaction_force_plot=False, stability_conditions=conditions,
                           hold_time=max(path.end_time, force_traj.end_time if force_traj is not None else 0.0))


#: Controller adders by ``controller.type``.
CONTROLLERS: dict[str, Callable] = {"joint_pd": _add_joint_pd, "object_impedance": _add_object_impedance,
                                    "distributed_impedance": _add_distributed}


@dc.dataclass
class Built:
    """A scenario's diagram and the handles a run needs."""

    scenario: Scenario
    diagram: object
    handles: object
    sensor: object
    setup: ControllerSetup
    loggers: dict
    meshcat: object = None


def build(scenario: Scenario, *, meshcat=None, loggers: bool = True) -> Built:
    """Builds the scenario's diagram (world, force sensor, controller, loggers, optional Meshcat).

    ``loggers=False`` leaves out the signal loggers and measurement-only systems (linear
    analysis: every system must then convert to AutoDiffXd).
    """
    builder = DiagramBuilder()
    w = scenario.world
    if w.model_set == "abdallah":
        q0 = np.deg2rad(scenario.initial.q_deg) if scenario.initial.q_deg else None
        handles = add_abdallah_world(builder, grasp=w.grasp, object_joint=w.object_joint, q0=q0,
                                     object_offset=w.object_offset)
    else:
        contact = scenario.task.kind == "contact"
        handles = add_planar_cell(builder, object=w.object, grasp=w.grasp, object_pose=scenario.initial.object_pose,
                                  initial_squeeze=scenario.initial.contact_preload, wall_contact=contact,
                                  elbows=tuple(scenario.initial.elbows), wall_stiffness=scenario.task.wall_stiffness,
                                  wall_dissipation=scenario.task.wall_dissipation)
    sensor = add_grasp_force_sensor(builder, handles)
    selector = add_arm_state_selector(builder, handles)
    setup = CONTROLLERS[scenario.controller.type](builder, handles, sensor, selector.get_output_port(), scenario)
    if scenario.disturbance.enabled:
        from drake_coop.systems.disturbance import ObjectWrenchDisturbance

        dist = builder.AddSystem(ObjectWrenchDisturbance(handles.object_body, scenario.disturbance.wrench,
                                                         scenario.disturbance.start_time))
        dist.set_name("object_disturbance")
        builder.Connect(dist.get_output_port(), handles.plant.get_applied_spatial_force_input_port())
    period = scenario.simulation.log_period
    with_loggers = loggers
    loggers = {}
    if with_loggers:
        loggers["state"] = LogVectorOutput(handles.plant.get_state_output_port(), builder, period)
        loggers["grasp_forces"] = LogVectorOutput(sensor.get_output_port_grasp_forces(), builder, period)
    if with_loggers and w.model_set == "planar_cell" and scenario.task.kind == "contact":
        from drake_coop.systems.disturbance import ContactForceReader

        reader = builder.AddSystem(ContactForceReader(handles.plant, handles.object_body))
        reader.set_name("wall_force_reader")
        builder.Connect(handles.plant.get_contact_results_output_port(), reader.get_input_port())
        loggers["wall_force"] = LogVectorOutput(reader.get_output_port(), builder, period)
    if meshcat is not None:
        viz.set_scene(meshcat, handles.model_set)
        viz.add_visualizer(builder, handles.scene_graph, meshcat, scenario.visualization.frame_rate)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "scenario")
    return Built(scenario, diagram, handles, sensor, setup, loggers, meshcat)


def make_simulator(built: Built) -> Simulator:
    """A Simulator with the scenario's integrator settings."""
    sim_cfg = built.scenario.simulation
    simulator = Simulator(built.diagram)
    ResetIntegratorFromFlags(simulator, sim_cfg.integrator, sim_cfg.max_step)
    from drake_coop.scenario import FIXED_STEP_INTEGRATORS

    if sim_cfg.integrator not in FIXED_STEP_INTEGRATORS:
        simulator.get_mutable_integrator().set_target_accuracy(sim_cfg.accuracy)
    simulator.Initialize()
    return simulator


def simulate(built: Built, *, duration: float | None = None, progress: bool = True) -> dict:
    """Simulates and returns the logged signals (see :func:`signals`), with wall time and RTF.

    Raises:
        SimulationError: the simulation failed (Drake's C++ failures arrive as SystemExit).
    """
    duration = built.scenario.simulation.duration if duration is None else float(duration)
    simulator = make_simulator(built)
    last = [time.perf_counter()]
    start = last[0]

    def monitor(root_context):
        now = time.perf_counter()
        if progress and now - last[0] > 2.0:
            t = root_context.get_time()
            print(f"  t = {t:6.2f} / {duration:.2f} s ({100 * t / duration:5.1f} %), "
                  f"real-time factor {t / (now - start):.2f}", file=sys.stderr, flush=True)
            last[0] = now
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    try:
        simulator.AdvanceTo(duration)
    except (SystemExit, RuntimeError) as err:
        t = simulator.get_context().get_time()
        raise SimulationError(f"simulation of '{built.scenario.name}' failed at t = {t:.4f} s: {err}") from None
    wall = time.perf_counter() - start
    out = signals(built, simulator.get_context())
    out["wall_time_s"] = wall
    out["real_time_factor"] = duration / wall if wall > 0 else float("inf")
    out["sim_time_s"] = duration
    return out


def signals(built: Built, root_context) -> dict:
    """Logged signals as arrays: t, q/v of the arms, object pose, contact points and forces."""
    h = built.handles
    plant = h.plant
    state = built.loggers["state"].FindLog(root_context)
    forces = built.loggers["grasp_forces"].FindLog(root_context)
    t = state.sample_times()
    x = state.data().T
    nq = plant.num_positions()
    ctx = plant.CreateDefaultContext()
    p_obj, rpy_obj, R_obj, p_contacts = [], [], [], []
    for xi in x:
        plant.SetPositions(ctx, xi[:nq])
        X = plant.EvalBodyPoseInWorld(ctx, h.object_body)
        p_obj.append(X.translation())
        R_obj.append(X.rotation().matrix())
        rpy_obj.append(RollPitchYaw(X.rotation()).vector())
        p_contacts.append([c.object_frame.CalcPoseInWorld(ctx).translation() for c in h.contacts])
    f = forces.data().T
    dims = [c.dim for c in h.contacts]
    offsets = np.cumsum([0] + dims)
    f_lin = np.stack([f[:, offsets[i]:offsets[i] + 3] for i in range(len(dims))], axis=1)
    p_contacts = np.array(p_contacts)
    out = {
        "t": t,
        "q_arms": x[:, h.arm_position_indices],
        "v_arms": x[:, nq + h.arm_velocity_indices],
        "object_position": np.array(p_obj),
        "object_rpy": np.array(rpy_obj),
        "object_rotation": np.array(R_obj),
        "contact_points": p_contacts,
        "contact_forces": f_lin,
        "grasp_forces": f,
    }
    if "wall_force" in built.loggers:
        out["wall_force"] = built.loggers["wall_force"].FindLog(root_context).data().T
    if len(h.contacts) == 2:
        out["interaction_force"] = np.array([
            interaction_force(fl[0], fl[1], pc[0], pc[1]) for fl, pc in zip(f_lin, p_contacts)])
    return out


def _rotation_angle_deg(R_a, R_b) -> float:
    c = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))


def metrics(built: Built, sig: dict) -> dict:
    """The common metrics of every run plus the controller's own (``extra_metrics``)."""
    h, setup = built.handles, built.setup
    t = sig["t"]
    p = sig["object_position"]
    p_des = np.array([setup.desired_object_position(ti) for ti in t]) if setup.desired_object_position \
        else np.broadcast_to(p[0], p.shape)
    err = np.linalg.norm(p - p_des, axis=1)
    out = {
        "scenario": built.scenario.name,
        "sim_time_s": sig["sim_time_s"],
        "wall_time_s": sig["wall_time_s"],
        "real_time_factor": sig["real_time_factor"],
        "q_final_deg": np.rad2deg(sig["q_arms"][-1]).tolist(),
        "object_position_final_m": p[-1].tolist(),
        "object_position_error_max_m": float(err.max()),
        "object_position_error_final_m": float(err[-1]),
        "object_rotation_change_deg": _rotation_angle_deg(sig["object_rotation"][0], sig["object_rotation"][-1]),
        "contact_forces_final_N": {c.name: sig["contact_forces"][-1, i].tolist() for i, c in enumerate(h.contacts)},
        "grasp_force_sum_final_N": sig["contact_forces"][-1].sum(axis=0).tolist(),
    }
    if "interaction_force" in sig:
        out["interaction_force_final_N"] = float(sig["interaction_force"][-1])
    if setup.extra_metrics is not None:
        out.update(setup.extra_metrics(sig))
    return out


def write_plots(built: Built, sig: dict, out_dir: pathlib.Path) -> list[pathlib.Path]:
    """Joint angles, object pose and interaction force plots (PNG)."""
    h, setup = built.handles, built.setup
    names = [j.name() for j in h.arm_joints]
    paths = [out_dir / "joint_angles.png", out_dir / "object_pose.png"]
    plots.joint_angles(paths[0], sig["t"], np.rad2deg(sig["q_arms"]), names=names,
                       bold=tuple(setup.joint_references_deg), references=setup.joint_references_deg,
                       title=f"{built.scenario.name}: joint angles")
    plots.object_pose(paths[1], sig["t"], sig["object_position"], np.rad2deg(sig["object_rpy"]),
                      title=f"{built.scenario.name}: object pose")
    if "interaction_force" in sig and setup.interaction_force_plot:
        paths.append(out_dir / "interaction_force.png")
        plots.interaction_force(paths[-1], sig["t"], sig["interaction_force"],
                                reference=setup.interaction_force_reference,
                                title=f"{built.scenario.name}: interaction force f_12")
    if setup.extra_plots is not None:
        paths.extend(setup.extra_plots(sig, out_dir, built.scenario.name))
    return paths


def run(scenario: Scenario, out_dir, *, duration: float | None = None, meshcat: bool = True,
        progress: bool = True) -> dict:
    """Runs a scenario and writes metrics.json, signals.npz, PNG plots and replay.html into out_dir.

    Returns:
        The metrics dict (also written to metrics.json).
    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    mc = viz.start_meshcat() if meshcat else None
    built = build(scenario, meshcat=mc)
    if mc is not None:
        mc.StartRecording(frames_per_second=scenario.visualization.frame_rate, set_visualizations_while_recording=False)
    sig = simulate(built, duration=duration, progress=progress)
    result = metrics(built, sig)
    np.savez_compressed(out_dir / "signals.npz", **{k: v for k, v in sig.items() if isinstance(v, np.ndarray)})
    files = write_plots(built, sig, out_dir)
    if mc is not None:
        step = max(1, int(round(1.0 / (scenario.visualization.frame_rate * scenario.simulation.log_period))))
        viz.add_force_arrows(mc, sig["t"][::step], sig["contact_points"][::step], sig["contact_forces"][::step],
                             [c.name for c in built.handles.contacts], scenario.visualization.force_arrow_scale)
        mc.StopRecording()
        mc.PublishRecording()
        (out_dir / "replay.html").write_text(mc.StaticHtml())
        files.append(out_dir / "replay.html")
    result["files"] = [str(f) for f in files]
    (out_dir / "metrics.json").write_text(json.dumps(result, indent=2))
    return result
