"""Renders a real replay.html in headless Chromium and checks that arms, object and force arrows
are visible (pixel colours), not only that the file exists."""

import os
import shutil
import subprocess

import numpy as np
import pytest

from drake_coop.runner import run
from drake_coop.scenario import load_scenario

pytestmark = pytest.mark.browser

MIN_PIXELS = {"right_arm": 400, "left_arm": 400, "object": 200, "force_arrows": 15}


def _chromium():
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed (.ci/run installs Debian's chromium)")
        pytest.skip("chromium is not installed")
    return exe


def _classify(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return {
        # models/dual_arm_humanoid: right arm rgba (0.85, 0.35, 0.2), left (0.2, 0.45, 0.85);
        # bar (0.2, 0.75, 0.3); drake_coop.viz.ARROW_RGBA (1, 0.85, 0.1). Shading varies, so
        # classify by dominant channel.
        "right_arm": (r > 0.45) & (r - g > 0.25) & (r - b > 0.3),
        "left_arm": (b > 0.45) & (b - r > 0.3) & (b - g > 0.15),
        "object": (g > 0.4) & (g - r > 0.25) & (g - b > 0.2),
        "force_arrows": (r > 0.6) & (g > 0.5) & (b < 0.3) & (r - b > 0.4),
    }


def _screenshot(exe, tmp_path):
    html = tmp_path / "replay.html"
    assert html.stat().st_size > 100_000
    shot = tmp_path / "shot.png"
    cmd = [
        exe,
        "--headless=new",
        "--no-sandbox",
        "--use-gl=angle",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--window-size=1280,800",
        "--virtual-time-budget=8000",
        f"--screenshot={shot}",
        html.as_uri(),
    ]
    subprocess.run(cmd, check=True, timeout=120, capture_output=True)
    import matplotlib.image as mpimg

    return mpimg.imread(shot)[..., :3]


def test_replay_shows_arms_object_and_force_arrows(tmp_path):
    exe = _chromium()
    scenario = load_scenario("hold_posture")
    run(scenario, tmp_path, duration=0.2, progress=False)
    img = _screenshot(exe, tmp_path)
    counts = {k: int(np.count_nonzero(m)) for k, m in _classify(img).items()}
    for k, n in MIN_PIXELS.items():
        assert counts[k] >= n, f"{k}: {counts[k]} pixels (expected >= {n}); all counts {counts}"


#: The finger replay's camera (drake_coop.viz.CAMERAS["fingers"]) puts the sphere's centre near
#: this pixel of a 1280 x 800 shot; the friction cones (drake_coop.viz.CONE_RGBA, green,
#: translucent) show through the translucent yellow sphere there.
SPHERE_PIXEL, SPHERE_RADIUS_PX = (640, 378), 70
MIN_CONE_PIXELS = 500  # measured 3694 (of 15361 in the disc); the sphere alone is yellow


def test_finger_replay_shows_friction_cones(tmp_path):
    exe = _chromium()
    run(load_scenario("fingers_position_only"), tmp_path, duration=0.2, progress=False)
    img = _screenshot(exe, tmp_path)
    h, w, _ = img.shape
    yy, xx = np.mgrid[:h, :w]
    disc = (xx - SPHERE_PIXEL[0]) ** 2 + (yy - SPHERE_PIXEL[1]) ** 2 < SPHERE_RADIUS_PX**2
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    green = (g - r > 0.08) & (g - b > 0.2)
    n = int(np.count_nonzero(disc & green))
    assert n >= MIN_CONE_PIXELS, f"friction cones: {n} green pixels in the sphere's disc"
