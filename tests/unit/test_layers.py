"""The package's layers (docs/architecture.md, issue 23): each module imports
only modules of its own layer or below, and no import cycle exists, lazy imports (inside
functions) included, which Python never refuses. Every module must be placed in :data:`LAYERS`:
a new module not listed fails here until it is given its layer.

The layers, from the bottom (a module may import its own layer and those below):
- 0 foundation: ``settings/`` (strict YAML, schemas, defaults, paths; it imports nothing of the
  package outside itself, checked apart), ``io`` (atomic, verified table and JSON files) and
  ``runguard`` (one run per result tree): leaves every layer uses.
- 1 engine: ``ode/`` and ``_numba`` (the compile flags, which the engine's kernels use too).
- 2 ``physics/``: the model, the backlash functions and their family, the fit, the reference
  systems, and ``case_loading`` (a case file validated with each backlash function built: the
  physics's check of a case, needed by the analysis jobs that still load their case files
  themselves).
- 3 ``analysis/``: classification, Lyapunov, sweeps, the adaptive transient, the orbit package.
- 4 ``results/``: summary, claims, decomposition, robustness variants, maps, tables, pinned
  verdicts, the README's results, and ``orbit_validation`` (a check that reads a built case's
  result files, which the analysis layer does not do; it uses the summary's system order).
- 5 ``figures/``.
- 6 composition: ``study/`` (the workflow settings with each resolution checked), the command
  line, ``report_check`` (whether a built report holds every target figure) and the package's
  own ``__init__`` (a public API may name any layer).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"

#: module (dotted, without the package name) or package prefix (ending in ".") -> layer
LAYERS = {
    "": 6,  # replicate/__init__.py
    "__main__": 6,
    "settings.": 0,
    "io": 0,
    "runguard": 0,
    "ode.": 1,
    "_numba": 1,
    "physics.": 2,
    "analysis.": 3,
    "results.": 4,
    "figures.": 5,
    "study.": 6,
    "cli": 6,
    "report_check": 6,
}

#: packages whose modules may import nothing of the package outside themselves
LEAF_PACKAGES = ("settings",)


def modules(root: Path, package: str) -> dict[str, Path]:
    """Every module of ``package`` under ``root``: dotted name -> file (``pkg`` for its
    ``__init__``)."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imports(path: Path, name: str, known: set[str], package: str) -> set[str]:
    """The modules of ``package`` that the module ``name`` (file ``path``) imports, anywhere in
    it (module level, inside functions, under ``if TYPE_CHECKING``); ``from pkg import mod``
    counts as importing ``pkg.mod`` where that is a module, else ``pkg``."""
    is_package = path.name == "__init__.py"
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: from the module's package, up level - 1
                base = name.split(".")[: len(name.split(".")) - node.level + is_package]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [f"{module}.{alias.name}" if f"{module}.{alias.name}" in known else module
                       for alias in node.names]
        else:
            continue
        for target in targets:
            if target != package and not target.startswith(package + "."):
                continue
            # `import a.b.c` binds a and imports a.b.c: the deepest module of the package named
            while target not in known and "." in target:
                target = target.rsplit(".", 1)[0]
            if target != name:
                out.add(target)
    return out


def layer_of(name: str, package: str, table: dict[str, int]) -> int | None:
    rel = name.removeprefix(package).removeprefix(".")
    if rel in table:
        return table[rel]
    prefixes = [p for p in table if p.endswith(".") and (rel + ".").startswith(p)]
    return table[max(prefixes, key=len)] if prefixes else None


def violations(root: Path, package: str, table: dict[str, int],
               leaf_packages=()) -> list[str]:
    """Every module missing from ``table``, every upward import, every import out of a leaf
    package, and every import cycle, one line each."""
    found = modules(root, package)
    graph = {name: imports(path, name, set(found), package) for name, path in found.items()}
    problems = [f"{name}: not in the layer table" for name in found
                if layer_of(name, package, table) is None]
    for name, targets in sorted(graph.items()):
        mine = layer_of(name, package, table)
        for target in sorted(targets):
            theirs = layer_of(target, package, table)
            if mine is not None and theirs is not None and theirs > mine:
                problems.append(f"{name} (layer {mine}) imports {target} (layer {theirs}): upward")
            for leaf in leaf_packages:
                inside = f"{package}.{leaf}"
                if (name == inside or name.startswith(inside + ".")) and not (
                        target == inside or target.startswith(inside + ".")):
                    problems.append(f"{name} imports {target}: {inside} imports nothing of "
                                    f"{package} outside itself")
    problems += [f"import cycle: {' -> '.join(cycle)}" for cycle in cycles(graph)]
    return problems


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle through each strongly connected component of more than one module (Tarjan)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(_cycle_in(graph, set(component)))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _cycle_in(graph, component: set[str]) -> list[str]:
    """A closed path within ``component`` (strongly connected), from its first module."""
    start = min(component)
    path, seen, node = [start], {start}, start
    while True:
        node = min(w for w in graph[node] if w in component)
        path.append(node)
        if node in seen:
            return path[path.index(node):]
        seen.add(node)


def test_no_upward_import_no_cycle_every_module_placed():
    problems = violations(SRC, "replicate", LAYERS, LEAF_PACKAGES)
    assert not problems, "\n".join(problems)


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


TOY_LAYERS = {"": 2, "base": 0, "leaf.": 0, "mid": 1, "top": 2}
TOY = {
    "toy/__init__.py": "",
    "toy/leaf/__init__.py": "",
    "toy/leaf/paths.py": "from . import names\n",
    "toy/leaf/names.py": "X = 1\n",
    "toy/base.py": "import os\nfrom toy.leaf.paths import *\n",
    "toy/mid.py": "from toy import base\n",
    "toy/top.py": "from toy.mid import x\nimport toy.base\n",
}


def test_a_clean_toy_package_passes(tmp_path):
    _write(tmp_path, TOY)
    assert violations(tmp_path, "toy", TOY_LAYERS, ("leaf",)) == []


@pytest.mark.parametrize("rel, text, expected", [
    # a lazy upward import, inside a function: Python runs it without complaint
    ("toy/base.py", "def f():\n    from toy.top import y\n",
     ["toy.base (layer 0) imports toy.top (layer 2): upward",
      "import cycle: toy.base -> toy.top -> toy.base"]),  # top imports base
    # a relative upward import
    ("toy/mid.py", "from .top import y\n", ["toy.mid (layer 1) imports toy.top (layer 2): upward",
                                            "import cycle: toy.mid -> toy.top -> toy.mid"]),
    # a cycle within one layer
    ("toy/leaf/names.py", "from toy.leaf import paths\n",
     ["import cycle: toy.leaf.names -> toy.leaf.paths -> toy.leaf.names"]),
    # a leaf package reaching out (to its own layer)
    ("toy/leaf/names.py", "import toy.base\n",
     ["toy.leaf.names imports toy.base: toy.leaf imports nothing of toy outside itself",
      "import cycle: toy.base -> toy.leaf.paths -> toy.leaf.names -> toy.base"]),
    # a module nobody placed
    ("toy/new.py", "", ["toy.new: not in the layer table"]),
])
def test_a_bad_import_is_caught(tmp_path, rel, text, expected):
    _write(tmp_path, {**TOY, rel: text})
    assert violations(tmp_path, "toy", TOY_LAYERS, ("leaf",)) == expected
