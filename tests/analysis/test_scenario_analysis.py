"""`drake-coop analyze` on the scenarios, against the issue's claims (slow: they settle the
loops)."""

import json

import numpy as np
import pytest

from drake_coop.analysis.analyze import analyze
from drake_coop.cli import main
from drake_coop.math.distributed_planner import measured_internal_force
from drake_coop.runner import run
from drake_coop.scenario import load_scenario

pytestmark = pytest.mark.slow

AD_FD_RTOL = 1e-6  # the issue: autodiff and finite differences agree to <= 1e-6 relative
MIN_SHIPPED_ZETA = 0.1  # issue 22, Done means: every non-structural mode of Sec. VII-B (goal 0.3)


def test_position_only_abdallah_is_stable_with_only_the_explained_structural_zeros(tmp_path):
    assert (
        main(
            [
                "analyze",
                "abdallah_position_only",
                "--json",
                str(tmp_path / "a.json"),
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    r = json.loads((tmp_path / "a.json").read_text())
    for key in ("stable", "max_real_part", "eigenvalues", "method", "autodiff_vs_fd_max_rel_diff"):
        assert key in r
    assert r["stable"] and r["max_real_part"] < 0
    assert r["method"] == "autodiff" and r["autodiff_vs_fd_max_rel_diff"] <= AD_FD_RTOL
    assert (
        len(r["structural_zeros"]) == r["structural_zeros_expected"]["count"] == 3
        and not r["neutral_modes"]
    )
    for z in r["structural_zeros"]:  # exact zeros (a continuum of equilibria), not near-zero modes
        assert abs(complex(*z["eigenvalue"])) < 1e-6
    assert r["structural_zeros_expected"]["null_space_dimension"] == 5  # 14 joints − 9 rows of Ĵ
    assert (tmp_path / "poles.png").stat().st_size > 5000
    # the damping report: every non-structural mode once per conjugate pair, least damped
    # first; with the shipped relative-velocity damping of the internal loop every mode has
    # ζ >= 0.1 (issue 22; the paper's law leaves the relative rotation at ζ = 0.011, see
    # tests/test_tune.py) and nothing is flagged
    rows = r["damping_report"]
    assert rows and r["min_damping_ratio"] == rows[0]["damping_ratio"]
    assert r["min_damping_ratio"] >= MIN_SHIPPED_ZETA
    assert not r["warnings"] and not r["lightly_damped_modes"] and "WARNING" not in r["verdict"]


def test_unstable_variant_is_reported_unstable_and_the_simulation_grows(tmp_path, capsys):
    s = load_scenario("szewczyk_transport_unstable")
    assert (
        main(
            [
                "analyze",
                "szewczyk_transport_unstable",
                "--json",
                str(tmp_path / "u.json"),
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert "sampled loop" in printed and "with the scenario's integrator" in printed
    r = json.loads((tmp_path / "u.json").read_text())
    assert not r["stable"] and r["offending_modes"]
    assert any(name.startswith("arm1") for name in r["offending_modes"][0]["dominant_states"])
    assert not r["szewczyk_conditions"]["F_y^1 Eqs. (24)-(25)"]["ok"]
    assert not r["sampled"]["stable"] and r["sampled"]["spectral_radius"] > 1
    # a genuine instability: the converged and the scenario's own integration agree on it
    # (ρ = 1.0145 vs 1.0123 at 1 ms)
    assert (
        r["sampled"]["integrator_verdicts_agree"]
        and r["sampled"]["scenario_integrator"]["spectral_radius"] > 1
    )
    # simulation (the run guard off: it would stop the run at the first pull, ~1.1 s): the
    # internal-force error grows at about the predicted (sampled) rate
    s.safety.guard = False
    run(s, tmp_path / "run", meshcat=False, progress=False)
    sig = np.load(tmp_path / "run" / "signals.npz")
    t = sig["t"]
    eta = np.array(
        [
            measured_internal_force(F[:, :2], P[:, :2])
            for F, P in zip(sig["contact_forces"], sig["contact_points"])
        ]
    )
    err = np.abs(eta - 12.0)
    early, late = err[(t > 0.05) & (t < 0.3)].max(), err[(t > 1.7) & (t < 2.0)].max()
    rate = r["sampled"]["max_real_part_equivalent"]
    assert late > 20 * early
    assert np.log(late / early) / 1.65 == pytest.approx(rate, rel=0.5)


def test_contact_task_f_y2_loop_violates_eq_25_yet_is_stable_in_the_linearized_loop():
    r = analyze(load_scenario("szewczyk_contact"))
    assert not r["szewczyk_conditions"]["F_y^2 Eqs. (24)-(25)"]["ok"]
    # every mode decays except the predicted free object direction, a drift of Re λ ~ +7e-4 /s
    assert r["stable_excluding_neutral"] and r["max_real_part"] < -1.0
    assert len(r["neutral_modes"]) == 1 and abs(r["neutral_modes"][0]["eigenvalue"][0]) < 1e-2
    assert r["sampled"]["stable_excluding_neutral"] and r["sampled"]["integrator_converged"]
