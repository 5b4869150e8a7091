"""Sphinx configuration of the drake_coop documentation site (``make docs``)."""

from docutils import nodes
from docutils.parsers.rst import Directive

project = "drake_coop"
author = "the drake_coop developers"
extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "myst_parser",  # the guide pages (docs/guide/*.md), Markdown as the README was
    "sphinx.ext.graphviz",  # the controllers' Drake diagrams (Graphviz's dot, .ci/run installs it)
]
graphviz_output_format = "svg"
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
# heading anchors, so that a page's sections can be linked (#failure-behaviour)
myst_heading_anchors = 3
exclude_patterns = ["_build"]
html_theme = "alabaster"
html_title = "drake_coop"

# API reference: one page per module, generated from the docstrings (docs/api/, not committed).
autosummary_generate = True
# A module documents what it defines; a package's re-exports are documented where they live.
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
autodoc_member_order = "bysource"
# The docstrings are Google style (Args/Returns/Raises/Attributes) plus "Ports:" on systems.
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # Attributes as fields (NamedTuple fields are documented once)
napoleon_custom_sections = [("Ports", "params_style")]
# Names such as `object`, `status` or `N` are attributes of several classes: a short reference
# to one of them is ambiguous, which is not an error in the text.
suppress_warnings = ["ref.python"]


class PydrakeSystem(Directive):
    """Drake's ``.. pydrake_system::`` block (a system's name and ports, YAML), shown as the
    literal block it is; Drake's own Sphinx extension is not a PyPI package."""

    has_content = True

    def run(self):
        text = "\n".join(self.content)
        return [nodes.literal_block(text, text)]


def _bars(app, what, name, obj, options, lines):
    """|x| in a docstring is a norm, not an RST substitution reference."""
    for i, line in enumerate(lines):
        if not line.lstrip().startswith(("|", "+-")):  # keep RST tables
            lines[i] = line.replace("|", "\\|")


def _write_reference(app):
    """docs/reference/: the scenario schema, the command line and metrics.json, generated
    from the code (:mod:`drake_coop.reference`) at every build (not committed)."""
    import pathlib

    from drake_coop.reference import (
        cli_rst,
        controller_diagrams,
        diagrams_rst,
        metrics_rst,
        scenario_rst,
    )

    out = pathlib.Path(app.srcdir) / "reference"
    out.mkdir(exist_ok=True)
    drawn = controller_diagrams()
    (out / "diagrams").mkdir(exist_ok=True)
    pages = [
        ("scenario.rst", scenario_rst()),
        ("cli.rst", cli_rst()),
        ("metrics.rst", metrics_rst()),
        ("diagrams.rst", diagrams_rst([(kind, name) for kind, name, _ in drawn])),
        *((f"diagrams/{kind}.dot", dot) for kind, _, dot in drawn),
    ]
    for name, text in pages:
        path = out / name
        if not path.exists() or path.read_text() != text:  # unchanged: no rebuild
            path.write_text(text)


def setup(app):
    app.add_directive("pydrake_system", PydrakeSystem)
    app.connect("builder-inited", _write_reference)
    app.connect("autodoc-process-docstring", _bars)
