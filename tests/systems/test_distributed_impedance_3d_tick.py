"""The 3-D distributed impedance as one system (systems/distributed_impedance_3d_tick.py) gives
the per-arm systems' numbers: in closed loop on the shipped humanoid and two-Panda scenarios,
unsaturated and with a squeeze that clips joints (δ held, flags logged), every logged signal
agrees; the runner builds it for runs only (the linear analysis keeps the per-arm systems, which
convert to AutoDiffXd); it refuses what it cannot tick."""

import numpy as np
import pytest

from drake_coop.errors import ConfigError
from drake_coop.math.fast import available
from drake_coop.runner import build, simulate
from drake_coop.runner.report import with_duration
from drake_coop.scenario import load_scenario
from drake_coop.systems.distributed_impedance_3d_tick import DistributedImpedance3dTick

pytestmark = pytest.mark.skipif(not available(), reason="the one-system tick needs numba")

#: One system against the per-arm systems in closed loop: the same kernels on the same inputs.
ATOL_SIGNALS = 1e-10
DURATION_S = 0.3
#: η̃ [N] large enough that the humanoid's arms clip joints within DURATION_S.
SATURATING_SQUEEZE_N = 400.0


def _signals(name, one_system, squeeze=None):
    s = with_duration(load_scenario(name), DURATION_S)
    s.controller.config.one_system = one_system
    if squeeze is not None:
        s.controller.config.internal_force = squeeze
    built = build(s)
    kinds = {type(x).__name__ for x in built.diagram.GetSystems()}
    assert ("DistributedImpedance3dTick" in kinds) == one_system, kinds
    return simulate(built, progress=False)


@pytest.mark.parametrize(
    "name,squeeze",
    [
        ("szewczyk_humanoid_transport", None),
        ("szewczyk_humanoid_transport", SATURATING_SQUEEZE_N),
        ("panda_distributed_transport", None),
    ],
)
def test_one_system_equals_the_per_arm_systems_in_closed_loop(name, squeeze):
    a, b = _signals(name, True, squeeze), _signals(name, False, squeeze)
    if squeeze is not None:
        assert b["torque_saturated"].any(), "the squeeze clips a joint"
    for key in ("q_arms", "v_arms", "object_position", "grasp_forces", "actuation"):
        np.testing.assert_allclose(a[key], b[key], rtol=0.0, atol=ATOL_SIGNALS, err_msg=key)
    np.testing.assert_array_equal(a["torque_saturated"], b["torque_saturated"])


def test_the_analysis_diagram_keeps_the_per_arm_systems():
    built = build(load_scenario("szewczyk_humanoid_transport"), loggers=False)
    kinds = {type(x).__name__ for x in built.diagram.GetSystems()}
    assert "DistributedImpedance3dTick" not in kinds
    built.diagram.ToAutoDiffXd()  # what the linear analysis does


def test_refuses_a_continuous_period_and_one_arm():
    with pytest.raises(ConfigError, match="control_period"):
        DistributedImpedance3dTick(None, [], 10, 0.0)
    with pytest.raises(ConfigError, match="two hands"):
        DistributedImpedance3dTick(None, [("right", None, None, [], [])], 10, 0.001)


def test_each_arm_reads_only_its_own_arm_and_hand():
    """Szewczyk's decentralization inside the one system: changing one arm's joint state and
    its hand's wrench changes that arm's torques and δ only; the other arm's are bit-for-bit
    the same (the plan takes task inputs only)."""
    built = build(load_scenario("szewczyk_humanoid_transport"))
    tick = built.setup.controller.tick
    assert tick is not None and tick.arms == ("right", "left")
    ctx = tick.CreateDefaultContext()
    plant = built.handles.plant
    x0 = plant.GetPositionsAndVelocities(plant.CreateDefaultContext())
    tick.get_input_port_desired_object_state().FixValue(ctx, np.r_[0.4, 0.0, 0.8, np.zeros(15)])
    tick.get_input_port_desired_internal_force().FixValue(ctx, [20.0])
    tick.get_input_port_desired_external_force().FixValue(ctx, np.zeros(6))
    rng = np.random.default_rng(5)
    wrenches = rng.normal(size=12)
    ctx.SetTime(0.01)

    def torques(x, w):
        tick.get_input_port_plant_state().FixValue(ctx, x)
        tick.get_input_port_grasp_forces().FixValue(ctx, w)
        # the discrete state groups: the filters (0), the held torques (1), then δ and flags
        return tick.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(1).CopyToVector()

    base = torques(x0, wrenches)
    world = built.handles
    for k, arm in enumerate(tick.arms):
        joints = world.arm_joints[world.arms[arm]]
        x = x0.copy()
        for j in joints:
            x[j.position_start()] += 0.05
            x[plant.num_positions() + j.velocity_start()] += 0.1
        w = wrenches.copy()
        w[6 * k : 6 * k + 6] += 1.0
        tau = torques(x, w)
        own, other = slice(7 * k, 7 * k + 7), slice(7 * (1 - k), 7 * (1 - k) + 7)
        assert np.abs(tau[own] - base[own]).max() > 1e-6, arm
        np.testing.assert_array_equal(tau[other], base[other])
