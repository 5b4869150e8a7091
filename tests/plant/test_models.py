"""Every shipped model loads, and its numbers are Abdallah's Table I / Szewczyk's Sec. 5-6."""

import importlib.util
import pathlib

import numpy as np
import pytest
from pydrake.math import RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant

from drake_coop.plant import make_arms_plant, make_parser
from drake_coop.plant.abdallah_world import BAR_URL, HUMANOID_URL
from drake_coop.plant.planar_cell import PLANAR_ARM_URLS, PLANAR_OBJECT_URLS, PLANAR_WALL_URL
from drake_coop.resources import models_dir

ATOL_EXACT = 1e-12
FK_TOL = 1e-3  # [m] the issue's ±1 mm on the initial object position

# Abdallah Table I (inertias in g·m² in the paper → kg·m² here).
TABLE_I = {
    "upper_arm": dict(length=0.4, mass=7.0, inertia=(0.100, 0.100, 0.001)),
    "lower_arm": dict(length=0.4, mass=7.0, inertia=(0.100, 0.100, 0.001)),
    "hand": dict(length=0.1, mass=2.0, inertia=(0.008, 0.008, 0.008)),
}


def _load(url, weld=None):
    plant = MultibodyPlant(0.0)
    (inst,) = make_parser(plant).AddModels(url=url)
    if weld:
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(weld, inst))
    plant.Finalize()
    return plant, inst


@pytest.fixture(scope="module")
def humanoid():
    return _load(HUMANOID_URL, weld="torso")


def test_humanoid_dofs_and_joint_order(humanoid):
    plant, inst = humanoid
    assert plant.num_positions() == 14 and plant.num_velocities() == 14
    for i in range(1, 15):
        assert plant.GetJointByName(f"q{i}", inst).position_start() == i - 1


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("link", list(TABLE_I))
def test_humanoid_masses_inertias_lengths_match_table_i(humanoid, side, link):
    plant, inst = humanoid
    ctx = plant.CreateDefaultContext()
    body = plant.GetBodyByName(f"{side}_{link}", inst)
    M = body.CalcSpatialInertiaInBodyFrame(ctx)
    spec = TABLE_I[link]
    assert M.get_mass() == pytest.approx(spec["mass"], abs=ATOL_EXACT)
    # COM at the link centre, along the link (local −z at the zero configuration).
    np.testing.assert_allclose(M.get_com(), [0, 0, -spec["length"] / 2], atol=ATOL_EXACT)
    I_cm = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(np.diag(I_cm), spec["inertia"], atol=ATOL_EXACT)


def test_humanoid_link_lengths_and_shoulder(humanoid):
    plant, inst = humanoid
    ctx = plant.CreateDefaultContext()
    for side, sx in (("right", 1.0), ("left", -1.0)):

        def p(name):
            return plant.GetFrameByName(name, inst).CalcPoseInWorld(ctx).translation()

        np.testing.assert_allclose(
            p(f"{side}_upper_arm"), [0.2 * sx, 0, 0], atol=ATOL_EXACT
        )  # shoulders 0.2 m
        np.testing.assert_allclose(p(f"{side}_lower_arm"), [0.2 * sx, 0, -0.4], atol=ATOL_EXACT)
        np.testing.assert_allclose(p(f"{side}_hand"), [0.2 * sx, 0, -0.8], atol=ATOL_EXACT)
        np.testing.assert_allclose(p(f"{side}_grasp"), [0.2 * sx, 0, -0.9], atol=ATOL_EXACT)
        # The shoulder link's inertia about the q1 axis (Table I: 200 g·m²).
        M = plant.GetBodyByName(f"{side}_shoulder", inst).CalcSpatialInertiaInBodyFrame(ctx)
        I_rot = M.CalcRotationalInertia().CopyToFullMatrix3()
        assert I_rot[0, 0] == pytest.approx(0.2, abs=ATOL_EXACT)  # q1 turns it about x
        np.testing.assert_allclose(
            M.get_com(), 0.0, atol=ATOL_EXACT
        )  # on the axis: mass has no effect


def test_initial_configuration_puts_object_where_the_paper_says(humanoid):
    """Sec. VII-B: q4 = q11 = 90° → hands at the bar ends, object at (0, 0.5, −0.4), xyz-Euler
    (90, 0, 0)."""
    plant, inst = humanoid
    ctx = plant.CreateDefaultContext()
    q = np.zeros(14)
    q[[3, 10]] = np.pi / 2
    plant.SetPositions(ctx, q)
    X_R = plant.GetFrameByName("right_grasp", inst).CalcPoseInWorld(ctx)
    X_L = plant.GetFrameByName("left_grasp", inst).CalcPoseInWorld(ctx)
    centre = 0.5 * (X_R.translation() + X_L.translation())
    np.testing.assert_allclose(centre, [0.0, 0.5, -0.4], atol=FK_TOL)
    assert np.linalg.norm(X_R.translation() - X_L.translation()) == pytest.approx(0.4, abs=FK_TOL)
    np.testing.assert_allclose(RollPitchYaw(X_R.rotation()).vector(), [np.pi / 2, 0, 0], atol=1e-9)


def test_joint_signs_documented_in_readme(humanoid):
    """q1 > 0 swings the right shoulder (arm) forward; q9 < 0 moves the left elbow out (−x)."""
    plant, inst = humanoid
    ctx = plant.CreateDefaultContext()

    def p(name):
        return plant.GetFrameByName(name, inst).CalcPoseInWorld(ctx).translation()

    q = np.zeros(14)
    q[0] = 0.3
    plant.SetPositions(ctx, q)
    np.testing.assert_allclose(
        p("right_lower_arm"), [0.2, 0.4 * np.sin(0.3), -0.4 * np.cos(0.3)], atol=ATOL_EXACT
    )
    q[:] = 0.0
    q[8] = np.deg2rad(-10)
    plant.SetPositions(ctx, q)
    assert p("left_lower_arm")[0] < -0.2 - 0.05  # the left elbow moved out, away from the torso
    q[8] = np.deg2rad(10)
    plant.SetPositions(ctx, q)
    assert p("left_lower_arm")[0] > -0.2 + 0.05


def test_humanoid_urdf_is_plain():
    text = (models_dir() / "dual_arm_humanoid" / "dual_arm_humanoid.urdf").read_text()
    assert "drake:" not in text


def test_bar_object_table_i():
    plant, inst = _load(BAR_URL)
    ctx = plant.CreateDefaultContext()
    body = plant.GetBodyByName("bar", inst)
    M = body.CalcSpatialInertiaInBodyFrame(ctx)
    assert M.get_mass() == pytest.approx(2.0)
    np.testing.assert_allclose(
        np.diag(M.CalcRotationalInertia().CopyToFullMatrix3()), 0.008, atol=ATOL_EXACT
    )
    r = plant.GetFrameByName("right_grasp", inst).GetFixedPoseInBodyFrame().translation()
    left = plant.GetFrameByName("left_grasp", inst).GetFixedPoseInBodyFrame().translation()
    assert np.linalg.norm(r - left) == pytest.approx(0.4)  # object length 0.4 m


@pytest.mark.parametrize("name,mass,half", [("box", 0.5, 0.075), ("cylinder", 0.5, 0.05)])
def test_planar_objects(name, mass, half):
    plant, inst = _load(PLANAR_OBJECT_URLS[name])
    M = plant.GetBodyByName(name, inst).CalcSpatialInertiaInBodyFrame(plant.CreateDefaultContext())
    assert M.get_mass() == pytest.approx(mass)
    for k, sign in ((1, -1), (2, 1)):
        p = plant.GetFrameByName(f"contact{k}", inst).GetFixedPoseInBodyFrame().translation()
        np.testing.assert_allclose(p, [0, sign * half, 0], atol=ATOL_EXACT)


def test_box_inertia_is_a_uniform_box():
    plant, inst = _load(PLANAR_OBJECT_URLS["box"])
    I_rot = (
        plant.GetBodyByName("box", inst)
        .CalcSpatialInertiaInBodyFrame(plant.CreateDefaultContext())
        .CalcRotationalInertia()
        .CopyToFullMatrix3()
    )
    a, b, c, m = 0.05, 0.15, 0.03, 0.5
    np.testing.assert_allclose(
        np.diag(I_rot),
        [m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12],
        rtol=1e-5,
    )


@pytest.mark.parametrize("arm", ["arm1", "arm2"])
def test_planar_arms_are_planar_and_separate(arm):
    plant, joints = make_arms_plant("planar_cell", arm=arm)
    assert plant.num_positions() == 2
    for j in joints:
        np.testing.assert_allclose(
            j.revolute_axis(), [0, 0, 1]
        )  # vertical axes: gravity does no work
    ctx = plant.CreateDefaultContext()
    np.testing.assert_allclose(plant.CalcGravityGeneralizedForces(ctx), 0.0, atol=1e-12)


def test_wall_loads():
    plant = MultibodyPlant(0.0)
    (inst,) = make_parser(plant).AddModels(url=PLANAR_WALL_URL)
    plant.Finalize()
    assert plant.HasFrameNamed("face", inst)


def _run_generator(path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_generated_files_match_their_generators():
    root = models_dir()
    gen = _run_generator(root / "dual_arm_humanoid" / "make_urdf.py")
    assert (root / "dual_arm_humanoid" / "dual_arm_humanoid.urdf").read_text() == gen.urdf()
    gen = _run_generator(root / "planar_cell" / "make_sdf.py")
    for fname, text in gen.files().items():
        assert (root / "planar_cell" / fname).read_text() == text, fname
    gen = _run_generator(root / "three_finger_hand" / "make_sdf.py")
    for fname, make in gen.FILES.items():
        assert (root / "three_finger_hand" / fname).read_text() == make(), fname


@pytest.mark.parametrize(
    "url", [HUMANOID_URL, BAR_URL, *PLANAR_ARM_URLS.values(), *PLANAR_OBJECT_URLS.values()]
)
def test_every_model_resolves_through_package_xml(url):
    plant = MultibodyPlant(0.0)
    assert make_parser(plant).AddModels(url=url)
    assert pathlib.Path(models_dir() / "package.xml").is_file()


def test_the_old_builder_path_warns_and_still_works():
    import importlib
    import sys

    sys.modules.pop("drake_coop.plant.builder", None)
    with pytest.warns(DeprecationWarning, match="drake_coop.plant.builder is deprecated"):
        old = importlib.import_module("drake_coop.plant.builder")
    assert old.make_arms_plant is make_arms_plant and old.BAR_URL == BAR_URL
