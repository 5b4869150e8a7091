"""A sweep's journal survives crashes and careless reuse (drake_coop/sweep/engine.py): a torn
last line is cut and its point rerun, malformed or foreign rows are refused naming the line, an
edited base scenario is a different sweep, and the sweep's resources are bounded before any
worker starts (point count, worker count, scheduler address)."""

import json
import shutil
import tracemalloc

import pandas as pd
import pytest
from reliability_helpers import cli, one_line

from drake_coop.errors import EXIT_CODES, ConfigError
from drake_coop.resources import diagrams_dir
from drake_coop.sweep import load_sweep, load_sweep_text, run_sweep
from drake_coop.sweep.engine import JOURNAL, LOCK, read_journal

KP = [300.0, 400.0, 500.0]
SPEC = f"""\
scenario: base.yaml
duration: 0.02
compute: [metrics]
parameters:
  controller.joint_pd.kp: {{values: {KP}}}
"""
#: Memory a refused 10^7-point spec may take while it is checked [bytes].
REFUSED_SPEC_PEAK_BYTES = 50e6


@pytest.fixture(scope="module")
def client():
    """One in-process Dask worker thread for the whole module (no processes to clean up)."""
    from distributed import Client

    c = Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0")
    yield c
    c.close()


@pytest.fixture
def folder(tmp_path):
    """A folder with the spec and its base scenario (hold_posture)."""
    shutil.copy(diagrams_dir() / "hold_posture.yaml", tmp_path / "base.yaml")
    (tmp_path / "s.yaml").write_text(SPEC)
    return tmp_path


def _sweep(folder, client):
    spec = load_sweep(folder / "s.yaml")
    return run_sweep(spec, folder / "out", progress=False, client=client)


def _journal_ids(out):
    return sorted(json.loads(x)["point_id"] for x in (out / JOURNAL).read_text().splitlines())


def _parquet_ids(out):
    return sorted(pd.read_parquet(out / "results.parquet")["point_id"])


@pytest.mark.slow
def test_a_torn_last_line_is_cut_and_its_point_runs_again(folder, client, capsys):
    out = folder / "out"
    _sweep(folder, client)
    lines = (out / JOURNAL).read_text().splitlines(keepends=True)
    torn = lines[-1][: len(lines[-1]) // 2]  # a crash mid-write of the last row
    (out / JOURNAL).write_text("".join(lines[:-1]) + torn)
    lost = json.loads(lines[-1])["point_id"]
    capsys.readouterr()
    df = _sweep(folder, client)
    assert "cut short" in capsys.readouterr().err
    assert _journal_ids(out) == [0, 1, 2] == _parquet_ids(out)  # every point exactly once
    assert sorted(df["point_id"]) == [0, 1, 2] and (df["status"] == "completed").all()
    assert lost in df["point_id"].tolist()


@pytest.mark.parametrize(
    "row,match",
    [
        ('{"status": "completed"}', "expected an integer point_id"),
        ('{"point_id": 99, "seed": 0, "status": "completed"}', "not a point of this spec"),
        (
            '{"point_id": 1, "status": "completed", "seed": 0, "controller.joint_pd.kp": 1.0}',
            "foreign row",
        ),
        ("[1, 2, 3]", "expected a JSON object"),
        ('{"point_id": 0, "seed": 0}', "has no status"),
    ],
)
def test_a_malformed_or_foreign_row_is_refused_naming_the_line(folder, client, row, match):
    out = folder / "out"
    _sweep(folder, client)
    rows = (out / JOURNAL).read_text().splitlines()
    keep = [r for r in rows if json.loads(r)["point_id"] != 1]
    (out / JOURNAL).write_text("\n".join([*keep, row]) + "\n")
    with pytest.raises(ConfigError, match=match) as err:
        _sweep(folder, client)
    assert f"{JOURNAL}: line 3" in str(err.value)


@pytest.mark.slow
def test_another_specs_rows_in_the_folder_are_refused(folder, client):
    """Resuming into a folder whose journal came from another spec (same spec.yaml, rows
    copied in from a sweep with other values) is refused, not merged."""
    other = folder / "other"
    other.mkdir()
    shutil.copy(folder / "base.yaml", other / "base.yaml")
    (other / "s.yaml").write_text(SPEC.replace(str(KP), "[100.0, 200.0, 250.0]"))
    _sweep(other, client)
    _sweep(folder, client)
    shutil.copy(other / "out" / JOURNAL, folder / "out" / JOURNAL)
    with pytest.raises(ConfigError, match="foreign row"):
        _sweep(folder, client)


def test_a_duplicate_row_is_refused(folder, client):
    out = folder / "out"
    _sweep(folder, client)
    first = (out / JOURNAL).read_text().splitlines()[0]
    with open(out / JOURNAL, "a") as fh:
        fh.write(first + "\n")
    with pytest.raises(ConfigError, match="already in the journal"):
        read_journal(out, load_sweep(folder / "s.yaml"))


def test_an_edited_base_scenario_is_a_different_sweep(folder, client, capsys):
    _sweep(folder, client)
    base = folder / "base.yaml"
    base.write_text(base.read_text().replace("kd: 40.0", "kd: 45.0"))
    code, _, stderr = cli(capsys, "sweep", folder / "s.yaml", "--out", folder / "out")
    assert code == EXIT_CODES["bad_input"]
    assert "the base scenario" in one_line(stderr) and "changed" in one_line(stderr)


def test_a_folder_of_user_files_is_not_a_sweep_folder(folder, capsys):
    out = folder / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    code, _, stderr = cli(capsys, "sweep", folder / "s.yaml", "--out", out, "--workers", "1")
    assert code == EXIT_CODES["bad_input"] and "holds no sweep" in one_line(stderr)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]


def test_a_second_sweep_into_a_busy_folder_is_refused(folder, client):
    import fcntl

    _sweep(folder, client)
    with open(folder / "out" / LOCK, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        with pytest.raises(ConfigError, match="another sweep is writing"):
            _sweep(folder, client)


def test_ten_million_points_are_refused_before_any_is_generated(folder, capsys):
    text = SPEC.replace(f"{{values: {KP}}}", "{lin_space: [100.0, 900.0], num: 10000000}")
    tracemalloc.start()
    try:
        with pytest.raises(ConfigError, match="10,000,000 points"):
            load_sweep_text(text, filename=str(folder / "s.yaml"))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < REFUSED_SPEC_PEAK_BYTES
    big = folder / "big.yaml"
    big.write_text(text)
    code, _, stderr = cli(capsys, "sweep", big, "--out", folder / "out")
    assert code == EXIT_CODES["bad_input"] and "--max-points" in one_line(stderr)


@pytest.mark.parametrize("workers", ["-1", "0", "4", "1000"])
def test_workers_outside_one_to_the_point_count_are_refused(folder, capsys, workers):
    code, _, stderr = cli(
        capsys, "sweep", folder / "s.yaml", "--out", folder / "out", "--workers", workers
    )
    assert code == EXIT_CODES["bad_input"] and "--workers" in one_line(stderr)
    assert not (folder / "out").exists()


@pytest.mark.parametrize(
    "address,match",
    [
        ("foo://x", "expected tcp://host:port"),
        ("tcp://127.0.0.1:99999", "expected tcp://host:port"),
        ("tcp://127.0.0.1:1", "no Dask scheduler answers"),
    ],
)
def test_a_bad_or_silent_scheduler_is_one_line(folder, capsys, address, match):
    code, _, stderr = cli(
        capsys, "sweep", folder / "s.yaml", "--out", folder / "out", "--scheduler", address
    )
    assert code == EXIT_CODES["bad_input"] and match in one_line(stderr)


@pytest.mark.parametrize(
    "block,match",
    [
        (
            "random:\n  controller.joint_pd.kd: {uniform: [30.0, 50.0], low: 45.0, high: 35.0}\n"
            "samples: 2\n",
            "expected low < high",
        ),
        ("  safety.stale_ticks: {values: [20, 1.5]}\n", "holds an integer there, got 1.5"),
        (
            "random:\n  safety.stale_ticks: {uniform: [10.0, 30.0]}\nsamples: 2\n",
            "draw it with choice",
        ),
    ],
)
def test_clip_bounds_and_integer_keys_are_checked(folder, block, match):
    with pytest.raises(ConfigError, match=match):
        load_sweep_text(SPEC + block, filename=str(folder / "s.yaml"))


def test_integer_grid_values_reach_the_scenario_as_integers(folder):
    spec = load_sweep_text(
        SPEC + "  safety.stale_ticks: {values: [20, 30]}\n", filename=str(folder / "s.yaml")
    )
    values = [p.values["safety.stale_ticks"] for p in spec.points()]
    assert values == [20, 30] * 3 and all(type(v) is int for v in values)


@pytest.mark.slow
def test_a_resume_with_fewer_points_left_than_workers_runs(folder, client):
    """``--workers`` is checked against the spec's points; a resume with one point left and
    two workers starts what it needs (it was refused: "expected 1..1 worker processes")."""
    out = folder / "out"
    _sweep(folder, client)
    rows = (out / JOURNAL).read_text().splitlines()
    (out / JOURNAL).write_text("\n".join(rows[:2]) + "\n")
    df = run_sweep(load_sweep(folder / "s.yaml"), out, workers=2, progress=False)
    assert sorted(df["point_id"]) == [0, 1, 2] and _journal_ids(out) == [0, 1, 2]


def test_a_base_scenario_path_is_taken_from_the_specs_folder_only(tmp_path, monkeypatch):
    """``scenario: base.yaml`` missing next to the spec is an error, even when the current
    folder has a base.yaml (it was silently loaded from there)."""
    spec_dir, cwd = tmp_path / "specs", tmp_path / "cwd"
    spec_dir.mkdir()
    cwd.mkdir()
    shutil.copy(diagrams_dir() / "hold_posture.yaml", cwd / "base.yaml")
    (spec_dir / "s.yaml").write_text(SPEC)
    monkeypatch.chdir(cwd)
    with pytest.raises(ConfigError, match="no file"):
        load_sweep(spec_dir / "s.yaml")


@pytest.mark.slow
def test_the_identity_is_the_content_so_a_moved_project_resumes(folder, client):
    """A sweep folder moved with its spec and base scenario resumes (the digests are of the
    files' content, not of absolute paths)."""
    _sweep(folder, client)
    moved = folder.parent / "moved"
    shutil.move(str(folder), moved)
    rows = (moved / "out" / JOURNAL).read_text().splitlines()
    (moved / "out" / JOURNAL).write_text("\n".join(rows[:2]) + "\n")
    df = _sweep(moved, client)
    assert sorted(df["point_id"]) == [0, 1, 2]


@pytest.mark.slow
def test_a_busy_dashboard_port_gives_no_dask_warning(folder):
    """Dask's scheduler serves HTTP on 8787 unless told otherwise; the sweep's LocalCluster
    takes a free port, so a busy 8787 (another cluster, a notebook) prints nothing."""
    import socket
    import warnings

    busy = socket.socket()
    try:
        busy.bind(("127.0.0.1", 8787))
        busy.listen()
    except OSError:
        pass  # already taken by someone else: the same situation
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            run_sweep(load_sweep(folder / "s.yaml"), folder / "out", workers=1, progress=False)
    finally:
        busy.close()
    assert not [w for w in caught if "already in use" in str(w.message)]


@pytest.mark.parametrize(
    "tail,kept",
    [
        ('{"point_id": 2, "se\n', 2),  # torn, yet ending in a newline byte
        ('{"point_id": 2, "se\n  ', 2),  # ... followed by blanks
        (None, 3),  # the last row whole but without its newline: kept, the newline added
    ],
    ids=["torn_with_newline", "torn_then_blanks", "whole_without_newline"],
)
@pytest.mark.slow
def test_the_journal_tail_is_cut_exactly(folder, client, tail, kept):
    out = folder / "out"
    _sweep(folder, client)
    rows = (out / JOURNAL).read_text().splitlines()
    text = "\n".join(rows[:2]) + "\n" + (tail if tail is not None else rows[2])
    (out / JOURNAL).write_text(text)
    done = read_journal(out, load_sweep(folder / "s.yaml"))
    assert sorted(done) == list(range(kept))
    after = (out / JOURNAL).read_text()
    assert after.endswith("\n") and after.splitlines() == rows[:kept]
