"""Configuration of Abdallah's controller: the scenario's ``controller.object_impedance`` block.

:class:`ObjectImpedanceConfig` holds the gains and options (Table II defaults) and builds the
per-tick :class:`~drake_coop.math.object_impedance_law.ObjectImpedanceLaw` for a world.
Re-exported by :mod:`drake_coop.systems.object_impedance`.
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the field types.

import dataclasses as dc
import typing
from typing import Any

import numpy as np

from drake_coop._schema import check_types
from drake_coop.errors import ConfigError
from drake_coop.math.control import JointImpedanceGains, ObjectImpedanceGains
from drake_coop.math.grasp import ContactKind
from drake_coop.math.object_impedance_law import ANNIHILATORS, PROJECTORS, ObjectImpedanceLaw

__all__ = ["ObjectImpedanceConfig", "grasp_offsets_from_world"]


@dc.dataclass
class ObjectImpedanceConfig:
    """Gains and options of Abdallah's controller; YAML-loadable (defaults: Table II values; the
    step references of Sec. VII-B are in :meth:`abdallah_sec_vii_b` and the scenario files).

    Attributes:
        task: "pose", "position" or "orientation" (the DOFs of the primary task, Sec. IV).
        projector: "dynamic" (inertia-weighted) or "orthogonal" (Eq. 21 as printed).
        include_contact_torque: keep τ_f in the secondary law (Eq. 22 as printed).
        annihilator: "explicit" (Sec. IV) or "numeric".
        pinv_damping: damped-least-squares λ of Ĵ⁺ (0 = exact).
        object_inertia, object_damping, object_stiffness: diagonals of M_o [kg, kg·m²],
            B_o [N·s/m, N·m·s/rad], K_o [N/m, N·m/rad], order (x, y, z, rx, ry, rz).
        joint_inertia: "M" (M_j = M, Table II) or "diagonal" (then joint_inertia_diagonal).
        joint_inertia_diagonal: M_j diagonal [kg·m²] when joint_inertia is "diagonal".
        joint_damping: B_j = joint_damping·I [N·m·s/rad] (Table II: 20, all joints).
        joint_stiffness: nonzero diagonal entries of K_j by joint name [N·m/rad] (Table II:
            q1 and q9 at 600).
        joint_reference_deg: joint references by name [deg]; other joints: initial angles.
        internal_force_kp: k_P [m/(s²·N)].
        internal_force_ki: k_I [m/(s³·N)].
        internal_force_integral_limit: anti-windup clamp [N·s].
        internal_force_components: "squeeze" (Eq. 15 as printed) or "all" (the same P law on the
            whole internal wrench of a two-hand grasp; see ObjectImpedanceLaw).
        internal_torque_kp: k_R [rad/(s²·N·m)] of the relative-rotation part ("all").
        internal_shear_damping, internal_torque_damping: an extension (not in the paper):
            relative-velocity damping k_V, k_Ω [1/s] of the lateral shear and the relative
            rotation of the two hands ("all"; 0 = off, the paper's law). The force P law's only
            damping there is the grasp's own, ζ = c √(k_R / (2 k)) = 0.011 for Sec. VII-B's
            bushing; these add ≈ k/ω to ζ (:func:`~drake_coop.math.control.internal_wrench_command`,
            diagrams/README.md "Damping the internal motion").
        interaction_force_reference: f*_12 [N] (Sec. VII-B: 20 N).
        interaction_force_prefilter_s: an extension (not in the paper): f*_ij goes from the
            squeeze the grasp starts with (``initial.contact_preload``) to f* through a
            critically damped second-order prefilter of this time constant [s],
            f*(t) = f₀ + (f* − f₀)(1 − (1 + t/τ) e^(−t/τ)), instead of the paper's step (0);
            it shapes the reference, not the loop
            (:func:`~drake_coop.controllers.spec.shaped_step`).
        desired_position: object position reference [m]; empty = initial estimate.
        desired_rpy_deg: object xyz-Euler reference [deg]; empty = initial estimate.
        desired_wrench: the desired wrench F* of Eq. (22) (f [N], τ [N·m]); empty = zero.
        object_mass: the controller's model of the object's mass m in Eq. (18) [kg]; null = the
            plant's (a robustness study sets the plant's ``world.object_mass`` apart from it).
        grasp_offset_errors: errors of the controller's model of the grasp points on the
            object, per contact (x, y, z) in the hand frame [m], flattened (6 for two hands);
            empty = exact.
        control_period: 0 = continuous controller; > 0: sampled with a zero-order hold [s].
        follow_task: the desired pose follows the scenario's transport task (the square path
            in the bar's horizontal plane, :mod:`drake_coop.controllers._transport`) instead of
            the constant desired_position / desired_rpy_deg.
        trajectory_feedforward: with follow_task, add F*_ff = −((M_o + Λ°) ÿ_d + B_o ẏ_d +
            (0; ω_d × I° ω_d)) to F* so that Eq. (1) is an impedance about the moving reference
            (an extension of the paper, Λ° = diag(m I, I°) the object's inertia that Eq. (18)'s
            estimate adds to M_o, :func:`~drake_coop.math.control.trajectory_feedforward_wrench`);
            false = Eq. (1) as printed (it lags the path by about K_o⁻¹(B_o ẏ_d + m ÿ_d)).
    """

    task: str = "position"
    projector: str = "dynamic"
    include_contact_torque: bool = True
    annihilator: str = "explicit"
    pinv_damping: float = 0.0
    object_inertia: list[float] = dc.field(default_factory=lambda: [1.0] * 6)
    object_damping: list[float] = dc.field(default_factory=lambda: [30.0] * 3 + [3.0] * 3)
    object_stiffness: list[float] = dc.field(default_factory=lambda: [200.0] * 3 + [5.0] * 3)
    joint_inertia: str = "M"
    joint_inertia_diagonal: list[float] = dc.field(default_factory=list)
    joint_damping: float = 20.0
    # Drake's YAML loader merges mappings into the defaults, so these default to empty (a file
    # that names q1 only must not inherit q9): see abdallah_sec_vii_b() for Table II.
    joint_stiffness: dict[str, float] = dc.field(default_factory=dict)
    joint_reference_deg: dict[str, float] = dc.field(default_factory=dict)
    internal_force_kp: float = 0.2
    internal_force_ki: float = 0.0
    internal_force_integral_limit: float = 100.0
    internal_force_components: str = "squeeze"
    internal_torque_kp: float = 0.0
    internal_shear_damping: float = 0.0
    internal_torque_damping: float = 0.0
    interaction_force_reference: float = 20.0
    interaction_force_prefilter_s: float = 0.0
    desired_position: list[float] = dc.field(default_factory=list)
    desired_rpy_deg: list[float] = dc.field(default_factory=list)
    desired_wrench: list[float] = dc.field(default_factory=list)
    object_mass: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    grasp_offset_errors: list[float] = dc.field(default_factory=list)
    control_period: float = 0.0
    follow_task: bool = False
    trajectory_feedforward: bool = True

    @classmethod
    def abdallah_sec_vii_b(cls, **overrides) -> "ObjectImpedanceConfig":
        """The experiment of Abdallah Sec. VII-B with Table II gains (position-only task, step
        references q1 = 30°, q9 = −10° through K_j11 = K_j99 = 600, f*_12 = 20 N), with the
        internal-force loop on the whole internal wrench (see ObjectImpedanceLaw), without the
        relative-velocity damping extension (diagrams/abdallah_position_only ships it on: pass
        ``internal_shear_damping=20.0, internal_torque_damping=10.0`` for the same law)."""
        base: dict[str, Any] = dict(
            joint_stiffness={"q1": 600.0, "q9": 600.0},
            joint_reference_deg={"q1": 30.0, "q9": -10.0},
            internal_force_components="all",
            internal_torque_kp=0.2,
        )
        base.update(overrides)
        return cls(**base)

    def validate(self, where="controller.object_impedance", joint_names=None):
        """Raises ConfigError naming the field; builds (and so checks) the gain objects."""
        check_types(self, where)  # a str or bool set from Python: refused by name
        for name, choices in (
            ("task", ("pose", "position", "orientation")),
            ("projector", PROJECTORS),
            ("internal_force_components", ("squeeze", "all")),
            ("annihilator", ANNIHILATORS),
            ("joint_inertia", ("M", "diagonal")),
        ):
            if getattr(self, name) not in choices:
                raise ConfigError(
                    f"{where}.{name}: expected one of {list(choices)}, got {getattr(self, name)!r}"
                )
        for name, strict in (
            ("object_inertia", True),
            ("object_damping", False),
            ("object_stiffness", False),
        ):
            values = getattr(self, name)
            if len(values) != 6:
                raise ConfigError(f"{where}.{name}: expected 6 diagonal entries, got {len(values)}")
            for i, v in enumerate(values):
                if not (v > 0.0 if strict else v >= 0.0):
                    raise ConfigError(
                        f"{where}.{name}[{i}]: expected {'> 0' if strict else '>= 0'} (a diagonal "
                        f"gain of Eq. 22 must be positive {'' if strict else 'semi'}definite), "
                        f"got {v!r}"
                    )
        for joint, v in self.joint_stiffness.items():
            if not v >= 0.0:
                raise ConfigError(f"{where}.joint_stiffness.{joint}: expected >= 0, got {v!r}")
        for i, v in enumerate(self.joint_inertia_diagonal):
            if not v > 0.0:
                raise ConfigError(f"{where}.joint_inertia_diagonal[{i}]: expected > 0, got {v!r}")
        for name in (
            "pinv_damping",
            "joint_damping",
            "internal_force_kp",
            "internal_force_ki",
            "internal_torque_kp",
            "internal_shear_damping",
            "internal_torque_damping",
            "internal_force_integral_limit",
            "interaction_force_prefilter_s",
            "control_period",
        ):
            if not getattr(self, name) >= 0.0:
                raise ConfigError(f"{where}.{name}: expected >= 0, got {getattr(self, name)!r}")
        for name in ("internal_shear_damping", "internal_torque_damping"):
            if getattr(self, name) > 0.0 and self.internal_force_components != "all":
                raise ConfigError(
                    f"{where}.{name}: relative-velocity damping acts on the internal wrench of a "
                    "two-hand grasp and needs internal_force_components 'all', got "
                    f"{self.internal_force_components!r}"
                )
        if self.desired_position and len(self.desired_position) != 3:
            raise ConfigError(
                f"{where}.desired_position: expected 3 values [m], got {len(self.desired_position)}"
            )
        if self.object_mass is not None and not self.object_mass > 0.0:
            raise ConfigError(f"{where}.object_mass: expected > 0 [kg], got {self.object_mass!r}")
        if self.grasp_offset_errors and len(self.grasp_offset_errors) % 3:
            raise ConfigError(
                f"{where}.grasp_offset_errors: expected 3 values per contact [m], got "
                f"{len(self.grasp_offset_errors)}"
            )
        if self.desired_wrench and len(self.desired_wrench) != 6:
            raise ConfigError(
                f"{where}.desired_wrench: expected 6 values (force [N], torque [N·m]), got "
                f"{len(self.desired_wrench)}"
            )
        if self.desired_rpy_deg and len(self.desired_rpy_deg) != 3:
            raise ConfigError(
                f"{where}.desired_rpy_deg: expected 3 values [deg], got {len(self.desired_rpy_deg)}"
            )
        if joint_names is not None:
            for field in ("joint_stiffness", "joint_reference_deg"):
                for name in getattr(self, field):
                    if name not in joint_names:
                        raise ConfigError(
                            f"{where}.{field}: unknown joint {name!r}; joints are "
                            f"{list(joint_names)}"
                        )
            self.object_gains()
            self.joint_gains(joint_names)

    def object_gains(self) -> ObjectImpedanceGains:
        """The object impedance (M_o, B_o, K_o; Abdallah Eq. 1), validated."""
        try:
            return ObjectImpedanceGains(
                self.object_inertia, self.object_damping, self.object_stiffness
            )
        except ConfigError as err:
            raise ConfigError(f"controller.object_impedance: {err}") from None

    def joint_gains(self, joint_names) -> JointImpedanceGains:
        """The secondary joint impedance (M_j, B_j, K_j; Abdallah Eq. 21) for the world's joints
        ``joint_names`` (stiffness 0 where a joint is not named)."""
        n = len(joint_names)
        K = [float(self.joint_stiffness.get(name, 0.0)) for name in joint_names]
        inertia = "M" if self.joint_inertia == "M" else list(self.joint_inertia_diagonal)
        try:
            return JointImpedanceGains(inertia, [self.joint_damping] * n, K, n)
        except ConfigError as err:
            raise ConfigError(f"controller.object_impedance: {err}") from None

    def law(self, world, *, grasp_offsets=None, pairs=None) -> ObjectImpedanceLaw:
        """The per-tick law for a world of hand grasps, any number of arms (joint gains by
        :attr:`~drake_coop.plant.world.WorldHandles.joint_names`), or the finger world, whose
        controller passes its own ``grasp_offsets`` and ``pairs``."""
        names = world.joint_names
        k = len(world.contacts)
        if pairs is None:
            pairs = [(0, 1)] if k == 2 else [(i, j) for i in range(k) for j in range(i + 1, k)]
        if grasp_offsets is None:
            grasp_offsets = self._model_grasp_offsets(world)
        return ObjectImpedanceLaw(
            num_joints=len(names),
            grasp=ContactKind.common(c.kind for c in world.contacts),
            num_contacts=k,
            task=self.task,
            object_gains=self.object_gains(),
            joint_gains=self.joint_gains(names),
            projector=self.projector,
            annihilator=self.annihilator,
            pinv_damping=self.pinv_damping,
            include_contact_torque=self.include_contact_torque,
            mass=self.object_mass
            if self.object_mass is not None
            else world.object_body.default_mass(),
            gravity=world.plant.gravity_field().gravity_vector(),
            grasp_offsets=grasp_offsets,
            pairs=pairs,
            k_p=self.internal_force_kp,
            k_i=self.internal_force_ki,
            integral_limit=self.internal_force_integral_limit,
            internal_components=self.internal_force_components,
            k_r=self.internal_torque_kp,
            k_v=self.internal_shear_damping,
            k_w=self.internal_torque_damping,
        )

    def _model_grasp_offsets(self, world):
        """The controller's X_HO per contact: the world's, its translations off by
        ``grasp_offset_errors``."""
        offsets = grasp_offsets_from_world(world)
        err = np.asarray(self.grasp_offset_errors, float).reshape(-1, 3)
        if not err.size:
            return offsets
        if err.shape[0] != len(offsets):
            raise ConfigError(
                f"controller.object_impedance.grasp_offset_errors: expected 3 values for each of "
                f"the {len(offsets)} contacts, got {err.size}"
            )
        return [(p + e, R) for (p, R), e in zip(offsets, err)]

    def joint_reference(self, joint_names, q0) -> np.ndarray:
        """q* [rad]: the named references, the initial angles elsewhere."""
        q = np.array(q0, dtype=float).copy()
        for i, name in enumerate(joint_names):
            if name in self.joint_reference_deg:
                q[i] = np.deg2rad(self.joint_reference_deg[name])
        return q


def grasp_offsets_from_world(world, context=None):
    """X_HO per contact (object frame in the robot's grasp frame) at the world's default state."""
    plant = world.plant
    ctx = context if context is not None else plant.CreateDefaultContext()
    X_WO = plant.EvalBodyPoseInWorld(ctx, world.object_body)
    out = []
    for c in world.contacts:
        X_HO = c.robot_frame.CalcPoseInWorld(ctx).inverse() @ X_WO
        out.append((X_HO.translation(), X_HO.rotation().matrix()))
    return out
