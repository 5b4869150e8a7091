"""Linearizer and stability report on systems with known answers."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LinearSystem

from drake_coop.analysis.linearize import Linearizer, LinearModel
from drake_coop.analysis.report import stability_report
from drake_coop.errors import ConfigError

RTOL = 1e-9


def _diagram(A):
    builder = DiagramBuilder()
    n = A.shape[0]
    sys_ = builder.AddSystem(LinearSystem(A, np.zeros((n, 0)), np.zeros((0, n)), np.zeros((0, 0))))
    sys_.set_name("plant_like")
    return builder.Build()


def test_linearizer_recovers_a_linear_system_by_autodiff_and_finite_differences():
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    diagram = _diagram(A)
    ctx = diagram.CreateDefaultContext()
    ctx.SetContinuousState([0.3, -0.1])
    model = Linearizer(diagram).linearize(ctx)
    np.testing.assert_allclose(model.A, A, atol=1e-12)
    assert model.method == "autodiff" and model.autodiff_vs_fd_max_rel_diff < 1e-9
    assert model.state_names == ["plant_like[0]", "plant_like[1]"]


def test_report_gives_natural_frequency_damping_and_verdict():
    wn, zeta = 2.0, 0.1
    A = np.array([[0.0, 1.0], [-(wn**2), -2 * zeta * wn]])
    rep = stability_report(LinearModel(A, ["x", "v"], np.zeros(2), 0.0, "autodiff", None, 0.0))
    assert rep.stable and rep.max_real_part == pytest.approx(-zeta * wn)
    assert rep.slowest.natural_frequency == pytest.approx(
        wn
    ) and rep.slowest.damping_ratio == pytest.approx(zeta)
    unstable = stability_report(
        LinearModel(-A, ["x", "v"], np.zeros(2), 0.0, "autodiff", None, 0.0)
    )
    assert not unstable.stable and unstable.offending and "UNSTABLE" in unstable.verdict()


def test_structural_zeros_are_excluded_and_named():
    A = np.diag([0.0, -1.0, -3.0])
    rep = stability_report(
        LinearModel(A, ["free", "a", "b"], np.zeros(3), 0.0, "autodiff", None, 0.0)
    )
    assert (
        rep.stable
        and len(rep.structural_zeros) == 1
        and rep.structural_zeros[0].dominant_states[0] == "free"
    )
    # a predicted near-zero mode is reported as neutral but still decides the verdict
    A = np.diag([4e-4, -1.0])
    rep = stability_report(
        LinearModel(A, ["w", "a"], np.zeros(2), 0.0, "fd", None, 0.0), expected_zeros=1
    )
    assert not rep.stable and rep.stable_excluding_neutral and len(rep.neutral) == 1
    assert "only along the predicted neutral" in rep.verdict()
    A = np.diag([-4e-4, -1.0])
    assert stability_report(
        LinearModel(A, ["w", "a"], np.zeros(2), 0.0, "fd", None, 0.0), expected_zeros=1
    ).stable


def test_a_double_integrator_is_not_a_structural_zero():
    """A Jordan block [[0, 1], [0, 0]] grows like t: two zero eigenvalues but nullity 1."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    rep = stability_report(LinearModel(A, ["x", "v"], np.zeros(2), 0.0, "autodiff", None, 0.0))
    assert (
        not rep.stable
        and not rep.structural_zeros
        and "defective" in " ".join(rep.offending[0].dominant_states)
    )


@pytest.mark.parametrize("expected_zeros", [0, 1, 2])
def test_a_jordan_block_is_never_excused_as_a_predicted_neutral_mode(expected_zeros):
    """However many zeros the model predicts, a defective zero keeps the loop unstable, also in
    ``stable_excluding_neutral`` (what the maps plot), and is not reported as decaying."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    rep = stability_report(
        LinearModel(A, ["x", "v", "a"], np.zeros(3), 0.0, "autodiff", None, 0.0),
        expected_zeros=expected_zeros,
    )
    assert not rep.stable and not rep.stable_excluding_neutral and not rep.neutral
    assert len(rep.offending) == 2 and all(
        "defective" in " ".join(m.dominant_states) for m in rep.offending
    )
    assert rep.slowest.eigenvalue == pytest.approx(-1.0) and "defective" in rep.verdict()


def test_no_ordinary_mode_left_gives_a_json_safe_report():
    A = np.diag([0.0, 3e-4])  # one exact zero, one predicted near-zero mode: nothing else
    rep = stability_report(
        LinearModel(A, ["z", "w"], np.zeros(2), 0.0, "fd", None, 0.0), expected_zeros=2
    )
    assert rep.as_dict()["max_real_part"] is None and "no other mode" in rep.verdict()


def test_discrete_models_use_the_spectral_radius():
    T = 0.01
    Phi = np.diag([0.9, 1.05])
    rep = stability_report(
        LinearModel(Phi, ["a", "b"], np.zeros(2), 0.0, "sampled", None, 0.0, period=T)
    )
    assert not rep.stable and rep.spectral_radius == pytest.approx(1.05)
    assert rep.offending[0].eigenvalue.real == pytest.approx(np.log(1.05) / T)


def test_linearizer_rejects_discrete_diagrams():
    from pydrake.systems.primitives import ConstantVectorSource, ZeroOrderHold

    builder = DiagramBuilder()
    src = builder.AddSystem(ConstantVectorSource([1.0]))
    zoh = builder.AddSystem(ZeroOrderHold(0.1, 1))
    builder.Connect(src.get_output_port(), zoh.get_input_port())
    with pytest.raises(ConfigError, match="control_period = 0"):
        Linearizer(builder.Build())
