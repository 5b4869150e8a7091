"""The examples run as their docstrings say (short durations here), and what they show holds."""

import sys

import pytest

from drake_coop.resources import models_dir

EXAMPLES = models_dir().parent / "examples"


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
