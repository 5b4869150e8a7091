"""The damping report (issue "trust before hardware", item 1): every mode with ω, ζ and its
dominant states, lightly damped modes (ζ below the threshold) flagged in the verdict, the
report dict and the pole plot, checked against loops whose damping ratios are known by
construction: ẍ + 2ζω ẋ + ω² x = 0 has the poles −ζω ± jω√(1−ζ²)."""

import numpy as np
import pytest
import scipy.linalg
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem

from drake_coop.analysis.linearize import Linearizer, LinearModel
from drake_coop.analysis.report import DAMPING_WARNING_ZETA, pole_plot, stability_report

#: Two oscillators and a first-order lag: (ζ, ω [rad/s]) and the lag's rate [1/s].
LIGHT = (0.0114, 14.14)  # the forearm mode measured on abdallah_position_only (issue 22)
WELL = (0.4, 30.0)
LAG = 5.0
ZETA_TOL = 1e-9
#: Sampled loops: the equivalent continuous eigenvalue log(λ)/T is exact for exp(A T).
PERIOD_S = 0.001


def _oscillator(zeta, omega):
    return np.array([[0.0, 1.0], [-(omega**2), -2.0 * zeta * omega]])


def _a_matrix():
    return scipy.linalg.block_diag(_oscillator(*LIGHT), _oscillator(*WELL), [[-LAG]])


NAMES = ["x_light", "v_light", "x_well", "v_well", "lag"]


def _model(A, period=None):
    return LinearModel(
        A=A,
        state_names=NAMES,
        x0=np.zeros(len(NAMES)),
        time=0.0,
        method="test",
        autodiff_vs_fd_max_rel_diff=None,
        equilibrium_residual=0.0,
        period=period,
    )


def _check(report):
    assert report.stable
    (light,) = report.lightly_damped  # one per conjugate pair
    assert light.damping_ratio == pytest.approx(LIGHT[0], abs=ZETA_TOL)
    assert light.natural_frequency == pytest.approx(LIGHT[1], rel=1e-9)
    assert set(light.dominant_states[:2]) == {"x_light", "v_light"}
    assert report.min_damping_ratio == pytest.approx(LIGHT[0], abs=ZETA_TOL)
    verdict = report.verdict()
    assert verdict.startswith("STABLE") and "WARNING: 1 lightly damped mode(s)" in verdict
    assert f"ζ = {LIGHT[0]:.3g}" in verdict
    (warning,) = report.warnings
    hz = LIGHT[1] * np.sqrt(1 - LIGHT[0] ** 2) / (2 * np.pi)
    assert f"{hz:.3g} Hz" in warning and "x_light" in warning
    rows = report.damping_report()
    assert [r["lightly_damped"] for r in rows] == [True, False, False]  # least damped first
    assert rows[0]["time_constant_s"] == pytest.approx(1.0 / (LIGHT[0] * LIGHT[1]), rel=1e-9)
    assert rows[1]["damping_ratio"] == pytest.approx(WELL[0], abs=ZETA_TOL)
    assert rows[2]["damping_ratio"] == pytest.approx(1.0) and rows[2]["frequency_hz"] == 0.0
    d = report.as_dict()
    assert d["damping_threshold"] == DAMPING_WARNING_ZETA and len(d["lightly_damped_modes"]) == 1
    assert d["warnings"] == report.warnings


def test_a_lightly_damped_mode_is_flagged_with_its_damping_ratio():
    _check(stability_report(_model(_a_matrix())))


def test_the_sampled_loop_reports_the_same_damping():
    phi = scipy.linalg.expm(_a_matrix() * PERIOD_S)
    _check(stability_report(_model(phi, PERIOD_S)))


def test_the_threshold_sets_what_is_flagged():
    report = stability_report(_model(_a_matrix()), damping_threshold=0.5)
    assert [m.damping_ratio for m in report.lightly_damped] == pytest.approx(
        [LIGHT[0], WELL[0]], abs=ZETA_TOL
    )
    quiet = stability_report(_model(_a_matrix()), damping_threshold=0.01)
    assert not quiet.lightly_damped and "WARNING" not in quiet.verdict()


def test_a_drake_loop_linearized_by_the_project_reports_the_known_damping():
    """The same oscillators as a Drake LinearSystem, linearized by autodiff."""
    A = _a_matrix()
    builder = DiagramBuilder()
    builder.AddSystem(LinearSystem(A, np.zeros((5, 0)), np.eye(5), np.zeros((5, 0))))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    ctx.SetContinuousState(np.zeros(5))
    model = Linearizer(diagram).linearize(ctx)
    np.testing.assert_allclose(model.A, A, atol=1e-12)
    report = stability_report(model)
    (light,) = report.lightly_damped
    assert light.damping_ratio == pytest.approx(LIGHT[0], abs=ZETA_TOL)


def test_the_pole_plot_draws_the_lightly_damped_modes(tmp_path):
    pole_plot(tmp_path / "poles.png", stability_report(_model(_a_matrix())))
    assert (tmp_path / "poles.png").stat().st_size > 5000
