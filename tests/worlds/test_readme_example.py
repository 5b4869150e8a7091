"""The guide's "Your own robot" scenario (docs/guide/your_own_robot.md) runs as printed, with a
URDF of the user's own arm (the test's 7-joint arm saved as my_arm.urdf next to it)."""

import json
import re

import own_arm
import pytest

from drake_coop.cli import main
from drake_coop.resources import models_dir

HELD_M = 1e-3  #: final object position error bound [m]
JOINT_BAND_DEG = 0.5  #: the joint tasks end within this band [deg]


def _readme_block() -> str:
    page = models_dir().parent / "docs" / "guide" / "your_own_robot.md"
    section = page.read_text()
    return re.search(r"```yaml\n(.*?)```", section, flags=re.DOTALL).group(1)


@pytest.mark.slow
def test_the_readme_scenario_runs_as_printed(tmp_path, capsys):
    (tmp_path / "my_arm.urdf").write_text(own_arm.arm_urdf())
    scenario = tmp_path / "two_arms.yaml"
    scenario.write_text(_readme_block())
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out), "--no-meshcat"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "completed"
    assert m["object_position_error_final_m"] <= HELD_M
    for joint, err in m["commanded_joint_errors_final_deg"].items():
        assert abs(err) <= JOINT_BAND_DEG, joint
