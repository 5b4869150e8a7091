"""Every key of metrics.json is on the generated reference page: each shipped scenario run
briefly, an LCM session's both sides, and the page itself (drake_coop.runner.metrics_keys)."""

import pytest

from drake_coop import reference
from drake_coop.runner import run
from drake_coop.runner.lcm_session import run_over_lcm
from drake_coop.runner.metrics_keys import BLOCKS, METRICS
from drake_coop.runner.report import with_duration
from drake_coop.scenario import list_scenarios, load_scenario

#: Long enough for every metric to be computed (a settle time, a hold of the contact task may
#: stay null), short enough for the suite.
BRIEF_S = 0.3


def test_the_page_lists_every_key():
    page = reference.metrics_rst()
    assert all(f"``{k}``" in page for k in (*METRICS, *BLOCKS))
    assert all(METRICS.values()) and all(BLOCKS.values())


@pytest.mark.slow
def test_every_shipped_scenario_writes_only_documented_keys(tmp_path):
    undocumented = {}
    for name, _ in list_scenarios():
        scenario = with_duration(load_scenario(name), BRIEF_S)
        try:
            result = run(scenario, tmp_path / name, meshcat=False, progress=False)
        except Exception as err:  # noqa: BLE001 - a stopped run's metrics count too
            result = getattr(err, "result", None) or {}
        missing = sorted(set(result) - set(METRICS))
        if missing:
            undocumented[name] = missing
        for block in ("stop",):
            if isinstance(result.get(block), dict):
                extra = {f"{block}.{k}" for k in result[block]} - set(BLOCKS)
                if extra:
                    undocumented.setdefault(name, []).extend(sorted(extra))
    assert undocumented == {}


def test_an_lcm_sessions_telemetry_is_documented():
    sc = with_duration(load_scenario("abdallah_position_only"), 0.02)
    _, _, _, extra = run_over_lcm(sc, "memq://")
    keys = {"lcm.url"}
    for side in ("robot", "controller"):
        keys |= {f"lcm.{k}" for k in extra["lcm"][side]}
    assert keys - set(BLOCKS) == set()
