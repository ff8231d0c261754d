"""The package's import graph, read from the source: no module inside opah imports a shim,
and no import circle runs through its modules (imports inside functions count).

A shim is a module other than a package's ``__init__`` that defines nothing: only a docstring,
imports, ``__all__`` and a ``warnings.warn`` (a deprecated alias of a module that moved). Users may import one; the package's own modules import the
module that defines the name.
"""

from __future__ import annotations

import ast
import importlib
import sys
import warnings
from pathlib import Path

import pytest

import opah

ROOT = Path(opah.__file__).parent


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def _imports(name: str, path: Path) -> set[str]:
    """The opah modules ``name`` imports anywhere in its file (a package means its __init__)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            # `from pkg import sub` imports the submodule pkg.sub when there is one (and pkg
            # only as every submodule does: that edge would make each package a circle).
            subs = {f"{source}.{a.name}" for a in node.names} & MODULES.keys()
            out |= subs if len(subs) == len(node.names) else subs | {source}
    return {m for m in out if m in MODULES and m != name}


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _is_shim(path: Path) -> bool:
    if path.name == "__init__.py":
        return False
    body = ast.parse(path.read_text(encoding="utf-8")).body
    for node in body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            continue  # the docstring
        if isinstance(node, ast.Assign) and [getattr(t, "id", None) for t in node.targets] == [
            "__all__"
        ]:
            continue
        if isinstance(node, ast.Expr) and ast.unparse(node.value).startswith("warnings.warn("):
            continue  # the deprecation warning of an alias
        return False
    return True


#: The deprecated alias modules users may still import: alias → the module it re-exports.
ALIASES = {
    "opah.obstacles": "opah.scene",
    "opah.examples": "opah.paper.examples",
    "opah.planner": "opah.planning",
}


def test_the_graph_is_read():
    # The reader sees the package's real edges (a broken reader would pass every test below).
    assert "opah.curve.bezier" in GRAPH["opah.curve.surface"]
    assert "opah.scene.scene" in GRAPH["opah.evaluate"]
    assert "opah.planning.refine" in GRAPH["opah.planning.plan"]  # imported inside a function


def test_nothing_inside_the_package_imports_a_shim():
    shims = {name for name, path in MODULES.items() if _is_shim(path)}
    users = {(a, b) for a, deps in GRAPH.items() for b in deps if b in shims}
    assert not users, f"modules importing a shim (import the defining module): {sorted(users)}"


def test_the_import_graph_has_no_circle():
    # Tarjan's strongly connected components; any with more than one module is a circle.
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    circles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(GRAPH[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert not circles, f"import circles: {circles}"


def test_no_module_is_over_500_lines():
    long = {
        name: n
        for name, path in MODULES.items()
        if (n := len(path.read_text(encoding="utf-8").splitlines())) > 500
    }
    assert not long, long


def test_every_deprecated_alias_is_a_shim():
    # So that test_nothing_inside_the_package_imports_a_shim covers them.
    assert {a for a in ALIASES if a in MODULES and _is_shim(MODULES[a])} == set(ALIASES)
    assert not _is_shim(MODULES["opah.planning.plan"])


@pytest.fixture
def fresh_aliases():
    """The aliases imported anew (so they warn again); afterwards the package's attributes
    and sys.modules as they were (an import of ``opah.examples`` rebinds ``opah.examples``)."""
    names = [a.rpartition(".")[2] for a in ALIASES]
    attrs = {n: opah.__dict__[n] for n in names if n in opah.__dict__}
    mods = {a: sys.modules.pop(a) for a in list(ALIASES) if a in sys.modules}
    yield
    for a in ALIASES:
        sys.modules.pop(a, None)
    sys.modules.update(mods)
    for n in names:
        opah.__dict__.pop(n, None)
    opah.__dict__.update(attrs)


@pytest.mark.parametrize(("alias", "target"), sorted(ALIASES.items()))
def test_a_deprecated_alias_warns_and_hands_on_the_same_objects(alias, target, fresh_aliases):
    with pytest.warns(DeprecationWarning, match=alias.replace(".", r"\.")):
        mod = importlib.import_module(alias)
    real = importlib.import_module(target)
    assert mod.__all__ == real.__all__
    assert all(getattr(mod, n) is getattr(real, n) for n in mod.__all__)


def test_the_public_attributes_do_not_warn():
    # opah.examples.paper(1) and opah.obstacles.Sphere are the documented spellings.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert opah.examples.paper is importlib.import_module("opah.paper.examples").paper
        assert opah.obstacles.Sphere is importlib.import_module("opah.scene").Sphere


def test_the_old_import_statements_work(fresh_aliases):
    with pytest.warns(DeprecationWarning):
        from opah.examples import paper
        from opah.obstacles import Sphere
        from opah.planner import PlanResult, plan
    assert paper is opah.paper.paper and Sphere is opah.scene.Sphere
    assert plan is opah.plan and PlanResult is opah.PlanResult
