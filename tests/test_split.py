"""The scenario split at the driver interface (drake_coop.runner.split): the robot side and the
controller side run in lockstep reproduce the in-process run (the ground an LCM session is
tested on), and what the split does not support is refused by name."""

import numpy as np
import pytest

from drake_coop.errors import ScenarioError
from drake_coop.runner import build, simulate
from drake_coop.runner.report import with_duration
from drake_coop.runner.simulate import signals
from drake_coop.runner.split import build_controller_side, lockstep
from drake_coop.scenario import load_scenario

#: Lockstep against the in-process run: the same steps, the same inputs; only the order of
#: floating-point operations differs.
MATCH_ATOL = 1e-9
DURATION_S = 1.0


@pytest.mark.slow
def test_lockstep_reproduces_the_in_process_run():
    sc = with_duration(load_scenario("abdallah_position_only"), DURATION_S)
    robot, ctx = lockstep(sc)
    split = signals(robot, ctx)
    ref = simulate(build(sc), progress=False)
    n = min(len(split["t"]), len(ref["t"]))
    assert n == len(ref["t"]) and np.allclose(split["t"][:n], ref["t"][:n])
    for key in ("q_arms", "v_arms", "object_position", "grasp_forces", "interaction_force"):
        err = float(np.max(np.abs(split[key][:n] - ref[key][:n])))
        assert err <= MATCH_ATOL * max(1.0, float(np.max(np.abs(ref[key])))), (key, err)
    # and the run did something: the squeeze rose to its reference, q1 moved towards 30 deg
    assert split["interaction_force"][-1] == pytest.approx(20.0, abs=1.0)
    assert np.rad2deg(split["q_arms"][-1, 0] - split["q_arms"][0, 0]) > 5.0


def test_the_split_refuses_a_continuous_controller_and_a_discrete_world():
    import copy

    sc = copy.deepcopy(load_scenario("abdallah_position_only"))
    sc.controller.config.control_period = 0.0
    with pytest.raises(ScenarioError, match="control_period"):
        build_controller_side(sc)
    with pytest.raises(ScenarioError, match="discrete or its contacts frictional"):
        build_controller_side(load_scenario("fingers_position_only"))
