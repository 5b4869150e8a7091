"""``controller.type: object_impedance`` — Abdallah's object impedance with a closed-chain task
definition (:func:`drake_coop.systems.object_impedance.add_object_impedance_controller`).

The block is :class:`~drake_coop.systems.object_impedance.ObjectImpedanceConfig`. The references
are constant: the desired object pose (default: the initial estimate), zero desired wrench, the
joint references and the interaction-force reference f*_12.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RollPitchYaw

from drake_coop.controllers._transport import transport_metrics, transport_path
from drake_coop.controllers.spec import (
    TASK_ENTRIES,
    AddRequest,
    ControllerSetup,
    ControllerSpec,
    LiveControl,
    constant_source,
)
from drake_coop.errors import ConfigError
from drake_coop.math import null_space, numerical_rank
from drake_coop.systems.object_impedance import (
    ObjectImpedanceConfig,
    add_object_impedance_controller,
)
from drake_coop.systems.trajectory_source import ObjectTrajectoryReference

__all__ = ["SPEC"]

#: A commanded joint counts as at its reference within this band [deg] (Abdallah Sec. VII-B).
JOINT_BAND_DEG = 0.5
#: The interaction force counts as settled within this band of f*_12 [N].
FORCE_BAND_N = 0.5


class ObjectImpedanceSpec(ControllerSpec):
    name = "object_impedance"
    config_type = ObjectImpedanceConfig
    description = "Abdallah's object impedance with closed-chain task definition"
    runs_tick_safety = True

    def check_scenario(self, config, scenario, where):
        super().check_scenario(config, scenario, where)
        if scenario.world.grasp.model == "rigid":
            # measured: on the 1 ms SAP plant the 1 kHz controller diverges (t = 0.95 s, NaN
            # state): its grasp-force compensation, one sample late, acts on stiff constraints
            raise ConfigError(
                "world.grasp.model: 'rigid' is not supported with controller 'object_impedance' "
                "(the sampled controller diverges on the weld-constrained SAP plant); use 'bushing'"
            )
        if config.follow_task and scenario.task.kind != "transport":
            raise ConfigError(
                f"{where}.follow_task: the desired pose follows the transport task; expected "
                f"task.kind 'transport', got {scenario.task.kind!r}"
            )

    def check_world(self, config, world, where):
        """Hand grasps on at least two arms, the gains' joint names among the world's, and a
        closed-chain null space for the secondary joint task when it has stiffness."""
        kinds = sorted({c.kind.name for c in world.contacts})
        if len(world.contacts) < 2 or kinds != ["HAND"]:
            raise ConfigError(
                f"{where}: Abdallah's object impedance needs at least two hand grasps (6-D "
                f"contacts); the world has {len(world.contacts)} contacts of kinds {kinds}"
            )
        # the gains are built (and so their definiteness checked) with the world's joint names
        config.validate(where, joint_names=world.joint_names)
        stiffened = sorted(n for n, k in config.joint_stiffness.items() if k != 0.0)
        if stiffened:
            dim = closed_chain_null_space(config, world)["null_space_dimension"]
            if dim == 0:
                n = world.num_arm_dofs
                raise ConfigError(
                    f"{where}.joint_stiffness: the world leaves no closed-chain joint null space "
                    f"for the secondary task ({len(world.contacts)} hand grasps on {n} joints, "
                    f"task '{config.task}': E·J has full rank {n}), so joints {stiffened} "
                    "cannot be stiffened; remove joint_stiffness and joint_reference_deg to run "
                    "the primary task alone"
                )

    def add(self, request: AddRequest) -> ControllerSetup:
        b, world, cfg = request.builder, request.world, request.config
        ctrl = add_object_impedance_controller(
            b,
            world,
            arm_state_port=request.arm_state_port,
            grasp_forces_port=request.grasp_forces(),
            config=cfg,
            actuation_port=request.actuation(),
            effort_limits=request.effort_limits,
            safety=request.tick_safety,
        )
        plant = world.plant
        ctx = plant.CreateDefaultContext()
        X_WO = plant.EvalBodyPoseInWorld(ctx, world.object_body)
        p_des = (
            np.array(cfg.desired_position, float) if cfg.desired_position else X_WO.translation()
        )
        rpy_des = (
            np.deg2rad(cfg.desired_rpy_deg)
            if cfg.desired_rpy_deg
            else RollPitchYaw(X_WO.rotation()).vector()
        )
        names = world.joint_names
        q0 = plant.GetPositions(ctx)[world.arm_position_indices]
        q_ref = cfg.joint_reference(names, q0)
        F_des = np.array(cfg.desired_wrench, float) if cfg.desired_wrench else np.zeros(6)
        task = request.scenario.task
        path = transport_path(world, task) if cfg.follow_task else None
        if path is not None:
            G = world.object_body.CalcSpatialInertiaInBodyFrame(ctx)
            ref = b.AddSystem(
                ObjectTrajectoryReference(
                    path,
                    cfg.object_gains() if cfg.trajectory_feedforward else None,
                    F_des,
                    mass=cfg.object_mass if cfg.object_mass is not None else G.get_mass(),
                    inertia=G.CalcRotationalInertia().CopyToFullMatrix3(),
                )
            )
            ref.set_name("desired_object_trajectory")
            b.Connect(ref.get_output_port_desired_object_pose(), ctrl.desired_object_pose)
            b.Connect(ref.get_output_port_desired_wrench(), ctrl.desired_wrench)
        else:
            b.Connect(
                request.reference(
                    "desired_object_pose",
                    np.r_[p_des, rpy_des],
                    control=LiveControl(
                        "pose",
                        ("x", "y", "z", "roll", "pitch", "yaw"),
                        entries=TASK_ENTRIES[cfg.task],
                        role="object_pose",
                    ),
                ),
                ctrl.desired_object_pose,
            )
            b.Connect(constant_source(b, F_des, "desired_wrench"), ctrl.desired_wrench)
        refs = {names.index(n): float(v) for n, v in cfg.joint_reference_deg.items()}
        stiffened = tuple(i for i, n in enumerate(names) if cfg.joint_stiffness.get(n, 0.0) != 0.0)
        b.Connect(
            request.reference(
                "joint_reference",
                q_ref,
                control=LiveControl(
                    "joints",
                    tuple(names[i] for i in stiffened),
                    entries=stiffened,
                    role="joint_reference",
                )
                if stiffened
                else None,
            ),
            ctrl.joint_reference,
        )
        n_pairs = ctrl.desired_interaction_forces.size()
        b.Connect(
            request.reference(
                "desired_interaction_forces",
                [cfg.interaction_force_reference] * n_pairs,
                tau=cfg.interaction_force_prefilter_s,
                start=request.scenario.contact_preload,  # from the squeeze the grasp starts with
                control=LiveControl(
                    "force",
                    tuple(f"f*_{i + 1}{i + 2}" for i in range(n_pairs)),
                    role="internal_force",
                ),
            ),
            ctrl.desired_interaction_forces,
        )
        model = ctrl.arm_model if ctrl.arm_model is not None else ctrl.kinematics.model
        null = _null_space(ctrl.law, model, q0)  # at the start pose
        stiffness = np.diag(cfg.object_gains().stiffness)
        dist = request.scenario.disturbance

        def extra(sig):
            t, f = sig["t"], sig.get("interaction_force")
            out = {
                "controller": {
                    "task": cfg.task,
                    "projector": cfg.projector,
                    "control_period_s": cfg.control_period,
                },
                # dim null(Ĵ) of the secondary task at the start (0: no joint task possible)
                "closed_chain_null_space_dimension": null["null_space_dimension"],
            }
            q_deg = np.rad2deg(sig["q_arms"])
            err = {
                n: float(q_deg[-1, names.index(n)] - v) for n, v in cfg.joint_reference_deg.items()
            }
            out["commanded_joint_errors_final_deg"] = err
            within = (
                np.all(
                    [
                        np.abs(q_deg[:, names.index(n)] - v) <= JOINT_BAND_DEG
                        for n, v in cfg.joint_reference_deg.items()
                    ],
                    axis=0,
                )
                if err
                else np.ones(len(t), bool)
            )
            # first time after which every commanded joint stays within the band of its reference
            bad = np.nonzero(~within)[0]
            out["commanded_joints_within_0p5deg_time_s"] = (
                float(t[bad[-1] + 1])
                if bad.size and bad[-1] + 1 < len(t)
                else (0.0 if not bad.size else None)
            )
            if f is not None:
                out.update(settling_metrics(t, f, cfg.interaction_force_reference, FORCE_BAND_N))
            if path is not None:
                # the moving reference: the transport metrics shared with the distributed
                # controller (orientation in rad, f12 outside start and stop)
                out.update(transport_metrics(sig, path, task, cfg.interaction_force_reference))
            # orientation error against the desired orientation (controlled by pose and
            # orientation tasks only)
            elif cfg.task in ("pose", "orientation"):
                R_des = RollPitchYaw(rpy_des).ToRotationMatrix().matrix()
                ang = np.array([_angle_deg(R_des, R) for R in sig["object_rotation"]])
                out["object_orientation_error_max_deg"] = float(ang.max())
                out["object_orientation_error_final_deg"] = float(ang[-1])
            else:
                out["object_orientation_error_max_deg"] = None
                out["object_orientation_error_final_deg"] = None
                out["metrics_notes"] = {
                    k: f"the orientation is not controlled (task: {cfg.task})"
                    for k in (
                        "object_orientation_error_max_deg",
                        "object_orientation_error_final_deg",
                    )
                }
            if dist.enabled:
                i0 = max(0, int(np.searchsorted(t, dist.start_time)) - 1)
                disp = sig["object_position"][-1] - sig["object_position"][i0]
                expected = np.divide(
                    np.asarray(dist.wrench[:3]),
                    stiffness[:3],
                    out=np.full(3, np.nan),
                    where=stiffness[:3] > 0,
                )
                out["disturbance_displacement_m"] = disp.tolist()
                out["disturbance_expected_displacement_m"] = [
                    None if np.isnan(x) else float(x) for x in expected
                ]
            return out

        def structural_zeros(context):
            return _expected_structural_zeros(ctrl, world, context)

        return ControllerSetup(
            controller=ctrl,
            actuation=ctrl.actuation,
            joint_references_deg=refs,
            interaction_force_reference=cfg.interaction_force_reference,
            desired_object_position=(lambda t: path.value(t)[0][:3])
            if path is not None
            else (lambda t: p_des),
            extra_metrics=extra,
            structural_zeros=structural_zeros,
            internal_force_scale=1.0 if len(world.contacts) == 2 else None,
            internal_force_reference=cfg.interaction_force_reference,
            saturation=[ctrl.torque_saturated],
            hold_time=path.end_time if path is not None else 0.0,
            tick_systems=[ctrl.tick] if ctrl.tick is not None else [],
        )


def _angle_deg(R_a, R_b) -> float:
    """The rotation angle between two rotation matrices [deg]."""
    c = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))


def settling_metrics(t, f, reference: float, band: float) -> dict:
    """Settling of the interaction force f12 to its reference (Abdallah Sec. VII-B, Fig. 5).

    ``interaction_force_settle_time_s`` is the last exit from the ±``band`` band (from then on
    f12 stays inside; None if it never settles), ``..._error_max_after_settle_N`` the largest
    error after it, ``..._peak_N`` the largest f12 and ``..._overshoot_N`` the peak over the
    reference (0 when it never exceeds it)."""
    if len(t) == 0:
        return {
            "interaction_force_settle_time_s": None,
            "interaction_force_error_max_after_settle_N": None,
            "interaction_force_peak_N": None,
            "interaction_force_overshoot_N": None,
        }
    e = np.abs(f - reference)
    outside = np.nonzero(e > band)[0]
    if not outside.size:
        i0 = 0
    elif outside[-1] + 1 < len(t):
        i0 = int(outside[-1] + 1)
    else:
        i0 = None
    peak = float(np.max(f))
    return {
        "interaction_force_settle_time_s": None if i0 is None else float(t[i0]),
        "interaction_force_error_max_after_settle_N": float(e.max())
        if i0 is None
        else float(e[i0:].max()),
        "interaction_force_peak_N": peak,
        "interaction_force_overshoot_N": max(0.0, peak - reference),
    }


def _null_space(law, model, q) -> dict:
    """The closed-chain null space of the secondary task at q: its dimension dim null(Ĵ) (Ĵ = E J,
    Abdallah Eq. 10) and the rank of the joint stiffness on it, rank(Nᵀ K_j N)."""
    s = model.evaluate(q, np.zeros(q.size))
    p_O = s.p.mean(axis=0)
    r = s.p - p_O
    E = law.annihilator(r, law.grasp_matrix(r))
    Nb = null_space(E @ s.J)
    dim = Nb.shape[1]
    rank_k = numerical_rank(Nb.T @ law.joint_gains.stiffness @ Nb) if dim else 0
    return {"null_space_dimension": int(dim), "stiffened_directions": int(rank_k)}


def closed_chain_null_space(config, world) -> dict:
    """:func:`_null_space` of ``config``'s law on ``world`` at its start pose (the world's own
    arms model), for the check that a task's joint stiffness has a null space to act in."""
    from drake_coop.plant.arms_plant import make_arms_model_plant
    from drake_coop.systems.arm_model import ArmModel

    model = ArmModel.from_arms_plant(make_arms_model_plant(world, effort_limits=False))
    ctx = world.plant.CreateDefaultContext()
    q = world.plant.GetPositions(ctx)[world.arm_position_indices]
    return _null_space(config.law(world), model, q)


def _expected_structural_zeros(ctrl, world, context) -> dict:
    """The closed loop has a continuum of equilibria along the closed-chain null-space directions
    without joint stiffness: dim null(Ĵ) − rank(Nᵀ K_j N) zero eigenvalues (N a basis of
    null(Ĵ))."""
    plant_ctx = world.plant.GetMyContextFromRoot(context)
    x = world.plant.GetPositionsAndVelocities(plant_ctx)
    out = _null_space(ctrl.law, ctrl.kinematics.model, x[world.arm_position_indices])
    return {
        "count": out["null_space_dimension"] - out["stiffened_directions"],
        **out,
        "reason": "closed-chain null-space directions without joint stiffness (K_j = 0 there): "
        "a continuum of equilibria, each a zero eigenvalue",
    }


SPEC = ObjectImpedanceSpec()
