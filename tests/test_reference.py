"""The generated reference pages (drake_coop.reference): every scenario key is documented and
on the page, every command and option of drake-coop is on the CLI page."""

import argparse
import dataclasses as dc

import pytest

from drake_coop import reference
from drake_coop.cli import build_parser
from drake_coop.scenario import Scenario


def test_every_scenario_key_is_documented_and_on_the_page():
    fields = reference.schema_fields()
    undocumented = [f.key for f in fields if not f.doc]
    assert undocumented == [], f"keys without an Attributes entry: {undocumented}"
    page = reference.scenario_rst()
    missing = [f.key for f in fields if f"``{f.key}``" not in page]
    assert missing == []
    # every top-level field of Scenario (but the file-derived name) is a key of the page
    tops = {f.name for f in dc.fields(Scenario)} - {"name"}
    assert tops <= {f.key.split(".")[0].split("[")[0] for f in fields}


def test_the_schema_walk_reaches_every_controller_block():
    from drake_coop.controllers import registry

    keys = {f.key for f in reference.schema_fields()}
    for name in registry.available():
        cfg = registry.get(name).config_type
        for f in dc.fields(cfg):
            assert f"controller.{name}.{f.name}" in keys


def test_every_command_and_option_is_on_the_cli_page():
    page = reference.cli_rst()
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        assert f"drake-coop {name}\n" in page
        for action in p._actions:
            for opt in action.option_strings:
                if opt not in ("-h", "--help"):
                    assert opt in page, f"drake-coop {name} {opt}"


def test_attribute_docs_reads_multi_name_entries_and_bases():
    class Base:
        """Base.

        Attributes:
            a, b: shared text
                continued.
        """

    class Child(Base):
        """Child.

        Attributes:
            c: its own [m].
        """

    docs = reference.attribute_docs(Child)
    assert docs == {
        "a": "shared text continued.",
        "b": "shared text continued.",
        "c": "its own [m].",
    }


@pytest.mark.slow
def test_every_controller_type_is_drawn_from_a_shipped_scenario():
    from drake_coop.controllers import registry

    drawn = reference.controller_diagrams()
    assert [kind for kind, _, _ in drawn] == registry.available()
    for _, name, dot in drawn:
        assert dot.startswith("digraph") and f"name={name}" in dot
        # the real run diagram: the separate safety systems, or the tick that runs them
        # (safety.in_tick: its plant_state and external_force inputs)
        assert "MultibodyPlant" in dot
        assert "RunGuard" in dot or ("plant_state" in dot and "external_force" in dot)
    page = reference.diagrams_rst([(k, n) for k, n, _ in drawn])
    assert all(f".. graphviz:: diagrams/{k}.dot" in page for k, _, _ in drawn)
