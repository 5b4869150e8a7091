"""``controller.type: finger_impedance`` — Abdallah's object impedance for three frictional
finger contacts (:class:`drake_coop.systems.finger_impedance.FingerObjectImpedance`): the
position-only task (case D), orientation-only (case C) or the full pose, with the pairwise
interaction forces of Sec. V set directly or derived from the friction cones.

The block is :class:`FingerImpedanceConfig`, the hands' :class:`ObjectImpedanceConfig` fields
plus the friction-derived squeeze and the desired pose trajectory. Metrics add the
friction-cone margins (``friction_margin_min_N``), slip (``slip_detected``, ``slip_onset_s``
from the contact forces reaching the cone; ``slip_onset_plant_s`` from the plant's tangential
contact velocity, for comparison) and ``contact_lost``.
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclass field
# types.

import dataclasses as dc
import typing

import numpy as np
from pydrake.math import RollPitchYaw

from drake_coop.controllers.spec import (
    TASK_ENTRIES,
    AddRequest,
    ControllerSetup,
    ControllerSpec,
    LiveControl,
    constant_source,
)
from drake_coop.errors import ConfigError
from drake_coop.math.grasp import interaction_forces
from drake_coop.math.trajectories import PiecewiseQuintic
from drake_coop.plant.fingers_world import squeeze_pattern
from drake_coop.systems.finger_impedance import (
    FINGER_PAIRS,
    FrictionSqueezePlanner,
    add_finger_impedance_controller,
)
from drake_coop.systems.object_impedance_config import ObjectImpedanceConfig

__all__ = ["FingerImpedanceConfig", "SPEC"]

FINGER_JOINTS = [f"q{i}" for i in range(1, 10)]
#: A contact counts as slipping when its tangential force reaches this fraction of μ f_n ...
SLIP_CONE_FRACTION = 0.98
#: ... for this long [s] (the force-based detection).
SLIP_HOLD_S = 0.005
#: The plant's tangential contact speed above which it slips [m/s] (SAP's regularized stiction
#: creeps at ~2e-5 m/s in a held grasp).
PLANT_SLIP_SPEED = 1e-3
#: The friction-derived references are updated at most this often [s] (the wrench the
#: contacts carry changes at the object's bandwidth, ~2 Hz here).
FRICTION_UPDATE_PERIOD_S = 0.01
#: Interaction-force errors are measured from this time on [s] (start-up transient).
SETTLE_S = 0.3
#: A commanded joint counts as at its reference within this band [deg] (Sec. VII-B).
JOINT_BAND_DEG = 0.5


@dc.dataclass
class FingerImpedanceConfig(ObjectImpedanceConfig):
    """The ``controller.finger_impedance`` block: the hands' gains and options (Table II
    defaults; the joint impedance with ``joint_inertia: diagonal``, since the fingers' M is
    ~1e-4 kg·m²) and:

    Attributes:
        squeeze_source: "reference" (f*_ij = ``interaction_force_reference`` for every pair) or
            "friction" (the smallest squeeze inside every friction cone by
            ``friction_margin``,
            :class:`~drake_coop.systems.finger_impedance.FrictionSqueezePlanner`).
        interaction_force_references: f*_12, f*_23, f*_13 [N]; empty =
            ``interaction_force_reference`` times the object's squeeze pattern (sphere
            (1, 1, 1), box (1, 0, 1): its fingers 2 and 3 share a face).
        friction_margin: the margin of the friction-derived squeeze [N].
        friction_coefficient: the controller's μ; null = the world's.
        orientation_estimate: "integrated" (the rigid fit at the grasp, then Eq. 19's ω
            integrated; right while the contacts roll) or "fit" (the rigid fit of the sensed
            contact points every tick; right only without rolling).
        pose_trajectory: the desired pose's change (Δx, Δy, Δz [m], Δroll, Δpitch, Δyaw [deg])
            from the initial pose, reached on a rest-to-rest quintic; empty = constant.
        pose_trajectory_start_s, pose_trajectory_duration_s: when [s].
    """

    # the fingers' defaults (docs/guide/fingers.md): M_j = I (the fingers' M is ~1e-4 kg·m²),
    # k_P for 1e4 N/m contacts, f*_ij = 10 N, sampled at 1 kHz
    joint_inertia: str = "diagonal"
    joint_inertia_diagonal: list[float] = dc.field(default_factory=lambda: [1.0] * 9)
    internal_force_kp: float = 1.0
    interaction_force_reference: float = 10.0
    control_period: float = 0.001
    squeeze_source: str = "reference"
    interaction_force_references: list[float] = dc.field(default_factory=list)
    orientation_estimate: str = "integrated"
    friction_margin: float = 0.3
    friction_coefficient: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    pose_trajectory: list[float] = dc.field(default_factory=list)
    pose_trajectory_start_s: float = 0.5
    pose_trajectory_duration_s: float = 1.5

    def validate(self, where="controller.finger_impedance", joint_names=None):
        super().validate(where, joint_names)
        if self.orientation_estimate not in ("integrated", "fit"):
            raise ConfigError(
                f"{where}.orientation_estimate: expected 'integrated' or 'fit', got "
                f"{self.orientation_estimate!r}"
            )
        if self.interaction_force_prefilter_s != 0.0:
            raise ConfigError(
                f"{where}.interaction_force_prefilter_s: the squeeze prefilter is not implemented "
                f"for finger grasps; expected 0, got {self.interaction_force_prefilter_s!r}"
            )
        if self.squeeze_source not in ("reference", "friction"):
            raise ConfigError(
                f"{where}.squeeze_source: expected 'reference' or 'friction', got "
                f"{self.squeeze_source!r}"
            )
        if not self.friction_margin >= 0.0:
            raise ConfigError(
                f"{where}.friction_margin: expected >= 0 [N], got {self.friction_margin!r}"
            )
        if self.friction_coefficient is not None and not self.friction_coefficient > 0.0:
            raise ConfigError(
                f"{where}.friction_coefficient: expected > 0, got {self.friction_coefficient!r}"
            )
        if self.interaction_force_references and len(self.interaction_force_references) != 3:
            raise ConfigError(
                f"{where}.interaction_force_references: expected f*_12, f*_23, f*_13 [N], got "
                f"{len(self.interaction_force_references)} values"
            )
        if self.pose_trajectory and len(self.pose_trajectory) != 6:
            raise ConfigError(
                f"{where}.pose_trajectory: expected (dx, dy, dz [m], droll, dpitch, dyaw [deg]), "
                f"got {len(self.pose_trajectory)} values"
            )
        if not (self.pose_trajectory_start_s >= 0.0 and self.pose_trajectory_duration_s > 0.0):
            raise ConfigError(
                f"{where}.pose_trajectory_start_s / _duration_s: expected >= 0 and > 0 [s], got "
                f"{self.pose_trajectory_start_s!r}, {self.pose_trajectory_duration_s!r}"
            )
        if not self.control_period > 0.0:
            raise ConfigError(
                f"{where}.control_period: the finger controller is sampled, expected > 0 [s], "
                f"got {self.control_period!r}"
            )


class FingerImpedanceSpec(ControllerSpec):
    name = "finger_impedance"
    config_type = FingerImpedanceConfig
    description = "Abdallah's object impedance with three frictional finger contacts"

    def check_world(self, config, world, where):
        """Frictional fingertip contacts sensed from the plant's contact results."""
        if not world.frictional_contacts:
            raise ConfigError(
                f"{where}: the finger controller needs frictional fingertip contacts (a fingers "
                f"world); this world's grasps are {world.grasp.model} "
                f"{[c.kind.name for c in world.contacts]} "
                "elements (use object_impedance)"
            )

    def validate(self, config, where):
        config.validate(where)

    def check_scenario(self, config, scenario, where):
        super().check_scenario(config, scenario, where)
        config.validate(where, joint_names=FINGER_JOINTS)

    def contact_preload(self, config) -> float:
        """The squeeze the grasp starts with (null preload): the reference, or for the
        friction-derived squeeze the reference as its starting value."""
        return float(config.interaction_force_reference)

    def add(self, request: AddRequest) -> ControllerSetup:
        b, world, cfg = request.builder, request.world, request.config
        ctrl = add_finger_impedance_controller(
            b,
            world,
            arm_state_port=request.arm_state_port,
            sensor=request.sensor,
            config=cfg,
            actuation_port=request.actuation(),
            effort_limits=request.effort_limits,
            grasp_forces_port=request.grasp_forces(),
        )
        plant = world.plant
        ctx = plant.CreateDefaultContext()
        X_WO = plant.EvalBodyPoseInWorld(ctx, world.object_body)
        x0 = np.r_[X_WO.translation(), RollPitchYaw(X_WO.rotation()).vector()]
        if cfg.desired_position:
            x0[:3] = cfg.desired_position
        if cfg.desired_rpy_deg:
            x0[3:] = np.deg2rad(cfg.desired_rpy_deg)
        if cfg.pose_trajectory:
            dx = np.r_[cfg.pose_trajectory[:3], np.deg2rad(cfg.pose_trajectory[3:])]
            t0, t1 = (
                cfg.pose_trajectory_start_s,
                cfg.pose_trajectory_start_s + (cfg.pose_trajectory_duration_s),
            )
            times = [0.0, t0, t1] if t0 > 0.0 else [0.0, t1]
            points = [x0, x0, x0 + dx] if t0 > 0.0 else [x0, x0 + dx]
            traj = PiecewiseQuintic(times, np.array(points))
            b.Connect(
                request.trajectory("desired_object_pose", traj, with_derivatives=False),
                ctrl.get_input_port_desired_object_pose(),
            )

            def x_des(t):
                return traj.value(t)[0]
        else:
            b.Connect(
                request.reference(
                    "desired_object_pose",
                    x0,
                    control=LiveControl(
                        "pose",
                        ("x", "y", "z", "roll", "pitch", "yaw"),
                        entries=TASK_ENTRIES[cfg.task],
                        role="object_pose",
                    ),
                ),
                ctrl.get_input_port_desired_object_pose(),
            )

            def x_des(t):
                return x0

        F_des = np.array(cfg.desired_wrench, float) if cfg.desired_wrench else np.zeros(6)
        b.Connect(constant_source(b, F_des, "desired_wrench"), ctrl.get_input_port_desired_wrench())
        names = world.joint_names
        q0 = plant.GetPositions(ctx)[world.arm_position_indices]
        b.Connect(
            constant_source(b, cfg.joint_reference(names, q0), "joint_reference"),
            ctrl.get_input_port_joint_reference(),
        )
        mu_world = float(world.finger_grasp.contact.friction)
        pattern = squeeze_pattern(world.finger_grasp.object)
        mu = cfg.friction_coefficient if cfg.friction_coefficient is not None else mu_world
        if cfg.squeeze_source == "friction":
            planner = b.AddSystem(
                FrictionSqueezePlanner(
                    world,
                    mu=mu,
                    margin=cfg.friction_margin,
                    period=max(cfg.control_period, FRICTION_UPDATE_PERIOD_S),
                    initial=cfg.interaction_force_reference,
                    pattern=pattern,
                )
            )
            planner.set_name("friction_squeeze_planner")
            b.Connect(
                request.sensor.get_output_port_contact_points(),
                planner.get_input_port_contact_points(),
            )
            b.Connect(request.grasp_forces(), planner.get_input_port_grasp_forces())
            b.Connect(
                planner.get_output_port_desired_interaction_forces(),
                ctrl.get_input_port_desired_interaction_forces(),
            )
            f_ref = None
        else:
            refs_ij = (
                np.asarray(cfg.interaction_force_references, float)
                if cfg.interaction_force_references
                else cfg.interaction_force_reference * pattern
            )
            b.Connect(
                request.reference(
                    "desired_interaction_forces",
                    refs_ij,
                    control=LiveControl(
                        "force",
                        tuple(f"f*_{k}" for k in range(len(refs_ij))),
                        role="internal_force",
                    ),
                ),
                ctrl.get_input_port_desired_interaction_forces(),
            )
            f_ref = refs_ij
        refs = {names.index(n): float(v) for n, v in cfg.joint_reference_deg.items()}

        def extra(sig):
            return _finger_metrics(sig, cfg, names, mu_world, f_ref, x_des)

        def plots_(sig, out_dir, name):
            return [_friction_plot(sig, mu_world, out_dir / "friction.png", name)]

        return ControllerSetup(
            controller=ctrl,
            actuation=ctrl.get_output_port_actuation(),
            joint_references_deg=refs,
            interaction_force_reference=None if f_ref is None else float(np.max(f_ref)),
            desired_object_position=lambda t: np.asarray(x_des(t))[:3],
            extra_metrics=extra,
            extra_plots=plots_,
            interaction_force_plot=False,
            internal_force_scale=None,
            internal_force_reference=None,
            saturation=[ctrl.get_output_port_torque_saturated()],
            tick_systems=[ctrl],
        )


def _first_sustained(mask, t, hold_s):
    """The first time from which ``mask`` holds for ``hold_s`` [s], or None."""
    n = len(mask)
    i = 0
    while i < n:
        if mask[i]:
            j = i
            while j < n and mask[j]:
                j += 1
            if t[j - 1] - t[i] >= hold_s:
                return float(t[i])
            i = j
        else:
            i += 1
    return None


def _finger_metrics(sig, cfg, names, mu, f_ref, x_des) -> dict:
    """Friction margins, slip, contact loss, interaction forces and the task errors."""
    t = sig["t"]
    out: dict = {
        "controller": {
            "task": cfg.task,
            "squeeze_source": cfg.squeeze_source,
            "control_period_s": cfg.control_period,
        }
    }
    cs = sig.get("contact_state")
    if cs is not None and len(cs) > 1:
        cs, ts = cs[1:], t[1:]  # the first sample precedes the first contact solve
        fn, ft, slip, inc = cs[:, :, 0], cs[:, :, 1], cs[:, :, 2], cs[:, :, 3] > 0.5
        # margins while in contact (a lost contact is reported as such, not as a margin)
        margin = np.where(inc, mu * fn - ft, np.nan)
        touching = inc.any(axis=0)
        out["friction_margin_min_N"] = float(np.nanmin(margin)) if inc.any() else None
        out["friction_margins_min_N"] = [
            float(np.nanmin(margin[:, i])) if touching[i] else None for i in range(inc.shape[1])
        ]
        at_cone = np.any(inc & (ft >= SLIP_CONE_FRACTION * mu * np.maximum(fn, 0.0)) & (fn > 0), 1)
        onset = _first_sustained(at_cone, ts, SLIP_HOLD_S)
        out["slip_detected"] = onset is not None
        out["slip_onset_s"] = onset
        moving = np.any(inc & (slip > PLANT_SLIP_SPEED), axis=1)
        out["slip_onset_plant_s"] = float(ts[np.argmax(moving)]) if moving.any() else None
        lost = ~np.all(inc, axis=1)
        out["contact_lost"] = bool(lost.any())
        out["contact_lost_s"] = float(ts[np.argmax(lost)]) if lost.any() else None
        out["slip_speed_max_mps"] = float(slip.max())
    # the pairwise interaction forces from the sensed forces and contact points (Eq. 15)
    f = sig["contact_forces"]
    p = sig.get("sensed_contact_points", sig["contact_points"])
    fij = np.array(
        [interaction_forces(fk.reshape(9), pk, "point", FINGER_PAIRS) for fk, pk in zip(f, p)]
    )
    if len(fij):
        out["interaction_forces_final_N"] = fij[-1].tolist()
        if f_ref is not None:
            late = t >= SETTLE_S
            out["interaction_force_error_max_after_settle_N"] = (
                float(np.abs(fij[late] - f_ref).max()) if late.any() else None
            )
    q_deg = np.rad2deg(sig["q_arms"])
    err = {n: float(q_deg[-1, names.index(n)] - v) for n, v in cfg.joint_reference_deg.items()}
    out["commanded_joint_errors_final_deg"] = err
    if cfg.task in ("pose", "orientation"):
        ang = []
        for ti, R in zip(t, sig["object_rotation"]):
            R_des = RollPitchYaw(np.asarray(x_des(ti))[3:]).ToRotationMatrix().matrix()
            c = (np.trace(R_des.T @ R) - 1.0) / 2.0
            ang.append(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))
        out["object_orientation_error_max_deg"] = float(np.max(ang))
        out["object_orientation_error_final_deg"] = float(ang[-1])
    return out


def _friction_plot(sig, mu, path, name):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from drake_coop.plots import save_figure

    cs = sig["contact_state"][1:]
    t = sig["t"][1:]
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    for i in range(cs.shape[1]):
        inc = cs[:, i, 3] > 0.5
        m = np.where(inc, mu * cs[:, i, 0] - cs[:, i, 1], np.nan)
        a.plot(t, m, label=f"finger {i + 1}")
        b.semilogy(t, np.maximum(cs[:, i, 2], 1e-7), label=f"finger {i + 1}")
    a.axhline(0.0, color="k", lw=0.8)
    a.set_ylabel("μ f_n − |f_t| [N]")
    a.set_title(f"{name}: friction-cone margins and slip")
    a.legend(fontsize=8)
    a.grid(alpha=0.3)
    b.axhline(PLANT_SLIP_SPEED, color="k", lw=0.8, ls="--")
    b.set_ylabel("slip speed [m/s]")
    b.set_xlabel("t [s]")
    b.grid(alpha=0.3)
    save_figure(fig, path)
    return path


SPEC = FingerImpedanceSpec()
