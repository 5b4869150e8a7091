"""The compiled 3-D distributed impedance (per-arm tick with its model, SE(3) planner) equals the
numpy reference law and planner (float fast path); the systems report a bad input by name."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.systems.framework import DiagramBuilder

from drake_coop.errors import NonFiniteError
from drake_coop.math.distributed import TargetImpedance
from drake_coop.math.distributed_spatial import SpatialArmImpedanceLaw
from drake_coop.plant import add_abdallah_world, make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel
from drake_coop.systems.distributed_impedance_3d import (
    DistributedImpedance3dConfig,
    HandImpedanceController,
    make_spatial_planner,
)

fast = pytest.importorskip("drake_coop.math.fast.distributed_spatial")

#: The compiled planner and the numpy planner agree to this, relative to each output's largest
#: entry (same operations, different order).
RTOL_COMPILED = 1e-10
#: The law passes Λ = (J M⁻¹ Jᵀ)⁻¹: both paths lose digits in proportion to its condition
#: number (measured: 1e-12 at cond 2.5e6), so the bound is this times cond(J M⁻¹ Jᵀ).
ROUNDING_PER_COND = 1e-13

seeds = st.integers(min_value=0, max_value=2**32 - 1)


@pytest.fixture(scope="module")
def setup():
    cfg = DistributedImpedance3dConfig()
    cfg.hand.x.force_gain = 1e-3
    cfg.hand.rz.force_gain = 2e-3
    world = add_abdallah_world(DiagramBuilder())
    planner = make_spatial_planner(world, cfg)
    model = ArmModel.from_arms_plant(
        make_arms_model_plant("abdallah", arm="right", effort_limits=False)
    ).fast()
    assert hasattr(model, "_args"), "the compiled arm model is needed"
    law = cfg.hand.law(np.linspace(-0.5, 0.5, 7))
    return planner, model, law


def _planner_inputs(rng):
    x_des = np.r_[rng.uniform(-0.5, 0.5, 3), rng.uniform(-1.0, 1.0, 3), rng.standard_normal(12)]
    return (
        x_des,
        float(rng.uniform(0.0, 30.0)),
        rng.standard_normal(6),
        rng.standard_normal(12) * 1e-3,
    )


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_compiled_planner_equals_the_numpy_planner(setup, seed):
    planner, _, _ = setup
    rng = np.random.default_rng(seed)
    args = _planner_inputs(rng)
    refs, F_c, rates = planner.plan(*args)
    status, refs2, F_c2, rates2 = fast.plan_two_hands(*args, fast.planner_params(planner))
    assert status == 0
    for a, b in ((refs, refs2), (F_c, F_c2), (rates, rates2)):
        np.testing.assert_allclose(b, a, rtol=0, atol=RTOL_COMPILED * np.abs(a).max())


#: The law's branches: (null damping, null stiffness, force gains on x, y, z, rx, ry, rz).
LAW_VARIANTS = (
    (5.0, 20.0, (1e-3, 0, 0, 0, 0, 2e-3)),  # the fixture's: posture spring and two loops
    (0.0, 0.0, (0,) * 6),  # no null-space torque, no force loop
    (5.0, 0.0, (0,) * 6),  # damping only
    (0.0, 20.0, (1e-3,) * 6),  # spring only, every component force-looped
)


@pytest.mark.parametrize("variant", LAW_VARIANTS)
@settings(max_examples=15, deadline=None)
@given(seed=seeds)
def test_compiled_hand_tick_equals_the_numpy_law(setup, variant, seed):
    planner, model, _ = setup
    d, k, kf = variant
    law = SpatialArmImpedanceLaw(
        impedance=TargetImpedance(
            np.r_[10.0, 12.0, 8.0, 0.1, 0.12, 0.08],
            np.r_[400.0, 300.0, 500.0, 5.0, 4.0, 6.0],
            np.r_[4000.0, 3000.0, 5000.0, 50.0, 40.0, 60.0],
        ),
        force_gains=kf,
        null_damping=d,
        null_stiffness=k,
        posture=np.linspace(-0.5, 0.5, 7),
    )
    rng = np.random.default_rng(seed)
    x = np.r_[rng.uniform(-1.5, 1.5, 7), rng.uniform(-2.0, 2.0, 7)]
    refs, _, _ = planner.plan(*_planner_inputs(rng))
    F, F_des = rng.standard_normal(6) * 5, rng.standard_normal(6) * 5
    delta = np.where(law.force_gains > 0, rng.standard_normal(6) * 1e-3, 0.0)
    s = model.evaluate(x[:7], x[7:])
    tau, dd = law.step(
        s.M, s.c, s.J, s.Jdot_qdot, s.q, s.v, s.p[0], s.R[0], F, refs[0], F_des, delta
    )
    status, tau2, dd2 = fast.hand_tick_from_state(
        x, F, refs[0], F_des, delta, *model._args, fast.hand_law_params(law)
    )
    assert status == 0
    cond = np.linalg.cond(s.J @ np.linalg.solve(s.M, s.J.T))
    np.testing.assert_allclose(tau2, tau, rtol=0, atol=ROUNDING_PER_COND * cond * np.abs(tau).max())
    np.testing.assert_allclose(dd2, dd, rtol=0, atol=RTOL_COMPILED * max(np.abs(dd).max(), 1.0))


def test_a_non_finite_input_is_named_by_the_compiled_controller(setup):
    _, _, law = setup
    model = ArmModel.from_arms_plant(make_arms_model_plant("abdallah", arm="right"))
    dut = HandImpedanceController(model, law, 0.001)
    assert dut._fused is not None  # the compiled path is the one under test
    ctx = dut.CreateDefaultContext()
    ref = np.r_[np.zeros(3), np.eye(3).reshape(9), np.zeros(12)]
    dut.get_input_port_arm_state().FixValue(ctx, np.zeros(14))
    dut.get_input_port_hand_wrench().FixValue(ctx, [0.0, np.nan, 0.0, 0.0, 0.0, 0.0])
    dut.get_input_port_reference().FixValue(ctx, ref)
    dut.get_input_port_desired_contact_wrench().FixValue(ctx, np.zeros(6))
    with pytest.raises(NonFiniteError, match=r"hand_wrench' entry 1 is nan at t = 0\.0000 s"):
        dut.get_output_port_actuation().Eval(ctx)


def test_the_packed_parameters_follow_their_named_layouts(setup):
    """The kernels read the packed parameters by the layout names (HAND_*, PLAN_*), and the
    packers write them in that layout."""
    planner, _, law = setup
    p = fast.planner_params(planner)
    assert p.size == fast.PLANNER_SIZE
    assert p[fast.PLAN_MASS] == planner.mass
    np.testing.assert_array_equal(p[fast.PLAN_R_O : fast.PLAN_R_O + 6], planner.r_O.reshape(-1))
    np.testing.assert_array_equal(p[fast.PLAN_GRAVITY : fast.PLAN_GRAVITY + 3], planner.gravity)
    np.testing.assert_array_equal(p[fast.PLAN_K : fast.PLANNER_SIZE], planner._K)
    h = fast.hand_law_params(law)
    np.testing.assert_array_equal(
        h[fast.HAND_STIFFNESS : fast.HAND_STIFFNESS + 6], law.impedance.stiffness
    )
    assert h[fast.HAND_NULL_STIFFNESS] == law.null_stiffness
    np.testing.assert_array_equal(h[fast.HAND_POSTURE :], law.posture)
