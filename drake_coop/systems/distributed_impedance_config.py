"""Configuration of Szewczyk's distributed impedance (``controller.distributed_impedance``).

Per-arm target impedances and force-loop gains (Tables I–II), frame mode, internal load and
sampling. Re-exported by :mod:`drake_coop.systems.distributed_impedance`.
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the field types.

import dataclasses as dc
import typing

from drake_coop._schema import check_types
from drake_coop.errors import ConfigError
from drake_coop.math.distributed import TargetImpedance
from drake_coop.math.distributed_planner import FRAME_MODES, ArmImpedanceLaw

__all__ = ["ArmGainsConfig", "ComponentGains", "DistributedImpedanceConfig"]


@dc.dataclass
class ComponentGains:
    """One row of Szewczyk Tables I–II: target impedance and force-loop gain of one component.

    Attributes:
        mass: mᵢ_β [kg] (the paper's N s²/m).
        stiffness: kᵢ_β [N/m].
        damping: bᵢ_β [N·s/m].
        force_gain: k_Fᵢ_β [m/(s·N)]; 0 = purely impedance controlled.
    """

    mass: float = 45.0
    stiffness: float = 5000.0
    damping: float = 500.0
    force_gain: float = 0.0

    def validate(self, where: str) -> None:
        """mass, stiffness, damping > 0 and force_gain ≥ 0; ``where`` is the block's dotted key."""
        check_types(self, where)  # a str or bool set from Python: refused by name
        for name in ("mass", "stiffness", "damping"):
            if not getattr(self, name) > 0.0:
                raise ConfigError(f"{where}.{name}: expected > 0, got {getattr(self, name)!r}")
        if not self.force_gain >= 0.0:
            raise ConfigError(f"{where}.force_gain: expected >= 0, got {self.force_gain!r}")


@dc.dataclass
class ArmGainsConfig:
    """Gains of one arm's contact-frame components.

    Attributes:
        x: the tangential component's gains.
        y: the normal component's gains.
    """

    x: ComponentGains = dc.field(default_factory=ComponentGains)
    y: ComponentGains = dc.field(default_factory=ComponentGains)

    def impedance(self) -> TargetImpedance:
        """The arm's target impedance of its two contact-frame components (x, y)."""
        return TargetImpedance(
            [self.x.mass, self.y.mass],
            [self.x.damping, self.y.damping],
            [self.x.stiffness, self.y.stiffness],
        )

    def law(self) -> ArmImpedanceLaw:
        """The arm's impedance law (Szewczyk Eqs. (8)-(10), Fig. 8) with the components'
        force gains."""
        return ArmImpedanceLaw(
            impedance=self.impedance(), force_gains=[self.x.force_gain, self.y.force_gain]
        )


@dc.dataclass
class DistributedImpedanceConfig:
    """Distributed impedance gains and options (YAML-loadable; defaults: Szewczyk Table I).

    Attributes:
        arm1, arm2: per-arm gains (Table I: F_x¹, F_y¹, F_x², F_y²; m = 45 in the 30–60 range).
        frame_mode: "object" (frames turn with the object, transport) or "force" (y along F̃,
            contact task).
        internal_force: η̃ [N] (Sec. 5.3: 12 N).
        compensate_contact_deflection: add F̃/k_c of the compliant grasps to the references.
        free_object_directions: object directions left to the force loops in the πW rank check
            (0 for transport; 1 for the contact task, see check_force_selection).
        control_period: 0 = continuous; > 0 = sampled with zero-order holds [s] (paper: 5 ms).
        object_mass: the planner's model of the object's mass m° of Eq. (13) [kg]; null = the
            plant's (a robustness study sets ``world.object_mass`` apart from it).
        one_system: a sampled run (``drake-coop run``, sweeps) ticks both arms and the planner
            in one compiled system (the same numbers, a fraction of the per-tick Python:
            :mod:`~drake_coop.systems.distributed_tick`); false: one system per arm and the
            planner, the paper's structure (the linear analysis and one arm's process over LCM
            always use that).
    """

    arm1: ArmGainsConfig = dc.field(
        default_factory=lambda: ArmGainsConfig(
            x=ComponentGains(45.0, 18900.0, 1260.0, 0.0),
            y=ComponentGains(45.0, 6200.0, 1930.0, 7e-3),
        )
    )
    arm2: ArmGainsConfig = dc.field(
        default_factory=lambda: ArmGainsConfig(
            x=ComponentGains(50.0, 5400.0, 85.0, 0.0), y=ComponentGains(50.0, 6100.0, 170.0, 0.0)
        )
    )
    frame_mode: str = "object"
    internal_force: float = 12.0
    compensate_contact_deflection: bool = True
    free_object_directions: int = 0
    control_period: float = 0.005
    object_mass: typing.Optional[float] = None  # noqa: UP045 - read by yaml_load_typed
    one_system: bool = True

    def validate(self, where="controller.distributed_impedance"):
        """Raises ConfigError naming ``where`` and the key for any gain out of range."""
        check_types(self, where)  # a str or bool set from Python: refused by name
        if self.frame_mode not in FRAME_MODES:
            raise ConfigError(
                f"{where}.frame_mode: expected one of {list(FRAME_MODES)}, got {self.frame_mode!r}"
            )
        if self.object_mass is not None and not self.object_mass > 0.0:
            raise ConfigError(f"{where}.object_mass: expected > 0 [kg], got {self.object_mass!r}")
        if not self.control_period >= 0.0:
            raise ConfigError(
                f"{where}.control_period: expected >= 0 [s], got {self.control_period!r}"
            )
        if self.free_object_directions not in (0, 1, 2):
            raise ConfigError(
                f"{where}.free_object_directions: expected 0, 1 or 2, got "
                f"{self.free_object_directions!r}"
            )
        for arm in ("arm1", "arm2"):
            for comp in ("x", "y"):
                getattr(getattr(self, arm), comp).validate(f"{where}.{arm}.{comp}")

    def gains(self, arm: str) -> ArmGainsConfig:
        """The gains block of ``arm`` ("arm1" or "arm2")."""
        return getattr(self, arm)

    def force_controlled(self) -> list[int]:
        """Stacked contact-frame component indices (x¹, y¹, x², y²) with a force loop."""
        out = []
        for k, arm in enumerate(("arm1", "arm2")):
            for j, comp in enumerate(("x", "y")):
                if getattr(self.gains(arm), comp).force_gain > 0.0:
                    out.append(2 * k + j)
        return out
