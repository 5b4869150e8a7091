"""The examples run as their docstrings say (short durations here), and what they show holds."""

import importlib
import sys

import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_coop.plant import add_abdallah_world
from drake_coop.resources import models_dir

EXAMPLES = models_dir().parent / "examples"
JOINT_TOL_DEG = 0.5  # Abdallah Sec. VII-B: the stiffened joints within 0.5 deg
POSITION_TOL_M = 1e-3  # the object held / on its path within 1 mm (both papers)
FORCE_TOL_N = 1.0  # the internal force within 1 N
YAW_TOL_DEG = 1.7  # 0.03 rad (Szewczyk Sec. 5.3)


@pytest.fixture
def example(monkeypatch):
    """Imports an example module by name from examples/ (removed again afterwards)."""
    monkeypatch.syspath_prepend(str(EXAMPLES))
    loaded = []

    def load(name):
        loaded.append(name)
        return importlib.import_module(name)

    yield load
    for name in loaded:
        sys.modules.pop(name, None)


@pytest.fixture
def projector_example(monkeypatch):
    monkeypatch.syspath_prepend(str(EXAMPLES))
    import abdallah_projector_comparison as ex

    yield ex
    sys.modules.pop("abdallah_projector_comparison", None)


@pytest.mark.slow
def test_projector_comparison_runs_and_records_the_stopped_variants(projector_example, tmp_path):
    """The example exits normally with every variant in its figure; the orthogonal projector of
    Eq. (21) is stopped by the run guard on the shipped grasp (diagrams/README.md "Null-space
    projector"), the dynamic one is not."""
    summary = projector_example.main(["--duration", "0.4", "--out", str(tmp_path)])
    assert (tmp_path / "abdallah_projectors.png").stat().st_size > 10_000
    assert len(summary) == 4
    default = summary["position-only, dynamic N (default)"]
    assert default["stopped_at_s"] is None
    stopped = {k: v for k, v in summary.items() if v["stopped_at_s"] is not None}
    assert len(stopped) == 2 and all("orthogonal N" in k for k in stopped)
    assert any("internal_force_error_N" in k for k in stopped)


def _bar_start_height() -> float:
    builder = DiagramBuilder()
    world = add_abdallah_world(builder)
    ctx = world.plant.CreateDefaultContext()
    return float(world.plant.EvalBodyPoseInWorld(ctx, world.object_body).translation()[2])


@pytest.mark.slow
def test_composed_object_impedance_example_meets_the_joint_task_and_lifts(example, tmp_path):
    ex = example("abdallah_fig3_5_position_only")
    final = ex.main(["--duration", "3", "--out", str(tmp_path), "--no-meshcat"])
    assert final["q1_deg"] == pytest.approx(30.0, abs=JOINT_TOL_DEG)
    assert final["q9_deg"] == pytest.approx(-10.0, abs=JOINT_TOL_DEG)
    assert final["object_z_m"] == pytest.approx(_bar_start_height() + ex.LIFT, abs=POSITION_TOL_M)
    assert final["f12_N"] == pytest.approx(20.0, abs=FORCE_TOL_N)
    for name in ("joint_angles.png", "object_pose.png", "interaction_force.png"):
        assert (tmp_path / name).stat().st_size > 10_000


@pytest.mark.slow
def test_composed_distributed_example_tracks_the_lift(example, tmp_path):
    ex = example("distributed_humanoid_lift")
    final = ex.main(["--duration", "3", "--out", str(tmp_path)])
    assert final["position_error_max_m"] <= POSITION_TOL_M
    assert abs(final["yaw_error_final_deg"]) <= YAW_TOL_DEG
    assert final["f12_N"] == pytest.approx(2 * ex.ETA, abs=FORCE_TOL_N)
    assert (tmp_path / "object_pose.png").stat().st_size > 10_000


@pytest.mark.slow
def test_fingers_example_holds_the_sphere_while_the_joint_task_rolls_it(example):
    ex = example("fingers_position_only")
    r = ex.build_and_run(2.0)
    assert r["object_position_error_final_m"] <= POSITION_TOL_M
    assert r["object_rotation_deg"] >= 20.0  # the joint task rolls the sphere (29 deg measured)
    assert not r["contact_lost"] and r["friction_margin_min_N"] > 0.0
    ref = ex.CONFIG["interaction_force_reference"]
    assert r["interaction_forces_final_N"] == pytest.approx([ref] * 3, abs=FORCE_TOL_N)
