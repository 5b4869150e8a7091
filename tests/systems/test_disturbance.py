"""ObjectWrenchDisturbance: the step wrench in Drake's order on the right body, float and
AutoDiffXd."""

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia

from drake_coop.errors import NonFiniteError, ShapeError
from drake_coop.systems.disturbance import ObjectWrenchDisturbance

WRENCH = np.array([1.0, -2.0, 3.0, 0.1, -0.2, 0.3])  # (f [N], τ [N·m]), papers' order
START = 0.5  # [s]


@pytest.fixture(scope="module")
def body():
    plant = MultibodyPlant(0.0)
    b = plant.AddRigidBody("obj", SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
    plant.Finalize()
    return b


def _applied(system, t):
    ctx = system.CreateDefaultContext()
    ctx.SetTime(t)
    return system.get_output_port(0).Eval(ctx)


def test_step_wrench_in_drakes_order_at_the_body_origin(body):
    system = ObjectWrenchDisturbance(body, WRENCH, START)
    (before,) = _applied(system, START - 1e-9)
    (after,) = _applied(system, START)
    assert after.body_index == body.index()
    np.testing.assert_array_equal(after.p_BoBq_B, np.zeros(3))
    np.testing.assert_array_equal(before.F_Bq_W.get_coeffs(), np.zeros(6))
    # Drake's SpatialForce is (τ, f)
    np.testing.assert_array_equal(after.F_Bq_W.translational(), WRENCH[:3])
    np.testing.assert_array_equal(after.F_Bq_W.rotational(), WRENCH[3:])


def test_converts_to_autodiff(body):
    ad = ObjectWrenchDisturbance(body, WRENCH, START).ToAutoDiffXd()
    (after,) = _applied(ad, START + 1.0)
    f = after.F_Bq_W.translational()
    assert isinstance(f[0], AutoDiffXd)
    np.testing.assert_array_equal([x.value() for x in f], WRENCH[:3])


@pytest.mark.parametrize(
    "wrench, error, match",
    [
        (np.zeros(3), ShapeError, r"wrench: expected shape \(6,\)"),
        (np.array([np.nan, 0, 0, 0, 0, 0]), NonFiniteError, "wrench: expected finite"),
    ],
)
def test_bad_wrench_is_rejected(body, wrench, error, match):
    with pytest.raises(error, match=match):
        ObjectWrenchDisturbance(body, wrench, START)
