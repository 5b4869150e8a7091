"""Output folders never lose a user's files (docs/guide/failure_behaviour.md): a run replaces
only a folder drake-coop wrote (its marker file), follows symlinks to their real target, refuses
the current folder and the installed package, sanitizes scenario names, honours the umask and
leaves no ``.tmp-``/``.old-`` folder behind, whatever ends it."""

import json
import os
import pathlib

import pytest
from reliability_helpers import cli, one_line

import drake_coop
from drake_coop.errors import EXIT_CODES, ConfigError, SimulationError
from drake_coop.resources import diagrams_dir
from drake_coop.runner import run
from drake_coop.runner.output import MARKER, commit_output, prepare_output, safe_name
from drake_coop.scenario import load_scenario

SHORT_S = "0.05"


def _leftovers(folder: pathlib.Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


def _run_cli(capsys, out):
    return cli(capsys, "run", "hold_posture", "--out", out, "--duration", SHORT_S, "--no-meshcat")


def test_a_folder_of_user_files_with_a_stray_metrics_json_is_refused_and_kept(capsys, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "metrics.json").write_text('{"mine": true}')
    (out / "thesis.tex").write_text("keep me")
    code, stdout, stderr = _run_cli(capsys, out)
    assert code == EXIT_CODES["bad_input"]
    assert "not written by drake-coop" in one_line(stderr) and str(out) in one_line(stderr)
    assert "running" not in stdout  # refused before the world is built
    assert (out / "thesis.tex").read_text() == "keep me"
    assert json.loads((out / "metrics.json").read_text()) == {"mine": True}
    assert _leftovers(tmp_path) == []


@pytest.mark.slow
def test_a_previous_run_is_replaced_as_a_whole(capsys, tmp_path):
    out = tmp_path / "run"
    assert _run_cli(capsys, out)[0] == 0
    marker = json.loads((out / MARKER).read_text())
    assert "metrics.json" in marker["files"] and "signals.npz" in marker["files"]
    (out / "metrics.json").write_text("{}")  # a file the run wrote, whatever it holds now
    assert _run_cli(capsys, out)[0] == 0
    assert json.loads((out / "metrics.json").read_text())["status"] == "completed"
    assert _leftovers(tmp_path) == []


def test_a_run_folder_the_user_added_a_file_to_is_refused(capsys, tmp_path):
    out = tmp_path / "run"
    assert _run_cli(capsys, out)[0] == 0
    (out / "my_notes.md").write_text("observations")
    code, _, stderr = _run_cli(capsys, out)
    assert code == EXIT_CODES["bad_input"] and "my_notes.md" in one_line(stderr)
    assert (out / "my_notes.md").read_text() == "observations"


def test_a_folder_filled_during_the_run_is_not_replaced(tmp_path):
    """The check is made again before the replacement: a file that appears in --out while the
    run simulates survives, and the finished run is kept (and named) next to it."""
    out = tmp_path / "run"
    tmp = prepare_output(out)
    out.mkdir()
    (out / "thesis.tex").write_text("keep me")
    (tmp / "metrics.json").write_text("{}")
    with pytest.raises(ConfigError, match="the finished run is kept in") as err:
        commit_output(tmp, out)
    assert (out / "thesis.tex").read_text() == "keep me"
    assert str(tmp) in str(err.value) and (tmp / "metrics.json").exists()


def test_an_older_run_folder_without_the_marker_gets_a_hint(capsys, tmp_path):
    out = tmp_path / "old_run"
    out.mkdir()
    (out / "metrics.json").write_text('{"status": "completed"}')
    code, _, stderr = _run_cli(capsys, out)
    assert code == EXIT_CODES["bad_input"] and "an older drake-coop run?" in one_line(stderr)


@pytest.mark.slow
def test_a_symlinked_out_writes_into_its_target_and_keeps_the_link(capsys, tmp_path):
    target = tmp_path / "real"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    for _ in range(2):  # a first run into the empty target, then a replacement
        assert _run_cli(capsys, link)[0] == 0
        assert link.is_symlink() and os.readlink(link) == str(target)
        assert (target / "metrics.json").exists() and (target / MARKER).exists()
        assert _leftovers(tmp_path) == []


def test_a_symlink_to_a_folder_of_user_files_is_refused(capsys, tmp_path):
    target = tmp_path / "real"
    target.mkdir()
    (target / "data.csv").write_text("1,2")
    link = tmp_path / "link"
    link.symlink_to(target)
    code, _, stderr = _run_cli(capsys, link)
    assert code == EXIT_CODES["bad_input"] and "not written by drake-coop" in one_line(stderr)
    assert (target / "data.csv").read_text() == "1,2" and link.is_symlink()


def test_a_dangling_symlink_is_refused_before_anything_runs(capsys, tmp_path):
    link = tmp_path / "dangling"
    link.symlink_to(tmp_path / "nowhere")
    code, stdout, stderr = _run_cli(capsys, link)
    assert code == EXIT_CODES["bad_input"] and "does not exist" in one_line(stderr)
    assert "running" not in stdout and _leftovers(tmp_path) == []


def test_the_current_folder_and_its_ancestors_are_refused(capsys, tmp_path, monkeypatch):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    for out in (".", "..", str(tmp_path)):
        code, _, stderr = _run_cli(capsys, out)
        assert code == EXIT_CODES["bad_input"], out
        assert "current folder" in one_line(stderr)
    assert list(work.iterdir()) == [] and _leftovers(tmp_path) == []


def test_a_folder_inside_the_installed_package_is_refused(capsys):
    inside = pathlib.Path(drake_coop.__file__).resolve().parent / "out_here"
    code, _, stderr = _run_cli(capsys, inside)
    assert code == EXIT_CODES["bad_input"] and "installed drake_coop package" in one_line(stderr)
    assert not inside.exists()


@pytest.mark.parametrize(
    "name,expected",
    [
        ("../../escape", "escape"),
        ("/etc/passwd", "etc_passwd"),
        ("..", "scenario"),
        (".hidden", "hidden"),
        ("a b/c", "a_b_c"),
        ("panda_position_only", "panda_position_only"),
    ],
)
def test_scenario_names_become_one_safe_file_name(name, expected):
    assert safe_name(name) == expected


@pytest.mark.slow
def test_a_hostile_scenario_name_stays_in_the_default_folder(capsys, tmp_path, monkeypatch):
    text = (diagrams_dir() / "hold_posture.yaml").read_text()
    scenario = tmp_path / "hostile.yaml"
    scenario.write_text(text + "\nname: ../../escaped\n")
    monkeypatch.chdir(tmp_path)
    code, _, _ = cli(capsys, "run", scenario, "--duration", SHORT_S, "--no-meshcat")
    assert code == 0
    assert (tmp_path / "out" / "escaped" / "metrics.json").exists()
    assert not (tmp_path.parent / "escaped").exists()


def test_the_umask_is_honoured(tmp_path):
    scenario = load_scenario("hold_posture")
    old = os.umask(0o027)
    try:
        run(scenario, tmp_path / "run", duration=float(SHORT_S), meshcat=False, progress=False)
    finally:
        os.umask(old)
    assert (tmp_path / "run").stat().st_mode & 0o777 == 0o750


def test_no_temporary_folder_survives_a_failed_run(tmp_path, monkeypatch):
    import drake_coop.runner.report as report

    def broken(*args, **kwargs):
        raise SimulationError("simulated failure")

    monkeypatch.setattr(report, "simulate", broken)
    with pytest.raises(SimulationError):
        run(load_scenario("hold_posture"), tmp_path / "run", meshcat=False, progress=False)
    assert _leftovers(tmp_path) == []
    record = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert record["status"] == "failed" and "simulated failure" in record["error"]
