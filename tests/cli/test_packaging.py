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
