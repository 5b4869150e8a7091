"""Bad scenario files and bad command lines: one line naming the file/key or argument, exit
code 2 (bad input), and nothing simulated or written."""

import pytest
from reliability_helpers import cli, one_line

from drake_coop.errors import EXIT_CODES
from drake_coop.resources import diagrams_dir

BASE = {
    "abdallah": (diagrams_dir() / "abdallah_position_only.yaml").read_text(),
    "szewczyk": (diagrams_dir() / "szewczyk_transport.yaml").read_text(),
}


@pytest.mark.parametrize(
    "base,edit,match",
    [
        ("", lambda t: "", "empty scenario file"),
        ("", lambda t: "world: [unclosed", "not valid YAML"),
        ("", lambda t: "- 1\n- 2\n", "expected a mapping at the top level"),
        ("abdallah", lambda t: t.replace("duration: 3.0", "duration: .nan"), "simulation.duration"),
        (
            "abdallah",
            lambda t: t.replace(
                "interaction_force_reference: 20.0", "interaction_force_reference: .inf"
            ),
            "interaction_force_reference: expected a finite number",
        ),
        (
            "abdallah",
            lambda t: t.replace(
                "    control_period: 0.001",
                "    desired_position: [.nan, 0.5, -0.4]\n    control_period: 0.001",
            ),
            r"desired_position\[0\]: expected a finite number",
        ),
        (
            "abdallah",
            lambda t: t.replace(
                "object_stiffness: [200, 200, 200, 5, 5, 5]",
                "object_stiffness: [-200, 200, 200, 5, 5, 5]",
            ),
            r"object_impedance\.object_stiffness\[0\]: expected >= 0",
        ),
        (
            "abdallah",
            lambda t: t.replace("model: bushing", "model: rigid"),
            "'rigid' is not supported",
        ),
        (
            "szewczyk",
            lambda t: t.replace("internal_force: 12.0", "internal_force: .nan"),
            "internal_force",
        ),
        (
            "szewczyk",
            lambda t: t.replace("internal_force: 12.0", "internal_force: -12.0"),
            "point contacts can only push",
        ),
        (
            "abdallah",
            lambda t: t + "\nfaults: [{kind: melt}]\n",
            r"faults\[0\]\.kind: expected one of",
        ),
        (
            "abdallah",
            lambda t: t + "\nfaults: [{index: 12}]\n",
            r"faults\[0\]\.index: expected -1 \(all\) or 0\.\.11",
        ),
        ("abdallah", lambda t: t + "\nfaults: [{kind: noise, sigma: 0}]\n", r"faults\[0\]\.sigma"),
        (
            "abdallah",
            lambda t: t + "\nfaults: [{start_s: 1.0, end_s: 0.5}]\n",
            r"faults\[0\]\.end_s",
        ),
        (
            "abdallah",
            lambda t: t + "\nsafety: {on_sensor_fault: ignore}\n",
            r"safety\.on_sensor_fault",
        ),
        (
            "abdallah",
            lambda t: t + "\nsafety: {max_contact_force_N: -1}\n",
            r"safety\.max_contact_force_N",
        ),
        ("abdallah", lambda t: t + "\nsafety: {hold_ticks: 0}\n", r"safety\.hold_ticks"),
    ],
)
def test_bad_scenario_file_is_one_line_naming_file_and_key(
    capsys, tmp_path, bad_yaml, base, edit, match
):
    import re

    path = bad_yaml(edit(BASE.get(base, "")))
    out = tmp_path / "out"
    code, stdout, stderr = cli(capsys, "run", path, "--out", out, "--no-meshcat")
    assert code == EXIT_CODES["bad_input"]
    line = one_line(stderr)
    assert str(path) in line and re.search(match, line), line
    assert "running" not in stdout  # refused at load, before anything runs
    assert not out.exists()


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "-inf"])
def test_bad_duration_is_refused_before_running(capsys, tmp_path, value):
    out = tmp_path / "out"
    code, stdout, stderr = cli(
        capsys, "run", "hold_posture", f"--duration={value}", "--out", out, "--no-meshcat"
    )
    assert code == EXIT_CODES["bad_input"]
    assert "duration: expected a finite value > 0" in one_line(stderr)
    assert not out.exists() and "running" not in stdout


def test_out_naming_a_file_is_one_line(capsys, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    code, _, stderr = cli(capsys, "run", "hold_posture", "--out", f, "--duration", "0.1")
    assert code == EXIT_CODES["bad_input"]
    assert "exists and is not a folder" in one_line(stderr)
    assert f.read_text() == "x"


def test_out_that_cannot_be_created_fails_before_simulating(capsys, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    code, stdout, stderr = cli(
        capsys, "run", "hold_posture", "--out", f / "sub", "--duration", "0.1", "--no-meshcat"
    )
    assert code == EXIT_CODES["bad_input"]
    assert "cannot write into" in one_line(stderr)
    assert "real_time_factor" not in stdout  # nothing was simulated


def test_unknown_scenario_lists_the_valid_ones(capsys):
    code, _, stderr = cli(capsys, "run", "no_such_scenario")
    assert code == EXIT_CODES["bad_input"] and "hold_posture" in one_line(stderr)


def test_internal_error_is_one_line_and_debug_shows_the_traceback(capsys, monkeypatch, tmp_path):
    import drake_coop.runner as runner

    def broken(*args, **kwargs):
        raise KeyError("boom")

    monkeypatch.setattr(runner, "run", broken)
    code, _, stderr = cli(capsys, "run", "hold_posture", "--out", tmp_path / "o")
    assert code == EXIT_CODES["internal_error"]
    assert "internal error: KeyError" in one_line(stderr)
    code, _, stderr = cli(capsys, "--debug", "run", "hold_posture", "--out", tmp_path / "o")
    assert code == EXIT_CODES["internal_error"] and "Traceback" in stderr
