"""``controller.type: joint_pd`` — the joint-space baseline (gravity and grasp-force
compensation + joint PD), :class:`drake_coop.systems.joint_pd.JointPdController`.

The smallest controller: the worked example of docs/guide/adding_a_controller.md.
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclass field
# types.

import dataclasses as dc

import numpy as np

from drake_coop._schema import check_types
from drake_coop.controllers.spec import AddRequest, ControllerSetup, ControllerSpec, LiveControl
from drake_coop.errors import ConfigError, check_finite
from drake_coop.plant.arms_plant import make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.joint_pd import JointPdController

__all__ = ["JointPdConfig", "SPEC"]


@dc.dataclass
class JointPdConfig:
    """The ``controller.joint_pd`` block.

    Attributes:
        kp: joint stiffness [N·m/rad].
        kd: joint damping [N·m·s/rad].
        q_ref_deg: joint references [deg]; empty = hold the initial configuration.
    """

    kp: float = 400.0
    kd: float = 40.0
    q_ref_deg: list[float] = dc.field(default_factory=list)

    def validate(self, where: str = "controller.joint_pd") -> None:
        """Raises ConfigError naming ``where`` and the key: kp and kd finite and >= 0."""
        check_types(self, where)  # a str or bool set from Python: refused by name
        for name in ("kp", "kd"):
            check_finite(f"{where}.{name}", getattr(self, name))


class JointPdSpec(ControllerSpec):
    name = "joint_pd"
    config_type = JointPdConfig
    description = "joint PD with gravity and grasp-force compensation (baseline)"

    def check_scenario(self, config, scenario, where):
        super().check_scenario(config, scenario, where)
        n = len(scenario.initial.q_deg) if scenario.initial.q_deg else None
        if n is not None and config.q_ref_deg and len(config.q_ref_deg) != n:
            raise ConfigError(
                f"{where}.q_ref_deg: expected {n} angles [deg], got {len(config.q_ref_deg)}"
            )

    def check_world(self, config, world, where):
        n = world.num_arm_dofs
        if config.q_ref_deg and len(config.q_ref_deg) != n:
            raise ConfigError(
                f"{where}.q_ref_deg: expected {n} angles (the arms' joints {world.joint_names}) "
                f"[deg], got {len(config.q_ref_deg)}"
            )

    def add(self, request: AddRequest) -> ControllerSetup:
        b, world, cfg = request.builder, request.world, request.config
        model = ArmModel.from_arms_plant(
            make_arms_model_plant(world, effort_limits=request.effort_limits)
        )
        ctrl = b.AddSystem(JointPdController(model, cfg.kp, cfg.kd))
        ctrl.set_name("joint_pd")
        q0 = world.plant.GetPositions(world.plant.CreateDefaultContext())[
            world.arm_position_indices
        ]
        q_ref = np.deg2rad(cfg.q_ref_deg) if cfg.q_ref_deg else q0
        b.Connect(request.arm_state_port, ctrl.get_input_port_arm_state())
        b.Connect(request.grasp_forces(), ctrl.get_input_port_grasp_forces())
        b.Connect(
            request.reference(
                "joint_reference",
                q_ref,
                control=LiveControl(
                    "joints",
                    tuple(world.joint_names),
                    role="joint_reference",
                ),
            ),
            ctrl.get_input_port_desired_positions(),
        )
        b.Connect(ctrl.get_output_port_actuation(), request.actuation())
        refs = {i: float(np.rad2deg(r)) for i, r in enumerate(q_ref)} if cfg.q_ref_deg else {}
        return ControllerSetup(
            controller=ctrl,
            actuation=ctrl.get_output_port_actuation(),
            joint_references_deg=refs,
            saturation=[ctrl.get_output_port_torque_saturated()],
        )


SPEC = JointPdSpec()
