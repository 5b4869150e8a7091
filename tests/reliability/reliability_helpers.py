"""Helpers of the reliability tests: scenarios edited in YAML, runs that may stop, the CLI.

Every test here asserts either a one-line error naming the thing, or the documented safe
behaviour (docs/guide/failure_behaviour.md), and that nothing written looks like a success.
"""

import json
import pathlib

from drake_coop.cli import main
from drake_coop.errors import SafetyStop
from drake_coop.resources import diagrams_dir
from drake_coop.runner import run
from drake_coop.scenario import load_scenario_text


def scenario(name: str, extra: str = "", *, filename: str | None = None):
    """The shipped scenario ``name`` with YAML ``extra`` appended (top-level blocks)."""
    text = (diagrams_dir() / f"{name}.yaml").read_text() + "\n" + extra
    s = load_scenario_text(text, filename=filename or f"{name}.yaml")
    s.name = name
    return s


def run_or_stop(s, out: pathlib.Path, **kwargs):
    """(result, stop): a completed run's metrics and None, or the stop's metrics and the stop."""
    try:
        return run(s, out, meshcat=False, progress=False, **kwargs), None
    except SafetyStop as err:
        return err.result, err


def cli(capsys, *args) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``drake-coop args``."""
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def metrics(out: pathlib.Path) -> dict:
    return json.loads((out / "metrics.json").read_text())


def one_line(text: str) -> str:
    """The text's single non-empty line (fails when there are several or a traceback)."""
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    assert "Traceback" not in text, text
    assert len(lines) == 1, text
    return lines[0]
