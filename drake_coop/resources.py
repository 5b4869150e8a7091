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
    """A scenario file: a path that exists, or the bare name of a file in :func:`diagrams_dir`.

    A path (with a folder or a suffix) is only ever that path: one that does not exist is an
    error, not a fall-back to the shipped file of the same name.

    Raises:
        UnknownNameError: neither exists; the message lists the available scenarios (a path
            that does not exist names it, and the shipped scenario of that name if any).
    """
    p = pathlib.Path(name_or_path)
    if p.is_file():
        return p
    names = ", ".join(sorted(f.stem for f in diagrams_dir().glob("*.yaml")))
    if p.exists():
        raise UnknownNameError(f"scenario: {name_or_path!r} is not a file (a folder?)")
    if len(p.parts) > 1 or p.suffix:
        # a path is run as given: never a shipped file that happens to share its name
        shipped = (diagrams_dir() / f"{p.stem}.yaml").is_file()
        hint = f" (the shipped scenario of that name is '{p.stem}')" if shipped else ""
        raise UnknownNameError(f"scenario: no file {name_or_path!r}{hint}")
    candidate = diagrams_dir() / f"{p.name}.yaml"
    if candidate.is_file():
        return candidate
    raise UnknownNameError(f"scenario: expected a file or one of [{names}], got '{name_or_path}'")
