"""The package's imports go only down the layers and form no cycle (read from the source with ast).

Every import counts, also those inside functions (lazy imports), ``if TYPE_CHECKING`` blocks and
relative imports. Layers, bottom up (a module may import its own layer and the ones below):

0. ``drake_coop`` (the package), ``errors``, ``resources``
1. ``math``            — pure numpy: only ``math`` and ``errors``
2. ``plant``           — worlds and grasp models
3. ``systems``         — LeafSystems
4. ``controllers``, ``plots``, ``viz``
5. ``scenario``
6. ``runner``
7. ``analysis``
8. ``sweep``
9. ``cli``

One exception, named in :data:`ROOT_FACADES`: the package root's notebook entry points
(``drake_coop.live``) import their implementation inside the function, at call time; the test
checks that such an import is inside a function of ``drake_coop/__init__.py`` and leaves it out
of the layer and cycle checks (nothing below imports it).
"""

import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "drake_coop"

LAYERS = {
    "drake_coop": 0,
    "errors": 0,
    "_schema": 0,
    "_yaml_guard": 0,
    "_bounds": 0,
    "_interrupt": 0,
    "_moved": 0,  # old import paths after a split (no drake_coop import)
    "resources": 0,
    "math": 1,
    "plant": 2,
    "systems": 3,
    "controllers": 4,
    "plots": 4,
    "show": 9,
    "viz": 4,
    "scenario": 5,
    "runner": 6,
    "analysis": 7,
    "sweep": 8,
    "compare": 8,
    "tune": 8,
    "cli": 9,
    "reference": 9,
}


#: Modules the package root imports lazily, inside a function (its public entry points).
ROOT_FACADES = {"drake_coop.runner.live"}


def _module_name(path: pathlib.Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, pathlib.Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _imports(name: str, path: pathlib.Path, known) -> set[str]:
    """drake_coop modules imported anywhere in the file (resolved to modules, not names)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_pkg = path.name == "__init__.py"
    out = set()
    for node in ast.walk(tree):
        targets = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [mod] + [f"{mod}.{a.name}" for a in node.names]
        for t in targets:
            if not t.startswith("drake_coop"):
                continue
            # the longest known module prefix of the target (``from pkg import submodule`` included)
            parts = t.split(".")
            for k in range(len(parts), 0, -1):
                cand = ".".join(parts[:k])
                if cand in known:
                    if cand != name:
                        out.add(cand)
                    break
    return out


def _layer(module: str) -> int:
    parts = module.split(".")
    return LAYERS[parts[1]] if len(parts) > 1 else LAYERS["drake_coop"]


@pytest.fixture(scope="module")
def graph():
    mods = _modules()
    graph = {m: _imports(m, p, mods) for m, p in mods.items()}
    graph["drake_coop"] -= ROOT_FACADES
    return graph


def test_the_root_facades_import_lazily():
    tree = ast.parse((PACKAGE / "__init__.py").read_text())
    top = {node.module for node in tree.body if isinstance(node, ast.ImportFrom) and node.module}
    assert not (top & ROOT_FACADES), "the root imports a facade at import time"
    lazy = {
        node.module
        for fn in tree.body
        if isinstance(fn, ast.FunctionDef)
        for node in ast.walk(fn)
        if isinstance(node, ast.ImportFrom) and node.module
    }
    assert ROOT_FACADES <= lazy


def test_every_module_has_a_layer(graph):
    unknown = sorted({m.split(".")[1] for m in graph if "." in m} - set(LAYERS))
    assert not unknown, f"modules without a layer (add them to LAYERS): {unknown}"


def test_imports_go_only_down_the_layers(graph):
    bad = [
        f"{m} (layer {_layer(m)}) imports {d} (layer {_layer(d)})"
        for m, deps in graph.items()
        for d in sorted(deps)
        if _layer(d) > _layer(m) and not (m == "drake_coop" and d == "drake_coop.errors")
    ]
    assert not bad, "imports up the layers:\n" + "\n".join(bad)


def test_math_imports_only_math_and_errors(graph):
    bad = [
        f"{m} imports {d}"
        for m, deps in graph.items()
        if m.startswith("drake_coop.math")
        for d in sorted(deps)
        if not (d.startswith("drake_coop.math") or d == "drake_coop.errors")
    ]
    assert not bad, "\n".join(bad)
    drake = [
        m
        for m, p in _modules().items()
        if m.startswith("drake_coop.math")
        and "pydrake" in p.read_text().replace("Drake's ``AutoDiffXd``", "")
    ]
    assert not drake, f"math modules that mention pydrake: {drake}"


def test_no_import_cycle(graph):
    # Tarjan's strongly connected components; any component with more than one module is a cycle.
    index, low, on_stack, stack, cycles = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def test_the_checker_sees_lazy_and_relative_imports(tmp_path):
    """The ast reader is not blind: function-level and relative imports are found."""
    pkg = tmp_path / "drake_coop"
    (pkg / "math").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "math" / "__init__.py").write_text("")
    (pkg / "math" / "a.py").write_text("def f():\n    from drake_coop.runner import build\n")
    (pkg / "math" / "b.py").write_text("from . import a\nfrom .a import f\n")
    known = {
        "drake_coop",
        "drake_coop.math",
        "drake_coop.math.a",
        "drake_coop.math.b",
        "drake_coop.runner",
    }
    global PACKAGE
    saved, PACKAGE = PACKAGE, pkg
    try:
        assert _imports("drake_coop.math.a", pkg / "math" / "a.py", known) == {"drake_coop.runner"}
        # ``from . import a`` runs the package's __init__ too
        assert _imports("drake_coop.math.b", pkg / "math" / "b.py", known) == {
            "drake_coop.math",
            "drake_coop.math.a",
        }
    finally:
        PACKAGE = saved
