"""The float fast path gives the numbers of the reference path: the compiled arm model against
Drake's MultibodyPlant, the compiled bushing sensor against Drake's bushings, and the one-system
sampled controller against the composable systems in closed loop."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_coop.math.fast import available
from drake_coop.plant import GraspConfig, add_abdallah_world, add_planar_cell, make_arms_model_plant
from drake_coop.systems.arm_model import ArmModel, CompiledArmModel
from drake_coop.systems.grasp_sensor import add_grasp_force_sensor, compiled_bushing_sensor

pytestmark = pytest.mark.skipif(not available(), reason="the compiled fast path needs numba")

#: Compiled kinematics/dynamics against Drake's, relative to each quantity's largest entry.
RTOL_MODEL = 1e-10
#: Compiled bushing forces against Drake's CalcBushingSpatialForceOnFrameC.
RTOL_BUSHING = 1e-9
#: Fast and composable closed loops over 0.5 s: joint angles [rad] and grasp forces [N].
ATOL_LOOP_Q = 1e-9
ATOL_LOOP_F = 1e-6


@pytest.mark.parametrize(
    "model_set,arm", [("abdallah", None), ("planar_cell", "arm1"), ("planar_cell", "arm2")]
)
def test_compiled_arm_model_equals_drake(model_set, arm):
    arms = make_arms_model_plant(model_set, arm=arm)
    dut = CompiledArmModel.from_plant(arms.plant, arms.frame_names, arms.kinds)
    assert dut is not None
    ref = ArmModel.from_arms_plant(arms)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q, v = rng.uniform(-np.pi, np.pi, ref.n), rng.uniform(-5.0, 5.0, ref.n)
        a, b = dut.evaluate(q, v), ref.evaluate(q, v)
        for name in ("M", "c", "p", "R", "J", "Jdot_qdot"):
            want = getattr(b, name)
            np.testing.assert_allclose(
                getattr(a, name),
                want,
                rtol=0.0,
                atol=RTOL_MODEL * max(1.0, np.abs(want).max()),
                err_msg=name,
            )


def _drake_forces(world, ctx):
    from drake_coop.plant.adapter import spatial_force_to_paper

    return np.concatenate(
        [
            spatial_force_to_paper(
                c.bushing.CalcBushingSpatialForceOnFrameC(ctx).Rotate(
                    c.object_frame.CalcRotationMatrixInWorld(ctx)
                )
            )[: c.dim]
            for c in world.contacts
        ]
    )


@pytest.mark.parametrize(
    "make",
    [
        lambda b: add_abdallah_world(b),
        lambda b: add_abdallah_world(b, object_joint="rpy"),
        lambda b: add_planar_cell(b, initial_squeeze=12.0),
    ],
    ids=["abdallah_quaternion", "abdallah_rpy", "planar_cell"],
)
def test_compiled_bushing_sensor_equals_drake(make):
    b = DiagramBuilder()
    world = make(b)
    forces = compiled_bushing_sensor(world.plant, world.contacts)
    assert forces is not None
    ctx = world.plant.CreateDefaultContext()
    x0 = world.plant.GetPositionsAndVelocities(ctx)
    rng = np.random.default_rng(3)
    for scale in (1e-4, 1e-3, 1e-2, 3e-2):
        world.plant.SetPositionsAndVelocities(ctx, x0 + scale * rng.standard_normal(x0.size))
        x = world.plant.GetPositionsAndVelocities(ctx)
        ok, got = forces(x)
        want = _drake_forces(world, ctx)
        assert ok
        np.testing.assert_allclose(
            got, want, rtol=0.0, atol=RTOL_BUSHING * max(1.0, np.abs(want).max())
        )
    sensor = add_grasp_force_sensor(b, world)
    assert sensor.compiled


def _closed_loop(fast, duration=0.5):
    from drake_coop.runner import build, simulate
    from drake_coop.scenario import load_scenario

    s = load_scenario("abdallah_position_only")
    s.world.grasp = GraspConfig(
        translational_stiffness=2e4,
        translational_damping=150.0,
        rotational_stiffness=100.0,
        rotational_damping=0.5,
    )
    s.controller.object_impedance.control_period = 0.001
    s.controller.object_impedance.internal_force_ki = 0.5  # the integral state too
    s.simulation.integrator, s.simulation.max_step = "semi_explicit_euler", 0.001
    import drake_coop.controllers.object_impedance as spec_module

    original = spec_module.add_object_impedance_controller
    spec_module.add_object_impedance_controller = lambda *a, **k: original(*a, fast=fast, **k)
    try:
        built = build(s)
    finally:
        spec_module.add_object_impedance_controller = original
    assert built.setup.controller.fast is fast
    return simulate(built, duration=duration, progress=False)


@pytest.mark.slow
def test_one_system_tick_equals_the_composable_systems_in_closed_loop():
    a, b = _closed_loop(True), _closed_loop(False)
    np.testing.assert_allclose(a["q_arms"], b["q_arms"], rtol=0.0, atol=ATOL_LOOP_Q)
    np.testing.assert_allclose(a["grasp_forces"], b["grasp_forces"], rtol=0.0, atol=ATOL_LOOP_F)
    assert np.abs(a["q_arms"][-1] - a["q_arms"][0]).max() > 1e-2  # the loop did move


#: A script that runs a shipped scenario briefly in a fresh process and prints every kernel that
#: was compiled (or loaded) for more than one signature.
_SIGNATURES = """
import sys
from drake_coop.math.fast import _jit
from drake_coop.runner import build, simulate
from drake_coop.runner.report import with_duration
from drake_coop.scenario import load_scenario
for name in sys.argv[1:]:
    simulate(build(with_duration(load_scenario(name), 0.02)), progress=False)
for d in _jit._DISPATCHERS:
    if len(d.signatures) > 1:
        print(d.py_func.__qualname__, d.signatures)
"""


@pytest.mark.slow
def test_a_run_compiles_each_kernel_for_one_signature():
    # a second signature is a second compile on the first run (~1.5 s for the guard's kernel,
    # whose desired position arrived read-only) and a second cache load on every later run
    import subprocess
    import sys

    # one process per scenario (a run): a hand grasp and a finger grasp compile
    # object_impedance_tick for one finger_E type each (None prunes the finger branch). The
    # kernels' callees show their signatures only when this process compiles them (a cold
    # cache, as on a fresh clone when this test runs first); loaded from the cache, only the
    # kernels called from Python do
    for scenario in ["abdallah_position_only", "szewczyk_humanoid_transport", "fingers_full_pose"]:
        out = subprocess.run(
            [sys.executable, "-c", _SIGNATURES, scenario],
            capture_output=True,
            text=True,
            check=True,
            timeout=600,
        ).stdout
        assert out == "", f"{scenario}: {out}"
