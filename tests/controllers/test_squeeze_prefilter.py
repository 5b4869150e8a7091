"""The squeeze prefilter (issue 22, item 3; an extension, not in the paper): f*_ij from the
initial squeeze to the reference along the step response of a critically damped second-order
filter, 1 − (1 + t/τ) e^(−t/τ), checked against that closed form, its defining ODE and the
Drake source that feeds the controller."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_coop.controllers.spec import SHAPED_STEP_SPAN, shaped_step, shaped_step_source
from drake_coop.errors import ConfigError
from drake_coop.systems.object_impedance_config import ObjectImpedanceConfig

TAU_S = 0.02
F0_N, F_N = 3.0, 20.0
#: The first-order hold between samples (20 per τ) is within this of the curve [N].
HOLD_TOL_N = 0.02
#: Residual of the filter's ODE with second differences over 1e-5 s steps [-].
ODE_TOL = 1e-5


def test_the_shaped_step_is_the_critically_damped_step_response():
    t = np.linspace(0.0, 10 * TAU_S, 20001)
    s = shaped_step(t, TAU_S)
    assert s[0] == 0.0 and np.all(np.diff(s) >= 0.0) and s.max() < 1.0  # no overshoot
    # τ² s'' + 2τ s' + s = 1 (a double pole at −1/τ), s(0) = s'(0) = 0
    ds = np.gradient(s, t)
    dds = np.gradient(ds, t)
    residual = TAU_S**2 * dds + 2 * TAU_S * ds + s - 1.0
    assert np.abs(residual[5:-5]).max() < ODE_TOL
    assert shaped_step(2.146 * TAU_S, TAU_S) == pytest.approx(1 - np.exp(-1), abs=1e-3)
    assert np.array_equal(shaped_step(t, 0.0), np.ones_like(t))  # τ = 0: the step


def test_the_source_follows_the_curve_from_the_initial_squeeze():
    builder = DiagramBuilder()
    port = shaped_step_source(builder, [F_N, 2 * F_N], TAU_S, "f_ref", start=F0_N)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    system = port.get_system()
    for t in np.linspace(0.0, 1.5 * SHAPED_STEP_SPAN * TAU_S, 97):
        ctx.SetTime(t)
        value = port.Eval(system.GetMyContextFromRoot(ctx))
        expected = F0_N + (np.array([F_N, 2 * F_N]) - F0_N) * shaped_step(t, TAU_S)
        np.testing.assert_allclose(value, expected, atol=HOLD_TOL_N)
    ctx.SetTime(100.0)
    np.testing.assert_array_equal(port.Eval(system.GetMyContextFromRoot(ctx)), [F_N, 2 * F_N])


def test_a_preloaded_grasp_keeps_a_constant_reference():
    builder = DiagramBuilder()
    port = shaped_step_source(builder, [F_N], TAU_S, "f_ref", start=F_N)
    assert type(port.get_system()).__name__ == "ConstantVectorSource"


def test_a_negative_time_constant_is_refused():
    config = ObjectImpedanceConfig.abdallah_sec_vii_b(interaction_force_prefilter_s=-0.01)
    with pytest.raises(ConfigError, match="interaction_force_prefilter_s: expected >= 0"):
        config.validate()
