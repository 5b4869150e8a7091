"""The finger grasp (issue: finger grasps live): the world places the fingertips at the grasp
points with the preload of the requested squeeze; the finger controller's estimate equals the
math layer's public functions (rigid fit, Eq. 19 ẏ = G⁺Jq̇, Eq. 18 F = −Gᵀf − m ĝ with the
point-contact G); cases C and D of E are the explicit ones it uses; and the closed loop on the
frictional plant holds the sphere's position while the joint task rotates it, inside every
friction cone, without slip, with the pairwise interaction forces at their reference."""

import pathlib
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pydrake.systems.framework import DiagramBuilder

from drake_coop.controllers.finger_impedance import FingerImpedanceConfig
from drake_coop.math import estimation as es
from drake_coop.math import grasp as gr
from drake_coop.math.closed_chain import explicit_annihilator
from drake_coop.math.finger_contact import rigid_fit
from drake_coop.plant.fingers_world import TIP_RADIUS, add_fingers_world
from drake_coop.systems.finger_impedance import finger_law

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "examples"))
import fingers_position_only as example  # noqa: E402

ATOL_GEOM = 1e-9  # [m]
ATOL_LAW = 1e-9
#: the closed-loop figures (examples/fingers_position_only.py, 2 s; docs/guide/fingers.md)
FINAL_ERROR_MAX_M = 1e-3
JOINT_ERROR_MAX_DEG = 0.5
FORCE_ERROR_MAX_N = 0.1
ROTATION_MIN_DEG = 10.0


@pytest.fixture(scope="module")
def world():
    return add_fingers_world(DiagramBuilder(), object="sphere", squeeze=10.0)


def test_fingertips_start_at_the_grasp_with_the_preload(world):
    plant, grasp = world.plant, world.finger_grasp
    ctx = plant.CreateDefaultContext()
    delta = 10.0 / np.sqrt(3.0) / grasp.contact.stiffness
    for i, c in enumerate(world.contacts):
        tip = plant.GetFrameByName(f"tip{i + 1}").CalcPoseInWorld(ctx).translation()
        want = grasp.points[i] + (TIP_RADIUS - delta) * grasp.normals[i]
        np.testing.assert_allclose(tip, want, atol=ATOL_GEOM)
        np.testing.assert_allclose(
            c.robot_frame.CalcPoseInWorld(ctx).translation(), grasp.points[i], atol=ATOL_GEOM
        )


def _config(task):
    return FingerImpedanceConfig(**{**example.CONFIG, "task": task})


@pytest.mark.parametrize("task", ["position", "orientation"])
def test_cases_c_and_d_are_the_explicit_annihilators(world, task):
    law = finger_law(_config(task), world)
    r = np.asarray(world.finger_grasp.points)
    E = law.annihilator(r, law.grasp_matrix(r))
    np.testing.assert_allclose(E, explicit_annihilator(r, "point", task), atol=ATOL_LAW)
    # E annihilates G's free directions: rotations (case D) or translations (case C)
    free = slice(3, 6) if task == "position" else slice(0, 3)
    np.testing.assert_allclose(E @ gr.grasp_matrix(r, "point")[:, free], 0.0, atol=ATOL_LAW)


unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@given(
    arrays(float, (3,), elements=st.floats(-np.pi, np.pi)),
    arrays(float, (3,), elements=st.floats(-0.01, 0.01)),
    arrays(float, (9, 9), elements=unit),
    arrays(float, (9,), elements=unit),
    arrays(float, (9,), elements=st.floats(-5.0, 5.0)),
)
@settings(deadline=None, max_examples=25)
def test_estimate_equals_the_math_layer(world, rpy, p, J, qdot, f):
    from drake_coop.math.pose import rpy_rows

    law = finger_law(_config("position"), world)
    R = np.array(rpy_rows(list(rpy), False), float)
    C = np.asarray(world.finger_grasp.points)
    P = p + C @ R.T
    p_fit, R_fit = rigid_fit(C, P)
    p_O, R_O, ydot, F = law.estimate(P, np.broadcast_to(R_fit, (3, 3, 3)), J, qdot, f)
    np.testing.assert_allclose(p_O, p, atol=ATOL_LAW)
    np.testing.assert_allclose(R_O, R, atol=1e-6)
    G = gr.grasp_matrix(P - p_O, "point")
    np.testing.assert_allclose(ydot, es.object_velocity_estimate(G, J, qdot), atol=1e-7)
    F_ref = es.external_wrench_estimate(
        G, f, mass=law.mass, gravity=world.plant.gravity_field().gravity_vector()
    )
    np.testing.assert_allclose(F, F_ref, atol=ATOL_LAW)


ORIENTATION_ESTIMATE_MAX_DEG = 0.5  # integrated (measured 0.05 deg at a 29 deg rotation)
ROLLING_BIAS_MIN_DEG = 3.0  # the rigid fit's bias under rolling (measured 6.9 deg)


@pytest.mark.slow
def test_orientation_estimate_follows_the_rolling_sphere_the_fit_does_not():
    """The fingertips roll on the sphere while it turns 29°: the contact points move on the
    object, so the rigid fit of the grasp-time points lags the true rotation; Eq. 19's ω
    integrated from the fit at the grasp follows it."""
    fit = example.build_and_run(2.0, config={**example.CONFIG, "orientation_estimate": "fit"})
    assert fit["orientation_estimate_error_max_deg"] > ROLLING_BIAS_MIN_DEG
    r = example.build_and_run(2.0)
    assert r["orientation_estimate_error_max_deg"] < ORIENTATION_ESTIMATE_MAX_DEG


@pytest.mark.slow
def test_closed_loop_holds_the_sphere_while_the_joint_task_rotates_it():
    r = example.build_and_run(2.0)
    assert r["object_position_error_final_m"] < FINAL_ERROR_MAX_M
    assert abs(r["commanded_joint_error_final_deg"]) < JOINT_ERROR_MAX_DEG
    assert r["object_rotation_deg"] > ROTATION_MIN_DEG
    np.testing.assert_allclose(r["interaction_forces_final_N"], 10.0, atol=FORCE_ERROR_MAX_N)
    assert r["friction_margin_min_N"] > 0.0
    assert not r["contact_lost"]


def test_box_preload_balances_along_the_faces():
    """The box's opposed faces: finger 1's preload normal force equals the sum of fingers 2 and
    3's (zero net force along x at t = 0), each δ_i = f_n,i / k."""
    w = add_fingers_world(DiagramBuilder(), object="box", squeeze=10.0)
    g, ctx = w.finger_grasp, w.plant.CreateDefaultContext()
    depth = []
    for i in range(3):
        tip = w.plant.GetFrameByName(f"tip{i + 1}").CalcPoseInWorld(ctx).translation()
        depth.append(TIP_RADIUS - float((tip - g.points[i]) @ g.normals[i]))
    fn = np.array(depth) * g.contact.stiffness
    assert fn[0] == pytest.approx(fn[1] + fn[2], rel=1e-6)
    assert fn.min() > 0.0


#: The compiled finger tick (math/fast/finger_tick.py) against the numpy path, per tick.
RTOL_TICK, ATOL_TICK = 1e-10, 1e-12


@pytest.mark.parametrize(
    "task,estimate,scale",
    [
        ("position", "integrated", 1.0),
        ("pose", "integrated", 1.0),
        ("orientation", "fit", 1.0),
        ("position", "integrated", 3000.0),  # large errors: saturated joints, ξ held
    ],
)
def test_compiled_and_numpy_ticks_agree(world, task, estimate, scale):
    """The same inputs on both controllers over four ticks from t = 0 (the preload tick, the
    rigid fit, then the integrated pose fed back through the discrete state): the whole state
    (τ, ξ, f_ij, the estimate, the saturation flags, the next pose) agrees."""
    from drake_coop.math.fast._jit import available
    from drake_coop.systems.finger_impedance import FingerObjectImpedance

    if not available():
        pytest.skip("numba not available: only the numpy law runs")
    cfg = FingerImpedanceConfig(
        **{**example.CONFIG, "task": task, "orientation_estimate": estimate}
    )
    runs = []
    for fast in (True, False):
        c = FingerObjectImpedance(world, cfg, fast=fast)
        assert (c._tick_args is not None) == fast
        ctx = c.CreateDefaultContext()
        q0 = world.plant.GetPositions(world.plant.CreateDefaultContext())[:9]
        rng = np.random.default_rng(4)  # the same draws for both
        c.get_input_port_desired_object_pose().FixValue(ctx, scale * np.r_[1e-3, 0, 0, 0, 0, 0.05])
        c.get_input_port_desired_wrench().FixValue(ctx, np.zeros(6))
        c.get_input_port_joint_reference().FixValue(ctx, q0 + 0.1 * scale)
        c.get_input_port_desired_interaction_forces().FixValue(ctx, [10.0, 9.0, 11.0])
        states = []
        for tick in range(4):
            c.get_input_port_arm_state().FixValue(ctx, np.r_[q0, 0.1 * rng.standard_normal(9)])
            f = world.finger_grasp.preload_forces.reshape(-1) + 0.2 * rng.standard_normal(9)
            c.get_input_port_grasp_forces().FixValue(ctx, f)
            P = world.finger_grasp.points + 1e-3 * rng.standard_normal((3, 3))
            c.get_input_port_contact_points().FixValue(ctx, P.reshape(-1))
            ctx.SetTime(tick * cfg.control_period)
            x = c.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().CopyToVector()
            ctx.SetDiscreteState(x)
            states.append(x)
        runs.append(np.array(states))
    n = 9
    if scale > 1.0:
        assert runs[1][:, n + 18 : 2 * n + 18].any(), "the large errors saturate a joint"
    np.testing.assert_allclose(runs[0], runs[1], rtol=RTOL_TICK, atol=ATOL_TICK)


@given(
    arrays(float, (6,), elements=st.floats(-1.0, 1.0)),
    st.floats(2.0, 20.0),
)
@settings(deadline=None, max_examples=25)
def test_estimate_recovers_a_known_external_wrench_from_contact_forces(world, W, squeeze):
    """Contact forces built independently (balance of the weight and a known external wrench W
    with equal pairwise squeezes, math.finger_contact.pairwise_contact_forces): Eq. (18) on them
    returns W."""
    from drake_coop.math.finger_contact import pairwise_contact_forces

    law = finger_law(_config("position"), world)
    P = np.asarray(world.finger_grasp.points)
    W = W * np.array([1, 1, 1, 0.03, 0.03, 0.03])
    g = world.plant.gravity_field().gravity_vector()
    weight = np.r_[law.mass * g, 0.0, 0.0, 0.0]
    f = pairwise_contact_forces(P, -(weight + W), squeeze)  # the contacts balance both
    _, _, _, F = law.estimate(
        P, np.broadcast_to(np.eye(3), (3, 3, 3)), np.eye(9), np.zeros(9), f.reshape(9)
    )
    np.testing.assert_allclose(F, W, atol=ATOL_LAW)


def test_compiled_finger_model_equals_drake_at_sensed_points():
    """The compiled tree model of the hand (its palm welded with an offset: the weld's own pose
    X_FM counts) and its evaluation at given contact points equal the Drake model's."""
    from drake_coop.math.fast._jit import available
    from drake_coop.plant import make_arms_model_plant
    from drake_coop.systems.arm_model import ArmModel, CompiledArmModel

    if not available():
        pytest.skip("numba not available")
    ref = ArmModel.from_arms_plant(make_arms_model_plant("fingers"))
    fast = ref.fast()
    assert isinstance(fast, CompiledArmModel)
    rng = np.random.default_rng(2)
    for _ in range(5):
        q, v = rng.uniform(-1.0, 1.0, 9), rng.uniform(-2.0, 2.0, 9)
        P = ref.evaluate(q, v).p + 0.01 * rng.standard_normal((3, 3))
        a, b = ref.evaluate_at_points(q, v, P), fast.evaluate_at_points(q, v, P)
        for name in ("M", "c", "p", "R", "J", "Jdot_qdot"):
            x, y = getattr(a, name), getattr(b, name)
            np.testing.assert_allclose(y, x, atol=1e-10 * max(1.0, np.abs(x).max()), err_msg=name)
