"""Szewczyk's distributed impedance as one system (systems/distributed_tick.py) gives the
per-arm systems' numbers: in closed loop on the shipped planar (transport, contact with the
wall) and 3-D (humanoid, two Pandas) scenarios, unsaturated and with a squeeze that clips joints
(δ held, flags logged), every logged signal agrees; each arm's torques depend on its own arm's
joints and contact force only; the runner builds it for runs only (the linear analysis keeps the
per-arm systems, which convert to AutoDiffXd); it refuses what it cannot tick."""

import numpy as np
import pytest

from drake_coop.errors import ConfigError
from drake_coop.math.fast import available
from drake_coop.runner import build, simulate
from drake_coop.runner.report import with_duration
from drake_coop.scenario import load_scenario
from drake_coop.systems.distributed_tick import DistributedImpedance3dTick, TickArm

pytestmark = pytest.mark.skipif(not available(), reason="the one-system tick needs numba")

#: One system against the per-arm systems in closed loop: the same kernels on the same inputs.
ATOL_SIGNALS = 1e-10
DURATION_S = 0.3
#: η̃ [N] large enough that the arms clip joints within DURATION_S (humanoid, planar cell).
SATURATING_SQUEEZE_N = {"szewczyk_humanoid_transport": 400.0, "szewczyk_transport": 400.0}
ONE_SYSTEM = {
    "distributed_impedance": "DistributedImpedanceTick",
    "distributed_impedance_3d": "DistributedImpedance3dTick",
}


def _signals(name, one_system, squeeze=None):
    s = with_duration(load_scenario(name), DURATION_S)
    s.controller.config.one_system = one_system
    if squeeze is not None:
        s.controller.config.internal_force = squeeze
    built = build(s)
    kinds = {type(x).__name__ for x in built.diagram.GetSystems()}
    assert (ONE_SYSTEM[s.controller.type] in kinds) == one_system, kinds
    return simulate(built, progress=False)


@pytest.mark.parametrize(
    "name,squeeze",
    [
        ("szewczyk_humanoid_transport", None),
        ("szewczyk_humanoid_transport", SATURATING_SQUEEZE_N["szewczyk_humanoid_transport"]),
        ("panda_distributed_transport", None),
        ("szewczyk_transport", None),
        ("szewczyk_transport", SATURATING_SQUEEZE_N["szewczyk_transport"]),
        ("szewczyk_contact", None),
    ],
)
def test_one_system_equals_the_per_arm_systems_in_closed_loop(name, squeeze):
    a, b = _signals(name, True, squeeze), _signals(name, False, squeeze)
    if squeeze is not None:
        assert b["torque_saturated"].any(), "the squeeze clips a joint"
    for key in ("q_arms", "v_arms", "object_position", "grasp_forces", "actuation"):
        np.testing.assert_allclose(a[key], b[key], rtol=0.0, atol=ATOL_SIGNALS, err_msg=key)
    np.testing.assert_array_equal(a["torque_saturated"], b["torque_saturated"])


@pytest.mark.parametrize("name", ["szewczyk_humanoid_transport", "szewczyk_transport"])
def test_the_analysis_diagram_keeps_the_per_arm_systems(name):
    built = build(load_scenario(name), loggers=False)
    kinds = {type(x).__name__ for x in built.diagram.GetSystems()}
    assert not kinds & set(ONE_SYSTEM.values())
    built.diagram.ToAutoDiffXd()  # what the linear analysis does


def test_refuses_a_continuous_period_and_one_arm():
    with pytest.raises(ConfigError, match="control_period"):
        DistributedImpedance3dTick(None, [], 10, 0.0)
    with pytest.raises(ConfigError, match="two contacts"):
        DistributedImpedance3dTick(None, [object()], 10, 0.001)
    with pytest.raises(ConfigError, match="compiled model"):
        TickArm("right", object(), None, [], [])


@pytest.mark.parametrize(
    "name,x_des,per_contact",
    [
        ("szewczyk_humanoid_transport", np.r_[0.4, 0.0, 0.8, np.zeros(15)], 6),
        ("szewczyk_transport", np.r_[0.0, 0.0, 0.0, np.zeros(6)], 3),
    ],
)
def test_each_arm_reads_only_its_own_arm_and_contact(name, x_des, per_contact):
    """Szewczyk's decentralization inside the one system: changing one arm's joint state and
    its contact's force changes that arm's torques only; the other arm's are bit-for-bit the
    same (the plan takes task inputs only)."""
    built = build(load_scenario(name))
    tick = built.setup.controller.tick
    assert tick is not None and len(tick.arms) == 2
    ctx = tick.CreateDefaultContext()
    plant = built.handles.plant
    x0 = plant.GetPositionsAndVelocities(plant.CreateDefaultContext())
    tick.get_input_port_desired_object_state().FixValue(ctx, x_des)
    tick.get_input_port_desired_internal_force().FixValue(ctx, [20.0])
    ext = tick.get_input_port_desired_external_force()
    ext.FixValue(ctx, np.zeros(ext.size()))
    rng = np.random.default_rng(5)
    forces = rng.normal(size=2 * per_contact)
    ctx.SetTime(0.01)
    world = built.handles

    def torques(x, f):
        tick.get_input_port_plant_state().FixValue(ctx, x)
        tick.get_input_port_grasp_forces().FixValue(ctx, f)
        update = tick.EvalUniquePeriodicDiscreteUpdate(ctx)
        probe = tick.CreateDefaultContext()
        probe.SetDiscreteState(update)
        return {a: tick.get_output_port_actuation(a).Eval(probe) for a in tick.arms}

    base = torques(x0, forces)
    nq = plant.num_positions()
    for k, arm in enumerate(tick.arms):
        x = x0.copy()
        for j in world.arm_joints[world.arms[arm]]:
            x[j.position_start()] += 0.05
            x[nq + j.velocity_start()] += 0.1
        f = forces.copy()
        f[per_contact * k : per_contact * (k + 1)] += 1.0
        tau = torques(x, f)
        other = tick.arms[1 - k]
        assert np.abs(tau[arm] - base[arm]).max() > 1e-6, arm
        np.testing.assert_array_equal(tau[other], base[other])
