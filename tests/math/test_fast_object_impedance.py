"""The compiled tick of Abdallah's controller equals the numpy reference law (float fast path)."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from drake_coop.math.control import JointImpedanceGains, ObjectImpedanceGains
from drake_coop.math.object_impedance_law import ObjectImpedanceLaw
from drake_coop.systems.arm_model import ArmState

fast = pytest.importorskip("drake_coop.math.fast.object_impedance")

#: The compiled and the numpy law agree to this, relative to each output's largest entry.
RTOL_COMPILED = 1e-10
#: Random grasp Jacobians beyond this condition number are skipped: both laws then lose digits
#: in proportion to cond(J) (seed 801 of the 9×9 finger case, cond 6.3e3, differs by 8e-10), so
#: agreement to RTOL_COMPILED is only meaningful on well-conditioned grasps (99 % of the draws).
COND_MAX = 1e3


def _hands(seed, n=14):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    R_O = Rotation.random(random_state=seed).as_matrix()
    p_O = rng.standard_normal(3)
    r_obj = np.array([[0.2, 0, 0], [-0.2, 0, 0]]) + 0.05 * rng.standard_normal((2, 3))
    s = ArmState(
        q=rng.standard_normal(n),
        v=rng.standard_normal(n),
        M=A @ A.T + n * np.eye(n),
        c=rng.standard_normal(n),
        p=p_O + r_obj @ R_O.T,
        R=np.array([R_O, R_O]),
        J=rng.standard_normal((12, n)),
        Jdot_qdot=rng.standard_normal(12),
    )
    return rng, s, rng.standard_normal(12), p_O


def _fingers(seed, n=9):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    R_O = Rotation.random(random_state=seed).as_matrix()
    p_O = rng.standard_normal(3)
    r_obj = np.array(
        [[0.05, 0, 0], [-0.03, 0.04, 0], [-0.02, -0.04, 0.01]]
    ) + 0.01 * rng.standard_normal((3, 3))
    s = ArmState(
        q=rng.standard_normal(n),
        v=rng.standard_normal(n),
        M=A @ A.T + n * np.eye(n),
        c=rng.standard_normal(n),
        p=p_O + r_obj @ R_O.T,
        R=np.array([R_O] * 3),
        J=rng.standard_normal((9, n)),
        Jdot_qdot=rng.standard_normal(9),
    )
    return rng, s, rng.standard_normal(9), p_O


def _law(grasp, task, projector, annihilator, components="squeeze"):
    if grasp == "hand":
        n, k, pairs = 14, 2, [(0, 1)]
        jg = JointImpedanceGains.table_ii(n)
    else:
        n, k, pairs = 9, 3, [(0, 1), (0, 2), (1, 2)]
        jg = JointImpedanceGains(np.diag(np.linspace(1.0, 2.0, n)), 2.0, [1.0] * n, n)
    return ObjectImpedanceLaw(
        num_joints=n,
        grasp=grasp,
        num_contacts=k,
        task=task,
        object_gains=ObjectImpedanceGains.table_ii(),
        joint_gains=jg,
        projector=projector,
        annihilator=annihilator,
        mass=1.5,
        gravity=[0, 0, -9.81],
        grasp_offsets=[
            (np.array([0.01, -0.02, 0.0]), Rotation.from_rotvec([0.1, 0, 0]).as_matrix())
        ]
        * k,
        com_offset=(0.01, 0.0, -0.02),
        pairs=pairs,
        k_p=0.2,
        k_i=0.4,
        integral_limit=2.0,
        internal_components=components,
        k_r=0.3,
        # relative-velocity damping (an extension) only with the whole internal wrench
        k_v=7.0 if components == "all" else 0.0,
        k_w=3.0 if components == "all" else 0.0,
    )


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 10_000),
    st.sampled_from(["hand", "point"]),
    st.sampled_from(["pose", "position", "orientation"]),
    st.sampled_from(["dynamic", "orthogonal"]),
    st.sampled_from(["explicit", "numeric"]),
    st.booleans(),
)
def test_compiled_tick_equals_the_numpy_law(
    seed, grasp, task, projector, annihilator, all_components
):
    components = "all" if (all_components and grasp == "hand") else "squeeze"
    law = _law(grasp, task, projector, annihilator, components)
    dut = fast.CompiledObjectImpedanceLaw(law)
    rng, s, f, p_O = (_hands if grasp == "hand" else _fingers)(seed)
    assume(np.linalg.cond(s.J) < COND_MAX)
    npairs = len(law.pairs)
    x_des = np.r_[p_O + 0.01 * rng.standard_normal(3), rng.uniform(-0.5, 0.5, 3)]
    xi = rng.uniform(-3.0, 3.0, npairs)  # some beyond the anti-windup clamp
    args = (
        s,
        f,
        x_des,
        rng.standard_normal(6),
        s.q + 0.1 * rng.standard_normal(law.n),
        rng.uniform(5.0, 25.0, npairs),
        xi,
    )
    status, *compiled = fast.object_impedance_tick(
        s.M, s.c, s.J, s.Jdot_qdot, s.q, s.v, s.p, s.R, *args[1:], *dut.packed, dut.finger_E
    )
    assert status == 0  # the compiled path itself ran (no fallback to the reference)
    reference = dut.reference_tick(*args)
    for got, want in zip(compiled, (reference[0], reference[1], None, reference[3])):
        if want is not None:
            np.testing.assert_allclose(
                got, want, rtol=0.0, atol=RTOL_COMPILED * max(1.0, np.abs(want).max())
            )
    # f_ij: the third output
    np.testing.assert_allclose(
        compiled[2],
        reference[2],
        rtol=0.0,
        atol=RTOL_COMPILED * max(1.0, np.abs(reference[2]).max()),
    )


def test_the_closed_forms_of_E_are_the_ones_compiled():
    """Sec. IV: two hands position-only (case B) per tick; fingers position-only case D (Eq. 12),
    orientation-only case C and full pose constant; the numeric annihilator by SVD."""
    assert (
        fast.CompiledObjectImpedanceLaw(_law("hand", "position", "dynamic", "explicit")).E_mode
        == fast.E_HAND_POSITION
    )
    assert (
        fast.CompiledObjectImpedanceLaw(_law("point", "position", "dynamic", "explicit")).E_mode
        == fast.E_FINGER_POSITION
    )
    assert (
        fast.CompiledObjectImpedanceLaw(_law("point", "orientation", "dynamic", "explicit")).E_mode
        == fast.E_CONST
    )
    assert (
        fast.CompiledObjectImpedanceLaw(_law("hand", "pose", "dynamic", "explicit")).E_mode
        == fast.E_CONST
    )
    assert (
        fast.CompiledObjectImpedanceLaw(_law("hand", "pose", "dynamic", "numeric")).E_mode
        == fast.E_NUMERIC
    )


def test_failures_fall_back_to_the_reference_errors():
    from drake_coop.errors import GeometryError, NotPositiveDefiniteError

    law = _law("hand", "position", "dynamic", "explicit")
    dut = fast.CompiledObjectImpedanceLaw(law)
    rng, s, f, p_O = _hands(3)
    args = [s, f, np.r_[p_O, 0, 0, 0], np.zeros(6), s.q, np.array([20.0]), np.zeros(1)]
    bad = ArmState(q=s.q, v=s.v, M=-s.M, c=s.c, p=s.p, R=s.R, J=s.J, Jdot_qdot=s.Jdot_qdot)
    with pytest.raises(NotPositiveDefiniteError, match="M"):
        dut.tick(bad, *args[1:])
    same = ArmState(
        q=s.q,
        v=s.v,
        M=s.M,
        c=s.c,
        p=np.array([s.p[0], s.p[0]]),
        R=s.R,
        J=s.J,
        Jdot_qdot=s.Jdot_qdot,
    )
    with pytest.raises(GeometryError, match="coincide"):
        dut.tick(same, *args[1:])
