"""Locations of the shipped models and scenarios, in the source tree and in an installed wheel.

In the source tree (and an editable install) the models live in ``<repo>/models`` and the
scenarios in ``<repo>/diagrams``; the wheel ships them as ``drake_coop/models`` and
``drake_coop/diagrams``. ``package://drake_coop/...`` URIs resolve through ``models/package.xml``.
"""

from __future__ import annotations

import pathlib

from drake_coop.errors import UnknownNameError

_PKG = pathlib.Path(__file__).resolve().parent


def _find(name: str) -> pathlib.Path:
    for candidate in (_PKG / name, _PKG.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        f"drake_coop resources: no '{name}' folder next to {_PKG} or in {_PKG.parent}"
    )


def models_dir() -> pathlib.Path:
    """The folder holding ``package.xml`` and one subfolder per model."""
    return _find("models")


def diagrams_dir() -> pathlib.Path:
    """The folder holding the scenario files ``*.yaml``."""
    return _find("diagrams")


def package_xml() -> pathlib.Path:
    """The ``package.xml`` that makes ``package://drake_coop/...`` resolve."""
    return models_dir() / "package.xml"


def scenario_path(name_or_path: str) -> pathlib.Path:
    """A scenario file: a path that exists, or the name of a file in :func:`diagrams_dir`.

    Raises:
        UnknownNameError: neither exists; the message lists the available scenarios.
    """
    p = pathlib.Path(name_or_path)
    if p.is_file():
        return p
    stem = p.name[:-5] if p.name.endswith(".yaml") else p.name
    candidate = diagrams_dir() / f"{stem}.yaml"
    if candidate.is_file():
        return candidate
    names = ", ".join(sorted(f.stem for f in diagrams_dir().glob("*.yaml")))
    raise UnknownNameError(f"scenario: expected a file or one of [{names}], got '{name_or_path}'")
