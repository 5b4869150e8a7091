"""Run what was asked, and hostile or careless YAML refused fast in one line (issue 20, items 1
and 5): anchors/aliases (a "billion laughs"), duplicate keys, deep nesting, size, encodings; for
scenarios, world files and sweep specs alike."""

import re
import time

import pytest
from reliability_helpers import cli, one_line

from drake_coop.errors import EXIT_CODES
from drake_coop.resources import diagrams_dir

#: A refused file is refused within this wall time [s] (generous: it is milliseconds).
REFUSE_WITHIN_S = 5.0

BILLION_LAUGHS = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(8)
)
CASES = {
    "alias": (BILLION_LAUGHS, r"line \d+: YAML anchors and aliases \(&, \*\) are not accepted"),
    "duplicate": (
        "description: a\nsimulation: {duration: 1.0}\nsimulation: {duration: 2.0}\n",
        r"line 3: duplicate key 'simulation' \(first at line 2\)",
    ),
    "nested_duplicate": (
        "world:\n  model_set: abdallah\n  object: bar\n  model_set: fingers\n",
        r"line 4: duplicate key 'model_set' \(first at line 2\)",
    ),
    "deep": ("a: " + "[" * 100 + "]" * 100 + "\n", r"line 1: nested deeper than 32 levels"),
    # libyaml's own bound refuses 100 000 levels before the event walk sees them
    "very_deep": ("a: " + "[" * 100_000 + "]" * 100_000 + "\n", r"not valid YAML at line 1"),
    "big": ("description: x\n# " + "x" * 2_100_000 + "\n", r"larger than the 2000000"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_scenario_files_are_refused_in_one_line(capsys, tmp_path, case):
    text, match = CASES[case]
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    t0 = time.perf_counter()
    code, stdout, stderr = cli(capsys, "run", path, "--out", tmp_path / "o", "--no-meshcat")
    assert time.perf_counter() - t0 < REFUSE_WITHIN_S
    assert code == EXIT_CODES["bad_input"]
    line = one_line(stderr)
    assert str(path) in line and re.search(match, line), line
    assert "running" not in stdout and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "data, match",
    [
        ("description: x\n".encode("utf-16"), r"the file is UTF-16 text; expected UTF-8"),
        (b"description: caf\xe9\n", r"not UTF-8 text \(byte 0xe9 at line 1\)"),
    ],
    ids=["utf16", "latin1"],
)
def test_files_that_are_not_utf8_are_named(capsys, tmp_path, data, match):
    path = tmp_path / "bad.yaml"
    path.write_bytes(data)
    code, _, stderr = cli(capsys, "run", path, "--out", tmp_path / "o", "--no-meshcat")
    assert code == EXIT_CODES["bad_input"]
    line = one_line(stderr)
    assert str(path) in line and re.search(match, line), line


def test_a_world_file_and_a_sweep_spec_get_the_same_checks(capsys, tmp_path):
    world = tmp_path / "w.yaml"
    world.write_text("directives: []\narms: []\narms: []\n")
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"world: {{file: {world}}}\n")
    code, _, stderr = cli(capsys, "run", scenario, "--out", tmp_path / "o", "--no-meshcat")
    assert code == EXIT_CODES["bad_input"]
    assert re.search(rf"{re.escape(str(world))}: line 3: duplicate key 'arms'", one_line(stderr))
    spec = tmp_path / "sweep.yaml"
    spec.write_text(BILLION_LAUGHS)
    code, _, stderr = cli(capsys, "sweep", spec, "--out", tmp_path / "so")
    assert code == EXIT_CODES["bad_input"]
    assert re.search(rf"{re.escape(str(spec))}: line \d+: YAML anchors", one_line(stderr))


def test_a_path_that_does_not_exist_never_runs_the_shipped_file_of_that_name(capsys, tmp_path):
    assert (diagrams_dir() / "szewczyk_transport.yaml").is_file()
    out = tmp_path / "o"
    for arg in ("/nonexistent/dir/szewczyk_transport.yaml", "szewczyk_transport.yaml"):
        code, stdout, stderr = cli(capsys, "run", arg, "--out", out, "--no-meshcat")
        assert code == EXIT_CODES["bad_input"]
        line = one_line(stderr)
        assert f"no file '{arg}'" in line and "shipped scenario of that name is" in line, line
        assert "running" not in stdout and not out.exists()
