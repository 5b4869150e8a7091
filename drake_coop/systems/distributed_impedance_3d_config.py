"""Configuration of Szewczyk's 3-D distributed impedance (``controller.distributed_impedance_3d``).

Per hand: six target-impedance components in its hand frame (x, y, z translational; rx, ry, rz
rotational) with optional force loops, and the damping/stiffness of the arm's self-motion.
Re-exported by :mod:`drake_coop.systems.distributed_impedance_3d`.
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the field types.

import dataclasses as dc
import typing

from drake_coop._schema import check_types
from drake_coop.errors import ConfigError
from drake_coop.math.distributed import TargetImpedance
from drake_coop.math.distributed_spatial import SpatialArmImpedanceLaw
from drake_coop.systems.distributed_impedance_config import ComponentGains

__all__ = ["COMPONENTS", "DistributedImpedance3dConfig", "HandGainsConfig"]

#: The six components of a hand's impedance, hand-frame order (linear, angular).
COMPONENTS = ("x", "y", "z", "rx", "ry", "rz")


def _translational():
    return ComponentGains(mass=10.0, stiffness=4000.0, damping=400.0, force_gain=0.0)


def _rotational():
    return ComponentGains(mass=0.1, stiffness=50.0, damping=5.0, force_gain=0.0)


@dc.dataclass
class HandGainsConfig:
    """One hand's target impedance and force loops (Szewczyk Eq. 8 and Fig. 8 in 3-D).

    Attributes:
        x, y, z: translational components along the hand frame's axes: mass [kg], stiffness
            [N/m], damping [N·s/m], force_gain k_F [m/(s·N)].
        rx, ry, rz: rotational components about the hand frame's axes: inertia [kg·m²],
            stiffness [N·m/rad], damping [N·m·s/rad], force_gain [rad/(s·N·m)].
        null_damping: damping of the 7-DOF arm's self-motion [N·m·s/rad].
        null_stiffness: stiffness of the self-motion toward the initial posture [N·m/rad].
    """

    x: ComponentGains = dc.field(default_factory=_translational)
    y: ComponentGains = dc.field(default_factory=_translational)
    z: ComponentGains = dc.field(default_factory=_translational)
    rx: ComponentGains = dc.field(default_factory=_rotational)
    ry: ComponentGains = dc.field(default_factory=_rotational)
    rz: ComponentGains = dc.field(default_factory=_rotational)
    null_damping: float = 5.0
    null_stiffness: float = 20.0

    def components(self) -> list:
        """The six components' gains in the order of :data:`COMPONENTS` (x, y, z, rx, ry, rz)."""
        return [getattr(self, c) for c in COMPONENTS]

    def impedance(self) -> TargetImpedance:
        """The hand's 6-D target impedance (masses, dampings, stiffnesses per component)."""
        g = self.components()
        return TargetImpedance(
            [c.mass for c in g], [c.damping for c in g], [c.stiffness for c in g]
        )

    def law(self, posture) -> SpatialArmImpedanceLaw:
        """The hand's spatial impedance law (Szewczyk Eqs. (8)-(10), Fig. 8, in 3-D) with its
        force gains and the null-space posture task about ``posture`` [rad]."""
        return SpatialArmImpedanceLaw(
            impedance=self.impedance(),
            force_gains=[c.force_gain for c in self.components()],
            null_damping=self.null_damping,
            null_stiffness=self.null_stiffness,
            posture=posture,
        )


@dc.dataclass
class DistributedImpedance3dConfig:
    """3-D distributed impedance of two arms holding an object with hand grasps (YAML-loadable).

    Attributes:
        hand: every arm's gains (:class:`HandGainsConfig`) unless ``hands`` names it.
        hands: per-arm gains by the world's arm (contact) names, e.g. ``{right: ..., left: ...}``.
        internal_force: η̃, each hand's push toward the other [N].
        compensate_contact_deflection: add the grasps' static deflection F̃/k_c to the
            references (bushing grasps).
        control_period: 0 = continuous; > 0 = sampled with zero-order holds [s].
        object_mass: the planner's model of m° in Eq. (13) [kg]; null = the plant's (a
            robustness study sets ``world.object_mass`` apart from it).
        one_system: a sampled run (``drake-coop run``, sweeps) ticks both arms and the planner
            in one compiled system (the same numbers, a fraction of the per-tick Python:
            :mod:`~drake_coop.systems.distributed_tick`); false: one system per
            arm and the planner, the paper's structure (the linear analysis and one arm's
            process over LCM always use that).
    """

    hand: HandGainsConfig = dc.field(default_factory=HandGainsConfig)
    hands: dict[str, HandGainsConfig] = dc.field(default_factory=dict)
    internal_force: float = 20.0
    compensate_contact_deflection: bool = True
    control_period: float = 0.001
    object_mass: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    one_system: bool = True

    def validate(self, where="controller.distributed_impedance_3d"):
        """Raises ConfigError naming ``where`` and the key for any gain out of range."""
        check_types(self, where)  # a str or bool set from Python: refused by name
        if self.object_mass is not None and not self.object_mass > 0.0:
            raise ConfigError(f"{where}.object_mass: expected > 0 [kg], got {self.object_mass!r}")
        if not self.control_period >= 0.0:
            raise ConfigError(
                f"{where}.control_period: expected >= 0 [s], got {self.control_period!r}"
            )
        if not self.internal_force >= 0.0:
            raise ConfigError(
                f"{where}.internal_force: expected >= 0 [N], got {self.internal_force!r}"
            )
        blocks = [("hand", self.hand)] + [(f"hands.{a}", g) for a, g in self.hands.items()]
        for key, g in blocks:
            for comp in COMPONENTS:
                getattr(g, comp).validate(f"{where}.{key}.{comp}")
            for name in ("null_damping", "null_stiffness"):
                if not getattr(g, name) >= 0.0:
                    raise ConfigError(
                        f"{where}.{key}.{name}: expected >= 0, got {getattr(g, name)!r}"
                    )

    def gains(self, arm: str) -> HandGainsConfig:
        """The gains of the arm named ``arm``: ``hands[arm]``, else ``hand``."""
        return self.hands.get(arm, self.hand)

    def check_arms(self, arms, where="controller.distributed_impedance_3d") -> None:
        """Every ``hands`` key names one of the world's arms."""
        unknown = sorted(set(self.hands) - set(arms))
        if unknown:
            raise ConfigError(
                f"{where}.hands: no arm named {unknown} in the world; its arms: {list(arms)}"
            )

    def force_controlled(self, arms=None) -> list[str]:
        """The force-controlled components as "<arm>.<component>" names (``arms``: the world's
        arm names; default: the ``hands`` keys)."""
        return [
            f"{arm}.{comp}"
            for arm in (arms if arms is not None else self.hands)
            for comp in COMPONENTS
            if getattr(self.gains(arm), comp).force_gain > 0.0
        ]
