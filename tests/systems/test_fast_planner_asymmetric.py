"""The compiled 3-D planner (plan_two_hands) equals the numpy SpatialReferencePlanner on a grasp
with nothing symmetric about it (drop into tests/systems/, next to test_fast_paths.py; or
tests/math/ beside test_fast_distributed_spatial.py).

The existing comparison uses Abdallah's world: hands at ±r along one axis with identical grasp
rotations, equal per-hand impedances, an isotropic inertia and equal compliances, where a
kernel that mixes up the two hands, a rotation and its transpose, or the S(r₁) + S(r₂) cross
terms of W Wᵀ gives the same numbers. Here: two different, non-opposite offsets, two different
grasp rotations, a full inertia, per-hand anisotropic impedances and translational ≠
rotational compliance. The numpy planner is also checked against Eq. 13 by hand (W F = the
object's wrench, the squeeze along the hands' line).
"""

import numpy as np
import pytest

from drake_coop.math.distributed import TargetImpedance
from drake_coop.math.distributed_spatial import SpatialReferencePlanner
from drake_coop.math.pose import rpy_rows

fast = pytest.importorskip("drake_coop.math.fast.distributed_spatial")

#: Compiled against numpy, relative to each output's largest entry (same operations, another
#: order; the existing comparison's bound).
RTOL_COMPILED = 1e-10
#: Eq. 13 by hand against the planner [N, N·m] (one least-squares solve of a well-conditioned
#: 6x12 map).
WRENCH_TOL = 1e-9
N_DRAWS = 40


def _rot(rpy):
    return np.array(rpy_rows(list(rpy), False), float)


R_OG = (_rot((0.3, -0.5, 1.2)), _rot((-1.1, 0.2, -2.4)))
R_O = (np.array([0.21, -0.04, 0.03]), np.array([-0.12, 0.17, -0.06]))  # not opposite
MASS = 1.7
INERTIA = np.array([[0.031, 0.004, -0.002], [0.004, 0.022, 0.003], [-0.002, 0.003, 0.045]])
GRAVITY = np.array([0.3, -0.2, -9.81])


@pytest.fixture(scope="module")
def planner():
    imp = [
        TargetImpedance(
            np.r_[10.0, 12.0, 8.0, 0.1, 0.12, 0.08],
            np.r_[400.0, 300.0, 500.0, 5.0, 4.0, 6.0],
            np.r_[4000.0, 3000.0, 5000.0, 50.0, 40.0, 60.0],
        ),
        TargetImpedance(
            np.r_[7.0, 9.0, 11.0, 0.2, 0.15, 0.05],
            np.r_[250.0, 450.0, 350.0, 3.0, 7.0, 2.0],
            np.r_[2500.0, 6000.0, 3500.0, 30.0, 70.0, 20.0],
        ),
    ]
    return SpatialReferencePlanner(
        grasp_offsets=list(zip(R_O, R_OG)),
        object_mass=MASS,
        object_inertia=INERTIA,
        impedances=imp,
        gravity=GRAVITY,
        contact_stiffness=(3.0e4, 400.0),
    )


def _inputs(rng):
    x_des = np.r_[rng.uniform(-0.5, 0.5, 3), rng.uniform(-1.0, 1.0, 3), rng.standard_normal(12)]
    return (
        x_des,
        float(rng.uniform(0.0, 30.0)),
        rng.standard_normal(6),
        rng.standard_normal(12) * 1e-3,
    )


@pytest.mark.parametrize("seed", range(N_DRAWS))
def test_compiled_planner_equals_numpy_with_asymmetric_grasps(planner, seed):
    args = _inputs(np.random.default_rng(seed))
    refs, F_c, rates = planner.plan(*args)
    status, refs2, F_c2, rates2 = fast.plan_two_hands(*args, fast.planner_params(planner))
    assert status == 0
    for name, a, b in (("references", refs, refs2), ("F_c", F_c, F_c2), ("rates", rates, rates2)):
        np.testing.assert_allclose(b, a, rtol=0, atol=RTOL_COMPILED * np.abs(a).max(), err_msg=name)


def _S(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


@pytest.mark.parametrize("seed", range(5))
def test_planned_wrenches_balance_the_object_and_squeeze_along_the_hands(planner, seed):
    # Eq. 13 by hand: the hands' wrenches F̃ⁱ (world) = R̃ₐ₆ F̃ⁱ_c sum, about O°, to the object's
    # Newton-Euler wrench minus the desired external one; their difference along u₁₂ is the
    # squeeze (each hand pushes η̃)
    x_des, eta, F_ext, x_plus = _inputs(np.random.default_rng(100 + seed))
    _, F_c, _ = planner.plan(x_des, eta, F_ext, x_plus)
    p, R_o, v, w, a, alpha = planner.object_motion(x_des)
    I_w = R_o @ INERTIA @ R_o.T
    need = np.r_[MASS * (a - GRAVITY), I_w @ alpha + np.cross(w, I_w @ w)] - F_ext
    total = np.zeros(6)
    r = [R_o @ ri for ri in R_O]
    F_world = []
    for i in range(2):
        R_a = R_o @ R_OG[i]
        f, t = R_a @ F_c[i, :3], R_a @ F_c[i, 3:]
        F_world.append(f)
        total += np.r_[f, t + _S(r[i]) @ f]
    np.testing.assert_allclose(total, need, rtol=0, atol=WRENCH_TOL * max(1.0, np.abs(need).max()))
    u = (r[1] - r[0]) / np.linalg.norm(r[1] - r[0])
    assert (F_world[0] - F_world[1]) @ u / 2.0 == pytest.approx(eta, abs=WRENCH_TOL * max(1.0, eta))
