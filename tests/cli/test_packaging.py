"""Builds the wheel, installs it into a fresh venv and runs the installed ``drake-coop``.

The fresh venv gets drake_coop from the wheel only (no source tree on its path); its
dependencies (drake, numpy, ...) come from this test's environment through a ``.pth`` entry, so
the test checks what the wheel ships (models, scenarios, entry point) without downloading drake.
"""

import os
import pathlib
import subprocess
import sys
import sysconfig
import venv

import pytest

pytestmark = [pytest.mark.packaging, pytest.mark.slow]

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_wheel_installs_and_runs_outside_the_source_tree(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(dist),
            str(ROOT),
        ],
        check=True,
        timeout=600,
    )
    (wheel,) = dist.glob("drake_coop-*.whl")
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=False).create(env_dir)
    py = env_dir / "bin" / "python"
    site = subprocess.run(
        [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    (pathlib.Path(site) / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(py),
            "install",
            "--no-deps",
            "-q",
            str(wheel),
        ],
        check=True,
        timeout=600,
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # nothing from the source tree
    work = tmp_path / "elsewhere"
    work.mkdir()
    out = subprocess.run(
        [str(env_dir / "bin" / "drake-coop"), "list"],
        cwd=work,
        env=env,
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    assert "hold_posture" in out
    # The package and its models come from the installed wheel, and every model parses there.
    code = (
        "import drake_coop, pathlib; from drake_coop.resources import models_dir; "
        "print(drake_coop.__file__); print(models_dir()); "
        "from pydrake.systems.framework import DiagramBuilder; "
        "from drake_coop.plant import add_abdallah_world, add_planar_cell; "
        "add_abdallah_world(DiagramBuilder()); add_planar_cell(DiagramBuilder(), "
        "object='cylinder'); print('ok')"
    )
    lines = subprocess.run(
        [str(py), "-c", code],
        cwd=work,
        env=env,
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout.split()
    assert (
        lines[0].startswith(str(env_dir)) and lines[1].startswith(str(env_dir)) and lines[2] == "ok"
    )
    # The compiled fast path from an installed wheel whose folder cannot hold numba's cache
    # (read-only site-packages): numba's in-tree locator is skipped, as it is when the package
    # folder is not writable, and the kernels are cached in the per-user folder instead. The
    # first run compiles, the second loads (metrics.json reports which, and the time).
    # hold_posture's kernels (the compiled grasp sensor and the run guard, 21 with their
    # helpers) compile in ~13 s; the object-impedance scenarios' would take ~38 s.
    import json
    import stat

    pkg = pathlib.Path(lines[0]).parent
    for p in [pkg, *pkg.rglob("*")]:
        p.chmod(p.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    cache = tmp_path / "user_cache"
    run_env = dict(
        env, NUMBA_CACHE_LOCATOR_CLASSES="UserWideCacheLocator", XDG_CACHE_HOME=str(cache)
    )
    reports = []
    for k in range(2):
        out_dir = work / f"run{k}"
        subprocess.run(
            [
                str(env_dir / "bin" / "drake-coop"),
                "run",
                "hold_posture",
                "--duration",
                "0.02",
                "--no-meshcat",
                "--out",
                str(out_dir),
            ],
            cwd=work,
            env=run_env,
            check=True,
            capture_output=True,
            text=True,
            timeout=600,
        )
        reports.append(json.loads((out_dir / "metrics.json").read_text())["fast_path"])
    assert reports[0]["enabled"] and reports[0]["compiled_kernels"] > 0
    assert reports[0]["cache_path"].startswith(str(cache))
    assert reports[1]["compiled_kernels"] == 0 and reports[1]["cached_kernels"] > 0
    assert not list(pkg.rglob("*.nbi")), "nothing was written into the installed package"
    for p in [pkg, *pkg.rglob("*")]:
        p.chmod(p.stat().st_mode | stat.S_IWUSR)
