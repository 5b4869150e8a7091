"""``controller.type: distributed_impedance_3d`` — Szewczyk's distributed impedance in 3-D on the
two arms holding an object with hand grasps (the humanoid, two Pandas, a user's arms): one 6-D
impedance controller per arm and the shared SE(3) reference planner
(:func:`drake_coop.systems.distributed_impedance_3d.add_distributed_impedance_3d`).

The block is :class:`~drake_coop.systems.distributed_impedance_3d.DistributedImpedance3dConfig`;
the scenario's ``task`` (kind ``transport``) gives the desired object motion: the square path
lifted to the bar's horizontal plane (:mod:`drake_coop.controllers._transport`).
"""

from __future__ import annotations

import numpy as np

from drake_coop.controllers._transport import transport_metrics, transport_path
from drake_coop.controllers.spec import (
    AddRequest,
    ControllerSetup,
    ControllerSpec,
    LiveControl,
    constant_source,
)
from drake_coop.errors import ConfigError
from drake_coop.math import stability
from drake_coop.systems._distributed_common import tick_systems
from drake_coop.systems.distributed_impedance_3d import (
    COMPONENTS,
    DistributedImpedance3dConfig,
    add_distributed_impedance_3d,
)

__all__ = ["SPEC", "stability_conditions"]


def stability_conditions(config: DistributedImpedance3dConfig, world, planner) -> dict:
    """Szewczyk's conditions in 3-D for the configured gains: Eqs. (24)–(25) per force-controlled
    hand-frame component, and Eq. (21), the stiffness condition of the hand grasp at the initial
    pose (:func:`~drake_coop.math.stability.hand_stiffness_condition`).

    Returns:
        {name: {"ok": bool, "margin": float}}.
    """
    out = {}
    arms = [c.name for c in world.contacts]
    for arm in arms:
        for comp in COMPONENTS:
            g = getattr(config.gains(arm), comp)
            if g.force_gain > 0:
                r = stability.force_loop_conditions(g.mass, g.damping, g.stiffness, g.force_gain)
                out[f"{arm}.{comp} Eqs. (24)-(25)"] = {"ok": r.ok, "margin": r.margin}
    plant = world.plant
    X = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), world.object_body)
    R_o = X.rotation().matrix()
    r = planner.r_O @ R_o.T
    rotations = np.array([R_o @ R for R in planner.R_OG])
    F, _ = planner.desired_wrenches(
        R_o, np.zeros(3), np.zeros(3), np.zeros(3), config.internal_force, np.zeros(6)
    )
    free = set(config.force_controlled(arms))
    selection = [
        6 * k + j
        for k, arm in enumerate(arms)
        for j, comp in enumerate(COMPONENTS)
        if f"{arm}.{comp}" not in free
    ]
    stiffness = [getattr(config.gains(arm), comp).stiffness for arm in arms for comp in COMPONENTS]
    r21 = stability.hand_stiffness_condition(
        r, rotations, selection, np.array(stiffness)[selection], wrenches=F
    )
    out["Eq. (21)"] = {"ok": r21.ok, "margin": r21.margin}
    return out


class DistributedImpedance3dSpec(ControllerSpec):
    name = "distributed_impedance_3d"
    config_type = DistributedImpedance3dConfig
    per_arm = True
    description = (
        "Szewczyk's distributed impedance in 3-D: one 6-D controller per arm, shared SE(3) planner"
    )

    def check_world(self, config, world, where):
        """Two arms, each holding the object with one hand grasp (6-D contact)."""
        kinds = {c.kind.name for c in world.contacts}
        if len(world.contacts) != 2 or kinds != {"HAND"}:
            raise ConfigError(
                f"{where}: the 3-D distributed impedance drives two arms with one hand grasp "
                f"each (its planner squeezes along the hand-hand axis); the world has "
                f"{len(world.contacts)} contacts of kinds {sorted(kinds)}"
            )
        config.check_arms([c.name for c in world.contacts], where)

    def check_scenario(self, config, scenario, where):
        super().check_scenario(config, scenario, where)
        if scenario.task.kind != "transport":
            raise ConfigError(
                f"task.kind: controller 'distributed_impedance_3d' runs the transport task, got "
                f"{scenario.task.kind!r}"
            )
        if scenario.world.grasp.model != "bushing":
            raise ConfigError(
                f"world.grasp.model: controller 'distributed_impedance_3d' reads the hands' "
                f"bushing wrenches; expected 'bushing', got {scenario.world.grasp.model!r}"
            )

    def contact_preload(self, config) -> float:
        # an established grasp: the squeeze f12 = 2 eta and the bar's weight
        return 2.0 * float(config.internal_force)

    def add(self, request: AddRequest) -> ControllerSetup:
        b, world, cfg = request.builder, request.world, request.config
        task = request.scenario.task
        path = transport_path(world, task)
        q0, qd0, qdd0 = path.value(0.0)
        ctrl = add_distributed_impedance_3d(
            b,
            world,
            grasp_forces_port=request.grasp_forces(),
            config=cfg,
            initial_object_state=np.concatenate([q0, qd0, qdd0]),
            actuation_port=request.actuation(),
            effort_limits=request.effort_limits,
            driven_arms=request.driven_arms,
            one_system=cfg.one_system and request.float_run,
        )
        b.Connect(
            request.nudged(
                request.trajectory("desired_object_trajectory", path),
                "object_reference_nudge",
                LiveControl(
                    "offset",
                    ("nudge x", "nudge y", "nudge z", "nudge roll", "nudge pitch", "nudge yaw"),
                    role="object_nudge",
                ),
            ),
            ctrl.desired_object_state,
        )
        b.Connect(
            request.reference(
                "desired_internal_force",
                [cfg.internal_force],
                # the guard watches f12 = 2 eta (the transport's common squeeze)
                control=LiveControl("force", ("eta",), role="internal_force", guard_scale=2.0),
            ),
            ctrl.desired_internal_force,
        )
        b.Connect(
            constant_source(b, np.zeros(6), "desired_external_force"),
            ctrl.desired_external_force,
        )
        conditions = stability_conditions(cfg, world, ctrl.planner_math)
        f12_ref = 2.0 * cfg.internal_force  # η̃ per hand is f12 / 2

        def extra(sig):
            out = {
                "controller": {
                    "type": self.name,
                    "control_period_s": cfg.control_period,
                    "force_controlled_components": cfg.force_controlled(
                        [c.name for c in world.contacts]
                    ),
                },
                "stability_conditions": conditions,
            }
            out.update(transport_metrics(sig, path, task, f12_ref))
            return out

        def extra_plots(sig, out_dir, name):
            from drake_coop import plots

            p = out_dir / "internal_force.png"
            plots.force_tracking(
                p,
                sig["t"],
                sig["interaction_force"],
                f12_ref,
                ylabel="interaction force f12 [N]",
                title=f"{name}: internal force (f12 = 2 eta)",
            )
            return [p]

        return ControllerSetup(
            controller=ctrl,
            actuation=ctrl.actuation,
            interaction_force_reference=None,
            desired_object_position=lambda t: path.value(t)[0][:3],
            extra_metrics=extra,
            extra_plots=extra_plots,
            interaction_force_plot=False,
            stability_conditions=conditions,
            hold_time=path.end_time,
            internal_force_scale=1.0,
            internal_force_reference=f12_ref,
            saturation=list(ctrl.torque_saturated.values()),
            tick_systems=tick_systems(ctrl, cfg.control_period),
        )


SPEC = DistributedImpedance3dSpec()
