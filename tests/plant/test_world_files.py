"""The shipped world files: every one loads and builds, and the directive files of the
code-built worlds agree with their code's constants."""

import pytest
from pydrake.multibody.parsing import LoadModelDirectives
from pydrake.systems.framework import DiagramBuilder

from drake_coop.plant.directives_world import add_directives_world
from drake_coop.plant.fingers_world import FINGERS_HAND_URL, FINGERS_SCENE_URL, PALM_HEIGHT
from drake_coop.plant.planar_cell import PLANAR_ARM_URLS, PLANAR_SCENE_URL, PLANAR_WALL_URL
from drake_coop.plant.start_pose import GRASP_REACH_TOL, grasp_residuals
from drake_coop.plant.world import make_parser
from drake_coop.plant.world_description import example_robot_data_path, load_world_file
from drake_coop.resources import models_dir

WORLD_FILES = sorted((models_dir() / "worlds").glob("*.yaml"))
NEEDS_ROBOTS = ("panda_pair", "ur5_pair")


def _resolve(url):
    from pydrake.multibody.plant import MultibodyPlant

    return make_parser(MultibodyPlant(0.0)).package_map().ResolveUrl(url)


@pytest.mark.parametrize(
    "path", [p for p in WORLD_FILES if not p.name.endswith(".dmd.yaml")], ids=lambda p: p.stem
)
def test_every_world_file_builds_with_its_grasps_reached(path):
    if path.stem in NEEDS_ROBOTS and example_robot_data_path() is None:
        pytest.skip("example-robot-data is not installed (pip install drake_coop[robots])")
    world = add_directives_world(DiagramBuilder(), load_world_file(str(path)))
    for arm, dp, dr in grasp_residuals(world):
        assert dp < GRASP_REACH_TOL and dr < GRASP_REACH_TOL, arm
    assert not [n for n in world.notes if "outside its limits" in n]


def test_the_code_built_worlds_directive_files_agree_with_their_code():
    hand = LoadModelDirectives(_resolve(FINGERS_SCENE_URL)).directives
    assert _resolve(hand[0].add_model.file) == _resolve(FINGERS_HAND_URL)
    assert hand[1].add_weld.X_PC.translation[2] == PALM_HEIGHT
    cell = {
        d.add_model.name: d.add_model.file
        for d in LoadModelDirectives(_resolve(PLANAR_SCENE_URL)).directives
    }
    assert cell == {**PLANAR_ARM_URLS, "wall": PLANAR_WALL_URL}


def test_object_offset_starts_the_object_off_its_grasps():
    """``world.object_offset`` displaces the object after the arms reached their grasps (a
    pre-sag): the arms' start angles are those without it, each grasp is off by the offset."""
    from drake_coop.plant.abdallah_world import ABDALLAH_WORLD_URL

    desc = load_world_file(ABDALLAH_WORLD_URL)
    plain = add_directives_world(DiagramBuilder(), desc)
    offset = (0.0, 0.0, -1e-3)
    sagged = add_directives_world(DiagramBuilder(), desc, object_offset=offset)
    q = [float(j.default_positions()[0]) for j in plain.arm_joints]
    assert q == [float(j.default_positions()[0]) for j in sagged.arm_joints]
    for _, dp, dr in grasp_residuals(sagged):
        assert abs(dp - 1e-3) < GRASP_REACH_TOL and dr < GRASP_REACH_TOL
