"""drake-coop compare: two scenarios side by side (short runs), the table and the overlaid plots;
the robustness perturbations change what they say they change and nothing else."""

import pytest

from drake_coop.cli import main
from drake_coop.compare import NOMINAL, PERTURBATIONS, ROBUSTNESS_STEP_FACTOR, perturbed
from drake_coop.errors import ConfigError
from drake_coop.scenario import load_scenario

DURATION_S = "0.2"


@pytest.mark.slow
def test_compare_writes_the_table_and_plots(tmp_path, capsys):
    out = tmp_path / "cmp"
    code = main(
        [
            "compare",
            "abdallah_position_only",
            "abdallah_full_pose",
            "--duration",
            DURATION_S,
            "--out",
            str(out),
        ]
    )
    assert code == 0
    text = (out / "comparison.md").read_text()
    for needle in (
        "`abdallah_position_only`",
        "`abdallah_full_pose`",
        "position error max",
        "joint torque RMS",
        "real-time factor",
    ):
        assert needle in text
    assert "| status | completed | completed |" in text
    assert (out / "object_position.png").stat().st_size > 0
    assert (out / "joint_torque.png").stat().st_size > 0
    assert "comparison.md" in capsys.readouterr().out


@pytest.mark.slow
def test_compare_the_humanoid_transport_pair(tmp_path):
    """The issue's command on short runs: distributed against centralized on one plant."""
    out = tmp_path / "cmp"
    names = ["szewczyk_humanoid_transport", "abdallah_humanoid_transport"]
    code = main(
        ["compare", *names, "--duration", "0.6", "--out", str(out), "--robustness"]
        + ["--workers", "2"]
    )
    assert code == 0
    text = (out / "comparison.md").read_text()
    assert "| status | completed | completed |" in text
    # the robustness reruns (on the sweep engine): a row per perturbation, each run completed
    # (0.6 s is before the sampling perturbation's instability grows past the guard)
    for label in (NOMINAL, *(p for p, _ in PERTURBATIONS)):
        row = next(line for line in text.splitlines() if line.startswith(f"| {label} ("))
        assert row.count("completed") == 2, row
    rows = {line.split("|")[1].strip(): line for line in text.splitlines() if line.startswith("| ")}
    for row in ("orientation error RMS [rad]", "controller tick, median [µs]"):
        cells = [c.strip() for c in rows[row].split("|")[2:-1]]
        assert len(cells) == 2 and all(c != "—" and float(c) >= 0.0 for c in cells)
    for png in ("object_position", "joint_torque", "tracking_error", "internal_force"):
        assert (out / f"{png}.png").stat().st_size > 0


def test_compare_needs_two_scenarios(capsys):
    assert main(["compare", "hold_posture"]) == 2
    assert "at least two scenarios" in capsys.readouterr().err


@pytest.mark.slow
def test_perturbations_change_what_they_say():
    s = load_scenario("szewczyk_transport")
    minus = perturbed(s, "mass -20 %")
    nominal = 0.5  # models/planar_cell box.sdf
    assert minus.world.object_mass == pytest.approx(0.8 * nominal)
    assert minus.controller.config.object_mass == pytest.approx(nominal)
    bias = perturbed(s, "bias 2 N")
    assert bias.faults[-1].kind == "bias" and bias.faults[-1].value == 2.0
    # szewczyk_transport runs at 5 ms: the other sampling is 1 ms; abdallah's 1 ms goes to 5 ms
    assert perturbed(s, "other sampling").controller.config.control_period == 0.001
    assert s.controller.config.control_period == 0.005  # the original is untouched
    a = load_scenario("abdallah_position_only")
    assert perturbed(a, "other sampling").controller.config.control_period == 0.005
    with pytest.raises(ConfigError, match="not sampled"):
        perturbed(load_scenario("hold_posture"), "other sampling")
    assert len(PERTURBATIONS) == 5
    # every robustness run, the nominal one included, integrates at the robustness step
    for label in (NOMINAL, *(p for p, _ in PERTURBATIONS[:4])):
        step = perturbed(s, label).simulation.max_step
        assert step == pytest.approx(ROBUSTNESS_STEP_FACTOR * s.simulation.max_step)
    assert perturbed(s, NOMINAL).world == s.world
