"""Stability maps against the analytic sufficient condition and against simulation (slow)."""

import numpy as np
import pytest

from drake_coop.analysis.analyze import ANALYSIS_REFINEMENT, RHO_AGREEMENT_TOL, analyze_sampled
from drake_coop.analysis.linearize import set_by_path
from drake_coop.analysis.maps import plot_map
from drake_coop.errors import SimulationError
from drake_coop.math.distributed_planner import measured_internal_force
from drake_coop.runner import run
from drake_coop.scenario import load_scenario
from drake_coop.sweep import stability_map

pytestmark = pytest.mark.slow


def test_transport_force_loop_map_eq_25_is_sufficient_and_conservative(tmp_path):
    result = stability_map("transport_force_loop", grid=5, workers=2, progress=False)
    spec = result.spec
    margins = np.array([[spec.analytic(x, y) for x in spec.x.values] for y in spec.y.values])
    assert not np.isnan(result.max_real_part).any()
    # sufficient: wherever Eq. (25) holds the linearized loop is stable
    assert np.all(result.stable[margins > 0])
    # conservative: some gains violate Eq. (25) and are stable anyway; some are unstable
    assert np.any(result.stable & (margins < 0)) and np.any(~result.stable)
    result.to_csv(tmp_path / "m.csv")
    plot_map(result, tmp_path / "m.png")
    assert (tmp_path / "m.csv").read_text().count("\n") == 26 and (
        tmp_path / "m.png"
    ).stat().st_size > 5000


def _contact(m, zeta):
    s = load_scenario("szewczyk_contact")
    # the contact_mass_damping sweep's keys: arm 2's target mass, c = 2 ζ_c √(k_c m_object)
    overrides = {
        "controller.distributed_impedance.arm2.x.mass": m,
        "controller.distributed_impedance.arm2.y.mass": m,
        "world.grasp.translational_damping": 2.0 * zeta * np.sqrt(1.0e5 * 0.5),
    }
    for path, value in overrides.items():
        set_by_path(s, path, value)
    s.validate()
    return s


def _regulated(s, tmp_path):
    metrics = run(s, tmp_path / "run", meshcat=False, progress=False)
    sig = np.load(tmp_path / "run" / "signals.npz")
    eta = np.array(
        [
            measured_internal_force(F[:, :2], P[:, :2])
            for F, P in zip(sig["contact_forces"], sig["contact_points"])
        ]
    )
    return np.abs(eta[-50:] - 12.0).max() < 0.3 and metrics["contact_force_error_final_N"] < 0.3


@pytest.mark.parametrize("m,zeta", [(60.0, 0.02), (60.0, 0.2)])
def test_contact_loop_period_map_agrees_with_simulation(tmp_path, m, zeta):
    """Our prototype saw the internal force grow at m = 60 kg with 2 % contact damping and settle
    at 20 %. With the plant integrated to convergence both are stable, and both runs are
    regulated: the growth at 2 % is that of 1 ms runge_kutta2 steps (which the analysis flags
    as not converged, and whose run does diverge)."""
    s = _contact(m, zeta)
    if zeta < 0.1:
        s.simulation.integrator = "runge_kutta2"  # the prototype's (and our first) integration
    r = analyze_sampled(s, s.simulation.duration, expected_zeros=1)
    assert r["stable_excluding_neutral"]
    assert abs(r["spectral_radius"] - 1.0) < RHO_AGREEMENT_TOL  # only the neutral direction is ~1
    assert r["integrator_converged"] is (zeta > 0.1)
    if zeta < 0.1:
        assert not r["scenario_integrator"]["stable_excluding_neutral"]
        with pytest.raises(SimulationError):  # the numerical growth ends in a divergence
            run(s, tmp_path / "coarse", meshcat=False, progress=False)
        s.simulation.max_step /= ANALYSIS_REFINEMENT
    assert _regulated(s, tmp_path)
