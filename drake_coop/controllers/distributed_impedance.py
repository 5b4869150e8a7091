"""``controller.type: distributed_impedance`` — Szewczyk's distributed impedance on the planar
cell: one impedance controller per arm and the shared reference planner
(:func:`drake_coop.systems.distributed_impedance.add_distributed_impedance`).

The block is :class:`~drake_coop.systems.distributed_impedance.DistributedImpedanceConfig`; the
scenario's ``task`` chooses the transport (Sec. 5) or contact (Sec. 6) references.
"""

from __future__ import annotations

import numpy as np

from drake_coop.controllers.spec import (
    AddRequest,
    ControllerSetup,
    ControllerSpec,
    LiveControl,
    constant_source,
)
from drake_coop.errors import ConfigError
from drake_coop.math import stability
from drake_coop.math.distributed_planner import measured_internal_force
from drake_coop.math.trajectories import PiecewiseQuintic, contact_task_profile, square_path
from drake_coop.plant.planar_cell import OBJECT_CONTACT_RADIUS, wall_face_x
from drake_coop.systems._distributed_common import tick_systems
from drake_coop.systems.distributed_impedance import (
    DistributedImpedanceConfig,
    add_distributed_impedance,
)

__all__ = ["SPEC"]


class DistributedImpedanceSpec(ControllerSpec):
    name = "distributed_impedance"
    config_type = DistributedImpedanceConfig
    per_arm = True
    description = (
        "Szewczyk's distributed impedance: one controller per arm, shared reference planner"
    )

    def check_world(self, config, world, where):
        """A planar object (Szewczyk's cell: x, y, θ) held by point contacts."""
        if not world.planar or any(c.kind.rows != 3 for c in world.contacts):
            raise ConfigError(
                f"{where}: the planar distributed impedance drives a planar object (a "
                f"PlanarJoint) held by point contacts; the world's object joint is "
                f"{type(world.object_joint).__name__} with contacts "
                f"{[c.kind.name for c in world.contacts]} (use distributed_impedance_3d)"
            )

    def check_scenario(self, config, scenario, where):
        super().check_scenario(config, scenario, where)
        if not config.internal_force > 0.0:
            raise ConfigError(
                f"{where}.internal_force: expected > 0 [N] (point contacts can only push: the "
                f"squeeze keeps both fingertips pressed), got {config.internal_force:g}"
            )

    def contact_preload(self, config) -> float:
        # an established grasp starts with the squeeze the controller regulates
        return float(config.internal_force)

    def add(self, request: AddRequest) -> ControllerSetup:
        b, world, cfg = request.builder, request.world, request.config
        scenario = request.scenario
        task = scenario.task
        x0, y0, th0 = (float(v) for v in scenario.initial.object_pose)
        holds, force_traj = [], None
        if task.kind == "transport":
            path = square_path(
                center=(x0, y0),
                theta0=th0,
                side=task.side,
                segment_duration=task.segment_duration,
                angle_deg=task.angle_deg,
                pause=task.pause,
            )
            wall = None
        else:
            touch_x = wall_face_x(world) - OBJECT_CONTACT_RADIUS[scenario.world.object_name]
            path, force_traj, holds = contact_task_profile(
                start=(x0, y0, th0),
                touch_x=touch_x,
                approach_duration=task.approach_duration,
                wall_forces=task.wall_forces,
                ramp_duration=task.ramp_duration,
                hold_duration=task.hold_duration,
                pause=task.pause or 0.3,
            )
            wall = (-1.0, 0.0)  # the wall pushes the object toward −x
        ctrl = add_distributed_impedance(
            b,
            world,
            grasp_forces_port=request.grasp_forces(),
            config=cfg,
            wall_normal=wall,
            initial_internal_force=scenario.contact_preload,
            initial_object_pose=(x0, y0, th0),
            actuation_port=request.actuation_port,
            effort_limits=request.effort_limits,
            driven_arms=request.driven_arms,
            one_system=cfg.one_system and request.float_run,
        )
        b.Connect(
            request.nudged(
                request.trajectory("desired_object_trajectory", path),
                "object_reference_nudge",
                LiveControl("offset", ("nudge x", "nudge y", "nudge theta"), role="object_nudge"),
            ),
            ctrl.desired_object_state,
        )
        b.Connect(
            request.reference(
                "desired_internal_force",
                [cfg.internal_force],
                control=LiveControl("force", ("eta",), role="internal_force"),
            ),
            ctrl.desired_internal_force,
        )
        if force_traj is not None:
            # the environment's wrench on the object: (−F_wall, 0, 0)
            wrench = PiecewiseQuintic(
                force_traj.t,
                np.column_stack([-force_traj.q[:, 0], np.zeros((len(force_traj.t), 2))]),
            )
            b.Connect(
                request.trajectory("desired_external_force", wrench, with_derivatives=False),
                ctrl.desired_external_force,
            )
        else:
            b.Connect(
                constant_source(b, np.zeros(3), "desired_external_force"),
                ctrl.desired_external_force,
            )

        # Stability conditions of the scenario's gains (Szewczyk Eqs. 24-25 per force loop, Eq. 44).
        conditions = {}
        for arm in ("arm1", "arm2"):
            for comp in ("x", "y"):
                g = getattr(cfg.gains(arm), comp)
                if g.force_gain > 0:
                    r = stability.force_loop_conditions(
                        g.mass, g.damping, g.stiffness, g.force_gain
                    )
                    conditions[f"F_{comp}^{arm[-1]} Eqs. (24)-(25)"] = {
                        "ok": r.ok,
                        "margin": r.margin,
                    }
        r_half = float(np.linalg.norm(ctrl.planner_math.r_O[0]))
        if task.kind == "transport" and cfg.force_controlled() == [1]:
            r = stability.planar_stiffness_condition(
                cfg.arm1.x.stiffness,
                cfg.arm2.x.stiffness,
                cfg.arm2.y.stiffness,
                cfg.internal_force,
                r_half,
            )
            conditions["Eq. (44)"] = {"ok": r.ok, "margin": r.margin}

        def desired(t):
            return path.value(t)[0]

        def internal_force(sig):
            return np.array(
                [
                    measured_internal_force(F[:, :2], P[:, :2])
                    for F, P in zip(sig["contact_forces"], sig["contact_points"])
                ]
            )

        def extra(sig):
            t = sig["t"]
            des = np.array([desired(ti) for ti in t])
            R = sig["object_rotation"]
            theta = np.arctan2(R[:, 1, 0], R[:, 0, 0])
            th_err = np.abs(np.angle(np.exp(1j * (theta - des[:, 2]))))
            pos_err = np.linalg.norm(sig["object_position"][:, :2] - des[:, :2], axis=1)
            eta = internal_force(sig)
            eta_err = np.abs(eta - cfg.internal_force)
            out = {
                "controller": {
                    "type": "distributed_impedance",
                    "control_period_s": cfg.control_period,
                    "frame_mode": cfg.frame_mode,
                    "force_controlled_components": cfg.force_controlled(),
                },
                "stability_conditions": conditions,
                "internal_force_final_N": float(eta[-1]),
            }
            if task.kind == "transport":
                # exclude the start/stop transients: a window after every knot where the path starts
                # or stops
                knots = path.t
                mask = np.ones(len(t), bool)
                for tk in knots:
                    mask &= ~((t >= tk) & (t < tk + task.transient_window))
                mask &= t >= knots[1]  # before the first motion starts nothing is planned
                out.update(
                    {
                        "object_position_error_max_m": float(pos_err.max()),
                        "object_position_error_final_m": float(pos_err[-1]),
                        "object_orientation_error_max_rad": float(th_err.max()),
                        "internal_force_error_max_N": float(eta_err[mask].max())
                        if mask.any()
                        else None,
                        "internal_force_error_max_including_transients_N": float(eta_err.max()),
                    }
                )
                if not mask.any():
                    out["metrics_notes"] = {
                        "internal_force_error_max_N": "no sample outside the start/stop "
                        f"transients: the run ended before t = {knots[1] + task.transient_window:g}"
                        " s (the first motion plus the transient window)"
                    }
            else:
                # the wall's push on the object (measured from the plant's contact results), and as
                # a
                # cross-check the fingers' net +x push (equal at rest: quasi-static balance)
                F_wall = -sig["wall_force"][:, 0]
                F_fingers = sig["contact_forces"][:, :, 0].sum(axis=1)
                cf, ifs, qs = [], [], []
                for _ts, te, F in holds:
                    if te > t[-1]:
                        continue  # a hold the run did not reach the end of
                    i = min(int(np.searchsorted(t, te)) - 1, len(t) - 1)
                    cf.append(abs(F_wall[i] - F))
                    qs.append(abs(F_fingers[i] - F_wall[i]))
                    ifs.append(float(eta_err[i]))
                out.update(
                    {
                        "contact_force_error_final_N": float(max(cf)) if cf else None,
                        "internal_force_error_final_N": float(max(ifs)) if ifs else None,
                        "contact_force_errors_per_hold_N": [float(x) for x in cf],
                        "internal_force_errors_per_hold_N": ifs,
                        "wall_force_final_N": float(F_wall[-1]),
                        "quasi_static_balance_error_max_N": float(max(qs)) if qs else None,
                    }
                )
                if not cf:
                    reason = (
                        f"the run ended (t = {t[-1]:g} s) before the first force hold ended "
                        f"(t = {holds[0][1]:g} s)"
                    )
                    out["metrics_notes"] = {
                        k: reason
                        for k in (
                            "contact_force_error_final_N",
                            "internal_force_error_final_N",
                            "quasi_static_balance_error_max_N",
                        )
                    }
            sig["internal_force"] = eta
            return out

        def extra_plots(sig, out_dir, name):
            from drake_coop import plots

            t = sig["t"]
            des = np.array([desired(ti) for ti in t])
            R = sig["object_rotation"]
            actual = np.column_stack(
                [sig["object_position"][:, :2], np.arctan2(R[:, 1, 0], R[:, 0, 0])]
            )
            eta = internal_force(sig)
            paths = [out_dir / "object_tracking.png", out_dir / "internal_force.png"]
            plots.planar_tracking(
                paths[0], t, actual, des, title=f"{name}: object x, y, θ (Fig. 12b-d)"
            )
            plots.force_tracking(
                paths[1],
                t,
                eta,
                cfg.internal_force,
                ylabel="internal force η [N]",
                title=f"{name}: internal force (Fig. 12a / 13)",
            )
            if "wall_force" in sig:
                paths.append(out_dir / "contact_force.png")
                plots.force_tracking(
                    paths[2],
                    t,
                    -sig["wall_force"][:, 0],
                    np.array([force_traj.value(ti)[0][0] for ti in t]),
                    ylabel="contact force [N]",
                    title=f"{name}: contact force on the wall (Fig. 13)",
                )
            return paths

        def structural_zeros(context):
            k = cfg.free_object_directions
            return (
                {
                    "count": int(k),
                    "reason": "object direction(s) left to the force loops: the purely "
                    "impedance-controlled components give a rank-deficient πW "
                    "(check_force_selection)",
                }
                if k
                else None
            )

        return ControllerSetup(
            controller=ctrl,
            actuation=ctrl.actuation,
            interaction_force_reference=None,
            desired_object_position=lambda t: np.r_[desired(t)[:2], 0.0],
            extra_metrics=extra,
            extra_plots=extra_plots,
            interaction_force_plot=False,
            stability_conditions=conditions,
            hold_time=max(path.end_time, force_traj.end_time if force_traj is not None else 0.0),
            structural_zeros=structural_zeros,
            internal_force_scale=0.5,  # η = (F¹ − F²)·u₁₂ / 2 (measured_internal_force)
            internal_force_reference=cfg.internal_force,
            saturation=list(ctrl.torque_saturated.values()),
            # the wall's push is not measured: its (frictionless, normal) direction is unobserved
            unknown_force_directions=[(1.0, 0.0, 0.0)] if wall is not None else [],
            tick_systems=tick_systems(ctrl, cfg.control_period),
        )


SPEC = DistributedImpedanceSpec()
