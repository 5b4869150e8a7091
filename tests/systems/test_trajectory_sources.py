"""The two sources of a moving reference give the same signal: the time-mapped Python
QuinticTrajectorySource (live sessions, AutoDiffXd) and Drake's C++ TrajectorySource of the same
polynomials (float runs, systems/trajectory_source.drake_piecewise_polynomial), before, inside
and after the knots, with and without derivatives; and an independent finite difference of the
quintic confirms the derivatives."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_coop.errors import ConfigError
from drake_coop.math.trajectories import PiecewiseQuintic, square_path
from drake_coop.systems.trajectory_source import add_quintic_source, drake_piecewise_polynomial

#: The two evaluations of one quintic (powers of t − t_k against 10u³ − 15u⁴ + 6u⁵).
RTOL_SOURCES = 1e-12
#: Central differences of q and q̇ over FD_STEP_S against q̇ and q̈.
FD_STEP_S, RTOL_FD = 1e-5, 1e-6


def _outputs(trajectory, times, with_derivatives):
    builder = DiagramBuilder()
    ports = [
        add_quintic_source(
            builder, trajectory, f"src{c}", with_derivatives=with_derivatives, compiled=c
        )
        for c in (False, True)
    ]
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    out = []
    for t in times:
        ctx.SetTime(t)
        out.append([p.Eval(diagram.GetSubsystemContext(p.get_system(), ctx)) for p in ports])
    kinds = {type(p.get_system()).__name__ for p in ports}
    assert kinds == {"QuinticTrajectorySource_𝓣float𝓤", "TrajectorySource"}, kinds
    return np.array(out)


@pytest.mark.parametrize("with_derivatives", [True, False])
def test_the_cpp_source_equals_the_python_source(with_derivatives):
    path = square_path(side=0.2, segment_duration=1.5, angle_deg=20.0, pause=0.5)
    times = np.linspace(path.t[0] - 0.5, path.end_time + 0.5, 301)
    out = _outputs(path, times, with_derivatives)
    scale = max(1.0, np.abs(out[:, 0]).max())
    np.testing.assert_allclose(out[:, 1], out[:, 0], rtol=0.0, atol=RTOL_SOURCES * scale)


def test_the_polynomials_derivatives_are_the_quintics():
    q = PiecewiseQuintic([0.0, 0.7, 2.0], np.array([[0.0, 1.0], [0.3, -1.0], [0.3, 2.0]]))
    pp = drake_piecewise_polynomial(q)
    for t in (0.2, 0.69, 1.3):
        d = pp.EvalDerivative(t, 1).ravel()
        fd = (pp.value(t + FD_STEP_S) - pp.value(t - FD_STEP_S)).ravel() / (2 * FD_STEP_S)
        np.testing.assert_allclose(d, fd, rtol=RTOL_FD, atol=RTOL_FD)
        _, qd, qdd = q.value(t)
        np.testing.assert_allclose(d, qd, rtol=RTOL_SOURCES, atol=RTOL_SOURCES)
        np.testing.assert_allclose(
            pp.EvalDerivative(t, 2).ravel(), qdd, rtol=1e3 * RTOL_SOURCES, atol=1e3 * RTOL_SOURCES
        )


def test_a_single_knot_has_no_polynomial_and_keeps_the_python_source():
    q = PiecewiseQuintic([0.0], np.array([[1.0, 2.0]]))
    with pytest.raises(ConfigError, match="two or more knots"):
        drake_piecewise_polynomial(q)
    builder = DiagramBuilder()
    port = add_quintic_source(builder, q, "constant", compiled=True)
    assert type(port.get_system()).__name__.startswith("QuinticTrajectorySource")
