"""Renders a real replay.html in headless Chromium and checks that arms, object and force arrows
are visible (pixel colours), not only that the file exists."""

import os
import pathlib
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


def _screenshot(exe, tmp_path, url=None, budget_ms=8000):
    """A 1280 x 800 shot of ``url`` (default: tmp_path's replay.html) as an RGB array."""
    if url is None:
        html = tmp_path / "replay.html"
        assert html.stat().st_size > 100_000
        url = html.as_uri()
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
        f"--virtual-time-budget={budget_ms}",
        f"--screenshot={shot}",
        url,
    ]
    subprocess.run(cmd, check=True, timeout=120, capture_output=True)
    import matplotlib.image as mpimg

    return mpimg.imread(shot)[..., :3]


@pytest.mark.slow
def test_replay_shows_arms_object_and_force_arrows(tmp_path):
    exe = _chromium()
    scenario = load_scenario("hold_posture")
    run(scenario, tmp_path, duration=0.2, progress=False)
    img = _screenshot(exe, tmp_path)
    counts = {k: int(np.count_nonzero(m)) for k, m in _classify(img).items()}
    for k, n in MIN_PIXELS.items():
        assert counts[k] >= n, f"{k}: {counts[k]} pixels (expected >= {n}); all counts {counts}"


@pytest.mark.slow
def test_a_recorded_lcm_session_shows_arms_object_and_force_arrows(tmp_path):
    """``drake-coop replay``'s view: arms from the status messages, the object where the hands
    hold it, the force arrows of the force/torque messages."""
    from drake_coop.runner.lcm_record import view_log
    from drake_coop.runner.lcm_session import run_over_lcm
    from drake_coop.runner.report import with_duration

    exe = _chromium()
    scenario = with_duration(load_scenario("abdallah_position_only"), 0.2)
    log = tmp_path / "session.lcmlog"
    run_over_lcm(scenario, "memq://", record=log)
    view = view_log(scenario, log, tmp_path / "view", meshcat_port=0)
    html = pathlib.Path(view["html"])
    assert html.stat().st_size > 100_000
    img = _screenshot(exe, tmp_path, url=html.as_uri())
    counts = {k: int(np.count_nonzero(m)) for k, m in _classify(img).items()}
    for k, n in MIN_PIXELS.items():
        assert counts[k] >= n, f"{k}: {counts[k]} pixels (expected >= {n}); all counts {counts}"


#: The finger replay's camera (drake_coop.viz.CAMERAS["fingers"]) puts the sphere's centre near
#: this pixel of a 1280 x 800 shot; the friction cones (drake_coop.viz.CONE_RGBA, green,
#: translucent) show through the translucent yellow sphere there.
SPHERE_PIXEL, SPHERE_RADIUS_PX = (640, 378), 70
MIN_CONE_PIXELS = 500  # measured 3694 (of 15361 in the disc); the sphere alone is yellow


@pytest.mark.slow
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


#: A live session's first frame shows both hands and the bar (pixels of their colours; an
#: empty Meshcat scene has none of them).
MIN_LIVE_PIXELS = {"right_arm": 400, "left_arm": 400, "object": 200}
#: Where the live page's screenshot (the README's figure) is written when this is set.
SCREENSHOT_ENV = "DRAKE_COOP_LIVE_SCREENSHOT"


@pytest.mark.slow
def test_live_session_renders_the_robot_facing_the_camera(tmp_path):
    """A headless Chromium connected to a live session's URL renders the arms and the object
    (against an empty scene), and the default camera faces the robot."""
    from drake_coop import viz
    from drake_coop.runner.live import live

    exe = _chromium()
    empty = viz.start_meshcat(0)  # the same scene settings (no grid, no axes), no robot
    empty.SetProperty("/Grid", "visible", False)
    empty.SetProperty("/Axes", "visible", False)
    img0 = _screenshot(exe, tmp_path, url=empty.web_url(), budget_ms=4000)
    base = {k: int(np.count_nonzero(m)) for k, m in _classify(img0).items()}
    mc = viz.start_meshcat(0)
    session = live("diagrams/abdallah_position_only.yaml", mc, realtime_rate=0.0)
    session.advance_to(0.5)
    img = _screenshot(exe, tmp_path, url=mc.web_url())
    counts = {k: int(np.count_nonzero(m)) for k, m in _classify(img).items()}
    for k, n in MIN_LIVE_PIXELS.items():
        assert base[k] < n // 10, f"empty scene has {base[k]} {k} pixels"
        assert counts[k] >= n, f"{k}: {counts[k]} pixels (expected >= {n}); all counts {counts}"
    # the camera faces the robot: the object is not hidden behind a hand and sits in the
    # middle half of the frame
    ys, xs = np.nonzero(_classify(img)["object"])
    h, w = img.shape[:2]
    assert w / 4 < xs.mean() < 3 * w / 4 and h / 4 < ys.mean() < 3 * h / 4, (xs.mean(), ys.mean())
    if os.environ.get(SCREENSHOT_ENV):
        shutil.copy(tmp_path / "shot.png", os.environ[SCREENSHOT_ENV])
    session.close()
