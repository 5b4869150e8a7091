"""Tutorial: add a controller type of your own, then run scenarios of that type.

A controller type is a :class:`~drake_coop.controllers.spec.ControllerSpec`: its name (the
scenario's ``controller.type``), its configuration dataclass (the ``controller.<name>`` block,
validated with one-line errors), what it needs of a world (read from the world's structure),
and ``add(request)``, which adds its Drake systems to the diagram and returns a
:class:`~drake_coop.controllers.spec.ControllerSetup`. Inside the package a type is one module
in ``drake_coop/controllers/``; from your own code, :func:`drake_coop.controllers.registry.register`
adds it. Runner, metrics, plots, ``analyze`` and sweeps then treat it like a shipped type.

The controller here is a Cartesian hand spring: each hand is held at its start position by a
spring-damper in the world frame, with gravity and grasp-force compensation,

    tau = -tau_g(q) + J^T f + J_p^T (K (p0 - p) - D J_p qdot) - B qdot

(J the stacked contact Jacobians, f the measured grasp forces on the object, J_p their
translational rows; B damps the motions the springs leave free: the hands' rotation and each
arm's null space). We run it on the humanoid holding the bar and check that the bar stays
within 2 mm of where it started, and that a bad gain is refused by name.

Run:  python docs/tutorials/add_a_controller_type.py [--duration 1] [--out out/tutorial_controller]
"""

import argparse
import dataclasses as dc
import json
import pathlib

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_coop.controllers import registry
from drake_coop.controllers.spec import ControllerSetup, ControllerSpec
from drake_coop.errors import ConfigError
from drake_coop.plant.arms_plant import make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel


@dc.dataclass
class HandSpringConfig:
    """The ``controller.hand_spring`` block.

    Attributes:
        stiffness: K, each hand's translational spring [N/m].
        damping: D, its damper [N*s/m].
        joint_damping: B [N*m*s/rad].
    """

    stiffness: float = 2000.0
    damping: float = 100.0
    joint_damping: float = 5.0

    def validate(self, where: str = "controller.hand_spring") -> None:
        for name in ("stiffness", "damping", "joint_damping"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0.0):
                raise ConfigError(f"{where}.{name}: expected a finite value >= 0, got {v!r}")


class HandSpring(LeafSystem):
    """The law above. Ports: ``arm_state`` (q, qdot, papers' order), ``grasp_forces`` (the
    contacts' forces on the object); ``actuation`` [N*m]."""

    def __init__(self, model: ArmModel, p0, stiffness: float, damping: float, joint_damping):
        super().__init__()
        self._model, self._p0 = model, np.asarray(p0, float)
        self._k, self._d, self._b = float(stiffness), float(damping), float(joint_damping)
        n = model.n
        self._state = self.DeclareVectorInputPort("arm_state", 2 * n)
        self._forces = self.DeclareVectorInputPort("grasp_forces", int(sum(model.dims)))
        self.DeclareVectorOutputPort("actuation", n, self._calc)
        # the translational rows of each contact in the stacked Jacobian
        starts = np.cumsum([0, *model.dims[:-1]])
        self._rows = np.concatenate([np.arange(s, s + 3) for s in starts])

    def _calc(self, context, output):
        x = self._state.Eval(context)
        n = self._model.n
        q, v = x[:n], x[n:]
        s = self._model.evaluate(q, v)
        tau_g = self._model.plant.CalcGravityGeneralizedForces(self._model.context)
        Jp = s.J[self._rows]
        spring = self._k * (self._p0 - s.p).reshape(-1) - self._d * (Jp @ v)
        f = self._forces.Eval(context)
        output.SetFromVector(-tau_g + s.J.T @ f + Jp.T @ spring - self._b * v)


class HandSpringSpec(ControllerSpec):
    name = "hand_spring"
    config_type = HandSpringConfig
    description = "each hand held at its start position by a Cartesian spring (tutorial)"

    def check_world(self, config, world, where):
        if not world.contacts:
            raise ConfigError(f"{where}: the hand spring needs at least one grasp contact")

    def add(self, request):
        b, world, cfg = request.builder, request.world, request.config
        model = ArmModel.from_arms_plant(make_arms_model_plant(world))
        q0 = world.plant.GetPositions(world.plant.CreateDefaultContext())
        q0 = q0[world.arm_position_indices]
        p0 = model.evaluate(q0, np.zeros_like(q0)).p  # each contact frame's start position
        ctrl = b.AddSystem(HandSpring(model, p0, cfg.stiffness, cfg.damping, cfg.joint_damping))
        ctrl.set_name("hand_spring")
        b.Connect(request.arm_state_port, ctrl.get_input_port(0))
        b.Connect(request.grasp_forces(), ctrl.get_input_port(1))
        actuation = request.actuation_port or world.plant.get_actuation_input_port()
        b.Connect(ctrl.get_output_port(0), actuation)
        return ControllerSetup(controller=ctrl, actuation=ctrl.get_output_port(0))


SCENARIO = """\
description: "the humanoid holds the bar with two Cartesian hand springs"
world:
  model_set: abdallah
  object: bar
  grasp: {model: bushing, translational_stiffness: 2.0e+4, translational_damping: 150.0,
          rotational_stiffness: 500.0, rotational_damping: 0.8}
controller:
  type: hand_spring
  hand_spring: {stiffness: 2000.0, damping: 100.0}
simulation: {duration: 1.0, integrator: semi_explicit_euler, max_step: 0.001}
"""


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--out", default="out/tutorial_controller")
    args = parser.parse_args(argv)
    from drake_coop.runner import run
    from drake_coop.scenario import load_scenario_text

    registry.register(HandSpringSpec())  # now a scenario may say controller.type: hand_spring
    scenario = load_scenario_text(SCENARIO, filename="hand_spring.yaml")
    metrics = run(
        scenario, pathlib.Path(args.out), duration=args.duration, meshcat=False, progress=False
    )
    try:  # a bad gain: one line naming the file and the key
        load_scenario_text(SCENARIO.replace("damping: 100.0", "damping: -1.0"), filename="bad.yaml")
        refused = None
    except ConfigError as err:
        refused = str(err)
    summary = {
        "status": metrics["status"],
        "object_position_error_max_m": metrics["object_position_error_max_m"],
        "types": registry.available(),
        "bad_gain": refused,
    }
    print(json.dumps(summary, indent=2))
    return summary


if __name__ == "__main__":
    main()
