"""Every public definition of the layers a user composes (``controllers``, ``systems``, ``plant``
and ``cli``) has a docstring: modules, classes, functions and the methods a class defines (an
override inherits its contract's docstring, as ``inspect.getdoc`` reads it)."""

import importlib
import inspect
import pathlib
import pkgutil

import pytest

import drake_coop

PACKAGE = pathlib.Path(drake_coop.__file__).resolve().parent
ROOTS = ("drake_coop.controllers", "drake_coop.systems", "drake_coop.plant", "drake_coop.cli")


def _modules():
    for root in ROOTS:
        mod = importlib.import_module(root)
        yield mod
        for info in pkgutil.walk_packages(getattr(mod, "__path__", []), root + "."):
            yield importlib.import_module(info.name)


def _ours(obj) -> bool:
    try:
        path = inspect.getsourcefile(obj)
    except TypeError:
        return False
    return path is not None and pathlib.Path(path).resolve().is_relative_to(PACKAGE)


def _undocumented() -> list[str]:
    out = []
    for mod in _modules():
        if not (mod.__doc__ or "").strip():
            out.append(f"{mod.__name__} (module)")
        for name, obj in vars(mod).items():
            if name.startswith("_") or not (inspect.isclass(obj) or inspect.isfunction(obj)):
                continue
            if not _ours(obj) or getattr(obj, "__module__", None) != mod.__name__:
                continue  # imported from elsewhere: checked where it is defined
            where = f"{mod.__name__}.{name}"
            if not inspect.getdoc(obj):
                out.append(where)
            if inspect.isclass(obj):
                for attr, fn in vars(obj).items():
                    if attr.startswith("_") or not inspect.isfunction(fn) or not _ours(fn):
                        continue
                    if not inspect.getdoc(getattr(obj, attr)):
                        out.append(f"{where}.{attr}")
    return sorted(set(out))


@pytest.mark.filterwarnings("ignore:drake_coop.plant.builder is deprecated:DeprecationWarning")
def test_every_public_definition_has_a_docstring():
    missing = _undocumented()
    assert missing == [], f"{len(missing)} public definitions without a docstring:\n" + "\n".join(
        missing
    )
